"""The disagreements with the paper, one row per quantity: ours, the paper's, the evidence
measured, and the status that evidence earns (:data:`DEFINITIONS`, :func:`status`).

    python -m analysis.reports.disagreements --tables PAPER_DIR --fits PAPER_DIR/fits.json \
        --findings results/protocol/findings.json ... --scaling results/scaling \
        --out PAPER_DIR/disagreements.md

Reads a reproduction's tables (table1.csv, table2.csv), its FITS.json (the N of its runs, its
amplitudes at the paper's exponents, its local exponents per decade of delta phi), the
protocol study's findings.json (analysis.sections.protocol) and the scaling campaign's report
and sweep.csv (finite size).  Each status has a rule, strongest first: *not determined*,
*reproduced*, *reproduced with a fitted parameter*, *explained*, *depends on an unstated
choice*, *not explained*.  An amplitude is compared at a stated exponent (the paper's where
the runs give it); a row's error is the larger of its fit error and the spread over the
campaign's packings (analysis.campaign.compare.larger_error), and every row names the N of ours and of
its evidence.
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

from analysis.core.files import write_atomic
from analysis.core.markdown import table as markdown_table
from analysis.core.sizes import dispersity

from analysis.campaign.compare import FLAG_SIGMAS, fmt_pm
from analysis.campaign.conventions import AMPLITUDES
from analysis.campaign.readers import is_literal, rate_growth
from analysis.campaign.reproduction import reference_table
from analysis.campaign.scaling import OMEGA_LITERATURE, finite_size_form, fit_finite_size, fit_log_size, predict_change

__all__ = [
    "rows",
    "markdown",
    "main",
    "max_bidisperse_R",
    "merge_findings",
    "status",
    "within",
    "undetermined",
    "DEFINITIONS",
    "finite_size",
    "read_markdown_table",
    "at_paper_exponent",
    "configuration_mu",
]

TABLE1 = [
    ("phi_c", "phi_c"),
    ("B_delta", "B_delta"),
    ("A_p_over_kn", "A_p/k_n"),
    ("A_z", "A_z"),
    ("A_plus", "A_+"),
    ("A_m", "A_m"),
    ("A_m_over_B_delta", "A_m/B_delta"),
]
TABLE2 = [
    ("mu", "mu"),
    ("psi", "psi"),
    ("zeta", "zeta"),
    ("eta_plus", "eta_+"),
    ("lambda", "lambda"),
    ("kappa", "kappa"),
    ("nu", "nu"),
]
#: The findings' column heads (analysis.reports.table1.COLUMNS) of Table 1's quantities.
HEADS = dict(TABLE1)
#: A cause of a Table 1 disagreement must hold at this many size ratios at least.
MIN_SIZE_RATIOS = 3

#: The statuses a row can earn, strongest first, each with the rule it must meet
#: (:func:`status`).  A row takes the first whose rule its evidence meets.
NOT_DETERMINED = "not determined"
REPRODUCED = "reproduced"
FITTED = "reproduced with a fitted parameter"
EXPLAINED = "explained"
CHOICE = "depends on an unstated choice"
NOT_EXPLAINED = "not explained"
NOT_MEASURED = "not measured"
DEFINITIONS = {
    NOT_DETERMINED: "its error is as large as its value, or equivalent campaigns disagree "
    "beyond their errors: no comparison can be made",
    REPRODUCED: "within 2 combined errors (ours, the paper's where it gives one) of the "
    "paper's value at every size ratio, with nothing fitted to that row",
    FITTED: "within 2 combined errors at every size ratio and rate the row covers, with "
    "one value of a parameter chosen to match (named in the row) serving all of them",
    EXPLAINED: "a measured cause (a finite-size extrapolation, a convention with its "
    "derivation, ...) moves ours to within 2 combined errors of the paper's value "
    "at every size ratio it applies to, at 3 size ratios or more for Table 1",
    CHOICE: "the value moves beyond its error with a choice the paper does not state (the "
    "delta phi window inside the range its Fig. 3 allows, or an analysis "
    "convention), the paper's value lies within that range, and no rule above holds",
    NOT_EXPLAINED: "none of the above",
}
#: The delta phi windows the paper's data allow (its phi range 0.8 ... 0.9 and its Fig. 3):
#: local exponents of windows starting below PAPER_DPHI_MIN are not an unstated choice of the
#: paper's.
PAPER_DPHI_MIN = 1e-4
#: The paper's system size.
PAPER_N = 32768
#: The literal protocol's label in the protocol study (analysis.sections.protocol).
LITERAL_LABEL = "at rest, paper's damping"


def within(value: float, err: float, paper: float, paper_err: float = 0.0) -> bool:
    """|ours - paper| within FLAG_SIGMAS combined errors (ours and the paper's in quadrature)."""
    return (
        math.isfinite(value) and math.isfinite(err) and abs(value - paper) <= FLAG_SIGMAS * math.hypot(err, paper_err)
    )


def undetermined(value: float, err: float) -> bool:
    """An error as large as the value: the quantity is not determined."""
    return not math.isfinite(err) or err >= abs(value)


def status(
    cells,
    *,
    undetermined_because: str | None = None,
    fitted: dict | None = None,
    causes=(),
    choice: dict | None = None,
    precise=None,
) -> str:
    """The status a row's evidence earns (:data:`DEFINITIONS`, strongest first).

    ``cells``: (ours, error, paper, paper's error) per size ratio (one for Table 2), at the
    comparison's stated exponent; ``fitted``: {"cells": ..., "one_value": bool} of a parameter
    chosen to match; ``causes``: [{"cells": ..., "complete": bool, "moves": bool}], each a
    measured cause (``moves``: its change exceeds its own error; a cause that only widens the
    error explains nothing),
    its cells ours moved by it, ``complete`` when it covers every size ratio it applies to (at
    least MIN_SIZE_RATIOS for Table 1); ``choice``: {"moves": bool, "inside": bool};
    ``precise``: the cells of a more precise estimate of the same quantity from the same runs
    (:func:`configuration_amplitude`): a row is reproduced only if they agree too."""
    cells = list(cells)
    if not cells:
        return NOT_MEASURED
    if undetermined_because:
        return NOT_DETERMINED
    if all(within(*c) for c in cells) and all(within(*c) for c in precise or ()):
        return REPRODUCED
    if fitted and fitted["one_value"] and fitted["cells"] and all(within(*c) for c in fitted["cells"]):
        return FITTED
    if any(
        c["complete"] and c.get("moves", True) and c["cells"] and all(within(*x) for x in c["cells"]) for c in causes
    ):
        return EXPLAINED
    if choice and choice["moves"] and choice["inside"]:
        return CHOICE
    return NOT_EXPLAINED


def max_bidisperse_R(rho: float) -> float:
    """The largest R (Eq. 4) of any bidisperse mixture of size ratio rho, over its number
    fraction of large disks (a derivation: R(x) of analysis.core.sizes.dispersity on a fine grid)."""
    return float(max(dispersity("bidisperse", rho, x_large=x) for x in np.linspace(1e-3, 1 - 1e-3, 1999)))


def _read_csv(path: Path) -> list[dict]:
    with open(path) as fh:
        return list(csv.DictReader(fh))


def _phi_c_cause(f):
    protocols = [p for p in f["protocols"] if math.isfinite(p.get("phi_c", math.nan))]
    best = min(protocols, key=lambda p: abs(p["phi_c"] - f["paper_phi_c"]))
    reaches = abs(best["phi_c"] - f["paper_phi_c"]) <= f["significant"] * best["phi_c_err"]
    rate = [p for p in protocols if "rate_change" in p and p["rate_change"] > f["significant"] * p["rate_change_err"]]
    text = (
        f"Protocol study (results/protocol, rho = {f['rho']:g}): the closest protocol, "
        f"{best['label']} at g_r = {best['gr']:g}, gives {best['phi_c']:.4f} ± "
        f"{best['phi_c_err']:.4f}"
        + (f", {best['shift']:+.4f} ± {best['shift_err']:.4f} from the literal protocol" if "shift" in best else "")
        + f" ({'within' if reaches else 'beyond'} 2 errors of the paper's "
        f"{f['paper_phi_c']:.6f}); protocols whose phi_c rises significantly as g_r "
        f"slows: {len({p['label'] for p in rate})}."
    )
    text += _mixtures_phi_c_sentence(f)
    # a cause needs several size ratios: a protocol (one set of parameters, none tuned per
    # size ratio) must reach the paper's row at MIN_SIZE_RATIOS of them, at every one it ran
    holds = _protocols_hold(f)
    for (label, gr), group in _protocol_groups(f).items():
        if len(group) < 2:
            continue  # measured at one size ratio (rho = 1.4): in the closest protocol above
        reach = [r for r in group if abs(r["gap"]) <= f["significant"] * r["phi_c_err"]]
        text += (
            f"  At every size ratio, {label} at g_r = {gr:g}: within 2 errors of the "
            f"paper's row at {len(reach)} of {len(group)} (rho "
            + ", ".join(f"{r['rho']:g}" for r in group)
            + f"), gaps "
            f"{min(r['gap'] for r in group):+.4f} … {max(r['gap'] for r in group):+.4f}."
        )
    crystallised = sorted({r["rho"] for r in f.get("size_ratios", []) if not amorphous(r)})
    if crystallised:
        text += (
            "  Left out as crystallised (analysis.run.order): rho " + ", ".join(f"{x:g}" for x in crystallised) + "."
        )
    if reaches and rate and not holds:
        text += (
            f"  A lead, not a cause: no protocol reaches the paper at {MIN_SIZE_RATIOS} "
            "size ratios or more and at every size ratio it ran."
        )
    text += _rates_against_R(f)
    # ... and bring the paper's dependence on g_r (measured at rho = 1.4) with it
    rising = {p["label"] for p in rate}
    explained = any(label in rising for label, _ in holds) or _mixtures_hold(f)
    return text, explained


def _mixtures_phi_c_sentence(f) -> str:
    """The phi_c row's sentence on the mixtures at the paper's R: how many rows reach the
    paper's phi_c, their chi^2, and the count at each other N ("" without such rows)."""
    matched = f["mixtures"]  # only rows of the paper's R (analysis.sections.protocol.R_MATCH)
    agree = [m for m in matched if _agrees(m["columns"]["phi_c"], f["significant"])]
    if not matched:
        return ""
    at = f", N = {', '.join(map(str, f['mixtures_N']))}" if f.get("mixtures_N") else ""
    chi2 = sum(((m["columns"]["phi_c"][0] - m["columns"]["phi_c"][2]) / m["columns"]["phi_c"][1]) ** 2 for m in matched)
    return (
        f"  Mixtures at the paper's R (literal protocol{at}): {len(agree)} of "
        f"{len(matched)} rows within 2 errors of the paper's phi_c (chi^2 = "
        f"{chi2:.0f} for {len(matched)} rows; the hypothesis needs every row)"
        + "".join(
            f"; at N = {', '.join(map(str, o['N'] or []))}"
            + (", too few to decide yet" if o["rows"] < MIN_SIZE_RATIOS else "")
            + f": {o['agree']} of {o['rows']}"
            for o in f.get("mixtures_other", [])
        )
        + "."
    )


def _rates_against_R(f) -> str:
    """The protocol study's rate dependence at the smallest and the largest R a protocol ran
    at two rates (analysis.sections.protocol.rate_rows), as a sentence of the phi_c row."""
    groups = {}
    for r in f.get("rates", []):
        groups.setdefault(r["label"], []).append(r)
    text = ""
    for label, group in groups.items():
        g = rate_growth(group, f["significant"])
        if g is None:
            continue
        small, large, diff, err = g["small"], g["large"], g["diff"], g["err"]
        text += (
            f"  Rate dependence of {label} (phi_c at g_r = {small['slow_gr']:g} minus "
            f"{small['fast_gr']:g}): {small['change']:+.4f} ± {small['change_err']:.4f} at "
            f"R = {small['R']:.3f}, {large['change']:+.4f} ± {large['change_err']:.4f} at "
            f"R = {large['R']:.3f}; "
            + (
                "it grows towards small R, as the paper describes."
                if g["grows"]
                else f"it shrinks towards small R ({diff:+.4f} ± {err:.4f}), against the paper's "
                "description: this protocol does not reproduce the paper's rate dependence."
                if g["shrinks"]
                else f"no significant growth towards small R ({diff:+.4f} ± {err:.4f})."
            )
        )
    return text


def amorphous(row: dict) -> bool:
    """A size-ratio row of the protocol study whose packings did not crystallise
    (analysis.run.order): crystallised packings test no amorphous jamming."""
    return row.get("amorphous", True)


def _protocol_groups(f) -> dict:
    """The protocol study's rows per (protocol, g_r) at Table 1's size ratios
    (analysis.sections.protocol.size_ratio_rows), those with crystallised packings left out."""
    groups = {}
    for r in f.get("size_ratios", []):
        if amorphous(r):
            groups.setdefault((r["label"], r["gr"]), []).append(r)
    return groups


def _protocols_hold(f) -> list:
    """The (protocol, g_r) that reach the paper's phi_c within two errors at every size ratio
    they ran, and at MIN_SIZE_RATIOS of them at least."""
    return [
        key
        for key, group in _protocol_groups(f).items()
        if len(group) >= MIN_SIZE_RATIOS and all(abs(r["gap"]) <= f["significant"] * r["phi_c_err"] for r in group)
    ]


def _mixtures_hold(f) -> bool:
    """The second hypothesis holds: at least MIN_SIZE_RATIOS mixtures at the paper's R, and
    each reproduces the paper's phi_c within two errors."""
    matched = f["mixtures"]  # only rows of the paper's R (analysis.sections.protocol.R_MATCH)
    return len(matched) >= MIN_SIZE_RATIOS and all(
        abs(m["columns"]["phi_c"][0] - m["columns"]["phi_c"][2]) <= f["significant"] * m["columns"]["phi_c"][1]
        for m in matched
    )


def _mixture_cause(f, head):
    matched = f["mixtures"]  # only rows of the paper's R (analysis.sections.protocol.R_MATCH)
    if not matched:
        return "", False
    agree = [m for m in matched if _agrees(m["columns"][head], f["significant"])]
    at = f" at N = {', '.join(map(str, f['mixtures_N']))}" if f.get("mixtures_N") else ""
    text = f"Mixtures at the paper's R (results/protocol{at}): {len(agree)} of {len(matched)} rows within 2 errors."
    if head == "phi_c":
        text += "".join(
            f"  At N = {', '.join(map(str, o['N'] or []))}: {o['agree']} of {o['rows']}."
            for o in f.get("mixtures_other", [])
        )
    # a column is explained by the mixtures only where the hypothesis itself holds (phi_c)
    return text, len(agree) == len(matched) and _mixtures_hold(f)


def _window_cause(windows: dict, paper: float, significant: float, at: str = ""):
    """Does the exponent move with the window of delta phi (two decades' local exponents,
    among the windows the paper's data allow, from PAPER_DPHI_MIN on, apart by more than
    ``significant`` combined errors), and does the paper's value lie within the local
    exponents' span (each widened by ``significant`` errors)?  (text, moves, inside): both,
    and the exponent depends on a window the paper does not state."""
    local = {
        k: f
        for k, f in windows.items()
        if k != "all" and "exponent" in f and float(k.split("..")[0]) >= PAPER_DPHI_MIN * (1 - 1e-9)
    }
    if len(local) < 2:
        return "Local exponents: fewer than two decades of delta phi fitted.", False, False
    fits = list(local.values())
    drift = (
        max(
            abs(a["exponent"] - b["exponent"]) - significant * math.hypot(a["exponent_err"], b["exponent_err"])
            for a in fits
            for b in fits
        )
        > 0
    )
    lo = min(f["exponent"] - significant * f["exponent_err"] for f in fits)
    hi = max(f["exponent"] + significant * f["exponent_err"] for f in fits)
    inside = lo <= paper <= hi
    text = (
        f"Local exponents per decade of delta phi ({at + ', ' if at else ''}"
        "analysis.campaign.conventions.exponent_windows, the decades the paper's data allow): "
        + "; ".join(f"{k} {f['exponent']:.3f} ± {f['exponent_err']:.3f}" for k, f in local.items())
        + f": {'a significant' if drift else 'no significant'} drift, range {lo:.3f} … "
        f"{hi:.3f}; the paper's {paper:g} " + ("within" if inside else "outside") + " it."
    )
    return text, drift, inside


#: Two campaigns of the same protocol disagree when the chi^2 of their values about the
#: weighted mean has a p-value below this.
CONSISTENT_P = 0.01


def _campaigns_cause(quantity, ours, err, paper, f, scaling=None, sizes=()):
    """A relaxation exponent (kappa, nu) of the reproduction against the same exponent of the
    protocol study's literal-protocol points (rho = 1.4, other N and g_r; the literal
    protocol's phi_c does not depend on them): do these equivalent campaigns agree within their
    fit errors (chi^2 p-value >= CONSISTENT_P)?  (text, consistent), consistent None without
    an equivalent campaign.  Campaigns that disagree leave the exponent not determined."""
    values = [("reproduction", ours, err)] + [
        (f"literal protocol, g_r = {p['gr']:g}", p[quantity], p[quantity + "_err"])
        for p in f["protocols"]
        if quantity in p and is_literal(p.get("point", {}))
    ]
    if scaling and len(sizes) == 1:  # the scaling campaign's literal protocol at our N
        for r in read_markdown_table(scaling["report"], SCALING_HEADING):
            v, e = _pm(r.get(quantity, "-"))
            if r.get("N") == str(sizes[0]) and math.isfinite(v):
                values.append((f"results/scaling, N = {sizes[0]}", v, e))
    if len(values) < 2:
        return "No equivalent campaign to compare with.", None
    v = np.array([x[1] for x in values])
    e = np.array([x[2] for x in values])
    w = 1 / e**2
    mean = float(np.sum(w * v) / np.sum(w))
    chi2 = float(np.sum(((v - mean) / e) ** 2))
    p_value = float(chi2_dist.sf(chi2, len(v) - 1))
    lo, hi = float(np.min(v - f["significant"] * e)), float(np.max(v + f["significant"] * e))
    agree = p_value >= CONSISTENT_P
    inside = lo <= paper <= hi
    text = (
        "Equivalent campaigns (ours; the protocol study's literal protocol at rho = 1.4, "
        f"{_n_text(f.get('N'))}; the scaling campaign at our N): "
        + "; ".join(f"{n} {x:.3f} ± {y:.3f}" for n, x, y in values)
        + f": chi^2 = {chi2:.1f} for {len(v) - 1} degrees of freedom (p = {p_value:.2g}), "
        + ("consistent" if agree else "inconsistent beyond their fit errors")
        + f"; the paper's {paper:g} "
        + ("within" if inside else "outside")
        + " their spread."
    )
    if not agree:
        text += "  Equivalent campaigns disagree beyond their errors: the exponent is not determined."
    return text, agree


def _at_paper_exponents(f, quantity) -> dict:
    """{rho of Table 1's grid: (amplitude, error)} with the exponents fixed at the paper's,
    from the protocol study's literal runs (analysis.campaign.conventions.amplitudes_at_exponents);
    A_m/B_delta as the ratio of the two."""
    table = f.get("conventions", {}).get("at_paper_exponents", {})
    grid = {f"{float(r['rho']):.1f}": r for r in reference_table("table1-critical-amplitudes")}
    if quantity == "A_m_over_B_delta":
        m, b = table.get("A_m", {}), table.get("B_delta", {})
        rows = {
            k: (m[k][0] / b[k][0], m[k][0] / b[k][0] * math.hypot(m[k][1] / m[k][0], b[k][1] / b[k][0]))
            for k in m
            if k in b
        }
    else:
        rows = table.get(quantity, {})
    out = {}
    for key, value in rows.items():
        rho = key.split()[0]
        if rho in grid:
            out.setdefault(rho, []).append(value)
    return out


def merge_findings(studies: list[dict]) -> dict | None:
    """One findings record from the protocol study's campaigns (each a findings.json of
    analysis.sections.protocol, with the sizes N it ran): the study is the campaign with the
    most protocol rows at Table 1's size ratios; the mixtures (the second hypothesis) are
    those of the largest N that ran enough of them to decide (MIN_SIZE_RATIOS rows; else of
    the campaign with the most rows), finite-size scatter being smaller there, with the
    other sizes' counts kept in ``mixtures_other``."""
    if not studies:
        return None
    base = max(studies, key=lambda f: (len(f.get("size_ratios", [])), len(f.get("protocols", []))))
    with_mixtures = _mixtures_by_size([f for f in studies if f.get("mixtures")])
    if not with_mixtures:
        return base | {"protocol_points": protocol_points(studies)}
    enough = [f for f in with_mixtures if len(f["mixtures"]) >= MIN_SIZE_RATIOS]
    largest = (
        max(enough, key=lambda f: max(f.get("N") or [0]))
        if enough
        else max(with_mixtures, key=lambda f: len(f["mixtures"]))
    )
    others = [
        {
            "N": f.get("N"),
            "rows": len(f["mixtures"]),
            "agree": sum(_agrees(m["columns"]["phi_c"], f["significant"]) for m in f["mixtures"]),
        }
        for f in with_mixtures
        if f is not largest
    ]
    return base | {
        "mixtures": largest["mixtures"],
        "mixtures_N": largest.get("N"),
        "mixtures_other": others,
        "protocol_points": protocol_points(studies),
    }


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


def _paper_rows() -> dict:
    return {f"{float(r['rho']):.1f}": r for r in reference_table("table1-critical-amplitudes")}


def campaign_N(fits: dict | None) -> list[int]:
    """The system sizes N of a reproduction's runs (FITS.json), [] without it."""
    if not fits:
        return []
    return sorted({int(n) for e in fits.get("per_rho", {}).values() for n in e.get("N", [])})


def _n_text(sizes) -> str:
    return f"N = {', '.join(map(str, sizes))}" if sizes else "N not recorded"


def at_paper_exponent(fits: dict | None, quantity: str) -> dict:
    """{rho key: (amplitude, error)} of a Table 1 amplitude with its exponent fixed at the
    paper's (analysis.campaign.conventions.amplitudes_at_exponents on the reproduction's own runs,
    FITS.json ``conventions``); A_m/B_delta as the ratio, errors in quadrature."""
    table = (fits or {}).get("conventions", {}).get("at_paper_exponents", {})
    if quantity == "A_m_over_B_delta":
        m, b = table.get("A_m", {}), table.get("B_delta", {})
        return {
            k: (m[k][0] / b[k][0], m[k][0] / b[k][0] * math.hypot(m[k][1] / m[k][0], b[k][1] / b[k][0]))
            for k in m
            if k in b
        }
    return {k: tuple(v) for k, v in table.get(quantity, {}).items()}


#: The exponent each amplitude is fitted with (analysis.campaign.conventions.AMPLITUDES).
AMPLITUDE_EXPONENT = dict(AMPLITUDES) | {"A_m_over_B_delta": "lambda and mu"}


def _table1_cells(t1, quantity, fits):
    """(cells, rho keys, the exponent they are compared at): at the paper's exponent where
    the reproduction's runs give it, else the table's (ours fitted with our exponent)."""
    if quantity != "phi_c":
        fixed = at_paper_exponent(fits, quantity)
        paper = _paper_rows()
        keys = [k for k in sorted(fixed, key=float) if k in paper]
        if keys:
            cells = [(fixed[k][0], fixed[k][1], float(paper[k][quantity]), 0.0) for k in keys]
            return cells, keys, f"at the paper's exponent ({AMPLITUDE_EXPONENT[quantity]} of Table 2)"
    mine = [
        r
        for r in t1
        if r["quantity"] == quantity and r.get("ours", "") not in ("", "nan") and math.isfinite(float(r["ours"]))
    ]
    cells = [(float(r["ours"]), float(r["error"]), float(r["paper"]), 0.0) for r in mine]
    at = "" if quantity == "phi_c" else f"at our own exponent ({AMPLITUDE_EXPONENT[quantity]} fitted with it)"
    return cells, [r["rho"] for r in mine], at


def _cells_text(cells, keys, digits=4) -> str:
    return "; ".join(f"rho {k}: {fmt_pm(v, e)} / {p:.{digits}g}" for k, (v, e, p, _) in zip(keys, cells))


def protocol_points(studies: list[dict]) -> list[dict]:
    """Every phi_c a protocol other than the literal one gave at a size ratio of Table 1, in
    every study (one findings.json per campaign, each at its N): its size-ratio rows (those
    with crystallised packings left out) and its protocols at the study's own rho, each
    tagged with the study's N.  One value of a fitted parameter must serve all of them."""
    points = []
    for f in studies:
        n = max(f.get("N") or [0])
        seen = set()
        for r in f.get("size_ratios", []):
            if not {"label", "gr", "rho", "phi_c", "phi_c_err", "paper", "gap"} <= set(r):
                continue
            seen.add((r["label"], r["gr"], r["rho"]))
            if amorphous(r):
                points.append(
                    {k: r[k] for k in ("label", "gr", "rho", "phi_c", "phi_c_err", "paper", "gap")} | {"N": n}
                )
        for p in f.get("protocols", []):
            if "gr" not in p or "phi_c_err" not in p:
                continue
            key = (p["label"], p["gr"], f.get("rho"))
            literal = is_literal(p["point"]) if "point" in p else p["label"] == LITERAL_LABEL
            if key in seen or literal or not math.isfinite(p.get("phi_c", math.nan)) or p.get("crystallised"):
                continue
            points.append(
                {
                    "label": p["label"],
                    "gr": p["gr"],
                    "rho": f["rho"],
                    "phi_c": p["phi_c"],
                    "phi_c_err": p["phi_c_err"],
                    "paper": f["paper_phi_c"],
                    "gap": p["phi_c"] - f["paper_phi_c"],
                    "N": n,
                    "n_undecided": p.get("n_undecided", 0),
                    "gap_undecided_jammed": p.get("phi_c_undecided_jammed", math.nan) - f["paper_phi_c"],
                    "err_undecided_jammed": p.get("phi_c_undecided_jammed_err", math.nan),
                }
            )
    return points


def _fitted_protocol(f) -> tuple[dict | None, str]:
    """The protocol closest to the paper's phi_c is one of many (its T_START and damping
    chosen among them): a fitted parameter.  Its cells: every size ratio, g_r and N it ran
    at Table 1's size ratios (:func:`protocol_points`, crystallised packings left out); one
    value serves them only if it holds at all of them, at MIN_SIZE_RATIOS size ratios or
    more."""
    points = f.get("protocol_points")
    if points is None:
        points = protocol_points([f])
    points = [r for r in points if r["label"] in {g[0] for g in _protocol_groups(f)}] or points
    if not points:
        return None, ""
    by_label = {}
    for r in points:
        by_label.setdefault(r["label"], []).append(r)
    label, rows_ = max(
        by_label.items(),
        key=lambda kv: (sum(within(r["phi_c"], r["phi_c_err"], r["paper"]) for r in kv[1]), len(kv[1])),
    )
    rows_ = sorted(rows_, key=lambda r: (r["N"], r["rho"], -r["gr"]))
    cells = [(r["phi_c"], r["phi_c_err"], r["paper"], 0.0) for r in rows_]
    rhos = {r["rho"] for r in rows_}
    one = len(rhos) >= MIN_SIZE_RATIOS and all(within(*c) for c in cells)
    n_protocols = len({p["label"] for p in f.get("protocols", [])})
    text_points = ", ".join(
        f"rho {r['rho']:g} g_r {r['gr']:g} N {r['N']} {r['gap']:+.4f} ± {r['phi_c_err']:.4f}"
        + (
            f" with {r['n_undecided']} runs undecided, counted as not jammed (counted jammed: "
            f"{r['gap_undecided_jammed']:+.4f} ± {r['err_undecided_jammed']:.4f})"
            if r.get("n_undecided")
            else ""
        )
        for r in rows_
    )
    sizes = sorted({r["N"] for r in rows_})
    text = (
        f"Fitted parameter: {label} (chosen among the study's {n_protocols} protocols at "
        f"{_n_text(f.get('N'))}; its points at {_n_text(sizes)}): within 2 errors at "
        f"{sum(within(*c) for c in cells)} of {len(cells)} (size ratio, g_r, N) points "
        f"({text_points})"
        + (
            "; one value serves every size ratio, rate and N."
            if one
            else "; no one value serves every size ratio, rate and N it ran."
        )
    )
    return {"cells": cells, "one_value": one}, text


def read_markdown_table(text: str, heading: str) -> list[dict]:
    """The rows of the first Markdown table after ``heading`` (a line of a report), as
    {column head: cell}: committed reports whose numbers have no other record."""
    lines = text.splitlines()
    try:
        start = next(i for i, line in enumerate(lines) if line.strip() == heading.strip())
    except StopIteration:
        return []
    table = []
    for line in lines[start + 1 :]:
        if line.startswith("|"):
            table.append([c.strip() for c in line.strip().strip("|").split("|")])
        elif table:
            break
    if len(table) < 3:
        return []
    return [dict(zip(table[0], row)) for row in table[2:]]


def _pm(cell: str) -> tuple[float, float]:
    """'0.594 ± 0.010' -> (0.594, 0.010); '-' -> (nan, nan)."""
    match = re.match(r"\s*([-+0-9.eE]+)\s*±\s*([0-9.eE]+)", cell)
    return (float(match.group(1)), float(match.group(2))) if match else (math.nan, math.nan)


#: The section of the scaling report with Table 2's exponents and A_m against N.
SCALING_HEADING = "## Exponents and A_m against N"


def finite_size(scaling: dict | None, quantity: str, sizes: list[int]) -> dict | None:
    """A quantity's change from our N to the paper's N = 32768, measured along N in the
    scaling campaign (results/scaling: its report's exponents against N, its sweep.csv's
    amplitudes at g_r = 1e-2, e_n = 1).

    Exponents (zeta, lambda, ...): x(N) = x_inf - a N^-omega (analysis.campaign.scaling
    .fit_finite_size; omega fixed at the literature's where the free fit leaves it
    undetermined).  A_m, A_z per size ratio: c + s ln N (extreme-value growth,
    analysis.campaign.scaling.fit_log_size), A_z the same form as a first-order trend.  Returns
    {"change": {rho key or "all": (change, error)}, "text": ...} or None."""
    if not scaling or len(sizes) != 1:
        return None
    if quantity in FINITE_SIZE_EXPONENTS:
        return _finite_size_exponent(scaling, quantity, sizes[0])
    if quantity not in ("A_m", "A_z"):
        return None
    return _finite_size_amplitude(scaling, quantity, sizes[0])


def _finite_size_exponent(scaling: dict, quantity: str, n_ours: int) -> dict | None:
    """An exponent's change from N = ``n_ours`` to the paper's N along the scaling report's
    exponents against N: x_inf - a N^-omega, omega free unless that leaves it undetermined."""
    rows_ = read_markdown_table(scaling["report"], SCALING_HEADING)
    head = dict(TABLE2).get(quantity, quantity)
    pts = [(float(r["N"]), *_pm(r.get(head, "-"))) for r in rows_ if "N" in r]
    pts = [p for p in pts if math.isfinite(p[1])]
    if len(pts) < 3:
        return None
    n, y, e = (np.array(a, float) for a in zip(*pts))
    fit = fit_finite_size(n, y, e, limits=(0.0, 5.0))
    how = "free omega"
    if not fit.errors["omega"] < fit.values["omega"]:
        fit = fit_finite_size(n, y, e, omega=OMEGA_LITERATURE, limits=(0.0, 5.0))
        how = f"omega = {OMEGA_LITERATURE:.2f} fixed: the free fit leaves it undetermined"
    change = predict_change(finite_size_form, fit, n_ours, PAPER_N)
    text = (
        f"Finite size (results/scaling, N = {', '.join(f'{x:g}' for x in n)}: "
        + ", ".join(f"{v:.4g}" for v in y)
        + f"): x_inf - a N^-omega ({how}) moves it "
        f"by {change[0]:+.4f} ± {change[1]:.4f} from N = {n_ours} to {PAPER_N}"
    )
    return {"change": {"all": change}, "text": text}


def _finite_size_amplitude(scaling: dict, quantity: str, n_ours: int) -> dict | None:
    """A_m's or A_z's change from N = ``n_ours`` to the paper's N: the weighted mean slope s of
    c + s ln N over the size ratios of the scaling sweep (g_r = 1e-2, e_n = 1)."""
    by_rho = {}
    for r in scaling["sweep"]:
        if float(r.get("gr", "nan")) == 0.01 and float(r.get("etan", "nan")) == 1.0:
            a, e = float(r[quantity]), float(r[quantity + "_err"])
            if math.isfinite(a) and math.isfinite(e) and e > 0:
                by_rho.setdefault(f"{float(r['rho']):.1f}", []).append((float(r["N"]), a, e))
    slopes = {}
    for rho, pts in by_rho.items():
        if len({p[0] for p in pts}) >= 3:
            n, y, e = (np.array(a, float) for a in zip(*pts))
            fit = fit_log_size(n, y, e)
            slopes[rho] = (fit.values["s"], fit.errors["s"])
    if not slopes:
        return None
    s = np.array([v for v, _ in slopes.values()])
    w = 1 / np.array([e for _, e in slopes.values()]) ** 2
    s_mean, s_err = float(np.sum(w * s) / np.sum(w)), float(1 / math.sqrt(np.sum(w)))
    span = math.log(PAPER_N / n_ours)
    change = (s_mean * span, s_err * span)
    text = (
        f"Finite size (results/scaling, g_r = 1e-2): {quantity} = c + s ln N, s = "
        + "; ".join(f"{fmt_pm(v, e)} at rho {k}" for k, (v, e) in sorted(slopes.items()))
        + f"; their weighted mean {fmt_pm(s_mean, s_err)} (an assumption where not "
        f"measured: the same s at every size ratio) moves it by {change[0]:+.3f} ± "
        f"{change[1]:.3f} from N = {n_ours} to {PAPER_N}"
    )
    return {"change": {k: change for k in _paper_rows()}, "text": text}


#: The exponents taken along N (those against <delta>, whose phi_c does not enter).
FINITE_SIZE_EXPONENTS = ("zeta", "lambda")


#: The sentence of a cause whose change lies within its own error.
NOT_MOVED = "; the change is within its own error, so it explains nothing."


def significant_change(change: dict) -> bool:
    """A measured cause moves ours only if every change it predicts ({key: (change, error)})
    exceeds its own error: one that only widens the error explains nothing."""
    return bool(change) and all(abs(d) > e for d, e in change.values())


def _moved(cells, keys, change) -> list:
    """The cells with ours moved by ``change`` ({rho key or "all": (change, error)})."""
    out = []
    for k, (v, e, p, pe) in zip(keys, cells):
        d = change.get(k, change.get("all"))
        if d is not None:
            out.append((v + d[0], math.hypot(e, d[1]), p, pe))
    return out


def _table1_row(quantity, head, t1, findings, fits, scaling, sizes) -> dict:
    cells, keys, at = _table1_cells(t1, quantity, fits)
    if not cells:
        return {
            "quantity": head,
            "ours": "-",
            "paper": "-",
            "status": NOT_MEASURED,
            "cause": "No size ratio of this campaign has the fit.",
        }
    beyond = [k for k, c in zip(keys, cells) if not within(*c)]
    values = [c[0] for c in cells]
    rel = float(np.median([c[1] / abs(c[0]) for c in cells if c[0]]))
    cause = [
        f"Compared {at + ' ' if at else ''}at {_n_text(sizes)}: {len(beyond)} of "
        f"{len(cells)} size ratios beyond 2 errors ({_cells_text(cells, keys)})."
    ]
    fitted, causes, undetermined_because = None, [], None
    if rel >= 1:
        undetermined_because = f"median error {rel:.2g} of the value"
        cause.append(f"Not determined: the {undetermined_because}.")
    if beyond and findings:
        fitted, causes, texts = _table1_protocol_causes(quantity, head, findings)
        cause += texts
    if beyond:
        more, texts = _table1_measured_causes(quantity, at, cells, keys, t1, scaling, sizes)
        causes += more
        cause += texts
    own = configuration_amplitude(fits) if quantity == "B_delta" else None
    if own:
        cause.append(own["text"])
    st = status(
        cells,
        undetermined_because=undetermined_because,
        fitted=fitted,
        causes=causes,
        precise=own["cells"] if own else None,
    )
    return {
        "quantity": head,
        "ours": f"{min(values):.4g} … {max(values):.4g}",
        "paper": f"{min(c[2] for c in cells):.4g} … {max(c[2] for c in cells):.4g}",
        "n": _n_text(sizes),
        "cause": "  ".join(cause),
        "status": st,
    }


def _table1_protocol_causes(quantity, head, findings) -> tuple:
    """A Table 1 row's causes from the protocol study: (its fitted protocol or None, the
    measured causes, their sentences)."""
    fitted, causes, cause = None, [], []
    if quantity == "phi_c":
        text, _ = _phi_c_cause(findings)
        cause.append(text)
        fitted, text = _fitted_protocol(findings)
        if text:
            cause.append(text)
    text, complete = _mixture_cause(findings, head)
    if text:
        m = [tuple(x) + (0.0,) for x in (tuple(r["columns"][head]) for r in findings["mixtures"])]
        causes.append({"cells": m, "complete": complete})
        if quantity != "phi_c":  # phi_c's sentence on the mixtures is in _phi_c_cause
            cause.append(text)
    return fitted, causes, cause


def _table1_measured_causes(quantity, at, cells, keys, t1, scaling, sizes) -> tuple:
    """A Table 1 row's other causes, of a row beyond 2 errors (a convention, finite size, the
    free lambda, a derivation): (the measured causes, their sentences)."""
    causes, cause = [], []
    if quantity == "A_plus" and at.startswith("at the paper"):
        # the ideal-gas pair count with diameters, not radii: every g(xi) / 2^d exactly
        moved = [(v / 4, e / 4, p, pe) for v, e, p, pe in cells]
        ok = [within(*c) for c in moved]
        causes.append({"cells": moved, "complete": len(moved) >= MIN_SIZE_RATIOS})
        cause.append(
            "Convention (analysis.campaign.conventions, a derivation): ideal-gas pairs counted "
            "with diameters divide every g(xi) by 4; then ours / 4 against the paper's: "
            + "; ".join(f"rho {k} {c[0] / c[2]:.2f}" for k, c in zip(keys, moved))
            + f" (within 2 errors at {sum(ok)} of {len(ok)})."
        )
    if quantity in ("A_m", "A_z"):
        fs = finite_size(scaling, quantity, sizes)
        if fs:
            moved = _moved(cells, keys, fs["change"])
            ok = [within(*c) for c in moved]
            moves = significant_change(fs["change"])
            causes.append({"cells": moved, "complete": len(moved) >= MIN_SIZE_RATIOS, "moves": moves})
            cause.append(
                fs["text"] + f": within 2 errors of the paper at {sum(ok)} of "
                f"{len(ok)} size ratios ({_cells_text(moved, keys)})" + ("." if moves else NOT_MOVED)
            )
    if quantity == "A_m" and at.startswith("at the paper"):
        free = [r for r in t1 if r["quantity"] == quantity]
        cause.append(
            "Free lambda: "
            + "; ".join(f"rho {r['rho']}: {fmt_pm(float(r['ours']), float(r['error']))}" for r in free)
            + "."
        )
    if quantity == "A_p_over_kn":
        cause.append(
            "Derivation (results/quick/report.md): p ≈ (n z/2) <r_ij> k_n <delta> "
            "makes A_p/k_n of order 2-4 for these mixtures, as ours; the paper's 0.06 "
            "carries an unstated normalisation (not a measured cause)."
        )
    return causes, cause


def _configuration_fits(fits: dict | None) -> tuple[dict, dict]:
    """({rho: critical entry} of the size ratios with a jamming point, {rho: configuration_fit}
    of those whose statics points were fitted against their own phi_J), sorted by rho."""
    per_rho = {k: e["critical"] for k, e in sorted((fits or {}).get("per_rho", {}).items()) if "critical" in e}
    return per_rho, {k: c["configuration_fit"] for k, c in per_rho.items() if "configuration_fit" in c}


def configuration_amplitude(fits: dict | None) -> dict | None:
    """B_delta against each configuration's own jamming point (``configuration_fit`` of
    analysis.campaign.critical: <delta> = B (phi - phi_J)^mu, mu free), per size ratio that has
    it and a row in Table 1: the same runs' estimate without the scatter of the packings'
    phi_c (errors of about 1 % against tens of per cent), which a reproduced row must meet
    too.  Its cells (B, error, the paper's B_delta, 0) and its text; None without any fit."""
    paper = _paper_rows()
    own = {k: f for k, f in _configuration_fits(fits)[1].items() if k in paper}
    if not own:
        return None
    cells = [(f["values"]["A"], f["errors"]["A"], float(paper[k]["B_delta"]), 0.0) for k, f in own.items()]
    inside = sum(within(*c) for c in cells)
    parts = [
        f"rho {k}: {fmt_pm(c[0], c[1])} / {c[2]:.4g} (mu = {f['values']['exponent']:.3f})"
        for (k, f), c in zip(own.items(), cells)
    ]
    text = (
        "Against each configuration's own jamming point (mu free; the same runs without the "
        "scatter of the packings' phi_c): " + "; ".join(parts) + f": within 2 errors of the paper at {inside} of "
        f"{len(cells)} size ratios (a reproduced row must meet this estimate too)."
    )
    return {"cells": cells, "text": text}


def configuration_mu(fits: dict | None, paper: float, paper_err: float = 0.0) -> dict | None:
    """mu against each configuration's own jamming point (its final state decompressed,
    O'Hern et al. 2003: ``configuration_fit`` of analysis.campaign.critical) as a measured
    cause of the mu row: its cells per size ratio, ``complete`` when every size ratio with a
    jamming point has that fit, and its text.  None without any such fit."""
    per_rho, own = _configuration_fits(fits)
    if not own:
        return None
    cells = [(f["values"]["exponent"], f["errors"]["exponent"], paper, paper_err) for f in own.values()]
    missing = sorted(set(per_rho) - set(own), key=float)
    inside = sum(within(*c) for c in cells)
    parts = []
    for k, f in own.items():
        lo, hi = f.get("delta_phi_range", [math.nan, math.nan])
        parts.append(
            f"rho {k}: {fmt_pm(f['values']['exponent'], f['errors']['exponent'])} "
            f"({f['n_points']} points, delta phi {lo:.1e} ... {hi:.1e})"
        )
    text = (
        "Against each configuration's own jamming point (its final state decompressed "
        "quasi-statically, O'Hern et al. 2003; the paper's phi_c is one per size ratio): "
        + "; ".join(parts)
        + f": within 2 combined errors of {paper:g} at {inside} of "
        f"{len(cells)} size ratios" + (f"; not measured at rho {', '.join(missing)}" if missing else "") + "."
    )
    return {"cells": cells, "complete": not missing, "text": text}


def _finite_size_cause(scaling, quantity, sizes, cell):
    """A Table 2 row's value moved to the paper's N by the finite-size extrapolation of
    results/scaling: (the cause, its sentence), or None without one."""
    fs = finite_size(scaling, quantity, sizes)
    if not fs:
        return None
    moved = _moved([cell], ["all"], fs["change"])
    moves = significant_change(fs["change"])
    text = (
        fs["text"] + f": {moved[0][0]:.4f} ± {moved[0][1]:.4f} at N = {PAPER_N}"
        f" ({'within' if within(*moved[0]) else 'beyond'} 2 errors of the paper)" + ("." if moves else NOT_MOVED)
    )
    return {"cells": moved, "complete": True, "moves": moves}, text


def _table2_row(quantity, head, r, findings, fits, scaling, sizes) -> dict:
    if r is None or r.get("ours", "") in ("", "nan") or not math.isfinite(float(r["ours"])):
        return {
            "quantity": head,
            "ours": "-",
            "paper": r["paper"] if r else "-",
            "status": NOT_MEASURED,
            "cause": "No fit in this campaign.",
        }
    value, err, paper = float(r["ours"]), float(r["error"]), float(r["paper"])
    paper_err = PAPER_ERRORS.get(quantity, 0.0)
    source = r.get("error_source") or "fit error"
    cell = (value, err, paper, paper_err)
    combined = math.hypot(err, paper_err)
    cause = [
        f"{(value - paper) / combined:+.1f} combined errors (ours: {source}; the "
        f"paper's ± {paper_err:g}) at {_n_text(sizes)}."
    ]
    undetermined_because, causes, choice = None, [], None
    if undetermined(value, err):
        undetermined_because = "error as large as the value"
        cause.append("Not determined: its error is as large as its value.")
    if quantity in ("kappa", "nu") and findings:
        text, consistent = _campaigns_cause(quantity, value, err, paper, findings, scaling, sizes)
        cause.append(text)
        if consistent is False:
            undetermined_because = undetermined_because or "equivalent campaigns disagree"
    windows = (fits or {}).get("conventions", {}).get("windows", {}).get(quantity)
    if windows and not within(*cell):
        text, moves, inside = _window_cause(windows, paper, FLAG_SIGMAS, _n_text(sizes))
        choice = {"moves": moves, "inside": inside}
        cause.append(text)
    found = None if within(*cell) else _finite_size_cause(scaling, quantity, sizes, cell)
    if found:
        causes.append(found[0])
        cause.append(found[1])
    if quantity == "mu" and not within(*cell):
        own = configuration_mu(fits, paper, paper_err)
        if own:
            causes.append({"cells": own["cells"], "complete": own["complete"]})
            cause.append(own["text"])
    if quantity == "mu" and not within(*cell) and findings and findings.get("conventions"):
        text, close = _mu_conventions(findings, paper)
        cause.append(text)
        if close and choice is None:
            choice = {"moves": True, "inside": True}
    st = status([cell], undetermined_because=undetermined_because, causes=causes, choice=choice)
    return {
        "quantity": head,
        "ours": fmt_pm(value, err),
        "paper": f"{paper:g} ± {paper_err:g}",
        "n": _n_text(sizes),
        "cause": "  ".join(cause),
        "status": st,
    }


def _mu_conventions(findings: dict, paper: float) -> tuple[str, list]:
    """mu by each convention on the protocol study's literal runs: (the sentence, the
    conventions within 2 errors of the paper's ``paper``)."""
    m = findings["conventions"]["mu"]
    close = [
        n
        for n, fit in m.items()
        if "exponent" in fit and abs(fit["exponent"] - paper) <= findings["significant"] * fit["exponent_err"]
    ]
    text = (
        f"Conventions on the protocol study's literal runs ({_n_text(findings.get('N'))}): "
        + "; ".join(
            f"{n} {fit['exponent']:.3f} ± {fit['exponent_err']:.3f}" for n, fit in m.items() if "exponent" in fit
        )
        + (f"; within 2 errors of {paper:g}: {', '.join(close)}" if close else "")
        + "."
    )
    return text, close


#: The paper's own errors of Table 2 and the relaxation exponents (inputs/reference).
PAPER_ERRORS = {r["exponent"]: float(r["deviation"]) for r in reference_table("table2-exponents")} | {
    r["quantity"]: float(r["deviation"]) for r in reference_table("relaxation") if r["deviation"]
}


def rows(tables: Path, findings: dict | None, fits: dict | None = None, scaling: dict | None = None) -> list[dict]:
    """One row per quantity (see the module docs).

    ``tables``: the folder of table1.csv and table2.csv; ``findings``: the protocol study's
    (:func:`merge_findings`); ``fits``: the reproduction's FITS.json (its N, its amplitudes at
    the paper's exponents and its local exponents); ``scaling``: {"report": text, "sweep":
    rows} of results/scaling (finite size)."""
    t1 = _read_csv(tables / "table1.csv")
    t2 = {r["quantity"]: r for r in _read_csv(tables / "table2.csv")}
    sizes = campaign_N(fits)
    out = [_table1_row(q, h, t1, findings, fits, scaling, sizes) for q, h in TABLE1]
    out += [_table2_row(q, h, t2.get(q), findings, fits, scaling, sizes) for q, h in TABLE2]
    alpha = t2.get("alpha")
    if alpha:
        value, err, paper = float(alpha["ours"]), float(alpha["error"]), float(alpha["paper"])
        cell = (value, err, paper, 0.0)
        out.append(
            {
                "quantity": "alpha",
                "ours": fmt_pm(value, err) + " (error of the mean)",
                "paper": f"{paper:g}",
                "n": _n_text(sizes),
                "cause": f"{float(alpha['n_sigma']):+.1f} errors of the mean over the runs "
                f"({alpha.get('error_source') or 'error of the mean'}).",
                "status": status(
                    [cell], undetermined_because="error as large as the value" if undetermined(value, err) else None
                ),
            }
        )
    r_max = max_bidisperse_R(1.4)
    cause = (
        f"Derivation: no bidisperse mixture of rho = 1.4 has R above {r_max:.3f} (any "
        "number fraction, analysis.core.sizes.dispersity), so Table 1's R is not Eq. 4 of the "
        "mixtures its rho column names; a 50:50 mixture has R = 0.230 at size ratio "
        "(1 + R)/(1 - R) = 1.597.  Whether those were the paper's mixtures is the second "
        "hypothesis (results/protocol)."
    )
    explained = False
    if findings:
        text, _ = _mixture_cause(findings, "phi_c")
        cause += "  " + text
        explained = _mixtures_hold(findings)
    out.append(
        {
            "quantity": "R (Eq. 4)",
            "ours": f"{dispersity('bidisperse', 1.4):.3f} at rho = 1.4",
            "paper": "0.230 at rho = 1.4",
            "n": "-",
            "cause": cause,
            "status": EXPLAINED if explained else NOT_EXPLAINED,
        }
    )
    return out


def markdown(table: list[dict], sources: list[str]) -> str:
    md = [
        "## Disagreements with the paper",
        "",
        "One row per quantity of Tables 1-2 and the relaxation (analysis.reports.disagreements): "
        "ours (the range over size ratios for Table 1) at the N of our runs, the paper's "
        "(N = 32768), the evidence with its own N, and the status the evidence earns.  "
        "Sources: " + ", ".join(sources) + ".",
        "",
        "A row takes the first status whose rule its evidence meets:",
        "",
    ]
    md += [f"- *{name}*: {rule}." for name, rule in DEFINITIONS.items()]
    md += [""] + markdown_table(
        ["quantity", "ours", "paper", "N (ours)", "evidence", "status"],
        [[r["quantity"], r["ours"], r["paper"], r.get("n", "-"), r["cause"], r["status"]] for r in table],
    )
    counts = {}
    for r in table:
        counts[r["status"]] = counts.get(r["status"], 0) + 1
    md += ["", "Rows per status: " + ", ".join(f"{k} {v}" for k, v in counts.items()) + "."]
    return "\n".join(md) + "\n"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tables", required=True, help="folder of table1.csv, table2.csv, table2.md")
    parser.add_argument(
        "--findings", nargs="*", default=[], help="the protocol study's findings.json, one per campaign (N)"
    )
    parser.add_argument(
        "--fits", help="the reproduction's FITS.json (its N, amplitudes at the paper's exponents, local exponents)"
    )
    parser.add_argument("--scaling", help="the scaling campaign's results folder (report.md, sweep.csv): finite size")
    parser.add_argument("--out", required=True)
    args = parser.parse_args(argv)
    tables = Path(args.tables)
    findings = merge_findings([json.loads(Path(f).read_text()) for f in args.findings])
    # the tables by name: they sit beside this table, in the campaign and in its committed copy
    sources = ["table1.csv", "table2.csv"] + list(args.findings)
    fits = json.loads(Path(args.fits).read_text()) if args.fits else None
    if fits:
        sources.append("fits.json")
    scaling = None
    if args.scaling:
        folder = Path(args.scaling)
        scaling = {"report": (folder / "report.md").read_text(), "sweep": _read_csv(folder / "sweep.csv")}
        sources += [str(folder / "report.md"), str(folder / "sweep.csv")]
    out = Path(args.out)
    write_atomic(out, markdown(rows(tables, findings, fits, scaling), sources))
    print(out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
