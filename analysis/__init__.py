"""Analysis layer: MDAnalysis-based readers and AnalysisBase classes for LAMMPS dumps of disk
packings, plus the per-run result, the per-size-ratio report and their plots."""
