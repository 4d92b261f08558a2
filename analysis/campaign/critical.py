"""Critical scaling over a campaign: phi_c per size ratio, amplitudes, exponents, relaxation.

Input: the runs' ``result.json`` records (any number of size ratios, area fractions, seeds).
Everything here is computed from those records alone.

Methods (documented in the report):

* a run is *jammed* if its final packing has a contact network (non-rattlers), did not stop
  as unjammed (U = 0) or as a fluid, and relaxed to the paper's K/U < 1e-6 or, cut at TMAX,
  has a U plateau and a network that held over its last decade of time (the recorded
  evidence, :func:`analysis.run.verdict.relaxation_verdict`); a run cut at TMAX without that
  evidence is *undecided*, never counted as jammed;
* phi_c per rho, as the paper defines it (where <delta> starts to grow from zero and z jumps to
  z_c): the middle of the bracket (densest unjammed, loosest jammed run) of each seed,
  averaged over seeds; then <delta> = B_delta (phi - phi_c)^mu (Eq. 5) at that phi_c.
  Cross-checks: the same law with phi_c free, and phi where z(phi) reaches z_c;
* z_c = 2d, the isostatic coordination of frictionless particles (:func:`isostatic_z`): 4
  for disks (the paper), 6 for spheres; d is the runs' dimension (``static["dim"]`` of the
  result records, else their parameter ``dim``, else 2);
* amplitudes and exponents per rho (Eqs. 6-9): power-law fits against <delta> of p (A_p,
  psi), Delta z = z - z_c (A_z, zeta), g_+ (A_+, eta_+ with g_+ = A_+ <delta>^-eta_+; g_+ with
  a bin that resolves the contact peak, analysis.run.rdf) and delta_m (A_m, lambda);
* pooled exponents (Table 2): one exponent shared by all rho, one amplitude per rho, least
  squares on the logarithms;
* relaxation (Eqs. 11, 12): per run, chi(t) fitted by a stretched exponential (tau, beta)
  and, after chi < TAIL_CHI, by a power law (C_L, alpha); then tau ~ <delta>^-kappa and
  beta ~ <delta>^-nu over the runs closest to phi_c.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from analysis.core import record as space
from analysis.core.sizes import matching_R
from analysis.core.params import LEVELS, SET_BY_WORKFLOW

from analysis.core.fitting import Fit, fit_critical, fit_power_law
from analysis.core.physics import isostatic_z
from analysis.run.relaxation import TAIL_CHI, chi_fits
from analysis.run.verdict import UNJAMMED_STOPS, relaxation_verdict

__all__ = [
    "size_dispersity",
    "decompression_certified",
    "expand_results",
    "load_runs",
    "delta_phi",
    "is_jammed",
    "phi_c_brackets",
    "critical_point",
    "amplitudes",
    "pooled_exponent",
    "relaxation_fits",
    "isostatic_z",
    "isostatic_z_finite",
    "runs_dimension",
    "Z_ISOSTATIC",
    "UNJAMMED_STOPS",
    "TAIL_CHI",
    "run_verdict",
    "resolved",
    "RESOLUTION_WIDTHS",
    "FINITE_SIZE_DPHI_N2",
]


def isostatic_z_finite(dim: int, n_backbone: int) -> float:
    """Isostatic z of a finite periodic packing of n' non-rattlers: d(n' - 1) + 1 contacts,
    z = 2d - 2(d - 1)/n' (4 - 2/n' in 2D; Goodrich, Liu & Nagel, PRL 109, 095704, 2012)."""
    return isostatic_z(dim) - 2.0 * (dim - 1) / n_backbone


#: Isostatic coordination number of frictionless disks, z_c = 2d = 4 (2D, the paper's).
Z_ISOSTATIC = isostatic_z(2)
# TAIL_CHI, the window of the long-time tail, is analysis.run.relaxation's (chi_fits)


def size_dispersity(rho: float) -> float:
    """R = sqrt(<sigma^2> - <sigma>^2) / <sigma> of Eq. (4) for a 50:50 mixture: (rho-1)/(rho+1)
    (analysis.core.sizes owns the formula)."""
    return matching_R(rho)


def expand_results(paths) -> list[tuple[str, bool]]:
    """(result.json path, made by a scan) for result files and scan records (scan.json)."""
    return [(path, bool(bracket)) for path, bracket in _expand(paths)]


def _expand(paths) -> list[tuple[str, object]]:
    """(result.json path, the certified bracket of its packing or True for a scan without
    one, or None: not a scan's run)."""
    out = []
    for path in paths:
        if Path(path).name == "scan.json":
            scan = space.read_scan(path)
            certified = scan.get("phi_tol") is not None and None not in scan["bracket"]
            mark = [float(v) for v in scan["bracket"]] if certified else True
            out += [(run["result"], mark) for run in scan["runs"]]
        else:
            out.append((str(path), None))
    return out


def _run_entry(r, path, mark) -> dict:
    """The flat record of one run (not failed) of load_runs: rho, phi, seed, N, k_n, the statics
    (<delta>, delta_m [sigma], z, p, N'), g_+, the relaxation series and the run's evidence,
    quench, scan bracket and own jamming point; ``mark`` is its scan's (None: not from a scan)."""
    from_scan = mark is not None
    s = r.static
    return {
        "rho": r.rho,
        "phi": r.phi,
        "seed": r.seed,
        "N": r.N,
        "kn": r.params["kn"],
        "stop_reason": r.stop_reason,
        "mean_overlap": s["mean_overlap"],
        "max_overlap": s["max_overlap"],
        "z": s["z"],
        "pressure": s["pressure"],
        "n_backbone": s["n_backbone"],
        "dim": _run_dimension(r),
        # R (Eq. 4) of the diameters the run used (None: recorded before it was)
        "R": r.data.get("sizes", {}).get("R"),
        # the resolved first peak where recorded (see analysis.run.rdf), else the fixed bin's
        "g_plus": r.g_plus,
        "g_plus_fixed_bin": r.g_plus_fixed_bin,
        "rattler_fraction": s["rattler_fraction"],
        "K_over_U": s["K_over_U"],
        "time": np.asarray(r.relaxation["time"], float),
        "chi": np.asarray(r.relaxation["chi"], float),
        "path": str(path),
        # the evidence of the verdict (analysis.run.verdict.plateau_evidence)
        "evidence": r.data.get("evidence"),
        # the quench of a cut relaxation's final state (workflow.decide)
        "minimised": r.data.get("minimised"),
        "scan": from_scan,
        # the certified bracket of the packing's jamming point (a scan to PHI_TOL)
        "packing_bracket": mark if isinstance(mark, list) else None,
        # the jamming point of the configuration the run ended in, by decompression
        # (workflow.decide: decompressed.json beside the result), where measured
        "phi_J_configuration": _configuration_phi_j(path),
    }


def _refuse_sweeps(read) -> None:
    """Refuse runs that differ in a simulation parameter besides rho, phi and seed (a sweep)."""
    mixed = varying(read)
    if mixed:
        raise ValueError(
            "the runs differ in "
            + ", ".join(f"{name} ({', '.join(map(str, values))})" for name, values in mixed.items())
            + ": fit each sweep point on its own (make sweep)"
        )


def load_runs(paths, results: list | None = None) -> list[dict]:
    """Flat records (rho, phi, seed, static quantities, relaxation series) from result.json.

    ``paths`` may also name scan records (scan.json, :mod:`workflow.scan`): their runs are
    loaded and marked ``scan: True``.  Failed runs are left out (``results``, if given, receives
    every record read, failed ones included, as :class:`analysis.core.record.Result`).  Runs that
    differ in any simulation parameter besides rho, phi and seed (a sweep) are refused: fits
    are made per sweep point (:func:`varying`).
    """
    runs, read = [], []
    for path, mark in _expand(paths):
        r = space.read_result(path)
        read.append(r)
        if r.failed:  # listed by the report, not fitted
            continue
        runs.append(_run_entry(r, path, mark))
    _refuse_sweeps(read)
    if results is not None:
        results.extend(read)
    return sorted(runs, key=lambda x: (x["rho"], x["phi"], x["seed"]))


def _configuration_phi_j(result_path) -> float | None:
    """phi_J of a run's final configuration by decompression (decompressed.json beside its
    result.json), or None: not measured, or not certified (a trial of the bisection was
    undecided, its quench having run out, and was taken as unjammed)."""
    record = Path(result_path).parent / "decompressed.json"
    if not record.exists():
        return None
    import json

    found = json.loads(record.read_text())
    return None if not decompression_certified(found) else float(found["phi_J"])


def decompression_certified(record: dict) -> bool:
    """A decompression whose every trial was decided (jammed or unjammed): its bracket holds
    phi_J.  An undecided trial (a quench that ran out) is taken as unjammed by the bisection,
    so phi_J may lie below the bracket."""
    return not any(t.get("verdict") == "undecided" for t in record.get("trials", []))


#: Parameters that may differ between the runs of one fit.
_PER_RUN = set(LEVELS) | set(SET_BY_WORKFLOW)


def varying(results) -> dict:
    """{parameter: sorted distinct values} of the simulation parameters (besides rho, phi,
    seed and the runner's) that differ between ``results`` (analysis.core.record.Result)."""
    values: dict = {}
    for r in results:
        for name, value in r.params.items():
            if name not in _PER_RUN:
                values.setdefault(name, set()).add(str(value))
    return {k: sorted(v) for k, v in values.items() if len(v) > 1}


def _run_dimension(result) -> int:
    """d of one result record (analysis.core.record.Result): the analysed frame's (``static["dim"]``),
    else the run parameter ``dim``, else 2 (records from before 3D support: disks)."""
    measured, asked = result.static.get("dim"), result.params.get("dim")
    if measured is not None and asked is not None and int(measured) != int(asked):
        raise ValueError(
            f"{result.path}: the run asked for dim = {asked} but its final frame has {int(measured)} dimensions"
        )
    return int(measured if measured is not None else asked if asked is not None else 2)


def runs_dimension(runs) -> int:
    """The dimension d shared by ``runs`` (their ``dim``; 2 where absent, and for no runs).

    Runs of different dimensions are refused: z_c = 2d must be one number per fit.
    """
    dims = {int(r.get("dim", 2)) for r in runs}
    if len(dims) > 1:
        raise ValueError(f"the runs mix dimensions {sorted(dims)}: fit each on its own")
    return dims.pop() if dims else 2


def run_verdict(run) -> str:
    """jammed, unjammed or undecided (see the module docs): the rule of
    :func:`analysis.run.verdict.relaxation_verdict` on the run's recorded evidence."""
    return relaxation_verdict(
        run["stop_reason"], run["n_backbone"], run["mean_overlap"], run.get("evidence"), run.get("minimised")
    )


def is_jammed(run) -> bool:
    """A contact network at rest, on evidence (see the module docs)."""
    return run_verdict(run) == "jammed"


def _z_crossing(phi, z, level=Z_ISOSTATIC):
    """phi where the seed-averaged z(phi) (unjammed counted as 0) first reaches ``level``."""
    order = np.argsort(phi)
    phi, z = np.asarray(phi)[order], np.asarray(z)[order]
    for k in range(1, len(phi)):
        if z[k - 1] < level <= z[k]:
            return float(phi[k - 1] + (level - z[k - 1]) * (phi[k] - phi[k - 1]) / (z[k] - z[k - 1]))
    return float("nan")


def phi_c_brackets(runs) -> dict:
    """Per seed: (densest unjammed phi below the loosest jammed one, loosest jammed phi), or
    the certified bracket of its scan where every run of the seed carries one."""
    brackets = {}
    for seed in sorted({r["seed"] for r in runs}):
        mine = [r for r in runs if r["seed"] == seed]
        if all(r.get("packing_bracket") for r in mine):
            brackets[str(seed)] = list(mine[0]["packing_bracket"])
            continue
        above = [r["phi"] for r in mine if is_jammed(r)]
        hi = min(above) if above else None
        below = [r["phi"] for r in mine if not is_jammed(r) and (hi is None or r["phi"] < hi)]
        brackets[str(seed)] = [max(below) if below else None, hi]
    return brackets


#: Points closer to phi_c than this many bracket widths of their packing are left out of the
#: power laws (phi_c is not known better than the bracket).
RESOLUTION_WIDTHS = 10
#: ... and points with delta phi N^2 below this: the finite-size regime, where Delta z no
#: longer follows delta phi^(1/2) (Goodrich, Liu & Nagel, PRL 109, 095704, 2012).
FINITE_SIZE_DPHI_N2 = 1.0
#: Draws of phi_c inside each packing's bracket for the error its bracket gives mu.
PHI_C_DRAWS = 200
#: The seed of those draws (recorded with the fit).
PHI_C_DRAWS_SEED = 20121038


def resolved(run, crit) -> str | None:
    """Why a point is left out of the power laws (None: it is used): closer to phi_c than
    RESOLUTION_WIDTHS widths of its packing's bracket, or delta phi N^2 < FINITE_SIZE_DPHI_N2."""
    dphi = delta_phi(run, crit)
    widths = crit.get("bracket_widths", {}) if isinstance(crit, dict) else {}
    width = widths.get(str(run["seed"]))
    if width is not None and dphi < RESOLUTION_WIDTHS * width:
        return f"delta phi {dphi:.2e} < {RESOLUTION_WIDTHS} bracket widths ({width:.1e})"
    n = run.get("N")
    if n is not None and dphi * n**2 < FINITE_SIZE_DPHI_N2:
        return f"delta phi N^2 = {dphi * n**2:.2g} < {FINITE_SIZE_DPHI_N2:g}"
    return None


def delta_phi(run, crit) -> float:
    """phi - phi_c of a run: against its own packing's phi_c when the critical point was
    found per packing (scans), else against the size ratio's phi_c.

    ``crit``: the record of :func:`critical_point`, or phi_c of the size ratio as a number.
    """
    if not isinstance(crit, dict):
        return run["phi"] - float(crit)
    per_seed = crit.get("phi_c_packing")
    if per_seed is not None:
        return run["phi"] - per_seed[str(run["seed"])]
    return run["phi"] - crit["fit"]["values"]["phi_c"]


def _phi_c_of_brackets(closed) -> tuple[float, float, int]:
    """phi_c as the mean of the seeds' bracket midpoints; its error, the seed-to-seed scatter
    (standard error of the mean) with the bracket widths (uniform within each); the number of
    seeds."""
    mids = np.array([(lo + hi) / 2 for lo, hi in closed])
    halves = np.array([(hi - lo) / 2 for lo, hi in closed])
    n = len(mids)
    scatter = np.var(mids, ddof=1) / n if n > 1 else 0.0
    phi_c = float(mids.mean())
    # the seeds share one phi grid, so the bracket widths do not average out
    phi_c_err = float(np.sqrt(scatter + np.mean(halves**2) / 3))
    return phi_c, phi_c_err, n


def _delta_phi_reference(out: dict, runs, brackets: dict, closed) -> bool:
    """Record in ``out`` what delta phi is taken from: per packing (every run from a scan and
    every bracket closed: phi_c_packing, the bracket midpoint, and the bracket widths) or per
    size ratio; and whether every run is certified.  Return whether per packing."""
    per_packing = all(r.get("scan") for r in runs) and len(closed) == len(brackets)
    if per_packing:
        out["phi_c_packing"] = {seed: (lo + hi) / 2 for seed, (lo, hi) in brackets.items()}
        out["bracket_widths"] = {seed: hi - lo for seed, (lo, hi) in brackets.items()}
    out["delta_phi_reference"] = "per packing" if per_packing else "per size ratio"
    out["certified"] = all(r.get("packing_bracket") for r in runs)
    return per_packing


def _fixed_phi_c_entry(law, spread, phi_c, phi_c_err, n, per_packing) -> dict:
    """The record's ``fit``: phi_c, B_delta and mu of the power law at fixed phi_c, their
    errors (that of mu with phi_c drawn inside each bracket) and how it was made."""
    return {
        "values": {"phi_c": phi_c, "B": law.values["A"], "mu": law.values["exponent"]},
        "errors": {
            "phi_c": phi_c_err,
            "B": law.errors["A"],
            "mu": float(math.hypot(law.errors["exponent"], spread)),
            "mu_fit": law.errors["exponent"],
            "mu_phi_c": spread,
        },
        "n_points": law.n_points,
        "rms_residual": law.rms_residual,
        "method": f"bracket midpoints of {n} seed(s); power law at fixed phi_c"
        + ("; delta phi per packing" if per_packing else "")
        + f"; points within {RESOLUTION_WIDTHS} bracket widths of phi_c "
        f"or with delta phi N^2 < {FINITE_SIZE_DPHI_N2:g} left out; "
        f"the error of mu includes phi_c drawn inside each bracket "
        f"({PHI_C_DRAWS} draws, seed {PHI_C_DRAWS_SEED})",
    }


def _bracketed_fit(out: dict, runs, jam, brackets: dict, closed) -> None:
    """The paper's phi_c from the seeds' brackets and <delta> = B_delta (phi - phi_c)^mu fitted
    at it over the resolved jammed runs above it, into ``out`` (the points left out with why)."""
    phi_c, phi_c_err, n = _phi_c_of_brackets(closed)
    per_packing = _delta_phi_reference(out, runs, brackets, closed)
    ref = {
        "phi_c_packing": out.get("phi_c_packing"),
        "fit": {"values": {"phi_c": phi_c}},
        "bracket_widths": out.get("bracket_widths", {}),
    }
    above = [r for r in jam if delta_phi(r, ref) > 0]
    used = [r for r in above if resolved(r, ref) is None]
    out["left_out"] = [
        {"phi": r["phi"], "seed": r["seed"], "why": resolved(r, ref)} for r in above if resolved(r, ref) is not None
    ]
    law = fit_power_law([delta_phi(r, ref) for r in used], [r["mean_overlap"] for r in used])
    spread = _mu_spread_from_brackets(used, brackets if per_packing else None, phi_c, phi_c_err)
    out["fit"] = _fixed_phi_c_entry(law, spread, phi_c, phi_c_err, n, per_packing)


def _configuration_fit(jam, out: dict) -> dict | None:
    """A cross-check: delta phi against each configuration's own jamming point (decompression,
    O'Hern et al. 2003), where measured for three runs or more (None otherwise), with the
    offsets phi_J - phi_c."""
    own = [r for r in jam if r.get("phi_J_configuration") is not None and r["phi"] - r["phi_J_configuration"] > 0]
    if len(own) >= 3:
        dphi = [r["phi"] - r["phi_J_configuration"] for r in own]
        law = fit_power_law(dphi, [r["mean_overlap"] for r in own])
        return law.as_dict() | {
            "delta_phi_range": [min(dphi), max(dphi)],
            "method": "<delta> = B (phi - phi_J)^mu, phi_J of each run's own final configuration "
            "by quasi-static decompression (workflow.decide), where every trial of "
            "the decompression was decided",
            "offsets": [
                r["phi_J_configuration"]
                - (out.get("phi_c_packing") or {}).get(
                    str(r["seed"]), out.get("fit", {}).get("values", {}).get("phi_c", math.nan)
                )
                for r in own
            ],
        }
    return None


def _z_entries(runs, dim: int, z_c: float) -> dict:
    """The dimension, z_c = 2d and the phi where the seed-mean z (0 below jamming) reaches z_c."""
    phis = sorted({r["phi"] for r in runs})
    zbar = [np.mean([r["z"] if is_jammed(r) else 0.0 for r in runs if r["phi"] == p]) for p in phis]
    # phi where z reaches z_c = 2d (the key keeps its 2D name, z_c = 4, in every dimension)
    return {"dim": dim, "z_c": z_c, "phi_c_z4": _z_crossing(phis, zbar, z_c)}


def critical_point(runs) -> dict:
    """phi_c, B_delta, mu of one size ratio, with the cross-checks (see module docs).

    phi_c follows the paper's definition, the area fraction where <delta> starts to grow from
    zero and z jumps to z_c: per seed the middle of the bracket (densest unjammed, loosest
    jammed), averaged over seeds; its error combines the seed-to-seed scatter (standard error
    of the mean) and the bracket width (uniform within the bracket, not reduced by averaging,
    since the seeds share one phi grid).  B_delta and mu then come from a power-law fit of
    <delta> against phi - phi_c (their errors do not include the error of phi_c).  A fit with
    phi_c free is kept as a cross-check (and used when no seed brackets phi_c).

    When every run comes from a scan (a bisection per packing, :mod:`workflow.scan`) and
    every seed's bracket is closed, delta phi is taken per packing: phi - phi_c(seed), with
    phi_c(seed) the bracket midpoint (``phi_c_packing``), as for finite packings each jamming
    point is its own (O'Hern et al. 2003); phi_c of the size ratio is still the seed mean.
    """
    dim = runs_dimension(runs)
    z_c = isostatic_z(dim)
    jam = [r for r in runs if is_jammed(r)]
    out = {"n_runs": len(runs), "n_jammed": len(jam)}
    free = fit_critical([r["phi"] for r in jam], [r["mean_overlap"] for r in jam])
    out["free_fit"] = free.as_dict()
    brackets = phi_c_brackets(runs)
    out["brackets"] = brackets
    closed = [(lo, hi) for lo, hi in brackets.values() if lo is not None and hi is not None]
    if closed:
        _bracketed_fit(out, runs, jam, brackets, closed)
    else:
        out["fit"] = free.as_dict() | {"method": "phi_c free (no seed brackets phi_c)"}
    configuration = _configuration_fit(jam, out)
    if configuration is not None:
        out["configuration_fit"] = configuration
    out.update(_z_entries(runs, dim, z_c))
    return out


def _mu_spread_from_brackets(used, brackets, phi_c, phi_c_err) -> float:
    """The standard deviation of mu over draws of phi_c: uniform inside each packing's bracket
    (``brackets``), else normal about the size ratio's phi_c with its error."""
    if len(used) < 3:
        return 0.0
    rng = np.random.default_rng(PHI_C_DRAWS_SEED)
    y = np.array([r["mean_overlap"] for r in used])
    phis = np.array([r["phi"] for r in used])
    seeds = [str(r["seed"]) for r in used]
    mus = []
    for _ in range(PHI_C_DRAWS):
        if brackets:
            draw = {s: rng.uniform(*brackets[s]) for s in sorted(set(seeds))}  # in a fixed order
            x = phis - np.array([draw[s] for s in seeds])
        else:
            x = phis - rng.normal(phi_c, phi_c_err)
        ok = x > 0
        if ok.sum() >= 3:
            mus.append(np.polyfit(np.log(x[ok]), np.log(y[ok]), 1)[0])
    return float(np.std(mus)) if len(mus) > 1 else 0.0


def amplitudes(runs, crit, kn: float | None = None) -> dict:
    """Power-law fits against <delta> of p/k_n, Delta z = z - z_c, g_+ and delta_m (Eqs. 6-9).

    ``crit``: :func:`critical_point`'s record or phi_c; jammed runs above phi_c are used.
    z_c = 2d with d the runs' dimension (:func:`runs_dimension`).
    """
    jam = [r for r in runs if is_jammed(r) and delta_phi(r, crit) > 0 and resolved(r, crit) is None]
    delta = np.array([r["mean_overlap"] for r in jam])
    kn = kn if kn is not None else (jam[0]["kn"] if jam else 1.0)
    quantities = {
        "p_over_kn": np.array([r["pressure"] for r in jam]) / kn,
        "delta_z": np.array([r["z"] for r in jam]) - isostatic_z(runs_dimension(runs)),
        "g_plus": np.array([r["g_plus"] for r in jam]),
        "max_overlap": np.array([r["max_overlap"] for r in jam]),
    }
    out = {}
    for name, y in quantities.items():
        try:
            out[name] = fit_power_law(delta, y).as_dict()
        except ValueError as exc:
            out[name] = {"error": str(exc)}
    return out


def pooled_exponent(groups) -> Fit:
    """One exponent e shared by all groups, one amplitude per group: y = A_g x^e.

    ``groups``: {name: (x, y)}.  Least squares on log y = log A_g + e log x.
    """
    rows, targets, names = [], [], list(groups)
    for k, name in enumerate(names):
        x, y = (np.asarray(a, float) for a in groups[name])
        ok = np.isfinite(x) & np.isfinite(y) & (x > 0) & (y > 0)
        for lx, ly in zip(np.log(x[ok]), np.log(y[ok])):
            row = np.zeros(len(names) + 1)
            row[k], row[-1] = 1.0, lx
            rows.append(row)
            targets.append(ly)
    a, b = np.array(rows).reshape(len(rows), len(names) + 1), np.array(targets)
    if len(b) <= a.shape[1]:
        raise ValueError(f"pooled fit needs more than {a.shape[1]} points, got {len(b)}")
    coef, *_ = np.linalg.lstsq(a, b, rcond=None)
    resid = b - a @ coef
    dof = len(b) - a.shape[1]
    cov = np.linalg.inv(a.T @ a) * (resid @ resid) / dof
    err = np.sqrt(np.diag(cov))
    values = {"exponent": float(coef[-1])} | {f"A[{n}]": float(np.exp(coef[k])) for k, n in enumerate(names)}
    errors = {"exponent": float(err[-1])} | {f"A[{n}]": float(np.exp(coef[k]) * err[k]) for k, n in enumerate(names)}
    return Fit(values, errors, len(b), float(np.sqrt(np.mean(resid**2))))


def relaxation_fits(runs, crit) -> list[dict]:
    """Stretched-exponential and tail fits of chi(t) for every jammed run.

    ``crit``: :func:`critical_point`'s record or phi_c (for delta phi, ``dphi``).
    """
    out = []
    for r in runs:
        if not is_jammed(r):
            continue
        rec = {
            "phi": r["phi"],
            "seed": r["seed"],
            "dphi": delta_phi(r, crit),
            "mean_overlap": r["mean_overlap"],
            "stop_reason": r["stop_reason"],
        }
        out.append(rec | chi_fits(r["time"], r["chi"]))
    return out
