"""make slurm through a real scheduler: a one-node SLURM started for these tests runs what
``make slurm PRESET=smoke`` writes for BRANCH = no, yes and scan, and the results are those
of the same campaign made by plain ``make``; a job cancelled mid-run and submitted again
resumes and ends identical.

Skipped where SLURM is not installed (Debian: ``apt-get install slurm-wlm munge``; ``.ci/run``
installs them, so CI always runs these tests).
"""

import json
import os
import re
import subprocess
import time
from pathlib import Path

import pytest

from builders import seed_plugin
from slurm_cluster import OneNodeSlurm, missing

ROOT = Path(__file__).resolve().parents[1]
pytestmark = [
    pytest.mark.slow,
    pytest.mark.skipif(
        bool(missing()),
        reason=f"SLURM is not installed ({', '.join(missing())} missing): apt-get install slurm-wlm munge",
    ),
]
#: The parts of a result that are the physics (not where, when or how fast it was made).
NOT_PHYSICS = ("provenance", "wall_seconds_simulation", "params")


@pytest.fixture(scope="module")
def slurm(tmp_path_factory):
    cluster = OneNodeSlurm(tmp_path_factory.mktemp("slurm"))
    try:
        cluster.start()
        yield cluster
    finally:
        cluster.stop()


@pytest.fixture(scope="module")
def bench(tmp_path_factory):
    """A bench.json with the fields make slurm reads (its rates set the wall times asked)."""
    path = tmp_path_factory.mktemp("bench") / "bench.json"
    path.write_text(json.dumps({"scaling": {"points": [{"N": 4096, "ranks": 1, "md_rate": 2e7, "pair": "disk"}]}}))
    return path


def make(build, *args, env=None):
    seed_plugin(build)  # the project's compiled plugin, not compiled again per test
    env = {k: v for k, v in (env or os.environ).items() if not k.startswith("MAKE")}
    proc = subprocess.run(
        ["make", "--no-print-directory", f"BUILD={build}", *args],
        cwd=ROOT,
        capture_output=True,
        text=True,
        env=env,
        timeout=600,
    )
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    return proc


def through_slurm(slurm, build, bench, args, submit_only=False):
    """make slurm, submit.sh, wait for the queue to drain; the job states."""
    make(build, "slurm", *args, f"BENCH_JSON={bench}")
    (submit,) = Path(build).glob("smoke-*/slurm/submit.sh")
    before = set(slurm.jobs())
    proc = subprocess.run(["bash", str(submit)], env=slurm.env, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    if submit_only:
        return submit
    slurm.wait_drained(timeout=900)
    states = {k: v for k, v in slurm.jobs().items() if k not in before}
    assert states and set(states.values()) == {"COMPLETED"}, (states, slurm.logs())
    return states


def physics(result: Path) -> dict:
    record = json.loads(result.read_text())
    return {k: v for k, v in record.items() if k not in NOT_PHYSICS}


def same_results(build_a, build_b, pattern) -> int:
    """Assert the runs below both builds are the same and give the same numbers; how many."""
    a = {p.relative_to(build_a): p for p in Path(build_a).glob(pattern)}
    b = {p.relative_to(build_b): p for p in Path(build_b).glob(pattern)}
    assert a and sorted(a) == sorted(b)
    for name in a:
        assert physics(a[name]) == physics(b[name]), name
    return len(a)


NO = ("PRESET=smoke", "RHOS=1.4 2.0", "SEEDS=1", "PHIS=0.84 0.88")


def test_independent_runs_through_slurm_equal_plain_make(slurm, bench, tmp_path):
    states = through_slurm(slurm, tmp_path / "slurm", bench, NO)
    assert len(states) == 4  # one array of 4 runs
    make(tmp_path / "slurm", "report", *NO, f"RESULTS={tmp_path}/results-slurm")
    make(tmp_path / "plain", "report", *NO, f"RESULTS={tmp_path}/results-plain")
    assert same_results(tmp_path / "slurm", tmp_path / "plain", "smoke-*/rho-*/phi-*/seed-*/result.json") == 4
    for table in ("table1.csv", "table2.csv"):
        assert (tmp_path / "results-slurm/smoke" / table).read_text() == (
            tmp_path / "results-plain/smoke" / table
        ).read_text()


YES = ("PRESET=smoke", "BRANCH=yes", "RHOS=1.4", "SEEDS=1 2", "PHIS=0.84 0.86 0.88")


def test_branches_wait_for_their_growth_through_slurm(slurm, bench, tmp_path):
    states = through_slurm(slurm, tmp_path / "slurm", bench, YES)
    assert len(states) == 2 * (1 + 3)  # per seed: the growth, then an array of 3 branches
    growth_logs = list((tmp_path / "slurm").glob("smoke-*/slurm/growth-*.out"))
    branch_logs = list((tmp_path / "slurm").glob("smoke-*/slurm/branches-*.out"))
    assert len(growth_logs) == 2 and all("finished: growth" in p.read_text() for p in growth_logs)
    assert (
        all("finished: relaxation" in p.read_text() and "finished: growth" not in p.read_text() for p in branch_logs)
        and len(branch_logs) == 6
    )
    make(tmp_path / "slurm", "rhos", *YES)
    make(tmp_path / "plain", "rhos", *YES)
    assert (
        same_results(tmp_path / "slurm", tmp_path / "plain", "smoke-*/rho-1.4/branch-*/phi-*/seed-*/result.json") == 6
    )


SCAN = (
    "PRESET=smoke",
    "BRANCH=scan",
    "RHOS=1.4",
    "SEEDS=1",
    "SCAN_1.4=0.83 0.86",
    "SCAN_STEP=2.5e-3",
    "SCAN_FAR=0.03",
    "SCAN_OFFSETS=1 3",
    "SCAN_WAYS=2",
    "N=64",
    "TMAX=30",
    "PHI_TOL=1e-3",
    "SCAN_DPHI=2e-2",
)


def test_a_scan_in_rounds_through_slurm_equals_the_scan_of_plain_make(slurm, bench, tmp_path):
    from workflow.scan import scan_rounds

    states = through_slurm(slurm, tmp_path / "slurm", bench, SCAN)
    grid = 13 + 1  # 0.83 ... 0.86 in steps of 2.5e-3, and the far branch
    rounds, fine = scan_rounds(grid, 2, 2.5e-3, 1e-3)
    assert fine == 2  # 2.5e-3 halved twice is within PHI_TOL = 1e-3
    # the growth, `rounds` arrays of 2, the refinement's rounds of 1, the statics points
    # (1 delta phi, 2 offsets, 1 far), the record
    assert len(states) == 1 + 2 * rounds + fine + 4 + 1
    make(tmp_path / "slurm", "rhos", *SCAN)
    make(tmp_path / "plain", "rhos", *SCAN)
    (scan_a,) = (tmp_path / "slurm").glob("smoke-*/rho-1.4/scan-*/seed-1/scan.json")
    (scan_b,) = (tmp_path / "plain").glob("smoke-*/rho-1.4/scan-*/seed-1/scan.json")
    a, b = json.loads(scan_a.read_text()), json.loads(scan_b.read_text())
    for key in ("grid", "rounds", "bracket", "probed", "refined"):
        assert a[key] == b[key], key
    assert [(r["phi"], r["jammed"]) for r in a["runs"]] == [(r["phi"], r["jammed"]) for r in b["runs"]]
    assert [(r["phi"], r["jammed"]) for r in a["probes"]] == [(r["phi"], r["jammed"]) for r in b["probes"]]
    assert a["bracket"][1] is not None and len(a["rounds"]) <= rounds
    # the rounds' tasks made every relaxation side by side, the record job none
    logs = (tmp_path / "slurm").glob("smoke-*/slurm/*.out")
    relaxed = [m.group(1) for p in logs for m in re.finditer(r"phi = (\S+) relaxed", p.read_text())]
    assert sorted(relaxed) == sorted(r["phi"] for r in a["runs"] + a["probes"])
    (record_log,) = (tmp_path / "slurm").glob("smoke-*/slurm/record-*.out")
    assert "finished: relaxation" not in record_log.read_text()
    assert same_results(
        tmp_path / "slurm", tmp_path / "plain", "smoke-*/rho-1.4/scan-*/phi-*/seed-*/result.json"
    ) == len(a["runs"])


LONG = ("PRESET=smoke", "RHOS=1.4", "SEEDS=1", "PHIS=0.88", "N=128", "TMAX=60", "PPD=8")


def test_a_cancelled_job_submitted_again_resumes_and_ends_identical(slurm, bench, tmp_path):
    build = tmp_path / "slurm"
    submit = through_slurm(slurm, build, bench, LONG, submit_only=True)
    deadline = time.time() + 300
    resume = None
    while time.time() < deadline:  # until the relaxation has written a few checkpoints
        found = list(build.glob("smoke-*/rho-1.4/phi-0.88/seed-1.tmp/relax.resume"))
        if found and int(found[0].read_text().split()[0]) >= 10:
            resume = found[0]
            break
        time.sleep(0.1)
    assert resume is not None, slurm.logs()
    submitted = (submit.parent / "submitted.txt").read_text().split()[::2]
    slurm.run("scancel", *submitted)
    slurm.wait_drained(timeout=120)
    assert not list(build.glob("smoke-*/rho-1.4/phi-0.88/seed-1/run.json")), "cancelled mid-run"
    assert resume.exists()
    through_slurm(slurm, build, bench, LONG)  # everything again: what is finished stays
    (run_json,) = build.glob("smoke-*/rho-1.4/phi-0.88/seed-1/run.json")
    record = json.loads(run_json.read_text())
    assert record["resumed_after_checkpoint"] >= 10
    make(tmp_path / "plain", "rhos", *LONG)
    assert same_results(build, tmp_path / "plain", "smoke-*/rho-1.4/phi-*/seed-*/result.json") == 1
    for name in ("relax.dat", "dump.final.lammpstrj"):
        (a,) = build.glob(f"smoke-*/rho-1.4/phi-0.88/seed-1/{name}")
        (b,) = (tmp_path / "plain").glob(f"smoke-*/rho-1.4/phi-0.88/seed-1/{name}")
        assert a.read_bytes() == b.read_bytes(), name
