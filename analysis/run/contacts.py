"""Contact network of a disk (2D) or sphere (3D) packing: overlaps, forces, rattlers,
coordination, pressure.

Conventions (all in the paper's units, sigma_L = 1, m_L = 1, eta_n = 1), in d = 2 or 3
dimensions (the frame's ``dim``):

* a contact is a pair with overlap delta_ij = r_i + r_j - |x_i - x_j| > 0, exactly LAMMPS'
  granular contact test, with the minimum image across every periodic axis of the box and
  no image across a fixed or shrink-wrapped one (``f``, ``s``, ``m``); the box may be tilted
  (LAMMPS' triclinic box, :class:`analysis.core.dumps.Cell`);
* the normal force on i is F_ij n_ij with n_ij = (x_i - x_j)/|x_i - x_j| and
  F_ij = k_n delta_ij - eta_n v_n, v_n = (v_i - v_j) . n_ij (Eq. 2);
* rattlers are particles with fewer than ``min_contacts`` contacts, by default d + 1 (3 for
  disks, as in the paper; 4 for spheres): a frictionless particle needs d + 1 contacts, not
  all in one hemisphere, to be held in place.  They are removed iteratively (removing one
  can turn a neighbour into a rattler) until none is left;
* z = 2 N_c / N' over the N' non-rattlers; isostatic z_iso = 2d (4 in 2D, 6 in 3D);
* pressure, two normalisations of the same virial sum W = sum_{i<j} r_ij F_ij, V = L^d
  (area in 2D):

  - ``pressure`` = W / V, the paper's p = sum r_ij F_ij / L^2 in 2D (Allen & Tildesley),
    kept with the same normalisation W / V in 3D;
  - ``pressure_virial`` = W / (d V), the standard virial pressure P (O'Hern et al.,
    PRE 68, 011306 (2003)) and LAMMPS' ``compute pressure NULL virial``;

  so ``pressure`` = d ``pressure_virial`` (2 P in 2D, 3 P in 3D).  Both over the
  non-rattler network; the ``*_all`` variants over every contact;
* U = sum_{contacts} k_n delta^2 / 2 and K = sum_i m_i |v_i|^2 / 2 over all particles.
"""

from __future__ import annotations

import itertools

import numpy as np
from MDAnalysis.analysis.base import AnalysisBase
from scipy.spatial import cKDTree

from analysis.core.physics import isostatic_z
from analysis.core.dumps import Cell, DumpAnalysis, Frame

__all__ = [
    "Contacts",
    "find_contacts",
    "find_pairs",
    "pair_distances",
    "contact_number_counts",
    "remove_rattlers",
    "contact_forces",
    "contact_statistics",
    "ContactStatistics",
    "kinetic_energy",
    "network_kinetic_energy",
    "elastic_energy",
    "rattler_threshold",
]


def rattler_threshold(dim: int) -> int:
    """Fewest contacts of a non-rattler in ``dim`` dimensions: d + 1 (3 disks, 4 spheres)."""
    if dim not in (2, 3):
        raise ValueError(f"dimension {dim} is not supported")
    return int(dim) + 1


class Contacts:
    """Pairs i < j in contact: index arrays ``i``, ``j``; ``dvec`` = x_i - x_j (minimum image,
    (m, d)); ``dist`` = |dvec|; ``overlap`` = r_i + r_j - dist > 0."""

    def __init__(self, i, j, dvec, dist, overlap):
        self.i, self.j, self.dvec, self.dist, self.overlap = i, j, dvec, dist, overlap

    def __len__(self):
        return len(self.i)

    def subset(self, keep):
        return Contacts(self.i[keep], self.j[keep], self.dvec[keep], self.dist[keep], self.overlap[keep])


def find_pairs(pos, box, cutoff):
    """All pairs i < j closer than ``cutoff``: (i, j, dvec, dist), dvec = x_i - x_j' with x_j'
    the nearest image of j.

    pos: (n, d) [l_u]; box: periodic side lengths (d,), pos in [0, L), or a
    :class:`analysis.core.dumps.Cell` (any boundary, tilted or not; pos wrapped by
    :meth:`Cell.wrap`).  ``cutoff`` must be below half the box width along every periodic axis.
    """
    pos = np.asarray(pos, dtype=float)
    if isinstance(box, Cell):
        if not box.orthogonal_periodic:
            return _find_pairs_cell(pos, box, float(cutoff))
        box = box.lengths
    box = np.asarray(box, dtype=float)
    if cutoff >= 0.5 * box.min():
        raise ValueError(f"cutoff {cutoff:g} must be below half the box side {box.min():g}")
    tree = cKDTree(pos, boxsize=box)
    pairs = tree.query_pairs(cutoff, output_type="ndarray")
    if len(pairs) == 0:
        empty = np.zeros(0, dtype=np.intp)
        return empty, empty, np.zeros((0, pos.shape[1])), np.zeros(0)
    i, j = pairs[:, 0], pairs[:, 1]
    swap = i > j
    i, j = np.where(swap, j, i), np.where(swap, i, j)
    dvec = pos[i] - pos[j]
    dvec -= box * np.round(dvec / box)
    dist = np.sqrt(np.einsum("ij,ij->i", dvec, dvec))
    return i, j, dvec, dist


#: Particles per block of :func:`pair_distances`: the pairs of one block are held at a time.
PAIR_BLOCK = 32768


def pair_distances(pos, box, cutoff, block=PAIR_BLOCK):
    """The pairs i < j closer than ``cutoff``, block by block: yields (i, j, dist) for the
    pairs of ``block`` particles at a time, so that the memory is that of one block's pairs
    (the contacts' cutoff has a few pairs per particle, g(xi)'s tens).  ``box`` as for
    :func:`find_pairs` (a box other than orthogonal and periodic: one block)."""
    pos = np.asarray(pos, dtype=float)
    lengths = box.lengths if isinstance(box, Cell) and box.orthogonal_periodic else box
    if isinstance(lengths, Cell):
        i, j, _dvec, dist = find_pairs(pos, box, cutoff)
        yield i, j, dist
        return
    lengths = np.asarray(lengths, dtype=float)
    if cutoff >= 0.5 * lengths.min():
        raise ValueError(f"cutoff {cutoff:g} must be below half the box side {lengths.min():g}")
    tree = cKDTree(pos, boxsize=lengths)
    for start in range(0, len(pos), block):
        part = cKDTree(pos[start : start + block], boxsize=lengths)
        m = part.sparse_distance_matrix(tree, cutoff, output_type="ndarray")
        i = m["i"].astype(np.intp) + start
        keep = i < m["j"]
        yield i[keep], m["j"][keep].astype(np.intp), m["v"][keep]


def _find_pairs_cell(pos, cell: Cell, cutoff):
    """:func:`find_pairs` in a box with non-periodic axes or tilted edges: the periodic images
    within ``cutoff`` of a face (a distance measured normal to the face) are added as ghosts,
    shifted by the edge vectors, and a tree without periodicity finds the pairs."""
    n, d = pos.shape
    per = np.array(cell.periodic, bool)
    widths = cell.widths
    if np.any(per & (cutoff >= 0.5 * widths)):
        raise ValueError(f"cutoff {cutoff:g} must be below half the box width {widths[per].min():g} of a periodic axis")
    frac = pos @ np.linalg.inv(cell.matrix).T
    reach = cutoff / widths  # the cutoff in fractions of each axis
    points, source = [pos], [np.arange(n)]
    axes = np.nonzero(per)[0]
    for shift in itertools.product((-1, 0, 1), repeat=len(axes)):
        if not any(shift):
            continue
        near = np.ones(n, dtype=bool)
        vector = np.zeros(d)
        for k, m in zip(axes, shift):
            if m == 1:  # the image one edge further sits within reach of the lower face
                near &= frac[:, k] < reach[k]
            elif m == -1:
                near &= frac[:, k] >= 1.0 - reach[k]
            vector[k] = m
        idx = np.nonzero(near)[0]
        points.append(pos[idx] + cell.matrix @ vector)
        source.append(idx)
    points, source = np.vstack(points), np.concatenate(source)
    pairs = cKDTree(points).query_pairs(cutoff, output_type="ndarray")
    if len(pairs):
        a, b = pairs.min(axis=1), pairs.max(axis=1)
        # a pair with an image appears twice (i with j's image, j with i's): keep i < j
        keep = (a < n) & ((b < n) | (a < source[b]))
        a, b = a[keep], b[keep]
    else:
        a = b = np.zeros(0, dtype=np.intp)
    dvec = points[a] - points[b]
    return a, source[b], dvec, np.sqrt(np.einsum("ij,ij->i", dvec, dvec))


def find_contacts(pos, radius, box) -> Contacts:
    """Contacts (overlap > 0) of disks/spheres at ``pos`` (n, d) with radii ``radius`` in ``box``."""
    radius = np.asarray(radius, dtype=float)
    i, j, dvec, dist = find_pairs(pos, box, 2.0 * radius.max())
    overlap = radius[i] + radius[j] - dist
    keep = overlap > 0
    order = np.lexsort((j[keep], i[keep]))
    return Contacts(i[keep][order], j[keep][order], dvec[keep][order], dist[keep][order], overlap[keep][order])


def remove_rattlers(n, i, j, min_contacts=3):
    """Boolean mask of the particles that are *not* rattlers, removing rattlers iteratively.

    A particle with fewer than ``min_contacts`` contacts among the remaining ones is removed;
    this is repeated until no remaining particle has fewer.  Returns (mask, iterations).
    ``min_contacts`` is explicit here (3 = d + 1 for disks; pass 4 for spheres, see
    :func:`rattler_threshold`).
    """
    keep = np.ones(n, dtype=bool)
    iterations = 0
    while True:
        live = keep[i] & keep[j]
        counts = np.bincount(i[live], minlength=n) + np.bincount(j[live], minlength=n)
        new = keep & (counts >= min_contacts)
        iterations += 1
        if np.array_equal(new, keep):
            return keep, iterations
        keep = new


def contact_forces(contacts: Contacts, vel, kn, etan):
    """Normal force magnitudes F_ij = k_n delta - eta_n v_n (repulsive > 0) and v_n."""
    normal = contacts.dvec / contacts.dist[:, None]
    vel = np.asarray(vel, dtype=float)
    vn = np.einsum("ij,ij->i", vel[contacts.i] - vel[contacts.j], normal)
    return kn * contacts.overlap - etan * vn, vn


def contact_number_counts(frame, min_contacts=None, max_z=12, contacts=None):
    """Histogram of contact numbers: (all particles, non-rattlers among themselves), 0..max_z;
    rattlers have fewer than ``min_contacts`` contacts (None: d + 1); ``contacts``: the
    frame's, if already found."""
    if min_contacts is None:
        min_contacts = rattler_threshold(frame.dim)
    c = contacts if contacts is not None else find_contacts(frame.pos, frame.radius, frame.space)
    per_disk = np.bincount(c.i, minlength=frame.n) + np.bincount(c.j, minlength=frame.n)
    keep, _ = remove_rattlers(frame.n, c.i, c.j, min_contacts)
    live = keep[c.i] & keep[c.j]
    backbone = np.bincount(c.i[live], minlength=frame.n) + np.bincount(c.j[live], minlength=frame.n)
    bins = np.arange(max_z + 2)
    return (
        np.histogram(np.minimum(per_disk, max_z), bins)[0].tolist(),
        np.histogram(np.minimum(backbone[keep], max_z), bins)[0].tolist(),
    )


def kinetic_energy(mass, vel) -> float:
    """K = sum m |v|^2 / 2 [m_u l_u^2/t_u^2]."""
    return float(0.5 * np.sum(np.asarray(mass) * np.sum(np.asarray(vel) ** 2, axis=1)))


def network_kinetic_energy(frame, contacts: Contacts | None = None) -> tuple[float, int]:
    """The kinetic energy of a frame's non-rattlers (rattlers removed iteratively, fewer than
    d + 1 contacts) [m_u l_u^2/t_u^2], and how many they are; ``contacts``: the frame's, if
    already found."""
    c = contacts if contacts is not None else find_contacts(frame.pos, frame.radius, frame.space)
    backbone, _ = remove_rattlers(frame.n, c.i, c.j, rattler_threshold(frame.dim))
    k_each = 0.5 * np.asarray(frame.mass) * np.sum(np.asarray(frame.vel) ** 2, axis=1)
    return float(np.sum(k_each[backbone])), int(np.count_nonzero(backbone))


def elastic_energy(contacts: Contacts, kn) -> float:
    """U = sum k_n delta^2 / 2 over the contacts."""
    return float(0.5 * kn * np.sum(contacts.overlap**2))


def contact_statistics(
    frame: Frame, kn: float, etan: float, min_contacts: int | None = None, contacts: Contacts | None = None
) -> dict:
    """Static statistics of one frame, rattlers excluded where the paper excludes them.

    ``min_contacts``: particles with fewer contacts are rattlers; None (default) means
    d + 1 from ``frame.dim`` (3 in 2D, the paper's; 4 in 3D); an explicit value is used as
    given.  ``contacts``: the frame's contacts if already found (:func:`find_contacts`).

    Returns a dict: n, phi, dim, z_iso (= 2d), min_contacts (the threshold used),
    n_contacts_all, n_rattlers, rattler_fraction, rattler_iterations, n_backbone
    (non-rattlers), n_contacts (among non-rattlers), z (= 2 n_contacts / n_backbone),
    mean_overlap, max_overlap [l_u], pressure (sum r F / V over the non-rattler network: the
    paper's p in 2D), pressure_all and pressure_elastic_all (the same over all contacts; the
    second without the viscous term), pressure_virial and pressure_virial_all (sum r F /
    (d V), the standard virial pressure P = pressure / d, non-rattlers and all contacts),
    K, U, K_over_U.
    """
    dim = frame.dim
    if min_contacts is None:
        min_contacts = rattler_threshold(dim)
    if contacts is None:
        contacts = find_contacts(frame.pos, frame.radius, frame.space)
    force, _vn = contact_forces(contacts, frame.vel, kn, etan)
    keep, iterations = remove_rattlers(frame.n, contacts.i, contacts.j, min_contacts)
    backbone = keep[contacts.i] & keep[contacts.j]
    n_backbone = int(keep.sum())
    overlaps = contacts.overlap[backbone]
    volume = frame.volume
    K = kinetic_energy(frame.mass, frame.vel)
    U = elastic_energy(contacts, kn)
    virial = contacts.dist * force
    return {
        "n": frame.n,
        "phi": frame.phi,
        "dim": dim,
        "z_iso": isostatic_z(dim),
        "min_contacts": int(min_contacts),
        "n_contacts_all": len(contacts),
        "n_rattlers": frame.n - n_backbone,
        "rattler_fraction": (frame.n - n_backbone) / frame.n,
        "rattler_iterations": iterations,
        "n_backbone": n_backbone,
        "n_contacts": int(backbone.sum()),
        "z": 2.0 * backbone.sum() / n_backbone if n_backbone else 0.0,
        "mean_overlap": float(overlaps.mean()) if len(overlaps) else 0.0,
        "max_overlap": float(overlaps.max()) if len(overlaps) else 0.0,
        "pressure": float(np.sum(contacts.dist[backbone] * force[backbone]) / volume),
        "pressure_all": float(np.sum(contacts.dist * force) / volume),
        "pressure_elastic_all": float(np.sum(contacts.dist * kn * contacts.overlap) / volume),
        "pressure_virial": float(np.sum(virial[backbone]) / (dim * volume)),
        "pressure_virial_all": float(np.sum(virial) / (dim * volume)),
        "K": K,
        "U": U,
        "K_over_U": K / U if U > 0 else float("inf"),
    }


class ContactStatistics(DumpAnalysis, AnalysisBase):
    """Contact statistics of every frame of a dump (one row per frame in ``results``).

    Parameters
    ----------
    universe : MDAnalysis.Universe
        From :func:`analysis.core.dumps.open_dump`.
    kn, etan : float
        Contact law constants k_n [m_u/t_u^2] and eta_n [m_u/t_u] of the run.
    min_contacts : int or None
        Particles with fewer contacts are rattlers; None (default): d + 1 from each frame's
        dimension (3 for disks, as in the paper; 4 for spheres).

    Attributes
    ----------
    results.<key> : numpy.ndarray
        One entry per analysed frame for every key of :func:`contact_statistics`, plus
        ``step``.
    """

    def __init__(self, universe, kn, etan, min_contacts=None, **kwargs):
        super().__init__(universe.trajectory, **kwargs)
        self._universe = universe
        self._path = getattr(universe, "dump_path", "dump")
        self.kn, self.etan = float(kn), float(etan)
        self.min_contacts = None if min_contacts is None else int(min_contacts)

    def _single_frame(self):
        frame = self._current_frame()
        row = contact_statistics(frame, self.kn, self.etan, self.min_contacts)
        row["step"] = frame.step
        self._rows.append(row)

    def _conclude(self):
        for key in self._rows[0] if self._rows else []:
            self.results[key] = np.array([row[key] for row in self._rows])
