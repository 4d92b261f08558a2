"""Reading the LAMMPS dumps of a run with MDAnalysis, in 2D and in double precision.

MDAnalysis keeps positions, velocities and forces in single precision and shifts positions by
the box's lower corner.  Overlaps near jamming are 1e-5 of a diameter or less, so the
templates also dump full-precision copies (``v_x64 v_y64 v_vx64 v_vy64``, and ``v_fx64
v_fy64`` in the final dump); MDAnalysis reads them as ``additional_columns`` into
``ts.data`` as float64, and :func:`frame_data` takes positions from there.  Everything here
is 2D: the z column and the z box length (1 in the templates) are ignored.
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

# the dumps carry no time (t = step * dt from the run record) and the optional columns are not
# in every dump: both MDAnalysis warnings are expected here
warnings.filterwarnings("ignore", message="Reader has no dt information")
warnings.filterwarnings("ignore", message="Some of the additional columns are not present")

__all__ = ["DumpError", "Frame", "open_dump", "frame_data", "box_lengths", "REQUIRED", "OPTIONAL"]

#: Columns every frame must have (beyond id, type, x, y, z, which MDAnalysis parses).
REQUIRED = ("radius", "mass", "v_x64", "v_y64", "v_vx64", "v_vy64")
#: Columns read when present.
OPTIONAL = ("v_fx64", "v_fy64", "c_contacts")


class DumpError(ValueError):
    """A dump file that cannot be analysed; the message names the file and the frame."""


@dataclass
class Frame:
    """One frame in 2D, double precision.

    ids, types: (n,) int; pos, vel: (n, 2) [l_u, l_u/t_u], wrapped into [0, L); radius,
    mass: (n,) [l_u, m_u]; box: (2,) side lengths [l_u]; step: LAMMPS timestep;
    force: (n, 2) or None (LAMMPS' total force); contacts: (n,) or None (compute contact/atom).
    """

    ids: np.ndarray
    types: np.ndarray
    pos: np.ndarray
    vel: np.ndarray
    radius: np.ndarray
    mass: np.ndarray
    box: np.ndarray
    step: int
    force: np.ndarray | None = None
    contacts: np.ndarray | None = None

    @property
    def n(self) -> int:
        return len(self.radius)

    @property
    def area(self) -> float:
        return float(self.box[0] * self.box[1])

    @property
    def phi(self) -> float:
        """Area fraction sum(pi r^2)/L^2 (overlaps not subtracted, as in the paper)."""
        return float(np.pi * np.sum(self.radius ** 2) / self.area)


def _check_file(path: Path):
    if not path.is_file():
        raise DumpError(f"{path}: no such dump file")
    with open(path) as fh:
        head = fh.readline()
    if not head.startswith("ITEM: TIMESTEP"):
        raise DumpError(f"{path}: not a LAMMPS dump (first line {head.strip()!r})")


def open_dump(path):
    """An MDAnalysis Universe on a LAMMPS text dump, with the columns this project needs."""
    import MDAnalysis as mda

    path = Path(path)
    _check_file(path)
    try:
        universe = mda.Universe(str(path), format="LAMMPSDUMP", topology_format="LAMMPSDUMP",
                                additional_columns=list(REQUIRED + OPTIONAL),
                                convert_units=False)
    except (ValueError, IndexError, EOFError, OSError) as exc:
        raise DumpError(f"{path}: frame 0: cannot be read as a LAMMPS dump ({exc})") from exc
    universe.dump_path = path
    return universe


def box_lengths(path, trajectory, frame: int) -> np.ndarray:
    """Box side lengths (L_x, L_y) of ``frame`` in double precision, read from the dump header.

    MDAnalysis keeps ``ts.dimensions`` in single precision, which puts errors of 1e-7 L into
    minimum-image distances: far above the overlaps near jamming.
    """
    offsets = getattr(trajectory, "_offsets", None)
    with open(path) as fh:
        if offsets is not None:
            fh.seek(offsets[frame])
        else:  # pragma: no cover - other MDAnalysis versions: scan from the start
            for _ in range(frame):
                while not fh.readline().startswith("ITEM: BOX BOUNDS"):
                    pass
        line = fh.readline()
        while line and not line.startswith("ITEM: BOX BOUNDS"):
            line = fh.readline()
        if not line:
            raise DumpError(f"{path}: frame {frame}: no BOX BOUNDS header")
        if len(line.split()) > 6:
            raise DumpError(f"{path}: frame {frame}: triclinic boxes are not supported")
        xlo, xhi = map(float, fh.readline().split()[:2])
        ylo, yhi = map(float, fh.readline().split()[:2])
    return np.array([xhi - xlo, yhi - ylo])


def frame_data(ts, path="dump", types=None, n_atoms: int | None = None, box=None,
               trajectory=None) -> Frame:
    """A :class:`Frame` from an MDAnalysis timestep; raise DumpError naming file and frame.

    ``types`` (per atom, in id order) is taken from the Universe's topology.
    ``trajectory`` (the reader) gives access to the dump header for a double-precision box.
    ``n_atoms`` and ``box``, when given, must match (a dump whose atom count or box changes
    is refused).
    """
    where = f"{path}: frame {ts.frame} (step {ts.data.get('step', '?')})"
    missing = [c for c in REQUIRED if c not in ts.data]
    if missing:
        raise DumpError(f"{where}: missing column(s) {', '.join(missing)}")
    lengths = np.asarray(ts.dimensions[:2], dtype=float)
    if trajectory is not None:
        exact = box_lengths(path, trajectory, ts.frame)
        if not np.allclose(exact, lengths, rtol=1e-6):
            raise DumpError(f"{where}: box header {exact} disagrees with the reader {lengths}")
        lengths = exact
    if n_atoms is not None and ts.n_atoms != n_atoms:
        raise DumpError(f"{where}: {ts.n_atoms} atoms, expected {n_atoms}")
    if box is not None and not np.allclose(lengths, box, rtol=1e-12, atol=0):
        raise DumpError(f"{where}: box {lengths} differs from {np.asarray(box)}")
    pos = np.column_stack([ts.data["v_x64"], ts.data["v_y64"]])
    vel = np.column_stack([ts.data["v_vx64"], ts.data["v_vy64"]])
    radius = np.asarray(ts.data["radius"], dtype=float)
    mass = np.asarray(ts.data["mass"], dtype=float)
    arrays = {"position": pos, "velocity": vel, "radius": radius, "mass": mass}
    for name, arr in arrays.items():
        if not np.all(np.isfinite(arr)):
            raise DumpError(f"{where}: non-finite {name} values")
    if np.any(radius <= 0) or np.any(mass <= 0):
        raise DumpError(f"{where}: radius and mass must be positive")
    pos = np.mod(pos, lengths)
    pos[pos >= lengths] = 0.0  # mod of a tiny negative number can round to L
    force = None
    if "v_fx64" in ts.data and "v_fy64" in ts.data:
        force = np.column_stack([ts.data["v_fx64"], ts.data["v_fy64"]])
    contacts = ts.data.get("c_contacts")
    ids = np.arange(1, ts.n_atoms + 1)  # MDAnalysis orders atoms by id
    types = None if types is None else np.asarray(types).astype(int)
    return Frame(ids=ids, types=types, pos=pos, vel=vel, radius=radius, mass=mass, box=lengths,
                 step=int(ts.data.get("step", ts.frame)), force=force,
                 contacts=None if contacts is None else np.asarray(contacts, dtype=int))
