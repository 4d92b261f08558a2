# scaling: the finite-size and growth-rate study toward the paper's N = 32768 and g_r = 1e-4.
# One campaign of three one-at-a-time sweeps around the base point N = 256,
# g_r = 1e-2, eta_n = 1 (e_n(SS) = 0.995 at rho = 1.4), each point with 3 seeds and phi_c per
# packing by the scan bisection (as the quick preset):
#   size:        N = 256, 512, 1024, 4096 (16x) at g_r = 1e-2, rho = 1.4 and 2.0
#   rate:        g_r = 1e-2, 3e-3, 1e-3, 3e-4 (33x) at N = 256, rho = 1.2 and 1.4
#   restitution: eta_n = 1, 3, 10, 45 (e_n(SS) 0.995, 0.985, 0.95, 0.80) at N = 256, rho = 1.4
# Cost, in atom-steps (machine-independent): 1.1e11 for the growths (5.8e9 for one N = 4096
# growth at rho = 2.0, 8.4e9 for one at g_r = 3e-4) and about 4.9e11 for the relaxations
# (measured per scan: 2.9e9 at N = 256, 6.2e9 at 512, 1.2e10 at 1024, each about 10
# relaxations; about 4.6e10 expected at 4096, so more than half of it is the 6 scans at
# N = 4096).  In wall time that is 2.7 hours on 2 cores at the 32 ns per atom-step this
# machine gave on 2026-12-14 (results/bench, section 6), but 7 to 9 hours at the 83-106 ns it
# gave on 2026-12-15 with the same code and inputs (the machine's speed varied by ~3x
# between sessions; growth and relaxation alike).  Resumable: `make report PRESET=scaling` again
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
