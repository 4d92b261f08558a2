# scaling-quick: the small version of the scaling preset, a check of the whole study in about
# 30 min on 2 cores (estimated as for the scaling preset): N = 256, 512, 1024 at g_r = 1e-2;
# g_r = 1e-2, 3e-3, 1e-3 at N = 256; eta_n = 1, 10 at N = 256; rho = 1.4 only, 3 seeds, phi_c
# per packing by the scan bisection.  Too short a span for the extrapolation to mean much.
BRANCH ?= scan
SWEEP ?= N=256,512,1024 RHOS=1.4; GR=1e-2,3e-3,1e-3 RHOS=1.4; ETAN=1,10 RHOS=1.4
SEEDS ?= 1 2 3
N ?= 256
PHI0 ?= 0.40
GR ?= 1e-2
TMAX ?= 100
ADAPT_EVERY ?= 10
SCAN_STEP ?= 2.5e-4
SCAN_FAR ?= 0.01 0.03
SCAN_OFFSETS ?= 1 3
# windows wide enough for the slowest growth (a slower growth jams denser)
SCAN_1.2 ?= 0.833 0.858
SCAN_1.4 ?= 0.835 0.860
SCAN_2.0 ?= 0.841 0.866
