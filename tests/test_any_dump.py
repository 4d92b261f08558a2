"""The analysis of a dump that the workflow did not write (analysis.run.any_dump): a plain LAMMPS
input, not the project's template, writes bidisperse disks (and spheres) in its own columns,
and the contact statistics must equal a brute-force count over the same numbers."""

import json
import math
import subprocess
import sys

import numpy as np
import pytest

from analysis.run import any_dump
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
        subprocess.run(lammps_executable() + ["-in", name, "-log", "none", "-screen", "none"], cwd=folder, check=True)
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
    dist = np.sqrt((d**2).sum(-1))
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
    return {
        "n_backbone": int(keep.sum()),
        "n_contacts": int(network.sum()),
        "z": 2.0 * network.sum() / keep.sum(),
        "mean_overlap": float(overlap[network].mean()),
        "max_overlap": float(overlap[network].max()),
        "pressure_elastic_all": float(
            np.sum(dist[np.triu(touching, 1)] * 1000.0 * overlap[np.triu(touching, 1)]) / side**dim
        ),
    }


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
    from analysis.core.dumps import frame_data, open_dump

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
@pytest.mark.parametrize(
    "args, expect",
    [
        (["--frame", "5"], "FRAME = 5 outside the allowed range [-1, 0]"),
        (["--dim", "4"], "DIM = 4 outside the allowed values 2, 3"),
        (["--kn", "0"], "KN = 0 outside the allowed range (0, inf)"),
        (["--gbin", "0.5"], "GBIN = 0.5 outside the allowed range (0, 0.1)"),
    ],
)
def test_bad_input_is_named_before_anything_is_written(plain, tmp_path, args, expect):
    out = tmp_path / "out"
    done = subprocess.run(
        [sys.executable, "-m", "analysis", str(plain / "full.dump"), "--out", str(out)] + args,
        capture_output=True,
        text=True,
    )
    assert done.returncode != 0 and expect in done.stderr
    assert not (out / "result.json").exists()


def test_a_dump_without_radii_is_refused_by_name(tmp_path):
    dump = tmp_path / "points.dump"
    dump.write_text(
        "ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n2\nITEM: BOX BOUNDS pp pp pp\n"
        "0 5\n0 5\n-0.5 0.5\nITEM: ATOMS id type x y z\n1 1 1 1 0\n2 1 2 2 0\n"
    )
    done = subprocess.run([sys.executable, "-m", "analysis", str(dump)], capture_output=True, text=True)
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
        lines += [
            "ITEM: TIMESTEP",
            str(step),
            "ITEM: NUMBER OF ATOMS",
            str(n),
            "ITEM: BOX BOUNDS pp pp pp",
            f"0 {float(box[0])!r}",
            f"0 {float(box[1])!r}",
            "-0.5 0.5",
            "ITEM: ATOMS " + " ".join(names),
        ]
        lines += [
            " ".join(repr(float(cols[c][k])) if c not in ("id", "type") else str(int(cols[c][k])) for c in names)
            for k in range(n)
        ]
    path.write_text("\n".join(lines) + "\n")


@pytest.mark.filterwarnings("ignore:Guessed all Masses")  # no mass column: the reader's
def test_without_options_the_last_frame_is_analysed(tmp_path):
    """A gas (step 0) then a packing (step 12000): analysed without options, the packing.
    Triangular lattice of unit spacing, diameter 1.02: each disk touches its 6 nearest
    neighbours (the next are sqrt(3) away), 3 N contacts, z = 6."""
    pos, box = _triangular_lattice()
    n = len(pos)
    cols = {"id": np.arange(1, n + 1), "type": np.ones(n), "x": pos[:, 0], "y": pos[:, 1], "z": np.zeros(n)}
    dump = tmp_path / "growth.dump"
    _write_dump(
        dump,
        [(0, box, cols | {"radius": np.full(n, 0.3)}), (12000, box, cols | {"radius": np.full(n, 0.51)})],
        ["id", "type", "x", "y", "z", "radius"],
    )
    done = subprocess.run([sys.executable, "-m", "analysis", str(dump)], capture_output=True, text=True)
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
    from analysis.core.dumps import frame_data, open_dump

    pos, box = _triangular_lattice()
    n = len(pos)
    dump = tmp_path / "scaled.dump"
    _write_dump(
        dump,
        [
            (
                500,
                box,
                {
                    "id": np.arange(1, n + 1),
                    "type": np.ones(n),
                    "xs": pos[:, 0] / box[0],
                    "ys": pos[:, 1] / box[1],
                    "zs": np.full(n, 0.5),
                    "diameter": np.full(n, 1.02),
                },
            )
        ],
        ["id", "type", "xs", "ys", "zs", "diameter"],
    )
    u = open_dump(dump)
    frame = frame_data(u.trajectory[0], dump, trajectory=u.trajectory)
    assert frame.dim == 2 and np.all(frame.radius == 0.51)
    assert frame.pos == pytest.approx(pos, abs=1e-12)
    assert frame.phi == pytest.approx(n * math.pi * 0.51**2 / (6 * 3 * math.sqrt(3)), rel=1e-12)
    s = any_dump.analyse_dump(dump)["static"]
    assert s["n_contacts"] == 3 * n and s["z"] == 6.0
    assert s["mean_overlap"] == pytest.approx(0.02, rel=1e-9)
    assert s["max_overlap"] == pytest.approx(0.02, rel=1e-9)


# ---- issue 35: every boundary, the contact law stated, the common variants, trajectories ----

H = math.sqrt(3) / 2  # row spacing of the triangular lattice of unit spacing
KN = 1000.0


def _dump_text(frames):
    """LAMMPS dump text of ``frames``: dicts with step, cols ({name: values}, written in
    order, ids and types as integers, the rest with 17 digits), bounds (three lines as
    LAMMPS writes them), flags (``pp pp pp``), and optionally tilt (xy xz yz: a tilted
    box), time and units headers."""
    lines = []
    for f in frames:
        n = len(f["cols"]["id"])
        if f.get("units"):
            lines += ["ITEM: UNITS", f["units"]]
        if f.get("time") is not None:
            lines += ["ITEM: TIME", repr(float(f["time"]))]
        tilt = "xy xz yz " if f.get("tilt") else ""
        lines += [
            "ITEM: TIMESTEP",
            str(f["step"]),
            "ITEM: NUMBER OF ATOMS",
            str(n),
            f"ITEM: BOX BOUNDS {tilt}{f.get('flags', 'pp pp pp')}",
            *f["bounds"],
            "ITEM: ATOMS " + " ".join(f["cols"]),
        ]
        lines += [
            " ".join(str(int(v[k])) if c in ("id", "type") else repr(float(v[k])) for c, v in f["cols"].items())
            for k in range(n)
        ]
    return "\n".join(lines) + "\n"


def _orthogonal(lo, hi):
    return [f"{float(a)!r} {float(b)!r}" for a, b in zip(lo, hi)]


def _lattice_cols(pos, radius, extra=None):
    n = len(pos)
    cols = {"id": np.arange(1, n + 1), "type": np.ones(n), "x": pos[:, 0], "y": pos[:, 1]}
    if pos.shape[1] == 3:
        cols["z"] = pos[:, 2]
    return cols | {"radius": np.full(n, radius)} | (extra or {})


def _brute_contacts(pos, radius, lengths, periodic):
    """Pairs in contact counted over all pairs, minimum image along the periodic axes only."""
    d = pos[:, None, :] - pos[None, :, :]
    for k, per in enumerate(periodic):
        if per:
            d[..., k] -= lengths[k] * np.round(d[..., k] / lengths[k])
    dist = np.sqrt((d**2).sum(-1))
    return int(np.triu(dist < 2 * radius, 1).sum())


def _analyse(tmp_path, text, name="lattice.dump", **kw):
    dump = tmp_path / name
    dump.write_text(text)
    return any_dump.analyse_dump(dump, out=tmp_path / (name + ".out"), **kw)


@pytest.mark.parametrize("flags", ["pp ff pp", "pp ss pp", "pp fm pp", "pp sm pp"])
def test_a_lattice_against_flat_walls_has_no_contact_across_them(tmp_path, flags):
    """A triangular lattice (6 x 6, spacing 1, radius 0.51) between walls at y = 0 and y =
    6 H: the rows at the walls have no partner across them.  3 C R contacts in a periodic
    box, 2 C fewer (the bonds from the top row up) against walls: z = 2 (3 C R - 2 C)/(C R),
    and p = sum r F / V = n_c k_n 0.02 / V with V the box the dump gives."""
    pos, box = _triangular_lattice()
    pos[:, 1] += 0.5 * H  # rows at (j + 1/2) H: a wall half a row away on both sides
    c, r = 6, 6
    record = _analyse(
        tmp_path,
        _dump_text(
            [
                {
                    "step": 0,
                    "flags": flags,
                    "bounds": _orthogonal((0, 0, -0.5), (*box, 0.5)),
                    "cols": _lattice_cols(pos, 0.51),
                }
            ]
        ),
        kn=KN,
        etan=0.0,
    )
    s = record["static"]
    n_c = 3 * c * r - 2 * c
    assert s["n_contacts_all"] == n_c == s["n_contacts"] and s["n_rattlers"] == 0
    assert s["z"] == pytest.approx(2 * n_c / (c * r), rel=1e-15)
    assert s["mean_overlap"] == pytest.approx(0.02, rel=1e-9)
    volume = c * r * H
    assert record["box"]["volume"] == pytest.approx(volume, rel=1e-15)
    assert record["params"]["phi"] == pytest.approx(c * r * math.pi * 0.51**2 / volume, rel=1e-12)
    assert s["pressure"] == pytest.approx(n_c * KN * 0.02 / volume, rel=1e-9)
    assert record["params"]["boundary"] == flags and record["box"]["periodic"] == [True, False]
    if "s" in flags or "m" in flags:
        assert "shrink-wrapped along y" in record["box"]["volume_note"]


def test_walls_on_both_axes_against_a_brute_force_count(tmp_path):
    """ff ff: no image along either axis; the count over all pairs without images."""
    pos, box = _triangular_lattice(8, 6)
    pos += [0.25, 0.25 * H]
    record = _analyse(
        tmp_path,
        _dump_text(
            [
                {
                    "step": 0,
                    "flags": "ff ff pp",
                    "bounds": _orthogonal((0, 0, -0.5), (*box, 0.5)),
                    "cols": _lattice_cols(pos, 0.51),
                }
            ]
        ),
        kn=KN,
    )
    hand = _brute_contacts(pos, 0.51, box, (False, False))
    assert _brute_contacts(pos, 0.51, box, (True, True)) == 3 * len(pos)  # the count's check
    assert hand < 3 * len(pos) and record["static"]["n_contacts_all"] == hand


def _tilted_bounds(lx, ly, xy, xlo=0.0, ylo=0.0):
    """LAMMPS' dump lines of a tilted 2D box: the bounding box in x, then the tilt factor."""
    lx, ly, xy = float(lx), float(ly), float(xy)
    return [f"{xlo + min(0.0, xy)!r} {xlo + lx + max(0.0, xy)!r} {xy!r}", f"{ylo!r} {ylo + ly!r} 0.0", "-0.5 0.5 0.0"]


@pytest.mark.parametrize("shift", [0, 1, -2])
@pytest.mark.parametrize("scaled", [False, True])
def test_a_sheared_triangular_lattice_in_a_tilted_box(tmp_path, shift, scaled):
    """A triangular lattice spanned by a1 = (1, 0) and a2 = (1/2, H), C = 6 columns and R = 5
    rows (odd: no orthogonal periodic box holds it), in the tilted box a = C a1, b = R a2 +
    shift a1 (tilt xy = R/2 + shift, sheared further by whole columns).  Every disk touches
    its 6 neighbours: 3 N contacts, z = 6, <delta> = 0.02, p = 3 N k_n 0.02 / (C R H).  Read
    as an orthogonal box, the rows meeting across y would be out of register."""
    c, r = 6, 5
    i, j = np.meshgrid(np.arange(c), np.arange(r), indexing="ij")
    i, j = i.ravel(), j.ravel()
    pos = np.column_stack([i + 0.5 * j, H * j])
    xy = 0.5 * r + shift
    n = len(pos)
    if scaled:  # LAMMPS' scaled positions of a tilted box are fractions of its edge vectors
        frac = np.column_stack([i / c + (j * 0.5 - j / r * xy) / c, j / r])
        cols = {
            "id": np.arange(1, n + 1),
            "xs": frac[:, 0],
            "ys": frac[:, 1],
            "zs": np.full(n, 0.5),
            "radius": np.full(n, 0.51),
        }
    else:
        cols = _lattice_cols(pos, 0.51)
    record = _analyse(
        tmp_path,
        _dump_text(
            [{"step": 0, "tilt": True, "flags": "pp pp pp", "bounds": _tilted_bounds(c, r * H, xy), "cols": cols}]
        ),
        kn=KN,
    )
    s = record["static"]
    assert record["box"]["tilted"] and record["box"]["matrix"][0][1] == pytest.approx(xy)
    assert s["n_contacts_all"] == 3 * n and s["z"] == 6.0 and s["n_rattlers"] == 0
    assert s["mean_overlap"] == pytest.approx(0.02, rel=1e-9)
    assert s["max_overlap"] == pytest.approx(0.02, rel=1e-9)
    assert s["pressure"] == pytest.approx(3 * n * KN * 0.02 / (c * r * H), rel=1e-9)
    assert record["params"]["phi"] == pytest.approx(n * math.pi * 0.51**2 / (c * r * H), rel=1e-12)
    assert record["picture"] == "not drawn: a tilted box"


@pytest.mark.parametrize("column", ["x", "xu"])
def test_a_lattice_across_every_periodic_face(tmp_path, column):
    """The triangular lattice moved by (0.37, 0.61) in a box whose lower corner is (-3.3,
    -1.7), written with positions outside the box (unwrapped, xu, or beyond the faces): 3 N
    contacts, every one of the same overlap, whatever face it crosses."""
    pos, box = _triangular_lattice()
    lo = np.array([-3.3, -1.7])
    shifted = pos + lo + [0.37, 0.61]
    shifted[::3] += box * [1, -1]  # a third of them one box away, across a face
    shifted[1::5] += box * [-2, 1]
    n = len(pos)
    cols = {
        "id": np.arange(1, n + 1),
        column: shifted[:, 0],
        column[0].replace("x", "y") + column[1:]: shifted[:, 1],
        "radius": np.full(n, 0.51),
    }
    record = _analyse(
        tmp_path, _dump_text([{"step": 0, "bounds": _orthogonal((*lo, -0.5), (*(lo + box), 0.5)), "cols": cols}]), kn=KN
    )
    s = record["static"]
    assert s["n_contacts_all"] == 3 * n and s["z"] == 6.0
    assert s["max_overlap"] == pytest.approx(0.02, rel=1e-9)
    assert s["mean_overlap"] == pytest.approx(0.02, rel=1e-9)
    assert record["params"]["dim_reason"].startswith("2: no ")


def test_a_cubic_lattice_in_3d_across_every_face_and_against_walls(tmp_path):
    """Simple cubic, spacing 1, radius 0.51, 4 x 5 x 6 in a box moved off the origin: 3 N
    contacts when periodic (6 each, the next at sqrt 2), 4 x 5 fewer with walls in z."""
    g = np.stack(np.meshgrid(np.arange(4), np.arange(5), np.arange(6), indexing="ij"), -1)
    pos = g.reshape(-1, 3) + 0.5 - [7.0, 0.2, 3.1]
    lo = np.array([-7.0, 0.0, -3.0])
    n = len(pos)
    for flags, expect in (("pp pp pp", 3 * n), ("pp pp fs", 3 * n - 4 * 5)):
        record = _analyse(
            tmp_path,
            _dump_text(
                [
                    {
                        "step": 0,
                        "flags": flags,
                        "bounds": _orthogonal(lo, lo + [4, 5, 6]),
                        "cols": _lattice_cols(pos, 0.51),
                    }
                ]
            ),
            kn=KN,
        )
        s = record["static"]
        assert record["params"]["dim"] == 3 and s["n_contacts_all"] == expect, flags
        assert s["mean_overlap"] == pytest.approx(0.02, rel=1e-9)


def _lattice_text(radius=0.51, **frame):
    pos, box = _triangular_lattice()
    return _dump_text(
        [
            {
                "step": 100,
                "bounds": _orthogonal((0, 0, -0.5), (*box, 0.5)),
                "cols": _lattice_cols(pos, radius, frame.pop("extra", None)),
            }
            | frame
        ]
    )


def test_the_contact_law_is_stated_never_assumed_silently(tmp_path):
    """Without --kn the forces are computed with the workflow's k_n and the record and the
    screen say so; with --kn 1000 p and U follow from it by hand: p = 3 N k_n delta / V,
    U = 3 N k_n delta^2 / 2.  eta_n is assumed only where velocities make it matter."""
    n, volume = 36, 6 * 6 * H
    dump = tmp_path / "lattice.dump"
    dump.write_text(_lattice_text())
    default = any_dump.analyse_dump(dump, out=tmp_path / "a")
    assert default["assumed"] == ["mass", "velocity", "k_n"]
    assert default["contact_law"]["kn_source"].startswith("assumed")
    assert "not used" in default["contact_law"]["etan_source"]
    given = any_dump.analyse_dump(dump, kn=KN, out=tmp_path / "b")
    assert "k_n" not in given["assumed"] and given["contact_law"]["note"] is None
    assert given["static"]["pressure"] == pytest.approx(3 * n * KN * 0.02 / volume, rel=1e-9)
    assert given["static"]["U"] == pytest.approx(3 * n * KN * 0.02**2 / 2, rel=1e-9)
    ratio = default["static"]["U"] / given["static"]["U"]
    assert ratio == pytest.approx(any_dump.PARAMS["kn"].default / KN, rel=1e-12)
    moving = tmp_path / "moving.dump"
    moving.write_text(_lattice_text(extra={"vx": np.full(n, 0.1), "vy": np.zeros(n)}))
    rec = any_dump.analyse_dump(moving, kn=KN, out=tmp_path / "c")
    assert rec["assumed"] == ["mass", "eta_n"] and "eta_n" in rec["contact_law"]["note"]
    done = subprocess.run(
        [sys.executable, "-m", "analysis", str(dump), "--out", str(tmp_path / "d")], capture_output=True, text=True
    )
    assert done.returncode == 0 and "k_n = 400000 (assumed" in done.stderr
    assert "(assumed k_n)" in done.stdout


@pytest.mark.parametrize("variant", ["time-units", "no-z", "gz", "bz2", "xz", "noisy-z", "columns"])
def test_the_common_dump_variants_give_the_lattice(tmp_path, variant):
    """ITEM: TIME and ITEM: UNITS headers (dump_modify time yes units yes), 2D dumps without
    z, compressed dumps, z with noise of 1e-9 (2D, and said why), columns in another order
    with extra ones: each is the lattice of 3 N contacts at overlap 0.02."""
    import bz2
    import gzip
    import lzma

    n = 36
    rng = np.random.default_rng(35)
    pos, box = _triangular_lattice()
    cols = _lattice_cols(pos, 0.51)
    frame = {"step": 100, "bounds": _orthogonal((0, 0, -0.5), (*box, 0.5))}
    if variant == "time-units":
        frame |= {"time": 0.25, "units": "lj"}
    if variant == "no-z":
        cols.pop("type")
    if variant in ("noisy-z", "columns", "gz", "bz2", "xz"):
        cols["z"] = 1e-9 * rng.standard_normal(n) if variant == "noisy-z" else np.zeros(n)
    if variant == "columns":
        cols = {
            "radius": cols["radius"],
            "c_extra": rng.random(n),
            "y": cols["y"],
            "z": cols["z"],
            "id": cols["id"],
            "vx": np.zeros(n),
            "x": cols["x"],
            "type": cols["type"],
            "vy": np.zeros(n),
        }
    text = _dump_text([frame | {"cols": cols}])
    name = "lattice.dump"
    dump = tmp_path / name
    if variant in ("gz", "bz2", "xz"):
        opener = {"gz": gzip.open, "bz2": bz2.open, "xz": lzma.open}[variant]
        dump = tmp_path / f"{name}.{variant}"
        with opener(dump, "wt") as fh:
            fh.write(text)
    else:
        dump.write_text(text)
    record = any_dump.analyse_dump(dump, kn=KN, out=tmp_path / "out")
    s = record["static"]
    assert record["params"]["dim"] == 2
    assert s["n_contacts_all"] == 3 * n and s["mean_overlap"] == pytest.approx(0.02, rel=1e-9)
    if variant == "time-units":
        assert record["params"]["time"] == 0.25 and record["params"]["units"] == "lj"
    if variant == "noisy-z":
        assert "spread" in record["params"]["dim_reason"]
        assert record["params"]["dim_reason"].startswith("2:")


def test_repeated_ids_are_refused_by_name(tmp_path):
    pos, box = _triangular_lattice()
    cols = _lattice_cols(pos, 0.51)
    cols["id"] = cols["id"].copy()
    cols["id"][5] = 3
    dump = tmp_path / "twice.dump"
    dump.write_text(_dump_text([{"step": 0, "bounds": _orthogonal((0, 0, -0.5), (*box, 0.5)), "cols": cols}]))
    done = subprocess.run([sys.executable, "-m", "analysis", str(dump)], capture_output=True, text=True)
    assert done.returncode == 1
    assert "frame 0 (step 0): 1 atom id(s) appear more than once (id 3: 2 times)" in done.stderr


def _two_frames(tmp_path, cut):
    """A gas of radius 0.3 (step 0), the lattice of radius 0.51 (step 10), and a third frame
    cut ``cut`` characters before its end (being written)."""
    pos, box = _triangular_lattice()
    frames = [
        {"step": s, "bounds": _orthogonal((0, 0, -0.5), (*box, 0.5)), "cols": _lattice_cols(pos, r)}
        for s, r in ((0, 0.3), (10, 0.51), (20, 0.52))
    ]
    text = _dump_text(frames)
    dump = tmp_path / "growing.dump"
    dump.write_text(text[: len(text) - cut])
    return dump


@pytest.mark.parametrize("cut", [1, 40, 700])
def test_a_truncated_dump_says_so_and_its_complete_frames_are_analysed(tmp_path, cut):
    dump = _two_frames(tmp_path, cut)
    done = subprocess.run(
        [sys.executable, "-m", "analysis", str(dump), "--kn", "1000", "--out", str(tmp_path / "out")],
        capture_output=True,
        text=True,
    )
    assert done.returncode == 0, done.stderr
    assert "warning: truncated: frame 2" in done.stderr and "frame 1:" in done.stdout
    record = json.loads((tmp_path / "out" / "result.json").read_text())
    assert record["params"]["frame"] == 1 and record["params"]["step"] == 10
    assert record["static"]["n_contacts_all"] == 108
    assert record["truncated"].startswith("frame 2 (step 20) has")
    bad = subprocess.run([sys.executable, "-m", "analysis", str(dump), "--frame", "2"], capture_output=True, text=True)
    assert bad.returncode == 1 and "FRAME = 2 outside the allowed range [-2, 1]" in bad.stderr
    assert "frame 2 (step 20) has" in bad.stderr


def test_a_corrupt_header_names_its_frame_from_0(tmp_path):
    pos, box = _triangular_lattice()
    text = _dump_text([{"step": 0, "bounds": _orthogonal((0, 0, -0.5), (*box, 0.5)), "cols": _lattice_cols(pos, 0.51)}])
    dump = tmp_path / "bad.dump"
    dump.write_text(text.replace("ITEM: NUMBER OF ATOMS\n36", "ITEM: NUMBER OF ATOMS\nmany"))
    done = subprocess.run([sys.executable, "-m", "analysis", str(dump)], capture_output=True, text=True)
    assert done.returncode == 1 and "frame 0 (step 0): ITEM: NUMBER OF ATOMS 'many'" in done.stderr
    dump.write_text("ITEM: UNITS\nlj\n" + text.split("ITEM: ATOMS")[0])
    done = subprocess.run([sys.executable, "-m", "analysis", str(dump)], capture_output=True, text=True)
    assert done.returncode == 1 and "no complete frame: the file ends in the header of frame 0" in done.stderr


def test_a_box_too_small_for_g_xi_keeps_the_contact_statistics(tmp_path):
    """A square lattice 6 x 3 (spacing 1, radius 0.51): half its height, 1.5, holds the
    contact search (pairs within 1.02) but not g(xi) (pairs out to xi = 1.5: 1.53).  Its
    2 N contacts (4 each, the diagonal at sqrt 2) are written, g(xi) marked unavailable; a
    box too small for the contacts themselves is refused by name."""
    i, j = np.meshgrid(np.arange(6), np.arange(3), indexing="ij")
    pos = np.column_stack([i.ravel(), j.ravel()]) + 0.5
    text = _dump_text([{"step": 0, "bounds": _orthogonal((0, 0, -0.5), (6, 3, 0.5)), "cols": _lattice_cols(pos, 0.51)}])
    record = _analyse(tmp_path, text, kn=KN)
    s = record["static"]
    assert s["n_contacts_all"] == 2 * len(pos) and s["z"] == 4.0
    assert "g(xi) unavailable" in record["g_note"] and math.isnan(record["g_plus"])
    assert json.loads((tmp_path / "lattice.dump.out" / "result.json").read_text())["static"]["z"] == 4.0
    assert not (tmp_path / "lattice.dump.out" / "g_xi.csv").exists()
    dump = tmp_path / "tiny.dump"
    dump.write_text(text.replace("0.0 3.0", "0.0 2.0"))
    done = subprocess.run([sys.executable, "-m", "analysis", str(dump)], capture_output=True, text=True)
    assert done.returncode == 1 and "box too small for the contact search" in done.stderr


def test_an_output_that_cannot_be_written_is_refused_before_any_compute(tmp_path):
    dump = tmp_path / "lattice.dump"
    dump.write_text(_lattice_text())
    taken = tmp_path / "taken"
    taken.write_text("a file, not a folder")
    done = subprocess.run(
        [sys.executable, "-m", "analysis", str(dump), "--out", str(taken)], capture_output=True, text=True
    )
    assert done.returncode == 2 and f"OUT = {taken}: exists and is not a folder" in done.stderr
    assert "Traceback" not in done.stderr and taken.read_text() == "a file, not a folder"
    done = subprocess.run(
        [sys.executable, "-m", "analysis", str(dump), "--out", str(tmp_path / "no" / "such" / "out")],
        capture_output=True,
        text=True,
    )
    assert done.returncode == 2 and "does not exist" in done.stderr


@pytest.mark.parametrize("how", ["error", "sigterm"])
def test_a_failed_or_killed_analysis_leaves_no_half_folder(tmp_path, monkeypatch, how):
    """The outputs are written in a hidden temporary folder and renamed when complete: a
    failure (or SIGTERM) in the middle of writing leaves neither the folder nor the
    temporary one, and an earlier complete analysis stays as it was."""
    import os
    import signal

    dump = tmp_path / "lattice.dump"
    dump.write_text(_lattice_text())
    out = tmp_path / "lattice.dump.analysis"

    def broken(*args, **kwargs):
        assert any(p.name.endswith(".tmp") for p in tmp_path.iterdir())  # staged, not in place
        if how == "sigterm":
            os.kill(os.getpid(), signal.SIGTERM)
        raise RuntimeError("killed while drawing")

    monkeypatch.setattr(any_dump, "_draw_packing", broken)
    with pytest.raises((RuntimeError, SystemExit)):
        any_dump.analyse_dump(dump, kn=KN)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["lattice.dump"]
    monkeypatch.undo()
    any_dump.analyse_dump(dump, kn=KN)
    before = (out / "result.json").read_text()
    monkeypatch.setattr(any_dump, "_draw_packing", broken)
    with pytest.raises((RuntimeError, SystemExit)):
        any_dump.analyse_dump(dump, kn=2 * KN)
    assert (out / "result.json").read_text() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["lattice.dump", out.name]


def test_no_third_party_warning_on_a_plain_run(tmp_path):
    dump = tmp_path / "lattice.dump"
    dump.write_text(_lattice_text().replace(" radius", " diameter").replace(" 0.51\n", " 1.02\n"))
    done = subprocess.run(
        [sys.executable, "-W", "default", "-m", "analysis", str(dump), "--kn", "1000"], capture_output=True, text=True
    )
    assert done.returncode == 0 and "z = 6.000" in done.stdout
    assert "Warning" not in done.stderr and "Guessed" not in done.stderr
    assert done.stderr.startswith("note: no mass or velocity column")


#: The relaxation of the trajectory test: chi(t) = exp(-(t/TAU)^BETA) (Eq. 11).
TAU, BETA = 1.3, 0.7
TIMES = np.array([0, 0.05, 0.1, 0.2, 0.4, 0.7, 1.0, 1.5, 2.0, 3.0, 4.5, 6.0])


def _relaxing_lattice(tmp_path):
    """Frames of the triangular lattice (N = 36, unit masses) whose overlap shrinks, delta_k
    = 0.02 (1 - 0.03 k), so that U_k = 3 N k_n delta_k^2 / 2, and whose disks move at one
    speed in random directions, K_k = chi_k (K/U)_0 U_k with (K/U)_0 = 0.3: chi_k is known
    by construction.  Times in ITEM: TIME."""
    rng = np.random.default_rng(3)
    pos, box = _triangular_lattice()
    n = len(pos)
    chi = np.exp(-((TIMES / TAU) ** BETA))
    delta = 0.02 * (1 - 0.03 * np.arange(len(TIMES)))
    U = 3 * n * KN * delta**2 / 2
    K = chi * 0.3 * U
    frames = []
    for k, t in enumerate(TIMES):
        speed = math.sqrt(2 * K[k] / n)
        angle = rng.uniform(0, 2 * math.pi, n)
        frames.append(
            {
                "step": 1000 * k,
                "time": t,
                "bounds": _orthogonal((0, 0, -0.5), (*box, 0.5)),
                "cols": _lattice_cols(
                    pos,
                    0.5 + delta[k] / 2,
                    {"mass": np.ones(n), "vx": speed * np.cos(angle), "vy": speed * np.sin(angle)},
                ),
            }
        )
    dump = tmp_path / "relax.dump"
    dump.write_text(_dump_text(frames))
    return dump, chi, delta, U, K


def test_a_trajectory_gives_its_table_and_the_relaxation_curve_known_by_construction(tmp_path):
    dump, chi, delta, U, K = _relaxing_lattice(tmp_path)
    record = any_dump.analyse_dump(dump, frames="all", kn=KN, etan=1.0, out=tmp_path / "all")
    traj, rel = record["trajectory"], record["relaxation"]
    assert traj["frames"] == len(TIMES) and traj["time_unit"] == "t_u"
    assert rel["time"] == pytest.approx(TIMES, abs=1e-15)
    assert rel["chi"] == pytest.approx(chi, rel=1e-9)
    fit = rel["stretched"]["values"]
    assert fit["tau"] == pytest.approx(TAU, rel=1e-6) and fit["beta"] == pytest.approx(BETA, rel=1e-6)
    table = np.genfromtxt(tmp_path / "all" / "frames.csv", delimiter=",", names=True)
    assert list(table.dtype.names) == list(any_dump.TABLE_COLUMNS)
    assert np.all(table["z"] == 6.0) and np.all(table["n_backbone"] == 36)
    assert table["mean_overlap"] == pytest.approx(delta, rel=1e-9)
    assert table["U"] == pytest.approx(U, rel=1e-9) and table["K"] == pytest.approx(K, rel=1e-9)
    assert table["step"].tolist() == [1000 * k for k in range(len(TIMES))]
    # a slice: every third frame from frame 2, chi normalised by frame 2
    part = any_dump.analyse_dump(dump, frames="2:9:3", kn=KN, etan=1.0, out=tmp_path / "part")
    assert part["relaxation"]["chi"] == pytest.approx(chi[[2, 5, 8]] / chi[2], rel=1e-9)
    assert part["relaxation"]["time"] == pytest.approx(TIMES[[2, 5, 8]] - TIMES[2], abs=1e-15)
    assert part["trajectory"]["last_frame"] == 8 and part["params"]["frame"] == 8
    # without velocities there is no chi(t), and the record says why
    still = tmp_path / "still.dump"
    still.write_text(_lattice_text())
    rec = any_dump.analyse_dump(still, frames="all", kn=KN, out=tmp_path / "still")
    assert "no velocities" in rec["relaxation"]["note"]


@pytest.mark.parametrize(
    "frames, expect", [("0:5:0", "STEP >= 1"), ("a:b", "allowed forms"), ("1:2:3:4", "allowed forms")]
)
def test_bad_frame_selections_are_refused_by_name(tmp_path, frames, expect):
    dump = tmp_path / "lattice.dump"
    dump.write_text(_lattice_text())
    done = subprocess.run(
        [sys.executable, "-m", "analysis", str(dump), "--frames", frames], capture_output=True, text=True
    )
    assert done.returncode == 2 and f"FRAMES = {frames!r}" in done.stderr and expect in done.stderr


@pytest.mark.lammps
def test_the_dumps_of_a_workflow_run_give_the_runs_own_chi(tiny_run, tiny_result, tmp_path):
    """The relaxation dump of a run of the workflow, analysed as any dump (every frame, the
    run's k_n, eta_n and time step): the chi(t) of the run's own analysis (MDAnalysis'
    reader, analysis.run.run_analysis) to round-off."""
    from analysis.core.record import read_run

    status = read_run(tiny_run)["status"]
    params = tiny_result["params"]
    record = any_dump.analyse_dump(
        tiny_run / "dump.relax.lammpstrj",
        frames="all",
        kn=params["kn"],
        etan=params["etan"],
        dt=status["dt"],
        out=tmp_path / "relax",
    )
    own = tiny_result["relaxation"]
    assert len(own["chi"]) > 5 and record["trajectory"]["frames"] == len(own["chi"])
    assert record["relaxation"]["time"] == pytest.approx(own["time"], rel=1e-12, abs=1e-15)
    assert record["relaxation"]["chi"] == pytest.approx(own["chi"], rel=1e-9)
    assert record["assumed"] == [] and record["precision"]["resolution"] is None
    table = np.genfromtxt(tmp_path / "relax" / "frames.csv", delimiter=",", names=True)
    assert table["U"] == pytest.approx(own["U"], rel=1e-9)


BOUNDARIES_INPUT = """# disks between two granular walls (boundary p f p), then shrink-wrapped (s s p), then
# periodic again in a tilted box (change_box triclinic, xy 3, the sheared packing relaxed):
# each dumped with LAMMPS' own contact count per atom (compute contact/atom)
dimension 2
units lj
atom_style sphere
boundary p f p
region box block 0 12 0 12 -0.5 0.5
create_box 2 box
region ins block 0 12 0.8 11.2 -0.5 0.5
create_atoms 1 random 58 4711 ins overlap 0.95 maxtry 1000
create_atoms 2 random 58 4712 ins overlap 0.95 maxtry 1000
set type 1 diameter 1.4
set type 2 diameter 1.0
set group all density 1.0
pair_style granular
pair_coeff * * hooke 1000 5 tangential linear_nohistory 0 0
comm_modify vel yes
fix 1 all nve/sphere
fix 2 all enforce2d
fix 3 all viscous 2
fix 4 all wall/gran granular hooke 1000 5 tangential linear_nohistory 0 0 yplane 0 12
compute cont all contact/atom
timestep 0.001
run 3000
dump w all custom 1 walls.dump id type x y z radius c_cont
dump_modify w format float %.17g time yes units yes
run 0
undump w
change_box all boundary s s p
run 0
dump s all custom 1 shrink.dump.gz id type x y z radius c_cont
dump_modify s format float %.17g
run 0
undump s
change_box all boundary p p p
change_box all triclinic
change_box all xy final 3.0 remap units box
run 200
dump t all custom 1 tilted.dump id x y radius c_cont vx vy
dump_modify t format float %.17g
run 0
"""


@pytest.mark.lammps
def test_lammps_own_contacts_against_walls_shrink_wrapped_and_in_a_tilted_box(tmp_path):
    """The contacts LAMMPS counts (compute contact/atom: pairs closer than r_i + r_j through
    its neighbour lists, images across periodic faces only) equal ours in the three boxes
    of one LAMMPS input: fixed walls in y (with ITEM: UNITS and ITEM: TIME), shrink-wrapped
    in x and y (a .gz dump), and tilted by xy = 3 (a 2D dump without z, with velocities)."""
    (tmp_path / "boundaries.in").write_text(BOUNDARIES_INPUT)
    subprocess.run(
        lammps_executable() + ["-in", "boundaries.in", "-log", "none", "-screen", "none"], cwd=tmp_path, check=True
    )
    from analysis.core.dumps import DumpReader, _table

    for name, flags, tilted in (
        ("walls.dump", "pp ff pp", False),
        ("shrink.dump.gz", "ss ss pp", False),
        ("tilted.dump", "pp pp pp", True),
    ):
        record = any_dump.analyse_dump(tmp_path / name, kn=1000.0, etan=5.0)
        raw = list(DumpReader(tmp_path / name))[-1]
        lammps = _table(raw, name)["c_cont"].sum() / 2
        assert lammps > 100, name  # a contact network, not an empty test
        assert record["static"]["n_contacts_all"] == lammps, name
        assert record["params"]["boundary"] == flags and record["box"]["tilted"] == tilted
    assert record["params"]["units"] is None
    walls = json.loads((tmp_path / "walls.dump.analysis" / "result.json").read_text())
    assert walls["params"]["units"] == "lj" and walls["params"]["time"] == 3.0


def test_the_dump_is_read_once_and_only_the_chosen_frames_parsed(tmp_path, monkeypatch):
    """One pass over the file whatever is asked; the numbers of a frame are parsed only when
    it is analysed: the last of three frames parses one, all three parse three."""
    import analysis.core.dumps as dumps

    dump = _two_frames(tmp_path, 0)  # three complete frames
    opened, parsed = [], []
    real_open, real_table = dumps._open_binary, dumps._table
    monkeypatch.setattr(dumps, "_open_binary", lambda path: opened.append(path) or real_open(path))
    monkeypatch.setattr(dumps, "_table", lambda raw, path: parsed.append(raw["index"]) or real_table(raw, path))
    last = any_dump.analyse_dump(dump, kn=KN, out=tmp_path / "last")
    assert last["params"]["frame"] == 2 and len(opened) == 1 and parsed == [2]
    opened.clear(), parsed.clear()
    every = any_dump.analyse_dump(dump, kn=KN, frames="all", out=tmp_path / "all")
    assert every["trajectory"]["frames"] == 3 and len(opened) == 1 and parsed == [0, 1, 2]


def test_the_picture_and_psi6_by_size_and_by_flag(tmp_path, monkeypatch):
    """By default the picture and psi_6 are made up to PICTURE_MAX_N and PSI6_MAX_N disks
    and skipped above with the reason; --picture and --psi6 make them anyway, --no-picture
    and --no-psi6 skip them.  A triangular lattice has psi_6 = 1."""
    dump = tmp_path / "lattice.dump"
    dump.write_text(_lattice_text())
    small = any_dump.analyse_dump(dump, kn=KN, out=tmp_path / "small")
    assert small["picture"] == "packing.png" and (tmp_path / "small" / "packing.png").is_file()
    assert small["order"]["psi6_global"] == pytest.approx(1.0, abs=1e-9)
    monkeypatch.setattr(any_dump, "PICTURE_MAX_N", 35)
    monkeypatch.setattr(any_dump, "PSI6_MAX_N", 35)
    big = any_dump.analyse_dump(dump, kn=KN, out=tmp_path / "big")
    assert big["picture"] == "not drawn: N = 36 > 35 (--picture draws it)"
    assert not (tmp_path / "big" / "packing.png").exists()
    assert big["order"] is None and big["order_note"] == ("psi_6 not computed: N = 36 > 35 (--psi6 computes it)")
    forced = any_dump.analyse_dump(dump, kn=KN, picture=True, psi6=True, out=tmp_path / "forced")
    assert forced["picture"] == "packing.png" and forced["order"]["psi6_global"] == pytest.approx(1.0, abs=1e-9)
    monkeypatch.undo()
    done = subprocess.run(
        [
            sys.executable,
            "-m",
            "analysis",
            str(dump),
            "--kn",
            "1000",
            "--no-picture",
            "--no-psi6",
            "--out",
            str(tmp_path / "off"),
        ],
        capture_output=True,
        text=True,
    )
    assert done.returncode == 0, done.stderr
    off = json.loads((tmp_path / "off" / "result.json").read_text())
    assert off["picture"] == "not drawn: --no-picture" and off["order"] is None
    assert off["order_note"] == "psi_6 not computed: --no-psi6"
    assert not (tmp_path / "off" / "packing.png").exists()


def _lattice_trajectory(path, n_frames, side=40):
    """``n_frames`` frames of a side x side triangular lattice (overlap 0.02) with small random
    velocities, steps 0, 1, ..."""
    rng = np.random.default_rng(5)
    pos, box = _triangular_lattice(side, side)
    n = len(pos)
    frames = [
        {
            "step": k,
            "bounds": _orthogonal((0, 0, -0.5), (*box, 0.5)),
            "cols": _lattice_cols(
                pos, 0.51, {"mass": np.ones(n), "vx": 1e-3 * rng.normal(size=n), "vy": 1e-3 * rng.normal(size=n)}
            ),
        }
        for k in range(n_frames)
    ]
    path.write_text(_dump_text(frames))
    return path.stat().st_size / n_frames


def test_a_trajectory_is_analysed_in_memory_that_does_not_grow_with_its_length(tmp_path):
    """The peak memory of ``--frames all`` (tracemalloc: Python's and numpy's allocations) on
    40 frames of an N = 1600 packing stays within 1 MB of that on 5 frames; a reader holding
    the frames' text would need 35 frames more, about 35 x 130 kB = 4.6 MB."""
    import tracemalloc

    peaks = {}
    for n_frames in (5, 40):
        per_frame = _lattice_trajectory(tmp_path / f"traj-{n_frames}.dump", n_frames)
        tracemalloc.start()
        record = any_dump.analyse_dump(
            tmp_path / f"traj-{n_frames}.dump",
            frames="all",
            kn=KN,
            etan=1.0,
            out=tmp_path / f"out-{n_frames}",
            picture=False,
        )
        peaks[n_frames] = tracemalloc.get_traced_memory()[1]
        tracemalloc.stop()
        assert record["trajectory"]["frames"] == n_frames
    assert 35 * per_frame > 4e6  # what holding the frames' text would cost
    assert peaks[40] - peaks[5] < 1e6, peaks


def test_every_step_longer_than_a_moment_shows_its_progress(tmp_path, monkeypatch, capsys):
    """The frames, g(xi) and psi_6 steps report progress on stderr (tqdm) once they take
    longer than PROGRESS_DELAY (a few seconds; here 0 s), and nothing with quiet."""
    assert 0 < any_dump.PROGRESS_DELAY <= 5
    dump = tmp_path / "traj.dump"
    _lattice_trajectory(dump, 3, side=6)
    monkeypatch.setattr(any_dump, "PROGRESS_DELAY", 0.0)
    any_dump.analyse_dump(dump, frames="all", kn=KN, out=tmp_path / "loud", quiet=False)
    err = capsys.readouterr().err
    assert "traj.dump: frames" in err and "g(xi)" in err and "psi_6" in err
    any_dump.analyse_dump(dump, frames="all", kn=KN, out=tmp_path / "quiet", quiet=True)
    assert capsys.readouterr().err == ""
