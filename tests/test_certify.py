"""Every run decided and each packing's jamming point certified: the decider (a quench of the
state at the cut), the bisection below the grid by regrowth, the non-monotonic verdicts and
the known answers (a triangular lattice, a stored packing from two brackets)."""

import json
import math
from pathlib import Path

import numpy as np
import pytest

from analysis.core.dumps import Frame
from analysis.run.verdict import KU_DECIDE, NETWORK_MIN_FRACTION, U_JAMMED, minimised_verdict, relaxation_verdict
from workflow import scan

#: The jamming point of a triangular lattice of equal disks: pi / (2 sqrt 3).
PHI_TRIANGULAR = math.pi / (2.0 * math.sqrt(3.0))


# ---- the verdict of a quench -------------------------------------------------------------


def _quench(u, converged=True, ku=1e-5):
    return {"U_per_particle": u, "converged": converged, "K_over_U_start": ku}


def test_a_quench_is_jammed_above_the_energy_threshold_and_unjammed_at_or_below_it():
    assert minimised_verdict(_quench(10 * U_JAMMED)) == "jammed"
    assert minimised_verdict(_quench(0.1 * U_JAMMED)) == "unjammed"
    assert minimised_verdict(_quench(0.0)) == "unjammed"
    # a quench that ran out of iterations with energy left decides nothing
    assert minimised_verdict(_quench(10 * U_JAMMED, converged=False)) == "undecided"
    assert minimised_verdict(None) == "undecided"


def test_a_quench_decides_only_a_state_near_rest():
    assert minimised_verdict(_quench(1e-8, ku=0.5 * KU_DECIDE)) == "jammed"
    assert minimised_verdict(_quench(1e-8, ku=2.0 * KU_DECIDE)) == "undecided"
    assert minimised_verdict(_quench(0.0, ku=2.0 * KU_DECIDE)) == "undecided"
    # a state at rest (a decompression) is decided whatever its K/U was
    assert minimised_verdict(_quench(1e-8, ku=1.0), ku_cut=None) == "jammed"


def test_the_quench_is_gated_on_the_network_s_motion_not_the_rattlers():
    """A hot start leaves its kinetic energy in rattlers (no contact to lose it in): K/U of
    every particle above KU_DECIDE, the network's below.  The gate reads the network's when
    the network holds at least NETWORK_MIN_FRACTION of the particles; a fluid (next to no
    network), or a record made before the network's share was kept, is gated on the total."""

    def state(ku, ku_network, fraction):
        return _quench(1e-8, ku=ku) | {"K_network_over_U_start": ku_network, "backbone_fraction_start": fraction}

    held = 1.0 - 0.5 * (1.0 - NETWORK_MIN_FRACTION)  # a network of more than the minimum
    assert minimised_verdict(state(9.0 * KU_DECIDE, 0.1 * KU_DECIDE, held)) == "jammed"
    assert minimised_verdict(state(9.0 * KU_DECIDE, 2.0 * KU_DECIDE, held)) == "undecided"
    thin = 0.5 * NETWORK_MIN_FRACTION  # a fluid's few non-rattlers: their K says nothing
    assert minimised_verdict(state(9.0 * KU_DECIDE, 0.0, thin)) == "undecided"
    assert minimised_verdict(state(0.5 * KU_DECIDE, 0.0, thin)) == "jammed"
    assert minimised_verdict(_quench(1e-8, ku=9.0 * KU_DECIDE)) == "undecided"
    assert minimised_verdict(state(0.5 * KU_DECIDE, float("nan"), held)) == "jammed"


def test_the_network_s_kinetic_energy_leaves_out_the_rattlers():
    """A compressed triangular lattice (every disk 6 contacts: all network) with one disk
    replaced by a small one free in its hole (no contact: a rattler).  The lattice moves at
    v = 0.1, the rattler at v = 2: K_network = sum over the lattice of m_i 0.01 / 2, worked out
    from the masses alone, over N - 1 non-rattlers."""
    from analysis.run.contacts import network_kinetic_energy

    lattice = _lattice_with_a_rattler(0.1, 2.0)
    hole = 14
    k_network, n_backbone = network_kinetic_energy(lattice)
    assert k_network == pytest.approx(0.5 * 0.01 * np.sum(np.delete(lattice.mass, hole)), rel=1e-12)
    assert n_backbone == 35
    lattice.radius[:] = 0.3  # no contact left: no network
    assert network_kinetic_energy(lattice) == (0.0, 0)


def _lattice_with_a_rattler(v_lattice: float, v_rattler: float) -> Frame:
    """The compressed 6 x 6 triangular lattice with disk 14 replaced by a small free one."""
    lattice = triangular_lattice(6, 6, 0.93)
    lattice.radius[14] = 0.2
    lattice.mass[14] = math.pi * 0.2**2
    lattice.vel[:] = [v_lattice, 0.0]
    lattice.vel[14] = [0.0, v_rattler]
    return lattice


def _write_relaxation_dump(path: Path, frame: Frame, step: int) -> None:
    """One frame in the columns of the workflow's relaxation dump (inputs/jamming2d)."""
    lines = ["ITEM: TIMESTEP", str(step), "ITEM: NUMBER OF ATOMS", str(frame.n), "ITEM: BOX BOUNDS pp pp pp"]
    lines += [f"0 {float(frame.box[0])!r}", f"0 {float(frame.box[1])!r}", "-0.5 0.5"]
    lines.append("ITEM: ATOMS id type x y z vx vy vz radius mass v_x64 v_y64 v_vx64 v_vy64")
    for k in range(frame.n):
        x, y, vx, vy, r, m = (float(v) for v in (*frame.pos[k], *frame.vel[k], frame.radius[k], frame.mass[k]))
        lines.append(f"{k + 1} 1 {x!r} {y!r} 0 {vx!r} {vy!r} 0 {r!r} {m!r} {x!r} {y!r} {vx!r} {vy!r}")
    path.write_text("\n".join(lines) + "\n")


def test_a_quench_record_from_before_the_gate_is_completed_from_its_frame(tmp_path):
    """A record without the gate's entries gets them from the frame it quenched: the lattice
    at v = 0.03 and its rattler at v = 2 cut at K/U = 0.05 (above KU_DECIDE) have
    K_network/K = 35 m 0.03^2 / (35 m 0.03^2 + m_r 2^2), worked out by hand, and 35 of 36
    disks in the network; the record's quench is kept, and a second call changes nothing."""
    from workflow.decide import RECORD, complete_gate

    lattice = _lattice_with_a_rattler(0.03, 2.0)
    _write_relaxation_dump(tmp_path / "dump.relax.lammpstrj", lattice, 1000)
    (tmp_path / "relax.dat").write_text("# step time K U K/U\n1000 0.1 1 20 0.05\n")
    old = {"frame": 0, "step": 1000, "K_over_U_start": 0.05, "U_per_particle": 1e-8, "converged": True}
    (tmp_path / RECORD).write_text(json.dumps(old))
    assert minimised_verdict(old) == "undecided"
    assert complete_gate(tmp_path)
    record = json.loads((tmp_path / RECORD).read_text())
    m = np.delete(lattice.mass, 14)
    share = np.sum(m * 0.03**2) / (np.sum(m * 0.03**2) + lattice.mass[14] * 4.0)
    assert record.get("K_network_over_U_start") == pytest.approx(0.05 * share, rel=1e-9)
    assert record.get("backbone_fraction_start") == pytest.approx(35 / 36)
    assert {k: record[k] for k in old} == old
    assert minimised_verdict(record) == "jammed"
    assert not complete_gate(tmp_path)


def test_a_cut_run_is_decided_by_its_quench_and_the_paper_criterion_needs_none():
    no_plateau = {"plateau": False}
    assert relaxation_verdict("tmax", 900, 1e-5, no_plateau) == "undecided"
    assert relaxation_verdict("tmax", 900, 1e-5, no_plateau, _quench(1e-9)) == "jammed"
    assert relaxation_verdict("decide", 900, 1e-5, no_plateau, _quench(0.0)) == "unjammed"
    assert relaxation_verdict("ku_stop", 900, 1e-5, no_plateau) == "jammed"
    assert relaxation_verdict("fluid", 0, 0.0, no_plateau, _quench(1e-9)) == "unjammed"


# ---- the bisection below the grid ----------------------------------------------------------


@pytest.mark.parametrize("tol", [1e-6, 1e-8])
@pytest.mark.parametrize("threshold", [0.8420000001, 0.84213, 0.8422499])
def test_the_refinement_brackets_a_threshold_to_the_tolerance(tol, threshold):
    lo, hi, trials = scan.refine("0.842", "0.84225", tol, lambda p: float(p) >= threshold)
    assert float(lo) < threshold <= float(hi)
    assert float(hi) - float(lo) <= tol
    # bisection: each trial halves the bracket, so log2(width / tol) rounded up of them
    assert len(trials) == math.ceil(math.log2(2.5e-4 / tol))
    assert len(trials) == scan.refine_rounds(2.5e-4, tol)


def test_trial_area_fractions_are_words_with_enough_digits():
    assert scan.phi_text(0.842125, 1e-6) == "0.842125"
    assert scan.phi_text(0.8421250000004, 1e-6) == "0.842125"
    assert float(scan.phi_text(0.84212345678, 1e-8)) == pytest.approx(0.84212345678, abs=1e-10)


def test_statics_points_sit_at_the_asked_distances_above_the_jamming_point():
    grid = [f"{0.835 + 2.5e-4 * k:.5f}".rstrip("0") for k in range(73)] + ["0.883"]
    points = scan.statics_points(grid, ["0.8421", "0.8421005"], [1e-5, 1e-3, 3e-2, 0.2], 1e-6)
    phi_c = 0.84210025
    assert [float(p) - phi_c for p in points] == pytest.approx([1e-5, 1e-3, 3e-2], abs=1e-8)
    assert scan.nearest_branch_below(grid, points[0]) == "0.842"
    assert scan.nearest_branch_below(grid, "0.834") is None


def test_verdicts_that_are_not_monotonic_along_a_growth_are_listed():
    verdicts = {"0.84": "unjammed", "0.8421": "jammed", "0.843": "unjammed", "0.85": "jammed", "0.86": "undecided"}
    assert scan.non_monotonic(verdicts, ["0.8419", "0.8421"]) == ["0.843", "0.86"]
    assert scan.non_monotonic({"0.84": "unjammed", "0.85": "jammed"}, ["0.84", "0.85"]) == []


# ---- known answers through LAMMPS ----------------------------------------------------------


def triangular_lattice(nx: int, ny: int, phi: float, jitter: float = 0.0, seed: int = 0) -> Frame:
    """nx x ny equal disks on a triangular lattice (ny even) in the periodic box that fits it
    (L_x = nx a, L_y = ny a sqrt(3)/2), at area fraction phi; positions jittered by
    ``jitter`` lattice spacings."""
    a = 1.0
    pos = np.array([[(i + 0.5 * (j % 2)) * a, j * a * math.sqrt(3) / 2] for j in range(ny) for i in range(nx)])
    box = np.array([nx * a, ny * a * math.sqrt(3) / 2])
    n = nx * ny
    radius = np.full(n, math.sqrt(phi * box.prod() / (n * math.pi)))
    pos = pos + jitter * np.random.default_rng(seed).uniform(-1, 1, pos.shape)
    return Frame(
        ids=np.arange(1, n + 1),
        types=np.ones(n, int),
        pos=np.mod(pos, box),
        vel=np.zeros_like(pos),
        radius=radius,
        mass=np.pi * radius**2,
        box=box,
        step=0,
    )


@pytest.mark.lammps
@pytest.mark.parametrize("tol", [1e-6, 1e-8])
def test_a_triangular_lattice_jams_at_pi_over_2_sqrt3(tol):
    from workflow.decide import decompression_jamming_point

    lattice = triangular_lattice(8, 8, 0.92, jitter=1e-12)
    found = decompression_jamming_point(lattice, 4e5, tol, lo=0.88)
    lo, hi = found["bracket"]
    assert lo < PHI_TRIANGULAR <= hi
    assert hi - lo <= tol
    assert abs(found["phi_J"] - 0.9068997) < 1e-7


@pytest.mark.lammps
def test_a_stored_packing_jams_at_one_point_whatever_the_starting_bracket(tmp_path):
    """A bidisperse packing stored 2e-3 above its jamming point, decompressed quasi-statically
    from two different brackets, jams at one phi_J to PHI_TOL (checked for draws 1 ... 20)."""
    from workflow.decide import decompression_jamming_point, minimise_frame, read_state

    rng = np.random.default_rng(7)
    n, phi = 32, 0.9
    diameter = np.where(np.arange(n) < n // 2, 1.0, 1.0 / 1.4)
    side = math.sqrt(np.sum(math.pi / 4 * diameter**2) / phi)
    random = Frame(
        ids=np.arange(1, n + 1),
        types=1 + (np.arange(n) >= n // 2),
        pos=rng.uniform(0, side, (n, 2)),
        vel=np.zeros((n, 2)),
        radius=diameter / 2,
        mass=diameter**2,
        box=np.array([side, side]),
        step=0,
    )
    minimise_frame(random, 4e5, out_data=tmp_path / "quenched.data")
    quenched = read_state(tmp_path / "quenched.data")
    assert quenched.phi == pytest.approx(phi, rel=1e-12)
    # the packing to store: its jamming point roughly (1e-4), then 2e-3 above it, quenched
    rough = decompression_jamming_point(quenched, 4e5, 1e-4, lo=0.78, out_data=tmp_path / "near.data")
    near = read_state(tmp_path / "near.data")
    minimise_frame(near, 4e5, scale=((rough["bracket"][1] + 2e-3) / near.phi) ** 0.5, out_data=tmp_path / "stored.data")
    stored = read_state(tmp_path / "stored.data")
    tol = 1e-6
    wide = decompression_jamming_point(stored, 4e5, tol, lo=stored.phi - 0.01)
    narrow = decompression_jamming_point(stored, 4e5, tol, lo=stored.phi - 3e-3, hi=stored.phi - 5e-4)
    assert 0.80 < wide["phi_J"] < 0.88
    assert wide["bracket"][1] - wide["bracket"][0] <= tol
    assert abs(narrow["phi_J"] - wide["phi_J"]) <= tol
    assert abs(wide["phi_J"] - rough["phi_J"]) < 1e-3


def _state_text(folder, restart):
    """The state a restart holds (positions, velocities, radii, masses to the last bit), as
    a data file: -r2data with the pair style's plugin loaded."""
    import subprocess

    from workflow.plugin import ensure_built
    from workflow.run import lammps_executable

    script = f"plugin load {ensure_built()}\nread_restart {restart}\nwrite_data state.data\n"
    subprocess.run(
        lammps_executable() + ["-log", "none", "-echo", "none"],
        cwd=folder,
        input=script,
        text=True,
        check=True,
        capture_output=True,
    )
    return (folder / "state.data").read_text()


@pytest.mark.lammps
def test_a_regrowth_to_a_grid_point_reproduces_the_growths_own_restart_there(tmp_path):
    import argparse

    from workflow.run import run_simulation

    growth = tmp_path / "seed-1" / "growth"
    run_simulation(
        growth,
        {
            "rho": 1.4,
            "phi": 0.86,
            "N": 64,
            "seed": 3,
            "phi0": 0.40,
            "gr": 0.05,
            "adapt_every": 10,
            "branch_phis": "0.80 0.83 0.86",
        },
        quiet=True,
    )
    args = argparse.Namespace(growth=str(growth), np=1)
    restart, steps = scan.regrow(args, {"seed": 3}, "0.80", "0.83")
    assert steps == scan.branch_steps(growth)["0.83"] - scan.branch_steps(growth)["0.80"] > 0
    assert restart.parent != growth
    assert _state_text(restart.parent, restart.name) == _state_text(growth, "restart.phi-0.83.bin")
    # a regrowth to a phi between the branches ends there, in the growth's own units
    between, _ = scan.regrow(args, {"seed": 3}, "0.80", "0.8123")
    assert "0.8123" in (between.parent / "branches.dat").read_text()


# ---- fits that know their resolution --------------------------------------------------------


def _certified_runs(
    width, n=1024, dphis=(3e-6, 1e-5, 3e-5, 1e-4, 3e-4, 1e-3, 3e-3, 1e-2, 3e-2), offset=0.0, seed_of_noise=3
):
    """Runs of three certified packings: <delta> = 0.3 delta phi exactly (mu = 1), each
    packing's bracket ``width`` wide around its jamming point; ``offset``: the true jamming
    point sits this far below the bracket's middle."""
    rng = np.random.default_rng(seed_of_noise)
    runs = []
    for seed, phi_j in {1: 0.8431, 2: 0.8442, 3: 0.8419}.items():
        bracket = [phi_j + offset - width / 2, phi_j + offset + width / 2]
        for d in dphis:
            delta = 0.3 * d * math.exp(rng.normal(0, 0.01))
            runs.append(
                {
                    "rho": 1.4,
                    "phi": phi_j + d,
                    "seed": seed,
                    "N": n,
                    "kn": 4e5,
                    "stop_reason": "ku_stop",
                    "mean_overlap": delta,
                    "max_overlap": 3 * delta,
                    "z": 4 + 3 * delta**0.5,
                    "pressure": 4e5 * 0.1 * delta,
                    "g_plus": 0.1 / delta,
                    "n_backbone": n - 50,
                    "K_over_U": 1e-7,
                    "scan": True,
                    "packing_bracket": bracket,
                }
            )
    return runs


def test_points_inside_the_resolution_are_left_out_and_mu_is_recovered():
    from analysis.campaign.critical import critical_point

    crit = critical_point(_certified_runs(1e-6, n=256))
    left = {(round(r["phi"] - {1: 0.8431, 2: 0.8442, 3: 0.8419}[r["seed"]], 9)) for r in crit["left_out"]}
    # 3e-6 lies within ten bracket widths (1e-5); 1e-5 has delta phi N^2 = 0.66 < 1 at N = 256
    assert left == {3e-6, 1e-5}
    assert crit["fit"]["n_points"] == 3 * 7
    assert crit["fit"]["values"]["mu"] == pytest.approx(1.0, abs=0.01)
    # at N = 1024, 1e-5 N^2 = 10.5: only the point inside the bracket's resolution is left out
    assert len(critical_point(_certified_runs(1e-6))["left_out"]) == 3


def test_the_error_of_mu_includes_the_uncertainty_of_each_jamming_point():
    from analysis.campaign.critical import critical_point

    wide = critical_point(_certified_runs(2.5e-4, dphis=(1e-3, 3e-3, 1e-2, 3e-2)))["fit"]["errors"]
    narrow = critical_point(_certified_runs(1e-6, dphis=(1e-3, 3e-3, 1e-2, 3e-2)))["fit"]["errors"]
    # phi_c anywhere inside a 2.5e-4 bracket moves the smallest delta phi (1e-3) by up to
    # 12 %, and mu by a few per cent; inside a 1e-6 bracket by nothing visible
    assert wide["mu_phi_c"] > 5 * narrow["mu_phi_c"] and wide["mu_phi_c"] > 0.003
    assert wide["mu"] == pytest.approx(math.hypot(wide["mu_fit"], wide["mu_phi_c"]))
    assert wide["mu"] > wide["mu_fit"]


def test_a_jamming_point_set_too_high_bends_mu_below_one():
    """The issue's artefact, by hand: each packing's phi_c 5e-4 too high (the bracket's middle
    above the true point) makes the law bend at small delta phi, mu well below 1."""
    from analysis.campaign.critical import critical_point

    dphis = (6e-4, 1e-3, 3e-3, 1e-2, 3e-2)
    biased = critical_point(_certified_runs(1e-6, dphis=dphis, offset=5e-4))
    true = critical_point(_certified_runs(1e-6, dphis=dphis))
    assert true["fit"]["values"]["mu"] == pytest.approx(1.0, abs=0.01)
    assert biased["fit"]["values"]["mu"] < 0.9


def test_a_campaigns_cost_counts_the_probes_regrowths_and_quenches_of_its_scans(tmp_path):
    """campaign_cost by hand: a growth of 1000 steps, a regrowth of 37 steps, a probe of 200
    relaxation steps quenched in 50 iterations, a statics point of 3000 steps, N = 64."""
    import json

    from analysis.core import record as space

    def record(folder, n_grow, steps_relax, extra=None, quench=None):
        folder.mkdir(parents=True)
        space.write_run(
            folder,
            {
                "params": {"N": 64},
                "wall_seconds": 2.0,
                "ranks": 2,
                "status": {"n_grow": n_grow, "steps_relax": steps_relax},
            }
            | (extra or {}),
        )
        if quench is not None:
            (folder / "minimised.json").write_text(json.dumps({"atom_steps": quench * 64}))

    seed = tmp_path / "rho-1.4" / "scan-abc" / "seed-1"
    record(seed / "growth", 1000, 0)
    # a regrowth's status names the whole growth's steps; the runner records what it took
    record(seed / "regrowth" / "phi-0.8421", 1000, 0, {"regrowth_steps": 37})
    record(tmp_path / "rho-1.4" / "scan-abc" / "probe-0.8421" / "seed-1", 0, 200, quench=50)
    record(tmp_path / "rho-1.4" / "scan-abc" / "phi-0.8431" / "seed-1", 0, 3000)
    cost = space.campaign_cost(tmp_path)
    assert cost["atom_steps_growth"] == 64 * 1000 and cost["atom_steps_regrowth"] == 64 * 37
    assert cost["atom_steps_relaxation"] == 64 * (200 + 3000)
    assert cost["atom_steps_quench"] == 64 * 50
    assert (cost["growths"], cost["regrowths"], cost["probes"], cost["relaxations"]) == (1, 1, 1, 1)
    assert cost["core_seconds"] == 4 * 2.0 * 2


def test_delta_phi_against_each_configurations_own_jamming_point_recovers_mu():
    """The cause measured at N = 1024: each statics point ends in a configuration whose own
    jamming point (decompression) lies up to 2e-4 below the packing's; <delta> = 0.35
    (phi - phi_J(configuration)) exactly.  Against the packing's phi_c the law bends at small
    delta phi (mu well below 1); against each configuration's own it is linear."""
    from analysis.campaign.critical import critical_point

    runs = _certified_runs(1e-6, dphis=(3e-5, 1e-4, 3e-4, 1e-3, 3e-3, 1e-2, 3e-2))
    rng = np.random.default_rng(11)
    phi_j = {1: 0.8431, 2: 0.8442, 3: 0.8419}
    for r in runs:
        r["phi_J_configuration"] = phi_j[r["seed"]] - rng.uniform(0.0, 2e-4)
        r["mean_overlap"] = 0.35 * (r["phi"] - r["phi_J_configuration"])
    crit = critical_point(runs)
    assert crit["configuration_fit"]["values"]["exponent"] == pytest.approx(1.0, abs=1e-9)
    assert crit["configuration_fit"]["values"]["A"] == pytest.approx(0.35, rel=1e-9)
    assert crit["fit"]["values"]["mu"] < 0.9
    assert max(abs(o) for o in crit["configuration_fit"]["offsets"]) <= 2e-4 + 1e-6


@pytest.mark.lammps
def test_a_decompression_refuses_a_lower_end_that_is_still_jammed():
    from workflow.decide import decompression_jamming_point

    lattice = triangular_lattice(4, 4, 0.95)  # jammed down to pi/(2 sqrt 3) = 0.9069
    try:
        found, refused = decompression_jamming_point(lattice, 4e5, 1e-3, lo=0.92), ""
    except ValueError as exc:
        found, refused = None, str(exc)
    assert found is None and "still jammed at its lower end" in refused


@pytest.mark.lammps
def test_the_quench_of_a_compressed_lattice_has_the_energy_worked_out_by_hand():
    """A triangular lattice at phi = 0.92, above pi/(2 sqrt 3): every disk touches 6
    neighbours at spacing a = 1 with overlap delta = 2r - a, so the minimum is the lattice
    itself with 3N contacts and U/N = 3 (k_n/2) delta^2 / k_n = 1.5 delta^2 (sigma = 1)."""
    from workflow.decide import minimise_frame

    lattice = triangular_lattice(8, 8, 0.92)
    delta = 2 * lattice.radius[0] - 1.0
    m = minimise_frame(lattice, 4e5)
    assert m["contacts"] == 3 * lattice.n
    assert m["U_per_particle"] == pytest.approx(1.5 * delta**2, rel=1e-9)
    assert m["phi"] == pytest.approx(0.92, rel=1e-12) and m["converged"]


# ---- a quench that ran out of iterations -----------------------------------------------------


def test_a_quench_that_ran_out_below_the_cap_is_outdated_and_one_decided_is_not():
    from workflow.decide import MAXITER, quench_outdated

    ran_out = {"converged": False, "maxiter": 200_000}
    assert quench_outdated(ran_out)
    assert not quench_outdated(ran_out | {"converged": True})
    # at today's cap a longer quench is not asked for: it stays undecided
    assert not quench_outdated(ran_out | {"maxiter": MAXITER})
    assert quench_outdated(ran_out | {"maxiter": MAXITER - 1})
    assert not quench_outdated(None)


def _unit_lattice(jitter: float, seed: int = 0) -> tuple[Frame, float]:
    """The 8 x 8 triangular lattice at phi = 0.92 scaled to diameter 1 and mass 1 (what
    tests/test_order's dumps write): (its frame, its spacing a < 1)."""
    lattice = triangular_lattice(8, 8, 0.92, jitter=jitter, seed=seed)
    a = 0.5 / lattice.radius[0]
    return Frame(
        ids=lattice.ids,
        types=lattice.types,
        pos=lattice.pos * a,
        vel=lattice.vel,
        radius=lattice.radius * a,
        mass=np.ones(lattice.n),
        box=lattice.box * a,
        step=0,
    ), a


def _cut_run(folder, lattice: Frame):
    """A finished run folder cut at rest in ``lattice`` (its relaxation dump, relax.dat and
    run.json as workflow.run writes them; radius 0.5 and mass 1 as tests/test_order's dumps)."""
    import json

    from tests.test_order import write_dump

    folder.mkdir()
    write_dump(folder / "dump.relax.lammpstrj", [(0, lattice.pos)], lattice.box)
    (folder / "relax.dat").write_text("0 0.0 0.0 1.0 1e-5\n")
    (folder / "run.json").write_text(
        json.dumps({"params": {"kn": 4e5, "plugin": "none", "phi": float(lattice.phi)}, "status": {"dt": 1e-4}})
    )
    return folder


@pytest.mark.lammps
def test_a_quench_that_ran_out_of_iterations_is_made_again_to_the_minimum_worked_out_by_hand(tmp_path):
    """A triangular lattice of disks of diameter 1 at spacing a < 1, jittered: its minimum is
    the lattice, 3N contacts of overlap 1 - a, U/N = 1.5 (1 - a)^2 [k_n sigma^2].  Cut at 5
    FIRE iterations, the record is outdated and undecided; made again, it is decided, at
    that energy; made again once more, nothing is redone."""
    import json

    from workflow.decide import RECORD, decide_run, redecide

    lattice, scale = _unit_lattice(jitter=1e-4, seed=3)
    run = _cut_run(tmp_path / "run", lattice)
    short = decide_run(run, maxiter=5)
    assert not short["converged"] and minimised_verdict(short) == "undecided"
    assert redecide(run)
    again = json.loads((run / RECORD).read_text())
    assert again["converged"] and minimised_verdict(again) == "jammed"
    assert again["contacts"] == 3 * lattice.n
    assert again["U_per_particle"] == pytest.approx(1.5 * (1.0 - scale) ** 2, rel=1e-9)
    stamp = (run / RECORD).stat().st_mtime_ns
    assert not redecide(run)
    assert (run / RECORD).stat().st_mtime_ns == stamp


@pytest.mark.lammps
def test_a_scan_reusing_a_probe_whose_quench_ran_out_quenches_it_again_and_reanalyses_it(tmp_path, monkeypatch):
    """A scan resumed over a finished probe made under a smaller cap of iterations decides it
    again before its verdict is read, and its analysis is redone (it is older than the quench)."""
    import argparse
    import json
    import os
    from pathlib import Path

    from analysis.run import run_analysis
    from workflow.decide import RECORD, decide_run

    lattice, _ = _unit_lattice(jitter=1e-4, seed=3)
    probe = tmp_path / "runs" / "probe-0.92" / "seed-1"
    probe.parent.mkdir(parents=True)
    _cut_run(probe, lattice)
    decide_run(probe, maxiter=5)
    (probe / "result.json").write_text("{}")
    old = (probe / RECORD).stat().st_mtime - 10
    os.utime(probe / RECORD, (old, old))
    os.utime(probe / "run.json", (old, old))
    analysed = []

    def analyse(argv):  # the analysis as far as the scan sees it: a fresh result.json
        analysed.append(argv[0])
        (Path(argv[0]) / "result.json").write_text("{}")
        return 0

    monkeypatch.setattr(run_analysis, "main", analyse)
    args = argparse.Namespace(
        runs=str(tmp_path / "runs"),
        np=1,
        gbin=0.02,
        analysis_code=[],
        verbose=False,
        keep_going=False,
        growth=str(tmp_path / "growth"),
    )
    assert scan._relax("0.92", args, {"seed": 1}, probe=True) == probe / "result.json"
    assert json.loads((probe / RECORD).read_text())["converged"]
    assert analysed == [str(probe)]
    # resumed once more: the quench is decided and the analysis is newer, nothing is redone
    scan._relax("0.92", args, {"seed": 1}, probe=True)
    assert analysed == [str(probe)]


def test_a_decompression_with_an_undecided_trial_under_a_smaller_cap_is_outdated():
    from workflow.decide import DECOMPRESSION_MAXITER, decompression_outdated

    undecided = {"trials": [{"phi": 0.857, "verdict": "jammed"}, {"phi": 0.856, "verdict": "undecided"}]}
    # a record without its cap was made at the former 200,000
    assert decompression_outdated(undecided) is (200_000 < DECOMPRESSION_MAXITER)
    assert not decompression_outdated(undecided | {"maxiter": DECOMPRESSION_MAXITER})
    assert not decompression_outdated(undecided | {"maxiter": 5 * DECOMPRESSION_MAXITER})
    assert decompression_outdated(undecided | {"maxiter": DECOMPRESSION_MAXITER - 1})
    decided = {"trials": [{"phi": 0.857, "verdict": "jammed"}, {"phi": 0.856, "verdict": "unjammed"}]}
    assert not decompression_outdated(decided)
    assert not decompression_outdated(None)


@pytest.mark.lammps
def test_a_decompression_is_reused_unless_outdated_and_records_its_cap(tmp_path):
    """A run cut in a compressed triangular lattice: its configuration jams at pi/(2 sqrt 3)
    (to the tolerance); a stored record is reused as it is, an outdated one made again."""
    import json

    from analysis.campaign.critical import decompression_certified
    from workflow.decide import DECOMPRESSION_MAXITER, decompressed

    lattice, _ = _unit_lattice(jitter=1e-12)
    run = _cut_run(tmp_path / "run", lattice)
    found = decompressed(run, lo=0.88, tol=1e-6)
    assert found["bracket"][0] < PHI_TRIANGULAR <= found["bracket"][1]
    assert found["maxiter"] == DECOMPRESSION_MAXITER and decompression_certified(found)
    stored = {"phi_J": 0.5, "trials": [{"phi": 0.9, "verdict": "jammed"}]}
    (run / "decompressed.json").write_text(json.dumps(stored))
    assert decompressed(run, lo=0.88, tol=1e-6) == stored  # reused
    stale = stored | {
        "trials": [{"phi": 0.9, "verdict": "undecided"}],
        "maxiter": DECOMPRESSION_MAXITER // 2,
    }  # made under a smaller cap
    (run / "decompressed.json").write_text(json.dumps(stale))
    again = decompressed(run, lo=0.88, tol=1e-6)
    assert again["phi_J"] == pytest.approx(PHI_TRIANGULAR, abs=1e-6)


def test_a_configurations_jamming_point_counts_only_when_every_trial_was_decided(tmp_path):
    """A decompression whose bisection took an undecided trial as unjammed has no certified
    phi_J (it may lie below the bracket): the run enters no configuration fit."""
    import json

    from analysis.campaign.critical import _configuration_phi_j

    decided = {"phi_J": 0.8532, "trials": [{"phi": 0.854, "verdict": "jammed"}, {"phi": 0.852, "verdict": "unjammed"}]}
    (tmp_path / "decompressed.json").write_text(json.dumps(decided))
    assert _configuration_phi_j(tmp_path / "result.json") == 0.8532
    undecided = decided | {"trials": decided["trials"] + [{"phi": 0.8531, "verdict": "undecided"}]}
    (tmp_path / "decompressed.json").write_text(json.dumps(undecided))
    assert _configuration_phi_j(tmp_path / "result.json") is None
    (tmp_path / "decompressed.json").unlink()
    assert _configuration_phi_j(tmp_path / "result.json") is None
