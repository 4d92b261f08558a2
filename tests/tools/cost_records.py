"""The cost records of a finished campaign, stored compact: what make estimate-check compares.

    python -m tests.tools.cost_records CAMPAIGN_DIR OUT.json     # store them
    (the test) cost_records.materialise(OUT.json, FOLDER)        # the folders again

For every run record that :func:`analysis.core.record.campaign_cost` reads (growths,
regrowths, statics runs and probes, with their quench records), its folder relative to the
campaign and the fields the cost is made of: N, the growth and relaxation steps, the regrowth
steps, the wall time and ranks, and the quench's atom-steps.  Nothing else of the run is kept
(no path, no dump): the records of a real campaign, small enough for tests/data, from which
the estimate's check runs in a second instead of the minutes the campaign takes.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

from analysis.core import record as space

#: The run record's fields the cost is made of (besides params.N and the status steps).
KEPT = ("wall_seconds", "ranks", "regrowth_steps", "failed")
QUENCHES = ("minimised.json", "decompressed.json")


def collect(campaign) -> list[dict]:
    """The compact cost records of ``campaign``, in a stable order."""
    campaign = Path(campaign)
    out = []
    for kind in ("growth", "regrowth", "run", "probe"):
        for path in space.find(campaign, kind):
            rec = space.read_run(path)
            entry = {
                "folder": str(path.parent.relative_to(campaign)),
                "params": {"N": int(rec["params"]["N"])},
                "status": {k: int(rec["status"][k]) for k in ("n_grow", "steps_relax")} if "status" in rec else {},
            }
            entry |= {k: rec[k] for k in KEPT if k in rec}
            for name in QUENCHES:
                quench = path.parent / name
                if quench.exists():
                    entry[name] = {"atom_steps": int(json.loads(quench.read_text()).get("atom_steps", 0))}
            out.append(entry)
    return out


def materialise(stored, folder) -> Path:
    """Write the records of ``stored`` (a file of :func:`collect`'s list) below ``folder`` as
    run.json (and quench) files a campaign folder has; return ``folder``."""
    folder = Path(folder)
    for entry in json.loads(Path(stored).read_text()):
        run_dir = folder / entry["folder"]
        run_dir.mkdir(parents=True, exist_ok=True)
        rec = {"schema_version": space.RUN_SCHEMA, "params": entry["params"]}
        rec |= {"status": entry["status"]} if entry["status"] else {"reason": "stored"}
        rec |= {k: entry[k] for k in KEPT if k in entry}
        (run_dir / "run.json").write_text(json.dumps(rec) + "\n")
        for name in QUENCHES:
            if name in entry:
                (run_dir / name).write_text(json.dumps(entry[name]) + "\n")
    return folder


def main(argv=None) -> int:
    args = sys.argv[1:] if argv is None else argv
    if len(args) != 2:
        print(__doc__.strip().splitlines()[2].strip(), file=sys.stderr)
        return 2
    records = collect(args[0])
    Path(args[1]).write_text(json.dumps(records, indent=0) + "\n")
    print(f"{len(records)} cost records of {args[0]} -> {args[1]}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
