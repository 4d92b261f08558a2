"""Table 2 (exponents pooled over size ratios) and the relaxation results, beside the paper's.

python -m analysis.reports.table2 FITS.json OUT_DIR     -> OUT_DIR/table2.md, table2.csv
"""

from __future__ import annotations

import math
import sys

from analysis.core.markdown import row, table
from analysis.campaign.compare import comparison, fmt_pm, larger_error, table_main
from analysis.campaign.reproduction import reference_table

#: our pooled key -> the paper's exponent name
EXPONENTS = {"mu": "mu", "psi": "psi", "zeta": "zeta", "eta_plus": "eta_plus", "lambda": "lambda"}


def build(fits: dict) -> tuple[list[dict], str]:
    """Table 2: (its comparison rows, its Markdown), the static exponents and the relaxation's."""
    rows, md = _static_exponents(fits)
    md += ["", "Relaxation (rho = " + str(fits["relaxation"].get("rho")) + "):", ""]
    md += table(["quantity", "ours", "paper", "note"])
    rel, ref = fits["relaxation"], {r["quantity"]: r for r in reference_table("relaxation")}
    more, lines = _relaxation_exponents(rel, ref)
    rows += more
    md += lines
    more, lines = _alpha_and_beta(rel, ref)
    rows += more
    md += lines
    return rows, "\n".join(md) + "\n"


def _static_exponents(fits: dict) -> tuple[list[dict], list[str]]:
    """The pooled static exponents against the paper's: (comparison rows, the table's lines)."""
    paper = {r["exponent"]: r for r in reference_table("table2-exponents")}
    rows = []
    md = table(["function", "base", "exponent", "ours", "paper", "dev/err", "points", "error"])
    for key, pname in EXPONENTS.items():
        ref, fit = paper[pname], fits["pooled"].get(key, {})
        if "values" not in fit:
            md.append(row([ref["quantity"], ref["base"], pname, "-", ref["value"], "-", fit.get("error", "")]))
            continue
        value = fit["values"]["exponent"]
        err, source = larger_error(fit["errors"]["exponent"], fit.get("jackknife", {}).get("exponent_err"))
        c = comparison(value, err, float(ref["value"]))
        rows.append({"quantity": pname, **c, "error_source": source})
        md.append(
            row(
                [
                    ref["quantity"],
                    ref["base"],
                    pname,
                    fmt_pm(value, err),
                    f"{ref['value']} ± {ref['deviation']}",
                    f"{c['n_sigma']:+.1f}{' **!**' if c['flag'] else ''}",
                    fit["n_points"],
                    source,
                ]
            )
        )
    return rows, md


def _relaxation_exponents(rel: dict, ref: dict) -> tuple[list[dict], list[str]]:
    """kappa and nu against the paper's: (comparison rows, the table's rows)."""
    rows, md = [], []
    for name in ("kappa", "nu"):
        fit = rel.get(name, {})
        if "values" in fit:
            value, err = fit["values"]["exponent"], fit["errors"]["exponent"]
            c = comparison(value, err, float(ref[name]["value"]))
            rows.append({"quantity": name, **c})
            md.append(
                row(
                    [
                        name,
                        fmt_pm(value, err),
                        f"{ref[name]['value']} ± {ref[name]['deviation']}",
                        f"{rel.get('window', '')}; dev/err {c['n_sigma']:+.1f}",
                    ]
                )
            )
        else:
            md.append(row([name, "-", ref[name]["value"], fit.get("error", "no relaxation fits")]))
    return rows, md


def _alpha_and_beta(rel: dict, ref: dict) -> tuple[list[dict], list[str]]:
    """The tail exponent alpha (compared by the error of its mean) and the largest beta near
    phi_c: (comparison rows, the table's rows)."""
    rows, md = [], []
    alpha, sd = rel.get("alpha_mean", float("nan")), rel.get("alpha_std", float("nan"))
    n_alpha = sum("values" in f.get("tail", {}) for f in rel.get("runs", []))
    sem = sd / math.sqrt(n_alpha) if n_alpha > 1 else float("nan")
    if math.isfinite(alpha) and math.isfinite(sem):
        # the mean's error, not the spread of the runs, is what the paper's value is compared with
        rows.append(
            {
                "quantity": "alpha",
                **comparison(alpha, sem, float(ref["alpha"]["value"])),
                "error_source": f"error of the mean over {n_alpha} runs",
            }
        )
    md.append(
        row(
            [
                "alpha",
                f"{fmt_pm(alpha, sd)} (mean ± sd over {n_alpha} runs; error of the mean {sem:.2g})",
                ref["alpha"]["value"],
                "tail chi < 1e-2",
            ]
        )
    )
    beta = rel.get("beta_max_near_phi_c", float("nan"))
    md.append(
        row(
            [
                "beta near phi_c",
                f"max {beta:.3g}",
                ref["beta_near_jamming"]["value"],
                "beta > 1 seen" if math.isfinite(beta) and beta > 1 else "beta > 1 NOT seen",
            ]
        )
    )
    return rows, md


def main(argv=None) -> int:
    return table_main("table2", build, ["quantity"], argv)


if __name__ == "__main__":
    sys.exit(main())
