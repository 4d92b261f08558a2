"""The analysis of a dump that the workflow did not write (analysis.any_dump): a plain LAMMPS
input, not the project's template, writes bidisperse disks (and spheres) in its own columns,
and the contact statistics must equal a brute-force count over the same numbers."""
import json
import math
import subprocess
import sys

import numpy as np
import pytest

from analysis import any_dump
from workflow.run import lammps_executable

PLAIN_2D = """# a plain LAMMPS input: bidisperse disks pushed apart by a soft, damped repulsion
dimension 2
units lj
atom_style sphere
boundary p p p
region box block 0 11 0 11 -0.5 0.5
create_box 2 box
create_atoms 1 random 50 4711 box overlap 0.3
create_atoms 2 random 50 4712 box overlap 0.3
set type 1 diameter 1.4
set type 2 diameter 1.0
set group all density 1.0
pair_style granular
pair_coeff * * hooke 1000 5 tangential linear_nohistory 0 0
comm_modify vel yes
fix 1 all nve/sphere
fix 2 all enforce2d
fix 3 all viscous 2
timestep 0.001
run 3000
dump full all custom 1 full.dump id type x y z radius mass vx vy vz
dump_modify full format float %.17g
dump scaled all custom 1 scaled.dump id type xs ys zs diameter
dump coarse all custom 1 coarse.dump id x y z radius
dump_modify coarse format float %.3g
run 0
"""

PLAIN_3D = """dimension 3
units lj
atom_style sphere
boundary p p p
region box block 0 4.6 0 4.6 0 4.6
create_box 1 box
create_atoms 1 random 150 99 box overlap 0.4
set type 1 diameter 1.0
set group all density 1.0
pair_style granular
pair_coeff * * hooke 1000 5 tangential linear_nohistory 0 0
comm_modify vel yes
fix 1 all nve/sphere
fix 3 all viscous 2
timestep 0.001
run 2000
dump full all custom 1 spheres.dump id type x y z radius
dump_modify full format float %.17g
run 0
"""


@pytest.fixture(scope="module")
def plain(tmp_path_factory):
    folder = tmp_path_factory.mktemp("plain")
    for name, text in (("disks.in", PLAIN_2D), ("spheres.in", PLAIN_3D)):
        (folder / name).write_text(text)
        subprocess.run(lammps_executable() + ["-in", name, "-log", "none", "-screen", "none"],
                       cwd=folder, check=True)
    return folder


def _brute_force(path, dim):
    """Contacts, rattlers (fewer than d + 1 contacts, iteratively), z and overlaps from the
    dump's numbers by hand: every pair, minimum image."""
    lines = path.read_text().splitlines()
    names = lines[8].split()[2:]
    side = float(lines[5].split()[1]) - float(lines[5].split()[0])
    data = np.array([l.split() for l in lines[9:]], float)
    col = {n: data[:, k] for k, n in enumerate(names)}
    pos = np.column_stack([col[a] for a in "xyz"[:dim]])
    radius = col["radius"]
    d = pos[:, None, :] - pos[None, :, :]
    d -= side * np.round(d / side)
    dist = np.sqrt((d ** 2).sum(-1))
    overlap = radius[:, None] + radius[None, :] - dist
    np.fill_diagonal(overlap, -1.0)
    touching = overlap > 0
    keep = np.ones(len(radius), bool)
    while True:
        counts = (touching & keep[None, :] & keep[:, None]).sum(1)
        drop = keep & (counts < dim + 1)
        if not drop.any():
            break
        keep &= ~drop
    network = np.triu(touching & keep[None, :] & keep[:, None], 1)
    return {"n_backbone": int(keep.sum()), "n_contacts": int(network.sum()),
            "z": 2.0 * network.sum() / keep.sum(), "mean_overlap": float(overlap[network].mean()),
            "max_overlap": float(overlap[network].max()),
            "pressure_elastic_all": float(np.sum(dist[np.triu(touching, 1)] * 1000.0
                                                 * overlap[np.triu(touching, 1)]) / side ** dim)}


@pytest.mark.lammps
def test_a_plain_lammps_dump_gives_the_brute_force_contact_statistics(plain):
    record = any_dump.analyse_dump(plain / "full.dump", kn=1000.0, etan=5.0)
    hand = _brute_force(plain / "full.dump", 2)
    s = record["static"]
    assert hand["n_contacts"] > 100  # a contact network, not an empty test
    for key in ("n_backbone", "n_contacts", "z"):
        assert s[key] == hand[key], key
    for key in ("mean_overlap", "max_overlap", "pressure_elastic_all"):
        assert s[key] == pytest.approx(hand[key], rel=1e-12), key
    assert record["params"]["dim"] == 2 and record["params"]["rho"] == pytest.approx(1.4)
    assert record["precision"]["warning"] is None and record["precision"]["resolution"] < 1e-13
    assert record["assumed"] == [] and s["min_contacts"] == 3
    assert record["order"] is not None and 0 <= record["order"]["psi6_global"] <= 1
    written = json.loads((plain / "full.dump.analysis" / "result.json").read_text())
    assert written["static"]["z"] == s["z"] and written["schema_version"] >= 2
    assert (plain / "full.dump.analysis" / "packing.png").stat().st_size > 0
    assert (plain / "full.dump.analysis" / "g_xi.csv").is_file()


@pytest.mark.lammps
def test_scaled_positions_and_diameters_in_lammps_default_format(plain):
    """xs ys zs and diameter, written with %g (6 digits): the same network; the overlaps to
    the digits written; masses and velocities filled in and said so."""
    full = any_dump.analyse_dump(plain / "full.dump", kn=1000.0, etan=5.0)["static"]
    record = any_dump.analyse_dump(plain / "scaled.dump", kn=1000.0, etan=5.0)
    s, p = record["static"], record["precision"]
    # 6 significant digits of a fraction up to 1 of the side 11: 1e-6 * 11
    assert p["resolution"] == pytest.approx(1.1e-5, rel=0.01)
    assert s["z"] == full["z"] and s["n_backbone"] == full["n_backbone"]
    assert s["mean_overlap"] == pytest.approx(full["mean_overlap"], abs=4 * p["resolution"])
    assert p["warning"] is None and record["assumed"] == ["mass", "velocity"]
    # the masses filled in are the workflow's: unit diameter, unit mass (m = sigma^2 in 2D:
    # 1.96 for the large disks, 1 for the small), against LAMMPS' own pi r^2 rho of full.dump
    from analysis.dumps import frame_data, open_dump

    u = open_dump(plain / "scaled.dump")
    frame = frame_data(u.trajectory[0], plain / "scaled.dump", trajectory=u.trajectory)
    assert frame.mass == pytest.approx((2 * frame.radius) ** 2, rel=1e-12)
    assert sorted(set(np.round(frame.mass, 12))) == [1.0, 1.96]
    assert s["K"] == 0.0 and full["K"] > 0


@pytest.mark.lammps
def test_too_few_digits_are_warned_about(plain):
    record = any_dump.analyse_dump(plain / "coarse.dump", kn=1000.0, etan=5.0)
    p = record["precision"]
    # %.3g of numbers up to 11: the last digit kept is 0.1 l_u, above the overlaps
    assert p["resolution"] == pytest.approx(0.1)
    assert p["warning"] and "%.17g" in p["warning"] and "0.1 l_u" in p["warning"]
    assert p["digits_per_overlap"] < 1 / any_dump.RESOLVED_FRACTION


@pytest.mark.lammps
def test_spheres_are_3d_with_four_contacts_to_hold_one(plain):
    record = any_dump.analyse_dump(plain / "spheres.dump", kn=1000.0, etan=5.0)
    hand = _brute_force(plain / "spheres.dump", 3)
    s = record["static"]
    assert record["params"]["dim"] == 3 and s["min_contacts"] == 4
    assert hand["n_contacts"] > 50
    assert (s["n_backbone"], s["n_contacts"]) == (hand["n_backbone"], hand["n_contacts"])
    assert s["mean_overlap"] == pytest.approx(hand["mean_overlap"], rel=1e-12)
    assert record["order"] is None


@pytest.mark.lammps
@pytest.mark.parametrize("args, expect", [
    (["--frame", "5"], "FRAME = 5 outside the allowed range [-1, 0]"),
    (["--dim", "4"], "DIM = 4 outside the allowed values 2, 3"),
    (["--kn", "0"], "KN = 0 outside the allowed range (0, inf)"),
    (["--gbin", "0.5"], "GBIN = 0.5 outside the allowed range (0, 0.1)"),
])
def test_bad_input_is_named_before_anything_is_written(plain, tmp_path, args, expect):
    out = tmp_path / "out"
    done = subprocess.run([sys.executable, "-m", "analysis", str(plain / "full.dump"),
                           "--out", str(out)] + args, capture_output=True, text=True)
    assert done.returncode != 0 and expect in done.stderr
    assert not (out / "result.json").exists()


def test_a_dump_without_radii_is_refused_by_name(tmp_path):
    dump = tmp_path / "points.dump"
    dump.write_text("ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n2\nITEM: BOX BOUNDS pp pp pp\n"
                    "0 5\n0 5\n-0.5 0.5\nITEM: ATOMS id type x y z\n1 1 1 1 0\n2 1 2 2 0\n")
    done = subprocess.run([sys.executable, "-m", "analysis", str(dump)], capture_output=True,
                          text=True)
    assert done.returncode == 1 and "missing column radius (or diameter)" in done.stderr


def _triangular_lattice(columns=6, rows=6):
    """Centres of a triangular lattice of unit spacing in its periodic box (rows even)."""
    j, i = np.divmod(np.arange(columns * rows), columns)
    pos = np.column_stack([i + 0.5 * (j % 2), j * math.sqrt(3) / 2])
    return pos, np.array([columns, rows * math.sqrt(3) / 2])


def _write_dump(path, frames, names):
    """A LAMMPS text dump of ``frames`` (step, box sides, {column: values}), columns in
    ``names`` order, every number with 17 digits."""
    lines = []
    for step, box, cols in frames:
        n = len(cols["id"])
        lines += ["ITEM: TIMESTEP", str(step), "ITEM: NUMBER OF ATOMS", str(n),
                  "ITEM: BOX BOUNDS pp pp pp", f"0 {float(box[0])!r}", f"0 {float(box[1])!r}", "-0.5 0.5",
                  "ITEM: ATOMS " + " ".join(names)]
        lines += [" ".join(repr(float(cols[c][k])) if c not in ("id", "type") else
                           str(int(cols[c][k])) for c in names) for k in range(n)]
    path.write_text("\n".join(lines) + "\n")


@pytest.mark.filterwarnings("ignore:Guessed all Masses")  # no mass column: the reader's
def test_without_options_the_last_frame_is_analysed(tmp_path):
    """A gas (step 0) then a packing (step 12000): analysed without options, the packing.
    Triangular lattice of unit spacing, diameter 1.02: each disk touches its 6 nearest
    neighbours (the next are sqrt(3) away), 3 N contacts, z = 6."""
    pos, box = _triangular_lattice()
    n = len(pos)
    cols = {"id": np.arange(1, n + 1), "type": np.ones(n), "x": pos[:, 0], "y": pos[:, 1],
            "z": np.zeros(n)}
    dump = tmp_path / "growth.dump"
    _write_dump(dump, [(0, box, cols | {"radius": np.full(n, 0.3)}),
                       (12000, box, cols | {"radius": np.full(n, 0.51)})],
                ["id", "type", "x", "y", "z", "radius"])
    done = subprocess.run([sys.executable, "-m", "analysis", str(dump)], capture_output=True,
                          text=True)
    assert done.returncode == 0, done.stderr
    assert f"[{dump}] frame 1:" in done.stdout and "z = 6.000" in done.stdout
    record = json.loads((tmp_path / "growth.dump.analysis" / "result.json").read_text())
    assert (record["params"]["frame"], record["params"]["step"]) == (1, 12000)
    assert record["static"]["n_contacts"] == 3 * n and record["static"]["z"] == 6.0
    assert record["static"]["mean_overlap"] == pytest.approx(0.02, rel=1e-9)
    # the function's default is the command's
    again = any_dump.analyse_dump(dump, out=tmp_path / "again")
    assert again["params"]["step"] == 12000 and again["static"]["n_contacts"] == 3 * n


@pytest.mark.filterwarnings("ignore:Guessed all Masses")  # no mass column: the reader's
def test_diameter_and_scaled_columns_are_converted(tmp_path):
    """``xs ys zs`` (fractions of the sides) and ``diameter``: the lattice of diameter 1.02 in
    scaled form has radius 0.51, overlap 0.02 and z = 6 (as a radius, 1.02 would reach the
    next neighbours at sqrt(3) and 2: z = 18), phi = N pi 0.51^2 / (L_x L_y)."""
    from analysis.dumps import frame_data, open_dump

    pos, box = _triangular_lattice()
    n = len(pos)
    dump = tmp_path / "scaled.dump"
    _write_dump(dump, [(500, box, {"id": np.arange(1, n + 1), "type": np.ones(n),
                                   "xs": pos[:, 0] / box[0], "ys": pos[:, 1] / box[1],
                                   "zs": np.full(n, 0.5), "diameter": np.full(n, 1.02)})],
                ["id", "type", "xs", "ys", "zs", "diameter"])
    u = open_dump(dump)
    frame = frame_data(u.trajectory[0], dump, trajectory=u.trajectory)
    assert frame.dim == 2 and np.all(frame.radius == 0.51)
    assert frame.pos == pytest.approx(pos, abs=1e-12)
    assert frame.phi == pytest.approx(n * math.pi * 0.51 ** 2 / (6 * 3 * math.sqrt(3)), rel=1e-12)
    s = any_dump.analyse_dump(dump)["static"]
    assert s["n_contacts"] == 3 * n and s["z"] == 6.0
    assert s["mean_overlap"] == pytest.approx(0.02, rel=1e-9)
    assert s["max_overlap"] == pytest.approx(0.02, rel=1e-9)
