"""Render a LAMMPS template: put a validated parameter set into its banner, inline its stages.

A template declares its parameters in one banner block of ``variable NAME index VALUE``
lines between the ``parameters`` and ``derived values`` rulers.  Rendering replaces VALUE
by the run's value, so the rendered input reproduces the run on its own (``lmp -in``).
The banner must declare exactly the parameters the workflow defines (analysis.core.params).

A template may be a driver that runs its stages by top-level ``include PATH`` lines (a line
of its own, not inside an ``if``).  PATH is relative to the repository root, the parent of
the template's folder (``inputs/jamming2d/growth.lmp`` for ``inputs/jamming2d.lmp``), so the
driver runs by hand from the root.  :func:`render_file` replaces each such line by the stage
file's text between ``# ---- begin PATH ----`` and ``# ---- end PATH ----``, so the rendered
input is one self-contained file that runs in any folder.  Since ``jump SELF label`` then
refers to the rendered file, not to the stage, labels must be unique across the stages and a
stage may only jump to its own labels; a stage that does not apply jumps to its own end.
Stages include no further files, and an ``include`` that cannot be inlined (inside an ``if``,
or with a variable in its path) is refused.
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

from analysis.core.params import PARAMS, ParameterError

__all__ = [
    "banner_variables",
    "render",
    "render_file",
    "inline_stages",
    "template_files",
    "commands",
    "TemplateError",
    "TEMPLATE",
]

#: The project's template (the driver of inputs/jamming2d/*.lmp).
TEMPLATE = Path(__file__).resolve().parents[1] / "inputs" / "jamming2d.lmp"

_BANNER_START = re.compile(r"^#\s*=+\s*parameters\b", re.I)
_BANNER_END = re.compile(r"^#\s*=+\s*derived values\b", re.I)
_INDEX_LINE = re.compile(r"^(variable\s+)(\w+)(\s+index\s+)([^#]*?)(\s*#.*)?$")
_INCLUDE = re.compile(r"^\s*include\s+(\S+)\s*(#.*)?$")
BEGIN, END = "# ---- begin {} ----", "# ---- end {} ----"


class TemplateError(ParameterError):
    """The template does not fit the workflow's parameter list, or a stage is missing."""


def _banner(lines):
    start = next((i for i, l in enumerate(lines) if _BANNER_START.match(l)), None)
    end = next((i for i, l in enumerate(lines) if _BANNER_END.match(l)), None)
    if start is None or end is None or end < start:
        raise TemplateError(["template has no '# === parameters ===' ... '# === derived values ===' banner block"])
    return start, end


def banner_variables(text: str) -> dict[str, str]:
    """The template's banner parameters and their default values, in order."""
    lines = text.splitlines()
    start, end = _banner(lines)
    found = {}
    for line in lines[start + 1 : end]:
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
    """Return ``text`` with the banner values replaced by ``values`` (all PARAMS names).

    Only the banner changes; stages are inlined by :func:`render_file`.
    """
    declared = banner_variables(text)
    missing = [n for n in PARAMS if n not in declared]
    extra = [n for n in declared if n not in PARAMS]
    errors = []
    if extra:
        errors.append(
            f"{source} declares variable(s) {', '.join(extra)} that the workflow "
            f"does not define (analysis/core/params.py); known: {', '.join(PARAMS)}"
        )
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


def commands(text: str):
    """(first line, last line, command) of every LAMMPS command of ``text`` (lines counted
    from 1): continuation lines (``&``) joined, comment lines and the inside of triple-quoted
    strings skipped."""
    out, pending, first, in_triple = [], "", None, False
    for number, line in enumerate(text.splitlines(), 1):
        if in_triple:
            in_triple = line.count('"""') % 2 == 0
            continue
        if not pending and (not line.strip() or line.lstrip().startswith("#")):
            continue
        first = number if first is None else first
        in_triple = line.count('"""') % 2 == 1
        stripped = line.rstrip()
        if stripped.endswith("&") and not in_triple:
            pending += stripped[:-1] + " "
            continue
        out.append((first, number, (pending + line).strip()))
        pending, first = "", None
    return out


#: ``include`` as the command of an if's then/else string (cannot be inlined).
_QUOTED_INCLUDE = re.compile(r"""(?:^|\s)["']\s*include\s""")


def _includes(text: str, source: str):
    """[(line index, PATH)] of the top-level ``include PATH`` lines of ``text``.

    Raises TemplateError for an include that cannot be inlined: inside an ``if``, split
    over lines, or with a variable in its path."""
    found, errors = [], []
    for first, last, command in commands(text):
        word = command.split(None, 1)[0]
        match = _INCLUDE.match(command)
        if word == "include" and match and first == last:
            path = match.group(1).strip("\"'")
            if "$" in path:
                errors.append(f"{source}:{first}: include {path}: a path with a variable cannot be inlined")
            else:
                found.append((first - 1, path))
        elif word == "include" or (word == "if" and _QUOTED_INCLUDE.search(command)):
            errors.append(
                f"{source}:{first}: an include inside an if or split over lines "
                "cannot be inlined: give it a line of its own"
            )
    if errors:
        raise TemplateError(errors)
    return found


def _root(template: Path) -> Path:
    """The folder the stage paths are relative to: the parent of the template's folder."""
    return Path(template).resolve().parent.parent


def _stages(template: Path, text: str):
    """[(line index, PATH, resolved file, its text)] of the driver's stages."""
    root, out = _root(template), []
    for index, rel in _includes(text, str(template)):
        path = root / rel
        if not path.is_file():
            raise TemplateError(
                [
                    f"{template}: stage file {rel} (line {index + 1}) not found: "
                    f"{path} (stage paths are relative to {root})"
                ]
            )
        stage_text = path.read_text()
        if _includes(stage_text, str(path)):
            raise TemplateError(
                [f"{path}: a stage file cannot include further files (only the driver's includes are inlined)"]
            )
        out.append((index, rel, path, stage_text))
    return out


def inline_stages(text: str, template) -> str:
    """``text`` (the driver ``template``, possibly rendered) with its stage includes replaced
    by the stage files' text between begin/end marker comments."""
    template = Path(template)
    lines = text.splitlines(keepends=True)
    for index, rel, _path, stage_text in reversed(_stages(template, text)):
        if not stage_text.endswith("\n"):
            stage_text += "\n"
        lines[index : index + 1] = [BEGIN.format(rel) + "\n", stage_text, END.format(rel) + "\n"]
    return "".join(lines)


def render_file(path, values: dict) -> str:
    """The template ``path`` rendered with ``values``, its stages inlined: one input file."""
    path = Path(path)
    return inline_stages(render(path.read_text(), values, source=str(path)), path)


def template_files(template=TEMPLATE) -> list[Path]:
    """The driver and every stage file it includes, in order (what a run's input is made of:
    hash them for a campaign key, make them prerequisites)."""
    template = Path(template).resolve()
    return [template] + [path for _i, _rel, path, _t in _stages(template, template.read_text())]


def main(argv=None) -> int:
    """``python -m workflow.render [TEMPLATE]``: print template_files, one a line."""
    argv = sys.argv[1:] if argv is None else argv
    try:
        files = template_files(argv[0] if argv else TEMPLATE)
    except TemplateError as exc:
        print("error: " + "; ".join(exc.messages), file=sys.stderr)
        return 2
    cwd = Path.cwd().resolve()
    for path in files:
        path = path.resolve()
        print(path.relative_to(cwd) if path.is_relative_to(cwd) else path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
