"""What has run, what is pending, what failed: ``make status``.

    python -m workflow.status CAMPAIGN_DIR RUN_DIR|RESULT_JSON|SCAN_JSON [...]

A run folder with ``result.json`` is analysed, with ``run.json`` only simulated; a
``<run>.tmp`` folder without a live LAMMPS is a failed or interrupted run (its log's last
ERROR line is shown); anything else is pending.  A scan (``.../seed-S/scan.json``, BRANCH =
scan) is finished once scan.json exists; its relaxations so far are listed under it.
"""

from __future__ import annotations

import sys
from pathlib import Path

from analysis.core import record as space

__all__ = ["run_state", "main"]


def run_state(run_dir: Path) -> tuple[str, str]:
    """(state, detail) of one run folder."""
    if (run_dir / "result.json").is_file():
        r = space.read_result(run_dir / "result.json")
        if r.failed:
            return "failed", r.reason
        return "analysed", (f"stop={r.stop_reason} <delta>={r.static['mean_overlap']:.3e} z={r.static['z']:.3f}")
    if (run_dir / "run.json").is_file():
        return "simulated", "analysis pending"
    tmp = run_dir.with_name(run_dir.name + ".tmp")
    if tmp.is_dir():
        log = tmp / "log.lammps"
        errors = (
            [l.strip() for l in log.read_text(errors="replace").splitlines() if l.startswith("ERROR")]
            if log.is_file()
            else []
        )
        if errors:
            return "failed", errors[-1]
        return "running or interrupted", f"partial output in {tmp}"
    return "pending", ""


def scan_state(scan_file: Path) -> tuple[str, str, list[Path]]:
    """(state, detail, run folders so far) of one scan."""
    seed_dir = scan_file.parent
    runs = space.scan_runs(scan_file)
    if scan_file.is_file():
        scan = space.read_scan(scan_file)
        return "scanned", f"phi_c in {scan['bracket']}, {len(scan['runs'])} relaxations", runs
    if (seed_dir / "growth" / "run.json").is_file():
        return "scanning", f"growth done, {len(runs)} relaxation(s) so far", runs
    return "pending", "growth not finished", runs


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    counts = {}
    for item in argv[1:]:
        if item.endswith("scan.json"):
            state, detail, runs = scan_state(Path(item))
            counts[f"scans {state}"] = counts.get(f"scans {state}", 0) + 1
            print(f"{'scan ' + state:<24} {Path(item).parent} {detail}")
            for run in runs:
                run_st, run_detail = run_state(run)
                counts[run_st] = counts.get(run_st, 0) + 1
                print(f"  {run_st:<22} {run} {run_detail}")
            continue
        item = str(Path(item).parent) if item.endswith("result.json") else item
        state, detail = run_state(Path(item))
        counts[state] = counts.get(state, 0) + 1
        print(f"{state:<24} {item} {detail}")
    print(f"campaign {argv[0]}: " + ", ".join(f"{v} {k}" for k, v in sorted(counts.items())))
    return 0


if __name__ == "__main__":
    sys.exit(main())
