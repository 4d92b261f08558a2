"""Analyse one finished run folder into ``result.json`` (and ``g_xi.csv``, ``relaxation.csv``).

    python -m analysis.run.run_analysis RUN_DIR [--gbin 1e-3] [--verbose]

Reads ``run.json`` (parameters, how the relaxation ended), ``dump.final.lammpstrj`` (static
statistics after relaxation, rattlers excluded) and ``dump.relax.lammpstrj`` (K, U, chi over
the relaxation checkpoints).  Outputs are written to ``*.tmp`` and renamed when complete.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

from analysis.core.provenance import provenance
from analysis.core.sizes import dispersity, relative_std
from analysis.core.files import temporary
from analysis.core.record import read_run, write_result

from analysis.run.contacts import ContactStatistics
from analysis.core.dumps import DumpError, frame_data, open_dump
from analysis.run.order import order_statistics
from analysis.core.physics import particle_mass, restitution
from analysis.run.pictures import contact_number_counts, packing_figure
from analysis.run.rdf import DEFAULT_BIN_WIDTH, ScaledRDF
from analysis.run.relaxation import EnergyRelaxation
from analysis.run.verdict import decided_by, plateau_evidence, relaxation_verdict

__all__ = ["analyse_run", "chi_crossing_time", "main"]


def chi_crossing_time(time, chi, level=math.exp(-1)):
    """First time chi(t) falls below ``level``, log-linearly interpolated (nan if never)."""
    time, chi = np.asarray(time, float), np.asarray(chi, float)
    below = np.nonzero(chi < level)[0]
    if len(below) == 0 or below[0] == 0:
        return float("nan")
    k = below[0]
    t0, t1 = time[k - 1], time[k]
    c0, c1 = chi[k - 1], chi[k]
    if t0 <= 0 or c0 <= 0 or c1 <= 0:
        return float(t1)
    w = (math.log(level) - math.log(c0)) / (math.log(c1) - math.log(c0))
    return float(math.exp(math.log(t0) + w * (math.log(t1) - math.log(t0))))


def _restitution_by_pair(frame, kn, etan):
    """e_n (Eq. 3) for every pair of disk species present, from the frame's masses."""
    out = {}
    species = sorted(set(frame.types.tolist()))
    masses = {t: float(np.median(frame.mass[frame.types == t])) for t in species}
    names = {1: "L", 2: "S"}
    for a in species:
        for b in species:
            if b < a:
                continue
            key = names.get(a, str(a)) + names.get(b, str(b))
            out[key] = restitution(kn, etan, masses[a], masses[b])
    return out


def _write_csv(path, header, columns):
    with temporary(path) as tmp:
        np.savetxt(tmp, np.column_stack(columns), delimiter=",", header=",".join(header), comments="", fmt="%.10g")


def _failed_result(run_dir: Path, record: dict) -> dict:
    """The result record of a failed run: kept, so that reports list it instead of dropping it."""
    return write_result(
        run_dir,
        {
            "params": record["params"],
            "failed": True,
            "stop_reason": "failed",
            "reason": record["reason"],
            "provenance": provenance(),
        },
    )


def _final_packing(run_dir: Path, kn, etan, bin_width, verbose):
    """The relaxed packing (dump.final.lammpstrj): its statics (rattlers excluded), g(xi), the
    frame itself and psi_6 (2D; None in 3D)."""
    final = open_dump(run_dir / "dump.final.lammpstrj")
    stats = ContactStatistics(final, kn, etan).run(verbose=verbose)
    static = {k: float(v[-1]) for k, v in stats.results.items()}
    rdf = ScaledRDF(final, bin_width=bin_width).run(verbose=verbose)
    frame = frame_data(final.trajectory[-1], final.dump_path, types=final.atoms.types, trajectory=final.trajectory)
    # psi_6 in 2D, so that a crystallised packing is flagged (analysis/run/order.py)
    order = order_statistics(frame.pos, frame.box) if frame.dim == 2 else None
    return static, rdf, frame, order


def _relaxation_series(run_dir: Path, kn, dt, verbose):
    """K, U [m_u l_u^2/t_u^2] and chi over the relaxation's checkpoints (dump.relax.lammpstrj,
    from step 0), and the relative deviation of U from LAMMPS' own (relax.dat) where both have
    the step."""
    relax = open_dump(run_dir / "dump.relax.lammpstrj")
    rel = EnergyRelaxation(relax, kn, dt).run(verbose=verbose)
    if rel.results.step[0] != 0:
        raise DumpError(f"{relax.dump_path}: first frame is step {rel.results.step[0]}, not 0")
    lammps_series = np.loadtxt(run_dir / "relax.dat", ndmin=2, usecols=(0, 2, 3))
    same = np.isin(lammps_series[:, 0].astype(int), rel.results.step)
    u_lammps = lammps_series[same, 2]
    u_ours = rel.results.U[np.isin(rel.results.step, lammps_series[same, 0].astype(int))]
    with np.errstate(divide="ignore", invalid="ignore"):
        u_dev = np.abs(u_ours - u_lammps) / np.where(u_lammps > 0, u_lammps, 1.0)
    return rel, u_dev


def _quench(run_dir: Path):
    """The quench of a relaxation cut before the paper's criterion (minimised.json, written by
    workflow.decide): its physics, without its timing and provenance; None without one."""
    quench = run_dir / "minimised.json"
    minimised = json.loads(quench.read_text()) if quench.exists() else None
    if minimised is not None:  # the quench's physics (its timing and provenance stay beside)
        minimised = {k: v for k, v in minimised.items() if k not in ("wall_seconds", "provenance")}
    return minimised


def _g_entries(rdf, static, bin_width) -> dict:
    """The record's g(xi) entries: g_+ and xi_+, their resolved and smoothed variants and the
    bin widths [sigma]."""
    return {
        # no g_+ without a contact network (every disk a rattler: below jamming)
        "g_plus": rdf.results.g_plus if static["n_backbone"] > 0 else float("nan"),
        "xi_plus": rdf.results.xi_plus if static["n_backbone"] > 0 else float("nan"),
        "g_bin_width": bin_width,
        "g_plus_resolved": rdf.results.g_plus_resolved if static["n_backbone"] > 0 else float("nan"),
        "g_bin_width_resolved": rdf.results.bin_width_resolved,
        # the resolved histogram's peak after smoothing (analysis.run.rdf.smoothed_peak)
        "g_plus_smoothed": rdf.results.g_plus_smoothed if static["n_backbone"] > 0 else float("nan"),
    }


def _sizes_entry(params, frame) -> dict:
    """The size distribution as measured: R of Eq. (4), the R asked for and the mean and
    extreme diameters [l_u]."""
    diameter = 2.0 * frame.radius
    return {
        "dist": params.get("dist", "bidisperse"),
        "dim": frame.dim,
        "R": relative_std(diameter),
        "R_asked": dispersity(
            params.get("dist", "bidisperse"), params["rho"], params.get("R_poly", 0.0), params.get("x_large", 0.5)
        ),
        "units": params.get("unit_length", "auto"),
        "mean_diameter": float(diameter.mean()),
        "min_diameter": float(diameter.min()),
        "max_diameter": float(diameter.max()),
    }


def _checks_entry(frame, u_dev) -> dict:
    """The checks of the run against the workflow: the masses against sigma^d, m_L and sigma_L
    of the large disks, and the largest deviation of U from LAMMPS'."""
    # the workflow's masses: a particle of diameter sigma has mass sigma^2 (disc) or sigma^3
    diameter = 2.0 * frame.radius
    mass_ratio = frame.mass / particle_mass(diameter, frame.dim)
    return {
        # (the key keeps its 2D name: sphere masses in 3D)
        "mass_over_disc_mass_max_deviation": float(np.max(np.abs(mass_ratio - 1.0))),
        "m_L": float(np.median(frame.mass[frame.types == 1])),
        "sigma_L": float(2 * np.median(frame.radius[frame.types == 1])),
        "U_vs_lammps_max_relative_deviation": float(np.max(u_dev)) if len(u_dev) else None,
    }


def _relaxation_entry(rel) -> dict:
    """The relaxation curves: time [t_u], K and U [m_u l_u^2/t_u^2], chi, K on the network and
    on the rattlers, and the number of non-rattlers."""
    return {
        "time": rel.results.time.tolist(),
        "K": rel.results.K.tolist(),
        "U": rel.results.U.tolist(),
        "chi": rel.results.chi.tolist(),
        # where the kinetic energy sits: the backbone or the rattlers
        "K_network": rel.results.K_network.tolist(),
        "K_rattlers": rel.results.K_rattlers.tolist(),
        "n_backbone": rel.results.n_backbone.tolist(),
    }


def _contact_numbers_entry(frame) -> dict:
    """How many disks have 0, 1, ..., 12 (or more) contacts, of all and of the non-rattlers."""
    counts_all, counts_backbone = contact_number_counts(frame)
    return {
        "all": counts_all,
        "non_rattlers": counts_backbone,
        "note": "disks with 0, 1, ..., 12 (or more) contacts",
    }


def _write_picture_and_tables(run_dir: Path, params, frame, kn, etan, rdf, rel) -> None:
    """packing.png (2D: force chains, rattlers), g_xi.csv and relaxation.csv beside the run."""
    if frame.dim == 2:
        packing_figure(
            frame,
            kn,
            etan,
            run_dir / "packing.png",
            title=f"rho = {params['rho']}, phi = {params['phi']}, seed {params['seed']}: "
            "force chains (width ~ force), rattlers orange",
        )
    _write_csv(run_dir / "g_xi.csv", ["xi", "g"], [rdf.results.xi, rdf.results.g])
    _write_csv(
        run_dir / "relaxation.csv",
        ["time", "K", "U", "chi"],
        [rel.results.time, rel.results.K, rel.results.U, rel.results.chi],
    )


def analyse_run(run_dir, bin_width=DEFAULT_BIN_WIDTH, verbose=False) -> dict:
    """Analyse ``run_dir``; write and return its result record."""
    run_dir = Path(run_dir)
    record = read_run(run_dir)
    params, status = record["params"], record["status"]
    if record.get("failed"):  # kept, so that reports list it instead of dropping it
        return _failed_result(run_dir, record)
    kn, etan = params["kn"], params["etan"]
    static, rdf, frame, order = _final_packing(run_dir, kn, etan, bin_width, verbose)
    rel, u_dev = _relaxation_series(run_dir, kn, status["dt"], verbose)
    evidence = plateau_evidence(rel.results.time, rel.results.U, rel.results.K, rel.results.n_backbone)
    # a relaxation cut before the paper's criterion: the quench of its final state
    # (workflow.decide), the evidence that decides it
    minimised = _quench(run_dir)
    verdict = relaxation_verdict(
        status["stop_reason"], static["n_backbone"], static["mean_overlap"], evidence, minimised
    )
    result = {
        "params": params,
        "stop_reason": status["stop_reason"],
        # jammed, unjammed or undecided, on the evidence (analysis.run.relaxation)
        "verdict": verdict,
        "decided_by": decided_by(status["stop_reason"], evidence, minimised, verdict),
        "evidence": evidence,
        "minimised": minimised,
        "t_relax": status["t_end"],
        "tau_e": chi_crossing_time(rel.results.time, rel.results.chi),
        "static": static,
        **_g_entries(rdf, static, bin_width),
        "restitution": _restitution_by_pair(frame, kn, etan),
        "sizes": _sizes_entry(params, frame),
        "order": order,
        "checks": _checks_entry(frame, u_dev),
        "relaxation": _relaxation_entry(rel),
        "wall_seconds_simulation": record["wall_seconds"],
        "atom_steps": record["atom_steps"],
        "provenance": provenance(),
    }
    result["contact_numbers"] = _contact_numbers_entry(frame)
    _write_picture_and_tables(run_dir, params, frame, kn, etan, rdf, rel)
    return write_result(run_dir, result)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run_dir")
    parser.add_argument(
        "--gbin", type=float, default=DEFAULT_BIN_WIDTH, help="bin width of g(xi) (default %(default)g)"
    )
    parser.add_argument("--verbose", action="store_true", help="progress bars over frames")
    args = parser.parse_args(argv)
    if not 0 < args.gbin < 0.1:
        print(f"error: GBIN = {args.gbin} outside the allowed range (0, 0.1)", file=sys.stderr)
        return 2
    try:
        result = analyse_run(args.run_dir, args.gbin, args.verbose)
    except (DumpError, FileNotFoundError, KeyError) as exc:
        print(f"error: cannot analyse {args.run_dir}: {exc}", file=sys.stderr)
        return 1
    if result.get("failed"):
        print(f"[{args.run_dir}] failed run: {result['reason']}")
        return 0
    s = result["static"]
    print(
        f"[{args.run_dir}] <delta>={s['mean_overlap']:.4e} z={s['z']:.3f} "
        f"p={s['pressure']:.4e} g+={result['g_plus']:.3g} stop={result['stop_reason']} "
        f"verdict={result['verdict']}"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
