"""The contact law of the templates, as LAMMPS commands, for in-process tests and tools.

The template ``inputs/jamming2d.lmp`` defines the contact law once per implementation, in the
string variables ``pair_dynamics`` and ``coeff_dynamics``: first those of ``pair = disk``
(the project's ``pair_style disk/hooke``), then, after ``label law_granular``, those of
``pair = granular`` (LAMMPS' ``pair_style granular``).  This module reads them from there so
that tests exercise exactly the law the campaign runs use.
"""

from __future__ import annotations

import re
from pathlib import Path

from workflow.render import inline_stages

from workflow.run import TEMPLATE

__all__ = ["contact_law_commands", "PAIRS"]

#: The implementations of Eq. (2), in the order the template defines them.
PAIRS = ("disk", "granular")
_STRING_VAR = re.compile(r'^variable\s+(pair_dynamics|coeff_dynamics)\s+string\s+"(.*)"\s*$')
_SECTION = {"label law_granular": "granular", "label law_done": None}


def _template_laws(template) -> dict:
    """{pair: {"pair_dynamics": ..., "coeff_dynamics": ...}} as the template writes them."""
    laws, section = {}, "disk"
    for line in inline_stages(Path(template).read_text(), template).splitlines():
        line = " ".join(line.split())
        if line in _SECTION:
            section = _SECTION[line]
            continue
        match = _STRING_VAR.match(line)
        if match and section:
            laws.setdefault(section, {})[match.group(1)] = match.group(2)
    for pair in PAIRS:
        if set(laws.get(pair, {})) != {"pair_dynamics", "coeff_dynamics"}:
            raise ValueError(f"{template}: no pair_dynamics/coeff_dynamics of pair = {pair}")
    return laws


def contact_law_commands(kn: float, etan: float, pair: str = "disk", template=TEMPLATE, plugin=None) -> list[str]:
    """LAMMPS commands that set up the template's law with k_n and eta_n filled in.

    ``pair = "disk"``: ``plugin load <library>`` (``plugin``, default: the library of the
    default build folder, compiled if missing), ``pair_style disk/hooke ...``, ``pair_coeff``;
    ``pair = "granular"``: ``pair_style granular``, ``pair_coeff ...``.
    """
    if pair not in PAIRS:
        raise ValueError(f"pair = {pair!r}: one of {', '.join(PAIRS)}")
    law = _template_laws(template)[pair]
    subst = {"kn": repr(float(kn)), "etan": repr(float(etan))}
    commands = [
        re.sub(r"\$\{(\w+)\}", lambda m: subst[m.group(1)], law[k]) for k in ("pair_dynamics", "coeff_dynamics")
    ]
    if pair == "disk":
        from workflow.plugin import ensure_built

        commands.insert(0, f"plugin load {Path(plugin or ensure_built()).resolve()}")
    return commands
