"""The jamming point of one packing history, found by bisection (or P-section) over its
growth branches.

    python -m workflow.scan --growth GROWTH_DIR --runs RUNS_DIR --out SCAN.json \
        [--ways P] [--offsets 0 1 3 7 15] [--always PHI ...] [--np N] [--keep-going] name=value ...
    python -m workflow.scan ... --round R --task K     (one relaxation of one round: a cluster task)

One growth (one size ratio, one seed) wrote a restart at every area fraction of a grid
(``branches.dat``).  Relaxing a branch tells whether the packing of that history is jammed
at that phi (:func:`analysis.critical.is_jammed` of its analysed result, the same rule the
tables use).  The search over the grid finds the pair of neighbouring branches
(phi_u unjammed, phi_j jammed), so phi_c of this packing lies in (phi_u, phi_j]; then the
branches ``offsets`` grid steps above phi_j and the ``always`` ones are relaxed too, which
puts points at delta phi = phi - phi_c from half a grid step up.

The search goes in rounds (:func:`section_search`): each round relaxes ``ways`` branches that
split the bracket into ways + 1 parts, so a round's relaxations are independent of each other
and a cluster runs them side by side (ways = 1 is bisection).  The points relaxed depend only
on the grid, ``ways`` and the verdicts, never on the order they were relaxed in, so a scan
made round by round on a cluster (``--round R --task K``: round R <= :func:`max_rounds` is a
search round, round max_rounds + 1 the points above phi_c) relaxes the same branches as one
made here in one go.  Every relaxation is an ordinary run folder
(``RUNS_DIR/phi-<phi>/seed-<seed>``, :mod:`workflow.space`) made by :mod:`workflow.run` and
analysed by :mod:`analysis.run_analysis`, so a killed scan resumes: finished runs are kept,
an interrupted relaxation resumes from its last checkpoint.

SCAN.json (written last, via a temporary file) lists every run with its verdict, the bracket,
the rounds and the result files, for :mod:`analysis.reproduction`.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from . import run as runner
from . import space
from .params import ParameterError

__all__ = ["read_branches", "section_points", "section_search", "bisect_jamming",
           "max_rounds", "points_above", "replay", "run_scan", "run_task", "main"]


def read_branches(growth_dir) -> list[str]:
    """The area fractions (as written in the restart names) of a growth's branches, ascending."""
    rows = [line.split() for line in (Path(growth_dir) / "branches.dat").read_text().splitlines()
            if line.strip() and not line.startswith("#")]
    phis = [row[2] for row in rows]
    if [float(p) for p in phis] != sorted(float(p) for p in phis):
        raise ValueError(f"{growth_dir}/branches.dat: branches not ascending in phi")
    return phis


def section_points(lo: int, hi: int, ways: int) -> list[int]:
    """The branches one round probes inside the bracket (lo, hi): ``ways`` indices that split
    it into ways + 1 parts of (nearly) equal length, or every index inside if fewer.
    ways = 1 gives the bisection midpoint (lo + hi) // 2."""
    gap = hi - lo
    return sorted({lo + k * gap // (ways + 1) for k in range(1, ways + 1)} - {lo, hi})


def section_search(n: int, verdicts, ways: int = 1):
    """P-section over branch indices 0..n-1, one round at a time.

    ``verdicts(indices) -> list[bool]`` gives the verdicts (jammed?) of one round's branches.
    Returns (u, j, rounds): u the highest index found unjammed below j, j the lowest index
    found jammed (None where the grid does not reach the jamming point on that side), and the
    indices of every round, in order.  The verdict need not be monotonic in phi (a finite
    packing may unjam again at a slightly higher phi): the new bracket is always the part
    between the lowest jammed probe and the probe (or old end) just below it, so the search
    returns one pair of neighbouring branches with opposite verdicts.
    """
    if ways < 1:
        raise ValueError(f"ways = {ways}: a round probes at least one branch")
    lo, hi, rounds = -1, n, []      # lo: known unjammed (or below the grid), hi: jammed (or above)
    while hi - lo > 1:
        probes = section_points(lo, hi, ways)
        rounds.append(probes)
        found = dict(zip(probes, verdicts(probes)))
        hi = min([k for k in probes if found[k]], default=hi)
        lo = max([k for k in probes if k < hi], default=lo)
    return (lo if lo >= 0 else None), (hi if hi < n else None), rounds


def bisect_jamming(n: int, jammed) -> tuple[int | None, int | None, list[int]]:
    """Bisection (section_search with one branch per round) with ``jammed(index) -> bool``;
    returns (u, j, the indices probed in order)."""
    u, j, rounds = section_search(n, lambda ks: [jammed(k) for k in ks], ways=1)
    return u, j, [k for probes in rounds for k in probes]


def max_rounds(n: int, ways: int) -> int:
    """Rounds a search over n branches takes at most (every bracket it can end in is the
    threshold of some monotonic verdict, so the worst of those is the worst of all)."""
    return max(len(section_search(n, lambda ks, t=t: [k >= t for k in ks], ways)[2])
               for t in range(n + 1))


def points_above(n: int, j: int | None, offsets, always) -> list[int]:
    """The branches relaxed after the search: ``offsets`` grid steps above j (inside the
    grid), then the indices ``always``; each once, in that order."""
    picked = [j + off for off in offsets if j is not None and j + off < n] + list(always)
    return list(dict.fromkeys(picked))


class _Pending(Exception):
    """A round whose verdicts are not all known yet (raised by replay's verdicts)."""

    def __init__(self, probes):
        super().__init__(probes)
        self.probes = probes


def replay(n: int, known: dict, ways: int):
    """The search as far as the known verdicts ({index: bool}) take it.

    Returns (done, pending, u, j): the rounds whose verdicts are all known, the indices of
    the first round that is not (None if the search ended: then u, j is its bracket).
    """
    done = []

    def verdicts(probes):
        if any(k not in known for k in probes):
            raise _Pending(probes)
        done.append(probes)
        return [known[k] for k in probes]

    try:
        u, j, _ = section_search(n, verdicts, ways)
    except _Pending as pending:
        return done, pending.probes, None, None
    return done, None, u, j


def _analysis_stamp(sources) -> float:
    """Newest modification time of the analysis code files (0 if none are given)."""
    return max((Path(p).stat().st_mtime for p in sources), default=0.0)


def _relax(phi: str, args, values: dict) -> Path:
    """Run (or reuse) and analyse the relaxation of branch ``phi``; return its result.json.

    A finished simulation is reused; its analysis is redone if older than the simulation or
    than the analysis code (as Make does for the runs of an ordinary campaign).
    """
    from analysis import run_analysis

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


def _is_jammed(result: Path) -> bool:
    """The verdict of an analysed relaxation (a failed run counts as unjammed)."""
    from analysis.critical import is_jammed, load_runs

    runs = load_runs([result])
    return bool(runs) and is_jammed(runs[0])


def _failed_growth(args, values: dict) -> dict | None:
    growth = space.read_run(args.growth)
    if not growth.get("failed"):
        return None
    # recorded (KEEP_GOING): the scan of a failed growth has no runs
    return {"rho": float(values["rho"]), "seed": int(values["seed"]),
            "growth": str(args.growth), "grid": [], "probed": [], "rounds": [],
            "ways": args.ways, "bracket": [None, None], "runs": [],
            "failed": f"growth failed: {growth.get('reason', '')}"}


def _always_indices(args, phis) -> list[int]:
    index = {p: k for k, p in enumerate(phis)}
    for phi in args.always:
        if phi not in index:
            raise ValueError(f"--always {phi}: no such branch in {args.growth}/branches.dat "
                             f"(branches {phis[0]} ... {phis[-1]})")
    return [index[phi] for phi in args.always]


def run_scan(args, values: dict) -> dict:
    """The search, then the points above phi_c; returns the SCAN.json record."""
    failed = _failed_growth(args, values)
    if failed:
        return failed
    phis = read_branches(args.growth)
    always = _always_indices(args, phis)
    results: dict[int, Path] = {}
    verdict: dict[int, bool] = {}

    def jammed(k: int) -> bool:
        if k not in verdict:
            results[k] = _relax(phis[k], args, values)
            verdict[k] = _is_jammed(results[k])
            print(f"[scan {args.growth}] phi = {phis[k]}: "
                  f"{'jammed' if verdict[k] else 'not jammed'}", flush=True)
        return verdict[k]

    u, j, rounds = section_search(len(phis), lambda ks: [jammed(k) for k in ks], args.ways)
    for k in points_above(len(phis), j, args.offsets, always):
        jammed(k)
    return {
        "rho": float(values["rho"]), "seed": int(values["seed"]), "growth": str(args.growth),
        "grid": phis, "ways": args.ways,
        "rounds": [[phis[k] for k in probes] for probes in rounds],
        "probed": [phis[k] for probes in rounds for k in probes],
        "bracket": [phis[u] if u is not None else None, phis[j] if j is not None else None],
        "runs": [{"phi": phis[k], "jammed": verdict[k], "result": str(results[k])}
                 for k in sorted(verdict)],
    }


def run_task(args, values: dict) -> tuple[str, bool] | None:
    """Relax the branch of task ``args.task`` of round ``args.round`` (a cluster job's share of
    a scan); returns (its phi, whether it was relaxed now rather than reused), or None when
    that task has nothing to do (the search ended in fewer rounds, or the round has fewer
    branches).

    The rounds before it must be finished (a cluster job depends on its previous round).
    """
    if _failed_growth(args, values):
        return None
    phis = read_branches(args.growth)
    n, last = len(phis), max_rounds(len(phis), args.ways) + 1
    if not 1 <= args.round <= last:
        raise ValueError(f"--round {args.round}: a scan of {n} branches in {args.ways} way(s) "
                         f"has rounds 1 ... {last - 1} and {last} (the points above phi_c)")
    known = {}
    for k, phi in enumerate(phis):
        result = space.run_dir_below(args.runs, phi, values["seed"]) / "result.json"
        if result.exists():
            known[k] = _is_jammed(result)
    done, pending, _, j = replay(n, known, args.ways)
    if args.round < last:
        if pending is None or args.round <= len(done):
            return None
        if args.round > len(done) + 1:
            raise RuntimeError(f"round {args.round} started before round {len(done) + 1} "
                               f"of the scan of {args.growth} had finished")
        todo = pending
    else:
        if pending is not None:
            raise RuntimeError(f"round {last} (the points above phi_c) started before the "
                               f"search of {args.growth} had ended")
        todo = points_above(n, j, args.offsets, _always_indices(args, phis))
    if args.task >= len(todo):
        return None
    phi = phis[todo[args.task]]
    made = not (space.run_dir_below(args.runs, phi, values["seed"]) / "run.json").exists()
    _relax(phi, args, values)  # a finished run is reused (analysed again if stale)
    return phi, made


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--growth", required=True, help="growth run folder (with branches.dat)")
    parser.add_argument("--runs", required=True, help="folder of the relaxation run folders")
    parser.add_argument("--out", required=True, help="SCAN.json to write")
    parser.add_argument("--ways", type=int, default=1,
                        help="branches relaxed per round of the search (1: bisection)")
    parser.add_argument("--offsets", default="1 3 7 15",
                        help="grid steps above the loosest jammed branch to relax as well "
                             "(one quoted list)")
    parser.add_argument("--always", default="", help="branches relaxed in any case (one quoted list)")
    parser.add_argument("--round", type=int, default=0,
                        help="only one relaxation: of this round (1 ...), with --task")
    parser.add_argument("--task", type=int, default=0, help="the branch of the round (0 ...)")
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
        if args.ways < 1 or args.task < 0 or args.round < 0:
            raise ParameterError([f"--ways {args.ways} --round {args.round} --task {args.task}: "
                                  "ways >= 1, round >= 0 (0: the whole scan), task >= 0"])
        args.offsets = [int(v) for v in args.offsets.split()]
        args.always = args.always.split()
        args.analysis_code = args.analysis_code.split()
        values = runner.parse_assignments(args.assignments)
        if "rho" not in values or "seed" not in values:
            raise ParameterError(["rho=... and seed=... are required"])
        if args.round:
            done = run_task(args, values)
            print(f"[scan {args.growth}] round {args.round} task {args.task}: "
                  + (f"phi = {done[0]} {'relaxed' if done[1] else 'reused'}" if done
                     else "nothing to do"), flush=True)
            return 0
        record = run_scan(args, values)
    except ParameterError as exc:
        return exc.print()
    except (OSError, ValueError, RuntimeError) as exc:
        print(f"error: scan of {args.growth}: {exc}", file=sys.stderr)
        return 1
    out = Path(args.out)
    space.write_scan(out, record)
    print(f"[scan {args.growth}] bracket {record['bracket']}, {len(record['runs'])} relaxations",
          flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
