# scaling-quick: the small version of the scaling preset, a check of the whole study: 27 min
# wall on 2 cores measured (51 core-min of LAMMPS, results/scaling-quick/).  N = 256, 512,
# 1024 at g_r = 1e-2; g_r = 1e-2, 3e-3, 1e-3 at N = 256; eta_n = 1, 10 at N = 256; rho = 1.4
# only, 3 seeds, phi_c per packing by the scan bisection.  Too short a span for the
# extrapolation to mean much.
BASE ?= scaling
SWEEP ?= N=256,512,1024 RHOS=1.4; GR=1e-2,3e-3,1e-3 RHOS=1.4; ETAN=1,10 RHOS=1.4
