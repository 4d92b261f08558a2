"""g(xi) with xi = r_ij/(r_i + r_j): normalisation and the first peak."""

import math
import numpy as np
import pytest

from analysis.run.rdf import first_peak, scaled_rdf


def _ideal_pairs(n, radii, box, width, xi_max=2.0):
    """The ideal-gas pair count of each bin of xi by hand, n/2 disks (spheres) of each of the
    two radii: pairs of radius sum s at distance xi s, in the shell of the bin."""
    dim, h = len(box), n // 2
    edges = np.arange(0.0, xi_max + 0.5 * width, width)
    ball = np.pi * edges**2 if dim == 2 else 4 * np.pi / 3 * edges**3
    (a, b) = radii
    pairs = ((2 * a, h * (h - 1) / 2), (2 * b, h * (h - 1) / 2), (a + b, h * h))
    return sum(m * s**dim * np.diff(ball) / np.prod(box) for s, m in pairs)


def _assert_g_is_one(g, count):
    """Uniform points on a torus: the pair counts are Poisson, g of a bin has the error
    1/sqrt(count), their mean sqrt(sum 1/count)/bins; within 5 of them."""
    assert np.mean(g) == pytest.approx(1.0, abs=5 * np.sqrt(np.sum(1 / count)) / len(count))
    assert np.all(np.abs(g - 1.0) < 5 / np.sqrt(count))


def test_uncorrelated_bidisperse_configuration_has_g_equal_one():
    rng = np.random.default_rng(12345)
    n, box = 4000, np.array([60.0, 60.0])
    pos = rng.uniform(0, 1, (n, 2)) * box
    radius = np.where(np.arange(n) < n // 2, 0.5, 0.5 / 1.4)
    xi, g = scaled_rdf(pos, radius, box, bin_width=0.05, xi_max=2.0)
    sel = xi > 0.8  # >= 1000 ideal pairs per bin: relative noise <= 3 %
    _assert_g_is_one(g[sel], _ideal_pairs(n, (0.5, 0.5 / 1.4), box, 0.05)[sel])


def test_first_peak_of_a_lattice_sits_at_contact():
    # square lattice with spacing a = 0.993 (2r = 1): every nearest pair at xi = 0.993
    a, m = 0.993, 20
    xs = (np.arange(m) + 0.5) * a
    pos = np.array([[x, y] for x in xs for y in xs])
    xi, g = scaled_rdf(pos, np.full(m * m, 0.5), np.array([m * a, m * a]), bin_width=0.01)
    height, where = first_peak(xi, g)
    assert where == pytest.approx(0.995, abs=1e-9)  # the bin [0.99, 1.00)
    # 2 nearest pairs per disk in one bin of width 0.01: g = count / ideal
    ideal = np.pi * (1.0**2 - 0.99**2) * m * m * (m * m - 1) / 2 / (m * a) ** 2
    assert height == pytest.approx(2 * m * m / ideal, rel=0.02)


def test_uncorrelated_configuration_in_3d_has_g_equal_one():
    # the analysis is not tied to 2D: the same normalisation in three dimensions
    rng = np.random.default_rng(7)
    n, box = 6000, np.array([20.0, 20.0, 20.0])
    pos = rng.uniform(0, 1, (n, 3)) * box
    radius = np.where(np.arange(n) < n // 2, 0.5, 0.3)
    xi, g = scaled_rdf(pos, radius, box, bin_width=0.1, xi_max=2.0)
    sel = xi > 0.8  # (0.0057 the error of the mean; measured 0.0053 over 20 draws)
    _assert_g_is_one(g[sel], _ideal_pairs(n, (0.5, 0.3), box, 0.1)[sel])


def test_resolved_bin_follows_the_overlap_and_uncovers_the_peak():
    """A compressed lattice: every nearest pair overlaps by the same scaled amount eps.  A
    fixed bin 100 times wider than eps caps g_+; the resolved bin (eps/RESOLVE_BINS) gives a
    peak higher by the ratio of the bin widths, i.e. g_+ ~ 1/<delta> as the physics says."""
    from analysis.run.contacts import find_contacts, remove_rattlers
    from analysis.run.rdf import RESOLVE_BINS, resolved_bin_width

    m = 20
    for eps in (1e-5, 4e-5):
        a = 1.0 / (1.0 + eps)  # 2r = 1: scaled overlap 1 - a
        xs = (np.arange(m) + 0.5) * a
        pos = np.array([[x, y] for x in xs for y in xs])
        radius = np.full(m * m, 0.5)
        box = np.array([m * a, m * a])
        c = find_contacts(pos, radius, box)
        keep, _ = remove_rattlers(len(pos), c.i, c.j)
        width = resolved_bin_width(c, keep, radius, cap=1e-3)
        # ten bins per mean scaled overlap (the value of RESOLVE_BINS, written out)
        assert RESOLVE_BINS == 10 and width == pytest.approx((1 - a) / 10, rel=1e-9)
        fixed = first_peak(*scaled_rdf(pos, radius, box, keep, 1e-3, 1.2))[0]
        resolved = first_peak(*scaled_rdf(pos, radius, box, keep, width, 1.2))[0]
        assert resolved / fixed == pytest.approx(1e-3 / width, rel=0.02)
    assert resolved_bin_width(c, np.zeros(len(pos), bool), radius, cap=1e-3) == 1e-3


def test_smoothed_peak_of_a_gaussian_is_its_convolved_height():
    from analysis.run.rdf import SMOOTH_BINS, first_peak, smoothed_peak

    bin_width, s = 1e-4, 10  # a peak of standard deviation s bins at xi = 0.99
    xi = np.arange(0.8 + bin_width / 2, 1.2, bin_width)
    g = 50.0 * np.exp(-0.5 * ((xi - 0.99) / (s * bin_width)) ** 2)
    # Gaussian * Gaussian: the height falls by s / sqrt(s^2 + k^2), k = SMOOTH_BINS
    expect = 50.0 * s / math.hypot(s, SMOOTH_BINS)
    assert smoothed_peak(xi, g) == pytest.approx(expect, rel=2e-3)
    # counting noise biases the largest bin high; the smoothed peak much less
    rng = np.random.default_rng(4)
    scale = 2.0  # counts per unit of g
    highs = [(first_peak(xi, n)[0], smoothed_peak(xi, n)) for n in (rng.poisson(g * scale) / scale for _ in range(200))]
    raw, smooth = np.mean(highs, axis=0)
    assert raw > 1.1 * 50.0 and abs(smooth - expect) < 0.03 * expect
