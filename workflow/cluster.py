"""A campaign as a graph of cluster jobs: its cost, its wall time on C cores, SLURM scripts.

    python -m workflow.cluster estimate --bench BENCH.json --graph GRAPH.json [--cores C] name=value ...
    python -m workflow.cluster slurm --bench BENCH.json --graph GRAPH.json --out DIR \
        --make-args "PRESET=paper ..." name=value ...

GRAPH.json is the campaign's list of products and what each waits for, written by
:mod:`workflow.plan` (``PLAN_GRAPH``).  It becomes a graph of jobs, each task of which runs
``make <target>`` on ``ranks`` MPI ranks, so the jobs use the very rules, parameters and
campaign folder of a local ``make``; afterwards ``make report`` (same variables) collects
everything into the report.

- BRANCH = no: every run (its own growth and relaxation) is a task of one array per rank count.
- BRANCH = yes: a growth is one job; the relaxations branching from it are one array that
  starts when the growth has ended (``afterok``).
- BRANCH = scan: a growth; then the rounds of the scan's search (:mod:`workflow.scan`), each an
  array of SCAN_WAYS relaxations side by side that starts after the previous round (task K of
  round R: ``make SCAN.json SCAN_ROUND=R SCAN_TASK=K``, which decides from the verdicts on
  disk which branch is its own); then the points above phi_c; then ``make SCAN.json``, which
  finds every relaxation made and writes the record.  A search that ends early leaves its
  later rounds nothing to do (their tasks end at once).

Wall times come from the atom-steps of each task (growth from the parameters, relaxation from
RELAX_T) and the rates per rank measured by ``make bench`` (:func:`stage_rates`: a growth's
and a relaxation's whole-run rate on 1 rank, and the 2-rank efficiency).  The wall time on
C cores is that of a list schedule of the tasks (the longest remaining chain first), never
less than the graph's critical path.  A job cut by its wall time is resubmitted with the rest
(``submit.sh`` again): finished products are up to date, an interrupted run resumes from its
last checkpoint.
"""

from __future__ import annotations

import argparse
import functools
import heapq
import json
import math
import shlex
import statistics
import sys
from dataclasses import dataclass, field
from pathlib import Path

from analysis.core import record as space
from analysis.core.files import write_atomic
from analysis.core.params import PARAMS, ParameterError, growth_steps, time_step, validate
from analysis.core.provenance import provenance
from workflow.run import parse_assignments
from workflow.scan import scan_rounds

__all__ = [
    "core_hours",
    "growth_steps",
    "run_cost",
    "relax_cost",
    "measured_rate",
    "stage_rates",
    "two_rank_efficiency",
    "ranks_for",
    "Job",
    "job_graph",
    "schedule",
    "estimate",
    "write_slurm",
    "check_estimate",
    "main",
]

#: Disks per MPI rank below which more ranks stop paying (2D, short-ranged contacts).
ATOMS_PER_RANK = 4096
#: Safety factor on the estimated wall time of a job.
WALL_SAFETY = 1.5
#: Shortest wall time asked for a job [s] (start-up, analysis, the scan's record).
MIN_WALL = 600.0


def run_cost(p: dict, relax_t: float, relaxations: int = 1) -> float:
    """Atom-steps of one growth to p['phi'] and ``relaxations`` relaxations of length relax_t."""
    return p["N"] * growth_steps(p) + relaxations * relax_cost(p, relax_t)


def relax_cost(p: dict, relax_t: float) -> float:
    """Atom-steps of one relaxation of length relax_t [t_u] (at most TMAX)."""
    return p["N"] * math.ceil(min(relax_t, p["tmax"]) / time_step(p))


def measured_rate(bench: dict, pair: str = "disk") -> tuple[float, float, int]:
    """(atom-steps/s on one rank at the largest N, 2-rank parallel efficiency, that N) of the
    pair style ``pair``.  Benches before the plugin measured granular only (points without a
    pair); a style measured on 2 ranks only there takes the 2-rank efficiency of disk."""
    points = [p for p in bench["scaling"]["points"] if p.get("pair", "granular") == pair]
    if not points:
        raise ValueError(f"bench.json has no point measured with pair style {pair}: run make bench")
    n_max = max(p["N"] for p in points)
    one = [p["md_rate"] for p in points if p["N"] == n_max and p["ranks"] == 1]
    two = [p["md_rate"] for p in points if p["N"] == n_max and p["ranks"] == 2]
    if not one and two and pair != "disk":
        _, efficiency, _ = measured_rate(bench, "disk")
        return two[0] / (2 * efficiency), efficiency, n_max
    if not one:
        raise ValueError("bench.json has no 1-rank point at its largest N")
    efficiency = min(1.0, two[0] / (2 * one[0])) if two else 1.0
    return one[0], efficiency, n_max


#: The runs of make bench's section 1 (whole runs, checkpoints and output included) by pair style.
_BENCH_RUNS = {"disk": "project", "granular": "granular"}


def stage_rates(bench: dict, pair: str = "disk") -> dict:
    """Atom-steps/s on one rank of a growth and of a relaxation, the 2-rank efficiency, and
    where they come from.  The whole-run rates of make bench's growth and relaxation (section
    1: a jammed relaxation costs about 3 times a growth per atom-step, checkpoints included);
    a bench without them gives the MD-loop rate at its largest N (section 5) to both."""
    rate, efficiency, n_ref = measured_rate(bench, pair)
    eff_source = f"2-rank efficiency at N = {n_ref} (section 5)"
    section7 = two_rank_efficiency(bench) if pair == "disk" else None
    if section7:
        efficiency, eff_source = section7
    runs = bench.get("md_throughput", {})
    tag = _BENCH_RUNS.get(pair)
    growth, relax = runs.get(f"growth_{tag}"), runs.get(f"relax_{tag}")
    if growth and relax and growth.get("ranks", 1) == 1 and relax.get("ranks", 1) == 1:
        return {
            "growth": growth["whole_run_rate"],
            "relaxation": relax["whole_run_rate"],
            "efficiency_2_ranks": efficiency,
            "source": f"whole runs at N = {runs['N']}, phi = {runs['phi']} on 1 rank "
            f"(make bench, section 1); {eff_source}",
        }
    return {
        "growth": rate,
        "relaxation": rate,
        "efficiency_2_ranks": efficiency,
        "source": f"MD loops at N = {n_ref} on 1 rank (make bench, section 5); {eff_source}",
    }


def two_rank_efficiency(bench: dict) -> tuple[float, str] | None:
    """(2-rank efficiency, where from) of make bench's section 7 (pair_style disk/hooke, a
    relaxation of t >= 1 t_u, so MPI's start-up is not counted as its running cost): the
    bench's own ``mpi_ceiling``, else the median of the section-7 records joined as
    ``mpi_records`` (results/bench/mpi/, BENCH_MPI); None without any."""
    records = [bench["mpi_ceiling"]] if bench.get("mpi_ceiling") else bench.get("mpi_records", [])
    if not records:
        return None
    k = len(records)
    median = statistics.median(float(r["efficiency_2_ranks"]) for r in records)
    return min(1.0, median), (
        f"2-rank efficiency at N = {records[0]['N']} over "
        f"{records[0]['tmax']:g} t_u "
        f"(section 7{f', median of {k} runs' if k > 1 else ''})"
    )


def ranks_for(n: int, cores_per_node: int) -> int:
    """MPI ranks for N disks: about ATOMS_PER_RANK disks per rank, at most one node."""
    return max(1, min(cores_per_node, n // ATOMS_PER_RANK))


@dataclass
class Job:
    """One cluster job: an array of tasks, each ``make <target> <make_vars>`` on ``ranks``."""

    name: str
    kind: str  # runs, growth, round, above (the points above phi_c), record
    targets: list  # the Make target of each task
    ranks: int
    seconds: list  # estimated wall time of each task [s]
    atom_steps: list  # of each task
    after: list = field(default_factory=list)  # names of the jobs it waits for (afterok)
    make_vars: str = ""  # Make variables of every task (a scan round: SCAN_ROUND=R)
    task_var: bool = False  # each task also gets SCAN_TASK=<its index>

    @property
    def longest(self) -> float:
        return max(self.seconds, default=0.0)


def _label(values: dict) -> str:
    words = [f"{k}{v}" for k, v in values.items() if k not in ("phi",)]
    return "-".join(words).replace(".", "p")


@dataclass
class RelaxationLengths:
    """How long each planned relaxation runs [t_u]: the model of analysis.campaign.relaxation_lengths
    (results/relaxation/model.json) at the relaxation's expected delta phi, or, without a
    model, the one assumed length RELAX_T; every length capped at TMAX.

    The expected delta phi: for a run, phi minus Table 1's phi_c at its size ratio; for a
    scan, against the middle of its window (where the preset expects phi_c).  The bisection's
    round r probes at |delta phi| = W / 2^(r + 1) (W the window's width), jammed or not with
    equal odds: a jammed probe takes the model's length, an unjammed one the median time to
    its verdict (``unjammed_t`` of the model).  The probes above phi_c (SCAN_OFFSETS steps)
    and the far ones are jammed.

    A campaign with U_PLATEAU equal to the tolerance the early stop was replayed with
    (``early``: the model.json's ``early_stop``) takes the model of the length with that
    stop for its jammed relaxations, where it is the shorter of the two (the two models are
    fitted separately, and a stop never makes a run longer); with another U_PLATEAU, the
    full length (an upper bound)."""

    assumed: float
    model: dict | None = None
    early: dict | None = None

    def _early_model(self, p: dict) -> dict | None:
        u = float(p.get("u_plateau", 0.0))
        if u > 0 and self.early and self.early.get("model") and u == self.early["rtol"]:
            return self.early["model"]
        return None

    def describe(self, p: dict | None = None) -> str:
        if self.model is None:
            return f"relaxations of {self.assumed:g} t_u assumed"
        early = self._early_model(p or {})
        m = early or self.model
        what = (
            f"with the early stop on the U plateau (U_PLATEAU = {self.early['rtol']:g}, "
            "replayed on the recorded relaxations)"
            if early
            else "to K/U < 1e-6"
            + (
                f" (U_PLATEAU = {float(p['u_plateau']):g} has no replayed model: the full length, an upper bound)"
                if p and float(p.get("u_plateau", 0.0)) > 0
                else ""
            )
        )
        inter = f" x (N / {m['N_ref']})^({m['d']:.2f} log10(delta phi / {m['dphi_ref']:g}))" if m.get("d") else ""
        return (
            f"relaxation lengths {what} from the measured model t = {10 ** m['a']:.0f} t_u "
            f"(delta phi / {m['dphi_ref']:g})^{m['b']:.2f} (N / {m['N_ref']})^{m['c']:.2f}{inter} "
            f"(N = {', '.join(map(str, m['sizes']))}; {m['scatter_decades']:.2f} decades "
            f"scatter), unjammed ones {self.model['unjammed_t']:.1f} t_u"
        )

    def jammed(self, p: dict, dphi: float) -> float:
        if self.model is None or not math.isfinite(dphi):
            return min(self.assumed, p["tmax"])
        from analysis.campaign.relaxation_lengths import predict  # the model's own formula

        def length(m):
            return float(predict(m, dphi, p["N"]))

        early = self._early_model(p)
        # a stop only ends a relaxation sooner: never longer than the full one's model
        t = length(self.model) if early is None else min(length(early), length(self.model))
        return min(t, p["tmax"])

    def unjammed(self, p: dict) -> float:
        return min(self.assumed if self.model is None else self.model["unjammed_t"], p["tmax"])

    def run(self, p: dict, phi_c: float | None) -> float:
        if self.model is None or phi_c is None:  # no model, or no expected phi_c: assumed
            return min(self.assumed, p["tmax"])
        dphi = p["phi"] - phi_c
        return self.jammed(p, dphi) if dphi > 0 else self.unjammed(p)

    def probe(self, p: dict, dphi: float) -> float:
        """A bisection probe at |delta phi|: jammed or unjammed with equal odds."""
        if self.model is None:
            return self.jammed(p, dphi)
        return 0.5 * (self.jammed(p, dphi) + self.unjammed(p))


def load_lengths(relax_t: float, model_path: str | None) -> RelaxationLengths:
    """The relaxation lengths of an estimate: the model file if given (``none``: the assumed
    RELAX_T); ValueError naming RELAX_MODEL if the file is missing."""
    if not model_path or model_path == "none":
        return RelaxationLengths(relax_t)
    if not Path(model_path).is_file():
        raise ValueError(
            f"RELAX_MODEL = {model_path}: no such file (a model.json of make relaxation-lengths, or none for RELAX_T)"
        )
    data = json.loads(Path(model_path).read_text())
    return RelaxationLengths(relax_t, data["model"], data.get("early_stop"))


@functools.lru_cache(maxsize=None)
def _table1_phi_c(rho) -> float | None:
    """Table 1's phi_c at size ratio ``rho`` (None off its grid), read once per size ratio."""
    from analysis.campaign.reproduction import reference_table

    for row in reference_table("table1-critical-amplitudes"):
        if abs(float(row["rho"]) - float(rho)) < 1e-9:
            return float(row["phi_c"])
    return None


def _stage_seconds(rates: dict, steps, ranks: int, stage: str) -> float:
    """Seconds of ``steps`` atom-steps of ``stage`` (growth or relaxation) on ``ranks`` ranks
    at the bench's rates [atom-steps/s per rank] and 2-rank efficiency."""
    eff = 1.0 if ranks == 1 else rates["efficiency_2_ranks"]
    return steps / (rates[stage] * ranks * eff)


@dataclass
class _Graph:
    """The jobs of a campaign as they are made: every job, the growth job of each growth
    target, the job of independent runs by ranks, and the atom-steps of the growths and of
    each relaxation."""

    seconds: object
    jobs: list = field(default_factory=list)
    by_growth: dict = field(default_factory=dict)
    runs_by_ranks: dict = field(default_factory=dict)
    growth_total: float = 0.0
    relaxations: list = field(default_factory=list)


def _growth_job(g: _Graph, node: dict, p: dict, ranks: int, label: str) -> None:
    """A growth: one job of N * growth steps atom-steps."""
    steps = p["N"] * growth_steps(p)
    g.growth_total += steps
    job = Job(f"growth-{label}", "growth", [node["target"]], ranks, [g.seconds(steps, ranks, "growth")], [steps])
    g.by_growth[node["target"]] = job
    g.jobs.append(job)


def _independent_run(g: _Graph, node: dict, p: dict, ranks: int, relax: float) -> None:
    """A run grown on its own (BRANCH = no): a task of the runs job of its ranks, its growth
    and its relaxation."""
    job = g.runs_by_ranks.get(ranks)
    if job is None:
        job = g.runs_by_ranks[ranks] = Job(f"runs-np{ranks}", "runs", [], ranks, [], [])
        g.jobs.append(job)
    grow = p["N"] * growth_steps(p)
    g.growth_total += grow
    g.relaxations.append(relax)
    job.targets.append(node["target"])
    job.seconds.append(g.seconds(grow, ranks, "growth") + g.seconds(relax, ranks, "relaxation"))
    job.atom_steps.append(grow + relax)


def _branch_run(g: _Graph, node: dict, ranks: int, relax: float) -> None:
    """A run branched from a growth (BRANCH = yes): a task of its growth's branches job, its
    relaxation alone."""
    growth = g.by_growth[node["after"]]
    name = growth.name.replace("growth-", "branches-", 1)
    job = next((j for j in g.jobs if j.name == name), None)
    if job is None:
        job = Job(name, "runs", [], ranks, [], [], after=[growth.name])
        g.jobs.append(job)
    job.targets.append(node["target"])
    job.seconds.append(g.seconds(relax, ranks, "relaxation"))
    job.atom_steps.append(relax)
    g.relaxations.append(relax)


def _scan_rounds_plan(node: dict, graph: dict, p: dict, lengths) -> dict:
    """A scan's rounds as (round, relaxations): the grid's rounds (``ways`` probes each), then
    the refinement's (one probe each), then the statics points; with what their costs need
    (the grid step and window width in phi, the statics points' relaxation lengths [t_u])."""
    ways = min(graph["ways"], node["grid"])
    step = node.get("step", math.nan)
    dphis = graph.get("dphis", [])
    rounds, fine = scan_rounds(node["grid"], graph["ways"], step, graph.get("phi_tol", 0.0))
    above = len(dphis) + len(graph["offsets"]) + node["always"]
    lo, hi = node.get("window", (math.nan, math.nan))
    middle, width_phi = 0.5 * (lo + hi), hi - lo
    above_lengths = (
        [lengths.jammed(p, d) for d in dphis]
        + [lengths.jammed(p, (k + 0.5) * step) for k in graph["offsets"]]
        + [lengths.jammed(p, f - middle) for f in node.get("far", [])]
    )
    # the grid's rounds, then the refinement's (one probe each, a regrowth and a
    # relaxation to near rest, costed as a full one: an upper bound), then the
    # statics points
    plan = (
        [(r, ways) for r in range(1, rounds + 1)]
        + [(r, 1) for r in range(rounds + 1, rounds + fine + 1)]
        + [(rounds + fine + 1, above)]
    )
    return {
        "plan": plan,
        "rounds": rounds,
        "fine": fine,
        "step": step,
        "width_phi": width_phi,
        "above_lengths": above_lengths,
    }


def _round_costs(scan: dict, p: dict, lengths, r: int, width: int) -> tuple[str, list]:
    """The kind of round ``r`` of a scan (round or above) and the atom-steps of each of its
    ``width`` relaxations."""
    rounds, fine, step = scan["rounds"], scan["fine"], scan["step"]
    kind = "round" if r <= rounds + fine else "above"
    if kind == "round" and r > rounds:
        dphi_r = step / 2 ** (r - rounds + 1)
        each = [relax_cost(p, lengths.probe(p, dphi_r))]
    elif kind == "round":
        each = [relax_cost(p, lengths.probe(p, scan["width_phi"] / 2 ** (r + 1)))] * width
    elif len(scan["above_lengths"]) == width:
        each = [relax_cost(p, t) for t in scan["above_lengths"]]
    else:
        each = [relax_cost(p, lengths.jammed(p, math.nan))] * width
    return kind, each


def _scan_jobs(g: _Graph, node: dict, graph: dict, p: dict, ranks: int, label: str, lengths) -> None:
    """A scan: one job per round, each after the one before (the first after its growth),
    and the job that writes its record."""
    previous = g.by_growth[node["after"]].name
    scan = _scan_rounds_plan(node, graph, p, lengths)
    for r, width in scan["plan"]:
        if width == 0:
            continue
        kind, each = _round_costs(scan, p, lengths, r, width)
        job = Job(
            f"{kind}{r if kind == 'round' else ''}-{label}",
            kind,
            [node["target"]] * width,
            ranks,
            [g.seconds(e, ranks, "relaxation") for e in each],
            each,
            after=[previous],
            make_vars=f"SCAN_ROUND={r}",
            task_var=True,
        )
        g.jobs.append(job)
        g.relaxations += each
        previous = job.name
    g.jobs.append(Job(f"record-{label}", "record", [node["target"]], 1, [0.0], [0.0], after=[previous]))


def job_graph(graph: dict, base: dict, bench: dict, relax_t, cores_per_node: int) -> tuple[list[Job], dict]:
    """The jobs of a campaign's graph (workflow.plan's PLAN_GRAPH) with their estimated
    cost; and the rates used.  ``relax_t``: a RelaxationLengths, or one length [t_u]."""
    lengths = relax_t if isinstance(relax_t, RelaxationLengths) else RelaxationLengths(relax_t)
    rates = stage_rates(bench, str(base.get("pair", PARAMS["pair"].default)))
    g = _Graph(functools.partial(_stage_seconds, rates))
    for node in graph["nodes"]:
        p = validate(dict(base) | node["values"])
        ranks = ranks_for(p["N"], cores_per_node)
        label = _label(node["values"])
        if node["kind"] == "run":
            relax = relax_cost(p, lengths.run(p, _table1_phi_c(p["rho"])))
        if node["kind"] == "growth":
            _growth_job(g, node, p, ranks, label)
        elif node["kind"] == "run" and node["after"] is None:  # BRANCH = no
            _independent_run(g, node, p, ranks, relax)
        elif node["kind"] == "run":  # BRANCH = yes
            _branch_run(g, node, ranks, relax)
        elif node["kind"] == "scan":
            _scan_jobs(g, node, graph, p, ranks, label, lengths)
        else:
            raise ValueError(f"graph node of unknown kind {node['kind']!r}")
    return g.jobs, {
        "rate_growth": rates["growth"],
        "rate_relaxation": rates["relaxation"],
        "efficiency_2_ranks": rates["efficiency_2_ranks"],
        "rates_from": rates["source"],
        "atom_steps_growth": g.growth_total,
        "atom_steps_relaxation": sum(g.relaxations),
        "relaxation_atom_steps": g.relaxations,
    }


def critical_path(jobs: list[Job]) -> tuple[float, list[str]]:
    """Length [s] and names of the longest chain of jobs (each as long as its longest task)."""
    by_name = {j.name: j for j in jobs}
    finish: dict[str, tuple[float, list]] = {}
    for job in jobs:  # the graph lists every job after the jobs it waits for
        start, chain = max((finish[a] for a in job.after), default=(0.0, []))
        finish[job.name] = (start + job.longest, chain + [job.name])
    length, chain = max(finish.values(), default=(0.0, []))
    assert all(a in by_name for j in jobs for a in j.after)
    return length, chain


def schedule(jobs: list[Job], cores: int, cores_per_node: int | None = None) -> float:
    """Wall time [s] of the tasks on ``cores`` cores in nodes of ``cores_per_node`` (default:
    one node): a list schedule (a task starts when every task of the jobs it waits for has
    ended and one node has its ranks free; among ready tasks the one with the longest chain
    after it first)."""
    per_node = min(cores, cores_per_node or cores)
    nodes = [per_node] * (cores // per_node) + ([cores % per_node] if cores % per_node else [])
    if any(j.ranks > per_node for j in jobs):
        big = max(jobs, key=lambda j: j.ranks)
        raise ValueError(
            f"CORES = {cores} in nodes of {per_node}: a job of this campaign "
            f"({big.name}) needs {big.ranks} ranks on one node"
        )
    tail: dict[str, float] = {}
    for job in reversed(jobs):  # the longest chain from a job's start to the end
        after = [tail[d.name] for d in jobs if job.name in d.after]
        tail[job.name] = job.longest + max(after, default=0.0)
    waiting = {j.name: len(j.after) for j in jobs}
    left = {j.name: len(j.targets) for j in jobs}
    dependents: dict[str, list[Job]] = {j.name: [] for j in jobs}
    for job in jobs:
        for a in job.after:
            dependents[a].append(job)
    ready: list = []

    def release(job):
        for k, s in enumerate(job.seconds):
            heapq.heappush(ready, (-tail[job.name], job.name, k, s, job))

    for job in jobs:
        if not job.after:
            release(job)
    now, free, running = 0.0, list(nodes), []
    while ready or running:
        deferred = []
        while ready:
            item = heapq.heappop(ready)
            job = item[4]
            node = next((k for k, f in enumerate(free) if f >= job.ranks), None)
            if node is not None:
                free[node] -= job.ranks
                heapq.heappush(running, (now + item[3], job.name, item[2], node, job))
            else:
                deferred.append(item)
        for item in deferred:
            heapq.heappush(ready, item)
        now = running[0][0]
        while running and running[0][0] == now:  # every task that ends now, then start more
            _, name, _, node, job = heapq.heappop(running)
            free[node] += job.ranks
            left[name] -= 1
            if left[name] == 0:
                for d in dependents[name]:
                    waiting[d.name] -= 1
                    if waiting[d.name] == 0:
                        release(d)
    return now


def core_hours(jobs: list[Job]) -> float:
    """Core-hours of the jobs: the sum over their tasks of ranks x wall time [h]."""
    return sum(s * j.ranks for j in jobs for s in j.seconds) / 3600


def estimate(
    graph: dict, base: dict, bench: dict, relax_t: float, cores_per_node: int, cores: int
) -> tuple[dict, list[Job]]:
    """(jobs, atom-steps, core-hours, the critical path and the wall time on ``cores``; the
    jobs)."""
    lengths = relax_t if isinstance(relax_t, RelaxationLengths) else RelaxationLengths(relax_t)
    jobs, rates = job_graph(graph, base, bench, lengths, cores_per_node)
    path, chain = critical_path(jobs)
    return rates | {
        "relax_t": lengths.assumed,
        "relaxation_lengths": lengths.describe(base),
        "relaxation_model": lengths.model,
        "cores": cores,
        "mode": graph["mode"],
        "mode_from": graph.get("mode_from", "default"),
        "ways": graph["ways"],
        "jobs": [
            {
                "name": j.name,
                "kind": j.kind,
                "tasks": len(j.targets),
                "ranks": j.ranks,
                "after": j.after,
                "longest_seconds": j.longest,
                "atom_steps": sum(j.atom_steps),
            }
            for j in jobs
        ],
        "tasks": sum(len(j.targets) for j in jobs),
        "atom_steps": sum(sum(j.atom_steps) for j in jobs),
        "core_hours": core_hours(jobs),
        "critical_path_hours": path / 3600,
        "critical_path": chain,
        "cores_per_node": cores_per_node,
        "wall_hours": schedule(jobs, cores, cores_per_node) / 3600,
    }, jobs


#: A campaign's growth atom-steps follow from its parameters alone (Eq. 1): the estimate's
#: must equal the runs' to this relative tolerance (the ceiling of one step per growth).
GROWTH_RTOL = 1e-3


def check_estimate(est: dict, cost: dict, scatter_decades: float | None) -> dict:
    """The estimate ``est`` of a campaign against what it cost (:func:`analysis.core.record.campaign_cost`).

    Growth atom-steps must agree to GROWTH_RTOL.  The relaxation atom-steps carry the
    model's error: each relaxation's length scatters about the model by ``scatter_decades``
    (log-normal, independent from run to run), so the sum of the estimated relaxations
    e_i has the relative standard error sqrt((e^(s^2) - 1) e^(s^2)) sqrt(sum e_i^2) / sum e_i,
    s = scatter_decades ln 10 (the spread of a log-normal about its median, which the model
    predicts); the measured sum agrees when it is within two of them.  Without a model
    (RELAX_T assumed) there is no error to compare with: ``relaxation_ok`` is None.
    Core-hours are compared as a ratio only: they also carry the machine's speed against
    the bench's."""
    est_g, est_r = est["atom_steps_growth"], est["atom_steps_relaxation"]
    out = {
        "growth_ratio": cost["atom_steps_growth"] / est_g if est_g else math.nan,
        "relaxation_ratio": cost["atom_steps_relaxation"] / est_r if est_r else math.nan,
        "relaxations_estimated": len(est["relaxation_atom_steps"]),
        "relaxations_measured": cost["relaxations"],
        "core_hours_estimated": est["core_hours"],
        "core_hours_measured": cost["core_seconds"] / 3600,
    }
    out["growth_ok"] = abs(out["growth_ratio"] - 1.0) <= GROWTH_RTOL
    if scatter_decades is None or not est_r:
        out |= {"relaxation_rel_error": math.nan, "relaxation_ok": None}
        return out
    s2 = (scatter_decades * math.log(10)) ** 2
    steps = est["relaxation_atom_steps"]
    rel = math.sqrt((math.exp(s2) - 1) * math.exp(s2)) * math.sqrt(sum(e * e for e in steps)) / est_r
    out["relaxation_rel_error"] = rel
    out["relaxation_ok"] = abs(out["relaxation_ratio"] - 1.0) <= 2 * rel
    return out


def check_summary(check: dict, campaign) -> str:
    """What make estimate-check prints."""

    def verdict(ok):
        return "n/a (no model)" if ok is None else ("agrees" if ok else "DISAGREES")

    rel = check["relaxation_rel_error"]
    return "\n".join(
        [
            f"estimate against campaign {campaign}:",
            f"  growth atom-steps: measured / estimated = {check['growth_ratio']:.4f} "
            f"(tolerance {GROWTH_RTOL:g}): {verdict(check['growth_ok'])}",
            f"  relaxation atom-steps: measured / estimated = {check['relaxation_ratio']:.3f} "
            f"(model error of the sum: {rel:.2f}, agreement within 2 of it; "
            f"{check['relaxations_measured']} relaxations run, {check['relaxations_estimated']} "
            f"costed): {verdict(check['relaxation_ok'])}",
            f"  core-hours: measured {check['core_hours_measured']:.3g}, estimated "
            f"{check['core_hours_estimated']:.3g} (ratio "
            f"{check['core_hours_measured'] / check['core_hours_estimated']:.2f}: the machine's "
            "speed against make bench's, and the relaxation lengths)",
        ]
    )


def _hms(seconds: float) -> str:
    seconds = int(math.ceil(seconds))
    return f"{seconds // 3600:02d}:{seconds % 3600 // 60:02d}:{seconds % 60:02d}"


def _job_script(
    job: Job,
    est: dict,
    out: Path,
    targets: Path,
    make_args: str,
    repo: Path,
    max_wall_hours: float,
    partition: str | None,
    account: str | None,
    setup: str,
) -> list[str]:
    """The lines of a job's sbatch script: its resources (the wall time WALL_SAFETY times its
    longest task, at least MIN_WALL, at most ``max_wall_hours``), its estimate, and the make
    of the target of its array task (listed in ``targets``)."""
    wanted = WALL_SAFETY * job.longest
    wall = min(max_wall_hours * 3600, max(MIN_WALL, wanted))
    lines = [
        "#!/bin/bash",
        f"#SBATCH --job-name={job.name}",
        "#SBATCH --nodes=1",
        f"#SBATCH --ntasks={job.ranks}",
        "#SBATCH --cpus-per-task=1",
        f"#SBATCH --time={_hms(wall)}",
    ]
    if len(job.targets) > 1:
        lines += [
            f"#SBATCH --array=0-{len(job.targets) - 1}",
            f"#SBATCH --output={out.resolve()}/{job.name}-%A_%a.out",
        ]
    else:
        lines.append(f"#SBATCH --output={out.resolve()}/{job.name}-%j.out")
    if partition:
        lines.append(f"#SBATCH --partition={partition}")
    if account:
        lines.append(f"#SBATCH --account={account}")
    task = "${SLURM_ARRAY_TASK_ID:-0}"
    lines += [
        f"# {job.kind}: {len(job.targets)} task(s) on {job.ranks} MPI rank(s) each; "
        f"estimated {job.longest / 3600:.2f} h for the longest at "
        f"{est['rate_growth']:.3g} (growth) and {est['rate_relaxation']:.3g} (relaxation) "
        f"atom-steps/s per rank (make bench)"
        + (
            "; capped at the maximum wall time: submit again and every run resumes from its last checkpoint"
            if wanted > max_wall_hours * 3600
            else ""
        ),
        f"cd {shlex.quote(str(repo.resolve()))}",
    ]
    if setup.strip():  # before set -u: module and conda scripts read unset variables
        lines += ["# SLURM_SETUP", setup]
    lines += [
        "set -euo pipefail",
        f'target=$(sed -n "$(({task} + 1))p" {shlex.quote(str(targets.resolve()))})',
        f'echo "{job.name} task {task}: ${{target}} on ${{SLURM_NTASKS:-1}} rank(s)"',
        f'make --no-print-directory "$target" {make_args} NP="${{SLURM_NTASKS:-1}}" '
        f"JOBS=1 {job.make_vars}" + (f" SCAN_TASK={task}" if job.task_var else ""),
        "",
    ]
    return lines


def _submit_script(jobs: list[Job], make_args: str) -> list[str]:
    """The lines of submit.sh: every job submitted held, after the jobs it waits for
    (afterok), refused while the last submission's jobs are queued, then all released."""
    ids = {job.name: f"j{k}" for k, job in enumerate(jobs)}
    body = [
        "#!/bin/bash",
        f"# submit the {len(jobs)} jobs of this campaign, each after the jobs it waits for;",
        "# again after a job was cut or cancelled: what has finished is up to date, an",
        "# interrupted run resumes from its checkpoint.  When the queue has drained:",
        f"#   make report {make_args}",
        "# Every job is submitted held and released at the end, so none can end (and be",
        "# forgotten by the controller) before the jobs that wait for it are submitted.",
        "set -euo pipefail",
        'here=$(cd "$(dirname "$0")" && pwd)',
        'if [ -s "$here/submitted.txt" ]; then  # two jobs must never work on one run',
        '  alive=$(squeue -h -o %F | sort -u | grep -Fxf <(cut -d" " -f1 "$here/submitted.txt") || true)',
        '  if [ -n "$alive" ]; then',
        '    echo "error: jobs of the last submission are still queued or running:" $alive >&2',
        '    echo "wait for them, or scancel them, then submit again" >&2; exit 1',
        "  fi",
        "fi",
        'submit() { sbatch --parsable --hold --kill-on-invalid-dep=yes "$@" | cut -d";" -f1; }',
        ': > "$here/submitted.txt.tmp"',
    ]
    for job in jobs:
        dep = " --dependency=afterok:" + ":".join(f"${ids[a]}" for a in job.after) if job.after else ""
        body += [
            f'{ids[job.name]}=$(submit{dep} "$here/{job.name}.sbatch")',
            f'echo "${ids[job.name]} {job.name}" >> "$here/submitted.txt.tmp"',
        ]
    body += [
        'mv "$here/submitted.txt.tmp" "$here/submitted.txt"',
        'scontrol release $(cut -d" " -f1 "$here/submitted.txt" | paste -sd, -)',
        f'echo "{len(jobs)} jobs submitted (job ids in $here/submitted.txt)"',
    ]
    return body


def write_slurm(
    jobs: list[Job],
    est: dict,
    out: Path,
    make_args: str,
    repo: Path,
    max_wall_hours: float,
    partition: str | None = None,
    account: str | None = None,
    setup: str = "",
) -> list[Path]:
    """One script per job and ``submit.sh``, which submits them in order, each waiting for
    its jobs (afterok); returns the files written."""
    out.mkdir(parents=True, exist_ok=True)
    for old in list(out.glob("*.sbatch")) + list(out.glob("*.targets")):
        old.unlink()  # the scripts of an earlier plan
    scripts = []
    for job in jobs:
        targets = out / f"{job.name}.targets"
        targets.write_text("".join(t + "\n" for t in job.targets))
        lines = _job_script(job, est, out, targets, make_args, repo, max_wall_hours, partition, account, setup)
        script = out / f"{job.name}.sbatch"
        script.write_text("\n".join(lines))
        scripts.append(script)
    body = _submit_script(jobs, make_args)
    submit = out / "submit.sh"
    submit.write_text("\n".join(body) + "\n")
    submit.chmod(0o755)
    return scripts + [submit]


def _duration(hours: float) -> str:
    return f"{hours:.1f} h" if hours >= 1 else f"{hours * 60:.1f} min"


#: What each branching mode costs, as make estimate says it.
MODE_COSTS = {
    "no": "every run grows its own packing (the paper's protocol taken literally; every "
    "growth paid again for each area fraction)",
    "yes": "one growth per size ratio and seed, each area fraction relaxed from the restart "
    "the growth wrote as it passed it (the same relaxations; the growth ran with k_n "
    "and g_r a few per cent below a separate growth's, see docs/campaigns.md)",
    "scan": "one growth per size ratio and seed, the jamming point found by bisection from "
    "its restarts (only the area fractions the search needs are relaxed)",
}


def _core_hours(hours: float) -> str:
    """Whole core-hours from 10 on, two digits below (a small campaign is not 0)."""
    return f"{hours:.0f}" if hours >= 10 else f"{hours:.2g}"


def summary(est: dict) -> str:
    """What make estimate prints."""
    n_ranks = sorted({j["ranks"] for j in est["jobs"]})
    scan = f", scans in {est['ways']} way(s) per round" if est["mode"] == "scan" else ""
    return (
        f"costed BRANCH={est['mode']} ({est.get('mode_from', 'default')}): "
        f"{MODE_COSTS[est['mode']]}\n"
        f"{len(est['jobs'])} jobs ({est['tasks']} tasks{scan}), {est['atom_steps']:.3e} "
        f"atom-steps, {_core_hours(est['core_hours'])} core-hours at {est['rate_growth']:.3g} "
        f"(growth) and {est['rate_relaxation']:.3g} (relaxation) atom-steps/s per rank "
        f"({est['rates_from']}: {est['efficiency_2_ranks']:.2f}), "
        f"{est.get('relaxation_lengths', str(est['relax_t']) + ' t_u assumed')}, every "
        f"round of every scan counted; ranks per job "
        f"{n_ranks}\n"
        f"critical path {_duration(est['critical_path_hours'])} "
        f"({' > '.join(est['critical_path'])}); wall time on {est['cores']} cores "
        f"{_duration(est['wall_hours'])}"
    )


def _parser() -> argparse.ArgumentParser:
    """The command line of ``python -m workflow.cluster`` (see the module docs)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("action", choices=("estimate", "slurm", "check"))
    parser.add_argument("--bench", required=True, help="bench.json of make bench")
    parser.add_argument("--graph", required=True, help="the campaign's job graph (PLAN_GRAPH)")
    parser.add_argument(
        "--mpi",
        action="append",
        default=[],
        metavar="MPI_JSON",
        help="a section-7 record (make bench --only mpi) whose 2-rank "
        "efficiency is used where the bench has none (repeatable: the median)",
    )
    parser.add_argument(
        "--relax-t", type=float, default=1000.0, help="assumed relaxation length per run [t_u] (capped at TMAX)"
    )
    parser.add_argument(
        "--relax-model", default=None, help="model.json of analysis.campaign.relaxation_lengths (else --relax-t)"
    )
    parser.add_argument("--cores-per-node", type=int, default=32)
    parser.add_argument("--cores", type=int, default=64, help="cores of the allocation")
    parser.add_argument("--out", help="folder for the job scripts (slurm); check: the JSON record of the comparison")
    parser.add_argument("--campaign", help="check: the campaign folder whose runs are compared")
    parser.add_argument("--make-args", default="", help="the Make variables of the campaign")
    parser.add_argument("--max-wall-hours", type=float, default=48.0)
    parser.add_argument("--partition")
    parser.add_argument("--account")
    parser.add_argument("--setup", default="", help="shell commands before make in every job")
    parser.add_argument("assignments", nargs="*", help="name=value campaign parameters")
    return parser


def _check(args, est: dict, lengths) -> int:
    """The estimate against a campaign's finished runs (``check``), printed and, with --out,
    written as JSON; exit status 2 without a campaign or its runs."""
    if not args.campaign or not Path(args.campaign).is_dir():
        print(f"error: check needs --campaign, a campaign folder (got {args.campaign})", file=sys.stderr)
        return 2
    cost = space.campaign_cost(args.campaign)
    if not cost["growths"] and not cost["relaxations"]:
        print(f"error: campaign {args.campaign} has no finished run to compare with", file=sys.stderr)
        return 2
    model = lengths.model
    check = check_estimate(est, cost, model["scatter_decades"] if model else None)
    print(check_summary(check, args.campaign))
    if args.out:
        rec = {
            "estimate": {k: v for k, v in est.items() if k != "relaxation_atom_steps"},
            "measured": cost,
            "check": check,
            "provenance": provenance(),
        }
        write_atomic(Path(args.out), json.dumps(rec, indent=1) + "\n")
    return 0


def _slurm(args, est: dict, jobs: list[Job]) -> int:
    """The job scripts, submit.sh and estimate.json in --out (``slurm``)."""
    if not args.out:
        print("error: slurm needs --out", file=sys.stderr)
        return 2
    written = write_slurm(
        jobs,
        est,
        Path(args.out),
        args.make_args,
        Path.cwd(),
        args.max_wall_hours,
        args.partition,
        args.account,
        args.setup,
    )
    (Path(args.out) / "estimate.json").write_text(json.dumps(est, indent=1) + "\n")
    print(f"{len(written) - 1} job scripts and {written[-1]}")
    return 0


def main(argv=None) -> int:
    args = _parser().parse_intermixed_args(argv)
    try:
        base = parse_assignments(args.assignments)
        bench = json.loads(Path(args.bench).read_text())
        bench["mpi_records"] = [json.loads(Path(f).read_text())["mpi_ceiling"] for f in args.mpi]
        graph = json.loads(Path(args.graph).read_text())
        lengths = load_lengths(args.relax_t, args.relax_model)
        est, jobs = estimate(graph, base, bench, lengths, args.cores_per_node, args.cores)
    except ParameterError as exc:
        return exc.print()
    except (OSError, ValueError, KeyError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    print(summary(est))
    if args.action == "check":
        return _check(args, est, lengths)
    if args.action == "slurm":
        return _slurm(args, est, jobs)
    return 0


if __name__ == "__main__":
    sys.exit(main())
