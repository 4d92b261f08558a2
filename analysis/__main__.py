"""``python -m analysis DUMP``: the analysis of any LAMMPS text dump (analysis.any_dump)."""
import sys

from .any_dump import main

sys.exit(main())
