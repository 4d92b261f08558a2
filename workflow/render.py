"""Render a LAMMPS template: put a validated parameter set into its banner.

A template declares its parameters in one banner block of ``variable NAME index VALUE``
lines between the ``parameters`` and ``derived values`` rulers.  Rendering replaces VALUE
by the run's value, so the rendered input reproduces the run on its own (``lmp -in``).
The banner must declare exactly the parameters the workflow defines (workflow.params).
"""
from __future__ import annotations

import re
from pathlib import Path

from .params import PARAMS, ParameterError

__all__ = ["banner_variables", "render", "TemplateError"]

_BANNER_START = re.compile(r"^#\s*=+\s*parameters\b", re.I)
_BANNER_END = re.compile(r"^#\s*=+\s*derived values\b", re.I)
_INDEX_LINE = re.compile(r"^(variable\s+)(\w+)(\s+index\s+)([^#]*?)(\s*#.*)?$")


class TemplateError(ParameterError):
    """The template does not fit the workflow's parameter list."""


def _banner(lines):
    start = next((i for i, l in enumerate(lines) if _BANNER_START.match(l)), None)
    end = next((i for i, l in enumerate(lines) if _BANNER_END.match(l)), None)
    if start is None or end is None or end < start:
        raise TemplateError(["template has no '# === parameters ===' ... "
                             "'# === derived values ===' banner block"])
    return start, end


def banner_variables(text: str) -> dict[str, str]:
    """The template's banner parameters and their default values, in order."""
    lines = text.splitlines()
    start, end = _banner(lines)
    found = {}
    for line in lines[start + 1:end]:
        match = _INDEX_LINE.match(line)
        if match:
            found[match.group(2)] = match.group(4)
    return found


def _fmt(value) -> str:
    """Shortest text that LAMMPS reads back as the same value (lists: space-separated)."""
    if isinstance(value, str):
        return value
    if isinstance(value, (list, tuple)):
        return " ".join(_fmt(v) for v in value)
    return str(value) if isinstance(value, int) else repr(float(value))


def render(text: str, values: dict, source: str = "template") -> str:
    """Return ``text`` with the banner values replaced by ``values`` (all PARAMS names)."""
    declared = banner_variables(text)
    missing = [n for n in PARAMS if n not in declared]
    extra = [n for n in declared if n not in PARAMS]
    errors = []
    if extra:
        errors.append(f"{source} declares variable(s) {', '.join(extra)} that the workflow "
                      f"does not define (workflow/params.py); known: {', '.join(PARAMS)}")
    if missing:
        errors.append(f"{source} lacks banner variable(s) {', '.join(missing)}")
    if errors:
        raise TemplateError(errors)
    lines = text.splitlines(keepends=True)
    start, end = _banner([l.rstrip("\n") for l in lines])
    for k in range(start + 1, end):
        match = _INDEX_LINE.match(lines[k].rstrip("\n"))
        if match and match.group(2) in values:
            pre, name, mid, _old, rest = match.groups()
            lines[k] = f"{pre}{name}{mid}{_fmt(values[name])}{rest or ''}\n"
    return "".join(lines)


def render_file(path, values: dict) -> str:
    path = Path(path)
    return render(path.read_text(), values, source=str(path))
