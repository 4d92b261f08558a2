# paper: the setting of Saitoh, Magnanimo & Luding (2012): N = 32768, g_r = 1e-4,
# k_n = 4e5, eta_n = 1.  Cluster work (of order 1e12 atom-steps per growth run).
N ?= 32768
PHIS ?= 0.848 0.849 0.850 0.852 0.855 0.860 0.870 0.880 0.890 0.900
SEED ?= 1
PHI0 ?= 0.30
GR ?= 1e-4
KN ?= 4e5
ETAN ?= 1.0
DTFACTOR ?= 50
TMAX ?= 1e5
ADAPT_EVERY ?= 1
# a growth checkpoint every 1e6 steps (about an hour of one core at N = 32768): a killed
# growth resumes from it
GROW_CKPT ?= 1000000
# shared growths: one growth per size ratio and seed, each PHIS relaxed from the restart it
# wrote as it passed that phi (the relaxations are the paper's; the growth's k_n and g_r are a
# few per cent below a separate growth's, and phi_c is flat in g_r over a factor 30,
# results/scaling).  10x fewer core-hours than a growth per run: make estimate PRESET=paper
# CORES=64 gives 436 core-h, 10.2 h (BRANCH=no: 3966 core-h, 65.4 h); BRANCH=no is the
# paper's protocol to the letter
BRANCH ?= yes
