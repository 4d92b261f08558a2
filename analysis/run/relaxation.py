"""Relaxation after growth: K(t), U(t) and chi(t) = (K/U)(t) / (K/U)(0) (Eq. 10), where the
kinetic energy sits (the contact network or the rattlers), and chi's fits (Eqs. 11-12).

The verdict of a relaxation and the evidence it rests on are :mod:`analysis.run.verdict`'s.
"""

from __future__ import annotations


import numpy as np
from MDAnalysis.analysis.base import AnalysisBase

from analysis.run.contacts import elastic_energy, find_contacts, kinetic_energy, network_kinetic_energy
from analysis.core.dumps import DumpAnalysis, frame_data
from analysis.core.fitting import fit_power_tail, fit_stretched_exponential

__all__ = [
    "EnergyRelaxation",
    "chi_of",
    "chi_fits",
    "TAIL_CHI",
]

#: The long-time tail (Eq. 12) is fitted where chi(t) < TAIL_CHI.
TAIL_CHI = 1e-2


def chi_of(K, U) -> np.ndarray:
    """chi(t) = (K/U)(t) / (K/U)(0) (Eq. 10) of a series of kinetic and elastic energies, the
    first entry t = 0 (all nan when K/U(0) is not a positive number; K/U = inf where U = 0)."""
    K, U = np.asarray(K, float), np.asarray(U, float)
    with np.errstate(divide="ignore", invalid="ignore"):
        ku = np.where(U > 0, K / U, np.inf)
    return ku / ku[0] if len(ku) and np.isfinite(ku[0]) and ku[0] > 0 else np.full_like(ku, np.nan)


def chi_fits(time, chi) -> dict:
    """The fits of one relaxation's chi(t): ``stretched``, exp(-(t/tau)^beta) (Eq. 11,
    :func:`analysis.core.fitting.fit_stretched_exponential`) and ``tail``, C_L t^-alpha (Eq. 12)
    where chi < TAIL_CHI; each a Fit's dict, or {"error": why}.  time [t_u] from 0."""
    time, chi = np.asarray(time, float), np.asarray(chi, float)
    out = {}
    try:
        out["stretched"] = fit_stretched_exponential(time, chi).as_dict()
    except (ValueError, RuntimeError) as exc:
        out["stretched"] = {"error": str(exc)}
    tail = time[(chi < TAIL_CHI) & (time > 0)]
    try:
        out["tail"] = (
            fit_power_tail(time, chi, t_min=float(tail.min())).as_dict()
            if len(tail) >= 3
            else {"error": f"fewer than 3 points with chi < {TAIL_CHI}"}
        )
    except ValueError as exc:
        out["tail"] = {"error": str(exc)}
    return out


class EnergyRelaxation(DumpAnalysis, AnalysisBase):
    """Kinetic and elastic energy of every checkpoint frame of ``dump.relax.lammpstrj``.

    Parameters
    ----------
    universe : MDAnalysis.Universe
        From :func:`analysis.core.dumps.open_dump`; its first frame must be t = 0 (end of growth).
    kn : float
        k_n [m_u/t_u^2], for U = sum k_n delta^2 / 2.
    dt : float
        LAMMPS time step [t_u]: t = step * dt (the relaxation starts at step 0).

    Attributes
    ----------
    results.step, results.time, results.K, results.U, results.K_over_U, results.chi :
        numpy.ndarray, one entry per frame; chi is normalised by the first analysed frame,
        which must be t = 0 for chi(t) of Eq. (10).
    results.K_network, results.K_rattlers, results.n_backbone : numpy.ndarray
        The kinetic energy [m_u l_u^2/t_u^2] of the non-rattlers (the backbone: rattlers,
        fewer than d + 1 contacts, removed iteratively in that frame) and of the rattlers,
        and the backbone's size, per frame.
    """

    def __init__(self, universe, kn, dt, **kwargs):
        super().__init__(universe.trajectory, **kwargs)
        self._universe = universe
        self._path = getattr(universe, "dump_path", "dump")
        self.kn, self.dt = float(kn), float(dt)

    def _prepare(self):
        self._rows = []
        self._n = self._universe.atoms.n_atoms
        self._box = None

    def _single_frame(self):
        frame = frame_data(self._ts, self._path, n_atoms=self._n, box=self._box, trajectory=self._trajectory)
        self._box = frame.box
        contacts = find_contacts(frame.pos, frame.radius, frame.space)
        k_network, n_backbone = network_kinetic_energy(frame, contacts)
        self._rows.append(
            (
                frame.step,
                kinetic_energy(frame.mass, frame.vel),
                elastic_energy(contacts, self.kn),
                k_network,
                n_backbone,
            )
        )

    def _conclude(self):
        rows = np.array(self._rows, dtype=float).reshape(-1, 5)
        self.results.step = rows[:, 0].astype(int)
        self.results.time = rows[:, 0] * self.dt
        self.results.K = rows[:, 1]
        self.results.U = rows[:, 2]
        self.results.K_network = rows[:, 3]
        self.results.K_rattlers = rows[:, 1] - rows[:, 3]
        self.results.n_backbone = rows[:, 4].astype(int)
        with np.errstate(divide="ignore", invalid="ignore"):
            self.results.K_over_U = np.where(rows[:, 2] > 0, rows[:, 1] / rows[:, 2], np.inf)
        self.results.chi = chi_of(rows[:, 1], rows[:, 2])
