"""pair_style disk/hooke (the project's plugin) against LAMMPS' pair_style granular.

Both implement Eq. (2), f = k_n delta - eta_n v_n along the normal with a constant eta_n.  On
one grown packing with large random velocities (the damping is a sizeable part of every
force), forces, per-atom and total virial and the elastic energy U must agree to 1e-12
relative, with newton on and off and on 1 and 2 MPI ranks; U also equals the analysis' own
sum k_n delta^2/2 and the harmonic/cut measurement the template uses with granular.
"""

import subprocess
from pathlib import Path

import numpy as np
import pytest

from analysis.run.contacts import contact_forces, elastic_energy, find_contacts
from analysis.core.dumps import frame_data, open_dump
from builders import TINY_RUN
from tests.tools.contact_law import contact_law_commands
from workflow.plugin import ensure_built, plugin_key, plugin_path
from workflow.run import lammps_executable, mpi_launcher, run_simulation

pytestmark = pytest.mark.lammps
KN, ETAN = 4.0e5, 1.0
TOL = 1e-12


def _velocities(n, scale=300.0, seed=12345):
    """Velocities that make eta_n v_n a sizeable fraction of k_n delta (delta ~ 1e-2)."""
    return np.random.default_rng(seed).normal(0.0, scale, size=(n, 2))


def _write_data(path, ids, types, radius, pos, vel, box):
    """A LAMMPS data file (atom_style sphere) of disks (2D: pos, vel, box of 2 columns) or
    spheres (3D)."""
    g = "{:.17g}".format
    dim = pos.shape[1]
    pos3 = np.column_stack([pos, np.zeros(len(pos))]) if dim == 2 else pos
    vel3 = np.column_stack([vel, np.zeros(len(vel))]) if dim == 2 else vel
    zlo, zhi = ("-0.5", "0.5") if dim == 2 else ("0", g(box[2]))
    lines = [
        "packing with random velocities",
        "",
        f"{len(ids)} atoms",
        "2 atom types",
        f"0 {g(box[0])} xlo xhi",
        f"0 {g(box[1])} ylo yhi",
        f"{zlo} {zhi} zlo zhi",
        "",
        "Atoms # sphere",
        "",
    ]
    lines += [f"{i} {t} {g(2 * r)} 1.0 {g(x)} {g(y)} {g(z)}" for i, t, r, (x, y, z) in zip(ids, types, radius, pos3)]
    lines += ["", "Velocities", ""]
    lines += [f"{i} {g(vx)} {g(vy)} {g(vz)} 0.0 0.0 0.0" for i, (vx, vy, vz) in zip(ids, vel3)]
    path.write_text("\n".join(lines) + "\n")


def _lammps_forces(folder, data, pair, newton, ranks, sig=(1.0, 1.0 / 1.4), dim=2):
    """Forces, per-atom virial, total virial and U of one `run 0` on the data file."""
    folder.mkdir(parents=True, exist_ok=True)
    law = contact_law_commands(KN, ETAN, pair=pair)
    script = [
        "units lj",
        f"dimension {dim}",
        f"newton {newton}",
        "atom_style sphere 1",
        "atom_modify map array",
        "boundary p p p",
        "comm_modify vel yes",
        *[c for c in law if c.startswith("plugin")],
        f"read_data {data}",
        *[c for c in law if not c.startswith("plugin")],
        "neighbor 0.1 bin",
        "compute sa all stress/atom NULL virial",
        "compute pv all pressure NULL virial",
        "thermo_style custom step pe c_pv[1] c_pv[2] c_pv[4]",
        "thermo_modify norm no",
        "run 0",
        "variable pv1 equal c_pv[1]",
        "variable pv2 equal c_pv[2]",
        "variable pv4 equal c_pv[4]",
        "variable u equal pe",
        'print "$(v_u:%.17g) $(v_pv1:%.17g) $(v_pv2:%.17g) $(v_pv4:%.17g)" file totals.txt',
        "write_dump all custom forces.dump id fx fy fz c_sa[1] c_sa[2] c_sa[4] modify sort id format float %.17g",
    ]
    if pair == "granular":
        script += [
            "pair_style hybrid/scaled 1.0 granular 0.0 harmonic/cut",
            law[1].replace("pair_coeff * * ", "pair_coeff * * granular "),
            f"pair_coeff 1 1 harmonic/cut {0.5 * KN!r} {sig[0]!r}",
            f"pair_coeff 1 2 harmonic/cut {0.5 * KN!r} {0.5 * (sig[0] + sig[1])!r}",
            f"pair_coeff 2 2 harmonic/cut {0.5 * KN!r} {sig[1]!r}",
            "compute upair all pair harmonic/cut",
            "thermo_style custom step c_upair",
            "run 0",
            'print "$(c_upair:%.17g)" file energy.txt',
        ]
    (folder / "in.lammps").write_text("\n".join(script) + "\n")
    subprocess.run(
        mpi_launcher(ranks) + lammps_executable() + ["-in", "in.lammps", "-nocite"],
        cwd=folder,
        check=True,
        capture_output=True,
        text=True,
    )
    totals = np.array((folder / "totals.txt").read_text().split(), dtype=float)
    rows = np.loadtxt(folder / "forces.dump", skiprows=9)
    u = float((folder / "energy.txt").read_text()) if pair == "granular" else totals[0]
    return {"ids": rows[:, 0], "force": rows[:, 1:4], "stress": rows[:, 4:7], "virial": totals[1:], "U": u}


def _close(a, b):
    return np.abs(a - b).max() <= TOL * np.abs(b).max()


@pytest.fixture(scope="module")
def packing(tmp_path_factory):
    """The stored grown packing (tests/data, 128 disks near jamming) with random velocities:
    no LAMMPS run of the template is needed to make it."""
    dump = Path(__file__).resolve().parent / "data" / "packing-128.lammpstrj"
    u = open_dump(dump)
    f = frame_data(u.trajectory[-1], dump, types=u.atoms.types, trajectory=u.trajectory)
    vel = _velocities(f.n)
    data = tmp_path_factory.mktemp("packing") / "packing.data"
    _write_data(data, f.ids, f.types, f.radius, f.pos, vel, f.box)
    return f, vel, data


@pytest.fixture(scope="module")
def reference(packing, tmp_path_factory):
    """pair granular, newton on, one rank: the reference."""
    return _lammps_forces(tmp_path_factory.mktemp("ref"), packing[2], "granular", "on", 1)


@pytest.mark.parametrize("newton,ranks", [("on", 1), ("off", 1), ("on", 2), ("off", 2)])
def test_disk_hooke_equals_granular(packing, reference, tmp_path, newton, ranks):
    got = _lammps_forces(tmp_path / "disk", packing[2], "disk", newton, ranks)
    assert np.array_equal(got["ids"], reference["ids"])
    assert _close(got["force"], reference["force"])
    assert _close(got["stress"], reference["stress"])
    assert _close(got["virial"], reference["virial"])
    assert got["U"] == pytest.approx(reference["U"], rel=TOL)


@pytest.mark.parametrize("newton,ranks", [("on", 1), ("off", 1), ("on", 2), ("off", 2)])
def test_disk_hooke_equals_granular_in_3d(tmp_path, newton, ranks):
    """Spheres: 120 of two sizes placed at random in a periodic cube (volume fraction 0.34,
    many overlaps, some deep), with random velocities in all three directions."""
    rng = np.random.default_rng(7)
    n, side = 120, 5.0
    types = np.repeat([1, 2], n // 2)
    radius = np.where(types == 1, 0.5, 0.5 / 1.4)
    pos = rng.uniform(0.0, side, size=(n, 3))
    data = tmp_path / "spheres.data"
    _write_data(data, np.arange(1, n + 1), types, radius, pos, rng.normal(0, 300, (n, 3)), (side, side, side))
    ref = _lammps_forces(tmp_path / "gran", data, "granular", "on", 1, dim=3)
    got = _lammps_forces(tmp_path / "disk", data, "disk", newton, ranks, dim=3)
    assert np.abs(ref["force"][:, 2]).max() > 0.1 * np.abs(ref["force"]).max()  # truly 3D
    assert _close(got["force"], ref["force"]) and _close(got["stress"], ref["stress"])
    assert _close(got["virial"], ref["virial"])
    assert got["U"] == pytest.approx(ref["U"], rel=TOL) and got["U"] > 0


@pytest.mark.parametrize("newton,ranks", [("off", 1), ("on", 2)])
def test_granular_reference_is_itself_consistent(packing, reference, tmp_path, newton, ranks):
    got = _lammps_forces(tmp_path / "gran", packing[2], "granular", newton, ranks)
    assert _close(got["force"], reference["force"]) and _close(got["virial"], reference["virial"])


def test_the_forces_are_eq2_with_damping(packing, reference):
    """The reference itself is Eq. (2) with eta_n v_n, and the damping is not negligible in
    it: leaving it out (or flipping its sign) moves the forces far beyond the tolerance."""
    f, vel, _ = packing
    c = find_contacts(f.pos, f.radius, f.box)
    order = np.argsort(f.ids)

    def net(v, etan):
        force, _ = contact_forces(c, v, KN, etan)
        fvec = force[:, None] * c.dvec / c.dist[:, None]
        out = np.zeros_like(f.pos)
        np.add.at(out, c.i, fvec)
        np.add.at(out, c.j, -fvec)
        return out[order]

    reference = reference | {"force": reference["force"][:, :2]}
    assert np.abs(net(vel, ETAN) - reference["force"]).max() < 1e-9 * np.abs(reference["force"]).max()
    without = net(vel, 0.0)
    assert np.abs(without - reference["force"]).max() > 1e-2 * np.abs(reference["force"]).max()
    assert reference["U"] == pytest.approx(elastic_energy(c, KN), rel=1e-12)
    # the virial: P_xx + P_yy of LAMMPS' compute pressure (virial only) = sum r_ij f_ij / L^2,
    # the paper's p, from the same contacts (with the damping part of each force)
    force, _ = contact_forces(c, vel, KN, ETAN)
    p_paper = np.sum(c.dist * force) / np.prod(f.box)
    assert reference["virial"][0] + reference["virial"][1] == pytest.approx(p_paper, rel=1e-9)


def test_a_branch_relaxed_with_both_styles_gives_the_same_packing(tmp_path):
    """The same restart relaxed for t = 0.1 (2000 steps) with disk/hooke and with granular:
    <delta>, z and p equal to 1e-9."""
    from analysis.run.run_analysis import analyse_run

    growth = {**TINY_RUN, "grow_dump": 0, "branch_phis": [0.86, 0.88]}
    run_simulation(tmp_path / "growth", growth, quiet=True)
    static = {}
    for pair in ("disk", "granular"):
        out = tmp_path / pair
        run_simulation(
            out,
            {
                **TINY_RUN,
                "grow_dump": 0,
                "pair": pair,
                "tmax": 0.1,
                "restart_in": str(tmp_path / "growth" / "restart.phi-0.88.bin"),
            },
            quiet=True,
        )
        static[pair] = analyse_run(out)["static"]
        log = (out / "log.lammps").read_text()
        # granular's energy measurement (harmonic/cut) shows which style ran
        assert f"pair={pair} " in log and ("harmonic/cut" in log) == (pair == "granular")
    assert static["disk"]["z"] > 4  # a jammed network
    for key in ("mean_overlap", "max_overlap", "z", "pressure", "U"):
        assert static["disk"][key] == pytest.approx(static["granular"][key], rel=1e-9), key


def test_relaxation_energy_is_tallied_by_the_pair_style(tiny_run, tiny_result):
    """With disk/hooke the template measures U by the style's own tally, without the
    harmonic/cut stand-in that pair granular needs, and that U equals the analysis' sum
    k_n delta^2/2 at every checkpoint."""
    log = (tiny_run / "log.lammps").read_text()
    assert "c_upair" in log and "harmonic/cut" not in log
    assert tiny_result["checks"]["U_vs_lammps_max_relative_deviation"] < 1e-10


def test_plugin_is_keyed_by_source_and_built_once(tmp_path):
    path = ensure_built()
    assert path == plugin_path() and path.is_file()
    assert plugin_key() in path.name
    mtime = path.stat().st_mtime_ns
    assert ensure_built() == path and path.stat().st_mtime_ns == mtime  # not rebuilt


def test_missing_compiler_names_the_fallback(tmp_path, monkeypatch):
    from workflow import plugin

    monkeypatch.setenv("CXX", "no-such-compiler")
    monkeypatch.setenv("PATH", str(tmp_path))  # no g++ or c++ either
    with pytest.raises(plugin.PluginError, match="PAIR=granular"):
        plugin.build(tmp_path / "lib.so")
    assert not (tmp_path / "lib.so").exists()
