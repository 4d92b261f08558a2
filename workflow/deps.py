"""The project's source files that a module runs on: its own file and every project module it
imports, transitively, read from its import statements (nothing is imported or run).

    python3 -m workflow.deps analysis.run.run_analysis [module ...]   # the files, one line, sorted
    python3 -m workflow.deps --make NAME=module[,module ...] ...     # NAME=file words, for Make

Make asks this module for the prerequisites of every product made by Python code
(``RUN_ANALYSIS_SRC``, ``REPORT_SRC``, ``PAPER_SRC``, ``SWEEP_SRC``), so that a change to any
code a result was made by makes that result again; no list is kept by hand.  Imports inside
functions count (they run when the function does), and importing ``a.b`` runs
``a/__init__.py``.  Only the project's packages (:data:`PACKAGES`) are followed.

Standard library only: Make calls this module before the project's environment exists.
"""

from __future__ import annotations

import ast
import sys
from pathlib import Path

__all__ = [
    "PACKAGES",
    "TOOLS",
    "LAYERS",
    "BEFORE_ENVIRONMENT",
    "module_file",
    "imported_names",
    "layer_of",
    "module_names",
    "project_imports",
    "upward_imports",
    "import_cycle",
    "source_files",
    "main",
]

ROOT = Path(__file__).resolve().parents[1]
#: The project's own packages; imports of anything else (numpy, MDAnalysis, ...) are not files
#: of the project.
PACKAGES = ("analysis", "workflow")
#: The package of the developer tools, above the product's layers.
TOOLS = "tests.tools"


def module_file(name: str, root: Path = ROOT) -> Path | None:
    """The file of module ``name`` below ``root`` (a package's ``__init__.py``), or None."""
    path = Path(root).joinpath(*name.split("."))
    if (path / "__init__.py").is_file():
        return path / "__init__.py"
    path = path.with_suffix(".py")
    return path if path.is_file() else None


def imported_names(name: str, path: Path):
    """Every module name the import statements of ``path`` (module ``name``) may load: for
    ``from x import y`` both ``x`` and ``x.y`` (y may be a submodule); relative imports
    resolved against the module's package."""
    for node, module in import_statements(name, path):
        if isinstance(node, ast.Import):
            yield from (alias.name for alias in node.names)
        else:
            yield module
            yield from (f"{module}.{alias.name}" for alias in node.names)


def import_statements(name: str, path: Path):
    """Every import statement of ``path`` (module ``name``), lazy ones included, with the
    module it loads for certain: ``from x import y`` gives x (relative imports resolved
    against the module's package), ``import x`` gives None (its names are the aliases)."""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    for node in ast.walk(ast.parse(path.read_text(), filename=str(path))):
        if isinstance(node, ast.Import):
            yield node, None
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                parts = package.split(".")
                base = parts[: len(parts) - node.level + 1]
                module = ".".join(base + ([node.module] if node.module else []))
            else:
                module = node.module
            yield node, module


#: The layers of the house, bottom first, as folders: a module may import its own layer and
#: those below, never one above (tests/test_layers.py).  Physics and file formats
#: (analysis/core); the analysis of one run or any dump (analysis/run); the fits over a
#: campaign (analysis/campaign); the sections of the sweep report (analysis/sections); the
#: reports (analysis/reports); the pipeline (workflow: planning, templates, runs, scans,
#: cluster jobs).  The developer tools (benchmarks, mutants, LAMMPS helpers of the tests)
#: are outside the product, in :data:`TOOLS`: they may use everything, and nothing of the product
#: imports them.
LAYERS = (
    ("physics and formats", ("analysis", "analysis.core")),
    ("analysis of a run", ("analysis.run", "analysis.__main__")),
    ("campaign fits", ("analysis.campaign",)),
    ("report sections", ("analysis.sections",)),
    ("reports", ("analysis.reports",)),
    ("pipeline", ("workflow",)),
)
#: The modules Make runs with the system's python3, before the project's environment exists:
#: they and every project module they import use the standard library only.
BEFORE_ENVIRONMENT = ("workflow.deps", "workflow.plan", "workflow.status")


def layer_of(module: str) -> int:
    """The index in :data:`LAYERS` of a project module (ValueError if it has none): the layer
    that names it, or the layer of the deepest folder holding it (a package of
    :data:`PACKAGES` that holds layers of its own, ``analysis``, names only its
    ``__init__.py``)."""
    found = []
    for k, (_, names) in enumerate(LAYERS):
        for name in names:
            if module == name:
                return k
            holds_layers = any(n.startswith(name + ".") for _, ns in LAYERS for n in ns)
            if module.startswith(name + ".") and not holds_layers:
                found.append((len(name), k))
    if not found:
        raise ValueError(f"module {module} is in no layer of workflow.deps.LAYERS")
    return max(found)[1]


def module_names(root: Path = ROOT, packages=PACKAGES) -> dict[str, Path]:
    """Every module of the project's packages, folders included: {dotted name: file}."""
    root = Path(root)
    names = {}
    for package in packages:
        for path in sorted((root / package).rglob("*.py")):
            parts = list(path.relative_to(root).with_suffix("").parts)
            if parts[-1] == "__init__":
                parts = parts[:-1]
            names[".".join(parts)] = path
    return names


def project_imports(root: Path = ROOT, packages=PACKAGES) -> dict[str, set[str]]:
    """Every project module (its dotted name) and the project modules it imports directly."""
    root = Path(root)
    return {
        name: {
            m
            for m in imported_names(name, path)
            if m.split(".")[0] in packages and module_file(m, root) is not None and m != name
        }
        for name, path in module_names(root, packages).items()
    }


def upward_imports(graph: dict[str, set[str]]) -> list[str]:
    """The imports of ``graph`` (project_imports) that run from a layer to one above it."""
    return [
        f"{a} ({LAYERS[layer_of(a)][0]}) imports {b} ({LAYERS[layer_of(b)][0]})"
        for a, imported in sorted(graph.items())
        for b in sorted(imported)
        if layer_of(b) > layer_of(a)
    ]


def import_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One cycle of imports in ``graph`` (the modules along it, the first repeated at the
    end), or None."""
    state: dict[str, str] = {}

    def visit(module, path):
        state[module] = "open"
        for other in sorted(graph.get(module, ())):
            if state.get(other) == "open":
                return path[path.index(other) :] + [other] if other in path else [module, other]
            if other not in state:
                found = visit(other, path + [other])
                if found:
                    return found
        state[module] = "done"
        return None

    for module in sorted(graph):
        if module not in state:
            found = visit(module, [module])
            if found:
                return found
    return None


def source_files(modules, root: Path = ROOT, packages=PACKAGES) -> list[Path]:
    """The files of ``modules`` and of every project module they import, transitively, with
    the ``__init__.py`` of each package on the way; sorted, relative to ``root``."""
    root = Path(root)
    seen, todo, files = set(), list(modules), set()
    while todo:
        name = todo.pop()
        if name in seen or name.split(".")[0] not in packages:
            continue
        seen.add(name)
        path = module_file(name, root)
        if path is None:
            continue  # a name imported from a module, not a module
        files.add(path)
        parts = name.split(".")
        todo += [".".join(parts[:k]) for k in range(1, len(parts))]  # the packages' __init__
        todo += list(imported_names(name, path))
    return sorted(p.relative_to(root) for p in files)


def make_words(lists: list[str]) -> list[str]:
    """``NAME=file`` for every file of every list ``NAME=module[,module ...]``: the
    prerequisites of all of Make's products in one start of Python, not one per list."""
    words = []
    for item in lists:
        name, sep, modules = item.partition("=")
        if not sep or not name or not modules:
            raise ValueError(f"--make {item!r}: expected NAME=module[,module ...]")
        words += [f"{name}={path}" for path in source_files(modules.split(","))]
    return words


def main(argv=None) -> int:
    args = sys.argv[1:] if argv is None else argv
    lists = args[1:] if args[:1] == ["--make"] else None
    if not args or lists == []:
        print(__doc__.strip().splitlines()[2].strip(), file=sys.stderr)
        return 2
    wanted = [m for item in lists for m in item.partition("=")[2].split(",")] if lists else args
    missing = [m for m in wanted if module_file(m) is None]
    if missing:
        print(f"workflow.deps: no module {', '.join(missing)} in the project", file=sys.stderr)
        return 2
    try:
        print(" ".join(make_words(lists)) if lists else " ".join(str(p) for p in source_files(args)))
    except ValueError as exc:
        print(f"workflow.deps: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
