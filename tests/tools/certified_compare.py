"""Before and after the certified jamming point, side by side: one size ratio's fits.

    python -m tests.tools.certified_compare --out COMPARE.md --rho 1.4 \
        "LABEL=FITS.json" ["LABEL=FITS.json" ...] [--scans SCAN.json ...]

Each FITS.json is :mod:`analysis.campaign.reproduction`'s record of one campaign.  The table gives per
campaign: the packings' brackets and their widths, phi_c, B_delta and mu with their errors
(the fit's and, where recorded, phi_c's share), the points fitted and left out, undecided
runs, the local exponent of <delta>(delta phi) per decade (analysis.campaign.conventions), and, where
the statics points' configurations were decompressed, mu against each configuration's own
jamming point with the offsets of those points from their packing's phi_c.  ``--scans``:
the certified campaign's scan records, for the verdicts that are not monotonic and the
decompression of each packing's loosest jammed probe.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from analysis.campaign.conventions import exponent_windows, window_name, WINDOWS
from analysis.core.files import write_atomic


def _pm(fit, name, digits=3):
    v, e = fit["values"].get(name), fit.get("errors", {}).get(name)
    return f"{v:.{digits}f} ± {e:.{digits}f}" if v is not None and e is not None else "-"


def rows(label: str, fits: dict, rho: str) -> dict:
    entry = fits["per_rho"][rho]
    crit = entry["critical"]
    widths = [hi - lo for lo, hi in crit["brackets"].values() if lo is not None and hi is not None]
    points = [p for p in entry["points"] if p.get("dphi") is not None and p["dphi"] > 0 and p["jammed"]]
    windows = exponent_windows({rho: points})["mu"]
    out = {
        "label": label,
        "seeds": entry["seeds"],
        "N": entry["N"],
        "brackets": crit["brackets"],
        "width": float(np.median(widths)) if widths else None,
        "phi_c": _pm(crit["fit"], "phi_c", 5),
        "B": _pm(crit["fit"], "B"),
        "mu": _pm(crit["fit"], "mu"),
        "mu_phi_c": crit["fit"].get("errors", {}).get("mu_phi_c"),
        "n_points": crit["fit"]["n_points"],
        "left_out": len(crit.get("left_out") or []),
        "undecided": entry["n_undecided"],
        "windows": {window_name(lo, hi): windows.get(window_name(lo, hi), {}) for lo, hi in WINDOWS},
    }
    conf = crit.get("configuration_fit")
    if conf:
        offsets = np.array(conf["offsets"])
        out["configuration"] = {
            "mu": f"{conf['values']['exponent']:.3f} ± {conf['errors']['exponent']:.3f}",
            "B": f"{conf['values']['A']:.3f} ± {conf['errors']['A']:.3f}",
            "n": conf["n_points"],
            "offset_median": float(np.median(offsets)),
            "offset_range": [float(offsets.min()), float(offsets.max())],
        }
    return out


def markdown(table: list[dict], rho: str, scans: list[dict]) -> str:
    lines = [
        f"# The certified jamming point: rho = {rho}, before and after",
        "",
        "| campaign | seeds | N | bracket width (median) | phi_c | B_delta | mu | mu's "
        "error from phi_c | points fitted (left out) | undecided runs |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in table:
        w = f"{r['width']:.1e}" if r["width"] is not None else "-"
        e = f"{r['mu_phi_c']:.4f}" if r["mu_phi_c"] is not None else "not computed"
        lines.append(
            f"| {r['label']} | {r['seeds']} | {r['N']} | {w} | {r['phi_c']} | {r['B']} | "
            f"{r['mu']} | {e} | {r['n_points']} ({r['left_out']}) | {r['undecided']} |"
        )
    lines += [
        "",
        "The local exponent of <delta>(delta phi) per decade of delta phi "
        "(analysis.campaign.conventions.exponent_windows, the jammed points fitted):",
        "",
        "| campaign | " + " | ".join(r for r in table[0]["windows"]) + " |",
        "|---|" + "---|" * len(table[0]["windows"]),
    ]
    for r in table:
        cells = []
        for fit in r["windows"].values():
            cells.append(
                f"{fit['exponent']:.3f} ± {fit['exponent_err']:.3f} ({fit['n_points']})" if "exponent" in fit else "-"
            )
        lines.append(f"| {r['label']} | " + " | ".join(cells) + " |")
    conf = [r for r in table if r.get("configuration")]
    if conf:
        lines += [
            "",
            "Against each statics point's own configuration (its final state quenched "
            "and decompressed quasi-statically to its jamming point, O'Hern et al. 2003):",
            "",
            "| campaign | mu | B_delta | points | offset of the configuration's phi_J "
            "from its packing's phi_c: median (range) |",
            "|---|---|---|---|---|",
        ]
        for r in conf:
            c = r["configuration"]
            lines.append(
                f"| {r['label']} | {c['mu']} | {c['B']} | {c['n']} | "
                f"{c['offset_median']:+.1e} ({c['offset_range'][0]:+.1e} ... "
                f"{c['offset_range'][1]:+.1e}) |"
            )
    if scans:
        lines += [
            "",
            "Per packing of the certified campaign:",
            "",
            "| seed | grid bracket | certified bracket | probes | statics points not "
            "jammed above the bracket | loosest jammed probe decompressed: phi_J - phi_c |",
            "|---|---|---|---|---|---|",
        ]
        for s in sorted(scans, key=lambda s: s["seed"]):
            mid = 0.5 * (float(s["bracket"][0]) + float(s["bracket"][1]))
            dec = s.get("decompression") or {}
            d = f"{dec['phi_J'] - mid:+.2e}" if "phi_J" in dec else "-"
            lines.append(
                f"| {s['seed']} | ({s['grid_bracket'][0]}, {s['grid_bracket'][1]}] | "
                f"({s['bracket'][0]}, {s['bracket'][1]}] | {len(s['probes'])} | "
                f"{', '.join(s['non_monotonic']) or 'none'} | {d} |"
            )
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", required=True)
    parser.add_argument("--rho", default="1.4")
    parser.add_argument("fits", nargs="+", help="LABEL=FITS.json")
    parser.add_argument("--scans", nargs="*", default=[])
    args = parser.parse_args(argv)
    table = []
    for item in args.fits:
        label, _, path = item.rpartition("=")
        table.append(rows(label, json.loads(Path(path).read_text()), args.rho))
    scans = [json.loads(Path(p).read_text()) for p in args.scans]
    text = markdown(table, args.rho, scans)
    write_atomic(args.out, text)
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
