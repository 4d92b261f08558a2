"""Builders shared by the tests: run parameters and synthetic campaign records.

Tests import the parameter sets (``TINY_RUN``) and reach the builders through the fixtures
of conftest.py (``tiny_run``, ``synthetic_runs``); this module is not a test module.
"""

import itertools
import math
from pathlib import Path

import numpy as np

#: A run small enough for seconds, dense enough for a rigid contact network: 64 disks grown
#: fast to phi = 0.88, growth frames dumped with their forces.
TINY_RUN = {
    "rho": 1.4,
    "phi": 0.88,
    "N": 64,
    "seed": 3,
    "phi0": 0.40,
    "gr": 0.05,
    "dtfactor": 50,
    "tmax": 0.5,
    "t_first": 0.01,
    "ppd": 4,
    "adapt_every": 1,
    "grow_dump": 2000,
}


def synthetic_runs(
    rho,
    phi_c,
    b=0.25,
    mu=1.0,
    a_p=0.06,
    psi=1.04,
    a_z=9.8,
    zeta=0.55,
    a_plus=0.11,
    eta=0.96,
    a_m=3.8,
    lam=0.976,
    seeds=(1, 2, 3),
    noise=0.02,
):
    rng = np.random.default_rng(int(rho * 100))
    runs = []
    for seed in seeds:
        for dphi in [-0.01, -0.003, 2e-4, 5e-4, 1e-3, 2e-3, 5e-3, 1e-2, 2e-2, 4e-2]:
            phi = phi_c + dphi
            jammed = dphi > 0

            def e():
                return math.exp(rng.normal(0, noise))

            d = b * dphi**mu * e() if jammed else 0.0
            t = np.logspace(-2, 2, 40)
            runs.append(
                {
                    "rho": rho,
                    "phi": phi,
                    "seed": seed,
                    "N": 1024,
                    "kn": 4e5,
                    "stop_reason": "ku_stop" if jammed else "unjammed",
                    "mean_overlap": d,
                    "max_overlap": a_m * d**lam * e() if jammed else 0.0,
                    "z": 4 + a_z * d**zeta * e() if jammed else 0.0,
                    "pressure": 4e5 * a_p * d**psi * e() if jammed else 0.0,
                    "g_plus": a_plus * d**-eta * e() if jammed else float("nan"),
                    "n_backbone": 1000 if jammed else 0,
                    "rattler_fraction": 0.05,
                    "time": t,
                    "chi": np.exp(-((t / 2.0) ** 1.2)),
                }
            )
    return runs


def brute_force_backbone(f, kn, etan, min_contacts=3):
    """Contacts of every pair (minimum image), rattlers removed until none is left."""
    box = [float(b) for b in f.box]
    contacts = []
    for a, b in itertools.combinations(range(f.n), 2):
        d = [float(f.pos[a][k] - f.pos[b][k]) for k in range(2)]
        d = [x - box[k] * round(x / box[k]) for k, x in enumerate(d)]
        r = math.hypot(*d)
        overlap = float(f.radius[a] + f.radius[b]) - r
        if overlap > 0:
            vn = sum((float(f.vel[a][k]) - float(f.vel[b][k])) * d[k] / r for k in range(2))
            contacts.append((a, b, r, overlap, kn * overlap - etan * vn))
    alive, passes = set(range(f.n)), 0
    while True:
        passes += 1
        count = dict.fromkeys(alive, 0)
        for a, b, *_ in contacts:
            if a in alive and b in alive:
                count[a] += 1
                count[b] += 1
        rattlers = {k for k, c in count.items() if c < min_contacts}
        if not rattlers:
            break
        alive -= rattlers
    backbone = [c for c in contacts if c[0] in alive and c[1] in alive]
    area = box[0] * box[1]
    return {
        "alive": alive,
        "passes": passes,
        "n_contacts": len(backbone),
        "z": 2 * len(backbone) / len(alive),
        "mean_overlap": sum(c[3] for c in backbone) / len(backbone),
        "max_overlap": max(c[3] for c in backbone),
        "pressure": sum(c[2] * c[4] for c in backbone) / area,
        "n_contacts_all": len(contacts),
    }


def frame_into_lammps(lmp, f, velocities=True):
    """Put a 2D frame (analysis.core.dumps.Frame) into an empty in-process LAMMPS: box, disks with
    their radii and masses, and their velocities (or none)."""
    for cmd in [
        "units lj",
        "dimension 2",
        "atom_style sphere 1",
        "boundary p p p",
        "comm_modify vel yes",
        "atom_modify map array",
        f"region box block 0 {float(f.box[0])!r} 0 {float(f.box[1])!r} -0.5 0.5",
        "create_box 2 box",
    ]:
        lmp.command(cmd)
    x = np.column_stack([f.pos, np.zeros(f.n)])
    v = np.column_stack([f.vel if velocities else np.zeros_like(f.pos), np.zeros(f.n)])
    lmp.create_atoms(f.n, f.ids.tolist(), f.types.tolist(), x.ravel().tolist(), v.ravel().tolist())
    lmp.numpy.extract_atom("radius")[:] = f.radius
    lmp.numpy.extract_atom("rmass")[:] = f.mass


def write_result_records(folder, runs) -> list:
    """Write flat run records (as synthetic_runs makes them; ``evidence`` where given) as
    result.json files through the one writer of result records (analysis.core.record.write_result);
    return their paths."""
    from analysis.core.record import write_result

    paths = []
    for k, r in enumerate(runs):
        run_dir = Path(folder) / f"run-{k}"
        run_dir.mkdir(parents=True, exist_ok=True)
        write_result(
            run_dir,
            {
                "params": {"rho": r["rho"], "phi": r["phi"], "seed": r["seed"], "N": r["N"], "kn": r["kn"]},
                "stop_reason": r["stop_reason"],
                "g_plus": r["g_plus"],
                "provenance": {},
                "static": {
                    k2: r[k2]
                    for k2 in ("mean_overlap", "max_overlap", "z", "pressure", "n_backbone", "rattler_fraction")
                }
                | {"K_over_U": 1e-7 if r["stop_reason"] == "ku_stop" else float("inf")},
                "relaxation": {"time": list(r["time"]), "chi": list(r["chi"])},
            }
            | ({"sizes": {"R": r["R"]}} if "R" in r else {})
            | ({"evidence": r["evidence"]} if "evidence" in r else {}),
        )
        paths.append(run_dir / "result.json")
    return paths


def seed_plugin(build) -> None:
    """Copy the project's compiled pair style plugin (``build/plugins/``, which ``make test``
    builds first) into a test's own build folder, so that a campaign there does not compile it
    again (about 5 s each).  The copies keep their times, so Make's rule for the library sees
    it up to date exactly when the project's own is."""
    import shutil

    source = Path(__file__).resolve().parents[1] / "build" / "plugins"
    if source.is_dir():
        target = Path(build) / "plugins"
        target.mkdir(parents=True, exist_ok=True)
        for lib in source.glob("*.so"):
            if not (target / lib.name).exists():
                shutil.copy2(lib, target / lib.name)
