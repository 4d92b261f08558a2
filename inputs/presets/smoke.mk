# smoke: the smallest campaign that exercises the whole pipeline (tests; seconds per run).
# Physics is NOT converged at these settings: fast growth, few disks, short relaxation.
N ?= 32
PHIS ?= 0.84 0.88
SEED ?= 1
PHI0 ?= 0.40
GR ?= 0.1
DTFACTOR ?= 30
TMAX ?= 2
T_FIRST ?= 0.01
PPD ?= 4
ADAPT_EVERY ?= 10
