"""Parameters of a run: names, types, allowed ranges, presets.

Every physical and numerical parameter of the LAMMPS template ``inputs/jamming2d.lmp`` is
declared here once, with the Make variable that sets it and the range it may take.  The
workflow validates a full parameter set *before* LAMMPS starts, so bad input ends with a
message that names the parameter and its allowed range, and nothing is computed.

Units are those of the paper after growth: sigma_L = 1, m_L = 1, eta_n = 1 (t_u = m_L/eta_n);
with UNITS = mean (and for the continuous distributions) the mean diameter and the mass of a
particle of that diameter are 1 (analysis/core/sizes.py).
"""

from __future__ import annotations

import math
import re
import sys
from dataclasses import dataclass
from pathlib import Path

from analysis.core.physics import RDF_XI_MAX, collision_time, particle_mass

from analysis.core.sizes import (
    CONTINUOUS,
    DISTRIBUTIONS,
    UNIFORM_R_MAX,
    UNITS,
    box_side,
    diameters,
    dispersity,
    unit_of,
)

__all__ = [
    "Variable",
    "VARIABLES",
    "PARAMS",
    "SETTINGS",
    "PER_RHO",
    "ALL_RHOS",
    "MODES",
    "BEFORE_PLAN",
    "LEVELS",
    "SET_BY_WORKFLOW",
    "ParameterError",
    "validate",
    "load_preset",
    "parse_value",
    "time_step",
    "growth_steps",
]


class ParameterError(ValueError):
    """Bad input: one message per offending parameter, each naming it and its allowed range."""

    def __init__(self, messages):
        self.messages = list(messages)
        super().__init__("\n".join(self.messages))

    def print(self, file=None) -> int:
        """Write one ``error: ...`` line per message (to stderr); return exit status 2."""
        for message in self.messages:
            print(f"error: {message}", file=file or sys.stderr)
        return 2


@dataclass(frozen=True)
class Variable:
    """One variable of the workflow, as Make and the template know it: a template parameter
    (``name``, the LAMMPS variable of the banner of ``inputs/jamming2d.lmp``) or a campaign
    setting (``name`` None: a variable of the plan, the Makefile or the cluster tools).

    make: the Make variable that sets it; kind: int, float, "floats" (numbers), "ints", str (a
    file name), "word" (a name), "path", "text", or a tuple of allowed words; default: a
    template parameter's value, a setting's text; lo/hi: bounds (excluded when lo_open/hi_open);
    goals: the goals that use a setting (None: every campaign goal; "any": every goal; "run":
    the goals that run something; "file": a file target); modes: the BRANCH modes that use it
    (None: all).
    """

    make: str
    kind: object
    default: object
    doc: str
    lo: float = 0.0
    hi: float = 1e300
    lo_open: bool = False
    hi_open: bool = False
    name: str | None = None
    goals: object = None
    modes: tuple | None = None

    def range_text(self) -> str:
        """The allowed values, as the error messages and make help print them."""
        if isinstance(self.kind, tuple):
            return "one of " + ", ".join(self.kind)
        if self.kind is str:
            return "a file name without spaces, or none"
        if self.kind in ("word", "path", "text"):
            return "a " + self.kind
        if self.lo <= -1e300:
            return "numbers"
        hi = "inf" if self.hi >= 1e300 else f"{self.hi:g}"
        left = "(" if self.lo_open else "["
        right = ")" if self.hi_open or self.hi >= 1e300 else "]"
        return f"{left}{self.lo:g}, {hi}{right}"

    def in_range(self, value) -> bool:
        above = value > self.lo if self.lo_open else value >= self.lo
        below = value < self.hi if self.hi_open else value <= self.hi
        return above and below

    def check(self, text: str) -> str | None:
        """A setting's error message for the text ``text`` (None when fine)."""
        if isinstance(self.kind, tuple):
            return None if text in self.kind else f"{self.make} = {text!r}: allowed values are {', '.join(self.kind)}"
        if self.kind == "text":
            return None
        if self.kind in ("word", "path"):
            if any(c.isspace() for c in text) or "'" in text or '"' in text:
                return f"{self.make} = {text!r}: no spaces or quotes ({self.doc})"
            if self.kind == "word" and "/" in text:
                return f"{self.make} = {text!r}: a name, not a path ({self.doc})"
            if self.kind == "path" and not text:
                return f"{self.make} is empty: {self.doc}"
            return None
        words = text.split()
        if self.kind in (float, int) and len(words) != 1:
            return f"{self.make} = {text!r}: one number, {self.range_text()} ({self.doc})"
        for word in words:
            try:
                value = float(word)
            except ValueError:
                return f"{self.make} = {text!r} is not a number: {self.doc}, {self.range_text()}"
            if self.kind in (int, "ints") and value != int(value):
                return f"{self.make} = {text!r} must be an integer, {self.range_text()} ({self.doc})"
            if not self.in_range(value):
                return f"{self.make} = {word} is outside the allowed range {self.range_text()}: {self.doc}"
        return None


def parameter(name, make, kind, default, lo, hi, doc, **more) -> Variable:
    """A template parameter: the LAMMPS variable ``name``, set by the Make variable ``make``."""
    return Variable(make, kind, default, doc, lo, hi, name=name, **more)


def setting(make, kind, default, doc, **more) -> Variable:
    """A campaign setting (default: its text)."""
    return Variable(make, kind, default, doc, **more)


#: The paper's seven size ratios (each has its make target rho-R).
ALL_RHOS = ("1.2", "1.4", "1.6", "1.8", "2.0", "2.2", "2.4")
#: The branching modes of a campaign (BRANCH).
MODES = ("no", "yes", "scan")
_VARIABLES = [
    # ---- the template's parameters, in banner order; defaults equal the template's own
    parameter("rho", "RHO", float, 1.4, 1.0, 10.0, "size ratio sigma_L/sigma_S"),
    parameter("phi", "PHI", float, 0.85, 0.0, 1.0, "target area fraction after growth", lo_open=True, hi_open=True),
    parameter("N", "N", int, 256, 16, 10_000_000, "number of disks (even; half large, half small)"),
    parameter("dim", "DIM", int, 2, 2, 3, "dimensions: 2 (disks, the paper's) or 3 (spheres)"),
    parameter(
        "dist",
        "DIST",
        DISTRIBUTIONS,
        "bidisperse",
        0,
        0,
        "size distribution: bidisperse (RHO, XL), mono, or uniform, lognormal (POLY_R; mean diameter 1)",
    ),
    parameter(
        "unit_length",
        "UNITS",
        UNITS,
        "auto",
        0,
        0,
        "unit length after growth: large (sigma_L = 1, the paper's; bidisperse, mono), mean "
        "(the mean diameter = 1, any distribution), auto (large for bidisperse and mono, mean "
        "for uniform and lognormal)",
    ),
    parameter(
        "x_large",
        "XL",
        float,
        0.5,
        0.0,
        1.0,
        "bidisperse: number fraction of large particles (the paper: 0.5)",
        lo_open=True,
        hi_open=True,
    ),
    parameter(
        "R_poly",
        "POLY_R",
        float,
        0.0,
        0.0,
        0.5,
        "uniform, lognormal: relative standard deviation R of the diameters (Eq. 4); 0: that "
        "of the 50:50 mixture of size ratio RHO, (RHO-1)/(RHO+1)",
    ),
    parameter(
        "insert_file",
        "INSERT_FILE",
        str,
        "none",
        0,
        0,
        "uniform, lognormal: the insertion's data file (written by the workflow)",
    ),
    parameter(
        "phi0",
        "PHI0",
        float,
        0.30,
        0.0,
        0.45,
        "area fraction at random insertion (3D: volume fraction, at most 0.30)",
        lo_open=True,
    ),
    parameter("seed", "SEED", int, 1, 1, 900_000_000, "seed of the random insertion"),
    parameter("gr", "GR", float, 1.0e-3, 0.0, 0.1, "growth rate g_r [1/t_u]", lo_open=True),
    parameter("kn", "KN", float, 4.0e5, 0.0, 1.0e12, "normal spring constant k_n [m_u/t_u^2]", lo_open=True),
    parameter("etan", "ETAN", float, 1.0, 0.0, 1.0e6, "normal viscosity eta_n [m_u/t_u]", lo_open=True),
    parameter(
        "T_start",
        "T_START",
        float,
        0.0,
        0.0,
        1.0e6,
        "growth protocol: temperature of the inserted disks [m_u l_u^2/t_u^2] (k_B = 1; "
        "Maxwell velocities, zero total momentum; 0: at rest, the paper's)",
    ),
    parameter(
        "grow_damping",
        "GROW_DAMPING",
        float,
        1.0,
        0.0,
        1.0e3,
        "growth protocol: eta_n during equilibration and growth in units of ETAN (1: the paper's; 0: elastic growth)",
    ),
    parameter(
        "t_equil",
        "T_EQUIL",
        float,
        0.0,
        0.0,
        1.0e6,
        "growth protocol: equilibration of the inserted gas at PHI0 before growth [t_u] (0: "
        "none, the paper's; needs T_START > 0)",
    ),
    parameter(
        "pair",
        "PAIR",
        ("disk", "granular"),
        "disk",
        0,
        0,
        "contact law implementation: disk (the project's pair_style disk/hooke) or granular "
        "(LAMMPS' pair_style granular, the reference), the same law Eq. 2",
    ),
    parameter("dtfactor", "DTFACTOR", float, 50.0, 5.0, 1.0e4, "time step dt = t_c(small-small)/dtfactor"),
    parameter("skin", "SKIN", float, 0.1, 0.0, 1.0, "neighbor-list skin [sigma_L]", lo_open=True),
    parameter(
        "neigh_check",
        "NEIGH_CHECK",
        ("yes", "no"),
        "yes",
        0,
        0,
        "neighbor lists rebuilt when a disk moved skin/2 (yes) or every step (no)",
    ),
    parameter(
        "ku_stop", "KU_STOP", float, 1.0e-6, 0.0, 1.0, "relaxation ends when K/U < ku_stop", lo_open=True, hi_open=True
    ),
    parameter(
        "ku_fluid",
        "KU_FLUID",
        float,
        10.0,
        0.0,
        1.0e12,
        "relaxation ends as a fluid when K/U > ku_fluid at t >= t_fluid (0: never)",
    ),
    parameter(
        "t_fluid",
        "T_FLUID",
        float,
        1.0,
        0.0,
        1.0e9,
        "earliest time of the fluid test and of the U plateau test (U_PLATEAU) [t_u]",
    ),
    parameter(
        "u_plateau",
        "U_PLATEAU",
        float,
        0.0,
        0.0,
        1.0,
        "relaxation ends on its U plateau (stop reason plateau) at the first checkpoint at t >= "
        "T_FLUID whose U lies within this fraction of U one decade and one decade plus one "
        "checkpoint earlier (0: never; the paper's criterion is K/U < KU_STOP)",
        hi_open=True,
    ),
    parameter(
        "ku_decide",
        "KU_DECIDE",
        float,
        0.0,
        0.0,
        1.0,
        "a scan's probe ends (stop reason decide) at the first checkpoint at t >= T_FLUID with "
        "K/U below this, and its final state is quenched for its verdict (0: never; set by the "
        "scan)",
        hi_open=True,
    ),
    parameter("tmax", "TMAX", float, 1.0e3, 0.0, 1.0e9, "maximum relaxation time [t_u]", lo_open=True),
    parameter(
        "t_first", "T_FIRST", float, 1.0e-2, 0.0, 1.0e6, "first relaxation checkpoint after t = 0 [t_u]", lo_open=True
    ),
    parameter("ppd", "PPD", int, 8, 1, 100, "relaxation checkpoints per decade of time"),
    parameter("maxtry", "MAXTRY", int, 1000, 1, 1_000_000, "insertion attempts per disk"),
    parameter("adapt_every", "ADAPT_EVERY", int, 1, 1, 1000, "diameters updated every this many steps during growth"),
    parameter("grow_dump", "GROW_DUMP", int, 0, 0, 1_000_000_000, "dump growth frames every this many steps (0: none)"),
    parameter(
        "branch_phis",
        "BRANCH_PHIS",
        "floats",
        0,
        0.0,
        1.0,
        "growth only: area fractions at which restarts are written (ascending, the growth "
        "ends at the last, at most phi; 0: none)",
    ),
    parameter(
        "restart_in", "RESTART_IN", str, "none", 0, 0, "relax this restart (a branch) instead of inserting and growing"
    ),
    parameter(
        "resume_k",
        "RESUME_K",
        int,
        0,
        0,
        1_000_000,
        "resume an interrupted relaxation after this checkpoint (set by the runner)",
    ),
    parameter(
        "grow_ckpt",
        "GROW_CKPT",
        int,
        0,
        0,
        1_000_000_000_000,
        "growth checkpoint (restart to resume from) at least every this many steps (0: none)",
    ),
    parameter(
        "resume_grow",
        "RESUME_GROW",
        int,
        0,
        0,
        1_000_000_000_000,
        "resume an interrupted growth from its checkpoint at this step (set by the runner)",
    ),
    parameter("timing", "TIMING", ("no", "yes"), "no", 0, 0, "LAMMPS' timing breakdown after every MD run (profiling)"),
    parameter(
        "plugin",
        "PLUGIN",
        str,
        "none",
        0,
        0,
        "the pair_style disk/hooke library, needed by PAIR=disk (set by the workflow)",
    ),
    # ---- the campaign's settings
    setting("PRESET", "word", "quick", "preset file inputs/presets/<name>.mk"),
    setting("BUILD", "path", "build", "output folder", goals="any"),
    setting("JOBS", int, "2", "runs at once (make -j)", lo=1, goals="any"),
    setting("VENV", "path", ".venv", "the project's virtual environment", goals="any"),
    setting(
        "BRANCH",
        MODES,
        "no",
        "no (one growth per run, as in the paper), yes (branches of one "
        "growth) or scan (phi_c per packing by bisection over branches)",
    ),
    setting("RHOS", "floats", " ".join(ALL_RHOS), "size ratios of the campaign", lo=1.0, hi=10.0),
    # the values of PHIS and SEEDS are checked as PHI and SEED of every run (analysis.core.params)
    setting("PHIS", "floats", "", "target area fractions", lo=-1e300, modes=("no", "yes")),
    setting("SEEDS", "ints", "", "insertion seeds of a campaign", lo=-1e300),
    setting(
        "FIRST_SEEDS",
        int,
        "0",
        "plain make (goal all) runs only the first this many seeds of "
        "each size ratio, for a first report within minutes; make report, rho-R and campaign "
        "run them all (0: all)",
        lo=0,
        hi=10_000,
        goals={"all"},
    ),
    setting("SWEEP", "text", "", 'swept parameters, e.g. "N=256,1024 GR=1e-2,1e-3" (the product)'),
    setting(
        "SCAN_STEP", float, "2.5e-4", "grid step of a scan's branches", lo=0.0, lo_open=True, hi=0.1, modes=("scan",)
    ),
    setting(
        "SCAN_FAR",
        "floats",
        "0.01 0.02 0.04",
        "offsets above the scan window of its far branches",
        lo=0.0,
        lo_open=True,
        hi=0.5,
        modes=("scan",),
    ),
    setting(
        "SCAN_OFFSETS", "ints", "1 3 7 15", "grid steps above phi_c relaxed by a scan", lo=0, hi=10_000, modes=("scan",)
    ),
    setting(
        "PHI_TOL",
        float,
        "1e-6",
        "a scan's bracket of its packing's jamming point is bisected "
        "below the grid (regrowing from the branch below) until at most this wide (0: the "
        "grid's step)",
        lo=0.0,
        hi=1e-3,
        modes=("scan",),
    ),
    setting(
        "SCAN_DPHI",
        "floats",
        "",
        "delta phi above each packing's jamming point of a scan's "
        "statics points (the paper's relaxation, regrown from the branch below)",
        lo=0.0,
        lo_open=True,
        hi=0.5,
        modes=("scan",),
    ),
    setting(
        "SCAN_WAYS",
        int,
        "1",
        "branches a scan relaxes per round, side by side on a cluster "
        "(the bracket shrinks by SCAN_WAYS + 1 per round; 1: bisection)",
        lo=1,
        hi=64,
        modes=("scan",),
    ),
    setting(
        "SCAN_ROUND",
        int,
        "0",
        "a cluster task's round of its scan (make SCAN.json "
        "SCAN_ROUND=R SCAN_TASK=K relaxes one branch; 0: the whole scan)",
        lo=0,
        hi=10_000,
        goals="file",
        modes=("scan",),
    ),
    setting(
        "SCAN_TASK",
        int,
        "0",
        "a cluster task's branch within its round (with SCAN_ROUND)",
        lo=0,
        hi=10_000,
        goals="file",
        modes=("scan",),
    ),
    setting("GBIN", float, "1e-3", "bin width of g(xi)", lo=0.0, lo_open=True, hi=0.1, goals="run"),
    setting(
        "NP", int, "1", "MPI ranks per LAMMPS run (estimate and slurm choose their own)", lo=1, hi=100_000, goals="run"
    ),
    setting("VERBOSE", ("no", "yes"), "no", "yes: progress bars over the frames of each analysis", goals="run"),
    setting("KEEP_GOING", ("yes", "no"), "yes", "yes: a failed run is recorded and the campaign goes on", goals="run"),
    setting(
        "RESULTS",
        "path",
        "results",
        "folder of the committed results: make report copies the "
        "preset's own campaign's report to RESULTS/<preset>/ (any campaign's if RESULTS is given)",
        goals={"report", "sweep"},
    ),
    setting(
        "RELAX_T",
        float,
        "1000",
        "relaxation length assumed per run by estimate and slurm [t_u]",
        lo=0.0,
        lo_open=True,
        goals={"estimate", "estimate-check", "slurm"},
    ),
    setting(
        "CORES_PER_NODE",
        int,
        "32",
        "cores of one cluster node",
        lo=1,
        hi=100_000,
        goals={"estimate", "estimate-check", "slurm"},
    ),
    setting(
        "CORES",
        int,
        "64",
        "cores of the allocation that estimate gives the wall time for",
        lo=1,
        hi=10_000_000,
        goals={"estimate", "estimate-check", "slurm"},
    ),
    setting(
        "MAX_WALL_HOURS", float, "48", "longest wall time of a cluster job [h]", lo=0.0, lo_open=True, goals={"slurm"}
    ),
    setting("PARTITION", "word", "", "SLURM partition (empty: the cluster's default)", goals={"slurm"}),
    setting("ACCOUNT", "word", "", "SLURM account charged (empty: the cluster's default)", goals={"slurm"}),
    setting(
        "SLURM_SETUP",
        "text",
        "",
        'shell commands every job runs before make (e.g. "module load gcc/12; source $HOME/env.sh")',
        goals={"slurm"},
    ),
    setting(
        "LENGTH_CAMPAIGNS",
        "text",
        "",
        "the campaign folders whose scans make relaxation-lengths measures (default: every campaign in BUILD)",
        goals={"relaxation-lengths"},
    ),
    setting(
        "LENGTH_ROWS",
        "text",
        "",
        "lengths.csv files of earlier measurements that "
        "relaxation-lengths joins (campaigns whose folders are gone; their rows name them)",
        goals={"relaxation-lengths"},
    ),
    setting(
        "RELAX_MODEL",
        "text",
        "",
        "model.json of the measured relaxation lengths that "
        "estimate and slurm use instead of RELAX_T (default: results/relaxation/model.json; none: "
        "RELAX_T)",
        goals={"estimate", "estimate-check", "slurm"},
    ),
    setting(
        "BENCH_MPI",
        "text",
        "",
        "section-7 records of make bench (mpi.json) whose median 2-rank "
        "efficiency estimate and slurm use where BENCH_JSON has none (default: results/bench/mpi/; "
        "none: section 5's)",
        goals={"estimate", "estimate-check", "slurm"},
    ),
    setting(
        "BENCH_JSON",
        "text",
        "",
        "bench.json that estimate and slurm use",
        goals={"estimate", "estimate-check", "slurm"},
    ),
    setting(
        "DUMP", "path", "", "a LAMMPS text dump for make analyse (id, positions, radius or diameter)", goals={"analyse"}
    ),
    setting(
        "FRAME",
        int,
        "-1",
        "the frame of DUMP that make analyse reads (-1: the last)",
        lo=-1e9,
        hi=1e9,
        goals={"analyse"},
    ),
    setting(
        "FRAMES",
        "text",
        "",
        "several frames of DUMP for make analyse: all or START:STOP[:STEP] (a per-frame table and chi(t))",
        goals={"analyse"},
    ),
    setting(
        "DT",
        float,
        "",
        "the time step of DUMP for make analyse [t_u] (time = step DT; default: the dump's ITEM: TIME)",
        lo=0.0,
        hi=1e9,
        goals={"analyse"},
    ),
    setting("BENCH_CAMPAIGN", "text", "", "the campaign whose cost make bench accounts", goals={"bench"}),
    setting("BENCH_REFERENCE_CAMPAIGN", "text", "", "the same campaign made with PAIR=granular", goals={"bench"}),
]
#: The one table of the workflow's variables, by Make name: it drives validation, the banner
#: and PARAMETERS checks of the template, make help, the plan and the Makefile's own defaults.
VARIABLES: dict[str, Variable] = {v.make: v for v in _VARIABLES}
assert len(VARIABLES) == len(_VARIABLES), "a Make name twice in the table of variables"
#: The template's parameters by LAMMPS name, in banner order.
PARAMS: dict[str, Variable] = {v.name: v for v in _VARIABLES if v.name}
#: The campaign's settings (the variables that are not template parameters), by Make name.
SETTINGS: dict[str, Variable] = {v.make: v for v in _VARIABLES if not v.name}
#: Per-size-ratio lists: PHIS_<rho>, SEEDS_<rho>, SCAN_<rho> ("lo hi", the scan window).
PER_RHO = {
    "PHIS": SETTINGS["PHIS"],
    "SEEDS": SETTINGS["SEEDS"],
    "SCAN": setting(
        "SCAN", "floats", "", 'the scan window "lo hi" of one size ratio', lo=0.0, lo_open=True, hi=1.0, modes=("scan",)
    ),
}
#: The settings the Makefile needs before it plans (it reads their defaults from here:
#: ``python3 -m analysis.core.params make-defaults``).
BEFORE_PLAN = ("PRESET", "BUILD", "JOBS", "RESULTS", "VENV")


#: Parameters that name the levels of a campaign folder (RHOS x PHIS x SEEDS), not its key.
LEVELS = ("rho", "phi", "seed")
#: Parameters the workflow sets for each run (never a campaign variable).
SET_BY_WORKFLOW = ("branch_phis", "restart_in", "resume_k", "resume_grow", "plugin", "insert_file", "ku_decide")
#: Above this N the box always holds the analysis' g(xi) range (and the diameters are not
#: listed to check it).
BOX_CHECK_N_MAX = 100_000
#: The largest insertion fraction PHI0 in 3D (random sequential addition of spheres jams at
#: 0.38; in 2D, of disks, at 0.547, and PARAMS' bound 0.45 applies).
PHI0_MAX_3D = 0.30


def _get(p: dict, name: str):
    return p.get(name, PARAMS[name].default)


def smallest_diameter(p: dict) -> float:
    """The smallest diameter at t0 [l_u]: 1/rho (bidisperse in large units), or the smallest
    of the distribution in its units (analysis.core.sizes.diameters)."""
    return min(
        diameters(
            _get(p, "dist"),
            p["N"],
            rho=p["rho"],
            x_large=_get(p, "x_large"),
            R=_get(p, "R_poly"),
            units=_get(p, "unit_length"),
        )
    )


def time_step(p: dict) -> float:
    """dt = t_c(small-small)/dtfactor [t_u], as the template derives it (Eq. 3, m_L = 1):
    the collision of the two smallest particles, the shortest of the distribution."""
    m_s = particle_mass(smallest_diameter(p), _get(p, "dim"))
    return collision_time(p["kn"], p["etan"], m_s, m_s) / p["dtfactor"]


def growth_steps(p: dict) -> int:
    """Steps of the growth from phi0 to phi (the template's n_grow)."""
    t_grow = ((p["phi"] / p["phi0"]) ** (1.0 / _get(p, "dim")) - 1.0) / p["gr"]
    return math.ceil(t_grow / time_step(p))


def parse_value(param: Variable, text):
    """Convert ``text`` to the parameter's type, or raise ParameterError naming it."""
    if isinstance(param.kind, tuple):
        if str(text) not in param.kind:
            raise ParameterError([f"{param.make} ({param.name}) = {text!r}: {param.range_text()}"])
        return str(text)
    if param.kind is str:
        text = str(text)
        if not text or any(c.isspace() for c in text):
            raise ParameterError([f"{param.make} ({param.name}) = {text!r}: {param.range_text()}"])
        return text
    if param.kind == "floats":
        items = text.split() if isinstance(text, str) else list(text) if isinstance(text, (list, tuple)) else [text]
        try:
            values = [float(v) for v in items]
        except ValueError:
            raise ParameterError([f"{param.make} ({param.name}) = {text!r} must be numbers: {param.doc}"]) from None
        # kept as written: the restart files are named after these texts
        return 0 if values in ([], [0.0]) else [str(v) for v in items]
    try:
        value = float(text)
    except (TypeError, ValueError):
        raise ParameterError(
            [f"{param.make} ({param.name}) = {text!r} is not a number; {param.doc}, allowed range {param.range_text()}"]
        ) from None
    if param.kind is int:
        if not math.isfinite(value) or value != int(value):
            raise ParameterError([f"{param.make} ({param.name}) = {text!r} must be an integer in {param.range_text()}"])
        return int(value)
    return value


def validate(values: dict) -> dict:
    """Check a complete parameter set; return it typed.  Raise ParameterError listing all faults.

    Beyond the per-parameter ranges: N even, phi > phi0, the contact underdamped for every
    pair type (k_n/m_ij > (eta_n/2m_ij)^2, else Eq. 3 has no collision time), t_first < tmax.
    """
    errors: list[str] = []
    typed = _typed(values, errors)
    unit = _check_sizes(typed, errors)
    _check_protocol(typed, unit, errors)
    _check_contacts(typed, unit, errors)
    if errors:
        raise ParameterError(errors)
    return typed


def _typed(values: dict, errors: list[str]) -> dict:
    """Every parameter of ``values`` (defaults for the rest) parsed and in its range; the
    faults appended to ``errors``."""
    typed = {}
    unknown = sorted(set(values) - set(PARAMS))
    for name in unknown:
        errors.append(f"unknown parameter {name!r}; known: {', '.join(PARAMS)}")
    for name, param in PARAMS.items():
        raw = values.get(name, param.default)
        try:
            value = parse_value(param, raw)
        except ParameterError as exc:
            errors.extend(exc.messages)
            continue
        if param.kind is str or isinstance(param.kind, tuple) or (param.kind == "floats" and value == 0):
            typed[name] = value
            continue
        if param.kind == "floats":
            numbers = [float(v) for v in value]
            bad = [v for v in numbers if not 0.0 < v < 1.0]
            if bad or numbers != sorted(set(numbers)):
                errors.append(
                    f"{param.make} ({param.name}) = {raw}: area fractions in (0, 1), ascending, without repeats"
                )
                continue
            typed[name] = value
            continue
        if not param.in_range(value):
            errors.append(
                f"{param.make} ({param.name}) = {raw} is outside the allowed range {param.range_text()}: {param.doc}"
            )
            continue
        typed[name] = value
    return typed


def _check_sizes(typed: dict, errors: list[str]) -> str | None:
    """The size distribution's rules (N, XL, POLY_R, UNITS); the unit length, large or mean,
    if valid, else None."""
    dist = typed.get("dist", "bidisperse")
    if dist in ("bidisperse", "mono") and "N" in typed and "x_large" in typed:
        n_large = typed["N"] * typed["x_large"]
        if abs(n_large - round(n_large)) > 1e-9 or not 1 <= round(n_large) <= typed["N"] - 1:
            errors.append(
                f"N = {typed['N']} must be even (N/2 large and N/2 small disks), "
                f"allowed range {PARAMS['N'].range_text()}"
                if typed["x_large"] == 0.5
                else f"N = {typed['N']} with XL (x_large) = {typed['x_large']}: N x XL "
                "must be a whole number of large particles, at least one large and "
                "one small"
            )
    units = typed.get("unit_length", "auto")
    unit = None  # the run's unit length, large or mean (analysis.core.sizes.unit_of), if valid
    if dist in DISTRIBUTIONS and units in UNITS:
        try:
            unit = unit_of(dist, units)
        except ValueError:
            errors.append(
                f"UNITS (unit_length) = large with DIST = {dist}: a continuous "
                "distribution has no large particles; allowed: mean or auto"
            )
    if dist not in CONTINUOUS and typed.get("R_poly", 0.0) != 0.0:
        errors.append(
            f"POLY_R (R_poly) = {typed['R_poly']} with DIST = {dist}: only DIST = "
            "uniform or lognormal use it (bidisperse: RHO and XL set R)"
        )
    if dist != "bidisperse" and typed.get("x_large", 0.5) != 0.5:
        errors.append(f"XL (x_large) = {typed['x_large']} with DIST = {dist}: only DIST = bidisperse uses it")
    # runs in mean units: the workflow inserts them, the template reads its data file
    mean_units = unit == "mean"
    if mean_units and typed.get("pair") == "granular":
        errors.append(
            f"DIST = {dist} needs PAIR = disk in mean units (UNITS = {units}): "
            "with granular the elastic energy is measured per pair of types, on "
            "the template's large-unit path only"
        )
    if dist in CONTINUOUS:
        R = dispersity(dist, typed.get("rho", 1.4), typed.get("R_poly", 0.0))
        if not R > 0:
            errors.append(
                f"POLY_R (R_poly) = 0 with RHO = {typed.get('rho')}: DIST = {dist} "
                "needs R > 0 (POLY_R = 0 takes the R of RHO, 0 for RHO = 1)"
            )
        elif typed.get("R_poly", 0.0) == 0.0 and R > PARAMS["R_poly"].hi:
            errors.append(
                f"RHO (rho) = {typed.get('rho')} with POLY_R = 0: DIST = {dist} would "
                f"take the R of RHO, {R:.4f}, above POLY_R's allowed range "
                f"{PARAMS['R_poly'].range_text()}; allowed: RHO <= 3 with POLY_R = "
                "0, or give POLY_R"
            )
        if dist == "uniform" and R >= UNIFORM_R_MAX:
            errors.append(
                f"POLY_R (R_poly) = {typed['R_poly']}: DIST = uniform needs R < "
                f"1/sqrt(3) = {UNIFORM_R_MAX:.4f} (a positive smallest diameter)"
            )
    return unit


def _check_protocol(typed: dict, unit: str | None, errors: list[str]) -> None:
    """The protocol's rules: insertion, growth, branches, restarts, equilibration, times."""
    mean_units = unit == "mean"
    if typed.get("dim") == 3 and typed.get("phi0", 0) > PHI0_MAX_3D:
        errors.append(
            f"PHI0 (phi0) = {typed['phi0']} with DIM = 3: allowed range (0, "
            f"{PHI0_MAX_3D}] (random insertion of spheres jams at 0.38)"
        )
    insert_file = typed.get("insert_file", "none")
    if insert_file != "none" and not mean_units:
        errors.append(
            f"INSERT_FILE (insert_file) = {insert_file}: only runs in mean units "
            "(DIST = uniform or lognormal, or UNITS = mean) read an insertion file"
        )
    if "phi" in typed and "phi0" in typed and typed["phi"] <= typed["phi0"]:
        errors.append(
            f"PHI (phi) = {typed['phi']} must exceed the insertion area fraction "
            f"PHI0 = {typed['phi0']}: allowed range (PHI0, 1)"
        )
    branches = typed.get("branch_phis", 0)
    if branches and "phi" in typed and "phi0" in typed:
        # a growth ends at its last branch: PHI itself, or below it for a regrowth (the
        # growth law of PHI's units grown on from one of its branches, workflow.scan)
        if float(branches[-1]) > typed["phi"] or float(branches[0]) <= typed["phi0"]:
            errors.append(
                f"BRANCH_PHIS (branch_phis) = {branches}: must lie in (PHI0, PHI] = ({typed['phi0']}, {typed['phi']}]"
            )
    if branches and typed.get("restart_in", "none") != "none":
        errors.append(
            "BRANCH_PHIS and RESTART_IN exclude each other: a run either grows (writing branches) or relaxes a branch"
        )
    plugin = typed.get("plugin", "none")
    if plugin != "none" and not Path(plugin).is_file():
        errors.append(f"PLUGIN (plugin) = {plugin}: no such library (make plugin builds it)")
    restart = typed.get("restart_in", "none")
    if restart != "none" and not Path(restart).is_file():
        errors.append(f"RESTART_IN (restart_in) = {restart}: no such restart file")
    if typed.get("t_equil", 0.0) > 0.0 and typed.get("T_start", 0.0) == 0.0:
        errors.append(
            f"T_EQUIL (t_equil) = {typed['t_equil']} needs T_START > 0: disks "
            "inserted at rest do not move (allowed: T_EQUIL = 0, or give T_START)"
        )
    if "t_first" in typed and "tmax" in typed and typed["t_first"] >= typed["tmax"]:
        errors.append(f"T_FIRST (t_first) = {typed['t_first']} must be below TMAX = {typed['tmax']}")


def _check_contacts(typed: dict, unit: str | None, errors: list[str]) -> None:
    """The contact law's rules (underdamped for the lightest pair, at growth too) and the
    box g(xi) needs."""
    dist = typed.get("dist", "bidisperse")
    sizes_ok = unit is not None and (
        dist not in CONTINUOUS
        or 0
        < dispersity(dist, typed.get("rho", 1.4), typed.get("R_poly", 0.0))
        < (UNIFORM_R_MAX if dist == "uniform" else math.inf)
    )
    if sizes_ok and all(
        k in typed for k in ("rho", "kn", "etan", "N", "dim", "dist", "R_poly", "x_large", "unit_length")
    ):
        m_small = particle_mass(smallest_diameter(typed), typed["dim"])
        try:
            collision_time(typed["kn"], typed["etan"], m_small, m_small)
        except ValueError:  # the small-small contact has the lightest reduced mass
            errors.append(
                f"KN = {typed['kn']:g} with ETAN = {typed['etan']:g} is overdamped "
                f"for small-small contacts: need KN > ETAN^2/(4 m_SS) = "
                f"{typed['etan'] ** 2 / (2 * m_small):g}"
            )
        damping = typed.get("grow_damping", 1.0)
        if damping > 1.0:  # the growth's masses are smaller still: those at insertion
            # m ~ sigma^dim and sigma(0)/sigma(t0) = (phi0/phi)^(1/dim)
            m_insert = m_small * typed.get("phi0", 0.3) / typed.get("phi", 0.85)
            eta_grow = typed["etan"] * damping
            if typed["kn"] <= eta_grow**2 / (2 * m_insert):
                errors.append(
                    f"GROW_DAMPING = {damping:g}: eta_n(growth) = {eta_grow:g} is "
                    f"overdamped for small-small contacts at insertion: need "
                    f"GROW_DAMPING < {math.sqrt(2 * m_insert * typed['kn']) / typed['etan']:g}"
                )
        if typed["N"] <= BOX_CHECK_N_MAX and "phi" in typed:
            # the analysis' g(xi) needs pairs up to RDF_XI_MAX largest diameters apart within
            # half the box side at the end of growth
            sigma = diameters(
                dist,
                typed["N"],
                rho=typed["rho"],
                x_large=typed["x_large"],
                R=typed["R_poly"],
                units=typed["unit_length"],
            )
            side, need = box_side(sigma, typed["phi"], typed["dim"]), 2 * RDF_XI_MAX * max(sigma)
            if side <= need:
                n_min = math.ceil(typed["N"] * (need / side) ** typed["dim"] / 2) * 2
                errors.append(
                    f"N = {typed['N']} with DIM = {typed['dim']} at PHI = "
                    f"{typed['phi']:g}: the box side {side:.3g} must exceed twice "
                    f"{RDF_XI_MAX:g} largest diameters ({need:.3g}) for g(xi) of the "
                    f"analysis: allowed N >= {n_min}"
                )


_PRESET_LINE = re.compile(r"^\s*([A-Z][A-Z0-9_]*(?:\.[0-9]+)?)\s*\?=\s*(.*?)\s*$")


def load_preset(path, check_other=None) -> dict:
    """Read a preset file (Make syntax, ``KEY ?= value`` lines, ``#`` comments).

    Returns {MAKE_KEY: value string}.  Malformed lines and template parameters of the wrong
    type are errors naming the file and line; the other keys are checked by workflow.plan
    like the command line's: ``check_other(key, value)`` returns an error message or None.
    """
    path = Path(path)
    if not path.is_file():
        raise ParameterError([f"preset file {path} does not exist"])
    by_make = {p.make: p for p in PARAMS.values()}
    out, errors = {}, []
    for lineno, line in enumerate(path.read_text().splitlines(), 1):
        stripped = line.split("#", 1)[0].strip()
        if not stripped:
            continue
        match = _PRESET_LINE.match(stripped)
        if not match:
            errors.append(f"{path}:{lineno}: expected 'KEY ?= value', got {line!r}")
            continue
        key, value = match.groups()
        if key in by_make:
            try:
                parse_value(by_make[key], value)
            except ParameterError as exc:
                errors.extend(f"{path}:{lineno}: {m}" for m in exc.messages)
                continue
        elif check_other is not None:
            message = check_other(key, value)
            if message:
                errors.append(f"{path}:{lineno}: {message}")
                continue
        out[key] = value
    if errors:
        raise ParameterError(errors)
    return out


def main(argv=None) -> int:
    """``make-defaults``: the defaults of :data:`BEFORE_PLAN`, as NAME=value words, for the
    Makefile; else check the preset files given."""
    args = sys.argv[1:] if argv is None else argv
    if args[:1] == ["make-defaults"]:
        print(" ".join(f"{name}={SETTINGS[name].default}" for name in BEFORE_PLAN))
        return 0
    for path in args:
        load_preset(path)
        print(f"{path}: ok")
    return 0


if __name__ == "__main__":
    sys.exit(main())
