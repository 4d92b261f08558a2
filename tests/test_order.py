"""Bond-orientational order psi_6 on configurations whose answers are known exactly.

Triangular lattice: |psi_6,i| = 1; square lattice: psi_6,i = 0 (the four edge neighbours at
90 degrees give exp(6 i k pi/2) = +1, -1, +1, -1); uniformly random (Poisson) points: the
phases 6 theta_ij are nearly independent, so |psi_6,i| is that of a random walk of unit steps
with weights w_ij, whose mean is sqrt(pi/4 * sum w^2 / (sum w)^2) (Rayleigh).  No LAMMPS.
"""

import math
from pathlib import Path

import numpy as np
import pytest

from analysis.core.dumps import DumpError, frame_data, open_dump
from analysis.run.order import (
    CRYSTALLISED_FRACTION,
    CRYSTALLISED_PSI6_GLOBAL,
    BondOrder,
    order_statistics,
    psi6,
    voronoi_neighbours,
)

DATA = Path(__file__).resolve().parent / "data"
SEEDS = range(6)


def triangular(cols=16, rows=18, a=1.0, offset=(0.0, 0.0)):
    """Triangular lattice of spacing a, bonds along x, in its commensurate periodic box
    (L_x = cols a, L_y = rows sqrt(3)/2 a, rows even); disk index = row * cols + col."""
    h = a * math.sqrt(3) / 2
    box = np.array([cols * a, rows * h])
    pos = np.array([[(c + 0.5 * (r % 2)) * a, r * h] for r in range(rows) for c in range(cols)])
    return wrap(pos + np.asarray(offset), box), box


def square(m=16, a=1.0):
    xs = (np.arange(m) + 0.5) * a
    return np.array([[x, y] for x in xs for y in xs]), np.array([m * a, m * a])


def random_points(seed, n=1024):
    box = np.full(2, math.sqrt(n))  # unit number density
    return np.random.default_rng(seed).uniform(0.0, 1.0, (n, 2)) * box, box


def wrap(pos, box):
    pos = np.mod(pos, box)
    pos[pos >= box] = 0.0
    return pos


# ---------------------------------------------------------------- triangular lattice


def test_triangular_lattice_is_perfectly_hexatic():
    pos, box = triangular()
    nb = voronoi_neighbours(pos, box)
    assert np.all(nb.counts() == 6)
    assert np.allclose(np.linalg.norm(nb.bond, axis=1), 1.0, rtol=0, atol=1e-12)
    assert np.allclose(nb.edge, 1.0 / math.sqrt(3), rtol=0, atol=1e-12)  # hexagonal cells
    for weighted in (True, False):
        values = psi6(pos, box, weighted=weighted)
        assert np.allclose(np.abs(values), 1.0, rtol=0, atol=1e-12)
        assert np.allclose(values, 1.0, rtol=0, atol=1e-12)  # bonds along x: phase 0
    s = order_statistics(pos, box)
    assert s["psi6_local"] == pytest.approx(1.0, abs=1e-12)
    assert s["psi6_global"] == pytest.approx(1.0, abs=1e-12)
    assert s["crystalline_fraction"] == 1.0
    assert s["crystallised"] is True


def test_translation_leaves_psi6_unchanged():
    rng = np.random.default_rng(7)
    pos, box = triangular()
    shift = rng.uniform(0, 1, 2) * box
    assert np.allclose(psi6(wrap(pos + shift, box), box), psi6(pos, box), rtol=0, atol=1e-12)
    # on a disordered configuration every value (phase included) is unchanged too
    pos, box = random_points(1, n=256)
    moved = wrap(pos + rng.uniform(0, 1, 2) * box, box)
    for weighted in (True, False):
        assert np.allclose(psi6(moved, box, weighted), psi6(pos, box, weighted), rtol=0, atol=1e-10)


def test_rotation_by_90_degrees_and_reflection_in_a_square_box():
    # the exact symmetries of a square periodic box: a 90 degree rotation turns every bond
    # by pi/2, psi_6 -> exp(6 i pi/2) psi_6 = -psi_6; a mirror x -> -x conjugates psi_6
    pos, box = random_points(2, n=256)
    ref = psi6(pos, box)
    rotated = wrap(np.column_stack([box[1] - pos[:, 1], pos[:, 0]]), box)
    assert np.allclose(psi6(rotated, box), -ref, rtol=0, atol=1e-10)
    mirrored = wrap(np.column_stack([box[0] - pos[:, 0], pos[:, 1]]), box)
    assert np.allclose(psi6(mirrored, box), np.conj(ref), rtol=0, atol=1e-10)


def test_disks_on_the_box_edge_have_their_bulk_neighbours():
    # offset 0 puts a row on y = 0 and a column on x = 0 (disk 0 sits in the corner);
    # the offset lattice has no disk on the boundary: same indices, same neighbours
    on_edge, box = triangular()
    inside, _ = triangular(offset=(0.25, 0.3))
    lists = voronoi_neighbours(on_edge, box).lists()
    assert lists == voronoi_neighbours(inside, box).lists()
    cols, rows = 16, 18
    # corner disk (row 0, col 0): (1, 0), (15, 0) and cols 0, 15 of rows 1 and 17
    assert lists[0] == sorted([1, 15, 1 * cols + 0, 1 * cols + 15, 17 * cols + 0, 17 * cols + 15])
    for r in range(rows):
        for c in range(cols):
            dc = (0, 1) if r % 2 else (-1, 0)  # columns of the neighbours in rows r +- 1
            expected = [r * cols + (c + 1) % cols, r * cols + (c - 1) % cols]
            expected += [((r + dr) % rows) * cols + (c + d) % cols for dr in (-1, 1) for d in dc]
            assert lists[r * cols + c] == sorted(expected), (r, c)
    assert np.allclose(psi6(on_edge, box), psi6(inside, box), rtol=0, atol=1e-12)


# ---------------------------------------------------------------- square lattice


def test_square_lattice_has_four_neighbours_and_no_hexatic_order():
    pos, box = square()
    nb = voronoi_neighbours(pos, box)
    # four cocircular points per square: cells meet at the corners (no edge), 4 neighbours
    assert np.all(nb.counts() == 4)
    assert np.allclose(nb.edge, 1.0, rtol=0, atol=1e-12)
    for weighted in (True, False):
        assert np.allclose(psi6(pos, box, weighted), 0.0, rtol=0, atol=1e-12)
    s = order_statistics(pos, box)
    assert s["psi6_global"] < 1e-12 and s["crystallised"] is False


def test_edge_weighting_makes_psi6_continuous():
    # a perturbation of sd s breaks the degeneracy: every square splits along one diagonal,
    # the two diagonal neighbours share an edge of length ~s and contribute exp(6 i pi/4)
    # = -i or exp(6 i 3pi/4) = +i.  With weights = edge lengths psi_6 stays O(s) (largest
    # over 300 draws: 16 s); counting every neighbour the same it jumps to |n_+ - n_-| /
    # (4 + n_+ + n_-) for a disk with n_+ (n_-) diagonal neighbours at +i (-i): 0 or 1/7 ...
    # 1/2.  s = 3e-4: a smaller s leaves some square unsplit within qhull's precision (at
    # s = 1e-7 in 16 draws of 100, 1e-6 in 2, 1e-4 in none of 300: the chance falls as 1/s).
    s = 3e-4
    pos, box = square()
    rng = np.random.default_rng(3)
    perturbed = wrap(pos + rng.normal(0.0, s, pos.shape), box)
    nb = voronoi_neighbours(perturbed, box)
    assert nb.counts().mean() == pytest.approx(6.0, abs=1e-12)  # general position again
    assert np.abs(psi6(perturbed, box, weighted=True)).max() < 50 * s
    unweighted = np.abs(psi6(perturbed, box, weighted=False))
    assert unweighted.max() > 0.19
    assert np.all((unweighted < 50 * s) | (unweighted > 1 / 7 - 50 * s))


# ---------------------------------------------------------------- random points


@pytest.mark.parametrize("seed", SEEDS)
def test_random_points(seed):
    pos, box = random_points(seed)
    n = len(pos)
    nb = voronoi_neighbours(pos, box)
    # Euler on the torus: V - E + F = 0 with 3 edges per vertex gives E = 3F, <k> = 6 exactly
    assert nb.counts().mean() == pytest.approx(6.0, abs=1e-12)
    # the cells tile the box: area of cell i = sum over its edges of l_ij |bond| / 4
    area = np.sum(nb.edge * np.linalg.norm(nb.bond, axis=1)) / 2
    assert area == pytest.approx(np.prod(box), rel=1e-12)

    s = order_statistics(pos, box)
    # random-walk (Rayleigh) value of |psi_6,i| for independent phases; measured 0.419-0.446
    # for seeds 0-9 against 0.422-0.426 predicted (neighbouring bonds are slightly correlated)
    w = np.bincount(nb.i, nb.edge, n) + np.bincount(nb.j, nb.edge, n)
    w2 = np.bincount(nb.i, nb.edge**2, n) + np.bincount(nb.j, nb.edge**2, n)
    rayleigh = np.mean(np.sqrt(np.pi / 4 * w2 / w**2))
    assert s["psi6_local"] == pytest.approx(rayleigh, rel=0.1)
    assert 0.3 < s["psi6_local"] < 0.55
    # unweighted, k equal steps: sqrt(pi / (4 k)) = 0.362 for k = 6; measured 0.354-0.372
    k = nb.counts()
    unweighted = order_statistics(pos, box, weighted=False)
    assert unweighted["psi6_local"] == pytest.approx(np.mean(np.sqrt(np.pi / (4 * k))), rel=0.1)
    # no long-range order: psi6_global ~ sqrt(pi <|psi|^2> / 4N) = 0.013 (Rayleigh mean, sd
    # 0.007); measured 0.003-0.036 for seeds 0-9.  0.1 is far above, 0.45 further still.
    assert s["psi6_global"] < 0.1 < CRYSTALLISED_PSI6_GLOBAL
    assert s["crystallised"] is False
    # Poisson-Voronoi cells with |psi_6| > 0.7: 10-14 % for seeds 0-9
    assert 0.05 < s["crystalline_fraction"] < 0.2


@pytest.mark.parametrize("n", [1, 2, 3, 5, 12])
def test_tiny_boxes_where_cells_border_their_own_images(n):
    # a few disks in a 3 x 2 box: the margin grows beyond the box and a cell can share
    # edges with images of its own disk; Euler and the area still hold (n = 1: a rectangular
    # cell, 4 neighbours, degenerate corners)
    for seed in range(10):
        box = np.array([3.0, 2.0])
        pos = np.random.default_rng(seed).uniform(0, 1, (n, 2)) * box
        nb = voronoi_neighbours(pos, box)
        area = np.sum(nb.edge * np.linalg.norm(nb.bond, axis=1)) / 2
        assert area == pytest.approx(6.0, rel=1e-12)
        assert nb.counts().mean() == pytest.approx(4.0 if n == 1 else 6.0, abs=1e-12)
        assert np.all(np.isfinite(psi6(pos, box)))


def test_three_dimensional_positions_are_refused():
    with pytest.raises(ValueError, match="dimension 3"):
        psi6(np.zeros((4, 3)), np.ones(3))


# ---------------------------------------------------------------- BondOrder on dumps


def write_dump(path, frames, box, dim=2):
    """A LAMMPS text dump with the columns analysis.core.dumps needs (radius 0.5, mass 1, at
    rest); frames: list of (step, pos (n, dim))."""
    cols = ["id", "type", "x", "y", "z", "vx", "vy", "vz", "radius", "mass", "v_x64", "v_y64", "v_vx64", "v_vy64"] + (
        ["v_z64", "v_vz64"] if dim == 3 else []
    )
    lz = box[2] if dim == 3 else 1.0
    lines = []
    for step, pos in frames:
        lines += [
            "ITEM: TIMESTEP",
            str(step),
            "ITEM: NUMBER OF ATOMS",
            str(len(pos)),
            "ITEM: BOX BOUNDS pp pp pp",
            f"0 {float(box[0])!r}",
            f"0 {float(box[1])!r}",
            f"0 {float(lz)!r}" if dim == 3 else "-0.5 0.5",
            "ITEM: ATOMS " + " ".join(cols),
        ]
        for k, p in enumerate(pos):
            z = p[2] if dim == 3 else 0.0
            row = [k + 1, 1, p[0], p[1], z, 0, 0, 0, 0.5, 1.0, repr(float(p[0])), repr(float(p[1])), 0, 0] + (
                [repr(float(z)), 0] if dim == 3 else []
            )
            lines.append(" ".join(map(str, row)))
    path.write_text("\n".join(lines) + "\n")
    return path


def test_bond_order_of_a_dump_equals_order_statistics(tmp_path):
    lattice, box = triangular(cols=8, rows=8)
    rng = np.random.default_rng(5)
    disordered = rng.uniform(0, 1, lattice.shape) * box
    dump = write_dump(tmp_path / "dump.lammpstrj", [(0, lattice), (100, disordered)], box)
    res = BondOrder(open_dump(dump)).run().results
    assert list(res["step"]) == [0, 100]
    for k, pos in enumerate((lattice, disordered)):
        for key, value in order_statistics(pos, box).items():
            assert res[key][k] == pytest.approx(value, rel=1e-12, abs=1e-14), key
    assert list(res["crystallised"]) == [True, False]


def test_bond_order_of_the_stored_jammed_packing():
    # 128 bidisperse disks (1:1.4) near jamming: amorphous, psi6_global ~ N^-1/2
    dump = DATA / "packing-128.lammpstrj"
    u = open_dump(dump)
    res = BondOrder(u, weighted=False).run().results
    frame = frame_data(u.trajectory[-1], dump, trajectory=u.trajectory)
    expected = order_statistics(frame.pos, frame.box, weighted=False)
    for key, value in expected.items():
        assert res[key][-1] == pytest.approx(value, rel=1e-12), key
    weighted = BondOrder(u).run().results
    assert weighted["psi6_global"][-1] < 0.2 and not weighted["crystallised"][-1]


def test_bond_order_refuses_a_3d_dump(tmp_path):
    box = np.array([4.0, 4.0, 4.0])
    pos = np.random.default_rng(0).uniform(0, 1, (20, 3)) * box
    dump = write_dump(tmp_path / "dump3d.lammpstrj", [(0, pos)], box, dim=3)
    with pytest.raises(DumpError, match="3D") as err:
        BondOrder(open_dump(dump)).run()
    assert isinstance(err.value, ValueError) and "dump3d.lammpstrj" in str(err.value)


def two_grains(a=1.0):
    """A periodic polycrystal of two grains of equal size: the triangular lattice with bonds
    along x (x < 16 a, 30 rows), and beside it the lattice turned by 90 degrees (bonds along
    y, 18 columns of 26 disks, squeezed by 0.08 % in y to share the period), psi_6 = +1 and
    -1 in their interiors; a gap of a at each of the two grain boundaries."""
    h = a * math.sqrt(3) / 2
    ly = 30 * h
    grain_a = [[(c + 0.5 * (r % 2)) * a, r * h] for r in range(30) for c in range(16)]
    x0 = 16 * a + 0.5 * a
    grain_b = [[x0 + r * h, (c + 0.5 * (r % 2)) * a * ly / (26 * a)] for r in range(18) for c in range(26)]
    box = np.array([x0 + 17 * h + a, ly])
    return wrap(np.array(grain_a + grain_b), box), box


def test_a_polycrystal_is_flagged_although_its_grains_cancel_in_psi6_global():
    pos, box = two_grains()
    s = order_statistics(pos, box)
    # the two orientations cancel: 480 disks at +1 against 468 at -1
    assert s["psi6_global"] < 0.1 < CRYSTALLISED_PSI6_GLOBAL
    # most disks sit inside a grain, where |psi_6,i| = 1
    assert s["crystalline_fraction"] > 0.8 > CRYSTALLISED_FRACTION
    assert s["crystallised"] is True
    # one of the grains alone is one crystal: flagged by both
    single = order_statistics(*triangular(16, 30))
    assert single["psi6_global"] > CRYSTALLISED_PSI6_GLOBAL and single["crystallised"]
