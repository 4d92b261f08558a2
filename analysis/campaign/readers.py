"""What the reports share: the readers of a reproduction's fits and of a sweep point's runs,
and the protocol study's definitions, so that no report imports another."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from analysis.campaign.compare import FLAG_SIGMAS

__all__ = [
    "TABLE1_COLUMNS",
    "our_values",
    "PAPER_GR",
    "packings_of",
    "results_of",
    "order_of",
    "family_of",
    "is_literal",
    "rate_growth",
]

#: The paper's growth rate g_r (its Sec. 2).
PAPER_GR = 1e-4
#: A rate dependence (or any difference) counts beyond this many combined errors.
SIGNIFICANT = FLAG_SIGMAS


#: (our key in FITS.json, the paper's column, header)
TABLE1_COLUMNS = [
    ("phi_c", "phi_c", "phi_c"),
    ("B_delta", "B_delta", "B_delta"),
    ("A_p_over_kn", "A_p_over_kn", "A_p/k_n"),
    ("A_z", "A_z", "A_z"),
    ("A_plus", "A_plus", "A_+"),
    ("A_m", "A_m", "A_m"),
    ("A_m_over_B_delta", "A_m_over_B_delta", "A_m/B_delta"),
]


def our_values(entry: dict) -> dict:
    """{column: (value, error)} of one size ratio from FITS.json."""
    crit, amp = entry["critical"]["fit"], entry["amplitudes"]

    def amp_of(name):
        fit = amp.get(name, {})
        return (fit["values"]["A"], fit["errors"]["A"]) if "values" in fit else (float("nan"),) * 2

    out = {
        "phi_c": (crit["values"]["phi_c"], crit["errors"]["phi_c"]),
        "B_delta": (crit["values"]["B"], crit["errors"]["B"]),
        "A_p_over_kn": amp_of("p_over_kn"),
        "A_z": amp_of("delta_z"),
        "A_plus": amp_of("g_plus"),
        "A_m": amp_of("max_overlap"),
    }
    a_m, e_m = out["A_m"]
    b, e_b = out["B_delta"]
    ratio = a_m / b
    out["A_m_over_B_delta"] = (ratio, ratio * ((e_m / a_m) ** 2 + (e_b / b) ** 2) ** 0.5)
    return out


def packings_of(fits: dict, rho: str) -> tuple[list[float], float]:
    """(phi_c of each packing, the widest closed bracket) of one size ratio of a FITS.json
    (a packing jammed at its window's bottom, or not at its top, has an open bracket)."""
    crit = fits["per_rho"].get(rho, {}).get("critical", {})
    values = [float(v) for v in crit.get("phi_c_packing", {}).values()]
    widths = [hi - lo for lo, hi in crit.get("brackets", {}).values() if lo is not None and hi is not None]
    return values, (max(widths) if widths else 0.0)


def results_of(paper_dir: Path, rho: float) -> list[dict]:
    """The result.json of every run of one size ratio of a sweep point."""
    return [json.loads(path.read_text()) for path in sorted((paper_dir.parent / f"rho-{rho}").rglob("result.json"))]


def order_of(results: list[dict]) -> dict:
    """Mean psi6_global and crystalline fraction over the runs of one size ratio, and how
    many of its packings (seeds) have a crystallised run (analysis.run.order; 2D only)."""
    values, fractions, crystallised, seeds = [], [], set(), set()
    for result in results:
        order = result.get("order")
        if order:
            seed = result["params"]["seed"]
            values.append(order["psi6_global"])
            fractions.append(order["crystalline_fraction"])
            seeds.add(seed)
            if order["crystallised"]:
                crystallised.add(seed)
    if not values:
        return {}
    return {
        "psi6_global": float(np.mean(values)),
        "crystallised": len(crystallised),
        "runs": len(seeds),
        "crystalline_fraction": float(np.mean(fractions)),
    }


def family_of(point: dict) -> tuple:
    """The protocol without its rate: (T_start, grow_damping, t_equil, phi0)."""
    return tuple(
        float(point.get(n, d)) for n, d in (("T_start", 0.0), ("grow_damping", 1.0), ("t_equil", 0.0), ("phi0", 0.4))
    )


def is_literal(point: dict) -> bool:
    """The literal protocol: at rest, the paper's damping, no equilibration (any PHI0)."""
    return family_of(point)[:3] == (0.0, 1.0, 0.0)


def rate_growth(group, significant: float = SIGNIFICANT) -> dict | None:
    """One protocol's rate dependence (rows of :func:`rate_rows`, or the findings' records of
    them) at its smallest and its largest R: ``small``, ``large``, the difference of their
    rises ``diff`` +- ``err``, and whether it ``grows`` or ``shrinks`` towards small R beyond
    ``significant`` errors; None below two size ratios."""
    if len(group) < 2:
        return None
    small, large = min(group, key=lambda r: r["R"]), max(group, key=lambda r: r["R"])
    diff = small["change"] - large["change"]
    err = math.hypot(small["change_err"], large["change_err"])
    return {
        "small": small,
        "large": large,
        "diff": diff,
        "err": err,
        "grows": diff > significant * err,
        "shrinks": diff < -significant * err,
    }
