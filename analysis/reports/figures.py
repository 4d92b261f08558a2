"""Figures 1-4 of the paper from FITS.json, one function (and one command) per figure.

python -m analysis.reports.figures FITS.json OUT_DIR [fig1 fig2 fig3 fig4]
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

from matplotlib.cm import ScalarMappable
from matplotlib.colors import Normalize
import numpy as np

from analysis.core.plotting import colormap, save_png, subplots
from analysis.campaign.critical import TAIL_CHI
from analysis.run.verdict import CUT_STOPS
from analysis.campaign.reproduction import reference_table
from analysis.core.record import PAPER_FIGURES

MARKERS = {"1.2": "o", "1.4": "s", "1.6": "^", "1.8": "v", "2.0": "D", "2.2": "<", "2.4": ">"}


def fig1(fits, out):
    """phi_c against R (Eq. 4): ours, and the paper's Table 1."""
    fig, ax = subplots(figsize=(5.5, 4), constrained_layout=True)
    rows = [e for e in fits["per_rho"].values() if "critical" in e]
    ax.errorbar(
        [e["R"] for e in rows],
        [e["critical"]["fit"]["values"]["phi_c"] for e in rows],
        yerr=[e["critical"]["fit"]["errors"]["phi_c"] for e in rows],
        fmt="o",
        label="this work (R from Eq. 4)",
    )
    paper = reference_table("table1-critical-amplitudes")
    ax.plot(
        [float(r["R"]) for r in paper],
        [float(r["phi_c"]) for r in paper],
        "s",
        mfc="none",
        label="paper, Table 1 (its R column)",
    )
    ax.set_xlabel("R")
    ax.set_ylabel("phi_c")
    ax.legend(fontsize=8)
    ax.set_title("Fig. 1: critical area fraction")
    save_png(fig, out / PAPER_FIGURES["fig1"])


def fig2(fits, out):
    """(a) p*, (b) Delta z*, (c) g_+*, (d) delta_m* against <delta>, scaled by our amplitudes."""
    panels = [
        ("p_over_kn", "p_over_kn", "p* = p/A_p", "psi"),
        ("delta_z", None, "Delta z* = (z - 4)/A_z", "zeta"),
        ("g_plus", "g_plus", "g_+* = g_+/A_+", "eta_plus"),
        ("max_overlap", "max_overlap", "delta_m* = delta_m/A_m", "lambda"),
    ]
    fig, axes = subplots(2, 2, figsize=(9, 7.5), constrained_layout=True)
    for ax, (fit_key, point_key, label, pooled_key) in zip(axes.flat, panels):
        xs_all = []
        for key, entry in sorted(fits["per_rho"].items()):
            fit = entry.get("amplitudes", {}).get(fit_key, {})
            if "values" not in fit:
                continue
            pts = [p for p in entry["points"] if p["jammed"]]
            x = np.array([p["mean_overlap"] for p in pts])
            y = np.array([p[point_key] if point_key else p["z"] - 4.0 for p in pts])
            ok = (x > 0) & (y > 0)
            ax.loglog(x[ok], y[ok] / fit["values"]["A"], MARKERS.get(key, "o"), mfc="none", label=f"rho = {key}")
            xs_all += list(x[ok])
        pooled = fits["pooled"].get(pooled_key, {})
        if xs_all and "values" in pooled:
            xx = np.logspace(np.log10(min(xs_all)), np.log10(max(xs_all)), 50)
            e = pooled["values"]["exponent"] * (-1 if pooled_key == "eta_plus" else 1)
            ax.loglog(xx, xx**e, "k:", label=f"exponent {e:+.3f} (pooled)")
        ax.set_xlabel("<delta>")
        ax.set_ylabel(label)
        ax.legend(fontsize=6)
    fig.suptitle("Fig. 2: critical scaling against the mean overlap")
    save_png(fig, out / PAPER_FIGURES["fig2"])


def fig3(fits, out):
    """(a) chi(t) with the stretched-exponential fits; (b) chi/C_L with the long-time tail."""
    runs = [r for r in fits["relaxation"].get("runs", []) if r["dphi"] > 0]
    fig, (a, b) = subplots(1, 2, figsize=(11.5, 4.2), constrained_layout=True)
    cmap = colormap("viridis")
    # colour by log10(delta phi), so that many runs (seeds x phi) stay readable
    logs = np.log10([r["dphi"] for r in runs]) if runs else np.zeros(1)
    norm = Normalize(vmin=logs.min(), vmax=max(logs.max(), logs.min() + 1e-9))
    for r in sorted(runs, key=lambda r: r["dphi"]):
        t, chi = np.array(r["time"]), np.array(r["chi"])
        ok = (t > 0) & np.isfinite(chi) & (chi > 0)
        color = cmap(norm(np.log10(r["dphi"])))
        marker = "x" if r.get("stop_reason") in CUT_STOPS else "o"
        a.semilogx(t[ok], chi[ok], marker, ms=3, color=color)
        if "values" in r["stretched"]:
            tau, beta = r["stretched"]["values"]["tau"], r["stretched"]["values"]["beta"]
            a.semilogx(t[ok], np.exp(-((t[ok] / tau) ** beta)), ":", color=color)
        if "values" in r["tail"]:
            c_l, alpha = r["tail"]["values"]["C_L"], r["tail"]["values"]["alpha"]
            b.loglog(t[ok], chi[ok] / c_l, "o", ms=3, color=color)
            tail = ok & (chi < TAIL_CHI)  # the fitted window only
            b.loglog(t[tail], t[tail] ** -alpha, "-", lw=0.8, color=color)
    a.set_xlabel("t [t_u]")
    a.set_ylabel("chi(t)")
    a.set_ylim(-0.05, 1.3)
    a.set_title(f"(a) rho = {fits['relaxation'].get('rho')}: Eq. (11) fits dotted; x: cut at TMAX", fontsize=9)
    fig.colorbar(ScalarMappable(norm=norm, cmap=cmap), ax=b, label="log10(delta phi)")
    b.set_xlabel("t [t_u]")
    b.set_ylabel("chi(t) / C_L")
    b.set_title(f"(b) long-time tail, Eq. (12) fits (lines) where chi < {TAIL_CHI:g}")
    save_png(fig, out / PAPER_FIGURES["fig3"])


def fig4(fits, out):
    """tau and beta against <delta>, with the power laws tau ~ <delta>^-kappa, beta ~ <delta>^-nu."""
    rel = fits["relaxation"]
    runs = [r for r in rel.get("runs", []) if "values" in r["stretched"] and r["dphi"] > 0]
    fig, axes = subplots(1, 2, figsize=(10, 4), constrained_layout=True)
    for ax, par, expo in ((axes[0], "tau", "kappa"), (axes[1], "beta", "nu")):
        x = np.array([r["mean_overlap"] for r in runs])
        y = np.array([r["stretched"]["values"][par] for r in runs])
        ax.loglog(x, y, "o")
        fit = rel.get(expo, {})
        if "values" in fit and len(x):
            xx = np.logspace(np.log10(x.min()), np.log10(x.max()), 20)
            ax.loglog(
                xx,
                fit["values"]["A"] * xx ** -fit["values"]["exponent"],
                "k-",
                label=f"{expo} = {fit['values']['exponent']:.3f}",
            )
            ax.legend(fontsize=8)
        if par == "beta":
            ax.axhline(1.0, color="0.5", ls="--", lw=0.8)
        ax.set_xlabel("<delta>")
        ax.set_ylabel(par)
    fig.suptitle("Fig. 4: relaxation time and stretching exponent")
    save_png(fig, out / PAPER_FIGURES["fig4"])


#: One function per figure of analysis.core.record.PAPER_FIGURES.
FIGURES = {"fig1": fig1, "fig2": fig2, "fig3": fig3, "fig4": fig4}
assert set(FIGURES) == set(PAPER_FIGURES)


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    fits = json.loads(Path(argv[0]).read_text())
    out = Path(argv[1])
    out.mkdir(parents=True, exist_ok=True)
    for name in argv[2:] or list(FIGURES):
        FIGURES[name](fits, out)
        print(out / name)
    return 0


if __name__ == "__main__":
    sys.exit(main())
