# beyond: the paper's "future study" in 2D.  Does the size dispersity R alone decide phi_c?
# One campaign, one sweep point per size distribution, all at the same N, g_r and protocol:
#   DIST = bidisperse (the paper's 50:50 mixtures) at the seven size ratios; uniform and
#   lognormal (continuous, at the R of a size ratio's 50:50 mixture: POLY_R = 0) at four of
#   them, 1.2, 1.6, 2.0 and 2.4 (R = 0.091 ... 0.412, the span of Fig. 1; their small
#   particles make them the costly points, and RHOS=... or a SWEEP with more size ratios
#   extends the same campaign); and DIST = mono (R = 0; rho is not used: rho-1.2 only).
# phi_c per packing by the scan bisection (as the quick preset), 3 seeds per point.  The scan
# windows are wider than the quick preset's: the continuous distributions may jam elsewhere.
# The sweep report (make report PRESET=beyond) gains the section "does R alone decide
# phi_c?" (analysis/sections/dispersity.py): Fig. 1 extended, the same-R test, psi_6 of the
# monodisperse packings.  3D spheres are the preset beyond3d (their own scan window).
# Cost, measured (results/beyond/, section Cost): 45 scans, 505 LAMMPS runs, 1.5e11
# atom-steps, 215 core-minutes (bidisperse 79, uniform 64, lognormal 68, mono 5), with the
# cores shared part of the time; the campaign took 1 h 54 min of wall time on 2 cores,
# beyond3d included (which ran beside it).
# Every distribution in the same units (UNITS = mean: mean diameter 1, m = 1 for a particle of
# that diameter), so that the damping time of the mean particle is the same for all of them
# (in the paper's units, sigma_L = 1, a bidisperse mixture's mean particle is lighter).
# The grid step 5e-4 resolves phi_c to +-2.5e-4 per packing, well below the scatter of phi_c
# between packings at N = 256 (about 2e-3); one point above phi_c (2 steps) and the far ones.
BASE ?= quick
UNITS ?= mean
SCAN_STEP ?= 5e-4
SCAN_OFFSETS ?= 2
N ?= 256
SEEDS ?= 1 2 3
SWEEP ?= DIST=bidisperse; DIST=uniform,lognormal RHOS=1.2,1.6,2.0,2.4; DIST=mono RHOS=1.2
SCAN_1.2 ?= 0.825 0.865
SCAN_1.4 ?= 0.825 0.865
SCAN_1.6 ?= 0.828 0.868
SCAN_1.8 ?= 0.833 0.873
SCAN_2.0 ?= 0.831 0.871
SCAN_2.2 ?= 0.832 0.872
SCAN_2.4 ?= 0.836 0.876
