# quick: the whole reproduction (7 size ratios, 2 seeds each, 3 for rho = 1.4 whose relaxation
# is analysed as in the paper) on a 2-core laptop at N = 1024: 47.8 min measured with the grid
# scan (N = 256 took 13.9 min, results/bench; N = 2048 would take about twice as long as
# N = 1024, from the per-scan costs of results/scaling-quick/); the certified scan costs 1.6
# times the grid scan's atom-steps per packing at rho = 1.4 (results/certified/).  With the
# statics at all eight SCAN_DPHI it costs more: one packing at rho = 2.0 (seed 1) took
# 1.87e10 atom-steps besides its growth, 74 % of them in the eight statics relaxations (those
# at delta phi = 3e-5 ... 1e-3 run to TMAX), 24 min of one core on a busy machine; at that
# cost the whole campaign is about 6 core-hours (an extrapolation, not a measurement).
# The jamming point of every packing history is found by bisection over restarts written
# during one growth (BRANCH = scan, workflow/scan.py), then below the grid by regrowth to
# PHI_TOL = 1e-6, every probe decided (a quench of its state near rest), so delta phi =
# phi - phi_c(packing) is known to 1e-6, without the seed-to-seed scatter of phi_c.
# Trade-offs against the paper: N = 1024 instead of 32768 (finite-size scatter of phi_c and
# of every statistic), g_r = 1e-2 instead of 1e-4 (faster growth
# jams lower and hotter), insertion at phi0 = 0.40, diameters updated every 10 steps,
# relaxation capped at t = 100 (runs cut there are marked "tmax" in every table, and decided
# by the quench of their final state).  The statics come from the paper's relaxation at
# SCAN_DPHI above each packing's jamming point, two per decade from 1e-5 (ten bracket
# widths, about 1/N^2 at N = 1024) to 3e-2, as the paper's Fig. 3 spans, and at one far
# branch (0.03 above the window).
# The scan windows SCAN_<rho> = "lo hi" were placed around the survey preset's phi_c
# (results/survey/): a placement prior only, every number in the report comes from these runs.
RHO ?= 1.4
N ?= 1024
SEEDS ?= 1 2
SEEDS_1.4 ?= 1 2 3
# plain make: the first report of RHO from seeds 1 and 2 (one scan per core, in minutes);
# make report runs the third seed too
FIRST_SEEDS ?= 2
PHI0 ?= 0.40
GR ?= 1e-2
TMAX ?= 100
ADAPT_EVERY ?= 10
BRANCH ?= scan
SCAN_STEP ?= 2.5e-4
SCAN_FAR ?= 0.03
SCAN_OFFSETS ?=
PHI_TOL ?= 1e-6
SCAN_DPHI ?= 1e-5 3e-5 1e-4 3e-4 1e-3 3e-3 1e-2 3e-2
SCAN_1.2 ?= 0.835 0.853
SCAN_1.4 ?= 0.835 0.853
SCAN_1.6 ?= 0.838 0.856
SCAN_1.8 ?= 0.843 0.861
SCAN_2.0 ?= 0.841 0.859
SCAN_2.2 ?= 0.842 0.860
SCAN_2.4 ?= 0.846 0.864
