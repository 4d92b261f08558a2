"""The same-R test of the beyond report: distributions compared only at matching R."""
import math

from analysis.beyond_report import R_MATCH, _verdict, same_R_test


def _row(dist, rho, R, phi_c, err=0.001):
    return {"dist": dist, "rho": rho, "R": R, "phi_c": phi_c, "phi_c_err": err}


def test_rows_are_compared_only_at_the_same_R():
    rows = [_row("bidisperse", 1.4, 1 / 6, 0.845), _row("bidisperse", 2.0, 1 / 3, 0.852),
            _row("uniform", 1.4, 1 / 6 + 0.3 * R_MATCH, 0.848),  # same R: compared
            _row("uniform", 2.0, 0.2, 0.846),                   # POLY_R set: another R
            _row("lognormal", 1.4, 1 / 6, 0.845, err=0.0), _row("lognormal", 2.0, 1 / 3, 0.852,
                                                                  err=0.0)]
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
    exact = same_R_test([_row("bidisperse", 1.4, 1 / 6, 0.845, err=0.0),
                         _row("uniform", 1.4, 1 / 6, 0.846, err=0.0)])
    assert exact["uniform"]["dof"] == 0 and math.isnan(exact["uniform"]["p"])
    assert "no size ratio to compare, so no verdict" in _verdict(exact)[0]
