"""Workflow layer: parameters and presets, rendering of the LAMMPS templates, launching runs."""
