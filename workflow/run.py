"""Run one simulation: validate, render the template, launch LAMMPS, keep the bookkeeping.

    python -m workflow.run --out RUN_DIR rho=1.4 phi=0.85 N=256 seed=1 ...

Parameters not given take the defaults of analysis.core.params.  Nothing is computed if any
parameter is out of range (exit status 2).  The run works in ``RUN_DIR.tmp`` and is renamed
to ``RUN_DIR`` only once LAMMPS has finished and its outputs are complete, so a killed or
failed run never looks finished; ``RUN_DIR/run.json`` (written last) marks completion and
holds the parameters, how the relaxation ended, timings, versions and the git commit.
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
from pathlib import Path

from analysis.run.verdict import CUT_STOPS

from workflow import decide, plugin
from analysis.core import sizes, record as space
from workflow.lammps import RunError, lammps_executable, mpi_launcher
from analysis.core.params import PARAMS, ParameterError, validate
from analysis.core.provenance import provenance
from workflow.render import render_file

__all__ = ["run_simulation", "write_failure", "record_failure", "lammps_executable", "read_status", "RunError", "main"]

TEMPLATE = Path(__file__).resolve().parents[1] / "inputs" / "jamming2d.lmp"
#: The insertion of a continuous size distribution, in the run folder.
INSERT_FILE = "insert.data"
#: Lines of LAMMPS' screen output passed on to the user as progress.
PROGRESS_PREFIXES = ("GROWTH", "BRANCH", "RELAXATION", "DONE", "ERROR", "WARNING: Only inserted")


class Progress:
    """Time-left estimates from LAMMPS' GROWTH and RELAXATION progress lines."""

    _GROWTH = re.compile(r"^GROWTH step (\d+)/(\d+)")
    _RELAX = re.compile(r"^RELAXATION t=(\S+)")

    def __init__(self, tmax: float, clock=time.time):
        self.tmax, self.clock, self.start = tmax, clock, clock()
        self.first = None

    def estimate(self, line: str) -> str:
        """' [elapsed, about N left]' for a growth line, ' [elapsed, t <= tmax]' otherwise."""
        now = self.clock()
        elapsed = now - self.start
        match = self._GROWTH.match(line)
        if match:
            step, total = int(match.group(1)), int(match.group(2))
            if self.first is None:
                self.first = (now, step)
                return f" [{_hms(elapsed)}]"
            t0, s0 = self.first
            if step > s0:
                left = (total - step) * (now - t0) / (step - s0)
                return f" [{_hms(elapsed)}, growth about {_hms(left)} left]"
            return f" [{_hms(elapsed)}]"
        match = self._RELAX.match(line)
        if match:
            return f" [{_hms(elapsed)}; relaxation runs to K/U < KU_STOP or t = {self.tmax:g}]"
        return ""


def _hms(seconds: float) -> str:
    seconds = int(round(seconds))
    return f"{seconds // 3600}:{seconds // 60 % 60:02d}:{seconds % 60:02d}"


def read_status(path) -> dict:
    """Parse LAMMPS' ``status.txt`` (``key value`` lines) into typed values."""
    out = {}
    for line in Path(path).read_text().splitlines():
        if not line.strip():
            continue
        key, _, value = line.partition(" ")
        value = value.strip()
        try:
            out[key] = int(value)
        except ValueError:
            try:
                out[key] = float(value)
            except ValueError:
                out[key] = value
    return out


def _tail(path, lines=25) -> str:
    try:
        return "\n".join(Path(path).read_text(errors="replace").splitlines()[-lines:])
    except OSError:
        return "(no log)"


def _lammps_version(log) -> str:
    try:
        with open(log) as fh:
            first = fh.readline().strip()
        return first if first.startswith("LAMMPS") else "unknown"
    except OSError:
        return "unknown"


def run_simulation(
    out_dir, values: dict, ranks: int = 1, template=TEMPLATE, quiet: bool = False, grow_from: tuple | None = None
) -> dict:
    """Run the template with ``values`` into ``out_dir``; return the run record (run.json).

    ``grow_from`` = (restart, step): a growth that starts from a state of the same growth (a
    branch restart written at ``step``) instead of an insertion, as a growth resumed from its
    checkpoint there (bit-identical to the growth that wrote it; workflow.scan's regrowth).
    A relaxation cut before the paper's criterion (analysis.run.verdict.CUT_STOPS) has its
    final state quenched (workflow.decide): minimised.json, its verdict's evidence.
    """
    params, inserts = _run_params(values)
    out_dir = Path(out_dir)
    work = out_dir.with_name(out_dir.name + ".tmp")
    input_file, log_file, resume = _prepare(work, template, params, inserts, grow_from, None if quiet else out_dir)
    cmd = mpi_launcher(ranks) + lammps_executable() + ["-in", input_file, "-log", log_file, "-echo", "none", "-nocite"]
    rc, errors, wall = _launch(cmd, work, params["tmax"], None if quiet else out_dir)
    status = _outcome(work, params, rc, errors, log_file, wall)
    steps = status["n_grow"] + status["steps_relax"]
    regrowth = None
    if grow_from is not None:  # a regrowth: the steps from its branch to its last one
        last = (work / "branches.dat").read_text().split("\n")
        regrowth = int([line for line in last if line.strip()][-1].split()[0]) - int(grow_from[1])
        steps = regrowth + status["steps_relax"]
    record = {
        "params": params,
        "status": status,
        "wall_seconds": round(wall, 3),
        "atom_steps": steps * params["N"],
        "ranks": ranks,
        "resumed_after_checkpoint": None if resume is None else resume[1],
        "resumed_stage": None if resume is None else resume[0],
        # a regrowth (grow_from): the growth steps it took from its branch
        **({"regrowth_steps": regrowth, "regrown_from_step": int(grow_from[1])} if regrowth is not None else {}),
        "command": " ".join(cmd[len(mpi_launcher(ranks)) :]),
        "lammps_version": _lammps_version(work / "log.lammps"),
        "provenance": provenance(),
    }
    return _finish(work, out_dir, record)


def _run_params(values: dict) -> tuple[dict, bool]:
    """The run's parameters, validated before anything is built (the plugin's library and the
    files named made absolute, since LAMMPS runs in the run folder), and whether the workflow
    writes the insertion."""
    values = dict(values)
    if values.get("restart_in", "none") != "none":  # LAMMPS runs in the run folder
        values["restart_in"] = str(Path(values["restart_in"]).resolve())
    validate({**values, "plugin": "none"})  # bad input is refused before anything is built
    # pair_style disk/hooke is needed by PAIR=disk and by any run that reads a restart, which
    # may name it; unless given, the library of the default build folder (built if missing)
    if str(values.get("pair", PARAMS["pair"].default)) == "disk" or values.get("restart_in", "none") != "none":
        if values.get("plugin", "none") == "none":
            values["plugin"] = str(plugin.ensure_built())
        values["plugin"] = str(Path(values["plugin"]).resolve())
    params = validate(values)
    # a run in mean units (every continuous distribution; UNITS = mean) is inserted by the
    # workflow (analysis/core/sizes.py) into the run folder, unless the run relaxes a branch (its
    # growth did) or names its own file
    inserts = (
        sizes.inserted_by_workflow(params["dist"], params["unit_length"])
        and params["restart_in"] == "none"
        and params["insert_file"] == "none"
    )
    if inserts:
        params["insert_file"] = INSERT_FILE
    elif params["insert_file"] != "none":
        params["insert_file"] = str(Path(params["insert_file"]).resolve())
    return params, inserts


def _write_inputs(work: Path, rendered: str, params: dict) -> None:
    (work / "in.lammps").write_text(rendered)
    (work / "params.json").write_text(json.dumps(params, indent=1, sort_keys=True) + "\n")


def _prepare(
    work: Path, template, params: dict, inserts: bool, grow_from: tuple | None, verbose_as: Path | None
) -> tuple[str, str, tuple | None]:
    """The work folder ready to run: resumed from its last checkpoint where it can be, else
    made afresh (a regrowth seeded with its branch restart, an insertion written); the input
    and log file names and the resume point (None for a fresh start)."""
    rendered = render_file(template, params)
    if grow_from is not None and resume_point(work, rendered) is None:
        restart, step = grow_from
        if work.exists():
            shutil.rmtree(work)
        work.mkdir(parents=True)
        _write_inputs(work, rendered, params)
        shutil.copyfile(restart, work / f"grow.{int(step)}.restart")
        (work / "grow.resume").write_text(f"{int(step)}\n")
    resume = resume_point(work, rendered)
    if resume is not None:
        stage, k, step = resume
        truncate_outputs(work, stage, step)
        resume_var = {"relaxation": "resume_k", "growth": "resume_grow"}[stage]
        (work / "in.resume.lammps").write_text(render_file(template, {**params, resume_var: k}))
        if verbose_as is not None:
            print(f"[{verbose_as}] resuming the {stage} after checkpoint {k} (step {step})", flush=True)
        return "in.resume.lammps", "log.resume.lammps", resume
    insertion = None
    if inserts:  # a resumed run keeps the insertion its folder holds
        try:
            insertion = sizes.insert(
                sizes.diameters(
                    params["dist"],
                    params["N"],
                    rho=params["rho"],
                    x_large=params["x_large"],
                    R=params["R_poly"],
                    units=params["unit_length"],
                ),
                params["phi0"],
                params["phi"],
                params["seed"],
                params["dim"],
                params["maxtry"],
            )
        except sizes.InsertionError as exc:  # bad input (PHI0 too high): nothing has run
            raise ParameterError([str(exc)]) from None
    if work.exists():
        shutil.rmtree(work)  # a partial attempt that cannot be resumed: start again
    work.mkdir(parents=True)
    if insertion is not None:
        R = sizes.dispersity(params["dist"], params["rho"], params["R_poly"], params["x_large"])
        sizes.write_data(
            work / INSERT_FILE,
            insertion,
            f"dist={params['dist']} units={params['unit_length']} R={R} "
            f"N={params['N']} phi0={params['phi0']} phi={params['phi']} "
            f"seed={params['seed']} dim={params['dim']}",
            types=sizes.particle_types(params["dist"], params["N"], params["x_large"]),
        )
    _write_inputs(work, rendered, params)
    return "in.lammps", "log.lammps", None


def _launch(cmd: list[str], work: Path, tmax: float, verbose_as: Path | None):
    """LAMMPS run in ``work``, its progress lines echoed (unless quiet); the exit status, its
    ERROR lines and the wall time in seconds."""
    env = dict(os.environ, OMP_NUM_THREADS=os.environ.get("OMP_NUM_THREADS", "1"))
    start = time.time()
    with subprocess.Popen(cmd, cwd=work, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env) as proc:
        errors, progress = [], Progress(tmax)
        for line in proc.stdout:
            if line.startswith("ERROR"):
                errors.append(line.strip())
            if verbose_as is not None and line.startswith(PROGRESS_PREFIXES):
                print(f"[{verbose_as}] {line.rstrip()}{progress.estimate(line)}", flush=True)
        rc = proc.wait()
    return rc, errors, time.time() - start


def _outcome(work: Path, params: dict, rc: int, errors: list[str], log_file: str, wall: float) -> dict:
    """The run's status (status.txt), after its checks: LAMMPS finished, the relaxation's
    energy is consistent, a cut relaxation's final state quenched (its verdict's evidence);
    a failure is recorded in the work folder (failure.json) and raised as RunError."""
    status_file = work / "status.txt"
    if rc != 0 or not status_file.exists():
        reason = "; ".join(errors) or f"LAMMPS exited with status {rc}"
        tail = _tail(work / log_file)
        write_failure(work, reason, params, rc, tail, wall)
        raise RunError(f"run {work} failed: {reason}\n--- tail of {work / log_file} ---\n{tail}")
    status = read_status(status_file)
    try:
        check_relaxation_energy(work / "relax.dat", work)
    except RunError as exc:
        write_failure(work, str(exc), params, rc, _tail(work / log_file), wall)
        raise
    if status["stop_reason"] in CUT_STOPS:
        try:  # the verdict's evidence: the quench of the state at the cut
            decide.decide_run(
                work, lib=params["plugin"] if params["plugin"] != "none" else None, params=params, status=status
            )
        except (OSError, ValueError, RuntimeError) as exc:
            write_failure(
                work, f"the quench of the final state failed: {exc}", params, rc, _tail(work / log_file), wall
            )
            raise RunError(f"run {work}: the quench of its final state failed: {exc}") from None
    return status


def _finish(work: Path, out_dir: Path, record: dict) -> dict:
    """Write run.json (last) and move the finished ``work`` folder to ``out_dir``."""
    for pattern in ("relax.*.restart", "relax.*.ku", "grow.*.restart"):  # only to resume an unfinished run
        for leftover in work.glob(pattern):
            leftover.unlink()
    record = space.write_run(work, record)
    if out_dir.exists():
        shutil.rmtree(out_dir)
    work.rename(out_dir)
    return record


def write_failure(work: Path, reason: str, params: dict, exit_status=None, log_tail: str = "", wall: float = 0.0):
    """failure.json in the partial folder ``work``: why the run failed (read by record_failure)."""
    work.mkdir(parents=True, exist_ok=True)
    (work / "failure.json").write_text(
        json.dumps(
            {
                "failed": True,
                "reason": reason,
                "exit_status": exit_status,
                "log_tail": log_tail,
                "params": params,
                "wall_seconds": round(wall, 3),
            },
            indent=1,
        )
        + "\n"
    )


def record_failure(out_dir) -> dict:
    """Turn the partial folder of a failed run into ``out_dir`` with a run.json that says so.

    The report lists such runs instead of dropping them; delete the folder to try again.
    """
    out_dir = Path(out_dir)
    work = out_dir.with_name(out_dir.name + ".tmp")
    failure = json.loads((work / "failure.json").read_text())
    record = {**failure, "provenance": provenance(), "status": {"stop_reason": "failed"}}
    return _finish(work, out_dir, record)


#: Relative growth of K + U between relaxation checkpoints that counts as a blow-up: the
#: relaxation only dissipates, and velocity Verlet's energy error is far below this.
ENERGY_GROWTH_TOLERANCE = 1e-3


def check_relaxation_energy(series: Path, work: Path):
    """Raise RunError if K or U is not finite, or K + U grew between checkpoints."""
    if not series.exists():
        return
    rows = [l.split() for l in series.read_text().splitlines() if l and not l.startswith("#")]
    if not rows:
        return
    try:
        energy = [(int(r[0]), float(r[2]), float(r[3])) for r in rows]
    except (ValueError, IndexError) as exc:
        raise RunError(f"run {work} failed: unreadable relax.dat ({exc})") from exc
    previous = None
    for step, k, u in energy:
        if not (math.isfinite(k) and math.isfinite(u)):
            raise RunError(f"run {work} failed: K = {k}, U = {u} at step {step} (NaN or blow-up)")
        if previous is not None and k + u > previous[1] * (1 + ENERGY_GROWTH_TOLERANCE) + 1e-300:
            raise RunError(
                f"run {work} failed: K + U grew from {previous[1]:.6e} (step "
                f"{previous[0]}) to {k + u:.6e} (step {step}) during the relaxation "
                "(blow-up: time step too large?)"
            )
        previous = (step, k + u)


def resume_point(work: Path, rendered: str):
    """(stage, checkpoint, step) to resume an interrupted run in ``work``, or None.

    Only a partial run of exactly the same input that got past a checkpoint (and did not
    finish) is resumed; anything else starts again from scratch.  A relaxation checkpoint
    (relax.resume: checkpoint k and its step) wins over a growth checkpoint (grow.resume:
    its step, written with grow_ckpt > 0).
    """
    try:
        if (work / "status.txt").exists() or (work / "in.lammps").read_text() != rendered:
            return None
    except OSError:
        return None
    try:
        k, step = (int(v) for v in (work / "relax.resume").read_text().split()[:2])
        if k > 0 and (work / f"relax.{k}.restart").is_file():
            return ("relaxation", k, step)
    except (OSError, ValueError):
        pass
    try:
        step = int((work / "grow.resume").read_text().split()[0])
        if step > 0 and (work / f"grow.{step}.restart").is_file():
            return ("growth", step, step)
    except (OSError, ValueError, IndexError):
        pass
    return None


#: Per stage: the tables (first column: step) and dumps its interrupted attempt may have
#: written past the checkpoint.  A resumed growth redoes the relaxation from its start.
_STAGE_OUTPUTS = {
    "relaxation": (("relax.dat",), ("dump.relax.lammpstrj",)),
    "growth": (("grow.dat", "branches.dat", "relax.dat"), ("dump.grow.lammpstrj", "dump.relax.lammpstrj")),
}


def truncate_outputs(work: Path, stage: str, step: int):
    """Drop the output an interrupted attempt wrote after ``step`` of ``stage``."""
    tables, dumps = _STAGE_OUTPUTS[stage]
    for name in tables:
        series = work / name
        if not series.exists():
            continue
        if stage == "growth" and name == "relax.dat":
            series.unlink()  # the relaxation starts again after the resumed growth
            continue
        lines = series.read_text().splitlines(keepends=True)
        kept = [l for l in lines if l.startswith("#") or int(l.split()[0]) <= step]
        series.write_text("".join(kept))
    for name in dumps:
        if stage == "growth" and name == "dump.relax.lammpstrj":
            (work / name).unlink(missing_ok=True)
            continue
        _truncate_dump(work / name, step)


def _truncate_dump(dump: Path, step: int):
    """Cut a LAMMPS text dump before its first frame with a timestep above ``step``."""
    if dump.exists():
        with open(dump, "r+b") as fh:
            cut = None
            while True:
                start = fh.tell()
                line = fh.readline()
                if not line:
                    break
                if line.startswith(b"ITEM: TIMESTEP") and int(fh.readline()) > step:
                    cut = start
                    break
            if cut is not None:
                fh.truncate(cut)


def parse_assignments(items) -> dict:
    """``["rho=1.4", "PHI0=0.3"]`` -> {"rho": "1.4", "phi0": "0.3"}.

    Names are the template's (``phi0``) or the Make variables (``PHI0``); a bare word or an
    unknown name is an error.
    """
    by_make = {p.make: p.name for p in PARAMS.values()}
    out, errors = {}, []
    for item in items:
        name, sep, value = item.partition("=")
        name = name.strip()
        if not sep:
            errors.append(f"expected name=value, got {item!r}")
            continue
        name = name if name in PARAMS else by_make.get(name, name)
        out[name] = value.strip()
    if errors:
        raise ParameterError(errors + [f"names: {', '.join(PARAMS)}"])
    return out


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", required=True, help="run folder to create")
    parser.add_argument("--np", type=int, default=1, help="MPI ranks (default 1)")
    parser.add_argument("--template", default=str(TEMPLATE), help="LAMMPS template")
    parser.add_argument("--quiet", action="store_true", help="no progress lines")
    parser.add_argument(
        "--keep-going",
        action="store_true",
        help="a LAMMPS failure is recorded as a failed run (run.json with "
        "failed: true) and the exit status is 0, so a campaign goes on",
    )
    parser.add_argument("assignments", nargs="*", help="name=value pairs")
    args = parser.parse_args(argv)
    values = {}
    try:
        if args.np < 1:
            raise ParameterError([f"NP = {args.np}: MPI ranks must be >= 1"])
        values = parse_assignments(args.assignments)
        record = run_simulation(args.out, values, ranks=args.np, template=args.template, quiet=args.quiet)
    except ParameterError as exc:
        print(f"error: invalid parameters for {args.out}:", file=sys.stderr)
        for message in exc.messages:
            print(f"  {message}", file=sys.stderr)
        missing_branch = [m for m in exc.messages if m.startswith("RESTART_IN")]
        if args.keep_going and missing_branch and len(exc.messages) == 1:
            # the growth this branch needs failed: record the branch as failed too
            work = Path(args.out).with_name(Path(args.out).name + ".tmp")
            write_failure(work, f"no branch to relax: {missing_branch[0]}", values)
            record_failure(args.out)
            return 0
        return 2
    except plugin.PluginError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except RunError as exc:
        print(f"error: {exc}", file=sys.stderr)
        if args.keep_going:
            record_failure(args.out)
            print(f"[{args.out}] recorded as failed; the campaign goes on", file=sys.stderr)
            return 0
        return 1
    st = record["status"]
    if st["stop_reason"] == "growth_only":
        print(f"[{args.out}] finished: growth with branches, {record['wall_seconds']:.1f} s wall", flush=True)
    else:
        print(
            f"[{args.out}] finished: relaxation stopped by {st['stop_reason']} at "
            f"t = {st['t_end']:.4g}, {record['wall_seconds']:.1f} s wall",
            flush=True,
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
