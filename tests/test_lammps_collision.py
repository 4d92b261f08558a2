"""Head-on collisions in LAMMPS with the template's contact law against Eq. (3).

1 - e_n is tested, not e_n: e_n is 0.995..0.997 here, so a test on e_n alone could not tell
the paper's damping from none at all.
"""

import math

import pytest

from analysis.core.physics import collision_time, disc_mass, restitution
from tests.tools.contact_law import PAIRS, contact_law_commands
from tests.tools.lammps_session import open_lammps
from analysis.core.sizes import diameters

pytestmark = pytest.mark.lammps

KN, ETAN, RHO = 4.0e5, 1.0, 1.4


def head_on(sig_i, sig_j, dtfactor=50, v0=0.1, kn=KN, etan=ETAN, law=None, pair="disk", types=(1, 2)):
    """Measured e_n = -(v_i - v_j)_after / (v_i - v_j)_before of two disks of LAMMPS types
    ``types`` (the template's: large 1, small 2; every disk of a continuous distribution 1)."""
    mi, mj = disc_mass(sig_i), disc_mass(sig_j)
    tc = collision_time(kn, etan, mi, mj)
    # a gap that is no round number of steps: a contact starting exactly on a step boundary
    # is the worst case of the time discretisation (up to 2 % in 1 - e_n at dtfactor 100)
    gap = 0.5 * v0 * tc * 0.3711
    half = 0.5 * (sig_i + sig_j) / 2
    lmp = open_lammps()
    try:
        for cmd in [
            "units lj",
            "dimension 2",
            "atom_style sphere 1",
            "boundary p p p",
            "comm_modify vel yes",
            "region box block 0 20 0 20 -0.5 0.5",
            "create_box 2 box",
            f"create_atoms {types[0]} single {10.0 - half - gap!r} 10 0",
            f"create_atoms {types[1]} single {10.0 + half + gap!r} 10 0",
            f"set atom 1 diameter {sig_i!r}",
            f"set atom 2 diameter {sig_j!r}",
            f"set group all density/disc {4 / math.pi!r}",
            f"set atom 1 vx {v0 / 2!r}",
            f"set atom 2 vx {-v0 / 2!r}",
            *(law or contact_law_commands(kn, etan, pair=pair)),
            "neighbor 0.5 bin",
            "fix 1 all nve/sphere disc",
            "fix 2 all enforce2d",
            f"timestep {tc / dtfactor!r}",
            f"run {4 * int(dtfactor)}",
        ]:
            lmp.command(cmd)
        v = lmp.numpy.extract_atom("v").copy()
        m = lmp.numpy.extract_atom("rmass").copy()
    finally:
        lmp.close()
    return -(v[0, 0] - v[1, 0]) / v0, m


#: The extremes of the continuous distributions at the widest R the template takes (POLY_R =
#: 0.5), 1024 diameters: the largest and the smallest disk, both of type 1.
EXTREMES = {
    f"{dist} extremes": (d[0], d[-1])
    for dist, d in (("uniform", diameters("uniform", 1024, R=0.5)), ("lognormal", diameters("lognormal", 1024, R=0.5)))
}


@pytest.mark.parametrize("style", PAIRS)
@pytest.mark.parametrize("pair", ["LL", "LS", "SS", *EXTREMES])
def test_head_on_collision_matches_eq3(pair, style):
    # each pair with the template's types: LL 1-1, LS 1-2, SS 2-2, a continuous pair 1-1, so
    # that a law that depends on the pair's types is seen
    if pair in EXTREMES:
        (sig_i, sig_j), types = EXTREMES[pair], (1, 1)
    else:
        sizes, kind = {"L": 1.0, "S": 1.0 / RHO}, {"L": 1, "S": 2}
        (sig_i, sig_j), types = (sizes[pair[0]], sizes[pair[1]]), (kind[pair[0]], kind[pair[1]])
    e_measured, masses = head_on(sig_i, sig_j, pair=style, types=types)
    e_eq3 = restitution(KN, ETAN, masses[0], masses[1])
    assert abs((1 - e_measured) / (1 - e_eq3) - 1) < 0.01
    assert masses == pytest.approx([disc_mass(sig_i), disc_mass(sig_j)])


def test_mass_scaled_damping_would_fail_this_test():
    # the older law eta_eff = eta * m_ij (damping mass_velocity) is not the paper's: for a
    # small-small pair (m_ij = 0.255) it dissipates a quarter as much and the test sees it
    law = contact_law_commands(KN, ETAN, pair="granular")
    assert "damping velocity" in law[1]  # the template's law, which the mutant replaces
    law[1] = law[1].replace("damping velocity", "damping mass_velocity")
    e_measured, masses = head_on(1 / RHO, 1 / RHO, law=law, types=(2, 2))
    e_eq3 = restitution(KN, ETAN, masses[0], masses[1])
    assert abs((1 - e_measured) / (1 - e_eq3) - 1) > 0.5
