"""Side-by-side comparison of our numbers with the paper's: formatting and flags."""

from __future__ import annotations

import math

__all__ = ["comparison", "fmt_pm", "write_table", "table_main", "larger_error", "FLAG_SIGMAS"]

#: A deviation larger than this many of our standard errors is flagged.
FLAG_SIGMAS = 2.0


def comparison(ours: float, error: float, paper: float) -> dict:
    """ours - paper, in absolute terms and in units of our error; flagged beyond FLAG_SIGMAS."""
    dev = ours - paper
    n_sigma = dev / error if error and math.isfinite(error) and error > 0 else float("nan")
    flag = (not math.isfinite(n_sigma)) or abs(n_sigma) > FLAG_SIGMAS
    return {
        "ours": ours,
        "error": error,
        "paper": paper,
        "deviation": dev,
        "relative_deviation": dev / paper if paper else float("nan"),
        "n_sigma": n_sigma,
        "flag": flag,
    }


def larger_error(
    fit_err: float, spread_err: float | None, spread: str = "spread over the campaign's packings"
) -> tuple[float, str]:
    """The error a comparison takes: the larger of a fit's own error and the spread of
    equivalent campaigns (other seeds, other runs of a campaign: e.g. a jackknife over its
    packings), and which one it is.  A fit error smaller than that spread understates what
    another campaign of the same physics would find."""
    if spread_err is not None and math.isfinite(spread_err) and spread_err > fit_err:
        return float(spread_err), spread
    return float(fit_err), "fit error"


def fmt_pm(value: float, error: float, digits: int = 2) -> str:
    """'0.2478 +- 0.0031' with the error to ``digits`` significant digits."""
    if not math.isfinite(value):
        return "-"
    if not (error and math.isfinite(error) and error > 0):
        return f"{value:.4g} (no error)"
    decimals = max(0, digits - 1 - int(math.floor(math.log10(abs(error)))))
    return f"{value:.{decimals}f} ± {error:.{decimals}f}"


COMPARISON_KEYS = ["ours", "error", "paper", "deviation", "relative_deviation", "n_sigma", "flag"]


def write_table(out_dir, name: str, rows: list[dict], markdown: str, id_keys: list[str]):
    """Write ``name``.md and ``name``.csv (one comparison row per line) into ``out_dir``."""
    from pathlib import Path

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    (out / f"{name}.md").write_text(markdown)
    keys = id_keys + COMPARISON_KEYS
    keys += [k for row in rows for k in row if k not in keys]  # extra columns, e.g. error_source
    keys = list(dict.fromkeys(keys))
    with open(out / f"{name}.csv", "w") as fh:
        fh.write(",".join(keys) + "\n")
        for row in rows:
            fh.write(",".join(str(row.get(k, "")) for k in keys) + "\n")
    return out / f"{name}.md"


def table_main(name: str, build, id_keys: list[str], argv=None) -> int:
    """Command line of a table script: ``python -m analysis.<name> FITS.json OUT_DIR``."""
    import json
    import sys
    from pathlib import Path

    argv = sys.argv[1:] if argv is None else argv
    if len(argv) != 2:
        print(f"usage: python -m analysis.{name} FITS.json OUT_DIR", file=sys.stderr)
        return 2
    rows, markdown = build(json.loads(Path(argv[0]).read_text()))
    print(write_table(argv[1], name, rows, markdown, id_keys))
    return 0
