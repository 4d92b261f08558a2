# quick: the default campaign, sized for a 2-core laptop (about a quarter of an hour).
# Trade-offs against the paper: N = 512 instead of 32768 (finite-size scatter of phi_c and of
# every statistic), g_r = 5e-3 instead of 1e-4 (faster growth jams lower and hotter),
# insertion at phi0 = 0.40, diameters updated every 10 steps, relaxation capped at t = 300.
RHO ?= 1.4
N ?= 512
PHIS ?= 0.83 0.84 0.845 0.85 0.855 0.86 0.87 0.88 0.90
SEED ?= 1
PHI0 ?= 0.40
GR ?= 5e-3
TMAX ?= 300
ADAPT_EVERY ?= 10
