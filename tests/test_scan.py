"""The jamming point per packing: bisection over branches, and delta phi per packing."""

import math

import numpy as np
import pytest

from analysis.campaign.critical import critical_point, delta_phi, is_jammed
from workflow.scan import bisect_jamming, max_rounds, points_above, section_search


@pytest.mark.parametrize("n", [1, 2, 7, 84])
def test_bisection_finds_the_threshold_of_a_monotonic_verdict(n):
    for threshold in range(n + 1):  # branches >= threshold are jammed
        u, j, probed = bisect_jamming(n, lambda k: k >= threshold)
        assert u == (threshold - 1 if threshold > 0 else None)
        assert j == (threshold if threshold < n else None)
        assert len(probed) == len(set(probed)) <= math.ceil(math.log2(n + 1))


def _bisection_by_midpoints(n, jammed):
    """The scan's search before it went in rounds: (lo + hi) // 2, a reference."""
    lo, hi, probed = -1, n, []
    while hi - lo > 1:
        mid = (lo + hi) // 2
        probed.append(mid)
        lo, hi = (lo, mid) if jammed(mid) else (mid, hi)
    return probed


@pytest.mark.parametrize("n", [3, 8, 85])
def test_one_way_section_is_the_bisection_of_earlier_scans(n):
    """ways = 1 probes exactly the branches earlier scans probed (their runs are reused)."""
    for threshold in range(n + 1):
        _, _, probed = bisect_jamming(n, lambda k: k >= threshold)
        assert probed == _bisection_by_midpoints(n, lambda k: k >= threshold)


@pytest.mark.parametrize("ways", [2, 3, 5])
@pytest.mark.parametrize("n", [2, 8, 85, 161])
def test_p_section_finds_the_threshold_in_fewer_rounds(n, ways):
    bound = math.ceil(math.log(n + 1, ways + 1) - 1e-12)  # the bracket shrinks by ways + 1
    worst = 0
    for threshold in range(n + 1):
        u, j, rounds = section_search(n, lambda ks: [k >= threshold for k in ks], ways)
        assert u == (threshold - 1 if threshold > 0 else None)
        assert j == (threshold if threshold < n else None)
        flat = [k for r in rounds for k in r]
        assert len(flat) == len(set(flat)) and all(1 <= len(r) <= ways for r in rounds)
        worst = max(worst, len(rounds))
    assert worst == max_rounds(n, ways) <= bound + 1
    assert max_rounds(n, ways) <= max_rounds(n, 1)


def test_p_section_on_a_non_monotonic_verdict_returns_neighbours_of_opposite_verdict():
    verdicts = [False, True, False, False, True, False, True, True, False, True, True, False]
    for ways in (1, 2, 3, 4):
        u, j, rounds = section_search(len(verdicts), lambda ks: [verdicts[k] for k in ks], ways)
        assert j == u + 1 and not verdicts[u] and verdicts[j], ways


def test_points_above_the_bracket_stay_inside_the_grid_once_each():
    assert points_above(10, 4, [1, 3, 7], [9, 5]) == [5, 7, 9]
    assert points_above(10, None, [1, 3], [9]) == [9]


def test_a_scan_made_round_by_round_relaxes_what_a_scan_in_one_go_does(tmp_path, monkeypatch):
    """Cluster tasks (--round R --task K, tasks of a round in any order) probe and relax the
    same states as the sequential scan (the grid's rounds, the refinement's, the statics
    points), and refuse to run before their previous round."""
    import argparse
    import random
    from pathlib import Path

    from workflow import scan

    phis = [f"0.{830 + k}" for k in range(23)]
    growth = tmp_path / "growth"
    growth.mkdir()
    (growth / "run.json").write_text('{"params": {"N": 64}, "status": {}}')  # a finished growth
    (growth / "branches.dat").write_text("".join(f"{k} {k} {p} {p}\n" for k, p in enumerate(phis)))

    def jammed(phi):  # jammed from 0.838731 on, with a hole at 0.843
        return float(phi) >= 0.838731 and phi != "0.843"

    def relax(phi, args, values, restart=None, probe=False):
        where = scan.space.probe_dir_below if probe else scan.space.run_dir_below
        out = where(args.runs, phi, values["seed"])
        if not (out / "result.json").exists():
            out.mkdir(parents=True)
            (out / "result.json").write_text(phi)
            relaxed.setdefault(args.runs, []).append((phi, probe, restart is not None))
        return out / "result.json"

    monkeypatch.setattr(scan, "_relax", relax)
    monkeypatch.setattr(scan, "regrow", lambda args, values, lo, phi: (Path(f"regrown-{phi}"), 10))
    monkeypatch.setattr(scan, "_verdict", lambda result: "jammed" if jammed(result.read_text()) else "unjammed")
    monkeypatch.setattr(scan, "_is_jammed", lambda result: jammed(result.read_text()))
    relaxed = {}
    for ways in (1, 2, 4):

        def args(runs, **kw):
            return argparse.Namespace(
                growth=str(growth),
                runs=str(runs),
                ways=ways,
                offsets=[1, 3],
                always=["0.852"],
                phi_tol=1e-5,
                dphis=[2e-5, 1e-3, 5e-3],
                step=1e-3,
                np=1,
                **kw,
            )

        one_go = scan.run_scan(args(tmp_path / f"seq-{ways}"), {"rho": 1.4, "seed": 1})
        grid_rounds, fine = scan.scan_rounds(len(phis), ways, 1e-3, 1e-5)
        runs, last = tmp_path / f"tasks-{ways}", grid_rounds + fine + 1
        with pytest.raises(RuntimeError, match="before round 1"):
            scan.run_task(args(runs, round=2, task=0), {"rho": 1.4, "seed": 1})
        for round_ in range(1, last + 1):
            width = ways if round_ <= grid_rounds else 1 if round_ < last else 6
            for task in random.Random(round_).sample(range(width + 1), width + 1):
                scan.run_task(args(runs, round=round_, task=task), {"rho": 1.4, "seed": 1})
        by_task = sorted(relaxed[str(runs)])
        assert by_task == sorted(relaxed[str(tmp_path / f"seq-{ways}")]), ways
        assert len(by_task) == len(set(by_task))  # nothing relaxed twice
        lo, hi = one_go["bracket"]
        assert not jammed(lo) and jammed(hi) and float(hi) - float(lo) <= 1e-5
        if ways < 4:  # four ways land on the hole at 0.843 and find the crossing above it
            assert float(lo) < 0.838731 <= float(hi)
            assert one_go["grid_bracket"] == ["0.838", "0.839"]
        assert len(one_go["refined"]) == fine == 7
        # the refinement's probes are regrown, the grid's are not; the statics points are
        # full relaxations at phi_c + each delta phi (regrown), then the grid steps above
        assert not any(regrown for phi, probe, regrown in by_task if probe and phi in phis)
        assert {phi for phi, probe, regrown in by_task if probe and regrown} == set(one_go["refined"])
        statics = [float(r["phi"]) for r in one_go["runs"]]
        phi_c = 0.5 * (float(lo) + float(hi))
        for d in (2e-5, 1e-3, 5e-3):
            assert any(abs(p - phi_c - d) < 1e-6 for p in statics)
        # a verdict above the bracket that is not jammed is listed (the hole at 0.843)
        every = [r["phi"] for r in one_go["runs"]] + [p["phi"] for p in one_go["probes"]]
        assert one_go["non_monotonic"] == sorted(
            (p for p in set(every) if float(p) > float(hi) and not jammed(p)), key=float
        )


def test_bisection_on_a_non_monotonic_verdict_returns_neighbours_of_opposite_verdict():
    verdicts = [False, False, True, False, False, True, True, False, True, True]
    u, j, probed = bisect_jamming(len(verdicts), lambda k: verdicts[k])
    assert j == u + 1 and not verdicts[u] and verdicts[j]
    # every probe below the bracket was unjammed, every probe at or above it jammed
    assert all(verdicts[k] == (k >= j) for k in probed)


def scan_runs(phi_c_of_seed, step=2.5e-4, b=0.25, mu=1.0, noise=0.02):
    """Runs of scans: a fine grid per seed around that seed's own jamming point."""
    rng = np.random.default_rng(7)
    runs = []
    for seed, phi_c in phi_c_of_seed.items():
        grid = np.round(np.arange(0.835, 0.86, step), 6)
        below = grid[grid < phi_c][-1]
        jammed_grid = grid[grid > phi_c]
        chosen = [below - 4 * step, below] + [jammed_grid[k] for k in (0, 1, 3, 7, 15, 31)]
        for phi in chosen:
            dphi = phi - phi_c
            jammed = dphi > 0
            d = b * dphi**mu * math.exp(rng.normal(0, noise)) if jammed else 0.0
            runs.append(
                {
                    "rho": 1.4,
                    "phi": float(phi),
                    "seed": seed,
                    "N": 256,
                    "kn": 4e5,
                    "stop_reason": "ku_stop" if jammed else "fluid",
                    "mean_overlap": d,
                    "max_overlap": 3 * d,
                    "z": 4 + 5 * d**0.5 if jammed else 0.0,
                    "pressure": 4e5 * 0.1 * d,
                    "g_plus": 0.1 / d if jammed else math.nan,
                    "n_backbone": 200 if jammed else 0,
                    "K_over_U": 1e-7,
                    "scan": True,
                }
            )
    return runs


def test_delta_phi_per_packing_recovers_the_exponent_that_a_common_phi_c_blurs():
    # three packings whose jamming points differ by far more than the smallest delta phi
    phi_c = {1: 0.84410, 2: 0.84790, 3: 0.85160}
    runs = scan_runs(phi_c)
    crit = critical_point(runs)
    assert crit["delta_phi_reference"] == "per packing"
    for seed, value in phi_c.items():  # each packing's jamming point to half a grid step
        assert abs(crit["phi_c_packing"][str(seed)] - value) <= 2.5e-4 / 2 + 1e-12
    fit = crit["fit"]
    assert fit["values"]["mu"] == pytest.approx(1.0, abs=0.05)
    assert fit["values"]["B"] == pytest.approx(0.25, rel=0.15)
    # phi_c of the campaign: the mean of the brackets' midpoints, each half a step above the
    # grid point just below that packing's jamming point
    grid = np.round(np.arange(0.835, 0.86, 2.5e-4), 6)
    mids = [grid[grid < value][-1] + 2.5e-4 / 2 for value in phi_c.values()]
    assert fit["values"]["phi_c"] == pytest.approx(np.mean(mids), abs=1e-9)
    for r in runs:
        if is_jammed(r):
            assert delta_phi(r, crit) == pytest.approx(r["phi"] - crit["phi_c_packing"][str(r["seed"])])
    # the same runs against one phi_c per size ratio: the law is visibly broken
    common = critical_point([r | {"scan": False} for r in runs])
    assert common["delta_phi_reference"] == "per size ratio"
    assert abs(common["fit"]["values"]["mu"] - 1.0) > 0.3 and common["fit"]["rms_residual"] > 0.5


def test_fluid_stop_counts_as_unjammed():
    run = scan_runs({1: 0.845})[0]
    assert run["stop_reason"] == "fluid" and not is_jammed(run | {"n_backbone": 10, "mean_overlap": 1e-4})


def test_a_scan_redoes_analyses_older_than_the_analysis_code(tmp_path, monkeypatch):
    """A finished relaxation is reused, its analysis is redone when the code changed."""
    import argparse
    import json
    import os

    from workflow import scan

    out = tmp_path / "phi-0.85" / "seed-1"
    out.mkdir(parents=True)
    (out / "run.json").write_text("{}")
    (out / "result.json").write_text(json.dumps({"old": True}))
    calls = []
    from analysis.run import run_analysis

    monkeypatch.setattr(run_analysis, "main", lambda argv: calls.append(argv) or 0)
    monkeypatch.setattr(scan.runner, "main", lambda argv: pytest.fail("simulation re-run"))
    code = tmp_path / "analysis_code.py"
    code.write_text("# stands for the analysis code\n")
    args = argparse.Namespace(
        runs=str(tmp_path), gbin=1e-3, verbose=False, growth=".", np=1, keep_going=False, analysis_code=[str(code)]
    )
    stamp = scan._analysis_stamp([code])
    os.utime(out / "run.json", (stamp - 20, stamp - 20))
    os.utime(out / "result.json", (stamp + 10, stamp + 10))
    scan._relax("0.85", args, {"seed": 1})
    assert calls == []  # up to date: nothing redone
    os.utime(out / "result.json", (stamp - 10, stamp - 10))
    scan._relax("0.85", args, {"seed": 1})
    assert len(calls) == 1 and calls[0][0] == str(out)


def _stored(phi, stop_reason, plateau=None):
    """A flat run record at ``phi``: no network (unjammed), or a network with overlaps that
    stopped as ``stop_reason`` with a U plateau (``plateau``) or without one."""
    networked = stop_reason != "unjammed"
    return {
        "rho": 1.4,
        "phi": phi,
        "seed": 1,
        "N": 256,
        "kn": 4e5,
        "stop_reason": stop_reason,
        "mean_overlap": 1e-4 if networked else 0.0,
        "max_overlap": 5e-4 if networked else 0.0,
        "z": 4.1 if networked else 0.0,
        "pressure": 10.0 if networked else 0.0,
        "g_plus": float("nan"),
        "n_backbone": 240 if networked else 0,
        "rattler_fraction": 0.06,
        "time": [0.0, 1.0],
        "chi": [1.0, 0.5],
    } | (
        {}
        if plateau is None
        else {
            "evidence": {"plateau": plateau, "network_holds": plateau, "U_change_last_decade": 1e-5 if plateau else 0.1}
        }
    )


def test_a_run_cut_at_tmax_counts_as_jammed_only_on_evidence(tmp_path, monkeypatch):
    """The scan's verdict on stored result records: cut at TMAX without a U plateau is
    undecided, not jammed; with one, jammed; the bracket lies where the evidence starts."""
    from builders import write_result_records
    from workflow import scan

    phis = [f"0.{840 + k}" for k in range(10)]
    records = (
        [_stored(float(p), "unjammed") for p in phis[:5]]
        + [_stored(float(p), "tmax", plateau=False) for p in phis[5:7]]
        + [_stored(float(p), "tmax", plateau=True) for p in phis[7:9]]
        + [_stored(float(phis[9]), "ku_stop")]
    )
    paths = dict(zip(phis, write_result_records(tmp_path / "runs", records)))
    assert [scan._is_jammed(paths[p]) for p in phis] == [False] * 7 + [True] * 3
    # the same records met by a scan: the search brackets phi_c between 0.846 and 0.847
    growth = tmp_path / "growth"
    growth.mkdir()
    (growth / "run.json").write_text('{"params": {}, "status": {}}')  # a finished growth
    (growth / "branches.dat").write_text("".join(f"{k} {k} {p} {p}\n" for k, p in enumerate(phis)))
    monkeypatch.setattr(scan, "_relax", lambda phi, args, values, restart=None, probe=False: paths[phi])
    import argparse

    args = argparse.Namespace(
        growth=str(growth),
        runs=str(tmp_path / "runs"),
        ways=1,
        offsets=[2],
        always=[],
        phi_tol=0.0,
        dphis=[],
        step=1e-3,
    )
    record = scan.run_scan(args, {"rho": 1.4, "seed": 1})
    assert record["bracket"] == ["0.846", "0.847"]
    assert all(r["jammed"] == (float(r["phi"]) >= 0.847) for r in record["probes"] + record["runs"])
    assert record["undecided"] == sorted({"0.845", "0.846"} & {r["phi"] for r in record["probes"]})
