"""The analysis of any LAMMPS text dump of disks or spheres: contact statistics, rattlers, z,
overlaps, pressure, g(xi) and g_+, psi_6 (2D) and a packing picture, as for a run of the
workflow, written as the same result record; of a trajectory, a table per frame and chi(t).

    python -m analysis DUMP [--frames -1 | all | START:STOP:STEP] [--dim 2|3] [--kn K]
                            [--etan ETA] [--dt DT] [--gbin 1e-3] [--out DIR] [--[no-]picture]
                            [--[no-]psi6] [--quiet]
    make analyse DUMP=path/to/dump.lammpstrj [FRAME=-1 | FRAMES=all] [DIM=2] [KN=...]
                 [ETAN=...] [DT=...]

What is accepted (analysis.core.dumps): text dumps, plain or compressed (gz, bz2, xz), with
``ITEM: UNITS`` and ``ITEM: TIME`` headers or without; every boundary (``p``, ``f``, ``s``,
``m`` per axis: no image across a non-periodic one) in orthogonal or tilted (triclinic)
boxes; ``id``, positions (``x y [z]``, ``xu``, ``xs``, ``xsu``; 2D dumps without z) and
``radius`` or ``diameter`` in any column order, ``type``, ``mass``, ``vx vy vz`` used when
present; ids unique.  Numbers are read from the text in double precision (MDAnalysis keeps
single precision, 1e-7 of the box side: above the overlaps near jamming); the record's
``precision`` says what the digits written resolve.

What is assumed, and said so in the record (``assumed``) and on screen: k_n and eta_n (the
contact law: forces, pressure, U, K/U) are the workflow's unless given (--kn, --etan; eta_n
matters only with velocities); without masses the workflow's (unit diameter, unit mass);
without velocities zero; the dimension from the z column (``dim_reason``).  phi and p use
the box the dump gives (``box.volume``: a shrink-wrapped axis is the atoms' extent).

Writes DIR/result.json, DIR/g_xi.csv, for several frames DIR/frames.csv and, in 2D and up
to PICTURE_MAX_N particles, DIR/packing.png (DIR: the dump's name beside it, ``.analysis``),
all in a temporary folder renamed to DIR when complete.
"""

from __future__ import annotations

import argparse
import math
import os
import shutil
import signal
import sys
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from analysis.core.params import PARAMS
from analysis.core.provenance import provenance
from analysis.core.sizes import relative_std
from analysis.core.record import write_result

from analysis.run.contacts import contact_number_counts, contact_statistics, find_contacts
from analysis.core.dumps import DumpError, DumpReader, frame_from_raw
from analysis.run.order import order_statistics
from analysis.run.rdf import DEFAULT_BIN_WIDTH, first_peak, frame_rdf
from analysis.run.relaxation import chi_fits, chi_of

__all__ = [
    "analyse_dump",
    "precision_note",
    "parse_frames",
    "check_out",
    "RESOLVED_FRACTION",
    "PICTURE_MAX_N",
    "PSI6_MAX_N",
    "TABLE_COLUMNS",
    "main",
]

#: The positions' last written digit must be below this fraction of the mean overlap for the
#: overlaps (and with them z, the rattlers and the pressure) to count as resolved.
RESOLVED_FRACTION = 0.01
#: The packing picture is drawn by default up to this many particles: it is 600 px wide, so
#: beyond about 25,000 disks each is under 4 px across and the picture is noise.
PICTURE_MAX_N = 25000
#: psi_6 is computed by default up to this many particles: its periodic Voronoi tessellation
#: (Qhull) of 262,144 disks takes 8 s and 500 MB, more than the rest of the analysis together.
PSI6_MAX_N = 100000
#: The per-frame table of a trajectory (frames.csv): step, time [t_u, or steps without a
#: time], N, N' (non-rattlers), z, <delta>, delta_m [l_u], p (the paper's sum r F / V over
#: the network), K, U [m_u l_u^2/t_u^2], K/U and chi.
TABLE_COLUMNS = (
    "frame",
    "step",
    "time",
    "N",
    "n_backbone",
    "z",
    "mean_overlap",
    "max_overlap",
    "pressure",
    "K",
    "U",
    "K_over_U",
    "chi",
)


def precision_note(resolution: float | None, mean_overlap: float) -> dict:
    """How well the dump's digits resolve its overlaps: ``resolution`` [l_u] (None: the
    workflow's double-precision columns), the mean overlap <delta> [l_u], their ratio, and a
    warning (None if resolved)."""
    if resolution is None or not mean_overlap > 0:  # double precision, or no contact network
        return {"resolution": resolution, "mean_overlap": mean_overlap, "digits_per_overlap": None, "warning": None}
    ratio = mean_overlap / resolution if resolution > 0 else math.inf
    warning = None
    if not ratio * RESOLVED_FRACTION >= 1:
        warning = (
            f"positions are written to {resolution:.1g} l_u (the dump's text) and the "
            f"mean overlap is {mean_overlap:.3g} l_u, {ratio:.3g} times that: "
            f"overlaps, z, the rattlers and the pressure are resolved only where an "
            f"overlap is well above {resolution:.1g} l_u.  Near jamming (overlaps of "
            f"1e-5 of a diameter) write the dump with 'dump_modify ID format float "
            f"%.17g'; LAMMPS' default %g keeps 6 significant digits."
        )
    return {"resolution": resolution, "mean_overlap": mean_overlap, "digits_per_overlap": ratio, "warning": warning}


#: The frame analysed unless one is named: the last (of a growth or a relaxation, the packing).
DEFAULT_FRAME = -1


def parse_frames(text):
    """FRAMES as given: an int (negative from the end), ``all``, or ``START:STOP[:STEP]``
    (Python's slice, STEP >= 1); raises ValueError with the allowed forms."""
    if isinstance(text, (int, slice)):
        return text
    text = str(text).strip()
    if text == "all":
        return slice(None)
    try:
        if ":" not in text:
            return int(text)
        parts = [int(p) if p.strip() else None for p in text.split(":")]
    except ValueError:
        parts = None
    if parts is None or len(parts) > 3 or (len(parts) == 3 and parts[2] is not None and parts[2] < 1):
        raise ValueError(
            f"FRAMES = {text!r} outside the allowed forms: an integer (negative "
            "from the end), all, or START:STOP[:STEP] with STEP >= 1"
        )
    return slice(*parts)


def _out_dir(dump: Path) -> Path:
    return dump.with_name(dump.name + ".analysis")


def check_out(out: Path) -> None:
    """Refuse an output folder that cannot be written, before anything is computed."""
    if out.exists() and not out.is_dir():
        raise DumpError(f"OUT = {out}: exists and is not a folder")
    parent = out.parent if str(out.parent) else Path(".")
    if not parent.is_dir():
        raise DumpError(f"OUT = {out}: its folder {parent} does not exist")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise DumpError(f"OUT = {out}: its folder {parent} is not writable")


class _Staged:
    """An output folder written under a temporary name beside it and renamed when complete:
    a failed or killed analysis leaves no half folder (SIGTERM and SIGINT clean up; SIGKILL
    leaves only the hidden temporary name)."""

    def __init__(self, out: Path):
        self.out = out
        self.tmp = out.with_name(f".{out.name}.{os.getpid()}.tmp")

    def __enter__(self) -> Path:
        shutil.rmtree(self.tmp, ignore_errors=True)
        self.tmp.mkdir()
        self._old = signal.signal(signal.SIGTERM, self._terminate)
        return self.tmp

    @staticmethod
    def _terminate(signum, _frame):
        raise SystemExit(128 + signum)

    def __exit__(self, kind, exc, tb):
        signal.signal(signal.SIGTERM, self._old)
        if kind is None:
            old = self.out.with_name(f".{self.out.name}.{os.getpid()}.old")
            if self.out.exists():
                os.replace(self.out, old)
            os.replace(self.tmp, self.out)
            shutil.rmtree(old, ignore_errors=True)
        else:
            shutil.rmtree(self.tmp, ignore_errors=True)
        return False


#: Seconds a step runs before its progress bar shows.
PROGRESS_DELAY = 2.0


def _progress(total, desc, quiet):
    """A progress bar (tqdm, on stderr) that shows only for steps longer than PROGRESS_DELAY."""
    from tqdm import tqdm

    return tqdm(total=total, desc=desc, delay=PROGRESS_DELAY, disable=quiet, leave=False, unit="step")


def _contact_law(kn, etan, moving: bool) -> tuple[dict, list]:
    """The contact law of the analysis and what of it is assumed: (record, assumed names)."""
    law = {
        "kn": PARAMS["kn"].default if kn is None else float(kn),
        "etan": PARAMS["etan"].default if etan is None else float(etan),
    }
    assumed = ["k_n"] if kn is None else []
    if etan is None and moving:
        assumed.append("eta_n")
    law["kn_source"] = "given" if kn is not None else "assumed: the workflow's k_n"
    law["etan_source"] = (
        "given"
        if etan is not None
        else "assumed: the workflow's eta_n"
        if moving
        else "not used: no velocities, no dashpot force"
    )
    values = ", ".join(f"{a} = {law[a.replace('_', '')]:g}" for a in assumed)
    law["note"] = (
        None
        if not assumed
        else f"{' and '.join(assumed)} not given: the forces, p, U and K/U are computed "
        f"with the workflow's {values} (assumed; --kn, --etan set them); z, <delta>, "
        "phi, g(xi) and psi_6 do not depend on them"
    )
    return law, assumed


def _box_record(frame) -> dict:
    cell = frame.cell
    shrink = [a for a, f in zip("xyz", cell.flags.split()[: frame.dim]) if f[0] in "sm" or f[1] in "sm"]
    return {
        "flags": cell.flags,
        "periodic": list(cell.periodic),
        "tilted": cell.tilted,
        "matrix": cell.matrix.tolist(),
        "volume": cell.volume,
        "volume_note": (
            "the dump's box (det of its edge vectors)"
            + (
                f"; shrink-wrapped along {', '.join(shrink)}: the box is the "
                "atoms' extent as LAMMPS wrote it, phi and p count against it"
                if shrink
                else ""
            )
        ),
    }


def _draw_packing(*args, **kwargs):
    """analysis.run.pictures.packing_figure, imported when a picture is drawn (matplotlib takes
    a second and a half to import)."""
    from analysis.run.pictures import packing_figure

    return packing_figure(*args, **kwargs)


def _frame_static(frame, law, contacts=None):
    """contact_statistics with the frame's contacts found once."""
    if contacts is None:
        try:
            contacts = find_contacts(frame.pos, frame.radius, frame.space)
        except ValueError as exc:
            raise DumpError(f"frame at step {frame.step}: box too small for the contact search ({exc})") from exc
    return contact_statistics(frame, law["kn"], law["etan"], contacts=contacts), contacts


def _time(frame, dt, t_steps):
    if dt is not None:
        return frame.step * dt
    if frame.time is not None:
        return frame.time
    t_steps.append(True)
    return float(frame.step)


@dataclass
class _Pass:
    """What the pass over the selected frames keeps: the trajectory's table rows (TABLE_COLUMNS),
    ``t_steps`` (non-empty when a time was counted in steps) and the last frame with its index,
    contact law, statics and contacts."""

    rows: list = field(default_factory=list)
    t_steps: list = field(default_factory=list)
    frame: object = None
    index: int | None = None
    law: dict | None = None
    law_assumed: list | None = None
    static: dict | None = None
    contacts: object = None


def _table_row(index, frame, time, static) -> list:
    """A frame's row of frames.csv (TABLE_COLUMNS; time [t_u or steps], chi filled in later)."""
    return [
        index,
        frame.step,
        time,
        frame.n,
        static["n_backbone"],
        static["z"],
        static["mean_overlap"],
        static["max_overlap"],
        static["pressure"],
        static["K"],
        static["U"],
        static["K_over_U"],
        math.nan,
    ]


def _pass_over_frames(reader, selection, dump, dim, kn, etan, dt, single, quiet) -> _Pass:
    """Read the selected frames one at a time: the statics of each (a row of the table of a
    trajectory), the last kept whole."""
    seen = _Pass()
    steps = _progress(None, f"{dump.name}: frames", quiet)
    for raw in reader.select(selection):
        one = frame_from_raw(raw, dump, dim)
        del raw["text"]  # the frame's text is not needed past its numbers
        moving = "velocity" not in one.assumed
        law, law_assumed = _contact_law(kn, etan, moving)
        static, contacts = _frame_static(one, law)
        if not single:
            t = _time(one, dt, seen.t_steps)
            seen.rows.append(_table_row(raw["index"], one, t, static))
        seen.frame, seen.index, seen.static, seen.contacts = one, raw["index"], static, contacts
        seen.law, seen.law_assumed = law, law_assumed
        steps.update()
    steps.close()
    return seen


def _no_frame_error(dump, frames, frame, reader) -> DumpError:
    """The error of a selection that holds no complete frame."""
    cut = f" ({reader.truncated})" if reader.truncated else ""
    return DumpError(
        f"{dump}: FRAMES = {frames if frames is not None else frame}: no "
        f"complete frame selected of its {reader.n_read}{cut}"
    )


def _pair_correlation(one, bin_width, contacts, networked):
    """g(xi) of the frame (None when the box is too small), its first peak g_+ at xi_+ (NaN
    without a contact network) and a note why g(xi) is missing (None if not)."""
    try:
        rdf = frame_rdf(one, bin_width, contacts=contacts)
        g_plus, xi_plus = first_peak(rdf["xi"], rdf["g"]) if networked else (math.nan, math.nan)
        g_note = None
    except ValueError as exc:  # a box too small for pairs out to xi = 1.5
        rdf, g_plus, xi_plus = None, math.nan, math.nan
        g_note = f"g(xi) unavailable: {exc}"
    return rdf, g_plus, xi_plus, g_note


def _bond_order(one, psi6):
    """psi_6 of a 2D frame (order_statistics; None when not computed) and a note why not."""
    order, order_note = None, None
    if one.dim == 2 and not one.cell.orthogonal_periodic:
        order_note = "psi_6 needs an orthogonal box periodic along both axes"
    elif one.dim == 2 and (psi6 if psi6 is not None else one.n <= PSI6_MAX_N):
        order = order_statistics(one.pos, one.box)
    elif one.dim == 2:
        order_note = (
            "psi_6 not computed: --no-psi6"
            if psi6 is False
            else f"psi_6 not computed: N = {one.n} > {PSI6_MAX_N} (--psi6 computes it)"
        )
    return order, order_note


def _params_record(dump, one, index, law) -> dict:
    """The record's ``params``: the frame and its system as a run of the workflow gives them
    (phi, rho = d_max/d_min, k_n [m_u/t_u^2], eta_n [m_u/t_u])."""
    diameter = 2.0 * one.radius
    return {
        "source": str(dump),
        "frame": index,
        "step": one.step,
        "time": one.time,
        "units": one.units,
        "N": one.n,
        "dim": one.dim,
        "dim_reason": one.dim_reason,
        "phi": one.phi,
        "rho": float(diameter.max() / diameter.min()),
        "seed": None,
        "kn": law["kn"],
        "etan": law["etan"],
        "boundary": one.cell.flags,
    }


def _g_record(rdf, g_plus, xi_plus, bin_width, networked, g_note) -> dict:
    """The record's g(xi) entries: g_+, xi_+ and the bin widths [sigma] with their variants."""
    return {
        "g_plus": g_plus,
        "xi_plus": xi_plus,
        "g_bin_width": bin_width,
        "g_plus_resolved": rdf["g_plus_resolved"] if rdf and networked else math.nan,
        "g_bin_width_resolved": rdf["bin_width_resolved"] if rdf else math.nan,
        "g_plus_smoothed": rdf["g_plus_smoothed"] if rdf and networked else math.nan,
        "g_note": g_note,
    }


def _sizes_record(one) -> dict:
    """The record's ``sizes``: the polydispersity R and the mean, smallest and largest diameter [l_u]."""
    diameter = 2.0 * one.radius
    return {
        "dim": one.dim,
        "R": relative_std(diameter),
        "mean_diameter": float(diameter.mean()),
        "min_diameter": float(diameter.min()),
        "max_diameter": float(diameter.max()),
    }


def _trajectory_records(seen: _Pass) -> tuple[np.ndarray, dict]:
    """The table of a trajectory with chi(t) (Eq. 10) filled in, and the record's ``trajectory``
    and ``relaxation`` entries (time [t_u, or steps], from the first frame)."""
    table = np.array(seen.rows, dtype=float)
    table[:, 12] = chi_of(table[:, 9], table[:, 10])
    time = table[:, 2] - table[0, 2]
    entries = {
        "trajectory": {
            "frames": len(seen.rows),
            "first_frame": int(table[0, 0]),
            "last_frame": int(table[-1, 0]),
            "time_unit": "steps (no ITEM: TIME and no --dt)" if seen.t_steps else "t_u",
            "t0": float(table[0, 2]),
            "table": "frames.csv",
            "columns": list(TABLE_COLUMNS),
        }
    }
    if "velocity" in seen.frame.assumed:
        entries["relaxation"] = {"note": "no velocities: no K, no chi(t)"}
    else:
        entries["relaxation"] = {
            "time": time.tolist(),
            "chi": table[:, 12].tolist(),
            "K_over_U_0": float(seen.rows[0][11]),
        } | chi_fits(time, table[:, 12])
    return table, entries


def _picture_choice(one, picture) -> tuple[bool, str]:
    """Whether packing.png is drawn (2D, untilted, up to PICTURE_MAX_N unless ``picture`` says)
    and the record's ``picture`` entry."""
    draw = picture if picture is not None else one.n <= PICTURE_MAX_N
    if one.dim != 2 or one.cell.tilted:
        draw = False
    return draw, (
        "packing.png"
        if draw
        else "not drawn: "
        + (
            "3D"
            if one.dim != 2
            else "a tilted box"
            if one.cell.tilted
            else f"N = {one.n} > {PICTURE_MAX_N} (--picture draws it)"
            if picture is None
            else "--no-picture"
        )
    )


def _write_outputs(out, dump, seen: _Pass, record, rdf, table, draw, bar) -> dict:
    """Write packing.png, g_xi.csv, frames.csv (a trajectory's, ``table`` not None) and
    result.json into ``out`` (staged); return the record as written."""
    with _Staged(out) as tmp:
        bar.set_description("picture")
        if draw:
            _draw_packing(
                seen.frame,
                seen.law["kn"],
                seen.law["etan"],
                tmp / "packing.png",
                contacts=seen.contacts,
                title=f"{dump.name}, frame {record['params']['frame']}: force chains (width ~ force), rattlers orange",
            )
        bar.update()
        bar.set_description("write")
        if rdf:
            np.savetxt(
                tmp / "g_xi.csv",
                np.column_stack([rdf["xi"], rdf["g"]]),
                delimiter=",",
                header="xi,g",
                comments="",
                fmt="%.10g",
            )
        if table is not None:
            np.savetxt(
                tmp / "frames.csv", table, delimiter=",", header=",".join(TABLE_COLUMNS), comments="", fmt="%.17g"
            )
        result = write_result(tmp, record)
        bar.update()
    return result


def _frame_record(dump, reader, seen: _Pass, bin_width, psi6, bar) -> tuple[dict, dict | None]:
    """The result record of the (last) frame, as for a run of the workflow: its statics, g(xi)
    and g_+, psi_6, contact numbers, the precision of its digits and what was assumed; and
    its g(xi) (None when the box is too small)."""
    one, static, law = seen.frame, seen.static, seen.law
    networked = static["n_backbone"] > 0
    bar.set_description("g(xi)")
    rdf, g_plus, xi_plus, g_note = _pair_correlation(one, bin_width, seen.contacts, networked)
    bar.update()
    bar.set_description("psi_6")
    order, order_note = _bond_order(one, psi6)
    bar.update()
    precision = precision_note(one.resolution, static["mean_overlap"])
    params = _params_record(dump, one, seen.index, law)
    counts_all, counts_backbone = contact_number_counts(one, contacts=seen.contacts)
    return {
        "params": params,
        "stop_reason": "none: a dump from outside the workflow",
        "contact_law": law,
        "box": _box_record(one),
        "static": static,
        **_g_record(rdf, g_plus, xi_plus, bin_width, networked, g_note),
        "sizes": _sizes_record(one),
        "order": order,
        "order_note": order_note,
        "contact_numbers": {
            "all": counts_all,
            "non_rattlers": counts_backbone,
            "note": "disks with 0, 1, ..., 12 (or more) contacts",
        },
        "precision": precision,
        "assumed": list(one.assumed) + seen.law_assumed,
        "truncated": reader.truncated,
        "provenance": provenance(),
    }, rdf


def analyse_dump(
    dump,
    frame=DEFAULT_FRAME,
    dim: int | None = None,
    kn: float | None = None,
    etan: float | None = None,
    bin_width: float = DEFAULT_BIN_WIDTH,
    out=None,
    frames=None,
    dt: float | None = None,
    picture: bool | None = None,
    psi6: bool | None = None,
    quiet: bool = True,
) -> dict:
    """Analyse ``dump``: frame ``frame``, or the frames ``frames`` (:func:`parse_frames`: a
    trajectory); write and return its result record (see the module docs).

    ``kn``, ``etan`` [m_u/t_u^2, m_u/t_u]: the contact law (None: the workflow's, marked
    assumed); ``dt`` [t_u]: time = step dt (None: the dump's ``ITEM: TIME``, else steps);
    ``picture``: None draws it in 2D up to PICTURE_MAX_N particles; ``psi6``: None computes
    psi_6 in 2D up to PSI6_MAX_N particles.
    """
    dump = Path(dump)
    out = Path(out) if out else _out_dir(dump)
    check_out(out)
    selection = parse_frames(frames if frames is not None else frame)
    reader = DumpReader(dump)
    single = isinstance(selection, int)
    seen = _pass_over_frames(reader, selection, dump, dim, kn, etan, dt, single, quiet)
    if seen.frame is None:
        raise _no_frame_error(dump, frames, frame, reader)
    bar = _progress(4, f"{dump.name}: frame {seen.index}", quiet)
    record, rdf = _frame_record(dump, reader, seen, bin_width, psi6, bar)
    table = None
    if not single:
        table, entries = _trajectory_records(seen)
        record |= entries
    draw, record["picture"] = _picture_choice(seen.frame, picture)
    result = _write_outputs(out, dump, seen, record, rdf, table, draw, bar)
    bar.close()
    return result


def _parser() -> argparse.ArgumentParser:
    """The command line of ``python -m analysis`` (see the module docs)."""
    parser = argparse.ArgumentParser(prog="python -m analysis", description=__doc__.splitlines()[0])
    parser.add_argument("dump", help="a LAMMPS text dump (id, positions, radius or diameter)")
    parser.add_argument("--frame", default=None, help="frame index, negative from the end (default: the last)")
    parser.add_argument(
        "--frames",
        default=None,
        help="several frames: all or START:STOP[:STEP] (a per-frame table and, with velocities, chi(t))",
    )
    parser.add_argument(
        "--dim",
        type=int,
        default=None,
        help="2 or 3 (default: 2 without a z column or when z spreads less than 1e-3 of the smallest diameter)",
    )
    parser.add_argument(
        "--kn",
        type=float,
        default=None,
        help=f"k_n [m_u/t_u^2] (default: the workflow's {PARAMS['kn'].default:g}, marked assumed)",
    )
    parser.add_argument(
        "--etan",
        type=float,
        default=None,
        help=f"eta_n [m_u/t_u] (default: the workflow's {PARAMS['etan'].default:g}, marked assumed)",
    )
    parser.add_argument(
        "--dt", type=float, default=None, help="time step [t_u]: time = step dt (default: the dump's ITEM: TIME)"
    )
    parser.add_argument(
        "--gbin", type=float, default=DEFAULT_BIN_WIDTH, help="bin width of g(xi) (default %(default)g)"
    )
    parser.add_argument("--out", default=None, help="output folder (default DUMP.analysis)")
    parser.add_argument(
        "--picture",
        action=argparse.BooleanOptionalAction,
        default=None,
        help=f"draw packing.png (default: in 2D up to N = {PICTURE_MAX_N})",
    )
    parser.add_argument(
        "--psi6",
        action=argparse.BooleanOptionalAction,
        default=None,
        help=f"compute psi_6 (default: in 2D up to N = {PSI6_MAX_N})",
    )
    parser.add_argument("--quiet", action="store_true", help="no progress bars")
    return parser


def _option_errors(args) -> tuple[list, object, Path]:
    """Check the options before anything is read: (the errors, the frame selection as given,
    the output folder)."""
    errors = []
    if args.dim not in (None, 2, 3):
        errors.append(f"DIM = {args.dim} outside the allowed values 2, 3")
    if not 0 < args.gbin < 0.1:
        errors.append(f"GBIN = {args.gbin} outside the allowed range (0, 0.1)")
    for name, value in (("KN", args.kn), ("ETAN", args.etan)):
        if value is not None and not (math.isfinite(value) and value >= 0):
            errors.append(f"{name} = {value} outside the allowed range [0, inf)")
    if args.kn is not None and args.kn == 0:
        errors.append("KN = 0 outside the allowed range (0, inf): overlaps need a stiffness")
    if args.dt is not None and not (math.isfinite(args.dt) and args.dt > 0):
        errors.append(f"DT = {args.dt} outside the allowed range (0, inf)")
    if args.frame is not None and args.frames is not None:
        errors.append("FRAME and FRAMES given: one of them")
    selection = args.frames if args.frames is not None else (args.frame if args.frame is not None else DEFAULT_FRAME)
    try:
        parsed = parse_frames(selection)
        if args.frames is None and not isinstance(parsed, int):
            errors.append(
                f"FRAME = {selection} outside the allowed range: an integer (FRAMES takes all or START:STOP:STEP)"
            )
    except ValueError as exc:
        errors.append(str(exc))
    if not Path(args.dump).is_file():
        errors.append(f"DUMP = {args.dump}: no such file")
    out = Path(args.out) if args.out else _out_dir(Path(args.dump))
    try:
        check_out(out)
    except DumpError as exc:
        errors.append(str(exc))
    return errors, selection, out


def _print_summary(dump, result, out) -> None:
    """The result on stdout: N, phi, <delta>, z, p, g_+ and the rattlers of the (last) frame,
    and a trajectory's chi(t) fit (tau, beta)."""
    s, par = result["static"], result["params"]
    trajectory = result.get("trajectory")
    where = (
        f"frames {trajectory['first_frame']}-{trajectory['last_frame']} ({trajectory['frames']}), last"
        if trajectory
        else f"frame {par['frame']}"
    )
    print(
        f"[{dump}] {where}: N = {par['N']}, dim {par['dim']}, box {par['boundary']}, "
        f"phi = {par['phi']:.5f}, <delta> = {s['mean_overlap']:.4e}, z = {s['z']:.3f}, "
        f"p = {s['pressure']:.4e}{' (assumed k_n)' if 'k_n' in result['assumed'] else ''}, "
        f"g+ = {result['g_plus']:.3g}, rattlers {s['n_rattlers']:.0f} -> {out}/result.json"
    )
    if trajectory and "tau" in result["relaxation"].get("stretched", {}).get("values", {}):
        fit = result["relaxation"]["stretched"]["values"]
        print(
            f"chi(t): tau = {fit['tau']:.4g}, beta = {fit['beta']:.3g} "
            f"({trajectory['time_unit']}); per frame: {out}/frames.csv"
        )


def _print_notes(result) -> None:
    """What was assumed and what is doubtful, on stderr: notes, then warnings."""
    notes = {
        "mass": "masses sigma^d (unit diameter, unit mass)",
        "velocity": "zero velocities (no dashpot forces, K = 0)",
    }
    filled = [notes[a] for a in result["assumed"] if a in notes]
    if filled:
        print(
            "note: no "
            + " or ".join(a for a in result["assumed"] if a in notes)
            + " column: the workflow's "
            + ", ".join(filled),
            file=sys.stderr,
        )
    if result["contact_law"]["note"]:
        print(f"note: {result['contact_law']['note']}", file=sys.stderr)
    if result["params"]["dim_reason"]:
        print(f"note: dimension {result['params']['dim_reason']} (--dim sets it)", file=sys.stderr)
    for key in ("g_note", "order_note", "truncated"):
        if result.get(key):
            print(f"warning: {'truncated: ' if key == 'truncated' else ''}{result[key]}", file=sys.stderr)
    if result["precision"]["warning"]:
        print(f"warning: {result['precision']['warning']}", file=sys.stderr)


def main(argv=None) -> int:
    args = _parser().parse_args(argv)
    errors, selection, out = _option_errors(args)
    if errors:
        for e in errors:
            print(f"error: {e}", file=sys.stderr)
        return 2
    quiet = args.quiet or not sys.stderr.isatty()
    try:
        result = analyse_dump(
            args.dump,
            dim=args.dim,
            kn=args.kn,
            etan=args.etan,
            bin_width=args.gbin,
            out=out,
            frames=selection,
            dt=args.dt,
            picture=args.picture,
            psi6=args.psi6,
            quiet=quiet,
        )
    except DumpError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    _print_summary(args.dump, result, out)
    _print_notes(result)
    return 0


if __name__ == "__main__":
    sys.exit(main())
