"""Compute estimates and SLURM job scripts for a campaign, from measured throughput.

    python -m workflow.cluster estimate --bench BENCH.json --targets TARGETS.txt name=value ...
    python -m workflow.cluster slurm --bench BENCH.json --targets TARGETS.txt --out DIR \
        --make-args "PRESET=paper ..." name=value ...

TARGETS.txt lists the campaign's result files (one Make target per line: a run's run.json,
or a scan's scan.json).  Each becomes one SLURM array task that runs ``make <target>`` on
``ranks`` MPI ranks, so the jobs use the very rules, parameters and campaign folder of a
local ``make``; afterwards ``make report`` (same variables) collects everything into the
report.  Wall times come from the atom-steps of each run (growth from the parameters,
relaxation from RELAX_T) and the rate per rank measured by ``make bench`` (section 5: the
rate at the largest N on 1 rank, and the 2-rank efficiency).
"""
from __future__ import annotations

import argparse
import json
import math
import shlex
import sys
from pathlib import Path

from .params import PARAMS, ParameterError, growth_steps, time_step, validate
from . import space
from .run import parse_assignments

__all__ = ["growth_steps", "run_cost", "measured_rate", "ranks_for", "estimate", "write_slurm",
           "main"]

#: Disks per MPI rank below which more ranks stop paying (2D, short-ranged contacts).
ATOMS_PER_RANK = 4096
#: Safety factor on the estimated wall time of a job.
WALL_SAFETY = 1.5


def run_cost(p: dict, relax_t: float, relaxations: int = 1) -> float:
    """Atom-steps of one growth to p['phi'] and ``relaxations`` relaxations of length relax_t."""
    relax_t = min(relax_t, p["tmax"])
    return p["N"] * (growth_steps(p) + relaxations * math.ceil(relax_t / time_step(p)))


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


def ranks_for(n: int, cores_per_node: int) -> int:
    """MPI ranks for N disks: about ATOMS_PER_RANK disks per rank, at most one node."""
    return max(1, min(cores_per_node, n // ATOMS_PER_RANK))


def _target_params(target: str, base: dict) -> dict:
    """Parameters of a Make target: the campaign's, and those its folder names (workflow.space)."""
    named = {k: v for k, v in space.parse(target).items() if k not in ("kind", "group")}
    return dict(base) | named


def estimate(targets, base: dict, bench: dict, relax_t: float, cores_per_node: int,
             scan_relaxations: int = 12, scan_phi: float | None = None) -> dict:
    """Atom-steps, core-hours and per-job resources of every target."""
    rate, efficiency, n_ref = measured_rate(bench, str(base.get("pair", PARAMS["pair"].default)))
    jobs, total_steps, core_seconds = [], 0.0, 0.0
    for target in targets:
        p, relaxations = _target_params(target, base), 1
        if target.endswith("scan.json"):
            p["phi"] = scan_phi if scan_phi is not None else p["phi"]
            relaxations = scan_relaxations
        p = validate(p)
        steps = run_cost(p, relax_t, relaxations)
        ranks = ranks_for(p["N"], cores_per_node)
        eff = 1.0 if ranks == 1 else efficiency
        seconds = steps / (rate * ranks * eff)
        jobs.append({"target": target, "N": p["N"], "atom_steps": steps, "ranks": ranks,
                     "seconds": seconds, "core_hours": seconds * ranks / 3600})
        total_steps += steps
        core_seconds += seconds * ranks
    return {"rate_per_rank": rate, "rate_measured_at_N": n_ref, "efficiency_2_ranks": efficiency,
            "relax_t": relax_t, "jobs": jobs, "atom_steps": total_steps,
            "core_hours": core_seconds / 3600}


def _hms(seconds: float) -> str:
    seconds = int(math.ceil(seconds))
    return f"{seconds // 3600:02d}:{seconds % 3600 // 60:02d}:{seconds % 60:02d}"


def write_slurm(est: dict, out: Path, make_args: str, repo: Path, max_wall_hours: float,
                partition: str | None = None) -> list[Path]:
    """One array job per distinct rank count; returns the scripts written (and submit.sh)."""
    out.mkdir(parents=True, exist_ok=True)
    groups: dict[int, list[dict]] = {}
    for job in est["jobs"]:
        groups.setdefault(job["ranks"], []).append(job)
    scripts = []
    for ranks, jobs in sorted(groups.items()):
        name = f"jamming-np{ranks}"
        targets = out / f"{name}.targets"
        targets.write_text("".join(j["target"] + "\n" for j in jobs))
        wall = min(max_wall_hours * 3600, max(600.0, WALL_SAFETY * max(j["seconds"] for j in jobs)))
        capped = WALL_SAFETY * max(j["seconds"] for j in jobs) > max_wall_hours * 3600
        lines = ["#!/bin/bash", f"#SBATCH --job-name={name}", f"#SBATCH --array=0-{len(jobs) - 1}",
                 "#SBATCH --nodes=1", f"#SBATCH --ntasks={ranks}", "#SBATCH --cpus-per-task=1",
                 f"#SBATCH --time={_hms(wall)}",
                 f"#SBATCH --output={out.resolve()}/{name}-%A_%a.out"]
        if partition:
            lines.append(f"#SBATCH --partition={partition}")
        lines += [
            f"# {len(jobs)} runs on {ranks} MPI rank(s) each; estimated "
            f"{max(j['seconds'] for j in jobs) / 3600:.2f} h for the longest at "
            f"{est['rate_per_rank']:.3g} atom-steps/s per rank (make bench)"
            + ("; capped at the maximum wall time: resubmit the array and every run resumes "
               "from its last checkpoint" if capped else ""),
            "set -euo pipefail",
            f"cd {shlex.quote(str(repo.resolve()))}",
            f'target=$(sed -n "$((SLURM_ARRAY_TASK_ID + 1))p" {shlex.quote(str(targets.resolve()))})',
            'echo "task ${SLURM_ARRAY_TASK_ID}: ${target} on ${SLURM_NTASKS} rank(s)"',
            f"make --no-print-directory \"$target\" {make_args} NP=\"$SLURM_NTASKS\" JOBS=1",
            ""]
        script = out / f"{name}.sbatch"
        script.write_text("\n".join(lines))
        scripts.append(script)
    submit = out / "submit.sh"
    submit.write_text("#!/bin/bash\n# submit every array job of this campaign; when all have "
                      "finished, collect with: make report " + make_args + "\nset -euo pipefail\n"
                      + "".join(f"sbatch {shlex.quote(str(s.resolve()))}\n" for s in scripts))
    submit.chmod(0o755)
    return scripts + [submit]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("action", choices=("estimate", "slurm"))
    parser.add_argument("--bench", required=True, help="bench.json of make bench")
    parser.add_argument("--targets", required=True, help="file with one Make target per line")
    parser.add_argument("--relax-t", type=float, default=1000.0,
                        help="assumed relaxation length per run [t_u] (capped at TMAX)")
    parser.add_argument("--cores-per-node", type=int, default=32)
    parser.add_argument("--scan-phi", type=float, help="growth end phi of a scan's targets")
    parser.add_argument("--scan-relaxations", type=int, default=12)
    parser.add_argument("--out", help="folder for the job scripts (slurm)")
    parser.add_argument("--make-args", default="", help="the Make variables of the campaign")
    parser.add_argument("--max-wall-hours", type=float, default=48.0)
    parser.add_argument("--partition")
    parser.add_argument("assignments", nargs="*", help="name=value campaign parameters")
    args = parser.parse_intermixed_args(argv)
    try:
        base = parse_assignments(args.assignments)
        bench = json.loads(Path(args.bench).read_text())
        targets = [t for t in Path(args.targets).read_text().split() if t]
        est = estimate(targets, base, bench, args.relax_t, args.cores_per_node,
                       args.scan_relaxations, args.scan_phi)
    except ParameterError as exc:
        return exc.print()
    except (OSError, ValueError, KeyError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    n_ranks = sorted({j["ranks"] for j in est["jobs"]})
    print(f"{len(est['jobs'])} jobs, {est['atom_steps']:.3e} atom-steps, "
          f"{est['core_hours']:.0f} core-hours at {est['rate_per_rank']:.3g} atom-steps/s per "
          f"rank (measured at N = {est['rate_measured_at_N']}, 2-rank efficiency "
          f"{est['efficiency_2_ranks']:.2f}), relaxations of {est['relax_t']:g} t_u assumed; "
          f"ranks per job {n_ranks}; longest job "
          f"{max(j['seconds'] for j in est['jobs']) / 3600:.1f} h")
    if args.action == "slurm":
        if not args.out:
            print("error: slurm needs --out", file=sys.stderr)
            return 2
        written = write_slurm(est, Path(args.out), args.make_args, Path.cwd(),
                              args.max_wall_hours, args.partition)
        (Path(args.out) / "estimate.json").write_text(json.dumps(est, indent=1) + "\n")
        for path in written:
            print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
