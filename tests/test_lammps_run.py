"""A tiny grown-and-relaxed packing, checked against LAMMPS' own computes on the same frame."""

import json

import numpy as np
import pytest

from analysis.run.contacts import contact_forces, contact_statistics, find_contacts
from analysis.core.dumps import frame_data, open_dump
from builders import TINY_RUN, frame_into_lammps
from tests.tools.contact_law import contact_law_commands
from tests.tools.lammps_session import open_lammps
from workflow.run import RunError, run_simulation

pytestmark = pytest.mark.lammps


def last_frame(path):
    u = open_dump(path)
    return frame_data(u.trajectory[-1], path, types=u.atoms.types, trajectory=u.trajectory)


def test_growth_ends_exactly_at_target_with_disc_masses(tiny_run, tiny_result):
    f = last_frame(tiny_run / "dump.final.lammpstrj")
    assert f.phi == pytest.approx(TINY_RUN["phi"], rel=1e-13)
    large, small = f.types == 1, f.types == 2
    assert large.sum() == small.sum() == TINY_RUN["N"] // 2
    assert f.radius[large] == pytest.approx(0.5, rel=1e-14)  # sigma_L = 1
    assert f.radius[small] == pytest.approx(0.5 / TINY_RUN["rho"], rel=1e-14)
    assert f.mass[large] == pytest.approx(1.0, rel=1e-12)  # m_L = 1
    assert f.mass[small] == pytest.approx(1.0 / TINY_RUN["rho"] ** 2, rel=1e-12)  # m ~ sigma^2
    assert tiny_result["checks"]["mass_over_disc_mass_max_deviation"] < 1e-12


def test_contact_numbers_equal_lammps_compute_contact_atom(tiny_run):
    f = last_frame(tiny_run / "dump.final.lammpstrj")
    c = find_contacts(f.pos, f.radius, f.box)
    ours = np.bincount(c.i, minlength=f.n) + np.bincount(c.j, minlength=f.n)
    assert len(c) > f.n  # a jammed network, not a trivial one
    assert np.array_equal(ours, f.contacts)


def test_pressure_equals_lammps_virial_with_velocities_zeroed(tiny_run):
    f = last_frame(tiny_run / "dump.final.lammpstrj")
    kn, etan = TINY_RUN.get("kn", 4e5), TINY_RUN.get("etan", 1.0)
    lmp = open_lammps()
    try:
        frame_into_lammps(lmp, f, velocities=False)
        for cmd in [
            *contact_law_commands(kn, etan),
            "neighbor 0.1 bin",
            "velocity all set 0.0 0.0 0.0",
            "compute pv all pressure NULL virial",
            "thermo_style custom step c_pv",
            "run 0",
        ]:
            lmp.command(cmd)
        p_lammps = lmp.extract_compute("pv", 0, 0)
    finally:
        lmp.close()
    still = contact_statistics(f.__class__(**{**f.__dict__, "vel": np.zeros_like(f.vel)}), kn, etan)
    assert p_lammps > 0
    assert still["pressure_all"] == pytest.approx(2.0 * p_lammps, rel=1e-6)


def test_elastic_energy_equals_lammps_at_every_checkpoint(tiny_result, tiny_run):
    assert tiny_result["checks"]["U_vs_lammps_max_relative_deviation"] < 1e-10
    series = np.loadtxt(tiny_run / "relax.dat", ndmin=2)
    assert series[:, 2] == pytest.approx(tiny_result["relaxation"]["K"], rel=1e-10)


def test_no_contact_is_missed_during_growth(tiny_run):
    """LAMMPS' force on every disk, in growth frames with many contacts, equals the force of
    all contacts found from the positions: a contact missing from LAMMPS' neighbor list
    would leave its force out."""
    run = json.loads((tiny_run / "run.json").read_text())
    dt, kn, etan = run["status"]["dt"], run["params"]["kn"], run["params"]["etan"]
    u = open_dump(tiny_run / "dump.grow.lammpstrj")
    checked, most = 0, 0
    for ts in u.trajectory:
        f = frame_data(ts, u.dump_path, trajectory=u.trajectory)
        c = find_contacts(f.pos, f.radius, f.box)
        if len(c) < f.n:
            continue
        # the pair force of step n uses the velocities after the first half kick
        v_used = f.vel - 0.5 * dt * f.force / f.mass[:, None]
        force, _ = contact_forces(c, v_used, kn, etan)
        fvec = force[:, None] * c.dvec / c.dist[:, None]
        net = np.zeros_like(f.pos)
        np.add.at(net, c.i, fvec)
        np.add.at(net, c.j, -fvec)
        scale = np.abs(f.force).max()
        assert np.abs(net - f.force).max() < 1e-9 * scale, f"frame {ts.frame}"
        # the check is sensitive: leaving out the weakest contact breaks it
        weakest = np.argmin(np.abs(force))
        net_missing = net.copy()
        np.add.at(net_missing, c.i[weakest], -fvec[weakest])
        assert np.abs(net_missing - f.force).max() > 1e3 * 1e-9 * scale or abs(force[weakest]) < 1e-6 * scale
        checked += 1
        most = max(most, len(c))
    assert checked >= 3 and most >= 1.5 * TINY_RUN["N"]


def test_insertion_failure_is_a_hard_error(tmp_path):
    with pytest.raises(RunError, match=r"insertion failed: only \d+ of N = 400 disks fit"):
        run_simulation(tmp_path / "run", {"N": 400, "phi0": 0.45, "maxtry": 1, "phi": 0.85}, quiet=True)
    assert not (tmp_path / "run").exists()  # a failed run never looks finished


def test_same_seed_is_bit_identical_and_another_seed_is_not(tmp_path, tiny_run):
    again = tmp_path / "again"
    run_simulation(again, TINY_RUN, quiet=True)
    assert (again / "dump.final.lammpstrj").read_bytes() == (tiny_run / "dump.final.lammpstrj").read_bytes()
    other = tmp_path / "other"
    run_simulation(other, TINY_RUN | {"seed": TINY_RUN["seed"] + 1}, quiet=True)
    a, b = last_frame(tiny_run / "dump.final.lammpstrj"), last_frame(other / "dump.final.lammpstrj")
    assert np.abs(a.pos - b.pos).max() > 0.1


def test_a_failed_run_is_recorded_and_listed(tmp_path):
    from analysis.reports.size_ratio import load_results
    from analysis.run.run_analysis import analyse_run
    from workflow.run import main as run_main

    out = tmp_path / "rho-1.4" / "phi-0.85" / "seed-1"
    args = ["--out", str(out), "--quiet", "--keep-going", "N=400", "phi0=0.45", "maxtry=1", "phi=0.85"]
    assert run_main(args) == 0  # the campaign goes on
    run = json.loads((out / "run.json").read_text())
    assert run["failed"] and "insertion failed" in run["reason"] and run["log_tail"]
    result = analyse_run(out)
    assert result["failed"] and result["stop_reason"] == "failed"
    results, failed = load_results([out / "result.json"])
    assert results == [] and len(failed) == 1


def test_failed_runs_appear_in_the_report(tmp_path, tiny_run):
    from analysis.reports.size_ratio import load_results, write_report
    from analysis.core.record import write_result

    write_result(
        tmp_path,
        {
            "params": {"rho": 1.4, "phi": 0.83, "N": 64, "seed": 9},
            "failed": True,
            "stop_reason": "failed",
            "reason": "ERROR: Lost atoms",
            "provenance": {},
        },
    )
    failed = tmp_path / "result.json"
    results, bad = load_results([tiny_run / "result.json", failed])
    report = write_report(tmp_path / "report", 1.4, results, "test", bad)
    text = report.read_text()
    assert "Failed runs (1)" in text and "ERROR: Lost atoms" in text


def test_a_disk_off_the_plane_stops_the_run(tmp_path):
    """Without fix enforce2d the template guards z = 0 itself: a branch with one disk lifted
    to z = 0.01 must stop at its first checkpoint with an error, not relax as if 2D."""
    import subprocess

    from workflow.plugin import ensure_built
    from workflow.run import lammps_executable

    run_simulation(tmp_path / "growth", {**TINY_RUN, "grow_dump": 0, "branch_phis": [0.88]}, quiet=True)
    lifted = tmp_path / "lifted.bin"
    script = (
        f"plugin load {ensure_built()}\nread_restart {tmp_path / 'growth' / 'restart.phi-0.88.bin'}\n"
        f"set atom 1 z 0.01\nwrite_restart {lifted}\n"
    )
    subprocess.run(
        lammps_executable() + ["-log", "none", "-echo", "none"],
        input=script,
        text=True,
        check=True,
        capture_output=True,
    )
    try:
        run_simulation(tmp_path / "relax", {**TINY_RUN, "grow_dump": 0, "restart_in": str(lifted)}, quiet=True)
        stopped = None
    except RunError as exc:
        stopped = str(exc)
    assert stopped is not None and "left the plane z = 0" in stopped
    assert not (tmp_path / "relax").exists()
