"""The contact law of the templates, as LAMMPS commands, for in-process tests and tools.

The template ``inputs/jamming2d.lmp`` defines the contact law once, in the string variables
``pair_dynamics`` and ``coeff_dynamics``; this module reads them from there so that tests
exercise exactly the law the campaign runs use.
"""
from __future__ import annotations

import re
from pathlib import Path

from .run import TEMPLATE

__all__ = ["contact_law_commands"]

_STRING_VAR = re.compile(r'^variable\s+(pair_dynamics|coeff_dynamics)\s+string\s+"(.*)"\s*$')


def contact_law_commands(kn: float, etan: float, template=TEMPLATE) -> list[str]:
    """[pair_style ..., pair_coeff ...] of the template with k_n and eta_n filled in."""
    found = {}
    for line in Path(template).read_text().splitlines():
        match = _STRING_VAR.match(line.strip())
        if match:
            found[match.group(1)] = match.group(2)
    if set(found) != {"pair_dynamics", "coeff_dynamics"}:
        raise ValueError(f"{template}: no pair_dynamics/coeff_dynamics string variables")
    subst = {"kn": repr(float(kn)), "etan": repr(float(etan))}
    return [re.sub(r"\$\{(\w+)\}", lambda m: subst[m.group(1)], found[k])
            for k in ("pair_dynamics", "coeff_dynamics")]
