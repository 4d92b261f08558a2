"""The benchmark code on tiny systems (make bench runs it at full size; no timing is tested)."""

import json
import re

import pytest

from tests.tools.bench import loop_times, main, md_rate

pytestmark = pytest.mark.slow


def test_loop_times_are_read_from_a_lammps_log(tmp_path):
    log = tmp_path / "log.lammps"
    log.write_text(
        "Loop time of 0.5 on 2 procs for 1000 steps with 64 atoms\n\nx\n"
        "Loop time of 1e-06 on 2 procs for 0 steps with 64 atoms\n"
        "Loop time of 1.5 on 2 procs for 3000 steps with 64 atoms\n"
    )
    assert loop_times(log)[0] == (0.5, 2, 1000, 64)
    rate = md_rate(log)
    assert rate["runs"] == 2 and rate["rate"] == pytest.approx(64 * 4000 / 2.0)


def test_tiny_bench_runs_and_reports(tmp_path):
    assert main(["--out", str(tmp_path), "--size", "tiny", "--jobs", "1"]) == 0
    rec = json.loads((tmp_path / "bench.json").read_text())
    md = rec["md_throughput"]
    for stage in ("growth", "relax"):
        assert md[f"{stage}_project"]["md"]["rate"] > 0 and md[f"{stage}_naive"]["md"]["rate"] > 0
        # the two pair styles side by side, each with LAMMPS' timing breakdown
        assert md[f"{stage}_project"]["pair"] == "disk"
        assert md[f"{stage}_granular"]["pair"] == md[f"{stage}_naive"]["pair"] == "granular"
        timing = md[f"{stage}_granular"]["timing"]
        assert timing["runs_with_breakdown"] > 0 and timing["Pair"] > 0
    assert {(p["pair"], p["ranks"]) for p in rec["scaling"]["points"] if p["N"] == 128} == {
        ("disk", 1),
        ("disk", 2),
        ("granular", 2),
        ("before", 2),
    }
    # the settings before the plugin: granular integrated by nve/sphere with enforce2d
    before = (tmp_path / "relax-before" / "in.lammps").read_text()
    assert "fix             integrate all nve/sphere disc" in before and "enforce2d" in before
    assert md["relax_before"]["pair"] == "granular"
    # the naive baseline rebuilt its lists every step, the project only when needed
    inputs = {name: (tmp_path / f"relax-{name}" / "in.lammps").read_text() for name in ("project", "naive")}
    assert "variable neigh_check index no " in inputs["naive"]
    assert "variable neigh_check index yes " in inputs["project"]
    # the same start, integrated with other list settings: the same trajectory to round-off
    assert rec["relax_convergence"]["rows"]["project_vs_naive"]["chi_max_rel"] < 1e-9
    frame = rec["scaling"]["analysis_frame"]
    assert frame["check"]["n_contacts_all"] == frame["check"]["baseline_n_contacts"]
    assert {p["N"] for p in rec["scaling"]["points"]} == {16, 32, 128}
    assert "## 5. Cost per atom-step" in (tmp_path / "bench.md").read_text()
    # section 7: the same tiled packing on 1 rank, on 2, and as two 1-rank runs at once
    mc = rec["mpi_ceiling"]
    assert mc["N"] == 128 and len(mc["folders"]) == 4
    assert mc["rate_1_rank"] > 0 and mc["rate_2_ranks"] > 0 and mc["rate_two_1_rank_runs"] > 0
    assert mc["efficiency_2_ranks"] == mc["rate_2_ranks"] / (2 * mc["rate_1_rank"])
    assert "## 7. What two cores give" in (tmp_path / "bench.md").read_text()
    # section 8: both pair styles alone on one packing, the same forces
    po = rec["pair_only"]
    assert po["force_max_rel_diff"] < 1e-12 and len(po["rates"]["disk"]) == po["repeats"] == 3
    assert po["speedup_md"] == pytest.approx(po["rate_disk"] / po["rate_granular"])
    assert "pair_style granular" in (tmp_path / "pair-only" / "granular-0" / "in.lammps").read_text()
    assert "pair_style disk/hooke" in (tmp_path / "pair-only" / "disk-0" / "in.lammps").read_text()
    # section 9: each branch relaxed in full and with the early stop, from the same restart
    es = rec["early_stop"]
    assert [r["phi"] for r in es["rows"]] == [0.86, 0.88] and es["rtol"] == 1e-3
    for row in es["rows"]:
        assert row["early_atom_steps"] <= row["full_atom_steps"]
    inputs = {name: (tmp_path / f"early-{name}-0.88" / "in.lammps").read_text() for name in ("full", "early")}
    assert re.search(r"^variable u_plateau\s+index 0\.001\s", inputs["early"], re.M)
    assert re.search(r"^variable u_plateau\s+index 0\.0\s", inputs["full"], re.M)
    md_text = (tmp_path / "bench.md").read_text()
    assert "## 8. The pair style alone" in md_text and "## 9. The early stop" in md_text
    # section 11: the analysis of a dump beside the cKDTree baseline, the same contacts
    assert all(r["contacts"] == r["baseline_contacts"] for r in rec["any_dump"]["rows"])
    assert "## 11. The analysis of any dump" in md_text


def test_one_section_alone(tmp_path):
    """--only early_stop: section 9 with its own growth, into early_stop.json and .md."""
    assert main(["--out", str(tmp_path), "--size", "tiny", "--only", "early_stop"]) == 0
    rec = json.loads((tmp_path / "early_stop.json").read_text())
    assert rec["early_stop"]["N"] == 64 and "git_commit" in rec["provenance"]
    assert "## 9. The early stop" in (tmp_path / "early_stop.md").read_text()


def test_any_dump_section_alone(tmp_path):
    """--only any_dump: the analysis of a dump and the cKDTree baseline on the same random
    disks find the same contacts and rattlers; times and memories of both are recorded."""
    assert main(["--out", str(tmp_path), "--size", "tiny", "--only", "any_dump"]) == 0
    rec = json.loads((tmp_path / "any_dump.json").read_text())["any_dump"]
    assert [r["N"] for r in rec["rows"]] == [256, 1024]
    for r in rec["rows"]:
        assert r["contacts"] == r["baseline_contacts"] > 0
        assert r["rattlers"] == r["baseline_rattlers"]
        assert r["project_seconds"] > 0 and r["baseline_mb"] > 0
        assert r["time_ratio"] == r["project_seconds"] / r["baseline_seconds"]
        assert r["memory_ratio"] == r["project_mb"] / r["baseline_mb"]
        assert r["picture"] == "packing.png" and r["psi6"]  # small N: both drawn by default
    md = (tmp_path / "any_dump.md").read_text()
    assert "## 11. The analysis of any dump" in md and "| 1024 |" in md
    assert not list(tmp_path.glob("any-dump/*.lammpstrj"))  # the dumps are removed


def test_random_disks_dump_has_the_area_fraction_asked(tmp_path):
    from analysis.core.dumps import DumpReader, frame_from_raw
    from tests.tools.bench import random_disks_dump

    path = random_disks_dump(tmp_path / "d.lammpstrj", 500, phi=0.86)
    frame = frame_from_raw(next(iter(DumpReader(path))), path)
    assert frame.n == 500 and frame.dim == 2
    assert sorted(set(2 * frame.radius)) == [1.0, 1.4]
    assert frame.phi == pytest.approx(0.86, rel=1e-12)
