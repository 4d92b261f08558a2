"""Size distributions and their insertion (analysis/core/sizes.py), without LAMMPS."""

import math

import numpy as np
import pytest

from analysis.campaign.critical import size_dispersity
from analysis.core.physics import particle_volume
from analysis.core import sizes
from analysis.core.params import ParameterError, smallest_diameter, time_step, validate


def brute_force_min_gap(packing):
    """min over all pairs of |x_i - x_j| - (r_i + r_j), minimum image, O(n^2)."""
    d = packing.pos[:, None, :] - packing.pos[None, :, :]
    d -= packing.L * np.round(d / packing.L)
    dist = np.sqrt((d**2).sum(-1))
    gap = dist - 0.5 * (packing.diameter[:, None] + packing.diameter[None, :])
    np.fill_diagonal(gap, np.inf)
    return gap.min()


@pytest.mark.parametrize("dist", ["uniform", "lognormal"])
@pytest.mark.parametrize("R", [0.05, 0.2, 0.4])
def test_continuous_diameters_have_mean_one_and_the_asked_R(dist, R):
    d = np.array(sizes.diameters(dist, 4096, R=R))
    assert d.mean() == pytest.approx(1.0, abs=1e-14)
    assert np.all(np.diff(d) <= 0)  # largest first
    # the quantiles lose the tails beyond 1/(2N): R is approached from below as N grows
    r_small, r_large = sizes.relative_std(sizes.diameters(dist, 256, R=R)), sizes.relative_std(d)
    assert r_small < r_large <= R * (1 + 1e-9)
    assert r_large == pytest.approx(R, rel=2e-2 if dist == "lognormal" else 1e-6)


def test_uniform_quantiles_span_their_support_and_lognormal_is_skewed():
    u = np.array(sizes.diameters("uniform", 1000, R=0.3))
    half_width = math.sqrt(3) * 0.3
    assert u.max() == pytest.approx(1 + half_width * (1 - 1 / 1000), rel=1e-12)
    assert u.min() == pytest.approx(1 - half_width * (1 - 1 / 1000), rel=1e-12)
    g = np.array(sizes.diameters("lognormal", 1000, R=0.3))
    assert np.median(g) < 1.0 < g.max() - 1.0 + 1.0  # the median of a lognormal lies below its mean
    assert (g.max() - 1.0) > (1.0 - g.min())  # right-skewed


def test_bidisperse_and_mono_diameters():
    d = sizes.diameters("bidisperse", 10, rho=2.0, x_large=0.3)
    assert d == [1.0] * 3 + [0.5] * 7
    assert sizes.diameters("mono", 4, rho=2.0) == [1.0] * 4
    assert sizes.relative_std(sizes.diameters("mono", 4)) == 0.0


@pytest.mark.parametrize("rho", [1.2, 1.4, 2.4])
def test_R_of_a_50_50_mixture_is_eq_4(rho):
    d = sizes.diameters("bidisperse", 1000, rho=rho)
    assert sizes.relative_std(d) == pytest.approx(sizes.matching_R(rho), rel=1e-12)
    assert size_dispersity(rho) == pytest.approx(sizes.matching_R(rho), rel=1e-15)
    # R_poly = 0: a continuous distribution at the R of size ratio rho
    assert sizes.relative_std(sizes.diameters("uniform", 4096, rho=rho)) == pytest.approx(
        sizes.matching_R(rho), rel=1e-6
    )


@pytest.mark.parametrize(
    "dist,dim,phi0,phi",
    [
        ("uniform", 2, 0.40, 0.84),
        ("lognormal", 2, 0.40, 0.86),
        ("bidisperse", 2, 0.40, 0.84),
        ("lognormal", 3, 0.30, 0.64),
    ],
)
def test_insertion_has_no_overlap_fills_phi0_and_keeps_the_diameters(dist, dim, phi0, phi):
    sigma = np.array(sizes.diameters(dist, 300, R=0.3))
    p = sizes.insert(sigma, phi0, phi, seed=5, dim=dim)
    assert p.pos.shape == (300, dim)
    assert np.all((p.pos >= 0) & (p.pos < p.L))
    assert brute_force_min_gap(p) > 0  # every pair at its own distance r_i + r_j or more
    assert p.min_gap() == pytest.approx(brute_force_min_gap(p), rel=1e-12)
    fill = np.sum(particle_volume(p.diameter, dim)) / p.L**dim
    assert fill == pytest.approx(phi0, rel=1e-12)
    # diameters at insertion are the final ones times (phi0/phi)^(1/d), and in the box of phi
    assert p.diameter == pytest.approx(sigma * (phi0 / phi) ** (1 / dim), rel=1e-14)
    assert np.sum(particle_volume(sigma, dim)) / p.L**dim == pytest.approx(phi, rel=1e-12)


def test_insertion_is_seeded():
    sigma = sizes.diameters("lognormal", 200, R=0.2)
    a, b = sizes.insert(sigma, 0.4, 0.85, seed=11), sizes.insert(sigma, 0.4, 0.85, seed=11)
    c = sizes.insert(sigma, 0.4, 0.85, seed=12)
    assert np.array_equal(a.pos, b.pos)
    assert not np.allclose(a.pos, c.pos)


def test_insertion_uses_the_pair_distance_not_one_distance():
    """Small disks fill the gaps between large ones: a single distance (the largest pair's)
    could not place this mixture at phi0 = 0.5, the per-pair distances can."""
    sigma = sizes.diameters("bidisperse", 400, rho=4.0, x_large=0.1)
    p = sizes.insert(sigma, 0.50, 0.84, seed=1)
    assert brute_force_min_gap(p) > 0
    d0 = p.diameter
    # a pair of small disks closer than the large-large distance exists: per-pair distances
    small = d0 < d0.max()
    dd = p.pos[small][:, None] - p.pos[small][None]
    dd -= p.L * np.round(dd / p.L)
    dist = np.sqrt((dd**2).sum(-1)) + np.eye(small.sum()) * 1e9
    assert dist.min() < d0.max()


def test_insertion_fails_with_a_message_naming_the_limits():
    sigma = sizes.diameters("mono", 200)
    with pytest.raises(sizes.InsertionError, match=r"N = 200.*maxtry = 20.*phi0 = 0.6"):
        sizes.insert(sigma, 0.6, 0.84, seed=1, maxtry=20)


def test_data_file_round_trip(tmp_path):
    p = sizes.insert(sizes.diameters("uniform", 50, R=0.25), 0.35, 0.84, seed=2)
    sizes.write_data(tmp_path / "insert.data", p)
    q = sizes.read_data(tmp_path / "insert.data")
    assert np.array_equal(p.pos, q.pos) and np.array_equal(p.diameter, q.diameter)
    assert q.L == p.L
    assert not (tmp_path / "insert.data.tmp").exists()
    assert (
        sizes.main(
            [
                "--dist",
                "lognormal",
                "--R",
                "0.2",
                "--N",
                "40",
                "--phi0",
                "0.4",
                "--phi",
                "0.85",
                "--seed",
                "3",
                "--out",
                str(tmp_path / "b.data"),
            ]
        )
        == 0
    )
    assert (
        sizes.main(
            [
                "--dist",
                "lognormal",
                "--R",
                "0.2",
                "--N",
                "40",
                "--phi0",
                "0.7",
                "--phi",
                "0.85",
                "--seed",
                "3",
                "--maxtry",
                "5",
                "--out",
                str(tmp_path / "c.data"),
            ]
        )
        == 2
    )
    assert not (tmp_path / "c.data").exists()


def test_time_step_is_that_of_the_smallest_particles():
    p = validate({"dist": "lognormal", "R_poly": 0.3, "N": 512})
    d_min = min(sizes.diameters("lognormal", 512, R=0.3))
    assert smallest_diameter(p) == d_min
    q = validate({"dist": "bidisperse", "rho": 1.0 / d_min, "N": 512})
    assert time_step(p) == pytest.approx(time_step(q), rel=1e-12)  # the same smallest mass
    assert time_step(validate({"dist": "mono"})) > time_step(validate({"dist": "bidisperse"}))
    # 3D: sphere masses sigma^3, so the smallest collision is shorter than with discs
    assert time_step(validate({"dim": 3, "phi0": 0.3})) < time_step(validate({}))


@pytest.mark.parametrize(
    "values,expect",
    [
        ({"dist": "poly"}, "DIST (dist) = 'poly': one of bidisperse, mono, uniform, lognormal"),
        ({"dist": "uniform", "R_poly": 0.58}, "POLY_R (R_poly) = 0.58 is outside the allowed range"),
        ({"dist": "uniform", "R_poly": 0.0, "rho": 1.0}, "needs R > 0"),
        ({"dist": "lognormal", "pair": "granular"}, "DIST = lognormal needs PAIR = disk"),
        ({"x_large": 0.3, "N": 256}, "N x XL must be a whole number"),
        ({"x_large": 1.0}, "XL (x_large) = 1.0 is outside the allowed range (0, 1)"),
        ({"dim": 3, "phi0": 0.4}, "PHI0 (phi0) = 0.4 with DIM = 3: allowed range (0, 0.3]"),
        ({"dim": 4}, "DIM (dim) = 4 is outside the allowed range [2, 3]"),
        (
            {"insert_file": "x.data"},
            "only runs in mean units (DIST = uniform or lognormal, or UNITS = mean) read an insertion file",
        ),
        ({"unit_length": "small"}, "UNITS (unit_length) = 'small': one of auto, large, mean"),
        (
            {"dist": "uniform", "unit_length": "large"},
            "UNITS (unit_length) = large with DIST = uniform: a continuous distribution has no",
        ),
        (
            {"unit_length": "mean", "pair": "granular"},
            "DIST = bidisperse needs PAIR = disk in mean units (UNITS = mean)",
        ),
        (
            {"dist": "mono", "R_poly": 0.2},
            "POLY_R (R_poly) = 0.2 with DIST = mono: only DIST = uniform or lognormal use it",
        ),
        ({"dist": "bidisperse", "R_poly": 0.2}, "POLY_R (R_poly) = 0.2 with DIST = bidisperse"),
        (
            {"dist": "lognormal", "x_large": 0.3},
            "XL (x_large) = 0.3 with DIST = lognormal: only DIST = bidisperse uses it",
        ),
        # R_poly = 0 takes the R of rho: (10 - 1)/(10 + 1) = 0.82, above POLY_R's range
        ({"dist": "lognormal", "rho": 10.0}, "would take the R of RHO, 0.8182, above POLY_R's allowed range [0, 0.5]"),
    ],
)
def test_bad_size_parameters_are_named(values, expect):
    with pytest.raises(ParameterError) as err:
        validate(values)
    assert expect in str(err.value)


def test_bidisperse_R_follows_its_number_fraction():
    """R (Eq. 4) of x large of diameter 1 and 1 - x small of 1/rho, against the sample's."""
    for rho, x in ((1.4, 0.5), (2.0, 0.25), (2.4, 0.8), (1.2, 0.1)):
        n = 1000
        sigma = sizes.diameters("bidisperse", n, rho=rho, x_large=x)
        assert sizes.dispersity("bidisperse", rho, x_large=x) == pytest.approx(sizes.relative_std(sigma), rel=1e-12)
    assert sizes.dispersity("bidisperse", 2.0) == pytest.approx(1.0 / 3.0, rel=1e-15)


@pytest.mark.parametrize("dist", ["bidisperse", "mono", "uniform", "lognormal"])
def test_mean_units_give_every_distribution_mean_diameter_one(dist):
    sigma = sizes.diameters(dist, 256, rho=2.0, units="mean")
    assert sum(sigma) / 256 == pytest.approx(1.0, abs=1e-14)
    if dist == "bidisperse":  # 50:50 at rho = 2: 4/3 and 2/3, ratio 2
        assert sorted(set(round(d, 12) for d in sigma)) == [round(2 / 3, 12), round(4 / 3, 12)]
    large = sizes.diameters(dist, 256, rho=2.0, units="auto")
    # the units rescale, they do not change the shape: R is the same in both
    assert sizes.relative_std(sigma) == pytest.approx(sizes.relative_std(large), abs=1e-14)
    assert sizes.inserted_by_workflow(dist, "mean")
    assert sizes.inserted_by_workflow(dist, "auto") == (dist in sizes.CONTINUOUS)


def test_mean_units_time_step_is_that_of_the_smallest_of_the_mean_unit_diameters():
    """rho = 2, 50:50 in mean units: the small disks are 2/3 (not 1/2), so dt is longer."""
    large = validate({"rho": 2.0})
    mean = validate({"rho": 2.0, "unit_length": "mean"})
    assert smallest_diameter(large) == pytest.approx(0.5)
    assert smallest_diameter(mean) == pytest.approx(2.0 / 3.0, rel=1e-14)
    # t_c ~ sqrt(m) ~ sigma (disc masses): the ratio of the smallest diameters
    assert time_step(mean) / time_step(large) == pytest.approx(4.0 / 3.0, rel=1e-3)


def test_bidisperse_data_file_keeps_large_and_small_types(tmp_path):
    sigma = sizes.diameters("bidisperse", 64, rho=1.4, units="mean")
    packing = sizes.insert(sigma, 0.3, 0.85, seed=3)
    types = sizes.particle_types("bidisperse", 64)
    sizes.write_data(tmp_path / "b.data", packing, types=types)
    assert sizes.read_types(tmp_path / "b.data") == types == [1] * 32 + [2] * 32
    back = sizes.read_data(tmp_path / "b.data")
    # the large particles (type 1) are the large diameters
    assert np.all(back.diameter[:32] > back.diameter[32:])
    assert back.min_gap() >= 0.0
