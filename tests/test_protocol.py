"""The growth protocol's parameters (T_START, GROW_DAMPING, T_EQUIL) in real LAMMPS runs.

Each one changes what it should and nothing else: a hot start is a Maxwell gas of the given
temperature with zero momentum; an elastic growth (GROW_DAMPING = 0) conserves the gas's
energy where a damped one dissipates it, and the relaxation after it has the paper's eta_n
again; an equilibration runs the gas at PHI0 before the growth, whose clock starts after it.
The literal protocol (the defaults) keeps the disks at rest.  Numbers are derived from the
definitions: K = (d/2)(N-1) T for LAMMPS' temperature with d (N-1) degrees of freedom.
"""

import json
import math
from pathlib import Path

import numpy as np
import pytest
from scipy import stats

from analysis.core.dumps import frame_data, open_dump
from builders import TINY_RUN
from workflow.run import run_simulation

pytestmark = pytest.mark.lammps

#: A dilute growth (phi = 0.5, far below jamming) that ends at once as unjammed; growth
#: frames dumped every 200 steps (the first at step 0, before any collision).
GAS = {**TINY_RUN, "N": 256, "phi": 0.5, "gr": 0.1, "tmax": 0.05, "grow_dump": 200, "seed": 11}
#: The hot start's temperature [m_u l_u^2/t_u^2].
T_HOT = 0.05


def frames(path):
    u = open_dump(path)
    return [frame_data(ts, path, types=u.atoms.types, trajectory=u.trajectory) for ts in u.trajectory]


def kinetic(f):
    return 0.5 * float(np.sum(f.mass[:, None] * f.vel**2))


def log_value(run_dir, prefix):
    """The words of the first log line starting with ``prefix``."""
    for line in (run_dir / "log.lammps").read_text().splitlines():
        if line.startswith(prefix):
            return line
    raise AssertionError(f"no line {prefix!r} in the log")


@pytest.fixture(scope="module")
def hot_gas(tmp_path_factory):
    out = tmp_path_factory.mktemp("hot") / "run"
    run_simulation(out, {**GAS, "T_start": T_HOT}, quiet=True)
    return out


def test_literal_protocol_starts_at_rest(tmp_path):
    run_simulation(tmp_path / "rest", GAS, quiet=True)
    first = frames(tmp_path / "rest" / "dump.grow.lammpstrj")[0]
    assert first.step == 0 and np.all(first.vel == 0.0)
    assert (
        "velocity all create"
        not in (tmp_path / "rest" / "in.lammps").read_text().split("# ============================== stages")[0]
    )


def test_hot_start_is_a_maxwell_gas_of_the_given_temperature(hot_gas):
    first = frames(hot_gas / "dump.grow.lammpstrj")[0]
    n, d = first.vel.shape
    assert first.step == 0 and d == 2
    # K = (d/2) (N - 1) T: LAMMPS' temperature has d (N - 1) degrees of freedom
    assert kinetic(first) == pytest.approx(0.5 * d * (n - 1) * T_HOT, rel=1e-10)
    # zero total momentum
    momentum = np.sum(first.mass[:, None] * first.vel, axis=0)
    assert np.abs(momentum).max() < 1e-12 * np.sum(first.mass * np.abs(first.vel).sum(axis=1))
    # each component sqrt(m/T) v is a standard normal (Maxwell), for both species
    reduced = (np.sqrt(first.mass / T_HOT)[:, None] * first.vel).ravel()
    assert stats.kstest(reduced, "norm").pvalue > 1e-3
    # and its excess kurtosis 0 (a uniform one: -1.2), within 4 of its standard errors
    # sqrt(24/n) = 0.22 for n = 512 (all but 6e-5 of the draws; the uniform's is 5.5 away)
    assert abs(stats.kurtosis(reduced)) < 4 * math.sqrt(24 / reduced.size)
    for species in (1, 2):
        # each species at T: the mean of m v^2 over its n disks' 2n components is T chi^2(2n)
        # / (2n), of relative error 1/sqrt(n) (0.09 for n = 128; seeds 1-20: up to 0.16);
        # within 5 of them
        sel = first.types == species
        assert np.mean(first.mass[sel, None] * first.vel[sel] ** 2) == pytest.approx(
            T_HOT, rel=5 / math.sqrt(sel.sum())
        )


def test_hot_start_velocities_follow_the_seed(hot_gas, tmp_path):
    run_simulation(tmp_path / "other", {**GAS, "T_start": T_HOT, "seed": GAS["seed"] + 1}, quiet=True)
    again = frames(tmp_path / "other" / "dump.grow.lammpstrj")[0]
    first = frames(hot_gas / "dump.grow.lammpstrj")[0]
    assert not np.allclose(again.vel, first.vel)
    # the recorded seed of the velocities is the insertion seed's
    assert f"seed {GAS['seed'] + 104729}" in log_value(hot_gas, "HOT START")


def _redrawn(first, seed):
    """The hot start's draw repeated in a LAMMPS of its own on the inserted disks of
    ``first`` (positions, radii, masses): velocities by id."""
    from builders import frame_into_lammps
    from tests.tools.lammps_session import open_lammps

    lmp = open_lammps()
    try:
        frame_into_lammps(lmp, first, velocities=False)
        lmp.command(f"velocity all create {T_HOT!r} {seed} dist gaussian mom yes rot no loop geom")
        order = np.argsort(lmp.numpy.extract_atom("id"))
        return np.array(lmp.numpy.extract_atom("v"))[order, :2]
    finally:
        lmp.close()


def test_the_hot_start_draws_its_velocities_with_the_insertion_seed(hot_gas):
    """The step-0 velocities are the draw of SEED + 104729 at the inserted positions (loop
    geom: a particle's velocity follows from the seed and its position), and another seed
    gives others at the same positions."""
    first = frames(hot_gas / "dump.grow.lammpstrj")[0]
    assert first.step == 0
    same = _redrawn(first, GAS["seed"] + 104729)
    assert same == pytest.approx(first.vel, rel=1e-12, abs=1e-14)
    other = _redrawn(first, GAS["seed"] + 104730)
    # independent draws: the correlation of the components is ~ 1/sqrt(2 N) = 0.04
    assert abs(np.corrcoef(other.ravel(), first.vel.ravel())[0, 1]) < 0.3


#: A hot gas at PHI0 = 0.4 equilibrated for 2 t_u (about one collision per disk at this
#: temperature, see E_RTOL) before a short growth.
EQUIL = {**GAS, "N": 128, "T_start": T_HOT, "t_equil": 2.0, "grow_dump": 0}


def _equilibrated_k(run_dir):
    return float(log_value(run_dir, "EQUILIBRATION").split("K = ")[1])


def _equilibrated_energy(run_dir):
    """(K, U) at the end of the equilibration, from the growth's first frame (its step 0):
    K = sum m v^2 / 2 and U = sum k_n delta^2 / 2 over every overlapping pair (minimum
    image), by hand; K is the one the log printed."""
    f = frames(run_dir / "dump.grow.lammpstrj")[0]
    kn = json.loads((run_dir / "run.json").read_text())["params"]["kn"]
    d = f.pos[:, None, :] - f.pos[None, :, :]
    d -= f.box * np.round(d / f.box)
    overlap = f.radius[:, None] + f.radius[None, :] - np.sqrt((d**2).sum(-1))
    delta = overlap[np.triu_indices(f.n, 1)]
    k, u = kinetic(f), 0.5 * kn * float(np.sum(delta[delta > 0] ** 2))
    assert f.step == 0 and k == pytest.approx(_equilibrated_k(run_dir), rel=1e-9)
    return k, u


#: The equilibration's energy balance, E = K + U against K0 (E0 = K0: no overlap at
#: insertion).  K alone is not conserved: the contacts of the moment hold part of it as U.
#: A 2D gas at phi0 = 0.4 and T = 0.05 collides ~0.6 times per disk and t_u (2 n sigma
#: sqrt(pi T / m) g(sigma), n = 0.35, g = 1.9): ~80 collisions in 2 t_u, each lasting
#: t_c = pi sqrt(m_red / k_n) = 3.5e-3 t_u, so a contact is open ~15 % of the time (3 of
#: seeds 1-20 end with one) and then holds up to its impact energy, ~T = 0.8 % of K0 = 127 T
#: (K alone: -0.7 % at seed 3).  E is conserved up to velocity Verlet's error, at most
#: ~(omega dt)^2 T = (pi/50)^2 T = 4e-3 T per collision, of random sign: sqrt(80) 4e-3 T =
#: 3e-4 K0 (measured for seeds 1-20: rms 6e-5 K0, largest 1.5e-4 K0).  The tolerance:
E_RTOL = 1e-3


def test_elastic_equilibration_conserves_the_gas_energy_and_damping_dissipates_it(tmp_path):
    k0 = 0.5 * 2 * (EQUIL["N"] - 1) * T_HOT
    base = {**EQUIL, "grow_dump": 10**8}  # the growth's first frame: the equilibrated gas
    energy = {}
    for name, damping in (("elastic", 0.0), ("damped", 1.0), ("strong", 10.0)):
        run_simulation(tmp_path / name, {**base, "grow_damping": damping}, quiet=True)
        energy[name] = sum(_equilibrated_energy(tmp_path / name))
    # elastic contacts: E = K + U conserved (see E_RTOL)
    assert energy["elastic"] == pytest.approx(k0, rel=E_RTOL)
    # eta_n = 1 (e_n ~ 0.99): each of the ~80 collisions loses ~ 1 - e_n^2 ~ 2 % of its
    # normal energy ~T: 1.6 T = 1.3 % of K0 (measured 1.1 ... 1.7 %, seeds 1-20), its number
    # known to sqrt(80) ~ 11 % (0.14 % of K0): beyond 5 E_RTOL = 0.5 % by 5 of those
    assert energy["damped"] < (1 - 5 * E_RTOL) * k0
    # ten times the damping dissipates more
    assert energy["strong"] < energy["damped"]


def test_equilibration_delays_the_growth_but_not_its_law(tmp_path):
    run_simulation(tmp_path / "none", {**EQUIL, "t_equil": 0.0, "grow_damping": 0.0}, quiet=True)
    run_simulation(tmp_path / "equil", {**EQUIL, "grow_damping": 0.0}, quiet=True)
    none, equil = (json.loads((tmp_path / n / "run.json").read_text())["status"] for n in ("none", "equil"))
    # the growth's clock starts after the equilibration: the same growth time and steps
    assert equil["t_grow"] == none["t_grow"] and equil["n_grow"] == none["n_grow"]
    steps = int(log_value(tmp_path / "equil", "EQUILIBRATION").split(": ")[1].split()[0])
    assert steps == round(EQUIL["t_equil"] / equil["dt"])
    # and the packing grown differs (the gas moved before growing)
    a = frames(tmp_path / "none" / "dump.final.lammpstrj")[-1]
    b = frames(tmp_path / "equil" / "dump.final.lammpstrj")[-1]
    assert not np.allclose(a.pos, b.pos)


#: A hot, elastic growth into a jammed packing (phi = 0.88), then the relaxation.
HOT_JAM = {
    **TINY_RUN,
    "grow_dump": 0,
    "T_start": T_HOT,
    "grow_damping": 0.0,
    "tmax": 10.0,
    "gr": 0.02,
    "adapt_every": 10,
}


def test_the_relaxation_after_an_elastic_growth_has_the_papers_damping(tmp_path):
    run_simulation(tmp_path / "run", HOT_JAM, quiet=True)
    series = np.loadtxt(tmp_path / "run" / "relax.dat")
    t, k, u = series[:, 1], series[:, 2], series[:, 3]
    assert u[-1] > 0  # a jammed packing
    # with eta_n = 1 the kinetic energy decays as exp(-t/t_damp), t_damp of order m/eta_n
    # = 1 t_u: after 10 t_u far below its value at t0 (elastic, it would stay ~ K(0))
    assert t[-1] >= 9.9 and k[-1] < 1e-3 * k[0]
    growth_law = log_value(tmp_path / "run", "DERIVED eta_n(growth)")
    assert growth_law.startswith("DERIVED eta_n(growth)=0 ")


def test_elastic_growth_ends_hotter_than_a_damped_one(tmp_path):
    base = {**HOT_JAM, "tmax": 0.02}
    run_simulation(tmp_path / "elastic", base, quiet=True)
    run_simulation(tmp_path / "damped", {**base, "grow_damping": 1.0}, quiet=True)
    k_end = {n: np.loadtxt(tmp_path / n / "relax.dat")[0, 2] for n in ("elastic", "damped")}
    assert k_end["elastic"] > 3 * k_end["damped"]


def test_growth_damping_is_in_units_of_the_relaxation_eta(tmp_path):
    # ETAN = 3, GROW_DAMPING = 0.5: eta_n(growth) = 1.5 [m_u/t_u], and the relaxation's 3
    run_simulation(tmp_path / "run", {**GAS, "etan": 3.0, "grow_damping": 0.5, "grow_dump": 0}, quiet=True)
    derived = log_value(tmp_path / "run", "DERIVED eta_n(growth)")
    assert float(derived.split("=")[1].split()[0]) == pytest.approx(1.5, rel=1e-12)
    rendered = (tmp_path / "run" / "in.lammps").read_text()
    assert 'variable        pair_growth string "pair_style disk/hooke ${kn} $(v_etan_grow:%.17g)"' in rendered


STORED = Path(__file__).resolve().parent / "data" / "literal-protocol"


def test_literal_protocol_reproduces_the_stored_run(tiny_run):
    """The defaults are the literal protocol of the template before the protocol parameters:
    the same checkpoints, energies and final state (to 1e-12; byte-identical on the machine
    that stored them)."""
    stored = json.loads((STORED / "params.json").read_text())
    ours = json.loads((tiny_run / "params.json").read_text())
    assert {k: v for k, v in ours.items() if k in stored and k != "plugin"} == {
        k: v for k, v in stored.items() if k != "plugin"
    }
    assert ours["T_start"] == 0.0 and ours["grow_damping"] == 1.0 and ours["t_equil"] == 0.0
    a, b = np.loadtxt(STORED / "relax.dat"), np.loadtxt(tiny_run / "relax.dat")
    assert a.shape == b.shape and np.allclose(a, b, rtol=1e-12, atol=0)
    old, new = (frames(d / "dump.final.lammpstrj")[-1] for d in (STORED, tiny_run))
    assert np.allclose(old.pos, new.pos, rtol=1e-12, atol=1e-13)
    assert np.allclose(old.vel, new.vel, rtol=1e-10, atol=1e-16)
    status = dict(line.split() for line in (STORED / "status.txt").read_text().splitlines())
    assert status["stop_reason"] == json.loads((tiny_run / "run.json").read_text())["status"]["stop_reason"]
