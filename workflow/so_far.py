"""The sweep report of the runs finished so far (``make report-so-far``): nothing simulated.

For each sweep point (its paper folder ``<point>/paper``) the finished scans and runs of the
point are fitted into ``<paper>/fits-so-far.json``; the sweep report of those fits is written
to ``--out`` (``CAMPAIGN/sweep-so-far``) through a temporary folder renamed at the end, so a
killed call leaves the previous report whole.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import shutil
import sys
from pathlib import Path

from analysis.campaign import reproduction
from analysis.reports import sweep

#: The records of a sweep point that count as finished: scans, branch runs and plain runs.
FINISHED = (
    "rho-*/scan-*/seed-*/scan.json",
    "rho-*/branch-*/phi-*/seed-*/result.json",
    "rho-*/phi-*/seed-*/result.json",
)


def finished_records(point: Path) -> list[Path]:
    """The finished scan and run records under one sweep point's folder, sorted."""
    return sorted(p for pattern in FINISHED for p in point.glob(pattern))


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", required=True, help="the report's folder (CAMPAIGN/sweep-so-far)")
    parser.add_argument("--sweep", required=True, help="the swept parameters' names, in order")
    parser.add_argument("--settings", help="the campaign's config.txt")
    parser.add_argument("papers", nargs="+", help="the sweep points' paper folders")
    args = parser.parse_args(argv)
    out = Path(args.out)
    tmp = out.with_name(out.name + ".tmp")
    shutil.rmtree(tmp, ignore_errors=True)
    tmp.mkdir(parents=True)
    fits = []
    for paper in map(Path, args.papers):
        records = finished_records(paper.parent)
        if not records:
            print(f"{paper.parent}: nothing finished")
            continue
        paper.mkdir(parents=True, exist_ok=True)
        with contextlib.redirect_stdout(io.StringIO()):
            reproduction.main(["--out", str(paper / "fits-so-far.json"), *map(str, records)])
        fits.append(str(paper / "fits-so-far.json"))
    if not fits:
        print("error: no sweep point has finished runs", file=sys.stderr)
        return 2
    settings = ["--settings", args.settings] if args.settings else []
    if sweep.main(["--out", str(tmp), *settings, "--sweep", args.sweep, *fits]):
        return 1
    shutil.rmtree(out, ignore_errors=True)
    tmp.rename(out)
    print(f"report: {out / 'report.md'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
