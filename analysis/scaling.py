"""Finite-size and growth-rate corrections of the jamming point, and their extrapolation.

* finite size: phi_c(N) = phi_inf - a N^(-omega) (omega free).  For the 2D bidisperse
  packings the literature expects omega = 1/(nu d) with nu ~ 0.7 (O'Hern et al. 2003), i.e.
  omega ~ 0.71 in d = 2;
* growth rate: phi_c(g_r) = phi_0 - b g_r^c (c free): a slower growth jams denser;
* extrapolation to the paper's N = 32768 and g_r = 1e-4, assuming the two corrections add:
  phi_c(N, g_r) = phi_c(N_0, g_0) + [phi_N(N) - phi_N(N_0)] + [phi_g(g_r) - phi_g(g_0)].

Each fit weights the points by their standard errors (``absolute_sigma``: the covariance is
that of the measured errors, not rescaled, so a fit with as many parameters as points still
has errors); an extrapolated value's error comes from the parameter covariance by the delta
method (numerical gradient).
"""
from __future__ import annotations

import math

import numpy as np
from scipy.optimize import curve_fit

from dataclasses import dataclass, field

from .fitting import Fit

__all__ = ["ScalingFit", "finite_size_form", "rate_form", "fit_finite_size", "fit_rate", "predict",
           "OMEGA_LITERATURE"]

#: 1/(nu d) with nu ~ 0.7 in d = 2 (O'Hern et al. 2003).
OMEGA_LITERATURE = 1.0 / (0.7 * 2)


@dataclass
class ScalingFit(Fit):
    """A weighted fit: also the parameter covariance and chi^2 per degree of freedom (nan
    with as many parameters as points)."""

    covariance: list = field(default_factory=list)
    chi2_dof: float = math.nan


def finite_size_form(n, phi_inf, a, omega):
    """phi_c(N) = phi_inf - a N^(-omega)."""
    return phi_inf - a * np.asarray(n, float) ** (-omega)


def rate_form(g, phi_0, b, c):
    """phi_c(g_r) = phi_0 - b g_r^c."""
    return phi_0 - b * np.asarray(g, float) ** c


def _fit(form, x, y, err, p0, names, bounds, min_points=3) -> ScalingFit:
    x, y, err = (np.asarray(v, float) for v in (x, y, err))
    ok = np.isfinite(x) & np.isfinite(y) & np.isfinite(err) & (err > 0)
    x, y, err = x[ok], y[ok], err[ok]
    if len(x) < min_points:
        raise ValueError(f"{form.__name__} needs >= {min_points} points with errors, got {len(x)}")
    popt, pcov = curve_fit(form, x, y, p0=p0, sigma=err, absolute_sigma=True, bounds=bounds,
                           maxfev=20000)
    resid = (y - form(x, *popt)) / err
    errors = np.sqrt(np.clip(np.diag(pcov), 0, None))
    dof = len(x) - len(popt)
    return ScalingFit(dict(zip(names, map(float, popt))), dict(zip(names, map(float, errors))),
                      len(x), float(np.sqrt(np.mean(resid ** 2))), pcov.tolist(),
                      float(np.sum(resid ** 2) / dof) if dof > 0 else math.nan)


def fit_finite_size(n, phi_c, err) -> Fit:
    """phi_inf, a, omega of phi_c(N) = phi_inf - a N^-omega, weighted by ``err``."""
    n, phi_c = np.asarray(n, float), np.asarray(phi_c, float)
    p0 = (float(np.max(phi_c)) + 0.005, 0.05, 0.7)
    return _fit(finite_size_form, n, phi_c, err, p0, ("phi_inf", "a", "omega"),
                ([0.5, -10.0, 0.05], [1.0, 10.0, 3.0]))


def fit_rate(g, phi_c, err) -> Fit:
    """phi_0, b, c of phi_c(g_r) = phi_0 - b g_r^c, weighted by ``err``."""
    g, phi_c = np.asarray(g, float), np.asarray(phi_c, float)
    p0 = (float(np.max(phi_c)) + 0.002, 0.05, 0.5)
    return _fit(rate_form, g, phi_c, err, p0, ("phi_0", "b", "c"),
                ([0.5, -10.0, 0.05], [1.0, 10.0, 3.0]))


def predict(form, fit: Fit, x) -> tuple[float, float]:
    """(value, standard error) of ``form`` at ``x`` with the fitted parameters (delta method)."""
    p = np.array(list(fit.values.values()), float)
    cov = np.asarray(fit.covariance, float)
    value = float(form(x, *p))
    grad = np.zeros_like(p)
    for k in range(len(p)):
        h = 1e-6 * max(abs(p[k]), 1e-3)
        up, down = p.copy(), p.copy()
        up[k] += h
        down[k] -= h
        grad[k] = (form(x, *up) - form(x, *down)) / (2 * h)
    return value, float(math.sqrt(max(grad @ cov @ grad, 0.0)))
