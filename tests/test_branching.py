"""Restart branching: one growth writes a restart at every target phi; each relaxation starts
from one of them, rescaled to the paper's units (sigma_L = 1, m_L = 1 at the end of growth)."""

import json

import numpy as np
import pytest

from analysis.core.dumps import frame_data, open_dump
from analysis.run.run_analysis import analyse_run
from analysis.core.params import ParameterError, validate
from workflow.run import run_simulation

pytestmark = pytest.mark.lammps

GROWTH = {
    "rho": 1.4,
    "N": 64,
    "seed": 5,
    "phi0": 0.40,
    "gr": 0.05,
    "phi": 0.88,
    "branch_phis": "0.850 0.87 0.88",
}  # restarts are named after the texts as given


@pytest.fixture(scope="module")
def growth(tmp_path_factory):
    out = tmp_path_factory.mktemp("branch") / "growth"
    run_simulation(out, GROWTH, quiet=True)
    return out


def test_growth_writes_a_restart_at_every_branch(growth):
    rows = np.loadtxt(growth / "branches.dat", ndmin=2)
    assert rows[:, 2] == pytest.approx([0.85, 0.87, 0.88])
    assert rows[:, 3] == pytest.approx([0.85, 0.87, 0.88], abs=1e-13)  # phi exactly there
    for phi in ("0.850", "0.87", "0.88"):
        assert (growth / f"restart.phi-{phi}.bin").stat().st_size > 1000
    run = json.loads((growth / "run.json").read_text())
    assert run["status"]["stop_reason"] == "growth_only"
    assert not (growth / "dump.final.lammpstrj").exists()


def test_a_branch_relaxes_in_the_paper_units(growth, tmp_path):
    out = tmp_path / "branch"
    run = run_simulation(
        out,
        {**GROWTH, "branch_phis": 0, "phi": 0.87, "tmax": 1.0, "restart_in": str(growth / "restart.phi-0.87.bin")},
        quiet=True,
    )
    assert run["atom_steps"] == run["status"]["steps_relax"] * 64  # no growth of its own
    result = analyse_run(out)
    assert result["checks"]["m_L"] == pytest.approx(1.0, rel=1e-12)
    assert result["checks"]["sigma_L"] == pytest.approx(1.0, rel=1e-12)
    assert result["static"]["phi"] == pytest.approx(0.87, rel=1e-12)
    assert result["checks"]["mass_over_disc_mass_max_deviation"] < 1e-12
    u = open_dump(out / "dump.final.lammpstrj")
    f = frame_data(u.trajectory[-1], u.dump_path, types=u.atoms.types, trajectory=u.trajectory)
    assert f.mass[f.types == 2] == pytest.approx(1 / 1.4**2, rel=1e-12)
    assert result["static"]["n_contacts"] > 64  # a jammed network came through the rescaling


def test_branch_parameters_are_validated(tmp_path):
    with pytest.raises(ParameterError, match="must lie in"):
        validate({"phi": 0.86, "branch_phis": "0.85 0.87"})
    # a growth may end at its last branch below phi (a regrowth, in phi's units)
    assert validate({"phi": 0.88, "branch_phis": "0.85 0.87"})["branch_phis"]
    with pytest.raises(ParameterError, match="ascending"):
        validate({"phi": 0.88, "branch_phis": "0.87 0.85 0.88"})
    with pytest.raises(ParameterError, match="no such restart file"):
        validate({"restart_in": str(tmp_path / "missing.bin")})


@pytest.mark.slow
def test_branched_and_unbranched_packings_have_the_same_statistics(tmp_path):
    """Six packings each way at phi = 0.88: branched from a growth to 0.90 (rescaled) and
    grown to 0.88 directly.  They are different packings, so the means are compared within
    their standard errors (3 sigma)."""
    base = {"rho": 1.4, "N": 128, "phi0": 0.40, "gr": 0.05, "tmax": 20.0}
    values = {"direct": [], "branched": []}
    for seed in range(1, 7):
        direct = tmp_path / f"direct-{seed}"
        run_simulation(direct, base | {"seed": seed, "phi": 0.88}, quiet=True)
        growth = tmp_path / f"growth-{seed}"
        run_simulation(growth, base | {"seed": seed, "phi": 0.90, "branch_phis": "0.88 0.90"}, quiet=True)
        branch = tmp_path / f"branch-{seed}"
        run_simulation(
            branch, base | {"seed": seed, "phi": 0.88, "restart_in": str(growth / "restart.phi-0.88.bin")}, quiet=True
        )
        for name, folder in (("direct", direct), ("branched", branch)):
            values[name].append(analyse_run(folder)["static"])
    for q in ("mean_overlap", "z", "pressure"):
        a = np.array([s[q] for s in values["direct"]])
        b = np.array([s[q] for s in values["branched"]])
        err = np.hypot(a.std(ddof=1), b.std(ddof=1)) / np.sqrt(len(a))
        assert abs(a.mean() - b.mean()) < 3 * err, (q, a.mean(), b.mean(), err)
        assert err < 0.2 * abs(a.mean())  # the comparison has teeth: errors of a few per cent


def test_a_branch_starts_with_the_growths_kinetic_energy(growth, tmp_path):
    """The rescale to the paper's units leaves K unchanged in 2D: at the branch step sigma_L =
    s (growth units), lengths scale by 1/s, masses (disc, ~ sigma^2) by 1/s^2, the time unit
    m_L/eta_n by s^2, so velocities by s^2/s = s and K = sum m v^2/2 by (1/s^2) s^2 = 1."""
    out = tmp_path / "branch"
    run_simulation(
        out,
        {**GROWTH, "branch_phis": 0, "phi": 0.85, "tmax": 0.02, "restart_in": str(growth / "restart.phi-0.850.bin")},
        quiet=True,
    )
    step = int(np.loadtxt(growth / "branches.dat", ndmin=2)[0, 0])
    grow = np.loadtxt(growth / "grow.dat", ndmin=2)
    k_growth = grow[grow[:, 0] == step, 3]
    assert len(k_growth) == 1 and k_growth[0] > 0
    s = (0.85 / 0.88) ** 0.5
    k_branch = np.loadtxt(out / "relax.dat", ndmin=2)[0, 2]
    assert k_branch == pytest.approx(k_growth[0], rel=2e-6)  # grow.dat keeps 7 digits
    assert abs(k_branch / k_growth[0] - 1) < 0.1 * abs(1 / s**2 - 1)  # not K/s^2
