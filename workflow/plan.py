"""A campaign from Make's variables: every value used or refused, every run planned, Make rules.

    python3 -m workflow.plan mk --build BUILD --preset NAME --goals "GOALS" [NAME=value ...]
    python3 -m workflow.plan help --build BUILD --preset NAME [NAME=value ...]

Make calls ``mk`` before it reads any rule, with the variables given on its command line.
The value of a variable is, in this order, the command line's, the preset's
(``inputs/presets/<name>.mk``), the default (the one table of variables,
:data:`analysis.core.params.VARIABLES`: the template's parameters and the campaign's
settings).  A size ratio's own lists (``PHIS_1.4``, ``SEEDS_1.4``, ``SCAN_1.4``) win over
the general ones (``PHIS``, ``SEEDS``, ``SCAN_*``) from the same source, and any list given
on the command line wins over the preset's.

Nothing given is silently ignored: a variable that the goals or the branching mode do not use
is refused, with the reason and what to use instead; every value that is used is validated
(every run of the campaign with analysis.core.params.validate) before anything runs.  On success
``mk`` writes the plan as a Make file ``BUILD/.plan/<md5>.mk`` (the campaign folder, the
target lists, one explicit rule per growth, run, scan, report) and prints its path; on
refusal it prints ``error: ...`` lines to stderr, nothing to stdout, and exits with 2.

A sweep, ``SWEEP="N=256,1024 GR=1e-2,1e-3"``, runs every combination of the listed values
(the product, in the order given) as one campaign: the swept parameters leave the campaign
key and become the first words of the run folders (``N-256/gr-0.01/rho-1.4/...``,
:mod:`analysis.core.record`); every fit, table and figure is made per sweep point.

Standard library only.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import os
import re
import shlex
import socket
import sys
from dataclasses import dataclass, field
from pathlib import Path

from workflow import plugin as plugin_lib
from analysis.core import record as space
from analysis.core.params import (
    ALL_RHOS,
    LEVELS,
    MODES,
    PARAMS,
    PER_RHO,
    PHI0_MAX_3D,
    SET_BY_WORKFLOW,
    SETTINGS,
    ParameterError,
    Variable,
    load_preset,
    parse_value,
    validate,
)
from workflow.render import _fmt, template_files

__all__ = ["SETTINGS", "ALL_RHOS", "Campaign", "plan", "write_mk", "main"]

ROOT = Path(__file__).resolve().parents[1]
#: Goals that plan and run a campaign (a file target below BUILD counts as one too).
CAMPAIGN_GOALS = {
    "all",
    "rhos",
    "campaign",
    "table1",
    "table2",
    "figures",
    "report",
    "sweep",
    "status",
    "estimate",
    "estimate-check",
    "slurm",
    "print-campaign",
    "clean-campaign",
    "report-so-far",
}
#: Goals of the project's tools, which take no campaign variable.
TOOL_GOALS = {
    "venv",
    "plugin",
    "test",
    "test-fast",
    "lint",
    "mutants",
    "bench",
    "help",
    "analyse",
    "relaxation-lengths",
}
#: The template parameters that make analyse also takes (the contact law and the dimension of
#: a dump from outside the workflow).
ANALYSE_PARAMS = ("kn", "etan", "dim")
#: Campaign goals that run or analyse something (NP, GBIN, VERBOSE, KEEP_GOING matter there).
RUN_GOALS = CAMPAIGN_GOALS - {
    "status",
    "estimate",
    "estimate-check",
    "slurm",
    "print-campaign",
    "clean-campaign",
    "report-so-far",
}
#: Goals that take the campaign's list of size ratios RHOS.
RHOS_GOALS = {
    "rhos",
    "campaign",
    "table1",
    "table2",
    "figures",
    "report",
    "sweep",
    "status",
    "estimate",
    "estimate-check",
    "slurm",
    "report-so-far",
}
#: The settings the Makefile's own rules use (the others reach Make through the plan's rules).
MK_SETTINGS = (
    "NP",
    "GBIN",
    "RESULTS",
    "RELAX_T",
    "CORES",
    "CORES_PER_NODE",
    "MAX_WALL_HOURS",
    "PARTITION",
    "ACCOUNT",
    "SLURM_SETUP",
    "BENCH_JSON",
    "BENCH_MPI",
    "BENCH_CAMPAIGN",
    "BENCH_REFERENCE_CAMPAIGN",
)
_RHO_LIST = re.compile(r"^(PHIS|SEEDS|SCAN)_([0-9]+\.[0-9]+)$")


#: Template parameters a campaign sets (the others are the runner's or name the folders).
SIM_PARAMS = [p for p in PARAMS.values() if p.name not in LEVELS + SET_BY_WORKFLOW]
_BY_MAKE = {p.make: p for p in PARAMS.values()}


def _goal_kind(goal: str) -> str:
    if goal in TOOL_GOALS:
        return goal
    if goal in CAMPAIGN_GOALS or goal.startswith("rho-"):
        return "campaign"
    return "campaign"  # a file target (a run's result, a scan), as the cluster jobs ask


def _users(goals: list[str], setting_goals) -> list[str]:
    """The goals among ``goals`` that use a variable used by ``setting_goals`` (None: every
    campaign goal; "run": those that run or analyse; "file": a product's file target alone;
    "any": every goal; else a set)."""
    if setting_goals == "any":
        return goals
    if setting_goals is None:
        return [g for g in goals if _goal_kind(g) == "campaign" or g == "help"]
    if setting_goals == "file":  # a product's file target alone (a cluster task)
        return [g for g in goals if g not in CAMPAIGN_GOALS | TOOL_GOALS and not g.startswith("rho-")]
    if setting_goals == "run":
        return [
            g
            for g in goals
            if g in RUN_GOALS or g == "help" or g.startswith("rho-") or g not in CAMPAIGN_GOALS | TOOL_GOALS
        ]
    return [g for g in goals if g in setting_goals or g == "help"]


@dataclass
class Campaign:
    """Everything one invocation plans: folder, sweep points, size ratios, lists, runs."""

    preset: str
    build: str
    mode: str
    sim: dict  # {template name: text} of the fixed simulation parameters
    sweep: dict  # {template name: [value texts]} over all parts
    rhos: list  # the size ratios this invocation runs
    phis: dict  # {rho: [phi texts]} (scan: the grid)
    seeds: dict  # {rho: [seed texts]}
    far: dict  # {rho: [phi texts]} the far branches of a scan
    settings: dict  # {make name: text} of every setting used
    given: dict  # {make name: text} as given on the command line
    plugin_key: str
    key: str = ""
    as_given: dict = None  # {template name: text} as the preset or command line wrote it
    parts: list = None  # [(point, its RHOS or None)] of every part's product (None: no sweep)
    first_seeds: int = 0  # plain make with FIRST_SEEDS: the seeds run of each size ratio
    mode_from: str = "default"  # where BRANCH came from: command line, preset NAME, default

    @property
    def folder(self) -> str:
        return f"{self.build}/{self.preset}-{self.key}"

    def points(self) -> list[dict]:
        """The sweep points ({name: value text} of every swept name), each once, in the order
        of the parts; [{}] without a sweep."""
        out = []
        for point, _ in self.parts or [({}, None)]:
            if point not in out:
                out.append(point)
        return out

    def point_rhos(self, point: dict) -> list[str]:
        """The planned size ratios a sweep point runs (its parts' RHOS, all if a part has none)."""
        wanted: set = set()
        for p, part_rhos in self.parts or [({}, None)]:
            if p == point:
                wanted |= set(part_rhos or self.rhos)
        return [r for r in self.rhos if r in wanted]

    def group(self, rho) -> str | None:
        return space.group_word(self.mode, self.phis[rho])

    def values(self, point: dict) -> dict:
        """Template parameters (texts) of a sweep point, without rho, phi and seed."""
        return self.sim | point

    def own_or_asked(self) -> bool:
        """Whether make report copies to RESULTS/<preset>/: the preset's own campaign (nothing
        given that changes its runs or analysis), or RESULTS given on the command line."""
        changes = set(self.given) - {"PRESET", "BUILD", "JOBS", "VENV", "NP", "VERBOSE", "KEEP_GOING", "RESULTS", "RHO"}
        return "RESULTS" in self.given or not changes

    def config_lines(self, as_written: bool = False) -> list[str]:
        """The campaign's parameters, one NAME=value line each: canonical values (the key),
        or as the preset and command line wrote them (config.txt)."""
        sim = self.as_given if as_written and self.as_given else self.sim
        lines = [f"PRESET={self.preset}"] + [f"{PARAMS[n].make}={v}" for n, v in sim.items()]
        if self.mode != "no":
            lines.append(f"BRANCH={self.mode}")
        if self.sweep:  # the names (and their order: the folder levels), not the values
            lines.append("SWEEP=" + " ".join(PARAMS[n].make for n in self.sweep))
        if self.plugin_key:
            lines.append(f"PLUGIN_KEY={self.plugin_key}")
        return lines


def _setting_of(name: str) -> Variable | None:
    rho_list = _RHO_LIST.match(name)
    return PER_RHO[rho_list.group(1)] if rho_list else SETTINGS.get(name)


def _check_preset_key(name: str, text: str) -> str | None:
    if name == "BASE":  # the preset this one starts from (read_preset)
        return (
            None
            if text and "/" not in text and not any(c.isspace() for c in text)
            else f"BASE = {text!r}: the name of another preset"
        )
    setting = _setting_of(name)
    if setting is None:
        return f"unknown key {name}; allowed: " + " ".join(
            sorted(p.make for p in SIM_PARAMS)
            + sorted(SETTINGS)
            + ["RHO", "PHI", "SEED", "PHIS_<rho>", "SEEDS_<rho>", "SCAN_<rho>"]
        )
    message = setting.check(text)
    return message.replace(setting.make, name, 1) if message else None


def read_preset(path, _seen=()) -> dict:
    """A preset's values ({make name: text}); every key known and every value valid.

    ``BASE ?= other`` starts from preset ``other`` (inputs/presets/other.mk); the preset's
    own values override it."""
    path = Path(path)
    values = load_preset(path, _check_preset_key)
    base = values.pop("BASE", None)
    if base is None:
        return values
    if base in _seen or base == path.stem:
        raise ParameterError([f"{path}: BASE = {base} includes itself"])
    base_file = path.with_name(f"{base}.mk")
    if not base_file.is_file():
        raise ParameterError([f"{path}: BASE = {base}: no preset file {base_file.name}"])
    return read_preset(base_file, _seen + (path.stem,)) | values


def _short(value) -> str:
    """The shortest text of a default that reads back as the same value (for config.txt)."""
    if isinstance(value, float) and float(f"{value:g}") == value:
        return f"{value:g}"
    return _fmt(value)


def _number(text) -> float:
    """A value's text as a number (nan if it is none)."""
    try:
        return float(text)
    except (TypeError, ValueError):
        return float("nan")


def _source(name, given, preset):
    """(value text, "command line" | "preset" | None) of a variable."""
    if name in given:
        return given[name], "command line"
    if name in preset:
        return preset[name], "preset"
    return None, None


def _list_for(kind: str, single: str, rho: str, given: dict, preset: dict, default: str):
    """A size ratio's list and the variable it came from: the command line's (own list,
    general list, single value) before the preset's (the same three), before ``default``."""
    for origin, source in (("command line", given), ("preset", preset)):
        for name in (f"{kind}_{rho}", kind, single):
            if name and source.get(name, "").split():
                return source[name].split(), (origin, name)
    return default.split(), (None, None)


def _canonical(text: str, kind) -> str:
    """One text per value for a folder word: 0.850 -> 0.85, 01 -> 1 (the value is unchanged)."""
    try:
        value = float(text)
    except ValueError:
        return text  # validate names it
    if kind is int:
        return str(int(value)) if value == int(value) else text
    return f"{value:.10g}"


def scan_grid(window: list[str], step: float, far: list[str]) -> tuple[list[str], list[str]]:
    """The phis of a scan: "lo hi" in steps of ``step`` plus hi + each far offset (%.5g texts)."""
    lo, hi = float(window[0]), float(window[1])
    n = int((hi - lo) / step + 0.5)
    if n < 2:
        raise ValueError(
            f"a grid of {n + 1} point(s): a bisection needs at least 3 (SCAN_STEP <= (hi - lo)/2 = {(hi - lo) / 2:g})"
        )
    if abs(lo + n * step - hi) > 1e-9 * max(1.0, hi):
        raise ValueError(f"the steps do not end at hi = {hi:g} (hi - lo must be a multiple of SCAN_STEP)")
    grid = ["%.5g" % (lo + k * step) for k in range(n + 1)]
    if len(set(grid)) != len(grid):
        raise ValueError("the grid is finer than its 5-digit names (SCAN_STEP >= 1e-5)")
    far_phis = ["%.5g" % (hi + float(f)) for f in far]
    return grid + far_phis, far_phis


def plan(preset_name: str, build: str, goals: list[str], given: dict) -> Campaign:
    """Validate the variables of one invocation and plan its campaign (ParameterError if not).

    Five phases, each raising ParameterError with every fault it found: the variables given
    (:func:`_check_given`), the simulation parameters and the sweep (:func:`_simulation`), the
    size ratios (:func:`_size_ratios`) and their area fractions and seeds (:func:`_lists`),
    every run of the campaign (:func:`_check_runs`); then the campaign's key."""
    inv = _invocation(preset_name, goals or ["all"], given)
    _check_given(inv)
    sweep, points, sim, as_given = _simulation(inv)
    rhos = _size_ratios(inv, points)
    phis, seeds, far, first = _lists(inv, rhos)
    mode, setting = inv.mode, inv.setting
    used = {name: setting(name) for name in SETTINGS}
    campaign = Campaign(
        preset=preset_name,
        build=given.get("BUILD", build),
        mode=mode,
        sim=sim,
        sweep=sweep,
        parts=points,
        rhos=rhos,
        phis=phis,
        seeds=seeds,
        far=far,
        settings=used,
        first_seeds=first,
        mode_from="command line"
        if "BRANCH" in given
        else f"preset {preset_name}"
        if "BRANCH" in inv.preset
        else "default",
        given=dict(given),
        as_given=as_given,
        plugin_key=plugin_lib.plugin_key() if sim.get("pair") == "disk" or "disk" in sweep.get("pair", []) else "",
    )
    _check_runs(inv, campaign)
    campaign.key = campaign_key(campaign)
    return campaign


@dataclass
class _Invocation:
    """One invocation of make being planned: its preset, goals and variables given, the
    branching mode, and the faults found so far (``errors``)."""

    preset_name: str
    preset: dict
    goals: list[str]
    given: dict
    mode: str
    errors: list

    @property
    def campaign_goal(self) -> bool:
        return "campaign" in {_goal_kind(g) for g in self.goals} or "help" in self.goals

    @property
    def what(self) -> str:
        return " and ".join(f"make {g}" for g in self.goals)

    @property
    def file_goals(self) -> list[str]:
        """A file target (a run, a scan: what a cluster job asks for), planned like a campaign."""
        return [g for g in self.goals if g not in CAMPAIGN_GOALS | TOOL_GOALS and not g.startswith("rho-")]

    def refuse(self, name: str, why: str) -> None:
        self.errors.append(f"{name} is not used {why}")

    def setting(self, name: str) -> str:
        """A campaign setting's value: the command line's, the preset's or the default."""
        text, _ = _source(name, self.given, self.preset)
        return SETTINGS[name].default if text is None else text

    def stop_if_faulty(self) -> None:
        if self.errors:
            raise ParameterError(self.errors)


def _invocation(preset_name: str, goals: list[str], given: dict) -> _Invocation:
    """The invocation with its preset read (ParameterError for a preset that is not there)."""
    message = SETTINGS["PRESET"].check(preset_name)
    if message or not preset_name:
        raise ParameterError([message or "PRESET is empty: the name of a preset file"])
    preset_file = ROOT / "inputs" / "presets" / f"{preset_name}.mk"
    if not preset_file.is_file():
        known = sorted(p.stem for p in (ROOT / "inputs" / "presets").glob("*.mk"))
        raise ParameterError(
            [f"PRESET={preset_name}: no preset file inputs/presets/{preset_name}.mk; available: {' '.join(known)}"]
        )
    preset = read_preset(preset_file)
    mode = given.get("BRANCH", preset.get("BRANCH", "no"))
    return _Invocation(preset_name, preset, goals, given, mode, [])


def _check_given(inv: _Invocation) -> None:
    """Every variable given: known, used by these goals and this mode, valid."""
    for name, text in inv.given.items():
        if (
            not text.strip()
            and name not in ("PARTITION", "ACCOUNT", "SLURM_SETUP")
            and (name in _BY_MAKE or _setting_of(name))
        ):
            inv.errors.append(
                f"{name} is given empty: give a value (make help lists them) or leave {name} out for the preset's"
            )
        elif name in _BY_MAKE:
            _check_parameter(inv, name, text)
        else:
            _check_setting(inv, name, text)
    _check_combinations(inv)
    inv.stop_if_faulty()


def _check_parameter(inv: _Invocation, name: str, text: str) -> None:
    """A template parameter given by its Make name: not set by the workflow, used by these
    goals, a valid value."""
    param = _BY_MAKE[name]
    if param.name in SET_BY_WORKFLOW:
        inv.errors.append(f"{name} is set by the workflow for each run, not on the command line ({param.doc})")
        return
    if not inv.campaign_goal and not ("analyse" in inv.goals and param.name in ANALYSE_PARAMS):
        inv.refuse(
            name,
            f"by {inv.what} (a campaign variable: use it with make, make rho-R, make campaign, make report, ...)",
        )
        return
    try:
        parse_value(param, text)
    except ParameterError as exc:
        inv.errors.extend(exc.messages)


def _check_setting(inv: _Invocation, name: str, text: str) -> None:
    """A campaign setting given: known, used by these goals and this mode, a valid value."""
    setting = _setting_of(name)
    if setting is None:
        known = sorted(set(_BY_MAKE) - {PARAMS[n].make for n in SET_BY_WORKFLOW} | set(SETTINGS)) + [
            "PHIS_<rho>",
            "SEEDS_<rho>",
            "SCAN_<rho>",
        ]
        inv.errors.append(f"unknown variable {name}; the variables are: {' '.join(known)}")
        return
    if not _users(inv.goals, setting.goals):
        if isinstance(setting.goals, set):
            uses = " and ".join(f"make {g}" for g in sorted(setting.goals))
        else:
            uses = {
                "any": "every goal",
                None: "the campaign goals",
                "run": "the goals that run or analyse (make, rho-R, campaign, report, ...)",
                "file": "a cluster task (make <scan.json> alone)",
            }.get(setting.goals)
        inv.refuse(name, f"by {inv.what}: it is a variable of {uses}")
        return
    if setting.modes and inv.mode not in setting.modes and inv.mode in MODES:
        if name.startswith("PHIS"):
            inv.refuse(
                name,
                f"with BRANCH={inv.mode}: a scan's area fractions are its grid, "
                f'SCAN_<rho>="lo hi" in steps of SCAN_STEP (e.g. SCAN_1.4="0.835 '
                '0.853"); give BRANCH=no for a list of area fractions',
            )
        else:
            inv.refuse(name, f"with BRANCH={inv.mode}: it sets the scans of BRANCH=scan")
        return
    message = setting.check(text)
    if message:
        inv.errors.append(message.replace(setting.make, name, 1))


def _check_combinations(inv: _Invocation) -> None:
    """Variables that exclude each other, or that these goals do not take."""
    given, preset, goals, mode, what, refuse = inv.given, inv.preset, inv.goals, inv.mode, inv.what, inv.refuse
    for a, b in (("PHI", "PHIS"), ("SEED", "SEEDS")):
        if a in given and b in given:
            inv.errors.append(f"{a} and {b} are both given: give one ({b} is the list)")
    if "PHI" in given and mode == "scan":
        refuse(
            "PHI",
            f"with BRANCH={mode}: a scan's area fractions are its grid SCAN_<rho>; "
            "give BRANCH=no for one area fraction",
        )
    if "RHO" in given and inv.campaign_goal and not ({"all", "help"} & set(goals)):
        refuse(
            "RHO",
            f"by {what}: RHO is the size ratio of plain make; make rho-R names it in "
            "the target, RHOS lists a campaign's",
        )
    if "RHOS" in given and not (RHOS_GOALS | {"help"}) & set(goals) and not inv.file_goals:
        refuse("RHOS", f"by {what}: the target names the size ratio (make rho-1.4), or use make rhos RHOS=...")
    if "SWEEP" in given and "sweep" not in goals and not inv.campaign_goal:
        refuse("SWEEP", f"by {what}")
    if "sweep" in goals and not given.get("SWEEP", preset.get("SWEEP", "")).strip():
        inv.errors.append('make sweep needs SWEEP="NAME=v1,v2 ..." (e.g. SWEEP="N=256,1024")')


def _simulation(inv: _Invocation):
    """The simulation parameters (canonical texts, and as given) and the sweep's points."""
    sweep, parts = _sweep_parts(inv)
    sim, as_given, base = _simulation_values(inv, sweep)
    if inv.errors:
        raise ParameterError(inv.errors)
    points: list[tuple[dict, list | None]] = []  # (point, its size ratios or None: all)
    for part, part_rhos in parts:
        names = list(part)
        for combo in itertools.product(*part.values()):
            point = {n: dict(zip(names, combo)).get(n, base[n]) for n in sweep}
            points.append((point, part_rhos))
    inv.stop_if_faulty()
    return sweep, points, sim, as_given


def _sweep_parts(inv: _Invocation):
    """SWEEP: parts separated by ";", each a product of NAME=v1,v2 items; RHOS=a,b restricts a
    part's size ratios.  A point sets every swept name: those its part does not vary keep
    the campaign's value.  Returns every swept name with its values over all parts, and the
    parts (values by name, their size ratios or None)."""
    given, errors, setting = inv.given, inv.errors, inv.setting
    sweep: dict[str, list[str]] = {}  # every swept name: its values over all parts
    parts: list[tuple[dict, list | None]] = []
    for part_text in setting("SWEEP").split(";") if setting("SWEEP").strip() else []:
        part, part_rhos = {}, None
        for item in part_text.split():
            name, sep, values = item.partition("=")
            param = _BY_MAKE.get(name)
            if not sep or not values:
                errors.append(f"SWEEP item {item!r}: expected NAME=v1,v2,... (e.g. N=256,1024)")
            elif name == "RHOS":
                part_rhos = values.split(",")
                # the paper's size ratios, and any other the campaign's RHOS lists
                allowed = list(ALL_RHOS) + [r for r in setting("RHOS").split() if r not in ALL_RHOS]
                bad = [r for r in part_rhos if r not in allowed]
                if bad or len(set(part_rhos)) != len(part_rhos):
                    errors.append(
                        f"SWEEP part {part_text.strip()!r}: RHOS={values} must list "
                        f"distinct size ratios of {' '.join(allowed)}"
                    )
            elif param is None or param.name in SET_BY_WORKFLOW:
                errors.append(
                    f"SWEEP over {name}: not a simulation parameter; sweepable: " + " ".join(p.make for p in SIM_PARAMS)
                )
            elif param.name in LEVELS:
                errors.append(
                    f"SWEEP over {name}: the campaign lists it already, give "
                    f"{ {'RHO': 'RHOS', 'PHI': 'PHIS', 'SEED': 'SEEDS'}[name] } instead"
                )
            elif name in given:
                errors.append(f"{name} is given both alone and in SWEEP: give one")
            elif param.name in part:
                errors.append(f"SWEEP lists {name} twice in one part")
            else:
                part[param.name] = _sweep_values(inv, name, param, values)
                sweep.setdefault(param.name, [])
                sweep[param.name] += [v for v in part[param.name] if v not in sweep[param.name]]
        if not part and not errors:
            errors.append(f"SWEEP part {part_text.strip()!r} varies nothing")
        parts.append((part, part_rhos))
    return sweep, parts


def _sweep_values(inv: _Invocation, name: str, param, values: str) -> list[str]:
    """The canonical texts of one SWEEP item's values (NAME=v1,v2,...), each checked."""
    texts = []
    for v in values.split(","):
        try:
            texts.append(space.value_text(param.name, v))
        except ParameterError as exc:
            inv.errors.extend(f"SWEEP: {m}" for m in exc.messages)
    if len(set(texts)) != len(texts):
        inv.errors.append(f"SWEEP {name}={values}: repeated value")
    return texts


def _simulation_values(inv: _Invocation, sweep: dict):
    """Every simulation parameter's canonical text (the key, the rules), its text as given
    (messages), and, for a swept one, the value of the points whose part does not vary it."""
    sim, as_given, base = {}, {}, {}
    for param in SIM_PARAMS:
        text, origin = _source(param.make, inv.given, inv.preset)
        if param.name == "phi0" and origin == "preset" and inv.given.get("DIM") == "3" and _number(text) > PHI0_MAX_3D:
            # a preset's insertion fraction is a 2D one: DIM = 3 from the command line takes
            # the largest 3D one instead (PHI0 given on the command line is kept, and checked)
            print(
                f"PHI0: the preset's {text} is beyond 3D's (0, {PHI0_MAX_3D:g}]; with DIM = 3 "
                f"PHI0 = {PHI0_MAX_3D:g} (give PHI0 to choose)",
                file=sys.stderr,
            )
            text = _fmt(PHI0_MAX_3D)
        if param.name in sweep:  # the value of the points whose part does not vary it
            base[param.name] = space.value_text(param.name, param.default if text is None else text)
            continue
        as_given[param.name] = _short(param.default) if text is None else text
        sim[param.name] = _fmt(param.default) if text is None else _fmt(parse_value(param, text))
    return sim, as_given, base


def _size_ratios(inv: _Invocation, points: list) -> list[str]:
    """The size ratios planned, each once and in order."""
    given, preset, goals, errors = inv.given, inv.preset, inv.goals, inv.errors
    what, refuse, file_goals, setting = inv.what, inv.refuse, inv.file_goals, inv.setting
    rhos = [g.removeprefix("rho-") for g in goals if g.startswith("rho-")]
    if RHOS_GOALS & set(goals) or file_goals:
        rhos += setting("RHOS").split()
    if "all" in goals or not rhos:
        rhos.append(_source("RHO", given, preset)[0] or _fmt(PARAMS["rho"].default))
    if "RHOS" in given and len(set(given["RHOS"].split())) != len(given["RHOS"].split()):
        errors.append(f"RHOS = {given['RHOS']!r} repeats a size ratio")
    rhos = list(dict.fromkeys(rhos))  # each once, in order
    if points and all(r is not None for _, r in points):  # the sweep's parts name their rhos
        run_by_points = {r for _, part_rhos in points for r in part_rhos}
        for rho in [g.removeprefix("rho-") for g in goals if g.startswith("rho-")]:
            if rho not in run_by_points:
                errors.append(
                    f"make rho-{rho}: no sweep point of this campaign runs size ratio "
                    f"{rho} (the parts run {' '.join(sorted(run_by_points))})"
                )
        rhos = [r for r in rhos if r in run_by_points]
    for rho in rhos:
        # the paper's size ratios, or any other in RHO's range written with at most three
        # decimals (a folder word and a Make target rho-<value>: 1.291, not 1.2910)
        if rho not in ALL_RHOS and not (
            re.fullmatch(r"[0-9]+\.[0-9]{1,3}", rho) and not rho.endswith("0") and PARAMS["rho"].in_range(float(rho))
        ):
            errors.append(
                f"no target rho-{rho}: the size ratios are {' '.join(ALL_RHOS)}, or "
                f"any in {PARAMS['rho'].range_text()} with one to three decimals, "
                'the last not 0 (make rho-1.4, RHOS="1.291 1.597", ...)'
            )
    for name in given:  # a size ratio's own list must belong to a planned size ratio
        match = _RHO_LIST.match(name)
        if match and match.group(2) not in rhos:
            why = (
                "is not one of " + " ".join(ALL_RHOS)
                if match.group(2) not in ALL_RHOS
                else "this invocation does not run"
            )
            refuse(name, f"by {what}: it sets size ratio {match.group(2)}, which {why} (planned: {' '.join(rhos)})")
    inv.stop_if_faulty()
    return rhos


def _lists(inv: _Invocation, rhos: list[str]):
    """Per size ratio its area fractions (or a scan's grid and far points) and seeds; the seeds
    of plain make's first report."""
    given, preset, goals, mode = inv.given, inv.preset, inv.goals, inv.mode
    errors, what, refuse, setting = inv.errors, inv.what, inv.refuse, inv.setting
    phis, seeds, far, used_lists = {}, {}, {}, set()
    for rho in rhos:
        seeds[rho], origin = _list_for("SEEDS", "SEED", rho, given, preset, _fmt(PARAMS["seed"].default))
        used_lists.add(origin)
        seeds[rho] = [_canonical(s, int) for s in seeds[rho]]
        if mode == "scan":
            window, origin = _list_for("SCAN", "", rho, given, preset, "")
            used_lists.add(origin)
            if len(window) != 2 or float(window[0]) >= float(window[1]):
                errors.append(
                    f"SCAN_{rho} = {' '.join(window)!r}: BRANCH=scan needs the scan "
                    f'window "lo hi" (lo < hi) of size ratio {rho}, e.g. '
                    f'SCAN_{rho}="0.835 0.853"'
                )
                continue
            try:
                phis[rho], far[rho] = scan_grid(window, float(setting("SCAN_STEP")), setting("SCAN_FAR").split())
            except ValueError as exc:
                errors.append(f"SCAN_{rho} = {' '.join(window)!r} with SCAN_STEP = {setting('SCAN_STEP')}: {exc}")
                continue
        else:
            phis[rho], origin = _list_for("PHIS", "PHI", rho, given, preset, _fmt(PARAMS["phi"].default))
            used_lists.add(origin)
            phis[rho] = [_canonical(p, float) for p in phis[rho]]
            far[rho] = []
        values = [float(p) for p in phis[rho]]
        if len(set(values)) != len(values):
            errors.append(f"area fractions of rho = {rho} repeat a value: {' '.join(phis[rho])}")
        try:
            if len({int(s) for s in seeds[rho]}) != len(seeds[rho]):
                errors.append(f"seeds of rho = {rho} repeat a value: {' '.join(seeds[rho])}")
        except ValueError:
            pass  # validate names the seed that is not an integer
    first = int(setting("FIRST_SEEDS") or 0) if goals == ["all"] else 0
    if first and any(len(s) > first for s in seeds.values()):
        seeds = {rho: s[:first] for rho, s in seeds.items()}  # plain make: a first report
    else:
        first = 0
    for name in given:  # a general list given, but every planned size ratio has its own
        if (
            name in ("PHIS", "PHI", "SEEDS", "SEED")
            and ("command line", name) not in used_lists
            and not (mode == "scan" and name.startswith("PHI"))
        ):
            refuse(
                name,
                f"by {what}: every planned size ratio ({' '.join(rhos)}) has its own "
                f"{'SEEDS' if name.startswith('SEED') else 'PHIS'}_<rho> on the command "
                "line",
            )
    for name in ("SCAN_OFFSETS", "SCAN_FAR", "SCAN_DPHI"):
        words = setting(name).split()
        if len(set(float(w) for w in words)) != len(words):
            errors.append(f"{name} = {setting(name)!r} repeats a value")
    inv.stop_if_faulty()
    return phis, seeds, far, first


def _check_runs(inv: _Invocation, campaign: Campaign) -> None:
    """Every run of the campaign valid, and every growth that writes branches."""
    mode, errors, as_given, phis = inv.mode, inv.errors, campaign.as_given, campaign.phis
    seeds = campaign.seeds
    for point in campaign.points():
        values = as_given | point
        for rho in campaign.point_rhos(point):
            for phi in phis[rho]:
                for seed in seeds[rho]:
                    try:
                        validate(values | {"rho": rho, "phi": phi, "seed": seed})
                    except ParameterError as exc:
                        errors.extend(m for m in exc.messages if m not in errors)
            if mode in ("yes", "scan") and phis[rho]:
                ordered = sorted(phis[rho], key=float)
                try:  # the growth that writes the branches
                    validate(
                        values
                        | {"rho": rho, "phi": ordered[-1], "seed": seeds[rho][0], "branch_phis": " ".join(ordered)}
                    )
                except ParameterError as exc:
                    errors.extend(m for m in exc.messages if m not in errors)
    inv.stop_if_faulty()


def campaign_key(campaign: Campaign) -> str:
    """The key of a campaign's folder: its configuration and the template's text."""
    key_text = "".join(line + "\n" for line in campaign.config_lines()[1:])
    key_text += "".join(f.read_text() for f in template_files())
    return hashlib.md5(key_text.encode()).hexdigest()[:10]


# ---- the Make file of a plan ---------------------------------------------------------------


def _q(text: str) -> str:
    return shlex.quote(str(text))


def _sim_args(campaign: Campaign, point: dict) -> str:
    return " ".join(_q(f"{n}={v}") for n, v in campaign.values(point).items())


def _make_args(c: Campaign) -> str:
    """What a cluster job passes to make to land in this campaign: the given variables except
    the job's own (NP, JOBS) and those of estimate and slurm alone (shell words)."""
    return (
        " ".join(
            _q(f"{k}={v}")
            for k, v in c.given.items()
            if k not in ("PRESET", "JOBS", "NP") and not isinstance(getattr(_setting_of(k), "goals", None), set)
        )
        + f" PRESET={c.preset}"
    )


def _mk_text(text: str) -> str:
    """``text`` as the literal value of a Make variable ($ and # escaped)."""
    return text.replace("$", "$$").replace("#", "\\#")


def write_mk(campaign: Campaign) -> Path:
    """Write the plan as Make rules (BUILD/.plan/<md5>.mk, kept if unchanged); return its path.

    The campaign's variables (:func:`_mk_variables`), then its products: per sweep point,
    size ratio and seed a growth, a scan (:func:`_scan_products`) or runs
    (:func:`_run_products`), per size ratio a report, per point the paper's fits; the job
    graph of the cluster (workflow.cluster) is written beside it."""
    c, s = campaign, campaign.settings
    camp = c.folder
    out = _mk_variables(c)
    products = _Products(reports={rho: [] for rho in c.rhos})
    for point in c.points():
        _point_products(c, point, products)
    out += [f"{name} := {' '.join(items)}" for name, items in products.lists.items()]
    out += [
        f"CAMPAIGN_RESULTS := {' '.join(products.all_results)}",
        f"PAPER_DIRS := {' '.join(products.fits)}",
        # the paper's figures of every paper folder (analysis.core.record.PAPER_FIGURES)
        "FIGURES := " + " ".join(Path(f).stem for f in space.PAPER_FIGURES.values()),
        # the papers whose report has the table of disagreements with the paper
        f"PAPERS_AGAINST_PAPER := {' '.join(products.against)}",
    ]
    out += [f"REPORTS_{rho} := {' '.join(products.reports[rho])}" for rho in c.rhos]
    out += [f"rho-{rho}: $(REPORTS_{rho})" for rho in c.rhos]
    out.append(
        "FIRST_REPORT_NOTE := "
        + (
            f"a first report, from the first {c.first_seeds} seed(s) of each size ratio "
            "(FIRST_SEEDS); make report runs the whole campaign"
            if c.first_seeds
            else ""
        )
    )
    if c.sweep:
        out += [
            f"SWEEP_REPORT := {space.campaign_file(camp, 'sweep')}",
            f"SWEEP_NAMES := {' '.join(c.sweep)}",
            f"SWEEP_NAMES_WORD := {_mk_text(_q(' '.join(c.sweep)))}",
        ]
    out.append("")
    graph_text = (
        json.dumps(
            {
                "campaign": camp,
                "mode": c.mode,
                "mode_from": c.mode_from,
                "ways": int(s["SCAN_WAYS"]),
                "offsets": [int(v) for v in s["SCAN_OFFSETS"].split()],
                "phi_tol": float(s["PHI_TOL"]),
                "dphis": [float(v) for v in s["SCAN_DPHI"].split()],
                "nodes": products.graph,
            },
            indent=1,
        )
        + "\n"
    )
    out.append(f"PLAN_GRAPH := {_publish(c.build, graph_text, '.graph.json')}")
    return _publish(c.build, "\n".join(out + products.rules) + "\n", ".mk")


def _mk_variables(c: Campaign) -> list[str]:
    """The campaign's Make variables: its files, settings, arguments and configuration."""
    s, camp = c.settings, c.folder
    config = space.campaign_file(camp, "config")
    flags = " --keep-going" if s["KEEP_GOING"] == "yes" else ""
    verbose = " --verbose" if s["VERBOSE"] == "yes" else ""
    library = plugin_lib.plugin_path(c.build)
    out = [
        f"# plan of {camp} (workflow.plan): the lists of products, each product's own prerequisites and arguments",
        f"CAMPAIGN := {camp}",
        # the campaign's own files (analysis.core.record.CAMPAIGN_FILES)
        f"CONFIG_TXT := {config}",
        f"ANALYSIS_TXT := {space.campaign_file(camp, 'analysis')}",
        f"SCAN_TXT := {space.campaign_file(camp, 'scan')}",
        f"SO_FAR := {space.campaign_file(camp, 'so_far')}",
        f"SLURM_DIR := {space.campaign_file(camp, 'slurm')}",
        f"PLAN_RHOS := {' '.join(c.rhos)}",
        f"BRANCH := {c.mode}",
    ]
    out += [f"{k} := {s[k]}" for k in MK_SETTINGS]
    out += [
        f"KEEP_GOING_FLAG :={flags}",
        f"VERBOSE_FLAG :={verbose}",
        f"SWEEPING := {'yes' if c.sweep else ''}",
        f"PLUGIN_LIB := {library}",
        f"PLUGIN_ARG := {('plugin=' + str(library.resolve())) if c.plugin_key else ''}",
        f"PLUGIN_DEP := {library if c.plugin_key else ''}",
        "SIM_ARGS := " + " ".join(_q(f"{PARAMS[n].make}={v}") for n, v in c.sim.items()),
        # what a cluster job passes to make to land in this campaign: the given variables
        # except the job's own (NP, JOBS) and those of estimate and slurm alone
        f"MAKE_ARGS := {_make_args(c)}",
        # the same and the setup of the jobs as one shell word each, for make slurm's recipe
        f"MAKE_ARGS_WORD := {_mk_text(_q(_make_args(c)))}",
        f"SLURM_SETUP_WORD := {_mk_text(_q(s['SLURM_SETUP']))}",
        f"COPY_RESULTS := {'yes' if c.own_or_asked() else ''}",
        "SCAN_SETTINGS := "
        + " ".join(
            _q(f"{k}={s[k]}") for k in ("SCAN_STEP", "SCAN_FAR", "SCAN_OFFSETS", "SCAN_WAYS", "PHI_TOL", "SCAN_DPHI")
        ),
        "CONFIG_LINES := " + " ".join(_q(line) for line in c.config_lines(as_written=True)),
        "",
    ]
    return out


@dataclass
class _Products:
    """The products of a plan as Make lists, rules and the cluster's job graph.

    Each product has its own prerequisites and arguments (private: not passed on to its
    prerequisites); every recipe is the Makefile's."""

    reports: dict  # per size ratio its report files
    rules: list = field(default_factory=list)
    all_results: list = field(default_factory=list)
    fits: list = field(default_factory=list)  # the paper folders
    against: list = field(default_factory=list)  # those whose report has the disagreements
    lists: dict = field(
        default_factory=lambda: {"PLAN_GROWTHS": [], "PLAN_RUNS": [], "PLAN_SCANS": [], "PLAN_RHO_REPORTS": []}
    )
    graph: list = field(default_factory=list)  # one node per product (workflow.cluster)


def _point_products(c: Campaign, point: dict, products: _Products) -> None:
    """The products of one sweep point: per size ratio and seed its growth, scan or runs, per
    size ratio its report, and the point's paper folder."""
    camp = c.folder
    args = _sim_args(c, point)
    point_results = []
    for rho in c.point_rhos(point):
        group = c.group(rho)
        results = []
        for seed in c.seeds[rho]:
            ident = {"rho": rho, "seed": seed} | point
            growth_target = None
            if c.mode in ("yes", "scan"):
                growth = space.growth_dir(camp, rho, seed, group, point)
                growth_target = f"{growth}/run.json"
                products.graph.append(
                    {
                        "kind": "growth",
                        "target": growth_target,
                        "after": None,
                        "values": ident | {"phi": max(c.phis[rho], key=float)},
                    }
                )
            if c.mode == "scan":
                results.append(_scan_products(c, point, rho, seed, growth_target, args, products))
            if c.mode in ("yes", "scan"):
                phis = sorted(c.phis[rho], key=float)
                products.lists["PLAN_GROWTHS"].append(f"{growth}/run.json")
                products.rules += [
                    f"{growth}/run.json: private RUN_ARGS := rho={rho} seed={seed} "
                    f"phi={phis[-1]} {_q('branch_phis=' + ' '.join(phis))} {args}"
                ]
            if c.mode != "scan":
                results += _run_products(c, point, rho, seed, growth_target, args, products)
        report = space.report_dir(camp, rho, point)
        products.lists["PLAN_RHO_REPORTS"].append(f"{report}/report.md")
        products.rules += [
            f"{report}/report.md: {' '.join(results)}",
            f"{report}/report.md: private REPORT_ARGS := --rho {rho} --campaign {camp}",
        ]
        products.reports[rho].append(f"{report}/report.md")
        point_results += results
    paper = space.paper_dir(camp, point)
    products.rules.append(f"{paper}/fits.json: {' '.join(point_results)}")
    # the paper's own system (2D bidisperse disks): its report has the disagreements table
    if c.values(point)["dim"] == "2" and c.values(point)["dist"] == "bidisperse":
        products.against.append(str(paper))
    products.fits.append(str(paper))
    products.all_results += point_results


def _scan_products(
    c: Campaign, point: dict, rho: str, seed: str, growth_target: str, args: str, products: _Products
) -> str:
    """The scan of one packing history (BRANCH = scan): its rules and graph node; its record."""
    s, camp, group = c.settings, c.folder, c.group(rho)
    ident = {"rho": rho, "seed": seed} | point
    products.graph.append(
        {
            "kind": "scan",
            "target": str(space.scan_file(camp, rho, seed, group, point)),
            "after": growth_target,
            "values": ident | {"phi": max(c.phis[rho], key=float)},
            "grid": len(c.phis[rho]),
            "always": len(c.far[rho]),
            # where the scan looks (workflow.cluster's relaxation lengths)
            "window": [
                min(float(v) for v in c.phis[rho] if v not in c.far[rho]),
                max(float(v) for v in c.phis[rho] if v not in c.far[rho]),
            ],
            "step": float(s["SCAN_STEP"]),
            "far": [float(v) for v in c.far[rho]],
        }
    )
    growth = space.growth_dir(camp, rho, seed, group, point)
    record = space.scan_file(camp, rho, seed, group, point)
    runs = record.parent.parent
    products.lists["PLAN_SCANS"].append(str(record))
    products.rules += [
        f"{record}: {growth}/run.json",
        f"{record}: private SCAN_GROWTH := {growth}",
        f"{record}: private SCAN_RUNS := {runs}",
        f"{record}: private SCAN_ARGS := --offsets {_q(s['SCAN_OFFSETS'])} "
        f"--phi-tol {float(s['PHI_TOL']):g} --dphis {_q(s['SCAN_DPHI'])} "
        f"--step {float(s['SCAN_STEP']):g} "
        f"--ways {int(float(s['SCAN_WAYS']))} "
        f"--round {int(float(s['SCAN_ROUND']))} "
        f"--task {int(float(s['SCAN_TASK']))}",
        f"{record}: private SCAN_POINT := --always {_q(' '.join(c.far[rho]))} rho={rho} seed={seed} {args}",
    ]
    return str(record)


def _run_products(
    c: Campaign, point: dict, rho: str, seed: str, growth_target: str | None, args: str, products: _Products
) -> list[str]:
    """The runs of one packing history (BRANCH = no: each grown alone; yes: each relaxing a
    restart of the growth): their rules and graph nodes; their result files."""
    camp, group = c.folder, c.group(rho)
    ident = {"rho": rho, "seed": seed} | point
    results = []
    for phi in c.phis[rho]:
        folder = space.run_dir(camp, rho, phi, seed, point, group)
        restart = ""
        if c.mode == "yes":
            growth = space.growth_dir(camp, rho, seed, group, point)
            products.rules.append(f"{folder}/run.json: {growth}/run.json")
            restart = " restart_in=$(abspath " + str(space.restart_file(growth, phi)) + ")"
        products.graph.append(
            {
                "kind": "run",
                "target": f"{folder}/result.json",
                "after": growth_target if c.mode == "yes" else None,
                "values": ident | {"phi": phi},
            }
        )
        products.lists["PLAN_RUNS"].append(f"{folder}/run.json")
        products.rules.append(f"{folder}/run.json: private RUN_ARGS := rho={rho} seed={seed} phi={phi}{restart} {args}")
        results.append(f"{folder}/result.json")
    return results


def _publish(build, text: str, suffix: str) -> Path:
    """BUILD/.plan/<md5 of text><suffix>, written once (via a temporary file); its path."""
    path = Path(build) / ".plan" / (hashlib.md5(text.encode()).hexdigest()[:16] + suffix)
    if not path.is_file():
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(f"{path.name}.{socket.gethostname()}.{os.getpid()}.tmp")
        tmp.write_text(text)
        tmp.rename(path)
    return path


def help_text(campaign: Campaign) -> str:
    """One line per variable with its meaning, range and the value this invocation uses."""
    lines = ["Simulation parameters (the template's; campaign key unless swept):"]
    for param in SIM_PARAMS:
        value = campaign.sim.get(param.name, ",".join(campaign.sweep.get(param.name, [])))
        lines.append(f"  {param.make:<14} {param.doc}, {param.range_text()} [{value}]")
    lines.append("Campaign, analysis and execution:")
    for setting in SETTINGS.values():
        allowed = "" if setting.kind == "text" or setting.lo <= -1e300 else f", {setting.range_text()}"
        lines.append(f"  {setting.make:<14} {setting.doc}{allowed} [{campaign.settings[setting.make]}]")
    lines.append('  PHIS_<rho>, SEEDS_<rho>, SCAN_<rho>  a size ratio\'s own lists (e.g. SEEDS_1.4="1 2 3")')
    lines.append("  RHO            size ratio of plain make, PHI / SEED one area fraction / seed")
    return "\n".join(lines)


def _parse_given(items) -> dict:
    given = {}
    for item in items:
        name, sep, value = item.partition("=")
        if sep:
            given[name.strip()] = value.strip()
    return given


def main(argv=None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv or argv[0] not in ("mk", "help"):
        print(__doc__)
        return 2
    action, rest = argv[0], argv[1:]
    opts = {"--build": "build", "--preset": "quick", "--goals": ""}
    items = []
    while rest:
        word = rest.pop(0)
        if word in opts and rest:
            opts[word] = rest.pop(0)
        else:
            items.append(word)
    given = _parse_given(items)
    # Make reads PRESET, BUILD, JOBS, VENV and RESULTS from the environment itself; any other
    # variable there is not a campaign's: say so rather than ignore it silently
    for name in sorted(
        set(os.environ) & (set(_BY_MAKE) | set(SETTINGS)) - set(given) - {"PRESET", "BUILD", "JOBS", "VENV", "RESULTS"}
    ):
        print(
            f"warning: {name}={os.environ[name]} in the environment is not used: give it on "
            f"the command line (make ... {name}=...)",
            file=sys.stderr,
        )
    # PRESET and BUILD arrive as options (Make's values); a command-line one is also in items
    goals = opts["--goals"].split() or ["all"]
    if action == "help":
        goals = ["help"]
    try:
        campaign = plan(given.get("PRESET", opts["--preset"]), opts["--build"], goals, given)
    except ParameterError as exc:
        return exc.print()
    if action == "help":
        print(help_text(campaign))
        print(f"\nCurrent campaign folder: {campaign.folder}")
        return 0
    print(write_mk(campaign))
    return 0


if __name__ == "__main__":
    sys.exit(main())
