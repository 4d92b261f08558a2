"""Table 1 (critical area fraction and amplitudes per size ratio), ours beside the paper's.

    python -m analysis.table1 FITS.json OUT_DIR     -> OUT_DIR/table1.md, table1.csv
"""
from __future__ import annotations

import sys

from .compare import comparison, fmt_pm, table_main
from .reproduction import reference_table

#: (our key in FITS.json, the paper's column, header)
COLUMNS = [("phi_c", "phi_c", "phi_c"), ("B_delta", "B_delta", "B_delta"),
           ("A_p_over_kn", "A_p_over_kn", "A_p/k_n"), ("A_z", "A_z", "A_z"),
           ("A_plus", "A_plus", "A_+"), ("A_m", "A_m", "A_m"),
           ("A_m_over_B_delta", "A_m_over_B_delta", "A_m/B_delta")]


def our_values(entry: dict) -> dict:
    """{column: (value, error)} of one size ratio from FITS.json."""
    crit, amp = entry["critical"]["fit"], entry["amplitudes"]

    def amp_of(name):
        fit = amp.get(name, {})
        return (fit["values"]["A"], fit["errors"]["A"]) if "values" in fit else (float("nan"),) * 2
    out = {"phi_c": (crit["values"]["phi_c"], crit["errors"]["phi_c"]),
           "B_delta": (crit["values"]["B"], crit["errors"]["B"]),
           "A_p_over_kn": amp_of("p_over_kn"), "A_z": amp_of("delta_z"),
           "A_plus": amp_of("g_plus"), "A_m": amp_of("max_overlap")}
    a_m, e_m = out["A_m"]
    b, e_b = out["B_delta"]
    ratio = a_m / b
    out["A_m_over_B_delta"] = (ratio, ratio * ((e_m / a_m) ** 2 + (e_b / b) ** 2) ** 0.5)
    return out


def build(fits: dict) -> tuple[list[dict], str]:
    paper = {f"{float(r['rho']):.1f}": r for r in reference_table("table1-critical-amplitudes")}
    rows, md = [], ["| rho | R (Eq. 4) | R paper | " + " | ".join(
        f"{h} ours | {h} paper | dev/err" for _, _, h in COLUMNS) + " |",
        "|" + "---|" * (3 + 3 * len(COLUMNS))]
    for key, entry in sorted(fits["per_rho"].items()):
        if "critical" not in entry:
            md.append(f"| {key} | {entry['R']:.3f} | - | " + " | ".join(["-"] * 3 * len(COLUMNS))
                      + f" |  (no fit: {entry.get('error', '')})")
            continue
        ours, ref = our_values(entry), paper.get(key)
        cells = [key, f"{entry['R']:.3f}", ref["R"] if ref else "-"]
        for col, pcol, _ in COLUMNS:
            value, err = ours[col]
            if ref:
                c = comparison(value, err, float(ref[pcol]))
                cells += [fmt_pm(value, err), ref[pcol],
                          f"{c['n_sigma']:+.1f}{' **!**' if c['flag'] else ''}"]
                rows.append({"rho": key, "quantity": col, **c})
            else:
                cells += [fmt_pm(value, err), "-", "-"]
        md.append("| " + " | ".join(cells) + " |")
    return rows, "\n".join(md) + "\n"


def main(argv=None) -> int:
    return table_main("table1", build, ["rho", "quantity"], argv)


if __name__ == "__main__":
    sys.exit(main())
