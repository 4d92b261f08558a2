"""The reproduction before and after a re-make, side by side: Table 1's phi_c and B_delta per
size ratio, Table 2's exponents, mu's local exponents per decade of delta phi and mu against
each configuration's own jamming point.

    python -m tests.tools.before_after --before OLD_TABLES --after NEW_TABLES \
        [--before-fits FITS.json] [--after-fits FITS.json] --out BEFORE_AFTER.md

OLD_TABLES and NEW_TABLES hold table1.csv and table2.csv (analysis.reports.table1/table2);
the FITS.json (analysis.campaign.reproduction) give the local exponents and the
configuration fits where a campaign recorded them ("-" where it did not).
"""

from __future__ import annotations

import argparse
import csv
import json
import math
from pathlib import Path

from analysis.campaign.compare import fmt_pm
from analysis.core.files import write_atomic
from analysis.core.markdown import table

TABLE1_QUANTITIES = ("phi_c", "B_delta")
TABLE2_QUANTITIES = ("mu", "psi", "zeta", "eta_plus", "lambda", "kappa", "nu")


def read_table(path: Path) -> list[dict]:
    """The rows of a table CSV, numbers as floats where they parse."""
    with open(path, newline="") as fh:
        rows = list(csv.DictReader(fh))
    for row in rows:
        for key, value in row.items():
            try:
                row[key] = float(value)
            except (TypeError, ValueError):
                pass
    return rows


def _pm(row: dict | None) -> str:
    """A table row's value with its error (analysis.campaign.compare.fmt_pm), "-" without one."""
    if row is None or not isinstance(row.get("ours"), float):
        return "-"
    err = row.get("error")
    return fmt_pm(row["ours"], err if isinstance(err, float) else math.nan)


def table1_rows(before: list[dict], after: list[dict], quantity: str, digits: int) -> list[list]:
    """Per size ratio: ours before, ours after, the change, the paper's."""
    old = {(r["rho"], r["quantity"]): r for r in before}
    new = {(r["rho"], r["quantity"]): r for r in after}
    rhos = sorted({rho for rho, q in old | new if q == quantity})
    out = []
    for rho in rhos:
        a, b = old.get((rho, quantity)), new.get((rho, quantity))
        change = f"{b['ours'] - a['ours']:+.{digits}f}" if a and b else "-"
        paper = (b or a)["paper"]
        out.append([f"{rho:.1f}", _pm(a), _pm(b), change, f"{paper:.{digits}f}"])
    return out


def table2_rows(before: list[dict], after: list[dict]) -> list[list]:
    """Per exponent of Table 2: ours before, ours after, the paper's."""
    old = {r["quantity"]: r for r in before}
    new = {r["quantity"]: r for r in after}
    return [
        [q, _pm(old.get(q)), _pm(new.get(q)), f"{(new.get(q) or old.get(q))['paper']:g}"]
        for q in TABLE2_QUANTITIES
        if q in old or q in new
    ]


def local_mu(fits: dict | None) -> dict:
    """{decade: 'exponent ± error (points)'} of <delta> against delta phi, pooled over size ratios."""
    windows = ((fits or {}).get("conventions") or {}).get("windows", {}).get("mu", {})
    return {
        k: f"{fmt_pm(w['exponent'], w['exponent_err'])} ({w['n_points']})"
        for k, w in windows.items()
        if k != "all" and "exponent" in w
    }


def configuration_mu(fits: dict | None) -> dict:
    """{rho: 'mu ± error (points)'} against each configuration's own phi_J, where measured."""
    out = {}
    for rho, entry in ((fits or {}).get("per_rho") or {}).items():
        fit = (entry.get("critical") or {}).get("configuration_fit") or {}
        if "values" in fit:
            out[rho] = f"{fmt_pm(fit['values']['exponent'], fit['errors']['exponent'])} ({fit['n_points']})"
    return out


def _side_by_side(head: str, before: dict, after: dict) -> list[str]:
    keys = sorted(set(before) | set(after), key=lambda k: float(k.split("..")[0]))
    return table([head, "before", "after"], [[k, before.get(k, "-"), after.get(k, "-")] for k in keys])


def render(before_dir: Path, after_dir: Path, before_fits: dict | None, after_fits: dict | None) -> list[str]:
    """The page: Table 1's rows, Table 2's, the local exponents and the configuration fits."""
    b1, a1 = read_table(before_dir / "table1.csv"), read_table(after_dir / "table1.csv")
    b2, a2 = read_table(before_dir / "table2.csv"), read_table(after_dir / "table2.csv")
    lines = [
        "# The reproduction before and after its re-make",
        "",
        f"Before: `{before_dir}`; after: `{after_dir}` (ours ± the table's error; the change is after - before).",
        "",
    ]
    for quantity, digits in zip(TABLE1_QUANTITIES, (5, 3)):
        lines += [f"## Table 1: {quantity}", ""]
        lines += table(["rho", "before", "after", "change", "paper"], table1_rows(b1, a1, quantity, digits))
        lines.append("")
    lines += ["## Table 2", ""] + table(["exponent", "before", "after", "paper"], table2_rows(b2, a2)) + [""]
    lines += ["## mu per decade of delta phi (pooled over size ratios; points)", ""]
    lines += _side_by_side("delta phi", local_mu(before_fits), local_mu(after_fits)) + [""]
    lines += ["## mu against each configuration's own jamming point (points)", ""]
    lines += _side_by_side("rho", configuration_mu(before_fits), configuration_mu(after_fits)) + [""]
    return lines


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--before", required=True, type=Path)
    parser.add_argument("--after", required=True, type=Path)
    parser.add_argument("--before-fits", type=Path)
    parser.add_argument("--after-fits", type=Path)
    parser.add_argument("--out", required=True, type=Path)
    args = parser.parse_args(argv)
    fits = [json.loads(p.read_text()) if p else None for p in (args.before_fits, args.after_fits)]
    write_atomic(args.out, "\n".join(render(args.before, args.after, *fits)))
    print(args.out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
