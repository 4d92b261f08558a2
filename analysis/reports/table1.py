"""Table 1 (critical area fraction and amplitudes per size ratio), ours beside the paper's.

python -m analysis.reports.table1 FITS.json OUT_DIR     -> OUT_DIR/table1.md, table1.csv
"""

from __future__ import annotations

import sys

from analysis.campaign.compare import comparison, fmt_pm, table_main
from analysis.campaign.readers import TABLE1_COLUMNS as COLUMNS, our_values
from analysis.campaign.reproduction import reference_table


def build(fits: dict) -> tuple[list[dict], str]:
    paper = {f"{float(r['rho']):.1f}": r for r in reference_table("table1-critical-amplitudes")}
    rows, md = (
        [],
        [
            "| rho | R (Eq. 4) | R paper | "
            + " | ".join(f"{h} ours | {h} paper | dev/err" for _, _, h in COLUMNS)
            + " |",
            "|" + "---|" * (3 + 3 * len(COLUMNS)),
        ],
    )
    for key, entry in sorted(fits["per_rho"].items()):
        if "critical" not in entry:
            md.append(
                f"| {key} | {entry['R']:.3f} | - | "
                + " | ".join(["-"] * 3 * len(COLUMNS))
                + f" |  (no fit: {entry.get('error', '')})"
            )
            continue
        ours, ref = our_values(entry), paper.get(key)
        cells = [key, f"{entry['R']:.3f}", ref["R"] if ref else "-"]
        for col, pcol, _ in COLUMNS:
            value, err = ours[col]
            if ref:
                c = comparison(value, err, float(ref[pcol]))
                cells += [fmt_pm(value, err), ref[pcol], f"{c['n_sigma']:+.1f}{' **!**' if c['flag'] else ''}"]
                rows.append({"rho": key, "quantity": col, **c})
            else:
                cells += [fmt_pm(value, err), "-", "-"]
        md.append("| " + " | ".join(cells) + " |")
    return rows, "\n".join(md) + "\n"


def main(argv=None) -> int:
    return table_main("table1", build, ["rho", "quantity"], argv)


if __name__ == "__main__":
    sys.exit(main())
