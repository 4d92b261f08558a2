# survey: a first pass over all seven size ratios at small N (about an hour on 2 cores).
# N = 256, g_r = 1e-2 (100 times the paper's), 2 seeds, 8 area fractions per size ratio on a
# grid centred 0.003 below the paper's phi_c (a placement prior only: every number in the
# report comes from these runs).  Relaxation capped at t = 100.  Finite-size and rate
# effects are large at this size: a survey, not the reproduction.
RHO ?= 1.4
N ?= 256
SEEDS ?= 1 2
PHI0 ?= 0.40
GR ?= 1e-2
TMAX ?= 100
ADAPT_EVERY ?= 10
PHIS ?= 0.836 0.841 0.844 0.846 0.849 0.854 0.864 0.884
PHIS_1.2 ?= 0.835 0.840 0.843 0.845 0.848 0.853 0.863 0.883
PHIS_1.4 ?= 0.836 0.841 0.844 0.846 0.849 0.854 0.864 0.884
PHIS_1.6 ?= 0.840 0.845 0.848 0.850 0.853 0.858 0.868 0.888
PHIS_1.8 ?= 0.843 0.848 0.851 0.853 0.856 0.861 0.871 0.891
PHIS_2.0 ?= 0.844 0.849 0.852 0.854 0.857 0.862 0.872 0.892
PHIS_2.2 ?= 0.847 0.852 0.855 0.857 0.860 0.865 0.875 0.895
PHIS_2.4 ?= 0.849 0.854 0.857 0.859 0.862 0.867 0.877 0.897
