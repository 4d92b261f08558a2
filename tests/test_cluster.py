"""Compute estimates and SLURM job scripts, tested without a cluster."""
import json
import os
import re
import subprocess
from pathlib import Path

import pytest

from workflow.cluster import growth_steps, measured_rate, ranks_for, run_cost
from workflow.params import validate

ROOT = Path(__file__).resolve().parents[1]


def make(*args, build, env_extra=None):
    env = {k: v for k, v in os.environ.items() if not k.startswith("MAKE")} | (env_extra or {})
    return subprocess.run(["make", "--no-print-directory", f"BUILD={build}", *args], cwd=ROOT,
                          capture_output=True, text=True, env=env, timeout=600)


@pytest.fixture
def fake_bench(tmp_path):
    """A bench.json with the fields the estimate reads (rates are inputs here, not claims)."""
    path = tmp_path / "bench.json"
    path.write_text(json.dumps({"scaling": {"points": [
        {"N": 32768, "ranks": 1, "md_rate": 1.0e7, "pair": "disk"},
        {"N": 32768, "ranks": 2, "md_rate": 1.8e7, "pair": "disk"},
        {"N": 32768, "ranks": 2, "md_rate": 0.45e7, "pair": "granular"}]}}))
    return path


def test_the_rate_is_that_of_the_campaign_s_pair_style(fake_bench):
    bench = json.loads(fake_bench.read_text())
    assert measured_rate(bench, "disk") == (1.0e7, 0.9, 32768)
    # granular was measured on 2 ranks only: its 1-rank rate with disk's 2-rank efficiency
    rate, efficiency, _ = measured_rate(bench, "granular")
    assert efficiency == 0.9 and rate == pytest.approx(0.45e7 / 1.8)
    # a bench from before the plugin (points without a style) measured granular
    old = {"scaling": {"points": [{"N": 4096, "ranks": 1, "md_rate": 5e6}]}}
    assert measured_rate(old, "granular")[0] == 5e6
    with pytest.raises(ValueError, match="pair style disk"):
        measured_rate(old, "disk")


@pytest.mark.lammps
def test_growth_steps_equal_the_template_s(tiny_run):
    record = json.loads((tiny_run / "run.json").read_text())
    params = record["params"]
    assert growth_steps(params) == record["status"]["n_grow"]
    assert run_cost(params, relax_t=0.0) == params["N"] * record["status"]["n_grow"]


def test_ranks_follow_the_system_size():
    assert ranks_for(1024, 32) == 1 and ranks_for(32768, 32) == 8 and ranks_for(10 ** 7, 32) == 32


@pytest.mark.slow
def test_paper_preset_job_scripts(tmp_path, fake_bench):
    proc = make("slurm", "PRESET=paper", "RHOS=1.4 2.0", f"BENCH_JSON={fake_bench}", build=tmp_path)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    (script,) = tmp_path.glob("paper-*/slurm/jamming-np8.sbatch")
    text = script.read_text()
    subprocess.run(["bash", "-n", str(script)], check=True)  # syntax
    sbatch = dict(re.findall(r"^#SBATCH --([a-z-]+)=(\S+)", text, re.M))
    assert sbatch["ntasks"] == "8" and sbatch["nodes"] == "1"
    targets = (script.with_suffix(".targets")).read_text().split()
    assert len(targets) == 20 and sbatch["array"] == "0-19"
    hours, minutes, seconds = (int(v) for v in sbatch["time"].split(":"))
    # the longest run: growth to phi = 0.9 plus 1000 t_u of relaxation at rho = 2.0 (the
    # smaller disks set a shorter time step), 8 ranks at 90 % efficiency each
    longest = max(run_cost(validate({"rho": rho, "phi": 0.9, "N": 32768, "phi0": 0.30,
                                     "gr": 1e-4, "tmax": 1e5}), 1000.0) for rho in (1.4, 2.0))
    expected = 1.5 * longest / (1.0e7 * 8 * 0.9)
    assert abs(hours * 3600 + minutes * 60 + seconds - min(expected, 48 * 3600)) < 2
    # the command each task runs exists: make knows the target with these variables
    command = re.search(r'^make --no-print-directory "\$target" (.*) NP=', text, re.M).group(1)
    dry = subprocess.run(f"make -n {targets[0]} {command} BUILD={tmp_path}", shell=True,
                         cwd=ROOT, capture_output=True, text=True)
    assert dry.returncode == 0 and "workflow.run" in dry.stdout, dry.stderr
    estimate = make("estimate", "PRESET=paper", "RHOS=1.4 2.0", f"BENCH_JSON={fake_bench}",
                    build=tmp_path)
    assert re.search(r"^20 jobs, .* core-hours", estimate.stdout), estimate.stdout


@pytest.mark.slow
def test_array_tasks_run_a_campaign_that_make_report_collects(tmp_path, fake_bench):
    """Run the generated array script as SLURM would (one task after the other)."""
    args = ("PRESET=smoke", "RHOS=1.4", "SEEDS=1", "PHIS=0.84 0.88")
    proc = make("slurm", *args, f"BENCH_JSON={fake_bench}", build=tmp_path)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    (script,) = tmp_path.glob("smoke-*/slurm/jamming-np1.sbatch")
    n_tasks = len(script.with_suffix(".targets").read_text().split())
    for task in range(n_tasks):
        env = dict(os.environ, SLURM_ARRAY_TASK_ID=str(task), SLURM_NTASKS="1")
        env = {k: v for k, v in env.items() if not k.startswith("MAKE")}
        run = subprocess.run(["bash", str(script)], env=env, capture_output=True, text=True,
                             timeout=600)
        assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-2000:]
    assert len(list(tmp_path.glob("smoke-*/rho-1.4/phi-*/seed-1/result.json"))) == 2
    collect = make("rhos", *args, build=tmp_path)
    assert collect.returncode == 0 and "workflow.run" not in collect.stdout, collect.stdout


def test_slurm_refuses_shared_growths(tmp_path, fake_bench):
    proc = make("slurm", "PRESET=smoke", "BRANCH=yes", f"BENCH_JSON={fake_bench}", build=tmp_path)
    assert proc.returncode != 0 and "BRANCH=yes shares one growth" in proc.stderr


def test_estimate_of_a_sweep_costs_each_point_at_its_own_size(tmp_path, fake_bench):
    """make estimate SWEEP=...: the N of every job is its folder's, not the campaign's."""
    def steps(*args):
        proc = make("estimate", "PRESET=paper", "RHOS=1.4", f"BENCH_JSON={fake_bench}", *args,
                    build=tmp_path)
        assert proc.returncode == 0, proc.stderr
        jobs, atom_steps = re.search(r"^(\d+) jobs, (\S+) atom-steps", proc.stdout, re.M).groups()
        return int(jobs), float(atom_steps)

    small, large = steps("N=8192"), steps("N=32768")
    swept = steps("SWEEP=N=8192,32768")
    assert swept[0] == small[0] + large[0] == 20
    assert swept[1] == pytest.approx(small[1] + large[1], rel=1e-3)
