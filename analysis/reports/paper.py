"""The reproduction report: Tables 1, 2, Figures 1-4 and the comparison with the paper.

    python -m analysis.reports.paper FITS.json TABLES_DIR OUT.md --settings CONFIG.txt \
        [--disagreements DISAGREEMENTS.md]

Made from FITS.json (itself made from the runs' results) and the paper's published numbers
in inputs/reference/; no number is typed in here.  Flags mark deviations beyond
analysis.campaign.compare.FLAG_SIGMAS of our standard errors.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

from analysis.core.files import write_atomic
from analysis.core.markdown import table
from analysis.core.record import PAPER_FIGURES

from analysis.campaign.compare import FLAG_SIGMAS
from analysis.campaign.critical import FINITE_SIZE_DPHI_N2, RESOLUTION_WIDTHS, size_dispersity
from analysis.core.physics import disc_mass, isostatic_z, restitution
from analysis.run.verdict import KU_DECIDE, U_JAMMED, U_PLATEAU_RTOL
from analysis.campaign.reproduction import KAPPA_DPHI_MAX, reference_table


def _paper_consistency() -> list[str]:
    """Checks of the paper's own numbers against its own equations."""
    lines = []
    t1 = reference_table("table1-critical-amplitudes")
    worst = max(abs(float(r["R"]) - size_dispersity(float(r["rho"]))) for r in t1)
    lines.append(
        "* **R (Eq. 4)**: for a 50:50 mixture Eq. (4) gives R = (rho - 1)/(rho + 1), e.g. "
        f"{size_dispersity(1.4):.3f} for rho = 1.4, but Table 1 lists "
        f"{[r['R'] for r in t1 if r['rho'] == '1.4'][0]}; the largest difference over the seven "
        f"rows is {worst:.3f}.  Table 1's R column is not Eq. (4) as printed; this report uses "
        "Eq. (4) for our R and plots the paper's points at the paper's R."
    )
    ratio = [float(r["A_m"]) / float(r["B_delta"]) for r in t1]
    printed = [float(r["A_m_over_B_delta"]) for r in t1]
    worst_ratio = max(abs(a - b) / b for a, b in zip(ratio, printed))
    lines.append(
        f"* **A_m/B_delta**: recomputed from the A_m and B_delta columns, it differs from "
        f"the printed ratio by at most {100 * worst_ratio:.2g} %."
    )
    e_values = []
    for r in t1:
        rho = float(r["rho"])
        for si, sj in [(1.0, 1.0), (1.0, 1 / rho), (1 / rho, 1 / rho)]:
            e_values.append(restitution(4e5, 1.0, disc_mass(si), disc_mass(sj)))
    lines.append(
        f"* **e_n**: Eq. (3) with k_n = 4e5, eta_n = 1, m_L = 1 and disc masses gives "
        f"e_n from {min(e_values):.4f} to {max(e_values):.4f} over all pair types and "
        "size ratios; the paper quotes 0.99 ± 0.003."
    )
    lines.append(
        "* **A_p/k_n**: a jammed packing with z ≈ 4 contacts per disk at number density "
        "n has p ≈ (n z / 2) <r_ij> k_n <delta>, i.e. p/(k_n <delta>) of order 2 for "
        "these mixtures (our A_p/k_n in Table 1), while Table 1's A_p/k_n ≈ 0.06 is "
        "about 40 times smaller: the paper's pressure must carry a normalisation that "
        "its text does not state (the comparison of A_p is therefore not like for like)."
    )
    return lines


#: 3D literature: 50:50 bidisperse frictionless spheres of size ratio 1.4 with harmonic
#: repulsion (O'Hern, Silbert, Liu & Nagel, PRE 68, 011306, 2003): phi_c approaches random
#: close packing, about 0.64, as N grows; Delta z ~ Delta phi^(1/2) and, for harmonic
#: contacts, <delta> ~ Delta phi and p ~ Delta phi, in 3D as in 2D.
LITERATURE_3D = {"phi_c": 0.64, "mu": 1.0, "psi": 1.0, "zeta": 0.5}


def three_d_section(per_rho: dict, fits: dict) -> list[str]:
    """Spheres: phi_c and the exponents against the 3D literature (LITERATURE_3D); the paper's
    Tables 1-2 below are 2D, and the flags against them are no test of a 3D packing."""
    pooled = fits.get("pooled", {})
    lines = [
        "## 3D: against the literature",
        "",
        "These are spheres (DIM = 3): the paper's Tables 1 and 2 below are for disks, and "
        "their flags only show how far the 3D values lie from the 2D ones.  The 3D "
        "references: O'Hern, Silbert, Liu & Nagel, PRE 68, 011306 (2003), 50:50 "
        "frictionless spheres of size ratio 1.4, harmonic contacts: phi_c -> about 0.64 "
        "(random close packing) as N grows, z_c = 6, Delta z ~ Delta phi^(1/2), and "
        "<delta> ~ p ~ Delta phi (so mu = 1, psi = 1 and zeta = 1/2 against <delta>).",
        "",
    ]
    rows = []
    for key, e in sorted(per_rho.items()):
        if "critical" in e:
            c = e["critical"]["fit"]
            rows.append(
                [
                    f"phi_c (rho = {key})",
                    f"{c['values']['phi_c']:.4f} ± {c['errors']['phi_c']:.4f}",
                    f"~{LITERATURE_3D['phi_c']}",
                ]
            )
    for name in ("mu", "psi", "zeta"):
        f = pooled.get(name, {})
        if "values" in f:
            rows.append([name, f"{f['values']['exponent']:.3f} ± {f['errors']['exponent']:.3f}", LITERATURE_3D[name]])
    return lines + table(["quantity", "ours", "literature (3D)"], rows) + [""]


def build(fits: dict, tables_dir: Path, settings: str, disagreements: str = "") -> str:
    """The report's markdown; *disagreements*, the table of analysis.reports.disagreements (made from
    the same tables), becomes its own section after Table 2."""
    t1 = (tables_dir / "table1.md").read_text()
    t2 = (tables_dir / "table2.md").read_text()
    per_rho = fits["per_rho"]
    # the runs' dimension (analysis.campaign.critical: z_c = 2d); 2 for fits made before it was recorded
    dim = int(next((e["critical"].get("dim", 2) for e in per_rho.values() if "critical" in e), 2))
    z_c = int(isostatic_z(dim))
    lines = _methods_lines(per_rho, z_c)
    if fits.get("failed"):
        lines += [f"**Failed runs ({len(fits['failed'])})**, not in any fit:", ""]
        lines += table(
            ["rho", "phi", "seed", "reason"], [[f["rho"], f["phi"], f["seed"], f["reason"]] for f in fits["failed"]]
        ) + [""]
    if dim == 3:
        lines += three_d_section(per_rho, fits)
    lines += ["## Table 1: critical area fraction and amplitudes", "", t1]
    lines += _cross_check_lines(per_rho, z_c)
    lines += _exponents_per_rho_lines(per_rho)
    lines += ["## Table 2: exponents pooled over size ratios, and the relaxation", "", t2]
    lines += _isostatic_lines(fits, z_c, dim)
    lines += _fixed_bin_lines(fits)
    if disagreements:
        lines += [disagreements.strip(), ""]
    lines += ["## Figures", ""]
    for key, name in PAPER_FIGURES.items():
        lines += [f"![Fig. {key.removeprefix('fig')}]({name})", ""]
    if dim == 2:  # disk literature and the paper's 2D table: a 3D report has its own section
        lines += _literature_2d(per_rho, fits)
    lines += _provenance_lines(fits, settings)
    return "\n".join(lines)


def _methods_lines(per_rho: dict, z_c: int) -> list[str]:
    """The title, the campaign in one line and the methods."""
    n_runs = sum(e["n_runs"] for e in per_rho.values())
    lines = [
        "# Reproduction of Saitoh, Magnanimo & Luding (2012): Tables 1, 2 and Figures 1-4",
        "",
        f"{n_runs} runs over {len(per_rho)} size ratio(s); seeds "
        f"{sorted({s for e in per_rho.values() for s in e['seeds']})}; "
        f"N = {sorted({n for e in per_rho.values() for n in e['N']})}.",
        "",
        "## Methods",
        "",
        "* phi_c per rho as the paper defines it (where <delta> starts to grow from zero and "
        f"z jumps to z_c = {z_c}): per seed the middle of the bracket (densest unjammed, loosest "
        "jammed phi), averaged over seeds, with an error from the seed scatter and the bracket "
        "widths; then B_delta and mu from <delta> = B_delta (phi - phi_c)^mu (Eq. 5) at that "
        "phi_c (standard errors of the least-squares fit, scaled by the residual scatter, "
        "without the error of phi_c).  Cross-checks per rho: the same law with phi_c free, "
        f"and where the seed-averaged z(phi) reaches z_c = {z_c}.  A run counts as jammed if its "
        "final packing has a contact network and relaxed to K/U < 1e-6 or, cut at TMAX, its "
        f"U changed by less than {U_PLATEAU_RTOL:g} over the last decade of time with its "
        "network held (analysis.run.relaxation); cut at TMAX without that evidence it is "
        "decided by the quench of its final state (FIRE at eta_n = 0: jammed if U/N "
        f"stays above {U_JAMMED:g} k_n sigma_L^2), where K/U < {KU_DECIDE:g} at the cut "
        "(the range where the quench agrees with the relaxation, results/decider/), and "
        "undecided and not counted as jammed otherwise; a relaxation stopped as a fluid "
        "(K/U > KU_FLUID at t >= T_FLUID and still growing) or with no contact left (U = 0) "
        "is unjammed.",
        *(
            [
                "* Scans (BRANCH = scan): each packing history (size ratio, seed) grew once, "
                "writing a restart at every phi of a fine grid; a bisection over these restarts "
                "found the neighbouring pair (unjammed, jammed), bisected on below the grid "
                "(each trial regrown from the restart below) where the scan was certified "
                "(PHI_TOL); the bracket's midpoint is the jamming "
                "point phi_c of that packing, and delta phi = phi - phi_c(packing) in every fit "
                "(finite packings each jam at their own phi_c; a common phi_c would mix the "
                "seed-to-seed scatter into delta phi).  phi_c of a size ratio is the seed mean.  "
                f"Points within {RESOLUTION_WIDTHS} bracket widths of phi_c or with delta phi "
                f"N^2 < {FINITE_SIZE_DPHI_N2:g} are left out of the power laws; the error of mu "
                "includes phi_c drawn inside each packing's bracket."
            ]
            if any(e.get("critical", {}).get("delta_phi_reference") == "per packing" for e in per_rho.values())
            else []
        ),
        "* Amplitudes and exponents per rho: power-law fits against <delta> (Eqs. 6-9); "
        "Table 2 pools the exponents: one exponent for all rho, one amplitude per rho.",
        f"* Relaxation: chi(t) of each jammed run fitted by Eq. (11) where 1e-3 < chi < 0.99, "
        f"and by Eq. (12) where chi < 1e-2; kappa and nu from tau and beta against <delta> "
        f"for 0 < dphi < {KAPPA_DPHI_MAX:g} as in the paper (see the table for the window "
        "actually used).",
        f"* Flags (**!**): |ours - paper| > {FLAG_SIGMAS:g} of our standard errors.",
        "",
    ]
    return lines


def _cross_check_lines(per_rho: dict, z_c: int) -> list[str]:
    """phi_c used, with phi_c free and where z = z_c, and the brackets per seed."""
    rows = []
    for key, e in sorted(per_rho.items()):
        if "critical" not in e:
            continue
        c = e["critical"]
        free = c["free_fit"]
        rows.append(
            [
                key,
                f"{c['fit']['values']['phi_c']:.5f} ± {c['fit']['errors']['phi_c']:.5f}",
                f"{free['values']['phi_c']:.5f} ± {free['errors']['phi_c']:.5f}",
                f"{c['phi_c_z4']:.5f}",
                "; ".join(f"seed {s}: {b}" for s, b in c["brackets"].items()),
                c["fit"].get("method", ""),
            ]
        )
    head = [
        "rho",
        "phi_c (used)",
        "phi_c free fit",
        f"phi_c where z = {z_c}",
        "brackets per seed (unjammed, jammed)",
        "method",
    ]
    return ["Cross-checks of phi_c:", ""] + table(head, rows) + [""]


def _exponents_per_rho_lines(per_rho: dict) -> list[str]:
    """The exponents of Table 2 per size ratio, with the runs not relaxed."""
    rows = []
    for key, e in sorted(per_rho.items()):
        if "critical" not in e:
            continue
        a = e["amplitudes"]

        def ex(name, sign=1):
            f = a.get(name, {})
            return f"{sign * f['values']['exponent']:.3f} ± {f['errors']['exponent']:.3f}" if "values" in f else "-"

        mu = e["critical"]["fit"]
        own = e["critical"].get("configuration_fit")
        own_text = (
            f"{own['values']['exponent']:.3f} ± {own['errors']['exponent']:.3f} ({own['n_points']} points)"
            if own
            else "-"
        )
        rows.append(
            [
                key,
                f"{mu['values']['mu']:.3f} ± {mu['errors']['mu']:.3f}",
                own_text,
                ex("p_over_kn"),
                ex("delta_z"),
                ex("g_plus", -1),
                ex("max_overlap"),
                e["not_relaxed"] or "-",
            ]
        )
    note = (
        "mu against each configuration's phi_J: <delta> = B (phi - phi_J)^mu with phi_J the "
        "jamming point of the configuration each run ended in, found by quasi-static "
        "decompression of its final state (workflow.decide, O'Hern et al. 2003), where the "
        "scan measured it; mu uses each packing's phi_c, as the paper's phi_c is one per "
        "size ratio."
    )
    head = [
        "rho",
        "mu",
        "mu against each configuration's phi_J",
        "psi",
        "zeta",
        "eta_+",
        "lambda",
        "not relaxed (phi, seed)",
    ]
    return ["Exponents per size ratio:", ""] + table(head, rows) + ["", note, ""]


def _isostatic_lines(fits: dict, z_c: int, dim: int) -> list[str]:
    """Delta z against z_c and against the finite packing's isostatic z (a cross-check)."""
    per_rho = fits["per_rho"]
    lines: list[str] = []
    finite = fits["pooled"].get("zeta_finite_N", {})
    jammed = [
        p
        for e in per_rho.values()
        for p in e.get("points", [])
        if p["jammed"] and p.get("dphi", 0) > 0 and p.get("n_backbone")
    ]
    if "values" in finite and jammed:
        n_med = float(np.median([p["n_backbone"] for p in jammed]))
        positive = [p["z"] - z_c for p in jammed if p["z"] > z_c]
        at_or_below = len(jammed) - len(positive)
        finite_text = f"{z_c} - {2 * (dim - 1)}/N'"
        lines += [
            f"Delta z is taken against z_c = {z_c} as in the paper.  A packing of N' "
            f"non-rattlers in a periodic box is isostatic already at z = {finite_text} "
            f"(d(N'-1) + 1 contacts; Goodrich, Liu & Nagel, PRL 109, 095704, 2012): "
            f"{2 * (dim - 1)}/N' = {2 * (dim - 1) / n_med:.4f} at the median N' = "
            f"{n_med:.0f} of these packings, "
            f"against a smallest positive Delta z of {min(positive, default=math.nan):.4f}; "
            f"{at_or_below} of {len(jammed)} jammed packings have z <= {z_c} and drop out "
            f"of the fit against z_c = {z_c}.  Against z = {finite_text} the "
            f"pooled zeta is {finite['values']['exponent']:.3f} ± "
            f"{finite['errors']['exponent']:.3f} (finite-size cross-check).",
            "",
        ]
    return lines


def _fixed_bin_lines(fits: dict) -> list[str]:
    """eta_+ with the fixed g(xi) bin (a cross-check of the resolved bin)."""
    lines: list[str] = []
    fixed = fits["pooled"].get("eta_plus_fixed_bin", {})
    if "values" in fixed:
        lines += [
            f"g_+ is the first peak of g(xi) measured with a bin that resolves the contact "
            f"peak (a tenth of the mean scaled overlap).  With the fixed bin GBIN instead, "
            f"the pooled eta_+ is {fixed['values']['exponent']:.3f} ± "
            f"{fixed['errors']['exponent']:.3f}: a bin wider than the overlaps caps g_+ "
            "near phi_c (the peak then sits in one bin), which flattens g_+(<delta>).",
            "",
        ]
    return lines


def _provenance_lines(fits: dict, settings: str) -> list[str]:
    """The campaign's settings and the code and packages the runs were analysed with."""
    lines: list[str] = []
    lines += ["## Settings", "", "```", settings.strip(), "```", ""]
    prov = fits["provenance"]
    commits = ", ".join(f"`{c}`" for c in fits.get("result_commits", [])) or "unknown"
    lines += [
        f"Runs analysed at git commit(s) {commits}; made with Python {prov['python']}, "
        + ", ".join(f"{k} {v}" for k, v in sorted(prov["packages"].items()) if v)
        + ".",
        "",
    ]
    return lines


def _literature_2d(per_rho: dict, fits: dict) -> list[str]:
    """The independent 2D (disk) values of the literature beside ours, and the paper's own
    numbers."""
    rows = []
    for row in reference_table("literature", prefix=""):
        ours = "-"
        key = f"{float(row['rho']):.1f}" if row["rho"] else None
        if row["quantity"].startswith("phi_J") and key in per_rho and "critical" in per_rho[key]:
            fit = per_rho[key]["critical"]["fit"]
            ours = f"{fit['values']['phi_c']:.4f} ± {fit['errors']['phi_c']:.4f} (phi_c)"
        elif row["quantity"] == "zeta" and "values" in fits["pooled"].get("zeta", {}):
            z = fits["pooled"]["zeta"]
            ours = f"{z['values']['exponent']:.3f} ± {z['errors']['exponent']:.3f}"
        rows.append([row["quantity"], row["rho"] or "all", row["value"], ours, row["reference"], row["note"]])
    lines = ["## Independent values from the literature", ""]
    lines += table(["quantity", "rho", "literature", "ours", "reference", "note"], rows)
    return lines + ["", "## The paper's own numbers", ""] + _paper_consistency() + [""]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("fits")
    parser.add_argument("tables_dir")
    parser.add_argument("out")
    parser.add_argument("--settings", default=None)
    parser.add_argument(
        "--disagreements", default=None, help="the table of analysis.reports.disagreements, included as a section"
    )
    args = parser.parse_args(argv)
    fits = json.loads(Path(args.fits).read_text())
    settings = Path(args.settings).read_text() if args.settings else ""
    disagreements = Path(args.disagreements).read_text() if args.disagreements else ""
    text = build(fits, Path(args.tables_dir), settings, disagreements)
    write_atomic(args.out, text)
    print(args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
