"""The committed copy of a report (workflow.publish) and the records report-so-far fits
(workflow.so_far), on hand-made folders."""

from workflow import publish, so_far


def _touch(folder, *names):
    folder.mkdir(parents=True, exist_ok=True)
    for name in names:
        (folder / name).write_text(name)


FIGURES = ("fig1_phi_c.png", "fig2_scaling.png", "fig3_relaxation.png", "fig4_tau_beta.png")


def test_the_paper_copy_holds_the_tables_figures_and_the_report(tmp_path):
    made = tmp_path / "paper"
    _touch(made, "report.md", "table1.md", "table1.csv", "table2.md", "table2.csv", "fits.json", *FIGURES)
    dest = tmp_path / "results" / "quick" / "report.md"
    assert publish.main([str(made / "report.md"), "--to", str(dest)]) == 0
    copied = sorted(p.name for p in dest.parent.iterdir())
    # no disagreements.md where the campaign made none; fits.json stays in the campaign
    assert copied == sorted(["report.md", "table1.md", "table1.csv", "table2.md", "table2.csv", *FIGURES])


def test_a_paper_copy_without_a_figure_fails_and_copies_nothing(tmp_path, capsys):
    made = tmp_path / "paper"
    _touch(made, "report.md", "table1.md", *FIGURES[:3])
    dest = tmp_path / "results" / "report.md"
    assert publish.main([str(made / "report.md"), "--to", str(dest)]) == 1
    assert "fig4_tau_beta.png is missing" in capsys.readouterr().err
    assert not dest.parent.exists()


def test_a_sweep_copy_replaces_the_figures_of_an_earlier_sweep(tmp_path):
    made = tmp_path / "sweep"
    _touch(made, "report.md", "sweep.csv", "findings.json", "sweep_N.png")
    dest = tmp_path / "results" / "scaling" / "report.md"
    _touch(dest.parent, "sweep_GR.png", "README.md")
    assert publish.main([str(made / "report.md"), "--to", str(dest), "--sweep"]) == 0
    assert sorted(p.name for p in dest.parent.iterdir()) == [
        "README.md",
        "findings.json",
        "report.md",
        "sweep.csv",
        "sweep_N.png",
    ]


def test_report_so_far_fits_the_finished_scans_and_runs_only(tmp_path):
    point = tmp_path / "N-32"
    _touch(point / "rho-1.4" / "scan-ab" / "seed-1", "scan.json")
    _touch(point / "rho-1.4" / "scan-ab" / "seed-2", "growth.log")  # a scan still running
    _touch(point / "rho-1.4" / "branch-cd" / "phi-0.85" / "seed-1", "result.json")
    _touch(point / "rho-2.0" / "phi-0.86" / "seed-3", "result.json")
    _touch(point / "rho-2.0" / "phi-0.87" / "seed-3", "run.json")  # run, not analysed
    found = [p.relative_to(point).as_posix() for p in so_far.finished_records(point)]
    assert found == [
        "rho-1.4/branch-cd/phi-0.85/seed-1/result.json",
        "rho-1.4/scan-ab/seed-1/scan.json",
        "rho-2.0/phi-0.86/seed-3/result.json",
    ]
