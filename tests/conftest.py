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
    from analysis.run.run_analysis import analyse_run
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


#: Fixtures that start LAMMPS: a test using one is a LAMMPS test whatever its own marks say.
LAMMPS_FIXTURES = {"tiny_run", "tiny_result"}


def pytest_collection_modifyitems(config, items):
    """Mark every test that uses a LAMMPS fixture with ``lammps``, so that ``make
    test-fast`` (-m "not lammps and not slow") never starts LAMMPS."""
    for item in items:
        if LAMMPS_FIXTURES & set(getattr(item, "fixturenames", ())):
            item.add_marker(pytest.mark.lammps)


@pytest.fixture(autouse=True)
def _lammps_only_where_marked(request, monkeypatch):
    """A test without the lammps or slow mark that starts LAMMPS in this process fails,
    naming the mark it lacks."""
    if request.node.get_closest_marker("lammps") or request.node.get_closest_marker("slow"):
        return

    def refuse(*args, **kwargs):
        raise AssertionError(
            f"{request.node.nodeid} starts LAMMPS: mark it @pytest.mark.lammps (make test-fast runs without LAMMPS)"
        )

    import workflow.run

    monkeypatch.setattr(workflow.run, "lammps_executable", refuse)


def pytest_addoption(parser):
    parser.addoption(
        "--draw",
        type=int,
        default=0,
        metavar="K",
        help="shift the seed of every numpy.random.default_rng(seed) of the tests "
        "by K: a test must hold for any draw (python -m pytest --draw 7 ...)",
    )


@pytest.fixture(autouse=True, scope="session")
def _any_draw(request):
    """With --draw K, every seeded numpy generator draws another sequence (seed + 1000003 K),
    in module and session fixtures too (this one is set up before them)."""
    k = request.config.getoption("--draw")
    if not k:
        yield
        return
    import numpy as np

    plain = np.random.default_rng

    def shifted(seed=None):
        return plain(seed if seed is None or not isinstance(seed, (int, np.integer)) else int(seed) + 1000003 * k)

    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(np.random, "default_rng", shifted)
        yield
