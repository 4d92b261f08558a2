"""Bond-orientational order psi_6 of a 2D disk packing, to recognise a crystallised packing.

Monodisperse disks crystallise readily in 2D (the reason the paper uses a 1:1.4 bidisperse
mixture); this module measures the hexatic order of a frame so that a packing which has
crystallised is flagged rather than analysed as an amorphous one.

Definitions (lengths in l_u, everything else dimensionless):

* neighbours are the Voronoi neighbours in the periodic L_x x L_y box: disks i and j are
  neighbours when their Voronoi cells share an edge of length l_ij > 0
  (:func:`voronoi_neighbours`);
* psi_6,i = sum_j w_ij exp(6 i theta_ij) / sum_j w_ij, theta_ij the angle of the bond
  x_j - x_i (minimum image) with the x axis; w_ij = l_ij (Mickel et al., J. Chem. Phys.
  138, 044501 (2013): the Minkowski weighting makes psi_6 a continuous function of the
  positions, a neighbour sharing a vanishing edge has a vanishing weight) or w_ij = 1
  (:func:`psi6`);
* psi6_local = < |psi_6,i| >, psi6_global = | < psi_6,i > | over the n disks, and the
  fraction of disks with |psi_6,i| > :data:`CRYSTALLINE_PSI6` (:func:`order_statistics`).

The tessellation is the ordinary (not the radical/Laguerre) Voronoi tessellation of the disk
centres, whatever the radii: psi_6 is a test for crystallisation, which concerns
monodisperse (or nearly so) packings, for which both tessellations coincide.

freud is not used: the project's design card lists numpy, scipy and MDAnalysis only, and freud
keeps positions in float32 while every analysis of this package works in float64.
"""

from __future__ import annotations

import numpy as np
from MDAnalysis.analysis.base import AnalysisBase
from scipy.spatial import Voronoi

from analysis.core.dumps import DumpAnalysis, DumpError

__all__ = [
    "Neighbours",
    "voronoi_neighbours",
    "psi6",
    "order_statistics",
    "BondOrder",
    "CRYSTALLINE_PSI6",
    "CRYSTALLISED_PSI6_GLOBAL",
    "CRYSTALLISED_FRACTION",
    "EDGE_TOLERANCE",
]

#: A disk is crystalline when |psi_6,i| exceeds this.  0.7 is a customary cut in studies of
#: 2D colloidal and granular crystallisation; it lies above the mean local order of a
#: disordered packing (psi6_local = 0.43 for uniformly random points, 0.49 for the stored
#: 128-disk bidisperse jammed packing of tests/data) and below that of a disk in a crystal
#: with thermal or jamming disorder (|psi_6,i| > 0.9).  The tail of a disordered packing
#: still passes it (10-14 % of random points, 27 % of the jammed packing): the fraction is
#: a descriptor; a packing is flagged by :data:`CRYSTALLISED_PSI6_GLOBAL` or by
#: :data:`CRYSTALLISED_FRACTION`.
CRYSTALLINE_PSI6 = 0.7

#: A packing is crystallised when psi6_global exceeds this.  Without long-range orientational
#: order the phases of psi_6,i are random beyond a few diameters, so psi6_global ~
#: (<|psi_6,i|^2> / N_eff)^(1/2) with N_eff the number of independent regions: ~N^-1/2, i.e.
#: 0.013 on average for N = 1024 random points (0.003-0.036 over ten seeds), 0.06 for the
#: 128-disk jammed packing, and ~0.3 for ten large differently oriented crystal grains,
#: whereas a single crystal (one orientation over the box) has psi6_global close to its
#: psi6_local, above 0.7.  0.45 sits far from both.
CRYSTALLISED_PSI6_GLOBAL = 0.45

#: A packing is also crystallised when more than this fraction of its disks is crystalline
#: (:data:`CRYSTALLINE_PSI6`): a polycrystal, whose grains of different orientation cancel in
#: psi6_global.  Disordered packings have 10-27 % (above); two monodisperse N = 256 packings
#: grown at g_r = 1e-2 to phi = 0.86 had 81 % and 79 % with psi6_global 0.20 and 0.85, so the
#: global test alone missed the first.
CRYSTALLISED_FRACTION = 0.5

#: Voronoi edges shorter than this fraction of the mean spacing sqrt(L_x L_y / n) are
#: degenerate (cocircular points, e.g. the square lattice): the two cells meet at a vertex,
#: the disks are not neighbours.
EDGE_TOLERANCE = 1e-10


class Neighbours:
    """Voronoi neighbour pairs of a periodic 2D tessellation, one row per shared edge.

    Attributes
    ----------
    i, j : numpy.ndarray of int, (m,)
        Disk indices, i <= j (i == j only when a cell borders its own periodic image,
        which happens in a box a few disks wide).
    bond : numpy.ndarray of float, (m, 2)
        x_j' - x_i [l_u], x_j' the image of j whose cell shares the edge: the minimum-image
        bond whenever |bond| < L/2 (always so for a packing of more than a handful of disks).
    edge : numpy.ndarray of float, (m,)
        Length l_ij of the shared Voronoi edge [l_u].
    n : int
        Number of disks.
    """

    def __init__(self, i, j, bond, edge, n):
        self.i, self.j, self.bond, self.edge, self.n = i, j, bond, edge, int(n)

    def __len__(self):
        return len(self.i)

    def counts(self):
        """Number of Voronoi neighbours (edges of the cell) of every disk, (n,) int."""
        return np.bincount(self.i, minlength=self.n) + np.bincount(self.j, minlength=self.n)

    def lists(self):
        """Per-disk sorted lists of neighbour indices (a neighbour across two edges twice)."""
        out = [[] for _ in range(self.n)]
        for a, b in zip(self.i.tolist(), self.j.tolist()):
            out[a].append(b)
            out[b].append(a)
        return [sorted(x) for x in out]


def _check_2d(pos, box):
    pos = np.asarray(pos, dtype=np.float64)
    box = np.asarray(box, dtype=np.float64)
    if pos.ndim != 2 or pos.shape[1] != 2 or box.shape != (2,):
        dim = pos.shape[1] if pos.ndim == 2 else pos.ndim
        raise ValueError(
            f"psi_6 is defined for 2D packings; got positions of dimension {dim} and a box of shape {box.shape}"
        )
    if len(pos) == 0:
        raise ValueError("no disks")
    if np.any(box <= 0) or not np.all(np.isfinite(pos)):
        raise ValueError("box sides must be positive and positions finite")
    if np.any(pos < 0) or np.any(pos >= box):  # the images below assume [0, L)
        pos = np.mod(pos, box)
        pos[pos >= box] = 0.0
    return pos, box


def _padded(pos, box, margin):
    """Points and periodic images within ``margin`` of the box: (points, original index)."""
    n = len(pos)
    k = int(np.ceil(margin / box.min()))
    shifts = np.array(
        [(a, b) for a in range(-k, k + 1) for b in range(-k, k + 1) if (a, b) != (0, 0)], dtype=np.float64
    )
    images = (pos[None, :, :] + shifts[:, None, :] * box).reshape(-1, 2)
    index = np.tile(np.arange(n), len(shifts))
    inside = np.all((images >= -margin) & (images < box + margin), axis=1)
    return np.vstack([pos, images[inside]]), np.concatenate([np.arange(n), index[inside]])


def voronoi_neighbours(pos, box, tol=EDGE_TOLERANCE) -> Neighbours:
    """Voronoi neighbours of every disk in the periodic box, with the shared edge lengths.

    The Voronoi tessellation of the points plus their periodic images within a margin of
    the box is computed with :class:`scipy.spatial.Voronoi` (Qhull).  The margin is
    enlarged until the cell of every original point is exact: each vertex v of the cell of
    x_i is the centre of an empty circle of radius |v - x_i| through its generators, and
    when that circle lies inside the padded region (where every image is present) no
    missing image can fall inside it.

    Parameters
    ----------
    pos : array_like, (n, 2)
        Disk centres [l_u] in [0, L_x) x [0, L_y).
    box : array_like, (2,)
        Side lengths (L_x, L_y) [l_u] of the periodic box.
    tol : float
        Edges shorter than ``tol * sqrt(L_x L_y / n)`` are degenerate (cocircular points)
        and dropped: the two cells meet at a vertex only.

    Returns
    -------
    Neighbours
        One row per shared edge, i <= j, in float64.  In a periodic box the tessellation
        of a torus obeys Euler's relation: the mean number of neighbours is exactly 6 for
        points in general position (fewer when degenerate edges are dropped, e.g. 4 on a
        square lattice).
    """
    pos, box = _check_2d(pos, box)
    n = len(pos)
    spacing = np.sqrt(np.prod(box) / n)
    margin = min(4.0 * spacing, 0.5 * box.max())
    for _attempt in range(12):
        points, index = _padded(pos, box, margin)
        vor = Voronoi(points)
        rp = vor.ridge_points
        rv = np.asarray(vor.ridge_vertices, dtype=np.intp)  # 2D: two vertices per ridge
        own = (rp < n).any(axis=1)
        rp, rv = rp[own], rv[own]
        if not np.any(rv < 0):
            # directed (original -> other) edges; every vertex of an original cell is an end
            # of one of these ridges
            src = np.concatenate([rp[:, 0], rp[:, 1]])
            dst = np.concatenate([rp[:, 1], rp[:, 0]])
            verts = np.concatenate([rv, rv])
            keep = src < n
            src, dst, verts = src[keep], dst[keep], verts[keep]
            v = vor.vertices[verts]  # (m, 2 vertices, 2 coordinates)
            radius = np.linalg.norm(v - points[src][:, None, :], axis=2)[..., None]
            if np.all((v - radius > -margin) & (v + radius < box + margin)):
                break
        margin *= 2.0
    else:  # pragma: no cover - would need a pathological configuration
        raise RuntimeError("the periodic Voronoi tessellation did not converge")
    bond = points[dst] - points[src]
    edge = np.linalg.norm(v[:, 1] - v[:, 0], axis=1)
    i, j = src, index[dst]
    # one row per physical edge: i < j, or a cell bordering its own image seen from one side
    # (bond lexicographically positive)
    own_image = (i == j) & ((bond[:, 0] > 0) | ((bond[:, 0] == 0) & (bond[:, 1] > 0)))
    keep = ((i < j) | own_image) & (edge > tol * spacing)
    i, j, bond, edge = i[keep], j[keep], bond[keep], edge[keep]
    order = np.lexsort((bond[:, 1], bond[:, 0], j, i))
    return Neighbours(i[order], j[order], bond[order], edge[order], n)


def psi6(pos, box, weighted=True, neighbours: Neighbours | None = None) -> np.ndarray:
    """Per-disk bond-orientational order psi_6,i over the Voronoi neighbours.

    psi_6,i = sum_j w_ij exp(6 i theta_ij) / sum_j w_ij, theta_ij the angle of the bond
    x_j - x_i with the x axis.

    Parameters
    ----------
    pos : array_like, (n, 2)
        Disk centres [l_u] in [0, L).
    box : array_like, (2,)
        Periodic box side lengths [l_u].
    weighted : bool
        w_ij = length of the shared Voronoi edge (Mickel et al. 2013; continuous in the
        positions) if True, w_ij = 1 (every Voronoi neighbour counts the same) if False.
    neighbours : Neighbours, optional
        From :func:`voronoi_neighbours` of the same positions (computed when not given).

    Returns
    -------
    numpy.ndarray of complex128, (n,)
        psi_6,i; |psi_6,i| = 1 for a disk with six neighbours at 60 degrees (perfect
        triangular lattice), 0 on a square lattice.
    """
    pos, box = _check_2d(pos, box)
    nb = voronoi_neighbours(pos, box) if neighbours is None else neighbours
    n = len(pos)
    z = np.exp(6j * np.arctan2(nb.bond[:, 1], nb.bond[:, 0]))  # the same for j -> i (6 pi)
    w = nb.edge if weighted else np.ones(len(nb))
    wz = w * z
    num = (
        np.bincount(nb.i, wz.real, n)
        + np.bincount(nb.j, wz.real, n)
        + 1j * (np.bincount(nb.i, wz.imag, n) + np.bincount(nb.j, wz.imag, n))
    )
    den = np.bincount(nb.i, w, n) + np.bincount(nb.j, w, n)
    return num / den


def order_statistics(pos, box, weighted=True) -> dict:
    """Hexatic order of one 2D frame.

    Parameters
    ----------
    pos : array_like, (n, 2)
        Disk centres [l_u] in [0, L).
    box : array_like, (2,)
        Periodic box side lengths [l_u].
    weighted : bool
        Edge-length (Mickel) weighting of :func:`psi6`.

    Returns
    -------
    dict
        ``psi6_local``: mean over disks of |psi_6,i|; ``psi6_global``: |mean over disks of
        psi_6,i| (0 <= psi6_global <= psi6_local <= 1); ``crystalline_fraction``: fraction of
        disks with |psi_6,i| > :data:`CRYSTALLINE_PSI6`; ``crystallised``: psi6_global >
        :data:`CRYSTALLISED_PSI6_GLOBAL` (one crystal) or crystalline_fraction >
        :data:`CRYSTALLISED_FRACTION` (a polycrystal).
    """
    values = psi6(pos, box, weighted=weighted)
    modulus = np.abs(values)
    glob = float(np.abs(values.mean()))
    fraction = float(np.mean(modulus > CRYSTALLINE_PSI6))
    return {
        "psi6_local": float(modulus.mean()),
        "psi6_global": glob,
        "crystalline_fraction": fraction,
        "crystallised": bool(glob > CRYSTALLISED_PSI6_GLOBAL or fraction > CRYSTALLISED_FRACTION),
    }


class BondOrder(DumpAnalysis, AnalysisBase):
    """Bond-orientational order psi_6 of every frame of a 2D dump (one row per frame).

    Parameters
    ----------
    universe : MDAnalysis.Universe
        From :func:`analysis.core.dumps.open_dump`.
    weighted : bool
        Edge-length (Mickel) weighting of :func:`psi6`.

    Attributes
    ----------
    results.<key> : numpy.ndarray
        One entry per analysed frame for every key of :func:`order_statistics`, plus
        ``step``.

    Raises
    ------
    DumpError (a ValueError)
        On a 3D frame (psi_6 is a 2D order parameter), naming the file, the frame and the
        dimension; on the faults :func:`analysis.core.dumps.frame_data` refuses.
    """

    def __init__(self, universe, weighted=True, **kwargs):
        super().__init__(universe.trajectory, **kwargs)
        self._universe = universe
        self._path = getattr(universe, "dump_path", "dump")
        self.weighted = bool(weighted)

    def _single_frame(self):
        frame = self._current_frame()
        if frame.dim != 2:
            raise DumpError(
                f"{self._path}: frame {self._ts.frame} (step {frame.step}): "
                f"BondOrder needs a 2D packing, the frame is {frame.dim}D"
            )
        row = order_statistics(frame.pos, frame.box, weighted=self.weighted)
        row["step"] = frame.step
        self._rows.append(row)

    def _conclude(self):
        for key in self._rows[0] if self._rows else []:
            self.results[key] = np.array([row[key] for row in self._rows])
