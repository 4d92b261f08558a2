"""Regenerate the stored reference packing and its expected statistics (run by hand).

    .venv/bin/python tests/data/make_reference.py

Runs the loose packing of tests/test_backbone.py (N = 128 near jamming: rattlers removed
over several passes) with LAMMPS, keeps its final dump as ``packing-128.lammpstrj`` and
writes the statistics of that frame computed by the brute-force reference of
tests/builders.py (plain Python, all pairs) to ``packing-128.json``.  The test
``tests/test_reference_data.py`` checks the analysis against them, whatever LAMMPS is
installed.  Regenerate only on purpose (the numbers then change: say so in the commit).
"""

import json
import shutil
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path[:0] = [str(HERE.parents[1]), str(HERE.parent)]

from analysis.core.dumps import frame_data, open_dump  # noqa: E402
from builders import TINY_RUN, brute_force_backbone  # noqa: E402
from analysis.core.provenance import provenance  # noqa: E402
from workflow.run import run_simulation  # noqa: E402

RUN = {**TINY_RUN, "grow_dump": 0, "phi": 0.855, "N": 128, "seed": 7, "tmax": 0.2}


def main():
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "run"
        record = run_simulation(out, RUN, quiet=True)
        dump = HERE / "packing-128.lammpstrj"
        shutil.copy(out / "dump.final.lammpstrj", dump)
    u = open_dump(dump)
    f = frame_data(u.trajectory[-1], dump, types=u.atoms.types, trajectory=u.trajectory)
    kn, etan = record["params"]["kn"], record["params"]["etan"]
    ref = brute_force_backbone(f, kn, etan)
    alive = ref.pop("alive")
    ref["rattler_ids"] = sorted(int(f.ids[k]) for k in range(f.n) if k not in alive)
    meta = {
        "run": RUN,
        "kn": kn,
        "etan": etan,
        "method": "tests/builders.py brute_force_backbone",
        "provenance": provenance(),
    }
    (HERE / "packing-128.json").write_text(
        json.dumps({"expected": ref, "made_by": meta}, indent=1, sort_keys=True) + "\n"
    )


if __name__ == "__main__":
    main()
