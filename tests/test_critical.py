"""Campaign-level critical analysis on synthetic runs with known phi_c, amplitudes, exponents."""

import math

import numpy as np
import pytest

from analysis.campaign.critical import (
    run_verdict,
    amplitudes,
    critical_point,
    is_jammed,
    pooled_exponent,
    relaxation_fits,
    size_dispersity,
)


def test_size_dispersity_eq4():
    assert size_dispersity(1.0) == 0.0
    assert size_dispersity(1.4) == pytest.approx(0.4 / 2.4)


def test_phi_c_and_amplitudes_are_recovered(synthetic_runs):
    runs = synthetic_runs(1.4, 0.8475)
    crit = critical_point(runs)
    # the paper's definition: the bracket (unjammed 0.8445, jammed 0.8477) of every seed
    assert crit["brackets"]["1"] == [pytest.approx(0.8445), pytest.approx(0.8477)]
    fit = crit["fit"]
    assert fit["values"]["phi_c"] == pytest.approx((0.8445 + 0.8477) / 2)
    assert fit["errors"]["phi_c"] == pytest.approx(0.0016 / 3**0.5, rel=1e-6)
    assert abs(fit["values"]["phi_c"] - 0.8475) < 2 * fit["errors"]["phi_c"]
    # with phi_c free the fit finds it to 1e-4 on these smooth data
    free = crit["free_fit"]["values"]
    assert free["phi_c"] == pytest.approx(0.8475, abs=1e-4)
    assert free["mu"] == pytest.approx(1.0, abs=0.05) and free["B"] == pytest.approx(0.25, rel=0.15)
    assert 0.8445 < crit["phi_c_z4"] < 0.8477
    amp = amplitudes(runs, 0.8475)
    assert amp["p_over_kn"]["values"]["exponent"] == pytest.approx(1.04, abs=0.02)
    assert amp["p_over_kn"]["values"]["A"] == pytest.approx(0.06, rel=0.15)
    assert amp["delta_z"]["values"]["exponent"] == pytest.approx(0.55, abs=0.02)
    assert amp["g_plus"]["values"]["exponent"] == pytest.approx(-0.96, abs=0.02)
    assert amp["max_overlap"]["values"]["exponent"] == pytest.approx(0.976, abs=0.02)


def test_pooled_exponent_with_different_amplitudes(synthetic_runs):
    rng = np.random.default_rng(5)
    groups = {}
    for rho, amp in [(1.2, 9.6), (1.8, 10.7), (2.4, 10.6)]:
        x = np.logspace(-5, -2, 12)
        groups[rho] = (x, amp * x**0.551 * np.exp(rng.normal(0, 0.02, x.size)))
    fit = pooled_exponent(groups)
    assert fit["exponent"] == pytest.approx(0.551, abs=3 * fit.errors["exponent"] + 1e-3)
    assert fit["A[1.8]"] == pytest.approx(10.7, rel=0.1)


def test_a_run_cut_at_tmax_is_jammed_on_evidence_only(synthetic_runs):
    run = synthetic_runs(1.4, 0.8475, seeds=(1,))[5]
    assert is_jammed(run)  # relaxed to K/U < 1e-6
    plateau = {"plateau": True, "U_change_last_decade": 1e-4, "network_holds": True}
    creeping = {"plateau": False, "U_change_last_decade": 2e-2, "network_holds": True}
    settled = run | {"stop_reason": "tmax", "evidence": plateau}
    assert is_jammed(settled) and run_verdict(settled) == "jammed"
    # cut at TMAX without a plateau, or with no evidence recorded: undecided, not jammed
    for undecided in (
        run | {"stop_reason": "tmax", "evidence": creeping},
        run | {"stop_reason": "tmax", "evidence": None},
    ):
        assert not is_jammed(undecided) and run_verdict(undecided) == "undecided"
    # a plateau does not make a packing without a backbone, or a fluid, jammed
    assert run_verdict(settled | {"n_backbone": 0}) == "unjammed"
    assert run_verdict(settled | {"stop_reason": "fluid"}) == "unjammed"


def test_relaxation_fits_of_jammed_runs_only(synthetic_runs):
    """Every jammed run gets its own fit: each has its own tau and beta here."""
    runs = synthetic_runs(1.4, 0.8475, seeds=(1, 2))
    truth = {}
    for k, run in enumerate(runs):
        tau, beta = 0.5 + 0.25 * k, 0.7 + 0.05 * (k % 12)
        run["chi"] = np.exp(-((run["time"] / tau) ** beta))
        truth[(run["phi"], run["seed"])] = (tau, beta)
    fits = relaxation_fits(runs, 0.8475)
    assert len(fits) == sum(is_jammed(r) for r in runs) >= 10
    for fit in fits:
        tau, beta = truth[(fit["phi"], fit["seed"])]
        assert fit["stretched"]["values"]["tau"] == pytest.approx(tau, rel=1e-6)
        assert fit["stretched"]["values"]["beta"] == pytest.approx(beta, rel=1e-6)


def test_relaxation_fits_give_the_tail_exponent_of_each_run(synthetic_runs):
    """chi = (t/t_x)^-alpha beyond t_x (the long-time tail, Eq. 12): alpha > 0 recovered."""
    runs = synthetic_runs(1.4, 0.8475, seeds=(1,))
    truth = {}
    for k, run in enumerate(runs):
        alpha, t_x = 2.0 + 0.1 * k, 0.05
        t = run["time"]
        run["chi"] = np.where(t < t_x, 1.0, (t / t_x) ** -alpha)
        truth[(run["phi"], run["seed"])] = alpha
    fits = relaxation_fits(runs, 0.8475)
    assert len(fits) >= 5
    for fit in fits:
        alpha = truth[(fit["phi"], fit["seed"])]
        assert fit["tail"]["values"]["alpha"] == pytest.approx(alpha, rel=1e-9)
        assert fit["tail"]["values"]["C_L"] == pytest.approx(0.05**alpha, rel=1e-9)


def test_pooled_exponent_without_points_is_a_clear_error():
    """No size ratio with two jammed runs (a tiny sweep point): an error, not a crash."""
    from analysis.campaign.critical import pooled_exponent

    with pytest.raises(ValueError, match="needs more than 1 points, got 0"):
        pooled_exponent({})


def test_tail_window_is_chi_below_1e_2(synthetic_runs):
    """chi(t): a stretched exponential down to chi = 1e-2 at t*, then the power law
    1e-2 (t/t*)^-alpha (continuous at t*).  The tail fit must take exactly the points with
    chi < 1e-2: a wider window mixes in the stretched part (alpha off), a narrower one fits
    fewer points."""
    from analysis.core.fitting import fit_power_law

    run = synthetic_runs(1.4, 0.8475, seeds=(1,))[6]
    tau, beta, alpha = 1.0, 1.5, 2.5
    t_star = tau * math.log(100.0) ** (1 / beta)
    t = np.r_[0.0, np.logspace(-2, 3, 60)]
    with np.errstate(divide="ignore"):  # t = 0 is in the stretched branch
        chi = np.where(t <= t_star, np.exp(-((t / tau) ** beta)), 1e-2 * (t / t_star) ** -alpha)
    run["time"], run["chi"] = t, chi
    fit = relaxation_fits([run], 0.8475)[0]["tail"]
    assert fit["values"]["alpha"] == pytest.approx(alpha, rel=1e-9)
    assert fit["n_points"] == int(np.sum((chi < 1e-2) & (t > 0)))
    # what a window of 1e-1 would give: visibly another alpha (so the window matters here)
    wide = (chi < 1e-1) & (t > 0)
    assert abs(-fit_power_law(t[wide], chi[wide]).values["exponent"] - alpha) > 0.01


def test_the_error_of_mu_from_phi_c_draws_does_not_depend_on_the_hash_seed():
    """phi_c is drawn inside each packing's bracket in a fixed order of the packings, so mu's
    share of error from phi_c is the same in every Python process (string hashing, and with
    it the order of a set of seed names, changes from process to process)."""
    import subprocess
    import sys

    code = (
        "import numpy as np; from analysis.campaign.critical import _mu_spread_from_brackets as f; "
        "br = {str(s): (0.84 + 1e-4 * s, 0.84 + 1e-4 * s + 3e-4) for s in range(1, 6)}; "
        "used = [{'seed': s, 'phi': 0.841 + 0.003 * k + 1e-4 * s, 'mean_overlap': 0.3 * (0.001 + 0.003 * k)} "
        "for s in range(1, 6) for k in range(4)]; print(repr(f(used, br, 0.8403, 1e-4)))"
    )
    values = {
        subprocess.run(
            [sys.executable, "-c", code],
            capture_output=True,
            text=True,
            check=True,
            env={"PYTHONHASHSEED": str(h), "PATH": "/usr/bin:/bin"},
        ).stdout
        for h in (1, 2, 3, 4, 5, 6)
    }
    assert len(values) == 1 and float(values.pop()) > 0
