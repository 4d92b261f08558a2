"""Contact network on hand-made configurations whose answers are worked out by hand."""

import math

import numpy as np
import pytest

from analysis.run.contacts import contact_forces, contact_statistics, find_contacts, remove_rattlers
from analysis.core.dumps import Frame

KN, ETAN = 4.0e5, 1.0


def frame(pos, radius, box, vel=None, mass=None):
    pos = np.asarray(pos, float)
    n = len(pos)
    return Frame(
        ids=np.arange(1, n + 1),
        types=np.ones(n, int),
        pos=pos,
        vel=np.zeros_like(pos) if vel is None else np.asarray(vel, float),
        radius=np.asarray(radius, float),
        mass=np.ones(n) if mass is None else np.asarray(mass, float),
        box=np.asarray(box, float),
        step=0,
    )


def test_two_overlapping_disks():
    # radii 0.5 and 0.4 at distance 0.85: overlap 0.05, force k*0.05 = 2e4,
    # virial r*f = 0.85*2e4 = 1.7e4 over the area 10*10
    c = find_contacts([[2.0, 5.0], [2.85, 5.0]], [0.5, 0.4], [10.0, 10.0])
    assert len(c) == 1 and (c.i[0], c.j[0]) == (0, 1)
    assert c.overlap[0] == pytest.approx(0.05, abs=1e-14)
    f, vn = contact_forces(c, np.zeros((2, 2)), KN, ETAN)
    assert f[0] == pytest.approx(2.0e4, rel=1e-12)
    stats = contact_statistics(frame([[2.0, 5.0], [2.85, 5.0]], [0.5, 0.4], [10, 10]), KN, ETAN)
    assert stats["pressure_all"] == pytest.approx(0.85 * 2.0e4 / 100.0, rel=1e-12)
    assert stats["U"] == pytest.approx(0.5 * KN * 0.05**2, rel=1e-12)
    # both are rattlers (one contact each): nothing left in the backbone
    assert stats["n_rattlers"] == 2 and stats["z"] == 0.0 and stats["pressure"] == 0.0


def test_damping_term_sign_and_size():
    # approaching at relative normal speed 0.2 (v_n = (v_i - v_j).n = -0.2 with n from j to i):
    # F = k delta - eta v_n = 2e4 + 0.2
    c = find_contacts([[2.0, 5.0], [2.85, 5.0]], [0.5, 0.4], [10.0, 10.0])
    f, vn = contact_forces(c, [[0.1, 0.0], [-0.1, 0.0]], KN, ETAN)
    assert vn[0] == pytest.approx(-0.2) and f[0] == pytest.approx(2.0e4 + 0.2, rel=1e-14)


def test_three_disks_in_a_row_and_a_triangle():
    # row: 0-1 overlap 0.1, 1-2 overlap 0.05, 0-2 far apart
    c = find_contacts([[1.0, 1.0], [1.9, 1.0], [2.85, 1.0]], [0.5, 0.5, 0.5], [20.0, 20.0])
    assert list(zip(c.i, c.j)) == [(0, 1), (1, 2)]
    assert c.overlap == pytest.approx([0.1, 0.05])
    # equilateral triangle of side 0.9 with radii 0.5: three overlaps of 0.1, virial 3*0.9*4e4
    s = 0.9
    pos = [[5.0, 5.0], [5.0 + s, 5.0], [5.0 + s / 2, 5.0 + s * math.sqrt(3) / 2]]
    stats = contact_statistics(frame(pos, [0.5] * 3, [20, 20]), KN, ETAN)
    assert stats["n_contacts_all"] == 3
    assert stats["mean_overlap"] == 0.0  # all three have 2 contacts: rattlers
    assert stats["pressure_all"] == pytest.approx(3 * s * KN * 0.1 / 400.0, rel=1e-12)


def test_contact_across_the_periodic_boundary():
    # x = 0.1 and x = 9.95 in a box of 10: distance 0.15, overlap 0.2 - 0.15 = 0.05
    c = find_contacts([[0.1, 3.0], [9.95, 3.0]], [0.1, 0.1], [10.0, 10.0])
    assert len(c) == 1
    assert c.dist[0] == pytest.approx(0.15, abs=1e-12)
    assert c.overlap[0] == pytest.approx(0.05, abs=1e-12)
    assert c.dvec[0] == pytest.approx([0.15, 0.0], abs=1e-12)  # x_i - x_j, minimum image
    # and across the corner
    c = find_contacts([[0.05, 0.05], [9.95, 9.95]], [0.1, 0.1], [10.0, 10.0])
    assert len(c) == 1 and c.dist[0] == pytest.approx(math.sqrt(0.02), abs=1e-12)


def test_iterative_rattler_removal_differs_from_a_single_pass():
    # core: disks 0-3 all touching each other (3 contacts each); disk 4 touches 0, 1 and 5
    # (3 contacts: survives a single pass); 5 touches 4 and 6, 6 touches 5 only.
    # Pass 1 removes 5 and 6; then 4 has 2 contacts and goes in pass 2; pass 3 changes nothing.
    i = np.array([0, 0, 0, 1, 1, 2, 4, 4, 4, 5])
    j = np.array([1, 2, 3, 2, 3, 3, 0, 1, 5, 6])
    keep, iterations = remove_rattlers(7, i, j)
    # a single pass would keep disk 4 (it has 3 contacts before 5 and 6 go)
    assert list(keep) == [True, True, True, True, False, False, False]
    assert iterations == 3


def test_statistics_of_a_square_lattice_under_compression():
    # square lattice of spacing a < 2r in a periodic box: every disk 4 contacts of overlap 2r - a,
    # z = 4, p = (2 contacts per disk) * a * k (2r - a) / a^2
    a, r, m = 0.98, 0.5, 6
    xs = (np.arange(m) + 0.5) * a
    pos = np.array([[x, y] for x in xs for y in xs])
    stats = contact_statistics(frame(pos, [r] * m * m, [m * a, m * a]), KN, ETAN)
    assert stats["z"] == pytest.approx(4.0)
    assert stats["mean_overlap"] == pytest.approx(2 * r - a)
    assert stats["max_overlap"] == pytest.approx(2 * r - a)
    assert stats["pressure"] == pytest.approx(2 * a * KN * (2 * r - a) / a**2, rel=1e-12)
    assert stats["n_rattlers"] == 0 and stats["phi"] == pytest.approx(math.pi * r * r / a**2)


def test_two_spheres_in_3d():
    # nothing below the template assumes 2D: overlap 0.1 along a diagonal, p = r f / V
    d = 0.9 / math.sqrt(3)
    f3 = frame([[1.0, 1.0, 1.0], [1.0 + d, 1.0 + d, 1.0 + d]], [0.5, 0.5], [5.0, 5.0, 5.0])
    stats = contact_statistics(f3, KN, ETAN)
    assert stats["n_contacts_all"] == 1
    assert stats["pressure_all"] == pytest.approx(0.9 * KN * 0.1 / 125.0, rel=1e-12)
    assert stats["phi"] == pytest.approx(2 * 4 / 3 * math.pi * 0.125 / 125.0)
