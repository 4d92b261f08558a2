"""Fits of the paper's scaling laws, with uncertainties.

* power laws y = A x^e (Eqs. 6-9, 12, and tau ~ <delta>^-kappa, beta ~ <delta>^-nu): least
  squares on log y against log x;
* the critical law <delta> = B (phi - phi_c)^mu (Eq. 5) with phi_c free;
* the stretched exponential chi(t) = exp(-(t/tau)^beta) (Eq. 11).

Uncertainties are one standard error from the covariance of the least-squares fit, scaled by
the residual scatter (as ``scipy.optimize.curve_fit`` does with ``absolute_sigma=False``).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
from scipy.optimize import curve_fit

__all__ = ["Fit", "fit_power_law", "fit_critical", "fit_stretched_exponential", "fit_power_tail"]


@dataclass
class Fit:
    """Result of a fit: ``values`` and ``errors`` by parameter name, the number of points and
    the rms residual (in the fitted variable, e.g. log y)."""

    values: dict
    errors: dict
    n_points: int
    rms_residual: float

    def __getitem__(self, name):
        return self.values[name]

    def as_dict(self):
        return asdict(self)


def _clean(x, y):
    x, y = np.asarray(x, float), np.asarray(y, float)
    ok = np.isfinite(x) & np.isfinite(y) & (x > 0) & (y > 0)
    return x[ok], y[ok]


def fit_power_law(x, y, min_points=3) -> Fit:
    """y = A x^exponent by linear least squares on (log x, log y)."""
    x, y = _clean(x, y)
    if len(x) < min_points:
        raise ValueError(f"power-law fit needs >= {min_points} positive points, got {len(x)}")
    lx, ly = np.log(x), np.log(y)
    # polyfit returns the covariance only when asked for it (and needs > 3 points for it)
    coef, cov = np.polyfit(lx, ly, 1, cov=True) if len(x) > 3 else (np.polyfit(lx, ly, 1), None)
    slope, intercept = coef
    resid = ly - (slope * lx + intercept)
    if len(x) > 3:
        err_slope, err_icpt = np.sqrt(np.diag(cov))
    else:  # exactly determined or one degree of freedom: no scatter estimate
        err_slope = err_icpt = float("nan")
    amp = float(np.exp(intercept))
    return Fit(
        {"A": amp, "exponent": float(slope)},
        {"A": float(amp * err_icpt), "exponent": float(err_slope)},
        len(x),
        float(np.sqrt(np.mean(resid**2))),
    )


def fit_critical(phi, y, phi_c_guess=None, min_points=4) -> Fit:
    """y = B (phi - phi_c)^mu with B, phi_c, mu free (least squares on log y).

    Only points with y > 0 are used; phi_c is kept below the smallest of their phi.
    """
    phi, y = np.asarray(phi, float), np.asarray(y, float)
    ok = np.isfinite(phi) & np.isfinite(y) & (y > 0)
    phi, y = phi[ok], y[ok]
    if len(phi) < min_points:
        raise ValueError(f"critical fit needs >= {min_points} points with y > 0, got {len(phi)}")
    upper = phi.min() - 1e-9
    if phi_c_guess is None or phi_c_guess >= upper:
        phi_c_guess = phi.min() - 0.1 * (np.ptp(phi) + 1e-6)

    def model(p, log_b, phi_c, mu):
        return log_b + mu * np.log(np.clip(p - phi_c, 1e-300, None))

    start = [np.log(np.median(y / np.maximum(phi - phi_c_guess, 1e-12))), phi_c_guess, 1.0]
    popt, pcov = curve_fit(
        model, phi, np.log(y), p0=start, bounds=([-np.inf, phi.min() - 0.5, 0.05], [np.inf, upper, 5.0]), maxfev=20000
    )
    resid = np.log(y) - model(phi, *popt)
    err = np.sqrt(np.diag(pcov)) if len(phi) > 3 else np.full(3, np.nan)
    b = float(np.exp(popt[0]))
    return Fit(
        {"B": b, "phi_c": float(popt[1]), "mu": float(popt[2])},
        {"B": float(b * err[0]), "phi_c": float(err[1]), "mu": float(err[2])},
        len(phi),
        float(np.sqrt(np.mean(resid**2))),
    )


def fit_stretched_exponential(t, chi, chi_range=(1e-3, 0.99)) -> Fit:
    """chi(t) = exp(-(t/tau)^beta), fitted to the points with chi in ``chi_range``.

    Least squares on ln chi = -(t/tau)^beta (relative deviations of chi count the same at
    every level), started from the straight line ln(-ln chi) = beta ln t - beta ln tau.
    """
    t, chi = np.asarray(t, float), np.asarray(chi, float)
    ok = np.isfinite(t) & np.isfinite(chi) & (t > 0) & (chi > chi_range[0]) & (chi < chi_range[1])
    t, chi = t[ok], chi[ok]
    if len(t) < 3:
        raise ValueError(f"stretched-exponential fit needs >= 3 points with chi in {chi_range}")
    beta0, icpt0 = np.polyfit(np.log(t), np.log(-np.log(chi)), 1)
    beta0 = float(np.clip(beta0, 0.05, 10.0))
    ln_tau0 = float(-icpt0 / beta0)

    def model(tt, ln_tau, beta):
        return -np.exp(beta * (np.log(tt) - ln_tau))

    popt, pcov = curve_fit(
        model, t, np.log(chi), p0=[ln_tau0, beta0], bounds=([-50.0, 0.05], [50.0, 10.0]), maxfev=20000
    )
    resid = np.log(chi) - model(t, *popt)
    tau = float(np.exp(popt[0]))
    if len(t) > 2 and np.all(np.isfinite(pcov)):
        err = np.sqrt(np.diag(pcov))
        errors = {"tau": float(tau * err[0]), "beta": float(err[1])}
    else:
        errors = {"tau": float("nan"), "beta": float("nan")}
    return Fit({"tau": tau, "beta": float(popt[1])}, errors, len(t), float(np.sqrt(np.mean(resid**2))))


def fit_power_tail(t, chi, t_min, t_max=np.inf) -> Fit:
    """Long-time tail chi(t) = C_L t^-alpha (Eq. 12) on t_min <= t <= t_max."""
    t, chi = np.asarray(t, float), np.asarray(chi, float)
    sel = (t >= t_min) & (t <= t_max)
    fit = fit_power_law(t[sel], chi[sel])
    return Fit(
        {"C_L": fit.values["A"], "alpha": -fit.values["exponent"]},
        {"C_L": fit.errors["A"], "alpha": fit.errors["exponent"]},
        fit.n_points,
        fit.rms_residual,
    )
