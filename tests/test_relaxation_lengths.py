"""Relaxation lengths (analysis.campaign.relaxation_lengths): measured, extrapolated along the run's own
tail, and the model with its hold-out check, on records with known answers."""

import math

import numpy as np
import pytest

from analysis.campaign import relaxation_lengths as rl


def _record(time, K, U, verdict="jammed", t_ku=math.nan, t_relax=None):
    return {
        "verdict": verdict,
        "t_relax": t_relax if t_relax is not None else time[-1],
        "evidence": {"t_KU_paper": t_ku},
        "relaxation": {"time": list(time), "K": list(K), "U": list(U)},
    }


def test_a_cut_run_is_extrapolated_along_its_own_tail():
    """K = 1e-2 t^-2 at U = 1 reaches K/U = 1e-6 at t = 100; cut at t = 50 (K/U = 4e-6), the
    extrapolated length is 50 * 4^(1/2) = 100."""
    t = np.logspace(0, math.log10(50), 20)
    length, how = rl.relaxation_length(_record(t, 1e-2 * t**-2.0, np.ones_like(t)))
    assert how == "extrapolated" and length == pytest.approx(100.0, rel=1e-6)
    assert rl.tail_exponent(t, 1e-2 * t**-2.0) == pytest.approx(2.0)
    measured = rl.relaxation_length(_record(t, 1e-2 * t**-2.0, np.ones_like(t), t_ku=42.0))
    assert measured == (42.0, "measured")
    assert rl.relaxation_length(_record(t, t, t, verdict="unjammed", t_relax=3.0)) == (3.0, "verdict")
    assert rl.relaxation_length(_record(t, t, t, verdict="undecided"))[1] == "undecided"


def _rows(n, b, c, a=1.8, noise=0.0, seed=1):
    rng = np.random.default_rng(seed)
    dphi = np.logspace(-3.5, -1, 40)
    length = 10 ** (a + b * np.log10(dphi / 1e-3) + c * np.log10(n / 1024) + noise * rng.standard_normal(dphi.size))
    return [{"N": n, "dphi": d, "verdict": "jammed", "length": t, "how": "measured"} for d, t in zip(dphi, length)] + [
        {"N": n, "dphi": -1e-3, "verdict": "unjammed", "length": 4.0, "how": "verdict"}
    ]


def test_the_model_recovers_known_exponents_and_predicts_a_held_out_size():
    rows = _rows(256, -0.4, 0.3) + _rows(1024, -0.4, 0.3) + _rows(4096, -0.4, 0.3)
    model = rl.fit_model(rows)
    assert model["b"] == pytest.approx(-0.4, abs=1e-9) and model["c"] == pytest.approx(0.3, abs=1e-9)
    assert 10 ** model["a"] == pytest.approx(10**1.8) and model["unjammed_t"] == 4.0
    assert rl.predict(model, 1e-3, 1024) == pytest.approx(10**1.8)
    check = rl.hold_out(rows, 4096)
    assert check["fitted_on"] == [256, 1024] and abs(check["median_residual_decades"]) < 1e-9
    # noisy lengths: the errors cover the truth
    noisy = rl.fit_model(_rows(256, -0.4, 0.3, noise=0.2) + _rows(1024, -0.4, 0.3, noise=0.2, seed=2))
    assert abs(noisy["b"] + 0.4) < 3 * noisy["b_err"] and abs(noisy["c"] - 0.3) < 3 * noisy["c_err"]
    # one size: no N term
    single = rl.fit_model(_rows(256, -0.4, 0.0))
    assert single["c"] == 0.0 and math.isnan(single["c_err"]) and rl.hold_out(_rows(256, -0.4, 0), 256) is None


def test_rows_of_an_earlier_lengths_csv_join_the_model_as_they_were(tmp_path):
    """--rows: the rows of a lengths.csv (campaign folders gone) read back typed, fit the model
    they fitted, have no early stop, and a campaign measured now is not taken twice."""
    rows = [
        r | {"campaign": "old", "rho": 1.4, "gr": 0.01, "T_start": 0.0, "stop": "ku", "t_end": r["length"]}
        for r in _rows(256, -0.4, 0.3) + _rows(1024, -0.4, 0.3)
    ]
    keys = ["campaign", "N", "rho", "gr", "T_start", "dphi", "verdict", "stop", "t_end", "length", "how"]
    path = tmp_path / "lengths.csv"
    path.write_text(
        ",".join(keys)
        + "\n"
        + "".join(
            ",".join(repr(float(r[k])) if isinstance(r[k], float) else str(r[k]) for k in keys) + "\n" for r in rows
        )
    )
    back = rl.read_rows(path)
    assert [r["N"] for r in back] == [r["N"] for r in rows] and isinstance(back[0]["N"], int)
    assert [r["dphi"] for r in back] == [r["dphi"] for r in rows]
    assert all(math.isnan(r["t_stop"]) and math.isnan(r["length_stop"]) for r in back)
    assert rl.fit_model(back)["b"] == pytest.approx(rl.fit_model(rows)["b"], abs=1e-12)
    assert not rl.fittable(back, "length_stop")  # no replay on record: no early-stop model
    out = tmp_path / "out"
    assert rl.main(["--out", str(out), "--rows", str(path)]) == 0
    again = rl.read_rows(out / "lengths.csv")
    assert len(again) == len(rows) and again[0]["campaign"] == "old"
    assert rl.main(["--out", str(tmp_path / "twice"), "--rows", str(path), "--rows", str(path)]) == 0
    assert len(rl.read_rows(tmp_path / "twice" / "lengths.csv")) == 2 * len(rows)  # as asked
    old = tmp_path / "old"
    old.mkdir()  # a campaign folder of that name, measured now: its CSV rows are dropped
    assert rl.main(["--out", str(tmp_path / "now"), "--rows", str(path), str(old)]) == 2


def _fake_run(folder, phi, verdict, t):
    import json

    folder.mkdir(parents=True)
    (folder / "run.json").write_text("{}")
    (folder / "result.json").write_text(
        json.dumps(
            {
                "params": {"N": 4096, "rho": 1.4, "gr": 0.01},
                "verdict": verdict,
                "stop_reason": "ku_stop" if verdict == "jammed" else "fluid",
                "t_relax": t,
                "evidence": {"t_KU_paper": t if verdict == "jammed" else None},
            }
        )
    )


def test_an_unfinished_scan_gives_the_bracket_of_its_verdicts_so_far(tmp_path):
    """A scan without scan.json (stopped, or still running): its relaxations enter with the
    bracket of the verdicts so far, flagged unfinished with its width; a BRANCH = yes growth
    (no scan) does not, nor does a scan with no unjammed branch below its lowest jammed one."""
    scan = tmp_path / "camp" / "rho-1.4" / "scan-abcd1234"
    (scan / "seed-1" / "growth").mkdir(parents=True)
    (scan / "seed-1" / "growth" / "run.json").write_text("{}")
    for phi, verdict, t in (
        ("0.843", "unjammed", 5.0),
        ("0.845", "jammed", 90.0),
        ("0.8565", "jammed", 30.0),
        ("0.8415", "unjammed", 4.0),
    ):
        _fake_run(scan / f"phi-{phi}" / "seed-1", phi, verdict, t)
    (scan / "phi-0.844" / "seed-1.tmp").mkdir(parents=True)  # a relaxation under way
    branch = tmp_path / "camp" / "rho-1.4" / "branch-abcd1234"
    (branch / "seed-1" / "growth").mkdir(parents=True)
    (branch / "seed-1" / "growth" / "run.json").write_text("{}")
    _fake_run(branch / "phi-0.84" / "seed-1", "0.84", "unjammed", 3.0)
    _fake_run(branch / "phi-0.86" / "seed-1", "0.86", "jammed", 20.0)
    rows = rl.collect([tmp_path / "camp"], with_early_stop=False)
    assert len(rows) == 4 and {r["scan"] for r in rows} == {"unfinished"}
    assert all(r["bracket_width"] == pytest.approx(0.002) for r in rows)
    by_dphi = sorted((round(r["dphi"], 6), r["length"], r["how"]) for r in rows)
    assert by_dphi == [
        (-0.0025, 4.0, "verdict"),
        (-0.001, 5.0, "verdict"),
        (0.001, 90.0, "measured"),
        (0.0125, 30.0, "measured"),
    ]
    (scan / "phi-0.843").rename(tmp_path / "gone")  # no unjammed branch below 0.845 ... but
    rows = rl.collect([tmp_path / "camp"], with_early_stop=False)
    assert {round(r["bracket_width"], 6) for r in rows} == {0.0035}  # 0.8415 still is
    (scan / "phi-0.8415").rename(tmp_path / "gone2")
    assert rl.collect([tmp_path / "camp"], with_early_stop=False) == []


def _rows_d(n, b, c, d, a=1.8, noise=0.05, seed=1):
    rng = np.random.default_rng(seed + n)
    dphi = np.logspace(-3.5, -1, 40)
    x, y = np.log10(dphi / 1e-3), np.log10(n / 1024)
    length = 10 ** (a + b * x + c * y + d * x * y + noise * rng.standard_normal(dphi.size))
    return [{"N": n, "dphi": p, "verdict": "jammed", "length": t, "how": "measured"} for p, t in zip(dphi, length)]


def test_the_held_out_size_chooses_the_form_and_make_estimate_uses_its_formula():
    """Lengths whose dphi exponent changes with N: the interaction form recovers d and wins
    the held-out check; lengths without it: d is zero within its error; two sizes: the power
    form; the estimate's length is predict()'s, capped at TMAX."""
    from workflow.cluster import RelaxationLengths

    sizes = (256, 1024, 4096, 16384)
    bent = sum((_rows_d(n, -0.4, -0.2, 0.25) for n in sizes), [])
    model, check, alts = rl.choose_model(bent)
    assert model["form"] == "interaction" and check["N"] == 16384
    # a fitted coefficient within 4 of its standard errors (Gaussian noise: all but 6e-5 of
    # the draws)
    assert model["d"] == pytest.approx(0.25, abs=4 * model["d_err"])
    assert [a["form"] for a in alts] == ["power", "interaction"]
    assert alts[0]["check"]["rms_residual_decades"] > check["rms_residual_decades"]
    straight = sum((_rows_d(n, -0.4, -0.2, 0.0, noise=0.3) for n in sizes), [])
    flat = rl.fit_model(straight, form="interaction")  # no interaction: d within its error
    assert abs(flat["d"]) < 4 * flat["d_err"]
    assert flat["b"] == pytest.approx(-0.4, abs=4 * flat["b_err"])
    two = _rows_d(256, -0.4, -0.2, 0.25) + _rows_d(1024, -0.4, -0.2, 0.25)
    assert rl.choose_model(two)[0]["form"] == "power"  # two sizes cannot determine d
    lengths = RelaxationLengths(1000.0, model)
    p = {"N": 32768, "tmax": 1e5}
    assert lengths.jammed(p, 0.02) == pytest.approx(float(rl.predict(model, 0.02, 32768)))
    assert lengths.jammed(p | {"tmax": 1.0}, 0.02) == 1.0
    assert "log10(delta phi / 0.001)" in lengths.describe()


def test_a_scan_s_recorded_result_paths_are_found_in_the_campaign_where_it_is_now(tmp_path):
    """scan.json records its result files relative to the checkout that ran it: read from
    elsewhere (another worktree, a copied campaign), they are found below the campaign."""
    result = tmp_path / "copy" / "quick-abc" / "rho-1.4" / "phi-0.85" / "seed-1" / "result.json"
    result.parent.mkdir(parents=True)
    result.write_text("{}")
    found = rl._in_campaign(tmp_path / "copy" / "quick-abc", "build/quick-abc/rho-1.4/phi-0.85/seed-1/result.json")
    assert found == result and found.is_file()
