"""Why phi_c is low: the growth protocol and the paper's mixtures, decided on the runs.

A section of the sweep report (analysis.reports.sweep) for campaigns that sweep the growth
protocol (T_START, GROW_DAMPING, T_EQUIL; the preset ``protocol``).  Two hypotheses for the
gap between this project's phi_c and Table 1's:

1. **The growth protocol.**  Disks grown from rest with the paper's damping have no velocity
   scale but g_r sigma, so phi_c cannot depend on g_r; the paper says it does.  A hot start
   (T_START), an elastic growth (GROW_DAMPING = 0) or an equilibrated gas (T_EQUIL) give the
   growth a temperature of its own.  Predicted: a protocol that shifts phi_c at rho = 1.4 up
   to the paper's 0.847454 *and* brings a dependence on g_r (phi_c rising as the growth
   slows).
2. **The paper's mixtures.**  Table 1's R column is not Eq. 4 of 50:50 mixtures of its rho
   (at rho = 1.4 Eq. 4 gives 0.167, the table 0.230), but close to the R of the 50:50
   mixtures of size ratio (1 + R)/(1 - R).  Predicted: the literal protocol at those size
   ratios gives the paper's phi_c row by row (at the same R), with no protocol change.

Every phi_c is that of analysis.campaign.critical (bracket midpoints of the seeds' scans, errors from
their scatter), each sweep point fitted on its own runs; every verdict of a run rests on the
paper's K/U < 1e-6 or on its recorded U plateau (analysis.run.relaxation).  A difference counts
when it exceeds two of its combined standard errors.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from analysis.core.plotting import save_png, subplots
from analysis.core.files import write_atomic
from analysis.core.markdown import row, table
from analysis.core.params import PARAMS

from analysis.campaign import conventions
from analysis.campaign.compare import FLAG_SIGMAS
from analysis.campaign.reproduction import paper_exponents, reference_table
from analysis.campaign.readers import (
    PAPER_GR,
    TABLE1_COLUMNS as COLUMNS,
    family_of as _family,
    is_literal,
    order_of,
    our_values,
    rate_growth,
    results_of,
)

__all__ = ["applies", "protocol_rows", "mixture_rows", "evidence_summary", "sections", "SIGNIFICANT"]

#: A difference is significant beyond this many combined standard errors: the comparisons'
#: (analysis.campaign.compare.FLAG_SIGMAS), recorded in the findings as ``significant``.
SIGNIFICANT = FLAG_SIGMAS
#: Largest difference of R between a mixture and the Table 1 row it is compared with (the
#: size ratios (1 + R)/(1 - R) are rounded to three decimals: R within 3e-4 of the row's).
R_MATCH = 0.01
#: The size ratio of the protocol comparison (the paper's relaxation analysis, Table 1's row).
PROTOCOL_RHO = "1.4"


def applies(names) -> bool:
    """True for a sweep over the growth protocol."""
    return bool(set(names) & {"T_start", "grow_damping", "t_equil"})


def _paper_rows() -> list[dict]:
    return reference_table("table1-critical-amplitudes")


def _paper_phi_c() -> float:
    """Table 1's phi_c at PROTOCOL_RHO."""
    return _paper_phi_c_at(PROTOCOL_RHO)


def _label(point: dict, phi0_common: float | None = None) -> str:
    t = float(point.get("T_start", 0.0))
    damping = float(point.get("grow_damping", 1.0))
    words = [
        "at rest" if t == 0 else f"hot T = {t:g}",
        "elastic growth" if damping == 0 else ("paper's damping" if damping == 1 else f"damping x {damping:g}"),
    ]
    if float(point.get("t_equil", 0.0)) > 0:
        words.append(f"equilibrated {float(point['t_equil']):g} t_u")
    if "phi0" in point and float(point["phi0"]) != phi0_common:
        words.append(f"phi0 = {float(point['phi0']):g}")
    return ", ".join(words)


def phi_c_if_undecided_jammed(points) -> tuple[float, float, int]:
    """phi_c (mean of the seeds' bracket midpoints, its standard error, seeds) with every
    undecided run counted as jammed: the other bound of phi_c while runs are undecided
    (the default counts them as not jammed).  ``points``: FITS.json points with verdicts."""
    mids = []
    for seed in sorted({p["seed"] for p in points}):
        mine = [p for p in points if p["seed"] == seed]
        above = [p["phi"] for p in mine if p.get("verdict") in ("jammed", "undecided")]
        if not above:
            continue
        hi = min(above)
        below = [p["phi"] for p in mine if p.get("verdict") == "unjammed" and p["phi"] < hi]
        if below:
            mids.append(0.5 * (max(below) + hi))
    if not mids:
        return math.nan, math.nan, 0
    err = float(np.std(mids, ddof=1) / math.sqrt(len(mids))) if len(mids) > 1 else math.nan
    return float(np.mean(mids)), err, len(mids)


def protocol_rows(raw, fits_paths) -> list[dict]:
    """One row per sweep point at rho = 1.4: the protocol, g_r, phi_c +- error, per-seed
    brackets, undecided runs, psi_6 of its runs."""
    rows = []
    phi0s = [_family(point)[3] for point, _ in raw]
    common = max(set(phi0s), key=phi0s.count) if phi0s else None  # the campaign's PHI0
    for (point, fits), path in zip(raw, fits_paths):
        entry = fits["per_rho"].get(PROTOCOL_RHO)
        if entry is None:
            continue
        row = {
            "point": point,
            "label": _label(point, common),
            "family": _family(point),
            "gr": float(point.get("gr", math.nan)),
            "n_runs": entry["n_runs"],
            "n_undecided": entry.get("n_undecided", 0),
            "phi_c": math.nan,
            "phi_c_err": math.nan,
            "brackets": {},
        }
        if "critical" in entry:
            row["phi_c"], row["phi_c_err"] = our_values(entry)["phi_c"]
            row["brackets"] = entry["critical"].get("brackets", {})
        row["phi_c_undecided_jammed"], row["phi_c_undecided_jammed_err"], _ = phi_c_if_undecided_jammed(entry["points"])
        relax = fits.get("relaxation", {})
        if float(relax.get("rho", math.nan)) == float(PROTOCOL_RHO):
            for name in ("kappa", "nu"):
                fit = relax.get(name, {})
                if "values" in fit:
                    row[name] = fit["values"]["exponent"]
                    row[name + "_err"] = fit["errors"]["exponent"]
        row |= order_of(results_of(Path(path).parent, PROTOCOL_RHO))
        rows.append(row)
    literal = {r["gr"]: r for r in rows if is_literal(r["point"]) and r["family"][3] == common}
    for r in rows:
        ref = literal.get(r["gr"])
        if ref is not None and ref is not r:
            r["shift"] = r["phi_c"] - ref["phi_c"]
            r["shift_err"] = math.hypot(r["phi_c_err"], ref["phi_c_err"])
    # the rate dependence of each protocol: phi_c at the slowest minus the fastest g_r
    by_family = {}
    for r in rows:
        by_family.setdefault(r["family"], []).append(r)
    for family, group in by_family.items():
        group = sorted((g for g in group if math.isfinite(g["phi_c"])), key=lambda g: g["gr"])
        if len(group) >= 2:
            slow, fast = group[0], group[-1]
            for g in group:
                g["rate_change"] = slow["phi_c"] - fast["phi_c"]
                g["rate_change_err"] = math.hypot(slow["phi_c_err"], fast["phi_c_err"])
                g["rate_span"] = (slow["gr"], fast["gr"])
    return sorted(rows, key=lambda r: (r["family"], -r["gr"]))


def protocol_verdict(rows) -> list[str]:
    """Per protocol: does it reach the paper's phi_c at rho = 1.4, and does its phi_c depend
    on g_r as the paper says (rising as the growth slows)?"""
    paper = _paper_phi_c()
    lines = []
    seen = set()
    for r in rows:
        if not math.isfinite(r["phi_c"]):
            lines.append(f"* {r['label']}, g_r = {r['gr']:g}: no phi_c ({r['n_runs']} runs).")
            continue
        gap = r["phi_c"] - paper
        reaches = abs(gap) <= SIGNIFICANT * r["phi_c_err"]
        text = (
            f"* **{r['label']}**, g_r = {r['gr']:g}: phi_c = {r['phi_c']:.4f} ± "
            f"{r['phi_c_err']:.4f}, {gap:+.4f} from the paper's {paper:.6f} ("
            + ("within" if reaches else "beyond")
            + f" {SIGNIFICANT:g} errors)"
        )
        if "shift" in r:
            text += f"; {r['shift']:+.4f} ± {r['shift_err']:.4f} from the literal protocol at the same g_r"
        text += "."
        if "rate_change" in r and r["family"] not in seen:
            seen.add(r["family"])
            dep = r["rate_change"] > SIGNIFICANT * r["rate_change_err"]
            text += (
                f"  Rate: phi_c(g_r = {r['rate_span'][0]:g}) - phi_c({r['rate_span'][1]:g})"
                f" = {r['rate_change']:+.4f} ± {r['rate_change_err']:.4f}: "
                + (
                    "phi_c rises as the growth slows, as the paper says."
                    if dep
                    else "no significant rise as the growth slows."
                )
            )
        lines.append(text)
    return lines


def _paper_phi_c_at(rho_key: str):
    """Table 1's phi_c at a size ratio of its grid (rho_key as a folder writes it), else None."""
    for r in _paper_rows():
        if abs(float(r["rho"]) - float(rho_key)) < 1e-9:
            return float(r["phi_c"])
    return None


def _phi_c_per_point(raw, fits_paths=None, grid_only=True) -> dict:
    """phi_c of every (protocol family, g_r, size ratio) of the sweep: (phi_c, error, Table 1's
    phi_c or None, packings with a crystallised run, R of the diameters).  ``grid_only``: only
    the size ratios of Table 1's grid."""
    found = {}
    for k, (point, fits) in enumerate(raw):
        for key, entry in fits["per_rho"].items():
            paper = _paper_phi_c_at(key)
            if (grid_only and paper is None) or "critical" not in entry:
                continue
            phi, err = our_values(entry)["phi_c"]
            if math.isfinite(phi):
                order = order_of(results_of(Path(fits_paths[k]).parent, key)) if fits_paths else {}
                found[(_family(point), float(point.get("gr", math.nan)), key)] = (
                    phi,
                    err,
                    paper,
                    order.get("crystallised", 0),
                    entry.get("R", math.nan),
                )
    return found


def size_ratio_rows(raw, fits_paths=None) -> list[dict]:
    """Every protocol against the literal protocol at the same size ratio, g_r and PHI0, at
    each size ratio of Table 1's grid where both ran: the shift, and the gap of either to the
    paper's row.  One row per (protocol, g_r, rho).  ``crystallised``: packings (seeds) of
    the protocol and of the literal protocol with a crystallised run (analysis.run.order, from
    the runs beside ``fits_paths``): such a size ratio is no test of amorphous jamming."""
    found = {k: v[:4] for k, v in _phi_c_per_point(raw, fits_paths).items()}
    rows = []
    for (family, gr, key), (phi, err, paper, crystallised) in sorted(found.items()):
        if family[:3] == (0.0, 1.0, 0.0):
            continue
        ref = found.get(((0.0, 1.0, 0.0, family[3]), gr, key))
        if ref is None:
            continue
        point = dict(zip(("T_start", "grow_damping", "t_equil", "phi0"), family))
        rows.append(
            {
                "family": family,
                "label": _label(point, family[3]),
                "gr": gr,
                "rho": float(key),
                "phi_c": phi,
                "phi_c_err": err,
                "literal": ref[0],
                "literal_err": ref[1],
                "paper": paper,
                "shift": phi - ref[0],
                "shift_err": math.hypot(err, ref[1]),
                "gap": phi - paper,
                "literal_gap": ref[0] - paper,
                "crystallised": [crystallised, ref[3]],
                "amorphous": crystallised == 0 and ref[3] == 0,
            }
        )
    return rows


def size_ratio_verdict(rows) -> list[str]:
    """Per protocol (one set of parameters for every size ratio): at how many size ratios it
    shifts phi_c significantly, and at how many it reaches the paper's row."""
    lines = []
    groups = {}
    for r in rows:
        groups.setdefault((r["family"], r["gr"]), []).append(r)
    for (family, gr), all_rows in groups.items():
        group = [r for r in all_rows if r.get("amorphous", True)]
        left = [f"{r['rho']:g}" for r in all_rows if not r.get("amorphous", True)]
        if not group:
            lines.append(
                f"* **{all_rows[0]['label']}**, g_r = {gr:g}: every size ratio "
                f"({', '.join(left)}) has crystallised packings: no test."
            )
            continue
        shifted = [r for r in group if r["shift"] > SIGNIFICANT * r["shift_err"]]
        reach = [r for r in group if abs(r["gap"]) <= SIGNIFICANT * r["phi_c_err"]]
        literal_reach = [r for r in group if abs(r["literal_gap"]) <= SIGNIFICANT * r["literal_err"]]
        gap = np.array([r["gap"] for r in group])
        rhos = ", ".join(f"{r['rho']:g}" for r in group)
        lines.append(
            f"* **{group[0]['label']}**, g_r = {gr:g}, at {len(group)} size ratios "
            f"({rhos}): phi_c "
            f"shifted up beyond {SIGNIFICANT:g} errors at {len(shifted)}; within "
            f"{SIGNIFICANT:g} errors of the paper's row at {len(reach)} (the literal "
            f"protocol: {len(literal_reach)}); its gap to the paper {gap.min():+.4f} … "
            f"{gap.max():+.4f} against the literal protocol's "
            f"{min(r['literal_gap'] for r in group):+.4f} … "
            f"{max(r['literal_gap'] for r in group):+.4f}."
            + (f"  Left out, crystallised packings (analysis.run.order): rho {', '.join(left)}." if left else "")
        )
    return lines or ["* No protocol ran beside the literal one at a size ratio of Table 1."]


def rate_rows(raw, fits_paths=None) -> list[dict]:
    """The rate dependence of each protocol at each size ratio where it ran at two g_r or
    more: phi_c at the slowest minus the fastest growth.  One row per (protocol, rho), with
    R (Eq. 4, of the diameters used) and the crystallised packings at either rate (the
    paper blames crystallisation for the strong rate dependence at small R)."""
    found = _phi_c_per_point(raw, fits_paths, grid_only=False)
    by = {}
    for (family, gr, key), value in found.items():
        by.setdefault((family, key), []).append((gr, value))
    rows = []
    for (family, key), group in sorted(by.items(), key=lambda kv: (kv[0][0], float(kv[0][1]))):
        if len(group) < 2:
            continue
        (slow_gr, slow), (fast_gr, fast) = min(group), max(group)
        point = dict(zip(("T_start", "grow_damping", "t_equil", "phi0"), family))
        rows.append(
            {
                "family": family,
                "label": _label(point, family[3]),
                "rho": float(key),
                "R": fast[4],
                "slow_gr": slow_gr,
                "fast_gr": fast_gr,
                "slow": slow[0],
                "slow_err": slow[1],
                "fast": fast[0],
                "fast_err": fast[1],
                "change": slow[0] - fast[0],
                "change_err": math.hypot(slow[1], fast[1]),
                "crystallised": [slow[3], fast[3]],
            }
        )
    return rows


def rate_verdict(rows) -> list[str]:
    """Per protocol measured at two rates at two size ratios or more: does its rate
    dependence grow towards small R, as the paper describes (its Fig. 1 discussion)?"""
    groups = {}
    for r in rows:
        groups.setdefault(r["family"], []).append(r)
    lines = []
    for family, group in groups.items():
        g = rate_growth(group)
        if g is None:
            continue
        small, large, diff, err, grows = g["small"], g["large"], g["diff"], g["err"], g["grows"]
        lines.append(
            f"* **{group[0]['label']}**: the rise of phi_c from g_r = {small['fast_gr']:g} to "
            f"{small['slow_gr']:g} is {small['change']:+.4f} ± {small['change_err']:.4f} at the "
            f"smallest R ({small['R']:.3f}, rho = {small['rho']:g}) and {large['change']:+.4f} ± "
            f"{large['change_err']:.4f} at the largest ({large['R']:.3f}, rho = "
            f"{large['rho']:g}): difference {diff:+.4f} ± {err:.4f}, "
            + (
                "the rate dependence grows towards small R, as the paper describes."
                if grows
                else "the rate dependence shrinks towards small R, against the paper's description."
                if g["shrinks"]
                else "no significant growth towards small R."
            )
            + (
                f"  Crystallised packings at small R (slow, fast): {small['crystallised'][0]}, "
                f"{small['crystallised'][1]}."
                if any(small["crystallised"])
                else ""
            )
        )
    return lines or ["* No protocol ran at two rates at two size ratios: the rate dependence against R is untested."]


#: The growths whose collision overlap sqrt(T/k_n) is at most this [sigma_L] count as near-hard
#: disks for reading the paper's temperature off the control parameter.
NEAR_HARD_OVERLAP = 1e-3
#: Two hot elastic growths are the same experiment in the hard-disk limit when their control
#: parameters g_r / sqrt(T) (sigma_L = m_L = 1) agree within this relative tolerance.
CONTROL_MATCH = 0.02


def control_rows(rows) -> list[dict]:
    """The hot elastic growths at rho = PROTOCOL_RHO (GROW_DAMPING = 0, T_START > 0, no
    equilibration, the campaign's PHI0) with their control parameter.

    An elastic growth of hard disks is invariant under v -> lambda v, t -> t / lambda,
    g_r -> lambda g_r, T -> lambda^2 T: its outcome depends on g_r sigma / sqrt(T / m) only
    (sigma_L = m_L = 1: ``control`` = g_r / sqrt(T)).  The disks' softness breaks the symmetry
    by the collision overlap over the diameter, about sqrt(T / k_n) (``softness``, at the
    paper's k_n); the relaxation (eta_n = 1) is outside it."""
    phi0s = [r["family"][3] for r in rows]
    common = max(set(phi0s), key=phi0s.count) if phi0s else None
    out = []
    for r in rows:
        t, damping, t_equil, phi0 = r["family"]
        if t > 0 and damping == 0 and t_equil == 0 and phi0 == common and math.isfinite(r["phi_c"]):
            out.append(r | {"T": t, "control": r["gr"] / math.sqrt(t), "softness": math.sqrt(t / PARAMS["kn"].default)})
    return sorted(out, key=lambda r: (round(math.log10(r["control"]), 6), r["gr"]))


def control_pairs(controls) -> list[dict]:
    """Pairs of hot elastic growths at the same control parameter (within CONTROL_MATCH) but
    different (T, g_r): the test of the hard-disk scaling."""
    pairs = []
    for i, a in enumerate(controls):
        for b in controls[i + 1 :]:
            if abs(a["control"] / b["control"] - 1) <= CONTROL_MATCH and a["gr"] != b["gr"]:
                diff, err = a["phi_c"] - b["phi_c"], math.hypot(a["phi_c_err"], b["phi_c_err"])
                pairs.append({"a": a, "b": b, "diff": diff, "err": err, "same": abs(diff) <= SIGNIFICANT * err})
    return pairs


def control_verdict(controls, pairs) -> list[str]:
    """The scaling test, and which control parameters give the paper's phi_c (and so which
    temperatures at the paper's g_r = 1e-4)."""
    if not controls:
        return ["* No hot elastic growth at rho = " + PROTOCOL_RHO + "."]
    paper = _paper_phi_c()
    lines = []
    for p in pairs:
        a, b = p["a"], p["b"]
        lines.append(
            f"* Same control parameter {a['control']:.3g}: T = {a['T']:g} at g_r = "
            f"{a['gr']:g} gives {a['phi_c']:.4f} ± {a['phi_c_err']:.4f}, T = {b['T']:g} at "
            f"g_r = {b['gr']:g} gives {b['phi_c']:.4f} ± {b['phi_c_err']:.4f}: difference "
            f"{p['diff']:+.4f} ± {p['err']:.4f}, "
            + (
                f"the same within {SIGNIFICANT:g} errors: the growth is the hard-disk one."
                if p["same"]
                else "different: the scaling does not hold here."
            )
        )
    if not pairs:
        lines.append("* No two hot elastic growths share a control parameter: the scaling is untested.")
    hard = [c for c in controls if c["softness"] <= NEAR_HARD_OVERLAP]
    if len(hard) < len(controls):
        lines.append(
            f"* The paper's temperature is read off the near-hard growths only "
            f"(collision overlap at most {NEAR_HARD_OVERLAP:g} sigma_L: T <= "
            f"{max(c['T'] for c in hard) if hard else 0:g}), the hard-disk scaling "
            f"being what maps a control parameter to a temperature."
        )
    reach = [c for c in hard if abs(c["phi_c"] - paper) <= SIGNIFICANT * c["phi_c_err"]]
    if reach:
        lo, hi = min(c["control"] for c in reach), max(c["control"] for c in reach)
        lines.append(
            f"* The paper's phi_c ({paper:.6f}) within {SIGNIFICANT:g} errors at control parameters "
            f"{lo:.3g} … {hi:.3g} (of {hard[0]['control']:.3g} … "
            f"{hard[-1]['control']:.3g} measured): at the paper's g_r = "
            f"{PAPER_GR:g}, a gas temperature T = (g_r / control)^2 = "
            f"{(PAPER_GR / hi) ** 2:.2g} … {(PAPER_GR / lo) ** 2:.2g} (m_u l_u^2/t_u^2), "
            "a value the paper does not state."
        )
    else:
        lines.append(f"* No hot elastic growth gives the paper's phi_c within {SIGNIFICANT:g} errors.")
    slow = controls[0]
    lines.append(
        f"* The smallest control parameter measured, {slow['control']:.3g} (T = "
        f"{slow['T']:g}, g_r = {slow['gr']:g}; collision overlap about "
        f"{slow['softness']:.1g} sigma_L): phi_c = {slow['phi_c']:.4f} ± "
        f"{slow['phi_c_err']:.4f}, {slow['phi_c'] - paper:+.4f} from the paper."
    )
    return lines


def _control_figure(controls, literal, path: Path) -> None:
    paper = _paper_phi_c()
    fig, ax = subplots(figsize=(6, 4.2), constrained_layout=True)
    for t in sorted({c["T"] for c in controls}):
        mine = [c for c in controls if c["T"] == t]
        ax.errorbar(
            [c["control"] for c in mine],
            [c["phi_c"] for c in mine],
            yerr=[c["phi_c_err"] for c in mine],
            fmt="o-",
            capsize=3,
            label=f"T = {t:g}",
        )
    ax.axhline(paper, color="k", ls="--", lw=1, label="paper (Table 1, g_r = 1e-4)")
    for r in literal:
        ax.axhspan(r["phi_c"] - r["phi_c_err"], r["phi_c"] + r["phi_c_err"], color="grey", alpha=0.25, lw=0)
    if literal:
        ax.plot([], [], color="grey", alpha=0.5, lw=6, label="literal protocol (at rest)")
    ax.set_xscale("log")
    ax.set_xlabel("control parameter g_r sigma_L / sqrt(T / m_L)")
    ax.set_ylabel(f"phi_c (rho = {PROTOCOL_RHO})")
    ax.set_title("Hot elastic growth: phi_c against its one control parameter")
    ax.legend(fontsize=8)
    save_png(fig, path)


def mixture_rows(raw, protocol=is_literal) -> list[dict]:
    """The second hypothesis: the size ratios off the paper's grid of the sweep points that
    ``protocol(point)`` selects (the literal protocol), each against the paper's row of the
    nearest R (Table 1's R column), every Table 1 column."""
    paper = _paper_rows()
    phi0s = [_family(point)[3] for point, _ in raw]
    common = max(set(phi0s), key=phi0s.count) if phi0s else None
    rows = []
    for point, fits in raw:
        if not protocol(point):
            continue
        for key, entry in sorted(fits["per_rho"].items(), key=lambda kv: float(kv[0])):
            if "critical" not in entry:
                continue
            ref = min(paper, key=lambda p: abs(float(p["R"]) - entry["R"]))
            if abs(float(ref["R"]) - entry["R"]) > R_MATCH:
                continue  # no Table 1 row has this R (e.g. rho = 1.4 itself: 0.167)
            row = {
                "label": _label(point, common),
                "rho": float(key),
                "R": entry["R"],
                "paper_rho": float(ref["rho"]),
                "paper_R": float(ref["R"]),
                "gr": float(point.get("gr", math.nan)),
                "n_runs": entry["n_runs"],
                "columns": {},
            }
            for col, pcol, head in COLUMNS:
                value, err = our_values(entry)[col]
                ours_paper = float(ref[pcol])
                row["columns"][head] = (value, err, ours_paper)
            rows.append(row)
    return rows


def _n_sigma(value, err, paper):
    return (value - paper) / err if err and math.isfinite(err) and err > 0 else math.nan


def mixture_verdict(rows) -> list[str]:
    """Does phi_c agree with the paper's row of the same R, R by R?"""
    matched = [r for r in rows if abs(r["R"] - r["paper_R"]) <= R_MATCH]
    if not matched:
        return ["* No size ratio of the campaign has the R of a Table 1 row: no test."]
    agree = []
    for r in matched:
        value, err, paper = r["columns"]["phi_c"]
        agree.append(abs(value - paper) <= SIGNIFICANT * err)
    deltas = np.array([r["columns"]["phi_c"][0] - r["columns"]["phi_c"][2] for r in matched])
    errs = np.array([r["columns"]["phi_c"][1] for r in matched])
    w = 1 / errs**2
    mean, mean_err = float(np.sum(w * deltas) / np.sum(w)), float(np.sum(w) ** -0.5)
    chi2 = float(np.sum((deltas / errs) ** 2))
    return [
        f"* phi_c at the paper's R: {sum(agree)} of {len(matched)} size ratios within "
        f"{SIGNIFICANT:g} errors of the paper's row of the same R; weighted mean "
        f"difference {mean:+.4f} ± {mean_err:.4f}, chi^2 = {chi2:.1f} for {len(matched)} "
        "rows.  "
        + (
            "The relabelled mixtures reproduce Table 1's phi_c."
            if all(agree)
            else "The relabelled mixtures do not reproduce every row of Table 1's phi_c."
        )
    ]


def evidence_summary(raw, fits_paths) -> dict:
    """Over every run of the campaign: verdicts, what decided the runs cut at TMAX, where
    their kinetic energy sits, and the relaxation lengths against delta phi."""
    counts, tmax_runs, lengths = {}, [], []
    for (point, fits), path in zip(raw, fits_paths):
        for key, entry in fits["per_rho"].items():
            dphi = {(p["phi"], p["seed"]): p.get("dphi") for p in entry["points"]}
            for result in results_of(Path(path).parent, key):
                verdict = result.get("verdict", "undecided")
                stop = result["stop_reason"]
                counts[(stop, verdict)] = counts.get((stop, verdict), 0) + 1
                ev = result.get("evidence") or {}
                rel = result["relaxation"]
                d = dphi.get((result["phi"], result["seed"]))
                lengths.append(
                    {
                        "literal": is_literal(point),
                        "dphi": d,
                        "stop": stop,
                        "t_KU_paper": ev.get("t_KU_paper", math.nan),
                        "t_U_plateau": ev.get("t_U_plateau", math.nan),
                        "t_end": result["t_relax"],
                    }
                )
                if stop == "tmax":
                    k = rel["K"][-1]
                    tmax_runs.append(
                        {
                            "U_change": ev.get("U_change_last_decade", math.nan),
                            "verdict": verdict,
                            "rattler_share": (rel["K_rattlers"][-1] / k) if k > 0 else math.nan,
                        }
                    )
    return {"counts": counts, "tmax": tmax_runs, "lengths": lengths}


def convention_inputs(raw, fits_paths):
    """The literal protocol's jammed runs above phi_c per size ratio (FITS.json points with
    the g_+ variants of their result.json), and the closed brackets per packing."""
    per_rho, brackets = {}, {}
    for (point, fits), path in zip(raw, fits_paths):
        if not is_literal(point):
            continue
        gr = point.get("gr", "")
        for key, entry in fits["per_rho"].items():
            if "critical" not in entry:
                continue
            name = f"{key} (g_r {gr})"
            extra = {(r["phi"], r["seed"]): r for r in results_of(Path(path).parent, key)}
            runs = []
            for p in entry["points"]:
                if not p.get("jammed") or not p.get("dphi", 0) > 0:
                    continue
                res = extra.get((p["phi"], p["seed"]), {})
                runs.append(
                    p
                    | {
                        "rho_key": name,
                        "g_plus_smoothed": res.get("g_plus_smoothed", math.nan),
                        "g_plus_fixed_bin": res.get("g_plus", math.nan),
                    }
                )
            if runs:
                per_rho[name] = runs
            for seed, (lo, hi) in entry["critical"].get("brackets", {}).items():
                if lo is not None and hi is not None:
                    brackets[(name, int(seed))] = (lo, hi)
    return per_rho, brackets


def convention_fits(raw, fits_paths) -> dict:
    """{"g_plus": ..., "mu": ..., "mu_bias": ...} of analysis.campaign.conventions on the literal
    protocol's runs (empty without runs)."""
    per_rho, brackets = convention_inputs(raw, fits_paths)
    if not per_rho:
        return {}
    out = {
        "g_plus": conventions.g_plus_conventions(per_rho),
        "mu": conventions.mu_conventions(per_rho, brackets),
        "windows": conventions.exponent_windows(per_rho),
        "at_paper_exponents": conventions.amplitudes_at_exponents(per_rho, paper_exponents()),
    }
    default = out["mu"].get("default", {})
    if "exponent" in default:
        dphi = {}
        for name, runs in per_rho.items():
            for r in runs:
                dphi.setdefault((name, r["seed"]), []).append(r["dphi"])
        half = {k: 0.5 * (hi - lo) for k, (lo, hi) in brackets.items()}
        out["mu_bias"] = conventions.mu_bias({k: v for k, v in dphi.items() if k in half}, half, scatter=default["rms"])
    return out


def convention_lines(found: dict) -> list[str]:
    """The section on the analysis conventions (analysis.campaign.conventions) of A_+ and mu."""
    if not found:
        return []
    g, m = found["g_plus"], found["mu"]
    paper = {f"{float(r['rho']):.1f}": r for r in _paper_rows()}
    md = [
        "## Analysis conventions: A_+ and mu on the literal protocol's runs",
        "",
        "No new simulation: the runs above are re-fitted under each convention "
        "(analysis.campaign.conventions; the project's own stays the default).  Pooled fits over "
        "the size ratios (and rates) of the literal protocol, one exponent, one amplitude "
        "each.",
        "",
    ]
    md += table(["g_+ convention", "eta_+", "A_+ per size ratio", "A_+ of rho = 1.4 / paper's 0.112"])
    md += [_g_plus_line(name, fit, paper) for name, fit in g.items()]
    md += [""] + table(["mu convention", "mu", "points"], [_mu_cells(name, fit) for name, fit in m.items()])
    if "mu_bias" in found:
        md += _bias_lines(found["mu_bias"])
    if "windows" in found:
        md += _window_lines(found["windows"])
    if found.get("at_paper_exponents"):
        md += _at_paper_lines(found["at_paper_exponents"], paper)
    return md + [""]


def _g_plus_line(name: str, fit: dict, paper: dict) -> str:
    """One g_+ convention's line of the table: eta_+, A_+ per size ratio, rho = 1.4's A_+ / the paper's."""
    if "exponent" not in fit:
        # the two empty cells as "| |", the bytes this line always had (row() writes "|  |")
        return f"| {name} | no fit: {fit['error']} | | |"
    amps = "; ".join(f"{k}: {v:.3g}" for k, (v, _) in sorted(fit["amplitudes"].items()))
    ratios = [v / float(paper["1.4"]["A_plus"]) for k, (v, _) in fit["amplitudes"].items() if k.startswith("1.4 ")]
    return row(
        [name, f"{fit['exponent']:.3f} ± {fit['exponent_err']:.3f}", amps, ", ".join(f"{x:.2f}" for x in ratios) or "-"]
    )


def _mu_cells(name: str, fit: dict) -> list:
    """One mu convention's cells: mu ± error and its points, or why it has no fit."""
    if "exponent" in fit:
        return [name, f"{fit['exponent']:.3f} ± {fit['exponent_err']:.3f}", fit["n_points"]]
    return [name, f"no fit: {fit['error']}", 0]


def _bias_lines(bias: dict) -> list[str]:
    """The midpoint estimator's own bias of mu, on synthetic packings."""
    md: list[str] = []
    md += [
        "",
        f"The midpoint estimator's own bias, on synthetic packings with mu = "
        f"{bias['mu_true']} at these runs' delta phi and brackets (true phi_c uniform "
        f"in each bracket, log-normal scatter {bias['scatter']:.3f} = the default "
        f"fit's rms residual; {bias['draws']} draws, seed {bias['seed']}): fitted mu "
        f"= {bias['mean']:.3f} ± {bias['sd']:.3f}, a bias of {bias['bias']:+.3f}.",
    ]
    return md


def _window_lines(windows: dict) -> list[str]:
    """Table 2's exponents in windows of delta phi, one decade each."""
    md: list[str] = []
    table2 = paper_exponents()
    names = list(next(iter(windows.values())))
    md += [
        "",
        "Table 2's exponents of the statics in windows of delta phi, one decade each "
        "(analysis.campaign.conventions.exponent_windows; the same runs, pooled over the size "
        "ratios as above): a local exponent that drifts from decade to decade makes the "
        "fitted value a property of the window.",
        "",
    ]
    md += table(
        ["exponent", "paper"] + [f"delta phi {n}" for n in names],
        [
            [name, table2.get(name, "-")]
            + [
                f"{f['exponent']:.3f} ± {f['exponent_err']:.3f} ({f['n_points']})" if "exponent" in f else "-"
                for f in fits.values()
            ]
            for name, fits in windows.items()
        ],
    )
    return md


def _at_paper_lines(at_paper: dict, paper: dict) -> list[str]:
    """Table 1's amplitudes with each exponent fixed at the paper's."""
    md: list[str] = []
    keys = sorted({k for row in at_paper.values() for k in row}, key=lambda k: (float(k.split()[0]), k))
    md += [
        "",
        "Table 1's amplitudes with each exponent fixed at the paper's (Table 2): "
        "ours ± error / the paper's row of the same size ratio (a mixture off the "
        "paper's grid: ours only).",
        "",
    ]
    if not keys:
        # no size ratio has an amplitude: the bytes this table always had then (an empty
        # column the helper would not write)
        return md + ["| amplitude |  |", "|---|"] + [f"| {amp} |  |" for amp in at_paper]
    md += table(["amplitude"] + keys, [[amp] + _at_paper_cells(amp, at, keys, paper) for amp, at in at_paper.items()])
    return md


def _at_paper_cells(amp: str, at: dict, keys: list, paper: dict) -> list[str]:
    """One amplitude's cells at the paper's exponent: ours ± error / the paper's row ("-" where not fitted)."""
    cells = []
    for k in keys:
        if k not in at:
            cells.append("-")
            continue
        a, e = at[k]
        ref = paper.get(k.split()[0])
        cells.append(f"{a:.3g} ± {e:.2g}" + (f" / {float(ref[amp]):.3g}" if ref else ""))
    return cells


def _lengths_figure(lengths, path: Path) -> None:
    fig, ax = subplots(figsize=(6, 4.2), constrained_layout=True)
    for key, marker, name in (
        ("t_KU_paper", "o", "K/U < 1e-6 (the paper's criterion)"),
        ("t_U_plateau", "s", "U within 1e-3 of its final value"),
    ):
        pts = [
            (r["dphi"], r[key]) for r in lengths if r["dphi"] is not None and r["dphi"] > 0 and math.isfinite(r[key])
        ]
        if pts:
            x, y = zip(*pts)
            ax.loglog(x, y, marker, mfc="none", label=name, alpha=0.7)
    cut = [(r["dphi"], r["t_end"]) for r in lengths if r["stop"] == "tmax" and r["dphi"] is not None and r["dphi"] > 0]
    if cut:
        x, y = zip(*cut)
        ax.loglog(x, y, "v", color="grey", label="cut at TMAX before K/U < 1e-6", alpha=0.5)
    ax.set_xlabel("delta phi = phi - phi_c (per packing)")
    ax.set_ylabel("relaxation length [t_u]")
    ax.legend(fontsize=8)
    ax.set_title("Critical slowing down: relaxation lengths against delta phi")
    save_png(fig, path)


def _protocol_figure(rows, path: Path) -> None:
    paper = _paper_phi_c()
    fig, ax = subplots(figsize=(7, 4.5), constrained_layout=True)
    labels = list(dict.fromkeys(r["label"] for r in rows))
    for gr, marker in zip(sorted({r["gr"] for r in rows}, reverse=True), "os^Dv"):
        mine = [r for r in rows if r["gr"] == gr and math.isfinite(r["phi_c"])]
        ax.errorbar(
            [labels.index(r["label"]) for r in mine],
            [r["phi_c"] for r in mine],
            yerr=[r["phi_c_err"] for r in mine],
            fmt=marker,
            capsize=3,
            label=f"g_r = {gr:g}",
        )
    ax.axhline(paper, color="k", ls="--", lw=1, label="paper (Table 1)")
    ax.set_xticks(range(len(labels)), labels, rotation=30, ha="right", fontsize=7)
    ax.set_ylabel("phi_c (rho = 1.4)")
    ax.legend(fontsize=8)
    save_png(fig, path)


def sections(raw, fits_paths, out: Path) -> list[str]:
    """The markdown of the protocol study, its figures, protocol.csv and findings.json in
    ``out``: computed (:func:`compute_study`), written, then rendered (:func:`render_study`)."""
    out = Path(out)
    study = compute_study(raw, fits_paths)
    _protocol_figure(study["rows"], out / "protocol_phi_c.png")
    _lengths_figure(study["evidence"]["lengths"], out / "relaxation_lengths.png")
    _write_protocol_csv(study["rows"], out / "protocol.csv")
    _control_figure(study["controls"], study["literal_here"], out / "protocol_control.png")
    md = render_study(study)
    write_findings(
        out / "findings.json",
        study["rows"],
        study["mixtures"],
        study["evidence"],
        study["found"],
        study["ratios"],
        study["controls"],
        study["pairs"],
        study["rates"],
        study["sizes"],
    )
    return md


def compute_study(raw, fits_paths) -> dict:
    """Every row of the protocol study: per protocol and rate, per size ratio, the rate
    dependence, the control parameter of the hot elastic growth, the mixtures (literal and
    other protocols), what the verdicts rest on and the convention fits."""
    rows = protocol_rows(raw, fits_paths)
    controls = control_rows(rows)
    literal_here = [
        r
        for r in rows
        if is_literal(r["point"])
        and math.isfinite(r["phi_c"])
        and r["family"][3] == (controls[0]["family"][3] if controls else None)
    ]
    return {
        "rows": rows,
        "mixtures": mixture_rows(raw),
        "evidence": evidence_summary(raw, fits_paths),
        "ratios": size_ratio_rows(raw, fits_paths),
        "rates": rate_rows(raw, fits_paths),
        "controls": controls,
        "pairs": control_pairs(controls),
        "literal_here": literal_here,
        "others": mixture_rows(raw, lambda point: not is_literal(point)),
        "found": convention_fits(raw, fits_paths),
        "sizes": sorted({n for _, fits in raw for e in fits["per_rho"].values() for n in e.get("N", [])}),
    }


#: A protocol's columns in protocol.csv and findings.json: its phi_c (with the undecided runs
#: counted either way), its shift from the literal protocol, its rate change and its order.
PROTOCOL_COLUMNS = (
    "label",
    "gr",
    "n_runs",
    "n_undecided",
    "phi_c",
    "phi_c_err",
    "phi_c_undecided_jammed",
    "phi_c_undecided_jammed_err",
    "shift",
    "shift_err",
    "rate_change",
    "rate_change_err",
    "psi6_global",
    "crystallised",
)


def _write_protocol_csv(rows, path: Path) -> None:
    keys = [*PROTOCOL_COLUMNS, "runs"]
    write_atomic(
        path,
        ",".join(keys)
        + "\n"
        + "".join(
            ",".join(f'"{r.get(k, "")}"' if k == "label" else str(r.get(k, "")) for k in keys) + "\n" for r in rows
        ),
    )


def render_study(study: dict) -> list[str]:
    """The markdown of the protocol study that :func:`compute_study` computed."""
    return (
        _protocols_md(study["rows"])
        + _size_ratios_md(study["ratios"])
        + _rates_md(study["rates"])
        + _control_md(study["controls"], study["pairs"])
        + _mixtures_md(study["mixtures"], study["others"])
        + _evidence_md(study["evidence"])
        + convention_lines(study["found"])
    )


def _protocols_md(rows) -> list[str]:
    """phi_c per protocol and rate, and the verdict on the first hypothesis."""
    md = [
        "## Why phi_c is low: the growth protocol",
        "",
        f"phi_c at rho = {PROTOCOL_RHO} for each growth protocol (analysis.sections.protocol; "
        "T_START, GROW_DAMPING, T_EQUIL, PHI0 are template parameters, analysis.core.params).  "
        "shift: against the literal protocol (at rest, the paper's damping) at the same "
        "g_r; errors: the seeds' scatter of their bracket midpoints, combined in "
        "quadrature.  Brackets: per seed, the densest unjammed and the loosest jammed "
        "area fraction of its scan.  undecided: runs cut at TMAX without a U plateau "
        "(counted as not jammed).  psi6_global: the mean |<psi_6>| of the runs; "
        "crystallised: packings with a crystallised run (analysis.run.order).",
        "",
    ]
    md += table(PROTOCOLS_HEAD, [_protocol_cells(r) for r in rows])
    md += [
        "",
        "![phi_c per protocol](protocol_phi_c.png)",
        "",
        "### Verdict on the first hypothesis (the protocol)",
        "",
    ]
    md += protocol_verdict(rows)
    return md


#: The head of the table of phi_c per protocol and rate.
PROTOCOLS_HEAD = [
    "protocol",
    "g_r",
    "runs",
    "undecided",
    "phi_c",
    "phi_c, undecided as jammed",
    "shift",
    "brackets (seed: lo, hi)",
    "psi6_global",
    "crystallised",
]


def _protocol_cells(r: dict) -> list:
    """One protocol's cells: phi_c (and with its undecided runs as jammed), its shift, its brackets."""
    phi = f"{r['phi_c']:.4f} ± {r['phi_c_err']:.4f}" if math.isfinite(r["phi_c"]) else "no fit"
    shift = f"{r['shift']:+.4f} ± {r['shift_err']:.4f}" if "shift" in r else "-"
    br = "; ".join(
        f"{s}: {lo if lo is None else f'{lo:g}'}, {hi if hi is None else f'{hi:g}'}"
        for s, (lo, hi) in sorted(r["brackets"].items())
    )
    psi = f"{r['psi6_global']:.3f}" if "psi6_global" in r else "-"
    cry = f"{r['crystallised']}/{r['runs']}" if "runs" in r else "-"
    alt = (
        f"{r['phi_c_undecided_jammed']:.4f} ± {r['phi_c_undecided_jammed_err']:.4f}"
        if math.isfinite(r.get("phi_c_undecided_jammed", math.nan))
        else "-"
    )
    return [r["label"], f"{r['gr']:g}", r["n_runs"], r["n_undecided"], phi, alt, shift, br, psi, cry]


def _size_ratios_md(ratios) -> list[str]:
    """The protocols at every size ratio, against the literal protocol and Table 1."""
    md = [
        "",
        "### The protocols at every size ratio",
        "",
        "Each protocol against the literal protocol at the same size ratio and g_r (one "
        "set of parameters for every size ratio, none tuned per size ratio), and both "
        "against Table 1's row.  A size ratio with crystallised packings (of either "
        "protocol) is no test of amorphous jamming and is left out of the verdicts.",
        "",
    ]
    md += table(
        [
            "protocol",
            "g_r",
            "rho",
            "phi_c",
            "literal protocol",
            "shift",
            "paper",
            "gap to the paper",
            "crystallised packings (protocol, literal)",
        ],
        [
            [
                r["label"],
                f"{r['gr']:g}",
                f"{r['rho']:g}",
                f"{r['phi_c']:.4f} ± {r['phi_c_err']:.4f}",
                f"{r['literal']:.4f} ± {r['literal_err']:.4f}",
                f"{r['shift']:+.4f} ± {r['shift_err']:.4f}",
                f"{r['paper']:.6f}",
                f"{r['gap']:+.4f}",
                f"{r['crystallised'][0]}, {r['crystallised'][1]}",
            ]
            for r in ratios
        ],
    )
    md += [""] + size_ratio_verdict(ratios)
    return md


def _rates_md(rates) -> list[str]:
    """The rate dependence of phi_c against R."""
    md = [
        "",
        "### The rate dependence against R",
        "",
        "phi_c at the slowest minus the fastest g_r of each protocol, at each size ratio "
        "where it ran at both (R: Eq. 4 of the diameters used).  The paper finds phi_c "
        "depending on g_r, strongly at small R, where its packings crystallise.",
        "",
    ]
    md += table(
        [
            "protocol",
            "rho",
            "R",
            "g_r fast, slow",
            "phi_c fast",
            "phi_c slow",
            "rise",
            "crystallised packings (slow, fast)",
        ],
        [
            [
                r["label"],
                f"{r['rho']:g}",
                f"{r['R']:.3f}",
                f"{r['fast_gr']:g}, {r['slow_gr']:g}",
                f"{r['fast']:.4f} ± {r['fast_err']:.4f}",
                f"{r['slow']:.4f} ± {r['slow_err']:.4f}",
                f"{r['change']:+.4f} ± {r['change_err']:.4f}",
                f"{r['crystallised'][0]}, {r['crystallised'][1]}",
            ]
            for r in rates
        ],
    )
    md += [""] + rate_verdict(rates)
    return md


def _control_md(controls, pairs) -> list[str]:
    """The hot elastic growth's one control parameter, g_r sigma_L / sqrt(T/m_L)."""
    md = [
        "",
        "### The hot elastic growth has one control parameter",
        "",
        "An elastic growth of hard disks is the same trajectory under v -> lambda v, "
        "t -> t/lambda, g_r -> lambda g_r, T -> lambda^2 T, so its phi_c depends on g_r "
        "sigma_L / sqrt(T/m_L) only (the disks' softness, a collision overlap of about "
        "sqrt(T/k_n) sigma_L, breaks it; the relaxation, at eta_n = 1, is outside it).  Two "
        "growths of the same control parameter at different (T, g_r) test this; where it "
        "holds, T = 100 T' at g_r = 10 g_r' stands for the slower growth at a tenth of its "
        "cost.",
        "",
    ]
    paper = _paper_phi_c()
    md += table(
        ["T_START", "g_r", "control g_r/sqrt(T)", "collision overlap", "phi_c", "gap to the paper"],
        [
            [
                f"{c['T']:g}",
                f"{c['gr']:g}",
                f"{c['control']:.3g}",
                f"{c['softness']:.1g}",
                f"{c['phi_c']:.4f} ± {c['phi_c_err']:.4f}",
                f"{c['phi_c'] - paper:+.4f}",
            ]
            for c in controls
        ],
    )
    md += [""] + control_verdict(controls, pairs)
    md += ["", "![phi_c against the control parameter](protocol_control.png)"]
    return md


def _mixtures_md(mixtures, others) -> list[str]:
    """The second hypothesis: the literal protocol (and the others) at the paper's mixtures."""
    md = [
        "",
        "## The second hypothesis: the paper's mixtures",
        "",
        "The literal protocol at the 50:50 mixtures whose R (Eq. 4, of the diameters "
        f"used) is that of a Table 1 row (within {R_MATCH:g}), against that row.  Each "
        "cell: ours ± error / the paper's ((ours - paper)/error).",
        "",
    ]
    heads = [h for _, _, h in COLUMNS]
    md += table(MIXTURE_HEAD + heads, [_mixture_cells(r) + _mixture_columns(r, heads) for r in mixtures])
    md += ["", "### Verdict on the second hypothesis (the mixtures)", ""]
    md += mixture_verdict(mixtures)
    for label in dict.fromkeys(r["label"] for r in others):
        mine = [r for r in others if r["label"] == label]
        md += [
            "",
            f"The same mixtures grown by **{label}** (both hypotheses at once: a "
            "protocol that reaches Table 1 at the paper's rho should overshoot it here):",
            "",
        ]
        md += table(
            MIXTURE_HEAD + ["phi_c ours ± error / paper ((ours - paper)/error)"],
            [_mixture_cells(r) + [_mixture_phi_c(r)] for r in mine],
        )
        md += [""] + mixture_verdict(mine)
    return md


#: The head of a table of mixtures, up to their compared columns.
MIXTURE_HEAD = ["rho", "R", "paper's row (rho, R)", "g_r", "runs"]


def _mixture_cells(r: dict) -> list:
    """A mixture's cells under MIXTURE_HEAD: its size ratio, R, the paper's row, g_r, runs."""
    return [f"{r['rho']:g}", f"{r['R']:.3f}", f"{r['paper_rho']:g}, {r['paper_R']:.3f}", f"{r['gr']:g}", r["n_runs"]]


def _mixture_columns(r: dict, heads: list) -> list[str]:
    """A mixture's compared columns: ours ± error / the paper's ((ours - paper)/error), "-" without a value."""
    cells = []
    for h in heads:
        v, e, p = r["columns"][h]
        ns = _n_sigma(v, e, p)
        cells.append(f"{v:.4g} ± {e:.2g} / {p:.4g} ({ns:+.1f})" if math.isfinite(v) else "-")
    return cells


def _mixture_phi_c(r: dict) -> str:
    """A mixture's phi_c against the paper's row: ours ± error / paper ((ours - paper)/error)."""
    v, e, p = r["columns"]["phi_c"]
    return f"{v:.4f} ± {e:.4f} / {p:.4f} ({_n_sigma(v, e, p):+.1f})"


def _evidence_md(evidence) -> list[str]:
    """What the verdicts rest on: stop reasons, and the runs cut at TMAX."""
    md = ["", "## What the verdicts rest on", ""]
    counts = evidence["counts"]
    md += table(["stop reason", "verdict", "runs"], [[s, v, n] for (s, v), n in sorted(counts.items())])
    tmax = evidence["tmax"]
    if tmax:
        changes = np.array([t["U_change"] for t in tmax], float)
        shares = np.array([t["rattler_share"] for t in tmax], float)
        shares = shares[np.isfinite(shares)]
        md += [
            "",
            f"{len(tmax)} runs were cut at TMAX before K/U < 1e-6: "
            f"{sum(t['verdict'] == 'jammed' for t in tmax)} jammed on a U plateau and a "
            f"network that held, {sum(t['verdict'] == 'undecided' for t in tmax)} undecided."
            f"  Their change of U over the last decade: median {np.nanmedian(changes):.1e}, "
            f"largest {np.nanmax(changes):.1e}.",
        ]
        if len(shares):
            owner = "the rattlers'" if np.median(shares) > 0.5 else "the contact network's"
            md += [
                f"Where their kinetic energy sits at the last checkpoint: the rattlers "
                f"carry a median {np.median(shares):.2f} of K (range {shares.min():.2f} - "
                f"{shares.max():.2f}), so the slow tail of K is {owner}"
                + (
                    ": the paper's K/U < 1e-6 criterion, and alpha, then measure the "
                    "rattlers' slow dissipation rather than the network's relaxation."
                    if np.median(shares) > 0.5
                    else "."
                )
            ]
    md += ["", "![relaxation lengths](relaxation_lengths.png)", ""]
    return md


#: The keys of a protocol's record in findings.json (those it has).
FINDINGS_PROTOCOL_KEYS = (*PROTOCOL_COLUMNS, "kappa", "kappa_err", "nu", "nu_err")
#: The keys of a (protocol, size ratio)'s record in findings.json.
FINDINGS_SIZE_RATIO_KEYS = (
    "label",
    "gr",
    "rho",
    "phi_c",
    "phi_c_err",
    "literal",
    "literal_err",
    "paper",
    "shift",
    "shift_err",
    "gap",
    "crystallised",
    "amorphous",
)
#: The keys of a rate dependence's record in findings.json.
FINDINGS_RATE_KEYS = (
    "label",
    "rho",
    "R",
    "fast_gr",
    "slow_gr",
    "fast",
    "fast_err",
    "slow",
    "slow_err",
    "change",
    "change_err",
    "crystallised",
)
#: The keys of a hot elastic growth's record in findings.json.
FINDINGS_CONTROL_KEYS = ("T", "gr", "control", "softness", "phi_c", "phi_c_err")


def write_findings(
    path: Path, rows, mixtures, evidence, found, ratios=(), controls=(), pairs=(), rates=(), sizes=()
) -> None:
    """The study's numbers, machine-readable, for the disagreements table
    (analysis.reports.disagreements): one record per protocol, per mixture, the conventions' fits
    and the evidence's summary."""
    record = {
        "paper_phi_c": _paper_phi_c(),
        "rho": float(PROTOCOL_RHO),
        "significant": SIGNIFICANT,
        "N": [int(n) for n in sizes],
        "protocols": [{k: r[k] for k in FINDINGS_PROTOCOL_KEYS if k in r} | {"point": r["point"]} for r in rows],
        "mixtures": [
            {
                "rho": r["rho"],
                "R": r["R"],
                "paper_rho": r["paper_rho"],
                "paper_R": r["paper_R"],
                "gr": r["gr"],
                "columns": {h: list(v) for h, v in r["columns"].items()},
            }
            for r in mixtures
        ],
        "conventions": found,
        "size_ratios": [{k: r[k] for k in FINDINGS_SIZE_RATIO_KEYS} | {"family": list(r["family"])} for r in ratios],
        "rates": [{k: r[k] for k in FINDINGS_RATE_KEYS} for r in rates],
        "controls": [{k: c[k] for k in FINDINGS_CONTROL_KEYS} for c in controls],
        "control_pairs": [
            {
                "a": [p["a"]["T"], p["a"]["gr"]],
                "b": [p["b"]["T"], p["b"]["gr"]],
                "diff": p["diff"],
                "err": p["err"],
                "same": p["same"],
            }
            for p in pairs
        ],
        "evidence": _evidence_record(evidence),
    }
    write_atomic(path, json.dumps(record, indent=1, default=float) + "\n")


def _evidence_record(evidence: dict) -> dict:
    """The findings' summary of the evidence: the runs cut at TMAX, their verdicts, the
    rattlers' median share of K, and the count of each (stop reason, verdict)."""
    shares = [t["rattler_share"] for t in evidence["tmax"] if math.isfinite(t["rattler_share"])]
    return {
        "tmax_runs": len(evidence["tmax"]),
        "tmax_jammed": sum(t["verdict"] == "jammed" for t in evidence["tmax"]),
        "tmax_undecided": sum(t["verdict"] == "undecided" for t in evidence["tmax"]),
        "rattler_share_median": float(np.median(shares)) if shares else None,
        "verdicts": [[s, v, n] for (s, v), n in sorted(evidence["counts"].items())],
    }
