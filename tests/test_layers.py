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
