"""Relaxation after growth: K(t), U(t) and chi(t) = (K/U)(t) / (K/U)(0) (Eq. 10)."""
from __future__ import annotations

import numpy as np
from MDAnalysis.analysis.base import AnalysisBase

from .contacts import elastic_energy, find_contacts, kinetic_energy
from .dumps import DumpAnalysis, frame_data

__all__ = ["EnergyRelaxation"]


class EnergyRelaxation(DumpAnalysis, AnalysisBase):
    """Kinetic and elastic energy of every checkpoint frame of ``dump.relax.lammpstrj``.

    Parameters
    ----------
    universe : MDAnalysis.Universe
        From :func:`analysis.dumps.open_dump`; its first frame must be t = 0 (end of growth).
    kn : float
        k_n [m_u/t_u^2], for U = sum k_n delta^2 / 2.
    dt : float
        LAMMPS time step [t_u]: t = step * dt (the relaxation starts at step 0).

    Attributes
    ----------
    results.step, results.time, results.K, results.U, results.K_over_U, results.chi :
        numpy.ndarray, one entry per frame; chi is normalised by the first analysed frame,
        which must be t = 0 for chi(t) of Eq. (10).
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
        frame = frame_data(self._ts, self._path, n_atoms=self._n, box=self._box,
                           trajectory=self._trajectory)
        self._box = frame.box
        contacts = find_contacts(frame.pos, frame.radius, frame.box)
        self._rows.append((frame.step, kinetic_energy(frame.mass, frame.vel),
                           elastic_energy(contacts, self.kn)))

    def _conclude(self):
        rows = np.array(self._rows, dtype=float).reshape(-1, 3)
        self.results.step = rows[:, 0].astype(int)
        self.results.time = rows[:, 0] * self.dt
        self.results.K = rows[:, 1]
        self.results.U = rows[:, 2]
        with np.errstate(divide="ignore", invalid="ignore"):
            ku = np.where(rows[:, 2] > 0, rows[:, 1] / rows[:, 2], np.inf)
        self.results.K_over_U = ku
        self.results.chi = ku / ku[0] if len(ku) and np.isfinite(ku[0]) and ku[0] > 0 \
            else np.full_like(ku, np.nan)
