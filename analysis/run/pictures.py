"""Pictures of a packing: disks to scale, rattlers marked, force chains, contact numbers."""

from __future__ import annotations

import numpy as np
from matplotlib.collections import EllipseCollection, LineCollection

from analysis.core.plotting import save_png, subplots
from analysis.run.contacts import contact_forces, contact_number_counts, find_contacts, remove_rattlers

__all__ = ["packing_figure", "contact_number_counts"]


def _segments(pos, dvec, i, box):
    """Force-chain segments from disk j's centre towards i (minimum image); a chain that
    crosses the boundary is drawn from both sides."""
    start_i = pos[i]
    end_i = start_i - dvec
    segs = [np.stack([start_i, end_i], axis=1)]
    wrapped = np.mod(end_i, box)
    crossing = np.any(np.abs(wrapped - end_i) > 1e-12, axis=1)
    if crossing.any():
        segs.append(np.stack([wrapped[crossing], wrapped[crossing] + dvec[crossing]], axis=1))
    return segs, crossing


def packing_figure(frame, kn, etan, path, title="", min_contacts=3, contacts=None):
    """Draw ``frame`` (2D, an orthogonal box) to ``path``: disks to scale (rattlers in orange),
    force chains between centres with line width proportional to the normal contact force
    (``contacts``: the frame's, if already found)."""
    c = contacts if contacts is not None else find_contacts(frame.pos, frame.radius, frame.space)
    force, _ = contact_forces(c, frame.vel, kn, etan)
    keep, _ = remove_rattlers(frame.n, c.i, c.j, min_contacts)
    size = 6.0
    fig, ax = subplots(figsize=(size, size * frame.box[1] / frame.box[0]))
    colors = np.where(keep, "#c6d4e6", "#f0a050")
    ax.add_collection(
        EllipseCollection(
            2 * frame.radius,
            2 * frame.radius,
            0,
            units="xy",
            offsets=frame.pos,
            offset_transform=ax.transData,
            facecolors=colors,
            edgecolors="#607080",
            linewidths=0.3,
        )
    )
    if len(c):
        fmax = max(np.abs(force).max(), 1e-300)
        segs, crossing = _segments(frame.pos, c.dvec, c.i, frame.box)
        widths = 0.15 + 3.0 * np.abs(force) / fmax
        lines = np.concatenate(segs)
        w = np.concatenate([widths, widths[crossing]]) if len(segs) > 1 else widths
        ax.add_collection(LineCollection(lines, linewidths=w, colors="#b02020"))
    ax.set_xlim(0, frame.box[0])
    ax.set_ylim(0, frame.box[1])
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    ax.set_title(title or f"phi = {frame.phi:.4f}: force chains (width ~ force), rattlers orange", fontsize=9)
    save_png(fig, path, dpi=100, bbox_inches="tight")
    return path
