"""Shared fixtures: one tiny LAMMPS run (grown, relaxed, analysed) reused by several tests."""
from __future__ import annotations

import json
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

#: A run small enough for seconds, dense enough for a rigid contact network: 64 disks grown
#: fast to phi = 0.88, growth frames dumped with their forces.
TINY_RUN = {"rho": 1.4, "phi": 0.88, "N": 64, "seed": 3, "phi0": 0.40, "gr": 0.05,
            "dtfactor": 50, "tmax": 0.5, "t_first": 0.01, "ppd": 4, "adapt_every": 1,
            "grow_dump": 2000}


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
