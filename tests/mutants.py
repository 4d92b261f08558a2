"""Physics mutants: deliberate bugs that the test suite must catch (``make mutants``).

Each mutant replaces one exact text (which must occur exactly once) in one source or template
file and names the tests that must fail on it by a failed assertion, not by a crash or a
timeout.  ``workflow/mutants.py`` applies them one at a time in a scratch copy of the project.
This file is data, not a test module (pytest collects ``test_*.py`` only).
"""
from dataclasses import dataclass


@dataclass(frozen=True)
class Mutant:
    name: str
    path: str
    old: str
    new: str
    tests: tuple
    why: str


TEMPLATE = "inputs/jamming2d.lmp"
STAGE_RELAXATION = "inputs/jamming2d/relaxation.lmp"
STAGE_RESCALE = "inputs/jamming2d/rescale.lmp"
STAGE_SYSTEM = "inputs/jamming2d/system.lmp"
PAIR = "inputs/pair_disk_hooke/pair_disk_hooke.cpp"

MUTANTS = [
    Mutant("finite-size law with N^+omega", "analysis/scaling.py",
           "return phi_inf - a * np.asarray(n, float) ** (-omega)",
           "return phi_inf - a * np.asarray(n, float) ** (omega)",
           ("tests/test_scaling.py::test_finite_size_fit_recovers_its_parameters",),
           "phi_c(N) = phi_inf - a N^-omega approaches phi_inf from below"),
    Mutant("chi normalised by the last frame", "analysis/relaxation.py",
           "ku / ku[0] if", "ku / ku[-1] if",
           ("tests/test_relaxation_run.py::test_chi_is_k_over_u_normalised_by_its_value_at_t0",),
           "Eq. (10) normalises by K/U at t = 0"),
    Mutant("stop rule inverted", STAGE_RELAXATION,
           'if "${KU} < ${ku_stop}" then', 'if "${KU} > ${ku_stop}" then',
           ("tests/test_relaxation_run.py::test_a_relaxation_ends_at_the_first_checkpoint_below_ku_stop",),
           "the paper stops at K/U < 1e-6"),
    Mutant("checkpoint spacing PPD ignored", STAGE_RELAXATION,
           "variable        k_ckpt loop 100000\nvariable        t_ckpt equal ${t_first}*10^((v_k_ckpt-1)/${ppd})",
           "variable        k_ckpt loop 100000\nvariable        t_ckpt equal ${t_first}*10^((v_k_ckpt-1)/8)",
           ("tests/test_relaxation_run.py::test_checkpoints_lie_on_the_ppd_grid",),
           "checkpoints PPD per decade"),
    Mutant("fluid stop inverted", STAGE_RELAXATION,
           "${KU} > ${ku_fluid}\" then", "${KU} < ${ku_fluid}\" then",
           ("tests/test_relaxation_run.py::test_a_dense_fluid_ends_as_fluid",),
           "a fluid has K/U above KU_FLUID"),
    Mutant("rattlers removed in one pass", "analysis/contacts.py",
           "        if np.array_equal(new, keep):\n            return keep, iterations",
           "        if True:\n            return new, iterations",
           ("tests/test_contacts.py::test_iterative_rattler_removal_differs_from_a_single_pass",
            "tests/test_backbone.py::test_backbone_of_a_grown_packing_equals_brute_force",
            "tests/test_reference_data.py::test_rattlers_are_the_stored_ones"),
           "rattlers are removed iteratively"),
    Mutant("backbone pressure with r_i + r_j instead of |r_ij|", "analysis/contacts.py",
           '"pressure": float(np.sum(contacts.dist[backbone] * force[backbone]) / volume),',
           '"pressure": float(np.sum((contacts.dist + contacts.overlap)[backbone] * force[backbone]) / volume),',
           ("tests/test_backbone.py::test_backbone_of_a_grown_packing_equals_brute_force",
            "tests/test_backbone.py::test_backbone_pressure_equals_lammps_virial_without_rattlers",
            "tests/test_reference_data.py::test_backbone_statistics_equal_the_stored_reference"),
           "the virial uses the centre distance"),
    Mutant("mean overlap including the rattlers' contacts", "analysis/contacts.py",
           "    overlaps = contacts.overlap[backbone]\n",
           "    overlaps = contacts.overlap\n",
           ("tests/test_backbone.py::test_backbone_of_a_grown_packing_equals_brute_force",
            "tests/test_reference_data.py::test_backbone_statistics_equal_the_stored_reference"),
           "rattlers are excluded from <delta> and delta_m"),
    Mutant("tail exponent alpha with the wrong sign", "analysis/fitting.py",
           '"alpha": -fit.values["exponent"]', '"alpha": fit.values["exponent"]',
           ("tests/test_critical.py::test_relaxation_fits_of_jammed_runs_only",
            "tests/test_fitting.py::test_power_tail_with_noise"),
           "chi ~ t^-alpha with alpha > 0"),
    Mutant("mass-scaled damping in disk/hooke", PAIR,
           "const double fn = kn * delta - etan * vn;",
           "const double fn = kn * delta - etan * vn * (1.0 / (1.0 / atom->rmass[i] + 1.0 / atom->rmass[j]));",
           ("tests/test_lammps_collision.py::test_head_on_collision_matches_eq3",),
           "eta_n is constant, not eta_n m_ij"),
    Mutant("damping sign flipped in disk/hooke", PAIR,
           "const double fn = kn * delta - etan * vn;", "const double fn = kn * delta + etan * vn;",
           ("tests/test_pair_disk_hooke.py::test_disk_hooke_equals_granular",),
           "the dashpot dissipates"),
    Mutant("energy tally twice k_n delta^2/2 in disk/hooke", PAIR,
           "if (eflag) evdwl = 0.5 * kn * delta * delta;", "if (eflag) evdwl = kn * delta * delta;",
           ("tests/test_pair_disk_hooke.py::test_disk_hooke_equals_granular",
            "tests/test_lammps_run.py::test_elastic_energy_equals_lammps_at_every_checkpoint"),
           "U = k_n delta^2 / 2"),
    Mutant("disk/hooke cut-off of one radius instead of two (ghosts and bins too short)", PAIR,
           "  return maxrad[i] + maxrad[j];", "  return maxrad[i];",
           ("tests/test_pair_disk_hooke.py::test_disk_hooke_equals_granular",
            "tests/test_lammps_run.py::test_no_contact_is_missed_during_growth"),
           "every overlapping pair must be in the neighbor list"),
    Mutant("z = 0 check of the template disabled", STAGE_RELAXATION,
           'if "${z_off} != 0.0" then "print \'ERROR: a disk left the plane z = 0 (z_off = ${z_off})\'" "quit 4"\n  if "${U} > 0.0"',
           'if "${z_off} != 0.0 && 0" then "print \'ERROR: a disk left the plane z = 0 (z_off = ${z_off})\'" "quit 4"\n  if "${U} > 0.0"',
           ("tests/test_lammps_run.py::test_a_disk_off_the_plane_stops_the_run",),
           "without enforce2d the plane z = 0 is guarded by the template"),
    Mutant("restitution of Eq. (3) without the factor 2", "analysis/physics.py",
           "eta0 = etan / (2.0 * reduced_mass(mi, mj))", "eta0 = etan / reduced_mass(mi, mj)",
           ("tests/test_lammps_collision.py::test_head_on_collision_matches_eq3",
            "tests/test_physics.py"),
           "eta_0 = eta_n / (2 m_ij)"),
    Mutant("sphere masses instead of disc masses", STAGE_SYSTEM,
           "set             group all density/disc ${dens}\nvelocity        all set 0.0 0.0 0.0",
           "set             group all density ${dens}\nvelocity        all set 0.0 0.0 0.0",
           ("tests/test_lammps_run.py::test_growth_ends_exactly_at_target_with_disc_masses",),
           "fixed areal density: m ~ sigma^2"),
    Mutant("g(xi) normalised by the box side instead of its area", "analysis/rdf.py",
           "ideal = shell * pair_sd / np.prod(box)", "ideal = shell * pair_sd / box[0]",
           ("tests/test_rdf.py::test_uncorrelated_bidisperse_configuration_has_g_equal_one",),
           "an uncorrelated configuration has g = 1"),
    Mutant("phi_c of a packing at the bracket's jammed end", "analysis/critical.py",
           'out["phi_c_packing"] = {seed: (lo + hi) / 2 for',
           'out["phi_c_packing"] = {seed: hi for',
           ("tests/test_scan.py",),
           "phi_c of a packing is the midpoint of its bracket"),
    Mutant("insertion distance of the large disks halved", STAGE_SYSTEM,
           "NULL overlap $(v_sigL*v_scale0) maxtry", "NULL overlap $(0.5*v_sigL*v_scale0) maxtry",
           ("tests/test_backbone.py::test_insertion_leaves_no_overlap",),
           "disks are inserted without overlap"),
    Mutant("branch masses not rescaled to m_L = 1", STAGE_RESCALE,
           "set             group all density/disc ${dens}\nset             group all vx v_vx_new",
           "set             group all vx v_vx_new",
           ("tests/test_branching.py::test_a_branch_relaxes_in_the_paper_units",),
           "a branch relaxes in the paper's units"),
]
