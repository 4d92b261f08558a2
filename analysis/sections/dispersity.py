"""Beyond the paper: does the size dispersity R alone decide phi_c?  (Fig. 1 extended.)

A section of the sweep report (analysis.reports.sweep) for campaigns that sweep the size
distribution DIST: phi_c against R for the paper's bidisperse mixtures, the continuous
uniform and log-normal distributions at the same R (POLY_R = 0: the R of each size ratio,
analysis.core.sizes), and monodisperse packings, each sweep point fitted on its own runs.

R on the x axis is that of the diameters the runs used (deterministic quantiles,
analysis.core.sizes.diameters), not the nominal one.  The test of "R alone decides phi_c": for
every size ratio, the difference of a distribution's phi_c from the bidisperse one at the
same R, in units of their combined standard error (each point's error from the seed scatter
of phi_c pooled over the size ratios of its distribution, analysis.campaign.scaling.pooled_scatter_errors:
with 3 seeds a point's own error is itself uncertain by ~50 % and may fall to the grid's
resolution by chance); chi^2 = sum of their squares over the size
ratios, against the chi^2 distribution with that many degrees of freedom (p-value).  A
monodisperse packing may crystallise: its runs' bond-orientational order (analysis.run.order)
is reported beside its phi_c.  The literature's expectation (Desmond & Weeks, PRE 90, 022204,
2014, 3D random close packing): at equal R, phi_c rises with the skewness of the
distribution (log-normal: skewness R(3 + R^2) > 0; uniform and 50:50 bidisperse: 0) and is
insensitive to the kurtosis.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from scipy import stats

from analysis.core.plotting import save_png, subplots
from analysis.core import sizes
from analysis.core.files import write_atomic
from analysis.core.markdown import table

from analysis.campaign.compare import FLAG_SIGMAS
from analysis.campaign.scaling import pooled_scatter_errors
from analysis.campaign.readers import order_of, our_values, packings_of as _packings, results_of

__all__ = ["applies", "order_of", "phi_c_rows", "results_of", "same_R_test", "sections", "skewness"]

MARKERS = {"bidisperse": ("o", "C0"), "uniform": ("s", "C1"), "lognormal": ("^", "C2"), "mono": ("D", "C3")}


def applies(names) -> bool:
    """True for a sweep over the size distribution."""
    return "dist" in names


def skewness(sigma) -> float:
    """Skewness <(sigma - <sigma>)^3> / sd^3 of a set of diameters (0 for a 50:50 mixture)."""
    sigma = np.asarray(sigma, dtype=float)
    sd = sigma.std()
    return float(np.mean((sigma - sigma.mean()) ** 3) / sd**3) if sd > 0 else 0.0


#: Largest difference of R between two rows compared "at the same R" (the quantile diameters
#: reproduce a given R to O(1/N); 0.005 is about 3 % of the smallest R compared, 1/11).
R_MATCH = 0.005


def _sizes_of(results: list[dict], dist: str, n: int, rho: float, point: dict) -> tuple:
    """(R, skewness) of the diameters the runs used: R as the runs recorded it (sizes.R in
    result.json, the same for every run of a point), the skewness of the diameters rebuilt
    with the runs' own x_large and R_poly (the point's words where a run did not record
    them)."""
    params = next((r.get("params", {}) for r in results), {})
    x_large = float(params.get("x_large", point.get("x_large", 0.5)))
    r_poly = float(params.get("R_poly", point.get("R_poly", 0.0)))
    sigma = sizes.diameters(dist, n, rho=rho, x_large=x_large, R=r_poly)
    recorded = {round(r["sizes"]["R"], 12) for r in results if "R" in r.get("sizes", {})}
    if len(recorded) > 1:
        raise ValueError(f"the runs of {dist}, rho = {rho} recorded different R: {sorted(recorded)}")
    return (recorded.pop() if recorded else sizes.relative_std(sigma)), skewness(sigma)


def phi_c_rows(raw, fits_paths, n_default: int) -> list[dict]:
    """One row per (sweep point, size ratio): dist, rho, R and skewness of the diameters the
    runs used, phi_c +- error, and psi_6 of its runs."""
    rows = []
    for (point, fits), path in zip(raw, fits_paths):
        dist = point.get("dist", "bidisperse")
        n = int(float(point.get("N", n_default)))
        for key, entry in sorted(fits["per_rho"].items()):
            rho = float(key)
            results = results_of(Path(path).parent, key)
            r_value, skew = _sizes_of(results, dist, n, rho, point)
            row = {
                "dist": dist,
                "rho": rho,
                "R": r_value,
                "skewness": skew,
                "n_runs": entry["n_runs"],
                "phi_c": math.nan,
                "phi_c_err": math.nan,
                "point": ", ".join(f"{k} = {v}" for k, v in point.items()),
            }
            if "critical" in entry:
                row["phi_c"], row["phi_c_err"] = our_values(entry)["phi_c"]
                row["phi_c_err_own"] = row["phi_c_err"]
                row["packings"], row["bracket_width"] = _packings(fits, key)
            row |= order_of(results)
            rows.append(row)
    _pool_errors(rows)
    return rows


def _pool_errors(rows) -> None:
    """Replace each row's phi_c error by that of its sweep point's seed scatter pooled over
    its size ratios (one distribution at one N: the scatter is taken as constant across
    them); rows whose phi_c
    has no per-packing values keep their own error.  The pooled scatter and its degrees of
    freedom are kept in each row (``scatter``, ``scatter_dof``)."""
    for point in {r["point"] for r in rows}:  # a sweep point: one distribution, N, rate
        mine = [r for r in rows if r["point"] == point and r.get("packings")]
        if not mine or sum(len(r["packings"]) - 1 for r in mine) < 2:
            continue
        errors, s, dof = pooled_scatter_errors(
            [1.0] * len(mine), [r["packings"] for r in mine], [r["bracket_width"] for r in mine], 0.0
        )
        for r, e in zip(mine, errors):
            r["phi_c_err"], r["scatter"], r["scatter_dof"] = float(e), float(s), int(dof)


def same_R_test(rows) -> dict:
    """{dist: {"deltas": [(rho, d phi_c, err)], "chi2", "dof", "p", "mismatched",
    "crystallised", "mean_delta", "mean_delta_err"}} of every distribution against the
    bidisperse phi_c at the same size ratio, compared only where the two R agree within
    R_MATCH (the others listed as mismatched: (rho, R, R of bidisperse)) and neither has a
    crystallised packing (analysis.run.order; listed as crystallised: rho): a crystallised
    packing's phi_c is not that of an amorphous one."""
    bi = {r["rho"]: r for r in rows if r["dist"] == "bidisperse" and math.isfinite(r["phi_c"])}
    out = {}
    for dist in ("uniform", "lognormal"):
        deltas, mismatched, crystallised, seen = [], [], [], 0
        for r in rows:
            if r["dist"] == dist and r["rho"] in bi and math.isfinite(r["phi_c"]):
                seen += 1
                b = bi[r["rho"]]
                if abs(r["R"] - b["R"]) > R_MATCH:
                    mismatched.append((r["rho"], r["R"], b["R"]))
                    continue
                if r.get("crystallised", 0) or b.get("crystallised", 0):
                    crystallised.append(r["rho"])
                    continue
                err = math.hypot(r["phi_c_err"], b["phi_c_err"])
                if err > 0:
                    deltas.append((r["rho"], r["phi_c"] - b["phi_c"], err))
        if seen:
            chi2 = float(sum((d / e) ** 2 for _, d, e in deltas))
            dof = len(deltas)
            weights = [1 / e**2 for _, _, e in deltas]
            out[dist] = {
                "deltas": deltas,
                "chi2": chi2,
                "dof": dof,
                "mismatched": mismatched,
                "crystallised": crystallised,
                "p": float(stats.chi2.sf(chi2, dof)) if dof else math.nan,
                "mean_delta": float(np.average([d for _, d, _ in deltas], weights=weights)) if dof else math.nan,
                "mean_delta_err": float(1 / math.sqrt(sum(weights))) if dof else math.nan,
            }
    return out


def _figure(rows, path: Path) -> None:
    fig, ax = subplots(figsize=(6, 4.2), constrained_layout=True)
    for dist, (marker, color) in MARKERS.items():
        for crystal in (False, True):  # open markers: a crystallised packing among the seeds
            mine = [
                r
                for r in rows
                if r["dist"] == dist and math.isfinite(r["phi_c"]) and bool(r.get("crystallised", 0)) == crystal
            ]
            if mine:
                ax.errorbar(
                    [r["R"] for r in mine],
                    [r["phi_c"] for r in mine],
                    yerr=[r["phi_c_err"] for r in mine],
                    fmt=marker,
                    color=color,
                    mfc="none" if crystal else color,
                    capsize=2,
                    label=f"{dist} (crystallised)" if crystal else dist,
                )
    ax.set_xlabel("R (Eq. 4, of the diameters used)")
    ax.set_ylabel("phi_c")
    ax.legend(fontsize=8)
    ax.set_title("Fig. 1 extended: phi_c against the size dispersity R")
    save_png(fig, path)


def _verdict(test: dict) -> list[str]:
    """One line per distribution: consistent with bidisperse at the same R when neither the
    chi^2 over the size ratios (p >= 0.05) nor the weighted mean difference (more than 2 of
    its errors from 0: a common shift, which chi^2 weighs less) says otherwise."""
    lines = []
    for dist, t in test.items():
        skipped = "".join(
            f"  Not compared (R differs by more than {R_MATCH}): rho = {rho:g}, R = {r:.4f} against {rb:.4f}."
            for rho, r, rb in t["mismatched"]
        )
        if t.get("crystallised"):
            skipped += (
                "  Not compared (crystallised packings): rho = "
                + ", ".join(f"{rho:g}" for rho in t["crystallised"])
                + "."
            )
        if not t["dof"]:
            lines.append(
                f"* **{dist} against bidisperse at the same R**: no size ratio to compare, so no verdict." + skipped
            )
            continue
        shift = abs(t["mean_delta"]) > FLAG_SIGMAS * t["mean_delta_err"]
        consistent = t["p"] >= 0.05 and not shift
        apart = [f"rho = {rho:g} ({d:+.4f} ± {e:.4f})" for rho, d, e in t["deltas"] if abs(d) > FLAG_SIGMAS * e]
        lines.append(
            f"* **{dist} against bidisperse at the same R**: chi^2 = {t['chi2']:.1f} for "
            f"{t['dof']} size ratios (p = {t['p']:.2g}); weighted mean difference "
            f"{t['mean_delta']:+.4f} ± {t['mean_delta_err']:.4f}.  "
            + (
                "Consistent with R alone deciding phi_c at this size and rate."
                if consistent
                else "R alone does **not** decide phi_c: the distributions differ beyond their "
                "errors"
                + (f" ({'; '.join(apart)} more than {FLAG_SIGMAS:g} errors apart)" if apart else " (a common shift)")
                + "."
            )
            + skipped
        )
    return lines


#: The columns of phi_c_vs_R.csv, one row per sweep point.
CSV_KEYS = [
    "dist",
    "rho",
    "R",
    "skewness",
    "n_runs",
    "phi_c",
    "phi_c_err",
    "phi_c_err_own",
    "psi6_global",
    "crystalline_fraction",
    "crystallised",
    "runs",
]

#: The head of the section's table of phi_c against R.
TABLE_HEAD = [
    "distribution",
    "rho",
    "R",
    "skewness",
    "runs",
    "phi_c",
    "psi6_global",
    "crystalline",
    "crystallised packings",
]


def sections(raw, fits_paths, out: Path, n_default: int = 256) -> list[str]:
    """The markdown of the section, its figure fig1_extended.png and phi_c_vs_R.csv in out."""
    rows = phi_c_rows(raw, fits_paths, n_default)
    out = Path(out)
    _figure(rows, out / "fig1_extended.png")
    _write_csv(rows, out / "phi_c_vs_R.csv")
    test = same_R_test(rows)
    md = [
        "## Beyond the paper: does R alone decide phi_c?",
        "",
        "phi_c as in Table 1 (analysis.campaign.critical), each distribution a sweep point of its own "
        "(same N, g_r, protocol).  The continuous distributions are drawn at the R of each "
        "size ratio's 50:50 mixture (POLY_R = 0), so each size ratio compares three "
        "distributions at one R.  R and skewness are those of the diameters the runs used.  "
        "phi_c's error is that of the seed scatter pooled over the size ratios of its "
        "distribution (in brackets the point's own).  "
        "psi6_global: the mean over the size ratio's runs of |<psi_6>| (analysis.run.order); "
        "crystalline: the mean fraction of disks with |psi_6,i| > 0.7; crystallised: the "
        "packings (seeds) with a crystallised run (one crystal, psi6_global > 0.45, or a "
        "polycrystal, more than half of the disks crystalline).",
        "",
    ]
    md += table(TABLE_HEAD, [_table_cells(r) for r in sorted(rows, key=lambda r: (r["R"], r["dist"]))])
    md += ["", "![phi_c against R](fig1_extended.png)", "", "### Verdict", ""]
    md += _verdict(test) or ["* No distribution besides the bidisperse one has a phi_c: nothing to compare."]
    md += _monodisperse_lines(rows)
    md += [
        "",
        "Expectation from the literature (Desmond & Weeks, PRE 90, 022204, 2014, for "
        "3D random close packing): at equal R, phi_c rises with the skewness of the size "
        "distribution and hardly depends on its kurtosis, so the uniform distribution "
        "(skewness 0, like the 50:50 mixture) should match the bidisperse phi_c and the "
        "log-normal one (positive skewness) lie above it.",
        "",
    ]
    return md


def _write_csv(rows: list[dict], path: Path) -> None:
    """phi_c_vs_R.csv: the columns CSV_KEYS of every sweep point ("" where it has none)."""
    write_atomic(
        path,
        ",".join(CSV_KEYS) + "\n" + "".join(",".join(str(r.get(k, "")) for k in CSV_KEYS) + "\n" for r in rows),
    )


def _table_cells(r: dict) -> list:
    """One sweep point's cells of the table of phi_c against R ("-" where it has no order)."""
    phi = (
        f"{r['phi_c']:.4f} ± {r['phi_c_err']:.4f} ({r['phi_c_err_own']:.4f})" if math.isfinite(r["phi_c"]) else "no fit"
    )
    psi = f"{r['psi6_global']:.3f}" if "psi6_global" in r else "-"
    frac = f"{r['crystalline_fraction']:.2f}" if "crystalline_fraction" in r else "-"
    cry = f"{r['crystallised']}/{r['runs']}" if "runs" in r else "-"
    return [r["dist"], f"{r['rho']:.1f}", f"{r['R']:.4f}", f"{r['skewness']:+.3f}", r["n_runs"], phi, psi, frac, cry]


def _monodisperse_lines(rows: list[dict]) -> list[str]:
    """The verdict's lines on the monodisperse packings with a phi_c (and how many crystallised)."""
    return [
        f"* **monodisperse** (R = 0): phi_c = {r['phi_c']:.4f} ± {r['phi_c_err']:.4f}"
        + (
            f"; {r['crystallised']} of {r['runs']} packings crystallised (psi6_global "
            f"{r['psi6_global']:.3f} on average)"
            if "runs" in r
            else ""
        )
        for r in rows
        if r["dist"] == "mono" and math.isfinite(r["phi_c"])
    ]
