"""How long a relaxation takes to the paper's criterion, against delta phi and N: measured on
every scan of the campaigns given, modelled, checked on runs the model was not fitted on.

    python -m analysis.relaxation_lengths --out DIR CAMPAIGN [CAMPAIGN ...] [--hold-out-N 1024]

A jammed run's *relaxation length* is the time to K/U < 1e-6 (KU_PAPER). A run that reached
it has it measured (to its checkpoint, PPD per decade). A jammed run cut at TMAX before it
has it extrapolated along its own tail. U is constant on the plateau, and K(t) ~ t^-a with a
fitted over the run's last decade, so t = t_end ((K/U)_end / 1e-6)^(1/a). Such a run is
flagged as extrapolated. An unjammed run ends when its verdict is known: the fluid rule, or
U = 0.

The model, fitted by least squares on log10 of the lengths of the jammed runs above phi_c
(delta phi > 0, per packing):

    log10 t = a + b log10(delta phi / 1e-3) + c log10(N / 1024)

with the standard errors of a, b, c and the scatter of the residuals (in decades). The check
fits on every size but ``hold_out_N`` and predicts the held-out runs: their median residual
and its spread. DIR gets ``model.json``, ``lengths.csv``, ``relaxation_lengths.png`` and
``report.md``.
"""
from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from workflow import space  # noqa: E402
from workflow.files import write_atomic  # noqa: E402
from workflow.provenance import provenance  # noqa: E402

from .relaxation import KU_PAPER  # noqa: E402

__all__ = ["tail_exponent", "relaxation_length", "collect", "fit_model", "predict", "main",
           "DPHI_REF", "N_REF"]

#: The model's reference point: delta phi = 1e-3, N = 1024.
DPHI_REF, N_REF = 1e-3, 1024
#: Jammed runs closer to phi_c than this are left out of the fit (below half a scan step the
#: packing's own phi_c is not resolved).
DPHI_MIN = 1e-4


def tail_exponent(time, K) -> float:
    """a of K(t) ~ t^-a over the last decade of a relaxation (nan with fewer than 3
    checkpoints there, or K not positive)."""
    time, K = np.asarray(time, float), np.asarray(K, float)
    keep = (time >= time[-1] / 10) & (time > 0)
    if keep.sum() < 3 or np.any(K[keep] <= 0):
        return math.nan
    return float(-np.polyfit(np.log(time[keep]), np.log(K[keep]), 1)[0])


def relaxation_length(result: dict) -> tuple[float, str]:
    """(length [t_u], how it was obtained: measured, extrapolated, verdict) of one run's
    result record (analysis.run_analysis), or (nan, why not)."""
    ev = result.get("evidence", {})
    if result.get("verdict") == "unjammed":
        return float(result["t_relax"]), "verdict"
    if result.get("verdict") != "jammed":
        return math.nan, "undecided"
    t_ku = ev.get("t_KU_paper", math.nan)
    if t_ku is not None and math.isfinite(t_ku):
        return float(t_ku), "measured"
    rel = result["relaxation"]
    K, U = rel["K"][-1], rel["U"][-1]
    a = tail_exponent(rel["time"], rel["K"])
    if not (U > 0 and math.isfinite(a) and a > 0):
        return math.nan, "no tail"
    return float(rel["time"][-1] * max(K / U / KU_PAPER, 1.0) ** (1.0 / a)), "extrapolated"


def collect(campaigns) -> list[dict]:
    """One row per relaxation of every scan in ``campaigns``: N, rho, g_r, delta phi (against
    its packing's phi_c, the bracket's midpoint), verdict, length and how it was obtained."""
    rows = []
    for campaign in campaigns:
        for scan_path in space.find(campaign, "scan"):
            scan = space.read_scan(scan_path)
            lo, hi = scan["bracket"]
            if lo is None or hi is None:
                continue
            phi_c = 0.5 * (float(lo) + float(hi))
            for run in scan["runs"]:
                path = Path(run["result"])
                if not path.is_file():
                    continue
                result = json.loads(path.read_text())
                if result.get("failed"):
                    continue
                length, how = relaxation_length(result)
                p = result["params"]
                rows.append({"campaign": Path(campaign).name, "N": int(p["N"]),
                             "rho": float(p["rho"]), "gr": float(p["gr"]),
                             "T_start": float(p.get("T_start", 0.0)),
                             "dphi": float(run["phi"]) - phi_c, "verdict": result["verdict"],
                             "stop": result["stop_reason"], "t_end": float(result["t_relax"]),
                             "length": length, "how": how})
    return rows


def _design(rows):
    x = np.column_stack([np.ones(len(rows)),
                         np.log10([r["dphi"] / DPHI_REF for r in rows]),
                         np.log10([r["N"] / N_REF for r in rows])])
    y = np.log10([r["length"] for r in rows])
    return x, y


def fittable(rows) -> list[dict]:
    """The jammed runs above phi_c whose length is measured or extrapolated."""
    return [r for r in rows if r["verdict"] == "jammed" and r["dphi"] >= DPHI_MIN
            and math.isfinite(r["length"]) and r["length"] > 0
            and r["how"] in ("measured", "extrapolated")]


def fit_model(rows) -> dict:
    """The least-squares model (module docs) on ``fittable(rows)``; with a single N the N
    term is left out (c = 0, no error)."""
    use = fittable(rows)
    x, y = _design(use)
    sizes = sorted({r["N"] for r in use})
    if len(sizes) < 2:
        x = x[:, :2]
    coef, *_ = np.linalg.lstsq(x, y, rcond=None)
    resid = y - x @ coef
    dof = max(len(y) - x.shape[1], 1)
    s2 = float(resid @ resid / dof)
    cov = s2 * np.linalg.inv(x.T @ x)
    err = np.sqrt(np.diag(cov))
    if len(sizes) < 2:
        coef, err = np.append(coef, 0.0), np.append(err, math.nan)
    unjammed = [r["length"] for r in rows if r["how"] == "verdict" and math.isfinite(r["length"])]
    return {"a": float(coef[0]), "b": float(coef[1]), "c": float(coef[2]),
            # the median time an unjammed relaxation takes to its verdict (fluid rule, U = 0)
            "unjammed_t": float(np.median(unjammed)) if unjammed else math.nan,
            "a_err": float(err[0]), "b_err": float(err[1]), "c_err": float(err[2]),
            "scatter_decades": math.sqrt(s2), "n_runs": len(use), "sizes": sizes,
            "extrapolated": sum(r["how"] == "extrapolated" for r in use),
            "dphi_ref": DPHI_REF, "N_ref": N_REF, "dphi_min": DPHI_MIN, "ku_paper": KU_PAPER}


def predict(model: dict, dphi, n) -> np.ndarray:
    """The model's relaxation length [t_u] at delta phi = ``dphi`` (> 0) and N = ``n``."""
    dphi = np.maximum(np.asarray(dphi, float), model["dphi_min"])
    return 10 ** (model["a"] + model["b"] * np.log10(dphi / model["dphi_ref"])
                  + model["c"] * np.log10(np.asarray(n, float) / model["N_ref"]))


def hold_out(rows, n_out: int) -> dict | None:
    """Fit on every N but ``n_out``, predict the runs of ``n_out``: their residuals (in
    decades, measured minus predicted)."""
    train = [r for r in rows if r["N"] != n_out]
    test = fittable([r for r in rows if r["N"] == n_out])
    if not test or not fittable(train):
        return None
    model = fit_model(train)
    resid = np.log10([r["length"] for r in test]) - np.log10(
        predict(model, [r["dphi"] for r in test], [r["N"] for r in test]))
    return {"N": n_out, "fitted_on": model["sizes"], "runs": len(test),
            "median_residual_decades": float(np.median(resid)),
            "spread_decades": float(np.std(resid)), "model": model}


def _figure(rows, model, path: Path) -> None:
    fig, ax = plt.subplots(figsize=(6.4, 4.4), constrained_layout=True)
    for n, colour in zip(sorted({r["N"] for r in rows}), ("C0", "C1", "C2", "C3", "C4")):
        for how, marker, filled in (("measured", "o", True), ("extrapolated", "^", False)):
            pts = [(r["dphi"], r["length"]) for r in rows if r["N"] == n and r["how"] == how
                   and r["dphi"] > 0]
            if pts:
                x, y = zip(*pts)
                ax.loglog(x, y, marker, color=colour, mfc=colour if filled else "none",
                          alpha=0.6, ms=4, label=f"N = {n}, {how}")
        grid = np.logspace(math.log10(DPHI_MIN), -1, 50)
        ax.loglog(grid, predict(model, grid, n), "-", color=colour, lw=1)
    ax.set_xlabel("delta phi = phi - phi_c (per packing)")
    ax.set_ylabel("time to K/U < 1e-6 [t_u]")
    ax.set_title("Relaxation length: runs and model")
    ax.legend(fontsize=7)
    fig.savefig(path, dpi=110, metadata={"Software": None})
    plt.close(fig)


def report(rows, model, check) -> str:
    """The markdown of the measurement, the model and its check."""
    counts = {}
    for r in rows:
        counts[(r["N"], r["verdict"], r["how"])] = counts.get((r["N"], r["verdict"], r["how"]), 0) + 1
    md = ["# Relaxation lengths against delta phi and N", "",
          "Made by `analysis.relaxation_lengths` from the scans of the campaigns "
          + ", ".join(sorted({r['campaign'] for r in rows})) + " (their result records; no "
          "simulation).  A jammed run's length is its time to K/U < 1e-6: measured, or "
          "extrapolated along its own tail K ~ t^-a (last decade) at constant U when it was cut "
          "at TMAX.", "",
          "| N | verdict | length | runs |", "|---|---|---|---|"]
    md += [f"| {n} | {v} | {h} | {c} |" for (n, v, h), c in sorted(counts.items())]
    md += ["", "## The model", "",
           f"log10 t = a + b log10(delta phi / {DPHI_REF:g}) + c log10(N / {N_REF}), on "
           f"{model['n_runs']} jammed runs with delta phi >= {DPHI_MIN:g} "
           f"({model['extrapolated']} of them extrapolated), N = "
           f"{', '.join(map(str, model['sizes']))}:", "",
           f"* a = {model['a']:.3f} ± {model['a_err']:.3f}: t = {10 ** model['a']:.0f} t_u at "
           f"delta phi = {DPHI_REF:g}, N = {N_REF};",
           f"* b = {model['b']:.3f} ± {model['b_err']:.3f} (the critical slowing down: "
           f"t ~ delta phi^{model['b']:.2f});",
           f"* c = {model['c']:.3f} ± {model['c_err']:.3f} (t ~ N^{model['c']:.2f});",
           f"* scatter of the runs about it: {model['scatter_decades']:.2f} decades.", "",
           f"An unjammed relaxation reaches its verdict (the fluid rule, or U = 0) after a "
           f"median {model['unjammed_t']:.1f} t_u.", ""]
    if check:
        md += [f"Check on runs it was not fitted on: fitted on N = "
               f"{', '.join(map(str, check['fitted_on']))}, the {check['runs']} jammed runs of "
               f"N = {check['N']} lie {check['median_residual_decades']:+.2f} decades (median) "
               f"from the prediction, spread {check['spread_decades']:.2f} decades.", ""]
    else:
        md += ["No check on held-out runs: a single N.", ""]
    md += ["![relaxation lengths](relaxation_lengths.png)", ""]
    return "\n".join(md)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("campaigns", nargs="+", help="campaign folders with scans")
    parser.add_argument("--out", required=True)
    parser.add_argument("--hold-out-N", type=int, default=None,
                        help="the N predicted from the others (default: the largest)")
    args = parser.parse_args(argv)
    rows = collect(args.campaigns)
    if not fittable(rows):
        print("error: no jammed relaxation with a length in these campaigns", file=sys.stderr)
        return 2
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    model = fit_model(rows)
    sizes = sorted({r["N"] for r in fittable(rows)})
    check = hold_out(rows, args.hold_out_N or sizes[-1]) if len(sizes) > 1 else None
    keys = ["campaign", "N", "rho", "gr", "T_start", "dphi", "verdict", "stop", "t_end",
            "length", "how"]
    write_atomic(out / "lengths.csv", ",".join(keys) + "\n" + "".join(
        ",".join(str(r[k]) for k in keys) + "\n" for r in rows))
    write_atomic(out / "model.json", json.dumps(
        {"model": model, "check": check, "provenance": provenance()}, indent=1,
        default=float) + "\n")
    _figure(rows, model, out / "relaxation_lengths.png")
    write_atomic(out / "report.md", report(rows, model, check))
    print(out / "report.md")
    return 0


if __name__ == "__main__":
    sys.exit(main())
