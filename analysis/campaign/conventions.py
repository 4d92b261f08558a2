"""The analysis conventions behind A_+ and mu, tested on a campaign's runs (no new simulation).

The project's own definitions stay the default (analysis.run.rdf, analysis.campaign.critical); this module
reports what each plausible alternative gives, so that a disagreement with the paper can be
traced to a convention or ruled out as one.

g_+ (Eq. 8), per jammed run with delta phi > 0, then g_+ = A_+ <delta>^-eta_+ pooled:

* ``resolved`` (the default): the largest bin of g(xi) with a bin a tenth of the mean scaled
  overlap;
* ``smoothed``: the same histogram smoothed over SMOOTH_BINS bins first (no counting-noise
  bias upward; a small kernel bias downward);
* ``fixed bin``: the bin GBIN (1e-3), which caps g_+ near phi_c;
* ``diameters``: the resolved g_+ with the ideal-gas pairs counted with (sigma_i + sigma_j)^d
  where Eq. 8's xi = r_ij/(r_i + r_j) needs (r_i + r_j)^d: every g(xi) divided by exactly 2^d
  (4 in 2D), so A_+ / 4 and eta_+ unchanged (a derivation: the ideal count of a shell
  scales as the d-th power of the length that xi is measured in).

mu (Eq. 5), pooled over size ratios (one mu, one B per size ratio):

* ``default``: every jammed run, delta phi against its packing's bracket midpoint;
* ``delta phi floor``: only delta phi above DPHI_FLOOR_HALF_WIDTHS bracket half-widths, where
  the midpoint's error (up to one half-width) is a small part of delta phi;
* ``relaxed only``: without the runs cut at TMAX;
* ``phi_c floated``: each packing's phi_c chosen within its bracket (FLOAT_STEPS points) to
  minimise the pooled fit's residual.

And the estimator's own bias: synthetic packings with a known mu, delta phi at the campaign's
values, phi_c of each packing uniform within its bracket and fitted at the midpoint, the
scatter of log <delta> at the campaign's rms residual (:func:`mu_bias`).

Table 2's exponents of the statics (mu, psi, zeta, eta_+, lambda) in windows of delta phi, one
decade each (:data:`WINDOWS`, :func:`exponent_windows`): a local exponent that drifts from
window to window (corrections to scaling) makes the fitted exponent a property of the window
as much as of the packings, and the paper does not state its window.
"""

from __future__ import annotations

import math

import numpy as np

from analysis.campaign.critical import pooled_exponent
from analysis.core.physics import isostatic_z
from analysis.run.verdict import CUT_STOPS

__all__ = [
    "g_plus_conventions",
    "mu_conventions",
    "mu_bias",
    "exponent_windows",
    "amplitudes_at_exponents",
    "AMPLITUDES",
    "DPHI_FLOOR_HALF_WIDTHS",
    "FLOAT_STEPS",
    "WINDOWS",
    "EXPONENTS",
]

#: The delta phi floor, in bracket half-widths.
DPHI_FLOOR_HALF_WIDTHS = 4
#: Candidate phi_c per packing across its bracket in the floated fit.
FLOAT_STEPS = 21
#: The delta phi windows of the local exponents: one decade each.
WINDOWS = ((1e-5, 1e-4), (1e-4, 1e-3), (1e-3, 1e-2), (1e-2, 1e-1))
#: Table 2's exponents of the statics: (name, x, y, sign), y = A x^(sign * exponent); x and y
#: keys of the runs' points (``delta_z``: z - z_c).
EXPONENTS = (
    ("mu", "dphi", "mean_overlap", 1.0),
    ("psi", "mean_overlap", "p_over_kn", 1.0),
    ("zeta", "mean_overlap", "delta_z", 1.0),
    ("eta_plus", "mean_overlap", "g_plus", -1.0),
    ("lambda", "mean_overlap", "max_overlap", 1.0),
)


def _fit(groups, flip=False):
    groups = {k: v for k, v in groups.items() if len(v[0]) >= 2}
    try:
        fit = pooled_exponent(groups)
    except (ValueError, np.linalg.LinAlgError) as exc:
        return {"error": str(exc)}
    sign = -1.0 if flip else 1.0
    amplitudes = {k[2:-1]: (v, fit.errors[k]) for k, v in fit.values.items() if k.startswith("A[")}
    return {
        "exponent": sign * fit.values["exponent"],
        "exponent_err": fit.errors["exponent"],
        "amplitudes": amplitudes,
        "n_points": fit.n_points,
        "rms": fit.rms_residual,
    }


def g_plus_conventions(per_rho: dict, dim: int = 2) -> dict:
    """{convention: pooled fit of g_+ = A_+ <delta>^-eta_+} from ``per_rho``: {rho key: list of
    {mean_overlap, g_plus, g_plus_smoothed, g_plus_fixed_bin} of jammed runs above phi_c}."""
    out = {}
    for name, key, scale in (
        ("resolved", "g_plus", 1.0),
        ("smoothed", "g_plus_smoothed", 1.0),
        ("fixed bin", "g_plus_fixed_bin", 1.0),
        ("diameters", "g_plus", 2.0**-dim),
    ):
        groups = {}
        for rho, runs in per_rho.items():
            pts = [
                (r["mean_overlap"], scale * r[key]) for r in runs if r.get(key) is not None and math.isfinite(r[key])
            ]
            if pts:
                groups[rho] = tuple(np.array(a) for a in zip(*pts))
        out[name] = _fit(groups, flip=True)
    return out


#: Table 1's amplitudes and the exponent each goes with: (amplitude, exponent of EXPONENTS).
AMPLITUDES = (("B_delta", "mu"), ("A_p_over_kn", "psi"), ("A_z", "zeta"), ("A_plus", "eta_plus"), ("A_m", "lambda"))


def amplitudes_at_exponents(per_rho: dict, exponents: dict, dim: int = 2) -> dict:
    """{amplitude: {rho key: (A, error)}} of Table 1 with each exponent fixed at
    ``exponents`` (e.g. the paper's Table 2): y = A x^(sign e), A the geometric mean of
    y / x^(sign e) over the jammed runs above phi_c, its error the standard error of that
    mean.  An amplitude and its exponent are fitted together; with the exponent fixed, the
    amplitudes of two analyses compare like with like."""
    z_c = isostatic_z(dim)
    spec = {name: (xk, yk, sign) for name, xk, yk, sign in EXPONENTS}
    out = {}
    for amp, exp_name in AMPLITUDES:
        if exp_name not in exponents:
            continue
        xk, yk, sign = spec[exp_name]
        e = sign * float(exponents[exp_name])
        row = {}
        for rho, runs in per_rho.items():
            x = np.array([r[xk] for r in runs if r["dphi"] > 0 and not r.get("left_out")], float)
            y = np.array(
                [r["z"] - z_c if yk == "delta_z" else r[yk] for r in runs if r["dphi"] > 0 and not r.get("left_out")],
                float,
            )
            ok = np.isfinite(x) & np.isfinite(y) & (x > 0) & (y > 0)
            if ok.sum() < 2:
                continue
            logs = np.log(y[ok]) - e * np.log(x[ok])
            a = float(np.exp(logs.mean()))
            row[rho] = (a, float(a * logs.std(ddof=1) / math.sqrt(ok.sum())))
        out[amp] = row
    return out


def window_name(lo, hi) -> str:
    """A window's name: ``all`` or ``1e-04..1e-03``."""
    return "all" if lo is None else f"{lo:.0e}..{hi:.0e}"


def exponent_windows(per_rho: dict, dim: int = 2) -> dict:
    """{exponent: {window: pooled fit}} of Table 2's statics, over every jammed run above
    phi_c (``all``) and within each decade of delta phi of :data:`WINDOWS`.

    ``per_rho``: {rho key: list of FITS.json points (dphi, mean_overlap, p_over_kn, z, g_plus,
    max_overlap) of jammed runs with delta phi > 0}; one amplitude per rho key."""
    z_c = isostatic_z(dim)
    out = {}
    for name, xk, yk, sign in EXPONENTS:
        row = {}
        for lo, hi in ((None, None),) + WINDOWS:
            groups = {}
            for rho, runs in per_rho.items():
                pts = [
                    (r[xk], r["z"] - z_c if yk == "delta_z" else r[yk])
                    for r in runs
                    if r["dphi"] > 0 and not r.get("left_out") and (lo is None or lo <= r["dphi"] < hi)
                ]
                if pts:
                    groups[rho] = tuple(np.array(a, float) for a in zip(*pts))
            row[window_name(lo, hi)] = _fit(groups, flip=sign < 0)
        out[name] = row
    return out


def _mu_groups(per_rho, select=lambda r: True, phi_c=None):
    groups = {}
    for rho, runs in per_rho.items():
        pts = []
        for r in runs:
            if not select(r):
                continue
            dphi = r["dphi"] if phi_c is None else r["phi"] - phi_c[(rho, r["seed"])]
            if dphi > 0:
                pts.append((dphi, r["mean_overlap"]))
        if pts:
            groups[rho] = tuple(np.array(a) for a in zip(*pts))
    return groups


def mu_conventions(per_rho: dict, brackets: dict) -> dict:
    """{convention: pooled fit of <delta> = B (delta phi)^mu}.

    ``per_rho``: {rho key: list of {phi, seed, dphi, mean_overlap, stop_reason} of jammed
    runs}; ``brackets``: {(rho key, seed): (lo, hi)} of each packing (closed brackets only).
    """
    half = {k: 0.5 * (hi - lo) for k, (lo, hi) in brackets.items()}
    out = {"default": _fit(_mu_groups(per_rho))}
    out["delta phi floor"] = _fit(
        _mu_groups(
            {
                rho: [
                    r
                    for r in runs
                    if (rho, r["seed"]) in half and r["dphi"] > DPHI_FLOOR_HALF_WIDTHS * half[(rho, r["seed"])]
                ]
                for rho, runs in per_rho.items()
            }
        )
    )
    out["relaxed only"] = _fit(_mu_groups(per_rho, lambda r: r["stop_reason"] not in CUT_STOPS))
    # phi_c floated within each bracket: coordinate descent over the packings, from the
    # midpoints, each packing's phi_c on a grid across its bracket (the loosest jammed run
    # bounds it from above, so every delta phi stays positive)
    phi_c = {k: 0.5 * (lo + hi) for k, (lo, hi) in brackets.items()}
    keys = [k for k in phi_c if any(r["seed"] == k[1] for r in per_rho.get(k[0], []))]
    best = _fit(_mu_groups(per_rho, lambda r: (r["rho_key"], r["seed"]) in phi_c, phi_c))
    for _ in range(3):
        for k in keys:
            lo, hi = brackets[k]
            trials = []
            for cand in np.linspace(lo, hi, FLOAT_STEPS)[:-1]:
                trial = dict(phi_c) | {k: float(cand)}
                fit = _fit(_mu_groups(per_rho, lambda r: (r["rho_key"], r["seed"]) in trial, trial))
                if "exponent" in fit:
                    trials.append((fit["rms"], float(cand), fit))
            if trials:
                rms, cand, fit = min(trials, key=lambda t: t[0])
                phi_c[k], best = cand, fit
    out["phi_c floated"] = best
    return out


def mu_bias(
    dphi_by_packing: dict,
    half_widths: dict,
    mu_true: float = 1.006,
    b_true: float = 0.25,
    scatter: float = 0.05,
    draws: int = 400,
    seed: int = 1,
) -> dict:
    """The midpoint estimator's bias of mu on synthetic data shaped like a campaign's.

    ``dphi_by_packing``: {packing: array of delta phi (from the bracket midpoint) of its
    jammed runs}; ``half_widths``: {packing: bracket half-width}.  Each draw puts each
    packing's true phi_c uniformly within its bracket, makes <delta> = b_true (true delta
    phi)^mu_true with log-normal ``scatter``, and fits mu against the midpoint delta phi
    (runs whose true delta phi is not positive are below jamming and dropped).  Returns the
    mean fitted mu, its spread, and the bias mean - mu_true.
    """
    rng = np.random.default_rng(seed)
    fitted = []
    for _ in range(draws):
        xs, ys = [], []
        for k, dphi in dphi_by_packing.items():
            shift = rng.uniform(-half_widths[k], half_widths[k])
            true = np.asarray(dphi, float) + shift
            ok = true > 0
            xs.append(np.asarray(dphi, float)[ok])
            ys.append(b_true * true[ok] ** mu_true * np.exp(rng.normal(0, scatter, ok.sum())))
        x, y = np.concatenate(xs), np.concatenate(ys)
        ok = x > 0
        slope = np.polyfit(np.log(x[ok]), np.log(y[ok]), 1)[0]
        fitted.append(slope)
    fitted = np.array(fitted)
    return {
        "mu_true": mu_true,
        "mean": float(fitted.mean()),
        "sd": float(fitted.std(ddof=1)),
        "bias": float(fitted.mean() - mu_true),
        "draws": draws,
        "seed": seed,
        "scatter": scatter,
    }
