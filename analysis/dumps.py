"""Reading the LAMMPS dumps of a run with MDAnalysis, in 2D and in double precision.

MDAnalysis keeps positions, velocities and forces in single precision and shifts positions by
the box's lower corner.  Overlaps near jamming are 1e-5 of a diameter or less, so the
templates also dump full-precision copies (``v_x64 v_y64 v_vx64 v_vy64``, and ``v_fx64
v_fy64`` in the final dump); MDAnalysis reads them as ``additional_columns`` into
``ts.data`` as float64, and :func:`frame_data` takes positions from there.  Frames are 2D
(the z column and the thin z extent of the templates are ignored) unless the dump carries a
``v_z64`` column, in which case they are 3D: nothing below the template assumes two dimensions.

A dump written by any other LAMMPS input (``id type x y z radius``, or ``diameter``; ``xu`` or
``xs`` positions; optional ``mass``, ``vx vy vz``, ``fx fy fz``) is read too: its numbers are
taken from the text as written, in double precision, and :attr:`Frame.resolution` records the
coarsest position digit written (a dump written with LAMMPS' default ``%g`` format keeps six
significant digits: 1e-4 l_u in a box of side 30, far above the overlaps near jamming).  Its
dimension is 2 when every z is the same, else 3; a missing mass is the workflow's (sigma^d:
a particle of unit diameter has unit mass, :func:`analysis.physics.particle_mass`), a
missing velocity zero.
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass
from decimal import Decimal, InvalidOperation
from pathlib import Path

import numpy as np

from .physics import particle_mass, particle_volume

# the dumps carry no time (t = step * dt from the run record) and the optional columns are not
# in every dump: both MDAnalysis warnings are expected here
warnings.filterwarnings("ignore", message="Reader has no dt information")
warnings.filterwarnings("ignore", message="Some of the additional columns are not present")

__all__ = ["DumpError", "DumpAnalysis", "Frame", "open_dump", "frame_data", "box_lengths", "ball_volume",
           "text_frame", "REQUIRED", "OPTIONAL", "FOREIGN_COLUMNS"]

#: Columns every frame must have (beyond id, type, x, y, z, which MDAnalysis parses).
REQUIRED = ("radius", "mass", "v_x64", "v_y64", "v_vx64", "v_vy64")
#: Columns read when present.
OPTIONAL = ("v_fx64", "v_fy64", "c_contacts", "v_z64", "v_vz64", "v_fz64")
#: Columns of a dump from outside the workflow that the reader understands (besides id, type
#: and the positions x/xu/xs): one of radius or diameter, the rest optional.
FOREIGN_COLUMNS = ("radius", "diameter", "mass", "vx", "vy", "vz", "fx", "fy", "fz")
#: Position columns, in the order they are preferred: unscaled, unwrapped, scaled.
_POSITIONS = (("x", "y", "z", False), ("xu", "yu", "zu", False), ("xs", "ys", "zs", True),
              ("xsu", "ysu", "zsu", True))
#: Position values whose written digits are sampled for the dump's resolution.
_RESOLUTION_SAMPLE = 2000


class DumpError(ValueError):
    """A dump file that cannot be analysed; the message names the file and the frame."""


@dataclass
class Frame:
    """One frame in d = 2 (or 3) dimensions, double precision.

    ids, types: (n,) int; pos, vel: (n, d) [l_u, l_u/t_u], wrapped into [0, L); radius,
    mass: (n,) [l_u, m_u]; box: (d,) side lengths [l_u]; step: LAMMPS timestep;
    force: (n, d) or None (LAMMPS' total force); contacts: (n,) or None (compute contact/atom).
    resolution: None for the workflow's double-precision columns, else the coarsest position
    digit the dump's text carries [l_u]; assumed: what the reader filled in for a dump from
    outside the workflow (``mass``, ``velocity``).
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
    resolution: float | None = None
    assumed: tuple = ()

    @property
    def n(self) -> int:
        return len(self.radius)

    @property
    def dim(self) -> int:
        return self.pos.shape[1]

    @property
    def volume(self) -> float:
        """Area L_x L_y of the box in 2D (volume in 3D)."""
        return float(np.prod(self.box))

    area = volume

    @property
    def phi(self) -> float:
        """Area (volume) fraction sum(pi r^2)/L^2 (overlaps not subtracted, as in the paper)."""
        return float(np.sum(ball_volume(self.radius, self.dim)) / self.volume)


def ball_volume(radius, dim: int):
    """Area pi r^2 of a disc (dim 2) or volume 4/3 pi r^3 of a sphere (dim 3)."""
    if dim not in (2, 3):
        raise ValueError(f"dimension {dim} is not supported")
    return particle_volume(2.0 * np.asarray(radius), dim)


def _check_file(path: Path):
    if not path.is_file():
        raise DumpError(f"{path}: no such dump file")
    with open(path) as fh:
        head = fh.readline()
    if not head.startswith("ITEM: TIMESTEP"):
        raise DumpError(f"{path}: not a LAMMPS dump (first line {head.strip()!r})")


def open_dump(path, dim: int | None = None):
    """An MDAnalysis Universe on a LAMMPS text dump, with the columns this project needs.

    ``dim`` (2 or 3) fixes the dimension of a dump from outside the workflow (default: 2 when
    every z of the frame is the same); the workflow's own dumps say theirs."""
    import MDAnalysis as mda

    path = Path(path)
    _check_file(path)
    if dim not in (None, 2, 3):
        raise DumpError(f"{path}: dimension {dim} is not supported: allowed 2 or 3")
    try:
        universe = mda.Universe(str(path), format="LAMMPSDUMP", topology_format="LAMMPSDUMP",
                                additional_columns=list(REQUIRED + OPTIONAL),
                                convert_units=False)
    except (ValueError, IndexError, EOFError, OSError) as exc:
        raise DumpError(f"{path}: frame 0: cannot be read as a LAMMPS dump ({exc})") from exc
    universe.dump_path = path
    universe.dump_dim = dim
    _check_frames(path, universe)
    return universe


def _check_frames(path: Path, universe):
    """Every frame has the same atom count and the file ends with a complete frame.

    MDAnalysis finds frames from the first frame's length: a frame with another atom count,
    or a frame cut short at the end of the file, would otherwise be misread or dropped.
    """
    offsets = getattr(universe.trajectory, "_offsets", None)
    if offsets is None:  # pragma: no cover - other MDAnalysis versions
        return
    n = universe.atoms.n_atoms
    with open(path, "rb") as fh:
        for frame, offset in enumerate(offsets):
            fh.seek(offset)
            head = [fh.readline() for _ in range(4)]
            if not head[0].startswith(b"ITEM: TIMESTEP") or not head[2].startswith(b"ITEM: NUMBER"):
                raise DumpError(f"{path}: frame {frame}: corrupt frame header")
            if int(head[3]) != n:
                raise DumpError(f"{path}: frame {frame}: {int(head[3])} atoms, expected {n}")
        for _ in range(5 + n):  # box (4 lines), ITEM: ATOMS, and the atoms of the last frame
            if not fh.readline():
                raise DumpError(f"{path}: frame {len(offsets) - 1}: truncated")
        if fh.read(1):
            raise DumpError(f"{path}: frame {len(offsets)}: incomplete frame at the end "
                            "(truncated file, or a frame with another atom count)")


class DumpAnalysis:
    """Mixin for AnalysisBase classes over a dump: a frame MDAnalysis cannot read (truncated or
    corrupt file, changed atom count) becomes a DumpError naming the file and the frame."""

    def _prepare(self):
        self._rows = []
        self._box = None

    def _current_frame(self) -> "Frame":
        """The double-precision frame of the current time step (the box of the first frame
        kept for the others: the box is fixed during a relaxation)."""
        frame = frame_data(self._ts, self._path, types=self._universe.atoms.types,
                           n_atoms=self._universe.atoms.n_atoms, box=self._box,
                           trajectory=self._trajectory,
                           dim=getattr(self._universe, "dump_dim", None))
        self._box = frame.box
        return frame

    def run(self, *args, **kwargs):
        try:
            return super().run(*args, **kwargs)
        except DumpError:
            raise
        except (ValueError, IndexError, EOFError, OSError) as exc:
            frame = getattr(self, "_frame_index", -1) + 1
            path = getattr(self, "_path", "dump")
            raise DumpError(f"{path}: frame {frame}: cannot be read ({exc})") from exc


def box_lengths(path, trajectory, frame: int, dim: int = 2) -> np.ndarray:
    """Box side lengths (L_x, L_y[, L_z]) of ``frame`` in double precision, read from the dump header.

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
        bounds = [tuple(map(float, fh.readline().split()[:2])) for _ in range(3)]
    return np.array([hi - lo for lo, hi in bounds[:dim]])


def _resolution(texts) -> float:
    """The place value of the last digit the dump's format keeps, coarsest over ``texts``
    (numbers as written) [their unit]: the format's significant digits S are the most any
    number shows (``%g`` drops trailing zeros), and a number v is known to 10^(floor(log10
    |v|) - S + 1)."""
    numbers = []
    for text in texts:
        try:
            d = Decimal(text)
        except (InvalidOperation, TypeError):
            continue
        if d.is_finite() and d != 0:
            numbers.append(d)
    if not numbers:
        return float("nan")
    digits = max(len(d.as_tuple().digits) for d in numbers)
    return float(max(10.0 ** (d.adjusted() - digits + 1) for d in numbers))


def text_frame(path, offset: int = 0) -> dict:
    """One frame of a LAMMPS text dump read from its text at byte ``offset``: ``step``,
    ``bounds`` ((lo, hi) per axis), ``columns`` (name -> float64 values as written, in atom-id
    order) and ``resolution`` (the coarsest digit of the positions' text, in the positions'
    unit; scaled positions give it as a fraction of the box side)."""
    path = Path(path)
    with open(path) as fh:
        fh.seek(offset)
        head = [fh.readline() for _ in range(4)]
        if not head[0].startswith("ITEM: TIMESTEP") or not head[2].startswith("ITEM: NUMBER"):
            raise DumpError(f"{path}: corrupt frame header at byte {offset}")
        step, n = int(head[1]), int(head[3])
        line = fh.readline()
        if not line.startswith("ITEM: BOX BOUNDS"):
            raise DumpError(f"{path}: step {step}: no BOX BOUNDS header")
        if len(line.split()) > 6:
            raise DumpError(f"{path}: step {step}: triclinic boxes are not supported")
        bounds = [tuple(map(float, fh.readline().split()[:2])) for _ in range(3)]
        line = fh.readline()
        if not line.startswith("ITEM: ATOMS"):
            raise DumpError(f"{path}: step {step}: no ATOMS header")
        names = line.split()[2:]
        rows = [fh.readline().split() for _ in range(n)]
    if any(len(r) != len(names) for r in rows):
        raise DumpError(f"{path}: step {step}: truncated or ragged atom lines")
    if "id" not in names:
        raise DumpError(f"{path}: step {step}: no id column")
    table = np.array(rows, dtype=object)
    order = np.argsort(table[:, names.index("id")].astype(float))
    columns = {name: table[order, k].astype(float) for k, name in enumerate(names)}
    pos_names = next((p for p in _POSITIONS if all(a in names for a in p[:2])), None)
    sample = ([] if pos_names is None else
              [t for a in pos_names[:2] for t in table[:_RESOLUTION_SAMPLE, names.index(a)]])
    return {"step": step, "bounds": bounds, "columns": columns, "names": names,
            "positions": pos_names, "resolution": _resolution(sample)}


def _foreign_frame(ts, path, trajectory, dim, where) -> Frame:
    """A :class:`Frame` of a dump from outside the workflow, from its text."""
    offsets = getattr(trajectory, "_offsets", None)
    if offsets is None:  # pragma: no cover - other MDAnalysis versions
        raise DumpError(f"{where}: this MDAnalysis gives no frame offsets")
    raw = text_frame(path, offsets[ts.frame])
    cols, names = raw["columns"], raw["positions"]
    if names is None:
        raise DumpError(f"{where}: no position columns (x y [z], xu yu, xs ys): columns "
                        f"{' '.join(raw['names'])}")
    if "radius" not in cols and "diameter" not in cols:
        raise DumpError(f"{where}: missing column radius (or diameter): columns "
                        f"{' '.join(raw['names'])}")
    lo = np.array([b[0] for b in raw["bounds"]])
    side = np.array([b[1] - b[0] for b in raw["bounds"]])
    if dim is None:
        z = cols.get(names[2])
        dim = 2 if z is None or np.ptp(z) == 0 else 3
    axes = names[:dim]
    if any(a not in cols for a in axes):
        raise DumpError(f"{where}: missing column(s) {', '.join(a for a in axes if a not in cols)}")
    scaled = names[3]
    pos = np.column_stack([cols[a] for a in axes])
    lengths = side[:dim]
    pos = pos * lengths if scaled else pos - lo[:dim]
    resolution = raw["resolution"] * (float(lengths.max()) if scaled else 1.0)
    radius = cols["radius"] if "radius" in cols else 0.5 * cols["diameter"]
    assumed = []
    if "mass" in cols:
        mass = cols["mass"]
    else:
        mass = particle_mass(2.0 * radius, dim)
        assumed.append("mass")
    vel_names = ("vx", "vy", "vz")[:dim]
    if all(v in cols for v in vel_names):
        vel = np.column_stack([cols[v] for v in vel_names])
    else:
        vel = np.zeros_like(pos)
        assumed.append("velocity")
    force_names = ("fx", "fy", "fz")[:dim]
    force = (np.column_stack([cols[f] for f in force_names])
             if all(f in cols for f in force_names) else None)
    types = cols["type"].astype(int) if "type" in cols else np.ones(len(radius), int)
    return Frame(ids=cols["id"].astype(int), types=types, pos=pos, vel=vel, radius=radius,
                 mass=mass, box=lengths, step=raw["step"], force=force, contacts=None,
                 resolution=resolution, assumed=tuple(assumed))


def frame_data(ts, path="dump", types=None, n_atoms: int | None = None, box=None,
               trajectory=None, dim: int | None = None) -> Frame:
    """A :class:`Frame` from an MDAnalysis timestep; raise DumpError naming file and frame.

    ``types`` (per atom, in id order) is taken from the Universe's topology.
    ``trajectory`` (the reader) gives access to the dump header for a double-precision box.
    ``n_atoms`` and ``box``, when given, must match (a dump whose atom count or box changes
    is refused).  A dump without the workflow's ``v_x64`` column is read from its text
    (``dim``: its dimension, default from its z column; see the module docs).
    """
    where = f"{path}: frame {ts.frame} (step {ts.data.get('step', '?')})"
    if "v_x64" not in ts.data and trajectory is not None:
        frame = _foreign_frame(ts, path, trajectory, dim, where)
        if n_atoms is not None and frame.n != n_atoms:
            raise DumpError(f"{where}: {frame.n} atoms, expected {n_atoms}")
        if box is not None and not np.allclose(frame.box, box, rtol=1e-12, atol=0):
            raise DumpError(f"{where}: box {frame.box} differs from {np.asarray(box)}")
        _check_values(where, frame.pos, frame.vel, frame.radius, frame.mass)
        frame.pos = np.mod(frame.pos, frame.box)
        frame.pos[frame.pos >= frame.box] = 0.0
        return frame
    missing = [c for c in REQUIRED if c not in ts.data]
    if missing:
        raise DumpError(f"{where}: missing column(s) {', '.join(missing)}")
    dim = 3 if "v_z64" in ts.data else 2
    lengths = np.asarray(ts.dimensions[:dim], dtype=float)
    if trajectory is not None:
        exact = box_lengths(path, trajectory, ts.frame, dim)
        if not np.allclose(exact, lengths, rtol=1e-6):
            raise DumpError(f"{where}: box header {exact} disagrees with the reader {lengths}")
        lengths = exact
    if n_atoms is not None and ts.n_atoms != n_atoms:
        raise DumpError(f"{where}: {ts.n_atoms} atoms, expected {n_atoms}")
    if box is not None and not np.allclose(lengths, box, rtol=1e-12, atol=0):
        raise DumpError(f"{where}: box {lengths} differs from {np.asarray(box)}")
    axes = "xyz"[:dim]
    missing = [f"v_{c}{a}64" for a in axes for c in ("", "v") if f"v_{c}{a}64" not in ts.data]
    if missing:
        raise DumpError(f"{where}: missing column(s) {', '.join(missing)}")
    pos = np.column_stack([ts.data[f"v_{a}64"] for a in axes])
    vel = np.column_stack([ts.data[f"v_v{a}64"] for a in axes])
    radius = np.asarray(ts.data["radius"], dtype=float)
    mass = np.asarray(ts.data["mass"], dtype=float)
    _check_values(where, pos, vel, radius, mass)
    pos = np.mod(pos, lengths)
    pos[pos >= lengths] = 0.0  # mod of a tiny negative number can round to L
    force = None
    if all(f"v_f{a}64" in ts.data for a in axes):
        force = np.column_stack([ts.data[f"v_f{a}64"] for a in axes])
    contacts = ts.data.get("c_contacts")
    ids = np.arange(1, ts.n_atoms + 1)  # MDAnalysis orders atoms by id
    types = None if types is None else np.asarray(types).astype(int)
    return Frame(ids=ids, types=types, pos=pos, vel=vel, radius=radius, mass=mass, box=lengths,
                 step=int(ts.data.get("step", ts.frame)), force=force,
                 contacts=None if contacts is None else np.asarray(contacts, dtype=int))


def _check_values(where, pos, vel, radius, mass) -> None:
    arrays = {"position": pos, "velocity": vel, "radius": radius, "mass": mass}
    for name, arr in arrays.items():
        if not np.all(np.isfinite(arr)):
            raise DumpError(f"{where}: non-finite {name} values")
    if np.any(radius <= 0) or np.any(mass <= 0):
        raise DumpError(f"{where}: radius and mass must be positive")
