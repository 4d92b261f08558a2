"""The convention tests of A_+ and mu on synthetic packings with known answers."""

import numpy as np
import pytest

from analysis.campaign.conventions import g_plus_conventions, mu_bias, mu_conventions

DPHI = np.array([1.25e-4, 3.75e-4, 8.75e-4, 1.9e-3, 3.9e-3, 1e-2, 3e-2])


def _packings(mu=1.0, b=0.25, half=1.25e-4, seeds=(1, 2, 3, 4, 5, 6), rng=None):
    """Runs at midpoint delta phi DPHI of packings whose true phi_c lies off the midpoint."""
    rng = rng or np.random.default_rng(0)
    runs, brackets = [], {}
    for seed in seeds:
        mid = 0.843 + 1e-3 * seed
        true = mid + rng.uniform(-half, half)
        brackets[("1.4", seed)] = (mid - half, mid + half)
        for d in DPHI:
            phi = mid + d
            runs.append(
                {
                    "rho_key": "1.4",
                    "phi": phi,
                    "seed": seed,
                    "dphi": d,
                    "mean_overlap": b * (phi - true) ** mu,
                    "stop_reason": "ku_stop",
                }
            )
    return {"1.4": runs}, brackets


def test_floating_phi_c_within_its_bracket_recovers_mu():
    """Over 20 draws of the true phi_c (uniform in each bracket): the midpoint fit is off by
    the runs nearest phi_c; the floated fit lowers the rms of every draw (its descent starts
    at the midpoints) and the error of mu on average; the floor above 4 half-widths more.
    One draw decides nothing: the midpoint's error is within 0.01 in 1 draw of 5, and the
    floated fit (a coordinate descent on a grid of 1/20 of a bracket) is the worse one in 1 of
    6.  The bounds are those of the means of 20 draws: over 200 draws |mu - 1| averaged
    0.054 (default), 0.027 (floated), 0.007 (floor); resampled 20 at a time, the mean of the
    default stays above 0.0275, the floated/default ratio of the means below 1 and the
    floor/default ratio below 0.25, each but once in 1e3 to 1e4."""
    errors = {"default": [], "phi_c floated": [], "delta phi floor": []}
    for draw in range(20):
        per_rho, brackets = _packings(rng=np.random.default_rng(draw))
        fits = mu_conventions(per_rho, brackets)
        assert fits["phi_c floated"]["rms"] <= fits["default"]["rms"]
        for name, e in errors.items():
            e.append(abs(fits[name]["exponent"] - 1))
    mean = {name: float(np.mean(e)) for name, e in errors.items()}
    assert mean["default"] > 0.02
    assert mean["phi_c floated"] < mean["default"]
    assert mean["delta phi floor"] < 0.5 * mean["default"]
    # the relaxed-only fit drops the runs cut at TMAX
    cut = {"1.4": [r | {"stop_reason": "tmax"} if r["dphi"] < 1e-3 else r for r in per_rho["1.4"]]}
    assert mu_conventions(cut, brackets)["relaxed only"]["n_points"] == sum(r["dphi"] >= 1e-3 for r in per_rho["1.4"])


def test_midpoint_estimator_biases_mu_up_not_down():
    # a bracket's half-width h puts the true delta phi of a run at midpoint distance d
    # uniformly in (d - h, d + h); E[log(d + s)] < log d (Jensen), most at the smallest d,
    # so the log-log slope steepens: mu is biased up
    packings = {s: DPHI for s in range(6)}
    none = mu_bias(packings, {s: 0.0 for s in packings}, mu_true=1.0, draws=100)
    assert abs(none["bias"]) < 3 * none["sd"] / np.sqrt(100) + 1e-3
    wide = mu_bias(packings, {s: 1.25e-4 for s in packings}, mu_true=1.0, draws=100)
    assert wide["bias"] > 5 * wide["sd"] / np.sqrt(100)


def test_diameter_normalisation_divides_a_plus_by_four():
    rng = np.random.default_rng(1)
    delta = np.logspace(-4, -2, 10)
    runs = [
        {
            "mean_overlap": d,
            "g_plus": 0.45 * d**-0.98 * np.exp(rng.normal(0, 0.02)),
            "g_plus_smoothed": 0.40 * d**-0.98,
            "g_plus_fixed_bin": 30.0,
        }
        for d in delta
    ]
    fits = g_plus_conventions({"1.4": runs})
    a_res, _ = fits["resolved"]["amplitudes"]["1.4"]
    a_dia, _ = fits["diameters"]["amplitudes"]["1.4"]
    assert a_dia == pytest.approx(a_res / 4, rel=1e-12)
    assert fits["diameters"]["exponent"] == pytest.approx(fits["resolved"]["exponent"], rel=1e-12)
    assert fits["smoothed"]["exponent"] == pytest.approx(0.98, rel=1e-9)
    assert fits["fixed bin"]["exponent"] == pytest.approx(0.0, abs=1e-9)


def test_local_exponents_per_decade_of_delta_phi():
    """<delta> a broken power law in delta phi: slope 1.2 below 1e-3, 1.0 from 1e-3 to 1e-2,
    0.9 above (continuous); p/k_n = 3 <delta>^1.04, z - 4 = 9 <delta>^0.55, g_+ = 0.4
    <delta>^-0.96, delta_m = 3 <delta>^0.98 exactly.  Each decade's fit finds its own slope."""
    from analysis.campaign.conventions import exponent_windows

    def overlap(d):
        if d < 1e-3:
            return 0.25 * 1e-3 * (d / 1e-3) ** 1.2
        if d < 1e-2:
            return 0.25 * d
        return 0.25 * 1e-2 * (d / 1e-2) ** 0.9

    per_rho = {}
    for k, rho in enumerate(("1.4", "2.0")):
        runs = []
        for d in np.logspace(-3.9, -1.1, 29):
            o = (1 + k) * overlap(d)  # a different amplitude per size ratio
            runs.append(
                {
                    "dphi": float(d),
                    "mean_overlap": o,
                    "p_over_kn": 3 * o**1.04,
                    "z": 4 + 9 * o**0.55,
                    "g_plus": 0.4 * o**-0.96,
                    "max_overlap": 3 * o**0.98,
                }
            )
        per_rho[rho] = runs
    w = exponent_windows(per_rho)
    assert w["mu"]["1e-04..1e-03"]["exponent"] == pytest.approx(1.2, abs=1e-9)
    assert w["mu"]["1e-03..1e-02"]["exponent"] == pytest.approx(1.0, abs=1e-9)
    assert w["mu"]["1e-02..1e-01"]["exponent"] == pytest.approx(0.9, abs=1e-9)
    assert 0.9 < w["mu"]["all"]["exponent"] < 1.2
    for name, value in (("psi", 1.04), ("zeta", 0.55), ("eta_plus", 0.96), ("lambda", 0.98)):
        for window, fit in w[name].items():
            if window == "1e-05..1e-04":  # no point below delta phi = 1.26e-4: no fit
                assert "exponent" not in fit
                continue
            assert fit["exponent"] == pytest.approx(value, abs=1e-9), (name, window)


def test_amplitudes_at_fixed_exponents():
    from analysis.campaign.conventions import amplitudes_at_exponents

    d = np.logspace(-4, -1.5, 12)
    o = 0.3 * d**1.1  # <delta> with mu = 1.1, so B at the paper's mu = 1.0 is 0.3 d^0.1
    runs = [
        {
            "dphi": float(x),
            "mean_overlap": float(y),
            "p_over_kn": 3 * y**1.04,
            "z": 4 + 9 * y**0.55,
            "g_plus": 0.4 * y**-0.96,
            "max_overlap": 3 * y**0.98,
        }
        for x, y in zip(d, o)
    ]
    exps = {"mu": 1.0, "psi": 1.04, "zeta": 0.55, "eta_plus": 0.96, "lambda": 0.98}
    got = amplitudes_at_exponents({"1.4": runs}, exps)
    # the exact exponents give their amplitudes with no scatter
    for amp, value in (("A_p_over_kn", 3.0), ("A_z", 9.0), ("A_plus", 0.4), ("A_m", 3.0)):
        a, err = got[amp]["1.4"]
        assert a == pytest.approx(value, rel=1e-9) and err == pytest.approx(0, abs=1e-9)
    # mu off by 0.1: B = 0.3 x geometric mean of d^0.1
    a, err = got["B_delta"]["1.4"]
    assert a == pytest.approx(0.3 * np.exp(0.1 * np.log(d).mean()), rel=1e-9) and err > 0
