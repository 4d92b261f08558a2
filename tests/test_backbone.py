"""The backbone (rattlers removed) of real grown packings against independent computations.

A brute-force pass over all pairs in plain Python (minimum image, iterative rattler removal
with sets) gives the contacts, the rattlers, z, <delta>, delta_m and the virial pressure; LAMMPS
gives the virial and the contact numbers once the rattlers are deleted from the packing.
Both must equal the analysis' own result.
"""

import math
import subprocess

import numpy as np
import pytest

from analysis.core.dumps import frame_data, open_dump
from builders import TINY_RUN, brute_force_backbone, frame_into_lammps
from tests.tools.contact_law import contact_law_commands
from tests.tools.lammps_session import open_lammps
from workflow.run import run_simulation

pytestmark = pytest.mark.lammps

#: A packing close to its jamming point, so that rattlers are many and some are found only
#: after others are removed (several passes).
LOOSE_RUN = {**TINY_RUN, "grow_dump": 0, "phi": 0.855, "N": 128, "seed": 7, "tmax": 0.2}


def _final_frame(run_dir):
    dump = run_dir / "dump.final.lammpstrj"
    u = open_dump(dump)
    return frame_data(u.trajectory[-1], dump, types=u.atoms.types, trajectory=u.trajectory)


@pytest.fixture(scope="module")
def loose_run(tmp_path_factory):
    from analysis.run.run_analysis import analyse_run

    out = tmp_path_factory.mktemp("loose") / "run"
    run_simulation(out, LOOSE_RUN, quiet=True)
    return out, analyse_run(out)


def test_backbone_of_a_grown_packing_equals_brute_force(loose_run):
    out, result = loose_run
    f = _final_frame(out)
    kn, etan = result["params"]["kn"], result["params"]["etan"]
    ref = brute_force_backbone(f, kn, etan)
    s = result["static"]
    # a packing whose rattlers need several passes, some of its contacts theirs
    assert ref["passes"] >= 3 and ref["n_contacts"] < ref["n_contacts_all"]
    assert s["n_rattlers"] == f.n - len(ref["alive"]) and s["rattler_iterations"] == ref["passes"]
    assert s["n_contacts"] == ref["n_contacts"] and s["z"] == pytest.approx(ref["z"], rel=1e-14)
    for key in ("mean_overlap", "max_overlap", "pressure"):
        assert s[key] == pytest.approx(ref[key], rel=1e-10), key


def test_backbone_pressure_equals_lammps_virial_without_rattlers(loose_run):
    """The packing with its rattlers deleted, velocities kept: LAMMPS' virial pressure in 2D
    is sum r.f / (2 L^2), the paper's p is sum r f / L^2, and LAMMPS' contact numbers give z."""
    out, result = loose_run
    f = _final_frame(out)
    kn, etan = result["params"]["kn"], result["params"]["etan"]
    alive = sorted(brute_force_backbone(f, kn, etan)["alive"])
    rattler_ids = [int(f.ids[k]) for k in range(f.n) if k not in set(alive)]
    lmp = open_lammps()
    try:
        frame_into_lammps(lmp, f)
        lmp.command(f"group rattlers id {' '.join(map(str, rattler_ids))}")
        lmp.command("delete_atoms group rattlers")
        for cmd in [
            *contact_law_commands(kn, etan),
            "neighbor 0.1 bin",
            "compute pv all pressure NULL virial",
            "compute c all contact/atom",
            "compute nc all reduce sum c_c",
            "thermo_style custom step c_pv c_nc",
            "run 0",
        ]:
            lmp.command(cmd)
        p_lammps = lmp.extract_compute("pv", 0, 0)
        contact_ends = lmp.extract_compute("nc", 0, 0)
        n_left = lmp.get_natoms()
    finally:
        lmp.close()
    s = result["static"]
    assert n_left == s["n_backbone"] and len(rattler_ids) == s["n_rattlers"] > 0
    assert s["pressure"] == pytest.approx(2.0 * p_lammps, rel=1e-9)
    assert s["z"] == pytest.approx(contact_ends / n_left, rel=1e-12)
    assert s["pressure"] != pytest.approx(s["pressure_all"], rel=1e-6)  # rattlers mattered


def test_insertion_leaves_no_overlap(tmp_path):
    """The template's own insertion (every line before its contact-law section, run on its
    own): no pair of the N disks overlaps at phi0, and the large disks have sigma_L(0)."""
    from workflow.run import TEMPLATE, lammps_executable

    from workflow.render import inline_stages

    text = inline_stages(TEMPLATE.read_text(), TEMPLATE)
    head = text[: text.index("# ---- begin inputs/jamming2d/contact_law.lmp ----")]
    script = tmp_path / "insert.lmp"
    script.write_text(
        head + "write_dump all custom inserted.dump id type x y z radius modify sort id format float %.17g\n"
    )
    n, phi0, phi = 64, 0.40, 0.88
    subprocess.run(
        lammps_executable()
        + [
            "-in",
            script.name,
            "-var",
            "pair",
            "granular",
            "-var",
            "N",
            str(n),
            "-var",
            "phi0",
            str(phi0),
            "-var",
            "phi",
            str(phi),
            "-log",
            "none",
        ],
        cwd=tmp_path,
        check=True,
        capture_output=True,
    )
    rows = np.loadtxt(tmp_path / "inserted.dump", skiprows=9)
    box_lines = (tmp_path / "inserted.dump").read_text().splitlines()[5:7]
    box = np.array([float(l.split()[1]) - float(l.split()[0]) for l in box_lines])
    types, pos, radius = rows[:, 1], rows[:, 2:4], rows[:, 5]
    assert len(rows) == n
    d = pos[:, None, :] - pos[None, :, :]
    d -= box * np.round(d / box)
    gap = np.sqrt((d**2).sum(-1)) - (radius[:, None] + radius[None, :])
    np.fill_diagonal(gap, np.inf)
    assert gap.min() > 0
    assert 2 * radius[types == 1].max() == pytest.approx(math.sqrt(phi0 / phi), rel=1e-12)
