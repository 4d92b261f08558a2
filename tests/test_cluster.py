"""The campaign as cluster jobs: graph, cost, schedule and SLURM scripts (without a scheduler;
tests/test_slurm.py runs them through one)."""

import json
import os
import re
import subprocess
from pathlib import Path

import pytest

from builders import seed_plugin
from workflow.cluster import (
    Job,
    core_hours,
    critical_path,
    estimate,
    growth_steps,
    job_graph,
    measured_rate,
    ranks_for,
    run_cost,
    schedule,
    stage_rates,
)
from workflow.scan import max_rounds
from analysis.core.params import validate

ROOT = Path(__file__).resolve().parents[1]


def make(*args, build, env_extra=None):
    seed_plugin(build)  # the project's compiled plugin, not compiled again per test
    env = {k: v for k, v in os.environ.items() if not k.startswith("MAKE")} | (env_extra or {})
    return subprocess.run(
        ["make", "--no-print-directory", f"BUILD={build}", *args],
        cwd=ROOT,
        capture_output=True,
        text=True,
        env=env,
        timeout=600,
    )


@pytest.fixture
def fake_bench(tmp_path):
    """A bench.json with the fields the estimate reads (rates are inputs here, not claims)."""
    path = tmp_path / "bench.json"
    path.write_text(
        json.dumps(
            {
                "scaling": {
                    "points": [
                        {"N": 32768, "ranks": 1, "md_rate": 1.0e7, "pair": "disk"},
                        {"N": 32768, "ranks": 2, "md_rate": 1.8e7, "pair": "disk"},
                        {"N": 32768, "ranks": 2, "md_rate": 0.45e7, "pair": "granular"},
                    ]
                }
            }
        )
    )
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


def test_growths_and_relaxations_cost_their_own_measured_rates(fake_bench):
    """A bench with whole runs of both stages (section 1) gives each stage its own rate, the
    2-rank efficiency still from the scaling points; without them both take the MD rate."""
    bench = json.loads(fake_bench.read_text())
    assert stage_rates(bench, "disk") == {
        "growth": 1.0e7,
        "relaxation": 1.0e7,
        "efficiency_2_ranks": 0.9,
        "source": "MD loops at N = 32768 on 1 rank (make bench, section 5); 2-rank efficiency at N = 32768 (section 5)",
    }
    bench["md_throughput"] = {
        "N": 4096,
        "phi": 0.85,
        "growth_project": {"whole_run_rate": 4e7, "ranks": 1},
        "relax_project": {"whole_run_rate": 1.5e7, "ranks": 1},
    }
    rates = stage_rates(bench, "disk")
    assert (rates["growth"], rates["relaxation"], rates["efficiency_2_ranks"]) == (4e7, 1.5e7, 0.9)
    growth = "c/rho-1.4/branch-k/seed-1/growth/run.json"
    nodes = [
        {"kind": "growth", "target": growth, "after": None, "values": _values("1.4", 1, "0.86")},
        {
            "kind": "run",
            "target": "c/rho-1.4/branch-k/phi-0.86/seed-1/result.json",
            "after": growth,
            "values": _values("1.4", 1, "0.86"),
        },
    ]
    jobs, _ = job_graph(_graph("yes", nodes), BASE, bench, 50.0, 32)
    assert jobs[0].seconds[0] == pytest.approx(jobs[0].atom_steps[0] / 4e7)
    assert jobs[1].seconds[0] == pytest.approx(jobs[1].atom_steps[0] / 1.5e7)


@pytest.mark.lammps
def test_growth_steps_equal_the_template_s(tiny_run):
    record = json.loads((tiny_run / "run.json").read_text())
    params = record["params"]
    assert growth_steps(params) == record["status"]["n_grow"]
    assert run_cost(params, relax_t=0.0) == params["N"] * record["status"]["n_grow"]


def test_ranks_follow_the_system_size():
    assert ranks_for(1024, 32) == 1 and ranks_for(32768, 32) == 8 and ranks_for(10**7, 32) == 32


@pytest.mark.slow
def test_paper_preset_job_scripts(tmp_path, fake_bench):
    # the paper's protocol to the letter (a growth per run; the preset shares its growths)
    proc = make(
        "slurm",
        "PRESET=paper",
        "RHOS=1.4 2.0",
        "BRANCH=no",
        f"BENCH_JSON={fake_bench}",
        "RELAX_MODEL=none",
        "BENCH_MPI=none",  # RELAX_T = 1000 t_u assumed; and
        build=tmp_path,
    )  # the fake bench's 2-rank efficiency
    assert proc.returncode == 0, proc.stdout + proc.stderr
    (script,) = tmp_path.glob("paper-*/slurm/runs-np8.sbatch")
    text = script.read_text()
    subprocess.run(["bash", "-n", str(script)], check=True)  # syntax
    sbatch = dict(re.findall(r"^#SBATCH --([a-z-]+)=(\S+)", text, re.M))
    assert sbatch["ntasks"] == "8" and sbatch["nodes"] == "1"
    targets = (script.with_suffix(".targets")).read_text().split()
    assert len(targets) == 20 and sbatch["array"] == "0-19"
    hours, minutes, seconds = (int(v) for v in sbatch["time"].split(":"))
    # the longest run: growth to phi = 0.9 plus 1000 t_u of relaxation at rho = 2.0 (the
    # smaller disks set a shorter time step), 8 ranks at 90 % efficiency each
    longest = max(
        run_cost(validate({"rho": rho, "phi": 0.9, "N": 32768, "phi0": 0.30, "gr": 1e-4, "tmax": 1e5}), 1000.0)
        for rho in (1.4, 2.0)
    )
    expected = 1.5 * longest / (1.0e7 * 8 * 0.9)
    assert abs(hours * 3600 + minutes * 60 + seconds - min(expected, 48 * 3600)) < 2
    # the command each task runs exists: make knows the target with these variables
    command = re.search(r'^make --no-print-directory "\$target" (.*) NP=', text, re.M).group(1)
    dry = subprocess.run(
        f"make -n {targets[0]} {command} BUILD={tmp_path}", shell=True, cwd=ROOT, capture_output=True, text=True
    )
    assert dry.returncode == 0 and "workflow.run" in dry.stdout, dry.stderr
    estimate = make("estimate", "PRESET=paper", "RHOS=1.4 2.0", "BRANCH=no", f"BENCH_JSON={fake_bench}", build=tmp_path)
    assert re.search(r"^costed BRANCH=no \(command line\): every run grows its own", estimate.stdout, re.M), (
        estimate.stdout
    )
    assert re.search(r"^1 jobs \(20 tasks\), .* core-hours", estimate.stdout, re.M), estimate.stdout
    assert re.search(r"^critical path .* wall time on 64 cores", estimate.stdout, re.M)
    # by default the committed model of the measured relaxation lengths, said so, and the
    # committed section-7 efficiency (results/bench/mpi/) where the bench has none
    assert "relaxation lengths to K/U < 1e-6 from the measured model" in estimate.stdout
    assert "over 1 t_u (section 7, median of 3 runs)" in estimate.stdout, estimate.stdout
    # the preset's own mode: shared growths, said so, one growth job per size ratio and seed
    shared = make("estimate", "PRESET=paper", "RHOS=1.4 2.0", f"BENCH_JSON={fake_bench}", build=tmp_path)
    assert re.search(r"^costed BRANCH=yes \(preset paper\): one growth per size ratio", shared.stdout, re.M), (
        shared.stdout
    )
    assert re.search(r"^4 jobs \(22 tasks\)", shared.stdout, re.M), shared.stdout
    missing = make("estimate", "PRESET=paper", f"BENCH_JSON={fake_bench}", "RELAX_MODEL=no-such.json", build=tmp_path)
    assert missing.returncode != 0 and "RELAX_MODEL = no-such.json: no such file" in missing.stderr


@pytest.mark.slow
def test_array_tasks_run_a_campaign_that_make_report_collects(tmp_path, fake_bench):
    """Run the generated array script as SLURM would (one task after the other)."""
    args = ("PRESET=smoke", "RHOS=1.4", "SEEDS=1", "PHIS=0.84 0.88")
    proc = make("slurm", *args, f"BENCH_JSON={fake_bench}", build=tmp_path)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    (script,) = tmp_path.glob("smoke-*/slurm/runs-np1.sbatch")
    n_tasks = len(script.with_suffix(".targets").read_text().split())
    for task in range(n_tasks):
        env = dict(os.environ, SLURM_ARRAY_TASK_ID=str(task), SLURM_NTASKS="1")
        env = {k: v for k, v in env.items() if not k.startswith("MAKE")}
        run = subprocess.run(["bash", str(script)], env=env, capture_output=True, text=True, timeout=600)
        assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-2000:]
    assert len(list(tmp_path.glob("smoke-*/rho-1.4/phi-*/seed-1/result.json"))) == 2
    collect = make("rhos", *args, build=tmp_path)
    assert collect.returncode == 0 and "workflow.run" not in collect.stdout, collect.stdout


def test_estimate_of_a_sweep_costs_each_point_at_its_own_size(tmp_path, fake_bench):
    """make estimate SWEEP=...: the N of every job is its folder's, not the campaign's."""

    def steps(*args):
        proc = make(
            "estimate", "PRESET=paper", "RHOS=1.4", "BRANCH=no", f"BENCH_JSON={fake_bench}", *args, build=tmp_path
        )
        assert proc.returncode == 0, proc.stderr
        jobs, atom_steps = re.search(r"^\d+ jobs \((\d+) tasks\), (\S+) atom-steps", proc.stdout, re.M).groups()
        return int(jobs), float(atom_steps)

    small, large = steps("N=8192"), steps("N=32768")
    swept = steps("SWEEP=N=8192,32768")
    assert swept[0] == small[0] + large[0] == 20
    assert swept[1] == pytest.approx(small[1] + large[1], rel=1e-3)


def _graph(mode, nodes, ways=1, offsets=(1, 3)):
    return {"campaign": "c", "mode": mode, "ways": ways, "offsets": list(offsets), "nodes": nodes}


BASE = {"N": 4096, "phi0": 0.4, "gr": 1e-2, "tmax": 100.0}


def _values(rho, seed, phi):
    return {"rho": rho, "seed": seed, "phi": phi}


def test_shared_growths_start_their_branches_when_they_end(fake_bench):
    """BRANCH=yes: a growth job, then one array of its relaxations waiting for it."""
    nodes = []
    for seed in (1, 2):
        growth = f"c/rho-1.4/branch-k/seed-{seed}/growth/run.json"
        nodes.append({"kind": "growth", "target": growth, "after": None, "values": _values("1.4", seed, "0.86")})
        nodes += [
            {
                "kind": "run",
                "target": f"c/rho-1.4/branch-k/phi-{phi}/seed-{seed}/result.json",
                "after": growth,
                "values": _values("1.4", seed, phi),
            }
            for phi in ("0.85", "0.86")
        ]
    bench = json.loads(fake_bench.read_text())
    jobs, _ = job_graph(_graph("yes", nodes), BASE, bench, 50.0, 32)
    assert [j.kind for j in jobs] == ["growth", "runs", "growth", "runs"]
    assert jobs[1].after == [jobs[0].name] and len(jobs[1].targets) == 2
    p = validate(BASE | _values("1.4", 1, "0.86"))
    assert jobs[0].atom_steps == [p["N"] * growth_steps(p)]  # the growth to the last branch
    assert jobs[1].atom_steps[0] == run_cost(p, 50.0) - jobs[0].atom_steps[0]


@pytest.mark.parametrize("ways", [1, 3])
def test_a_scan_is_a_chain_of_rounds_of_side_by_side_relaxations(fake_bench, ways):
    growth = "c/rho-1.4/scan-k/seed-1/growth/run.json"
    nodes = [
        {"kind": "growth", "target": growth, "after": None, "values": _values("1.4", 1, "0.88")},
        {
            "kind": "scan",
            "target": "c/rho-1.4/scan-k/seed-1/scan.json",
            "after": growth,
            "values": _values("1.4", 1, "0.88"),
            "grid": 40,
            "always": 2,
        },
    ]
    jobs, _ = job_graph(_graph("scan", nodes, ways), BASE, json.loads(fake_bench.read_text()), 50.0, 32)
    rounds = max_rounds(40, ways)
    assert [j.kind for j in jobs] == ["growth"] + ["round"] * rounds + ["above", "record"]
    assert all(j.after == [k.name] for k, j in zip(jobs, jobs[1:]))  # a chain
    assert all(len(j.targets) == ways and j.task_var for j in jobs if j.kind == "round")
    assert [j.make_vars for j in jobs[1:-1]] == [f"SCAN_ROUND={r}" for r in range(1, rounds + 2)]
    assert len(jobs[-2].targets) == 2 + 2  # offsets 1 3 and the two far branches
    length, chain = critical_path(jobs)
    assert chain == [j.name for j in jobs]
    assert length == pytest.approx(sum(j.longest for j in jobs))
    assert schedule(jobs, 64) == pytest.approx(length)  # a chain takes its length on any cores


def _job(name, seconds, ranks=1, after=()):
    return Job(name, "runs", [name] * len(seconds), ranks, list(seconds), [0] * len(seconds), after=list(after))


def test_core_hours_are_ranks_times_wall_time_summed_over_the_tasks():
    # by hand: 2 ranks x (1 h + 0.5 h) + 4 ranks x 0.25 h + 1 rank x 2 h = 3 + 1 + 2 = 6
    jobs = [_job("a", [3600, 1800], ranks=2), _job("b", [900], ranks=4), _job("c", [7200])]
    assert core_hours(jobs) == pytest.approx(6.0, rel=1e-12)


def test_a_multi_rank_campaign_costs_its_atom_steps_at_the_one_rank_rate_over_the_efficiency(fake_bench):
    """BRANCH = no at N = 8192 (2 ranks) and 16384 (4 ranks, ATOMS_PER_RANK = 4096): a task on
    r ranks runs at r x 0.9 x 1e7 atom-steps/s (the bench's rate and 2-rank efficiency), so
    its wall time is steps / (0.9e7 r) and its core time steps / 0.9e7, whatever r."""
    nodes = [
        {
            "kind": "run",
            "target": f"c/rho-1.4/N{n}/phi-0.86/seed-1/result.json",
            "after": None,
            "values": {"N": n} | _values("1.4", 1, "0.86"),
        }
        for n in (8192, 16384)
    ]
    est, jobs = estimate(_graph("no", nodes), BASE, json.loads(fake_bench.read_text()), 50.0, 32, 64)
    assert sorted(j["ranks"] for j in est["jobs"]) == [2, 4]
    for j in est["jobs"]:
        assert j["longest_seconds"] == pytest.approx(j["atom_steps"] / (0.9e7 * j["ranks"]), rel=1e-12)
    assert est["core_hours"] == pytest.approx(est["atom_steps"] / 0.9e7 / 3600, rel=1e-12)


def test_the_schedule_keeps_to_the_cores_and_the_order():
    # independent tasks: 4 of 1 h on 2 cores take 2 h, on 4 cores 1 h
    assert schedule([_job("a", [1.0] * 4)], 2) == pytest.approx(2.0)
    assert schedule([_job("a", [1.0] * 4)], 4) == pytest.approx(1.0)
    # a 2-rank task and two 1-rank ones on 2 cores: nothing runs beside the 2-rank one
    assert schedule([_job("a", [1.0], ranks=2), _job("b", [1.0, 1.0])], 2) == pytest.approx(2.0)
    # the longest chain first: b (3 h then c 3 h) before the short independent tasks
    jobs = [_job("a", [1.0, 1.0]), _job("b", [3.0]), _job("c", [3.0], after=["b"])]
    assert critical_path(jobs) == (6.0, ["b", "c"])
    assert schedule(jobs, 2) == pytest.approx(6.0)
    assert schedule(jobs, 1) == pytest.approx(8.0)  # one core: the sum
    with pytest.raises(ValueError, match="CORES = 1 in nodes of 1: .* needs 2 ranks"):
        schedule([_job("a", [1.0], ranks=2)], 1)
    # a job waits for every task of the jobs before it, the longest included
    assert schedule([_job("a", [1.0, 3.0]), _job("b", [1.0], after=["a"])], 4) == pytest.approx(4.0)
    # a task runs on one node: three 20-rank tasks on 2 nodes of 32 cores take two rounds
    three = [_job("a", [1.0] * 3, ranks=20)]
    assert schedule(three, 64) == pytest.approx(1.0)  # one node of 64
    assert schedule(three, 64, cores_per_node=32) == pytest.approx(2.0)
    with pytest.raises(ValueError, match="needs 40 ranks on one node"):
        schedule([_job("a", [1.0], ranks=40)], 64, cores_per_node=32)


def test_job_setup_and_campaign_variables_reach_the_scripts_as_written(tmp_path, fake_bench):
    setup = 'export TAG="a b"; echo "$HOME" # a comment'
    proc = make(
        "slurm",
        "PRESET=smoke",
        "RHOS=1.4",
        "PHIS=0.84",
        f"SLURM_SETUP={setup}",
        "ACCOUNT=proj1",
        f"BENCH_JSON={fake_bench}",
        build=tmp_path,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    (script,) = tmp_path.glob("smoke-*/slurm/runs-np1.sbatch")
    text = script.read_text()
    lines = text.splitlines()
    assert setup in lines and lines.index(setup) < lines.index("set -euo pipefail")
    assert "#SBATCH --account=proj1" in lines
    subprocess.run(["bash", "-n", str(script)], check=True)
    submit = script.with_name("submit.sh")
    subprocess.run(["bash", "-n", str(submit)], check=True)
    assert "--hold" in submit.read_text() and "scontrol release" in submit.read_text()


MODEL = {
    "a": 2.0,
    "b": -0.5,
    "c": 0.25,
    "dphi_ref": 1e-3,
    "N_ref": 1024,
    "dphi_min": 1e-4,
    "unjammed_t": 5.0,
    "sizes": [256, 1024],
    "scatter_decades": 0.2,
}


def test_the_early_stop_model_shortens_only_relaxations_with_its_own_u_plateau():
    """A campaign with U_PLATEAU equal to the replayed tolerance takes the shorter of the two
    models (the early stop's, fitted separately, may lie above the full one somewhere); with
    another U_PLATEAU, or none, the full model."""
    from workflow.cluster import RelaxationLengths

    early = {"rtol": 1e-3, "model": MODEL | {"a": 1.5, "b": -1.5}}
    lengths = RelaxationLengths(50.0, MODEL, early)
    base = BASE | {"tmax": 1e4}
    p = validate(base | _values("1.4", 1, "0.86"))
    stopped = validate(base | {"u_plateau": 1e-3} | _values("1.4", 1, "0.86"))
    other = validate(base | {"u_plateau": 1e-4} | _values("1.4", 1, "0.86"))
    # at delta phi = 1e-3 the early model gives 10^1.5 t_u against 10^2, both times sqrt(2)
    assert lengths.jammed(stopped, 1e-3) == pytest.approx(10**1.5 * 2**0.5)
    assert lengths.jammed(p, 1e-3) == lengths.jammed(other, 1e-3) == pytest.approx(100 * 2**0.5)
    # at delta phi = 1e-4 the early model (steeper) lies above the full one: the full one
    assert lengths.jammed(stopped, 1e-4) == lengths.jammed(p, 1e-4)
    assert "early stop" in lengths.describe(stopped) and "upper bound" in lengths.describe(other)


def test_measured_relaxation_lengths_replace_the_assumed_one(fake_bench):
    """With the model of analysis.campaign.relaxation_lengths, every relaxation lasts what the model
    gives at its expected delta phi (capped at TMAX); without it, RELAX_T."""
    from workflow.cluster import RelaxationLengths, relax_cost

    lengths = RelaxationLengths(50.0, MODEL)
    base = BASE | {"tmax": 1e4}
    p = validate(base | _values("1.4", 1, "0.86"))
    # 100 t_u at delta phi = 1e-3 and N = 1024; N = 4096 is 4^0.25 = sqrt(2) longer
    assert lengths.jammed(p, 1e-3) == pytest.approx(100 * 2**0.5)
    assert lengths.jammed(p, 1e-5) == lengths.jammed(p, 1e-4)  # below dphi_min: its value
    assert lengths.jammed(validate(base | {"tmax": 50.0} | _values("1.4", 1, "0.86")), 1e-3) == 50.0
    assert lengths.run(p, 0.87) == 5.0  # below its expected phi_c: unjammed
    assert RelaxationLengths(50.0).run(p, 0.85) == 50.0
    growth = "c/rho-1.4/scan-k/seed-1/growth/run.json"
    nodes = [
        {"kind": "growth", "target": growth, "after": None, "values": _values("1.4", 1, "0.88")},
        {
            "kind": "scan",
            "target": "c/rho-1.4/scan-k/seed-1/scan.json",
            "after": growth,
            "values": _values("1.4", 1, "0.88"),
            "grid": 17,
            "always": 1,
            "window": [0.84, 0.844],
            "step": 2.5e-4,
            "far": [0.854],
        },
    ]
    jobs, _ = job_graph(_graph("scan", nodes), base, json.loads(fake_bench.read_text()), lengths, 32)
    rounds = [j for j in jobs if j.kind == "round"]
    # round r probes at |delta phi| = 0.004 / 2^(r + 1), jammed or not with equal odds
    for r, job in enumerate(rounds, 1):
        t = 0.5 * (lengths.jammed(p, 0.004 / 2 ** (r + 1)) + 5.0)
        assert job.atom_steps == [relax_cost(p, t)]
    above = next(j for j in jobs if j.kind == "above")
    expected = [lengths.jammed(p, 1.5 * 2.5e-4), lengths.jammed(p, 3.5 * 2.5e-4), lengths.jammed(p, 0.854 - 0.842)]
    assert above.atom_steps == [relax_cost(p, t) for t in expected]
    assert "measured model" in lengths.describe()


def test_the_model_error_of_a_sum_of_relaxations():
    """n equal relaxations: the relative error of their sum is that of one over sqrt(n); a
    measured sum inside two of them agrees, outside does not; growth must match exactly."""
    import math

    from workflow.cluster import check_estimate

    est = {
        "atom_steps_growth": 1e9,
        "atom_steps_relaxation": 4e9,
        "core_hours": 1.0,
        "relaxation_atom_steps": [1e9] * 4,
    }
    s2 = (0.3 * math.log(10)) ** 2
    one = math.sqrt((math.exp(s2) - 1) * math.exp(s2))
    cost = {
        "atom_steps_growth": 1e9,
        "atom_steps_relaxation": 4e9 * (1 + 1.9 * one / 2),
        "core_seconds": 3600.0,
        "relaxations": 4,
    }
    check = check_estimate(est, cost, 0.3)
    assert check["relaxation_rel_error"] == pytest.approx(one / 2)
    assert check["growth_ok"] and check["relaxation_ok"]
    assert not check_estimate(est, cost | {"atom_steps_relaxation": 4e9 * (1 + 2.1 * one / 2)}, 0.3)["relaxation_ok"]
    assert not check_estimate(est, cost | {"atom_steps_growth": 1.01e9}, 0.3)["growth_ok"]
    assert check_estimate(est, cost, None)["relaxation_ok"] is None  # RELAX_T: no error


#: A small campaign the relaxation-length model was not fitted on (seed 7; the model's runs
#: are seeds 1-3), at the quick preset's physics and an N the model spans: one scan of 11
#: branches, 4 rounds of bisection, 2 points above phi_c and 2 far ones.
SMALL = (
    "PRESET=quick",
    "N=256",
    "RHOS=1.4",
    "SEEDS=7",
    "SCAN_1.4=0.838 0.848",
    "SCAN_STEP=1e-3",
    "SCAN_FAR=0.01 0.03",
    "SCAN_OFFSETS=1 3",
    "SCAN_DPHI=1e-4 1e-3 1e-2",
    "PHI_TOL=1e-5",
)
#: What that campaign cost, run by run: its records as ``make campaign SMALL JOBS=1`` wrote
#: them (tests/tools/cost_records.py; re-made by running it and storing its folder's records
#: with ``python -m tests.tools.cost_records CAMPAIGN tests/data/estimate_small_campaign.json``).
SMALL_RECORDS = Path(__file__).parent / "data" / "estimate_small_campaign.json"


def test_the_estimate_of_a_small_campaign_matches_what_it_cost(tmp_path):
    """make estimate-check on the records of a real campaign (SMALL): its growths cost what
    the estimate says to the step, its relaxations within the model's error
    (results/relaxation/model.json), and the estimate counts at least as many relaxations as
    the scan made (every round)."""
    from tests.tools.cost_records import materialise

    where = make("print-campaign", *(a for a in SMALL if not a.startswith("RHOS=")), build=tmp_path)
    assert where.returncode == 0, where.stderr[-2000:]
    materialise(SMALL_RECORDS, Path(where.stdout.strip().splitlines()[-1]))
    proc = make("estimate-check", *SMALL, "CORES=2", build=tmp_path)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    (record,) = tmp_path.glob("quick-*/estimate-check.json")
    rec = json.loads(record.read_text())
    check, measured = rec["check"], rec["measured"]
    assert measured["growths"] == 1 and measured["relaxations"] >= 5 and not measured["failed"]
    assert check["growth_ok"], check
    assert 0 < check["relaxation_rel_error"] < 0.5, check  # a check that can fail
    assert check["relaxation_ok"], (check, proc.stdout)
    assert check["relaxations_measured"] <= check["relaxations_estimated"]
    assert "relaxation atom-steps: measured / estimated" in proc.stdout
    assert rec["estimate"]["relaxation_model"]["sizes"], "the measured model was used"


def test_the_two_rank_efficiency_of_section_7_replaces_section_5_s(fake_bench):
    """Section 7 (t >= 1 t_u: MPI's start-up not counted as running cost) over section 5's
    short run: the bench's own record first, else the median of the joined records; a
    granular campaign keeps its own section-5 figure (section 7 measures disk/hooke)."""
    from workflow.cluster import two_rank_efficiency

    bench = json.loads(fake_bench.read_text())
    assert stage_rates(bench, "disk")["efficiency_2_ranks"] == pytest.approx(0.9)
    assert two_rank_efficiency(bench) is None
    rec = {"N": 32768, "tmax": 1.0}
    joined = bench | {"mpi_records": [rec | {"efficiency_2_ranks": e} for e in (1.06, 0.84, 0.70)]}
    rates = stage_rates(joined, "disk")
    assert rates["efficiency_2_ranks"] == pytest.approx(0.84)  # the median
    assert "section 7, median of 3 runs" in rates["source"]
    own = joined | {"mpi_ceiling": rec | {"efficiency_2_ranks": 0.5}}
    assert stage_rates(own, "disk")["efficiency_2_ranks"] == pytest.approx(0.5)
    assert two_rank_efficiency(joined | {"mpi_records": [rec | {"efficiency_2_ranks": 1.2}]})[0] == 1.0
    granular = stage_rates(joined, "granular")["efficiency_2_ranks"]
    assert granular == pytest.approx(0.9) and "section 5" in stage_rates(joined, "granular")["source"]
