"""The disagreements table: statuses from the committed tables and a study's findings."""
import json
import math

import numpy as np
import pytest

from analysis import disagreements as dis

ROOT = dis.Path(__file__).resolve().parents[1]
TABLES = ROOT / "results" / "quick"


def test_max_R_of_a_bidisperse_mixture_from_eq_4():
    # Eq. 4 directly, <sigma^k> = x + (1 - x) rho^-k, over the number fraction x
    x = np.linspace(1e-4, 1 - 1e-4, 20001)
    mean, mean2 = x + (1 - x) / 1.4, x + (1 - x) / 1.4 ** 2
    by_hand = np.max(np.sqrt(mean2 - mean ** 2) / mean)
    assert dis.max_bidisperse_R(1.4) == pytest.approx(by_hand, abs=1e-5)
    assert by_hand < 0.230  # Table 1's R at rho = 1.4 is out of reach


def _findings(phi_mixture, rows=3):
    cols = {h: [1.0, 0.1, 1.0] for _, h in dis.TABLE1}
    mixtures = [{"rho": 1.597, "R": 0.2299, "paper_rho": 1.4, "paper_R": 0.230, "gr": 0.01,
                 "columns": cols | {"phi_c": [phi_mixture, 0.0004, 0.847454]}}] * rows
    return {"paper_phi_c": 0.847454, "rho": 1.4, "significant": 2.0,
            "protocols": [{"label": "at rest, paper's damping", "gr": 0.01, "phi_c": 0.8426,
                           "phi_c_err": 0.0005},
                          {"label": "hot", "gr": 0.01, "phi_c": 0.8474, "phi_c_err": 0.0004,
                           "rate_change": 0.002, "rate_change_err": 0.0005}],
            "mixtures": mixtures, "conventions": {}, "evidence": {}}


def test_statuses_follow_the_evidence():
    plain = {r["quantity"]: r for r in dis.rows(TABLES, None)}
    assert plain["phi_c"]["status"] == "not explained"
    assert plain["alpha"]["status"] == "agrees"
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
    return [{"label": label, "gr": 0.01, "rho": rho, "phi_c": 0.85 + gap, "phi_c_err": err,
             "literal": 0.845, "literal_err": err, "paper": 0.85, "shift": 0.005 + gap,
             "shift_err": 0.0006, "gap": gap} for rho, gap in zip((1.2, 1.4, 2.0, 2.4), gaps)]


def test_a_protocol_explains_phi_c_only_at_every_size_ratio_it_ran():
    # mixtures far off (0.8440), so only the protocol can explain; "hot" rises with g_r
    base = _findings(0.8440)
    ok = base | {"size_ratios": _at_size_ratios([0.0003, -0.0005, 0.0007])}
    status = {r["quantity"]: r for r in dis.rows(TABLES, ok)}["phi_c"]
    assert status["status"] == "explained"
    assert "within 2 errors of the paper's row at 3 of 3" in status["cause"]
    # one size ratio 2.5 errors off (0.0010 > 2 x 0.0004): not a cause
    off = base | {"size_ratios": _at_size_ratios([0.0003, -0.0005, 0.0010])}
    assert {r["quantity"]: r for r in dis.rows(TABLES, off)}["phi_c"]["status"] == "not explained"
    # two size ratios are too few
    two = base | {"size_ratios": _at_size_ratios([0.0003, -0.0005])}
    assert {r["quantity"]: r for r in dis.rows(TABLES, two)}["phi_c"]["status"] == "not explained"
    # a size ratio whose packings crystallised is left out, not counted against the protocol
    four = _at_size_ratios([0.0003, -0.0005, 0.0007, 0.0030])
    four[3]["amorphous"] = False
    status = {r["quantity"]: r for r in dis.rows(TABLES, base | {"size_ratios": four})}["phi_c"]
    assert status["status"] == "explained" and "Left out as crystallised (analysis.order): rho 2.4" in status["cause"]
    four[3]["amorphous"] = True
    assert {r["quantity"]: r for r in dis.rows(TABLES, base | {"size_ratios": four})}["phi_c"]["status"] == "not explained"
    # a protocol without the paper's rate dependence does not explain it either
    flat = base | {"size_ratios": _at_size_ratios([0.0003, -0.0005, 0.0007], label="other")}
    assert {r["quantity"]: r for r in dis.rows(TABLES, flat)}["phi_c"]["status"] == "not explained"


def _windows(*pairs):
    names = ["1e-04..1e-03", "1e-03..1e-02", "1e-02..1e-01"]
    return {"all": {"exponent": 1.0, "exponent_err": 0.001}} | {
        n: {"exponent": e, "exponent_err": err} for n, (e, err) in zip(names, pairs)}


def test_an_exponent_of_its_window_explains_only_with_a_drift_and_the_paper_inside():
    # drift 1.02 -> 1.12 (0.10 against 2 x 0.0072): the paper's 1.039 inside: explained
    text, ok = dis._window_cause(_windows((1.020, 0.004), (1.037, 0.006), (1.124, 0.006)), 1.039, 2.0)
    assert ok and "a significant drift" in text and "within" in text
    # the same drift, the paper's 1.20 beyond 1.124 + 2 x 0.006: not explained
    assert not dis._window_cause(_windows((1.020, 0.004), (1.037, 0.006), (1.124, 0.006)), 1.20, 2.0)[1]
    # no drift (0.02 apart, 2 combined errors 0.057): the window is no cause
    text, ok = dis._window_cause(_windows((0.97, 0.02), (0.98, 0.02), (0.99, 0.02)), 0.96, 2.0)
    assert not ok and "no significant drift" in text
    # a single decade fitted: no test
    assert not dis._window_cause({"all": {}, "1e-03..1e-02": {"exponent": 1.0, "exponent_err": 0.1}},
                                 1.0, 2.0)[1]


def _relax_findings(values):
    f = _findings(0.8440)
    f["protocols"] = [{"label": "literal", "gr": gr, "point": {"T_start": "0.0", "grow_damping": "1.0",
                                                               "t_equil": "0.0"},
                       "kappa": k, "kappa_err": e} for gr, k, e in values]
    return f


def test_a_relaxation_exponent_against_its_equivalent_campaigns():
    # 0.17 +- 0.05 against 0.557 +- 0.049 and 0.23 +- 0.26: chi^2 = 30.7 for 2 dof, inconsistent;
    # the paper's 0.274 inside: explained as an understated error
    f = _relax_findings([(0.01, 0.557, 0.049), (0.001, 0.23, 0.26)])
    text, ok = dis._campaigns_cause("kappa", 0.17, 0.05, 0.274, f)
    assert ok and "inconsistent beyond their fit errors" in text and "chi^2 = 30." in text
    # consistent campaigns (0.18, 0.16): the fit error stands, not explained
    f = _relax_findings([(0.01, 0.18, 0.05), (0.001, 0.16, 0.05)])
    assert not dis._campaigns_cause("kappa", 0.17, 0.05, 0.274, f)[1]
    # inconsistent, but the paper's 0.9 outside all: not explained
    f = _relax_findings([(0.01, 0.557, 0.049)])
    assert not dis._campaigns_cause("kappa", 0.17, 0.05, 0.9, f)[1]
    # a hot start is no equivalent campaign
    f = _relax_findings([(0.01, 0.557, 0.049)])
    f["protocols"][0]["point"]["T_start"] = "0.05"
    assert dis._campaigns_cause("kappa", 0.17, 0.05, 0.274, f) == ("No equivalent campaign to compare with.", False)


def test_an_amplitude_explained_by_its_exponent_needs_three_size_ratios():
    import csv

    with open(ROOT / "inputs" / "reference" / "paper-table1-critical-amplitudes.csv") as fh:
        paper = {f"{float(r['rho']):.1f}": float(r["B_delta"]) for r in csv.DictReader(fh)}

    def findings(rhos, off=0.0):
        f = _findings(0.8440)
        f["conventions"] = {"at_paper_exponents": {"B_delta": {
            f"{rho} (g_r 0.01)": (paper[rho] * (1 + off), 0.01 * paper[rho]) for rho in rhos}
            | {"1.291 (g_r 0.01)": (0.5, 0.01)}}}  # off the grid: not compared
        return f

    text, ok = dis._exponent_cause(findings(["1.2", "1.4", "2.0"]), "B_delta")
    assert ok and "3 of 3 within 2 errors" in text
    assert not dis._exponent_cause(findings(["1.2", "1.4"]), "B_delta")[1]
    # 3 % off with 1 % errors: not explained
    assert not dis._exponent_cause(findings(["1.2", "1.4", "2.0"], off=0.03), "B_delta")[1]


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
    rates = [{"label": "hot", "rho": rho, "R": R, "fast_gr": 0.01, "slow_gr": 0.001,
              "change": change, "change_err": 0.0004} for rho, R, change in
             ((1.2, 0.091, 0.0030), (2.4, 0.412, 0.0005))]
    text = dis._rates_against_R({"rates": rates, "significant": 2.0})
    assert "+0.0030 ± 0.0004 at R = 0.091" in text and "grows towards small R" in text
    flat = [dict(r, change=0.001) for r in rates]
    assert "no significant growth" in dis._rates_against_R({"rates": flat, "significant": 2.0})
    inverted = [dict(rates[0], change=0.0005), dict(rates[1], change=0.0045)]
    assert "does not reproduce the paper's rate dependence" in dis._rates_against_R(
        {"rates": inverted, "significant": 2.0})


def test_a_campaign_too_small_for_a_fit_is_not_measured(tmp_path):
    """A quantity no size ratio measured (a smoke campaign) is a row 'not measured', not a
    failure of the report."""
    for name in ("table1.csv", "table2.csv", "table2.md"):
        text = (TABLES / name).read_text()
        if name == "table1.csv":
            text = "\n".join(l for l in text.splitlines() if ",B_delta," not in l) + "\n"
        if name == "table2.csv":
            text = "\n".join(l if not l.startswith("zeta,") else
                             ",".join(["zeta", "nan"] + l.split(",")[2:])
                             for l in text.splitlines()) + "\n"
        (tmp_path / name).write_text(text)
    got = {r["quantity"]: r for r in dis.rows(tmp_path, None)}
    assert got["B_delta"]["status"] == "not measured" and got["B_delta"]["ours"] == "-"
    assert got["zeta"]["status"] == "not measured"
    assert got["phi_c"]["status"] == "not explained"


def _tables(folder, mu, b_delta, err=0.02):
    """Table 1 (B_delta at rho = 1.4) and Table 2 (mu) of ``mu`` and ``b_delta`` +- ``err``
    against the paper's 1.006 and 0.25, flagged by analysis.compare."""
    from analysis.compare import comparison, write_table

    write_table(folder, "table1", [{"rho": 1.4, "quantity": "B_delta"} | comparison(b_delta, err, 0.25)],
                "", ["rho", "quantity"])
    write_table(folder, "table2", [{"quantity": "mu"} | comparison(mu, err, 1.006)], "", ["quantity"])
    return folder


@pytest.mark.parametrize("errors, flagged", [(2.5, True), (-2.5, True), (1.9, False), (-1.9, False)])
def test_a_value_beyond_two_errors_is_flagged_and_within_is_not(tmp_path, errors, flagged):
    """Two errors, on both sides: 2.5 errors from the paper is a disagreement, 1.9 is not."""
    from analysis.compare import comparison

    c = comparison(1.006 + errors * 0.02, 0.02, 1.006)
    assert c["flag"] is flagged and c["n_sigma"] == pytest.approx(errors)
    table = {r["quantity"]: r for r in dis.rows(_tables(tmp_path, 1.006 + errors * 0.02,
                                                        0.25 + errors * 0.02), None)}
    status = "not explained" if flagged else "agrees"
    assert table["mu"]["status"] == status and table["B_delta"]["status"] == status


@pytest.mark.parametrize("errors, explained", [(2.5, False), (-2.5, False), (1.9, True), (-1.9, True)])
def test_a_convention_explains_mu_only_within_two_of_its_errors(tmp_path, errors, explained):
    """Ours 0.74 +- 0.02 against the paper's 1.006 (13 errors): a convention whose mu is 2.5
    of its errors (0.01) from 1.006 explains nothing, one 1.9 errors away does."""
    f = _findings(0.8440) | {"conventions": {"mu": {
        "default": {"exponent": 0.74, "exponent_err": 0.01},
        "another": {"exponent": 1.006 + errors * 0.01, "exponent_err": 0.01}}}}
    row = {r["quantity"]: r for r in dis.rows(_tables(tmp_path, 0.74, 0.25), f)}["mu"]
    assert row["status"] == ("explained" if explained else "not explained")
    assert ("Within 2 errors of 1.006: another." in row["cause"]) is explained


@pytest.mark.parametrize("errors, agree", [(2.5, False), (-2.5, False), (1.9, True), (-1.9, True)])
def test_the_findings_cells_agree_within_their_two_errors(errors, agree):
    """A mixture's cell and an amplitude at the paper's exponents: within the findings' two
    errors (significant = 2), on both sides."""
    assert dis._agrees((1.0 + errors * 0.1, 0.1, 1.0), 2.0) is agree
    f = _findings(0.847454 + errors * 0.0004)
    assert dis._mixtures_hold(f) is agree
