"""Finite-size and growth-rate corrections of the jamming point, and their extrapolation.

* finite size: phi_c(N) = phi_inf - a N^(-omega) (omega free).  For the 2D bidisperse
  packings the literature expects omega = 1/(nu d) with nu ~ 0.7 (O'Hern et al. 2003), i.e.
  omega ~ 0.71 in d = 2;
* growth rate: phi_c(g_r) = phi_0 - b g_r^c (c free): a slower growth jams denser; where c is
  not resolved, its first order in c, phi_1 - s ln g_r;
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

from analysis.core.fitting import Fit

__all__ = [
    "ScalingFit",
    "finite_size_form",
    "rate_form",
    "fit_finite_size",
    "fit_rate",
    "predict",
    "predict_change",
    "pooled_scatter_errors",
    "rate_log_form",
    "fit_rate_log",
    "log_size_form",
    "fit_log_size",
    "OMEGA_LITERATURE",
]

#: 1/(nu d) with nu ~ 0.7 in d = 2 (O'Hern et al. 2003).
OMEGA_LITERATURE = 1.0 / (0.7 * 2)


@dataclass
class ScalingFit(Fit):
    """A weighted fit: also the parameter covariance and chi^2 per degree of freedom (nan
    with as many parameters as points)."""

    covariance: list = field(default_factory=list)
    chi2_dof: float = math.nan
    #: parameters held fixed (not fitted, no error), passed to the form by name
    fixed: dict = field(default_factory=dict)
    #: the law fitted (finite_size_form, rate_form or rate_log_form)
    form: object = None


def finite_size_form(n, phi_inf, a, omega):
    """phi_c(N) = phi_inf - a N^(-omega)."""
    return phi_inf - a * np.asarray(n, float) ** (-omega)


def rate_form(g, phi_0, b, c):
    """phi_c(g_r) = phi_0 - b g_r^c."""
    return phi_0 - b * np.asarray(g, float) ** c


def rate_log_form(g, phi_1, s):
    """phi_c(g_r) = phi_1 - s ln g_r: the rate form to first order in c (g^c ~ 1 + c ln g,
    phi_1 = phi_0 - b, s = b c), for a slice whose exponent c is not resolved."""
    return phi_1 - s * np.log(np.asarray(g, float))


def _fit(form, x, y, err, p0, names, bounds, min_points=3, fixed=None) -> ScalingFit:
    fixed = dict(fixed or {})
    x, y, err = (np.asarray(v, float) for v in (x, y, err))
    ok = np.isfinite(x) & np.isfinite(y) & np.isfinite(err) & (err > 0)
    x, y, err = x[ok], y[ok], err[ok]
    if len(x) < min_points:
        raise ValueError(f"{form.__name__} needs >= {min_points} points with errors, got {len(x)}")

    def model(xv, *params):
        return form(xv, *params, **fixed)

    popt, pcov = curve_fit(model, x, y, p0=p0, sigma=err, absolute_sigma=True, bounds=bounds, maxfev=20000)
    resid = (y - model(x, *popt)) / err
    errors = np.sqrt(np.clip(np.diag(pcov), 0, None))
    dof = len(x) - len(popt)
    return ScalingFit(
        dict(zip(names, map(float, popt))),
        dict(zip(names, map(float, errors))),
        len(x),
        float(np.sqrt(np.mean(resid**2))),
        pcov.tolist(),
        float(np.sum(resid**2) / dof) if dof > 0 else math.nan,
        fixed,
        form,
    )


def fit_finite_size(n, phi_c, err, omega=None, limits=(0.5, 1.0)) -> Fit:
    """phi_inf, a, omega of phi_c(N) = phi_inf - a N^-omega, weighted by ``err``; with
    ``omega`` given, only phi_inf and a are fitted (from >= 2 points) at that omega.
    ``limits``: the range of phi_inf (an area fraction's by default; any quantity's
    x_inf of the same form, e.g. an exponent's, with its own)."""
    n, phi_c = np.asarray(n, float), np.asarray(phi_c, float)
    lo, hi = limits
    start = float(np.clip(np.max(phi_c) + 0.005, lo, hi))
    if omega is not None:
        if not 0.05 <= omega <= 3.0:
            raise ValueError(f"omega = {omega} is outside 0.05 ... 3")
        return _fit(
            finite_size_form,
            n,
            phi_c,
            err,
            (start, 0.05),
            ("phi_inf", "a"),
            ([lo, -10.0], [hi, 10.0]),
            min_points=2,
            fixed={"omega": float(omega)},
        )
    p0 = (start, 0.05, 0.7)
    return _fit(finite_size_form, n, phi_c, err, p0, ("phi_inf", "a", "omega"), ([lo, -10.0, 0.05], [hi, 10.0, 3.0]))


def pooled_scatter_errors(sizes, per_packing, resolution, exponent=0.5):
    """Standard errors of the mean phi_c of each point from the seed scatter pooled over the
    points, instead of each point's own few seeds.

    The scatter of phi_c between packings of N disks is modelled as s (N / N_0)^-exponent
    (exponent 1/2, a central-limit assumption: phi_c of a packing averages over ~N regions; a
    width falling like N^-1/(nu d) = N^-0.71 would give smaller errors at large N, so 1/2 is
    the cautious choice; 0 for points at one N).  s^2 is the pooled variance
    sum_i sum_k (phi_ik - mean_i)^2 (N_i / N_0)^(2 exponent) / sum_i (n_i - 1).  The error of
    point i adds the grid's resolution (bracket width / sqrt 12 per packing) in quadrature:
    sqrt((s^2 (N_0 / N_i)^(2 exponent) + resolution_i^2 / 12) / n_i).

    Parameters
    ----------
    sizes : sequence of float
        N of each point (N_0 is the first).
    per_packing : sequence of sequence of float
        phi_c of each packing (seed) of each point.
    resolution : sequence of float
        the bracket width (grid step) of each point.
    exponent : float
        the scatter's power of N.

    Returns
    -------
    errors : numpy.ndarray
        one standard error per point (nan where a point has no packing).
    s : float
        the pooled scatter at N_0 (nan without a point of >= 2 packings).
    dof : int
        the degrees of freedom of s.
    """
    sizes = np.asarray(sizes, float)
    n0 = sizes[0]
    squares, dof = 0.0, 0
    for size, values in zip(sizes, per_packing):
        values = np.asarray(values, float)
        if len(values) >= 2:
            squares += float(np.sum((values - values.mean()) ** 2)) * (size / n0) ** (2 * exponent)
            dof += len(values) - 1
    s2 = squares / dof if dof else math.nan
    errors = np.array(
        [
            math.sqrt((s2 * (n0 / size) ** (2 * exponent) + step**2 / 12) / len(v)) if len(v) else math.nan
            for size, v, step in zip(sizes, per_packing, resolution)
        ]
    )
    return errors, math.sqrt(s2), dof


def fit_rate(g, phi_c, err) -> Fit:
    """phi_0, b, c of phi_c(g_r) = phi_0 - b g_r^c, weighted by ``err``."""
    g, phi_c = np.asarray(g, float), np.asarray(phi_c, float)
    p0 = (float(np.max(phi_c)) + 0.002, 0.05, 0.5)
    return _fit(rate_form, g, phi_c, err, p0, ("phi_0", "b", "c"), ([0.5, -10.0, 0.05], [1.0, 10.0, 3.0]))


def log_size_form(n, c, s):
    """c + s ln N: an extreme value (the largest of ~N overlaps with an exponential tail)."""
    return c + s * np.log(np.asarray(n, float))


def fit_log_size(n, y, err) -> Fit:
    """c, s of y(N) = c + s ln N (:func:`log_size_form`), weighted by ``err``, from >= 3
    points."""
    n, y = np.asarray(n, float), np.asarray(y, float)
    return _fit(
        log_size_form, n, y, err, (float(np.mean(y)), 0.0), ("c", "s"), ([-1e3, -1e3], [1e3, 1e3]), min_points=3
    )


def fit_rate_log(g, phi_c, err) -> Fit:
    """phi_1, s of phi_c(g_r) = phi_1 - s ln g_r (:func:`rate_log_form`), weighted by ``err``,
    from >= 2 points."""
    g, phi_c = np.asarray(g, float), np.asarray(phi_c, float)
    return _fit(
        rate_log_form,
        g,
        phi_c,
        err,
        (float(np.mean(phi_c)), 0.0),
        ("phi_1", "s"),
        ([0.5, -1.0], [1.0, 1.0]),
        min_points=2,
    )


def _value_and_gradient(form, fit: Fit, x):
    """form at x with the fitted parameters, and its gradient in them (central differences)."""
    p = np.array(list(fit.values.values()), float)
    fixed = getattr(fit, "fixed", {}) or {}
    value = float(form(x, *p, **fixed))
    grad = np.zeros_like(p)
    for k in range(len(p)):
        h = 1e-6 * max(abs(p[k]), 1e-3)
        up, down = p.copy(), p.copy()
        up[k] += h
        down[k] -= h
        grad[k] = (form(x, *up, **fixed) - form(x, *down, **fixed)) / (2 * h)
    return value, grad


def predict(form, fit: Fit, x) -> tuple[float, float]:
    """(value, standard error) of ``form`` at ``x`` with the fitted parameters (delta method;
    the fit's fixed parameters passed by name, without error)."""
    value, grad = _value_and_gradient(form, fit, x)
    cov = np.asarray(fit.covariance, float)
    return value, float(math.sqrt(max(grad @ cov @ grad, 0.0)))


def predict_change(form, fit: Fit, x_from, x_to) -> tuple[float, float]:
    """(value, standard error) of form(x_to) - form(x_from): the correction the fitted law
    makes between two settings, its error from the parameter covariance (delta method on the
    difference, so the parameters' common uncertainty cancels)."""
    v0, g0 = _value_and_gradient(form, fit, x_from)
    v1, g1 = _value_and_gradient(form, fit, x_to)
    grad, cov = g1 - g0, np.asarray(fit.covariance, float)
    return v1 - v0, float(math.sqrt(max(grad @ cov @ grad, 0.0)))
