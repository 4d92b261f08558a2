"""Report of one size ratio: Markdown table over phi, figures, settings and checks.

    python -m analysis.reports.size_ratio --out REPORT_DIR --rho 1.4 [--campaign C] RESULT_OR_SCAN [...]

Made from the runs' ``result.json`` files alone (no number typed in by hand); the inputs may
also be scan records (``scan.json``, :mod:`workflow.scan`), whose runs are then reported.
Writes ``report.md``, ``static.csv``, ``fig_static.png``, ``fig_chi.png`` and
``fig_contacts.png`` into ``REPORT_DIR`` (built in ``REPORT_DIR.tmp`` and renamed when
complete); when phi_c is known per packing (scans), ``fig_static.png`` shows the statics
against delta phi = phi - phi_c(packing) on log-log axes and ``fig_static_phi.png`` against phi.

phi_c and delta phi are :mod:`analysis.campaign.critical`'s, exactly as in the reproduction report
(:func:`~analysis.campaign.critical.critical_point`, :func:`~analysis.campaign.critical.delta_phi`): for scans
phi_c of a packing is the midpoint of its bracket (densest unjammed, loosest jammed run of that
seed); otherwise there is no phi_c per packing and delta phi is taken against the size ratio's
phi_c (the seed mean of those midpoints, or the free fit if no seed brackets phi_c).
"""

from __future__ import annotations

import argparse
import math
import shutil
import sys
from pathlib import Path

import numpy as np

from analysis.core.plotting import colormap, save_png, subplots
from analysis.core.markdown import table
from analysis.core import record as space

from analysis.campaign.critical import (
    UNJAMMED_STOPS,
    Z_ISOSTATIC,
    critical_point,
    delta_phi,
    isostatic_z,
    expand_results,
    is_jammed,
    load_runs,
)
from analysis.run.verdict import CUT_STOPS

__all__ = ["load_results", "phi_reference", "phi_decimals", "write_report", "main"]

#: Columns of the static table after the phi / seed / phi_c / delta phi columns:
#: (key, header, format).  g_+ is the resolved first peak (as in the reproduction report).
COLUMNS = [
    ("mean_overlap", "<delta>", "{:.4e}"),
    ("max_overlap", "delta_m", "{:.4e}"),
    ("z", "z", "{:.3f}"),
    ("pressure", "p", "{:.4e}"),
    ("p_over_kn", "p/k_n", "{:.4e}"),
    ("g_plus", "g_+", "{:.3g}"),
    ("g_plus_fixed_bin", "g_+ (fixed bin)", "{:.3g}"),
    ("rattler_fraction", "rattlers", "{:.3f}"),
    ("K_over_U", "K/U end", "{:.2e}"),
    ("tau_e", "tau_e", "{:.3g}"),
    ("t_relax", "t_relax", "{:.4g}"),
    ("stop_reason", "stop", "{}"),
]
#: Columns of static.csv, in order.
CSV_COLUMNS = ["phi", "seed", "phi_c", "dphi", "jammed"] + [c[0] for c in COLUMNS]
STOP_NOTES = {
    "ku_stop": "K/U fell below KU_STOP (relaxed, the paper's criterion)",
    "tmax": "maximum relaxation time TMAX reached before K/U < KU_STOP: NOT relaxed",
    "plateau": "ended on its U plateau (U_PLATEAU) before K/U < KU_STOP: statics converged, chi(t) NOT relaxed",
    "decide": "a scan's probe, ended near rest (K/U < KU_DECIDE): verdict by the quench of its "
    "state, statics NOT relaxed",
    "unjammed": "no contact left (U = 0): the packing is below jamming",
    "fluid": "K/U above KU_FLUID at t >= T_FLUID: a dense fluid, below jamming",
}
#: phi is printed with at least this many decimals (more where the values need them).
MIN_PHI_DECIMALS = 4
#: Significant digits a value is trimmed to before its decimals are counted.
SIGNIFICANT = 10
SEED_MARKERS = "os^vD<>ph*"


def load_results(paths) -> tuple[list[dict], list[dict]]:
    """(analysed results, failed runs), each sorted by phi then seed.

    Each record carries ``_path`` (its result.json) and ``_scan`` (the scan.json that listed
    it, or None).
    """
    results = []
    for source in paths:
        for p, from_scan in expand_results([source]):
            results.append(space.read_result(p).data | {"_path": str(p), "_scan": str(source) if from_scan else None})
    results = sorted(results, key=lambda r: (r["phi"], r["seed"]))
    return [r for r in results if not r.get("failed")], [r for r in results if r.get("failed")]


def _decimals(value) -> int:
    """Decimals of the shortest fixed-point form of ``value`` (trimmed to SIGNIFICANT digits)."""
    text = f"{float(value):.{SIGNIFICANT}g}"
    if "e" in text:
        mantissa, exponent = text.split("e")
        digits = len(mantissa.split(".")[1]) if "." in mantissa else 0
        return max(0, digits - int(exponent))
    return len(text.split(".")[1]) if "." in text else 0


def phi_decimals(values, minimum=MIN_PHI_DECIMALS, maximum=None) -> int:
    """Decimals that print every value of ``values`` exactly (to SIGNIFICANT digits), so that
    distinct values print distinctly: e.g. 4 for (0.84, 0.88), 5 for (0.842, 0.84175).
    At least ``minimum``, at most ``maximum`` (if given)."""
    finite = [float(v) for v in values if v is not None and math.isfinite(float(v))]
    d = max([minimum] + [_decimals(v) for v in finite])
    return d if maximum is None else min(d, max(maximum, minimum))


def _fnum(value, decimals, sign=False):
    if value is None or not math.isfinite(value):
        return "-"
    return f"{value:{'+' if sign else ''}.{decimals}f}"


def phi_reference(paths, results) -> dict:
    """phi_c and delta phi of every run, by :func:`analysis.campaign.critical.critical_point` and
    :func:`analysis.campaign.critical.delta_phi` over the runs of ``paths`` (result or scan files).

    Returns {"mode": "per packing" | "per size ratio" | None, "crit": the critical_point
    record (or None), "error": why there is none, "phi_c": {result path: phi_c used},
    "dphi": {result path: phi - phi_c}, "jammed": {result path: is_jammed},
    "scans": [{seed, bracket, phi_c_scan, phi_c, agrees, n_runs, path}]}.
    """
    runs = load_runs(paths)
    out = {
        "mode": None,
        "crit": None,
        "error": None,
        "phi_c": {},
        "dphi": {},
        "jammed": {r["path"]: is_jammed(r) for r in runs},
        "scans": [],
    }
    try:
        crit = critical_point(runs)
    except (ValueError, RuntimeError, np.linalg.LinAlgError) as exc:
        out["error"] = str(exc)
        crit = None
    if crit is not None:
        out["crit"] = crit
        per_packing = crit.get("phi_c_packing")
        out["mode"] = "per packing" if per_packing is not None else "per size ratio"
        for r in runs:
            out["dphi"][r["path"]] = delta_phi(r, crit)
            out["phi_c"][r["path"]] = (
                r["phi"] - out["dphi"][r["path"]] if per_packing is None else per_packing[str(r["seed"])]
            )
    out["scans"] = [_scan_record(path, crit) for path in paths if Path(path).name == "scan.json"]
    return out


def _scan_record(path, crit: dict | None) -> dict:
    """One scan's entry of :func:`phi_reference`'s "scans": its bracket, the phi_c the
    critical point uses for its seed, whether the two agree, and its certification."""
    scan = space.read_scan(path)
    lo, hi = scan["bracket"]
    mid = (float(lo) + float(hi)) / 2 if lo is not None and hi is not None else None
    used = (crit or {}).get("phi_c_packing", {}) or {}
    used = used.get(str(scan["seed"]))
    return {
        "seed": scan["seed"],
        "bracket": [lo, hi],
        "phi_c_scan": mid,
        "phi_c": used,
        "agrees": None if mid is None or used is None else math.isclose(mid, used, abs_tol=1e-12),
        "n_runs": len(scan["runs"]),
        "path": str(path),
        # the certification (scan records of schema 3): the grid's bracket, the probes,
        # verdicts that are not monotonic, undecided ones
        "grid_bracket": scan.get("grid_bracket"),
        "width": scan.get("bracket_width"),
        "n_probes": len(scan.get("probes", [])),
        "non_monotonic": scan.get("non_monotonic", []),
        "decompression": scan.get("decompression"),
        "undecided": scan.get("undecided", []),
    }


def _row(result, ref) -> dict:
    s = result["static"]
    path = result["_path"]
    return {
        "phi": result["phi"],
        "seed": result["seed"],
        "phi_c": ref["phi_c"].get(path),
        "dphi": ref["dphi"].get(path),
        "jammed": ref["jammed"].get(path),
        "mean_overlap": s["mean_overlap"],
        "max_overlap": s["max_overlap"],
        "z": s["z"],
        "pressure": s["pressure"],
        "p_over_kn": s["pressure"] / result["params"]["kn"],
        # the resolved first peak where recorded (analysis.run.rdf), as analysis.campaign.critical.load_runs
        "g_plus": result.get("g_plus_resolved", result["g_plus"]),
        "g_plus_fixed_bin": result["g_plus"],
        "g_resolved": "g_plus_resolved" in result,
        "rattler_fraction": s["rattler_fraction"],
        "K_over_U": s["K_over_U"],
        "tau_e": result["tau_e"],
        "t_relax": result["t_relax"],
        "stop_reason": result["stop_reason"],
        "dim": int(s.get("dim", result["params"].get("dim", 2))),
    }


def _fmt(fmt, value):
    if value is None:
        return "-"
    if isinstance(value, float) and not math.isfinite(value):
        return "-" if math.isnan(value) else "inf"
    return fmt.format(value)


def _figure_static(rows, path, rho, phi_c=None):
    """The statics against phi, every run, marked by its stop reason."""
    panels = [
        ("mean_overlap", "<delta> [sigma_L]", True),
        ("max_overlap", "delta_m [sigma_L]", True),
        ("z", "z (rattlers removed)", False),
        ("p_over_kn", "p / k_n", True),
        ("g_plus", "g_+ (resolved bin)", True),
        ("rattler_fraction", "rattler fraction", False),
    ]
    fig, axes = subplots(2, 3, figsize=(11, 6.5), constrained_layout=True)
    phi = np.array([r["phi"] for r in rows])
    reason = np.array([r["stop_reason"] for r in rows])
    styles = [
        ("ku_stop", "o", "C0", "relaxed (K/U < KU_STOP)"),
        ("unjammed", "s", "0.5", "unjammed (U = 0)"),
        ("fluid", "^", "0.7", "fluid (K/U > KU_FLUID)"),
        ("tmax", "x", "C3", "not relaxed (TMAX)"),
        ("plateau", "+", "C1", "U plateau (U_PLATEAU)"),
        ("decide", "d", "C2", "probe (KU_DECIDE)"),
    ]
    for ax, (key, label, logy) in zip(axes.flat, panels):
        y = np.array([r[key] for r in rows], dtype=float)
        ok = np.isfinite(y) & ((y > 0) if logy else True)
        for stop, marker, color, text in styles:
            sel = ok & (reason == stop)
            if sel.any():
                ax.plot(phi[sel], y[sel], marker, color=color, label=text)
        if key == "z":
            z_c = isostatic_z(rows[0]["dim"]) if rows else Z_ISOSTATIC
            ax.axhline(z_c, color="0.5", lw=0.8, ls="--", label=f"isostatic z_c = {z_c:g}")
        if phi_c is not None and math.isfinite(phi_c):
            ax.axvline(phi_c, color="k", lw=0.8, ls=":", label=f"phi_c = {phi_c:.5f} (size ratio)")
        if logy and ok.any():
            ax.set_yscale("log")
        ax.set_xlabel("phi")
        ax.set_ylabel(label)
    axes.flat[0].legend(fontsize=8)
    fig.suptitle(f"rho = {rho}: static properties after relaxation")
    save_png(fig, path)


def _dphi_plotted(row) -> bool:
    return bool(row["jammed"]) and row["dphi"] is not None and row["dphi"] > 0


def _figure_static_dphi(rows, path, rho, crit):
    """The statics of the jammed runs against delta phi = phi - phi_c(packing), log-log, one
    marker per seed (open: cut at TMAX); <delta> with the law B delta phi^mu of the fit."""
    panels = [
        ("mean_overlap", "<delta> [sigma_L]", True),
        ("max_overlap", "delta_m [sigma_L]", True),
        ("delta_z", "Delta z = z - z_c", True),
        ("p_over_kn", "p / k_n", True),
        ("g_plus", "g_+ (resolved bin)", True),
        ("rattler_fraction", "rattler fraction", False),
    ]
    fig, axes = subplots(2, 3, figsize=(11, 6.5), constrained_layout=True)
    shown = [r for r in rows if _dphi_plotted(r)]
    seeds = sorted({r["seed"] for r in rows})
    for ax, (key, label, logy) in zip(axes.flat, panels):
        dropped = 0
        for k, seed in enumerate(seeds):
            mine = [r for r in shown if r["seed"] == seed]
            x = np.array([r["dphi"] for r in mine], dtype=float)
            y = np.array([r["z"] - isostatic_z(r["dim"]) if key == "delta_z" else r[key] for r in mine], dtype=float)
            ok = np.isfinite(y) & ((y > 0) if logy else True)
            dropped += int((~ok).sum())
            cut = np.array([r["stop_reason"] in CUT_STOPS for r in mine], dtype=bool)
            marker, color = SEED_MARKERS[k % len(SEED_MARKERS)], f"C{k % 10}"
            for sel, face, text in (
                (ok & ~cut, color, f"seed {seed}"),
                (ok & cut, "none", f"seed {seed}, cut at TMAX"),
            ):
                if sel.any():
                    ax.plot(x[sel], y[sel], marker, color=color, mfc=face, label=text)
        if key == "mean_overlap" and crit and shown:
            v = crit["fit"]["values"]
            xx = np.logspace(np.log10(min(r["dphi"] for r in shown)), np.log10(max(r["dphi"] for r in shown)), 30)
            if math.isfinite(v.get("B", math.nan)) and math.isfinite(v.get("mu", math.nan)):
                ax.plot(xx, v["B"] * xx ** v["mu"], "k:", lw=0.8, label=f"B dphi^mu, mu = {v['mu']:.3f}")
        ax.set_xscale("log")
        if logy:
            ax.set_yscale("log")
        ax.set_xlabel("phi - phi_c(packing)")
        ax.set_ylabel(label)
        if dropped:
            ax.set_title(
                f"{dropped} jammed run(s) with {'z <= 4' if key == 'delta_z' else 'no value'} not shown", fontsize=8
            )
    axes.flat[0].legend(fontsize=7)
    fig.suptitle(f"rho = {rho}: static properties of the jammed runs against phi - phi_c of their packing")
    save_png(fig, path)


def _figure_chi(results, path, rho, decimals):
    fig, ax = subplots(figsize=(6.5, 4.5), constrained_layout=True)
    cmap = colormap("viridis")
    for k, r in enumerate(results):
        t = np.array(r["relaxation"]["time"], dtype=float)
        chi = np.array(r["relaxation"]["chi"], dtype=float)
        ok = (t > 0) & np.isfinite(chi) & (chi > 0)
        if ok.any():
            ax.loglog(
                t[ok],
                chi[ok],
                "-o",
                ms=3,
                color=cmap(k / max(1, len(results) - 1)),
                label=f"phi = {r['phi']:.{decimals}f}, seed {r['seed']} ({r['stop_reason']})",
            )
    ax.set_xlabel("t [t_u]")
    ax.set_ylabel("chi(t) = (K/U)(t) / (K/U)(0)")
    ax.set_title(f"rho = {rho}: relaxation after growth")
    ax.legend(fontsize=7 if len(results) <= 12 else 5, ncol=1 if len(results) <= 12 else 2)
    save_png(fig, path)


def _figure_contact_numbers(results, path, rho, decimals):
    fig, ax = subplots(figsize=(6.5, 4.2), constrained_layout=True)
    cmap = colormap("viridis")
    for k, r in enumerate(results):
        counts = np.array(r.get("contact_numbers", {}).get("all", []), dtype=float)
        if counts.sum() > 0:
            ax.plot(
                np.arange(len(counts)),
                counts / counts.sum(),
                "-o",
                ms=3,
                color=cmap(k / max(1, len(results) - 1)),
                label=f"phi = {r['phi']:.{decimals}f}, seed {r['seed']}",
            )
    ax.set_xlabel("contacts per disk (all disks)")
    ax.set_ylabel("fraction of disks")
    ax.set_title(f"rho = {rho}: contact-number distribution after relaxation")
    ax.legend(fontsize=6 if len(results) <= 12 else 5, ncol=1 if len(results) <= 12 else 2)
    save_png(fig, path)


def _reference_lines(ref, phi_dec, pc_dec) -> tuple[str, list[str]]:
    """(header of the phi_c column, the notes on phi_c and delta phi)."""
    crit = ref["crit"]
    if ref["mode"] is None:
        return "phi_c", [
            f"phi_c: not available ({ref['error']}), so no delta phi; the static figure is against phi.",
            "",
        ]
    fit = crit["fit"]
    value = fit["values"]["phi_c"]
    err = fit.get("errors", {}).get("phi_c", math.nan)
    est = f"phi_c of the size ratio = {value:.{pc_dec}f} ± {err:.1e} ({fit.get('method', '')})"
    if ref["mode"] == "per packing":
        lines = [
            "phi_c (packing): the jamming point of the run's packing history (its seed's "
            "scan), the midpoint of its bracket, densest unjammed and loosest jammed run "
            "(analysis.campaign.critical.critical_point, phi_c_packing); phi - phi_c is taken per "
            "packing (analysis.campaign.critical.delta_phi), as in the reproduction report.  " + est + "."
        ]
        return "phi_c (packing)", lines + [""]
    open_seeds = [s for s, (lo, hi) in crit.get("brackets", {}).items() if lo is None or hi is None]
    why = (
        "the bracket of seed(s) " + ", ".join(open_seeds) + " is open"
        if ref["scans"] and open_seeds
        else "not every run comes from a scan"
        if ref["scans"]
        else "plain result.json inputs, not scans"
    )
    lines = [
        f"phi_c (size ratio): no phi_c per packing ({why}); phi - phi_c is taken against "
        f"the campaign's estimate, {est} (analysis.campaign.critical.critical_point, delta_phi)."
    ]
    return "phi_c (size ratio)", lines + [""]


def write_report(out_dir, rho, results, campaign="", failed=()) -> Path:
    """Write the report of size ratio ``rho`` from ``results`` into ``out_dir``; ``failed``
    runs are listed with their reasons.

    ``results``, ``failed``: the records of :func:`load_results`; phi_c and delta phi come from
    the files they were loaded from (their scan.json where a scan listed them).  The report is
    computed (:func:`compute_report`), its figures drawn and its text rendered
    (:func:`render_report`) in a temporary folder renamed at the end.
    """
    out_dir = Path(out_dir)
    tmp = out_dir.with_name(out_dir.name + ".tmp")
    if tmp.exists():
        shutil.rmtree(tmp)
    tmp.mkdir(parents=True)
    rep = compute_report(rho, results, failed)
    rows, ref, phi_dec = rep["rows"], rep["ref"], rep["phi_dec"]
    with open(tmp / "static.csv", "w") as fh:
        fh.write(",".join(CSV_COLUMNS) + "\n")
        for row in rows:
            fh.write(",".join("" if row[k] is None else str(row[k]) for k in CSV_COLUMNS) + "\n")
    if rep["per_packing"]:
        _figure_static_dphi(rows, tmp / "fig_static.png", rho, ref["crit"])
        _figure_static(rows, tmp / "fig_static_phi.png", rho)
    else:
        _figure_static(
            rows, tmp / "fig_static.png", rho, ref["crit"]["fit"]["values"]["phi_c"] if ref["crit"] else None
        )
    _figure_chi(results, tmp / "fig_chi.png", rho, phi_dec)
    _figure_contact_numbers(results, tmp / "fig_contacts.png", rho, phi_dec)
    for _, source, name in rep["pictures"]:
        shutil.copyfile(source, tmp / name)
    (tmp / "report.md").write_text(render_report(rep, campaign))
    if out_dir.exists():
        shutil.rmtree(out_dir)
    tmp.rename(out_dir)
    return out_dir / "report.md"


def compute_report(rho, results, failed=()) -> dict:
    """What the report of one size ratio shows: its rows (one per run, phi_c and delta phi of
    the run's packing), the reference phi_c (per packing or fitted), the decimals of phi and
    phi_c, and the packing pictures to copy."""
    sources = list(dict.fromkeys(r.get("_scan") or r["_path"] for r in list(results) + list(failed)))
    ref = phi_reference(sources, results)
    rows = [_row(r, ref) for r in results]
    phi_dec = phi_decimals([r["phi"] for r in list(results) + list(failed)])
    # a midpoint of two grid values needs one decimal more than the grid
    pc_dec = phi_decimals([r["phi_c"] for r in rows], minimum=phi_dec, maximum=phi_dec + 1)
    pictures = []  # (run, its packing picture, the name of its copy)
    for r in results:
        picture = Path(r["_path"]).parent / "packing.png"
        if picture.is_file():
            pictures.append((r, picture, f"packing_phi-{r['phi']:.{phi_dec}f}_seed-{r['seed']}.png"))
    return {
        "rho": rho,
        "results": list(results),
        "failed": list(failed),
        "ref": ref,
        "rows": rows,
        "phi_dec": phi_dec,
        "pc_dec": pc_dec,
        "per_packing": ref["mode"] == "per packing",
        "pictures": pictures,
    }


def render_report(rep: dict, campaign: str = "") -> str:
    """The Markdown of the report that :func:`compute_report` computed."""
    rho, results, ref = rep["rho"], rep["results"], rep["ref"]
    first = results[0]
    lines = [f"# Soft-disk packings near jamming: rho = {rho}", ""]
    lines += [
        f"Campaign `{campaign}`: {len(results)} run(s), "
        f"N = {first['N']}, seed(s) {sorted({r['seed'] for r in results})}"
        + (f", from {len(ref['scans'])} scan(s)" if ref["scans"] else "")
        + ".",
        "",
    ]
    lines += _scans_lines(ref, rep["pc_dec"])
    lines += _static_lines(rep)
    lines += _figure_lines(rep)
    lines += _checks_lines(results, rep["phi_dec"])
    return "\n".join(lines)


def _scans_lines(ref: dict, pc_dec: int) -> list[str]:
    """The jamming point of each packing (its certified bracket and evidence), for scans."""
    if not ref["scans"]:
        return []
    lines = [
        "## Jamming point of each packing (scans)",
        "",
        "Each probe is a relaxation that ends near rest and is decided by the quench "
        "of its state (or ends unjammed); the grid's bracket is bisected below the "
        "grid by regrowth from the branch below.",
        "",
    ]
    lines += _scans_table(ref["scans"], pc_dec) + [""]
    lines += _decompression_lines(ref["scans"])
    lines += _scans_warnings(ref["scans"], pc_dec)
    return lines


#: The head of the table of scans, one row per packing.
SCANS_HEAD = [
    "seed",
    "bracket (phi_u, phi_j]",
    "width",
    "grid bracket",
    "phi_c (packing)",
    "probes",
    "statics points",
    "not monotonic above",
    "undecided",
]


def _scans_table(scans: list[dict], pc_dec: int) -> list[str]:
    """The table of scans, by seed: bracket, its width, the grid's, phi_c and the evidence."""
    cells = []
    for s in sorted(scans, key=lambda s: s["seed"]):
        lo, hi = s["bracket"]
        grid = s.get("grid_bracket") or [lo, hi]
        width = f"{s['width']:.1e}" if s.get("width") is not None else "-"
        cells.append(
            [
                s["seed"],
                f"({lo}, {hi}]",
                width,
                f"({grid[0]}, {grid[1]}]",
                _fnum(s["phi_c"], pc_dec),
                s.get("n_probes", "-"),
                s["n_runs"],
                ", ".join(s.get("non_monotonic") or []) or "none",
                ", ".join(s.get("undecided") or []) or "none",
            ]
        )
    return table(SCANS_HEAD, cells)


def _decompression_lines(scans: list[dict]) -> list[str]:
    """The decompressions' phi_J against the bisection's phi_c (the certified ones only)."""
    measured = [s for s in scans if (s.get("decompression") or {}).get("phi_J") is not None and s["phi_c"]]
    # a decompression with an undecided trial has no certified phi_J (it may lie below)
    uncertified = [s for s in measured if s["decompression"].get("certified") is False]
    dec = [(s["decompression"]["phi_J"], s["phi_c"]) for s in measured if s not in uncertified]
    if dec:
        diff = sorted(d - c for d, c in dec)
        return [
            f"An independent estimate: the loosest jammed probe of each packing, "
            f"quenched and decompressed to its own jamming point (O'Hern et al. 2003), "
            f"lies {np.median(diff):+.2e} from the bisection's phi_c (median of "
            f"{len(diff)}; from {diff[0]:+.2e} to {diff[-1]:+.2e})."
            + (
                f"  Left out: seed(s) {', '.join(str(s['seed']) for s in uncertified)}, "
                "whose decompression had a trial undecided."
                if uncertified
                else ""
            ),
            "",
        ]
    if uncertified:
        return [
            "The decompression of the loosest jammed probe had a trial undecided in "
            f"every packing (seed(s) {', '.join(str(s['seed']) for s in uncertified)}): "
            "no certified estimate.",
            "",
        ]
    return []


def _scans_warnings(scans: list[dict], pc_dec: int) -> list[str]:
    """Warnings on the scans: a bracket the runs give that differs from the scan's, a shared seed."""
    lines: list[str] = []
    bad = [s for s in scans if s["agrees"] is False]
    if bad:
        lines += [
            "**Warning**: the bracket the runs give (analysis.campaign.critical) differs from "
            "the scan's own for seed(s) "
            + ", ".join(
                f"{s['seed']} (scan midpoint {s['phi_c_scan']:.{pc_dec}f}, used {s['phi_c']:.{pc_dec}f})" for s in bad
            )
            + ".",
            "",
        ]
    seeds = [s["seed"] for s in scans]
    if len(seeds) != len(set(seeds)):
        lines += [
            "**Warning**: several scans share a seed; analysis.campaign.critical brackets phi_c "
            "per seed, so their runs are pooled into one bracket.",
            "",
        ]
    return lines


def _static_lines(rep: dict) -> list[str]:
    """The table of static properties, its definitions, stop reasons and failed runs."""
    results, failed, rows = rep["results"], rep["failed"], rep["rows"]
    phi_dec, pc_dec, first = rep["phi_dec"], rep["pc_dec"], rep["results"][0]
    phi_c_header, phi_c_notes = _reference_lines(rep["ref"], phi_dec, pc_dec)
    headers = ["phi", "seed", phi_c_header, "phi - phi_c", "jammed"] + [
        f"g_+ (fixed bin {first['g_bin_width']:g})" if k == "g_plus_fixed_bin" else h for k, h, _ in COLUMNS
    ]
    lines: list[str] = []
    lines += ["## Static properties after relaxation (rattlers removed)", ""]
    lines += phi_c_notes
    lines += table(headers, [_static_cells(row, phi_dec, pc_dec) for row in rows])
    lines += _static_definitions(rows, first)
    lines += _stop_lines(results, phi_dec)
    if failed:
        lines += [f"**Failed runs ({len(failed)})**, not in the table or the figures:", ""]
        lines += table(
            ["phi", "seed", "reason"], [[f"{r['phi']:.{phi_dec}f}", r["seed"], r["reason"]] for r in failed]
        ) + [""]
    return lines


def _static_cells(row: dict, phi_dec: int, pc_dec: int) -> list[str]:
    """One run's cells of the table of static properties."""
    jam = "-" if row["jammed"] is None else ("yes" if row["jammed"] else "no")
    return [
        _fnum(row["phi"], phi_dec),
        str(row["seed"]),
        _fnum(row["phi_c"], pc_dec),
        _fnum(row["dphi"], pc_dec, sign=True),
        jam,
    ] + [_fmt(f, row[k]) for k, _, f in COLUMNS]


def _static_definitions(rows: list[dict], first: dict) -> list[str]:
    """The definitions under the table of static properties."""
    fixed_only = [r for r in rows if not r["g_resolved"]]
    return [
        "",
        "Definitions: <delta>, delta_m: mean and maximum overlap of the contacts between "
        "non-rattlers [sigma_L]; z = 2 (contacts) / (non-rattlers); rattlers have fewer than 3 "
        "contacts and are removed iteratively; p = sum_{i<j} r_ij f_ij / L^2 over the "
        "non-rattler network (the paper's virial; LAMMPS' 2D virial pressure is p/2); "
        "g_+ = first peak of g(xi), xi = r_ij/(r_i+r_j), with a bin that resolves the "
        "contact peak (a tenth of the run's mean scaled overlap, analysis.run.rdf; the value the "
        "fits use); g_+ (fixed bin) = the same with the fixed bin width "
        f"{first['g_bin_width']:g}, which caps g_+ near phi_c; "
        "jammed: analysis.campaign.critical.is_jammed (a contact network at rest); "
        "tau_e = first time chi(t) < 1/e; t_relax = time the relaxation stopped."
        + (f"  {len(fixed_only)} run(s) recorded no resolved g_+: their g_+ is the fixed bin's." if fixed_only else ""),
        "",
    ]


def _stop_lines(results: list[dict], phi_dec: int) -> list[str]:
    """The runs' stop reasons, and a warning on those that stopped before K/U < KU_STOP."""
    stops = sorted({r["stop_reason"] for r in results})
    lines = ["Stop reasons: " + "; ".join(f"**{s}**: {STOP_NOTES.get(s, s)}" for s in stops), ""]
    not_relaxed = [r for r in results if r["stop_reason"] in CUT_STOPS]
    if not_relaxed:
        lines += [
            f"**Warning**: {len(not_relaxed)} run(s) "
            + (
                "hit TMAX"
                if {r["stop_reason"] for r in not_relaxed} == {"tmax"}
                else "hit TMAX or ended on their U plateau"
            )
            + " before K/U < KU_STOP: "
            + ", ".join(f"phi = {r['phi']:.{phi_dec}f} (seed {r['seed']})" for r in not_relaxed)
            + ".",
            "",
        ]
    return lines


def _figure_lines(rep: dict) -> list[str]:
    """The figures: static properties, chi(t), contact numbers and the packings."""
    failed, rows, phi_dec = rep["failed"], rep["rows"], rep["phi_dec"]
    per_packing, pictures = rep["per_packing"], rep["pictures"]
    lines: list[str] = []
    lines += ["![static properties](fig_static.png)", ""]
    if per_packing:
        left = [r for r in rows if not _dphi_plotted(r)]
        lines += [
            "Log-log against phi - phi_c of the run's own packing, jammed runs above their "
            "packing's phi_c only, one marker per seed (open: cut at TMAX)."
        ]
        if left or failed:
            lines += [
                "Not in these plots: "
                + "; ".join(
                    [
                        f"phi = {r['phi']:.{phi_dec}f} seed {r['seed']} ("
                        + ("phi - phi_c <= 0" if r["jammed"] else "not jammed, " + r["stop_reason"])
                        + ")"
                        for r in left
                    ]
                    + [f"phi = {r['phi']:.{phi_dec}f} seed {r['seed']} (failed)" for r in failed]
                )
                + "."
            ]
        lines += ["", "Every run against phi:", "", "![static properties against phi](fig_static_phi.png)", ""]
    lines += [
        "## Relaxation",
        "",
        "![chi(t)](fig_chi.png)",
        "",
        "## Contact numbers and packings",
        "",
        "![contact numbers](fig_contacts.png)",
        "",
    ]
    for r, _, name in pictures:
        if r["stop_reason"] not in UNJAMMED_STOPS:
            lines += [f"![packing at phi = {r['phi']:.{phi_dec}f}, seed {r['seed']}]({name})", ""]
    return lines


def _setting(value):
    """A run's setting as the report shows it: a file (the plugin, a restart) by its name, not
    by where it lay on the machine that ran it."""
    return Path(value).name if isinstance(value, str) and Path(value).is_absolute() else value


def _checks_lines(results: list, phi_dec: int) -> list[str]:
    """Restitution coefficients, the checks of every run, the settings and the provenance."""
    first = results[0]
    params = {k: v for k, v in first["params"].items() if k not in ("phi",)}
    lines: list[str] = []
    lines += ["## Restitution coefficients (Eq. 3) for these parameters", ""]
    lines += table(
        ["pair", "e_n", "1 - e_n"], [[pair, f"{e:.6f}", f"{1 - e:.3e}"] for pair, e in first["restitution"].items()]
    )
    checks = []
    for r in results:
        c = r["checks"]
        dev = c["U_vs_lammps_max_relative_deviation"]
        checks.append(
            [
                f"{r['phi']:.{phi_dec}f}",
                r["seed"],
                f"{c['m_L']:.12g}",
                f"{c['sigma_L']:.12g}",
                f"{c['mass_over_disc_mass_max_deviation']:.1e}",
                "-" if dev is None else format(dev, ".1e"),
            ]
        )
    # the bars of |x| escaped: a bare | inside a cell starts a new column
    lines += ["", "## Checks", ""] + table(
        ["phi", "seed", "m_L", "sigma_L", r"max \|m/(disc mass) - 1\|", r"max \|U - U_LAMMPS\|/U"], checks
    )
    lines += ["", "## Settings", ""] + table(
        ["parameter", "value"], [(k, _setting(v)) for k, v in sorted(params.items())]
    )
    prov = first["provenance"]
    lines += [
        "",
        f"Made with git commit `{prov['git_commit']}`, Python {prov['python']}, "
        + ", ".join(f"{k} {v}" for k, v in sorted(prov["packages"].items()) if v)
        + ".",
        "",
    ]
    return lines


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", required=True)
    parser.add_argument("--rho", required=True, type=float)
    parser.add_argument("--campaign", default="")
    parser.add_argument("results", nargs="+", help="result.json or scan.json files")
    args = parser.parse_args(argv)
    results, failed = load_results(args.results)
    bad = [r["_path"] for r in results + failed if abs(r["rho"] - args.rho) > 1e-12]
    if bad:
        print(f"error: results of another size ratio than {args.rho}: {bad}", file=sys.stderr)
        return 2
    if not results:
        print(
            f"error: every run of rho = {args.rho} failed: "
            + "; ".join(f"phi {r['phi']}: {r['reason']}" for r in failed),
            file=sys.stderr,
        )
        return 1
    print(write_report(args.out, args.rho, results, args.campaign, failed))
    return 0


if __name__ == "__main__":
    sys.exit(main())
