"""Benchmarks: the project's settings against naive baselines, side by side in one run.

    python -m tests.tools.bench --out BENCH_DIR [--campaign CAMPAIGN_DIR] [--jobs 2]

Writes BENCH_DIR/bench.json (every number) and BENCH_DIR/bench.md (tables, targets met or
missed by how much).  Sections:

1. MD throughput (atom-steps per second), rho = 1.4, N = 4096, growth to phi = 0.85 and
   relaxation there, one core: the contact law by the project's pair_style disk/hooke
   (PAIR=disk) against LAMMPS' pair_style granular (PAIR=granular, the settings before the
   plugin), both with the project's speed settings (fix adapt every ADAPT_EVERY steps, skin
   0.1, neighbor lists rebuilt when needed), and a naive baseline of the same physics
   (granular, diameters updated and lists rebuilt every step, LAMMPS' default skin 0.3).
   Every relaxation starts from the same restart.  Pure MD rates come from LAMMPS' own
   "Loop time" of every `run` (setup, checkpoints and dumps excluded); whole-run rates from
   the wall time of the run; LAMMPS' timing breakdown (Pair, Neigh, Comm, Output, Modify,
   Other) summed over the runs, and the time outside the MD loops (setup of every `run`,
   checkpoints, energy measurements).
2. Convergence of the speed settings: the relaxation from one restart with the project's
   settings, with the baseline's (skin, rebuild) and with half the time step, compared on
   <delta>, z, p and chi(t); the growth setting ADAPT_EVERY (10 against 1) over seeds.
3. Campaign cost of restart branching (from a finished scan campaign's own records): the
   atom-steps it spent against one growth per run.
4. Analysis throughput on a 32768-disk frame (contacts, rattlers, overlaps, pressure, g_+)
   against an MDAnalysis distance_array baseline; a relaxation series against the time
   LAMMPS took to write it.
5. Cost per atom-step against N (tiled copies of one packing) and MPI ranks 1 and 2, and
   the largest system (N = 32768 at full size) on 2 ranks with both pair styles.
6. Whole-campaign wall time (a finished quick campaign, --campaign, and optionally the same
   campaign made with the other pair style, --reference-campaign).
7. What two cores give: the relaxation of the largest tiled packing (t = 1 t_u) on 1 rank, on
   2 ranks and as two independent 1-rank runs at once (the 2-rank efficiency that make
   estimate uses).
8. The pair style alone: disk/hooke against granular in an input with nothing else (pair
   style, fix nve, neighbor list) on section 2's jammed packing, interleaved repeats; the
   forces of both at the first step.
9. The early stop (U_PLATEAU = 1e-3) against the full relaxation, side by side from the same
   restarts of one growth near phi_c (the quick preset's physics): verdicts, statics,
   atom-steps and wall time.
10. The certified jamming point (probes near rest, the refinement by regrowth to PHI_TOL, the
   statics points) against the grid scan of the same packings, in atom-steps per packing
   from two finished campaigns' records (``--only certified_cost``).

11. The analysis of any dump (``python -m analysis DUMP``) against a 30-line cKDTree baseline
   that finds the same contacts and rattlers, side by side on 2D bidisperse random disks at
   phi = 0.86 from N = 1,024 to 1,048,576 (``--only any_dump``): wall time and peak memory of
   each, in its own process, and the contacts and rattlers of both.

``--only mpi|pair_only|early_stop|any_dump`` runs section 7, 8, 9 or 11 alone (with the
growths it needs) into <name>.json and <name>.md.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import re
import shutil
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np

from analysis.core import record as space
from analysis.core.files import write_atomic
from workflow.plugin import ensure_built
from analysis.core.provenance import provenance
from workflow.run import lammps_executable, run_simulation

__all__ = ["loop_times", "md_rate", "main"]

#: The physics of every benchmark run (rho = 1.4, the paper's k_n, eta_n and time step).
BASE = {"rho": 1.4, "phi0": 0.40, "kn": 4.0e5, "etan": 1.0, "dtfactor": 50, "seed": 1, "t_first": 0.01, "ppd": 8}
#: The project's speed settings and the naive baseline's.
PROJECT = {"adapt_every": 10, "skin": 0.1, "neigh_check": "yes", "pair": "disk"}
NAIVE = {"adapt_every": 1, "skin": 0.3, "neigh_check": "no", "pair": "granular"}
#: The implementations of the contact law compared side by side (section 1, 5).
STYLES = {"disk": {"pair": "disk"}, "granular": {"pair": "granular"}}
#: The settings before the plugin, which the speed-up targets are measured against: pair
#: granular, integrated by fix nve/sphere disc with fix enforce2d (both give trajectories
#: bit-identical to the template's fix nve alone), the template otherwise unchanged.
BEFORE_EDIT = (
    "fix             integrate all nve\n",
    "fix             integrate all nve/sphere disc\nfix             plane all enforce2d\n",
)
#: The speed-up targets of disk/hooke over granular (atom-steps per second).
STYLE_TARGETS = {"growth": 2.0, "relax": 3.5}
#: Sections of LAMMPS' timing breakdown.
SECTIONS = ("Pair", "Neigh", "Comm", "Output", "Modify", "Other")
_SECTION_ROW = re.compile(r"^(Pair|Neigh|Comm|Output|Modify|Other)\s+\|([^|]*)\|([^|]*)\|")
#: Sizes of the benchmark systems: "full" for make bench, "tiny" for the tests of this code.
SIZES = {
    "full": {
        "md_N": 4096,
        "md_tmax": 1.0,
        "adapt_N": 256,
        "adapt_seeds": (1, 2, 3),
        "adapt_tmax": 100.0,
        "adapt_gr": 1e-2,
        "base_N": 2048,
        "small_N": 1024,
        "tiles": (1, 2, 3, 4),
        "scaling_tmax": 0.1,
        "conv_tmax": 5.0,
        "pair_only_steps": 50000,
        "early_N": 1024,
        "early_phis": (0.8435, 0.844, 0.8445, 0.847, 0.853),
        "early_tmax": 100.0,
        "early_gr": 1e-2,
        "dump_N": (1024, 4096, 16384, 65536, 262144, 1048576),
        "dump_repeats": 3,
    },
    "tiny": {
        "md_N": 64,
        "md_tmax": 0.05,
        "adapt_N": 32,
        "adapt_seeds": (1, 2),
        "adapt_tmax": 0.05,
        "adapt_gr": 0.1,
        "base_N": 32,
        "small_N": 16,
        "tiles": (1, 2),
        "scaling_tmax": 0.02,
        "conv_tmax": 0.05,
        "pair_only_steps": 100,
        "early_N": 64,
        "early_phis": (0.86, 0.88),
        "early_tmax": 3.0,
        "early_gr": 0.1,
        "dump_N": (256, 1024),
        "dump_repeats": 1,
    },
}
#: Area fraction of the convergence check: a packing well above phi_c, whose relaxation is
#: not chaotic, so that settings can be compared on one trajectory.
CONV_PHI = 0.88
#: chi(t) is compared where the reference's chi exceeds this (the decay, Eq. 11).
CHI_DECAY = 1e-2
_LOOP = re.compile(r"^Loop time of (\S+) on (\d+) procs for (\d+) steps with (\d+) atoms")


def loop_times(log) -> list[tuple[float, int, int, int]]:
    """(seconds, procs, steps, atoms) of every `run` in a LAMMPS log."""
    out = []
    for line in Path(log).read_text().splitlines():
        m = _LOOP.match(line)
        if m:
            out.append((float(m.group(1)), int(m.group(2)), int(m.group(3)), int(m.group(4))))
    return out


def md_rate(log, first: int = 0) -> dict:
    """Atom-steps per second of the MD loops of a log (runs from index ``first`` on)."""
    runs = [r for r in loop_times(log) if r[2] > 0][first:]
    seconds = sum(r[0] for r in runs)
    atom_steps = sum(r[2] * r[3] for r in runs)
    return {
        "seconds": seconds,
        "atom_steps": atom_steps,
        "rate": atom_steps / seconds if seconds > 0 else float("nan"),
        "runs": len(runs),
    }


def timing_breakdown(log) -> dict:
    """Seconds per section of LAMMPS' timing breakdown (average over ranks), summed over the
    runs of a log that printed one (``timing = yes``), and the loop time of those runs."""
    out = {k: 0.0 for k in SECTIONS}
    printed = 0
    for line in Path(log).read_text().splitlines():
        m = _SECTION_ROW.match(line)
        if m:
            out[m.group(1)] += float(m.group(3))
            printed += m.group(1) == "Pair"
    out["runs_with_breakdown"] = printed
    return out


REUSED: list[str] = []


def _run(out: Path, values: dict, ranks: int = 1, template=None) -> dict:
    """A run of the template (reused if already complete) with its rates."""
    if (out / "run.json").exists():
        record = space.read_run(out)
        REUSED.append(str(out))
    else:
        record = run_simulation(out, values, ranks=ranks, quiet=True, **({"template": template} if template else {}))
    md = md_rate(out / "log.lammps")
    return {
        "folder": str(out),
        "wall_seconds": record["wall_seconds"],
        "atom_steps": record["atom_steps"],
        "whole_run_rate": record["atom_steps"] / record["wall_seconds"],
        "md": md,
        "ranks": ranks,
        "stop_reason": record["status"]["stop_reason"],
        "pair": record["params"]["pair"],
        "timing": timing_breakdown(out / "log.lammps"),
        "outside_loops_seconds": record["wall_seconds"] - sum(r[0] for r in loop_times(out / "log.lammps")),
    }


def _analyse(folder) -> dict:
    from analysis.run.run_analysis import analyse_run

    path = Path(folder) / "result.json"
    if path.exists():
        return space.read_result(path).data
    return analyse_run(folder)


def _rel(a, b) -> float:
    return abs(a - b) / abs(b) if b else float("nan")


# ---- 1 + 2: MD throughput and convergence of the relaxation settings -------------------------
def before_template(out: Path) -> Path:
    """The template with the integration of before the plugin (BEFORE_EDIT), in ``out``."""
    from workflow.render import inline_stages
    from workflow.run import TEMPLATE

    text = inline_stages(TEMPLATE.read_text(), TEMPLATE)  # one file: renders on its own
    if text.count(BEFORE_EDIT[0]) != 1:
        raise RuntimeError(f"{TEMPLATE}: the integrator line {BEFORE_EDIT[0]!r} is not there once")
    path = out / "template-before.lmp"
    out.mkdir(parents=True, exist_ok=True)
    path.write_text(text.replace(*BEFORE_EDIT))
    return path


def md_throughput(out: Path, n: int = 4096, phi: float = 0.85, gr: float = 5e-2, tmax: float = 1.0) -> dict:
    """Growth to phi and relaxation at phi, one core: disk/hooke against granular (the same
    template), the settings before the plugin and the naive baseline; every relaxation from
    the disk growth's restart."""
    growth = {**BASE, "N": n, "gr": gr, "phi": phi, "branch_phis": str(phi), "timing": "yes"}
    rec = {"N": n, "phi": phi, "gr": gr, "relax_tmax": tmax}
    before = before_template(out)
    variants = {
        "project": (PROJECT, None),
        "granular": (PROJECT | STYLES["granular"], None),
        "before": (PROJECT | STYLES["granular"], before),
        "naive": (NAIVE, before),
    }
    for name, (settings, template) in variants.items():
        rec[f"growth_{name}"] = _run(out / f"growth-{name}", growth | settings, template=template)
    restart = space.restart_file(out / "growth-project", phi)
    relax = {**BASE, "N": n, "gr": gr, "phi": phi, "restart_in": str(restart), "tmax": tmax, "timing": "yes"}
    for name, (settings, template) in variants.items():
        rec[f"relax_{name}"] = _run(out / f"relax-{name}", relax | settings, template=template)
    for stage in ("growth", "relax"):
        p, g, old, b = (rec[f"{stage}_{k}"] for k in ("project", "granular", "before", "naive"))
        rec[f"{stage}_speedup_md"] = p["md"]["rate"] / b["md"]["rate"]
        rec[f"{stage}_speedup_wall"] = b["wall_seconds"] / p["wall_seconds"]
        # the pair style alone: same template, same settings, same start
        rec[f"{stage}_style_speedup_md"] = p["md"]["rate"] / g["md"]["rate"]
        rec[f"{stage}_style_speedup_wall"] = p["whole_run_rate"] / g["whole_run_rate"]
        # against the settings before the plugin (the targets)
        rec[f"{stage}_before_speedup_md"] = p["md"]["rate"] / old["md"]["rate"]
        rec[f"{stage}_before_speedup_wall"] = p["whole_run_rate"] / old["whole_run_rate"]
    return rec


def relax_convergence(out: Path, restart: Path, n: int, phi: float, tmax: float) -> dict:
    """One jammed packing relaxed from the same restart with the project's settings, the
    baseline's (skin 0.3, rebuild every step), half and twice the time step."""
    relax = {**BASE, "N": n, "gr": 5e-2, "phi": phi, "restart_in": str(restart), "tmax": tmax}
    variants = {
        "project": PROJECT,
        "naive": NAIVE,
        "project_half_dt": PROJECT | {"dtfactor": 100},
        "project_double_dt": PROJECT | {"dtfactor": 25},
    }
    runs = {name: _run(out / f"conv-{name}", relax | settings) for name, settings in variants.items()}
    rec = {
        "N": n,
        "phi": phi,
        "tmax": tmax,
        "double_dt_speedup": runs["project"]["wall_seconds"] / runs["project_double_dt"]["wall_seconds"],
    }
    results = {name: _analyse(out / f"conv-{name}") for name in variants}
    conv = {}
    ref = results["project"]
    for name in ("naive", "project_half_dt", "project_double_dt"):
        other = results[name]
        row = {q: _rel(ref["static"][q], other["static"][q]) for q in ("mean_overlap", "z", "pressure")}
        t_a, c_a = (np.array(ref["relaxation"][k]) for k in ("time", "chi"))
        t_b, c_b = (np.array(other["relaxation"][k]) for k in ("time", "chi"))
        # chi at the checkpoints both runs share, over the decay (chi > CHI_DECAY of the
        # reference); later chi is the ratio of two tiny, oscillating energies
        pairs = [
            (c_a[k], c_b[np.isclose(t_b, t, rtol=1e-6)][0])
            for k, t in enumerate(t_a)
            if t > 0 and np.any(np.isclose(t_b, t, rtol=1e-6))
        ]
        decay = [abs(a / b - 1) for a, b in pairs if a > CHI_DECAY]
        row["chi_max_rel"] = float(max(decay)) if decay else float("nan")
        row["chi_points"] = len(decay)
        row["chi_max_abs_all"] = float(max(abs(a - b) for a, b in pairs)) if pairs else float("nan")
        conv[f"project_vs_{name}"] = row
    rec["rows"] = conv
    rec["static_project"] = {q: ref["static"][q] for q in ("mean_overlap", "z", "pressure", "K_over_U")}
    return rec


def adapt_convergence(
    out: Path, seeds=(1, 2, 3, 4), n: int = 256, phi: float = 0.87, gr: float = 1e-2, tmax: float = 100.0, jobs: int = 2
) -> dict:
    """ADAPT_EVERY 10 against 1 (all else the project's), over seeds: final statistics."""
    jobs_list = []
    for every in (10, 1):
        for seed in seeds:
            values = {**BASE, **PROJECT, "N": n, "gr": gr, "phi": phi, "seed": seed, "adapt_every": every, "tmax": tmax}
            jobs_list.append((every, seed, out / f"adapt-{every}" / f"seed-{seed}", values))
    with ThreadPoolExecutor(max_workers=jobs) as pool:
        list(pool.map(lambda j: _run(j[2], j[3]), jobs_list))
    rec = {"N": n, "phi": phi, "gr": gr, "seeds": list(seeds)}
    for q in ("mean_overlap", "z", "pressure"):
        stats = {}
        for every in (10, 1):
            vals = np.array([_analyse(j[2])["static"][q] for j in jobs_list if j[0] == every])
            stats[every] = (float(vals.mean()), float(vals.std(ddof=1) / math.sqrt(len(vals))))
        (m10, e10), (m1, e1) = stats[10], stats[1]
        rec[q] = {
            "adapt_10": stats[10],
            "adapt_1": stats[1],
            "rel_diff": (m10 - m1) / m1 if m1 else float("nan"),
            "rel_err": math.hypot(e10, e1) / abs(m1) if m1 else float("nan"),
        }
    return rec


# ---- 3: campaign cost of restart branching ---------------------------------------------------
def branching_cost(campaign: Path) -> dict:
    """Atom-steps of a scan/branched campaign against one growth per relaxation.

    Unbranched, every relaxation would need its own growth from phi0 to its phi; that
    growth's length is the step at which the branched growth wrote the branch
    (branches.dat), so the comparison is exact in atom-steps.
    """
    growth_steps, relax_steps, unbranched, walls = 0, 0, 0, 0.0
    n_growths = n_relax = 0
    unused = []
    for growth in space.find(campaign, "growth"):
        rec = json.loads(growth.read_text())
        n = rec["params"]["N"]
        seed_dir = growth.parent.parent
        runs = [run / "run.json" for run in space.scan_runs(seed_dir / "scan.json") if (run / "run.json").is_file()]
        if not runs:
            unused.append(str(growth.parent))  # grown, never branched (a dropped seed)
            continue
        growth_steps += rec["atom_steps"]
        walls += rec["wall_seconds"]
        n_growths += 1
        branch_step = {}
        for line in (growth.parent / "branches.dat").read_text().splitlines():
            parts = line.split()
            if parts and not line.startswith("#"):
                branch_step[float(parts[2])] = int(parts[0])
        for run_json in runs:
            run = json.loads(run_json.read_text())
            if run.get("failed"):
                continue
            relax_steps += run["atom_steps"]
            walls += run["wall_seconds"]
            unbranched += run["atom_steps"] + branch_step[float(run["params"]["phi"])] * n
            n_relax += 1
    branched = growth_steps + relax_steps
    # the span of the campaign's runs (first growth start to last result), against the sum of
    # the runs' own wall times: how busy the cores were
    starts = [p.stat().st_mtime - json.loads(p.read_text())["wall_seconds"] for p in space.find(campaign, "growth")]
    ends = [p.stat().st_mtime for p in space.find(campaign, "result")]
    span = max(ends) - min(starts) if starts and ends else float("nan")
    return {
        "campaign": str(campaign),
        "growths": n_growths,
        "relaxations": n_relax,
        "unused_growths": unused,
        "span_seconds": span,
        "busy_cores": walls / span if span == span else float("nan"),
        "atom_steps_branched": branched,
        "atom_steps_growth": growth_steps,
        "atom_steps_relaxation": relax_steps,
        "atom_steps_unbranched": unbranched,
        "ratio": unbranched / branched if branched else float("nan"),
        "lammps_wall_seconds_branched": walls,
    }


def _campaign_pair(campaign: Path) -> str:
    config = space.campaign_file(campaign, "config")
    words = dict(l.split("=", 1) for l in config.read_text().split() if "=" in l) if config.exists() else {}
    return words.get("PAIR", "granular")  # campaigns from before the plugin had no PAIR


def campaign_wall(rows: list) -> list:
    """One row per campaign: its pair style, relaxations, span and summed LAMMPS wall time."""
    keep = ("campaign", "relaxations", "span_seconds", "lammps_wall_seconds_branched", "source")
    return [{k: row[k] for k in keep} | {"pair": row.get("pair") or _campaign_pair(row["campaign"])} for row in rows]


def reference_wall(path: Path) -> dict:
    """The other campaign of section 6: a campaign folder, measured now, or the branching
    section of an earlier bench.json (its numbers as that bench measured them)."""
    if path.suffix == ".json":
        old = json.loads(path.read_text())
        br = old["branching"]
        return br | {
            "pair": "granular",
            "source": f"{path} (commit {old['provenance'].get('git_commit', '?')[:10]}), not side by side",
        }
    return branching_cost(path) | {"source": "this bench"}


# ---- 4 + 5: tiled packings, analysis throughput, cost against N and ranks ---------------------
def tile(restart: Path, k: int, out: Path) -> Path:
    """A k x k periodic copy of a 2D restart (LAMMPS replicate), as a new restart."""
    out.parent.mkdir(parents=True, exist_ok=True)
    if not out.exists():
        script = (
            f"plugin load {ensure_built()}\nread_restart {restart.resolve()}\n"
            f"replicate {k} {k} 1\nwrite_restart {out.resolve()}\n"
        )
        subprocess.run(
            lammps_executable() + ["-log", "none", "-echo", "none", "-nocite"],
            input=script,
            text=True,
            check=True,
            capture_output=True,
        )
    return out


def _analysis_timings(frame, kn, etan, repeats=3) -> dict:
    from analysis.run.contacts import contact_statistics, find_contacts, remove_rattlers
    from analysis.run.rdf import first_peak, scaled_rdf

    def project():
        stats = contact_statistics(frame, kn, etan)
        contacts = find_contacts(frame.pos, frame.radius, frame.box)
        keep, _ = remove_rattlers(frame.n, contacts.i, contacts.j)
        centres, g = scaled_rdf(frame.pos, frame.radius, frame.box, mask=keep)
        return stats, first_peak(centres, g)[0]

    def baseline():
        from MDAnalysis.lib.distances import distance_array

        box = np.array([frame.box[0], frame.box[1], 1e3, 90, 90, 90], dtype=np.float64)
        pos = np.column_stack([frame.pos, np.zeros(frame.n)])
        n_contacts, overlap_sum = 0, 0.0
        rows = 4096  # in blocks, to bound the memory of the n x n matrix
        for a in range(0, frame.n, rows):
            d = distance_array(pos[a : a + rows], pos, box=box)
            s = frame.radius[a : a + rows, None] + frame.radius[None, :]
            idx = np.arange(a, min(a + rows, frame.n))
            mask = (d < s) & (idx[:, None] < np.arange(frame.n)[None, :])
            n_contacts += int(mask.sum())
            overlap_sum += float((s - d)[mask].sum())
        return n_contacts, overlap_sum

    out = {}
    for name, fn in (("project", project), ("mdanalysis_distance_array", baseline)):
        times = []
        for _ in range(repeats if name == "project" else 1):
            start = time.perf_counter()
            value = fn()
            times.append(time.perf_counter() - start)
        out[name] = {"seconds": min(times), "repeats": len(times)}
        if name == "project":
            stats, g_plus = value
            out["check"] = {"n_contacts_all": stats["n_contacts_all"], "z": stats["z"], "g_plus": g_plus}
        else:
            out["check"]["baseline_n_contacts"] = value[0]
    out["speedup"] = out["mdanalysis_distance_array"]["seconds"] / out["project"]["seconds"]
    return out


def scaling(
    out: Path,
    base_n: int = 2048,
    phi: float = 0.85,
    gr: float = 5e-2,
    tiles=(1, 2, 3, 4),
    small_n: int = 1024,
    tmax: float = 0.1,
) -> dict:
    """Cost per atom-step against N (tiles of one packing) and ranks; analysis timings."""
    rec = {"base_N": base_n, "phi": phi, "points": []}
    growths = {}
    for n0 in (small_n, base_n):  # the small one also goes on to CONV_PHI (section 2)
        top = CONV_PHI if n0 == small_n else phi
        growths[n0] = _run(
            out / f"scaling-growth-{n0}",
            {
                **BASE,
                **PROJECT,
                "N": n0,
                "gr": gr,
                "phi": top,
                "branch_phis": f"{phi} {top}" if top != phi else str(phi),
            },
        )
    cases = (
        [(small_n, 1, 1, "disk")]
        + [(base_n, k, 1, "disk") for k in tiles]
        + [(base_n, tiles[-1], 2, style) for style in (*STYLES, "before")]
    )
    before = before_template(out)
    for n0, k, ranks, style in cases:
        restart = space.restart_file(growths[n0]["folder"], phi)
        tiled = tile(restart, k, out / "tiles" / f"N{n0}x{k}.bin") if k > 1 else restart
        n = n0 * k * k
        suffix = "" if style == "disk" else f"-{style}"
        run = _run(
            out / f"scaling-N{n}-np{ranks}{suffix}",
            {
                **BASE,
                **PROJECT,
                **STYLES.get(style, STYLES["granular"]),
                "N": n,
                "gr": gr,
                "phi": phi,
                "restart_in": str(tiled),
                "tmax": tmax,
                "ppd": 1,
            },
            ranks=ranks,
            template=before if style == "before" else None,
        )
        rec["points"].append(
            {
                "N": n,
                "ranks": ranks,
                "pair": style,
                "md_rate": run["md"]["rate"],
                "ns_per_atom_step": 1e9 / run["md"]["rate"],
                "folder": run["folder"],
            }
        )
    # analysis throughput: the largest tiled frame, and a whole relaxation series
    largest = [p for p in rec["points"] if p["ranks"] == 1 and p["pair"] == "disk"][-1]
    from analysis.core.dumps import frame_data, open_dump

    dump = Path(largest["folder"]) / "dump.final.lammpstrj"
    universe = open_dump(dump)
    frame = frame_data(universe.trajectory[0], dump, n_atoms=universe.atoms.n_atoms, trajectory=universe.trajectory)
    rec["analysis_frame"] = {"N": frame.n} | _analysis_timings(frame, BASE["kn"], BASE["etan"])
    return rec


def mpi_ceiling(out: Path, restart: Path, n: int, tmax: float, phi: float = 0.85, gr: float = 5e-2) -> dict:
    """What two cores give at all: the relaxation of one tiled packing (N disks) on 1 rank
    alone, on 2 ranks, and as two independent 1-rank runs at the same time (the machine's
    ceiling for two processes: shared memory bandwidth, caches, a shared host).  The 2-rank
    efficiency against that ceiling is the part that MPI settings could still win."""
    values = {
        **BASE,
        **PROJECT,
        "N": n,
        "gr": gr,
        "phi": phi,
        "restart_in": str(restart),
        "tmax": tmax,
        "ppd": 1,
        "timing": "yes",
    }
    one = _run(out / f"mpi-N{n}-np1", values)
    two = _run(out / f"mpi-N{n}-np2", values, ranks=2)
    with ThreadPoolExecutor(2) as pool:  # two runs at once, each on one rank
        pair = list(pool.map(lambda k: _run(out / f"mpi-N{n}-np1-concurrent{k}", values), (1, 2)))
    r1, r2 = one["md"]["rate"], two["md"]["rate"]
    both = sum(r["md"]["rate"] for r in pair)
    return {
        "N": n,
        "tmax": tmax,
        "rate_1_rank": r1,
        "rate_2_ranks": r2,
        "rate_two_1_rank_runs": both,
        "efficiency_2_ranks": r2 / (2 * r1),
        "ceiling_two_processes": both / (2 * r1),
        "efficiency_against_ceiling": r2 / both,
        "comm_share_2_ranks": (
            two["timing"]["Comm"] / sum(two["timing"].values()) if sum(two["timing"].values()) else float("nan")
        ),
        "folders": [one["folder"], two["folder"]] + [r["folder"] for r in pair],
    }


def mpi_markdown(mc: dict) -> list[str]:
    return [
        "",
        "## 7. What two cores give: MPI against two independent runs",
        "",
        f"The relaxation of one packing of N = {mc['N']} (tiled, t = {mc['tmax']:g}), "
        "measured in one invocation: on 1 rank alone, on 2 ranks, and as two independent "
        "1-rank runs at once (the ceiling of two processes on this machine).",
        "",
        "| | atom-steps/s | per core against 1 rank alone |",
        "|---|---|---|",
        f"| 1 rank alone | {mc['rate_1_rank']:.3e} | 1 |",
        f"| 2 ranks | {mc['rate_2_ranks']:.3e} | {mc['efficiency_2_ranks']:.2f} |",
        f"| two 1-rank runs at once (sum) | {mc['rate_two_1_rank_runs']:.3e} | {mc['ceiling_two_processes']:.2f} |",
        "",
        f"2-rank efficiency {mc['efficiency_2_ranks']:.2f} (target 0.85: "
        f"{_verdict(mc['efficiency_2_ranks'] >= 0.85)}); against the ceiling of two "
        f"processes {mc['efficiency_against_ceiling']:.2f}; Comm is "
        f"{100 * mc['comm_share_2_ranks']:.0f} % of the 2-rank loop time.",
    ]


def relaxation_series_timing(folder: Path) -> dict:
    """run_analysis of a relaxation run against the wall time LAMMPS took for it."""
    from analysis.run.run_analysis import analyse_run

    record = space.read_run(folder)
    start = time.perf_counter()
    result = analyse_run(folder)
    seconds = time.perf_counter() - start
    return {
        "folder": str(folder),
        "frames": len(result["relaxation"]["time"]),
        "N": record["params"]["N"],
        "analysis_seconds": seconds,
        "lammps_seconds": record["wall_seconds"],
        "ratio": seconds / record["wall_seconds"],
    }


# ---- 8: the pair style alone, in a pair-only input ------------------------------------------
#: The pair-only throughput target of disk/hooke over granular (issue: at least 4x).
PAIR_ONLY_TARGET = 4.0


def _pair_only_input(restart: Path, style: str, dt: float, steps: int, forces: Path) -> str:
    from tests.tools.contact_law import contact_law_commands

    law = contact_law_commands(BASE["kn"], BASE["etan"], style)
    plugin = f"plugin load {Path(ensure_built()).resolve()}"  # the restart names disk/hooke
    law = [c for c in law if not c.startswith("plugin load")]
    return "\n".join(
        [
            plugin,
            "comm_modify vel yes",
            f"read_restart {Path(restart).resolve()}",
            *law,
            f"neighbor {PROJECT['skin']} bin",
            "neigh_modify every 1 delay 0 check yes",
            "fix integrate all nve",
            f"timestep {dt!r}",
            "thermo 0",
            "run 0",
            f"write_dump all custom {forces} id fx fy modify sort id format float %.17g",
            f"run {steps}",
            "",
        ]
    )


def pair_only(out: Path, restart: Path, n: int, phi: float, steps: int, repeats: int = 3) -> dict:
    """disk/hooke against granular with nothing but the pair style, fix nve and the neighbor
    list (no fix adapt, checkpoints or output), on one jammed packing: the forces of both at
    its first step, and the MD rate and Pair-section rate of ``repeats`` runs of each,
    interleaved (disk, granular, disk, ...) so that both see the same machine."""
    from analysis.core.params import time_step, validate

    dt = time_step(validate({**BASE, **PROJECT, "N": n, "phi": phi}))
    out.mkdir(parents=True, exist_ok=True)
    rates = {style: [] for style in STYLES}
    pair_rates = {style: [] for style in STYLES}
    for k in range(repeats):
        for style in STYLES:
            folder = out / f"{style}-{k}"
            folder.mkdir(exist_ok=True)
            (folder / "in.lammps").write_text(_pair_only_input(restart, style, dt, steps, Path("forces.txt")))
            subprocess.run(
                lammps_executable() + ["-in", "in.lammps", "-log", "log.lammps", "-screen", "none"],
                cwd=folder,
                check=True,
                capture_output=True,
            )
            seconds, _, nsteps, atoms = loop_times(folder / "log.lammps")[-1]
            rates[style].append(nsteps * atoms / seconds)
            pair = _last_pair_seconds(folder / "log.lammps")
            pair_rates[style].append(nsteps * atoms / pair if pair > 0 else float("nan"))
    forces = {style: np.loadtxt(out / f"{style}-0" / "forces.txt", skiprows=9) for style in STYLES}
    f_disk, f_gran = forces["disk"][:, 1:], forces["granular"][:, 1:]
    rec = {
        "N": n,
        "phi": phi,
        "steps": steps,
        "repeats": repeats,
        "dt": dt,
        "force_max_rel_diff": float(np.max(np.abs(f_disk - f_gran)) / np.max(np.abs(f_gran))),
        "rates": rates,
        "pair_rates": pair_rates,
    }
    med = {style: float(np.median(v)) for style, v in rates.items()}
    pmed = {style: float(np.median(v)) for style, v in pair_rates.items()}
    rec |= {
        "rate_disk": med["disk"],
        "rate_granular": med["granular"],
        "speedup_md": med["disk"] / med["granular"],
        "speedup_pair_section": pmed["disk"] / pmed["granular"],
        "speedups_md": [a / b for a, b in zip(rates["disk"], rates["granular"])],
    }
    return rec


def _last_pair_seconds(log: Path) -> float:
    """The Pair row's average time of the last timing breakdown in a log."""
    last = float("nan")
    for line in Path(log).read_text().splitlines():
        m = _SECTION_ROW.match(line)
        if m and m.group(1) == "Pair":
            last = float(m.group(3))
    return last


def pair_only_markdown(po: dict) -> list[str]:
    return [
        "",
        "## 8. The pair style alone",
        "",
        f"One jammed packing (N = {po['N']}, phi = {po['phi']}, rho = 1.4) in an input with "
        "nothing but the pair style, fix nve and the neighbor list (skin 0.1), "
        f"{po['steps']} steps, {po['repeats']} runs of each style interleaved (medians; "
        "MD rate from LAMMPS' loop time, Pair from its timing breakdown).  The forces of "
        f"the two styles at the first step differ by at most {po['force_max_rel_diff']:.1e} "
        "of the largest force.",
        "",
        "| | disk/hooke | granular | disk/granular |",
        "|---|---|---|---|",
        f"| MD rate [atom-steps/s] | {po['rate_disk']:.3e} | {po['rate_granular']:.3e} | {po['speedup_md']:.2f} |",
        f"| Pair section alone | | | {po['speedup_pair_section']:.2f} |",
        "",
        f"Each repeat's MD ratio: {', '.join(f'{r:.2f}' for r in po['speedups_md'])}.  "
        f"Target {PAIR_ONLY_TARGET:g}x: {_verdict(po['speedup_md'] >= PAIR_ONLY_TARGET)}.",
    ]


# ---- 9: the early stop on the U plateau, side by side with the full relaxation ---------------
#: The early stop measured (U_PLATEAU): the verdict's own plateau tolerance.
EARLY_RTOL = 1e-3
#: The statics compared between the early-stopped and the full relaxation, and the relative
#: tolerance they must agree to (section 2's target for the speed settings).
EARLY_STATICS = ("z", "mean_overlap", "pressure")
EARLY_STATICS_RTOL = 1e-2


def early_stop(out: Path, n: int, phis, tmax: float, gr: float = 1e-2, seed: int = 1) -> dict:
    """The relaxation of each branch in ``phis`` of one growth (the quick preset's physics:
    g_r = 1e-2, phi0 = 0.40) to the paper's criterion K/U < 1e-6 or TMAX, and with the early
    stop U_PLATEAU = EARLY_RTOL, side by side (full, early, full, ...): verdicts, the statics
    and the atom-steps and wall time each took."""
    top = max(phis)
    growth = _run(
        out / f"early-growth-{n}",
        {**BASE, **PROJECT, "N": n, "gr": gr, "seed": seed, "phi": top, "branch_phis": " ".join(map(str, phis))},
    )
    rows = []
    for phi in phis:
        restart = space.restart_file(growth["folder"], phi)
        relax = {
            **BASE,
            **PROJECT,
            "N": n,
            "gr": gr,
            "seed": seed,
            "phi": phi,
            "restart_in": str(restart),
            "tmax": tmax,
        }
        runs = {
            name: _run(out / f"early-{name}-{phi}", relax | {"u_plateau": u})
            for name, u in (("full", 0.0), ("early", EARLY_RTOL))
        }
        res = {name: _analyse(run["folder"]) for name, run in runs.items()}
        row = {
            "phi": phi,
            **{
                f"{name}_{key}": runs[name][key]
                for name in runs
                for key in ("atom_steps", "wall_seconds", "stop_reason")
            },
        }
        row |= {f"{name}_jammed": res[name]["verdict"] == "jammed" for name in runs}
        row |= {f"{name}_verdict": res[name]["verdict"] for name in runs}
        row |= {f"{name}_t_end": res[name]["t_relax"] for name in runs}
        row |= {f"dev_{q}": _rel(res["early"]["static"][q], res["full"]["static"][q]) for q in EARLY_STATICS}
        rows.append(row)
    full = sum(r["full_atom_steps"] for r in rows)
    early = sum(r["early_atom_steps"] for r in rows)
    return {
        "N": n,
        "gr": gr,
        "seed": seed,
        "tmax": tmax,
        "rtol": EARLY_RTOL,
        "statics_rtol": EARLY_STATICS_RTOL,
        "rows": rows,
        "growth_atom_steps": growth["atom_steps"],
        "atom_steps_full": full,
        "atom_steps_early": early,
        "wall_full": sum(r["full_wall_seconds"] for r in rows),
        "wall_early": sum(r["early_wall_seconds"] for r in rows),
        "verdicts_same": all(r["full_jammed"] == r["early_jammed"] for r in rows),
        "statics_within": all(
            r[f"dev_{q}"] <= EARLY_STATICS_RTOL for r in rows for q in EARLY_STATICS if r["full_jammed"]
        ),
    }


def early_stop_markdown(es: dict) -> list[str]:
    lines = [
        "",
        "## 9. The early stop on the U plateau against the full relaxation",
        "",
        f"One growth (N = {es['N']}, rho = 1.4, g_r = {es['gr']:g}, seed {es['seed']}); each "
        f"branch relaxed from the same restart to K/U < 1e-6 or t = {es['tmax']:g} (full) and "
        f"with U_PLATEAU = {es['rtol']:g} (early), side by side.  Statics: relative "
        f"difference of the early stop from the full run (rattlers removed; tolerance "
        f"{es['statics_rtol']:g} for jammed runs).",
        "",
        "| phi | full: stop, t | early: stop, t | verdicts | atom-steps saved | wall saved | "
        + " | ".join(f"d {q}" for q in EARLY_STATICS)
        + " |",
        "|---|---|---|---|---|---|" + "---|" * len(EARLY_STATICS),
    ]
    for r in es["rows"]:
        saved = 1 - r["early_atom_steps"] / r["full_atom_steps"]
        wall = 1 - r["early_wall_seconds"] / r["full_wall_seconds"]
        lines.append(
            f"| {r['phi']} | {r['full_stop_reason']}, {r['full_t_end']:.3g} | "
            f"{r['early_stop_reason']}, {r['early_t_end']:.3g} | {r['full_verdict']} / "
            f"{r['early_verdict']} | {100 * saved:.0f} % | {100 * wall:.0f} % | "
            + " | ".join(f"{r[f'dev_{q}']:.1e}" for q in EARLY_STATICS)
            + " |"
        )
    total = 1 - es["atom_steps_early"] / es["atom_steps_full"]
    with_growth = 1 - (
        (es["atom_steps_early"] + es["growth_atom_steps"]) / (es["atom_steps_full"] + es["growth_atom_steps"])
    )
    lines += [
        "",
        f"Relaxations: {100 * total:.0f} % of the atom-steps saved "
        f"({100 * with_growth:.0f} % with the growth), "
        f"{100 * (1 - es['wall_early'] / es['wall_full']):.0f} % of the wall time; "
        f"verdicts the same: {_verdict(es['verdicts_same'])}; statics within "
        f"{es['statics_rtol']:g}: {_verdict(es['statics_within'])}.",
    ]
    return lines


# ---- report -----------------------------------------------------------------------------------
def _verdict(ok: bool) -> str:
    return "met" if ok else "**missed**"


def write_markdown(rec: dict, path: Path):
    md = rec["md_throughput"]
    lines = [
        "# Benchmarks",
        "",
        f"Machine: {rec['provenance']['platform']}; commit "
        f"{rec['provenance'].get('git_commit', '?')}; sizes {rec['size']}; "
        f"{rec['wall_seconds']:.0f} s in all"
        + (
            f" ({rec['runs_reused']} finished runs of an earlier invocation in this folder "
            "reused: their rates are from their own logs)"
            if rec.get("runs_reused")
            else ""
        )
        + ".",
        "",
        "## 1. MD throughput (rho = 1.4, N = %d, phi = %g, one core)" % (md["N"], md["phi"]),
        "",
        "disk: the project's pair_style disk/hooke; granular: LAMMPS' pair_style granular "
        "with the same law and the same template (the pair style alone differs); before: "
        "the settings before the plugin (granular, fix nve/sphere disc and fix enforce2d "
        "instead of fix nve alone: the same trajectories), which the targets are measured "
        "against.  All with the project's settings (adapt every 10 steps, skin 0.1, lists "
        "rebuilt when needed).  naive: before, with adapt and rebuild every step and skin "
        "0.3.  All dt = t_c/50; every relaxation from the same restart.  MD rate from "
        "LAMMPS' loop times; whole-run rate from wall time.",
        "",
        "| stage | disk [atom-steps/s] | granular | before | naive | disk/granular (MD) | "
        "disk/before (MD) | disk/before (whole run) | target | disk/naive (MD) |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for stage in ("growth", "relax"):
        p, g, old, b = (md[f"{stage}_{k}"] for k in ("project", "granular", "before", "naive"))
        s_wall = md[f"{stage}_before_speedup_wall"]
        target = STYLE_TARGETS[stage]
        lines.append(
            f"| {stage} | {p['md']['rate']:.3e} | {g['md']['rate']:.3e} | "
            f"{old['md']['rate']:.3e} | {b['md']['rate']:.3e} | "
            f"{md[f'{stage}_style_speedup_md']:.2f} | "
            f"{md[f'{stage}_before_speedup_md']:.2f} | {s_wall:.2f} | {target:g}x: "
            f"{_verdict(md[f'{stage}_before_speedup_md'] >= target)} | "
            f"{md[f'{stage}_speedup_md']:.2f} |"
        )
    lines += [
        "",
        "Where the time goes (LAMMPS' timing breakdown summed over all runs of each "
        "stage, seconds; outside: wall time of the run not in any MD loop: setup of each "
        "`run`, checkpoints, energy measurements, dumps):",
        "",
        "| stage | variant | " + " | ".join(SECTIONS) + " | outside | wall |",
        "|---|---|" + "---|" * (len(SECTIONS) + 2),
    ]
    for stage in ("growth", "relax"):
        for name in ("project", "granular", "before"):
            r = md[f"{stage}_{name}"]
            t = r["timing"]
            lines.append(
                f"| {stage} | {name} | "
                + " | ".join(f"{t[k]:.2f}" for k in SECTIONS)
                + f" | {r['outside_loops_seconds']:.2f} | {r['wall_seconds']:.2f} |"
            )
    rc = rec["relax_convergence"]
    lines += [
        "",
        "## 2. Convergence of the speed settings",
        "",
        f"One jammed packing (N = {rc['N']}, phi = {rc['phi']}) relaxed from the same "
        f"restart for t = {rc['tmax']:g} (K/U = {rc['static_project']['K_over_U']:.1e} at "
        "the end): relative differences of the project's result from the other settings "
        "(target 1 %):",
        "",
        f"| against | <delta> | z | p | chi(t) where chi > {CHI_DECAY:g} (checkpoints) | "
        "max abs. chi difference, all checkpoints | within 1 % |",
        "|---|---|---|---|---|---|---|",
    ]
    for name, row in rc["rows"].items():
        values = [row["mean_overlap"], row["z"], row["pressure"], row["chi_max_rel"]]
        verdict = "n/a (no contact network)" if any(v != v for v in values) else _verdict(max(values) <= 0.01)
        lines.append(
            f"| {name.removeprefix('project_vs_')} | {row['mean_overlap']:.2e} | "
            f"{row['z']:.2e} | {row['pressure']:.2e} | {row['chi_max_rel']:.2e} "
            f"({row['chi_points']}) | {row['chi_max_abs_all']:.1e} | {verdict} |"
        )
    lines += [
        "",
        f"A twice larger time step (dt = t_c/25) would relax the same time "
        f"{rc['double_dt_speedup']:.2f}x faster (wall); its deviations are in the "
        "row double_dt above (the campaign keeps t_c/50).",
        "",
    ]
    ad = rec["adapt_convergence"]
    lines += [
        "",
        f"Growth: ADAPT_EVERY = 10 against 1, N = {ad['N']}, g_r = {ad['gr']:g}, "
        f"phi = {ad['phi']}, seeds {ad['seeds']} (different packings: the comparison is "
        "statistical):",
        "",
        "| quantity | adapt 10 | adapt 1 | relative difference | its standard error |",
        "|---|---|---|---|---|",
    ]
    for q in ("mean_overlap", "z", "pressure"):
        r = ad[q]
        lines.append(
            f"| {q} | {r['adapt_10'][0]:.4g} ± {r['adapt_10'][1]:.2g} | "
            f"{r['adapt_1'][0]:.4g} ± {r['adapt_1'][1]:.2g} | {r['rel_diff']:+.3f} | "
            f"{r['rel_err']:.3f} |"
        )
    br = rec.get("branching")
    lines += ["", "## 3. Campaign cost of restart branching", ""]
    if br:
        lines += [
            f"Campaign {br['campaign']}: {br['growths']} growths, {br['relaxations']} relaxations.",
            "",
            "| | atom-steps |",
            "|---|---|",
            f"| branched (as run) | {br['atom_steps_branched']:.4e} |",
            f"| of which growth | {br['atom_steps_growth']:.4e} |",
            f"| one growth per run | {br['atom_steps_unbranched']:.4e} |",
            f"| ratio (target 5x) | {br['ratio']:.2f}: {_verdict(br['ratio'] >= 5)} |",
            "",
            f"The runs spanned {br['span_seconds'] / 60:.1f} min and took "
            f"{br['lammps_wall_seconds_branched'] / 60:.1f} min of LAMMPS wall time: "
            f"{br['busy_cores']:.2f} cores busy on average (analysis not counted).",
            "",
        ]
    else:
        lines += ["(no finished campaign given: --campaign)", ""]
    sc = rec["scaling"]
    af = sc["analysis_frame"]
    rs = rec["relaxation_series"]
    lines += [
        "## 4. Analysis throughput",
        "",
        f"One frame of N = {af['N']} disks (contacts, rattlers, overlaps, pressure, g_+): "
        f"{af['project']['seconds']:.3f} s (target 0.2 s: "
        f"{_verdict(af['project']['seconds'] < 0.2)}); MDAnalysis distance_array (contacts "
        f"and overlaps only): {af['mdanalysis_distance_array']['seconds']:.2f} s, "
        f"{af['speedup']:.0f}x slower; both find {af['check']['n_contacts_all']} / "
        f"{af['check']['baseline_n_contacts']} contacts.",
        "",
        f"A relaxation series ({rs['frames']} frames, N = {rs['N']}): analysed in "
        f"{rs['analysis_seconds']:.2f} s, LAMMPS took {rs['lammps_seconds']:.2f} s "
        f"({_verdict(rs['ratio'] < 1)}).",
        "",
        "## 5. Cost per atom-step against N and MPI ranks (tiled copies of one packing, relaxation)",
        "",
        "| N | ranks | pair style | atom-steps/s | ns per atom-step |",
        "|---|---|---|---|---|",
    ]
    for p in sc["points"]:
        lines.append(
            f"| {p['N']} | {p['ranks']} | {p.get('pair', 'granular')} | {p['md_rate']:.3e} | "
            f"{p['ns_per_atom_step']:.1f} |"
        )
    big = {p.get("pair"): p for p in sc["points"] if p["ranks"] > 1}
    if {"disk", "granular", "before"} <= set(big):
        lines += [
            "",
            f"N = {big['disk']['N']} on {big['disk']['ranks']} ranks: disk/hooke "
            f"{big['disk']['md_rate'] / big['granular']['md_rate']:.2f}x the atom-steps "
            f"per second of granular, {big['disk']['md_rate'] / big['before']['md_rate']:.2f}x "
            "those of the settings before the plugin.",
        ]
    cw = rec.get("campaign_wall")
    lines += ["", "## 6. Whole campaign wall time", ""]
    if cw:
        lines += [
            "| campaign | pair style | relaxations | span of the runs [min] | LAMMPS wall, summed [min] | source |",
            "|---|---|---|---|---|---|",
        ]
        for row in cw:
            lines.append(
                f"| {row['campaign']} | {row['pair']} | {row['relaxations']} | "
                f"{row['span_seconds'] / 60:.1f} | "
                f"{row['lammps_wall_seconds_branched'] / 60:.1f} | {row['source']} |"
            )
    else:
        lines += ["(no finished campaign given: --campaign)"]
    if rec.get("mpi_ceiling"):
        lines += mpi_markdown(rec["mpi_ceiling"])
    if rec.get("pair_only"):
        lines += pair_only_markdown(rec["pair_only"])
    if rec.get("early_stop"):
        lines += early_stop_markdown(rec["early_stop"])
    if rec.get("any_dump"):
        lines += any_dump_markdown(rec["any_dump"])
    path.write_text("\n".join(lines) + "\n")


def _mpi_step(out: Path, z: dict) -> dict:
    """Section 7 on the largest tiled packing of section 5 (grown and tiled if missing)."""
    n0, k = z["base_N"], z["tiles"][-1]
    growth = _run(
        out / f"scaling-growth-{n0}", {**BASE, **PROJECT, "N": n0, "gr": 5e-2, "phi": 0.85, "branch_phis": "0.85"}
    )
    tiled = tile(space.restart_file(growth["folder"], 0.85), k, out / "tiles" / f"N{n0}x{k}.bin")
    return mpi_ceiling(out, tiled, n0 * k * k, 10 * z["scaling_tmax"])


def _pair_only_step(out: Path, z: dict) -> dict:
    """Section 8 on section 2's packing (the small growth of section 5 at CONV_PHI)."""
    n0 = z["small_N"]
    growth = _run(
        out / f"scaling-growth-{n0}",
        {**BASE, **PROJECT, "N": n0, "gr": 5e-2, "phi": CONV_PHI, "branch_phis": f"0.85 {CONV_PHI}"},
    )
    return pair_only(
        out / "pair-only", space.restart_file(growth["folder"], CONV_PHI), n0, CONV_PHI, z["pair_only_steps"]
    )


def _early_stop_step(out: Path, z: dict) -> dict:
    return early_stop(out, z["early_N"], z["early_phis"], z["early_tmax"], gr=z["early_gr"])


def certified_cost(campaign: Path, reference: Path) -> dict:
    """Section 10: what the certified search (the grid's probes near rest, the refinement by
    regrowth, the statics points) costs per packing against the grid scan of a reference
    campaign with the same packings (the same growths), from both campaigns' run records:
    atom-steps of relaxation, regrowth and quench, and probes and relaxations per packing.
    Atom-steps are counts, not timings: the two need not run side by side."""
    out = {}
    for name, folder in (("certified", campaign), ("grid scan", reference)):
        cost = space.campaign_cost(folder)
        scans = [space.read_scan(p) for p in space.find(folder, "scan")]
        # regrowths recorded by their runs, else by their scans (records before the runner's)
        regrown = cost["atom_steps_regrowth"] or sum(int(s.get("regrowth_atom_steps", 0)) for s in scans)
        packings = len(scans)
        out[name] = {
            "campaign": str(folder),
            "packings": packings,
            "atom_steps_growth": cost["atom_steps_growth"],
            "atom_steps_regrowth": regrown,
            "atom_steps_relaxation": cost["atom_steps_relaxation"],
            "atom_steps_quench": cost["atom_steps_quench"],
            "probes": cost["probes"],
            "relaxations": cost["relaxations"],
            "widths": [
                s.get("bracket_width")
                or (float(s["bracket"][1]) - float(s["bracket"][0]) if None not in s["bracket"] else None)
                for s in scans
            ],
        }
        o = out[name]
        o["search_atom_steps_per_packing"] = (
            (o["atom_steps_relaxation"] + o["atom_steps_regrowth"] + o["atom_steps_quench"]) / packings
            if packings
            else math.nan
        )
    ref = out["grid scan"]["search_atom_steps_per_packing"]
    out["ratio"] = out["certified"]["search_atom_steps_per_packing"] / ref if ref else math.nan
    return out


def certified_cost_markdown(c: dict) -> list[str]:
    rows = [
        "",
        "## 10. The certified jamming point against the grid scan (atom-steps per packing)",
        "",
        "| search | packings | bracket width (median) | probes | relaxations | relaxation | "
        "regrowth | quench | all, per packing |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for name in ("grid scan", "certified"):
        o = c[name]
        widths = sorted(w for w in o["widths"] if w is not None)
        med = widths[len(widths) // 2] if widths else math.nan
        rows.append(
            f"| {name} | {o['packings']} | {med:.1e} | {o['probes']} | "
            f"{o['relaxations']} | {o['atom_steps_relaxation']:.3g} | "
            f"{o['atom_steps_regrowth']:.3g} | {o['atom_steps_quench']:.3g} | "
            f"{o['search_atom_steps_per_packing']:.3g} |"
        )
    rows += [
        "",
        f"The certified search costs {c['ratio']:.2f} times the grid scan's atom-steps "
        "per packing (relaxations, regrowths and quenches; the shared growths not counted).",
        f"Campaigns: {c['certified']['campaign']} against {c['grid scan']['campaign']}.",
    ]
    return rows


def _certified_cost_step(out: Path, z: dict, args=None) -> dict:
    if not (args and args.campaign and args.reference_campaign):
        raise SystemExit(
            "--only certified_cost needs --campaign (certified) and "
            "--reference-campaign (the grid scan of the same packings)"
        )
    return certified_cost(Path(args.campaign), Path(args.reference_campaign))


# ---- 11: the analysis of any dump against a minimal cKDTree baseline -------------------------
#: The targets of the analysis of a dump against the baseline at DUMP_TARGET_N (issue 35).
DUMP_TARGETS = {"time": 3.0, "memory": 2.0}
DUMP_TARGET_N = 262144
#: The baseline: read the dump, find the contacts with a periodic cKDTree, remove the rattlers
#: (fewer than 3 contacts, iteratively); prints its counts.
DUMP_BASELINE = """
import json, sys
import numpy as np
from scipy.spatial import cKDTree
with open(sys.argv[1]) as fh:
    head = [fh.readline() for _ in range(9)]
    n = int(head[3])
    bounds = np.array([line.split()[:2] for line in head[5:8]], float)
    names = head[8].split()[2:]
    data = np.loadtxt(fh, max_rows=n)
col = {name: data[:, c] for c, name in enumerate(names)}
side = bounds[:2, 1] - bounds[:2, 0]
pos = np.mod(np.column_stack([col["x"], col["y"]]) - bounds[:2, 0], side)
r = col["radius"]
pairs = cKDTree(pos, boxsize=side).query_pairs(2 * r.max(), output_type="ndarray")
d = pos[pairs[:, 0]] - pos[pairs[:, 1]]
d -= side * np.round(d / side)
touch = np.sqrt((d ** 2).sum(1)) < r[pairs[:, 0]] + r[pairs[:, 1]]
i, j = pairs[touch, 0], pairs[touch, 1]
keep = np.ones(n, bool)
while True:
    live = keep[i] & keep[j]
    c = np.bincount(i[live], minlength=n) + np.bincount(j[live], minlength=n)
    new = keep & (c >= 3)
    if (new == keep).all():
        break
    keep = new
print(json.dumps({"n_contacts_all": int(touch.sum()), "n_rattlers": int(n - keep.sum())}))
"""


def random_disks_dump(path: Path, n: int, phi: float = 0.86, seed: int = 1) -> Path:
    """A LAMMPS text dump of n bidisperse disks (half 1.4, half 1.0) at uniform random
    positions in a periodic square box of area fraction ``phi``, 17 digits."""
    rng = np.random.default_rng(seed)
    d = np.where(np.arange(n) < n // 2, 1.4, 1.0)
    side = math.sqrt(float(np.sum(math.pi * d**2 / 4)) / phi)
    pos = rng.uniform(0.0, side, (n, 2))
    with open(path, "w") as fh:
        fh.write(
            f"ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n{n}\nITEM: BOX BOUNDS pp pp pp\n"
            f"0 {side!r}\n0 {side!r}\n-0.5 0.5\nITEM: ATOMS id type x y z radius\n"
        )
        np.savetxt(
            fh,
            np.column_stack([np.arange(1, n + 1), 1 + (d < 1.2), pos, np.zeros(n), d / 2]),
            fmt=["%d", "%d", "%.17g", "%.17g", "%d", "%.17g"],
        )
    return path


def any_dump_speed(out: Path, sizes, repeats: int = 3) -> dict:
    """Section 11: the analysis of a dump against the cKDTree baseline, side by side: for each
    size ``repeats`` rounds of (analysis, baseline), each in its own process; the least wall
    time of each (the run least disturbed by other work on the machine) and the largest peak
    memory."""
    out.mkdir(parents=True, exist_ok=True)
    rows = []
    for n in sizes:
        dump = random_disks_dump(out / f"disks-{n}.lammpstrj", n)
        load = os.getloadavg()[0]
        runs = {"project": [], "baseline": []}
        for _ in range(repeats):
            folder = out / f"disks-{n}.analysis"
            if folder.exists():
                shutil.rmtree(folder)
            runs["project"].append(
                _measured_rusage(
                    [
                        sys.executable,
                        "-m",
                        "analysis",
                        str(dump),
                        "--kn",
                        "1000",
                        "--etan",
                        "1",
                        "--quiet",
                        "--out",
                        str(folder),
                    ]
                )
            )
            runs["baseline"].append(_measured_rusage([sys.executable, "-c", DUMP_BASELINE, str(dump)]))
        record = json.loads((out / f"disks-{n}.analysis" / "result.json").read_text())
        counts = json.loads(runs["baseline"][-1]["stdout"])
        best = {k: min(r["seconds"] for r in v) for k, v in runs.items()}
        peak = {k: max(r["max_rss_mb"] for r in v) for k, v in runs.items()}
        rows.append(
            {
                "N": n,
                "repeats": repeats,
                "load_average": load,
                "project_seconds": best["project"],
                "project_mb": peak["project"],
                "baseline_seconds": best["baseline"],
                "baseline_mb": peak["baseline"],
                "project_seconds_all": [r["seconds"] for r in runs["project"]],
                "baseline_seconds_all": [r["seconds"] for r in runs["baseline"]],
                "time_ratio": best["project"] / best["baseline"],
                "memory_ratio": peak["project"] / peak["baseline"],
                "dump_mb": dump.stat().st_size / 2**20,
                "contacts": record["static"]["n_contacts_all"],
                "rattlers": record["static"]["n_rattlers"],
                "baseline_contacts": counts["n_contacts_all"],
                "baseline_rattlers": counts["n_rattlers"],
                "picture": record["picture"],
                "psi6": record["order"] is not None,
            }
        )
        dump.unlink()
        r = rows[-1]
        print(
            f"[bench] any_dump N = {n}: {r['project_seconds']:.2f} s / "
            f"{r['baseline_seconds']:.2f} s, {r['project_mb']:.0f} MB / "
            f"{r['baseline_mb']:.0f} MB",
            flush=True,
        )
    return {"rows": rows, "targets": DUMP_TARGETS, "target_N": DUMP_TARGET_N}


def _measured_rusage(cmd) -> dict:
    """Wall time [s], peak resident memory [MB] (the process's own, from wait4) and stdout."""
    import tempfile

    with tempfile.TemporaryFile() as so, tempfile.TemporaryFile() as se:
        start = time.perf_counter()
        proc = subprocess.Popen(cmd, stdout=so, stderr=se)
        _pid, status, usage = os.wait4(proc.pid, 0)
        seconds = time.perf_counter() - start
        proc.returncode = os.waitstatus_to_exitcode(status)
        so.seek(0)
        se.seek(0)
        if proc.returncode:
            raise RuntimeError(f"{cmd[:3]} failed: {se.read().decode()[-500:]}")
        return {"seconds": seconds, "max_rss_mb": usage.ru_maxrss / 1024.0, "stdout": so.read().decode()}


def any_dump_markdown(ad: dict) -> list[str]:
    from analysis.run.any_dump import PICTURE_MAX_N, PSI6_MAX_N

    lines = [
        "",
        "## 11. The analysis of any dump against a cKDTree baseline",
        "",
        "`python -m analysis DUMP --kn 1000 --etan 1` (contacts, rattlers, z, overlaps, "
        "pressure, g(xi); psi_6 and the picture where their defaults draw them) against a "
        "30-line script (np.loadtxt, a periodic cKDTree, iterative rattler removal), each "
        "in its own process, on 2D bidisperse random disks at phi = 0.86 (uniform random "
        "positions: a frame as dense as a packing, with as many pairs).  Time: the least of "
        "the repeats, run in turn (analysis, baseline, ...); memory: the largest peak "
        "resident set of each process; load: the machine's 1-minute load average before "
        "the size's first run.  psi_6 and the picture are on by default up to "
        f"N = {PSI6_MAX_N:,} and {PICTURE_MAX_N:,} (`--psi6`, `--picture`).",
        "",
        "| N | dump [MB] | repeats | load | analysis [s] | baseline [s] | time ratio | "
        "analysis [MB] | baseline [MB] | memory ratio | psi_6, picture | contacts (both) | "
        "rattlers (both) |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in ad["rows"]:
        same = (r["contacts"] == r["baseline_contacts"]) and (r["rattlers"] == r["baseline_rattlers"])
        extras = ", ".join(
            name for name, on in (("psi_6", r["psi6"]), ("picture", r["picture"] == "packing.png")) if on
        )
        lines.append(
            f"| {r['N']} | {r['dump_mb']:.1f} | {r['repeats']} | {r['load_average']:.1f} | "
            f"{r['project_seconds']:.2f} | {r['baseline_seconds']:.2f} | "
            f"{r['time_ratio']:.2f} | {r['project_mb']:.0f} | {r['baseline_mb']:.0f} | "
            f"{r['memory_ratio']:.2f} | {extras or 'neither'} | "
            f"{r['contacts']}{'' if same else ' vs ' + str(r['baseline_contacts'])} | "
            f"{r['rattlers']}{'' if same else ' vs ' + str(r['baseline_rattlers'])} |"
        )
    target = next((r for r in ad["rows"] if r["N"] == ad["target_N"]), None)
    if target:
        t, m = ad["targets"]["time"], ad["targets"]["memory"]
        lines += [
            "",
            f"Targets at N = {ad['target_N']}: time ratio <= {t:g} "
            f"({_verdict(target['time_ratio'] <= t)}), memory ratio <= {m:g} "
            f"({_verdict(target['memory_ratio'] <= m)}).",
        ]
    return lines


def _any_dump_step(out: Path, z: dict) -> dict:
    return any_dump_speed(out / "any-dump", z["dump_N"], z["dump_repeats"])


#: The sections make bench can run alone (--only): (record key, its step, its markdown, title).
ONLY = {
    "mpi": ("mpi_ceiling", _mpi_step, mpi_markdown, "MPI on two cores"),
    "pair_only": ("pair_only", _pair_only_step, pair_only_markdown, "the pair style alone"),
    "early_stop": ("early_stop", _early_stop_step, early_stop_markdown, "the early stop against the full relaxation"),
    "certified_cost": (
        "certified_cost",
        _certified_cost_step,
        certified_cost_markdown,
        "the certified jamming point against the grid scan",
    ),
    "any_dump": ("any_dump", _any_dump_step, any_dump_markdown, "the analysis of any dump against a cKDTree baseline"),
}


def only(name: str, out: Path, z: dict, args=None) -> int:
    key, step, markdown, title = ONLY[name]
    rec = {"provenance": provenance(), key: step(out, z, args) if name == "certified_cost" else step(out, z)}
    write_atomic(out / f"{name}.json", json.dumps(rec, indent=1, default=float) + "\n")
    text = (
        "\n".join(
            [
                f"# Benchmark: {title}",
                "",
                f"Machine: {rec['provenance']['platform']}; commit {rec['provenance'].get('git_commit', '?')}.",
            ]
            + markdown(rec[key])
        )
        + "\n"
    )
    write_atomic(out / f"{name}.md", text)
    print(text)
    return 0


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", required=True, help="benchmark folder")
    parser.add_argument("--campaign", help="a finished scan or branched campaign folder")
    parser.add_argument(
        "--reference-campaign",
        help="the same campaign with the other pair style (section 6), or a bench.json whose campaign it measured",
    )
    parser.add_argument("--jobs", type=int, default=2, help="concurrent runs for section 2")
    parser.add_argument(
        "--size", choices=sorted(SIZES), default="full", help="system sizes (tiny: to test this code in seconds)"
    )
    parser.add_argument(
        "--only",
        choices=tuple(ONLY),
        help="one section alone (with the "
        "growths it needs), into <name>.json and <name>.md: mpi (7), "
        "pair_only (8), early_stop (9), certified_cost (10: --campaign, the "
        "certified campaign, against --reference-campaign), any_dump (11)",
    )
    args = parser.parse_args(argv)
    z = SIZES[args.size]
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    if args.only:
        return only(args.only, out, z, args)
    start = time.time()
    rec = {"provenance": provenance(), "size": args.size}
    steps = [
        ("md_throughput", lambda: md_throughput(out, n=z["md_N"], tmax=z["md_tmax"])),
        ("relaxation_series", lambda: relaxation_series_timing(out / "relax-project")),
        (
            "scaling",
            lambda: scaling(out, base_n=z["base_N"], small_n=z["small_N"], tiles=z["tiles"], tmax=z["scaling_tmax"]),
        ),
        (
            "relax_convergence",
            lambda: relax_convergence(
                out,
                space.restart_file(out / f"scaling-growth-{z['small_N']}", CONV_PHI),
                z["small_N"],
                CONV_PHI,
                z["conv_tmax"],
            ),
        ),
        (
            "adapt_convergence",
            lambda: adapt_convergence(
                out, seeds=z["adapt_seeds"], n=z["adapt_N"], tmax=z["adapt_tmax"], gr=z["adapt_gr"], jobs=args.jobs
            ),
        ),
        ("mpi_ceiling", lambda: _mpi_step(out, z)),
        ("pair_only", lambda: _pair_only_step(out, z)),
        ("early_stop", lambda: _early_stop_step(out, z)),
        ("any_dump", lambda: _any_dump_step(out, z)),
    ]
    if args.campaign:
        steps.append(("branching", lambda: branching_cost(Path(args.campaign))))
        steps.append(
            (
                "campaign_wall",
                lambda: campaign_wall(
                    [rec["branching"] | {"source": "this bench"}]
                    + ([reference_wall(Path(args.reference_campaign))] if args.reference_campaign else [])
                ),
            )
        )
    for name, step in steps:
        t0 = time.time()
        print(f"[bench] {name} ...", flush=True)
        rec[name] = step()
        print(f"[bench] {name}: {time.time() - t0:.0f} s", flush=True)
    rec["wall_seconds"] = time.time() - start
    rec["runs_reused"] = len(REUSED)
    write_atomic(out / "bench.json", json.dumps(rec, indent=1, default=float) + "\n")
    write_markdown(rec, out / "bench.md")
    print((out / "bench.md").read_text())
    return 0


if __name__ == "__main__":
    sys.exit(main())
