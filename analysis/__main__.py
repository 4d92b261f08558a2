"""``python -m analysis DUMP``: the analysis of any LAMMPS text dump (analysis.run.any_dump)."""

import sys

from analysis.run.any_dump import main

sys.exit(main())
