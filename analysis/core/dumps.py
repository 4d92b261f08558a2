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
dimension is 2 without a z column or when z spreads by at most FLAT_Z of the smallest
diameter, else 3 (:func:`frame_from_raw`); a missing mass is the workflow's (sigma^d:
a particle of unit diameter has unit mass, :func:`analysis.core.physics.particle_mass`), a
missing velocity zero.
"""

from __future__ import annotations

import bz2
import collections
import gzip
import itertools
import lzma
import traceback
import warnings
from dataclasses import dataclass
from decimal import Decimal, InvalidOperation
from pathlib import Path

import numpy as np

from analysis.core.physics import particle_mass, particle_volume

# the dumps carry no time (t = step * dt from the run record) and the optional columns are not
# in every dump: both MDAnalysis warnings are expected here
warnings.filterwarnings("ignore", message="Reader has no dt information")
warnings.filterwarnings("ignore", message="Some of the additional columns are not present")

__all__ = [
    "DumpError",
    "DumpAnalysis",
    "DumpReader",
    "Cell",
    "Frame",
    "open_dump",
    "frame_data",
    "frame_from_raw",
    "parse_bounds",
    "box_lengths",
    "ball_volume",
    "box_volume",
    "REQUIRED",
    "OPTIONAL",
    "FOREIGN_COLUMNS",
    "FLAT_Z",
    "BOUNDARY_STYLES",
]

#: Columns every frame must have (beyond id, type, x, y, z, which MDAnalysis parses).
REQUIRED = ("radius", "mass", "v_x64", "v_y64", "v_vx64", "v_vy64")
#: Columns read when present.
OPTIONAL = ("v_fx64", "v_fy64", "c_contacts", "v_z64", "v_vz64", "v_fz64")
#: Columns of a dump from outside the workflow that the reader understands (besides id, type
#: and the positions x/xu/xs): one of radius or diameter, the rest optional.
FOREIGN_COLUMNS = ("radius", "diameter", "mass", "vx", "vy", "vz", "fx", "fy", "fz")
#: Position columns, in the order they are preferred: unscaled, unwrapped, scaled.
_POSITIONS = (("x", "y", "z", False), ("xu", "yu", "zu", False), ("xs", "ys", "zs", True), ("xsu", "ysu", "zsu", True))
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
    outside the workflow (``mass``, ``velocity``); cell: the box with its boundaries
    (:class:`Cell`, a dump read from its text); time, units: the dump's ``ITEM: TIME`` and
    ``ITEM: UNITS`` (None without); dim_reason: how the dimension was found, if guessed.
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
    cell: "Cell | None" = None
    time: float | None = None
    units: str | None = None
    dim_reason: str | None = None

    @property
    def space(self):
        """What the contact search takes: the :class:`Cell` (any boundary, tilted or not) of a
        dump read from its text, else the periodic side lengths ``box``."""
        return self.cell if self.cell is not None else self.box

    @property
    def n(self) -> int:
        return len(self.radius)

    @property
    def dim(self) -> int:
        return self.pos.shape[1]

    @property
    def volume(self) -> float:
        """Area of the box in 2D (volume in 3D), the dump's box as written [l_u^d]."""
        return box_volume(self.space)

    area = volume

    @property
    def phi(self) -> float:
        """Area (volume) fraction sum(pi r^2)/L^2 (overlaps not subtracted, as in the paper)."""
        return float(np.sum(ball_volume(self.radius, self.dim)) / self.volume)


def box_volume(box) -> float:
    """Area (2D) or volume (3D) of a :class:`Cell` or of periodic side lengths [l_u^d]."""
    return box.volume if isinstance(box, Cell) else float(np.prod(box))


def ball_volume(radius, dim: int):
    """Area pi r^2 of a disc (dim 2) or volume 4/3 pi r^3 of a sphere (dim 3)."""
    if dim not in (2, 3):
        raise ValueError(f"dimension {dim} is not supported")
    return particle_volume(2.0 * np.asarray(radius), dim)


def _check_file(path: Path):
    if not path.is_file():
        raise DumpError(f"{path}: no such dump file")
    with _open_binary(path) as fh:
        head = fh.readline().decode("ascii", "replace")
    if not head.startswith("ITEM:"):
        raise DumpError(f"{path}: not a LAMMPS text dump (first line {head.strip()[:60]!r})")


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
        with warnings.catch_warnings():
            # the analysis takes masses and types from the dump's columns, not the topology's
            warnings.filterwarnings("ignore", message="Guessed all Masses")
            warnings.filterwarnings("ignore", message="Set all atom types")
            universe = mda.Universe(
                str(path),
                format="LAMMPSDUMP",
                topology_format="LAMMPSDUMP",
                additional_columns=list(REQUIRED + OPTIONAL),
                convert_units=False,
            )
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
            raise DumpError(
                f"{path}: frame {len(offsets)}: incomplete frame at the end "
                "(truncated file, or a frame with another atom count)"
            )


class DumpAnalysis:
    """Mixin for AnalysisBase classes over a dump: a frame MDAnalysis cannot read (truncated or
    corrupt file, changed atom count) becomes a DumpError naming the file and the frame."""

    def _prepare(self):
        self._rows = []
        self._box = None

    def _current_frame(self) -> "Frame":
        """The double-precision frame of the current time step (the box of the first frame
        kept for the others: the box is fixed during a relaxation)."""
        frame = frame_data(
            self._ts,
            self._path,
            types=self._universe.atoms.types,
            n_atoms=self._universe.atoms.n_atoms,
            box=self._box,
            trajectory=self._trajectory,
            dim=getattr(self._universe, "dump_dim", None),
        )
        self._box = frame.box
        return frame

    def _failed_frame(self, exc) -> int:
        """The index (from 0) of the frame ``exc`` arose at: the current one if it arose in
        the analysis of a frame, else the next one the reader was reading."""
        ts = getattr(self, "_ts", None)
        if ts is None:
            return int(getattr(self, "start", None) or 0)
        inside = any(f.name == "_single_frame" for f in traceback.extract_tb(exc.__traceback__))
        return int(ts.frame) + (0 if inside else int(getattr(self, "step", None) or 1))

    def run(self, *args, **kwargs):
        try:
            return super().run(*args, **kwargs)
        except DumpError:
            raise
        except (ValueError, IndexError, EOFError, OSError) as exc:
            frame = self._failed_frame(exc)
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
            d = Decimal(text.decode() if isinstance(text, bytes) else text)
        except (InvalidOperation, TypeError):
            continue
        if d.is_finite() and d != 0:
            numbers.append(d)
    if not numbers:
        return float("nan")
    digits = max(len(d.as_tuple().digits) for d in numbers)
    return float(max(10.0 ** (d.adjusted() - digits + 1) for d in numbers))


# ---- the box: every LAMMPS boundary, orthogonal or tilted ----------------------------------

#: LAMMPS' boundary styles per box face: p periodic, f fixed, s shrink-wrapped, m shrink-wrapped
#: with a minimum.  An axis is periodic only as ``pp``.
BOUNDARY_STYLES = "pfsm"


@dataclass(eq=False)
class Cell:
    """The box of a frame in d dimensions: its edge vectors and which axes are periodic.

    Attributes
    ----------
    matrix : numpy.ndarray, (d, d)
        Columns are LAMMPS' edge vectors a = (l_x, 0, 0), b = (xy, l_y, 0), c = (xz, yz, l_z)
        (their first d components) [l_u]; positions are measured from the box's lower corner.
    periodic : tuple of bool, (d,)
        Axis k is periodic (``pp``); ``f``, ``s``, ``m`` faces have no image across them.
    flags : str
        The dump's boundary flags as written (``pp ff pp``).
    """

    matrix: np.ndarray
    periodic: tuple
    flags: str = "pp pp pp"

    @property
    def dim(self) -> int:
        return self.matrix.shape[0]

    @property
    def lengths(self) -> np.ndarray:
        """l_x, l_y (, l_z) [l_u]."""
        return np.diag(self.matrix).copy()

    @property
    def tilted(self) -> bool:
        return bool(np.any(self.matrix[np.triu_indices(self.dim, 1)] != 0))

    @property
    def orthogonal_periodic(self) -> bool:
        """Orthogonal and periodic along every axis (the workflow's box)."""
        return not self.tilted and all(self.periodic)

    @property
    def volume(self) -> float:
        """Area (2D) or volume (3D) of the box, |det matrix| [l_u^d]."""
        return float(abs(np.linalg.det(self.matrix)))

    @property
    def widths(self) -> np.ndarray:
        """Distance between the two faces of each axis [l_u] (l_x, l_y in an orthogonal box;
        less in a tilted one): a cutoff must stay below half of it along a periodic axis."""
        return 1.0 / np.linalg.norm(np.linalg.inv(self.matrix), axis=1)

    def wrap(self, pos) -> np.ndarray:
        """Positions (n, d) [l_u, from the lower corner] brought into the box along its periodic
        axes (fractional coordinates in [0, 1)); along the others as they are."""
        pos = np.array(pos, dtype=float)
        per = np.array(self.periodic, bool)
        if not self.tilted:
            lengths = self.lengths
            pos[:, per] = np.mod(pos[:, per], lengths[per])
            over = (pos >= lengths) & per  # mod of a tiny negative number can round to L
            pos[over] = 0.0
            return pos
        s = pos @ np.linalg.inv(self.matrix).T
        s[:, per] = np.mod(s[:, per], 1.0)
        s[(s >= 1.0) & per] = 0.0
        return s @ self.matrix.T


def parse_bounds(line: str, rows, path, where) -> tuple:
    """The box of a ``ITEM: BOX BOUNDS`` header and its three lines: (lo (3,), matrix (3, 3),
    flags (3 strings)).  A tilted box's lines are ``lo_bound hi_bound tilt`` (LAMMPS' dump
    format: the bounds enclose the tilted box)."""
    words = line.split()[3:]
    tilted = words[:3] == ["xy", "xz", "yz"]
    flags = words[3:] if tilted else words
    if len(flags) != 3 or any(len(f) != 2 or any(c not in BOUNDARY_STYLES for c in f) for f in flags):
        raise DumpError(
            f"{path}: {where}: boundary flags {' '.join(flags)!r}: allowed three "
            f"pairs of {', '.join(BOUNDARY_STYLES)} (pp ff pp)"
        )
    try:
        numbers = [list(map(float, r.split())) for r in rows]
    except ValueError as exc:
        raise DumpError(f"{path}: {where}: box bounds unreadable ({exc})") from exc
    if any(len(r) < (3 if tilted else 2) for r in numbers):
        raise DumpError(f"{path}: {where}: box bounds need {'3' if tilted else '2'} numbers a line")
    (xlo, xhi, *t1), (ylo, yhi, *t2), (zlo, zhi, *t3) = numbers
    xy, xz, yz = (t1[0], t2[0], t3[0]) if tilted else (0.0, 0.0, 0.0)
    if tilted:  # from the bounding box to the box itself (LAMMPS' Howto triclinic)
        xlo -= min(0.0, xy, xz, xy + xz)
        xhi -= max(0.0, xy, xz, xy + xz)
        ylo -= min(0.0, yz)
        yhi -= max(0.0, yz)
    matrix = np.array([[xhi - xlo, xy, xz], [0.0, yhi - ylo, yz], [0.0, 0.0, zhi - zlo]])
    return np.array([xlo, ylo, zlo]), matrix, flags


# ---- reading a text dump: once, frame by frame ---------------------------------------------

#: Compressed dumps, recognised by their first bytes (as MDAnalysis' anyopen reads gz and bz2).
_MAGIC = ((b"\x1f\x8b", gzip.open), (b"BZh", bz2.open), (b"\xfd7zXZ", lzma.open))


def _open_binary(path: Path):
    with open(path, "rb") as fh:
        magic = fh.read(6)
    return next((opener(path, "rb") for m, opener in _MAGIC if magic.startswith(m)), open(path, "rb"))


class _Truncated(Exception):
    """The file ends inside a frame."""


def _read_raw(fh, path, index):
    """The next frame of an open dump as text (header parsed, atom lines kept as bytes), None
    at the end of the file; raises _Truncated when the file ends inside the frame."""
    raw = {"index": index, "time": None, "units": None, "step": None}
    line = fh.readline()
    if not line:
        return None
    where = f"frame {index}"
    while True:
        if not line:
            raise _Truncated(f"the file ends in the header of frame {index}")
        text = line.decode("ascii", "replace").strip()
        if not text.startswith("ITEM:"):
            first = (
                f"first line {text[:60]!r}"
                if index == 0 and raw["step"] is None
                else f"line {text[:60]!r} where an ITEM header should be"
            )
            raise DumpError(f"{path}: {where}: not a LAMMPS text dump ({first})")
        if text.startswith("ITEM: ATOMS"):
            raw["names"] = text.split()[2:]
            break
        nxt = fh.readline()
        if not nxt or not nxt.endswith(b"\n"):
            raise _Truncated(f"the file ends in the header of frame {index}")
        value = nxt.decode("ascii", "replace").strip()
        try:
            if text.startswith("ITEM: TIMESTEP"):
                raw["step"] = int(value)
                where = f"frame {index} (step {raw['step']})"
            elif text.startswith("ITEM: TIME"):
                raw["time"] = float(value)
            elif text.startswith("ITEM: UNITS"):
                raw["units"] = value
            elif text.startswith("ITEM: NUMBER OF ATOMS"):
                raw["n"] = int(value)
            elif text.startswith("ITEM: BOX BOUNDS"):
                rows = [value, fh.readline().decode("ascii", "replace"), fh.readline().decode("ascii", "replace")]
                if not rows[2].endswith("\n"):
                    raise _Truncated(f"the file ends in the box of frame {index}")
                raw["lo"], raw["matrix"], raw["flags"] = parse_bounds(text, rows, path, where)
            else:
                raise DumpError(f"{path}: {where}: unknown header {text!r}")
        except ValueError as exc:
            if isinstance(exc, DumpError):
                raise
            raise DumpError(f"{path}: {where}: {text} {value!r} unreadable") from exc
        line = fh.readline()
    missing = [k for k in ("step", "n", "matrix") if k not in raw or raw[k] is None]
    if missing:
        raise DumpError(f"{path}: {where}: no {', '.join(missing)} in the frame header")
    raw["where"] = where
    lines = list(itertools.islice(fh, raw["n"]))
    cut = bool(lines) and not lines[-1].endswith(b"\n")
    if len(lines) < raw["n"] or cut:
        raise _Truncated(f"{where} has {len(lines) - cut} of its {raw['n']} atom lines")
    # the atom lines as one text (a bytes object per line costs more than the line itself)
    # and the first lines for the positions' resolution
    raw["text"], raw["sample"] = b"".join(lines), lines[:_RESOLUTION_SAMPLE]
    return raw


def _table(raw, path) -> dict:
    """The atom lines of a raw frame as float64 columns {name: (n,)} (non-numeric columns
    left out), and the positions' text for their resolution."""
    names, text, n = raw["names"], raw["text"], raw["n"]
    k = len(names)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        values = np.fromstring(text, dtype=float, sep=" ") if n else np.zeros(0)
    if values.size == n * k:
        table = values.reshape(n, k)
        return {name: table[:, c] for c, name in enumerate(names)}
    rows = [line.split() for line in text.splitlines()]  # non-numeric or ragged: by column
    bad = next((r for r, row in enumerate(rows) if len(row) != k), None)
    if bad is not None:
        raise DumpError(
            f"{path}: {raw['where']}: atom line {bad + 1} has {len(rows[bad])} "
            f"values for the {k} columns {' '.join(names)}"
        )
    out = {}
    for c, name in enumerate(names):
        try:
            out[name] = np.array([row[c] for row in rows], dtype=float)
        except ValueError:
            continue
    return out


class DumpReader:
    """A LAMMPS text dump read once, frame by frame (plain, gz, bz2 or xz).

    Iterating gives the raw frames (header parsed, atom lines as text) in order; a file that
    ends inside a frame stops the iteration after its last complete frame and sets
    :attr:`truncated` to what is missing.  :func:`frame_from_raw` makes a :class:`Frame` of a
    raw frame.
    """

    def __init__(self, path):
        self.path = Path(path)
        if not self.path.is_file():
            raise DumpError(f"{self.path}: no such dump file")
        self.truncated = None
        self.n_read = 0

    def __iter__(self):
        self.truncated, self.n_read = None, 0
        try:
            with _open_binary(self.path) as fh:
                while True:
                    try:
                        raw = _read_raw(fh, self.path, self.n_read)
                    except _Truncated as exc:
                        self.truncated = str(exc)
                        return
                    if raw is None:
                        return
                    self.n_read += 1
                    yield raw
        except (OSError, EOFError, lzma.LZMAError) as exc:  # a corrupt compressed stream
            self.truncated = f"the file cannot be read past frame {self.n_read - 1} ({exc})"

    def count(self) -> int:
        """The number of complete frames (a pass over the file that parses no numbers)."""
        return sum(1 for _ in self)

    def select(self, selection):
        """The raw frames of ``selection`` (an int, negative from the end, or a slice), in order,
        holding at most one frame's text at a time (|k| frames for a negative int k)."""
        if isinstance(selection, int) and selection < 0:
            last = collections.deque(self, maxlen=-selection)
            if len(last) < -selection:
                raise DumpError(self._outside(selection, self.n_read))
            yield last[0]
            return
        if isinstance(selection, slice) and any(v is not None and v < 0 for v in (selection.start, selection.stop)):
            selection = slice(*selection.indices(self.count()))
        if isinstance(selection, int):
            for raw in self:
                if raw["index"] == selection:
                    yield raw
                    return
            raise DumpError(self._outside(selection, self.n_read))
        start, stop, step = selection.start or 0, selection.stop, selection.step or 1
        if step <= 0:
            raise DumpError(f"{self.path}: FRAMES step {step} outside the allowed range [1, inf)")
        for raw in self:
            k = raw["index"]
            if stop is not None and k >= stop:
                return
            if k >= start and (k - start) % step == 0:
                yield raw

    def _outside(self, k, n):
        cut = f"; {self.truncated}" if self.truncated else ""
        if n == 0:
            return f"{self.path}: no complete frame{cut.replace(';', ':')}"
        return f"{self.path}: FRAME = {k} outside the allowed range [{-n}, {n - 1}] of its {n} complete frame(s){cut}"


#: A dump is 2D when its z values spread less than this fraction of the smallest diameter
#: (a z column of LAMMPS' 2D runs is 0; rounding or noise leaves it far below a diameter).
FLAT_Z = 1e-3


def _unique_ids(cols, names, where) -> np.ndarray:
    """The frame's atom ids, checked: an id and a radius (or diameter) column, every id once."""
    if "id" not in cols:
        raise DumpError(f"{where}: no id column: columns {' '.join(names)}")
    if "radius" not in cols and "diameter" not in cols:
        raise DumpError(f"{where}: missing column radius (or diameter): columns {' '.join(names)}")
    ids = cols["id"].astype(np.int64)
    unique, counts = np.unique(ids, return_counts=True)
    if len(unique) < len(ids):
        twice = unique[counts > 1]
        raise DumpError(
            f"{where}: {len(twice)} atom id(s) appear more than once (id "
            f"{int(twice[0])}: {int(counts[counts > 1][0])} times): a dump has "
            "one line per atom"
        )
    return ids


def _position_columns(cols, names, where) -> tuple[bool, tuple]:
    """Whether the positions are the workflow's double-precision ``v_x64 ...`` columns, and the
    position columns (x, y, z names and whether scaled: fractions of the edge vectors)."""
    precise = all(f"v_{a}64" in cols for a in "xy")
    pos_names = (
        ("v_x64", "v_y64", "v_z64", False)
        if precise
        else next((p for p in _POSITIONS if all(a in cols for a in p[:2])), None)
    )
    if pos_names is None:
        raise DumpError(f"{where}: no position columns (x y [z], xu yu, xs ys): columns {' '.join(names)}")
    return precise, pos_names


def _frame_dimension(dim, cols, pos_names, matrix, radius, where) -> tuple[int, str | None]:
    """The frame's dimension and why (None when given): 2 without a z column or when z spreads
    at most FLAT_Z of the smallest diameter; a given 3 needs a z column, a 2D frame no z tilt."""
    scaled = pos_names[3]
    reason = None
    if dim is None:
        z = cols.get(pos_names[2])
        if z is None:
            dim, reason = 2, f"2: no {pos_names[2]} column"
        else:
            spread = float(np.ptp(z)) * (matrix[2, 2] if scaled else 1.0) if len(z) else 0.0
            flat = spread <= FLAT_Z * float(2.0 * radius.min()) if len(z) else True
            dim = 2 if flat else 3
            reason = (
                f"{dim}: the {pos_names[2]} values spread {spread:.3g} l_u, "
                f"{'at most' if flat else 'more than'} {FLAT_Z:g} of the smallest "
                f"diameter"
            )
    elif dim == 3 and pos_names[2] not in cols:
        raise DumpError(f"{where}: DIM = 3 but no {pos_names[2]} column")
    if dim == 2 and (matrix[0, 2] or matrix[1, 2]):
        raise DumpError(f"{where}: a 2D frame with xz or yz tilt")
    return dim, reason


def _text_resolution(raw, names, axes, scaled, m) -> float:
    """The last written digit of the positions [l_u], from the raw frame's sample lines (a
    scaled column's digit times the longest edge)."""
    sample = []
    picks = [names.index(a) for a in axes[:2]]
    for line in raw["sample"]:
        words = line.split()
        sample += [words[c] for c in picks]
    return _resolution(sample) * (float(np.diag(m).max()) if scaled else 1.0)


def _masses(cols, order, radius, dim, assumed) -> np.ndarray:
    """The masses [m_u] in id order: the mass column, else the workflow's (``assumed``)."""
    if "mass" in cols:
        mass = cols["mass"][order]
    else:
        mass = particle_mass(2.0 * radius, dim)
        assumed.append("mass")
    return mass


def _velocities(cols, order, dim, pos, assumed) -> np.ndarray:
    """The velocities [l_u/t_u] in id order: ``v_vx64 ...`` or ``vx ...``, else zero (``assumed``)."""
    vel_names = next(
        (
            v
            for v in (tuple(f"v_v{a}64" for a in "xyz"[:dim]), tuple(f"v{a}" for a in "xyz"[:dim]))
            if all(c in cols for c in v)
        ),
        None,
    )
    if vel_names:
        vel = np.column_stack([cols[v][order] for v in vel_names])
    else:
        vel = np.zeros_like(pos)
        assumed.append("velocity")
    return vel


def _forces(cols, order, dim) -> np.ndarray | None:
    """The forces [m_u l_u/t_u^2] in id order: ``v_fx64 ...`` or ``fx ...``; None without them."""
    force_names = next(
        (
            f
            for f in (tuple(f"v_f{a}64" for a in "xyz"[:dim]), tuple(f"f{a}" for a in "xyz"[:dim]))
            if all(c in cols for c in f)
        ),
        None,
    )
    return np.column_stack([cols[f][order] for f in force_names]) if force_names else None


def frame_from_raw(raw, path="dump", dim: int | None = None) -> Frame:
    """A double-precision :class:`Frame` of a raw frame (:class:`DumpReader`): positions from
    the workflow's ``v_x64 ...`` columns, else ``x``/``xu``/``xs``/``xsu`` (scaled ones are
    fractions of the edge vectors); ``radius`` or ``diameter``; ``mass``, velocities and
    ``type`` when present (else the workflow's masses, zero velocities, type 1: listed in
    ``assumed``).  ``dim`` None: 2 without a z column or when z spreads less than FLAT_Z of
    the smallest diameter (the reason in :attr:`Frame.dim_reason`).  Ids must be unique."""
    where = f"{path}: {raw['where']}"
    cols = _table(raw, path)
    names = raw["names"]
    ids = _unique_ids(cols, names, where)
    order = np.argsort(ids, kind="stable")
    radius = cols["radius"][order] if "radius" in cols else 0.5 * cols["diameter"][order]
    precise, pos_names = _position_columns(cols, names, where)
    scaled = pos_names[3]
    lo, matrix = raw["lo"], raw["matrix"]
    dim, reason = _frame_dimension(dim, cols, pos_names, matrix, radius, where)
    axes = pos_names[:dim]
    frac = np.column_stack([cols[a][order] for a in axes])
    m = matrix[:dim, :dim]
    pos = frac @ m.T if scaled else frac - lo[:dim]
    resolution = None if precise else _text_resolution(raw, names, axes, scaled, m)
    flags = raw["flags"]
    cell = Cell(m.copy(), tuple(f == "pp" for f in flags[:dim]), " ".join(flags))
    assumed = []
    mass = _masses(cols, order, radius, dim, assumed)
    vel = _velocities(cols, order, dim, pos, assumed)
    force = _forces(cols, order, dim)
    types = cols["type"][order].astype(int) if "type" in cols else np.ones(len(radius), int)
    _check_values(where, pos, vel, radius, mass)
    contacts = cols["c_contacts"][order].astype(int) if "c_contacts" in cols else None
    return Frame(
        ids=ids[order],
        types=types,
        pos=cell.wrap(pos),
        vel=vel,
        radius=radius,
        mass=mass,
        box=np.diag(m).copy(),
        step=raw["step"],
        force=force,
        contacts=contacts,
        resolution=resolution,
        assumed=tuple(assumed),
        cell=cell,
        time=raw["time"],
        units=raw["units"],
        dim_reason=reason,
    )


def _foreign_frame(ts, path, trajectory, dim, where) -> Frame:
    """A :class:`Frame` of a dump from outside the workflow, from its text (MDAnalysis' frame
    offsets locate it)."""
    offsets = getattr(trajectory, "_offsets", None)
    if offsets is None:  # pragma: no cover - other MDAnalysis versions
        raise DumpError(f"{where}: this MDAnalysis gives no frame offsets")
    with _open_binary(Path(path)) as fh:
        fh.seek(offsets[ts.frame])
        try:
            raw = _read_raw(fh, path, ts.frame)
        except _Truncated as exc:
            raise DumpError(f"{path}: truncated: {exc}") from exc
    if raw is None:
        raise DumpError(f"{where}: no frame at byte {offsets[ts.frame]}")
    return frame_from_raw(raw, path, dim)


def _checked_foreign_frame(ts, path, trajectory, dim, where, n_atoms, box) -> Frame:
    """:func:`_foreign_frame`, its atom count and box [l_u] checked against ``n_atoms`` and ``box``."""
    frame = _foreign_frame(ts, path, trajectory, dim, where)
    if n_atoms is not None and frame.n != n_atoms:
        raise DumpError(f"{where}: {frame.n} atoms, expected {n_atoms}")
    if box is not None and not np.allclose(frame.box, box, rtol=1e-12, atol=0):
        raise DumpError(f"{where}: box {frame.box} differs from {np.asarray(box)}")
    return frame


def _checked_box_lengths(ts, path, trajectory, dim, n_atoms, box, where) -> np.ndarray:
    """The box lengths [l_u] of a workflow frame: the dump header's double precision when the
    reader is given (it must agree with MDAnalysis'), the atom count and box checked against
    ``n_atoms`` and ``box``."""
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
    return lengths


def frame_data(
    ts, path="dump", types=None, n_atoms: int | None = None, box=None, trajectory=None, dim: int | None = None
) -> Frame:
    """A :class:`Frame` from an MDAnalysis timestep; raise DumpError naming file and frame.

    ``types`` (per atom, in id order) is taken from the Universe's topology.
    ``trajectory`` (the reader) gives access to the dump header for a double-precision box.
    ``n_atoms`` and ``box``, when given, must match (a dump whose atom count or box changes
    is refused).  A dump without the workflow's ``v_x64`` column is read from its text
    (``dim``: its dimension, default from its z column; see the module docs).
    """
    where = f"{path}: frame {ts.frame} (step {ts.data.get('step', '?')})"
    if "v_x64" not in ts.data and trajectory is not None:
        return _checked_foreign_frame(ts, path, trajectory, dim, where, n_atoms, box)
    missing = [c for c in REQUIRED if c not in ts.data]
    if missing:
        raise DumpError(f"{where}: missing column(s) {', '.join(missing)}")
    dim = 3 if "v_z64" in ts.data else 2
    lengths = _checked_box_lengths(ts, path, trajectory, dim, n_atoms, box, where)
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
    return Frame(
        ids=ids,
        types=types,
        pos=pos,
        vel=vel,
        radius=radius,
        mass=mass,
        box=lengths,
        step=int(ts.data.get("step", ts.frame)),
        force=force,
        contacts=None if contacts is None else np.asarray(contacts, dtype=int),
    )


def _check_values(where, pos, vel, radius, mass) -> None:
    arrays = {"position": pos, "velocity": vel, "radius": radius, "mass": mass}
    for name, arr in arrays.items():
        if not np.all(np.isfinite(arr)):
            raise DumpError(f"{where}: non-finite {name} values")
    if np.any(radius <= 0) or np.any(mass <= 0):
        raise DumpError(f"{where}: radius and mass must be positive")
