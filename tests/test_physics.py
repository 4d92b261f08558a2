"""Eq. (3) against a direct integration of the binary collision."""

import pytest
from scipy.integrate import solve_ivp

from analysis.core.physics import collision_time, disc_mass, restitution


def integrate_collision(kn, etan, mi, mj, v0=1.0):
    """Relative motion m_ij delta'' = -k delta - eta delta' from contact until delta = 0."""
    m = mi * mj / (mi + mj)

    def rhs(t, y):
        return [y[1], (-kn * y[0] - etan * y[1]) / m]

    def leave(t, y):
        return y[0]

    leave.terminal, leave.direction = True, -1
    sol = solve_ivp(rhs, [0, 1.0], [0.0, v0], events=leave, rtol=1e-12, atol=1e-14, max_step=1e-5)
    return -sol.y_events[0][0][1] / v0, sol.t_events[0][0]


@pytest.mark.parametrize("rho", [1.2, 1.4, 2.4])
def test_restitution_and_collision_time_match_direct_integration(rho):
    kn, etan = 4.0e5, 1.0
    for si, sj in [(1.0, 1.0), (1.0, 1 / rho), (1 / rho, 1 / rho)]:
        mi, mj = disc_mass(si), disc_mass(sj)
        e, tc = integrate_collision(kn, etan, mi, mj)
        assert restitution(kn, etan, mi, mj) == pytest.approx(e, abs=1e-9)
        assert collision_time(kn, etan, mi, mj) == pytest.approx(tc, rel=1e-6)


def test_disc_masses_are_the_paper_units():
    assert disc_mass(1.0) == pytest.approx(1.0)
    assert disc_mass(1 / 1.4) == pytest.approx(1 / 1.4**2)


def test_paper_parameters_give_weak_dissipation():
    # k_n = 4e5, eta_n = 1, m_L = 1: e_n between 0.99 and 1 for every pair (the paper: 0.99 +- 0.003)
    for rho in (1.2, 2.4):
        for si, sj in [(1.0, 1.0), (1.0, 1 / rho), (1 / rho, 1 / rho)]:
            e = restitution(4e5, 1.0, disc_mass(si), disc_mass(sj))
            assert 0.99 < e < 1.0
    with pytest.raises(ValueError, match="overdamped"):
        collision_time(1.0, 10.0, 1.0, 1.0)
