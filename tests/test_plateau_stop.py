"""The early stop on the U plateau (U_PLATEAU > 0): LAMMPS ends a relaxation at the checkpoint
that analysis.run.verdict.plateau_stop names on the full relaxation's own series, the stopped
run is the full one up to its stop, to the bit (so a replay on recorded runs measures the
early-stopped runs themselves), it resumes after a kill, and its verdict rests on the U
plateau evidence as for a run cut at TMAX."""

import numpy as np
import pytest

from analysis.run.verdict import CUT_STOPS, plateau_stop, relaxation_verdict
from workflow.run import run_simulation

#: A packing above jamming whose U settles within 1e-3 over a decade by t = 56 (checkpoint 13
#: of 4 per decade); K/U never reaches KU_STOP = 1e-14, so without the stop it runs to TMAX.
FULL = {
    "rho": 1.4,
    "phi": 0.88,
    "N": 64,
    "seed": 1,
    "phi0": 0.40,
    "gr": 0.1,
    "dtfactor": 30,
    "tmax": 60.0,
    "t_first": 0.01,
    "ppd": 4,
    "adapt_every": 10,
    "ku_stop": 1e-14,
}
RTOL = 1e-3


def _series(run_dir):
    return np.loadtxt(run_dir / "relax.dat", ndmin=2)


def _frames(path):
    """The frames of a LAMMPS text dump, each as its text."""
    text = path.read_text()
    return ["ITEM: TIMESTEP" + f for f in text.split("ITEM: TIMESTEP")[1:]]


@pytest.fixture(scope="module")
def full_and_stopped(tmp_path_factory):
    base = tmp_path_factory.mktemp("plateau")
    full, stopped = base / "full", base / "stopped"
    run_simulation(full, FULL, quiet=True)
    run_simulation(stopped, FULL | {"u_plateau": RTOL}, quiet=True)
    return full, stopped


@pytest.mark.lammps
def test_lammps_stops_where_the_python_rule_says_and_the_run_is_the_full_one_up_to_there(full_and_stopped):
    full, stopped = full_and_stopped
    assert (full / "status.txt").read_text().split()[1] == "tmax"
    assert (stopped / "status.txt").read_text().split()[1] == "plateau"
    whole = _series(full)
    i = plateau_stop(whole[:, 1], whole[:, 3], FULL["ppd"], RTOL, t_min=1.0)
    assert i is not None and 0 < i < len(whole) - 1  # it ends the run, and sooner
    lines_full = (full / "relax.dat").read_text().splitlines()
    lines_stopped = (stopped / "relax.dat").read_text().splitlines()
    assert len(lines_stopped) == i + 2  # the header and frames 0 ... i
    assert lines_stopped == lines_full[: i + 2]  # byte for byte
    assert _frames(stopped / "dump.relax.lammpstrj") == _frames(full / "dump.relax.lammpstrj")[: i + 1]
    # the last state is frame i of the full run: the same positions, to the last digit
    last = _frames(stopped / "dump.final.lammpstrj")[-1].splitlines()
    frame = _frames(full / "dump.relax.lammpstrj")[i].splitlines()
    head = last.index(next(l for l in last if l.startswith("ITEM: ATOMS")))
    assert last[1] == frame[1]  # the same step
    cols = last[head].split()[2:]
    fcols = frame[head].split()[2:]
    for a, b in zip(last[head + 1 :], frame[head + 1 :]):
        ra, rb = dict(zip(cols, a.split())), dict(zip(fcols, b.split()))
        assert all(ra[c] == rb[c] for c in ("id", "x", "y", "radius"))
    assert not list(stopped.glob("relax.*.u")), "the plateau rule's U files are left behind"


@pytest.mark.lammps
def test_a_plateau_stop_is_analysed_as_a_cut_run_jammed_on_its_evidence(full_and_stopped):
    from analysis.run.run_analysis import analyse_run

    _, stopped = full_and_stopped
    result = analyse_run(stopped)
    assert result["stop_reason"] == "plateau" in CUT_STOPS
    assert result["evidence"]["plateau"] and result["verdict"] == "jammed"


@pytest.mark.lammps
def test_a_killed_plateau_relaxation_resumes_and_stops_at_the_same_checkpoint(full_and_stopped, tmp_path):
    from test_resume import _kill_when

    _, stopped = full_and_stopped
    out = tmp_path / "killed"

    def past_checkpoint(work, k=FULL["ppd"] + 5):  # the U files of a decade are needed after
        try:
            return int((work / "relax.resume").read_text().split()[0]) >= k
        except (OSError, ValueError, IndexError):
            return False

    _kill_when(out, [f"{k}={v}" for k, v in (FULL | {"u_plateau": RTOL}).items()], past_checkpoint)
    record = run_simulation(out, FULL | {"u_plateau": RTOL}, quiet=True)
    assert record["resumed_after_checkpoint"] >= FULL["ppd"] + 5
    for name in ("dump.final.lammpstrj", "relax.dat", "status.txt"):
        assert (out / name).read_bytes() == (stopped / name).read_bytes(), name


def test_the_rule_needs_a_decade_and_one_checkpoint_both_within_rtol_after_t_min():
    ppd = 4
    time = np.array([0.0] + [0.01 * 10 ** (i / ppd) for i in range(1, 20)])
    flat = np.full(len(time), 5.0)
    assert plateau_stop(time, flat, ppd, RTOL, t_min=0.0) == ppd + 2  # the first it can test
    assert plateau_stop(time, flat, ppd, RTOL, t_min=1.0) == int(np.argmax(time >= 1.0))
    # U settling: within rtol of U a decade back at frame k, of a decade + 1 back only later
    U = 5.0 * (1.0 + 0.5 * np.exp(-time / 2.0))
    i = plateau_stop(time, U, ppd, RTOL, t_min=0.0)
    assert abs(U[i] - U[i - ppd]) < RTOL * U[i] and abs(U[i] - U[i - ppd - 1]) < RTOL * U[i]
    assert all(
        not (abs(U[j] - U[j - ppd]) < RTOL * U[j] and abs(U[j] - U[j - ppd - 1]) < RTOL * U[j])
        for j in range(ppd + 2, i)
    )
    # flat from frame 12 on, falling before: at frame 12 + ppd U a decade back is the same,
    # a decade and one checkpoint back it is not, so the stop waits one checkpoint more
    settled = 5.0 * (1 + 0.01 * np.maximum(12 - np.arange(len(time)), 0))
    assert plateau_stop(time, settled, ppd, RTOL, t_min=0.0) == 12 + ppd + 1
    assert plateau_stop(time, np.zeros(len(time)), ppd, RTOL, t_min=0.0) is None
    # a plateau stop is jammed on the evidence, else undecided, never jammed by its reason
    assert relaxation_verdict("plateau", 10, 1e-4, {"plateau": True}) == "jammed"
    assert relaxation_verdict("plateau", 10, 1e-4, {"plateau": False}) == "undecided"


@pytest.mark.lammps
def test_the_replay_on_the_full_run_is_the_stopped_run(full_and_stopped):
    """analysis.campaign.relaxation_lengths.early_stop on the full run gives the stopped run's own end
    time, saved steps, verdict and statics (as its analysis records them)."""
    import math

    from analysis.campaign.relaxation_lengths import EARLY_STOP_STATICS, early_stop
    from analysis.run.run_analysis import analyse_run

    full, stopped = full_and_stopped
    whole, short = analyse_run(full), analyse_run(stopped)
    replay = early_stop(full, whole, rtol=RTOL)
    assert replay["t_stop"] == pytest.approx(short["t_relax"], rel=1e-9)
    steps = _series(stopped)[-1, 0]
    assert replay["steps_saved"] == replay["steps_end"] - steps > 0
    assert replay["verdict_stop"] == short["verdict"] == "jammed"
    for name in EARLY_STOP_STATICS:
        expected = (short["static"][name] - whole["static"][name]) / whole["static"][name]
        assert math.isclose(replay[f"dev_{name}"], expected, rel_tol=1e-9, abs_tol=1e-12), name
