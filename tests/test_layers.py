"""The drawing of the house: every module in one layer (workflow.deps.LAYERS), imports that
run downwards only, no cycle, and the modules Make runs before the environment exists on the
standard library alone."""
import ast
import sys

import pytest

from workflow.deps import (BEFORE_ENVIRONMENT, LAYERS, ROOT, import_cycle, project_imports,
                           source_files, upward_imports)


def test_every_module_is_in_exactly_one_layer():
    listed = [m for _, names in LAYERS for m in names]
    assert len(listed) == len(set(listed))
    assert sorted(project_imports()) == sorted(listed)


def test_no_import_runs_back_up_and_none_goes_round():
    graph = project_imports()
    assert upward_imports(graph) == []
    assert import_cycle(graph) is None


def test_the_guard_sees_an_upward_import_and_a_cycle(tmp_path):
    """A made-up house: the analysis of a run importing a report (upwards), and the report
    importing it back inside a function (a cycle: lazy imports count)."""
    (tmp_path / "analysis").mkdir()
    (tmp_path / "analysis" / "__init__.py").write_text("")
    (tmp_path / "analysis" / "contacts.py").write_text("from .report import x\n")
    (tmp_path / "analysis" / "report.py").write_text("def f():\n    from . import contacts\n")
    graph = project_imports(tmp_path, packages=("analysis",))
    assert graph["analysis.contacts"] == {"analysis.report"}
    assert graph["analysis.report"] == {"analysis", "analysis.contacts"}
    assert upward_imports(graph) == [
        "analysis.contacts (analysis of a run) imports analysis.report (reports)"]
    assert import_cycle(graph) == ["analysis.contacts", "analysis.report", "analysis.contacts"]
    (tmp_path / "analysis" / "report.py").write_text("from . import contacts\n")
    (tmp_path / "analysis" / "contacts.py").write_text("import numpy\n")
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
                isinstance(h.type, ast.Name) and h.type.id in ("ImportError", "ModuleNotFoundError")
                for h in node.handlers):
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
    foreign = [f"{path}: {name}" for path in source_files([entry])
               for name in _module_level_imports(ast.parse((ROOT / path).read_text()))
               if name.split(".")[0] not in ("analysis", "workflow", "__future__")
               and name.split(".")[0] not in sys.stdlib_module_names]
    assert not foreign, foreign


def test_nothing_of_the_product_imports_the_developer_tools():
    """The developer tools (tests.tools) sit above the product: an import of them from
    analysis/ or workflow/, even inside a function, is an arrow running back up."""
    from workflow.deps import PACKAGES, TOOLS, imported_names

    found = [f"{package}/{path.name} imports {name}"
             for package in PACKAGES for path in sorted((ROOT / package).glob("*.py"))
             for name in imported_names(f"{package}.{path.stem}", path)
             if name == TOOLS.split(".")[0] or name.startswith(TOOLS.split(".")[0] + ".")]
    assert not found, found
    assert (ROOT / TOOLS.replace(".", "/") / "__init__.py").is_file()
    assert not [p for p in (ROOT / "workflow").glob("*.py")
                if p.stem in ("bench", "mutants", "contact_law", "lammps_session")]


def test_every_project_import_names_a_module_that_exists():
    """Every import of a project module (analysis, workflow, tests.tools), lazy ones inside
    functions included, names a module that exists: a module moved to another package leaves
    no import behind that only fails when its function first runs (as ``from .plugin`` in the
    tools did after the tools moved)."""
    from workflow.deps import PACKAGES, TOOLS, import_statements, module_file

    packages = PACKAGES + (TOOLS,)
    roots = {p.split(".")[0] for p in packages}
    missing = []
    for package in packages:
        for path in sorted(ROOT.joinpath(*package.split(".")).glob("*.py")):
            name = package if path.name == "__init__.py" else f"{package}.{path.stem}"
            for node, module in import_statements(name, path):
                # import x.y: each alias a module; from x import y: x a module (y may be a name)
                for m in [a.name for a in node.names] if module is None else [module]:
                    if m.split(".")[0] in roots and module_file(m) is None:
                        missing.append(f"{path.relative_to(ROOT)}:{node.lineno} imports {m}")
    assert not missing, missing
