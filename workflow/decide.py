"""The decision of a relaxation cut before the paper's criterion: an energy minimisation.

    python -m workflow.decide RUN_DIR [--frame -1] [--ftol 1e-13] [--maxiter 5000000]
    python -m workflow.decide RUN_DIR --if-outdated   # again only if its quench ran out below MAXITER

A relaxation cut at TMAX (or on its U plateau) without the paper's K/U < 1e-6 is decided by
quenching its final state: FIRE (LAMMPS ``min_style fire``, ``inputs/minimise.lmp``) under
the elastic part of the contact law (eta_n = 0), until the largest force on any particle is
below ``ftol`` k_n sigma_L.  The rule that turns the minimum into a verdict, and the range of
K/U at the cut inside which it agrees with the paper's relaxation, belong to
:func:`analysis.run.verdict.minimised_verdict`; this module runs LAMMPS and keeps the record.

RUN_DIR/minimised.json (written last, via a temporary file) holds the minimum: U/N at the
start and at the end [k_n sigma_L^2], the largest force at the end [k_n sigma_L], the
iterations, the contacts left, whether the quench converged, K/U of the state it started
from (of every particle, and of the network: K_network/U, rattlers excluded, with the
share of particles in the network), the tolerances, the wall time and the provenance.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from analysis.core.dumps import DumpError, Frame, frame_data, open_dump

from workflow import plugin
from workflow.lammps import lammps_executable
from analysis.core.files import temporary
from analysis.core.provenance import provenance

__all__ = [
    "MINIMISE_TEMPLATE",
    "FTOL_KN",
    "MAXITER",
    "DECOMPRESSION_MAXITER",
    "write_state",
    "read_state",
    "minimise_frame",
    "quench_outdated",
    "redecide",
    "complete_gate",
    "decompression_jamming_point",
    "decompression_outdated",
    "decompressed",
    "decompress_run",
    "decide_run",
    "main",
]

MINIMISE_TEMPLATE = Path(__file__).resolve().parents[1] / "inputs" / "minimise.lmp"
#: The force tolerance of the quench [k_n sigma_L]: the largest force component of any
#: particle (min_modify norm max).  A contact at delta phi = 1e-8 carries about 3e-9 k_n.
FTOL_KN = 1e-13
#: FIRE iterations at most.  Near phi_J the iterations to FTOL_KN grow: of 149 quenches in a
#: quick campaign at N = 1024, 141 converged within 173,245 iterations; two probes at rho = 2.4
#: that ran out at the former cap of 200,000 (fmax 3.5e-9 and 7.5e-8 k_n sigma_L) converged
#: after 1,771,445 and 897,548, at the U/N they had at 200,000 (to 4 digits).
MAXITER = 5_000_000
#: FIRE iterations at most for each trial of a decompression (and its first quench).  Near a
#: configuration's own phi_J a trial can crawl: one at U/N = 3e-13 k_n sigma_L^2 (rho = 2.4,
#: N = 1024) still had fmax = 2.8e-11 k_n sigma_L after 3.9 million iterations and ran out
#: at 5,000,000, 30 minutes of one core.  At rho = 2.4 a cap of 1,000,000 left 3-4 trials
#: undecided in each of 5 of 5 decompressions (about 15 core-minutes each), as 200,000 had in
#: 16 of about 20; at rho = 2.0 none was undecided at 200,000.  So the former cap: a trial
#: undecided at it is recorded and its configuration left out of the fit against its own
#: phi_J (analysis.campaign.critical.decompression_certified), a bounded cost, not a verdict.
DECOMPRESSION_MAXITER = 200_000
#: The record a decision writes in its run folder.
RECORD = "minimised.json"


def write_state(frame, path) -> None:
    """A LAMMPS data file (atom_style sphere) of ``frame``: its box, types, diameters,
    masses (as densities of disks or spheres) and positions, to 17 digits."""
    n, dim = frame.n, frame.dim
    box = np.asarray(frame.box, float)
    pos = np.mod(np.asarray(frame.pos, float), box)  # inside [0, L) of the periodic box
    diameter = 2.0 * np.asarray(frame.radius, float)
    # atom_style sphere reads a density: per area in 2D (LAMMPS' disc masses with dimension 2
    # are set by `set density/disc`; the quench's masses only pace FIRE, not its minimum)
    volume = np.pi / 4 * diameter**2 if dim == 2 else np.pi / 6 * diameter**3
    density = np.asarray(frame.mass, float) / volume
    ntypes = int(np.max(frame.types))
    zlo, zhi = (-0.5, 0.5) if dim == 2 else (0.0, box[2])
    lines = [
        f"state for inputs/minimise.lmp (step {frame.step})",
        "",
        f"{n} atoms",
        f"{ntypes} atom types",
        "",
        f"0 {box[0]:.17g} xlo xhi",
        f"0 {box[1]:.17g} ylo yhi",
        f"{zlo:.17g} {zhi:.17g} zlo zhi",
        "",
        "Atoms # sphere",
        "",
    ]
    z = np.zeros(n) if dim == 2 else pos[:, 2]
    for i in range(n):
        lines.append(
            f"{int(frame.ids[i])} {int(frame.types[i])} {diameter[i]:.17g} "
            f"{density[i]:.17g} {pos[i, 0]:.17g} {pos[i, 1]:.17g} {z[i]:.17g}"
        )
    Path(path).write_text("\n".join(lines) + "\n")


def _read_keys(path: Path) -> dict:
    out = {}
    for line in path.read_text().splitlines():
        key, _, value = line.partition(" ")
        out[key] = float(value)
    return out


def read_state(path) -> Frame:
    """The state of a data file written by :func:`write_state` or by inputs/minimise.lmp
    (``out_data``: LAMMPS' write_data, atom_style sphere) as a Frame (at rest, step 0)."""
    lines = Path(path).read_text().splitlines()
    box, dim = [], 2
    for line in lines:
        words = line.split()
        if len(words) == 4 and words[2:] in (["xlo", "xhi"], ["ylo", "yhi"], ["zlo", "zhi"]):
            box.append((float(words[0]), float(words[1])))
    start = next(k for k, line in enumerate(lines) if line.startswith("Atoms"))
    rows = []
    for line in lines[start + 1 :]:
        words = line.split()
        if not words:
            if rows:
                break
            continue
        if not words[0].lstrip("-").isdigit():
            break
        rows.append(words[:7])
    a = np.array(rows, dtype=float)
    order = np.argsort(a[:, 0])
    a = a[order]
    lo = np.array([b[0] for b in box])
    if box[2][1] - box[2][0] <= 1.0 + 1e-12 and np.all(a[:, 6] == 0.0):
        dim = 2
    else:
        dim = 3
    sides = np.array([b[1] - b[0] for b in box])[:dim]
    diameter = a[:, 2]
    volume = np.pi / 4 * diameter**2 if dim == 2 else np.pi / 6 * diameter**3
    pos = np.mod(a[:, 4 : 4 + dim] - lo[:dim], sides)
    return Frame(
        ids=a[:, 0].astype(int),
        types=a[:, 1].astype(int),
        pos=pos,
        vel=np.zeros_like(pos),
        radius=diameter / 2,
        mass=a[:, 3] * volume,
        box=sides,
        step=0,
    )


def minimise_frame(
    frame,
    kn: float,
    ftol_kn: float = FTOL_KN,
    maxiter: int = MAXITER,
    dt: float = 1e-4,
    lib: str | None = None,
    work: Path | None = None,
    scale: float = 1.0,
    out_data: Path | None = None,
) -> dict:
    """Quench ``frame`` (analysis.core.dumps.Frame) by FIRE at eta_n = 0; return the minimum.

    U per particle in units of k_n sigma_L^2 (sigma_L = 1 in the runs' units), the largest
    force in units of k_n sigma_L; ``converged``: the force tolerance was reached (else the
    iterations ran out); ``phi``: the area (volume) fraction quenched at.  ``scale``: every
    diameter multiplied by it first (positions and box kept: a decompression if < 1);
    ``out_data``: the minimised state written there (a data file, :func:`read_state`).
    """
    if not 0 < ftol_kn < 1e-3:
        raise ValueError(f"ftol = {ftol_kn} k_n sigma_L outside the allowed range (0, 1e-3)")
    if not 1 <= maxiter <= 10**8:
        raise ValueError(f"maxiter = {maxiter} outside the allowed range [1, 1e8]")
    lib = lib or str(plugin.ensure_built())
    own = work is None
    work = Path(tempfile.mkdtemp(prefix="minimise-")) if own else Path(work)
    work.mkdir(parents=True, exist_ok=True)
    try:
        write_state(frame, work / "state.data")
        variables = {
            "data": "state.data",
            "dim": str(frame.dim),
            "kn": repr(float(kn)),
            "ftol_kn": repr(float(ftol_kn)),
            "maxiter": str(int(maxiter)),
            "dt": repr(float(dt)),
            "scale": repr(float(scale)),
            "write_out": "1" if out_data else "0",
            "out_data": str(Path(out_data).resolve()) if out_data else "minimised.data",
            "plugin": lib,
        }
        cmd = lammps_executable() + ["-in", str(MINIMISE_TEMPLATE), "-log", "log.lammps", "-echo", "none", "-nocite"]
        cmd += [word for name, value in variables.items() for word in ("-var", name, value)]
        env = dict(os.environ, OMP_NUM_THREADS="1")
        start = time.time()
        proc = subprocess.run(cmd, cwd=work, capture_output=True, text=True, env=env)
        wall = time.time() - start
        if proc.returncode != 0 or not (work / "minimise.txt").exists():
            tail = "\n".join((proc.stdout + proc.stderr).splitlines()[-15:])
            raise RuntimeError(f"the minimisation failed (exit {proc.returncode}):\n{tail}")
        keys = _read_keys(work / "minimise.txt")
        log = (work / "log.lammps").read_text()
        found = re.findall(r"Stopping criterion = (.+)", log)
    finally:
        if own:
            shutil.rmtree(work, ignore_errors=True)
    n = keys["n_atoms"]
    fmax = keys["fmax_end"] / kn
    return {
        "U_start_per_particle": keys["U_start"] / n / kn,
        "U_per_particle": keys["U_end"] / n / kn,
        "fmax": fmax,
        "iterations": int(keys["iterations"]),
        "contacts": int(keys["contacts_end"]),
        "converged": bool(fmax < ftol_kn or keys["U_end"] == 0.0),
        "stopping_criterion": found[-1].strip() if found else "",
        "phi": keys["phi"],
        "scale": float(scale),
        "ftol": ftol_kn,
        "maxiter": int(maxiter),
        "units": "U per particle [k_n sigma_L^2], fmax [k_n sigma_L]",
        "wall_seconds": round(wall, 3),
    }


def decompression_jamming_point(
    frame,
    kn: float,
    tol: float,
    lo: float,
    hi: float | None = None,
    lib: str | None = None,
    out_data: Path | None = None,
    **quench,
) -> dict:
    """The jamming point of one configuration by quasi-static decompression (O'Hern et al.,
    PRE 68, 011306, 2003): from the jammed state at the upper end, each trial phi is the
    lowest jammed state so far with its diameters scaled down at fixed positions, quenched;
    a jammed trial becomes the new upper end (and the state the next trial starts from), an
    unjammed one the lower end, until the bracket is at most ``tol`` wide.

    ``frame``: a jammed state (its own phi is the upper end unless ``hi`` is given); ``lo``:
    an area fraction at which it is unjammed.  Returns {bracket: [lo, hi], trials: [(phi,
    verdict)], phi_J: the bracket's middle}; ``out_data``: the jammed state at the upper end
    written there.  The verdict is analysis.run.relaxation's :func:`minimised_verdict` (its K/U
    range does not apply: the state is at rest); each quench runs to DECOMPRESSION_MAXITER
    iterations at most unless ``maxiter`` is given.
    """
    from analysis.run.verdict import minimised_verdict

    quench.setdefault("maxiter", DECOMPRESSION_MAXITER)
    hi = frame.phi if hi is None else hi
    if not 0 < lo < hi:
        raise ValueError(f"decompression bracket ({lo}, {hi}]: needs 0 < lo < hi")
    trials = []
    with tempfile.TemporaryDirectory(prefix="decompress-") as tmp:

        def verdict(state, phi):
            out = Path(tmp) / "trial.data"
            m = minimise_frame(state, kn, lib=lib, scale=(phi / state.phi) ** (1.0 / state.dim), out_data=out, **quench)
            v = minimised_verdict(m, ku_cut=None)
            trials.append(
                (phi, v, m["U_per_particle"], m["atom_steps"] if "atom_steps" in m else m["iterations"] * state.n)
            )
            return v, (read_state(out) if v == "jammed" else None)

        v, state = verdict(frame, hi)
        if v != "jammed":
            raise ValueError(f"decompression: the state is not jammed at its upper end phi = {hi}")
        v_lo, _ = verdict(state, lo)
        if v_lo == "jammed":
            raise ValueError(f"decompression: the state is still jammed at its lower end phi = {lo}: give a lower one")
        while hi - lo > tol:
            mid = 0.5 * (lo + hi)
            v, quenched = verdict(state, mid)
            if v == "jammed":
                hi, state = mid, quenched
            else:
                lo = mid
        if out_data is not None:
            write_state(state, out_data)
    return {
        "bracket": [lo, hi],
        "phi_J": 0.5 * (lo + hi),
        "tol": tol,
        "maxiter": int(quench["maxiter"]),
        "atom_steps": int(sum(t[3] for t in trials)),
        "trials": [{"phi": p, "verdict": v, "U_per_particle": u} for p, v, u, _ in trials],
    }


def decompress_run(run_dir, lo: float, tol: float, lib: str | None = None, out: Path | None = None) -> dict:
    """The jamming point of the configuration a run ended in, by decompression: its final
    state quenched (:func:`minimise_frame`), then :func:`decompression_jamming_point` from
    (``lo``, its phi].  Writes and returns RUN_DIR/decompressed.json (or ``out``)."""
    run_dir = Path(run_dir)
    record = json.loads((run_dir / "run.json").read_text())
    kn = float(record["params"]["kn"])
    universe = open_dump(run_dir / "dump.relax.lammpstrj")
    state = frame_data(
        universe.trajectory[-1], universe.dump_path, types=universe.atoms.types, trajectory=universe.trajectory
    )
    with tempfile.TemporaryDirectory(prefix="decompress-") as tmp:
        minimise_frame(
            state,
            kn,
            lib=lib,
            dt=float(record["status"]["dt"]),
            maxiter=DECOMPRESSION_MAXITER,
            out_data=Path(tmp) / "minimised.data",
        )
        quenched = read_state(Path(tmp) / "minimised.data")
    found = decompression_jamming_point(quenched, kn, tol, lo=lo, lib=lib, dt=float(record["status"]["dt"]))
    found |= {
        "run": str(run_dir),
        "phi_run": float(record["params"]["phi"]),
        "phi_quenched": quenched.phi,
        "method": "the final state quenched at its phi, its diameters scaled down at "
        "fixed positions, each quenched; bisection of the phi where U/N at the "
        "minimum leaves zero (O'Hern et al. 2003)",
        "provenance": provenance(),
    }
    with temporary(Path(out) if out else run_dir / "decompressed.json") as tmp:
        Path(tmp).write_text(json.dumps(found, indent=1, sort_keys=True) + "\n")
    return found


def _cut_state(run_dir: Path, universe, frame: int):
    """Frame ``frame`` of a relaxation dump (a Frame), its row of relax.dat, and what the
    quench's gate reads of it (analysis.run.verdict.cut_state): K/U of every particle and of
    the network, the network's share of the particles.  A hot start leaves its kinetic energy
    in rattlers, which have no contact to lose it in (verdict.ku_at_cut)."""
    from analysis.run.contacts import kinetic_energy, network_kinetic_energy
    from analysis.run.verdict import cut_state

    ts = universe.trajectory[frame]
    state = frame_data(ts, universe.dump_path, types=universe.atoms.types, trajectory=universe.trajectory)
    series = np.loadtxt(run_dir / "relax.dat", ndmin=2)
    row = series[series[:, 0] == state.step]
    ku_start = float(row[0, 4]) if len(row) else float("nan")
    k_network, n_backbone = network_kinetic_energy(state)
    return state, row, cut_state(ku_start, kinetic_energy(state.mass, state.vel), k_network, n_backbone, state.n)


def complete_gate(run_dir) -> bool:
    """Add to RUN_DIR's quench record what the gate reads of the state it quenched, if the
    record predates it (no backbone_fraction_start): computed from that frame of the
    relaxation dump, the quench itself kept (its minimum does not depend on it).  True if it
    was added."""
    record_file = Path(run_dir) / RECORD
    record = json.loads(record_file.read_text()) if record_file.exists() else None
    if record is None or "backbone_fraction_start" in record:
        return False
    universe = open_dump(Path(run_dir) / "dump.relax.lammpstrj")
    state, _, gate = _cut_state(Path(run_dir), universe, int(record["frame"]))
    if int(state.step) != int(record["step"]):
        raise RuntimeError(f"{run_dir}: frame {record['frame']} is step {state.step}, its quench's {record['step']}")
    with temporary(record_file) as tmp:
        Path(tmp).write_text(json.dumps(record | gate, indent=1, sort_keys=True) + "\n")
    return True


def decide_run(
    run_dir,
    frame: int = -1,
    ftol_kn: float = FTOL_KN,
    maxiter: int = MAXITER,
    lib: str | None = None,
    params: dict | None = None,
    status: dict | None = None,
) -> dict:
    """Quench frame ``frame`` of RUN_DIR's relaxation dump (the last: the state at the cut);
    write and return RUN_DIR/minimised.json.  ``params``, ``status``: the run's (read from
    its run.json when not given: a finished run)."""
    run_dir = Path(run_dir)
    if params is None or status is None:
        record = json.loads((run_dir / "run.json").read_text())
        params, status = record["params"], record["status"]
    universe = open_dump(run_dir / "dump.relax.lammpstrj")
    nframes = len(universe.trajectory)
    if not -nframes <= frame < nframes:
        raise ValueError(f"--frame {frame}: the relaxation has frames 0 ... {nframes - 1}")
    state, row, gate = _cut_state(run_dir, universe, frame)
    result = minimise_frame(state, float(params["kn"]), ftol_kn, maxiter, dt=float(status["dt"]), lib=lib)
    result.update(
        {
            "step": int(state.step),
            "time": float(row[0, 1]) if len(row) else None,
            **gate,
            "frame": frame % nframes,
            "atom_steps": result["iterations"] * state.n,
            "provenance": provenance(),
        }
    )
    with temporary(run_dir / RECORD) as tmp:
        Path(tmp).write_text(json.dumps(result, indent=1, sort_keys=True) + "\n")
    return result


def decompression_outdated(record: dict | None) -> bool:
    """A decompression record (decompressed.json) with a trial undecided (its quench ran out,
    and the bisection took it as unjammed) made under a smaller cap than today's
    DECOMPRESSION_MAXITER (a record without its cap is of the former 200,000): made again, it
    can decide that trial."""
    from analysis.campaign.critical import decompression_certified

    if record is None or decompression_certified(record):
        return False
    return int(record.get("maxiter", 200_000)) < DECOMPRESSION_MAXITER


def decompressed(run_dir, lo: float, tol: float, lib: str | None = None) -> dict:
    """RUN_DIR/decompressed.json, reused when there and not outdated
    (:func:`decompression_outdated`), else made by :func:`decompress_run`."""
    record = Path(run_dir) / "decompressed.json"
    found = json.loads(record.read_text()) if record.exists() else None
    if found is None or decompression_outdated(found):
        found = decompress_run(run_dir, lo=lo, tol=tol, lib=lib)
    return found


def quench_outdated(record: dict | None) -> bool:
    """A quench record (minimised.json) that ran out of iterations below today's MAXITER: its
    state is not yet decided, and a longer quench can decide it."""
    return record is not None and not record["converged"] and int(record["maxiter"]) < MAXITER


def redecide(run_dir) -> bool:
    """Quench RUN_DIR's final state again if its record is outdated (:func:`quench_outdated`);
    True if it was (else a record made before the gate's entries gets them:
    :func:`complete_gate`).  A finished run only: its run.json gives the contact law and time step."""
    record_file = Path(run_dir) / RECORD
    record = json.loads(record_file.read_text()) if record_file.exists() else None
    if not quench_outdated(record):
        complete_gate(run_dir)
        return False
    params = json.loads((Path(run_dir) / "run.json").read_text())["params"]
    lib = params.get("plugin")
    decide_run(run_dir, lib=lib if lib and lib != "none" and Path(lib).is_file() else None)
    return True


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run_dir")
    parser.add_argument("--frame", type=int, default=-1, help="the relaxation frame to quench (default: the last)")
    parser.add_argument(
        "--ftol", type=float, default=FTOL_KN, help="force tolerance [k_n sigma_L] (default %(default)g)"
    )
    parser.add_argument("--maxiter", type=int, default=MAXITER, help="FIRE iterations at most (default %(default)d)")
    parser.add_argument(
        "--decompress",
        type=float,
        metavar="LO",
        help="instead: the jamming point of the run's final configuration by "
        "decompression, bisected from (LO, its phi] (decompressed.json)",
    )
    parser.add_argument("--tol", type=float, default=1e-6, help="the decompression's tolerance")
    parser.add_argument(
        "--if-outdated",
        action="store_true",
        help="only if the run's quench ran out of iterations below MAXITER "
        "(a record of a former cap); silent otherwise",
    )
    parser.add_argument("--out", help="the decompression's record (default RUN_DIR/decompressed.json)")
    args = parser.parse_args(argv)
    try:
        if args.decompress is not None:
            d = decompress_run(args.run_dir, args.decompress, args.tol, out=args.out)
            print(
                f"[{args.run_dir}] phi_J by decompression: {d['phi_J']:.8f} "
                f"(bracket {d['bracket'][0]:.8f} ... {d['bracket'][1]:.8f}; run at phi = "
                f"{d['phi_run']})"
            )
            return 0
        if args.if_outdated:
            if redecide(args.run_dir):
                r = json.loads((Path(args.run_dir) / RECORD).read_text())
                print(
                    f"[{args.run_dir}] quenched again (its quench had run out below "
                    f"{MAXITER} iterations): U/N = {r['U_per_particle']:.3e} k_n sigma_L^2, "
                    f"converged = {r['converged']}"
                )
            return 0
        r = decide_run(args.run_dir, args.frame, args.ftol, args.maxiter)
    except (OSError, ValueError, RuntimeError, DumpError) as exc:
        print(f"error: decide {args.run_dir}: {exc}", file=sys.stderr)
        return 1
    print(
        f"[{args.run_dir}] quenched from K/U = {r['K_over_U_start']:.3g}: "
        f"U/N = {r['U_per_particle']:.3e} k_n sigma_L^2, fmax = {r['fmax']:.2e} k_n sigma_L, "
        f"{r['iterations']} iterations, {r['contacts']} contacts"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
