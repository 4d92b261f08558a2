"""Fits recover known amplitudes and exponents from synthetic data with noise."""

import numpy as np
import pytest

from analysis.core.fitting import fit_critical, fit_power_law, fit_power_tail, fit_stretched_exponential


def noisy(y, rel, seed):
    return y * np.exp(np.random.default_rng(seed).normal(0.0, rel, len(y)))


@pytest.mark.parametrize("amp,exponent", [(0.062, 1.039), (9.79, 0.551), (0.112, -0.96)])
def test_power_law_with_noise(amp, exponent):
    x = np.logspace(-5, -2, 25)
    fit = fit_power_law(x, noisy(amp * x**exponent, 0.03, 1))
    assert fit["exponent"] == pytest.approx(exponent, abs=3 * fit.errors["exponent"] + 1e-3)
    assert fit["A"] == pytest.approx(amp, rel=0.15)
    assert 0 < fit.errors["exponent"] < 0.02
    # the error estimate is honest: for many noise draws, |error| < 2 sigma in ~95 % of them
    hits = 0
    for seed in range(200):
        f = fit_power_law(x, noisy(amp * x**exponent, 0.03, 100 + seed))
        hits += abs(f["exponent"] - exponent) < 2 * f.errors["exponent"]
    assert 0.88 < hits / 200 < 0.99


def test_critical_law_recovers_phi_c():
    phi_c, b, mu = 0.847454, 0.247794, 1.006
    phi = phi_c + np.logspace(-4, -1.3, 20)
    fit = fit_critical(phi, noisy(b * (phi - phi_c) ** mu, 0.02, 7))
    assert fit["phi_c"] == pytest.approx(phi_c, abs=max(3 * fit.errors["phi_c"], 2e-5))
    assert fit["mu"] == pytest.approx(mu, abs=max(3 * fit.errors["mu"], 0.02))
    assert fit["B"] == pytest.approx(b, rel=0.1)


def test_critical_fit_needs_enough_points():
    with pytest.raises(ValueError, match=">= 4 points"):
        fit_critical([0.85, 0.86, 0.87], [1e-3, 2e-3, 3e-3])


@pytest.mark.parametrize("tau,beta", [(3.0, 0.7), (0.5, 1.3)])
def test_stretched_exponential_with_noise(tau, beta):
    t = np.logspace(-2, 2, 40)
    chi = np.exp(-((t / tau) ** beta))
    fit = fit_stretched_exponential(t, noisy(chi, 0.02, 3))
    assert fit["beta"] == pytest.approx(beta, rel=0.05)
    assert fit["tau"] == pytest.approx(tau, rel=0.05)


def test_power_tail_with_noise():
    t = np.logspace(0, 3, 30)
    chi = 0.8 * t**-2.541
    fit = fit_power_tail(t, noisy(chi, 0.05, 11), t_min=10.0)
    assert fit["alpha"] == pytest.approx(2.541, abs=0.05)
    assert fit.n_points == np.sum(t >= 10.0)


@pytest.mark.parametrize("n", [3, 4])
def test_power_tail_with_the_fewest_points(n):
    """Three points (no scatter estimate) and four (the first with one) both fit."""
    t = np.logspace(0, 1, n)
    fit = fit_power_tail(t, 0.3 * t**-2.5, t_min=1.0)
    assert fit["alpha"] == pytest.approx(2.5, rel=1e-12) and fit["C_L"] == pytest.approx(0.3)
    assert np.isnan(fit.errors["alpha"]) == (n == 3)


def test_stretched_exponential_window_is_chi_between_1e_3_and_0_99():
    """A relaxation curve that is a stretched exponential only for 1e-3 < chi < 0.99: an early
    shoulder at chi = 0.995 and, below 1e-3, a slower power-law tail.  The fit must take the
    stretched part, every point of it and nothing else (the window written out by hand)."""
    tau, beta = 10.0, 0.6
    t = np.logspace(-3, 4, 281)
    kww = np.exp(-((t / tau) ** beta))
    # the window in time: chi = 0.99 at t = tau (-ln 0.99)^(1/beta), 1e-3 at tau (ln 1e3)^(1/beta)
    t_in, t_out = tau * (-np.log(0.99)) ** (1 / beta), tau * np.log(1e3) ** (1 / beta)
    inside = (t > t_in) & (t < t_out)
    chi = np.where(t <= t_in, 0.995, np.where(inside, kww, 1e-3 * (t / t_out) ** -2.5))
    # points on both sides of both bounds: the shoulder within (0.99, 0.999), the tail within
    # (1e-4, 1e-3) and (1e-3, 1e-2) holds stretched points
    assert np.any((chi > 0.99) & (chi < 0.999)) and np.any((chi > 1e-4) & (chi < 1e-3))
    fit = fit_stretched_exponential(t, chi)
    assert fit.n_points == int(inside.sum())
    assert fit.values["tau"] == pytest.approx(tau, rel=1e-6)
    assert fit.values["beta"] == pytest.approx(beta, rel=1e-6)
