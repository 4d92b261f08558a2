"""Closed-form results of the contact law f = k_n delta - eta_n v_n (Eq. 2, 3 of the paper)."""

from __future__ import annotations

import math

__all__ = [
    "isostatic_z",
    "reduced_mass",
    "collision_time",
    "restitution",
    "disc_mass",
    "particle_mass",
    "particle_volume",
    "mass_density",
    "AREAL_DENSITY",
    "VOLUME_DENSITY",
]

#: Areal mass density that makes m_L = 1 for sigma_L = 1 (the paper's mass unit).
AREAL_DENSITY = 4.0 / math.pi


#: Mass density that makes a sphere of diameter 1 of unit mass (3D).
VOLUME_DENSITY = 6.0 / math.pi


#: g(xi) (Eq. 8) is computed for 0 <= xi < RDF_XI_MAX (analysis.run.rdf): over pairs up to
#: RDF_XI_MAX times the largest diameter apart, which half the periodic box side must exceed.
RDF_XI_MAX = 1.5


def disc_mass(sigma: float, density: float = AREAL_DENSITY) -> float:
    """Mass of a disc of diameter ``sigma`` [l_u] at areal density ``density`` [m_u/l_u^2]."""
    return density * math.pi * sigma**2 / 4.0


def particle_volume(sigma, dim: int = 2):
    """Area pi sigma^2/4 of a disc (dim 2) or volume pi sigma^3/6 of a sphere (dim 3) of
    diameter ``sigma`` [l_u] (a number or an array)."""
    if dim == 2:
        return math.pi * sigma**2 / 4.0
    if dim == 3:
        return math.pi * sigma**3 / 6.0
    raise ValueError(f"dim = {dim}: 2 or 3")


def mass_density(dim: int = 2) -> float:
    """The workflow's mass density [m_u/l_u^d]: a particle of unit diameter has unit mass."""
    if dim == 2:
        return AREAL_DENSITY
    if dim == 3:
        return VOLUME_DENSITY
    raise ValueError(f"dim = {dim}: 2 or 3")


def particle_mass(sigma, dim: int = 2):
    """Mass [m_u] of a particle of diameter ``sigma`` [l_u]: a disc (dim 2) or a sphere (dim 3)
    at the workflow's density (:func:`mass_density`)."""
    if dim == 2:
        return disc_mass(sigma)
    return mass_density(dim) * particle_volume(sigma, dim)


def reduced_mass(mi: float, mj: float) -> float:
    """m_ij = m_i m_j / (m_i + m_j) [m_u]."""
    return mi * mj / (mi + mj)


def collision_time(kn: float, etan: float, mi: float, mj: float) -> float:
    """Duration of a binary collision, t_c = pi / sqrt(k_n/m_ij - eta_0^2) [t_u] (Eq. 3)."""
    m = reduced_mass(mi, mj)
    eta0 = etan / (2.0 * m)
    arg = kn / m - eta0**2
    if arg <= 0:
        raise ValueError(f"overdamped contact: k_n/m_ij = {kn / m:g} <= eta_0^2 = {eta0**2:g}")
    return math.pi / math.sqrt(arg)


def restitution(kn: float, etan: float, mi: float, mj: float) -> float:
    """Normal restitution coefficient e_n = exp(-eta_0 t_c), eta_0 = eta_n/(2 m_ij) (Eq. 3)."""
    eta0 = etan / (2.0 * reduced_mass(mi, mj))
    return math.exp(-eta0 * collision_time(kn, etan, mi, mj))


def isostatic_z(dim: int = 2) -> float:
    """Isostatic coordination number of frictionless particles in ``dim`` dimensions,
    z_c = 2d: 4 for disks, 6 for spheres."""
    if dim not in (2, 3):
        raise ValueError(f"dimension {dim} is not supported")
    return 2.0 * dim
