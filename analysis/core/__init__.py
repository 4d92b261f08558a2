"""Physics and formats, the bottom layer: units and contact physics, the parameters, size
distributions, dump reading, the run folder and its records, fitting, atomic files,
provenance. Imports nothing of the project above it."""
