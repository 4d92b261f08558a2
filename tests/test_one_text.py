"""One text: the numbers the prose quotes (README.md, docs/findings.md,
results/protocol/README.md) against the committed records they come from, so that a report
re-made without its prose fails here instead of contradicting it.

Each test reads a record (a findings.json of the protocol study, a table of the
reproduction, a table of runs relaxed longer) and recomputes what a sentence or a table of
the prose says: a number changed on one side only is caught."""

from __future__ import annotations

import csv
import json
import math
import re
from pathlib import Path

import numpy as np
import pytest

from analysis.reports import disagreements as dis
from analysis.campaign.compare import FLAG_SIGMAS, fmt_pm

ROOT = Path(__file__).resolve().parents[1]
FINDINGS = ROOT / "docs" / "findings.md"
README = ROOT / "README.md"
PROTOCOL = ROOT / "results" / "protocol"
WORDS = {"none": 0, "one": 1, "two": 2, "three": 3, "four": 4, "five": 5, "six": 6, "seven": 7}


def _mixtures_by_n() -> dict[int, dict[float, dict]]:
    """The protocol study's mixtures at the paper's R, per N (the campaigns of one N joined
    as the disagreements join them)."""
    studies = [json.loads(p.read_text()) for p in sorted(PROTOCOL.rglob("findings.json"))]
    joined = dis._mixtures_by_size([f for f in studies if f.get("mixtures")])
    return {max(f["N"]): {m["rho"]: m for m in f["mixtures"]} for f in joined}


def _markdown_rows(text: str, header_start: str) -> list[list[str]]:
    lines = text.splitlines()
    at = next(i for i, line in enumerate(lines) if line.strip().startswith(header_start))
    rows = []
    for line in lines[at + 2 :]:
        if not line.strip().startswith("|"):
            break
        rows.append([c.strip() for c in line.strip().strip("|").split("|")])
    return rows


def _agree(cell) -> bool:
    value, err, paper = cell
    return abs(value - paper) <= FLAG_SIGMAS * err


def test_the_findings_table_of_the_mixtures_is_their_record():
    mixtures = _mixtures_by_n()[1024]
    rows = _markdown_rows(FINDINGS.read_text(), "| R | size ratio | phi_c, N = 1024")
    assert len(rows) == len(mixtures) == 7
    for R, ratio, phi, paper, sigmas, _seeds in rows:
        m = mixtures[float(ratio)]
        value, err, paper_value = m["columns"]["phi_c"]
        assert phi == fmt_pm(value, err), ratio
        assert float(paper) == pytest.approx(paper_value, abs=5e-7), ratio
        assert float(sigmas) == pytest.approx(round((value - paper_value) / err, 1), abs=1e-9), ratio
        assert float(R) == pytest.approx(m["paper_R"], abs=5e-4)


def test_the_counts_of_mixtures_that_agree_are_their_records():
    mixtures = _mixtures_by_n()
    agree = {n: sum(_agree(m["columns"]["phi_c"]) for m in rows.values()) for n, rows in mixtures.items()}
    text = FINDINGS.read_text()
    said = re.search(r"(\w+) of the seven rows lie within 2 errors", text)
    assert said and WORDS[said.group(1).lower()] == agree[1024]
    for path in (FINDINGS, README):
        quoted = re.findall(r"At N = 256,? (?:only )?(\d+) of the 7 rows agree", path.read_text())
        assert quoted, path.name
        assert all(int(q) == agree[256] for q in quoted), path.name
    chi2 = sum(((v - p) / e) ** 2 for v, e, p in (m["columns"]["phi_c"] for m in mixtures[1024].values()))
    said = re.search(r"chi\^2 is\s+(\d+) for 7 rows", text)
    assert said and int(said.group(1)) == round(chi2)


def test_the_rise_of_phi_c_from_256_to_1024_is_the_records():
    """The mixtures' mean change of phi_c from N = 256 to 1024 and the literal protocol's at
    Table 1's size ratios (the protocol study at N = 256, the reproduction at N = 1024)."""
    mixtures = _mixtures_by_n()
    small, large = mixtures[256], mixtures[1024]
    rise = [large[r]["columns"]["phi_c"][0] - small[r]["columns"]["phi_c"][0] for r in small]
    err = [math.hypot(large[r]["columns"]["phi_c"][1], small[r]["columns"]["phi_c"][1]) for r in small]
    text = " ".join(FINDINGS.read_text().split())
    said = re.search(r"the mixtures' phi_c rises by ([+-][\d.]+) ± ([\d.]+) on average", text)
    mean_err = math.sqrt(sum(e * e for e in err)) / len(err)
    assert said and said.group(1, 2) == (f"{np.mean(rise):+.4f}", f"{mean_err:.4f}")
    literal = {
        r["rho"]: (r["literal"], r["literal_err"])
        for r in json.loads((PROTOCOL / "findings.json").read_text())["size_ratios"]
    }
    quick = {
        float(r["rho"]): (float(r["ours"]), float(r["error"]))
        for r in csv.DictReader(open(ROOT / "results" / "quick" / "table1.csv"))
        if r["quantity"] == "phi_c"
    }
    rhos = sorted(literal)
    said = re.search(r"the literal protocol's at rho = ([\d., ]+) by ([+-][\d.]+) ± ([\d.]+)", text)
    assert said and [float(x) for x in said.group(1).split(",")] == rhos
    changes = [quick[r][0] - literal[r][0] for r in rhos]
    errors = [math.hypot(quick[r][1], literal[r][1]) for r in rhos]
    mean_err = math.sqrt(sum(e * e for e in errors)) / len(errors)
    assert said.group(2, 3) == (f"{np.mean(changes):+.4f}", f"{mean_err:.4f}")


def _jammed_of_extended(path: Path) -> tuple[int, int]:
    """(jammed, runs) of a table of undecided runs relaxed ten times longer."""
    lines = [line for line in path.read_text().splitlines() if line.startswith("|")]
    head = [c.strip() for c in lines[0].strip("|").split("|")]
    col = head.index("verdict")
    verdicts = [[c.strip() for c in line.strip("|").split("|")][col] for line in lines[2:]]
    return sum(v == "jammed" for v in verdicts), len(verdicts)


def test_the_protocol_readme_counts_the_runs_relaxed_longer_as_their_tables_do():
    text = " ".join((PROTOCOL / "README.md").read_text().split())
    for n, path in ((256, PROTOCOL / "undecided-extended.md"), (1024, PROTOCOL / "n1024" / "undecided-extended.md")):
        jammed, runs = _jammed_of_extended(path)
        said = re.search(rf"[Aa]t N = {n} (\w+) of the (\w+) jammed", text)
        assert said, n
        assert (WORDS[said.group(1)], WORDS[said.group(2)]) == (jammed, runs), n


def test_the_fitted_protocol_numbers_are_its_records():
    """The hot elastic start's gaps to Table 1 that docs/findings.md quotes, per size ratio,
    rate and N, are those of the protocol study's records (the points the phi_c row of the
    disagreements judges, analysis.reports.disagreements.protocol_points)."""
    studies = [json.loads(p.read_text()) for p in sorted(PROTOCOL.rglob("findings.json"))]
    points = [p for p in dis.protocol_points(studies) if p["label"] == "hot T = 0.05, elastic growth"]
    text = " ".join(FINDINGS.read_text().split())
    at = {(p["rho"], p["gr"], p["N"]): p for p in points}
    quoted = re.search(r"\(1\.4, 2\.0, 2\.4: ([^;]+);", text).group(1).split(", ")
    assert quoted == [
        f"{at[(rho, 0.01, 256)]['gap']:+.4f} ± {at[(rho, 0.01, 256)]['phi_c_err']:.4f}" for rho in (1.4, 2.0, 2.4)
    ]
    slow = at[(1.4, 0.001, 256)]
    assert f"at g_r = 1e-3 it overshoots by {slow['gap']:+.4f} ± {slow['phi_c_err']:.4f}" in text
    large = at[(1.4, 0.01, 1024)]
    if large["n_undecided"]:
        quoted_large = (
            f"{large['gap']:+.4f} ± {large['phi_c_err']:.4f} with {large['n_undecided']} runs "
            f"undecided and counted as not jammed, {large['gap_undecided_jammed']:+.4f} ± "
            f"{large['err_undecided_jammed']:.4f} with them counted jammed"
        )
    else:
        quoted_large = f"{large['gap']:+.4f} ± {large['phi_c_err']:.4f} with every run decided"
    assert quoted_large in text
    assert f"overshoots at g_r = 1e-3 ({slow['gap']:+.4f})" in " ".join(README.read_text().split())


def _agreement_bins() -> dict:
    """results/decider/agreement-all.md summed over N: per K/U bin, (states, agree, unjammed
    runs called jammed)."""
    rows = _markdown_rows((ROOT / "results" / "decider" / "agreement-all.md").read_text(), "| N |")
    bins: dict = {}
    for n, ku, quenched, _runs, agree, _j_as_u, u_as_j, _conv in rows:
        lo = float(ku.strip("[)").split(",")[0])
        got = bins.setdefault(lo, [0, 0, 0])
        got[0] += int(quenched)
        got[1] += int(agree)
        got[2] += int(u_as_j)
    return bins


def test_the_readme_quotes_the_deciders_agreement_as_its_table_counts_it():
    text = " ".join(README.read_text().split())
    bins = _agreement_bins()
    below = [v for lo, v in bins.items() if lo < 1e-2]
    middle = bins[0.01]
    above = [v for lo, v in bins.items() if lo >= 0.1]
    states_below = sum(v[0] for v in below)
    assert sum(v[1] for v in below) == states_below  # every state below KU_DECIDE agrees
    assert f"gives the same verdict in all {states_below} states with K/U < 1e-2" in text
    assert f"in {middle[1]} of {middle[0]} at 1e-2 ... 1e-1" in text
    assert (
        f"Above K/U = 0.1, {sum(v[2] for v in above)} of {sum(v[0] for v in above)} "
        "states of unjammed runs quench jammed"
    ) in text


def test_the_readme_quotes_mu_against_each_configurations_phi_j_as_the_fits_have_it():
    text = " ".join(README.read_text().split())
    for folder, rho in ((ROOT / "results" / "certified" / "quick-n1024", "2.0"),):
        fit = json.loads((folder / "fits.json").read_text())["per_rho"][rho]["critical"]["configuration_fit"]
        quoted = f"{fit['values']['exponent']:.3f} +- {fit['errors']['exponent']:.3f} at rho = {rho}"
        assert quoted in text, quoted
