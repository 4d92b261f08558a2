"""The analysis of a stored packing against its stored reference statistics.

``tests/data/packing-128.lammpstrj`` is the final dump of a 128-disk packing near jamming
(38 rattlers, removed over 7 passes); ``packing-128.json`` holds its statistics computed by
the brute-force reference (tests/builders.py), made once by ``tests/data/make_reference.py``.
The test reads only files: it checks the analysis whatever LAMMPS is installed.
"""

import json
from pathlib import Path

import numpy as np
import pytest

from analysis.run.contacts import ContactStatistics, contact_statistics, find_contacts, remove_rattlers
from analysis.core.dumps import frame_data, open_dump

DATA = Path(__file__).resolve().parent / "data"


@pytest.fixture(scope="module")
def stored():
    dump = DATA / "packing-128.lammpstrj"
    u = open_dump(dump)
    frame = frame_data(u.trajectory[-1], dump, types=u.atoms.types, trajectory=u.trajectory)
    ref = json.loads((DATA / "packing-128.json").read_text())
    return u, frame, ref["expected"], ref["made_by"]


def test_backbone_statistics_equal_the_stored_reference(stored):
    _u, f, expected, made_by = stored
    s = contact_statistics(f, made_by["kn"], made_by["etan"])
    assert s["n_contacts_all"] == expected["n_contacts_all"]
    assert s["n_contacts"] == expected["n_contacts"]
    assert s["rattler_iterations"] == expected["passes"]
    for key in ("z", "mean_overlap", "max_overlap", "pressure"):
        assert s[key] == pytest.approx(expected[key], rel=1e-10), key


def test_rattlers_are_the_stored_ones(stored):
    _u, f, expected, _ = stored
    c = find_contacts(f.pos, f.radius, f.box)
    keep, _ = remove_rattlers(f.n, c.i, c.j)
    assert sorted(int(i) for i in f.ids[~keep]) == expected["rattler_ids"]


def test_the_analysis_class_reads_the_same_from_the_dump(stored):
    u, _f, expected, made_by = stored
    res = ContactStatistics(u, made_by["kn"], made_by["etan"]).run().results
    assert res.z[-1] == pytest.approx(expected["z"], rel=1e-10)
    assert res.pressure[-1] == pytest.approx(expected["pressure"], rel=1e-10)
    assert np.isfinite(res.mean_overlap).all()


def test_the_resolved_peak_is_looked_for_over_the_whole_contact_peak(stored):
    # the contact peak of g(xi) sits just below xi = 1 (here at 1 - 7.6e-3, a loose packing
    # with large overlaps): the resolved g_+ of the analysis class is the maximum over xi up
    # to 1.2, past the peak's far side, computed here with that range written out
    from analysis.run.contacts import find_contacts, remove_rattlers
    from analysis.run.rdf import ScaledRDF, first_peak, resolved_bin_width, scaled_rdf

    u, f, _, _ = stored
    res = ScaledRDF(u).run(start=-1).results
    c = find_contacts(f.pos, f.radius, f.box)
    keep, _ = remove_rattlers(f.n, c.i, c.j)
    width = resolved_bin_width(c, keep, f.radius, cap=1e-3)
    g_plus, xi_plus = first_peak(*scaled_rdf(f.pos, f.radius, f.box, keep, width, 1.2))
    assert 0.98 < xi_plus < 1.0
    assert res.g_plus_resolved == pytest.approx(g_plus, rel=1e-12)


def test_the_fixed_bin_g_plus_by_brute_force(stored):
    # Eq. 8's g(xi) by hand, over all pairs of non-rattlers (minimum image), in bins of the
    # stated 1e-3: counts over the ideal-gas count pi ((k+1)^2 - k^2) w^2 (r_i + r_j)^2 / A
    from analysis.run.contacts import find_contacts, remove_rattlers
    from analysis.run.rdf import ScaledRDF

    u, f, _, _ = stored
    c = find_contacts(f.pos, f.radius, f.box)
    keep, _ = remove_rattlers(f.n, c.i, c.j)
    pos, rad = f.pos[keep], f.radius[keep]
    w, area = 1e-3, float(np.prod(f.box))
    d = pos[:, None, :] - pos[None, :, :]
    d -= f.box * np.round(d / f.box)
    i, j = np.triu_indices(len(pos), 1)
    s = rad[i] + rad[j]
    xi = np.sqrt((d[i, j] ** 2).sum(axis=1)) / s
    k = np.floor(xi / w).astype(int)
    best = 0.0
    for b in range(int(0.8 / w), int(1.2 / w)):
        ideal = np.pi * ((b + 1) ** 2 - b**2) * w**2 * np.sum(s**2) / area
        best = max(best, np.count_nonzero(k == b) / ideal)
    res = ScaledRDF(u).run(start=-1).results
    assert res.bin_width == w and res.g_plus == pytest.approx(best, rel=1e-9)
