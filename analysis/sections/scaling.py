"""The sections of the sweep report that look toward the paper's N and g_r (and e_n).

Used by :mod:`analysis.reports.sweep` when the sweep varies N, g_r or eta_n.  From the FITS.json
of every sweep point:

* the slice of each swept parameter: the points where every other swept parameter has its
  most common value (the base of a one-at-a-time sweep);
* phi_c(N) per size ratio with the finite-size form phi_inf - a N^-omega
  (:func:`analysis.campaign.scaling.fit_finite_size`), omega against 1/(nu d) ~ 0.71, and phi_c at the
  paper's N = 32768 (from the fit at omega = 0.71 where the free fit leaves omega
  undetermined); phi_c(g_r) with phi_0 - b g_r^c (or its first order in c, phi_1 - s ln g_r,
  where c is undetermined) and phi_c at the paper's g_r = 1e-4; points weighted by the seed
  scatter pooled over the slice; the two corrections added where a size ratio has both slices;
* the exponents of Table 2 (and zeta against the finite-N isostatic value), the amplitude A_m
  (an extreme value: expected to grow like log N), kappa, nu, alpha along each slice;
* one summary table: every Table 1/2 quantity at the smallest and largest N, the paper's
  value, and a verdict from the change along N against the errors;
* e_n (Eq. 3, small-small and large-large pairs) along the eta_n slice.
"""

from __future__ import annotations

import math
from collections import Counter

import numpy as np


from analysis.core.markdown import row, table
from analysis.core.plotting import save_png, subplots
from analysis.campaign.compare import FLAG_SIGMAS, fmt_pm
from analysis.core.physics import disc_mass, restitution
from analysis.campaign.reproduction import paper_exponents, reference_table
from analysis.campaign.scaling import (
    OMEGA_LITERATURE,
    fit_finite_size,
    fit_log_size,
    fit_rate,
    fit_rate_log,
    pooled_scatter_errors,
    predict,
    predict_change,
)
from analysis.campaign.readers import PAPER_GR, our_values, packings_of as _packings

__all__ = ["base_point", "slices", "phi_c_of", "finite_size_section", "sections", "PAPER_N", "PAPER_GR"]

PAPER_N = 32768
#: Sweep names of the size and of the rate (the template's).
SIZE, RATE, DAMPING = "N", "gr", "etan"


def base_point(points: list[tuple[dict, dict]], names: list[str]) -> dict:
    """The most common value of every swept name (the base of a one-at-a-time sweep)."""
    return {n: Counter(p[n] for p, _ in points).most_common(1)[0][0] for n in names}


def slices(points: list[tuple[dict, dict]], names: list[str]) -> dict:
    """{swept name: [(value, fits), ...] sorted by value} along the points where every other
    swept name has its base value."""
    base = base_point(points, names)
    out = {}
    for name in names:
        along = [(p[name], f) for p, f in points if all(p[m] == base[m] for m in names if m != name)]
        out[name] = sorted(along, key=lambda item: float(item[0]))
    return out


def phi_c_of(fits: dict, rho: str) -> tuple[float, float]:
    """(phi_c, its error) of one size ratio of a FITS.json (nan if not fitted)."""
    entry = fits["per_rho"].get(rho, {})
    if "critical" not in entry:
        return math.nan, math.nan
    return our_values(entry)["phi_c"]


def _rhos(items) -> list[str]:
    return sorted({rho for _, fits in items for rho in fits["per_rho"]})


def _paper_phi_c() -> dict:
    return {f"{float(r['rho']):.1f}": float(r["phi_c"]) for r in reference_table("table1-critical-amplitudes")}


def _slice_points(kind, items, rho):
    """(xs, phi_c values, errors, the seeds' own standard errors) of one size ratio along a
    slice.  The errors are those of the seed scatter pooled over the slice
    (:func:`analysis.campaign.scaling.pooled_scatter_errors`; ~ N^-1/2 along N, constant along g_r):
    with 3 seeds per point a point's own standard error is itself uncertain by ~50 % and can
    fall to the grid's resolution by chance, which would let one point decide a fit.  Without
    per-packing phi_c (BRANCH = no or yes) the errors are the fits' own."""
    xs, ys, own, packings, widths = [], [], [], [], []
    for value, fits in items:
        phi, err = phi_c_of(fits, rho)
        values, width = _packings(fits, rho)
        if math.isfinite(phi):
            xs.append(float(value))
            ys.append(phi)
            own.append(err)
            packings.append(values)
            widths.append(width)
    if xs and all(packings):
        es = list(pooled_scatter_errors(xs, packings, widths, 0.5 if kind == SIZE else 0.0)[0])
    else:
        es = list(own)
    return xs, ys, es, own


def _fit_or_reason(fitter, xs, ys, es, **kw):
    """The fit, or the reason it could not be made (text)."""
    try:
        return fitter(xs, ys, es, **kw)
    except (ValueError, RuntimeError) as exc:
        return str(exc)


def _resolved(fit, name="omega") -> bool:
    """Whether a free fit determines its exponent (omega, or c of the rate form): its error
    below half its value."""
    return not isinstance(fit, str) and fit.errors[name] < 0.5 * abs(fit.values[name])


def finite_size_section(items, form_kind=SIZE):
    """Markdown lines, {rho: (fit, xs, ys, es)} and {rho: (extrapolated value, error)}.

    Along N, the free fit (omega fitted) is used for the extrapolation where it determines
    omega (:func:`_resolved`); otherwise the fit at omega = 1/(nu d) of the literature, and
    the table says which."""
    target = PAPER_N if form_kind == SIZE else PAPER_GR
    names = ("phi_inf", "a", "omega") if form_kind == SIZE else ("phi_0", "b", "c")
    lines = table(
        [
            "rho",
            "points (pooled error; seeds' own)",
            "fit",
            *names,
            "chi2/dof",
            f"phi_c at {'N' if form_kind == SIZE else 'g_r'} = {target:g}",
            "paper",
        ]
    )
    paper = _paper_phi_c()
    fits, extrapolated, notes, free = {}, {}, [], {}
    for rho in _rhos(items):
        xs, ys, es, own = _slice_points(form_kind, items, rho)
        fit, variants, chosen = _slice_fits(form_kind, xs, ys, es)
        free[rho] = fit
        fits[rho] = (chosen[1], xs, ys, es)
        points = ", ".join(f"{x:g}: {fmt_pm(y, e)} ({o:.2g})" for x, y, e, o in zip(xs, ys, es, own))
        for label, variant in variants:
            cells, at_target = _variant_row(rho, points, label, variant, chosen, len(variants) > 1, names, target)
            lines.append(row(cells + [paper.get(rho, "-")]))
            if at_target is not None:
                extrapolated[rho] = at_target
        notes += _undetermined_notes(form_kind, rho, fit)
    if form_kind == RATE and notes:
        lines += [""] + notes
    if form_kind == SIZE:
        lines += [""] + _omega_lines(free) + notes
        lines += literature_lines(fits)
    return [_finite_size_header(form_kind), ""] + lines, fits, extrapolated


def _variant_row(rho, points, label, variant, chosen, several, names, target) -> tuple[list, tuple | None]:
    """One fit variant's cells of the finite-size table (up to the paper's column) and, for
    the variant the extrapolation uses, its (value, error) at ``target`` (else None)."""
    if isinstance(variant, str):
        return [rho, points, label, *["-"] * len(names), "-", f"no fit: {variant}"], None
    mark = " (used)" if label == chosen[0] and several else ""
    value, err = predict(variant.form, variant, target)
    cells = [
        rho,
        points,
        f"{label}{mark}",
        *_variant_cells(variant, names),
        f"{variant.chi2_dof:.2g}",
        fmt_pm(value, err),
    ]
    return cells, (value, err) if label == chosen[0] else None


def _omega_lines(free: dict) -> list[str]:
    """How far each size ratio's free omega lies from the literature's 1/(nu d), in its errors."""
    return [
        f"rho = {rho}: omega = {fmt_pm(fit.values['omega'], fit.errors['omega'])}"
        f" is {abs(fit.values['omega'] - OMEGA_LITERATURE) / fit.errors['omega']:.1f}"
        f" errors from 1/(nu d) = {OMEGA_LITERATURE:.2f}."
        for rho, fit in sorted(free.items())
        if not isinstance(fit, str) and fit.errors["omega"] > 0
    ]


def _slice_fits(form_kind, xs, ys, es):
    """The free fit of one size ratio's slice, its variants (label, fit or the reason there is
    none) and the variant the extrapolation uses."""
    if form_kind == SIZE:
        fit = _fit_or_reason(fit_finite_size, xs, ys, es)
        variants = [
            ("free", fit),
            (f"omega = {OMEGA_LITERATURE:.2f}", _fit_or_reason(fit_finite_size, xs, ys, es, omega=OMEGA_LITERATURE)),
        ]
        chosen = variants[0] if _resolved(fit) else variants[1]
    else:
        fit = _fit_or_reason(fit_rate, xs, ys, es)
        variants = [("free", fit), ("phi_1 - s ln g_r", _fit_or_reason(fit_rate_log, xs, ys, es))]
        chosen = variants[0] if _resolved(fit, "c") else variants[1]
    return fit, variants, chosen


def _variant_cells(variant, names) -> list[str]:
    """A fit's parameters in the table's columns (the log form's phi_1 and s in those of
    phi_0 and b; a fixed parameter said so)."""
    if "s" in variant.values:
        return [
            f"phi_1 = {fmt_pm(variant.values['phi_1'], variant.errors['phi_1'])}",
            f"s = {fmt_pm(variant.values['s'], variant.errors['s'])}",
            "-",
        ]
    return [
        fmt_pm(variant.values[n], variant.errors[n]) if n in variant.values else f"{variant.fixed[n]:.2f} (fixed)"
        for n in names
    ]


def _undetermined_notes(form_kind, rho, fit) -> list[str]:
    """Where the free fit leaves its exponent undetermined, which form extrapolates."""
    if form_kind == SIZE and not isinstance(fit, str) and not _resolved(fit):
        return [
            f"rho = {rho}: the free fit leaves omega undetermined "
            f"({fmt_pm(fit.values['omega'], fit.errors['omega'])}); the "
            f"extrapolation uses omega = {OMEGA_LITERATURE:.2f}."
        ]
    if form_kind == RATE and not isinstance(fit, str) and not _resolved(fit, "c"):
        return [
            f"rho = {rho}: the free fit leaves c undetermined "
            f"({fmt_pm(fit.values['c'], fit.errors['c'])}); the extrapolation "
            "uses the form to first order in c, phi_1 - s ln g_r."
        ]
    return []


def _finite_size_header(form_kind) -> str:
    """The paragraph above the table: the law, the weights and the fallback form."""
    law = "phi_inf - a N^-omega" if form_kind == SIZE else "phi_0 - b g_r^c"
    header = [
        f"phi_c(packing) per size ratio against {'N' if form_kind == SIZE else 'g_r'}, "
        f"fitted with {law}, weighted by errors from the seed scatter pooled over the "
        "slice (each point's mean phi_c: pooled error, and in brackets the standard error "
        "of its own seeds, which with 3 seeds is itself uncertain by about 50 %; "
        "analysis.campaign.scaling.pooled_scatter_errors).  With as many points as parameters "
        "the errors are those of the data propagated and chi2/dof is undefined"
    ]
    if form_kind == RATE:
        header.append(
            "; where the free fit leaves c undetermined, the form to first order "
            "in c, phi_1 - s ln g_r (phi_1 = phi_0 - b, s = b c), extrapolates"
        )
    if form_kind == SIZE:
        header.append(
            f"; the literature expects omega = 1/(nu d) = {OMEGA_LITERATURE:.2f} "
            "(nu ~ 0.7, O'Hern et al. 2003), and where the free fit leaves omega "
            "undetermined the fit at that omega extrapolates"
        )
    return "".join(header) + "."


def _change(small, large, paper) -> tuple[str, str, float]:
    """(kind, text, reach) of the change of a quantity between two settings against the paper:
    kind is "toward", "away" (more than two combined errors) or "flat"; reach is the largest
    change the two values allow (|change| + 2 combined errors)."""
    (v0, e0), (v1, e1) = small, large
    if not all(map(math.isfinite, (v0, v1, paper))):
        return "none", "no value", math.nan
    err = math.hypot(e0 if math.isfinite(e0) else 0.0, e1 if math.isfinite(e1) else 0.0)
    change = v1 - v0
    reach = abs(change) + FLAG_SIGMAS * err
    if abs(change) <= FLAG_SIGMAS * err:
        return "flat", f"{change:+.3g} (within {FLAG_SIGMAS:g} errors, {err:.2g})", reach
    kind = "toward" if abs(v1 - paper) < abs(v0 - paper) else "away"
    text = f"{change:+.3g} ({abs(change) / err:.1f} errors, " + (
        "toward the paper" if kind == "toward" else "away from the paper"
    )
    if kind == "toward":
        gap = abs(v0 - paper)
        text += f", {100 * abs(change) / gap:.0f} % of the gap" if abs(change) <= gap else ", past it"
    return kind, text + ")", reach


def literature_lines(fits_by_rho) -> list[str]:
    """phi_inf of the finite-size fit against the large-system jamming densities of the
    literature table (inputs/reference/literature.csv: phi_J of fast protocols to phi_J_max of
    the slowest amorphous packings)."""
    rows = reference_table("literature", prefix="")
    out = []
    for rho, (fit, *_rest) in sorted(fits_by_rho.items()):
        found = {r["quantity"]: r for r in rows if r["rho"] and f"{float(r['rho']):.1f}" == rho}
        if isinstance(fit, str) or not {"phi_J", "phi_J_max"} <= set(found):
            continue
        lo, hi = float(found["phi_J"]["value"]), float(found["phi_J_max"]["value"])
        value, err = fit.values["phi_inf"], fit.errors["phi_inf"]
        where = (
            "inside"
            if lo - FLAG_SIGMAS * err <= value <= hi + FLAG_SIGMAS * err
            else "below"
            if value < lo
            else "above"
        )
        out.append(
            f"rho = {rho}: phi_inf = {fmt_pm(value, err)} is {where} the literature's "
            f"large-system range phi_J = {lo:g} (fast protocols) to {hi:g} (slowest "
            f"amorphous packings) within {FLAG_SIGMAS:g} errors "
            f"({found['phi_J']['reference'].split(', Phys.')[0]})."
        )
    return out


def _verdict(base, paper, size, rate, far=()) -> str:
    """Whether size, rate, both or neither explain a disagreement of ``base`` with the paper.

    Every extrapolation to the paper's setting (``far``: [((value, error), how, settings),
    ...], settings "size", "rate" or "size and rate") gives a clause for those settings (see
    :func:`_extrapolation_clause`).  Then the changes over the spans: a change within its
    errors still bounds what that setting can do over the span: when the gap to the paper is
    larger than every such bound (|change| + 2 errors), neither explains it at this span;
    otherwise the span cannot tell."""
    value, err = base
    if not (math.isfinite(value) and math.isfinite(paper)):
        return "cannot tell (no value)"
    gap = abs(value - paper)
    if gap <= FLAG_SIGMAS * (err if math.isfinite(err) else 0.0):
        return f"agrees at the base point (within {FLAG_SIGMAS:g} errors)"
    along = _along_span(gap, size, rate)
    clauses = [
        _extrapolation_clause(value, paper, extrapolation)
        for extrapolation in far or ()
        if all(map(math.isfinite, extrapolation[0]))
    ]
    if not clauses:
        return along
    return "; ".join(clauses) + f"; along the spans alone: {along}"


def _extrapolation_clause(value, paper, extrapolation) -> str:
    """Does the extrapolation ((v, e), how, settings) of ``settings`` explain the gap
    between the base value and the paper?  It does not if v is more than 2 e from the paper;
    it does if v is within 2 e of the paper and moved significantly (more than 2 e) from the
    base value; otherwise it cannot tell (within 2 e of the paper only by its own error)."""
    (v, e), how, settings = extrapolation
    plural = " and " in settings
    left, shift = abs(v - paper), v - value
    if left > FLAG_SIGMAS * e:
        side = "below" if v < paper else "above"
        return (
            f"{settings} do{'' if plural else 'es'} not explain it (extrapolated to {how}: "
            f"{fmt_pm(v, e)}, {left:.3g} = {left / e:.0f} errors {side} the paper)"
        )
    if abs(shift) > FLAG_SIGMAS * e:
        return (
            f"{settings} explain{'' if plural else 's'} it (extrapolated to {how}: "
            f"{fmt_pm(v, e)}, within {FLAG_SIGMAS:g} errors of the paper)"
        )
    return (
        f"{settings}: cannot tell (extrapolated to {how}: {fmt_pm(v, e)}, within {FLAG_SIGMAS:g} errors "
        f"of the paper only because its error is as large as the gap; it moved by "
        f"{shift:+.3g} from the base value)"
    )


def _along_span(gap, size, rate) -> str:
    """The verdict from the changes along the spans alone (see :func:`_verdict`)."""
    named = (("size", size), ("rate", rate))
    toward = [name for name, change in named if change[0] == "toward"]
    away = [name for name, change in named if change[0] == "away"]
    if toward:
        return (
            " and ".join(toward)
            + (" move" if len(toward) > 1 else " moves")
            + " it toward the paper"
            + (f"; {' and '.join(away)} away" if away else "")
        )
    if away:
        return "neither: " + " and ".join(away) + (" move" if len(away) > 1 else " moves") + " it away from the paper"
    flat = [(name, change[2]) for name, change in named if change[0] == "flat"]
    if not flat:
        return "cannot tell (no size or rate slice)"
    names = " and ".join(name for name, _ in flat)
    verb = "change" if len(flat) > 1 else "changes"
    reach = max(bound for _, bound in flat)
    if gap > reach:
        return f"neither at this span: {names} {verb} it by at most {reach:.3g}, the gap to the paper is {gap:.3g}"
    return (
        f"cannot tell at this span ({names} {verb} it by less than {FLAG_SIGMAS:g} errors, at most "
        f"{reach:.3g}, against a gap of {gap:.3g})"
    )


def _exponent(fits, name):
    fit = fits["pooled"].get(name, fits["relaxation"].get(name, {}))
    if isinstance(fit, dict) and "values" in fit:
        return fit["values"]["exponent"], fit["errors"]["exponent"]
    return math.nan, math.nan


def _quantities(fits) -> dict:
    """{quantity: (value, error)} of every Table 1/2 quantity of one FITS.json."""
    out = {}
    for name in ("mu", "psi", "zeta", "eta_plus", "lambda"):
        out[name] = _exponent(fits, name)
    for name in ("kappa", "nu"):
        out[f"{name} (rho = {fits['relaxation'].get('rho')})"] = _exponent(fits, name)
    for rho, entry in fits["per_rho"].items():
        if "critical" in entry:
            for column, value in our_values(entry).items():
                if column != "A_m_over_B_delta":
                    out[f"{column} (rho = {rho})"] = value
    return out


def _paper_values() -> dict:
    out = dict(paper_exponents())
    relaxation = {
        r["quantity"]: float(r["value"]) for r in reference_table("relaxation") if r["quantity"] in ("kappa", "nu")
    }
    for rho in ("1.2", "1.4", "1.6", "1.8", "2.0", "2.2", "2.4"):
        for name, value in relaxation.items():
            out[f"{name} (rho = {float(rho)})"] = value
    for r in reference_table("table1-critical-amplitudes"):
        rho = f"{float(r['rho']):.1f}"
        for column in ("phi_c", "B_delta", "A_p_over_kn", "A_z", "A_plus", "A_m"):
            out[f"{column} (rho = {rho})"] = float(r[column])
    return out


def summary_section(base_fits, size_items, rate_items, extrapolated=None) -> list[str]:
    """Every Table 1/2 quantity at the base point, at the largest N and at the slowest g_r,
    its extrapolation to the paper's N and g_r where a form is fitted (``extrapolated``:
    {quantity: [((value, error), how, settings), ...]}), the paper's value, and whether size, rate or neither
    explains a disagreement."""
    extrapolated = extrapolated or {}
    paper = _paper_values()
    base = _quantities(base_fits)
    large = _quantities(size_items[-1][1]) if len(size_items) > 1 else {}
    slow = _quantities(rate_items[0][1]) if len(rate_items) > 1 else {}
    n_text = f"N = {size_items[-1][0]:g}" if large else "largest N (not swept)"
    g_text = f"g_r = {rate_items[0][0]:g}" if slow else "slowest g_r (not swept)"
    lines = table(
        ["quantity", "base", f"{n_text}: change", f"{g_text}: change", "extrapolated", "paper", "verdict"],
        [
            _summary_cells(name, value, large, slow, paper[name], extrapolated.get(name, []))
            for name, value in base.items()
            if name in paper
        ],
    )
    return (
        [
            "## Summary: does size or rate explain the disagreements with the paper?",
            "",
            "For every quantity of Tables 1 and 2: its value at the base point, its change to "
            "the largest N and to the slowest growth (significant when beyond two combined "
            "errors), its extrapolation to the paper's N = 32768 and g_r = 1e-4 where a form "
            "is fitted (phi_c only: no form is fitted to the other quantities), the paper's "
            "value, and the verdict.  Each extrapolation (size alone, rate alone, both) "
            f"gives a clause: its settings do not explain the gap if it is more than {FLAG_SIGMAS:g} of its "
            f"errors from the paper; they do if it is within {FLAG_SIGMAS:g} errors and moved significantly "
            "from the base value; otherwise it cannot tell.  Then the changes along the spans "
            "alone: which change moves it toward the "
            "paper (and how much of the gap it closes), or neither (a change away from it, or "
            f"changes within their errors whose largest possible size, |change| + {FLAG_SIGMAS:g} errors, is "
            "smaller than the gap), or 'cannot tell' when that bound reaches the paper.",
            "",
        ]
        + lines
        + [
            "",
            "A_p/k_n is not like for like: ours is of order 2 as a contact network "
            "of z ≈ 4 implies, the paper's about 40 times smaller, a normalisation of "
            "its pressure that its text does not state (the reproduction report, "
            '"The paper\'s own numbers"); its row tests only whether size or rate '
            "could close a gap of that size.",
            "",
        ]
    )


def _summary_cells(name, value, large, slow, paper, far) -> list:
    """One quantity's cells of the summary: its base value, its changes to the largest N and
    the slowest g_r, its extrapolations ``far``, the paper's ``paper`` and the verdict."""
    none = ("none", "-", math.nan)
    size = _change(value, large[name], paper) if name in large else none
    rate = _change(value, slow[name], paper) if name in slow else none
    far_text = "; ".join(f"{fmt_pm(*v)} ({how})" for v, how, _settings in far) or "-"
    return [name, fmt_pm(*value), size[1], rate[1], far_text, f"{paper:g}", _verdict(value, paper, size, rate, far)]


def extreme_value_lines(items, rhos) -> list[str]:
    """A_m against ln N: the largest overlap of a packing is the extreme of ~N contacts, so
    for a distribution of overlaps with an exponential tail A_m grows like ln N.  The weighted
    slope of A_m against ln N per size ratio, and whether the growth is seen (> 2 errors)."""
    out = [
        "Expected: A_m grows like ln N (the largest of ~N overlaps with an exponential tail). "
        "Weighted fit A_m = c + s ln N:",
        "",
    ]
    for rho in rhos:
        xs, ys, es = [], [], []
        for value, fits in items:
            entry = fits["per_rho"].get(rho, {})
            if "critical" in entry:
                a, e = our_values(entry)["A_m"]
                if math.isfinite(a) and math.isfinite(e) and e > 0:
                    xs.append(math.log(float(value)))
                    ys.append(a)
                    es.append(e)
        if len(xs) < 3:
            out.append(f"* rho = {rho}: {len(xs)} point(s), no fit")
            continue
        fit = fit_log_size(np.exp(xs), ys, es)
        slope, err = fit.values["s"], fit.errors["s"]
        seen = (
            "growth seen"
            if slope > FLAG_SIGMAS * err
            else ("decrease seen" if slope < -FLAG_SIGMAS * err else "no significant change")
        )
        out.append(f"* rho = {rho}: s = {fmt_pm(slope, err)} per unit ln N: {seen}")
    return out


def _figure(fits_by_rho, form_kind, out, filename):
    """phi_c against N (or g_r) per size ratio with the fitted law, and the paper's phi_c
    (Table 1) as a star at the paper's N (or g_r)."""
    fig, ax = subplots(figsize=(5.5, 4), constrained_layout=True)
    paper = _paper_phi_c()
    target = PAPER_N if form_kind == SIZE else PAPER_GR
    for rho, (fit, xs, ys, es) in sorted(fits_by_rho.items()):
        if not xs:
            continue
        line = ax.errorbar(xs, ys, yerr=es, marker="o", ls="none", capsize=3, label=f"rho = {rho}")
        if rho in paper:
            ax.plot(
                [target],
                [paper[rho]],
                marker="*",
                ms=10,
                ls="none",
                color=line[0].get_color(),
                label=f"paper, rho = {rho}",
            )
        if not isinstance(fit, str):
            grid = np.geomspace(min(xs), target, 100) if form_kind == SIZE else np.geomspace(target, max(xs), 100)
            ax.plot(grid, fit.form(grid, *fit.values.values(), **fit.fixed), color=line[0].get_color(), lw=1)
    ax.set_xscale("log")
    ax.set_xlabel("N" if form_kind == SIZE else "g_r")
    ax.set_ylabel("phi_c (packing)")
    ax.axvline(target, color="0.6", ls=":", lw=1)
    ax.legend(fontsize=7)
    save_png(fig, out / filename)


def sections(points: list[tuple[dict, dict]], names: list[str], out, kn: float) -> list[str]:
    """The Markdown sections for the swept N, g_r and eta_n (figures written to ``out``);
    ``kn``: the campaign's k_n (for e_n)."""
    lines: list[str] = []
    along = slices(points, names)
    base = base_point(points, names)
    done, far = {}, {}  # per swept kind its fits; per quantity its extrapolations
    lines += _extrapolation_md(along, names, base, out, done, far)
    if SIZE in done and RATE in done:
        lines += _paper_point_md(done, base, far)
    if SIZE in names:
        lines += _exponents_against_n_md(along[SIZE])
    if SIZE in names or RATE in names:
        size_items = [(float(v), f) for v, f in along.get(SIZE, [])]
        rate_items = [(float(v), f) for v, f in along.get(RATE, [])]
        base_fits = next(f for p, f in points if all(p[n] == base[n] for n in names))
        lines += summary_section(base_fits, size_items, rate_items, far)
    if DAMPING in names:
        lines += _restitution_md(along[DAMPING], kn)
    return lines


def _extrapolation_md(along, names, base, out, done: dict, far: dict) -> list[str]:
    """phi_c against N and against g_r, fitted and extrapolated to the paper's (figures in
    ``out``); fills ``done`` (per kind: items, fits, extrapolations) and ``far``."""
    lines: list[str] = []
    for kind, title, filename in (
        (SIZE, "Finite size: phi_c against N", "scaling_phi_c_N.png"),
        (RATE, "Growth rate: phi_c against g_r", "scaling_phi_c_gr.png"),
    ):
        if kind not in names:
            continue
        items = [(float(v), f) for v, f in along[kind]]
        md, fits_by_rho, extrapolated = finite_size_section(items, kind)
        done[kind] = (items, fits_by_rho, extrapolated)
        how, settings = (
            (f"N = {PAPER_N}", "size")
            if kind == SIZE
            else (f"g_r = {PAPER_GR:g}" + (f" at N = {base[SIZE]}" if SIZE in base else ""), "rate")
        )
        for rho, value in extrapolated.items():  # one setting alone; both together below
            far.setdefault(f"phi_c (rho = {rho})", []).append((value, how, settings))
        _figure(fits_by_rho, kind, out, filename)
        lines += [f"## {title}", ""] + md + ["", f"![{kind}]({filename})", ""]
    return lines


def _paper_point_md(done: dict, base: dict, far: dict) -> list[str]:
    """phi_c at the paper's N and g_r: the size fit plus the rate fit's correction."""
    lines: list[str] = []
    paper = _paper_phi_c()
    (n_items, _, at_n), (_, g_fits, at_g) = done[SIZE], done[RATE]
    n_base, g_base = float(base[SIZE]), float(base[RATE])
    base_fits = next(f for v, f in n_items if v == n_base)
    lines += [
        "## phi_c at the paper's N = 32768 and g_r = 1e-4",
        "",
        f"The size fit's phi_c at N = {PAPER_N} (at g_r = {g_base:g}) plus the rate "
        f"fit's correction from g_r = {g_base:g} to {PAPER_GR:g} (at N = {n_base:g}), "
        "phi_N(32768) + [phi_g(1e-4) - phi_g(g_base)], the correction's error from "
        "the rate fit's covariance, errors in quadrature.  An assumption: the cross "
        "term of size and rate is not measured.",
        "",
    ]
    lines += table(["rho", "base phi_c", "phi_c at N = 32768", "rate correction", "phi_c (paper's N, g_r)", "paper"])
    for rho in sorted(set(at_n) & set(at_g)):
        g_fit = g_fits[rho][0]
        dg, dg_err = predict_change(g_fit.form, g_fit, g_base, PAPER_GR)
        value = at_n[rho][0] + dg
        total_err = math.hypot(at_n[rho][1], dg_err)
        lines.append(
            row(
                [
                    rho,
                    fmt_pm(*phi_c_of(base_fits, rho)),
                    fmt_pm(*at_n[rho]),
                    fmt_pm(dg, dg_err),
                    fmt_pm(value, total_err),
                    paper.get(rho, "-"),
                ]
            )
        )
        far[f"phi_c (rho = {rho})"].append(((value, total_err), f"N = {PAPER_N}, g_r = {PAPER_GR:g}", "size and rate"))
    lines.append("")
    return lines


def _exponents_against_n_md(items) -> list[str]:
    """The exponents and A_m of every N (A_m an extreme value, growing like log N)."""
    lines: list[str] = []
    rhos = _rhos(items)
    lines += [
        "## Exponents and A_m against N",
        "",
        "zeta against z_c = 4 and against the finite-N isostatic value z = 4 - 2/N' "
        "(Goodrich, Liu & Nagel 2012); A_m is an extreme value (the largest overlap "
        "in the packing), expected to grow slowly (like log N) with the number of "
        "contacts sampled.",
        "",
    ]
    lines += table(
        [
            "N",
            "zeta",
            "zeta (finite N)",
            "mu",
            "psi",
            "eta_+",
            "lambda",
            "kappa",
            "nu",
            *(f"A_m (rho = {r})" for r in rhos),
        ]
    )
    for value, fits in items:
        cells = [
            fmt_pm(*_exponent(fits, k))
            for k in ("zeta", "zeta_finite_N", "mu", "psi", "eta_plus", "lambda", "kappa", "nu")
        ]
        for rho in rhos:
            entry = fits["per_rho"].get(rho, {})
            cells.append(fmt_pm(*our_values(entry)["A_m"]) if "critical" in entry else "-")
        lines.append(row([value, *cells]))
    lines += [""] + extreme_value_lines(items, rhos) + [""]
    return lines


def _restitution_md(items, kn: float) -> list[str]:
    """phi_c and the relaxation exponents against e_n (Eq. 3) of the swept eta_n."""
    lines: list[str] = []
    lines += [
        "## Restitution: phi_c and the relaxation against e_n",
        "",
        f"e_n from Eq. (3) with k_n = {kn:g} and the disc masses (m_L = 1).",
        "",
    ]
    lines += table(
        ["eta_n", "e_n (SS)", "e_n (LL)", "rho", "phi_c", "kappa", "nu", "alpha"],
        [_restitution_cells(value, fits, rho, kn) for value, fits in items for rho in sorted(fits["per_rho"])],
    )
    lines.append("")
    return lines


def _restitution_cells(value, fits: dict, rho: str, kn: float) -> list:
    """One (eta_n, size ratio)'s cells: e_n of small and of large pairs (nan when
    overdamped), phi_c, kappa, nu and alpha."""
    rel = fits["relaxation"]
    m_s, m_l = disc_mass(1 / float(rho)), disc_mass(1.0)
    try:
        e_ss = restitution(kn, float(value), m_s, m_s)
        e_ll = restitution(kn, float(value), m_l, m_l)
    except ValueError:  # overdamped
        e_ss = e_ll = math.nan
    return [
        value,
        f"{e_ss:.3f}",
        f"{e_ll:.3f}",
        rho,
        fmt_pm(*phi_c_of(fits, rho)),
        fmt_pm(*_exponent(fits, "kappa")),
        fmt_pm(*_exponent(fits, "nu")),
        fmt_pm(rel.get("alpha_mean", math.nan), rel.get("alpha_std", math.nan)),
    ]
