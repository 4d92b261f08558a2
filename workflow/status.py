"""What has run, what is pending, what failed: ``make status``.

    python -m workflow.status CAMPAIGN_DIR RUN_DIR [RUN_DIR ...]

A run folder with ``result.json`` is analysed, with ``run.json`` only simulated; a
``<run>.tmp`` folder without a live LAMMPS is a failed or interrupted run (its log's last
ERROR line is shown); anything else is pending.
"""
from __future__ import annotations

import json
import sys
from pathlib import Path

__all__ = ["run_state", "main"]


def run_state(run_dir: Path) -> tuple[str, str]:
    """(state, detail) of one run folder."""
    if (run_dir / "result.json").is_file():
        r = json.loads((run_dir / "result.json").read_text())
        return "analysed", f"stop={r['stop_reason']} <delta>={r['static']['mean_overlap']:.3e} z={r['static']['z']:.3f}"
    if (run_dir / "run.json").is_file():
        return "simulated", "analysis pending"
    tmp = run_dir.with_name(run_dir.name + ".tmp")
    if tmp.is_dir():
        log = tmp / "log.lammps"
        errors = [l.strip() for l in log.read_text(errors="replace").splitlines()
                  if l.startswith("ERROR")] if log.is_file() else []
        if errors:
            return "failed", errors[-1]
        return "running or interrupted", f"partial output in {tmp}"
    return "pending", ""


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    counts = {}
    for run in argv[1:]:
        state, detail = run_state(Path(run))
        counts[state] = counts.get(state, 0) + 1
        print(f"{state:<24} {run} {detail}")
    print(f"campaign {argv[0]}: " + ", ".join(f"{v} {k}" for k, v in sorted(counts.items())))
    return 0


if __name__ == "__main__":
    sys.exit(main())
