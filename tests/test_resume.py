"""An interrupted relaxation (kill -9) resumes from its last checkpoint and ends with the very
same result as an uninterrupted run."""
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from workflow.run import run_simulation, truncate_relaxation

pytestmark = pytest.mark.lammps
ROOT = Path(__file__).resolve().parents[1]
RUN = {"rho": 1.4, "phi": 0.87, "N": 64, "seed": 11, "phi0": 0.40, "gr": 0.05, "tmax": 4.0,
       "t_first": 0.01, "ppd": 6}


def test_killed_relaxation_resumes_bit_identically(tmp_path):
    reference = tmp_path / "reference"
    run_simulation(reference, RUN, quiet=True)

    out = tmp_path / "killed"
    args = [f"{k}={v}" for k, v in RUN.items()]
    proc = subprocess.Popen([sys.executable, "-m", "workflow.run", "--out", str(out), "--quiet",
                             *args], cwd=ROOT, start_new_session=True)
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
    truncate_relaxation(tmp_path, 10)
    assert (tmp_path / "relax.dat").read_text().splitlines()[-1].startswith("10 ")
    assert (tmp_path / "dump.relax.lammpstrj").read_text() == frame.format(0) + frame.format(10)


def test_killed_growth_starts_again_and_ends_identically(tmp_path):
    reference = tmp_path / "reference"
    run_simulation(reference, RUN | {"tmax": 0.2}, quiet=True)
    out = tmp_path / "killed"
    args = [f"{k}={v}" for k, v in (RUN | {"tmax": 0.2}).items()]
    proc = subprocess.Popen([sys.executable, "-m", "workflow.run", "--out", str(out), "--quiet",
                             *args], cwd=ROOT, start_new_session=True)
    grow = out.with_name("killed.tmp") / "grow.dat"
    deadline = time.time() + 120
    while time.time() < deadline and not (grow.exists() and len(grow.read_text().splitlines()) > 3):
        time.sleep(0.02)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    assert not out.exists()
    record = run_simulation(out, RUN | {"tmax": 0.2}, quiet=True)
    assert record["resumed_after_checkpoint"] is None  # growth is not resumed: run again
    assert (out / "dump.final.lammpstrj").read_bytes() == \
        (reference / "dump.final.lammpstrj").read_bytes()
