"""Report of one size ratio: Markdown table over phi, figures, settings and checks.

    python -m analysis.report --out REPORT_DIR --rho 1.4 RUN/result.json [...]

Made from the runs' ``result.json`` files alone (no number typed in by hand).  Writes
``report.md``, ``static.csv``, ``fig_static.png`` and ``fig_chi.png`` into ``REPORT_DIR``
(built in ``REPORT_DIR.tmp`` and renamed when complete).
"""
from __future__ import annotations

import argparse
import json
import math
import shutil
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .critical import UNJAMMED_STOPS, expand_results  # noqa: E402

__all__ = ["load_results", "write_report", "main"]

#: Columns of the static table: (key, header, format).
COLUMNS = [
    ("phi", "phi", "{:.4f}"),
    ("mean_overlap", "<delta>", "{:.4e}"),
    ("max_overlap", "delta_m", "{:.4e}"),
    ("z", "z", "{:.3f}"),
    ("pressure", "p", "{:.4e}"),
    ("p_over_kn", "p/k_n", "{:.4e}"),
    ("g_plus", "g_+", "{:.3g}"),
    ("rattler_fraction", "rattlers", "{:.3f}"),
    ("K_over_U", "K/U end", "{:.2e}"),
    ("tau_e", "tau_e", "{:.3g}"),
    ("t_relax", "t_relax", "{:.4g}"),
    ("stop_reason", "stop", "{}"),
]
STOP_NOTES = {
    "ku_stop": "K/U fell below KU_STOP (relaxed, the paper's criterion)",
    "tmax": "maximum relaxation time TMAX reached before K/U < KU_STOP: NOT relaxed",
    "unjammed": "no contact left (U = 0): the packing is below jamming",
    "fluid": "K/U above KU_FLUID at t >= T_FLUID: a dense fluid, below jamming",
}


def load_results(paths) -> tuple[list[dict], list[dict]]:
    """(analysed results, failed runs), each sorted by phi then seed."""
    results = [json.loads(Path(p).read_text()) | {"_path": str(p)}
               for p, _ in expand_results(paths)]
    results = sorted(results, key=lambda r: (r["phi"], r["seed"]))
    return [r for r in results if not r.get("failed")], [r for r in results if r.get("failed")]


def _row(result) -> dict:
    s = result["static"]
    return {
        "phi": result["phi"], "mean_overlap": s["mean_overlap"], "max_overlap": s["max_overlap"],
        "z": s["z"], "pressure": s["pressure"], "p_over_kn": s["pressure"] / result["params"]["kn"],
        "g_plus": result["g_plus"], "rattler_fraction": s["rattler_fraction"],
        "K_over_U": s["K_over_U"], "tau_e": result["tau_e"], "t_relax": result["t_relax"],
        "stop_reason": result["stop_reason"], "seed": result["seed"],
    }


def _fmt(fmt, value):
    if isinstance(value, float) and not math.isfinite(value):
        return "-" if math.isnan(value) else "inf"
    return fmt.format(value)


def _save(fig, path):
    fig.savefig(path, dpi=110, metadata={"Software": None})
    plt.close(fig)


def _figure_static(rows, path, rho):
    panels = [("mean_overlap", "<delta> [sigma_L]", True), ("max_overlap", "delta_m [sigma_L]", True),
              ("z", "z (rattlers removed)", False), ("p_over_kn", "p / k_n", True),
              ("g_plus", "g_+", True), ("rattler_fraction", "rattler fraction", False)]
    fig, axes = plt.subplots(2, 3, figsize=(11, 6.5), constrained_layout=True)
    phi = np.array([r["phi"] for r in rows])
    reason = np.array([r["stop_reason"] for r in rows])
    styles = [("ku_stop", "o", "C0", "relaxed (K/U < KU_STOP)"),
              ("unjammed", "s", "0.5", "unjammed (U = 0)"),
              ("fluid", "^", "0.7", "fluid (K/U > KU_FLUID)"),
              ("tmax", "x", "C3", "not relaxed (TMAX)")]
    for ax, (key, label, logy) in zip(axes.flat, panels):
        y = np.array([r[key] for r in rows], dtype=float)
        ok = np.isfinite(y) & ((y > 0) if logy else True)
        for stop, marker, color, text in styles:
            sel = ok & (reason == stop)
            if sel.any():
                ax.plot(phi[sel], y[sel], marker, color=color, label=text)
        if key == "z":
            ax.axhline(4.0, color="0.5", lw=0.8, ls="--", label="isostatic z_c = 4")
        if logy and ok.any():
            ax.set_yscale("log")
        ax.set_xlabel("phi")
        ax.set_ylabel(label)
    axes.flat[0].legend(fontsize=8)
    fig.suptitle(f"rho = {rho}: static properties after relaxation")
    _save(fig, path)


def _figure_chi(results, path, rho):
    fig, ax = plt.subplots(figsize=(6.5, 4.5), constrained_layout=True)
    cmap = plt.get_cmap("viridis")
    for k, r in enumerate(results):
        t = np.array(r["relaxation"]["time"], dtype=float)
        chi = np.array(r["relaxation"]["chi"], dtype=float)
        ok = (t > 0) & np.isfinite(chi) & (chi > 0)
        if ok.any():
            ax.loglog(t[ok], chi[ok], "-o", ms=3, color=cmap(k / max(1, len(results) - 1)),
                      label=f"phi = {r['phi']:.4f} ({r['stop_reason']})")
    ax.set_xlabel("t [t_u]")
    ax.set_ylabel("chi(t) = (K/U)(t) / (K/U)(0)")
    ax.set_title(f"rho = {rho}: relaxation after growth")
    ax.legend(fontsize=7)
    _save(fig, path)


def _figure_contact_numbers(results, path, rho):
    fig, ax = plt.subplots(figsize=(6.5, 4.2), constrained_layout=True)
    cmap = plt.get_cmap("viridis")
    for k, r in enumerate(results):
        counts = np.array(r.get("contact_numbers", {}).get("all", []), dtype=float)
        if counts.sum() > 0:
            ax.plot(np.arange(len(counts)), counts / counts.sum(), "-o", ms=3,
                    color=cmap(k / max(1, len(results) - 1)),
                    label=f"phi = {r['phi']:.4f}, seed {r['seed']}")
    ax.set_xlabel("contacts per disk (all disks)")
    ax.set_ylabel("fraction of disks")
    ax.set_title(f"rho = {rho}: contact-number distribution after relaxation")
    ax.legend(fontsize=6)
    _save(fig, path)


def write_report(out_dir, rho, results, campaign="", failed=()) -> Path:
    """Write the report of size ratio ``rho`` from ``results`` into ``out_dir``; ``failed``
    runs are listed with their reasons."""
    out_dir = Path(out_dir)
    tmp = out_dir.with_name(out_dir.name + ".tmp")
    if tmp.exists():
        shutil.rmtree(tmp)
    tmp.mkdir(parents=True)
    rows = [_row(r) for r in results]
    keys = [c[0] for c in COLUMNS]
    with open(tmp / "static.csv", "w") as fh:
        fh.write(",".join(keys + ["seed"]) + "\n")
        for row in rows:
            fh.write(",".join(str(row[k]) for k in keys + ["seed"]) + "\n")
    _figure_static(rows, tmp / "fig_static.png", rho)
    _figure_chi(results, tmp / "fig_chi.png", rho)
    _figure_contact_numbers(results, tmp / "fig_contacts.png", rho)
    pictures = []
    for r in results:
        picture = Path(r["_path"]).parent / "packing.png"
        if picture.is_file():
            name = f"packing_phi-{r['phi']:.4f}_seed-{r['seed']}.png"
            shutil.copyfile(picture, tmp / name)
            pictures.append((r, name))

    first = results[0]
    params = {k: v for k, v in first["params"].items() if k not in ("phi",)}
    lines = [f"# Soft-disk packings near jamming: rho = {rho}", ""]
    lines += [f"Campaign `{campaign}`: {len(results)} run(s), "
              f"N = {first['N']}, seed(s) {sorted({r['seed'] for r in results})}.", ""]
    lines += ["## Static properties after relaxation (rattlers removed)", "",
              "| " + " | ".join(c[1] for c in COLUMNS) + " |",
              "|" + "|".join("---" for _ in COLUMNS) + "|"]
    for row in rows:
        lines.append("| " + " | ".join(_fmt(f, row[k]) for k, _, f in COLUMNS) + " |")
    lines += ["", "Definitions: <delta>, delta_m: mean and maximum overlap of the contacts between "
              "non-rattlers [sigma_L]; z = 2 (contacts) / (non-rattlers); rattlers have fewer than 3 "
              "contacts and are removed iteratively; p = sum_{i<j} r_ij f_ij / L^2 over the "
              "non-rattler network (the paper's virial; LAMMPS' 2D virial pressure is p/2); "
              f"g_+ = highest bin of g(xi), xi = r_ij/(r_i+r_j), bin width {first['g_bin_width']:g}; "
              "tau_e = first time chi(t) < 1/e; t_relax = time the relaxation stopped.", ""]
    stops = sorted({r["stop_reason"] for r in results})
    lines += ["Stop reasons: " + "; ".join(f"**{s}**: {STOP_NOTES.get(s, s)}" for s in stops), ""]
    not_relaxed = [r for r in results if r["stop_reason"] == "tmax"]
    if not_relaxed:
        lines += [f"**Warning**: {len(not_relaxed)} run(s) hit TMAX before K/U < KU_STOP: "
                  + ", ".join(f"phi = {r['phi']}" for r in not_relaxed) + ".", ""]
    if failed:
        lines += [f"**Failed runs ({len(failed)})**, not in the table or the figures:", "",
                  "| phi | seed | reason |", "|---|---|---|"]
        lines += [f"| {r['phi']} | {r['seed']} | {r['reason']} |" for r in failed] + [""]
    lines += ["![static properties](fig_static.png)", "", "## Relaxation", "",
              "![chi(t)](fig_chi.png)", "", "## Contact numbers and packings", "",
              "![contact numbers](fig_contacts.png)", ""]
    for r, name in pictures:
        if r["stop_reason"] not in UNJAMMED_STOPS:
            lines += [f"![packing at phi = {r['phi']}, seed {r['seed']}]({name})", ""]
    lines += ["## Restitution coefficients (Eq. 3) for these parameters", "",
              "| pair | e_n | 1 - e_n |", "|---|---|---|"]
    for pair, e in first["restitution"].items():
        lines.append(f"| {pair} | {e:.6f} | {1 - e:.3e} |")
    lines += ["", "## Checks", "", "| phi | m_L | sigma_L | max |m/(disc mass) - 1| | "
              "max |U - U_LAMMPS|/U |", "|---|---|---|---|---|"]
    for r in results:
        c = r["checks"]
        dev = c["U_vs_lammps_max_relative_deviation"]
        lines.append(f"| {r['phi']:.4f} | {c['m_L']:.12g} | {c['sigma_L']:.12g} | "
                     f"{c['mass_over_disc_mass_max_deviation']:.1e} | "
                     f"{'-' if dev is None else format(dev, '.1e')} |")
    lines += ["", "## Settings", "", "| parameter | value |", "|---|---|"]
    lines += [f"| {k} | {v} |" for k, v in sorted(params.items())]
    prov = first["provenance"]
    lines += ["", f"Made with git commit `{prov['git_commit']}`, Python {prov['python']}, "
              + ", ".join(f"{k} {v}" for k, v in sorted(prov["packages"].items()) if v) + ".", ""]
    (tmp / "report.md").write_text("\n".join(lines))
    if out_dir.exists():
        shutil.rmtree(out_dir)
    tmp.rename(out_dir)
    return out_dir / "report.md"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", required=True)
    parser.add_argument("--rho", required=True, type=float)
    parser.add_argument("--campaign", default="")
    parser.add_argument("results", nargs="+")
    args = parser.parse_args(argv)
    results, failed = load_results(args.results)
    bad = [r["_path"] for r in results + failed if abs(r["rho"] - args.rho) > 1e-12]
    if bad:
        print(f"error: results of another size ratio than {args.rho}: {bad}", file=sys.stderr)
        return 2
    if not results:
        print(f"error: every run of rho = {args.rho} failed: "
              + "; ".join(f"phi {r['phi']}: {r['reason']}" for r in failed), file=sys.stderr)
        return 1
    print(write_report(args.out, args.rho, results, args.campaign, failed))
    return 0


if __name__ == "__main__":
    sys.exit(main())
