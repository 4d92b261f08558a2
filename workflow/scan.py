"""The jamming point of one packing history, found by bisection over its growth branches.

    python -m workflow.scan --growth GROWTH_DIR --runs RUNS_DIR --out SCAN.json \
        [--offsets 0 1 3 7 15] [--always PHI ...] [--np N] [--keep-going] name=value ...

One growth (one size ratio, one seed) wrote a restart at every area fraction of a grid
(``branches.dat``).  Relaxing a branch tells whether the packing of that history is jammed
at that phi (:func:`analysis.critical.is_jammed` of its analysed result, the same rule the
tables use).  Bisection over the grid finds the pair of neighbouring branches
(phi_u unjammed, phi_j jammed), so phi_c of this packing lies in (phi_u, phi_j]; then the
branches ``offsets`` grid steps above phi_j and the ``always`` ones are relaxed too, which
puts points at delta phi = phi - phi_c from half a grid step up.  Every relaxation is an
ordinary run folder (``RUNS_DIR/phi-<phi>/seed-<seed>``, :mod:`workflow.space`) made by :mod:`workflow.run` and
analysed by :mod:`analysis.run_analysis`, so a killed scan resumes: finished runs are kept,
an interrupted relaxation resumes from its last checkpoint.

SCAN.json (written last, via a temporary file) lists every run with its verdict, the bracket
and the result files, for :mod:`analysis.reproduction`.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from analysis import run_analysis
from analysis.critical import is_jammed, load_runs

from . import run as runner
from . import space
from .params import ParameterError

__all__ = ["read_branches", "bisect_jamming", "run_scan", "main"]


def read_branches(growth_dir) -> list[str]:
    """The area fractions (as written in the restart names) of a growth's branches, ascending."""
    rows = [line.split() for line in (Path(growth_dir) / "branches.dat").read_text().splitlines()
            if line.strip() and not line.startswith("#")]
    phis = [row[2] for row in rows]
    if [float(p) for p in phis] != sorted(float(p) for p in phis):
        raise ValueError(f"{growth_dir}/branches.dat: branches not ascending in phi")
    return phis


def bisect_jamming(n: int, jammed) -> tuple[int | None, int | None, list[int]]:
    """Bisection over branch indices 0..n-1 with the verdict ``jammed(index) -> bool``.

    Returns (u, j, probed): u the highest index found unjammed below j, the lowest index
    found jammed (None where the grid does not reach the jamming point on that side),
    and the indices probed, in order.  The verdict need not be monotonic in phi (a finite
    packing may unjam again at a slightly higher phi); bisection then returns one bracket of
    neighbouring branches with opposite verdicts, which is what the scan reports.
    """
    lo, hi, probed = -1, n, []          # lo: known unjammed (or below the grid), hi: jammed
    while hi - lo > 1:
        mid = (lo + hi) // 2
        probed.append(mid)
        if jammed(mid):
            hi = mid
        else:
            lo = mid
    return (lo if lo >= 0 else None), (hi if hi < n else None), probed


def _analysis_stamp(sources) -> float:
    """Newest modification time of the analysis code files (0 if none are given)."""
    return max((Path(p).stat().st_mtime for p in sources), default=0.0)


def _relax(phi: str, args, values: dict) -> Path:
    """Run (or reuse) and analyse the relaxation of branch ``phi``; return its result.json.

    A finished simulation is reused; its analysis is redone if older than the simulation or
    than the analysis code (as Make does for the runs of an ordinary campaign).
    """
    out = space.run_dir_below(args.runs, phi, values["seed"])
    result = out / "result.json"
    run_json = out / "run.json"
    if not (run_json.exists() and result.exists()
            and result.stat().st_mtime >= max(run_json.stat().st_mtime,
                                               _analysis_stamp(args.analysis_code))):
        if not run_json.exists():
            restart = space.restart_file(Path(args.growth).resolve(), phi)
            argv = ["--out", str(out), "--np", str(args.np)] + (["--keep-going"] if args.keep_going else [])
            argv += [f"{k}={v}" for k, v in (values | {"phi": phi, "restart_in": restart}).items()]
            status = runner.main(argv)
            if status != 0:
                raise RuntimeError(f"relaxation of branch phi = {phi} failed (exit {status})")
        status = run_analysis.main([str(out), "--gbin", str(args.gbin)]
                                   + (["--verbose"] if args.verbose else []))
        if status != 0:
            raise RuntimeError(f"analysis of {out} failed (exit {status})")
    return result


def run_scan(args, values: dict) -> dict:
    """Bisection, then the points above phi_c; returns the SCAN.json record."""
    growth = json.loads((Path(args.growth) / "run.json").read_text())
    if growth.get("failed"):  # recorded (KEEP_GOING): the scan of a failed growth has no runs
        return {"rho": float(values["rho"]), "seed": int(values["seed"]),
                "growth": str(args.growth), "grid": [], "probed": [], "bracket": [None, None],
                "runs": [], "failed": f"growth failed: {growth.get('reason', '')}"}
    phis = read_branches(args.growth)
    index = {p: k for k, p in enumerate(phis)}
    results: dict[int, Path] = {}
    verdict: dict[int, bool] = {}

    def jammed(k: int) -> bool:
        if k not in verdict:
            results[k] = _relax(phis[k], args, values)
            runs = load_runs([results[k]])
            verdict[k] = bool(runs) and is_jammed(runs[0])  # a failed run counts as unjammed
            print(f"[scan {args.growth}] phi = {phis[k]}: "
                  f"{'jammed' if verdict[k] else 'not jammed'}", flush=True)
        return verdict[k]

    u, j, probed = bisect_jamming(len(phis), jammed)
    if j is not None:
        for off in args.offsets:
            if j + off < len(phis):
                jammed(j + off)
    for phi in args.always:
        if phi not in index:
            raise ValueError(f"--always {phi}: no such branch in {args.growth}/branches.dat "
                             f"(branches {phis[0]} ... {phis[-1]})")
        jammed(index[phi])
    return {
        "rho": float(values["rho"]), "seed": int(values["seed"]), "growth": str(args.growth),
        "grid": phis, "probed": [phis[k] for k in probed],
        "bracket": [phis[u] if u is not None else None, phis[j] if j is not None else None],
        "runs": [{"phi": phis[k], "jammed": verdict[k], "result": str(results[k])}
                 for k in sorted(verdict)],
    }


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--growth", required=True, help="growth run folder (with branches.dat)")
    parser.add_argument("--runs", required=True, help="folder of the relaxation run folders")
    parser.add_argument("--out", required=True, help="SCAN.json to write")
    parser.add_argument("--offsets", default="1 3 7 15",
                        help="grid steps above the loosest jammed branch to relax as well "
                             "(one quoted list)")
    parser.add_argument("--always", default="", help="branches relaxed in any case (one quoted list)")
    parser.add_argument("--gbin", type=float, default=1e-3, help="bin width of g(xi)")
    parser.add_argument("--np", type=int, default=1, help="MPI ranks per run")
    parser.add_argument("--verbose", action="store_true", help="progress bars of the analyses")
    parser.add_argument("--analysis-code", default="",
                        help="the per-run analysis code (one quoted list of files): results "
                             "older than any of them are analysed again")
    parser.add_argument("--keep-going", action="store_true",
                        help="a failed relaxation is recorded (counted as not jammed)")
    parser.add_argument("assignments", nargs="*", help="name=value simulation parameters")
    args = parser.parse_args(argv)
    try:
        args.offsets = [int(v) for v in args.offsets.split()]
        args.always = args.always.split()
        args.analysis_code = args.analysis_code.split()
        values = runner.parse_assignments(args.assignments)
        if "rho" not in values or "seed" not in values:
            raise ParameterError(["rho=... and seed=... are required"])
        record = run_scan(args, values)
    except ParameterError as exc:
        return exc.print()
    except (OSError, ValueError, RuntimeError) as exc:
        print(f"error: scan of {args.growth}: {exc}", file=sys.stderr)
        return 1
    out = Path(args.out)
    tmp = out.with_name(out.name + ".tmp")
    tmp.write_text(json.dumps(record, indent=1) + "\n")
    tmp.rename(out)
    print(f"[scan {args.growth}] bracket {record['bracket']}, {len(record['runs'])} relaxations",
          flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
