"""An interrupted relaxation (kill -9) resumes from its last checkpoint and ends with the very
same result as an uninterrupted run."""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from workflow.plugin import ensure_built
from workflow.run import lammps_executable, run_simulation, truncate_outputs

pytestmark = pytest.mark.lammps
ROOT = Path(__file__).resolve().parents[1]
RUN = {"rho": 1.4, "phi": 0.87, "N": 64, "seed": 11, "phi0": 0.40, "gr": 0.05, "tmax": 4.0, "t_first": 0.01, "ppd": 6}


def test_killed_relaxation_resumes_bit_identically(tmp_path):
    reference = tmp_path / "reference"
    run_simulation(reference, RUN, quiet=True)

    out = tmp_path / "killed"
    args = [f"{k}={v}" for k, v in RUN.items()]
    proc = subprocess.Popen(
        [sys.executable, "-m", "workflow.run", "--out", str(out), "--quiet", *args], cwd=ROOT, start_new_session=True
    )
    resume_file = out.with_name("killed.tmp") / "relax.resume"
    deadline = time.time() + 120
    while time.time() < deadline:  # wait until a few relaxation checkpoints are on disk
        if resume_file.exists() and int(resume_file.read_text().split()[0]) >= 8:
            break
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    assert not out.exists(), "a killed run must not look finished"
    record = run_simulation(out, RUN, quiet=True)
    assert record["resumed_after_checkpoint"] >= 8
    for name in ("dump.final.lammpstrj", "dump.relax.lammpstrj", "relax.dat", "status.txt"):
        assert (out / name).read_bytes() == (reference / name).read_bytes(), name


def test_truncation_drops_output_after_the_checkpoint(tmp_path):
    (tmp_path / "relax.dat").write_text("# step time K U K/U\n0 0 1 2 0.5\n10 1 1 2 0.5\n20 2 1 2 0.5\n")
    frame = "ITEM: TIMESTEP\n{}\nITEM: NUMBER OF ATOMS\n1\n"
    (tmp_path / "dump.relax.lammpstrj").write_text("".join(frame.format(s) for s in (0, 10, 20)))
    truncate_outputs(tmp_path, "relaxation", 10)
    assert (tmp_path / "relax.dat").read_text().splitlines()[-1].startswith("10 ")
    assert (tmp_path / "dump.relax.lammpstrj").read_text() == frame.format(0) + frame.format(10)


def _kill_when(out, args, ready):
    """Start a run of ``args`` into ``out``, kill -9 its process group once ``ready(work)``."""
    proc = subprocess.Popen(
        [sys.executable, "-m", "workflow.run", "--out", str(out), "--quiet", *args], cwd=ROOT, start_new_session=True
    )
    work = out.with_name(out.name + ".tmp")
    deadline = time.time() + 120
    while time.time() < deadline and not ready(work):
        time.sleep(0.02)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    assert not out.exists(), "a killed run must not look finished"


def _growth_checkpoint_past(step):
    """A predicate on a run's work folder: its growth checkpoint is at ``step`` or later."""

    def ready(work):
        try:
            return int((work / "grow.resume").read_text().split()[0]) >= step
        except (OSError, ValueError, IndexError):
            return False

    return ready


def test_killed_growth_resumes_from_its_checkpoint_bit_identically(tmp_path):
    run = RUN | {"tmax": 0.2, "grow_ckpt": 20000}
    reference = tmp_path / "reference"
    run_simulation(reference, run, quiet=True)

    out = tmp_path / "killed"
    _kill_when(out, [f"{k}={v}" for k, v in run.items()], _growth_checkpoint_past(40000))
    record = run_simulation(out, run, quiet=True)
    assert record["resumed_stage"] == "growth" and record["resumed_after_checkpoint"] >= 40000
    assert record["resumed_after_checkpoint"] % 20000 == 0
    for name in ("grow.dat", "dump.final.lammpstrj", "dump.relax.lammpstrj", "relax.dat", "status.txt"):
        assert (out / name).read_bytes() == (reference / name).read_bytes(), name
    assert not list(out.glob("grow.*.restart")), "checkpoints are removed once the run is done"


def test_killed_growth_starts_again_and_ends_identically(tmp_path):
    reference = tmp_path / "reference"
    run_simulation(reference, RUN | {"tmax": 0.2}, quiet=True)
    out = tmp_path / "killed"
    args = [f"{k}={v}" for k, v in (RUN | {"tmax": 0.2}).items()]
    proc = subprocess.Popen(
        [sys.executable, "-m", "workflow.run", "--out", str(out), "--quiet", *args], cwd=ROOT, start_new_session=True
    )
    grow = out.with_name("killed.tmp") / "grow.dat"
    deadline = time.time() + 120
    while time.time() < deadline and not (grow.exists() and len(grow.read_text().splitlines()) > 3):
        time.sleep(0.02)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    assert not out.exists()
    record = run_simulation(out, RUN | {"tmax": 0.2}, quiet=True)
    assert record["resumed_after_checkpoint"] is None  # growth is not resumed: run again
    assert (out / "dump.final.lammpstrj").read_bytes() == (reference / "dump.final.lammpstrj").read_bytes()


def test_killed_branched_growth_resumes_with_the_same_branches(tmp_path):
    run = RUN | {"grow_ckpt": 20000, "branch_phis": "0.6 0.7 0.8 0.87"}
    reference = tmp_path / "reference"
    run_simulation(reference, run, quiet=True)

    out = tmp_path / "killed"  # killed after a checkpoint between the branches 0.6 and 0.7
    _kill_when(out, [f"{k}={v}" for k, v in run.items()], _growth_checkpoint_past(100000))
    record = run_simulation(out, run, quiet=True)
    assert record["resumed_stage"] == "growth"
    for name in ("grow.dat", "branches.dat", "status.txt"):
        assert (out / name).read_bytes() == (reference / name).read_bytes(), name
    # the restarts hold the same state (positions, velocities, radii, masses to the last
    # bit, as a data file); their bytes differ in bookkeeping (internal fix records)
    for phi in ("0.6", "0.7", "0.8", "0.87"):
        texts = []
        for folder in (reference, out):
            # -r2data, with the plugin that the restart's pair style needs loaded first
            script = f"plugin load {ensure_built()}\nread_restart restart.phi-{phi}.bin\nwrite_data state-{phi}.data\n"
            subprocess.run(
                lammps_executable() + ["-log", "none", "-echo", "none"],
                cwd=folder,
                input=script,
                text=True,
                check=True,
                capture_output=True,
            )
            texts.append((folder / f"state-{phi}.data").read_text())
        assert texts[0] == texts[1], phi
