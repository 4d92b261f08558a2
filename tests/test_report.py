"""The per-size-ratio report (analysis.reports.size_ratio) from synthetic result.json and scan.json files:
phi printed to the grid's precision, phi_c and delta phi per packing from the scans, the
resolved g_+, the static figure against delta phi on log-log axes."""

import json
import math

import numpy as np
import pytest

from analysis.reports import size_ratio as report
from analysis.campaign.critical import critical_point, load_runs

STEP = 2.5e-4
#: Two packings with different jamming points: (phi_u, phi_j] brackets, as the scan writes them.
BRACKETS = {1: ("0.8415", "0.84175"), 2: ("0.842", "0.84225")}
B_DELTA = 0.35


def _grid(phi):
    """A grid value as workflow.scan names it (the restart's phi, shortest form)."""
    return f"{phi:.5f}".rstrip("0")


def result_record(phi, seed, phi_c, jammed=True, stop=None, rho=1.4):
    """A result.json record with <delta> = B_DELTA (phi - phi_c), distinct resolved and
    fixed-bin g_+."""
    d = B_DELTA * (phi - phi_c) if jammed else 0.0
    t = np.logspace(-2, 2, 20)
    return {
        "rho": rho,
        "phi": phi,
        "seed": seed,
        "N": 256,
        "params": {"kn": 4e5, "N": 256, "rho": rho, "phi": phi, "seed": seed},
        "stop_reason": stop or ("ku_stop" if jammed else "fluid"),
        "static": {
            "mean_overlap": d,
            "max_overlap": 4 * d,
            "z": 4 + 10 * math.sqrt(d) if jammed else 0.0,
            "pressure": 4e5 * 2.5 * d,
            "n_backbone": 240 if jammed else 0,
            "rattler_fraction": 0.06 if jammed else 1.0,
            "K_over_U": 1e-7 if jammed else 12.0,
        },
        # resolved ~ 1/<delta> (hundreds to thousands), fixed bin capped at 7.5
        "g_plus": 7.5 if jammed else float("nan"),
        "g_plus_resolved": round(0.1 / d, -1) if jammed else float("nan"),
        "g_bin_width": 1e-3,
        "g_bin_width_resolved": d / 10 if jammed else 1e-3,
        "tau_e": 1.0 if jammed else float("nan"),
        "t_relax": 50.0,
        "relaxation": {"time": t.tolist(), "chi": np.exp(-t).tolist()},
        "contact_numbers": {"all": [10, 20, 30, 100, 80, 16]},
        "restitution": {"LL": 0.996, "LS": 0.9957, "SS": 0.995},
        "checks": {
            "m_L": 1.0,
            "sigma_L": 1.0,
            "mass_over_disc_mass_max_deviation": 1e-15,
            "U_vs_lammps_max_relative_deviation": 1e-13,
        },
        "provenance": {"git_commit": "test", "python": "3", "packages": {"numpy": "x"}},
    }


def write_scan_campaign(root, brackets=BRACKETS, failed_phi=None):
    """Per seed: runs below, at and above its bracket (as workflow.scan relaxes them), each in
    rho-1.4/scan-k/phi-<phi>/seed-<s>/result.json, and the seed's scan.json.  Returns
    (scan.json paths, {seed: phi_c midpoint}, {(phi string, seed): jammed})."""
    scans, mids, verdicts = [], {}, {}
    for seed, (lo, hi) in brackets.items():
        mid = (float(lo) + float(hi)) / 2
        mids[seed] = mid
        phis = [0.8395, float(lo), float(hi), float(hi) + STEP, float(hi) + 3 * STEP, 0.863, 0.883]
        runs = []
        for phi in phis:
            name = _grid(phi)
            jammed = float(name) >= float(hi)
            folder = root / "rho-1.4" / "scan-k" / f"phi-{name}" / f"seed-{seed}"
            folder.mkdir(parents=True)
            rec = result_record(float(name), seed, mid, jammed)
            if failed_phi == (name, seed):
                rec = {
                    "rho": 1.4,
                    "phi": float(name),
                    "seed": seed,
                    "failed": True,
                    "params": {"rho": 1.4, "phi": float(name), "seed": seed, "N": 256},
                    "stop_reason": "failed",
                    "reason": "ERROR: Lost atoms",
                }
                jammed = False
            (folder / "result.json").write_text(json.dumps(rec))
            runs.append({"phi": name, "jammed": jammed, "result": str(folder / "result.json")})
            verdicts[(name, seed)] = jammed
        scan = root / "rho-1.4" / "scan-k" / f"seed-{seed}" / "scan.json"
        scan.parent.mkdir(parents=True)
        scan.write_text(
            json.dumps(
                {
                    "rho": 1.4,
                    "seed": seed,
                    "growth": "g",
                    "grid": [r["phi"] for r in runs],
                    "probed": [],
                    "bracket": [lo, hi],
                    "runs": runs,
                }
            )
        )
        scans.append(scan)
    return scans, mids, verdicts


def table(text):
    """The static table of report.md: (headers, rows as lists of cells)."""
    lines = text.splitlines()
    start = next(k for k, line in enumerate(lines) if line.startswith("| phi | seed |"))
    headers = [c.strip() for c in lines[start].strip("|").split("|")]
    rows = []
    for line in lines[start + 2 :]:
        if not line.startswith("|"):
            break
        rows.append([c.strip() for c in line.strip("|").split("|")])
    return headers, rows


@pytest.fixture
def figures(monkeypatch):
    """The figures the report saves, by file name (captured before they are closed)."""
    saved = {}
    original = report.save_png

    def capture(fig, path):
        saved[path.name] = [
            (
                ax.get_xscale(),
                ax.get_yscale(),
                {line.get_label(): np.asarray(line.get_xdata(), float) for line in ax.get_lines()},
            )
            for ax in fig.axes
        ]
        original(fig, path)

    monkeypatch.setattr(report, "save_png", capture)
    return saved


def run_report(tmp_path, inputs):
    out = tmp_path / "report"
    assert report.main(["--out", str(out), "--rho", "1.4", "--campaign", "test"] + [str(p) for p in inputs]) == 0
    return out, (out / "report.md").read_text()


def test_phi_decimals_follow_the_values():
    assert report.phi_decimals([0.84, 0.88]) == 4  # never fewer than before
    assert report.phi_decimals([0.842, 0.84175]) == 5
    assert report.phi_decimals([0.84175 + 1e-16, 0.1 + 0.2]) == 5  # float noise is trimmed
    assert report.phi_decimals([0.8421, 0.842125], maximum=5) == 5
    assert report.phi_decimals([1e-5]) == 5
    assert report.phi_decimals([float("nan"), None, 0.5]) == 4


def test_scan_report_phi_c_and_delta_phi_per_packing(tmp_path, figures):
    scans, mids, verdicts = write_scan_campaign(tmp_path / "c")
    out, text = run_report(tmp_path, scans)
    headers, rows = table(text)
    assert headers[:5] == ["phi", "seed", "phi_c (packing)", "phi - phi_c", "jammed"]
    assert len(rows) == sum(len(json.loads(s.read_text())["runs"]) for s in scans) == 14
    # every grid phi printed exactly: 0.84175 is not 0.8417 or 0.8418, 0.842 is 0.84200
    printed = {(r[0], int(r[1])) for r in rows}
    assert printed == {(f"{float(phi):.5f}", seed) for phi, seed in verdicts}
    assert ("0.84175", 1) in printed and ("0.84200", 2) in printed
    for r in rows:
        seed, phi = int(r[1]), float(r[0])
        assert float(r[2]) == pytest.approx(mids[seed], abs=1e-12)  # the bracket midpoint
        assert float(r[3]) == pytest.approx(phi - mids[seed], abs=1e-12)
        assert r[4] == ("yes" if verdicts[(_grid(phi), seed)] else "no")
    # the two packings have different phi_c: neither the jammed end nor the seed mean
    assert mids[1] != mids[2]
    crit = critical_point(load_runs(scans))
    assert crit["phi_c_packing"] == {str(s): pytest.approx(m, abs=1e-15) for s, m in mids.items()}
    # static.csv keeps full precision
    csv = [line.split(",") for line in (out / "static.csv").read_text().splitlines()]
    col = {name: k for k, name in enumerate(csv[0])}
    for line in csv[1:]:
        seed, phi = int(line[col["seed"]]), float(line[col["phi"]])
        assert float(line[col["phi_c"]]) == pytest.approx(mids[seed], abs=1e-15)
        assert float(line[col["dphi"]]) == pytest.approx(phi - mids[seed], abs=1e-15)
    # the per-packing section lists each scan's bracket and phi_c
    # (a scan record without the certification: no width, no probes)
    assert "| 1 | (0.8415, 0.84175] | - | (0.8415, 0.84175] | 0.841625 | 0 | 7 | none | none |" in text
    assert "| 2 | (0.842, 0.84225] | - | (0.842, 0.84225] | 0.842125 | 0 | 7 | none | none |" in text
    assert "Warning" not in text.split("## Static")[0]


def test_scan_report_g_plus_is_the_resolved_one(tmp_path):
    scans, mids, verdicts = write_scan_campaign(tmp_path / "c")
    _, text = run_report(tmp_path, scans)
    headers, rows = table(text)
    g, fixed = headers.index("g_+"), headers.index("g_+ (fixed bin 0.001)")
    for r in rows:
        seed, phi = int(r[1]), float(r[0])
        rec = result_record(phi, seed, mids[seed], verdicts[(_grid(phi), seed)])
        if verdicts[(_grid(phi), seed)]:
            assert r[g] == f"{rec['g_plus_resolved']:.3g}" != r[fixed] == "7.5"
        else:
            assert r[g] == r[fixed] == "-"


def test_scan_report_plots_statics_against_delta_phi_log_log(tmp_path, figures):
    scans, mids, verdicts = write_scan_campaign(tmp_path / "c")
    out, text = run_report(tmp_path, scans)
    for name in ("fig_static.png", "fig_static_phi.png", "fig_chi.png", "fig_contacts.png"):
        assert (out / name).stat().st_size > 10_000
    assert "![static properties](fig_static.png)" in text and "fig_static_phi.png" in text
    panels = figures["fig_static.png"]
    assert len(panels) == 6
    for k, (xscale, yscale, lines) in enumerate(panels):
        assert xscale == "log" and yscale == ("linear" if k == 5 else "log")
        for seed, mid in mids.items():  # one marker per seed, at phi - phi_c(packing)
            expected = sorted(float(p) - mid for (p, s), jam in verdicts.items() if s == seed and jam)
            assert sorted(lines[f"seed {seed}"]) == pytest.approx(expected, abs=1e-12)
            assert min(lines[f"seed {seed}"]) == pytest.approx(STEP / 2, abs=1e-12)
    assert "B dphi^mu" in " ".join(panels[0][2])
    # the phi figure keeps every run, at its phi
    xs = np.concatenate([x for label, x in figures["fig_static_phi.png"][0][2].items() if not label.startswith("_")])
    assert len(xs) == sum(verdicts.values())  # log axis: the unjammed have <delta> = 0
    # unjammed runs: out of the log plots, but listed
    listed = text.split("Not in these plots:")[1].split("\n")[0]
    for (phi, seed), jam in verdicts.items():
        assert (f"phi = {float(phi):.5f} seed {seed} (not jammed" in listed) == (not jam)


def test_failed_scan_run_is_listed_and_left_out(tmp_path, figures):
    scans, mids, verdicts = write_scan_campaign(tmp_path / "c", failed_phi=("0.8425", 2))
    _, text = run_report(tmp_path, scans)
    headers, rows = table(text)
    assert len(rows) == 13 and ("0.84250", "2") not in {(r[0], r[1]) for r in rows}
    assert ("0.84250", "1") in {(r[0], r[1]) for r in rows}
    assert "| 0.84250 | 2 | ERROR: Lost atoms |" in text
    assert "phi = 0.84250 seed 2 (failed)" in text
    expected = sorted(float(p) - mids[2] for (p, s), jam in verdicts.items() if s == 2 and jam)
    assert len(expected) == 4
    assert sorted(figures["fig_static.png"][0][2]["seed 2"]) == pytest.approx(expected, abs=1e-12)
    # the bracket of seed 2 is unchanged by a failed run above it: still per packing
    assert all(float(r[2]) == pytest.approx(mids[int(r[1])], abs=1e-12) for r in rows)


def test_scan_bracket_disagreeing_with_the_runs_is_flagged(tmp_path):
    scans, mids, _ = write_scan_campaign(tmp_path / "c")
    rec = json.loads(scans[1].read_text())
    rec["bracket"] = ["0.84225", "0.8425"]  # not what its runs say
    scans[1].write_text(json.dumps(rec))
    _, text = run_report(tmp_path, scans)
    assert "**Warning**: the bracket the runs give" in text and "scan midpoint 0.842375" in text


def test_plain_results_use_the_size_ratio_phi_c_and_print_the_grid(tmp_path, figures):
    """Plain result.json inputs: no phi_c per packing; the campaign's estimate instead."""
    scans, mids, verdicts = write_scan_campaign(tmp_path / "c")
    paths = sorted((tmp_path / "c").glob("rho-1.4/scan-k/phi-*/seed-*/result.json"))
    extra = tmp_path / "x" / "result.json"  # phi = 0.8417 next to 0.84175
    extra.parent.mkdir()
    extra.write_text(json.dumps(result_record(0.8417, 3, 0.0, jammed=False)))
    _, text = run_report(tmp_path, paths + [extra])
    headers, rows = table(text)
    assert headers[2] == "phi_c (size ratio)" and "no phi_c per packing" in text
    phis = [r[0] for r in rows]
    assert "0.84170" in phis and "0.84175" in phis
    assert len(set(phis)) == len({float(p) for p in phis})  # distinct phi, distinct text
    crit = critical_point(load_runs(paths + [extra]))
    assert "phi_c_packing" not in crit
    phi_c = crit["fit"]["values"]["phi_c"]
    assert phi_c == pytest.approx(np.mean(list(mids.values())), abs=1e-12)  # the seed mean
    for r in rows:
        assert float(r[2]) == pytest.approx(phi_c, abs=5e-7)
        assert float(r[3]) == pytest.approx(float(r[0]) - phi_c, abs=5e-7)
    xscale, _, lines = figures["fig_static.png"][0]
    assert xscale == "linear" and "fig_static_phi.png" not in figures  # against phi, as before


def test_too_few_runs_for_phi_c_still_report(tmp_path):
    """A smoke campaign (two plain runs): no phi_c, the report is still made, against phi."""
    paths = []
    for phi in (0.84, 0.88):
        path = tmp_path / f"phi-{phi}" / "result.json"
        path.parent.mkdir()
        path.write_text(json.dumps(result_record(phi, 1, 0.83)))
        paths.append(path)
    out, text = run_report(tmp_path, paths)
    headers, rows = table(text)
    assert [r[0] for r in rows] == ["0.8400", "0.8800"]
    assert "phi_c: not available" in text and all(r[2] == r[3] == "-" for r in rows)
    assert (out / "fig_static.png").is_file()


def test_the_decompression_estimate_leaves_out_a_packing_whose_decompression_was_not_decided(tmp_path):
    """The loosest jammed probe's own phi_J beside the bisection's: seed 1's decompression
    decided every trial (1e-5 above its phi_c), seed 2's had an undecided one: left out."""
    scans, mids, _ = write_scan_campaign(tmp_path / "c")
    for scan in scans:
        rec = json.loads(scan.read_text())
        seed = rec["seed"]
        rec["decompression"] = {
            "phi_J": mids[seed] + 1e-5,
            "bracket": [0.84, 0.85],
            "phi_run": 0.85,
            "certified": seed == 1,
        }
        scan.write_text(json.dumps(rec))
    _, text = run_report(tmp_path, scans)
    assert "lies +1.00e-05 from the bisection's phi_c (median of 1;" in text
    assert "Left out: seed(s) 2, whose decompression had a trial undecided." in text


def test_the_settings_name_a_runs_files_not_where_they_lay(tmp_path):
    """A run's plugin and restart are absolute paths on the machine that ran it: the report
    names the files, so a committed report carries no machine's folders."""
    path = tmp_path / "phi-0.88" / "result.json"
    path.parent.mkdir()
    record = result_record(0.88, 1, 0.83)
    record["params"] |= {"plugin": str(tmp_path / "plugins" / "pair.so"), "restart_in": "none"}
    path.write_text(json.dumps(record))
    _, text = run_report(tmp_path, [path])
    assert "| plugin | pair.so |" in text and "| restart_in | none |" in text
    assert str(tmp_path) not in text
