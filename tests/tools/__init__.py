"""The developer tools: benchmarks (``python -m tests.tools.bench``), the mutation check
(``python -m tests.tools.mutants``) and the LAMMPS helpers the tests drive (a Python session,
the contact law's commands).  They use the product's packages (workflow, analysis); nothing in
the product imports them (tests/test_layers.py)."""
