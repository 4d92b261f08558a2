"""Finite-size and growth-rate fits of phi_c, their extrapolation, and the scaling report."""

import math
import warnings

import numpy as np
import pytest

from analysis.campaign.scaling import (
    OMEGA_LITERATURE,
    finite_size_form,
    fit_finite_size,
    fit_rate,
    pooled_scatter_errors,
    predict,
    rate_form,
)

PAPER_N = 32768

N_VALUES = np.array([256, 512, 1024, 4096.0])
N_ERRORS = 0.0015 * np.sqrt(256 / N_VALUES)  # the seed scatter of phi_c shrinks like N^-1/2
TRUTH_N = (0.848, 0.08, 0.7)
G_VALUES = np.array([1e-2, 3e-3, 1e-3, 3e-4])
G_ERRORS = np.full(4, 0.0012)
TRUTH_G = (0.850, 0.06, 0.5)


def true_phi_c_of_n(n, phi_inf, a, omega):
    """The finite-size law written out here, independently of analysis.campaign.scaling."""
    return phi_inf - a * np.asarray(n, float) ** -omega


def true_phi_c_of_rate(g, phi_0, b, c):
    """The growth-rate law written out here, independently of analysis.campaign.scaling."""
    return phi_0 - b * np.asarray(g, float) ** c


def test_finite_size_fit_recovers_its_parameters():
    fit = fit_finite_size(N_VALUES, true_phi_c_of_n(N_VALUES, *TRUTH_N), N_ERRORS * 1e-3)
    for name, truth in zip(("phi_inf", "a", "omega"), TRUTH_N):
        assert fit.values[name] == pytest.approx(truth, rel=1e-4)
    rate = fit_rate(G_VALUES, true_phi_c_of_rate(G_VALUES, *TRUTH_G), G_ERRORS * 1e-3)
    for name, truth in zip(("phi_0", "b", "c"), TRUTH_G):
        assert rate.values[name] == pytest.approx(truth, rel=1e-4)
    # the extrapolation to the paper's N and g_r, against the law written out
    assert predict(finite_size_form, fit, 32768)[0] == pytest.approx(0.848 - 0.08 * 32768**-0.7, abs=1e-7)
    assert predict(rate_form, rate, 1e-4)[0] == pytest.approx(0.850 - 0.06 * 1e-4**0.5, abs=1e-7)


@pytest.mark.parametrize(
    "form,fitter,x,err,truth,target",
    [
        (true_phi_c_of_n, fit_finite_size, N_VALUES, N_ERRORS, TRUTH_N, 32768),
        (true_phi_c_of_rate, fit_rate, G_VALUES, G_ERRORS, TRUTH_G, 1e-4),
    ],
)
def test_extrapolation_error_covers_the_truth_in_about_95_percent(form, fitter, x, err, truth, target):
    """Noisy data (the errors of the campaign's phi_c): the 95 % interval of the value at the
    paper's N (g_r) holds the true value in at least about 95 % of 300 draws, and is not much
    wider than the values' own 95 % spread.

    Over 300 draws a coverage p is known to sqrt(p (1 - p) / 300) = 0.013 at p = 0.95: an
    interval too narrow falls below 0.95 - 4 x 0.013 = 0.90.  The linearised errors of three
    parameters through four points cover more than 95 % (measured over 3000 draws: 98.9 % at
    N, 97.6 % at g_r; 300 of 300 in some draws), so the width is bounded instead: the 95th
    percentile of |value - truth| is 0.94 (N) and 0.77 (g_r) of 1.96 times the median sigma,
    and an interval more than twice too wide would bring it below 0.5."""
    rng = np.random.default_rng(7)
    true_value = form(target, *truth)
    deviations, sigmas = [], []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for _ in range(300):
            fit = fitter(x, form(x, *truth) + rng.normal(0, err), err)
            value, sigma = predict(finite_size_form if fitter is fit_finite_size else rate_form, fit, target)
            deviations.append(abs(value - true_value))
            sigmas.append(sigma)
    deviations, sigmas = np.array(deviations), np.array(sigmas)
    assert np.mean(deviations < 1.96 * sigmas) >= 0.90
    assert np.quantile(deviations, 0.95) > 0.5 * 1.96 * np.median(sigmas)


def test_too_few_points_is_a_clear_error():
    with pytest.raises(ValueError, match="needs >= 3 points"):
        fit_finite_size([256, 1024], [0.84, 0.845], [0.001, 0.001])


def _fits(tmp_path, name, phi_c, synthetic_runs):
    from analysis.campaign.reproduction import compute_fits
    from builders import write_result_records

    runs = synthetic_runs(1.4, phi_c)
    return compute_fits(write_result_records(tmp_path / name, runs))


def test_scaling_sections_extrapolate_a_one_at_a_time_sweep(tmp_path, synthetic_runs):
    """A star sweep over N and g_r around (256, 0.01): phi_c(N) and phi_c(g_r) follow known
    laws; the report extrapolates to N = 32768, g_r = 1e-4 as the sum of both corrections."""
    from analysis.sections import scaling as scaling_report

    points = []
    for n in N_VALUES:
        points.append(
            ({"N": int(n), "gr": 0.01}, _fits(tmp_path, f"n{n}", float(true_phi_c_of_n(n, *TRUTH_N)), synthetic_runs))
        )
    shift = float(true_phi_c_of_rate(0.01, *TRUTH_G))  # phi_c(g_r) - phi_c(0.01) added to N = 256
    for g in G_VALUES[1:]:
        phi = float(true_phi_c_of_n(256, *TRUTH_N) + true_phi_c_of_rate(g, *TRUTH_G) - shift)
        points.append(({"N": 256, "gr": float(g)}, _fits(tmp_path, f"g{g}", phi, synthetic_runs)))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        text = "\n".join(scaling_report.sections(points, ["N", "gr"], tmp_path, 4e5))
    assert "## Finite size: phi_c against N" in text and (tmp_path / "scaling_phi_c_N.png").exists()
    row = next(
        line for line in text.splitlines() if line.startswith("| 1.4 |") and "±" in line and line.count("|") == 7
    )
    combined = float(row.split("|")[5].split("±")[0])
    truth = float(true_phi_c_of_n(32768, *TRUTH_N) + true_phi_c_of_rate(1e-4, *TRUTH_G) - shift)
    error = float(row.split("|")[5].split("±")[1])
    assert abs(combined - truth) < 3 * error + 2e-4
    assert "## Summary: does size or rate explain the disagreements with the paper?" in text
    assert "is inside the literature's large-system range phi_J = 0.84" in text  # phi_inf 0.848
    phi_row = next(line for line in text.splitlines() if line.startswith("| phi_c (rho = 1.4) |"))
    assert "toward the paper" in phi_row  # phi_c rises with N and with slower growth here
    # the summary's extrapolations: size alone, rate alone, and last the combined value above
    alone_n, alone_g, far = phi_row.split("|")[5].split("; ")
    assert "(N = 32768)" in alone_n and "(g_r = 0.0001 at N = 256)" in alone_g
    assert "(N = 32768, g_r = 0.0001)" in far
    assert float(far.split("±")[0]) == pytest.approx(combined, abs=1e-4)


def test_extreme_value_growth_of_a_m_is_detected(tmp_path, synthetic_runs):
    """A_m rising like ln N is reported as growth; a constant A_m as no significant change."""
    from analysis.sections.scaling import extreme_value_lines
    from analysis.campaign.reproduction import compute_fits
    from builders import write_result_records

    growing, flat = [], []
    for n in (256, 1024, 4096):
        rising = 3.0 + 0.5 * math.log(n / 256)
        growing.append(
            (n, compute_fits(write_result_records(tmp_path / f"g{n}", synthetic_runs(1.4, 0.845, a_m=rising))))
        )
        flat.append((n, compute_fits(write_result_records(tmp_path / f"f{n}", synthetic_runs(1.4, 0.845, a_m=3.0)))))
    assert "growth seen" in extreme_value_lines(growing, ["1.4"])[-1]
    assert "no significant change" in extreme_value_lines(flat, ["1.4"])[-1]


def test_verdict_separates_toward_neither_and_cannot_tell():
    """The summary's verdict: a significant change toward the paper names its setting; flat
    changes whose largest possible size is below the gap mean neither; otherwise cannot tell."""
    from analysis.sections.scaling import _change, _verdict

    base, paper = (1.00, 0.01), 1.20
    toward = _change(base, (1.10, 0.01), paper)
    assert toward[0] == "toward" and "50 % of the gap" in toward[1]
    assert _verdict(base, paper, toward, _change(base, (1.0, 0.01), paper)) == "size moves it toward the paper"
    small_flat = _change(base, (1.01, 0.01), paper)  # reach 0.01 + 2 * 0.014 < gap 0.2
    assert _verdict(base, paper, small_flat, small_flat).startswith("neither at this span")
    wide_flat = _change(base, (1.05, 0.2), paper)  # reach 0.05 + 2 * 0.2 > gap 0.2
    assert _verdict(base, paper, wide_flat, ("none", "-", float("nan"))).startswith("cannot tell at this span (size")
    away = _change(base, (0.9, 0.01), paper)
    assert _verdict(base, paper, away, small_flat) == "neither: size moves it away from the paper"
    assert _verdict((1.19, 0.01), paper, away, away).startswith("agrees at the base point")


def test_verdict_follows_the_extrapolation_where_there_is_one():
    """Each extrapolation to the paper's setting gives its settings' clause: far from the paper
    (in its own errors) they do not explain the gap, even if the span alone could not tell;
    within 2 errors and moved significantly they do; within 2 errors only by a large error,
    cannot tell."""
    from analysis.sections.scaling import _change, _verdict

    base, paper = (1.00, 0.01), 1.20
    wide_flat = _change(base, (1.05, 0.2), paper)  # the span alone: cannot tell
    none = ("none", "-", float("nan"))
    short = _verdict(base, paper, wide_flat, none, [((1.02, 0.01), "N = 32768", "size")])
    assert (
        short.startswith("size does not explain it")
        and "18 errors below" in short
        and "along the spans alone: cannot tell at this span" in short
    )
    both = _verdict(
        base,
        paper,
        wide_flat,
        wide_flat,
        [((1.02, 0.01), "N = 32768", "size"), ((1.19, 0.01), "N = 32768, g_r = 0.0001", "size and rate")],
    )
    assert both.startswith("size does not explain it") and "; size and rate explain it" in both
    vague = _verdict(base, paper, wide_flat, none, [((1.1, 0.1), "g_r = 0.0001 at N = 256", "rate")])
    assert vague.startswith("rate: cannot tell") and "+0.1 from the base value" in vague
    assert _verdict(base, paper, wide_flat, none, [((float("nan"), 0.01), "N = 32768", "size")]).startswith(
        "cannot tell at this span"
    )


def test_the_change_a_fit_predicts_carries_the_covariance():
    """predict_change: the difference of a law between two settings; a shift of the level
    alone (phi_1) cancels from its error, the slope's error scales with the log distance."""
    from analysis.campaign.scaling import ScalingFit, predict_change, rate_log_form

    fit = ScalingFit(
        values={"phi_1": 0.84, "s": 0.001},
        errors={"phi_1": 0.01, "s": 0.0002},
        n_points=4,
        rms_residual=0.0,
        covariance=[[1e-4, 0.0], [0.0, 4e-8]],
        form=rate_log_form,
    )
    change, err = predict_change(rate_log_form, fit, 1e-2, 1e-4)
    assert change == pytest.approx(0.001 * np.log(100), rel=1e-6)
    assert err == pytest.approx(0.0002 * np.log(100), rel=1e-4)


def test_fit_at_fixed_omega_recovers_phi_inf_and_covers_the_truth():
    """omega held at its literature value: phi_inf and a from two or more points; the 95 %
    interval at N = 32768 holds the truth in about 95 % of noisy draws."""
    truth = (0.848, 0.08, OMEGA_LITERATURE)
    exact = fit_finite_size(N_VALUES[:2], true_phi_c_of_n(N_VALUES[:2], *truth), N_ERRORS[:2], omega=OMEGA_LITERATURE)
    assert exact.values == pytest.approx({"phi_inf": 0.848, "a": 0.08}, rel=1e-5)
    assert exact.fixed == {"omega": OMEGA_LITERATURE} and exact.form is finite_size_form
    rng = np.random.default_rng(11)
    true_value = true_phi_c_of_n(PAPER_N, *truth)
    hits = []
    for _ in range(300):
        fit = fit_finite_size(
            N_VALUES, true_phi_c_of_n(N_VALUES, *truth) + rng.normal(0, N_ERRORS), N_ERRORS, omega=OMEGA_LITERATURE
        )
        value, sigma = predict(finite_size_form, fit, PAPER_N)
        hits.append(abs(value - true_value) < 1.96 * sigma)
    assert 0.90 <= np.mean(hits) <= 0.99
    with pytest.raises(ValueError, match="omega = 5.0 is outside 0.05 ... 3"):
        fit_finite_size(N_VALUES, true_phi_c_of_n(N_VALUES, *truth), N_ERRORS, omega=5.0)


def test_pooled_scatter_recovers_a_scatter_falling_like_root_n():
    """Three seeds per N with a scatter 0.002 (N/256)^-1/2: the pooled scatter is within 15 %
    of 0.002 on average over draws, each point's error follows N^-1/2, and the grid's
    resolution enters in quadrature."""
    rng = np.random.default_rng(3)
    sizes = [256, 512, 1024, 4096]
    pooled = []
    for _ in range(400):
        packings = [0.845 + rng.normal(0, 0.002 * (n / 256) ** -0.5, 3) for n in sizes]
        errors, s, dof = pooled_scatter_errors(sizes, packings, [0.0] * 4)
        pooled.append(s)
        assert dof == 8
        assert errors == pytest.approx(s * (np.array(sizes) / 256.0) ** -0.5 / np.sqrt(3))
    assert np.mean(pooled) == pytest.approx(0.002, rel=0.15)
    errors, s, _ = pooled_scatter_errors([256, 256], [[0.84, 0.84], [0.85, 0.85]], [3e-3, 3e-3], exponent=0.0)
    assert s == 0.0 and errors == pytest.approx([3e-3 / math.sqrt(12 * 2)] * 2)


def test_scan_points_are_weighted_by_the_pooled_scatter(tmp_path, synthetic_runs):
    """With per-packing phi_c (scans), a point whose three seeds agree by chance gets the
    pooled error, not its own tiny one; and the fit at omega = 0.71 extrapolates when the free
    fit cannot determine omega."""
    from analysis.sections.scaling import _fit_or_reason, _resolved, _slice_points, finite_size_section

    items = []
    seeds = {256: [0.842, 0.844, 0.846], 512: [0.8431, 0.8431, 0.8432], 1024: [0.8425, 0.8433, 0.8441]}
    for n, values in seeds.items():
        fits = _fits(tmp_path, f"p{n}", float(np.mean(values)), synthetic_runs)
        crit = fits["per_rho"]["1.4"]["critical"]
        crit["phi_c_packing"] = {str(k + 1): v for k, v in enumerate(values)}
        crit["brackets"] = {str(k + 1): [v - 1.25e-4, v + 1.25e-4] for k, v in enumerate(values)}
        crit["fit"]["values"]["phi_c"] = float(np.mean(values))
        crit["fit"]["errors"]["phi_c"] = float(np.std(values, ddof=1) / math.sqrt(3))
        items.append((n, fits))
    xs, ys, es, own = _slice_points("N", items, "1.4")
    fit = _fit_or_reason(fit_finite_size, xs, ys, es)
    expected, _s, dof = pooled_scatter_errors(list(seeds), list(seeds.values()), [2.5e-4] * 3)
    assert dof == 6 and es == pytest.approx(expected)
    assert own[1] < 0.2 * es[1]  # the chance agreement of N = 512's seeds is not its weight
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        lines, chosen, _ = finite_size_section(items)
    text = "\n".join(lines)
    # phi_c not monotonic in N: the free fit cannot determine omega, the fixed one is used
    assert not _resolved(fit)
    assert "omega = 0.71 (used)" in text and "the free fit leaves omega undetermined" in text
    assert chosen["1.4"][0].fixed == {"omega": OMEGA_LITERATURE}


def test_rate_slice_without_a_resolved_exponent_extrapolates_to_first_order(tmp_path, synthetic_runs):
    """phi_c rising like s ln(1/g_r) (c -> 0 of the rate form): the free fit cannot resolve c,
    the first-order form phi_1 - s ln g_r is used, and it extrapolates to g_r = 1e-4 within
    its error."""
    from analysis.campaign.scaling import fit_rate_log, rate_log_form
    from analysis.sections.scaling import finite_size_section

    exact = fit_rate_log(G_VALUES, 0.840 - 0.001 * np.log(G_VALUES), G_ERRORS)
    assert exact.values == pytest.approx({"phi_1": 0.840, "s": 0.001}, rel=1e-6)
    assert predict(rate_log_form, exact, 1e-4)[0] == pytest.approx(0.840 - 0.001 * np.log(1e-4))
    items = []
    for g in G_VALUES:
        phi = float(0.840 - 0.001 * np.log(g))
        items.append((float(g), _fits(tmp_path, f"r{g}", phi, synthetic_runs)))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        lines, chosen, at = finite_size_section(items, "gr")
    text = "\n".join(lines)
    assert "phi_1 - s ln g_r (used)" in text and "the free fit leaves c undetermined" in text
    assert set(chosen["1.4"][0].values) == {"phi_1", "s"}
    truth = 0.840 - 0.001 * np.log(1e-4)
    assert abs(at["1.4"][0] - truth) < 3 * at["1.4"][1] + 2e-4


@pytest.mark.parametrize("errors", [2.5, -2.5, 1.9, -1.9])
def test_the_scaling_verdicts_take_two_errors_on_both_sides(errors):
    """A change, a gap at the base point and an extrapolation's distance to the paper: 2.5
    errors apart is significant, 1.9 is not (errors 0.006 and 0.008 combine to 0.01)."""
    from analysis.sections.scaling import _change, _extrapolation_clause, _verdict

    beyond = abs(errors) > 2
    kind, _, reach = _change((1.0, 0.006), (1.0 + errors * 0.01, 0.008), 0.5)
    assert (kind != "flat") is beyond
    assert reach == pytest.approx(abs(errors) * 0.01 + 2 * 0.01)
    none = ("none", "no value", float("nan"))
    agrees = _verdict((1.0 + errors * 0.01, 0.01), 1.0, none, none).startswith("agrees")
    assert agrees is not beyond
    # an extrapolation 2.5 of its errors from the paper does not explain the gap, 1.9 does
    # (it moved 30 errors from the base value 1.3)
    clause = _extrapolation_clause(1.3, 1.0, ((1.0 + errors * 0.01, 0.01), "N", "size"))
    assert ("does not explain" in clause) is beyond and ("explains it" in clause) is not beyond
    # at the paper, moved 2.5 errors from the base value: explains; moved 1.9: cannot tell
    clause = _extrapolation_clause(1.0 - errors * 0.01, 1.0, ((1.0, 0.01), "N", "size"))
    assert ("explains it" in clause) is beyond and ("cannot tell" in clause) is not beyond
