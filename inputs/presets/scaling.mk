# scaling: the finite-size and growth-rate study toward the paper's N = 32768 and g_r = 1e-4.
# One campaign of three one-at-a-time sweeps around the base point N = 256,
# g_r = 1e-2, eta_n = 1 (e_n(SS) = 0.995 at rho = 1.4), each point with 3 seeds and phi_c per
# packing by the scan bisection (as the quick preset):
#   size:        N = 256, 512, 1024, 4096 (16x) at g_r = 1e-2, rho = 1.4 and 2.0
#   rate:        g_r = 1e-2, 3e-3, 1e-3, 3e-4 (33x) at N = 256, rho = 1.2 and 1.4
#   restitution: eta_n = 1, 3, 10, 45 (e_n(SS) 0.995, 0.985, 0.95, 0.80) at N = 256, rho = 1.4
# Cost, measured (results/scaling/report.md, section Cost): 6.1e11 atom-steps in 640 LAMMPS
# runs, 1033 core-minutes (17 core-hours) at the 70-130 ns per atom-step this machine gave on
# 2026-12-15 with both cores busy; more than half of it (548 core-minutes, 3.2e11 atom-steps)
# is the 6 scans at N = 4096.  That is about 8.6 hours on 2 cores; at the 32 ns per atom-step
# the same code gave on 2026-12-14 (results/bench, section 6) it would be about 3 hours
# (the machine's speed varied by ~3x between sessions; growth and relaxation alike).
# Resumable: `make report PRESET=scaling` again
# continues where it stopped (finished runs are kept, interrupted ones resume).  Every other
# setting is the quick preset's (g_r = 1e-2, phi0 = 0.40, TMAX = 100, its scan grid; N is set here).
BASE ?= quick
# the base point's N, whatever the quick preset's is
N ?= 256
SWEEP ?= N=256,512,1024,4096 RHOS=1.4,2.0; GR=1e-2,3e-3,1e-3,3e-4 RHOS=1.2,1.4; ETAN=1,3,10,45 RHOS=1.4
SEEDS ?= 1 2 3
# windows wider than the quick preset's, for the slowest growth (a slower growth jams denser)
SCAN_1.2 ?= 0.833 0.858
SCAN_1.4 ?= 0.835 0.860
SCAN_2.0 ?= 0.841 0.866
