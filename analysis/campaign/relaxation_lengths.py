"""How long a relaxation takes to the paper's criterion, against delta phi and N: measured on
every scan of the campaigns given, modelled, checked on runs the model was not fitted on.

    python -m analysis.campaign.relaxation_lengths --out DIR CAMPAIGN [CAMPAIGN ...] [--hold-out-N 1024]
        [--rows LENGTHS.csv] ...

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

``--rows`` joins the rows of an earlier ``lengths.csv`` (campaigns whose folders are gone: their
rows name them): they enter the model and the check as measured then; the early-stop replay
needs the run folders, so rows without it (t_stop empty) are left out of the early-stop model.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import sys
from pathlib import Path

import numpy as np

from analysis.core.markdown import table
from analysis.core.plotting import save_png, subplots
from analysis.core import record as space
from analysis.core.files import write_atomic
from analysis.core.provenance import provenance

from analysis.run.verdict import KU_PAPER, U_PLATEAU_RTOL, plateau_evidence, plateau_stop, relaxation_verdict

__all__ = [
    "tail_exponent",
    "relaxation_length",
    "collect",
    "fit_model",
    "predict",
    "choose_model",
    "read_rows",
    "FORMS",
    "main",
    "DPHI_REF",
    "N_REF",
]

#: The model's reference point: delta phi = 1e-3, N = 1024.
DPHI_REF, N_REF = 1e-3, 1024
#: Jammed runs closer to phi_c than this are left out of the fit (below half a scan step the
#: packing's own phi_c is not resolved).
DPHI_MIN = 1e-4
#: The early stop replayed on every recorded relaxation: U_PLATEAU = the verdict's own plateau
#: tolerance (analysis.run.verdict.U_PLATEAU_RTOL).
EARLY_STOP_RTOL = U_PLATEAU_RTOL
#: The statics compared at the early stop and at the end of the recorded relaxation.
EARLY_STOP_STATICS = ("z", "mean_overlap", "max_overlap", "pressure", "n_backbone")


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
    result record (analysis.run.run_analysis), or (nan, why not)."""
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


def early_stop(run_dir, result: dict, rtol: float = EARLY_STOP_RTOL) -> dict:
    """The recorded relaxation of ``run_dir`` as it would have ended with U_PLATEAU = ``rtol``
    (:func:`analysis.run.verdict.plateau_stop` on LAMMPS' own U series, relax.dat): up to its
    stop it is the recorded trajectory, to the bit, so this is the early-stopped run itself.

    Returns ``t_stop`` [t_u] and ``steps_saved`` (nan and 0 when the rule does not end it
    before it ended), ``steps_end``; for a stop before the end also the verdict the run would
    have had (``verdict_stop``) and the relative change of each of EARLY_STOP_STATICS between
    the stop and the end (``dev_<name>``; rattlers removed as in the result record).
    """
    from analysis.run.contacts import ContactStatistics
    from analysis.core.dumps import open_dump

    run_dir = Path(run_dir)
    series = np.loadtxt(run_dir / "relax.dat", ndmin=2)
    steps, time, U = series[:, 0], series[:, 1], series[:, 3]
    i = plateau_stop(time, U, int(result["params"]["ppd"]), rtol, float(result["params"]["t_fluid"]))
    out = {"t_stop": math.nan, "steps_end": int(steps[-1]), "steps_saved": 0}
    if i is None or i >= len(U) - 1:
        return out
    out |= {"t_stop": float(time[i]), "steps_saved": int(steps[-1] - steps[i])}
    rel = result["relaxation"]
    stats = ContactStatistics(
        open_dump(run_dir / "dump.relax.lammpstrj"), result["params"]["kn"], result["params"]["etan"]
    ).run(start=i, stop=i + 1)
    at_stop = {k: float(v[-1]) for k, v in stats.results.items()}
    evidence = plateau_evidence(rel["time"][: i + 1], rel["U"][: i + 1], rel["K"][: i + 1], rel["n_backbone"][: i + 1])
    out["verdict_stop"] = relaxation_verdict("plateau", int(at_stop["n_backbone"]), at_stop["mean_overlap"], evidence)
    final = result["static"]
    for name in EARLY_STOP_STATICS:
        out[f"dev_{name}"] = (at_stop[name] - final[name]) / final[name] if final[name] else at_stop[name] - final[name]
    return out


def _in_campaign(campaign, recorded) -> Path:
    """A file a scan recorded (relative to the checkout that ran it) in the campaign folder as
    it is given here: the same path below the folder of the campaign's name."""
    path = Path(recorded)
    if path.is_file() or Path(campaign).name not in path.parts:
        return path
    parts = path.parts
    return Path(campaign).joinpath(*parts[parts.index(Path(campaign).name) + 1 :])


def _scans(campaign):
    """Every scan of a campaign as {bracket, runs, state}: the finished ones (scan.json), and
    the unfinished ones (a growth with relaxations but no scan.json yet: a scan stopped or
    still running), whose bracket is that of the verdicts so far, from the highest unjammed
    branch below the lowest jammed one to it (wider than a grid step until the scan ends;
    ``bracket_width`` on every row says how wide)."""
    for scan_path in space.find(campaign, "scan"):
        yield space.read_scan(scan_path) | {"state": "finished"}
    for growth in space.find(campaign, "growth"):
        seed_dir = growth.parent.parent
        if (seed_dir / "scan.json").exists() or not seed_dir.parent.name.startswith(f"{space.GROUP_WORDS['scan']}-"):
            continue  # finished, or the growth of BRANCH = yes (its area fractions are chosen)
        runs = []
        for run_dir in space.scan_runs(seed_dir / "scan.json"):
            result = run_dir / "result.json"
            if result.is_file() and (run_dir / "run.json").is_file():
                record = json.loads(result.read_text())
                if not record.get("failed") and record.get("verdict") in ("jammed", "unjammed"):
                    runs.append(
                        {
                            "phi": run_dir.parent.name.removeprefix("phi-"),
                            "jammed": record["verdict"] == "jammed",
                            "result": str(result),
                        }
                    )
        jammed = [float(r["phi"]) for r in runs if r["jammed"]]
        hi = min(jammed, default=None)
        below = [float(r["phi"]) for r in runs if not r["jammed"] and hi is not None and float(r["phi"]) < hi]
        lo = max(below, default=None)
        yield {"bracket": [lo, hi], "runs": runs, "state": "unfinished"}


def collect(campaigns, with_early_stop: bool = True) -> list[dict]:
    """One row per relaxation of every scan in ``campaigns`` (finished or not, :func:`_scans`):
    N, rho, g_r, delta phi (against its packing's phi_c, the bracket's midpoint), the bracket's
    width, verdict, length and how it was obtained;
    with ``with_early_stop`` the replayed early stop too (:func:`early_stop`) and
    ``length_stop``, the length with it."""
    rows = []
    for campaign in campaigns:
        for scan in _scans(campaign):
            lo, hi = scan["bracket"]
            if lo is None or hi is None:
                continue
            phi_c = 0.5 * (float(lo) + float(hi))
            for run in scan["runs"]:
                path = _in_campaign(campaign, run["result"])
                if not path.is_file():
                    continue
                result = json.loads(path.read_text())
                if result.get("failed"):
                    continue
                length, how = relaxation_length(result)
                p = result["params"]
                row = {
                    "campaign": Path(campaign).name,
                    "N": int(p["N"]),
                    "rho": float(p["rho"]),
                    "gr": float(p["gr"]),
                    "T_start": float(p.get("T_start", 0.0)),
                    "dphi": float(run["phi"]) - phi_c,
                    "verdict": result["verdict"],
                    "stop": result["stop_reason"],
                    "t_end": float(result["t_relax"]),
                    "length": length,
                    "how": how,
                    "bracket_width": float(hi) - float(lo),
                    "scan": scan["state"],
                }
                row |= early_stop(path.parent, result) if with_early_stop else {}
                if with_early_stop:  # the length with the early stop: the stop, if sooner
                    row["length_stop"] = min(length, row["t_stop"]) if math.isfinite(row["t_stop"]) else length
                rows.append(row)
    return rows


#: The columns of lengths.csv and how to read them back (read_rows); the rest are text.
_INT_COLUMNS = ("N",)
_TEXT_COLUMNS = ("campaign", "verdict", "stop", "how", "verdict_stop", "scan")


def read_rows(path) -> list[dict]:
    """The rows of a lengths.csv written by :func:`main`, typed as :func:`collect` makes them
    (missing or empty early-stop fields: nan, so those rows have no early stop)."""
    rows = []
    with open(path, newline="") as handle:
        for raw in csv.DictReader(handle):
            row = {}
            for key, text in raw.items():
                if key in _TEXT_COLUMNS:
                    row[key] = text
                elif key in _INT_COLUMNS:
                    row[key] = int(text)
                else:
                    row[key] = float(text) if text not in ("", None) else math.nan
            row.setdefault("t_stop", math.nan)
            if not math.isfinite(row.get("length_stop", math.nan)):
                row["length_stop"] = math.nan  # no replay on record: not in the stop's model
            rows.append(row)
    return rows


def _design(rows, key="length", form="power"):
    x = np.log10([r["dphi"] / DPHI_REF for r in rows])
    n = np.log10([r["N"] / N_REF for r in rows])
    columns = [np.ones(len(rows)), x, n] + ([x * n] if form == "interaction" else [])
    return np.column_stack(columns), np.log10([r[key] for r in rows])


def fittable(rows, key="length") -> list[dict]:
    """The jammed runs above phi_c whose length (``key``: length, or length_stop with the
    early stop) is measured or extrapolated."""
    return [
        r
        for r in rows
        if r["verdict"] == "jammed"
        and r["dphi"] >= DPHI_MIN
        and math.isfinite(r[key])
        and r[key] > 0
        and r["how"] in ("measured", "extrapolated")
    ]


#: The forms of the model: ``power``, log10 t = a + b x + c n (x = log10(delta phi / 1e-3),
#: n = log10(N / 1024)), and ``interaction``, which adds d x n (the critical slowing down's
#: exponent b + d n changes with N).  main() fits both and uses the one that predicts the
#: held-out largest N better.
FORMS = ("power", "interaction")


def fit_model(rows, key="length", form="power") -> dict:
    """The least-squares model (module docs, ``form`` one of FORMS) of ``key`` on
    ``fittable(rows, key)``; with a single N the N terms are left out (c = d = 0, no error)."""
    if form not in FORMS:
        raise ValueError(f"form = {form!r}: one of {', '.join(FORMS)}")
    use = fittable(rows, key)
    x, y = _design(use, key, form)
    sizes = sorted({r["N"] for r in use})
    keep = 2 if len(sizes) < 2 else x.shape[1]  # one size determines no N term
    x = x[:, :keep]
    coef, *_ = np.linalg.lstsq(x, y, rcond=None)
    resid = y - x @ coef
    dof = max(len(y) - x.shape[1], 1)
    s2 = float(resid @ resid / dof)
    cov = s2 * np.linalg.inv(x.T @ x)
    err = np.sqrt(np.diag(cov))
    coef = np.append(coef, [0.0] * (4 - keep))
    err = np.append(err, [math.nan] * (4 - keep))
    unjammed = [r["length"] for r in rows if r["how"] == "verdict" and math.isfinite(r["length"])]
    return {
        "form": form,
        "a": float(coef[0]),
        "b": float(coef[1]),
        "c": float(coef[2]),
        "d": float(coef[3]),
        "d_err": float(err[3]),
        # the median time an unjammed relaxation takes to its verdict (fluid rule, U = 0)
        "unjammed_t": float(np.median(unjammed)) if unjammed else math.nan,
        "a_err": float(err[0]),
        "b_err": float(err[1]),
        "c_err": float(err[2]),
        "scatter_decades": math.sqrt(s2),
        "n_runs": len(use),
        "sizes": sizes,
        "extrapolated": sum(r["how"] == "extrapolated" for r in use),
        "dphi_ref": DPHI_REF,
        "N_ref": N_REF,
        "dphi_min": DPHI_MIN,
        "ku_paper": KU_PAPER,
    }


def predict(model: dict, dphi, n) -> np.ndarray:
    """The model's relaxation length [t_u] at delta phi = ``dphi`` (> 0; below dphi_min, at
    dphi_min) and N = ``n``: the one formula of the model, which make estimate uses too."""
    x = np.log10(np.maximum(np.asarray(dphi, float), model["dphi_min"]) / model["dphi_ref"])
    y = np.log10(np.asarray(n, float) / model["N_ref"])
    return 10 ** (model["a"] + model["b"] * x + model["c"] * y + model.get("d", 0.0) * x * y)


def early_stop_summary(rows, campaigns) -> dict:
    """What the early stop (U_PLATEAU = EARLY_STOP_RTOL) would have saved and changed, per
    campaign and over all: the relaxations it ends sooner, their atom-steps saved as a share
    of the campaign's relaxations and of all its atom-steps (growths included), the verdicts
    it changes, and the largest change of each static at the stop; and the model of the
    length with it (:func:`fit_model` of length_stop)."""
    per = []
    for campaign in campaigns:
        name = Path(campaign).name
        mine = [r for r in rows if r["campaign"] == name]
        if not mine:
            continue
        relax = sum(r["N"] * r["steps_end"] for r in mine)
        saved = sum(r["N"] * r["steps_saved"] for r in mine)
        total = relax + space.campaign_cost(campaign)["atom_steps_growth"]
        per.append(
            {
                "campaign": name,
                "runs": len(mine),
                "stopped_early": sum(math.isfinite(r["t_stop"]) for r in mine),
                "relaxation_share_saved": saved / relax if relax else 0.0,
                "total_share_saved": saved / total if total else 0.0,
            }
        )
    replayed = [r for r in rows if "steps_end" in r]  # rows read back (--rows) have no replay
    early = [r for r in replayed if math.isfinite(r["t_stop"])]
    changed = [r for r in early if r.get("verdict_stop") != r["verdict"]]
    jammed = [r for r in early if r["verdict"] == "jammed"]
    statics = (
        {
            name: {
                "max_abs": float(np.max(np.abs([r[f"dev_{name}"] for r in jammed]))),
                "p95_abs": float(np.percentile(np.abs([r[f"dev_{name}"] for r in jammed]), 95)),
                "median_abs": float(np.median(np.abs([r[f"dev_{name}"] for r in jammed]))),
            }
            for name in EARLY_STOP_STATICS
        }
        if jammed
        else {}
    )
    return {
        "rtol": EARLY_STOP_RTOL,
        "per_campaign": per,
        "runs": len(replayed),
        "stopped_early": len(early),
        "jammed_stopped_early": len(jammed),
        "verdicts_changed": len(changed),
        "changed": [
            {k: r[k] for k in ("campaign", "N", "rho", "dphi", "verdict", "verdict_stop", "t_stop")} for r in changed
        ],
        "statics": statics,
        "model": fit_model(rows, "length_stop") if fittable(rows, "length_stop") else None,
    }


def hold_out(rows, n_out: int, form: str = "power") -> dict | None:
    """Fit (``form``) on every N but ``n_out``, predict the runs of ``n_out``: their residuals
    (in decades, measured minus predicted)."""
    train = [r for r in rows if r["N"] != n_out]
    test = fittable([r for r in rows if r["N"] == n_out])
    if not test or not fittable(train):
        return None
    model = fit_model(train, form=form)
    resid = np.log10([r["length"] for r in test]) - np.log10(
        predict(model, [r["dphi"] for r in test], [r["N"] for r in test])
    )
    return {
        "N": n_out,
        "form": form,
        "fitted_on": model["sizes"],
        "runs": len(test),
        "median_residual_decades": float(np.median(resid)),
        "rms_residual_decades": float(np.sqrt(np.mean(resid**2))),
        "spread_decades": float(np.std(resid)),
        "model": model,
    }


def choose_model(rows, hold_out_n=None) -> tuple[dict, dict | None, list]:
    """(model, its held-out check, every form's fit and check): each of FORMS fitted on all
    the runs and checked on the largest N (``hold_out_n``) fitted on the others; the form
    whose held-out runs lie closest to its prediction (root mean square, in decades) is the
    model; with fewer than three sizes the power form (the interaction could not be checked:
    a size left out leaves one to fit it on)."""
    sizes = sorted({r["N"] for r in fittable(rows)})
    n_out = hold_out_n or sizes[-1]
    alternatives = []
    for form in FORMS if len(sizes) >= 3 else FORMS[:1]:
        alternatives.append(
            {
                "form": form,
                "model": fit_model(rows, form=form),
                "check": hold_out(rows, n_out, form) if len(sizes) > 1 else None,
            }
        )
    best = min(alternatives, key=lambda alt: alt["check"]["rms_residual_decades"] if alt["check"] else math.inf)
    return best["model"], best["check"], alternatives


def _figure(rows, model, path: Path) -> None:
    fig, ax = subplots(figsize=(6.4, 4.4), constrained_layout=True)
    for n, colour in zip(sorted({r["N"] for r in rows}), ("C0", "C1", "C2", "C3", "C4")):
        for how, marker, filled in (("measured", "o", True), ("extrapolated", "^", False)):
            pts = [(r["dphi"], r["length"]) for r in rows if r["N"] == n and r["how"] == how and r["dphi"] > 0]
            if pts:
                x, y = zip(*pts)
                ax.loglog(
                    x,
                    y,
                    marker,
                    color=colour,
                    mfc=colour if filled else "none",
                    alpha=0.6,
                    ms=4,
                    label=f"N = {n}, {how}",
                )
        grid = np.logspace(math.log10(DPHI_MIN), -1, 50)
        ax.loglog(grid, predict(model, grid, n), "-", color=colour, lw=1)
    ax.set_xlabel("delta phi = phi - phi_c (per packing)")
    ax.set_ylabel("time to K/U < 1e-6 [t_u]")
    ax.set_title("Relaxation length: runs and model")
    ax.legend(fontsize=7)
    save_png(fig, path)


def report(rows, model, check, stop=None, alternatives=()) -> str:
    """The markdown of the measurement, the model and its check."""
    md = _measurement_md(rows)
    md += _model_md(model)
    if len(alternatives) > 1:
        md += _alternatives_md(alternatives)
    md += _check_md(check)
    md += ["![relaxation lengths](relaxation_lengths.png)", ""]
    if stop:
        md += _early_stop_md(stop)
    return "\n".join(md)


def _measurement_md(rows) -> list[str]:
    """The runs measured: their count per (N, verdict, how the length was had), and those of
    scans not finished yet."""
    counts = {}
    for r in rows:
        counts[(r["N"], r["verdict"], r["how"])] = counts.get((r["N"], r["verdict"], r["how"]), 0) + 1
    md = [
        "# Relaxation lengths against delta phi and N",
        "",
        "Made by `analysis.campaign.relaxation_lengths` from the scans of the campaigns "
        + ", ".join(sorted({r["campaign"] for r in rows}))
        + " (their result records; no "
        "simulation).  A jammed run's length is its time to K/U < 1e-6: measured, or "
        "extrapolated along its own tail K ~ t^-a (last decade) at constant U when it was cut "
        "at TMAX.",
        "",
    ]
    md += table(["N", "verdict", "length", "runs"], [[n, v, h, c] for (n, v, h), c in sorted(counts.items())])
    unfinished = [r for r in rows if r.get("scan") == "unfinished"]
    if unfinished:
        widths = sorted({round(r["bracket_width"], 6) for r in unfinished})
        md += [
            "",
            f"{len(unfinished)} of these runs (N = "
            f"{', '.join(map(str, sorted({r['N'] for r in unfinished})))}) come from scans "
            "not finished yet: their delta phi is against the midpoint of the bracket of "
            f"their verdicts so far, {', '.join(f'{w:g}' for w in widths)} wide (a finished "
            "scan's is one grid step).",
        ]
    return md


def _model_md(model: dict) -> list[str]:
    """The model's form, its coefficients, its scatter and the unjammed relaxations' median length."""
    inter = model.get("form") == "interaction"
    return [
        "",
        "## The model",
        "",
        f"log10 t = a + b log10(delta phi / {DPHI_REF:g}) + c log10(N / {N_REF})"
        + (f" + d log10(delta phi / {DPHI_REF:g}) log10(N / {N_REF})" if inter else "")
        + ", on "
        f"{model['n_runs']} jammed runs with delta phi >= {DPHI_MIN:g} "
        f"({model['extrapolated']} of them extrapolated), N = "
        f"{', '.join(map(str, model['sizes']))}:",
        "",
        f"* a = {model['a']:.3f} ± {model['a_err']:.3f}: t = {10 ** model['a']:.0f} t_u at "
        f"delta phi = {DPHI_REF:g}, N = {N_REF};",
        f"* b = {model['b']:.3f} ± {model['b_err']:.3f} (the critical slowing down: t ~ delta phi^{model['b']:.2f});",
        f"* c = {model['c']:.3f} ± {model['c_err']:.3f} (t ~ N^{model['c']:.2f}"
        + (" at delta phi = 1e-3);" if inter else ");"),
        *(
            [
                f"* d = {model['d']:.3f} ± {model['d_err']:.3f} (the exponent of delta phi is "
                f"b + d log10(N / {N_REF}): {model['b'] + model['d'] * math.log10(32768 / N_REF):.2f} "
                f"at N = 32768);"
            ]
            if inter
            else []
        ),
        f"* scatter of the runs about it: {model['scatter_decades']:.2f} decades.",
        "",
        f"An unjammed relaxation reaches its verdict (the fluid rule, or U = 0) after a "
        f"median {model['unjammed_t']:.1f} t_u.",
        "",
    ]


def _alternatives_md(alternatives) -> list[str]:
    """The forms the model chose between, each with its check on the held-out N."""
    md = [
        "Both forms, each checked on the largest N fitted on the others (residuals "
        "of the held-out runs, measured minus predicted, in decades); the model is the "
        "form that predicts them better:",
        "",
    ]
    md += table(
        ["form", "b", "c", "d", "scatter", "held out", "median residual", "rms"],
        [
            [
                alt["form"],
                f"{alt['model']['b']:.3f}",
                f"{alt['model']['c']:.3f}",
                f"{alt['model']['d']:.3f}",
                f"{alt['model']['scatter_decades']:.2f}",
                f"N = {alt['check']['N']} ({alt['check']['runs']} runs)",
                f"{alt['check']['median_residual_decades']:+.2f}",
                f"{alt['check']['rms_residual_decades']:.2f}",
            ]
            if alt["check"]
            else [alt["form"], "-"]
            for alt in alternatives
        ],
    )
    md.append("")
    return md


def _check_md(check: dict | None) -> list[str]:
    """The model's check on the runs of the N it was not fitted on (or that there is none)."""
    if not check:
        return ["No check on held-out runs: a single N.", ""]
    return [
        f"Check on runs it was not fitted on: fitted on N = "
        f"{', '.join(map(str, check['fitted_on']))}, the {check['runs']} jammed runs of "
        f"N = {check['N']} lie {check['median_residual_decades']:+.2f} decades (median) "
        f"from the prediction, spread {check['spread_decades']:.2f} decades.",
        "",
    ]


def _early_stop_md(stop: dict) -> list[str]:
    """The early stop on the U plateau replayed: what it saves, what it changes, its length model."""
    md = [
        "## An early stop on the U plateau",
        "",
        f"Replayed on every relaxation whose run folder was read (rows joined from an earlier "
        f"lengths.csv carry no replay): with U_PLATEAU = {stop['rtol']:g} a "
        "relaxation ends at the first checkpoint at t >= T_FLUID (1 t_u here: about a damping "
        "time) whose U lies within that fraction of U a decade and a decade plus one "
        "checkpoint earlier (`analysis.run.verdict.plateau_stop`, "
        "the template's rule; `tests/test_plateau_stop.py` checks that LAMMPS stops there and "
        "that the stopped run is the full one, to the bit, up to its stop).  So these numbers "
        "are those of the early-stopped runs themselves.",
        "",
        f"It ends {stop['stopped_early']} of {stop['runs']} relaxations sooner "
        f"({stop['jammed_stopped_early']} of them jammed) and changes "
        f"**{stop['verdicts_changed']}** verdicts.",
        "",
    ]
    md += table(
        [
            "campaign",
            "relaxations",
            "ended sooner",
            "relaxation atom-steps saved",
            "all atom-steps saved (growths included)",
        ],
        [
            [
                c["campaign"],
                c["runs"],
                c["stopped_early"],
                f"{100 * c['relaxation_share_saved']:.1f} %",
                f"{100 * c['total_share_saved']:.1f} %",
            ]
            for c in stop["per_campaign"]
        ],
    )
    if stop["statics"]:
        md += _early_stop_statics_md(stop["statics"])
    if stop["model"]:
        md += _early_stop_model_md(stop["model"], stop["rtol"])
    return md


def _early_stop_statics_md(statics: dict) -> list[str]:
    """How far the statics at the early stop lie from those at the end of the relaxation."""
    md = [
        "",
        "The statics at the stop against the end of the recorded relaxation (jammed "
        "runs ended sooner; relative change, rattlers removed):",
        "",
    ]
    md += table(
        ["static", "median", "95 %", "largest"],
        [[name, f"{s['median_abs']:.1e}", f"{s['p95_abs']:.1e}", f"{s['max_abs']:.1e}"] for name, s in statics.items()],
    )
    return md


def _early_stop_model_md(model: dict, rtol: float) -> list[str]:
    """The length model fitted on the early-stopped lengths (the one `make estimate` uses)."""
    return [
        "",
        f"The length with the early stop, fitted as above on {model['n_runs']} jammed "
        f"runs: t = {10 ** model['a']:.0f} t_u (delta phi / {DPHI_REF:g})^"
        f"({model['b']:.3f} ± {model['b_err']:.3f}) (N / {N_REF})^({model['c']:.2f} ± "
        f"{model['c_err']:.2f}), scatter {model['scatter_decades']:.2f} decades (runs cut "
        "at TMAX before either the stop or K/U < 1e-6 enter with their extrapolated "
        "length: an upper bound).  `make estimate` uses it for campaigns with "
        f"U_PLATEAU = {rtol:g}.",
        "",
    ]


#: The columns of lengths.csv, one row per relaxation.
LENGTHS_COLUMNS = [
    "campaign",
    "N",
    "rho",
    "gr",
    "T_start",
    "dphi",
    "verdict",
    "stop",
    "t_end",
    "length",
    "how",
    "bracket_width",
    "scan",
    "t_stop",
    "length_stop",
    "verdict_stop",
    *(f"dev_{name}" for name in EARLY_STOP_STATICS),
]


def _parser() -> argparse.ArgumentParser:
    """The command line: the campaigns, earlier lengths.csv to join, --out and the held-out N."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("campaigns", nargs="*", help="campaign folders with scans")
    parser.add_argument(
        "--rows",
        action="append",
        default=[],
        metavar="CSV",
        help="a lengths.csv of an earlier measurement to join (repeatable)",
    )
    parser.add_argument("--out", required=True)
    parser.add_argument(
        "--hold-out-N", type=int, default=None, help="the N predicted from the others (default: the largest)"
    )
    return parser


def main(argv=None) -> int:
    """Measure the campaigns' relaxation lengths, fit and check the model, write lengths.csv,
    model.json, the figure and report.md in --out."""
    args = _parser().parse_args(argv)
    rows = collect(args.campaigns)
    here = {Path(c).name for c in args.campaigns}
    for csv_path in args.rows:  # a campaign measured here now is not taken twice
        rows += [r for r in read_rows(csv_path) if r["campaign"] not in here]
    if not fittable(rows):
        print("error: no jammed relaxation with a length in these campaigns", file=sys.stderr)
        return 2
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    model, check, alternatives = choose_model(rows, args.hold_out_N)
    stop = early_stop_summary(rows, args.campaigns)
    keys = LENGTHS_COLUMNS
    write_atomic(
        out / "lengths.csv",
        ",".join(keys) + "\n" + "".join(",".join(str(r.get(k, "")) for k in keys) + "\n" for r in rows),
    )
    write_atomic(
        out / "model.json",
        json.dumps(
            {
                "model": model,
                "check": check,
                "alternatives": alternatives,
                "early_stop": stop,
                "provenance": provenance(),
            },
            indent=1,
            default=float,
        )
        + "\n",
    )
    _figure(rows, model, out / "relaxation_lengths.png")
    write_atomic(out / "report.md", report(rows, model, check, stop, alternatives))
    print(out / "report.md")
    return 0


if __name__ == "__main__":
    sys.exit(main())
