"""How LAMMPS is started: the ``lmp`` of the lammps wheel beside this Python, under MPICH's
``mpirun`` for several ranks (workflow.run's runs, workflow.decide's quenches)."""

from __future__ import annotations

import shutil
import sys
from pathlib import Path

__all__ = ["RunError", "lammps_executable", "mpi_launcher"]


class RunError(RuntimeError):
    """LAMMPS failed; the message gives the run folder, the reason and the tail of the log."""


def lammps_executable() -> list[str]:
    """The ``lmp`` console script of the lammps wheel installed beside this Python."""
    here = Path(sys.executable).parent / "lmp"
    if here.exists():
        return [str(here)]
    found = shutil.which("lmp")
    if not found:
        raise RunError("no 'lmp' executable found: install the project (make venv)")
    return [found]


def mpi_launcher(ranks: int) -> list[str]:
    """``mpirun -np ranks`` from the MPICH wheel beside this Python (empty for one rank)."""
    if ranks <= 1:
        return []
    here = Path(sys.executable).parent / "mpirun"
    return [str(here) if here.exists() else "mpirun", "-np", str(ranks)]
