"""The one owner of a run's folder and of its result record.

A campaign folder ``BUILD/<preset>-<key>`` (the key: every fixed simulation parameter, the
template's files, the plugin and the branching mode; see :mod:`workflow.plan`) holds its runs
under one keyed scheme of ``name-value`` words, in this order::

    [<swept name>-<value>/ ...] rho-<rho>/ [branch-<grid key>/ | scan-<grid key>/] phi-<phi>/seed-<seed>

A run that shares its growth with others (BRANCH = yes or scan) lives under the word of that
growth's grid (``branch-`` or ``scan-`` and the md5 of the area fractions the growth stops at);
the growth itself is ``.../<grid word>/seed-<seed>/growth`` and a scan's record
``.../scan-<key>/seed-<seed>/scan.json``.  The per-size-ratio report of one sweep point is
``[<swept words>/] rho-<rho>/report``, its paper fits ``[<swept words>/] paper``.

:func:`parse` reads any such path back into typed parameters (the inverse of the folder
functions); :data:`RUN_FILES` names every file a run folder holds; :func:`write_result` and
:func:`read_result` are the only writer and reader of ``result.json`` (schema versioned),
written whole or not at all (:mod:`analysis.core.files`).

Standard library only: Make calls this module before the project's environment exists.
"""

from __future__ import annotations

import hashlib
import json
import math
from dataclasses import dataclass, field
from pathlib import Path

from analysis.core.files import write_atomic
from analysis.core.params import PARAMS, parse_value

__all__ = [
    "RUN_FILES",
    "CAMPAIGN_FILES",
    "PAPER_FIGURES",
    "campaign_file",
    "campaign_cost",
    "RESULT_SCHEMA",
    "Result",
    "ResultError",
    "grid_key",
    "group_word",
    "point_words",
    "run_dir",
    "run_dir_below",
    "growth_dir",
    "scan_file",
    "report_dir",
    "paper_dir",
    "restart_file",
    "parse",
    "scan_runs",
    "read_scan",
    "write_scan",
    "read_run",
    "write_run",
    "RUN_SCHEMA",
    "SCAN_SCHEMA",
    "find",
    "write_result",
    "read_result",
    "value_text",
]

#: The files of a campaign folder besides its runs: the configuration it was made with, the
#: settings of its analysis and of its scans (rewritten when they change), the sweep report,
#: the sweep report of the runs finished so far, and the SLURM job scripts.
CAMPAIGN_FILES = {
    "config": "config.txt",
    "analysis": "analysis.txt",
    "scan": "scan.txt",
    "sweep": "sweep/report.md",
    "so_far": "sweep-so-far",
    "slurm": "slurm",
}


#: The paper's figures in the paper folder of every sweep point (analysis.reports.figures draws them;
#: the reproduction report shows them; Make's FIGURES lists them): key -> file name.
PAPER_FIGURES = {
    "fig1": "fig1_phi_c.png",
    "fig2": "fig2_scaling.png",
    "fig3": "fig3_relaxation.png",
    "fig4": "fig4_tau_beta.png",
}


def campaign_file(campaign, what: str) -> Path:
    """The path of ``what`` (a key of :data:`CAMPAIGN_FILES`) in a campaign folder."""
    return Path(campaign) / CAMPAIGN_FILES[what]


#: What a finished run folder holds (written by the template, workflow.run, run_analysis).
RUN_FILES = {
    "in.lammps": "the rendered input: reproduces the run with lmp -in in.lammps",
    "log.lammps": "LAMMPS' log",
    "params.json": "the run's validated parameters (workflow.run)",
    "run.json": "parameters, how the run ended, timings, versions (workflow.run; marks completion)",
    "status.txt": "how the run ended, key value lines (the template's status writer)",
    "grow.dat": "one line per growth chunk: step time phi K contacts dmax",
    "relax.dat": "one line per relaxation checkpoint: step time K U K/U",
    "branches.dat": "growth of a shared growth: step time phi phi_now per branch restart",
    "dump.relax.lammpstrj": "checkpoint frames of the relaxation",
    "dump.final.lammpstrj": "the last checkpoint, with forces and contact numbers",
    "relax.resume": "the last relaxation checkpoint k (relax.<k>.restart), to resume from",
    "grow.resume": "with GROW_CKPT > 0: the last growth checkpoint (grow.<step>.restart)",
    "result.json": "the analysed result record (write_result / read_result)",
    "g_xi.csv": "g(xi) of the final packing",
    "relaxation.csv": "K, U, chi(t) over the relaxation checkpoints",
    "packing.png": "the final packing with its force chains",
}
#: The growth of a shared growth (BRANCH = yes or scan) writes restart.phi-<phi>.bin per branch.
RESTART_NAME = "restart.phi-{phi}.bin"
#: Version of the result record; read_result upgrades older ones.
RESULT_SCHEMA = 3
#: Versions of a run's record (run.json, workflow.run) and of a scan's (scan.json,
#: workflow.scan); 1: the records before they carried a version (read as they are).
RUN_SCHEMA = 2
SCAN_SCHEMA = 3
#: Parameters that name the levels of a campaign folder rather than its key.
LEVEL_NAMES = ("rho", "phi", "seed")
#: Words of a grid shared by the runs of one growth, by branching mode.
GROUP_WORDS = {"yes": "branch", "scan": "scan"}


class ResultError(ValueError):
    """A result record that cannot be read (unknown schema, missing field)."""


def value_text(name: str, text) -> str:
    """The canonical text of a swept parameter's value (256 and 256.0, 1e-2 and 0.01 agree)."""
    value = parse_value(PARAMS[name], text)
    if isinstance(value, float):
        return repr(value)
    return str(value)


def grid_key(phis) -> str:
    """md5 (8 characters) of the area fractions a shared growth stops at (texts, sorted)."""
    text = "".join(f"{p}\n" for p in sorted(set(str(p) for p in phis)))
    return hashlib.md5(text.encode()).hexdigest()[:8]


def group_word(mode: str, phis) -> str | None:
    """``branch-<key>`` / ``scan-<key>`` for a shared growth, None for BRANCH = no."""
    return f"{GROUP_WORDS[mode]}-{grid_key(phis)}" if mode in GROUP_WORDS else None


def point_words(point: dict) -> list[str]:
    """The folder words of a sweep point ({name: value text}, in sweep order)."""
    return [f"{name}-{value}" for name, value in point.items()]


def _base(campaign, point, rho) -> Path:
    return Path(campaign).joinpath(*point_words(point or {}), f"rho-{rho}")


def run_dir(campaign, rho, phi, seed, point=None, group=None) -> Path:
    """Folder of the run (rho, phi, seed) of a sweep point, under its growth's grid word."""
    base = _base(campaign, point, rho)
    return run_dir_below(base / group if group else base, phi, seed)


def run_dir_below(group_dir, phi, seed) -> Path:
    """Folder of the run (phi, seed) below the folder of its growth's grid word."""
    return Path(group_dir) / f"phi-{phi}" / f"seed-{seed}"


def growth_dir(campaign, rho, seed, group, point=None) -> Path:
    """Folder of the shared growth of (rho, seed) whose grid is ``group``."""
    return _base(campaign, point, rho) / group / f"seed-{seed}" / "growth"


def scan_file(campaign, rho, seed, group, point=None) -> Path:
    """The record of the scan of one growth (BRANCH = scan)."""
    return _base(campaign, point, rho) / group / f"seed-{seed}" / "scan.json"


def probe_dir_below(group_dir, phi, seed) -> Path:
    """Folder of a scan's probe at phi (a verdict-only relaxation, stop reason decide) below
    the folder of its growth's grid word: not a statics point (``find`` skips it)."""
    return Path(group_dir) / f"probe-{phi}" / f"seed-{seed}"


def regrowth_dir(growth, phi) -> Path:
    """Folder of the growth of one packing grown on from a branch of its growth to ``phi``
    (workflow.scan: a phi between the grid's branches), beside the growth's folder."""
    return Path(growth).parent / "regrowth" / f"phi-{phi}"


def restart_file(growth, phi) -> Path:
    """The restart a shared growth wrote as it passed ``phi`` (phi as written in its grid)."""
    return Path(growth) / RESTART_NAME.format(phi=phi)


def report_dir(campaign, rho, point=None) -> Path:
    """Folder of the per-size-ratio report of one sweep point."""
    return _base(campaign, point, rho) / "report"


def paper_dir(campaign, point=None) -> Path:
    """Folder of the paper's tables and figures of one sweep point."""
    return Path(campaign).joinpath(*point_words(point or {}), "paper")


def parse(path) -> dict:
    """Typed parameters named by the words of a path below a campaign folder.

    Returns {name: value} for rho, phi, seed and every swept parameter found, plus
    ``group`` (the grid word) and ``kind`` (run, growth, scan, report or paper).
    The inverse of the folder functions: parse(run_dir(c, 1.4, 0.85, 1, {"N": 512}))
    == {"N": 512, "rho": 1.4, "phi": 0.85, "seed": 1, "kind": "run"}.
    """
    parts = Path(path).parts
    out: dict = {}
    if parts and parts[-1] in ("run.json", "result.json", "scan.json"):
        out["kind"] = "scan" if parts[-1] == "scan.json" else "run"
        parts = parts[:-1]
    names = {n.lower(): n for n in PARAMS}
    for word in parts:
        if word in ("growth", "report", "paper"):
            out["kind"] = word
            continue
        name, sep, value = word.partition("-")
        if not sep:
            continue
        if name in GROUP_WORDS.values():
            out["group"] = word
        elif name.lower() in names and name == names[name.lower()] and value:
            try:
                out[name] = parse_value(PARAMS[name], value)
            except ValueError:
                continue
    out.setdefault("kind", "run")
    return out


def scan_runs(scan) -> list[Path]:
    """Run folders (finished or not) of one scan's growth, from its grid word's folder."""
    seed_dir = Path(scan).parent
    seed = seed_dir.name
    found = {p for p in seed_dir.parent.glob(f"phi-*/{seed}") if p.is_dir()}
    found |= {p.with_name(seed) for p in seed_dir.parent.glob(f"phi-*/{seed}.tmp")}
    return sorted(found)


def _versioned(path, schema: int, what: str) -> dict:
    data = json.loads(Path(path).read_text())
    version = data.get("schema_version", 1)
    if version > schema:
        raise ResultError(f"{path}: {what} schema {version} is newer than this code's ({schema}): update the checkout")
    return data


def write_run(folder, record: dict) -> dict:
    """Write a run's record as FOLDER/run.json (the last file of a finished run), with its
    schema version; return it as written."""
    record = {"schema_version": RUN_SCHEMA} | record
    write_atomic(Path(folder) / "run.json", json.dumps(record, indent=1, sort_keys=True) + "\n")
    return record


def read_run(folder) -> dict:
    """A run's record (FOLDER/run.json, or the path itself): its parameters, how LAMMPS ended
    (``status``) or why it failed (``failed``, ``reason``), its cost and provenance."""
    path = Path(folder)
    path = path / "run.json" if path.is_dir() else path
    data = _versioned(path, RUN_SCHEMA, "run record")
    for key in ("params",) + (("reason",) if data.get("failed") else ("status",)):
        if key not in data:
            raise ResultError(f"{path}: run record lacks {key!r}")
    return data


def write_scan(path, record: dict) -> dict:
    """Write a scan's record (scan.json) with its schema version; return it as written."""
    record = {"schema_version": SCAN_SCHEMA} | record
    write_atomic(path, json.dumps(record, indent=1) + "\n")
    return record


def read_scan(path) -> dict:
    """A scan's record (scan.json, written by workflow.scan): the bracket of its packing's
    jamming point and its runs (each with its verdict and result file)."""
    data = _versioned(path, SCAN_SCHEMA, "scan record")
    for key in ("bracket", "runs"):
        if key not in data:
            raise ResultError(f"{path}: scan record lacks {key!r}")
    return data


def find(campaign, what: str) -> list[Path]:
    """Every ``run`` (run.json), ``result`` (result.json), ``growth`` (growth/run.json),
    ``scan`` (scan.json), scan ``probe`` (probe-*/seed-*/run.json) or ``regrowth``
    (regrowth/phi-*/run.json) below a campaign folder, at any sweep depth."""
    pattern = {
        "run": "phi-*/seed-*/run.json",
        "result": "phi-*/seed-*/result.json",
        "growth": "seed-*/growth/run.json",
        "scan": "seed-*/scan.json",
        "probe": "probe-*/seed-*/run.json",
        "regrowth": "seed-*/regrowth/phi-*/run.json",
    }[what]
    return sorted(p for p in Path(campaign).rglob(pattern.rsplit("/", 1)[1]) if p.match(pattern))


def campaign_cost(campaign) -> dict:
    """What the finished runs of a campaign folder cost, from their run records (run.json):
    atom-steps of growth, of the regrowths of scans (the steps they took from their branch)
    and of relaxation (a BRANCH = no run has both; scan probes included), of the quenches that decided cut
    relaxations (minimised.json: FIRE iterations x N), LAMMPS' core-seconds (wall time x
    ranks) and the number of growths, regrowths, relaxations and probes.  Failed runs are
    counted apart (``failed``): their cost is not on record."""
    cost = {
        "atom_steps_growth": 0,
        "atom_steps_regrowth": 0,
        "atom_steps_relaxation": 0,
        "atom_steps_quench": 0,
        "core_seconds": 0.0,
        "growths": 0,
        "regrowths": 0,
        "relaxations": 0,
        "probes": 0,
        "failed": 0,
    }
    kinds = (
        [(p, "growth") for p in find(campaign, "growth")]
        + [(p, "regrowth") for p in find(campaign, "regrowth")]
        + [(p, "run") for p in find(campaign, "run")]
        + [(p, "probe") for p in find(campaign, "probe")]
    )
    for path, kind in kinds:
        rec = read_run(path)
        if rec.get("failed"):
            cost["failed"] += 1
            continue
        n, status = int(rec["params"]["N"]), rec["status"]
        if kind == "regrowth":
            cost["atom_steps_regrowth"] += n * int(rec.get("regrowth_steps", 0))
            cost["regrowths"] += 1
        else:
            cost["atom_steps_growth"] += n * int(status["n_grow"])
            cost["growths"] += int(status["n_grow"]) > 0
        cost["atom_steps_relaxation"] += n * int(status["steps_relax"])
        cost["core_seconds"] += float(rec["wall_seconds"]) * int(rec.get("ranks", 1))
        cost["relaxations"] += kind == "run" and int(status["steps_relax"]) > 0
        cost["probes"] += kind == "probe"
        for name in ("minimised.json", "decompressed.json"):  # the quenches, where recorded
            quench = Path(path).parent / name
            if quench.exists():
                cost["atom_steps_quench"] += int(json.loads(quench.read_text()).get("atom_steps", 0))
    return cost


# ---- the result record ---------------------------------------------------------------------


@dataclass(frozen=True)
class Result:
    """One analysed run (result.json), typed.

    params: the run's full parameter set; failed: the run did not finish (reason says why);
    static: the statistics after relaxation, rattlers excluded (``analysis.run.contacts``);
    relaxation: time [t_u], K, U, chi(t) at the checkpoints; g_plus: the resolved first peak
    of g(xi) where recorded (else the fixed bin's), g_plus_fixed_bin: the fixed bin's;
    data: the whole record as read (upgraded to the current schema).
    """

    path: str
    params: dict
    failed: bool
    stop_reason: str
    reason: str = ""
    static: dict = field(default_factory=dict)
    relaxation: dict = field(default_factory=dict)
    g_plus: float = math.nan
    g_plus_fixed_bin: float = math.nan
    data: dict = field(default_factory=dict)

    @property
    def rho(self) -> float:
        return self.params["rho"]

    @property
    def phi(self) -> float:
        return self.params["phi"]

    @property
    def seed(self) -> int:
        return self.params["seed"]

    @property
    def N(self) -> int:  # noqa: N802 (the paper's name)
        return self.params["N"]


def write_result(run_dir_, record: dict) -> dict:
    """Write ``record`` (a run's analysis, or its failure) as RUN_DIR/result.json.

    Adds the schema version and the identity fields (rho, phi, N, seed from ``params``);
    written whole or not at all (analysis.core.files.write_atomic).  Returns the record as written.
    """
    for key in ("params", "stop_reason", "provenance"):
        if key not in record:
            raise ResultError(f"result record for {run_dir_} lacks {key!r}")
    params = record["params"]
    record = (
        {"schema_version": RESULT_SCHEMA, "failed": False}
        | record
        | {k: params[k] for k in ("rho", "phi", "N", "seed")}
    )
    write_atomic(Path(run_dir_) / "result.json", json.dumps(record, indent=1, sort_keys=True, default=float) + "\n")
    return record


def _upgrade(data: dict, path) -> dict:
    """Bring an older record to the current schema (version 1: no version field)."""
    version = data.get("schema_version", 1)
    if version > RESULT_SCHEMA:
        raise ResultError(
            f"{path}: result schema {version} is newer than this code's ({RESULT_SCHEMA}): update the checkout"
        )
    if version == 1:
        data = dict(data)
        data.setdefault("failed", False)
    if version <= 2:
        # version 3 records the evidence of the verdict (U plateau, network); an older record
        # has none, so that a run of it cut at TMAX is undecided until re-analysed
        data = dict(data)
        data.setdefault("evidence", None)
    data["schema_version"] = RESULT_SCHEMA
    return data


def read_result(path) -> Result:
    """The result record at ``path`` (a result.json), typed and upgraded."""
    path = Path(path)
    try:
        data = _upgrade(json.loads(path.read_text()), path)
        if data["failed"]:
            return Result(str(path), data["params"], True, "failed", data.get("reason", ""), data=data)
        return Result(
            str(path),
            data["params"],
            False,
            data["stop_reason"],
            static=data["static"],
            relaxation=data["relaxation"],
            g_plus=data.get("g_plus_resolved", data["g_plus"]),
            g_plus_fixed_bin=data["g_plus"],
            data=data,
        )
    except KeyError as exc:
        raise ResultError(f"{path}: result record lacks {exc}") from None
