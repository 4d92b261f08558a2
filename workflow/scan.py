"""The jamming point of one packing history, found by bisection (or P-section) over its
growth branches.

    python -m workflow.scan --growth GROWTH_DIR --runs RUNS_DIR --out SCAN.json \
        [--ways P] [--offsets 0 1 3 7 15] [--always PHI ...] [--np N] [--keep-going] name=value ...
    python -m workflow.scan ... --round R --task K     (one relaxation of one round: a cluster task)

One growth (one size ratio, one seed) wrote a restart at every area fraction of a grid
(``branches.dat``).  Relaxing a branch tells whether the packing of that history is jammed
at that phi (:func:`analysis.campaign.critical.is_jammed` of its analysed result, the same rule the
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
(``RUNS_DIR/phi-<phi>/seed-<seed>``, :mod:`analysis.core.record`) made by :mod:`workflow.run` and
analysed by :mod:`analysis.run.run_analysis`, so a killed scan resumes: finished runs are kept,
an interrupted relaxation resumes from its last checkpoint.

SCAN.json (written last, via a temporary file) lists every run with its verdict, the bracket,
the rounds and the result files, for :mod:`analysis.campaign.reproduction`.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

from analysis.campaign.critical import decompression_certified
from analysis.run.verdict import KU_DECIDE

from workflow import decide, run as runner
from analysis.core import record as space
from analysis.core.params import ParameterError

__all__ = [
    "read_branches",
    "branch_steps",
    "section_points",
    "section_search",
    "bisect_jamming",
    "max_rounds",
    "refine_rounds",
    "scan_rounds",
    "refine",
    "phi_text",
    "statics_points",
    "non_monotonic",
    "nearest_branch_below",
    "regrow",
    "points_above",
    "replay",
    "run_scan",
    "run_task",
    "main",
]


def read_branches(growth_dir) -> list[str]:
    """The area fractions (as written in the restart names) of a growth's branches, ascending."""
    rows = [
        line.split()
        for line in (Path(growth_dir) / "branches.dat").read_text().splitlines()
        if line.strip() and not line.startswith("#")
    ]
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
    lo, hi, rounds = -1, n, []  # lo: known unjammed (or below the grid), hi: jammed (or above)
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
    return max(len(section_search(n, lambda ks, t=t: [k >= t for k in ks], ways)[2]) for t in range(n + 1))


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


def branch_steps(growth_dir) -> dict[str, int]:
    """{phi as written: the growth step its restart was written at} (``branches.dat``)."""
    rows = [
        line.split()
        for line in (Path(growth_dir) / "branches.dat").read_text().splitlines()
        if line.strip() and not line.startswith("#")
    ]
    return {row[2]: int(row[0]) for row in rows}


def phi_text(value: float, tol: float) -> str:
    """phi as a folder word: rounded to two digits below ``tol`` (trailing zeros dropped)."""
    decimals = max(4, int(math.ceil(-math.log10(tol))) + 2)
    return f"{value:.{decimals}f}".rstrip("0").rstrip(".")


def nearest_branch_below(phis: list[str], phi: str) -> str | None:
    """The grid's branch at or below ``phi`` nearest to it (None below the grid)."""
    below = [p for p in phis if float(p) <= float(phi)]
    return max(below, key=float) if below else None


def regrow(args, values: dict, phi_from: str, phi: str) -> tuple[Path, int]:
    """The packing's state at ``phi``: its growth grown on from the branch at ``phi_from``
    (a growth resumed from that restart: the growth's own trajectory), in a regrowth folder
    (:func:`analysis.core.record.regrowth_dir`).  Returns (its restart at phi, the growth steps it
    took); a finished regrowth is reused."""
    out = space.regrowth_dir(args.growth, phi)
    start = branch_steps(args.growth)[phi_from]
    if not (out / "run.json").exists():
        growth = space.read_run(args.growth)
        grown = {k: v for k, v in growth["params"].items() if k not in ("resume_grow", "resume_k", "restart_in")}
        grown["branch_phis"] = f"{phi_from} {phi}"
        runner.run_simulation(
            out, grown, ranks=args.np, quiet=True, grow_from=(space.restart_file(args.growth, phi_from), start)
        )
    end = branch_steps(out)[phi]
    return space.restart_file(out, phi), end - start


def _relax(phi: str, args, values: dict, restart: Path | None = None, probe: bool = False) -> Path:
    """Run (or reuse) and analyse the relaxation of the state at ``phi`` (the grid's branch,
    or ``restart``); return its result.json.  A probe (verdict only) ends near rest
    (KU_DECIDE) and lives in a probe folder; a statics point relaxes to the paper's criterion
    or TMAX.

    A finished simulation is reused; its quench is made again if it ran out of iterations
    below today's cap (workflow.decide.redecide); its analysis is redone if older than the
    simulation, its quench or the analysis code (as Make does for an ordinary campaign).
    """
    from analysis.run import run_analysis

    where = space.probe_dir_below if probe else space.run_dir_below
    out = where(args.runs, phi, values["seed"])
    result = out / "result.json"
    run_json = out / "run.json"
    if run_json.exists():  # a finished run whose quench ran out below today's cap: again
        decide.redecide(out)
    quench = out / decide.RECORD
    if not (
        run_json.exists()
        and result.exists()
        and result.stat().st_mtime
        >= max(
            run_json.stat().st_mtime,
            quench.stat().st_mtime if quench.exists() else 0.0,
            _analysis_stamp(args.analysis_code),
        )
    ):
        if not run_json.exists():
            restart = restart or space.restart_file(Path(args.growth).resolve(), phi)
            argv = ["--out", str(out), "--np", str(args.np)] + (["--keep-going"] if args.keep_going else [])
            extra = {"phi": phi, "restart_in": str(Path(restart).resolve())}
            if probe:
                extra["ku_decide"] = repr(KU_DECIDE)
            argv += [f"{k}={v}" for k, v in (values | extra).items()]
            status = runner.main(argv)
            if status != 0:
                raise RuntimeError(f"relaxation of phi = {phi} failed (exit {status})")
        status = run_analysis.main([str(out), "--gbin", str(args.gbin)] + (["--verbose"] if args.verbose else []))
        if status != 0:
            raise RuntimeError(f"analysis of {out} failed (exit {status})")
    return result


def _verdict(result: Path) -> str:
    """jammed, unjammed or undecided: the verdict of an analysed relaxation (a failed run
    counts as unjammed)."""
    from analysis.campaign.critical import load_runs, run_verdict

    runs = load_runs([result])
    return run_verdict(runs[0]) if runs else "unjammed"


def _is_jammed(result: Path) -> bool:
    """The verdict of an analysed relaxation as the search uses it: jammed or not (an
    undecided run is not jammed, and is listed): :func:`analysis.campaign.critical.is_jammed`, the
    rule of the tables."""
    from analysis.campaign.critical import is_jammed, load_runs

    runs = load_runs([result])
    return bool(runs) and is_jammed(runs[0])


def _failed_growth(args, values: dict) -> dict | None:
    growth = space.read_run(args.growth)
    if not growth.get("failed"):
        return None
    # recorded (KEEP_GOING): the scan of a failed growth has no runs
    return {
        "rho": float(values["rho"]),
        "seed": int(values["seed"]),
        "growth": str(args.growth),
        "grid": [],
        "probed": [],
        "rounds": [],
        "ways": args.ways,
        "bracket": [None, None],
        "runs": [],
        "probes": [],
        "failed": f"growth failed: {growth.get('reason', '')}",
    }


def _always_indices(args, phis) -> list[int]:
    index = {p: k for k, p in enumerate(phis)}
    for phi in args.always:
        if phi not in index:
            raise ValueError(
                f"--always {phi}: no such branch in {args.growth}/branches.dat (branches {phis[0]} ... {phis[-1]})"
            )
    return [index[phi] for phi in args.always]


def refine_rounds(step: float, tol: float) -> int:
    """Bisection steps that take one grid interval (``step`` wide) below ``tol``."""
    return max(0, int(math.ceil(math.log2(step / tol - 1e-9)))) if step > tol else 0


def refine(lo: str, hi: str, tol: float, jammed) -> tuple[str, str, list[str]]:
    """Bisection of (lo, hi] (lo unjammed, hi jammed; phi as text) until hi - lo <= tol,
    each trial phi rounded by :func:`phi_text`; ``jammed(phi) -> bool``.  Returns the
    bracket and the trials in order."""
    trials = []
    while float(hi) - float(lo) > tol:
        mid = phi_text(0.5 * (float(lo) + float(hi)), tol)
        if mid in (lo, hi):  # the rounding cannot split the bracket further
            break
        trials.append(mid)
        if jammed(mid):
            hi = mid
        else:
            lo = mid
    return lo, hi, trials


def statics_points(phis: list[str], bracket, dphis, tol: float) -> list[str]:
    """The area fractions of the statics points: phi_c + delta phi for each of ``dphis``
    (phi_c the bracket's middle), inside the growth's grid (at most its last branch)."""
    lo, hi = (float(v) for v in bracket)
    top = max(float(p) for p in phis)
    wanted = [phi_text(0.5 * (lo + hi) + d, tol) for d in dphis]
    return list(dict.fromkeys(p for p in wanted if float(hi) < float(p) <= top))


def non_monotonic(verdicts: dict[str, str], bracket) -> list[str]:
    """The area fractions above the certified bracket whose verdict is not jammed."""
    return sorted(
        (p for p, v in verdicts.items() if bracket[1] is not None and float(p) > float(bracket[1]) and v != "jammed"),
        key=float,
    )


class _Relaxations:
    """The relaxations of one scan: its probes (a relaxation to near rest, decided by the
    quench of its state) and its statics points (the paper's relaxation), by phi as written,
    each regrown from the nearest branch below when phi is no branch of the growth; and the
    growth steps the regrowths took."""

    def __init__(self, args, values: dict, phis: list):
        self.args, self.values, self.phis = args, values, phis
        self.probes: dict[str, dict] = {}
        self.runs: dict[str, dict] = {}
        self.regrown_steps = 0

    def _restart(self, phi: str):
        """A regrowth to ``phi`` from the nearest branch below (None: phi is a branch)."""
        restart = None
        if phi not in self.phis:
            restart, steps = regrow(self.args, self.values, nearest_branch_below(self.phis, phi), phi)
            self.regrown_steps += steps
        return restart

    def probe(self, phi: str) -> bool:
        """Whether the probe at ``phi`` (relaxed once, then reused) is jammed."""
        if phi not in self.probes:
            restart = self._restart(phi)
            result = _relax(phi, self.args, self.values, restart=restart, probe=True)
            verdict = _verdict(result)
            self.probes[phi] = {
                "phi": phi,
                "verdict": verdict,
                "jammed": _is_jammed(result),
                "regrown": restart is not None,
                "result": str(result),
            }
            print(f"[scan {self.args.growth}] probe phi = {phi}: {verdict}", flush=True)
        return self.probes[phi]["jammed"]

    def statics_point(self, phi: str, bracket: list) -> None:
        """The paper's relaxation at ``phi``; a jammed one's own jamming point when the bracket
        was refined."""
        args = self.args
        restart = self._restart(phi)
        result = _relax(phi, args, self.values, restart=restart)
        verdict = _verdict(result)
        self.runs[phi] = {
            "phi": phi,
            "verdict": verdict,
            "jammed": _is_jammed(result),
            "regrown": restart is not None,
            "result": str(result),
        }
        if self.runs[phi]["jammed"] and None not in bracket and args.phi_tol > 0:
            self.runs[phi]["phi_J_configuration"] = _configuration_jamming_point(
                Path(result).parent, float(bracket[0]) - 0.01, args.phi_tol
            )
        print(f"[scan {args.growth}] statics point phi = {phi}: {verdict}", flush=True)


def _decompression(args, probes: dict, bracket: list) -> dict | None:
    """An independent estimate: the loosest jammed probe's configuration decompressed to its
    own jamming point phi_J (O'Hern et al. 2003), with its bracket and certification; None
    without a refined bracket."""
    decompression = None
    if None not in bracket and bracket[1] in probes and args.phi_tol > 0:
        # an independent estimate: the loosest jammed configuration's own jamming point
        # (its decompressed.json reused when a resumed scan finds it, unless outdated)
        loosest = Path(probes[bracket[1]]["result"]).parent
        try:
            found = decide.decompressed(loosest, lo=float(bracket[1]) - 0.01, tol=args.phi_tol)
            decompression = {k: found[k] for k in ("phi_J", "bracket", "phi_run")} | {
                "certified": decompression_certified(found)
            }
        except (OSError, ValueError, RuntimeError) as exc:
            decompression = {"error": str(exc)}
    return decompression


def _scan_record(args, values, phis, rounds, trials, grid_bracket, bracket, decompression, done) -> dict:
    """The SCAN.json record: the grid, the rounds and trials probed, the brackets of phi_c
    (their width and PHI_TOL), the decider, the verdicts not monotonic in phi, the
    decompression, the undecided, the regrowths' atom-steps and every probe and run."""
    probes, runs, regrown_steps = done.probes, done.runs, done.regrown_steps
    every = {p: r["verdict"] for p, r in probes.items()} | {p: r["verdict"] for p, r in runs.items()}
    width = (float(bracket[1]) - float(bracket[0])) if None not in bracket else None
    return {
        "rho": float(values["rho"]),
        "seed": int(values["seed"]),
        "growth": str(args.growth),
        "grid": phis,
        "ways": args.ways,
        "rounds": [[phis[k] for k in probes_k] for probes_k in rounds],
        "probed": [phis[k] for probes_k in rounds for k in probes_k] + trials,
        "refined": trials,
        "grid_bracket": grid_bracket,
        # the jamming point of this packing: phi_c in (bracket[0], bracket[1]]
        "bracket": bracket,
        "bracket_width": width,
        "phi_tol": args.phi_tol,
        "bracket_definition": "the lowest jammed probe and the highest probe below it, "
        "unjammed (the grid search, then bisection by regrowth)",
        "decider": {
            "probes": f"relaxation to K/U < {KU_DECIDE:g} at t >= T_FLUID, then the "
            "quench of its state (workflow.decide), or U = 0, or a fluid",
            "statics points": "the paper's relaxation; a cut decided by the quench",
        },
        "non_monotonic": non_monotonic(every, bracket),
        # the loosest jammed probe's configuration decompressed to its own jamming point
        # (O'Hern et al. 2003): phi_J, its bracket, the probe's phi
        "decompression": decompression,
        "undecided": sorted((p for p, v in every.items() if v == "undecided"), key=float),
        "regrowth_atom_steps": regrown_steps * _growth_n(args) if regrown_steps else 0,
        "probes": [probes[p] for p in sorted(probes, key=float)],
        "runs": [runs[p] for p in sorted(runs, key=float)],
    }


def run_scan(args, values: dict) -> dict:
    """The search over the grid, its refinement below the grid to PHI_TOL and the statics
    points; returns the SCAN.json record.

    1. The grid search (:func:`section_search`) over the growth's branches, each a probe: a
       relaxation that ends near rest (K/U < KU_DECIDE) and is decided by the quench of its
       state (workflow.decide), or ends unjammed (U = 0, a fluid).
    2. The refinement: bisection of the grid's bracket (phi_u, phi_j] down to PHI_TOL, each
       trial phi regrown from the nearest branch below (:func:`regrow`) and probed.
    3. The statics points: the paper's relaxation (to K/U < 1e-6 or TMAX, a cut decided by
       the quench) at phi_c + each of ``dphis``, regrown from the nearest branch below, then
       ``offsets`` grid steps above phi_j and the branches ``always``.
    Verdicts along the growth that are not monotonic in phi are listed (``non_monotonic``):
    phi_c is bracketed by the lowest jammed probe and the highest unjammed one below it.
    """
    failed = _failed_growth(args, values)
    if failed:
        return failed
    phis = read_branches(args.growth)
    always = _always_indices(args, phis)
    done = _Relaxations(args, values, phis)
    u, j, rounds = section_search(len(phis), lambda ks: [done.probe(phis[k]) for k in ks], args.ways)
    grid_bracket = [phis[u] if u is not None else None, phis[j] if j is not None else None]
    bracket, trials = list(grid_bracket), []
    if u is not None and j is not None and args.phi_tol > 0:
        lo, hi, trials = refine(phis[u], phis[j], args.phi_tol, done.probe)
        bracket = [lo, hi]
    decompression = _decompression(args, done.probes, bracket)
    points = []
    if None not in bracket:
        points = statics_points(phis, bracket, args.dphis, args.phi_tol or float(args.step))
    points += [phis[k] for k in points_above(len(phis), j, args.offsets, always)]
    for phi in dict.fromkeys(points):
        done.statics_point(phi, bracket)
    return _scan_record(args, values, phis, rounds, trials, grid_bracket, bracket, decompression, done)


def _configuration_jamming_point(run_dir: Path, lo: float, tol: float) -> float | None:
    """The jamming point of the configuration a statics point ended in, by decompression
    (RUN_DIR/decompressed.json, reused when there unless outdated: workflow.decide.decompressed);
    None where it cannot be found."""
    try:
        found = decide.decompressed(run_dir, lo=lo, tol=tol)
    except (OSError, ValueError, RuntimeError) as exc:
        print(f"[scan] decompression of {run_dir}: {exc}", flush=True)
        return None
    return float(found["phi_J"])


def _growth_n(args) -> int:
    return int(space.read_run(args.growth)["params"]["N"])


def scan_rounds(n: int, ways: int, step: float, tol: float) -> tuple[int, int]:
    """(rounds of the grid search at most, rounds of the refinement): a cluster's scan runs
    them in this order, then one round of the statics points."""
    return max_rounds(n, ways), refine_rounds(step, tol) if tol > 0 else 0


def _check_round(args, n: int, grid_rounds: int, fine_rounds: int) -> None:
    """Refuse a --round outside the scan's rounds: 1 ... G the grid, G + 1 ... G + F the
    refinement, G + F + 1 the statics points."""
    last = grid_rounds + fine_rounds + 1
    if not 1 <= args.round <= last:
        raise ValueError(
            f"--round {args.round}: a scan of {n} branches in {args.ways} way(s) "
            f"has rounds 1 ... {grid_rounds} (the grid), {grid_rounds + 1} ... "
            f"{grid_rounds + fine_rounds} (the refinement) and {last} (the "
            "statics points)"
        )


def _known_probes(args, values: dict, phis: list) -> dict:
    """{branch index: whether its probe is jammed} of the probes already analysed."""
    known = {}
    for k, phi in enumerate(phis):
        result = space.probe_dir_below(args.runs, phi, values["seed"]) / "result.json"
        if result.exists():
            known[k] = _is_jammed(result)
    return known


def _grid_task(args, values: dict, phis: list, done: list, pending) -> tuple[str, bool] | None:
    """Task ``args.task`` of grid round ``args.round``: its probe relaxed (None: nothing to do)."""
    if pending is None or args.round <= len(done):
        return None
    if args.round > len(done) + 1:
        raise RuntimeError(
            f"round {args.round} started before round {len(done) + 1} of the scan of {args.growth} had finished"
        )
    phi = phis[pending[args.task]] if args.task < len(pending) else None
    if phi is None:
        return None
    made = not (space.probe_dir_below(args.runs, phi, values["seed"]) / "run.json").exists()
    _relax(phi, args, values, probe=True)
    return phi, made


def _refinement_so_far(args, values: dict, phis: list, u, j) -> tuple:
    """The refinement as far as its probes are known: (lo, hi, trials, None) when it has
    ended, (None, None, None, the phi to probe next) when not; (None, None, [], None)
    without a grid bracket."""
    if u is None or j is None:
        return None, None, [], None

    def known_probe(phi):
        result = space.probe_dir_below(args.runs, phi, values["seed"]) / "result.json"
        if not result.exists():
            raise _Pending([phi])
        return _is_jammed(result)

    try:
        lo, hi, trials = refine(phis[u], phis[j], args.phi_tol, known_probe)
        return lo, hi, trials, None
    except _Pending as exc:
        return None, None, None, exc.probes[0]


def _refinement_task(args, values: dict, phis: list, phi: str) -> tuple[str, bool]:
    """The refinement's next probe at ``phi``, regrown from the nearest branch below."""
    made = not (space.probe_dir_below(args.runs, phi, values["seed"]) / "run.json").exists()
    restart, _ = regrow(args, values, nearest_branch_below(phis, phi), phi)
    _relax(phi, args, values, restart=restart, probe=True)
    return phi, made


def _statics_task(args, values: dict, phis: list, lo, hi, j) -> tuple[str, bool] | None:
    """Statics point ``args.task`` (the paper's relaxation; None: fewer points)."""
    todo = statics_points(phis, [lo, hi], args.dphis, args.phi_tol or float(args.step)) if lo is not None else []
    todo += [phis[k] for k in points_above(len(phis), j, args.offsets, _always_indices(args, phis))]
    todo = list(dict.fromkeys(todo))
    if args.task >= len(todo):
        return None
    phi = todo[args.task]
    made = not (space.run_dir_below(args.runs, phi, values["seed"]) / "run.json").exists()
    restart = None if phi in phis else regrow(args, values, nearest_branch_below(phis, phi), phi)[0]
    _relax(phi, args, values, restart=restart)  # a finished run is reused (analysed again if stale)
    return phi, made


def run_task(args, values: dict) -> tuple[str, bool] | None:
    """Relax the state of task ``args.task`` of round ``args.round`` (a cluster job's share
    of a scan); returns (its phi, whether it was relaxed now rather than reused), or None
    when that task has nothing to do (the search ended in fewer rounds, or the round has
    fewer states).

    Rounds 1 ... G are the grid search (``ways`` probes each), G + 1 ... G + F the refinement
    (one probe each), G + F + 1 the statics points.  The rounds before it must be finished
    (a cluster job depends on its previous round).
    """
    if _failed_growth(args, values):
        return None
    phis = read_branches(args.growth)
    n = len(phis)
    grid_rounds, fine_rounds = scan_rounds(n, args.ways, float(args.step), args.phi_tol)
    last = grid_rounds + fine_rounds + 1
    _check_round(args, n, grid_rounds, fine_rounds)
    done, pending, u, j = replay(n, _known_probes(args, values, phis), args.ways)
    if args.round <= grid_rounds:
        return _grid_task(args, values, phis, done, pending)
    if pending is not None:
        raise RuntimeError(f"round {args.round} started before the grid search of {args.growth} had ended")
    lo, hi, trials, pending_phi = _refinement_so_far(args, values, phis, u, j)
    if args.round < last:
        if args.task > 0 or u is None or j is None or trials is not None:
            return None  # one probe per refinement round; the refinement has ended
        return _refinement_task(args, values, phis, pending_phi)
    if u is not None and j is not None and trials is None:
        raise RuntimeError(
            f"round {last} (the statics points) started before the refinement of {args.growth} had ended"
        )
    return _statics_task(args, values, phis, lo, hi, j)


def _parser() -> argparse.ArgumentParser:
    """The command line of ``python -m workflow.scan`` (see the module docs)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--growth", required=True, help="growth run folder (with branches.dat)")
    parser.add_argument("--runs", required=True, help="folder of the relaxation run folders")
    parser.add_argument("--out", required=True, help="SCAN.json to write")
    parser.add_argument("--ways", type=int, default=1, help="branches relaxed per round of the search (1: bisection)")
    parser.add_argument(
        "--offsets",
        default="1 3 7 15",
        help="grid steps above the loosest jammed branch to relax as well (one quoted list)",
    )
    parser.add_argument("--always", default="", help="branches relaxed in any case (one quoted list)")
    parser.add_argument(
        "--phi-tol",
        type=float,
        default=1e-6,
        help="the refinement below the grid ends when the bracket is at most this wide (0: no refinement)",
    )
    parser.add_argument(
        "--dphis", default="", help="delta phi above the bracket's middle of the statics points (one quoted list)"
    )
    parser.add_argument(
        "--step", type=float, default=2.5e-4, help="the grid's step (the refinement's rounds on a cluster)"
    )
    parser.add_argument("--round", type=int, default=0, help="only one relaxation: of this round (1 ...), with --task")
    parser.add_argument("--task", type=int, default=0, help="the branch of the round (0 ...)")
    parser.add_argument("--gbin", type=float, default=1e-3, help="bin width of g(xi)")
    parser.add_argument("--np", type=int, default=1, help="MPI ranks per run")
    parser.add_argument("--verbose", action="store_true", help="progress bars of the analyses")
    parser.add_argument(
        "--analysis-code",
        default="",
        help="the per-run analysis code (one quoted list of files): results older than any of them are analysed again",
    )
    parser.add_argument(
        "--keep-going", action="store_true", help="a failed relaxation is recorded (counted as not jammed)"
    )
    parser.add_argument("assignments", nargs="*", help="name=value simulation parameters")
    return parser


def _options(args) -> dict:
    """Check and convert the options in place (lists of offsets, branches, delta phi and
    analysis code files); return the simulation parameters (rho and seed required)."""
    if args.ways < 1 or args.task < 0 or args.round < 0:
        raise ParameterError(
            [
                f"--ways {args.ways} --round {args.round} --task {args.task}: "
                "ways >= 1, round >= 0 (0: the whole scan), task >= 0"
            ]
        )
    args.offsets = [int(v) for v in args.offsets.split()]
    args.always = args.always.split()
    args.dphis = [float(v) for v in args.dphis.split()]
    if not 0 <= args.phi_tol < 0.01 or any(not 0 < d < 0.5 for d in args.dphis):
        raise ParameterError(
            [f"--phi-tol {args.phi_tol} --dphis {args.dphis}: PHI_TOL in [0, 0.01), each delta phi in (0, 0.5)"]
        )
    args.analysis_code = args.analysis_code.split()
    values = runner.parse_assignments(args.assignments)
    if "rho" not in values or "seed" not in values:
        raise ParameterError(["rho=... and seed=... are required"])
    return values


def main(argv=None) -> int:
    args = _parser().parse_args(argv)
    try:
        values = _options(args)
        if args.round:
            done = run_task(args, values)
            print(
                f"[scan {args.growth}] round {args.round} task {args.task}: "
                + (f"phi = {done[0]} {'relaxed' if done[1] else 'reused'}" if done else "nothing to do"),
                flush=True,
            )
            return 0
        record = run_scan(args, values)
    except ParameterError as exc:
        return exc.print()
    except (OSError, ValueError, RuntimeError) as exc:
        print(f"error: scan of {args.growth}: {exc}", file=sys.stderr)
        return 1
    out = Path(args.out)
    space.write_scan(out, record)
    print(
        f"[scan {args.growth}] bracket {record['bracket']} (grid {record.get('grid_bracket')}), "
        f"{len(record.get('probes', []))} probes, {len(record['runs'])} statics points",
        flush=True,
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
