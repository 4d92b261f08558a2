"""The code a product is made by, as Make asks for it (workflow.deps): read from the import
statements, checked against what Python really loads."""

import subprocess
import sys
from pathlib import Path

import pytest

from workflow.deps import source_files

ROOT = Path(__file__).resolve().parents[1]
#: The entry modules of the Make rules (analysis of a run, per-rho report, paper report, sweep
#: report, disagreements).
ENTRIES = [
    "analysis.run.run_analysis",
    "analysis.reports.size_ratio",
    "analysis.campaign.reproduction",
    "analysis.reports.table1",
    "analysis.reports.table2",
    "analysis.reports.figures",
    "analysis.reports.paper",
    "analysis.reports.sweep",
    "analysis.reports.disagreements",
]


def _write(root, files):
    for name, text in files.items():
        path = root / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)


def test_relative_lazy_and_cyclic_imports_are_followed(tmp_path):
    _write(
        tmp_path,
        {
            "analysis/__init__.py": "",
            "analysis/a.py": "import numpy\nfrom .b import thing\nfrom . import c\n",
            "analysis/b.py": "from analysis import a  # a cycle\nthing = 1\n",
            "analysis/c.py": "def f():\n    from workflow.w import g  # runs when f does\n",
            "analysis/unused.py": "",
            "workflow/__init__.py": "",
            "workflow/w.py": "import os\nfrom .. import analysis\n",
        },
    )
    got = [str(p) for p in source_files(["analysis.a"], root=tmp_path)]
    assert got == [
        "analysis/__init__.py",
        "analysis/a.py",
        "analysis/b.py",
        "analysis/c.py",
        "workflow/__init__.py",
        "workflow/w.py",
    ]


@pytest.mark.parametrize("entry", ENTRIES)
def test_every_module_python_loads_is_named(entry):
    # an independent account: the project modules a fresh interpreter holds after importing
    # the entry module (lazy imports inside functions may add more to the static list)
    code = (
        f"import sys, {entry}; print(' '.join(sorted(m for m in sys.modules "
        "if m.split('.')[0] in ('analysis', 'workflow'))))"
    )
    loaded = subprocess.run(
        [sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, check=True
    ).stdout.split()
    named = {str(p) for p in source_files([entry])}
    for module in loaded:
        path = Path(*module.split("."))
        path = path / "__init__.py" if (ROOT / path).is_dir() else path.with_suffix(".py")
        assert str(path) in named, (entry, module)


def test_make_asks_the_imports_for_the_analysis_of_a_run():
    # the analysis of a run depends on analysis/core/params.py (read by run_analysis through
    # analysis.core.sizes): the list Make uses must name it
    dump = subprocess.run(["make", "-pn", "help"], cwd=ROOT, capture_output=True, text=True).stdout
    line = next(l for l in dump.splitlines() if l.startswith("RUN_ANALYSIS_SRC :="))
    files = line.split(":=", 1)[1].split()
    assert files == [str(p) for p in source_files(["analysis.run.run_analysis"])]
    assert "analysis/core/params.py" in files


@pytest.mark.slow
def test_an_indirect_edit_remakes_a_result_and_an_unrelated_one_nothing(tmp_path):
    """Through Make on a copy of the project: a run whose result.json is newer than every
    file is up to date; editing a function of analysis/core/params.py (which the analysis of a
    run imports only through analysis.core.sizes and analysis.core.record) makes Make analyse it again;
    editing a report module it does not import makes nothing."""
    import os
    import shutil
    import time

    copy = tmp_path / "project"
    shutil.copytree(
        ROOT, copy, ignore=shutil.ignore_patterns(".git", ".venv", "build", "results", "__pycache__", "*.egg-info")
    )
    build = tmp_path / "build"
    make = [
        "make",
        "--no-print-directory",
        "-C",
        str(copy),
        "PRESET=smoke",
        "BRANCH=no",
        f"BUILD={build}",
        f"VENV={ROOT / '.venv'}",
        "JOBS=1",
    ]
    campaign = subprocess.run(make + ["print-campaign"], capture_output=True, text=True, check=True).stdout.split()[-1]
    run = Path(campaign) / "rho-1.4" / "phi-0.86" / "seed-1"
    run.mkdir(parents=True)
    (run / "run.json").write_text("{}")
    target = str(run / "result.json")
    subprocess.run(make + [f"{campaign}/analysis.txt"], check=True, capture_output=True)

    def up_to_date():
        stamp = time.time() + 5  # newer than every source file
        (run / "result.json").write_text("{}")
        os.utime(run / "result.json", (stamp, stamp))

    def make_result():
        return subprocess.run(make + [target], capture_output=True, text=True)

    def edit(module, marker):
        path = copy / module
        text = path.read_text()
        assert marker in text
        path.write_text(text.replace(marker, marker + "\n    _edited = True  # a test's edit", 1))
        stamp = time.time() + 10
        os.utime(path, (stamp, stamp))

    up_to_date()
    quiet = make_result()
    assert quiet.returncode == 0 and "run_analysis" not in quiet.stdout + quiet.stderr
    edit("analysis/reports/table1.py", "def build(fits: dict) -> tuple[list[dict], str]:")  # not imported by it
    unrelated = make_result()
    assert unrelated.returncode == 0 and "run_analysis" not in unrelated.stdout
    edit("analysis/core/params.py", "def validate(values: dict) -> dict:")  # through analysis.core.sizes
    remade = make_result()
    assert "analysis.run.run_analysis" in remade.stdout  # Make analyses the run again


def test_makes_lists_in_one_call_are_the_lists_of_one_call_each():
    from workflow.deps import make_words

    words = make_words(["RUN=analysis.run.run_analysis", "BOTH=analysis.reports.table1,workflow.scan"])
    got = {}
    for w in words:
        name, _, path = w.partition("=")
        got.setdefault(name, []).append(path)
    assert got["RUN"] == [str(p) for p in source_files(["analysis.run.run_analysis"])]
    assert got["BOTH"] == [str(p) for p in source_files(["analysis.reports.table1", "workflow.scan"])]
    with pytest.raises(ValueError, match="NAME=module"):
        make_words(["analysis.run.run_analysis"])
