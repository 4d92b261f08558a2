"""The pipeline through Make: a tiny campaign end to end, and bad input refused up front."""

import json
import shutil
import os
import subprocess
from pathlib import Path

import pytest

from builders import seed_plugin

ROOT = Path(__file__).resolve().parents[1]
pytestmark = pytest.mark.slow


def make(*args, build, compiled=True):
    """make ARGS with BUILD = ``build``; ``compiled``: the project's plugin seeded there first."""
    if compiled:
        seed_plugin(build)
    env = {k: v for k, v in os.environ.items() if not k.startswith("MAKE")}
    return subprocess.run(
        ["make", "--no-print-directory", f"BUILD={build}", *args],
        cwd=ROOT,
        capture_output=True,
        text=True,
        env=env,
        timeout=600,
    )


def test_smoke_campaign_produces_the_report(tmp_path):
    before = make("status", "PRESET=smoke", "RHOS=1.4", build=tmp_path)
    assert before.returncode == 0 and before.stdout.strip().endswith(": 2 pending"), before.stdout
    proc = make("rho-1.4", "PRESET=smoke", build=tmp_path)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    reports = list(tmp_path.glob("smoke-*/rho-1.4/report/report.md"))
    assert len(reports) == 1
    text = reports[0].read_text()
    for phi in ("0.8400", "0.8800"):
        assert f"| {phi} |" in text
    for fig in ("fig_static.png", "fig_chi.png"):
        assert (reports[0].parent / fig).stat().st_size > 10_000
    runs = list(tmp_path.glob("smoke-*/rho-1.4/phi-*/seed-1/result.json"))
    assert len(runs) == 2
    result = json.loads(runs[0].read_text())
    assert result["static"]["n"] == 32 and result["params"]["gr"] == 0.1
    # nothing left to do: a second make runs nothing
    again = make("rho-1.4", "PRESET=smoke", build=tmp_path)
    assert again.returncode == 0 and "workflow.run" not in again.stdout
    after = make("status", "PRESET=smoke", "RHOS=1.4", build=tmp_path)
    assert after.stdout.strip().endswith(": 2 analysed") and "stop=" in after.stdout


@pytest.mark.parametrize(
    "args,expect",
    [
        (["N=31"], "N = 31 must be even"),
        (["GR=0"], "GR (gr) = 0 is outside the allowed range (0, 0.1]"),
        (["PHIS=0.85 1.3"], "PHI (phi) = 1.3 is outside the allowed range (0, 1)"),
        (["PHI0=0.6"], "PHI0 (phi0) = 0.6 is outside the allowed range (0, 0.45]"),
    ],
)
def test_bad_parameters_stop_make_before_lammps(tmp_path, args, expect):
    proc = make("rho-1.4", "PRESET=smoke", *args, build=tmp_path)
    assert proc.returncode != 0
    assert expect in proc.stderr
    assert not list(tmp_path.rglob("log.lammps"))


def test_unknown_preset_and_size_ratio(tmp_path):
    proc = make("PRESET=nope", build=tmp_path)
    assert proc.returncode != 0 and "no preset file inputs/presets/nope.mk" in proc.stderr
    proc = make("rho-3.0", "PRESET=smoke", build=tmp_path)
    assert proc.returncode != 0 and "the size ratios are 1.2 1.4" in proc.stderr
    proc = make("PRESET=smoke", "RHO=0.8", build=tmp_path)
    assert proc.returncode != 0 and "no target rho-0.8" in proc.stderr


def test_reproduction_report_through_make(tmp_path):
    """make report: campaign over two size ratios and seeds, tables, figures, results copy."""
    proc = make(
        "report",
        "PRESET=smoke",
        "RHOS=1.4 2.0",
        "SEEDS=1 2",
        "PHIS=0.84 0.86 0.88 0.90",
        f"RESULTS={tmp_path / 'results'}",
        build=tmp_path,
    )
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    report = tmp_path / "results" / "smoke" / "report.md"
    text = report.read_text()
    assert "## Table 1" in text and "| 1.4 | 0.167 |" in text and "| 2.0 | 0.333 |" in text
    for fig in ("fig1_phi_c.png", "fig2_scaling.png", "fig3_relaxation.png", "fig4_tau_beta.png"):
        assert (report.parent / fig).is_file()
    assert len(list(tmp_path.glob("smoke-*/rho-*/phi-*/seed-*/result.json"))) == 16
    # made from the results alone: remaking it from the same results gives the same text
    before = text
    for made in tmp_path.glob("smoke-*/paper/*"):
        made.unlink()  # fits, tables, figures and report are made again from the results
    again = make(
        "report",
        "PRESET=smoke",
        "RHOS=1.4 2.0",
        "SEEDS=1 2",
        "PHIS=0.84 0.86 0.88 0.90",
        f"RESULTS={tmp_path / 'results'}",
        build=tmp_path,
    )
    assert again.returncode == 0 and report.read_text() == before


def test_branched_campaign_through_make(tmp_path):
    proc = make("rho-1.4", "PRESET=smoke", "BRANCH=yes", build=tmp_path)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    growths = list(tmp_path.glob("smoke-*/rho-1.4/branch-*/seed-1/growth/run.json"))
    assert len(growths) == 1
    assert proc.stdout.count("workflow.run") == 3  # one growth, two relaxations
    runs = list(tmp_path.glob("smoke-*/rho-1.4/branch-*/phi-*/seed-1/result.json"))
    assert len(runs) == 2
    for path in runs:
        result = json.loads(path.read_text())
        assert result["checks"]["m_L"] == pytest.approx(1.0, rel=1e-12)
        assert result["params"]["restart_in"].endswith(f"restart.phi-{result['phi']:g}.bin")
    assert list(tmp_path.glob("smoke-*/rho-1.4/report/report.md"))


SCAN = (
    "PRESET=smoke",
    "BRANCH=scan",
    "SCAN_1.4=0.83 0.86",
    "SCAN_STEP=5e-3",
    "SCAN_FAR=0.03",
    "SCAN_OFFSETS=1",
    "PHI_TOL=1e-3",
    "SCAN_DPHI=2e-3 2e-2",
    "N=64",
    "TMAX=30",
    "SEEDS=1",
)


def test_scan_campaign_through_make(tmp_path):
    """BRANCH=scan: one growth, a bisection over its branches (probes decided near rest),
    the refinement below the grid by regrowth, the statics points above phi_c."""
    from analysis.campaign.critical import is_jammed, load_runs

    proc = make("rho-1.4", *SCAN, build=tmp_path)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    (scan_file,) = tmp_path.glob("smoke-*/rho-1.4/scan-*/seed-1/scan.json")
    scan = json.loads(scan_file.read_text())
    grid = scan["grid"]
    assert grid == ["0.83", "0.835", "0.84", "0.845", "0.85", "0.855", "0.86", "0.89"]
    lo, hi = scan["bracket"]
    glo, ghi = scan["grid_bracket"]
    assert hi is not None, "the grid reaches the jamming point of this packing"
    if glo is not None:
        assert grid.index(ghi) == grid.index(glo) + 1
        # refined below the grid: 5e-3 halved three times is within PHI_TOL = 1e-3
        assert float(glo) <= float(lo) < float(hi) <= float(ghi)
        assert float(hi) - float(lo) <= 1e-3 and len(scan["refined"]) == 3
    for run in scan["runs"] + scan["probes"]:  # the verdicts are the analysis' own
        (record,) = load_runs([run["result"]])
        assert run["jammed"] == is_jammed(record)
        if run["phi"] in scan["probed"]:  # bisection: unjammed below the bracket, jammed above
            assert run["jammed"] == (float(run["phi"]) >= float(hi)) or run["phi"] in scan["non_monotonic"]
    assert {p["phi"] for p in scan["probes"]} == set(scan["probed"])
    assert all(
        json.loads(open(p["result"]).read())["stop_reason"] != "tmax"
        or json.loads(open(p["result"]).read())["decided_by"] == "minimiser"
        for p in scan["probes"]
    )
    relaxed = {run["phi"] for run in scan["runs"]}
    assert "0.89" in relaxed and len(relaxed) == 4  # two delta phi, one grid step, the far one
    assert len(scan["probes"]) < len(grid) + 3  # the bisection did not probe every branch
    assert list(tmp_path.glob("smoke-*/rho-1.4/report/report.md"))
    status = make("status", *SCAN, "RHOS=1.4", build=tmp_path).stdout
    assert "scan scanned" in status and "phi_c in" in status and "1 scans scanned" in status
    # a scan resumes: an unfinished relaxation is made again, the others are kept
    victim = scan_file.parent.parent / f"phi-{scan['runs'][0]['phi']}" / "seed-1"
    kept = {p: p.stat().st_mtime for p in scan_file.parent.parent.glob("*/seed-1/run.json") if p.parent != victim}
    (victim / "run.json").unlink()  # as if killed while that relaxation ran
    (victim / "result.json").unlink()
    scan_file.unlink()
    for made in tmp_path.glob("smoke-*/rho-1.4/report/*"):
        made.unlink()
    again = make("rho-1.4", *SCAN, build=tmp_path)
    assert again.returncode == 0, again.stdout[-3000:] + again.stderr[-3000:]
    assert again.stdout.count("finished: relaxation") == 1
    assert json.loads(scan_file.read_text())["runs"] == scan["runs"]
    assert all(p.stat().st_mtime == t for p, t in kept.items())


def test_pair_style_keys_the_campaign_and_the_plugin_is_a_prerequisite(tmp_path):
    folders = {
        pair: make("print-campaign", "PRESET=smoke", f"PAIR={pair}", build=tmp_path, compiled=False).stdout.strip()
        for pair in ("disk", "granular")
    }
    assert folders["disk"] != folders["granular"]
    # a dry run of a disk campaign builds the plugin first and passes its path to every run
    dry = make("-n", "rho-1.4", "PRESET=smoke", "PAIR=disk", build=tmp_path, compiled=False).stdout
    assert "workflow.plugin build --out" in dry
    assert dry.count("plugin=") == dry.count("-m workflow.run") > 0
    dry = make("-n", "rho-1.4", "PRESET=smoke", "PAIR=granular", build=tmp_path).stdout
    assert "plugin=" not in dry and "workflow.plugin build" not in dry
    bad = make("rho-1.4", "PRESET=smoke", "PAIR=lj", build=tmp_path)
    assert bad.returncode != 0 and "PAIR (pair) = 'lj': one of disk, granular" in bad.stderr


SWEEP = ("PRESET=smoke", "SWEEP=N=32,48", "RHOS=1.4", "SEEDS=1", "PHIS=0.84 0.88")


def test_sweep_over_N_through_make(tmp_path):
    """make sweep: one campaign, the swept N in the folders, fits per sweep point, never pooled."""
    from analysis.campaign.critical import load_runs
    from analysis.core import record as space

    proc = make("sweep", *SWEEP, build=tmp_path)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    (campaign,) = tmp_path.glob("smoke-*")
    results = space.find(campaign, "result")
    assert len(results) == 4
    for path in results:  # the folder names the swept value the run was made with
        assert space.read_result(path).N == space.parse(path)["N"]
    for n in (32, 48):
        fits = json.loads((campaign / f"N-{n}" / "paper" / "fits.json").read_text())
        assert fits["n_results"] == 2 and fits["per_rho"]["1.4"]["N"] == [n]
    with pytest.raises(ValueError, match=r"differ in N \(32, 48\)"):
        load_runs(results)  # the runs of two sweep points are never fitted together
    report = (campaign / "sweep" / "report.md").read_text()
    assert "# Sweep over N" in report
    for n in (32, 48):  # one exponent row (2 runs) and one phi_c row (rho 1.4) per point
        assert sum(line.startswith(f"| {n} | 2 |") for line in report.splitlines()) == 1
        assert sum(line.startswith(f"| {n} | 1.4 |") for line in report.splitlines()) == 1
    assert (campaign / "sweep" / "sweep_N.png").stat().st_size > 10_000
    again = make("sweep", *SWEEP, build=tmp_path)
    assert again.returncode == 0 and "workflow.run" not in again.stdout
    # the report of what has finished, nothing simulated: the same rows as the sweep report;
    # with one point's runs gone, that point is left out and nothing is run to remake it
    rows = [l for l in report.splitlines() if l.startswith(("| 32 |", "| 48 |"))]
    so_far = make("report-so-far", *SWEEP, build=tmp_path)
    assert so_far.returncode == 0, so_far.stdout[-3000:] + so_far.stderr[-3000:]
    text = (campaign / "sweep-so-far" / "report.md").read_text()
    assert [l for l in text.splitlines() if l.startswith(("| 32 |", "| 48 |"))] == rows
    shutil.rmtree(campaign / "N-48" / "rho-1.4")
    shutil.rmtree(campaign / "N-32" / "paper")  # a point whose fits were never made
    so_far = make("report-so-far", *SWEEP, build=tmp_path)
    assert so_far.returncode == 0 and "workflow.run" not in so_far.stdout
    assert "N-48: nothing finished" in so_far.stdout
    text = (campaign / "sweep-so-far" / "report.md").read_text()
    assert any(l.startswith("| 32 |") for l in text.splitlines())
    assert not any(l.startswith("| 48 |") for l in text.splitlines())


def test_one_at_a_time_sweep_with_its_own_size_ratios_through_make(tmp_path):
    """SWEEP parts (";"), each with its RHOS: the scaling preset's shape at the smoke scale;
    the sweep report gains the finite-size and rate sections."""
    from analysis.core import record as space

    args = ("PRESET=smoke", "SWEEP=N=32,48 RHOS=1.4; GR=0.1,0.05 RHOS=1.4,2.0", "SEEDS=1", "PHIS=0.84 0.88")
    proc = make("sweep", *args, build=tmp_path)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    (campaign,) = tmp_path.glob("smoke-*")
    ran = sorted((w["N"], w["gr"], w["rho"]) for w in map(space.parse, space.find(campaign, "result")))
    # the base point (32, 0.1) runs both parts' size ratios, the others their part's only
    assert ran == sorted(
        [(32, 0.1, 1.4)] * 2
        + [(32, 0.1, 2.0)] * 2
        + [(48, 0.1, 1.4)] * 2
        + [(32, 0.05, 1.4)] * 2
        + [(32, 0.05, 2.0)] * 2
    )
    report = (campaign / "sweep" / "report.md").read_text()
    assert "## Finite size: phi_c against N" in report and "## Growth rate: phi_c against g_r" in report
    assert (campaign / "sweep" / "scaling_phi_c_N.png").is_file()


def test_size_distribution_sweep_through_make(tmp_path):
    """DIST swept (the beyond preset's shape at the smoke scale): each distribution is a sweep
    point of its own, and the sweep report gains Fig. 1 extended and the same-R test."""
    from analysis.core import sizes, record as space

    args = (
        "PRESET=smoke",
        "SWEEP=DIST=bidisperse,lognormal,mono",
        "RHOS=1.4",
        "SEEDS=1",
        "PHIS=0.84 0.88",
        "UNITS=mean",
    )
    proc = make("sweep", *args, build=tmp_path)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    (campaign,) = tmp_path.glob("smoke-*")
    results = space.find(campaign, "result")
    assert sorted(space.parse(p)["dist"] for p in results) == ["bidisperse"] * 2 + ["lognormal"] * 2 + ["mono"] * 2
    for path in results:
        record = space.read_result(path)
        assert record.params["dist"] == space.parse(path)["dist"]
        # UNITS = mean: every distribution inserted by the workflow, with mean diameter 1
        assert record.params["unit_length"] == "mean"
        assert (Path(path).parent / "insert.data").exists()
        assert record.data["sizes"]["mean_diameter"] == pytest.approx(1.0, abs=1e-12)
        measured = record.data["sizes"]["R"]
        expected = sizes.relative_std(sizes.diameters(record.params["dist"], 32, rho=1.4))
        assert measured == pytest.approx(expected, rel=1e-9)
    report = (campaign / "sweep" / "report.md").read_text()
    assert "## Beyond the paper: does R alone decide phi_c?" in report
    rows = (campaign / "sweep" / "phi_c_vs_R.csv").read_text().splitlines()
    assert rows[0].startswith("dist,rho,R,skewness")
    by_dist = {line.split(",")[0]: float(line.split(",")[2]) for line in rows[1:]}
    assert by_dist["mono"] == 0.0
    assert by_dist["bidisperse"] == pytest.approx(sizes.matching_R(1.4), rel=1e-12)
    assert (campaign / "sweep" / "fig1_extended.png").stat().st_size > 10_000


def test_spheres_through_make(tmp_path):
    """DIM=3 through Make: a 3D campaign runs, is analysed with z_c = 6, and is reported."""
    from analysis.core import record as space

    args = ("PRESET=smoke", "DIM=3", "PHI0=0.30", "N=64", "PHIS=0.60 0.72", "SEEDS=1")
    proc = make("rho-1.4", *args, build=tmp_path)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    (campaign,) = tmp_path.glob("smoke-*")
    results = [space.read_result(p) for p in space.find(campaign, "result")]
    assert len(results) == 2
    dense = max(results, key=lambda r: r.phi)
    assert dense.static["dim"] == 3 and dense.static["z_iso"] == 6
    assert dense.static["z"] > 6 and dense.data["order"] is None
    assert list(campaign.glob("rho-1.4/report/report.md"))
    # smoke's PHI0 = 0.40 is a 2D value: DIM = 3 given takes 3D's largest, 0.3, and says so
    dry = make("-n", "rho-1.4", "PRESET=smoke", "DIM=3", "N=128", build=tmp_path)
    assert dry.returncode == 0 and "with DIM = 3 PHI0 = 0.3" in dry.stderr
    assert "phi0=0.3 " in dry.stdout and "phi0=0.4" not in dry.stdout
    # ... but a PHI0 given is checked, not replaced
    bad = make("rho-1.4", "PRESET=smoke", "DIM=3", "PHI0=0.4", "N=128", build=tmp_path)
    assert bad.returncode != 0 and "PHI0 (phi0) = 0.4 with DIM = 3" in bad.stderr
    # smoke's N = 32 spheres: a box too small for g(xi), refused before anything runs
    small = make("rho-1.4", "PRESET=smoke", "DIM=3", build=tmp_path / "small")
    assert small.returncode != 0 and "allowed N >= 64" in small.stderr
    assert "workflow.run" not in small.stdout and not list((tmp_path / "small").glob("smoke-*/rho-*"))
