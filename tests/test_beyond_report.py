"""The same-R test of the beyond report: distributions compared only at matching R."""

import math

import pytest

from analysis.sections.dispersity import R_MATCH, _verdict, same_R_test


def _row(dist, rho, R, phi_c, err=0.001, point=None):
    return {"dist": dist, "rho": rho, "R": R, "phi_c": phi_c, "phi_c_err": err, "point": point or f"dist = {dist}"}


def test_rows_are_compared_only_at_the_same_R():
    rows = [
        _row("bidisperse", 1.4, 1 / 6, 0.845),
        _row("bidisperse", 2.0, 1 / 3, 0.852),
        _row("uniform", 1.4, 1 / 6 + 0.3 * R_MATCH, 0.848),  # same R: compared
        _row("uniform", 2.0, 0.2, 0.846),  # POLY_R set: another R
        _row("lognormal", 1.4, 1 / 6, 0.845, err=0.0),
        _row("lognormal", 2.0, 1 / 3, 0.852, err=0.0),
    ]
    test = same_R_test(rows)
    uniform = test["uniform"]
    assert [rho for rho, *_ in uniform["deltas"]] == [1.4]
    assert math.isclose(uniform["deltas"][0][1], 0.003, rel_tol=1e-9)
    assert uniform["mismatched"] == [(2.0, 0.2, 1 / 3)]
    assert math.isclose(uniform["chi2"], 4.5, rel_tol=1e-9) and uniform["dof"] == 1
    assert uniform["p"] < 0.05
    lines = _verdict(test)
    assert "R alone does **not** decide phi_c" in lines[0] and "Not compared" in lines[0]
    assert lines[1].startswith("* **lognormal against bidisperse at the same R**: chi^2 = 0.0")
    # errors of zero on both sides: nothing to weigh, so no verdict (not a division by zero)
    exact = same_R_test([_row("bidisperse", 1.4, 1 / 6, 0.845, err=0.0), _row("uniform", 1.4, 1 / 6, 0.846, err=0.0)])
    assert exact["uniform"]["dof"] == 0 and math.isnan(exact["uniform"]["p"])
    assert "no size ratio to compare, so no verdict" in _verdict(exact)[0]


def test_crystallised_is_counted_per_packing():
    """Two seeds, three relaxed branches each; seed 2 crystallised in one branch."""
    from analysis.campaign.readers import order_of

    def result(seed, crystallised, psi, frac):
        return {
            "params": {"seed": seed},
            "order": {"psi6_global": psi, "crystallised": crystallised, "crystalline_fraction": frac},
        }

    results = [result(1, False, 0.1, 0.2)] * 3 + [result(2, False, 0.1, 0.2)] * 2 + [result(2, True, 0.7, 0.8)]
    order = order_of(results)
    assert order["runs"] == 2 and order["crystallised"] == 1
    assert math.isclose(order["psi6_global"], 1.2 / 6, rel_tol=1e-12)
    assert math.isclose(order["crystalline_fraction"], 1.8 / 6, rel_tol=1e-12)


def test_errors_are_pooled_over_the_size_ratios_of_a_distribution():
    """Three seeds per point; one point's seeds agree by chance: its pooled error is that of
    the scatter of all points, not its own near-zero one."""
    from analysis.sections.dispersity import _pool_errors

    rows = [
        _row("uniform", 1.2, 0.09, 0.842, err=0.002) | {"packings": [0.840, 0.842, 0.844]},
        _row("uniform", 1.4, 0.17, 0.845, err=0.0001) | {"packings": [0.845, 0.845, 0.8451]},
        _row("uniform", 2.0, 0.33, 0.850, err=0.003) | {"packings": [0.847, 0.850, 0.853]},
        _row("bidisperse", 1.4, 0.17, 0.845, err=0.001),
    ]  # no packings: keeps its own
    for r in rows[:3]:
        r["bracket_width"] = 0.0
    _pool_errors(rows)
    ss = sum(
        (v - sum(p) / 3) ** 2 for p in ([0.840, 0.842, 0.844], [0.845, 0.845, 0.8451], [0.847, 0.850, 0.853]) for v in p
    )
    s = math.sqrt(ss / 6)  # 3 points x (3 - 1) degrees of freedom
    for r in rows[:3]:
        assert math.isclose(r["phi_c_err"], s / math.sqrt(3), rel_tol=1e-9)
        assert r["scatter_dof"] == 6
    assert rows[3]["phi_c_err"] == 0.001

    # another sweep point of the same distribution (another N) is pooled on its own
    other = [
        _row("uniform", 1.4, 0.17, 0.846, point="dist = uniform, N = 1024")
        | {"packings": [0.846, 0.8461], "bracket_width": 0.0},
        _row("uniform", 2.0, 0.33, 0.851, point="dist = uniform, N = 1024")
        | {"packings": [0.850, 0.852], "bracket_width": 0.0},
    ]
    _pool_errors(rows + other)
    assert math.isclose(rows[1]["phi_c_err"], s / math.sqrt(3), rel_tol=1e-9)
    s_other = math.sqrt(((0.846 - 0.84605) ** 2 * 2 + 0.001**2 * 2) / 2)
    assert math.isclose(other[0]["phi_c_err"], s_other / math.sqrt(2), rel_tol=1e-9)


def test_an_open_bracket_is_no_width():
    """A packing jammed at the bottom of its window has the bracket [None, lo]: the others'
    widths are the resolution, and nothing fails."""
    from analysis.campaign.readers import packings_of as _packings

    fits = {
        "per_rho": {
            "1.4": {
                "critical": {
                    "phi_c_packing": {"1": 0.8451, "2": 0.8462},
                    "brackets": {"1": [0.845, 0.8455], "2": [0.846, 0.8465], "3": [None, 0.835]},
                }
            }
        }
    }
    values, width = _packings(fits, "1.4")
    assert values == [0.8451, 0.8462] and math.isclose(width, 5e-4, rel_tol=1e-9)


def test_crystallised_size_ratios_are_not_compared_and_a_common_shift_is_a_difference():
    """rho = 1.2 crystallised on one side: left out.  The other three differ by 1.5 errors
    each, the same sign: chi^2 = 6.75 for 3 (p = 0.08) alone would pass, but the mean shift
    is 1.5 sqrt(3) = 2.6 of its errors."""
    e = 0.001 / math.sqrt(2)  # combined error 0.001
    rows = [
        _row("bidisperse", 1.2, 0.0909, 0.840, err=e) | {"crystallised": 2},
        _row("uniform", 1.2, 0.0909, 0.850, err=e) | {"crystallised": 0},
    ]
    for rho, R in ((1.6, 0.2308), (2.0, 1 / 3), (2.4, 0.4118)):
        rows += [_row("bidisperse", rho, R, 0.85, err=e), _row("uniform", rho, R, 0.8485, err=e)]
    test = same_R_test(rows)["uniform"]
    assert test["crystallised"] == [1.2] and [d[0] for d in test["deltas"]] == [1.6, 2.0, 2.4]
    assert math.isclose(test["chi2"], 6.75, rel_tol=1e-9) and test["p"] > 0.05
    assert math.isclose(test["mean_delta"] / test["mean_delta_err"], -1.5 * math.sqrt(3), rel_tol=1e-9)
    line = _verdict({"uniform": test})[0]
    assert "R alone does **not** decide phi_c" in line and "(a common shift)" in line
    assert "Not compared (crystallised packings): rho = 1.2." in line
    # one size ratio far off: named
    rows[-1]["phi_c"] = 0.845
    line = _verdict(same_R_test(rows))[0]
    assert "rho = 2.4 (-0.0050 ± 0.0010) more than 2 errors apart" in line


@pytest.mark.parametrize("errors", [2.5, -2.5, 1.9, -1.9])
def test_a_distribution_differs_from_bidisperse_beyond_two_errors(errors):
    """A common shift and one size ratio's difference 2.5 errors from 0: R alone does not
    decide phi_c; 1.9 errors: consistent (chi^2's p = 0.9 says nothing either way)."""
    test = {
        "uniform": {
            "mismatched": [],
            "dof": 3,
            "chi2": 1.0,
            "p": 0.9,
            "mean_delta": errors * 0.001,
            "mean_delta_err": 0.001,
            "deltas": [(1.4, errors * 0.002, 0.002)],
        }
    }
    line = _verdict(test)[0]
    assert ("does **not** decide" in line) is (abs(errors) > 2)
    assert ("rho = 1.4" in line and "more than 2 errors apart" in line) is (abs(errors) > 2)
