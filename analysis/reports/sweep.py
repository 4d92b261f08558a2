"""The sweep report: phi_c, Table 1's amplitudes, Table 2's exponents and the relaxation
exponents of every sweep point, against the swept parameter(s).

    python -m analysis.reports.sweep --out DIR --sweep "N gr" [--settings CONFIG] POINT/paper/fits.json ...

Each input is the FITS.json of one sweep point (:mod:`analysis.campaign.reproduction`, fitted on that
point's runs alone); the point's swept values are read back from its folder words
(:func:`analysis.core.record.parse`).  Writes DIR/report.md, DIR/sweep.csv (one row per point and
size ratio), DIR/sweep_<name>.png (the exponents against each swept parameter, one series
per value of the others) and DIR/sweep_phi_c.png.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import sys
from pathlib import Path


from analysis.core.markdown import table
from analysis.core.plotting import save_png, subplots
from analysis.core import record as space
from analysis.core.files import temporary, write_atomic
from analysis.core.params import PARAMS
from analysis.core.provenance import provenance

from analysis.sections import dispersity as beyond_report, protocol as protocol_report, scaling as scaling_report
from analysis.campaign.compare import fmt_pm
from analysis.campaign.readers import our_values

__all__ = ["point_of", "rows_of", "build", "main"]

#: Table 2's pooled exponents and the relaxation's, by their key in FITS.json.
POOLED = ("mu", "psi", "zeta", "eta_plus", "lambda")
RELAXATION = ("kappa", "nu")
#: Table 1's columns (analysis.reports.table1.our_values).
AMPLITUDES = ("phi_c", "B_delta", "A_p_over_kn", "A_z", "A_plus", "A_m")


def point_of(fits_path, names) -> dict:
    """{swept name: value} of the sweep point whose paper folder holds ``fits_path``."""
    words = space.parse(Path(fits_path).parent)
    missing = [n for n in names if n not in words]
    if missing:
        raise ValueError(f"{fits_path}: no folder word for swept {', '.join(missing)}")
    return {n: words[n] for n in names}


def _fit(fit: dict, key: str = "exponent") -> tuple[float, float]:
    if fit and "values" in fit:
        return fit["values"][key], fit["errors"][key]
    return math.nan, math.nan


def exponent_names(fits: dict) -> list[str]:
    """Every pooled exponent of FITS.json (Table 2's first, then any other the fits add),
    then the relaxation's: a new exponent in analysis.campaign.reproduction shows up here by itself."""
    pooled = list(POOLED) + sorted(set(fits["pooled"]) - set(POOLED))
    extra = sorted(
        k
        for k, v in fits["relaxation"].items()
        if k not in RELAXATION and isinstance(v, dict) and "exponent" in v.get("values", {})
    )
    return pooled + list(RELAXATION) + extra


def rows_of(point: dict, fits: dict) -> tuple[dict, list[dict]]:
    """(the point's exponents, one row per size ratio of phi_c and amplitudes)."""
    summary = dict(point)
    for name in exponent_names(fits):
        source = fits["pooled"] if name in fits["pooled"] or name in POOLED else fits["relaxation"]
        summary[name], summary[f"{name}_err"] = _fit(source.get(name, {}))
    summary["alpha"] = fits["relaxation"].get("alpha_mean", math.nan)
    summary["alpha_sd"] = fits["relaxation"].get("alpha_std", math.nan)
    summary["n_results"] = fits["n_results"]
    per_rho = []
    for key, entry in sorted(fits["per_rho"].items()):
        row = dict(point) | {"rho": float(key), "n_runs": entry["n_runs"], "n_jammed": entry["n_jammed"]}
        if "critical" in entry:
            for column, (value, err) in our_values(entry).items():
                if column in AMPLITUDES:
                    row[column], row[f"{column}_err"] = value, err
        else:
            row["error"] = entry.get("error", "")
        per_rho.append(row)
    return summary, per_rho


def _series(points, names, x):
    """{label of the other swept values: [(x value, summary), ...]} for the groups of points
    that vary ``x`` with every other swept value fixed (at least two points each): all groups
    of a product sweep, the base slice of a one-at-a-time sweep."""
    out: dict = {}
    for summary in points:
        label = ", ".join(f"{n} = {summary[n]}" for n in names if n != x) or "all"
        out.setdefault(label, []).append((summary[x], summary))
    return {k: sorted(v, key=lambda item: item[0]) for k, v in out.items() if len(v) > 1}


def _log_x(values) -> bool:
    values = [v for v in values if isinstance(v, (int, float))]
    return bool(values) and min(values) > 0 and max(values) / min(values) >= 8


def _exponents(points) -> list[str]:
    """The exponents the point summaries hold, in their order."""
    return [k for k in points[0] if f"{k}_err" in points[0]] if points else []


def figures(points, per_rho, names, out: Path) -> list[str]:
    """Exponents against each swept parameter (sweep_<name>.png), phi_c(rho) per point
    (sweep_phi_c.png); returns the exponent figures' file names."""
    keys = _exponents(points)
    ncol = 4
    nrow = (len(keys) + ncol - 1) // ncol
    written = []
    for x in names:
        series = _series(points, names, x)
        if not series:
            continue
        fig, axes = subplots(nrow, ncol, figsize=(13, 3 * nrow), constrained_layout=True, squeeze=False)
        for ax, name in zip(axes.flat, keys):
            for label, items in series.items():
                ax.errorbar(
                    [v for v, _ in items],
                    [s[name] for _, s in items],
                    yerr=[s[f"{name}_err"] for _, s in items],
                    marker="o",
                    capsize=3,
                    label=label,
                )
            ax.set_xlabel(x)
            ax.set_ylabel(name)
            if _log_x([v for items in series.values() for v, _ in items]):
                ax.set_xscale("log")
        for ax in list(axes.flat)[len(keys) :]:
            ax.axis("off")
        axes.flat[0].legend(fontsize=7)
        save_png(fig, out / f"sweep_{x}.png")
        written.append(f"sweep_{x}.png")
    fig, ax = subplots(figsize=(5.5, 4), constrained_layout=True)
    groups: dict = {}
    for row in per_rho:
        if "phi_c" in row:
            label = ", ".join(f"{n} = {row[n]}" for n in names)
            groups.setdefault(label, []).append(row)
    for label, rows in groups.items():
        ax.errorbar(
            [r["rho"] for r in rows],
            [r["phi_c"] for r in rows],
            yerr=[r["phi_c_err"] for r in rows],
            marker="o",
            capsize=3,
            label=label,
        )
    ax.set_xlabel("size ratio rho")
    ax.set_ylabel("phi_c")
    ax.legend(fontsize=7)
    save_png(fig, out / "sweep_phi_c.png")
    return written


def _campaign_value(settings: str, name: str) -> float:
    """A template parameter of the campaign, from its config.txt (the template's default if
    not listed)."""
    param = PARAMS[name]
    for line in settings.splitlines():
        if line.startswith(f"{param.make}="):
            return float(line.split("=", 1)[1])
    return float(param.default)


def _kn(settings: str) -> float:
    """k_n of the campaign, from its config.txt (the template's default if not listed)."""
    return _campaign_value(settings, "kn")


def point_cost(paper_dir) -> dict:
    """LAMMPS runs, wall seconds and atom-steps of one sweep point: every run.json (growths
    and relaxations) below the folder that holds its paper folder."""
    records = [space.read_run(p) for p in Path(paper_dir).parent.rglob("run.json")]
    return {
        "runs": len(records),
        "wall_seconds": sum(r.get("wall_seconds", 0.0) for r in records),
        "atom_steps": sum(r.get("atom_steps", 0) for r in records),
    }


def cost_lines(fits_paths, raw) -> list[str]:
    """What each sweep point cost: LAMMPS wall time on one core each run, atom-steps."""
    lines = [
        "## Cost",
        "",
        "LAMMPS wall time summed over every growth and relaxation of a point "
        "(one core each; the campaign's wall time on J cores is about the total over J).",
        "",
    ]
    total, rows = 0.0, []
    for path, (point, _) in zip(fits_paths, raw):
        cost = point_cost(Path(path).parent)
        total += cost["wall_seconds"]
        rows.append(
            [
                ", ".join(f"{k} = {v}" for k, v in point.items()),
                cost["runs"],
                f"{cost['wall_seconds'] / 60:.1f}",
                f"{cost['atom_steps']:.3g}",
            ]
        )
    return (
        lines
        + table(["point", "LAMMPS runs", "core-minutes", "atom-steps"], rows)
        + [f"| total | | {total / 60:.1f} | |", ""]
    )


def build(fits_paths, names, settings: str = "", out: Path | None = None) -> tuple[list, list, str]:
    """(point summaries, per-rho rows, markdown) of a sweep; with ``out``, the sections toward
    the paper's N, g_r and e_n (analysis.sections.scaling) and their figures too."""
    points, per_rho, raw = [], [], []
    for path in fits_paths:
        point, fits = point_of(path, names), json.loads(Path(path).read_text())
        summary, rows = rows_of(point, fits)
        points.append(summary)
        per_rho += rows
        raw.append((point, fits))
    points.sort(key=lambda s: tuple(s[n] for n in names))
    per_rho.sort(key=lambda r: tuple(r[n] for n in names) + (r["rho"],))
    md = [
        "# Sweep over " + ", ".join(names),
        "",
        "Every fit is made on the runs of one sweep point alone (no pooling across swept "
        "values); errors are one standard error of the fit.",
        "",
    ]
    if settings:
        md += ["Fixed parameters (the campaign's config.txt):", "", "```", settings.strip(), "```", ""]
    md += _exponents_md(points, names)
    md += _amplitudes_md(per_rho, names)
    md += (
        [""]
        + [f"![exponents against {n}](sweep_{n}.png)" for n in names if _series(points, names, n)]
        + ["", "![phi_c](sweep_phi_c.png)", ""]
    )
    if out is not None and protocol_report.applies(names):
        # the protocol study compares g_r within each protocol itself: the scaling
        # extrapolations (one protocol's slices toward the paper's N and g_r) do not apply
        md += protocol_report.sections(raw, fits_paths, out)
    elif out is not None and set(names) & {"N", "gr", "etan"}:
        md += scaling_report.sections(raw, names, out, _kn(settings))
    if out is not None and beyond_report.applies(names):
        md += beyond_report.sections(raw, fits_paths, out, int(_campaign_value(settings, "N")))
    md += cost_lines(fits_paths, raw)
    md += _provenance_md(fits_paths, raw)
    return points, per_rho, "\n".join(md)


def _exponents_md(points, names) -> list[str]:
    """The exponents of Table 2 and alpha against the swept values."""
    md: list[str] = []
    exponents = _exponents(points)
    head = names + ["runs"] + exponents + ["alpha (mean ± sd)"]
    md += [
        "## Exponents (Table 2, relaxation) against the swept values",
        "",
        "| " + " | ".join(head) + " |",
        "|" + "---|" * len(head),
    ]
    for s in points:
        md.append(
            "| "
            + " | ".join(
                [str(s[n]) for n in names]
                + [str(s["n_results"])]
                + [fmt_pm(s[k], s[f"{k}_err"]) for k in exponents]
                + [fmt_pm(s["alpha"], s["alpha_sd"])]
            )
            + " |"
        )
    return md


def _amplitudes_md(per_rho, names) -> list[str]:
    """phi_c and the amplitudes of Table 1 per sweep point and size ratio."""
    md: list[str] = []
    head = names + ["rho", "runs", "jammed"] + list(AMPLITUDES)
    md += ["", "## phi_c and the amplitudes of Table 1", "", "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in per_rho:
        cells = [str(r[n]) for n in names] + [f"{r['rho']:g}", str(r["n_runs"]), str(r["n_jammed"])]
        if "error" in r:
            cells += [f"no fit: {r['error']}"] + [""] * (len(AMPLITUDES) - 1)
        else:
            cells += [fmt_pm(r[k], r[f"{k}_err"]) for k in AMPLITUDES]
        md.append("| " + " | ".join(cells) + " |")
    return md


def _provenance_md(fits_paths, raw) -> list[str]:
    """Where every number comes from: each point's fits and commits, and this report's."""
    md: list[str] = []
    md += [
        "## Provenance",
        "",
        "Every number above comes from the FITS.json of its sweep point, made from that "
        "point's run folders (below it) alone.",
        "",
    ]
    rows = []
    for path, (point, fits) in zip(fits_paths, raw):
        commits = sorted(
            {c[:12] + (" (dirty)" if c.endswith("-dirty") else "") for c in fits.get("result_commits", [])}
        )
        rows.append(
            [", ".join(f"{k} = {v}" for k, v in point.items()), f"`{path}`", fits["n_results"], ", ".join(commits)]
        )
    md += table(["point", "fits", "results", "analysed at git commit(s)"], rows)
    made = provenance()
    md += [
        "",
        f"Report made at git commit `{made['git_commit']}` with "
        + ", ".join(f"{k} {v}" for k, v in made["packages"].items() if v)
        + ".",
        "",
    ]
    return md


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", required=True)
    parser.add_argument("--sweep", required=True, help="the swept parameters' names, in order")
    parser.add_argument("--settings", help="the campaign's config.txt")
    parser.add_argument("fits", nargs="+")
    args = parser.parse_args(argv)
    names = args.sweep.split()
    settings = Path(args.settings).read_text() if args.settings else ""
    try:
        out = Path(args.out)
        out.mkdir(parents=True, exist_ok=True)
        for old in [*out.glob("sweep_*.png"), *out.glob("scaling_*.png")]:
            old.unlink()  # figures of an earlier sweep that this one may not make
        points, per_rho, markdown = build(args.fits, names, settings, out)
    except (ValueError, KeyError) as exc:
        print(f"error: sweep report: {exc}", file=sys.stderr)
        return 1
    figures(points, per_rho, names, out)
    columns = sorted({k for r in per_rho for k in r}, key=lambda k: (k not in names, k))
    with temporary(out / "sweep.csv") as tmp, open(tmp, "w", newline="") as fh:
        writer = csv.DictWriter(fh, columns)
        writer.writeheader()
        writer.writerows(per_rho)
    write_atomic(out / "report.md", markdown)
    print(out / "report.md")
    return 0


if __name__ == "__main__":
    sys.exit(main())
