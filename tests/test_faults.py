"""Faulty outputs are refused with messages naming the file and the frame."""

import pytest

from analysis.run.contacts import ContactStatistics
from analysis.core.dumps import DumpError, frame_data, open_dump
from analysis.run.relaxation import EnergyRelaxation
from workflow.run import RunError, check_relaxation_energy


def test_energy_growth_during_relaxation_is_a_blow_up(tmp_path):
    series = tmp_path / "relax.dat"
    series.write_text("# step time K U K/U\n0 0 1.0 10.0 0.1\n100 0.1 0.5 10.0 0.05\n200 0.2 5.0 10.0 0.5\n")
    with pytest.raises(RunError, match=r"K \+ U grew .*step 200"):
        check_relaxation_energy(series, tmp_path)
    series.write_text("# step time K U K/U\n0 0 1.0 10.0 0.1\n100 0.1 nan 10.0 nan\n")
    with pytest.raises(RunError, match="NaN or blow-up"):
        check_relaxation_energy(series, tmp_path)
    series.write_text("# step time K U K/U\n0 0 1.0 10.0 0.1\n100 0.1 0.9 10.0 0.09\n")
    check_relaxation_energy(series, tmp_path)  # dissipation only: fine


def test_truncated_dump_names_file_and_frame(tiny_run, tmp_path):
    text = (tiny_run / "dump.relax.lammpstrj").read_text()
    cut = tmp_path / "dump.relax.lammpstrj"
    cut.write_text(text[: int(len(text) * 0.6)])  # ends in the middle of a frame
    with pytest.raises(DumpError, match=r"dump.relax.lammpstrj: frame \d+"):
        EnergyRelaxation(open_dump(cut), 4e5, 5e-5).run()


def test_changed_atom_count_names_file_and_frame(tiny_run, tmp_path):
    frames = (tiny_run / "dump.relax.lammpstrj").read_text().split("ITEM: TIMESTEP\n")[1:3]
    lines = frames[1].splitlines()
    lines[2] = str(int(lines[2]) - 1)  # NUMBER OF ATOMS
    bad = tmp_path / "dump.lammpstrj"
    bad.write_text("ITEM: TIMESTEP\n" + frames[0] + "ITEM: TIMESTEP\n" + "\n".join(lines[:-1]) + "\n")
    with pytest.raises(DumpError, match=r"dump.lammpstrj: frame 1"):
        ContactStatistics(open_dump(bad), 4e5, 1.0).run()
    # a whole frame with another atom count, in the middle of a file
    lines3 = frames[0].splitlines()
    lines3[2] = str(int(lines3[2]) - 1)
    middle = tmp_path / "middle.lammpstrj"
    middle.write_text(
        "ITEM: TIMESTEP\n" + frames[0] + "ITEM: TIMESTEP\n" + "\n".join(lines3[:-1]) + "\nITEM: TIMESTEP\n" + frames[1]
    )
    with pytest.raises(DumpError, match=r"middle.lammpstrj: frame"):
        ContactStatistics(open_dump(middle), 4e5, 1.0).run()


def test_missing_column_names_file_and_frame(tiny_run, tmp_path):
    text = (tiny_run / "dump.final.lammpstrj").read_text()
    header, *rows = text.split("ITEM: ATOMS ")[1].splitlines()
    columns = header.split()
    drop = columns.index("v_x64")
    kept = [" ".join(c for k, c in enumerate(r.split()) if k != drop) for r in rows]
    bad = tmp_path / "dump.final.lammpstrj"
    bad.write_text(
        text.split("ITEM: ATOMS ")[0]
        + "ITEM: ATOMS "
        + " ".join(c for k, c in enumerate(columns) if k != drop)
        + "\n"
        + "\n".join(kept)
        + "\n"
    )
    u = open_dump(bad)
    with pytest.raises(DumpError, match=r"dump.final.lammpstrj: frame 0 .*missing column.*v_x64"):
        frame_data(u.trajectory[0], u.dump_path)


def test_not_a_dump(tmp_path):
    bad = tmp_path / "x.lammpstrj"
    bad.write_text("hello\n")
    with pytest.raises(DumpError, match="not a LAMMPS text dump"):
        open_dump(bad)


@pytest.mark.lammps
def test_a_blow_up_found_after_lammps_is_recorded_as_failed(tmp_path, monkeypatch):
    """--keep-going: a run refused by the energy check becomes a failed run, not a crash."""
    import json

    from builders import TINY_RUN
    from workflow import run as runner

    def blow_up(series, work):
        raise RunError(f"run {work} failed: K + U grew from 1 to 2 (blow-up)")

    monkeypatch.setattr(runner, "check_relaxation_energy", blow_up)
    out = tmp_path / "run"
    args = [f"{k}={v}" for k, v in (TINY_RUN | {"grow_dump": 0}).items()]
    assert runner.main(["--out", str(out), "--quiet", "--keep-going", *args]) == 0
    record = json.loads((out / "run.json").read_text())
    assert record["failed"] and "K + U grew" in record["reason"]


@pytest.mark.lammps
def test_killed_analysis_leaves_no_result_and_runs_again_identically(tiny_run, tmp_path):
    import json
    import os
    import shutil
    import signal
    import subprocess
    import sys
    import time
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    reference = json.loads((tiny_run / "result.json").read_text())
    for delay in (0.3, 0.8, 1.5):  # kill -9 at several moments of the analysis
        run = tmp_path / f"run-{delay}"
        shutil.copytree(tiny_run, run)
        (run / "result.json").unlink()
        proc = subprocess.Popen(
            [sys.executable, "-m", "analysis.run.run_analysis", str(run)],
            cwd=root,
            start_new_session=True,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
        time.sleep(delay)
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
        if (run / "result.json").exists():  # finished before the kill: must be complete
            assert json.loads((run / "result.json").read_text())["static"]
        subprocess.run(
            [sys.executable, "-m", "analysis.run.run_analysis", str(run)], cwd=root, check=True, capture_output=True
        )
        again = json.loads((run / "result.json").read_text())
        for key in ("static", "g_plus", "relaxation", "checks", "contact_numbers"):
            assert again[key] == reference[key], key


@pytest.mark.lammps
def test_verbose_analysis_shows_progress_over_frames(tiny_run, tmp_path):
    import shutil
    import subprocess
    import sys
    from pathlib import Path

    run = tmp_path / "run"
    shutil.copytree(tiny_run, run)
    proc = subprocess.run(
        [sys.executable, "-m", "analysis.run.run_analysis", str(run), "--verbose"],
        cwd=Path(__file__).resolve().parents[1],
        capture_output=True,
        text=True,
        check=True,
    )
    n_frames = (run / "dump.relax.lammpstrj").read_text().count("ITEM: TIMESTEP")
    assert f"{n_frames}/{n_frames}" in proc.stderr  # the bar over the relaxation frames
