# beyond3d: the 3D counterpart of the paper's protocol: 50:50 bidisperse spheres, size ratio
# 1.4 (the mixture of O'Hern, Silbert, Liu & Nagel, PRE 68, 011306, 2003), grown from random
# insertion at volume fraction 0.30 at g_r = 1e-2, relaxed, phi_c per packing by the scan
# bisection; Tables 1-2 for one size ratio (z_c = 6, rattlers with fewer than 4 contacts,
# the virial pressure over the volume).  Sphere masses at fixed density (m_L = 1).
# Cost, measured: 3 scans, 38 LAMMPS runs, 1.4e10 atom-steps, 28 core-minutes (29 minutes of
# wall time on 1 job beside the beyond campaign); results/beyond3d/.
BASE ?= quick
DIM ?= 3
N ?= 512
PHI0 ?= 0.30
RHO ?= 1.4
RHOS ?= 1.4
SEEDS ?= 1 2 3
SEEDS_1.4 ?= 1 2 3
SCAN_1.4 ?= 0.625 0.665
