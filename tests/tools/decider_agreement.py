"""Where the minimiser's verdict agrees with the paper's relaxation: the agreement table.

    python -m tests.tools.decider_agreement --out DIR CAMPAIGN_DIR ... [--every 2] [--t-min 1]

For every relaxation of the campaigns whose verdict the paper's relaxation itself decided
(relaxed to K/U < 1e-6: jammed; U = 0 or a fluid: unjammed), each checkpoint frame from
``t_min`` on (every ``every``-th) is quenched by :func:`workflow.decide.minimise_frame` as if
the relaxation had been cut there, and the minimiser's verdict
(:func:`analysis.run.verdict.minimised_verdict` without its K/U range) is set against the
relaxation's.  DIR/agreement.csv has one row per quench; DIR/agreement.md the table by K/U of
the state quenched (a cut at that K/U; with ``--by gate`` by the K/U the decider's
gate takes, analysis.run.verdict.ku_at_cut: the network's K_network/U where it holds), per N: where the
two verdicts stop agreeing is the range the decider may be used in
(analysis.run.verdict.KU_DECIDE).  Undecided runs (cut at TMAX) have no reference verdict
and are counted, not quenched.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import sys
from pathlib import Path

import numpy as np

from analysis.core.dumps import frame_data, open_dump
from analysis.run.verdict import CUT_STOPS, U_JAMMED, cut_state, ku_at_cut, minimised_verdict
from workflow import plugin
from workflow.decide import MAXITER, minimise_frame
from analysis.core.files import temporary

#: The K/U bins of the table (edges).
EDGES = [0.0, 1e-6, 1e-5, 1e-4, 1e-3, 1e-2, 1e-1, 1.0, 10.0, math.inf]


def reference_verdict(result: dict) -> str | None:
    """The verdict the paper's relaxation gave itself: jammed (K/U < 1e-6), unjammed (U = 0,
    a fluid), or None (cut: no reference)."""
    stop = result.get("stop_reason")
    if stop == "ku_stop" and result["static"]["n_backbone"] > 0:
        return "jammed"
    if stop in ("unjammed", "fluid"):
        return "unjammed"
    return None


def cut_states(result: dict, series) -> list[dict]:
    """What the decider's gate reads (analysis.run.verdict.cut_state) of every checkpoint of a
    run, one per row of its relax.dat: from the relaxation curves its analysis already made
    (result.json: K, K_network, n_backbone per frame), not from the frames again."""
    rel = result["relaxation"]
    if len(rel["K"]) != len(series):
        raise RuntimeError(f"{len(rel['K'])} analysed frames against {len(series)} rows of relax.dat")
    n = int(result["params"]["N"])
    return [
        cut_state(float(row[4]), k, kn, nb, n)
        for row, k, kn, nb in zip(series, rel["K"], rel["K_network"], rel["n_backbone"])
    ]


def quench_run(
    run_dir: Path,
    every: int,
    t_min: float,
    lib: str,
    ku_range=(0.0, math.inf),
    per_run: int | None = None,
    by: str = "all",
) -> list[dict]:
    """One row per quenched checkpoint of ``run_dir`` (a run with a reference verdict);
    ``per_run``: at most this many, spread evenly over the checkpoints picked; ``by``: pick by
    the K/U of every particle (all) or by the gate's (gate) in ``ku_range``."""
    result = json.loads((run_dir / "result.json").read_text())
    run = json.loads((run_dir / "run.json").read_text())
    series = np.loadtxt(run_dir / "relax.dat", ndmin=2)
    universe = open_dump(run_dir / "dump.relax.lammpstrj")
    states = cut_states(result, series)
    ku = [ku_at_cut(c) for c in states] if by == "gate" else series[:, 4]
    picked = [k for k, row in enumerate(series) if row[1] >= t_min and ku_range[0] <= ku[k] < ku_range[1]][::every]
    if per_run and len(picked) > per_run:
        picked = [picked[i] for i in np.unique(np.linspace(0, len(picked) - 1, per_run).round().astype(int))]
    return [quench_checkpoint(run_dir, k, lib, result, run, series, universe, states[k]) for k in picked]


def quench_checkpoint(run_dir: Path, k: int, lib: str, result: dict, run: dict, series, universe, cut: dict) -> dict:
    """The row of checkpoint ``k`` of ``run_dir`` quenched (its result, run record, relax.dat,
    relaxation dump and what the gate reads of it, :func:`cut_states`, given)."""
    params = result["params"]
    ts = universe.trajectory[k]
    frame = frame_data(ts, universe.dump_path, types=universe.atoms.types, trajectory=universe.trajectory)
    if int(frame.step) != int(series[k, 0]):
        raise RuntimeError(f"{run_dir}: frame {k} is step {frame.step}, relax.dat says {int(series[k, 0])}")
    m = minimise_frame(frame, float(params["kn"]), dt=float(run["status"]["dt"]), lib=lib)
    return {
        "run": str(run_dir),
        "N": params["N"],
        "rho": params["rho"],
        "phi": params["phi"],
        "seed": params["seed"],
        "stop_reason": result["stop_reason"],
        "reference": reference_verdict(result),
        "t": float(series[k, 1]),
        "K_over_U": float(series[k, 4]),
        "K_network_over_U": cut["K_network_over_U_start"],
        "backbone_fraction": cut["backbone_fraction_start"],
        "K_over_U_gate": ku_at_cut(cut),
        "U_per_particle": m["U_per_particle"],
        "converged": m["converged"],
        "iterations": m["iterations"],
        "minimised": minimised_verdict(m, ku_cut=None),
    }


def requench(path: Path, out: Path, lib: str, root: Path = Path("."), ku_range=(0.0, math.inf)) -> int:
    """The rows of agreement CSV ``path`` (K/U in ``ku_range``) whose quench ran out of
    iterations below today's MAXITER quenched again (their checkpoint found by its time in
    relax.dat; run folders relative to ``root``); every row written to ``out``.  Returns how
    many were redone."""
    with open(path) as fh:
        rows = list(csv.DictReader(fh))
    redone = 0
    for i, r in enumerate(rows):
        if (
            r["converged"] == "True"
            or int(r["iterations"]) >= MAXITER
            or not ku_range[0] <= float(r["K_over_U"]) < ku_range[1]
        ):
            continue
        run_dir = root / r["run"]
        series = np.loadtxt(run_dir / "relax.dat", ndmin=2)
        (k,) = np.flatnonzero(series[:, 1] == float(r["t"]))
        result = json.loads((run_dir / "result.json").read_text())
        run = json.loads((run_dir / "run.json").read_text())
        dump = open_dump(run_dir / "dump.relax.lammpstrj")
        new = quench_checkpoint(run_dir, int(k), lib, result, run, series, dump, cut_states(result, series)[int(k)])
        rows[i] = r | {key: new[key] for key in ("U_per_particle", "converged", "iterations", "minimised")}
        redone += 1
        print(
            f"[requench] {r['run']} t = {r['t']}: U/N = {new['U_per_particle']:.3e}, "
            f"converged {new['converged']}, {new['iterations']} iterations: "
            f"{new['minimised']} (reference {r['reference']})",
            flush=True,
        )
    with temporary(out) as tmp:
        with open(tmp, "w", newline="") as fh:
            writer = csv.DictWriter(fh, fieldnames=list(rows[0]))
            writer.writeheader()
            writer.writerows(rows)
    return redone


def fluid_check(results, count: int, scratch: Path) -> list[dict]:
    """The fluid rule tested: the ``count`` fluid stops nearest above in phi to a jammed run of
    the same packing, relaxed again from the same state without the rule (KU_FLUID = 0) to
    the paper's criterion, U = 0 or TMAX (a cut decided by the quench)."""
    from analysis.run.verdict import relaxation_verdict
    from workflow.run import run_simulation

    fluid, jammed = [], {}
    for path in results:
        r = json.loads(path.read_text())
        if r.get("failed"):
            continue
        key = (r["params"]["rho"], r["params"]["seed"], r["params"]["N"], str(path.parents[2]))
        if r.get("stop_reason") == "fluid":
            fluid.append((key, r, path))
        elif r.get("verdict") == "jammed":
            jammed.setdefault(key, []).append(r["params"]["phi"])

    def gap(item):
        key, r, _ = item
        above = [p for p in jammed.get(key, []) if p > r["params"]["phi"]]
        return min(above) - r["params"]["phi"] if above else math.inf

    chosen = sorted(fluid, key=gap)[:count]
    rows = []
    for key, r, path in chosen:
        run = json.loads((path.parent / "run.json").read_text())
        values = dict(run["params"]) | {"ku_fluid": 0.0}
        out = scratch / f"{key[2]}-{key[0]}-{key[1]}-{r['params']['phi']}"
        if not (out / "run.json").exists():
            run_simulation(out, values, quiet=True)
        status = json.loads((out / "run.json").read_text())["status"]
        quench = out / "minimised.json"
        minimised = json.loads(quench.read_text()) if quench.exists() else None
        u_end = float(status["U_end"])
        verdict = relaxation_verdict(
            status["stop_reason"], 1 if u_end > 0 else 0, 1.0 if u_end > 0 else 0.0, None, minimised
        )
        rows.append(
            {
                "run": str(path.parent),
                "N": key[2],
                "rho": key[0],
                "seed": key[1],
                "phi": r["params"]["phi"],
                "gap_to_jammed": gap((key, r, path)),
                "t_fluid_stop": r["t_relax"],
                "stop_without_rule": status["stop_reason"],
                "t_end": float(status["t_end"]),
                "K_over_U_end": float(status["K_over_U_end"]),
                "verdict_without_rule": verdict,
            }
        )
        print(f"fluid check {out}: {status['stop_reason']} -> {verdict}", flush=True)
    return rows


def table(rows, undecided: dict, by: str = "all") -> str:
    """The agreement table (Markdown) by N and K/U bin (``by``: of every particle, all, or of
    the gate, gate: analysis.run.verdict.ku_at_cut)."""
    key = "K_over_U_gate" if by == "gate" else "K_over_U"
    head = "the gate's K/U" if by == "gate" else "K/U"
    out = [
        "# The minimiser's verdict against the paper's relaxation",
        "",
        f"Each row: checkpoint states of relaxations that the paper's own criterion decided, "
        f"quenched by FIRE at eta_n = 0 to max |f| < 1e-13 k_n sigma_L (jammed: U/N > "
        f"{U_JAMMED:g} k_n sigma_L^2 at the minimum).  A state at K/U = x stands for a "
        f"relaxation cut at that K/U"
        + (
            " (the gate's K/U: of the non-rattlers, K_network/U, where they are at least "
            "NETWORK_MIN_FRACTION of the particles, else of every particle)."
            if by == "gate"
            else "."
        ),
        "",
        f"| N | {head} of the state | quenched | runs | agree "
        "| jammed runs called unjammed "
        "| unjammed runs called jammed | not converged |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for n in sorted({r["N"] for r in rows}):
        mine = [r for r in rows if r["N"] == n]
        for lo, hi in zip(EDGES[:-1], EDGES[1:]):
            b = [r for r in mine if lo <= r[key] < hi]
            if not b:
                continue
            agree = sum(r["minimised"] == r["reference"] for r in b)
            j_as_u = sum(r["reference"] == "jammed" and r["minimised"] == "unjammed" for r in b)
            u_as_j = sum(r["reference"] == "unjammed" and r["minimised"] == "jammed" for r in b)
            conv = sum(not r["converged"] for r in b)
            out.append(
                f"| {n} | [{lo:g}, {hi:g}) | {len(b)} | {len({r['run'] for r in b})} "
                f"| {agree} | {j_as_u} | {u_as_j} | {conv} |"
            )
    out += [
        "",
        "Runs with a reference verdict: "
        + ", ".join(
            f"N = {n}: {len({r['run'] for r in rows if r['N'] == n and r['reference'] == v})} {v}"
            for n in sorted({r["N"] for r in rows})
            for v in ("jammed", "unjammed")
        ),
        "Runs cut before the paper's criterion (at TMAX, on a U plateau, or near rest as a scan's "
        "probe: no reference, not quenched): " + ", ".join(f"N = {n}: {c}" for n, c in sorted(undecided.items())),
    ]
    return "\n".join(out) + "\n"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("campaigns", nargs="+", help="campaign folders (their run folders below)")
    parser.add_argument("--out", required=True)
    parser.add_argument("--every", type=int, default=2, help="quench every k-th checkpoint")
    parser.add_argument("--t-min", type=float, default=1.0, help="earliest checkpoint [t_u]")
    parser.add_argument(
        "--ku-range", type=float, nargs=2, default=[0.0, math.inf], help="quench only checkpoints with K/U in [lo, hi)"
    )
    parser.add_argument(
        "--per-run", type=int, default=None, help="at most this many checkpoints per run, spread evenly"
    )
    parser.add_argument(
        "--fluid-check", type=int, default=0, help="relax this many fluid stops again without the fluid rule"
    )
    parser.add_argument("--no-quench", action="store_true", help="only the fluid check")
    parser.add_argument(
        "--by",
        choices=("all", "gate"),
        default="all",
        help="pick and bin the states by the K/U of every particle or by the gate's (ku_at_cut)",
    )
    parser.add_argument(
        "--from-csv", nargs="*", default=[], help="instead: the table of earlier agreement.csv files, joined"
    )
    parser.add_argument(
        "--requench",
        nargs="*",
        default=[],
        help="instead: these agreement CSV files with the quenches that ran "
        "out below today's cap made again (written to OUT/, same names; "
        "run folders relative to the first campaign argument; rows with "
        "K/U in --ku-range)",
    )
    args = parser.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    if args.requench:
        lib = str(plugin.ensure_built())
        for path in args.requench:
            n = requench(Path(path), out / Path(path).name, lib, Path(args.campaigns[0]), tuple(args.ku_range))
            print(f"requench: {path}: {n} quenches made again -> {out / Path(path).name}")
        return 0
    if args.from_csv:
        rows = []
        for path in args.from_csv:
            with open(path) as fh:
                for r in csv.DictReader(fh):
                    rows.append(
                        r
                        | {
                            "N": int(r["N"]),
                            "K_over_U": float(r["K_over_U"]),
                            "K_network_over_U": float(r.get("K_network_over_U") or "nan"),
                            "K_over_U_gate": float(r.get("K_over_U_gate") or r["K_over_U"]),
                            "converged": r["converged"] == "True",
                        }
                    )
        results = sorted(p for c in args.campaigns for p in Path(c).rglob("result.json"))
        undecided = {}
        for path in results:
            result = json.loads(path.read_text())
            if not result.get("failed") and result.get("stop_reason") in CUT_STOPS:
                n = result["params"]["N"]
                undecided[n] = undecided.get(n, 0) + 1
        with temporary(out / "agreement.md") as tmp:
            Path(tmp).write_text(table(rows, undecided, args.by))
        print(f"agreement: {out / 'agreement.md'} ({len(rows)} quenches)")
        return 0
    lib = str(plugin.ensure_built())
    rows, undecided = [], {}
    results = sorted(p for c in args.campaigns for p in Path(c).rglob("result.json"))
    if args.fluid_check:
        checked = fluid_check(results, args.fluid_check, out / "fluid-check")
        with temporary(out / "fluid_check.csv") as tmp:
            with open(tmp, "w", newline="") as fh:
                writer = csv.DictWriter(fh, fieldnames=list(checked[0]) if checked else ["run"])
                writer.writeheader()
                writer.writerows(checked)
        wrong = [c for c in checked if c["verdict_without_rule"] == "jammed"]
        print(f"fluid check: {len(checked)} fluid stops relaxed without the rule, {len(wrong)} jammed", flush=True)
    for k, path in enumerate([] if args.no_quench else results):
        result = json.loads(path.read_text())
        if result.get("failed"):
            continue
        if reference_verdict(result) is None:
            if result.get("stop_reason") in CUT_STOPS:
                n = result["params"]["N"]
                undecided[n] = undecided.get(n, 0) + 1
            continue
        rows += quench_run(path.parent, args.every, args.t_min, lib, tuple(args.ku_range), args.per_run, args.by)
        print(f"[{k + 1}/{len(results)}] {path.parent}", flush=True)
    fields = list(rows[0]) if rows else ["run"]
    with temporary(out / "agreement.csv") as tmp:
        with open(tmp, "w", newline="") as fh:
            writer = csv.DictWriter(fh, fieldnames=fields)
            writer.writeheader()
            writer.writerows(rows)
    with temporary(out / "agreement.md") as tmp:
        Path(tmp).write_text(table(rows, undecided, args.by))
    print(f"agreement: {out / 'agreement.md'} ({len(rows)} quenches)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
