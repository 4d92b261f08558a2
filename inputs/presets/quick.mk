# quick: the default campaign, sized for a 2-core laptop (about a quarter of an hour).
# Trade-offs against the paper: N = 256 instead of 32768 (finite-size scatter of phi_c),
# g_r = 1e-2 instead of 1e-4 (faster growth jams lower and hotter), insertion at 0.40.
RHO ?= 1.4
N ?= 256
PHIS ?= 0.82 0.83 0.84 0.85 0.86 0.88 0.90
SEED ?= 1
PHI0 ?= 0.40
GR ?= 1e-2
TMAX ?= 300
ADAPT_EVERY ?= 10
