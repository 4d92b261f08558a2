"""Tables 1, 2 and Figures 1-4 from a synthetic campaign with known answers."""

import json

import pytest

from analysis.reports import disagreements, figures, paper as paper_report, table1, table2
from analysis.campaign.compare import write_table
from analysis.campaign.reproduction import compute_fits
from builders import write_result_records


@pytest.fixture(scope="module")
def fits(tmp_path_factory, synthetic_runs):
    tmp = tmp_path_factory.mktemp("campaign")
    runs = synthetic_runs(1.4, 0.8475) + synthetic_runs(2.0, 0.8554, a_z=9.66)
    return compute_fits(write_result_records(tmp, runs))


def test_campaign_fits_recover_the_inputs(fits):
    assert set(fits["per_rho"]) == {"1.4", "2.0"}
    crit = fits["per_rho"]["2.0"]["critical"]
    assert crit["free_fit"]["values"]["phi_c"] == pytest.approx(0.8554, abs=1e-4)
    lo, hi = crit["brackets"]["1"]
    assert lo < 0.8554 < hi and lo < crit["fit"]["values"]["phi_c"] < hi
    assert fits["pooled"]["zeta"]["values"]["exponent"] == pytest.approx(0.55, abs=0.02)
    assert fits["pooled"]["eta_plus"]["values"]["exponent"] == pytest.approx(0.96, abs=0.02)
    assert fits["relaxation"]["beta_max_near_phi_c"] == pytest.approx(1.2, rel=1e-6)


def test_table1_R_is_that_of_the_diameters_the_runs_used(fits, tmp_path, synthetic_runs):
    """Eq. (4) of the size-ratio label for old records; the runs' own R where recorded (a
    monodisperse point labelled rho = 1.2 has R = 0, not 1/11)."""
    assert fits["per_rho"]["1.4"]["R"] == pytest.approx(0.4 / 2.4, rel=1e-12)
    mono = [r | {"R": 0.0} for r in synthetic_runs(1.2, 0.84)]
    assert compute_fits(write_result_records(tmp_path, mono))["per_rho"]["1.2"]["R"] == 0.0


def test_tables_and_figures_are_written(fits, tmp_path):
    rows, md = table1.build(fits)
    assert "| 1.4 |" in md and "| 2.0 |" in md
    phi_c = [r for r in rows if r["rho"] == "1.4" and r["quantity"] == "phi_c"][0]
    assert phi_c["paper"] == pytest.approx(0.847454) and abs(phi_c["deviation"]) < 2e-3
    rows2, md2 = table2.build(fits)
    assert "zeta" in md2 and "kappa" in md2 and "beta > 1 seen" in md2
    for name, make_figure in figures.FIGURES.items():
        make_figure(fits, tmp_path)
    assert len(list(tmp_path.glob("fig*.png"))) == 4


def test_comparison_report_flags_and_literature(fits, tmp_path):
    rows1, md1 = table1.build(fits)
    rows2, md2 = table2.build(fits)
    write_table(tmp_path, "table1", rows1, md1, ["rho", "quantity"])
    write_table(tmp_path, "table2", rows2, md2, ["quantity"])
    text = paper_report.build(fits, tmp_path, "N=1024")
    assert "Disagreements" not in text
    # the table of analysis.reports.disagreements, made from these tables, is a section after Table 2
    table = disagreements.markdown(disagreements.rows(tmp_path, None), ["table1.csv"])
    with_it = paper_report.build(fits, tmp_path, "N=1024", table)
    assert with_it.index("## Table 2") < with_it.index("## Disagreements with the paper") < with_it.index("## Figures")
    assert "| phi_c |" in with_it and "| alpha |" in with_it
    assert "Schreck" in text and "| phi_J | 1.4 | 0.84 | 0.84" in text
    assert "Table 1's R column is not Eq. (4) as printed" in text
    assert "dev/err" in text and "N=1024" in text
    assert "## 3D" not in text


def test_a_3d_report_shows_the_3d_literature_not_the_disk_one(fits, tmp_path):
    """Spheres: the O'Hern et al. comparison, and neither the disk literature (phi_J = 0.84)
    nor the paper's 2D consistency notes beside a sphere phi_c."""
    rows1, md1 = table1.build(fits)
    rows2, md2 = table2.build(fits)
    write_table(tmp_path, "table1", rows1, md1, ["rho", "quantity"])
    write_table(tmp_path, "table2", rows2, md2, ["quantity"])
    spheres = json.loads(json.dumps(fits))
    for entry in spheres["per_rho"].values():
        entry["critical"]["dim"] = 3
    text = paper_report.build(spheres, tmp_path, "DIM=3")
    assert "## 3D: against the literature" in text and "O'Hern" in text
    assert "Schreck" not in text and "Independent values from the literature" not in text
    assert "The paper's own numbers" not in text
    assert "DIM=3" in text and "Runs analysed at git commit" in text
    # frictionless spheres are isostatic at z_c = 2d = 6, a finite packing at 6 - 4/N'
    assert "z jumps to z_c = 6" in text and "z_c = 4" not in text
    assert "6 - 4/N'" in text or "Delta z" not in text


def test_sweep_report_tabulates_each_point_s_own_fits(tmp_path, fits):
    """Two sweep points: each row carries its own point's fitted values, and an exponent the
    fits gain (here a made-up 'omega') appears without touching the sweep report."""
    from analysis.reports import sweep as sweep_report

    paths = []
    for n, scale in ((256, 1.0), (1024, 1.1)):
        point = json.loads(json.dumps(fits))
        point["pooled"]["mu"]["values"]["exponent"] *= scale
        point["pooled"]["omega"] = {"values": {"exponent": 0.5 * scale}, "errors": {"exponent": 0.01}}
        folder = tmp_path / f"N-{n}" / "paper"
        folder.mkdir(parents=True)
        (folder / "fits.json").write_text(json.dumps(point))
        paths.append(folder / "fits.json")
    assert sweep_report.main(["--out", str(tmp_path / "sweep"), "--sweep", "N", *map(str, paths)]) == 0
    text = (tmp_path / "sweep" / "report.md").read_text()
    mu = fits["pooled"]["mu"]["values"]["exponent"]
    header = next(line for line in text.splitlines() if line.startswith("| N | runs | mu"))
    assert " omega " in header.split("|")
    column = header.split("|").index(" mu ")
    for n, scale in (("256", 1.0), ("1024", 1.1)):
        exponent_row = next(line for line in text.splitlines() if line.startswith(f"| {n} | {fits['n_results']} |"))
        assert float(exponent_row.split("|")[column].split("±")[0]) == pytest.approx(mu * scale, abs=0.01)
    assert (tmp_path / "sweep" / "sweep.csv").read_text().count("\n") == 1 + 2 * len(fits["per_rho"])


def test_the_report_gives_mu_against_each_configurations_jamming_point_where_measured():
    from analysis.reports.paper import _exponents_per_rho_lines

    fit = {"values": {"mu": 0.84}, "errors": {"mu": 0.03}}
    own = {"values": {"exponent": 0.998}, "errors": {"exponent": 0.002}, "n_points": 14}
    per_rho = {
        "2.0": {"critical": {"fit": fit, "configuration_fit": own}, "amplitudes": {}, "not_relaxed": []},
        "2.4": {"critical": {"fit": fit}, "amplitudes": {}, "not_relaxed": []},
    }
    lines = _exponents_per_rho_lines(per_rho)
    row = {line.split(" | ")[0].strip("| "): line.split(" | ") for line in lines if line.startswith("| 2.")}
    assert row["2.0"][1:3] == ["0.840 ± 0.030", "0.998 ± 0.002 (14 points)"]
    assert row["2.4"][2] == "-"
