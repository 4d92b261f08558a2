"""The disagreements table: statuses from the committed tables and a study's findings."""

import math

import numpy as np
import pytest

from analysis.reports import disagreements as dis

ROOT = dis.Path(__file__).resolve().parents[1]
# a frozen copy of a reproduction's tables (tests/data/quick-tables/README.md)
TABLES = ROOT / "tests" / "data" / "quick-tables"


def test_max_R_of_a_bidisperse_mixture_from_eq_4():
    # Eq. 4 directly, <sigma^k> = x + (1 - x) rho^-k, over the number fraction x
    x = np.linspace(1e-4, 1 - 1e-4, 20001)
    mean, mean2 = x + (1 - x) / 1.4, x + (1 - x) / 1.4**2
    by_hand = np.max(np.sqrt(mean2 - mean**2) / mean)
    assert dis.max_bidisperse_R(1.4) == pytest.approx(by_hand, abs=1e-5)
    assert by_hand < 0.230  # Table 1's R at rho = 1.4 is out of reach


def _findings(phi_mixture, rows=3):
    cols = {h: [1.0, 0.1, 1.0] for _, h in dis.TABLE1}
    mixtures = [
        {
            "rho": 1.597,
            "R": 0.2299,
            "paper_rho": 1.4,
            "paper_R": 0.230,
            "gr": 0.01,
            "columns": cols | {"phi_c": [phi_mixture, 0.0004, 0.847454]},
        }
    ] * rows
    return {
        "paper_phi_c": 0.847454,
        "rho": 1.4,
        "significant": 2.0,
        "protocols": [
            {"label": "at rest, paper's damping", "gr": 0.01, "phi_c": 0.8426, "phi_c_err": 0.0005},
            {
                "label": "hot",
                "gr": 0.01,
                "phi_c": 0.8474,
                "phi_c_err": 0.0004,
                "rate_change": 0.002,
                "rate_change_err": 0.0005,
            },
        ],
        "mixtures": mixtures,
        "conventions": {},
        "evidence": {},
    }


def test_statuses_follow_the_evidence():
    plain = {r["quantity"]: r for r in dis.rows(TABLES, None)}
    assert plain["phi_c"]["status"] == "not explained"
    assert plain["R (Eq. 4)"]["status"] == "not explained"
    # the mixtures at the paper's R reproduce its phi_c: phi_c and R explained
    agree = {r["quantity"]: r for r in dis.rows(TABLES, _findings(0.8470))}
    assert agree["phi_c"]["status"] == "explained" and agree["R (Eq. 4)"]["status"] == "explained"
    assert "3 of 3 rows within 2 errors" in agree["phi_c"]["cause"]
    # fewer than three rows of the paper: not enough for a cause
    few = {r["quantity"]: r for r in dis.rows(TABLES, _findings(0.8470, rows=2))}
    assert few["phi_c"]["status"] == "not explained"
    # a protocol that reaches the paper at rho = 1.4 alone, with a rate dependence: a lead
    assert "A lead, not a cause" in few["phi_c"]["cause"]
    # 0.8440 is 8.6 errors below: neither hypothesis holds
    apart = {r["quantity"]: r for r in dis.rows(TABLES, _findings(0.8440))}
    assert apart["phi_c"]["status"] == "not explained"


def _at_size_ratios(gaps, err=0.0004, label="hot"):
    return [
        {
            "label": label,
            "gr": 0.01,
            "rho": rho,
            "phi_c": 0.85 + gap,
            "phi_c_err": err,
            "literal": 0.845,
            "literal_err": err,
            "paper": 0.85,
            "shift": 0.005 + gap,
            "shift_err": 0.0006,
            "gap": gap,
        }
        for rho, gap in zip((1.2, 1.4, 2.0, 2.4), gaps)
    ]


def test_a_protocol_reproduces_phi_c_with_its_parameter_only_at_every_size_ratio_and_rate():
    """The protocol closest to the paper's phi_c was chosen among many (T_START, damping): a
    fitted parameter, which one value must serve at every size ratio and g_r it ran."""
    # mixtures far off (0.8440), so only the protocol can reproduce it
    base = _findings(0.8440)
    ok = base | {"size_ratios": _at_size_ratios([0.0003, -0.0005, 0.0007])}
    status = {r["quantity"]: r for r in dis.rows(TABLES, ok)}["phi_c"]
    assert status["status"] == dis.FITTED
    assert "within 2 errors of the paper's row at 3 of 3" in status["cause"]
    assert "Fitted parameter: hot" in status["cause"]
    # the same protocol at a slower g_r, 0.0024 above the paper (6 errors): no one value
    slow = [dict(r, gr=0.001) for r in _at_size_ratios([0.0024, 0.0001, 0.0002])]
    both = base | {"size_ratios": _at_size_ratios([0.0003, -0.0005, 0.0007]) + slow}
    status = {r["quantity"]: r for r in dis.rows(TABLES, both)}["phi_c"]
    assert status["status"] == dis.NOT_EXPLAINED
    assert "no one value serves every size ratio, rate and N" in status["cause"]
    # one size ratio 2.5 errors off (0.0010 > 2 x 0.0004): not a cause
    off = base | {"size_ratios": _at_size_ratios([0.0003, -0.0005, 0.0010])}
    assert {r["quantity"]: r for r in dis.rows(TABLES, off)}["phi_c"]["status"] == dis.NOT_EXPLAINED
    # two size ratios are too few
    two = base | {"size_ratios": _at_size_ratios([0.0003, -0.0005])}
    assert {r["quantity"]: r for r in dis.rows(TABLES, two)}["phi_c"]["status"] == "not explained"
    # a size ratio whose packings crystallised is left out, not counted against the protocol
    four = _at_size_ratios([0.0003, -0.0005, 0.0007, 0.0030])
    four[3]["amorphous"] = False
    status = {r["quantity"]: r for r in dis.rows(TABLES, base | {"size_ratios": four})}["phi_c"]
    assert status["status"] == dis.FITTED
    assert "Left out as crystallised (analysis.run.order): rho 2.4" in status["cause"]
    four[3]["amorphous"] = True
    rows = {r["quantity"]: r for r in dis.rows(TABLES, base | {"size_ratios": four})}
    assert rows["phi_c"]["status"] == dis.NOT_EXPLAINED


def test_a_fitted_protocol_must_serve_every_N_it_ran():
    """The protocol that reproduces Table 1 at three size ratios at N = 256 but lands 0.0014
    (3.5 errors) above it at N = 1024 in another study is no one value for every N."""
    small = _findings(0.8440) | {"N": [256], "size_ratios": _at_size_ratios([0.0003, -0.0005, 0.0007])}
    large = {
        "paper_phi_c": 0.85,
        "rho": 1.4,
        "significant": 2.0,
        "N": [1024],
        "mixtures": [],
        "protocols": [{"label": "hot", "gr": 0.01, "phi_c": 0.8514, "phi_c_err": 0.0004}],
    }
    merged = dis.merge_findings([small, large])
    assert [(p["N"], p["rho"]) for p in merged["protocol_points"]] == [(256, 1.2), (256, 1.4), (256, 2.0), (1024, 1.4)]
    row = {r["quantity"]: r for r in dis.rows(TABLES, merged)}["phi_c"]
    assert row["status"] == dis.NOT_EXPLAINED
    assert "rho 1.4 g_r 0.01 N 1024 +0.0014 ± 0.0004" in row["cause"]
    # at N = 1024 0.0006 above (1.5 errors): one value serves both sizes
    large["protocols"][0]["phi_c"] = 0.8506
    row = {r["quantity"]: r for r in dis.rows(TABLES, dis.merge_findings([small, large]))}["phi_c"]
    assert row["status"] == dis.FITTED and "one value serves every size ratio, rate and N" in row["cause"]
    # the literal protocol of a study is no point of a fitted parameter
    large["protocols"].append({"label": dis.LITERAL_LABEL, "gr": 0.01, "phi_c": 0.845, "phi_c_err": 0.0004})
    assert len(dis.merge_findings([small, large])["protocol_points"]) == 4


def _windows(*pairs):
    names = ["1e-04..1e-03", "1e-03..1e-02", "1e-02..1e-01"]
    return {"all": {"exponent": 1.0, "exponent_err": 0.001}} | {
        n: {"exponent": e, "exponent_err": err} for n, (e, err) in zip(names, pairs)
    }


def test_an_exponent_depends_on_its_window_only_with_a_drift_and_the_paper_inside():
    # drift 1.02 -> 1.12 (0.10 against 2 x 0.0072): the paper's 1.039 inside: the window
    text, moves, inside = dis._window_cause(_windows((1.020, 0.004), (1.037, 0.006), (1.124, 0.006)), 1.039, 2.0)
    assert moves and inside and "a significant drift" in text and "within" in text
    # the same drift, the paper's 1.20 beyond 1.124 + 2 x 0.006: outside
    assert not dis._window_cause(_windows((1.020, 0.004), (1.037, 0.006), (1.124, 0.006)), 1.20, 2.0)[2]
    # no drift (0.02 apart, 2 combined errors 0.057): the window is no choice that matters
    text, moves, _ = dis._window_cause(_windows((0.97, 0.02), (0.98, 0.02), (0.99, 0.02)), 0.96, 2.0)
    assert not moves and "no significant drift" in text
    # a single decade fitted: no test
    assert not dis._window_cause({"all": {}, "1e-03..1e-02": {"exponent": 1.0, "exponent_err": 0.1}}, 1.0, 2.0)[1]
    # a decade below the paper's data (1e-5 ... 1e-4) is no choice the paper made: its drift
    # to 0.5 does not count, and without it the two decades left agree
    below = {"1e-05..1e-04": {"exponent": 0.5, "exponent_err": 0.01}} | _windows((1.0, 0.01), (1.01, 0.01))
    text, moves, inside = dis._window_cause(below, 0.8, 2.0)
    assert not moves and "1e-05" not in text
    # status: a drift with the paper inside, and nothing stronger: depends on the choice
    row = dis.status([(1.10, 0.005, 1.039, 0.001)], choice={"moves": True, "inside": True})
    assert row == dis.CHOICE
    assert dis.status([(1.10, 0.005, 1.039, 0.001)], choice={"moves": True, "inside": False}) == dis.NOT_EXPLAINED
    assert dis.status([(1.10, 0.005, 1.039, 0.001)], choice={"moves": False, "inside": True}) == dis.NOT_EXPLAINED


def _relax_findings(values):
    f = _findings(0.8440)
    f["protocols"] = [
        {
            "label": "literal",
            "gr": gr,
            "point": {"T_start": "0.0", "grow_damping": "1.0", "t_equil": "0.0"},
            "kappa": k,
            "kappa_err": e,
        }
        for gr, k, e in values
    ]
    return f


def test_a_relaxation_exponent_against_its_equivalent_campaigns():
    # 0.17 +- 0.05 against 0.557 +- 0.049 and 0.23 +- 0.26: chi^2 = 30.7 for 2 dof, inconsistent:
    # the exponent is not determined, whatever the paper's value
    f = _relax_findings([(0.01, 0.557, 0.049), (0.001, 0.23, 0.26)])
    text, consistent = dis._campaigns_cause("kappa", 0.17, 0.05, 0.274, f)
    assert consistent is False and "inconsistent beyond their fit errors" in text and "chi^2 = 30." in text
    # consistent campaigns (0.18, 0.16): the fit error stands
    f = _relax_findings([(0.01, 0.18, 0.05), (0.001, 0.16, 0.05)])
    assert dis._campaigns_cause("kappa", 0.17, 0.05, 0.274, f)[1] is True
    # a hot start is no equivalent campaign
    f = _relax_findings([(0.01, 0.557, 0.049)])
    f["protocols"][0]["point"]["T_start"] = "0.05"
    assert dis._campaigns_cause("kappa", 0.17, 0.05, 0.274, f) == ("No equivalent campaign to compare with.", None)
    # the scaling campaign's row at our N is one: 0.17 +- 0.05 against 0.60 +- 0.05 (6 errors)
    report = (
        f"{dis.SCALING_HEADING}\n\n| N | kappa | nu |\n|---|---|---|\n"
        "| 256 | 0.10 ± 0.05 | 0.1 ± 0.1 |\n| 1024 | 0.60 ± 0.05 | 0.1 ± 0.1 |\n"
    )
    f["protocols"][0]["point"]["T_start"] = "0.0"
    f["protocols"] = []
    text, consistent = dis._campaigns_cause("kappa", 0.17, 0.05, 0.274, f, {"report": report}, [1024])
    assert consistent is False and "results/scaling, N = 1024 0.600" in text
    assert dis._campaigns_cause("kappa", 0.57, 0.05, 0.274, f, {"report": report}, [1024])[1] is True
    # a value whose campaigns disagree is not determined, even within 2 errors of the paper
    assert dis.status([(0.30, 0.05, 0.274, 0.006)], undetermined_because="campaigns") == dis.NOT_DETERMINED


def test_the_mixtures_of_the_largest_N_decide_and_the_smaller_are_named():
    """Two campaigns of the protocol study: the study (N = 256, with the protocols at every
    size ratio) and a confirmation of the mixtures at N = 1024."""
    small = _findings(0.8440) | {"N": [256], "size_ratios": [{"label": "hot"}]}
    large = _findings(0.8470) | {"N": [1024], "protocols": []}
    merged = dis.merge_findings([large, small])
    assert merged["protocols"] == small["protocols"]  # the study: the one with size ratios
    assert merged["mixtures"] == large["mixtures"] and merged["mixtures_N"] == [1024]
    assert merged["mixtures_other"] == [{"N": [256], "rows": 3, "agree": 0}]
    text, ok = dis._mixture_cause(merged, "phi_c")
    assert "at N = 1024): 3 of 3 rows within 2 errors" in text and "At N = 256: 0 of 3." in text
    assert ok
    assert dis.merge_findings([]) is None
    # a larger N with too few mixtures to decide: the smaller N decides, the larger is named
    partial = _findings(0.8470, rows=1) | {"N": [1024], "protocols": []}
    merged = dis.merge_findings([partial, small])
    assert merged["mixtures_N"] == [256]
    assert merged["mixtures_other"] == [{"N": [1024], "rows": 1, "agree": 1}]
    one = dis.merge_findings([small])
    assert one["mixtures"] == small["mixtures"] and one["mixtures_other"] == []
    # two campaigns at N = 1024 with different mixtures decide together: 1 + 2 rows
    first = _findings(0.8470, rows=1) | {"N": [1024], "protocols": []}
    second = _findings(0.8400, rows=1) | {"N": [1024], "protocols": []}
    second["mixtures"] = [m | {"rho": rho} for m, rho in zip(second["mixtures"] * 2, (2.231, 2.54))]
    merged = dis.merge_findings([first, small, second])
    assert [m["rho"] for m in merged["mixtures"]] == [1.597, 2.231, 2.54]
    assert merged["mixtures_N"] == [1024]
    assert merged["mixtures_other"] == [{"N": [256], "rows": 3, "agree": 0}]
    text, _ = dis._mixture_cause(merged, "phi_c")
    assert "1 of 3 rows within 2 errors" in text, text


def test_the_rate_dependence_against_R_in_the_phi_c_row():
    rates = [
        {"label": "hot", "rho": rho, "R": R, "fast_gr": 0.01, "slow_gr": 0.001, "change": change, "change_err": 0.0004}
        for rho, R, change in ((1.2, 0.091, 0.0030), (2.4, 0.412, 0.0005))
    ]
    text = dis._rates_against_R({"rates": rates, "significant": 2.0})
    assert "+0.0030 ± 0.0004 at R = 0.091" in text and "grows towards small R" in text
    flat = [dict(r, change=0.001) for r in rates]
    assert "no significant growth" in dis._rates_against_R({"rates": flat, "significant": 2.0})
    inverted = [dict(rates[0], change=0.0005), dict(rates[1], change=0.0045)]
    assert "does not reproduce the paper's rate dependence" in dis._rates_against_R(
        {"rates": inverted, "significant": 2.0}
    )


def test_a_campaign_too_small_for_a_fit_is_not_measured(tmp_path):
    """A quantity no size ratio measured (a smoke campaign) is a row 'not measured', not a
    failure of the report."""
    for name in ("table1.csv", "table2.csv", "table2.md"):
        text = (TABLES / name).read_text()
        if name == "table1.csv":
            text = "\n".join(l for l in text.splitlines() if ",B_delta," not in l) + "\n"
        if name == "table2.csv":
            text = (
                "\n".join(
                    l if not l.startswith("zeta,") else ",".join(["zeta", "nan"] + l.split(",")[2:])
                    for l in text.splitlines()
                )
                + "\n"
            )
        (tmp_path / name).write_text(text)
    got = {r["quantity"]: r for r in dis.rows(tmp_path, None)}
    assert got["B_delta"]["status"] == "not measured" and got["B_delta"]["ours"] == "-"
    assert got["zeta"]["status"] == "not measured"
    assert got["phi_c"]["status"] == "not explained"


def _tables(folder, mu, b_delta, err=0.02):
    """Table 1 (B_delta at rho = 1.4) and Table 2 (mu) of ``mu`` and ``b_delta`` +- ``err``
    against the paper's 1.006 and 0.25, flagged by analysis.campaign.compare."""
    from analysis.campaign.compare import comparison, write_table

    write_table(
        folder,
        "table1",
        [{"rho": 1.4, "quantity": "B_delta"} | comparison(b_delta, err, 0.25)],
        "",
        ["rho", "quantity"],
    )
    write_table(folder, "table2", [{"quantity": "mu"} | comparison(mu, err, 1.006)], "", ["quantity"])
    return folder


@pytest.mark.parametrize("errors, flagged", [(2.5, True), (-2.5, True), (1.9, False), (-1.9, False)])
def test_a_value_beyond_two_errors_is_flagged_and_within_is_not(tmp_path, errors, flagged):
    """Two errors, on both sides: 2.5 errors from the paper is a disagreement, 1.9 is not."""
    from analysis.campaign.compare import comparison

    c = comparison(1.006 + errors * 0.02, 0.02, 1.006)
    assert c["flag"] is flagged and c["n_sigma"] == pytest.approx(errors)
    table = {r["quantity"]: r for r in dis.rows(_tables(tmp_path, 1.006 + errors * 0.02, 0.25 + errors * 0.02), None)}
    status = dis.NOT_EXPLAINED if flagged else dis.REPRODUCED
    assert table["mu"]["status"] == status and table["B_delta"]["status"] == status


@pytest.mark.parametrize("errors, explained", [(2.5, False), (-2.5, False), (1.9, True), (-1.9, True)])
def test_a_convention_explains_mu_only_within_two_of_its_errors(tmp_path, errors, explained):
    """Ours 0.74 +- 0.02 against the paper's 1.006 (13 errors): a convention (an analysis
    choice the paper does not state) whose mu is 2.5 of its errors (0.01) from 1.006 leaves
    the row not explained; one 1.9 errors away makes mu depend on that choice."""
    f = _findings(0.8440) | {
        "conventions": {
            "mu": {
                "default": {"exponent": 0.74, "exponent_err": 0.01},
                "another": {"exponent": 1.006 + errors * 0.01, "exponent_err": 0.01},
            }
        }
    }
    row = {r["quantity"]: r for r in dis.rows(_tables(tmp_path, 0.74, 0.25), f)}["mu"]
    assert row["status"] == (dis.CHOICE if explained else dis.NOT_EXPLAINED)
    assert ("within 2 errors of 1.006: another." in row["cause"]) is explained


@pytest.mark.parametrize("errors, agree", [(2.5, False), (-2.5, False), (1.9, True), (-1.9, True)])
def test_the_findings_cells_agree_within_their_two_errors(errors, agree):
    """A mixture's cell and an amplitude at the paper's exponents: within the findings' two
    errors (significant = 2), on both sides."""
    assert dis._agrees((1.0 + errors * 0.1, 0.1, 1.0), 2.0) is agree
    f = _findings(0.847454 + errors * 0.0004)
    assert dis._mixtures_hold(f) is agree


# ---- the status rules, each on both sides of its threshold -------------------------------------


@pytest.mark.parametrize("errors, inside", [(1.9, True), (-1.9, True), (2.1, False), (-2.1, False)])
def test_within_takes_two_combined_errors_ours_and_the_papers(errors, inside):
    """Ours +- 0.03 and the paper's +- 0.04 combine to 0.05 (3-4-5): 1.9 combined errors is
    within, 2.1 is not; with our error alone 1.9 x 0.05 = 0.095 would be 3.2 errors."""
    assert dis.within(1.0 + errors * 0.05, 0.03, 1.0, 0.04) is inside
    assert dis.within(1.0 + errors * 0.05, 0.03, 1.0) is False  # 3.2 of our errors


def test_each_status_is_earned_by_its_rule_and_the_first_that_holds_wins():
    near, far = (1.0 + 1.9 * 0.01, 0.01, 1.0, 0.0), (1.0 + 2.1 * 0.01, 0.01, 1.0, 0.0)
    # reproduced: every cell within, nothing fitted
    assert dis.status([near, near]) == dis.REPRODUCED
    assert dis.status([near, far]) == dis.NOT_EXPLAINED
    # not determined comes first: an error as large as the value
    assert dis.undetermined(0.5, 0.5) and not dis.undetermined(0.5, 0.49)
    assert dis.status([near], undetermined_because="error") == dis.NOT_DETERMINED
    # a fitted parameter: only when one value serves every cell
    assert dis.status([far], fitted={"cells": [near, near], "one_value": True}) == dis.FITTED
    assert dis.status([far], fitted={"cells": [near, near], "one_value": False}) == dis.NOT_EXPLAINED
    assert dis.status([far], fitted={"cells": [near, far], "one_value": True}) == dis.NOT_EXPLAINED
    # explained: a complete cause whose cells are all within
    assert dis.status([far], causes=[{"cells": [near, near, near], "complete": True}]) == dis.EXPLAINED
    assert dis.status([far], causes=[{"cells": [near, near, near], "complete": False}]) == dis.NOT_EXPLAINED
    assert dis.status([far], causes=[{"cells": [near, far, near], "complete": True}]) == dis.NOT_EXPLAINED
    # a cause does not outrank a reproduction, nor a choice a cause
    assert dis.status([near], causes=[{"cells": [near], "complete": True}]) == dis.REPRODUCED
    assert (
        dis.status([far], causes=[{"cells": [near], "complete": True}], choice={"moves": True, "inside": True})
        == dis.EXPLAINED
    )
    assert dis.status([]) == dis.NOT_MEASURED
    # every status has its definition in the table's legend
    md = dis.markdown([], ["x"])
    assert all(f"*{name}*" in md for name in dis.DEFINITIONS)


def test_a_rows_error_is_the_larger_of_its_fit_error_and_the_packings_spread():
    from analysis.campaign.compare import larger_error
    from analysis.reports.table2 import build

    assert larger_error(0.02, 0.05) == (0.05, "spread over the campaign's packings")
    assert larger_error(0.05, 0.02) == (0.05, "fit error")
    assert larger_error(0.05, None) == (0.05, "fit error")
    fit = {"values": {"exponent": 0.90}, "errors": {"exponent": 0.02}, "n_points": 20}
    fits = {"pooled": {"mu": fit | {"jackknife": {"exponent_err": 0.06, "packings": 14}}}, "relaxation": {}}
    rows, md = build(fits)
    mu = next(r for r in rows if r["quantity"] == "mu")
    # 0.90 against 1.006: 5.3 fit errors, 1.8 of the packings' spread: not flagged
    assert mu["error"] == 0.06 and mu["flag"] is False and mu["error_source"].startswith("spread")
    fits["pooled"]["mu"]["jackknife"]["exponent_err"] = 0.01
    mu = next(r for r in build(fits)[0] if r["quantity"] == "mu")
    assert mu["error"] == 0.02 and mu["flag"] is True and mu["error_source"] == "fit error"


def test_the_jackknife_over_packings_against_separate_fits_by_hand():
    """One size ratio, four packings: the pooled exponent of one group is the least-squares
    slope of log y on log x (np.polyfit here), recomputed with each packing left out."""
    from analysis.campaign.reproduction import jackknife_over_packings

    rng = np.random.default_rng(7)
    seeds = np.repeat([1, 2, 3, 4], 5)
    x = 10 ** rng.uniform(-4, -1, seeds.size)
    y = 0.3 * x ** (1.0 + 0.05 * (seeds - 2.5)) * np.exp(0.05 * rng.normal(size=seeds.size))
    got = jackknife_over_packings({"1.4": (x, y)}, {"1.4": seeds})
    slopes = np.array([np.polyfit(np.log(x[seeds != s]), np.log(y[seeds != s]), 1)[0] for s in (1, 2, 3, 4)])
    by_hand = math.sqrt(3 / 4 * np.sum((slopes - slopes.mean()) ** 2))
    assert got["packings"] == 4 and got["exponent_err"] == pytest.approx(by_hand, rel=1e-9)
    # quoted negated (eta_+): the same spread
    assert jackknife_over_packings({"1.4": (x, y)}, {"1.4": seeds}, -1.0)["exponent_err"] == pytest.approx(by_hand)
    assert "error" in jackknife_over_packings({"1.4": (x[:10], y[:10])}, {"1.4": seeds[:10]})


def test_alpha_is_compared_with_the_error_of_its_mean():
    """Tail exponents 2.0, 2.5, 3.0, 3.5 (mean 2.75, sd 0.645, error of the mean 0.323) against
    the paper's 2.541: 0.65 errors of the mean."""
    from analysis.reports.table2 import build

    runs = [{"tail": {"values": {"alpha": a}}} for a in (2.0, 2.5, 3.0, 3.5)]
    fits = {
        "pooled": {},
        "relaxation": {
            "rho": 1.4,
            "runs": runs,
            "alpha_mean": 2.75,
            "alpha_std": float(np.std([2.0, 2.5, 3.0, 3.5], ddof=1)),
        },
    }
    alpha = next(r for r in build(fits)[0] if r["quantity"] == "alpha")
    assert alpha["error"] == pytest.approx(0.6455 / 2, rel=1e-3)
    assert alpha["n_sigma"] == pytest.approx((2.75 - 2.541) / (0.6455 / 2), rel=1e-3)


def _amplitude_fits(quantity, factor, err=0.01, n=1024):
    """A FITS.json whose amplitude ``quantity`` at the paper's exponent is ``factor`` times
    the paper's at every size ratio, +- ``err`` relative."""
    import csv

    with open(ROOT / "inputs" / "reference" / "paper-table1-critical-amplitudes.csv") as fh:
        paper = {f"{float(r['rho']):.1f}": float(r[quantity]) for r in csv.DictReader(fh)}
    return {
        "per_rho": {k: {"N": [n]} for k in paper},
        "conventions": {"at_paper_exponents": {quantity: {k: (v * factor, v * err) for k, v in paper.items()}}},
    }


def test_an_amplitude_is_compared_at_the_papers_exponent_when_the_runs_give_it():
    """The committed table's A_z (free zeta) agrees; at the paper's zeta the runs give 0.7 of
    the paper's, 30 errors off: not reproduced, and the row says at which exponent."""
    free = {r["quantity"]: r for r in dis.rows(TABLES, None)}["A_z"]
    assert "at our own exponent" in free["cause"]
    fixed = {r["quantity"]: r for r in dis.rows(TABLES, None, _amplitude_fits("A_z", 0.7))}["A_z"]
    assert fixed["status"] == dis.NOT_EXPLAINED and "at the paper's exponent (zeta" in fixed["cause"]
    assert fixed["n"] == "N = 1024" and "7 of 7 size ratios beyond" in fixed["cause"]
    same = {r["quantity"]: r for r in dis.rows(TABLES, None, _amplitude_fits("A_z", 1.015))}["A_z"]
    assert same["status"] == dis.REPRODUCED


@pytest.mark.parametrize("factor, explained", [(1.015, True), (0.985, True), (1.03, False), (0.97, False)])
def test_a_plus_explained_by_the_diameter_convention_only_at_every_size_ratio(factor, explained):
    """Ours = 4 x factor x the paper's, +- 4 % of the paper's: divided by exactly 4, 1.5 % off
    is 1.5 errors (within 2), 3 % is 3 errors (beyond)."""
    row = {r["quantity"]: r for r in dis.rows(TABLES, None, _amplitude_fits("A_plus", 4 * factor, 0.04))}["A_+"]
    assert row["status"] == (dis.EXPLAINED if explained else dis.NOT_EXPLAINED)
    assert "divide every g(xi) by 4" in row["cause"]


def _scaling(a_m_of_n, rhos=("1.4", "2.0"), zeta_of_n=None):
    """A scaling campaign's sweep.csv rows (A_m per N and rho, g_r = 1e-2, e_n = 1, +- 0.05)
    and its report's table of exponents against N."""
    sizes = (256, 512, 1024, 4096)
    sweep = [
        {
            "N": str(n),
            "gr": "0.01",
            "etan": "1.0",
            "rho": rho,
            "A_m": str(a_m_of_n(n)),
            "A_m_err": "0.05",
            "A_z": "nan",
            "A_z_err": "nan",
        }
        for n in sizes
        for rho in rhos
    ]
    sweep += [
        {
            "N": "256",
            "gr": "0.001",
            "etan": "1.0",
            "rho": "1.4",
            "A_m": "99",
            "A_m_err": "0.05",
            "A_z": "nan",
            "A_z_err": "nan",
        }
    ]  # another rate: left out
    zeta = zeta_of_n or (lambda n: 0.55)
    report = f"{dis.SCALING_HEADING}\n\n| N | zeta | lambda |\n|---|---|---|\n" + "".join(
        f"| {n} | {zeta(n):.6f} ± 0.001 | 0.976 ± 0.001 |\n" for n in sizes
    )
    return {"sweep": sweep, "report": report}


def test_finite_size_moves_A_m_by_its_slope_in_ln_N_to_the_papers_N():
    """A_m = 2 + 0.2 ln N exactly: from N = 1024 to 32768 it grows by 0.2 ln 32 = 0.693."""
    fs = dis.finite_size(_scaling(lambda n: 2 + 0.2 * math.log(n)), "A_m", [1024])
    for change, err in fs["change"].values():
        assert change == pytest.approx(0.2 * math.log(32), rel=1e-6)
    # ours 0.693 below the paper's at every size ratio (+- 0.1): explained by finite size;
    # 1.0 below: not
    for offset, st in ((0.2 * math.log(32), dis.EXPLAINED), (1.0, dis.NOT_EXPLAINED)):
        fits = _amplitude_fits("A_m", 1.0)
        fits["conventions"]["at_paper_exponents"]["A_m"] = {
            k: (v - offset, 0.1) for k, (v, _) in fits["conventions"]["at_paper_exponents"]["A_m"].items()
        }
        row = {r["quantity"]: r for r in dis.rows(TABLES, None, fits, _scaling(lambda n: 2 + 0.2 * math.log(n)))}["A_m"]
        assert row["status"] == st, row["cause"]
    # without our N, or with two N mixed, no extrapolation
    assert dis.finite_size(_scaling(lambda n: 2.0), "A_m", []) is None


def test_finite_size_of_zeta_along_its_power_law():
    """zeta(N) = 0.54 + 1.6 N^-0.5 exactly: from N = 1024 to 32768 the change is
    1.6 (32768^-0.5 - 1024^-0.5) = -0.0412."""
    fs = dis.finite_size(_scaling(lambda n: 3.0, zeta_of_n=lambda n: 0.54 + 1.6 * n**-0.5), "zeta", [1024])
    change, err = fs["change"]["all"]
    assert change == pytest.approx(1.6 * (32768**-0.5 - 1024**-0.5), abs=2e-4)
    # mu is not taken along N: its phi_c enters
    assert dis.finite_size(_scaling(lambda n: 3.0), "mu", [1024]) is None


def _configuration_fits(exponents: dict) -> dict:
    """FITS.json of size ratios whose jamming point was found (a critical fit), each with mu
    against its configurations' own jamming points (exponent +- 0.02), or without (None)."""
    per_rho = {}
    for rho, mu in exponents.items():
        crit = {"fit": {"values": {"mu": 0.74}, "errors": {"mu": 0.02}}}
        if mu is not None:
            crit["configuration_fit"] = {
                "values": {"exponent": mu, "A": 0.35},
                "errors": {"exponent": 0.02, "A": 0.01},
                "n_points": 14,
                "delta_phi_range": [3e-5, 4e-2],
            }
        per_rho[rho] = {"critical": crit, "N": [1024]}
    return {"per_rho": per_rho}


@pytest.mark.parametrize("errors, explained", [(1.9, True), (-1.9, True), (2.5, False), (-2.5, False)])
def test_mu_is_explained_by_each_configurations_own_jamming_point_only_within_errors_at_every_rho(
    tmp_path, errors, explained
):
    """Ours 0.74 +- 0.02 against the paper's 1.006 +- 0.003: mu against each configuration's
    own jamming point explains the row when it is within 2 combined errors (hypot(0.02,
    0.003)) at every size ratio: 1.9 of them at one of three is within, 2.5 is not."""
    combined = math.hypot(0.02, 0.003)
    fits = _configuration_fits({"1.4": 1.0, "2.0": 1.006 + errors * combined, "2.4": 1.01})
    row = {r["quantity"]: r for r in dis.rows(_tables(tmp_path, 0.74, 0.25), None, fits)}["mu"]
    assert row["status"] == (dis.EXPLAINED if explained else dis.NOT_EXPLAINED)
    assert f"within 2 combined errors of 1.006 at {3 if explained else 2} of 3 size ratios" in row["cause"]


def test_mu_is_not_explained_by_the_configurations_jamming_points_where_a_rho_lacks_them(tmp_path):
    fits = _configuration_fits({"1.4": 1.0, "2.0": None, "2.4": 1.0})
    row = {r["quantity"]: r for r in dis.rows(_tables(tmp_path, 0.74, 0.25), None, fits)}["mu"]
    assert row["status"] == dis.NOT_EXPLAINED
    assert "not measured at rho 2.0" in row["cause"]
    assert dis.configuration_mu({"per_rho": {}}, 1.006) is None


@pytest.mark.parametrize("errors, reproduced", [(1.9, True), (-1.9, True), (2.5, False), (-2.5, False)])
def test_b_delta_is_reproduced_only_if_each_configurations_own_jamming_point_agrees_too(tmp_path, errors, reproduced):
    """B_delta 0.25 +- 0.02 against the table's 0.25 is within; the same runs against each
    configuration's own phi_J give B +- 0.01 (the paper's Table 1: 0.247794 at rho = 1.4): 1.9
    of those errors from it the row stays reproduced, 2.5 errors and it is not."""
    fits = _configuration_fits({"1.4": 1.0})
    own = fits["per_rho"]["1.4"]["critical"]["configuration_fit"]
    own["values"]["A"] = 0.247794 + errors * own["errors"]["A"]
    row = {r["quantity"]: r for r in dis.rows(_tables(tmp_path, 1.006, 0.25), None, fits)}["B_delta"]
    assert row["status"] == (dis.REPRODUCED if reproduced else dis.NOT_EXPLAINED), row["cause"]
    assert f"within 2 errors of the paper at {1 if reproduced else 0} of 1 size ratios" in row["cause"]
    assert dis.configuration_amplitude({"per_rho": {}}) is None


def test_a_cause_that_only_widens_the_error_explains_nothing():
    """A_m flat in N (2.0 at every N): its extrapolation to the paper's N changes nothing
    beyond its own error.  Ours 1.5 combined errors below the paper, moved by that change, is
    within 2 errors only because the error grew: not explained.  A change of 3 errors moves."""
    flat = _scaling(lambda n: 2.0)
    fs = dis.finite_size(flat, "A_m", [1024])
    changes = list(fs["change"].values())
    assert changes and all(abs(d) < e for d, e in changes)
    assert not dis.significant_change(fs["change"])
    assert dis.significant_change({"all": (0.3, 0.1)}) and not dis.significant_change({"all": (-0.05, 0.1)})
    err = max(e for _, e in changes)
    offset = 1.5 * math.hypot(0.01, err)
    fits = _amplitude_fits("A_m", 1.0)
    at = fits["conventions"]["at_paper_exponents"]
    at["A_m"] = {k: (v - offset, 0.01) for k, (v, _) in at["A_m"].items()}
    row = {r["quantity"]: r for r in dis.rows(TABLES, None, fits, flat)}["A_m"]
    assert row["status"] == dis.NOT_EXPLAINED and "explains nothing" in row["cause"], row["cause"]
