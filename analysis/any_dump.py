"""The analysis of any LAMMPS text dump of disks or spheres: contact statistics, rattlers, z,
overlaps, pressure, g(xi) and g_+, psi_6 (2D) and a packing picture, as for a run of the
workflow, written as the same result record.

    python -m analysis DUMP [--frame -1] [--dim 2|3] [--kn 4e5] [--etan 1] [--gbin 1e-3] [--out DIR]
    make analyse DUMP=path/to/dump.lammpstrj [FRAME=-1] [DIM=2] [KN=...] [ETAN=...]

The dump needs ``id``, positions (``x y z``, ``xu yu zu`` or ``xs ys zs``) and ``radius`` (or
``diameter``); ``type``, ``mass``, ``vx vy vz`` and ``fx fy fz`` are used when present
(analysis.dumps).  Its numbers are read from the text in double precision (MDAnalysis would
keep single precision): what limits the overlaps is then how many digits the dump was written
with, and the record says so (``precision``), with a warning when the positions' last digit
is not well below the mean overlap.  k_n and eta_n (the contact law of the analysis: forces,
pressure, energies) default to the workflow's (workflow.params).  Writes DIR/result.json,
DIR/g_xi.csv and, in 2D, DIR/packing.png (DIR: the dump's name beside it, ``.analysis``).
"""
from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

from workflow.params import PARAMS
from workflow.provenance import provenance
from workflow.sizes import relative_std
from workflow.files import temporary
from workflow.space import write_result

from .contacts import ContactStatistics
from .dumps import DumpError, frame_data, open_dump
from .order import order_statistics
from .pictures import contact_number_counts, packing_figure
from .rdf import DEFAULT_BIN_WIDTH, ScaledRDF

__all__ = ["analyse_dump", "precision_note", "RESOLVED_FRACTION", "main"]

#: The positions' last written digit must be below this fraction of the mean overlap for the
#: overlaps (and with them z, the rattlers and the pressure) to count as resolved.
RESOLVED_FRACTION = 0.01


def precision_note(resolution: float | None, mean_overlap: float) -> dict:
    """How well the dump's digits resolve its overlaps: ``resolution`` [l_u] (None: the
    workflow's double-precision columns), the mean overlap <delta> [l_u], their ratio, and a
    warning (None if resolved)."""
    if resolution is None or not mean_overlap > 0:  # double precision, or no contact network
        return {"resolution": resolution, "mean_overlap": mean_overlap,
                "digits_per_overlap": None, "warning": None}
    ratio = mean_overlap / resolution if resolution > 0 else math.inf
    warning = None
    if not ratio * RESOLVED_FRACTION >= 1:
        warning = (f"positions are written to {resolution:.1g} l_u (the dump's text) and the "
                   f"mean overlap is {mean_overlap:.3g} l_u, {ratio:.3g} times that: "
                   f"overlaps, z, the rattlers and the pressure are resolved only where an "
                   f"overlap is well above {resolution:.1g} l_u.  Near jamming (overlaps of "
                   f"1e-5 of a diameter) write the dump with 'dump_modify ID format float "
                   f"%.17g'; LAMMPS' default %g keeps 6 significant digits.")
    return {"resolution": resolution, "mean_overlap": mean_overlap,
            "digits_per_overlap": ratio, "warning": warning}


#: The frame analysed unless one is named: the last (of a growth or a relaxation, the packing).
DEFAULT_FRAME = -1


def _out_dir(dump: Path) -> Path:
    return dump.with_name(dump.name + ".analysis")


def analyse_dump(dump, frame: int = DEFAULT_FRAME, dim: int | None = None, kn: float | None = None,
                 etan: float | None = None, bin_width: float = DEFAULT_BIN_WIDTH,
                 out=None) -> dict:
    """Analyse frame ``frame`` of ``dump``; write and return its result record (see the
    module docs)."""
    dump = Path(dump)
    kn = PARAMS["kn"].default if kn is None else float(kn)
    etan = PARAMS["etan"].default if etan is None else float(etan)
    universe = open_dump(dump, dim=dim)
    n_frames = universe.trajectory.n_frames
    if not -n_frames <= frame < n_frames:
        raise DumpError(f"{dump}: FRAME = {frame} outside the allowed range "
                        f"[{-n_frames}, {n_frames - 1}] of its {n_frames} frame(s)")
    k = frame % n_frames
    stats = ContactStatistics(universe, kn, etan).run(start=k, stop=k + 1)
    static = {key: float(v[-1]) for key, v in stats.results.items()}
    rdf = ScaledRDF(universe, bin_width=bin_width).run(start=k, stop=k + 1)
    one = frame_data(universe.trajectory[k], dump, types=universe.atoms.types,
                     trajectory=universe.trajectory, dim=dim)
    diameter = 2.0 * one.radius
    networked = static["n_backbone"] > 0
    precision = precision_note(one.resolution, static["mean_overlap"])
    params = {"source": str(dump), "frame": k, "step": one.step, "N": one.n, "dim": one.dim,
              "phi": one.phi, "rho": float(diameter.max() / diameter.min()), "seed": None,
              "kn": kn, "etan": etan}
    counts_all, counts_backbone = contact_number_counts(one)
    record = {
        "params": params,
        "stop_reason": "none: a dump from outside the workflow",
        "static": static,
        "g_plus": rdf.results.g_plus if networked else float("nan"),
        "xi_plus": rdf.results.xi_plus if networked else float("nan"),
        "g_bin_width": bin_width,
        "g_plus_resolved": rdf.results.g_plus_resolved if networked else float("nan"),
        "g_bin_width_resolved": rdf.results.bin_width_resolved,
        "g_plus_smoothed": rdf.results.g_plus_smoothed if networked else float("nan"),
        "sizes": {"dim": one.dim, "R": relative_std(diameter),
                  "mean_diameter": float(diameter.mean()),
                  "min_diameter": float(diameter.min()), "max_diameter": float(diameter.max())},
        "order": order_statistics(one.pos, one.box) if one.dim == 2 else None,
        "contact_numbers": {"all": counts_all, "non_rattlers": counts_backbone,
                            "note": "disks with 0, 1, ..., 12 (or more) contacts"},
        "precision": precision,
        "assumed": list(one.assumed),
        "provenance": provenance(),
    }
    out = Path(out) if out else _out_dir(dump)
    out.mkdir(parents=True, exist_ok=True)
    if one.dim == 2:
        packing_figure(one, kn, etan, out / "packing.png",
                       title=f"{dump.name}, frame {k}: force chains (width ~ force), "
                             "rattlers orange")
    with temporary(out / "g_xi.csv") as tmp:
        np.savetxt(tmp, np.column_stack([rdf.results.xi, rdf.results.g]), delimiter=",",
                   header="xi,g", comments="", fmt="%.10g")
    return write_result(out, record)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m analysis",
                                     description=__doc__.splitlines()[0])
    parser.add_argument("dump", help="a LAMMPS text dump (id, positions, radius or diameter)")
    parser.add_argument("--frame", type=int, default=DEFAULT_FRAME,
                        help="frame index (default: the last)")
    parser.add_argument("--dim", type=int, default=None, help="2 or 3 (default: 2 if every z "
                        "is the same)")
    parser.add_argument("--kn", type=float, default=None,
                        help=f"k_n [m_u/t_u^2] (default {PARAMS['kn'].default:g})")
    parser.add_argument("--etan", type=float, default=None,
                        help=f"eta_n [m_u/t_u] (default {PARAMS['etan'].default:g})")
    parser.add_argument("--gbin", type=float, default=DEFAULT_BIN_WIDTH,
                        help="bin width of g(xi) (default %(default)g)")
    parser.add_argument("--out", default=None, help="output folder (default DUMP.analysis)")
    args = parser.parse_args(argv)
    errors = []
    if args.dim not in (None, 2, 3):
        errors.append(f"DIM = {args.dim} outside the allowed values 2, 3")
    if not 0 < args.gbin < 0.1:
        errors.append(f"GBIN = {args.gbin} outside the allowed range (0, 0.1)")
    for name, value in (("KN", args.kn), ("ETAN", args.etan)):
        if value is not None and not (math.isfinite(value) and value >= 0):
            errors.append(f"{name} = {value} outside the allowed range [0, inf)")
    if args.kn is not None and args.kn == 0:
        errors.append("KN = 0 outside the allowed range (0, inf): overlaps need a stiffness")
    if not Path(args.dump).is_file():
        errors.append(f"DUMP = {args.dump}: no such file")
    if errors:
        for e in errors:
            print(f"error: {e}", file=sys.stderr)
        return 2
    try:
        result = analyse_dump(args.dump, args.frame, args.dim, args.kn, args.etan, args.gbin,
                              args.out)
    except DumpError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    s, p = result["static"], result["precision"]
    out = Path(args.out) if args.out else _out_dir(Path(args.dump))
    print(f"[{args.dump}] frame {result['params']['frame']}: N = {result['params']['N']}, "
          f"dim {result['params']['dim']}, phi = {result['params']['phi']:.5f}, <delta> = "
          f"{s['mean_overlap']:.4e}, z = {s['z']:.3f}, p = {s['pressure']:.4e}, g+ = "
          f"{result['g_plus']:.3g}, rattlers {s['n_rattlers']:.0f} -> {out}/result.json")
    if result["assumed"]:
        print(f"note: no {' or '.join(result['assumed'])} column: the workflow's "
              + ", ".join({"mass": "masses sigma^d (unit diameter, unit mass)",
                           "velocity": "zero velocities (no dashpot forces, K = 0)"}[a]
                          for a in result["assumed"]), file=sys.stderr)
    if p["warning"]:
        print(f"warning: {p['warning']}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
