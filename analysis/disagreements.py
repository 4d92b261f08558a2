"""The disagreements with the paper, one row per quantity: ours, the paper's, the cause
measured, and a status (agrees / explained / not explained).

    python -m analysis.disagreements --tables PAPER_DIR --findings results/protocol/findings.json \
        results/protocol/n1024/findings.json --out PAPER_DIR/disagreements.md

Reads a reproduction's tables (table1.csv, table2.csv and the relaxation's alpha in
table2.md; the campaign's paper folder, whose report.md includes the result) and the protocol study's findings.json (analysis.protocol_report).  A row is
*agrees* when no size ratio deviates by more than two errors; *explained* only where an
experiment of the findings (or a derivation in this module, stated in the row) closes the
gap within two errors; otherwise *not explained*, with what was measured.
"""
from __future__ import annotations

import argparse
import csv
import json
import math
import re
import sys
from pathlib import Path

import numpy as np
from scipy.stats import chi2 as chi2_dist

from workflow.files import write_atomic
from workflow.sizes import dispersity

from .protocol_report import is_literal, rate_growth
from .reproduction import reference_table

__all__ = ["rows", "markdown", "main", "max_bidisperse_R", "merge_findings"]

TABLE1 = [("phi_c", "phi_c"), ("B_delta", "B_delta"), ("A_p_over_kn", "A_p/k_n"),
          ("A_z", "A_z"), ("A_plus", "A_+"), ("A_m", "A_m"), ("A_m_over_B_delta", "A_m/B_delta")]
TABLE2 = [("mu", "mu"), ("psi", "psi"), ("zeta", "zeta"), ("eta_plus", "eta_+"),
          ("lambda", "lambda"), ("kappa", "kappa"), ("nu", "nu")]
#: The findings' column heads (analysis.table1.COLUMNS) of Table 1's quantities.
HEADS = dict(TABLE1)
#: A cause of a Table 1 disagreement must hold at this many size ratios at least.
MIN_SIZE_RATIOS = 3


def max_bidisperse_R(rho: float) -> float:
    """The largest R (Eq. 4) of any bidisperse mixture of size ratio rho, over its number
    fraction of large disks (a derivation: R(x) of workflow.sizes.dispersity on a fine grid)."""
    return float(max(dispersity("bidisperse", rho, x_large=x) for x in np.linspace(1e-3, 1 - 1e-3, 1999)))


def _read_csv(path: Path) -> list[dict]:
    with open(path) as fh:
        return list(csv.DictReader(fh))


def _alpha(table2: Path):
    """(ours, sd, paper) of the relaxation's tail exponent, from Table 2's markdown."""
    match = re.search(r"\| alpha \| ([0-9.]+) ± ([0-9.]+) .*? \| ([0-9.]+) \|", table2.read_text())
    return tuple(float(x) for x in match.groups()) if match else None


def _table1_summary(t1, quantity):
    """Ours against the paper over the size ratios that measured ``quantity`` (None if
    none did: a campaign too small for the fit)."""
    mine = [r for r in t1 if r["quantity"] == quantity and r.get("ours", "") not in ("", "nan")
            and math.isfinite(float(r["ours"]))]
    if not mine:
        return None
    ours = [float(r["ours"]) for r in mine]
    paper = [float(r["paper"]) for r in mine]
    flagged = [r["rho"] for r in mine if r["flag"] == "True"]
    ratio = float(np.median(np.array(ours) / np.array(paper)))
    return {"ours": f"{min(ours):.4g} … {max(ours):.4g}", "paper": f"{min(paper):.4g} … {max(paper):.4g}",
            "flagged": flagged, "n": len(mine), "ratio": ratio}


def _phi_c_cause(f):
    protocols = [p for p in f["protocols"] if math.isfinite(p.get("phi_c", math.nan))]
    best = min(protocols, key=lambda p: abs(p["phi_c"] - f["paper_phi_c"]))
    reaches = abs(best["phi_c"] - f["paper_phi_c"]) <= f["significant"] * best["phi_c_err"]
    rate = [p for p in protocols if "rate_change" in p and
            p["rate_change"] > f["significant"] * p["rate_change_err"]]
    text = (f"Protocol study (results/protocol, rho = {f['rho']:g}): the closest protocol, "
            f"{best['label']} at g_r = {best['gr']:g}, gives {best['phi_c']:.4f} ± "
            f"{best['phi_c_err']:.4f}" + (f", {best['shift']:+.4f} ± {best['shift_err']:.4f} "
                                          "from the literal protocol" if "shift" in best else "")
            + f" ({'within' if reaches else 'beyond'} 2 errors of the paper's "
            f"{f['paper_phi_c']:.6f}); protocols whose phi_c rises significantly as g_r "
            f"slows: {len({p['label'] for p in rate})}.")
    matched = f["mixtures"]  # only rows of the paper's R (analysis.protocol_report.R_MATCH)
    agree = [m for m in matched if _agrees(m["columns"]["phi_c"], f["significant"])]
    if matched:
        at = f", N = {', '.join(map(str, f['mixtures_N']))}" if f.get("mixtures_N") else ""
        text += (f"  Mixtures at the paper's R (literal protocol{at}): {len(agree)} of "
                 f"{len(matched)} rows within 2 errors of the paper's phi_c"
                 + "".join(f"; at N = {', '.join(map(str, o['N'] or []))}"
                           + (", too few to decide yet" if o["rows"] < MIN_SIZE_RATIOS else "")
                           + f": {o['agree']} of {o['rows']}" for o in f.get("mixtures_other", []))
                 + ".")
    # a cause needs several size ratios: a protocol (one set of parameters, none tuned per
    # size ratio) must reach the paper's row at MIN_SIZE_RATIOS of them, at every one it ran
    holds = _protocols_hold(f)
    for (label, gr), group in _protocol_groups(f).items():
        if len(group) < 2:
            continue  # measured at one size ratio (rho = 1.4): in the closest protocol above
        reach = [r for r in group if abs(r["gap"]) <= f["significant"] * r["phi_c_err"]]
        text += (f"  At every size ratio, {label} at g_r = {gr:g}: within 2 errors of the "
                 f"paper's row at {len(reach)} of {len(group)} (rho "
                 + ", ".join(f"{r['rho']:g}" for r in group) + f"), gaps "
                 f"{min(r['gap'] for r in group):+.4f} … {max(r['gap'] for r in group):+.4f}.")
    crystallised = sorted({r["rho"] for r in f.get("size_ratios", []) if not r.get("amorphous", True)})
    if crystallised:
        text += ("  Left out as crystallised (analysis.order): rho "
                 + ", ".join(f"{x:g}" for x in crystallised) + ".")
    if reaches and rate and not holds:
        text += (f"  A lead, not a cause: no protocol reaches the paper at {MIN_SIZE_RATIOS} "
                 "size ratios or more and at every size ratio it ran.")
    text += _rates_against_R(f)
    # ... and bring the paper's dependence on g_r (measured at rho = 1.4) with it
    rising = {p["label"] for p in rate}
    explained = any(label in rising for label, _ in holds) or _mixtures_hold(f)
    return text, explained


def _rates_against_R(f) -> str:
    """The protocol study's rate dependence at the smallest and the largest R a protocol ran
    at two rates (analysis.protocol_report.rate_rows), as a sentence of the phi_c row."""
    groups = {}
    for r in f.get("rates", []):
        groups.setdefault(r["label"], []).append(r)
    text = ""
    for label, group in groups.items():
        g = rate_growth(group, f["significant"])
        if g is None:
            continue
        small, large, diff, err = g["small"], g["large"], g["diff"], g["err"]
        text += (f"  Rate dependence of {label} (phi_c at g_r = {small['slow_gr']:g} minus "
                 f"{small['fast_gr']:g}): {small['change']:+.4f} ± {small['change_err']:.4f} at "
                 f"R = {small['R']:.3f}, {large['change']:+.4f} ± {large['change_err']:.4f} at "
                 f"R = {large['R']:.3f}; "
                 + ("it grows towards small R, as the paper describes."
                    if g["grows"] else
                    f"it shrinks towards small R ({diff:+.4f} ± {err:.4f}), against the paper's "
                    "description: this protocol does not reproduce the paper's rate dependence."
                    if g["shrinks"] else
                    f"no significant growth towards small R ({diff:+.4f} ± {err:.4f})."))
    return text


def _protocol_groups(f) -> dict:
    """The protocol study's rows per (protocol, g_r) at Table 1's size ratios
    (analysis.protocol_report.size_ratio_rows), those with crystallised packings left out."""
    groups = {}
    for r in f.get("size_ratios", []):
        if r.get("amorphous", True):  # crystallised packings test no amorphous jamming
            groups.setdefault((r["label"], r["gr"]), []).append(r)
    return groups


def _protocols_hold(f) -> list:
    """The (protocol, g_r) that reach the paper's phi_c within two errors at every size ratio
    they ran, and at MIN_SIZE_RATIOS of them at least."""
    return [key for key, group in _protocol_groups(f).items()
            if len(group) >= MIN_SIZE_RATIOS and all(
                abs(r["gap"]) <= f["significant"] * r["phi_c_err"] for r in group)]


def _mixtures_hold(f) -> bool:
    """The second hypothesis holds: at least MIN_SIZE_RATIOS mixtures at the paper's R, and
    each reproduces the paper's phi_c within two errors."""
    matched = f["mixtures"]  # only rows of the paper's R (analysis.protocol_report.R_MATCH)
    return len(matched) >= MIN_SIZE_RATIOS and all(
        abs(m["columns"]["phi_c"][0] - m["columns"]["phi_c"][2])
        <= f["significant"] * m["columns"]["phi_c"][1] for m in matched)


def _mixture_cause(f, head):
    matched = f["mixtures"]  # only rows of the paper's R (analysis.protocol_report.R_MATCH)
    if not matched:
        return "", False
    agree = [m for m in matched if _agrees(m["columns"][head], f["significant"])]
    at = f" at N = {', '.join(map(str, f['mixtures_N']))}" if f.get("mixtures_N") else ""
    text = (f"Mixtures at the paper's R (results/protocol{at}): {len(agree)} of {len(matched)} "
            "rows within 2 errors.")
    if head == "phi_c":
        text += "".join(f"  At N = {', '.join(map(str, o['N'] or []))}: {o['agree']} of "
                        f"{o['rows']}." for o in f.get("mixtures_other", []))
    # a column is explained by the mixtures only where the hypothesis itself holds (phi_c)
    return text, len(agree) == len(matched) and _mixtures_hold(f)


def _window_cause(windows: dict, paper: float, significant: float):
    """Does the exponent drift with the window of delta phi (two decades' local exponents
    apart by more than ``significant`` combined errors), and does the paper's value lie
    within the local exponents' span (each widened by ``significant`` errors)?  Then the
    disagreement is the paper's unstated window: explained."""
    local = {k: f for k, f in windows.items() if k != "all" and "exponent" in f}
    if len(local) < 2:
        return "Local exponents: fewer than two decades of delta phi fitted.", False
    fits = list(local.values())
    drift = max(abs(a["exponent"] - b["exponent"]) - significant * math.hypot(
        a["exponent_err"], b["exponent_err"]) for a in fits for b in fits) > 0
    lo = min(f["exponent"] - significant * f["exponent_err"] for f in fits)
    hi = max(f["exponent"] + significant * f["exponent_err"] for f in fits)
    inside = lo <= paper <= hi
    text = ("Local exponents per decade of delta phi (protocol study's literal runs, "
            "analysis.conventions.exponent_windows): " + "; ".join(
                f"{k} {f['exponent']:.3f} ± {f['exponent_err']:.3f}" for k, f in local.items())
            + f": {'a significant' if drift else 'no significant'} drift; the paper's {paper:g} "
            + ("within" if inside else "outside") + f" their span widened by {significant:g} errors"
            + (" (the exponent is its window's; the paper does not state its window)."
               if drift and inside else "."))
    return text, drift and inside


#: Two campaigns of the same protocol disagree when the chi^2 of their values about the
#: weighted mean has a p-value below this.
CONSISTENT_P = 0.01


def _campaigns_cause(quantity, ours, err, paper, f):
    """A relaxation exponent (kappa, nu) of the reproduction against the same exponent of the
    protocol study's literal-protocol points (rho = 1.4, other N and g_r; the literal
    protocol's phi_c does not depend on them): do these equivalent campaigns agree within their
    fit errors (chi^2 p-value >= CONSISTENT_P), and does the paper's value lie within their
    spread (each widened by two errors)?  Equivalent campaigns that disagree and bracket the
    paper: the fit error understates the exponent's error, explained."""
    values = [("reproduction", ours, err)] + [
        (f"literal protocol, g_r = {p['gr']:g}", p[quantity], p[quantity + "_err"])
        for p in f["protocols"] if quantity in p and is_literal(p.get("point", {}))]
    if len(values) < 2:
        return "No equivalent campaign to compare with.", False
    v = np.array([x[1] for x in values])
    e = np.array([x[2] for x in values])
    w = 1 / e ** 2
    mean = float(np.sum(w * v) / np.sum(w))
    chi2 = float(np.sum(((v - mean) / e) ** 2))
    p_value = float(chi2_dist.sf(chi2, len(v) - 1))
    lo, hi = float(np.min(v - f["significant"] * e)), float(np.max(v + f["significant"] * e))
    agree = p_value >= CONSISTENT_P
    inside = lo <= paper <= hi
    text = ("Equivalent campaigns (results/quick, N = 1024; the protocol study's literal "
            "protocol at rho = 1.4, N = 256): " + "; ".join(
                f"{n} {x:.3f} ± {y:.3f}" for n, x, y in values)
            + f": chi^2 = {chi2:.1f} for {len(v) - 1} degrees of freedom (p = {p_value:.2g}), "
            + ("consistent" if agree else "inconsistent beyond their fit errors")
            + f"; the paper's {paper:g} " + ("within" if inside else "outside")
            + " their spread.")
    if not agree and inside:
        text += "  The fit error understates the exponent's error: the disagreement is not significant."
    return text, (not agree) and inside


def _at_paper_exponents(f, quantity) -> dict:
    """{rho of Table 1's grid: (amplitude, error)} with the exponents fixed at the paper's,
    from the protocol study's literal runs (analysis.conventions.amplitudes_at_exponents);
    A_m/B_delta as the ratio of the two."""
    table = f.get("conventions", {}).get("at_paper_exponents", {})
    grid = {f"{float(r['rho']):.1f}": r for r in reference_table("table1-critical-amplitudes")}
    if quantity == "A_m_over_B_delta":
        m, b = table.get("A_m", {}), table.get("B_delta", {})
        rows = {k: (m[k][0] / b[k][0], m[k][0] / b[k][0] * math.hypot(m[k][1] / m[k][0], b[k][1] / b[k][0]))
                for k in m if k in b}
    else:
        rows = table.get(quantity, {})
    out = {}
    for key, value in rows.items():
        rho = key.split()[0]
        if rho in grid:
            out.setdefault(rho, []).append(value)
    return out


def _exponent_cause(f, quantity):
    """Does the amplitude agree with the paper's at every size ratio of its grid once the
    exponents are the paper's (at MIN_SIZE_RATIOS size ratios or more)?  Then the disagreement
    follows the exponents': explained."""
    values = _at_paper_exponents(f, quantity)
    if not values:
        return "", False
    grid = {f"{float(r['rho']):.1f}": r for r in reference_table("table1-critical-amplitudes")}
    cells, agree = [], []
    for rho, fits in sorted(values.items(), key=lambda kv: float(kv[0])):
        paper = float(grid[rho][quantity])
        for a, e in fits:
            ok = abs(a - paper) <= f["significant"] * e
            agree.append(ok)
            cells.append(f"rho {rho}: {a:.3g} ± {e:.2g} / {paper:.3g}")
    rhos = len(values)
    held = all(agree) and rhos >= MIN_SIZE_RATIOS
    return (f"With the paper's exponents (protocol study's literal runs, N = 256; "
            f"analysis.conventions.amplitudes_at_exponents): {sum(agree)} of {len(agree)} "
            f"within 2 errors ({'; '.join(cells)})"
            + (": the amplitude's disagreement is its exponent's." if held else "."), held)


def merge_findings(studies: list[dict]) -> dict | None:
    """One findings record from the protocol study's campaigns (each a findings.json of
    analysis.protocol_report, with the sizes N it ran): the study is the campaign with the
    most protocol rows at Table 1's size ratios; the mixtures (the second hypothesis) are
    those of the largest N that ran enough of them to decide (MIN_SIZE_RATIOS rows; else of
    the campaign with the most rows), finite-size scatter being smaller there, with the
    other sizes' counts kept in ``mixtures_other``."""
    if not studies:
        return None
    base = max(studies, key=lambda f: (len(f.get("size_ratios", [])), len(f.get("protocols", []))))
    with_mixtures = _mixtures_by_size([f for f in studies if f.get("mixtures")])
    if not with_mixtures:
        return base
    enough = [f for f in with_mixtures if len(f["mixtures"]) >= MIN_SIZE_RATIOS]
    largest = (max(enough, key=lambda f: max(f.get("N") or [0])) if enough else
               max(with_mixtures, key=lambda f: len(f["mixtures"])))
    others = [{"N": f.get("N"), "rows": len(f["mixtures"]),
               "agree": sum(_agrees(m["columns"]["phi_c"], f["significant"]) for m in f["mixtures"])}
              for f in with_mixtures if f is not largest]
    return base | {"mixtures": largest["mixtures"], "mixtures_N": largest.get("N"),
                   "mixtures_other": others}


def _mixtures_by_size(studies: list[dict]) -> list[dict]:
    """The studies with mixtures, those of one N made one: their mixtures joined by size
    ratio (campaigns that ran different mixtures at the same N; of a size ratio run twice,
    the later study's row), ``significant`` the first's."""
    merged: dict[tuple, dict] = {}
    for f in studies:
        key = tuple(f.get("N") or [])
        if key not in merged:
            merged[key] = dict(f)
            continue
        rows = {m["rho"]: m for m in merged[key]["mixtures"]} | {m["rho"]: m for m in f["mixtures"]}
        merged[key]["mixtures"] = [rows[rho] for rho in sorted(rows)]
    return list(merged.values())


def _agrees(cell, significant) -> bool:
    """A (ours, error, paper) cell within ``significant`` errors."""
    value, err, paper = cell
    return math.isfinite(value) and abs(value - paper) <= significant * err


def rows(tables: Path, findings: dict | None) -> list[dict]:
    """One row per quantity (see the module docs)."""
    t1 = _read_csv(tables / "table1.csv")
    t2 = {r["quantity"]: r for r in _read_csv(tables / "table2.csv")}
    out = []
    for quantity, head in TABLE1:
        s = _table1_summary(t1, quantity)
        if s is None:
            out.append({"quantity": head, "ours": "-", "paper": "-", "status": "not measured",
                        "cause": "No size ratio of this campaign has the fit."})
            continue
        row = {"quantity": head, "ours": s["ours"], "paper": s["paper"],
               "cause": f"{len(s['flagged'])} of {s['n']} size ratios beyond 2 errors; median "
                        f"ours/paper {s['ratio']:.3g}.", "status": "agrees" if not s["flagged"]
               else "not explained"}
        if s["flagged"] and findings:
            if quantity == "phi_c":
                text, ok = _phi_c_cause(findings)
            else:
                text, ok = _mixture_cause(findings, head)
                more, fixed = _exponent_cause(findings, quantity)
                text, ok = (text + "  " + more).strip(), ok or fixed
            if quantity == "A_plus" and findings.get("conventions"):
                g = findings["conventions"]["g_plus"]
                res, dia = g.get("resolved", {}), g.get("diameters", {})
                if "amplitudes" in dia:
                    paper_a = float(next(r for r in reference_table("table1-critical-amplitudes")
                                         if f"{float(r['rho']):.1f}" == "1.4")["A_plus"])
                    ratios = {k: v[0] / paper_a for k, v in dia["amplitudes"].items()
                              if k.startswith("1.4 ")}
                    text += (f"  Convention (analysis.conventions, derivation): counting the "
                             f"ideal-gas pairs with diameters divides every g(xi) by 4; then "
                             f"A_+(rho = 1.4) / paper = "
                             + ", ".join(f"{v:.2f} ({k})" for k, v in sorted(ratios.items()))
                             + f"; the smoothed peak gives eta_+ = "
                             f"{g['smoothed'].get('exponent', math.nan):.3f} against the "
                             f"resolved {res.get('exponent', math.nan):.3f}.")
                    ok = ok or bool(ratios) and all(0.8 < v < 1.25 for v in ratios.values())
            if quantity == "A_p_over_kn":
                text += ("  Derivation (results/quick/report.md): p ≈ (n z/2) <r_ij> k_n "
                         "<delta> makes A_p/k_n of order 2-4 for these mixtures, as ours; the "
                         "paper's 0.06 carries an unstated normalisation.")
            row["cause"] += "  " + text
            row["status"] = "explained" if ok else "not explained"
        out.append(row)
    for quantity, head in TABLE2:
        r = t2.get(quantity)
        if r is None or r.get("ours", "") in ("", "nan") or not math.isfinite(float(r["ours"])):
            out.append({"quantity": head, "ours": "-", "paper": r["paper"] if r else "-",
                        "status": "not measured", "cause": "No fit in this campaign."})
            continue
        flagged = r["flag"] == "True"
        row = {"quantity": head, "ours": f"{float(r['ours']):.4g} ± {float(r['error']):.2g}",
               "paper": r["paper"], "cause": f"{float(r['n_sigma']):+.1f} errors.",
               "status": "not explained" if flagged else "agrees"}
        if flagged and findings and quantity in findings.get("conventions", {}).get("windows", {}):
            text, ok = _window_cause(findings["conventions"]["windows"][quantity],
                                     float(r["paper"]), findings["significant"])
            row["cause"] += "  " + text
            if ok:
                row["status"] = "explained"
        if flagged and findings and quantity in ("kappa", "nu"):
            text, ok = _campaigns_cause(quantity, float(r["ours"]), float(r["error"]),
                                        float(r["paper"]), findings)
            row["cause"] += "  " + text
            if ok:
                row["status"] = "explained"
        if flagged and quantity == "mu" and findings and findings.get("conventions"):
            m = findings["conventions"]["mu"]
            close = [n for n, fit in m.items() if "exponent" in fit and
                     abs(fit["exponent"] - float(r["paper"])) <= findings["significant"] * fit["exponent_err"]]
            row["cause"] += ("  Conventions on the protocol study's literal runs: "
                             + "; ".join(f"{n} {fit['exponent']:.3f} ± {fit['exponent_err']:.3f}"
                                         for n, fit in m.items() if "exponent" in fit))
            if "mu_bias" in findings["conventions"]:
                b = findings["conventions"]["mu_bias"]
                row["cause"] += (f"; the midpoint estimator's bias on synthetic packings "
                                 f"{b['bias']:+.3f} (up, not down)")
            row["cause"] += "."
            if close:
                row["status"] = "explained"
                row["cause"] += f"  Within 2 errors of {r['paper']}: {', '.join(close)}."
        out.append(row)
    alpha = _alpha(tables / "table2.md")
    if alpha:
        ours, sd, paper = alpha
        out.append({"quantity": "alpha", "ours": f"{ours:.3g} ± {sd:.2g} (sd over runs)",
                    "paper": f"{paper:g}", "cause": "within one sd of the runs.",
                    "status": "agrees" if abs(ours - paper) <= sd else "not explained"})
    r_max = max_bidisperse_R(1.4)
    cause = (f"Derivation: no bidisperse mixture of rho = 1.4 has R above {r_max:.3f} (any "
             "number fraction, workflow.sizes.dispersity), so Table 1's R is not Eq. 4 of the "
             "mixtures its rho column names; a 50:50 mixture has R = 0.230 at size ratio "
             "(1 + R)/(1 - R) = 1.597.  Whether those were the paper's mixtures is the second "
             "hypothesis (results/protocol).")
    explained = False
    if findings:
        text, _ = _mixture_cause(findings, "phi_c")
        cause += "  " + text
        explained = _mixtures_hold(findings)
    out.append({"quantity": "R (Eq. 4)", "ours": f"{dispersity('bidisperse', 1.4):.3f} at rho = 1.4",
                "paper": "0.230 at rho = 1.4", "cause": cause,
                "status": "explained" if explained else "not explained"})
    return out


def markdown(table: list[dict], sources: list[str]) -> str:
    md = ["## Disagreements with the paper", "",
          "One row per quantity of Tables 1-2 and the relaxation (analysis.disagreements): "
          "ours (the range over size ratios for Table 1), the paper's, the cause measured "
          "and its status.  Nothing is marked explained without an experiment or a "
          "derivation in the repository behind it.  Sources: " + ", ".join(sources) + ".", "",
          "| quantity | ours | paper | cause measured | status |", "|---|---|---|---|---|"]
    md += [f"| {r['quantity']} | {r['ours']} | {r['paper']} | {r['cause']} | {r['status']} |"
           for r in table]
    return "\n".join(md) + "\n"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tables", required=True, help="folder of table1.csv, table2.csv, table2.md")
    parser.add_argument("--findings", nargs="*", default=[],
                        help="the protocol study's findings.json, one per campaign (N)")
    parser.add_argument("--out", required=True)
    args = parser.parse_args(argv)
    tables = Path(args.tables)
    findings = merge_findings([json.loads(Path(f).read_text()) for f in args.findings])
    # the tables by name: they sit beside this table, in the campaign and in its committed copy
    sources = ["table1.csv", "table2.csv"] + list(args.findings)
    out = Path(args.out)
    write_atomic(out, markdown(rows(tables, findings), sources))
    print(out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
