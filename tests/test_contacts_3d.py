"""The contact network in 3D (spheres): hand-made configurations worked out by hand, a random
periodic system against LAMMPS' own computes, and 2D numbers unchanged by the d-dimensional code.

In d dimensions a rattler has fewer than d + 1 contacts (3 disks, 4 spheres), z_iso = 2d, and
the two pressures are ``pressure`` = sum r F / V (the paper's convention, = d P) and
``pressure_virial`` = sum r F / (d V) (the standard virial pressure P, LAMMPS' ``compute
pressure NULL virial``).
"""

import json
import math

import numpy as np
import pytest
from test_contacts import frame

from analysis.run.contacts import (
    ContactStatistics,
    contact_forces,
    contact_statistics,
    find_contacts,
    rattler_threshold,
    remove_rattlers,
)
from analysis.campaign.critical import (
    Z_ISOSTATIC,
    _z_crossing,
    amplitudes,
    critical_point,
    is_jammed,
    isostatic_z,
    load_runs,
    runs_dimension,
)
from analysis.core.dumps import frame_data, open_dump

KN, ETAN = 4.0e5, 1.0

#: The keys contact_statistics returned before it knew about dimensions.
KEYS_2D = (
    "n",
    "phi",
    "n_contacts_all",
    "n_rattlers",
    "rattler_fraction",
    "rattler_iterations",
    "n_backbone",
    "n_contacts",
    "z",
    "mean_overlap",
    "max_overlap",
    "pressure",
    "pressure_all",
    "pressure_elastic_all",
    "K",
    "U",
    "K_over_U",
)


def counts(c, n):
    return np.bincount(c.i, minlength=n) + np.bincount(c.j, minlength=n)


def net_forces(c, force, n, dim):
    """Total contact force on every particle: F_ij n_ij on i, its opposite on j."""
    fvec = force[:, None] * c.dvec / c.dist[:, None]
    net = np.zeros((n, dim))
    np.add.at(net, c.i, fvec)
    np.add.at(net, c.j, -fvec)
    return net


# ---- hand-made configurations ----------------------------------------------------------------


def test_dimension_constants():
    assert rattler_threshold(2) == 3 and rattler_threshold(3) == 4
    assert isostatic_z(2) == 4.0 and isostatic_z(3) == 6.0
    assert Z_ISOSTATIC == isostatic_z(2) == 4.0
    for bad in (1, 4):
        with pytest.raises(ValueError):
            rattler_threshold(bad)
        with pytest.raises(ValueError):
            isostatic_z(bad)


def test_simple_cubic_lattice_under_compression_in_a_rectangular_periodic_box():
    # 4 x 5 x 6 spheres of radius r at spacing a < 2r: every sphere 6 contacts (two per axis,
    # across the faces of the box for the outer layers), overlap 2r - a; 3 contacts per sphere,
    # W = 3 N a k (2r - a), V = N a^3: p = W / V = 3 k (2r - a) / a^2, P = k (2r - a) / a^2
    a, r, m = 0.98, 0.5, (4, 5, 6)
    grid = np.stack(np.meshgrid(*[np.arange(k) for k in m], indexing="ij"), -1).reshape(-1, 3)
    pos = (grid + 0.5) * a
    n, delta = len(pos), 2 * r - a
    f = frame(pos, [r] * n, np.array(m) * a)
    c = find_contacts(f.pos, f.radius, f.box)
    assert len(c) == 3 * n and np.all(counts(c, n) == 6)
    assert c.overlap == pytest.approx(np.full(3 * n, delta), abs=1e-14)
    assert c.dist == pytest.approx(np.full(3 * n, a), abs=1e-14)
    # every bond along one axis, of length a
    assert np.sort(np.abs(c.dvec), axis=1) == pytest.approx(np.tile([0, 0, a], (3 * n, 1)), abs=1e-14)
    s = contact_statistics(f, KN, ETAN)
    assert s["dim"] == 3 and s["z_iso"] == 6.0 and s["min_contacts"] == 4
    assert s["n_rattlers"] == 0 and s["rattler_iterations"] == 1 and s["n_backbone"] == n
    assert s["n_contacts"] == s["n_contacts_all"] == 3 * n and s["z"] == 6.0
    assert s["mean_overlap"] == pytest.approx(delta, rel=1e-12)
    assert s["max_overlap"] == pytest.approx(delta, rel=1e-12)
    assert s["pressure"] == pytest.approx(3 * KN * delta / a**2, rel=1e-12)
    assert s["pressure_virial"] == pytest.approx(KN * delta / a**2, rel=1e-12)
    assert s["pressure_all"] == pytest.approx(s["pressure"], rel=1e-14)
    assert s["pressure_virial_all"] == pytest.approx(s["pressure"] / 3, rel=1e-14)
    assert s["U"] == pytest.approx(3 * n * KN * delta**2 / 2, rel=1e-12)
    assert s["phi"] == pytest.approx(4 / 3 * math.pi * r**3 / a**3, rel=1e-14)
    # at rest every sphere is pushed equally from both sides: no net force
    force, _ = contact_forces(c, f.vel, KN, ETAN)
    assert np.abs(net_forces(c, force, n, 3)).max() < 1e-9 * KN * delta


def test_damping_in_3d_on_the_lattice():
    # alternate x-layers move at +u and -u along x: each sphere approaches one x-neighbour at
    # 2u (F = k delta + 2 eta u) and leaves the other at 2u (F = k delta - 2 eta u), so the net
    # force is -4 eta u on the +u layers and +4 eta u on the others; the damping virial cancels
    a, r, m, u = 0.98, 0.5, (4, 4, 4), 0.3
    grid = np.stack(np.meshgrid(*[np.arange(k) for k in m], indexing="ij"), -1).reshape(-1, 3)
    sign = np.where(grid[:, 0] % 2 == 0, 1.0, -1.0)
    vel = np.zeros((len(grid), 3))
    vel[:, 0] = sign * u
    f = frame((grid + 0.5) * a, [r] * len(grid), np.array(m) * a, vel=vel)
    c = find_contacts(f.pos, f.radius, f.box)
    force, vn = contact_forces(c, f.vel, KN, ETAN)
    along_x = np.abs(c.dvec[:, 0]) > 0.5 * a
    assert sorted(set(np.round(vn[along_x], 12))) == [-2 * u, 2 * u]
    assert np.all(vn[~along_x] == 0)
    net = net_forces(c, force, f.n, 3)
    assert net[:, 0] == pytest.approx(-4 * ETAN * u * sign, abs=1e-8)
    assert np.abs(net[:, 1:]).max() < 1e-8
    s = contact_statistics(f, KN, ETAN)
    assert s["pressure_all"] == pytest.approx(s["pressure_elastic_all"], rel=1e-12)
    assert s["K"] == pytest.approx(0.5 * f.n * u**2, rel=1e-14)


def _octahedron_with_chain_and_tetrahedron():
    """Spheres of radius 1/2, bonds of length s = 0.9 (overlap 0.1):

    0-5  a regular octahedron of edge s (+x -x +y -y +z -z): 4 contacts each among
         themselves (opposite vertices are s sqrt 2 apart);
    6    A, on the face (0, 2, 4) as the apex of a regular tetrahedron: 3 contacts there, + B;
    7    B, beyond A on the same axis: contacts A and C;
    8    C, beyond B: contacts B only;
    9-12 a regular tetrahedron of edge s far away: 3 contacts each.
    """
    s = 0.9
    h = s / math.sqrt(2)
    centre = np.array([6.0, 6.0, 6.0])
    octa = [centre + sign * h * e for e in np.eye(3) for sign in (1, -1)]  # +x -x +y -y +z -z
    axis = np.ones(3) / math.sqrt(3)
    t = h / math.sqrt(3) + s * math.sqrt(2 / 3)  # face centroid + tetrahedron height
    chain = [centre + (t + k * s) * axis for k in range(3)]
    tetra = np.array([[1, 1, 1], [1, -1, -1], [-1, 1, -1], [-1, -1, 1]]) * s / (2 * math.sqrt(2))
    tetra = list(np.array([14.0, 14.0, 14.0]) + tetra)
    pos = np.array(octa + chain + tetra)
    return frame(pos, [0.5] * len(pos), [20.0, 20.0, 20.0]), s


def test_octahedron_tetrahedron_and_rattler_chain():
    f, s = _octahedron_with_chain_and_tetrahedron()
    c = find_contacts(f.pos, f.radius, f.box)
    assert c.overlap == pytest.approx(np.full(len(c), 1 - s), abs=1e-12)
    # the face (0, 2, 4) under A has one contact more
    assert list(counts(c, f.n)) == [5, 4, 5, 4, 5, 4] + [4, 2, 1] + [3, 3, 3, 3]
    assert {(a, b) for a, b in zip(c.i, c.j) if 6 in (a, b)} == {(0, 6), (2, 6), (4, 6), (6, 7)}
    # 3D: pass 1 removes B, C and the whole tetrahedron (3 < 4), pass 2 removes A (3 left),
    # pass 3 changes nothing; the octahedron is the network
    s3 = contact_statistics(f, KN, ETAN)
    assert s3["min_contacts"] == 4
    assert s3["n_rattlers"] == 7 and s3["rattler_iterations"] == 3
    assert s3["n_backbone"] == 6 and s3["n_contacts"] == 12 and s3["z"] == 4.0
    assert s3["n_contacts_all"] == 12 + 4 + 1 + 6
    w = 12 * s * KN * (1 - s)
    assert s3["pressure"] == pytest.approx(w / 8000.0, rel=1e-12)
    assert s3["pressure_virial"] == pytest.approx(w / (3 * 8000.0), rel=1e-12)
    assert s3["pressure_virial_all"] == pytest.approx(23 * s * KN * (1 - s) / 24000.0, rel=1e-12)
    keep, iterations = remove_rattlers(f.n, c.i, c.j, 4)
    assert list(np.nonzero(keep)[0]) == [0, 1, 2, 3, 4, 5] and iterations == 3
    # a single pass would keep A (4 contacts before B goes)
    assert counts(c, f.n)[6] >= 4
    # with the 2D threshold (3, given explicitly) A and the tetrahedron stay: only B and C go
    s2 = contact_statistics(f, KN, ETAN, min_contacts=3)
    assert s2["min_contacts"] == 3 and s2["dim"] == 3 and s2["z_iso"] == 6.0
    assert s2["n_rattlers"] == 2 and s2["rattler_iterations"] == 2
    assert s2["n_backbone"] == 11 and s2["n_contacts"] == 12 + 3 + 6
    keep, _ = remove_rattlers(f.n, c.i, c.j)  # remove_rattlers' own default is still 3
    assert list(np.nonzero(~keep)[0]) == [7, 8]
    # an explicit 4 is the 3D default
    explicit = contact_statistics(f, KN, ETAN, min_contacts=4)
    assert explicit == s3


def _honeycomb(b=0.9, m=(4, 3)):
    """A periodic honeycomb layer of disks of radius 1/2, bond b < 1 (overlap 1 - b): three
    contacts each (second neighbours b sqrt 3 > 1 apart).  Rectangular cell sqrt(3) b x 3 b
    with four disks; returns (positions (n, 2), box (2,))."""
    w = math.sqrt(3) * b
    cell = np.array([[0, 0], [0, b], [w / 2, 1.5 * b], [w / 2, 2.5 * b]])
    pos = np.array([cell[k] + [w * i, 3 * b * j] for i in range(m[0]) for j in range(m[1]) for k in range(4)])
    return pos, np.array([w * m[0], 3 * b * m[1]])


def test_three_contacts_hold_a_disk_in_2d_but_not_a_sphere_in_3d():
    b = 0.9
    pos, box = _honeycomb(b)
    n = len(pos)
    # 2D: every disk has 3 contacts, none is a rattler, z = 3
    s2 = contact_statistics(frame(pos, [0.5] * n, box), KN, ETAN)
    assert s2["dim"] == 2 and s2["min_contacts"] == 3 and s2["z_iso"] == 4.0
    assert s2["n_contacts_all"] == 3 * n // 2 and s2["n_rattlers"] == 0 and s2["z"] == 3.0
    w = 1.5 * n * b * KN * (1 - b)
    assert s2["pressure"] == pytest.approx(w / np.prod(box), rel=1e-12)
    assert s2["pressure_virial"] == pytest.approx(w / (2 * np.prod(box)), rel=1e-12)
    # the same layer of spheres in a periodic 3D box: the same contacts, all rattlers
    pos3 = np.column_stack([pos, np.full(n, 1.0)])
    box3 = np.append(box, 5.0)
    s3 = contact_statistics(frame(pos3, [0.5] * n, box3), KN, ETAN)
    assert s3["dim"] == 3 and s3["min_contacts"] == 4 and s3["z_iso"] == 6.0
    assert s3["n_contacts_all"] == 3 * n // 2
    assert s3["n_rattlers"] == n and s3["n_backbone"] == 0 and s3["rattler_iterations"] == 2
    assert s3["z"] == 0.0 and s3["pressure"] == 0.0 and s3["pressure_virial"] == 0.0
    assert s3["mean_overlap"] == 0.0 and s3["max_overlap"] == 0.0
    assert s3["pressure_all"] == pytest.approx(w / np.prod(box3), rel=1e-12)
    assert s3["pressure_virial_all"] == pytest.approx(w / (3 * np.prod(box3)), rel=1e-12)
    # unless the 2D threshold is asked for explicitly
    explicit = contact_statistics(frame(pos3, [0.5] * n, box3), KN, ETAN, min_contacts=3)
    assert explicit["n_rattlers"] == 0 and explicit["z"] == 3.0
    # and the tetrahedron: 3 contacts each, all rattlers in 3D
    f, _ = _octahedron_with_chain_and_tetrahedron()
    tetra = frame(f.pos[9:], f.radius[9:], f.box)
    st = contact_statistics(tetra, KN, ETAN)
    assert st["n_contacts_all"] == 6 and st["n_rattlers"] == 4 and st["n_backbone"] == 0
    assert contact_statistics(tetra, KN, ETAN, min_contacts=3)["n_rattlers"] == 0


def test_contacts_across_the_periodic_faces_edges_and_corners():
    L = 10.0
    # across the x face: distance 0.15, overlap 0.05, x_i - x_j = +0.15 (minimum image)
    c = find_contacts([[0.1, 3.0, 4.0], [9.95, 3.0, 4.0]], [0.1, 0.1], [L, L, L])
    assert len(c) == 1 and c.dist[0] == pytest.approx(0.15, abs=1e-12)
    assert c.overlap[0] == pytest.approx(0.05, abs=1e-12)
    assert c.dvec[0] == pytest.approx([0.15, 0.0, 0.0], abs=1e-12)
    # across the z face of a box with unequal sides
    c = find_contacts([[2.0, 3.0, 0.02], [2.0, 3.0, 6.97]], [0.05, 0.05], [8.0, 9.0, 7.0])
    assert len(c) == 1 and c.dvec[0] == pytest.approx([0, 0, 0.05], abs=1e-12)
    # across the yz edge
    c = find_contacts([[5.0, 0.05, 9.95], [5.0, 9.95, 0.05]], [0.1, 0.1], [L, L, L])
    assert len(c) == 1 and c.dvec[0] == pytest.approx([0, 0.1, -0.1], abs=1e-12)
    # across the corner: distance sqrt(3) 0.1, overlap 0.2 - 0.1732
    c = find_contacts([[0.05, 0.05, 0.05], [9.95, 9.95, 9.95]], [0.1, 0.1], [L, L, L])
    assert len(c) == 1 and c.dist[0] == pytest.approx(math.sqrt(0.03), abs=1e-12)
    assert c.overlap[0] == pytest.approx(0.2 - math.sqrt(0.03), abs=1e-12)
    assert c.dvec[0] == pytest.approx([0.1, 0.1, 0.1], abs=1e-12)
    # a near miss across the corner is no contact
    assert len(find_contacts([[0.05, 0.05, 0.05], [9.87, 9.95, 9.95]], [0.1, 0.1], [L, L, L])) == 0


# ---- the critical-point code in d dimensions -------------------------------------------------


def test_critical_point_uses_the_dimension_of_the_runs(synthetic_runs):
    runs = synthetic_runs(1.4, 0.8475, seeds=(1, 2))
    crit2 = critical_point(runs)
    assert crit2["dim"] == 2 and crit2["z_c"] == 4.0 and runs_dimension(runs) == 2
    # the same runs as 3D runs, z shifted by z_c(3) - z_c(2) = 2 where jammed
    runs3 = [r | {"dim": 3, "z": r["z"] + 2.0 if is_jammed(r) else r["z"]} for r in runs]
    assert runs_dimension(runs3) == 3
    crit3 = critical_point(runs3)
    assert crit3["dim"] == 3 and crit3["z_c"] == 6.0
    assert crit3["fit"] == crit2["fit"]  # phi_c from <delta>: no z in it
    # phi where the seed-averaged z (unjammed counted 0) reaches 6
    phis = sorted({r["phi"] for r in runs3})
    zbar = [np.mean([r["z"] if is_jammed(r) else 0.0 for r in runs3 if r["phi"] == p]) for p in phis]
    assert crit3["phi_c_z4"] == _z_crossing(phis, zbar, 6.0)
    assert crit3["phi_c_z4"] != _z_crossing(phis, zbar, 4.0)
    # Delta z = z - 2d: the same fit as in 2D
    dz2 = amplitudes(runs, crit2)["delta_z"]["values"]
    dz3 = amplitudes(runs3, crit3)["delta_z"]["values"]
    assert dz3 == pytest.approx(dz2, rel=1e-9)
    with pytest.raises(ValueError, match="mix dimensions"):
        critical_point(runs + runs3)


def test_run_records_carry_their_dimension(tmp_path, synthetic_runs):
    from builders import write_result_records

    runs = synthetic_runs(1.4, 0.8475, seeds=(1,))[:3]

    def records(name, static_dim=None, param_dim=None):
        paths = write_result_records(tmp_path / name, runs)
        for path in paths:
            data = json.loads(path.read_text())
            if static_dim is not None:  # as written by the d-dimensional analysis
                data["static"]["dim"] = float(static_dim)
            if param_dim is not None:  # the run parameter dim
                data["params"]["dim"] = param_dim
            path.write_text(json.dumps(data))
        return paths

    assert {r["dim"] for r in load_runs(records("old"))} == {2}  # no dim anywhere: disks
    assert {r["dim"] for r in load_runs(records("static", static_dim=3))} == {3}
    assert {r["dim"] for r in load_runs(records("param", param_dim=3))} == {3}
    assert {r["dim"] for r in load_runs(records("both", 3, 3))} == {3}
    with pytest.raises(ValueError, match="asked for dim = 3"):
        load_runs(records("mismatch", 2, 3))


# ---- 2D unchanged ----------------------------------------------------------------------------


def _random_2d_frame(seed=4, n=60, phi=0.9):
    """Disks (50:50, size ratio 1.4) at random non-coincident positions with velocities."""
    rng = np.random.default_rng(seed)
    radius = np.where(np.arange(n) % 2 == 0, 0.5, 0.5 / 1.4)
    side = math.sqrt(np.sum(math.pi * radius**2) / phi)
    pos = rng.uniform(0, side, (n, 2))
    vel = rng.normal(0, 1e-2, (n, 2))
    return frame(pos, radius, [side, side], vel=vel, mass=radius**2 * 4)


def test_2d_numbers_are_those_of_the_explicit_paper_threshold():
    from builders import brute_force_backbone

    f = _random_2d_frame()
    default = contact_statistics(f, KN, ETAN)
    explicit = contact_statistics(f, KN, ETAN, min_contacts=3)
    assert default == explicit  # every key, bit for bit
    assert set(KEYS_2D) | {"dim", "z_iso", "min_contacts", "pressure_virial", "pressure_virial_all"} == set(default)
    assert default["dim"] == 2 and default["z_iso"] == 4.0 and default["min_contacts"] == 3
    assert default["n_rattlers"] > 0 and default["rattler_iterations"] >= 2  # not trivial
    ref = brute_force_backbone(f, KN, ETAN)
    assert default["n_backbone"] == len(ref["alive"])
    assert default["n_contacts"] == ref["n_contacts"] and default["z"] == pytest.approx(ref["z"])
    assert default["pressure"] == pytest.approx(ref["pressure"], rel=1e-12)
    assert default["pressure_virial"] == pytest.approx(ref["pressure"] / 2, rel=1e-12)
    assert default["pressure_virial_all"] == pytest.approx(default["pressure_all"] / 2, rel=1e-14)
    # another explicit threshold is honoured
    assert contact_statistics(f, KN, ETAN, min_contacts=2)["n_rattlers"] < default["n_rattlers"]


def _write_dump(path, frames):
    """A LAMMPS text dump of ``frames`` with the columns of the templates (+ z in 3D)."""
    lines = []
    for f in frames:
        dim = f.dim
        axes = "xyz"[:dim]
        cols = ["id", "type", "x", "y", "z", "radius", "mass"]
        cols += [f"v_{a}64" for a in axes] + [f"v_v{a}64" for a in axes]
        lines += ["ITEM: TIMESTEP", str(f.step), "ITEM: NUMBER OF ATOMS", str(f.n), "ITEM: BOX BOUNDS pp pp pp"]
        lines += [f"0 {float(f.box[k])!r}" for k in range(dim)] + (["-0.5 0.5"] if dim == 2 else [])
        lines.append("ITEM: ATOMS " + " ".join(cols))
        for k in range(f.n):
            xyz = list(f.pos[k]) + [0.0] * (3 - dim)
            row = [f.ids[k], f.types[k], *xyz, f.radius[k], f.mass[k], *f.pos[k], *f.vel[k]]
            lines.append(" ".join(repr(float(v)) if isinstance(v, float) else str(v) for v in row))
    path.write_text("\n".join(lines) + "\n")


@pytest.mark.parametrize("dim", [2, 3])
def test_contact_statistics_over_a_dump_takes_the_threshold_per_dimension(tmp_path, dim):
    if dim == 2:
        f = _random_2d_frame()
    else:
        f, _ = _octahedron_with_chain_and_tetrahedron()
    f.vel = np.random.default_rng(1).normal(0, 1e-3, f.pos.shape)
    _write_dump(tmp_path / "dump.lammpstrj", [f])
    u = open_dump(tmp_path / "dump.lammpstrj")
    g = frame_data(u.trajectory[0], u.dump_path, trajectory=u.trajectory)
    assert g.dim == dim and np.array_equal(g.pos, f.pos)
    res = ContactStatistics(u, KN, ETAN).run().results
    want = contact_statistics(g, KN, ETAN, min_contacts=dim + 1)
    for key, value in want.items():
        assert res[key][0] == value, key
    explicit = ContactStatistics(u, KN, ETAN, min_contacts=3).run().results
    assert explicit["min_contacts"][0] == 3
    assert (explicit["n_rattlers"][0] == res["n_rattlers"][0]) == (dim == 2)


# ---- against LAMMPS --------------------------------------------------------------------------


def _random_spheres(rng, n=80, phi=0.9, rho=1.4):
    """Bidisperse spheres (50:50, diameters 1 and 1/rho) at random positions in a periodic
    cube, no two closer than 0.6 of their contact distance (overlaps up to 0.4 of it); phi
    counts overlapping volume twice, so 0.9 gives z ~ 6.5 with a few 3D rattlers."""
    radius = np.where(np.arange(n) % 2 == 0, 0.5, 0.5 / rho)
    side = float((np.sum(4 / 3 * math.pi * radius**3) / phi) ** (1 / 3))
    pos = np.zeros((n, 3))
    for k in range(n):
        while True:
            x = rng.uniform(0, side, 3)
            d = pos[:k] - x
            d -= side * np.round(d / side)
            if k == 0 or np.all(np.linalg.norm(d, axis=1) > 0.6 * (radius[:k] + radius[k])):
                pos[k] = x
                break
    return pos, radius, side


def _has_the_rattlers_of_the_test(pos, radius, side) -> bool:
    """The network the test below needs, by brute force over every pair (minimum image): z
    above 6 with 3D rattlers among a backbone of more than half, found in 3 passes or more
    (the last one finding none), some of which the 2D threshold (3 contacts) would keep."""
    d = pos[:, None, :] - pos[None, :, :]
    d -= side * np.round(d / side)
    touching = radius[:, None] + radius[None, :] - np.sqrt((d**2).sum(-1)) > 0
    np.fill_diagonal(touching, False)

    def rattlers(least):
        keep, passes = np.ones(len(pos), bool), 0
        while True:
            passes += 1
            held = keep & ((touching & keep[None, :]).sum(1) >= least)
            if np.array_equal(held, keep):
                return len(pos) - keep.sum(), passes
            keep = held

    (r4, passes), (r3, _) = rattlers(4), rattlers(3)
    n = len(pos)
    return touching.sum() / 2 > 3 * n and touching.sum(1).min() < 4 and passes >= 3 and 0 < r3 < r4 and n - r4 > n // 2


@pytest.mark.lammps
def test_random_spheres_against_lammps(tmp_path):
    """Contact numbers (compute contact/atom), the virial pressure (compute pressure NULL
    virial) and the force on every sphere of LAMMPS' pair granular with the template's law,
    on random overlapping spheres moving at random velocities, read back from a dump; then
    the pressure of the non-rattler network against LAMMPS with the rattlers deleted."""
    from tests.tools.contact_law import contact_law_commands
    from tests.tools.lammps_session import open_lammps

    rng = np.random.default_rng(2024)
    pos, radius, side = _random_spheres(rng)
    while not _has_the_rattlers_of_the_test(pos, radius, side):  # ~1 draw in 5: draw again
        pos, radius, side = _random_spheres(rng)
    n = len(pos)
    vel = rng.normal(0, 100.0, (n, 3))  # eta_n v_n ~ 1e2 against k_n delta ~ 1e4..1e5
    law = contact_law_commands(KN, ETAN, pair="granular")
    assert "hooke" in law[1] and "damping velocity" in law[1]
    dump = tmp_path / "dump.3d.lammpstrj"
    lmp = open_lammps()
    try:
        for cmd in [
            "units lj",
            "dimension 3",
            "atom_style sphere",
            "boundary p p p",
            "comm_modify vel yes",
            "atom_modify map array",
            f"region box block 0 {side!r} 0 {side!r} 0 {side!r}",
            "create_box 2 box",
        ]:
            lmp.command(cmd)
        types = np.where(np.arange(n) % 2 == 0, 1, 2)
        lmp.create_atoms(n, list(range(1, n + 1)), types.tolist(), pos.ravel().tolist(), vel.ravel().tolist())
        lmp.numpy.extract_atom("radius")[:] = radius
        lmp.numpy.extract_atom("rmass")[:] = 4 / 3 * math.pi * radius**3
        # the final dump of the templates (inputs/jamming2d/relaxation.lmp), with z copies
        for cmd in [
            *law,
            "neighbor 0.1 bin",
            *(f"variable {c}{a}64 atom {c}{a}" for c in ("", "v", "f") for a in "xyz"),
            "compute contacts all contact/atom",
            "compute pv all pressure NULL virial",
            "thermo_style custom step c_pv",
            "run 0 post no",
            f"write_dump all custom {dump} id type x y z vx vy vz fx fy fz radius mass "
            "v_x64 v_y64 v_z64 v_vx64 v_vy64 v_vz64 v_fx64 v_fy64 v_fz64 c_contacts "
            "modify sort id format float %.17g",
        ]:
            lmp.command(cmd)
        p_lammps = lmp.extract_compute("pv", 0, 0)
        f_lammps = lmp.numpy.extract_atom("f")[:n].copy()
        ids = lmp.numpy.extract_atom("id")[:n].copy()

        u = open_dump(dump)
        f = frame_data(u.trajectory[0], u.dump_path, types=u.atoms.types, trajectory=u.trajectory)
        c = find_contacts(f.pos, f.radius, f.box)
        keep, _ = remove_rattlers(f.n, c.i, c.j, 4)
        # the same system without its 3D rattlers (ids are 1..n in order)
        rattlers = " ".join(str(k + 1) for k in np.nonzero(~keep)[0])
        for cmd in [f"group rattlers id {rattlers}", "delete_atoms group rattlers", "run 0 post no"]:
            lmp.command(cmd)
        p_backbone_lammps = lmp.extract_compute("pv", 0, 0)
        n_left = lmp.get_natoms()
    finally:
        lmp.close()

    assert f.dim == 3 and f.n == n and f.box == pytest.approx([side] * 3, rel=1e-15)
    assert np.array_equal(f.vel, vel) and np.abs(f.pos - pos).max() < 1e-12
    # the dump's full-precision forces are LAMMPS' own
    assert np.array_equal(f.force, f_lammps[np.argsort(ids)])

    ours = counts(c, n)
    assert len(c) > 3 * n and ours.min() < 4  # a network, with 3D rattlers in it
    assert np.array_equal(ours, f.contacts)

    s = contact_statistics(f, KN, ETAN)
    assert s["dim"] == 3 and s["min_contacts"] == 4 and s["z_iso"] == 6.0
    # rattlers in 3D that the 2D threshold would keep, found in more than one pass
    assert 0 < contact_statistics(f, KN, ETAN, min_contacts=3)["n_rattlers"] < s["n_rattlers"]
    assert s["rattler_iterations"] >= 3 and s["n_backbone"] == n_left > n // 2
    assert p_lammps > 0
    assert abs(s["pressure_virial_all"] / p_lammps - 1) < 1e-10
    assert abs(s["pressure_all"] / (3 * p_lammps) - 1) < 1e-10
    # the damping term is resolved: the elastic part alone is off by far more than 1e-10
    assert abs(s["pressure_elastic_all"] / (3 * p_lammps) - 1) > 1e-6
    # the non-rattler network: LAMMPS with the rattlers deleted (same volume)
    assert abs(s["pressure_virial"] / p_backbone_lammps - 1) < 1e-10
    assert abs(s["pressure"] / (3 * p_backbone_lammps) - 1) < 1e-10
    assert abs(s["pressure_virial"] / s["pressure_virial_all"] - 1) > 1e-3

    force, _ = contact_forces(c, f.vel, KN, ETAN)
    net = net_forces(c, force, n, 3)
    scale = np.abs(f.force).max()
    assert np.abs(net - f.force).max() < 1e-10 * scale
    elastic = net_forces(c, KN * c.overlap, n, 3)
    assert np.abs(elastic - f.force).max() > 1e-6 * scale

    res = ContactStatistics(u, KN, ETAN).run().results
    assert res["min_contacts"][0] == 4 and res["n_rattlers"][0] == s["n_rattlers"]
    assert res["pressure_virial_all"][0] == s["pressure_virial_all"]


def test_g_xi_in_3d_excludes_the_rattlers_of_the_3d_threshold(tmp_path):
    """g(xi) is counted over the same backbone as z, p and <delta>: in 3D the tetrahedron
    (3 contacts each) and the chain are rattlers, only the octahedron's pairs count."""
    from analysis.run.rdf import ScaledRDF, scaled_rdf

    f, s = _octahedron_with_chain_and_tetrahedron()
    f.vel = np.zeros_like(f.pos)
    _write_dump(tmp_path / "dump.lammpstrj", [f])
    u = open_dump(tmp_path / "dump.lammpstrj")
    res = ScaledRDF(u).run().results
    c = find_contacts(f.pos, f.radius, f.box)
    octahedron = np.arange(f.n) < 6
    keep4, _ = remove_rattlers(f.n, c.i, c.j, 4)
    assert np.array_equal(keep4, octahedron)
    _, g4 = scaled_rdf(f.pos, f.radius, f.box, octahedron, res.bin_width)
    keep3, _ = remove_rattlers(f.n, c.i, c.j, 3)
    _, g3 = scaled_rdf(f.pos, f.radius, f.box, keep3, res.bin_width)
    assert np.array_equal(res.g, g4)
    assert not np.array_equal(res.g, g3)  # the 2D threshold keeps the tetrahedron's pairs
