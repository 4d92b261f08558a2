"""The drawing of the house: every module in one layer (workflow.deps.LAYERS), imports that
run downwards only, no cycle, and the modules Make runs before the environment exists on the
standard library alone."""

import ast
import sys

import pytest

from workflow.deps import BEFORE_ENVIRONMENT, LAYERS, ROOT, import_cycle, project_imports, source_files, upward_imports


def test_every_module_is_in_exactly_one_layer():
    """The layers are folders: every module of the project lies in one (the modules at the
    top of analysis/, its __init__ and __main__, are named), and every folder of analysis/
    is a layer."""
    from workflow.deps import layer_of, module_names

    for module in project_imports():
        layer_of(module)  # ValueError for a module in no layer
    listed = [m for _, names in LAYERS for m in names]
    assert len(listed) == len(set(listed))
    folders = sorted(f"analysis.{p.name}" for p in (ROOT / "analysis").iterdir() if (p / "__init__.py").is_file())
    assert folders == sorted(m for m in listed if m.count(".") == 1 and not m.endswith("__main__"))
    assert sorted(
        m for m in module_names() if m.count(".") == 1 and m.startswith("analysis.") and m not in folders
    ) == ["analysis.__main__"]


def test_analysis_never_imports_the_workflow():
    graph = project_imports()
    found = [
        f"{a} imports {b}"
        for a, bs in sorted(graph.items())
        if a.startswith("analysis")
        for b in sorted(bs)
        if b.split(".")[0] == "workflow"
    ]
    assert not found, found


def test_no_import_runs_back_up_and_none_goes_round():
    graph = project_imports()
    assert upward_imports(graph) == []
    assert import_cycle(graph) is None


def test_the_guard_sees_an_upward_import_and_a_cycle(tmp_path):
    """A made-up house: the analysis of a run importing a report (upwards), and the report
    importing it back inside a function (a cycle: lazy imports count)."""
    for folder in ("analysis", "analysis/run", "analysis/reports"):
        (tmp_path / folder).mkdir()
        (tmp_path / folder / "__init__.py").write_text("")
    (tmp_path / "analysis" / "run" / "contacts.py").write_text("from ..reports.size_ratio import x\n")
    (tmp_path / "analysis" / "reports" / "size_ratio.py").write_text(
        "def f():\n    from analysis.run import contacts\n"
    )
    graph = project_imports(tmp_path, packages=("analysis",))
    assert graph["analysis.run.contacts"] == {"analysis.reports.size_ratio"}
    assert graph["analysis.reports.size_ratio"] == {"analysis.run", "analysis.run.contacts"}
    assert upward_imports(graph) == [
        "analysis.run.contacts (analysis of a run) imports analysis.reports.size_ratio (reports)"
    ]
    assert import_cycle(graph) == [
        "analysis.reports.size_ratio",
        "analysis.run.contacts",
        "analysis.reports.size_ratio",
    ]
    (tmp_path / "analysis" / "reports" / "size_ratio.py").write_text("from ..run import contacts\n")
    (tmp_path / "analysis" / "run" / "contacts.py").write_text("import numpy\n")
    graph = project_imports(tmp_path, packages=("analysis",))
    assert upward_imports(graph) == [] and import_cycle(graph) is None


def _module_level_imports(tree):
    """The names imported by the statements Python runs on import (not inside functions, nor
    an optional import guarded by ``except ImportError``)."""
    todo, names = list(tree.body), []
    while todo:
        node = todo.pop()
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            continue
        if isinstance(node, ast.Try) and any(
            isinstance(h.type, ast.Name) and h.type.id in ("ImportError", "ModuleNotFoundError") for h in node.handlers
        ):
            continue
        if isinstance(node, ast.Import):
            names += [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom) and not node.level:
            names.append(node.module)
        else:
            todo += [n for n in ast.iter_child_nodes(node) if isinstance(n, ast.stmt)]
    return names


@pytest.mark.parametrize("entry", BEFORE_ENVIRONMENT)
def test_what_make_runs_before_the_environment_uses_the_standard_library(entry):
    foreign = [
        f"{path}: {name}"
        for path in source_files([entry])
        for name in _module_level_imports(ast.parse((ROOT / path).read_text()))
        if name.split(".")[0] not in ("analysis", "workflow", "__future__")
        and name.split(".")[0] not in sys.stdlib_module_names
    ]
    assert not foreign, foreign


def test_the_runner_starts_without_the_trajectory_analysis():
    """workflow.run starts once per run and applies the verdict's rules while LAMMPS runs
    (analysis.run.verdict, numpy only): it loads neither MDAnalysis, scipy nor matplotlib,
    whose imports cost about a second per run."""
    import json
    import subprocess

    code = "import json, sys, workflow.run; print(json.dumps(sorted({m.split('.')[0] for m in sys.modules})))"
    loaded = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, check=True)
    heavy = {"MDAnalysis", "scipy", "matplotlib"} & set(json.loads(loaded.stdout))
    assert not heavy, heavy


def test_nothing_of_the_product_imports_the_developer_tools():
    """The developer tools (tests.tools) sit above the product: an import of them from
    analysis/ or workflow/, even inside a function, is an arrow running back up."""
    from workflow.deps import TOOLS, imported_names

    from workflow.deps import module_names

    found = [
        f"{path.relative_to(ROOT)} imports {name}"
        for module, path in module_names().items()
        for name in imported_names(module, path)
        if name == TOOLS.split(".")[0] or name.startswith(TOOLS.split(".")[0] + ".")
    ]
    assert not found, found
    assert (ROOT / TOOLS.replace(".", "/") / "__init__.py").is_file()
    assert not [
        p for p in (ROOT / "workflow").glob("*.py") if p.stem in ("bench", "mutants", "contact_law", "lammps_session")
    ]


def test_every_project_import_names_a_module_that_exists():
    """Every import of a project module (analysis, workflow, tests), lazy ones inside
    functions included, names a module that exists: a module moved to another package leaves
    no import behind that only fails when its function first runs (as ``from .plugin`` in the
    tools did after the tools moved)."""
    from workflow.deps import PACKAGES, TOOLS, import_statements, module_file

    packages = PACKAGES + (TOOLS,)
    roots = {p.split(".")[0] for p in packages}
    from workflow.deps import module_names

    missing = []
    # the product, the tools and the tests themselves
    files = module_names() | module_names(packages=("tests",))
    for name, path in sorted(files.items()):
        for node, module in import_statements(name, path):
            # import x.y: each alias a module; from x import y: x a module (y may be a name)
            for m in [a.name for a in node.names] if module is None else [module]:
                if m.split(".")[0] in roots and module_file(m) is None:
                    missing.append(f"{path.relative_to(ROOT)}:{node.lineno} imports {m}")
    assert not missing, missing


def test_the_analysis_of_a_dump_stands_without_the_workflow(tmp_path):
    """``python -m analysis`` on a stored dump from a copy of the project without workflow/,
    with ``import workflow`` made to fail (the installed project would otherwise provide it):
    the analysis layer imports nothing of the pipeline, lazily or not, on its whole path."""
    import json
    import shutil
    import subprocess

    copy = tmp_path / "copy"
    shutil.copytree(ROOT / "analysis", copy / "analysis", ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copytree(ROOT / "inputs", copy / "inputs")
    dump = tmp_path / "packing.lammpstrj"
    shutil.copy(ROOT / "tests" / "data" / "packing-128.lammpstrj", dump)
    blocked = (
        "import runpy, sys; sys.modules['workflow'] = None; sys.argv[1:] = %r; "
        "runpy.run_module('analysis', run_name='__main__', alter_sys=True)"
    )
    args = [str(dump), "--kn", "400000", "--etan", "1", "--out", str(tmp_path / "out"), "--quiet"]
    run = subprocess.run(
        [sys.executable, "-c", blocked % args],
        cwd=copy,
        capture_output=True,
        text=True,
        env={"PATH": "/usr/bin:/bin", "MPLBACKEND": "Agg"},
    )
    assert run.returncode == 0, run.stderr[-2000:]
    assert not (copy / "workflow").exists()
    record = json.loads((tmp_path / "out" / "result.json").read_text())
    # every contact of the stored packing of 128 disks, rattlers included: the sum over its
    # disks of LAMMPS' own compute contact/atom (c_contacts), halved
    columns = (ROOT / "tests" / "data" / "packing-128.lammpstrj").read_text().splitlines()
    head = columns[8].split()[2:]
    contacts = sum(int(line.split()[head.index("c_contacts")]) for line in columns[9 : 9 + 128]) // 2
    assert record["static"]["n_contacts_all"] == contacts


@pytest.mark.parametrize("folder", ["analysis.reports", "analysis.sections"])
def test_no_report_imports_another(folder):
    """Reports (and the sections of the sweep page) share readers through the campaign layer
    (analysis/campaign/readers.py), never by importing one another."""
    graph = project_imports()
    found = [
        f"{a} imports {b}"
        for a, bs in sorted(graph.items())
        if a.startswith(folder + ".")
        for b in sorted(bs)
        if b.startswith(folder + ".")
    ]
    assert not found, found
