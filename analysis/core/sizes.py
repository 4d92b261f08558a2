"""Size distributions of the particles, and their exact random insertion.

The owner of every size distribution the template runs:

* ``bidisperse`` (the paper's): a number fraction ``x_large`` of large particles of diameter
  sigma_L = 1 and the rest small, sigma_S = 1/rho.  x_large = 1/2 is the paper's 50:50 mixture.
* ``mono``: every particle of diameter 1 (R = 0; rho and x_large are not used, the two types
  are labels only).  The template inserts these two itself (``create_atoms random``, large
  first, every centre distance at least the sum of the two radii).
* ``uniform`` and ``lognormal``: continuous number distributions of the diameter with mean
  <sigma> = 1 and relative standard deviation R (Eq. 4 of the paper, the size dispersity);
  R = 0 given means the R of the paper's 50:50 mixture of size ratio rho, (rho - 1)/(rho + 1)
  (:func:`matching_R`), so that a campaign's size ratios compare distributions at equal R:
  uniform on [1 - sqrt(3) R, 1 + sqrt(3) R] (R < 1/sqrt(3)), and log-normal with
  ln sigma ~ Normal(-s^2/2, s^2), s^2 = ln(1 + R^2).  The N diameters are the distribution's
  quantiles at (k + 1/2)/N, k = 0 ... N-1, rescaled to a mean of exactly 1: no sampling noise
  in R (the sample's R is within O(1/N) of the given one, and is recorded), the randomness
  of a seed is all in the positions.

Units after growth (:data:`UNITS`, the template's ``unit_length``, Make's ``UNITS``): the unit
length is sigma_L (``large``: the large particles; monodisperse: every particle; the paper's,
and the default for ``bidisperse`` and ``mono``) or the mean diameter <sigma> (``mean``: any
distribution, and always the continuous ones); the unit mass m_u is the mass of a particle of
unit diameter at the workflow's fixed mass density (disc masses in 2D, sphere masses in 3D);
eta_n = 1.  The choice matters when distributions are compared at the same k_n, eta_n and g_r
numbers: in large units a bidisperse mixture's mean particle is lighter than 1, so its damping
time m/eta_n is shorter by ((1 + 1/rho)/2)^d than that of a continuous distribution's mean
particle (0.73 at rho = 1.4 in 2D).  ``UNITS = mean`` runs every distribution in the same units.
Runs in mean units are inserted by the workflow (:func:`insert`; bidisperse: large type 1,
small type 2), the others by the template's ``create_atoms``.

Insertion (:func:`insert`) is random sequential addition in the periodic box, largest
particle first, every pair at a centre distance >= r_i + r_j (its own pair distance, minimum
image), seeded (numpy's PCG64 with the run's seed), with a hard error when a particle finds
no place in ``maxtry`` attempts.  :func:`write_data` writes the LAMMPS data file that the
template reads with ``-var insert_file``.

    python -m analysis.core.sizes --dist uniform --R 0.2 --N 256 --phi0 0.4 --phi 0.84 --seed 1 \\
        --out insert.data
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys
from dataclasses import dataclass
from pathlib import Path

from analysis.core.physics import mass_density, particle_volume

from analysis.core.files import write_atomic

# the distributions are plain Python (the planner validates and costs runs with the system's
# Python, before the project's environment exists); numpy is needed for the insertion only
try:
    import numpy as np
except ImportError:  # pragma: no cover - the project's environment has it
    np = None

__all__ = [
    "DISTRIBUTIONS",
    "CONTINUOUS",
    "UNITS",
    "InsertionError",
    "unit_of",
    "inserted_by_workflow",
    "particle_types",
    "diameters",
    "relative_std",
    "box_side",
    "matching_R",
    "dispersity",
    "insert",
    "Packing",
    "write_data",
    "read_data",
    "read_types",
    "main",
]

#: The size distributions; the continuous ones are inserted by :func:`insert`.
DISTRIBUTIONS = ("bidisperse", "mono", "uniform", "lognormal")
CONTINUOUS = ("uniform", "lognormal")
#: The unit length after growth: ``large`` (sigma_L = 1), ``mean`` (<sigma> = 1), ``auto``
#: (large for bidisperse and mono, mean for the continuous distributions).
UNITS = ("auto", "large", "mean")
#: The largest R of the uniform distribution: its smallest diameter 1 - sqrt(3) R stays > 0.
UNIFORM_R_MAX = 1.0 / math.sqrt(3.0)


class InsertionError(RuntimeError):
    """N particles could not be placed without overlap; the message names N, phi0, maxtry."""


def unit_of(dist: str, units: str = "auto") -> str:
    """The unit length of a run: ``large`` (sigma_L = 1) or ``mean`` (<sigma> = 1)."""
    if units not in UNITS:
        raise ValueError(f"UNITS = {units!r}: one of {', '.join(UNITS)}")
    if units == "auto":
        return "mean" if dist in CONTINUOUS else "large"
    if units == "large" and dist in CONTINUOUS:
        raise ValueError(
            f"UNITS = large with DIST = {dist}: a continuous distribution has no "
            "large particles; use UNITS = mean or auto"
        )
    return units


def inserted_by_workflow(dist: str, units: str = "auto") -> bool:
    """Whether the workflow inserts the particles (:func:`insert`, a data file): every run in
    mean units; the template inserts the others (``create_atoms``)."""
    return unit_of(dist, units) == "mean"


def particle_types(dist: str, n: int, x_large: float = 0.5) -> list[int]:
    """LAMMPS types of the particles of :func:`diameters`, in its order: bidisperse large 1,
    small 2; every particle of a continuous or monodisperse distribution type 1."""
    if dist == "bidisperse":
        n_large = int(round(x_large * n))
        return [1] * n_large + [2] * (n - n_large)
    return [1] * n


def matching_R(rho: float) -> float:
    """R (Eq. 4) of the 50:50 bidisperse mixture of size ratio rho: (rho - 1)/(rho + 1)."""
    return (rho - 1.0) / (rho + 1.0)


def dispersity(dist: str, rho: float, R: float = 0.0, x_large: float = 0.5) -> float:
    """The R a run's diameters are drawn with: R as given, or matching_R(rho) if R = 0 for a
    continuous distribution; mono 0; bidisperse with a number fraction x of large particles
    sqrt(x (1 - x)) (1 - 1/rho)/(x + (1 - x)/rho) (x = 1/2: matching_R(rho))."""
    if dist == "mono":
        return 0.0
    if dist in CONTINUOUS:
        return R if R > 0 else matching_R(rho)
    if x_large == 0.5:  # the same number as matching_R, to the last bit
        return matching_R(rho)
    x, small = x_large, 1.0 / rho
    return math.sqrt(x * (1.0 - x)) * (1.0 - small) / (x + (1.0 - x) * small)


def diameters(
    dist: str, n: int, rho: float = 1.4, x_large: float = 0.5, R: float = 0.0, units: str = "auto"
) -> list[float]:
    """The n diameters at the end of growth, in the units above, sorted largest first.

    bidisperse: round(x_large n) of 1 and the rest 1/rho; mono: n of 1; uniform, lognormal:
    the quantiles (k + 1/2)/n of the distribution with mean 1 and relative standard deviation
    R (R = 0: matching_R(rho)), rescaled to a mean of exactly 1.  In mean units
    (:func:`unit_of`) bidisperse diameters are divided by their mean (at rho = 2, 50:50:
    4/3 and 2/3).
    """
    if dist in ("bidisperse", "mono"):
        n_large = int(round(x_large * n)) if dist == "bidisperse" else n
        out = [1.0] * n_large + [1.0 / rho] * (n - n_large)
        if unit_of(dist, units) == "mean":
            mean = math.fsum(out) / n
            out = [d / mean for d in out]
        return out
    if dist not in CONTINUOUS:
        raise ValueError(f"dist = {dist!r}: one of {', '.join(DISTRIBUTIONS)}")
    R = dispersity(dist, rho, R)
    if not R > 0:
        raise ValueError(
            f"R = {R}: must be > 0 for dist = {dist} (R = 0 takes the R of size ratio rho = {rho}, which is 0)"
        )
    q = [(k + 0.5) / n for k in range(n)]
    if dist == "uniform":
        if R >= UNIFORM_R_MAX:
            raise ValueError(f"R = {R}: dist = uniform needs R < 1/sqrt(3) = {UNIFORM_R_MAX:.4f}")
        out = [1.0 + math.sqrt(3.0) * R * (2.0 * x - 1.0) for x in q]
    else:
        s = math.sqrt(math.log1p(R * R))
        normal = statistics.NormalDist()
        out = [math.exp(-0.5 * s * s + s * normal.inv_cdf(x)) for x in q]
    mean = math.fsum(out) / n
    return sorted((d / mean for d in out), reverse=True)


def relative_std(sigma) -> float:
    """R = sqrt(<sigma^2> - <sigma>^2)/<sigma> of a set of diameters (Eq. 4 of the paper)."""
    sigma = [float(d) for d in sigma]
    mean = math.fsum(sigma) / len(sigma)
    var = math.fsum(d * d for d in sigma) / len(sigma) - mean * mean
    return math.sqrt(max(var, 0.0)) / mean


def box_side(sigma, phi: float, dim: int) -> float:
    """Side L of the cubic periodic box in which particles of diameters sigma fill phi."""
    return (math.fsum(particle_volume(float(d), dim) for d in sigma) / phi) ** (1.0 / dim)


@dataclass
class Packing:
    """Particles in a periodic box: pos (n, dim) in [0, L), diameter (n,), box side L."""

    pos: np.ndarray
    diameter: np.ndarray
    L: float

    @property
    def dim(self) -> int:
        return self.pos.shape[1]

    def min_gap(self) -> float:
        """min over pairs of |x_i - x_j| - (r_i + r_j) (minimum image; > 0: no overlap)."""
        from scipy.spatial import cKDTree

        tree = cKDTree(self.pos, boxsize=self.L)
        pairs = tree.query_pairs(float(self.diameter.max()), output_type="ndarray")
        if len(pairs) == 0:
            return float("inf")
        d = self.pos[pairs[:, 0]] - self.pos[pairs[:, 1]]
        d -= self.L * np.round(d / self.L)
        dist = np.sqrt(np.sum(d * d, axis=1))
        return float(np.min(dist - 0.5 * (self.diameter[pairs[:, 0]] + self.diameter[pairs[:, 1]])))


def insert(sigma, phi0: float, phi: float, seed: int, dim: int = 2, maxtry: int = 1000) -> Packing:
    """Random sequential addition of particles with final diameters ``sigma`` at phi0.

    The box side is that of phi for the final diameters (:func:`box_side`); the particles are
    inserted at the diameters sigma (phi0/phi)^(1/dim), largest first, each at a uniformly
    random point at least r_i + r_j from every particle j already placed (minimum image).
    Raise InsertionError if one finds no place in ``maxtry`` attempts.
    """
    sigma = np.asarray(sigma, dtype=float)
    n = len(sigma)
    L = box_side(sigma, phi, dim)
    d0 = sigma * (phi0 / phi) ** (1.0 / dim)
    order = np.argsort(-d0, kind="stable")
    rng = np.random.Generator(np.random.PCG64(seed))
    # cell list: cells at least the largest diameter wide, so a disk's possible overlaps lie
    # in its own and the neighbouring cells
    n_cell = max(1, int(L // d0.max()))
    if n_cell < 3:
        n_cell = 1
    cell = L / n_cell
    cells: dict[tuple, list[int]] = {}
    pos = np.zeros((n, dim))
    offsets = np.array(np.meshgrid(*[[-1, 0, 1]] * dim, indexing="ij")).reshape(dim, -1).T
    for placed, i in enumerate(order):
        for _attempt in range(maxtry):
            x = rng.random(dim) * L
            c = tuple((x // cell).astype(int) % n_cell)
            near = []
            for off in offsets if n_cell > 1 else offsets[:1] * 0:
                near.extend(cells.get(tuple((np.add(c, off)) % n_cell), ()))
            if near:
                dvec = pos[near] - x
                dvec -= L * np.round(dvec / L)
                if np.any(np.einsum("ij,ij->i", dvec, dvec) < (0.5 * (d0[near] + d0[i])) ** 2):
                    continue
            pos[i] = x
            cells.setdefault(c, []).append(i)
            break
        else:
            raise InsertionError(
                f"insertion failed: particle {placed + 1} of N = {n} (diameter {d0[i]:.4g} at "
                f"insertion) found no place in maxtry = {maxtry} attempts at phi0 = {phi0}; "
                "lower PHI0 or raise MAXTRY"
            )
    return Packing(pos=pos, diameter=d0, L=L)


def write_data(path, packing: Packing, comment: str = "", types=None) -> None:
    """A LAMMPS data file (atom_style sphere: id type diameter density x y z) of ``packing``.

    ``types`` (:func:`particle_types`; None: every particle of type 1, type 2 stays empty);
    every density is the workflow's (analysis.core.physics.mass_density), which the template
    sets again with ``set density/disc`` (2D) or ``set density`` (3D).  Written to
    ``path.tmp`` and renamed.
    """
    path = Path(path)
    L, dim = packing.L, packing.dim
    density = mass_density(dim)
    lines = [
        f"LAMMPS data file: {comment or 'random sequential insertion'}",
        "",
        f"{len(packing.diameter)} atoms",
        "2 atom types",
        "",
        f"0 {L!r} xlo xhi",
        f"0 {L!r} ylo yhi",
        ("-0.5 0.5 zlo zhi" if dim == 2 else f"0 {L!r} zlo zhi"),
        "",
        "Atoms # sphere",
        "",
    ]
    types = [1] * len(packing.diameter) if types is None else [int(v) for v in types]
    if len(types) != len(packing.diameter) or not set(types) <= {1, 2}:
        raise ValueError(f"types: {len(packing.diameter)} values of 1 or 2 needed")
    for k, (x, d, kind) in enumerate(zip(packing.pos, packing.diameter, types), 1):
        z = 0.0 if dim == 2 else x[2]
        lines.append(f"{k} {kind} {float(d)!r} {density!r} {float(x[0])!r} {float(x[1])!r} {float(z)!r}")
    write_atomic(path, "\n".join(lines) + "\n")


def read_data(path, dim: int = 2) -> Packing:
    """The packing of a data file written by :func:`write_data` (for tests and checks)."""
    text = Path(path).read_text().splitlines()
    L = float(text[5].split()[1])
    start = text.index("Atoms # sphere") + 2
    rows = np.array([[float(v) for v in line.split()] for line in text[start:] if line.strip()])
    return Packing(pos=rows[:, 4 : 4 + dim].copy(), diameter=rows[:, 2].copy(), L=L)


def read_types(path) -> list[int]:
    """The particle types of a data file written by :func:`write_data`."""
    text = Path(path).read_text().splitlines()
    start = text.index("Atoms # sphere") + 2
    return [int(line.split()[1]) for line in text[start:] if line.strip()]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--dist", choices=DISTRIBUTIONS, required=True)
    parser.add_argument(
        "--units", choices=UNITS, default="mean", help="unit length (the workflow inserts runs in mean units)"
    )
    parser.add_argument("--R", type=float, default=0.0, help="relative standard deviation (0: that of --rho)")
    parser.add_argument(
        "--rho",
        type=float,
        default=1.4,
        help="size ratio (bidisperse), or whose 50:50 mixture's R is taken if --R is 0",
    )
    parser.add_argument("--x-large", type=float, default=0.5, help="bidisperse: number fraction of large particles")
    parser.add_argument("--N", type=int, required=True)
    parser.add_argument("--phi0", type=float, required=True)
    parser.add_argument("--phi", type=float, required=True)
    parser.add_argument("--seed", type=int, required=True)
    parser.add_argument("--dim", type=int, default=2, choices=(2, 3))
    parser.add_argument("--maxtry", type=int, default=1000)
    parser.add_argument("--out", required=True)
    args = parser.parse_args(argv)
    try:
        sigma = diameters(args.dist, args.N, rho=args.rho, x_large=args.x_large, R=args.R, units=args.units)
        packing = insert(sigma, args.phi0, args.phi, args.seed, args.dim, args.maxtry)
    except (ValueError, InsertionError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    R = dispersity(args.dist, args.rho, args.R, args.x_large)
    write_data(
        args.out,
        packing,
        f"dist={args.dist} units={args.units} R={R} N={args.N} "
        f"phi0={args.phi0} phi={args.phi} seed={args.seed} "
        f"dim={args.dim}",
        types=particle_types(args.dist, args.N, args.x_large),
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
