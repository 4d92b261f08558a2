"""The analysis of one run or of any LAMMPS dump: contacts, g(xi), order, the relaxation,
pictures. Imports only analysis.core."""
