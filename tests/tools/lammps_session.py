"""In-process LAMMPS through the ``lammps`` Python module of the PyPI wheel.

The wheel's module is linked against MPICH's ``libmpi.so.12``, which lives in the virtual
environment's ``lib/`` and is not on the loader's path: it is loaded first, globally.
"""

from __future__ import annotations

import ctypes
import sys
from pathlib import Path

__all__ = ["open_lammps"]

_loaded = False


def _load_mpi():
    global _loaded
    if _loaded:
        return
    for lib in (Path(sys.prefix) / "lib" / "libmpi.so.12", Path(sys.base_prefix) / "lib" / "libmpi.so.12"):
        if lib.exists():
            ctypes.CDLL(str(lib), mode=ctypes.RTLD_GLOBAL)
            break
    _loaded = True


def open_lammps(log: str = "none", screen: str = "none"):
    """A ``lammps.lammps`` instance writing its log to ``log`` (default: no log, no screen)."""
    _load_mpi()
    import lammps

    return lammps.lammps(cmdargs=["-screen", screen, "-log", log, "-nocite"])
