"""Tiny LAMMPS runs of the distributions beyond the paper's 50:50 mixture, and of 3D spheres.

Each run is grown and relaxed through workflow.run like the 2D runs of test_lammps_run.py, and
checked for what its distribution promises: every diameter keeps its ratio to the others
through growth, the mean (or sigma_L) is 1 after growth, masses at fixed density, the target
fraction exactly, the time step of the smallest pair, and the analysis in d dimensions
against LAMMPS' own contact count.
"""

import json

import numpy as np
import pytest

from analysis.run.contacts import contact_statistics, find_contacts
from analysis.core.dumps import frame_data, open_dump
from analysis.run.run_analysis import analyse_run
from builders import TINY_RUN
from analysis.core import sizes
from analysis.core.params import time_step, validate
from workflow.run import run_simulation

pytestmark = pytest.mark.lammps

SHORT = {k: v for k, v in TINY_RUN.items() if k != "grow_dump"} | {"tmax": 0.3}


def last_frame(path):
    u = open_dump(path)
    return frame_data(u.trajectory[-1], path, types=u.atoms.types, trajectory=u.trajectory)


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """name -> (run folder, parameters) of the runs below, each run once when first asked."""
    cache, root = {}, tmp_path_factory.mktemp("beyond")
    settings = {
        # diameters updated every 10 steps: chunks end between updates (the quick preset's)
        "lognormal": SHORT | {"dist": "lognormal", "R_poly": 0.3, "phi": 0.86, "adapt_every": 10},
        "uniform": SHORT | {"dist": "uniform", "phi": 0.86},  # R of rho = 1.4
        "mono": SHORT | {"dist": "mono", "phi": 0.88},
        "quarter": SHORT | {"x_large": 0.25},
        "bidisperse_mean": SHORT | {"unit_length": "mean", "rho": 2.0, "adapt_every": 10},
        "spheres": SHORT | {"dim": 3, "phi0": 0.30, "phi": 0.68, "N": 128},
    }

    def get(name):
        if name not in cache:
            out = root / name
            run_simulation(out, settings[name], quiet=True)
            analyse_run(out)
            cache[name] = (out, validate(settings[name]))
        return cache[name]

    return get


@pytest.mark.parametrize("name", ["lognormal", "uniform"])
def test_continuous_growth_keeps_every_ratio_and_ends_at_mean_one(runs, name):
    out, p = runs(name)
    f = last_frame(out / "dump.final.lammpstrj")
    inserted = sizes.read_data(out / "insert.data")
    d = 2 * f.radius  # by atom id, as the data file
    assert len(d) == p["N"]
    assert d.mean() == pytest.approx(1.0, abs=1e-12)
    assert f.phi == pytest.approx(p["phi"], rel=1e-12)
    ratio = d / inserted.diameter  # fix adapt scale yes: one factor for every particle
    assert np.ptp(ratio) / ratio.mean() < 1e-11
    assert ratio.mean() == pytest.approx((p["phi"] / p["phi0"]) ** 0.5, rel=1e-12)
    assert f.mass == pytest.approx(d**2, rel=1e-11)  # disc masses, m(sigma = 1) = 1
    assert np.sort(d)[::-1] == pytest.approx(sizes.diameters(p["dist"], p["N"], rho=p["rho"], R=p["R_poly"]), rel=1e-11)
    result = json.loads((out / "result.json").read_text())
    assert result["sizes"]["R"] == pytest.approx(sizes.relative_std(d), rel=1e-12)
    assert result["sizes"]["R_asked"] == pytest.approx(sizes.dispersity(p["dist"], p["rho"], p["R_poly"]))
    assert result["checks"]["mass_over_disc_mass_max_deviation"] < 1e-10
    status = json.loads((out / "run.json").read_text())["status"]
    assert status["dt"] == pytest.approx(time_step(p), rel=1e-12)  # the smallest pair's
    c = find_contacts(f.pos, f.radius, f.box)
    ours = np.bincount(c.i, minlength=f.n) + np.bincount(c.j, minlength=f.n)
    assert len(c) > f.n and np.array_equal(ours, f.contacts)  # LAMMPS' contact/atom
    assert result["checks"]["U_vs_lammps_max_relative_deviation"] < 1e-9


def test_monodisperse_run_is_flagged_by_its_order(runs):
    out, p = runs("mono")
    f = last_frame(out / "dump.final.lammpstrj")
    assert f.radius == pytest.approx(0.5, rel=1e-14)
    assert f.mass == pytest.approx(1.0, rel=1e-12)
    result = json.loads((out / "result.json").read_text())
    assert result["sizes"]["R"] == 0.0
    order = result["order"]
    assert 0 <= order["psi6_global"] <= order["psi6_local"] <= 1
    assert isinstance(order["crystallised"], bool)


def test_bidisperse_number_fraction(runs):
    out, p = runs("quarter")
    # the paper's units (UNITS = auto): inserted by the template, no data file
    assert not (out / "insert.data").exists() and not (runs("mono")[0] / "insert.data").exists()
    f = last_frame(out / "dump.final.lammpstrj")
    assert (f.types == 1).sum() == 16 and (f.types == 2).sum() == 48
    assert f.radius[f.types == 1] == pytest.approx(0.5, rel=1e-14)
    assert f.radius[f.types == 2] == pytest.approx(0.5 / p["rho"], rel=1e-14)
    assert f.phi == pytest.approx(p["phi"], rel=1e-13)


def test_bidisperse_in_mean_units(runs):
    """UNITS = mean: a 50:50 mixture at rho = 2 with mean diameter 1 (4/3 and 2/3), inserted
    by the workflow with its two types, m = 1 for the mean particle, dt of the small pair."""
    out, p = runs("bidisperse_mean")
    f = last_frame(out / "dump.final.lammpstrj")
    large = f.types == 1
    assert large.sum() == (~large).sum() == p["N"] // 2
    assert 2 * f.radius[large] == pytest.approx(4.0 / 3.0, rel=1e-12)
    assert 2 * f.radius[~large] == pytest.approx(2.0 / 3.0, rel=1e-12)
    assert (2 * f.radius).mean() == pytest.approx(1.0, abs=1e-12)
    assert f.mass == pytest.approx((2 * f.radius) ** 2, rel=1e-11)  # m(<sigma> = 1) = 1
    assert f.phi == pytest.approx(p["phi"], rel=1e-12)
    inserted = sizes.read_data(out / "insert.data")
    assert sizes.read_types(out / "insert.data") == list(f.types)  # by atom id
    assert inserted.min_gap() >= 0.0  # no pair overlaps at insertion
    status = json.loads((out / "run.json").read_text())["status"]
    assert status["dt"] == pytest.approx(time_step(p), rel=1e-12)
    result = json.loads((out / "result.json").read_text())
    assert result["sizes"]["R"] == pytest.approx(1.0 / 3.0, rel=1e-12)
    assert result["sizes"]["units"] == "mean"
    assert result["checks"]["U_vs_lammps_max_relative_deviation"] < 1e-9


def test_spheres_in_3d(runs):
    out, p = runs("spheres")
    f = last_frame(out / "dump.final.lammpstrj")
    assert f.dim == 3 and np.ptp(f.box) == 0
    assert f.phi == pytest.approx(p["phi"], rel=1e-12)  # volume fraction
    large = f.types == 1
    assert f.radius[large] == pytest.approx(0.5, rel=1e-14)
    assert f.mass[large] == pytest.approx(1.0, rel=1e-12)  # m_L = 1
    assert f.mass[~large] == pytest.approx(p["rho"] ** -3, rel=1e-12)  # sphere masses
    assert np.ptp(f.pos[:, 2]) > 0.5 * f.box[2]  # the particles fill the cube
    c = find_contacts(f.pos, f.radius, f.box)
    ours = np.bincount(c.i, minlength=f.n) + np.bincount(c.j, minlength=f.n)
    assert np.array_equal(ours, f.contacts)
    stats = contact_statistics(f, p["kn"], p["etan"])
    assert stats["z_iso"] == 6 and stats["min_contacts"] == 4
    assert stats["z"] > 6  # a jammed 3D packing well above phi_J ~ 0.64
    result = json.loads((out / "result.json").read_text())
    assert result["order"] is None  # psi_6 is a 2D order parameter
    assert result["checks"]["mass_over_disc_mass_max_deviation"] < 1e-12
    status = json.loads((out / "run.json").read_text())["status"]
    assert status["dt"] == pytest.approx(time_step(p), rel=1e-12)


@pytest.mark.parametrize(
    "extra",
    [{"dist": "lognormal", "R_poly": 0.3}, {"unit_length": "mean", "rho": 2.0}, {"dim": 3, "phi0": 0.30, "N": 128}],
    ids=["lognormal", "bidisperse_mean", "spheres"],
)
def test_branch_of_a_continuous_or_3d_growth_is_rescaled_to_the_units(tmp_path, extra):
    """A growth with branch_phis, then one branch relaxed: the branch comes back with mean
    diameter (sigma_L) 1 and exactly the branch's fraction."""
    hi, lo = (0.86, 0.84) if extra.get("dim", 2) == 2 else (0.68, 0.66)
    # many short growth segments, diameters updated every 7 steps (chunks end between updates)
    grid = [f"{lo - 0.002 + 0.0005 * k:.4f}" for k in range(4)] + [str(lo), str(hi)]
    growth = SHORT | extra | {"phi": hi, "branch_phis": grid, "adapt_every": 7}
    run_simulation(tmp_path / "growth", growth, quiet=True)
    branch = SHORT | extra | {"phi": lo, "restart_in": str(tmp_path / "growth" / f"restart.phi-{lo}.bin")}
    run_simulation(tmp_path / "branch", branch, quiet=True)
    f = last_frame(tmp_path / "branch" / "dump.final.lammpstrj")
    d = 2 * f.radius
    if extra.get("dist") == "lognormal" or extra.get("unit_length") == "mean":
        assert d.mean() == pytest.approx(1.0, abs=1e-12)
    else:
        assert d.max() == pytest.approx(1.0, rel=1e-14)
    assert f.phi == pytest.approx(lo, rel=1e-11)
    assert f.mass == pytest.approx(d**f.dim, rel=1e-11)
