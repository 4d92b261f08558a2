"""All fits of a campaign, for the tables and figures that compare with the paper.

    python -m analysis.campaign.reproduction --out FITS.json RUN/result.json [...]

Groups the runs by size ratio and applies :mod:`analysis.campaign.critical` to each; pools the
exponents over size ratios (Table 2); fits the relaxation of rho = 1.4 (Figs. 3, 4).
The table and figure scripts (``analysis.reports.table1``, ``analysis.fig2``, ...) read FITS.json.
"""

from __future__ import annotations

import argparse
import csv
import json
import sys
from pathlib import Path

import numpy as np

from analysis.core.files import write_atomic
from analysis.core.provenance import provenance

from analysis.campaign.conventions import amplitudes_at_exponents, exponent_windows
from analysis.campaign.critical import (
    amplitudes,
    isostatic_z,
    isostatic_z_finite,
    critical_point,
    delta_phi,
    is_jammed,
    load_runs,
    run_verdict,
    pooled_exponent,
    relaxation_fits,
    resolved,
    size_dispersity,
)
from analysis.core.fitting import fit_power_law
from analysis.run.verdict import CUT_STOPS

__all__ = ["compute_fits", "jackknife_over_packings", "reference_table", "paper_exponents", "REFERENCE", "main"]

REFERENCE = Path(__file__).resolve().parents[2] / "inputs" / "reference"
#: The paper fits tau and beta against <delta> for 0 < delta phi < KAPPA_DPHI_MAX.
KAPPA_DPHI_MAX = 1e-3
#: Fewer runs than this in that window: the nearest jammed runs are used instead (flagged).
KAPPA_MIN_RUNS = 4


def reference_table(name: str, prefix: str = "paper-") -> list[dict]:
    """Rows of a reference table, inputs/reference/<prefix><name>.csv (the paper's by default)."""
    with open(REFERENCE / f"{prefix}{name}.csv") as fh:
        return list(csv.DictReader(fh))


def paper_exponents() -> dict:
    """Table 2's exponents by name (mu, psi, zeta, eta_plus, lambda)."""
    return {r["exponent"]: float(r["value"]) for r in reference_table("table2-exponents")}


def _rho_key(rho: float) -> str:
    """The size ratio's key in FITS.json: one decimal for the paper's grid (1.2 ... 2.4),
    up to three where needed (1.291: the 50:50 mixture of the paper's R = 0.127)."""
    if abs(rho - round(rho, 1)) < 1e-9:
        return f"{rho:.1f}"
    return f"{rho:.3f}".rstrip("0")


def _value(fit, name):
    return fit["values"][name] if fit and "values" in fit else float("nan")


#: The exponents pooled over size ratios (Table 2 and its variants), in FITS.json's order:
#: mu (<delta> of dphi), psi (p), zeta (Delta z), eta_+ (g_+), lambda (delta_m), eta_+ at a
#: fixed bin and zeta against the finite-N isostatic z.
_POOLED = ("mu", "psi", "zeta", "eta_plus", "lambda", "eta_plus_fixed_bin", "zeta_finite_N")


def _by_size_ratio(runs) -> dict:
    """The runs grouped by their size ratio's key (:func:`_rho_key`), in the runs' order."""
    by_rho = {}
    for r in runs:
        by_rho.setdefault(_rho_key(r["rho"]), []).append(r)
    return by_rho


def _size_ratio_entry(key: str, group: list) -> dict:
    """A size ratio's entry of per_rho before its critical point: R, the counts of runs, the
    seeds, N, the runs not relaxed and every point (phi, <delta>, delta_m, z, g_+, p/k_n)."""
    recorded = [r["R"] for r in group if r.get("R") is not None]
    # R of the diameters the runs used (a monodisperse or continuous point is not the
    # 50:50 mixture its size-ratio label names); Eq. (4) of rho for old records
    R = float(np.mean(recorded)) if recorded else size_dispersity(float(key))
    return {
        "rho": float(key),
        "R": R,
        "n_runs": len(group),
        "n_jammed": sum(is_jammed(r) for r in group),
        "n_undecided": sum(run_verdict(r) == "undecided" for r in group),
        "seeds": sorted({r["seed"] for r in group}),
        "N": sorted({r["N"] for r in group}),
        "not_relaxed": [[r["phi"], r["seed"]] for r in group if r["stop_reason"] in CUT_STOPS],
        "points": [
            {
                k: r[k]
                for k in ("phi", "seed", "mean_overlap", "max_overlap", "z", "g_plus", "stop_reason", "n_backbone")
            }
            | {"p_over_kn": r["pressure"] / r["kn"], "jammed": is_jammed(r), "verdict": run_verdict(r)}
            for r in group
        ],
    }


def _add_critical(entry: dict, group: list, crit: dict) -> None:
    """Complete a size ratio's entry with its critical point: each point's dphi and whether it
    is left out, the amplitudes and A_m/B_delta."""
    entry["critical"] = crit
    for point, r in zip(entry["points"], group):
        point["dphi"] = delta_phi(r, crit)
        # inside the resolution of phi_c (analysis.campaign.critical.resolved): not fitted
        point["left_out"] = resolved(r, crit) if point["dphi"] > 0 else None
    amp = amplitudes(group, crit)
    entry["amplitudes"] = amp
    b_delta = crit["fit"]["values"]["B"]
    entry["A_m_over_B_delta"] = _value(amp.get("max_overlap"), "A") / b_delta


def _add_pooled_points(pooled_input: dict, key: str, group: list, crit: dict) -> np.ndarray:
    """Add a size ratio's jammed, resolved points above phi_c to the input of each pooled fit
    (_POOLED: (x, y) of dphi or <delta> [sigma]); return the seed (packing) of each point."""
    jam = [r for r in group if is_jammed(r) and delta_phi(r, crit) > 0 and resolved(r, crit) is None]
    seeds = np.array([r["seed"] for r in jam])
    delta = np.array([r["mean_overlap"] for r in jam])
    pooled_input["mu"][key] = (np.array([delta_phi(r, crit) for r in jam]), delta)
    pooled_input["psi"][key] = (delta, np.array([r["pressure"] / r["kn"] for r in jam]))
    pooled_input["zeta"][key] = (delta, np.array([r["z"] - isostatic_z(r["dim"]) for r in jam]))
    pooled_input["eta_plus"][key] = (delta, np.array([r["g_plus"] for r in jam]))
    # Delta z against the isostatic value of a finite periodic packing of N' non-rattlers,
    # z_iso = 2d - 2(d-1)/N' (d(N'-1) + 1 contacts; Goodrich, Liu & Nagel 2012)
    pooled_input["zeta_finite_N"][key] = (
        delta,
        np.array([r["z"] - isostatic_z_finite(r["dim"], r["n_backbone"]) for r in jam]),
    )
    pooled_input["eta_plus_fixed_bin"][key] = (delta, np.array([r["g_plus_fixed_bin"] for r in jam]))
    pooled_input["lambda"][key] = (delta, np.array([r["max_overlap"] for r in jam]))
    return seeds


def _pooled_fits(pooled_input: dict, packings: dict) -> dict:
    """Each exponent pooled over the size ratios with two points or more, with its jackknife
    over packings (eta_+ signed: g_+ = A_+ <delta>^-eta_+); an error where no fit is possible."""
    pooled = {}
    for name, groups in pooled_input.items():
        groups = {k: v for k, v in groups.items() if len(v[0]) >= 2}
        try:
            fit = pooled_exponent(groups).as_dict()
            if name.startswith("eta_plus"):  # g_+ = A_+ <delta>^-eta_+
                fit["values"]["exponent"] *= -1
            fit["jackknife"] = jackknife_over_packings(groups, packings, -1.0 if name.startswith("eta_plus") else 1.0)
            pooled[name] = fit
        except (ValueError, np.linalg.LinAlgError) as exc:
            pooled[name] = {"error": str(exc)}
    return pooled


def _kappa_window(fits: list) -> tuple[list, str]:
    """The relaxation fits kappa and nu are made of: the jammed runs with a stretched fit and
    0 < dphi < KAPPA_DPHI_MAX, or the KAPPA_MIN_RUNS closest to phi_c; and how they were chosen."""
    usable = [f for f in fits if "values" in f["stretched"] and f["dphi"] > 0]
    window = [f for f in usable if f["dphi"] < KAPPA_DPHI_MAX]
    note = f"0 < dphi < {KAPPA_DPHI_MAX:g}"
    if len(window) < KAPPA_MIN_RUNS:
        window = sorted(usable, key=lambda f: f["dphi"])[: max(KAPPA_MIN_RUNS, len(window))]
        note = (
            f"fewer than {KAPPA_MIN_RUNS} runs with 0 < dphi < "
            f"{KAPPA_DPHI_MAX:g}: the {len(window)} jammed runs closest "
            "to phi_c"
        )
    return window, note


def _relaxation_exponents(group: list, crit: dict, relaxation: dict) -> None:
    """Fill ``relaxation`` with a size ratio's relaxation fits (each with its chi(t)), kappa and
    nu (tau ~ <delta>^-kappa, beta ~ <delta>^-nu), the tail's alpha and the largest beta near phi_c."""
    fits = relaxation_fits(group, crit)
    series = {(r["phi"], r["seed"]): r for r in group}
    for f in fits:
        run = series[(f["phi"], f["seed"])]
        f["time"], f["chi"] = run["time"].tolist(), run["chi"].tolist()
    relaxation["runs"] = fits
    window, relaxation["window"] = _kappa_window(fits)
    delta = [f["mean_overlap"] for f in window]
    for name, par in (("kappa", "tau"), ("nu", "beta")):
        try:
            fit = fit_power_law(delta, [f["stretched"]["values"][par] for f in window]).as_dict()
            fit["values"]["exponent"] *= -1  # tau ~ <delta>^-kappa, beta ~ <delta>^-nu
            relaxation[name] = fit
        except ValueError as exc:
            relaxation[name] = {"error": str(exc)}
    alphas = [f["tail"]["values"]["alpha"] for f in fits if "values" in f["tail"]]
    relaxation["alpha_mean"] = float(np.mean(alphas)) if alphas else float("nan")
    relaxation["alpha_std"] = float(np.std(alphas, ddof=1)) if len(alphas) > 1 else float("nan")
    betas = [f["stretched"]["values"]["beta"] for f in window]
    relaxation["beta_max_near_phi_c"] = float(max(betas)) if betas else float("nan")


def compute_fits(paths, relax_rho: float = 1.4) -> dict:
    """Every fitted number of the campaign made of the result files ``paths``."""
    records = []
    runs = load_runs(paths, records)
    failed = [{"rho": r.rho, "phi": r.phi, "seed": r.seed, "reason": r.reason} for r in records if r.failed]
    commits = {r.data.get("provenance", {}).get("git_commit", "unknown") for r in records}
    by_rho = _by_size_ratio(runs)
    packings = {}  # {rho key: the seed (packing) of each point of pooled_input}
    per_rho, pooled_input = {}, {k: {} for k in _POOLED}
    for key, group in sorted(by_rho.items()):
        entry = _size_ratio_entry(key, group)
        try:
            crit = critical_point(group)
        except ValueError as exc:
            entry["error"] = str(exc)
            per_rho[key] = entry
            continue
        _add_critical(entry, group, crit)
        per_rho[key] = entry
        packings[key] = _add_pooled_points(pooled_input, key, group, crit)
    pooled = _pooled_fits(pooled_input, packings)

    relaxation = {"rho": relax_rho}
    key = _rho_key(relax_rho)
    if key in per_rho and "critical" in per_rho[key]:
        _relaxation_exponents(by_rho[key], per_rho[key]["critical"], relaxation)
    return {
        "per_rho": per_rho,
        "pooled": pooled,
        "relaxation": relaxation,
        "conventions": _conventions(per_rho),
        "n_results": len(runs),
        "failed": failed,
        "provenance": provenance(),
        "result_commits": sorted(commits),
    }


def jackknife_over_packings(groups: dict, packings: dict, sign: float = 1.0) -> dict:
    """The pooled exponent's spread over the campaign's packings: delete-one-packing
    jackknife (each packing, one growth history of one size ratio and seed, left out in turn),
    error sqrt((n - 1)/n sum (e_k - mean)^2) over the n packings.  What an equivalent campaign
    with other seeds would scatter by, from this campaign's own packings.

    ``groups``: {rho key: (x, y)} of :func:`analysis.campaign.critical.pooled_exponent`; ``packings``:
    {rho key: seed of each point}; ``sign``: -1 for an exponent quoted negated (eta_+)."""
    keys = [(rho, seed) for rho in groups for seed in sorted(set(packings[rho].tolist()))]
    values = []
    for rho_out, seed_out in keys:
        kept = {}
        for rho, (x, y) in groups.items():
            keep = ~((packings[rho] == seed_out) & (rho == rho_out))
            if keep.sum() >= 2:
                kept[rho] = (np.asarray(x)[keep], np.asarray(y)[keep])
        try:
            values.append(sign * pooled_exponent(kept).values["exponent"])
        except (ValueError, np.linalg.LinAlgError):
            continue
    n = len(values)
    if n < 3:
        return {"error": f"{n} packings: too few for a jackknife"}
    v = np.array(values)
    return {"exponent_err": float(np.sqrt((n - 1) / n * np.sum((v - v.mean()) ** 2))), "packings": n}


def _conventions(per_rho: dict) -> dict:
    """Table 2's exponents per decade of delta phi (analysis.campaign.conventions.exponent_windows) and
    Table 1's amplitudes at the paper's exponents (amplitudes_at_exponents), over this
    campaign's jammed, resolved runs above phi_c: what a comparison with the paper at a
    stated exponent and window needs, at this campaign's N."""
    runs = {
        key: [p for p in entry["points"] if p["jammed"] and p.get("dphi", 0) > 0 and not p.get("left_out")]
        for key, entry in per_rho.items()
        if "critical" in entry
    }
    runs = {k: v for k, v in runs.items() if v}
    if not runs:
        return {}
    return {
        "windows": exponent_windows(runs),
        "at_paper_exponents": amplitudes_at_exponents(runs, paper_exponents()),
        "N": sorted({n for e in per_rho.values() for n in e["N"]}),
    }


def _json_default(obj):
    if isinstance(obj, (np.floating, np.integer)):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    raise TypeError(type(obj))


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", required=True)
    parser.add_argument("results", nargs="+")
    args = parser.parse_args(argv)
    fits = compute_fits(args.results)
    write_atomic(args.out, json.dumps(fits, indent=1, sort_keys=True, default=_json_default) + "\n")
    print(args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
