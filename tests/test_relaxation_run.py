"""The relaxation observables of real (tiny) LAMMPS runs against LAMMPS' own series.

chi(t) = (K/U)(t) / (K/U)(0) (Eq. 10) is normalised by the first checkpoint, t = 0; the stop
rule K/U < KU_STOP ends a run at the first checkpoint below it; checkpoints are log-spaced,
PPD per decade from T_FIRST.
"""

import json
import math

import numpy as np
import pytest

from analysis.run.verdict import U_PLATEAU_RTOL, plateau_evidence
from builders import TINY_RUN
from workflow.run import run_simulation

pytestmark = pytest.mark.lammps

#: A packing well above jamming with a strong damping (eta_n = 20, e_n(SS) ~ 0.9): it
#: relaxes to K/U < KU_STOP = 1e-4 within a few t_u.
STOPPING_RUN = {
    **TINY_RUN,
    "grow_dump": 0,
    "phi": 0.90,
    "etan": 20.0,
    "ku_stop": 1e-4,
    "tmax": 100.0,
    "t_first": 0.01,
    "ppd": 5,
}


def _lammps_series(run_dir):
    """step, time, K, U, K/U of LAMMPS' relax.dat (K/U = inf where U = 0)."""
    rows = [
        line.split()
        for line in (run_dir / "relax.dat").read_text().splitlines()
        if line.strip() and not line.startswith("#")
    ]
    return np.array([[float(x) for x in row] for row in rows])


def test_chi_is_k_over_u_normalised_by_its_value_at_t0(tiny_run, tiny_result):
    series = _lammps_series(tiny_run)
    rel = tiny_result["relaxation"]
    chi = np.array(rel["chi"])
    assert rel["time"][0] == 0.0 and chi[0] == 1.0
    expected = series[:, 4] / series[0, 4]  # LAMMPS' own K/U, normalised at t = 0
    assert len(chi) == len(expected) >= 5
    assert chi == pytest.approx(expected, rel=1e-8)
    # the decay is resolved: chi falls below 1/e within the run, and tau_e says when
    assert chi[-1] < math.exp(-1) and math.isfinite(tiny_result["tau_e"])
    k = int(np.argmax(chi < math.exp(-1)))
    assert rel["time"][k - 1] <= tiny_result["tau_e"] <= rel["time"][k]


@pytest.fixture(scope="module")
def stopping_run(tmp_path_factory):
    from analysis.run.run_analysis import analyse_run

    out = tmp_path_factory.mktemp("stop") / "run"
    run_simulation(out, STOPPING_RUN, quiet=True)
    return out, analyse_run(out)


def test_a_relaxation_ends_at_the_first_checkpoint_below_ku_stop(stopping_run):
    out, result = stopping_run
    status = json.loads((out / "run.json").read_text())["status"]
    assert status["stop_reason"] == "ku_stop" == result["stop_reason"]
    ku = _lammps_series(out)[:, 4]
    assert ku[-1] < STOPPING_RUN["ku_stop"]
    assert np.all(ku[:-1] >= STOPPING_RUN["ku_stop"])  # no earlier checkpoint was below
    assert status["t_end"] < 0.1 * STOPPING_RUN["tmax"]  # it stopped by the rule, not by TMAX
    rel = result["relaxation"]  # the analysis' K and U from the dumps give the same K/U
    assert rel["K"][-1] / rel["U"][-1] == pytest.approx(ku[-1], rel=1e-8)


def test_checkpoints_lie_on_the_ppd_grid(stopping_run):
    out, _ = stopping_run
    series = _lammps_series(out)
    dt = json.loads((out / "run.json").read_text())["status"]["dt"]
    t = series[1:, 1]  # after t = 0
    # checkpoint k = 1, 2, ... after t = 0 at t_first 10^(k/PPD)
    k = np.arange(1, len(t) + 1)
    grid = STOPPING_RUN["t_first"] * 10 ** (k / STOPPING_RUN["ppd"])
    assert series[0, 1] == 0.0 and len(t) >= STOPPING_RUN["ppd"]
    # each checkpoint is the step nearest its grid time (one step = dt)
    assert np.abs(t - grid).max() <= 0.5 * dt * (1 + 1e-9)
    assert np.all(series[1:, 0] == np.round(grid / dt))


#: A packing below jamming after a fast growth: a dense fluid, K/U ends large.  At this seed
#: its K/U is above KU_FLUID at t >= T_FLUID once while still falling (a cooling gas),
#: before it grows: the fluid rule must wait for the growth.
FLUID_RUN = {
    **TINY_RUN,
    "grow_dump": 0,
    "phi": 0.82,
    "seed": 7,
    "ppd": 8,
    "tmax": 30.0,
    "t_fluid": 1.0,
    "ku_fluid": 10.0,
}


@pytest.mark.parametrize("t_fluid, ku_fluid", [(1.0, 10.0), (0.5, 20.0)])
def test_a_dense_fluid_ends_as_fluid(tmp_path, t_fluid, ku_fluid):
    run = FLUID_RUN | {"t_fluid": t_fluid, "ku_fluid": ku_fluid}
    out = tmp_path / "fluid"
    run_simulation(out, run, quiet=True)
    status = json.loads((out / "run.json").read_text())["status"]
    series = _lammps_series(out)
    t, ku = series[:, 1], series[:, 4]
    assert status["stop_reason"] == "fluid"
    # the first checkpoint at t >= T_FLUID with K/U above KU_FLUID and above its value at
    # the previous checkpoint; none before it
    late = t >= t_fluid
    above = ku > ku_fluid
    growing = np.r_[False, ku[1:] > ku[:-1]]
    assert late[-1] and above[-1] and growing[-1]
    assert not np.any((late & above & growing)[:-1])
    assert status["t_end"] < run["tmax"]
    if ku_fluid == 10.0:
        # the case the growth condition is for: above KU_FLUID late, but falling, not stopped
        assert np.any((late & above & ~growing)[:-1])
    else:
        # the threshold from below: a late checkpoint of growing K/U between KU_FLUID/10 and
        # KU_FLUID was passed over (this seed's K/U = 19.1 at t = 1, up from 12.3)
        assert np.any((late & growing & (ku > ku_fluid / 10) & ~above)[:-1])


# ---- the evidence of a verdict: U plateau and network, on hand-made series ---------------

#: Checkpoints as a relaxation writes them: t = 0, then 8 per decade from 0.01 to 100.
T_SERIES = np.r_[0.0, 0.01 * 10 ** (np.arange(0, 33) / 8)]


def test_u_plateau_is_the_change_over_the_last_decade():
    t = T_SERIES
    # U relaxes onto 2.157 as 2.157 (1 + c exp(-t)): by t = 10 (a decade before t_end = 100)
    # the change left is c e^-10 = 4.5e-5 c
    for c, expect in ((1.0, True), (10.0, True), (30.0, False), (1e3, False)):
        u = 2.157 * (1 + c * np.exp(-t))
        ev = plateau_evidence(t, u, 1e-6 * u, np.full(t.size, 200))
        change = abs(u[-1] - u[t <= 10.0][-1]) / u[-1]  # the definition, by hand
        assert ev["U_change_last_decade"] == pytest.approx(change, rel=1e-12)
        assert ev["plateau"] == bool(change < U_PLATEAU_RTOL) == expect
    # both sides of the tolerance: a slow drift of U by a fraction f per decade
    for f, expect in ((0.5 * U_PLATEAU_RTOL, True), (2 * U_PLATEAU_RTOL, False)):
        u = 1.0 + f * np.log10(np.maximum(t, 1e-2)) / 1.0
        ev = plateau_evidence(t, u, 0 * u, np.full(t.size, 200))
        assert ev["plateau"] == expect


def test_network_must_hold_through_the_last_decade():
    t = T_SERIES
    u = np.full(t.size, 2.0)
    n = np.full(t.size, 200)
    assert plateau_evidence(t, u, 0 * u, n)["network_holds"]
    lost = n.copy()
    lost[np.nonzero(t > 20)[0][0]] = 0  # a checkpoint of the last decade without a backbone
    ev = plateau_evidence(t, u, 0 * u, lost)
    assert not ev["network_holds"] and not ev["plateau"]
    before = n.copy()
    before[np.nonzero(t < 5)[0][-1]] = 0  # before the last decade: does not matter
    assert plateau_evidence(t, u, 0 * u, before)["plateau"]


def test_relaxation_times_of_the_evidence():
    t = T_SERIES
    u = 1.0 + 0.5 * np.exp(-t / 2.0)
    k = 1e-2 * np.exp(-t)
    ev = plateau_evidence(t, u, k, np.full(t.size, 100))
    # U within 1e-3 of U(t_end) from 0.5 exp(-t/2) < 1e-3: t > 2 ln 500 = 12.43
    assert ev["t_U_plateau"] == t[t > 2 * math.log(500)][0]
    # K/U < 1e-6: 1e-2 exp(-t) < 1e-6 (1 + ...): t > ln 1e4 = 9.21
    ku = k / u
    assert ev["t_KU_paper"] == t[ku < 1e-6][0] and 9 < ev["t_KU_paper"] < 12
    never = plateau_evidence(t, u, 0.1 * u, np.full(t.size, 100))
    assert math.isnan(never["t_KU_paper"])


def test_a_run_shorter_than_a_decade_has_no_plateau():
    t = T_SERIES[:5]  # t_end = 0.016: no checkpoint at or before t_end/10 after t = 0
    ev = plateau_evidence(t, np.ones(5), np.zeros(5), np.full(5, 10))
    assert math.isnan(ev["U_change_last_decade"]) and not ev["plateau"]


def test_kinetic_energy_is_split_between_network_and_rattlers(tiny_run, tiny_result):
    rel = tiny_result["relaxation"]
    k, kn, kr = (np.array(rel[key]) for key in ("K", "K_network", "K_rattlers"))
    assert np.allclose(kn + kr, k, rtol=1e-12) and np.all(kn >= 0) and np.all(kr >= -1e-15)
    # by hand at the final frame: the velocities of the non-rattlers of dump.final
    from analysis.run.contacts import find_contacts, remove_rattlers
    from analysis.core.dumps import frame_data, open_dump

    path = tiny_run / "dump.relax.lammpstrj"
    u = open_dump(path)
    f = frame_data(u.trajectory[-1], path, types=u.atoms.types, trajectory=u.trajectory)
    c = find_contacts(f.pos, f.radius, f.box)
    keep, _ = remove_rattlers(f.n, c.i, c.j, 3)
    assert 0 < keep.sum() < f.n  # a backbone and some rattlers
    by_hand = 0.5 * np.sum(f.mass[keep] * np.sum(f.vel[keep] ** 2, axis=1))
    assert kn[-1] == pytest.approx(by_hand, rel=1e-12)
    assert rel["n_backbone"][-1] == keep.sum()
    assert tiny_result["verdict"] in ("jammed", "undecided")
