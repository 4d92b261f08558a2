"""The campaign planner and the run owner: every variable used or refused, one folder scheme."""

import os
import re
import subprocess
from pathlib import Path

import pytest

from analysis.core import record as space
from analysis.core.params import ParameterError
from workflow.plan import plan, read_preset

ROOT = Path(__file__).resolve().parents[1]
PRESETS = ("smoke", "quick", "survey", "paper")
SCAN_PRESETS = {p for p in PRESETS if read_preset(ROOT / f"inputs/presets/{p}.mk").get("BRANCH") == "scan"}


def _plan(preset, given, goals=("rho-1.4",), build="build"):
    return plan(preset, build, list(goals), dict(given))


# ---- each list variable, under each preset: used as given, or refused with the reason --------
LISTS = {
    "PHIS": "0.86 0.87",
    "PHIS_1.4": "0.861 0.871",
    "PHI": "0.865",
    "SEED": "7",
    "SEEDS": "5 6",
    "SEEDS_1.4": "8 9",
    "SCAN_1.4": "0.84 0.845",
}


@pytest.mark.parametrize("preset", PRESETS)
@pytest.mark.parametrize("name", LISTS)
def test_a_list_given_is_used_or_refused(preset, name):
    value = LISTS[name]
    scan = preset in SCAN_PRESETS
    if (name.startswith("PHI") and scan) or (name.startswith("SCAN") and not scan):
        with pytest.raises(ParameterError) as err:
            _plan(preset, {name: value})
        message = str(err.value)
        assert message.startswith(f"{name} is not used with BRANCH=")
        assert ("BRANCH=no" in message) if scan else ("BRANCH=scan" in message)
        return
    campaign = _plan(preset, {name: value})
    if name.startswith("PHI"):
        assert campaign.phis["1.4"] == value.split()
    elif name.startswith("SEED"):
        assert campaign.seeds["1.4"] == value.split()
    else:  # the scan grid starts at the window's lower end, ends at its upper end + far points
        grid = campaign.phis["1.4"]
        assert grid[0] == "0.84" and "0.845" in grid and grid.index("0.845") == 20


def test_command_line_list_wins_over_the_presets_own_list():
    survey = _plan("survey", {}, goals=("rho-2.0",))
    assert survey.phis["2.0"][0] == "0.844"  # PHIS_2.0 of the preset
    assert _plan("survey", {"PHIS": "0.85"}, goals=("rho-2.0",)).phis["2.0"] == ["0.85"]
    assert _plan("quick", {"SEEDS": "4"}).seeds["1.4"] == ["4"]  # over SEEDS_1.4 = 1 2 3


@pytest.mark.parametrize(
    "given,expect",
    [
        ({"BRANCH": "no", "PHIS": "-0.1"}, "PHI (phi) = -0.1 is outside the allowed range (0, 1)"),
        ({"BRANCH": "no", "PHIS": "1.2"}, "PHI (phi) = 1.2 is outside the allowed range (0, 1)"),
        ({"SEEDS": "-1"}, "SEED (seed) = -1 is outside the allowed range"),
        ({"SEEDS": "1 1"}, "seeds of rho = 1.4 repeat a value"),
        ({"GBIN": "0"}, "GBIN = 0 is outside the allowed range (0, 0.1]"),
        ({"JOBS": "0"}, "JOBS = 0 is outside the allowed range [1, inf)"),
        ({"NP": "abc"}, "NP = 'abc' is not a number"),
        ({"NP": "1.5"}, "NP = '1.5' must be an integer"),
        ({"VERBOSE": "maybe"}, "VERBOSE = 'maybe': allowed values are no, yes"),
        ({"KEEP_GOING": "1"}, "KEEP_GOING = '1': allowed values are yes, no"),
        ({"BRANCH": "sometimes"}, "BRANCH = 'sometimes': allowed values are no, yes, scan"),
        ({"PHIZ": "0.8"}, "unknown variable PHIZ"),
        ({"RESTART_IN": "x.bin"}, "RESTART_IN is set by the workflow for each run"),
        ({"RHO": "2.0"}, "RHO is not used by make rho-1.4"),
        ({"RHOS": "1.4 2.0"}, "RHOS is not used by make rho-1.4"),
        ({"PHI": "0.85", "PHIS": "0.86", "BRANCH": "no"}, "PHI and PHIS are both given"),
        ({"SEED": "1", "SEEDS": "2"}, "SEED and SEEDS are both given"),
        ({"RELAX_T": "10"}, "RELAX_T is not used by make rho-1.4"),
        ({"SCAN_1.4": "0.85 0.84"}, "SCAN_1.4 = '0.85 0.84': BRANCH=scan needs the scan window"),
        ({"SEEDS": ""}, "SEEDS is given empty"),
        ({"BRANCH": "no", "PHIS": " "}, "PHIS is given empty"),
        ({"SCAN_2.0": "0.84 0.86"}, "SCAN_2.0 is not used by make rho-1.4: it sets size ratio 2.0"),
        ({"SEEDS_1.40": "4"}, "SEEDS_1.40 is not used by make rho-1.4: it sets size ratio 1.40, which is not one of"),
        (
            {"SEED": "7", "SEEDS_1.4": "1 2"},
            "SEED is not used by make rho-1.4: every planned size ratio (1.4) has its own",
        ),
        ({"BRANCH": "no", "PHIS": "0.86", "PHIS_1.4": "0.85"}, "PHIS is not used by make rho-1.4"),
        ({"SEEDS": "1 1.0"}, "seeds of rho = 1.4 repeat a value: 1 1"),
        ({"SCAN_STEP": "0.05"}, "a bisection needs at least 3"),
        ({"SCAN_STEP": "0.012"}, "hi - lo must be a multiple of SCAN_STEP"),
        ({"SCAN_STEP": "1e-6"}, "finer than its 5-digit names"),
        ({"SCAN_OFFSETS": "1 1 0"}, "SCAN_OFFSETS = '1 1 0' repeats a value"),
        ({"BUILD": "a b"}, "BUILD = 'a b': no spaces or quotes"),
        ({"PRESET": "../presets/quick"}, "PRESET = '../presets/quick': a name, not a path"),
    ],
)
def test_bad_or_unused_values_are_refused(given, expect):
    with pytest.raises(ParameterError) as err:
        _plan("quick", given)
    assert expect in str(err.value)


def test_tool_goals_take_no_campaign_variable():
    with pytest.raises(ParameterError, match="N is not used by make test"):
        _plan("quick", {"N": "512"}, goals=("test",))
    assert _plan("quick", {"JOBS": "1"}, goals=("test",))


def test_preset_keys_are_checked(tmp_path):
    bad = tmp_path / "bad.mk"
    bad.write_text("N ?= 64\nGROWTH ?= 1\nGR ?= fast\nPHIS ?= 0.8 x\nBRANCH ?= maybe\nSCAN_1.4 ?= 0.83 high\n")
    with pytest.raises(ParameterError) as err:
        read_preset(bad)
    text = str(err.value)
    assert "unknown key GROWTH" in text and "GR (gr) = 'fast' is not a number" in text
    assert "PHIS = '0.8 x' is not a number" in text
    assert "BRANCH = 'maybe': allowed values are no, yes, scan" in text
    assert "SCAN_1.4 = '0.83 high' is not a number" in text


# ---- sweeps ----------------------------------------------------------------------------------
def test_sweep_points_are_the_product_and_name_the_folders():
    c = _plan("smoke", {"SWEEP": "N=32,64 GR=1e-1,5e-2"}, goals=("campaign",))
    assert c.points() == [
        {"N": "32", "gr": "0.1"},
        {"N": "32", "gr": "0.05"},
        {"N": "64", "gr": "0.1"},
        {"N": "64", "gr": "0.05"},
    ]
    assert "N" not in c.sim and "gr" not in c.sim
    # the same sweep written differently is the same campaign; other swept names are not
    same = _plan("smoke", {"SWEEP": "N=32.0,64 GR=0.1,0.05"}, goals=("campaign",))
    other = _plan("smoke", {"SWEEP": "N=32,64"}, goals=("campaign",))
    assert same.folder == c.folder != other.folder
    assert other.folder != _plan("smoke", {}, goals=("campaign",)).folder


@pytest.mark.parametrize(
    "sweep,expect",
    [
        ("RHO=1.2,1.4", "give RHOS instead"),
        ("SEED=1,2", "give SEEDS instead"),
        ("N=32,32", "repeated value"),
        ("N=31,32", "N = 31 must be even"),
        ("PLUGIN=a,b", "not a simulation parameter"),
        ("N", "expected NAME=v1,v2"),
    ],
)
def test_bad_sweeps_are_refused(sweep, expect):
    with pytest.raises(ParameterError) as err:
        _plan("smoke", {"SWEEP": sweep}, goals=("sweep",))
    assert expect in str(err.value)


def test_a_parameter_given_alone_and_swept_is_refused():
    with pytest.raises(ParameterError, match="N is given both alone and in SWEEP"):
        _plan("smoke", {"SWEEP": "N=32,64", "N": "32"}, goals=("sweep",))
    with pytest.raises(ParameterError, match="make sweep needs SWEEP"):
        _plan("smoke", {}, goals=("sweep",))


# ---- the folder scheme: one owner, parsed back --------------------------------------------
@pytest.mark.parametrize("mode", ["no", "yes", "scan"])
def test_folders_parse_back_to_their_parameters(mode, tmp_path):
    point = {"N": "64", "gr": "0.05"}
    group = space.group_word(mode, ["0.84", "0.85"])
    run = space.run_dir(tmp_path, "1.4", "0.84175", "3", point, group)
    assert space.parse(run / "result.json") == {
        "N": 64,
        "gr": 0.05,
        "rho": 1.4,
        "phi": 0.84175,
        "seed": 3,
        "kind": "run",
    } | ({"group": group} if group else {})
    if group:
        growth = space.growth_dir(tmp_path, "1.4", "3", group, point)
        assert space.parse(growth) == {"N": 64, "gr": 0.05, "rho": 1.4, "seed": 3, "group": group, "kind": "growth"}
    assert space.parse(space.paper_dir(tmp_path, point))["kind"] == "paper"


def test_the_plan_names_the_folders_the_scheme_names(tmp_path):
    c = _plan("smoke", {"BRANCH": "yes", "SWEEP": "N=32,64", "SEEDS": "1 2"}, goals=("campaign",), build=str(tmp_path))
    mk = Path(__import__("workflow.plan", fromlist=["write_mk"]).write_mk(c)).read_text()
    group = c.group("1.4")
    assert group.startswith("branch-")
    for n in ("32", "64"):
        for seed in ("1", "2"):
            growth = space.growth_dir(c.folder, "1.4", seed, group, {"N": n})
            assert f"{growth}/run.json:" in mk
            for phi in c.phis["1.4"]:
                run = space.run_dir(c.folder, "1.4", phi, seed, {"N": n}, group)
                assert f"{run}/result.json" in mk and f"{run}/run.json:" in mk


def test_a_report_on_the_papers_disks_has_the_disagreements_and_a_3d_one_not(tmp_path):
    """The reproduction report of 2D bidisperse disks includes the table of disagreements
    with the paper (the plan lists its paper folder in PAPERS_AGAINST_PAPER, whose rules are
    the Makefile's); spheres are not the paper's system and get none."""
    write_mk = __import__("workflow.plan", fromlist=["write_mk"]).write_mk
    c = _plan("smoke", {}, goals=("report",), build=str(tmp_path))
    paper = space.paper_dir(c.folder, {})
    mk = Path(write_mk(c)).read_text()
    assert f"PAPERS_AGAINST_PAPER := {paper}" in mk
    c3 = _plan("beyond3d", {}, goals=("report",), build=str(tmp_path))
    assert "PAPERS_AGAINST_PAPER := \n" in Path(write_mk(c3)).read_text()
    made = subprocess.run(
        ["make", "-n", "report", "PRESET=smoke", f"BUILD={tmp_path}", "JOBS=1"],
        cwd=ROOT,
        capture_output=True,
        text=True,
    ).stdout.replace("\\\n", " ")
    line = next(l for l in made.splitlines() if "analysis.reports.paper" in l)
    assert f"--disagreements {paper}/disagreements.md" in line
    assert f"analysis.reports.disagreements --tables {paper}" in made


def test_the_plan_writes_no_recipe(tmp_path):
    """Every recipe is the Makefile's: the plan writes lists, prerequisites and per-product
    arguments only (no line of it starts with a tab)."""
    write_mk = __import__("workflow.plan", fromlist=["write_mk"]).write_mk
    for preset, given in (("smoke", {"BRANCH": "yes", "SWEEP": "N=32,64"}), ("quick", {}), ("smoke", {"BRANCH": "no"})):
        mk = Path(write_mk(_plan(preset, given, goals=("report",), build=str(tmp_path)))).read_text()
        assert not [l for l in mk.splitlines() if l.startswith("\t")], preset


def test_result_record_written_and_read_by_one_owner(tmp_path):
    params = {"rho": 1.4, "phi": 0.85, "N": 64, "seed": 2}
    record = space.write_result(
        tmp_path,
        {"params": params, "failed": True, "stop_reason": "failed", "reason": "insertion failed", "provenance": {}},
    )
    assert record["schema_version"] == space.RESULT_SCHEMA
    read = space.read_result(tmp_path / "result.json")
    assert read.failed and read.reason == "insertion failed" and read.N == 64
    (tmp_path / "result.json").write_text('{"schema_version": 99}')
    with pytest.raises(space.ResultError, match="newer than this code"):
        space.read_result(tmp_path / "result.json")


def test_refusal_through_make_comes_before_any_recipe_and_writes_nothing(tmp_path):
    # refused while Make reads the plan: no recipe (venv, plugin, run) has started, so make
    # printed no command, and nothing but the plan folder is in BUILD
    env = {k: v for k, v in os.environ.items() if not k.startswith("MAKE")}
    proc = subprocess.run(
        ["make", "--no-print-directory", f"BUILD={tmp_path}", "rho-1.4", "PHIS=1.2"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        env=env,
        timeout=60,
    )
    assert proc.returncode != 0 and "PHIS is not used with BRANCH=scan" in proc.stderr
    assert proc.stdout == ""
    assert not [p for p in tmp_path.iterdir() if p.name != ".plan"]


@pytest.mark.parametrize(
    "goals,given,expect",
    [
        (("estimate",), {"NP": "4"}, "NP is not used by make estimate"),
        (("test",), {"PRESET": "paper"}, "PRESET is not used by make test"),
        (("rhos",), {"RHOS": "1.4 1.4"}, "RHOS = '1.4 1.4' repeats a size ratio"),
        (("rhos",), {"RHOS": ""}, "RHOS is given empty"),
        (("rho-1.4",), {"RESULTS": "x"}, "RESULTS is not used by make rho-1.4"),
        # a cluster task's round belongs to one scan's file target, never to a report
        (("report",), {"SCAN_ROUND": "1"}, "SCAN_ROUND is not used by make report"),
        (("rho-1.4",), {"SCAN_WAYS": "0"}, "SCAN_WAYS = 0 is outside the allowed range [1, 64]"),
        (("estimate",), {"CORES": "0"}, "CORES = 0 is outside the allowed range"),
    ],
)
def test_variables_of_other_goals_are_refused(goals, given, expect):
    with pytest.raises(ParameterError) as err:
        _plan("quick", given, goals=goals)
    assert expect in str(err.value)


def test_goals_together_plan_the_union_of_their_size_ratios():
    assert _plan("quick", {"RHOS": "1.4 2.0"}, goals=("rho-1.6", "rhos")).rhos == ["1.6", "1.4", "2.0"]
    assert _plan("quick", {"RHO": "1.8"}, goals=("all", "rho-2.0")).rhos == ["2.0", "1.8"]
    assert _plan("quick", {}, goals=("rho-1.4", "rho-1.4")).rhos == ["1.4"]


def test_folder_words_are_canonical_and_branches_ascend(tmp_path):
    from workflow.plan import write_mk

    c = _plan("smoke", {"BRANCH": "yes", "PHIS": ".86 0.850", "SEEDS": "01 +2"}, build=str(tmp_path))
    assert c.phis["1.4"] == ["0.86", "0.85"] and c.seeds["1.4"] == ["1", "2"]
    mk = write_mk(c).read_text()
    assert "'branch_phis=0.85 0.86'" in mk and "phi=0.86 " in mk


def test_the_key_holds_the_swept_names_not_their_values():
    one = _plan("smoke", {"SWEEP": "N=32,64"}, goals=("sweep",))
    more = _plan("smoke", {"SWEEP": "N=64,32,128"}, goals=("sweep",))
    assert one.folder == more.folder  # extending or reordering a sweep keeps its points' runs


def test_cluster_jobs_get_only_the_variables_they_use(tmp_path):
    from workflow.plan import write_mk

    c = _plan(
        "paper",
        {"RELAX_T": "500", "CORES_PER_NODE": "64", "RHOS": "1.4", "N": "8192"},
        goals=("slurm",),
        build=str(tmp_path),
    )
    line = next(l for l in write_mk(c).read_text().splitlines() if l.startswith("MAKE_ARGS"))
    assert "N=8192" in line and "RHOS=1.4" in line and "RELAX_T" not in line and "CORES" not in line


def test_make_report_copies_only_the_presets_own_campaign():
    assert _plan("quick", {"NP": "2"}, goals=("report",)).own_or_asked()
    assert not _plan("quick", {"RHOS": "1.4"}, goals=("report",)).own_or_asked()
    assert _plan("quick", {"RHOS": "1.4", "RESULTS": "elsewhere"}, goals=("report",)).own_or_asked()


def test_sweep_parts_vary_one_thing_each_around_the_base():
    c = _plan("smoke", {"SWEEP": "N=32,64 RHOS=1.4,2.0; GR=0.1,0.05 RHOS=1.2"}, goals=("sweep",))
    assert c.points() == [{"N": "32", "gr": "0.1"}, {"N": "64", "gr": "0.1"}, {"N": "32", "gr": "0.05"}]
    assert [c.point_rhos(p) for p in c.points()] == [["1.2", "1.4", "2.0"], ["1.4", "2.0"], ["1.2"]]
    with pytest.raises(ParameterError, match="no sweep point of this campaign runs size ratio 1.6"):
        _plan("smoke", {"SWEEP": "N=32,64 RHOS=1.4"}, goals=("rho-1.6",))
    with pytest.raises(ParameterError, match="RHOS=1.3 must list distinct size ratios"):
        _plan("smoke", {"SWEEP": "N=32,64 RHOS=1.3"}, goals=("sweep",))


def test_the_scaling_presets_plan():
    for preset, points in (("scaling", 10), ("scaling-quick", 6)):
        c = _plan(preset, {}, goals=("report",))
        assert len(c.points()) == points and c.mode == "scan"
        assert {p["N"] for p in c.points()} >= {"256", "1024"}


def test_a_preset_may_start_from_another(tmp_path):
    (tmp_path / "a.mk").write_text("N ?= 64\nGR ?= 0.05\n")
    (tmp_path / "b.mk").write_text("BASE ?= a\nGR ?= 0.02\n")
    assert read_preset(tmp_path / "b.mk") == {"N": "64", "GR": "0.02"}
    (tmp_path / "c.mk").write_text("BASE ?= c\n")
    with pytest.raises(ParameterError, match="includes itself"):
        read_preset(tmp_path / "c.mk")
    quick = read_preset(ROOT / "inputs/presets/scaling-quick.mk")
    assert quick["SCAN_1.4"] == read_preset(ROOT / "inputs/presets/scaling.mk")["SCAN_1.4"]


def test_a_quote_in_a_value_is_named_not_a_shell_error(tmp_path):
    env = {k: v for k, v in os.environ.items() if not k.startswith("MAKE")}
    proc = subprocess.run(
        ["make", "--no-print-directory", f"BUILD={tmp_path}", "rho-1.4", "BRANCH=no", "PHIS=0.8'5"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        env=env,
        timeout=60,
    )
    assert proc.returncode != 0 and 'PHIS = "0.8\'5" is not a number' in proc.stderr


def test_make_analyse_takes_its_dump_and_the_contact_law_and_nothing_of_a_campaign():
    _plan("quick", {"DUMP": "some.dump", "FRAME": "-1", "KN": "1000", "ETAN": "5", "DIM": "3"}, goals=("analyse",))
    with pytest.raises(ParameterError, match="N is not used by make analyse"):
        _plan("quick", {"DUMP": "some.dump", "N": "64"}, goals=("analyse",))
    with pytest.raises(ParameterError, match="DUMP is not used by make report"):
        _plan("quick", {"DUMP": "some.dump"}, goals=("report",))


def test_plain_make_runs_the_first_seeds_of_the_campaign_that_make_report_completes(tmp_path):
    """FIRST_SEEDS (the quick preset: 2): plain make plans the first seeds of RHO only, in the
    same campaign folder and the same run folders as make report, which plans them all; other
    goals refuse FIRST_SEEDS, and 0 plans every seed."""
    write_mk = __import__("workflow.plan", fromlist=["write_mk"]).write_mk
    first = _plan("quick", {}, goals=("all",), build=str(tmp_path))
    full = _plan("quick", {}, goals=("report",), build=str(tmp_path))
    assert first.seeds["1.4"] == ["1", "2"] and full.seeds["1.4"] == ["1", "2", "3"]
    assert first.folder == full.folder and first.group("1.4") == full.group("1.4")
    first_mk, full_mk = Path(write_mk(first)).read_text(), Path(write_mk(full)).read_text()
    scans = [space.scan_file(first.folder, "1.4", s, first.group("1.4")) for s in ("1", "2", "3")]
    assert all(f"{s}:" in full_mk for s in scans)
    assert all(f"{s}:" in first_mk for s in scans[:2]) and f"{scans[2]}:" not in first_mk
    assert "first 2 seed(s)" in first_mk and "FIRST_REPORT_NOTE := \n" in full_mk
    assert _plan("quick", {"FIRST_SEEDS": "0"}, goals=("all",), build=str(tmp_path)).seeds["1.4"] == ["1", "2", "3"]
    with pytest.raises(ParameterError, match="FIRST_SEEDS is not used by make rho-1.4"):
        _plan("quick", {"FIRST_SEEDS": "1"}, goals=("rho-1.4",), build=str(tmp_path))


#: Arguments that a documented target needs to plan anything (the others plan with none).
_TARGET_ARGS = {
    "rho-R": ["rho-1.4"],
    "table1, table2, figures": ["table1", "table2", "figures"],
    "sweep": ["sweep", "SWEEP=N=32,64", "PRESET=smoke"],
    "report-so-far": ["report-so-far", "SWEEP=N=32,64", "PRESET=smoke"],
    "analyse": ["analyse", "DUMP=some.lammpstrj"],
}
#: Targets that run no project Python (the system's python3 only, or nothing).
_NO_ENVIRONMENT = {"help", "status", "print-campaign", "clean-campaign"}


def _documented_targets():
    text = (ROOT / "Makefile").read_text()
    names = re.findall(r"^## ([a-zA-Z0-9, -]+?)(?: \(plain make\))?:", text, re.M)
    return [n for n in names if n not in _NO_ENVIRONMENT]


@pytest.mark.slow
@pytest.mark.parametrize("target", _documented_targets())
def test_every_documented_target_makes_the_environment_first_on_a_fresh_clone(target, tmp_path):
    """On a fresh clone (no environment, no build folder), every documented target that runs
    the project's Python creates the environment before it, and every one that runs LAMMPS
    compiles the plugin before it (make -n: the commands in order)."""
    venv, build = tmp_path / "venv", tmp_path / "build"
    args = _TARGET_ARGS.get(target, [] if target == "all" else [target])
    out = subprocess.run(
        ["make", "-n", *args, f"VENV={venv}", f"BUILD={build}", "JOBS=1"], cwd=ROOT, capture_output=True, text=True
    )
    assert out.returncode == 0, out.stderr
    lines = out.stdout.splitlines()
    python = [k for k, l in enumerate(lines) if f"{venv}/bin/python -m" in l]
    assert python, f"make -n {' '.join(args)} runs no project Python"
    install = [k for k, l in enumerate(lines) if f"{venv}/bin/python -m pip install" in l]
    assert install and install[0] == python[0], lines[: python[0] + 1]
    assert any(f"python3 -m venv {venv}" in l for l in lines[: install[0]])
    lammps = [k for k, l in enumerate(lines) if "-m workflow.run " in l or "-m workflow.scan " in l]
    plugin = [k for k, l in enumerate(lines) if "-m workflow.plugin build" in l]
    assert not lammps or (plugin and plugin[0] < lammps[0])
