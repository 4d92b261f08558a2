"""The committed copy of a campaign's report (``make report``): ``results/<preset>/``.

Without a sweep: the paper's report with its Tables 1 and 2 (Markdown and CSV), the
disagreements table where there is one, and the paper's figures.  With a sweep: the sweep
report with its CSV files (sweep.csv, and protocol.csv, findings.json, phi_c_vs_R.csv where
made) and its figures; the figures of an earlier copy are removed first, since this sweep may
not draw them all.  The report itself is copied last, so a copy cut short is re-made.
"""

from __future__ import annotations

import argparse
import shutil
import sys
from pathlib import Path

from analysis.core import record as space

#: The paper report's companions, copied where they exist (the disagreements table only for a
#: campaign judged against the paper).
PAPER_FILES = ("table1.md", "table1.csv", "table2.md", "table2.csv", "disagreements.md")
#: The sweep report's companions besides its figures.
SWEEP_FILES = ("sweep.csv", "protocol.csv", "findings.json", "phi_c_vs_R.csv")


def companions(report: Path, sweeping: bool) -> list[Path]:
    """The files that go with ``report`` into the committed copy."""
    made = report.parent
    if sweeping:
        return [made / f for f in SWEEP_FILES if (made / f).exists()] + sorted(made.glob("*.png"))
    figures = [made / Path(f).name for f in space.PAPER_FIGURES.values()]
    missing = [f for f in figures if not f.exists()]
    if missing:
        raise FileNotFoundError(f"the paper's figure {missing[0]} is missing: make figures")
    return [made / f for f in PAPER_FILES if (made / f).exists()] + figures


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("report", help="the report made in the campaign (paper or sweep)")
    parser.add_argument("--to", required=True, help="the committed copy's report.md")
    parser.add_argument("--sweep", action="store_true", help="the report is a sweep report")
    args = parser.parse_args(argv)
    report, dest = Path(args.report), Path(args.to)
    try:
        files = companions(report, args.sweep)
    except FileNotFoundError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    dest.parent.mkdir(parents=True, exist_ok=True)
    if args.sweep:
        for old in dest.parent.glob("*.png"):
            old.unlink()
    for f in files:
        shutil.copyfile(f, dest.parent / f.name)
    shutil.copyfile(report, dest)
    print(dest)
    return 0


if __name__ == "__main__":
    sys.exit(main())
