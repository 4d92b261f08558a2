"""Side-by-side comparison of our numbers with the paper's: formatting and flags."""
from __future__ import annotations

import math

__all__ = ["comparison", "fmt_pm", "FLAG_SIGMAS"]

#: A deviation larger than this many of our standard errors is flagged.
FLAG_SIGMAS = 2.0


def comparison(ours: float, error: float, paper: float) -> dict:
    """ours - paper, in absolute terms and in units of our error; flagged beyond FLAG_SIGMAS."""
    dev = ours - paper
    n_sigma = dev / error if error and math.isfinite(error) and error > 0 else float("nan")
    flag = (not math.isfinite(n_sigma)) or abs(n_sigma) > FLAG_SIGMAS
    return {"ours": ours, "error": error, "paper": paper, "deviation": dev,
            "relative_deviation": dev / paper if paper else float("nan"),
            "n_sigma": n_sigma, "flag": flag}


def fmt_pm(value: float, error: float, digits: int = 2) -> str:
    """'0.2478 +- 0.0031' with the error to ``digits`` significant digits."""
    if not math.isfinite(value):
        return "-"
    if not (error and math.isfinite(error) and error > 0):
        return f"{value:.4g} (no error)"
    decimals = max(0, digits - 1 - int(math.floor(math.log10(abs(error)))))
    return f"{value:.{decimals}f} ± {error:.{decimals}f}"
