"""Shared fixtures: one tiny LAMMPS run (grown, relaxed, analysed) reused by several tests."""
from __future__ import annotations

import json
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from builders import TINY_RUN  # noqa: E402


@pytest.fixture(scope="session")
def tiny_run(tmp_path_factory):
    """Folder of a finished and analysed tiny run (see TINY_RUN)."""
    from analysis.run_analysis import analyse_run
    from workflow.run import run_simulation

    out = tmp_path_factory.mktemp("tiny") / "run"
    run_simulation(out, TINY_RUN, quiet=True)
    analyse_run(out)
    return out


@pytest.fixture(scope="session")
def tiny_result(tiny_run):
    return json.loads((tiny_run / "result.json").read_text())


@pytest.fixture(scope="session")
def synthetic_runs():
    """Builder of synthetic run records with known phi_c, amplitudes and exponents."""
    from builders import synthetic_runs as build

    return build
