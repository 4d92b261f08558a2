"""Radial distribution function of the scaled distance xi = r_ij / (r_i + r_j).

For a bidisperse packing the ordinary g(r) has three first peaks (sigma_S, sigma_L and their
mean); in xi all contacts sit at xi <= 1 and the first peak g_+ is a single one near xi = 1.

Normalisation: the ideal-gas count of pairs with xi in [a, b) is
pi (b^2 - a^2) / A * sum_{i<j} (r_i + r_j)^2 in 2D (4 pi/3 (b^3 - a^3) / V * sum (r_i + r_j)^3
in 3D), so an uncorrelated configuration has g = 1.
The height of the first peak depends on the bin width once the contact peak (width about the
mean scaled overlap <delta/(r_i + r_j)>) is narrower than a bin: a fixed bin then caps g_+ at
(number of contacts)/(bin) and hides its divergence.  So g_+ is also measured *resolved*, with
a bin RESOLVE_BINS times narrower than the mean scaled overlap of the non-rattlers (never wider
than the fixed bin); both, and both bin widths, are recorded.
"""

from __future__ import annotations

from math import comb

import numpy as np
from MDAnalysis.analysis.base import AnalysisBase

from analysis.run.contacts import find_contacts, pair_distances, rattler_threshold, remove_rattlers
from analysis.core.dumps import DumpAnalysis, ball_volume, box_volume, frame_data
from analysis.core.physics import RDF_XI_MAX

__all__ = [
    "scaled_rdf",
    "scaled_rdfs",
    "frame_rdf",
    "first_peak",
    "smoothed_peak",
    "resolved_bin_width",
    "ScaledRDF",
    "DEFAULT_BIN_WIDTH",
    "DEFAULT_XI_MAX",
    "RESOLVE_BINS",
    "SMOOTH_BINS",
]

#: Default bin width of g(xi) (dimensionless).
DEFAULT_BIN_WIDTH = 1.0e-3
#: g(xi) is computed for 0 <= xi < DEFAULT_XI_MAX (analysis.core.physics owns the value: the
#: parameters' check asks it for the smallest box).
DEFAULT_XI_MAX = RDF_XI_MAX
#: Bins per mean scaled overlap for the resolved g_+.
RESOLVE_BINS = 10
#: The resolved g_+ is looked for in xi < PEAK_XI_MAX (the contact peak sits at xi <= 1).
PEAK_XI_MAX = 1.2
#: The smoothed g_+: the resolved histogram smoothed by a Gaussian of this many bins (standard
#: deviation) before its maximum is taken.  The maximum of narrow bins is biased high by
#: their counting noise; the smoothed one is not, but is biased low by the kernel's width
#: (0.3 of the mean scaled overlap): the two bracket the peak's height.
SMOOTH_BINS = 3.0


def resolved_bin_width(contacts, keep, radius, cap):
    """Bin width RESOLVE_BINS times below the mean scaled overlap delta/(r_i + r_j) of the
    contacts among the disks ``keep`` (non-rattlers), at most ``cap``."""
    inside = keep[contacts.i] & keep[contacts.j]
    if not inside.any():
        return cap
    scaled = contacts.overlap[inside] / (radius[contacts.i[inside]] + radius[contacts.j[inside]])
    return float(min(cap, scaled.mean() / RESOLVE_BINS))


def scaled_rdf(pos, radius, box, mask=None, bin_width=DEFAULT_BIN_WIDTH, xi_max=DEFAULT_XI_MAX):
    """g(xi) of the disks selected by ``mask`` (all when None): (bin centres, g)."""
    return scaled_rdfs(pos, radius, box, mask, [(bin_width, xi_max)])[0]


def scaled_rdfs(pos, radius, box, mask=None, bins=((DEFAULT_BIN_WIDTH, DEFAULT_XI_MAX),)):
    """g(xi) with several binnings ``bins`` ((bin width, xi_max), ...) from one pass over the
    pairs: [(bin centres, g), ...]."""
    pos = np.asarray(pos, dtype=float)
    radius = np.asarray(radius, dtype=float)
    if mask is not None:
        pos, radius = pos[mask], radius[mask]
    n = len(radius)
    edges = [np.arange(0.0, xi_max + 0.5 * width, width) for width, xi_max in bins]
    counts = [np.zeros(len(e) - 1) for e in edges]
    if n >= 2:
        reach = max(e[-1] for e in edges)
        for i, j, dist in pair_distances(pos, box, reach * 2.0 * radius.max()):
            xi = dist / (radius[i] + radius[j])
            for c, e in zip(counts, edges):
                c += np.histogram(xi[xi < e[-1]], bins=e)[0]
    return [
        (0.5 * (e[1:] + e[:-1]), _normalised(c, e, pos, radius, box) if n >= 2 else np.zeros(len(e) - 1))
        for c, e in zip(counts, edges)
    ]


def _normalised(counts, edges, pos, radius, box):
    """Pair counts per bin of xi over the ideal-gas count (module docs)."""
    dim = pos.shape[1]
    # sum_{i<j} (r_i + r_j)^d = (sum_{i,j} (r_i + r_j)^d - sum_i (2 r_i)^d) / 2, binomially
    power_sums = [np.sum(radius**k) for k in range(dim + 1)]
    all_pairs = sum(comb(dim, k) * power_sums[k] * power_sums[dim - k] for k in range(dim + 1))
    pair_sd = 0.5 * (all_pairs - 2**dim * power_sums[dim])
    shell = ball_volume(edges[1:], dim) - ball_volume(edges[:-1], dim)
    ideal = shell * pair_sd / box_volume(box)
    return counts / ideal


def frame_rdf(frame, bin_width=DEFAULT_BIN_WIDTH, xi_max=DEFAULT_XI_MAX, exclude_rattlers=True, contacts=None) -> dict:
    """g(xi) of one frame, rattlers excluded, and its resolved and smoothed first peaks.

    ``contacts``: the frame's contacts if already found.  Returns ``xi``, ``g`` (bins of
    ``bin_width`` up to ``xi_max``), ``g_plus_resolved``, ``g_plus_smoothed`` and
    ``bin_width_resolved`` (:func:`resolved_bin_width`).  Raises ValueError when the box is
    narrower than twice xi_max times the largest diameter along a periodic axis.
    """
    c = contacts if contacts is not None else find_contacts(frame.pos, frame.radius, frame.space)
    mask = None
    if exclude_rattlers:
        # the same backbone as z, p and <delta>: fewer than d + 1 contacts is a rattler
        mask, _ = remove_rattlers(frame.n, c.i, c.j, rattler_threshold(frame.dim))
    keep = mask if mask is not None else np.ones(frame.n, dtype=bool)
    width = resolved_bin_width(c, keep, frame.radius, bin_width)
    (xi, g), (xi_r, g_r) = scaled_rdfs(
        frame.pos, frame.radius, frame.space, mask, [(bin_width, xi_max), (width, PEAK_XI_MAX)]
    )
    return {
        "xi": xi,
        "g": g,
        "g_plus_resolved": first_peak(xi_r, g_r)[0],
        "g_plus_smoothed": smoothed_peak(xi_r, g_r),
        "bin_width_resolved": width,
    }


def smoothed_peak(centres, g, bins=SMOOTH_BINS, xi_window=(0.8, 1.2)):
    """Height of the first peak of ``g`` smoothed by a Gaussian kernel of ``bins`` bins
    (standard deviation; the histogram's ends reflected), within ``xi_window``."""
    from scipy.ndimage import gaussian_filter1d

    smooth = gaussian_filter1d(np.asarray(g, float), bins, mode="reflect")
    return first_peak(centres, smooth, xi_window)[0]


def first_peak(centres, g, xi_window=(0.8, 1.2)):
    """Height g_+ and position of the highest bin of g within ``xi_window``."""
    sel = (centres >= xi_window[0]) & (centres <= xi_window[1])
    k = np.argmax(g[sel])
    return float(g[sel][k]), float(centres[sel][k])


class ScaledRDF(DumpAnalysis, AnalysisBase):
    """g(xi) averaged over frames, rattlers excluded, and its first peak g_+.

    Parameters
    ----------
    universe : MDAnalysis.Universe
        From :func:`analysis.core.dumps.open_dump`.
    bin_width : float
        Bin width in xi (dimensionless); g_+ depends on it.
    xi_max : float
        Upper end of the histogram.
    exclude_rattlers : bool
        Remove rattlers (fewer than d + 1 contacts: 3 for disks, 4 for spheres, iteratively)
        before counting pairs.

    Attributes
    ----------
    results.xi, results.g : numpy.ndarray
        Bin centres and g(xi), averaged over the analysed frames.
    results.g_plus, results.xi_plus : float
        Height and position of the first peak of the averaged g.
    results.g_plus_resolved, results.bin_width_resolved : float
        The first peak with a bin resolving the contact peak (:func:`resolved_bin_width`),
        averaged over frames, and the mean of those bin widths.
    results.g_plus_smoothed : float
        The same histogram's peak after a Gaussian smoothing of SMOOTH_BINS bins
        (:func:`smoothed_peak`), averaged over frames.
    """

    def __init__(self, universe, bin_width=DEFAULT_BIN_WIDTH, xi_max=DEFAULT_XI_MAX, exclude_rattlers=True, **kwargs):
        super().__init__(universe.trajectory, **kwargs)
        self._universe = universe
        self._path = getattr(universe, "dump_path", "dump")
        self.bin_width, self.xi_max = float(bin_width), float(xi_max)
        self.exclude_rattlers = exclude_rattlers

    def _prepare(self):
        self._sum = None
        self._frames = 0
        self._resolved = []
        self._smoothed = []
        self._resolved_bins = []

    def _single_frame(self):
        frame = frame_data(
            self._ts, self._path, trajectory=self._trajectory, dim=getattr(self._universe, "dump_dim", None)
        )
        one = frame_rdf(frame, self.bin_width, self.xi_max, self.exclude_rattlers)
        self._resolved.append(one["g_plus_resolved"])
        self._smoothed.append(one["g_plus_smoothed"])
        self._resolved_bins.append(one["bin_width_resolved"])
        self._xi = one["xi"]
        self._sum = one["g"] if self._sum is None else self._sum + one["g"]
        self._frames += 1

    def _conclude(self):
        self.results.xi = self._xi
        self.results.g = self._sum / self._frames
        self.results.g_plus, self.results.xi_plus = first_peak(self.results.xi, self.results.g)
        self.results.bin_width = self.bin_width
        self.results.g_plus_resolved = float(np.mean(self._resolved))
        self.results.g_plus_smoothed = float(np.mean(self._smoothed))
        self.results.bin_width_resolved = float(np.mean(self._resolved_bins))
