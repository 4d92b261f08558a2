"""The protocol study's report on hand-made sweep points (no simulation): shifts against the
literal protocol, the rate dependence, the verdicts, the mixtures matched by R."""

import json
import math

import pytest

from analysis.sections import protocol as pr


def _entry(phi_c, err, R=0.1667, n=30, undecided=0):
    crit = {
        "fit": {"values": {"phi_c": phi_c, "B": 0.25}, "errors": {"phi_c": err, "B": 0.01}},
        "brackets": {"1": [phi_c - 1e-4, phi_c + 1e-4]},
    }
    amp = {
        name: {"values": {"A": a}, "errors": {"A": 0.1 * a}}
        for name, a in (("p_over_kn", 3.4), ("delta_z", 10.0), ("g_plus", 0.45), ("max_overlap", 2.7))
    }
    return {"R": R, "n_runs": n, "n_undecided": undecided, "critical": crit, "amplitudes": amp, "points": []}


def _sweep(tmp_path, points):
    raw, paths = [], []
    for k, (point, per_rho) in enumerate(points):
        paper = tmp_path / f"p{k}" / "paper"
        paper.mkdir(parents=True)
        fits = {"per_rho": per_rho}
        (paper / "fits.json").write_text(json.dumps(fits))
        raw.append((point, fits))
        paths.append(str(paper / "fits.json"))
    return raw, paths


LITERAL = {"T_start": "0.0", "grow_damping": "1.0", "t_equil": "0.0", "phi0": "0.4"}
HOT = {"T_start": "0.05", "grow_damping": "0.0", "t_equil": "0.0", "phi0": "0.4"}


def test_shift_and_rate_dependence(tmp_path):
    raw, paths = _sweep(
        tmp_path,
        [
            (LITERAL | {"gr": "0.01"}, {"1.4": _entry(0.8426, 0.0005)}),
            (LITERAL | {"gr": "0.001"}, {"1.4": _entry(0.8428, 0.0005)}),
            (HOT | {"gr": "0.01"}, {"1.4": _entry(0.8470, 0.0006)}),
            (HOT | {"gr": "0.001"}, {"1.4": _entry(0.8484, 0.0005)}),
        ],
    )
    rows = pr.protocol_rows(raw, paths)
    hot_fast = next(r for r in rows if r["family"][0] == 0.05 and r["gr"] == 0.01)
    assert hot_fast["shift"] == pytest.approx(0.8470 - 0.8426)
    assert hot_fast["shift_err"] == pytest.approx(math.hypot(0.0006, 0.0005))
    assert hot_fast["rate_change"] == pytest.approx(0.8484 - 0.8470)
    literal = next(r for r in rows if r["family"][0] == 0.0 and r["gr"] == 0.01)
    assert "shift" not in literal
    text = "\n".join(pr.protocol_verdict(rows))
    # the hot start at g_r = 1e-2 reaches 0.847454 within 2 errors; the literal one does not
    assert "hot T = 0.05, elastic growth**, g_r = 0.01: phi_c = 0.8470 ± 0.0006, -0.0005" in text
    assert "(within 2 errors)" in text and "(beyond 2 errors)" in text
    # 0.0014 +- 0.00078: 1.8 errors, not a significant rise; the literal protocol's 0.0002 neither
    assert text.count("no significant rise as the growth slows") == 2


def test_a_significant_rate_dependence_is_named(tmp_path):
    raw, paths = _sweep(
        tmp_path,
        [
            (HOT | {"gr": "0.01"}, {"1.4": _entry(0.8470, 0.0002)}),
            (HOT | {"gr": "0.001"}, {"1.4": _entry(0.8484, 0.0002)}),
        ],
    )
    text = "\n".join(pr.protocol_verdict(pr.protocol_rows(raw, paths)))
    assert "phi_c rises as the growth slows, as the paper says" in text


def test_mixtures_are_compared_with_the_paper_row_of_the_same_R(tmp_path):
    # rho = 1.597 has R = 0.230 (Eq. 4 of a 50:50 mixture): Table 1's rho = 1.4 row
    R = (1.597 - 1) / (1.597 + 1)
    raw, paths = _sweep(
        tmp_path,
        [(LITERAL | {"gr": "0.01"}, {"1.597": _entry(0.8475, 0.0003, R=R), "1.4": _entry(0.8426, 0.0005, R=0.1667)})],
    )
    rows = pr.mixture_rows(raw)
    mixed = next(r for r in rows if r["rho"] == 1.597)
    assert mixed["paper_rho"] == 1.4 and mixed["paper_R"] == pytest.approx(0.230)
    v, e, p = mixed["columns"]["phi_c"]
    assert (v, e, p) == (0.8475, 0.0003, 0.847454)
    text = "\n".join(pr.mixture_verdict(rows))
    # only the R-matched row is tested (rho = 1.4's R = 0.167 matches no Table 1 row)
    assert "1 of 1 size ratios within 2 errors" in text
    assert "reproduce Table 1's phi_c" in text


def test_phi_c_with_the_undecided_runs_counted_as_jammed():
    points = [
        {"phi": 0.842, "seed": 1, "verdict": "unjammed"},
        {"phi": 0.843, "seed": 1, "verdict": "undecided"},
        {"phi": 0.844, "seed": 1, "verdict": "jammed"},
        {"phi": 0.845, "seed": 2, "verdict": "unjammed"},
        {"phi": 0.846, "seed": 2, "verdict": "jammed"},
    ]
    phi, err, seeds = pr.phi_c_if_undecided_jammed(points)
    # seed 1: bracket (0.842, 0.843) -> 0.8425; seed 2: (0.845, 0.846) -> 0.8455
    assert seeds == 2 and phi == pytest.approx(0.844) and err == pytest.approx(0.0015)


def test_each_protocol_against_the_literal_one_at_every_size_ratio(tmp_path):
    raw, paths = _sweep(
        tmp_path,
        [
            (
                LITERAL | {"gr": "0.01"},
                {"1.2": _entry(0.8400, 0.0005), "2.0": _entry(0.8505, 0.0004), "1.291": _entry(0.8395, 0.0005)},
            ),
            (HOT | {"gr": "0.01"}, {"1.2": _entry(0.8455, 0.0003), "2.0": _entry(0.8551, 0.0003)}),
            (HOT | {"gr": "0.001"}, {"1.2": _entry(0.8480, 0.0003)}),  # no literal at 1e-3
        ],
    )
    rows = pr.size_ratio_rows(raw)
    # only the hot start at g_r = 1e-2, and only at Table 1's size ratios (not 1.291)
    assert [(r["rho"], r["gr"]) for r in rows] == [(1.2, 0.01), (2.0, 0.01)]
    at_12 = rows[0]
    assert at_12["shift"] == pytest.approx(0.0055)
    assert at_12["shift_err"] == pytest.approx(math.hypot(0.0003, 0.0005))
    assert at_12["paper"] == 0.846054 and at_12["gap"] == pytest.approx(0.8455 - 0.846054)
    text = "\n".join(pr.size_ratio_verdict(rows))
    # 1.2: gap -0.00055 (1.8 errors), 2.0: 0.8551 - 0.855449 = -0.00035 (1.2 errors)
    assert "shifted up beyond 2 errors at 2; within 2 errors of the paper's row at 2 (the literal protocol: 0)" in text


def test_the_control_parameter_of_the_hot_elastic_growth(tmp_path):
    raw, paths = _sweep(
        tmp_path,
        [
            (HOT | {"gr": "0.01"}, {"1.4": _entry(0.8475, 0.0004)}),
            (HOT | {"gr": "0.001"}, {"1.4": _entry(0.8499, 0.0003)}),
            (HOT | {"T_start": "5.0", "gr": "0.01"}, {"1.4": _entry(0.8497, 0.0004)}),
            (HOT | {"T_start": "5.0", "gr": "0.001"}, {"1.4": _entry(0.8510, 0.0004)}),
            (HOT | {"grow_damping": "1.0", "gr": "0.01"}, {"1.4": _entry(0.8463, 0.0004)}),
            (HOT | {"t_equil": "10.0", "gr": "0.01"}, {"1.4": _entry(0.8474, 0.0004)}),
        ],
    )
    controls = pr.control_rows(pr.protocol_rows(raw, paths))
    # the damped and the equilibrated growths are not in the family
    assert [(c["T"], c["gr"]) for c in controls] == [
        (5.0, 0.001),
        (0.05, 0.001),
        (5.0, 0.01),
        (0.05, 0.01),
    ]  # ties: slower g_r first
    assert controls[0]["control"] == pytest.approx(0.001 / math.sqrt(5))
    assert controls[0]["softness"] == pytest.approx(math.sqrt(5 / 4e5))
    pairs = pr.control_pairs(controls)
    # 0.001 / sqrt(0.05) = 0.01 / sqrt(5) = 0.00447: the one pair; 0.8499 - 0.8497 = 0.0002
    assert len(pairs) == 1 and pairs[0]["same"]
    assert pairs[0]["diff"] == pytest.approx(0.8499 - 0.8497)
    text = "\n".join(pr.control_verdict(controls, pairs))
    assert "the same within 2 errors: the growth is the hard-disk one" in text
    # only (0.05, 1e-2) reaches 0.847454: control 0.0447, T = (1e-4 / 0.0447)^2 = 5e-06
    assert "at control parameters 0.0447 … 0.0447" in text and "T = (g_r / control)^2 = 5e-06" in text
    # T = 5 (collision overlap sqrt(5/4e5) = 3.5e-3) is not read as a hard-disk temperature
    assert "near-hard growths only (collision overlap at most 0.001 sigma_L: T <= 0.05)" in text
    apart = pr.control_pairs([controls[1] | {"phi_c": 0.8470}, controls[2]])
    assert not apart[0]["same"]


def test_crystallised_size_ratios_are_left_out_of_the_protocol_verdict():
    row = {
        "family": (0.05, 0.0, 0.0, 0.4),
        "label": "hot",
        "gr": 0.01,
        "phi_c": 0.848,
        "phi_c_err": 0.0001,
        "literal": 0.8405,
        "literal_err": 0.002,
        "paper": 0.846,
        "shift": 0.0075,
        "shift_err": 0.002,
        "gap": 0.002,
        "literal_gap": -0.0055,
    }
    rows = [row | {"rho": 1.2, "amorphous": False}, row | {"rho": 1.4, "gap": 0.0, "amorphous": True}]
    text = "\n".join(pr.size_ratio_verdict(rows))
    assert "at 1 size ratios (1.4)" in text and "Left out, crystallised packings (analysis.run.order): rho 1.2" in text
    only = "\n".join(pr.size_ratio_verdict(rows[:1]))
    assert "has crystallised packings: no test" in only


def test_the_rate_dependence_against_R(tmp_path):
    """phi_c(slowest g_r) - phi_c(fastest) per protocol and size ratio, and whether it grows
    towards small R: at rho = 1.2 (R = 0.091) the hot start rises by 0.0030 +- 0.0005, at
    2.4 (R = 0.412) by 0.0005 +- 0.0005: 0.0025 +- 0.0007 more at small R."""
    R12, R24 = 0.0911, 0.4121
    raw, paths = _sweep(
        tmp_path,
        [
            (HOT | {"gr": "0.01"}, {"1.2": _entry(0.8480, 0.0003, R=R12), "2.4": _entry(0.8620, 0.0004, R=R24)}),
            (HOT | {"gr": "0.001"}, {"1.2": _entry(0.8510, 0.0004, R=R12), "2.4": _entry(0.8625, 0.0003, R=R24)}),
            (LITERAL | {"gr": "0.01"}, {"1.2": _entry(0.8400, 0.0005, R=R12)}),  # one rate only
        ],
    )
    rows = pr.rate_rows(raw, paths)
    assert [(r["label"].startswith("hot"), r["rho"]) for r in rows] == [(True, 1.2), (True, 2.4)]
    small = rows[0]
    assert (small["fast_gr"], small["slow_gr"]) == (0.01, 0.001) and small["R"] == R12
    assert small["change"] == pytest.approx(0.0030)
    assert small["change_err"] == pytest.approx(0.0005)
    text = "\n".join(pr.rate_verdict(rows))
    assert "difference +0.0025 ± 0.0007" in text and "grows towards small R" in text
    # the same rise at both R: no growth
    flat = [dict(r, change=0.0010) for r in rows]
    assert "no significant growth towards small R" in "\n".join(pr.rate_verdict(flat))
    # a larger rise at large R: against the paper
    inverted = [dict(rows[0], change=0.0005), dict(rows[1], change=0.0030)]
    assert "shrinks towards small R, against the paper" in "\n".join(pr.rate_verdict(inverted))
    # one size ratio: untested
    assert "untested" in "\n".join(pr.rate_verdict(rows[:1]))


def test_a_protocol_other_than_the_literal_one_at_the_mixtures(tmp_path):
    R = (1.597 - 1) / (1.597 + 1)
    raw, paths = _sweep(
        tmp_path,
        [
            (LITERAL | {"gr": "0.01"}, {"1.597": _entry(0.8475, 0.0003, R=R)}),
            (HOT | {"gr": "0.01"}, {"1.597": _entry(0.8530, 0.0003, R=R)}),
        ],
    )
    literal = pr.mixture_rows(raw)
    hot = pr.mixture_rows(raw, lambda point: not pr.is_literal(point))
    assert [r["columns"]["phi_c"][0] for r in literal] == [0.8475]
    assert [r["columns"]["phi_c"][0] for r in hot] == [0.8530]
    assert hot[0]["label"].startswith("hot") and not literal[0]["label"].startswith("hot")
    assert "0 of 1 size ratios within 2 errors" in "\n".join(pr.mixture_verdict(hot))


@pytest.mark.parametrize("errors", [2.5, -2.5, 1.9, -1.9])
def test_a_rate_dependence_grows_or_shrinks_beyond_two_errors(errors):
    """The rises at the smallest and the largest R, 0.0006 and 0.0008 errors (combined
    0.001), 2.5 errors apart: grows (or shrinks); 1.9: neither."""
    from analysis.campaign.readers import rate_growth

    g = rate_growth(
        [
            {"R": 0.1, "change": 0.002 + errors * 0.001, "change_err": 0.0006},
            {"R": 0.2, "change": 0.002, "change_err": 0.0008},
        ]
    )
    assert g["diff"] == pytest.approx(errors * 0.001) and g["err"] == pytest.approx(0.001)
    assert g["grows"] is (errors > 2) and g["shrinks"] is (errors < -2)
