"""The benchmarks are Hydra apps (benchmarks/report_io.benchmark_main on conf/benchmark/<name>.yaml): each
composes the pipeline's config plus its `benchmark` options; --multirun sweeps with the basic launcher; a bad
option fails with one line naming the key before any work; a report goes to benchmark.report_dir."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from spirob_olr.cli import EXIT_BAD_INPUT

ROOT = Path(__file__).resolve().parents[1]
BENCHMARKS = sorted(p.stem for p in (ROOT / "benchmarks").glob("*.py") if p.stem != "report_io")


def _benchmark(name: str, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, str(ROOT / "benchmarks" / f"{name}.py"), *args], capture_output=True,
                          text=True, cwd=ROOT, timeout=120)


def test_every_benchmark_has_its_config():
    assert BENCHMARKS and sorted(p.stem for p in (ROOT / "conf" / "benchmark").glob("*.yaml")
                                 if p.stem != "common") == BENCHMARKS


@pytest.mark.parametrize("name", BENCHMARKS)
def test_cfg_job_composes_the_pipeline_config_and_the_benchmark_options(name):
    run = _benchmark(name, "--cfg", "job")
    assert run.returncode == 0, run.stderr[-3000:]
    cfg = yaml.safe_load(run.stdout)
    own = yaml.safe_load((ROOT / "conf" / "benchmark" / f"{name}.yaml").read_text())["benchmark"]
    assert cfg["benchmark"] == own  # the yaml is the one source of the defaults
    assert {"robot", "sim", "optimizer", "refiners", "settings"} <= set(cfg)  # conf/config.yaml composed


@pytest.mark.parametrize("name, args, named", [
    ("timestep_sensitivity", ["--multirun", "benchmark.samples=1,many"], "benchmark.samples='many'"),  # 2nd job
    ("timestep_sensitivity", ["benchmark.timesteps_s=[0.002,fast]"], "benchmark.timesteps_s='fast'"),
    ("timestep_sensitivity", ["benchmark.sample=3"], "benchmark.sample=3: no such config key"),
    ("timestep_sensitivity", ["--samples", "3"], "--samples"),  # the argparse grammar is gone
    ("timestep_sensitivity", ["benchmark.floor_perturbation=2"], "benchmark.floor_perturbation=2"),
    ("warmstart", ["benchmark.starts=[neutral,oracle]"], "benchmark.starts='oracle'"),
    ("warmstart", ["benchmark.name=../warmstart"], "benchmark.name='../warmstart'"),
    ("solve_rate", ["benchmark.name=a/b"], "benchmark.name='a/b'"),
    ("rollout_speed", ["benchmark.job_budget=many"], "benchmark.job_budget='many'"),
    ("rollout_speed", ["benchmark.job_budget=0"], "benchmark.job_budget=0: allowed: an integer >= 1"),
    ("reproducibility", ["benchmark.per_setting=0"], "benchmark.per_setting=0: allowed: an integer >= 1"),
    ("reproducibility", ["benchmark.settings=[throw90,throw60]"], "'throw60' is not a setting; allowed: a list"),
])
def test_a_bad_option_fails_with_one_line_naming_the_key_before_any_work(tmp_path, name, args, named):
    run = _benchmark(name, *args, f"benchmark.report_dir={tmp_path / 'reports'}",
                     f"hydra.run.dir={tmp_path / 'run'}", f"hydra.sweep.dir={tmp_path / 'sweep'}")
    assert run.returncode == EXIT_BAD_INPUT, run.stderr[-3000:]
    assert len(run.stderr.strip().splitlines()) == 1 and named in run.stderr, run.stderr[-3000:]
    assert not list(tmp_path.iterdir())  # no job ran, not even the first of a sweep


def test_a_two_job_sweep_runs_each_job_and_writes_the_report(tmp_path, monkeypatch):
    """timestep_sensitivity at its smallest (2 random p, one dt, 0.2 s horizon), swept over the configured timestep;
    off a terminal each job reports its progress on stderr (spirob_olr.progress.ProgressLog)."""
    monkeypatch.delenv("SPIROB_OLR_QUIET", raising=False)
    reports, sweep = tmp_path / "reports", tmp_path / "sweep"
    run = _benchmark("timestep_sensitivity", "--multirun", "benchmark.samples=2", "benchmark.timesteps_s=[0.002]",
                     "horizon_s=0.2", f"benchmark.report_dir={reports}", f"hydra.sweep.dir={sweep}",
                     "sim.timestep_s=0.002,0.003")
    assert run.returncode == 0, run.stderr[-3000:]
    assert run.stdout.count("dt 2.00 ms vs dt/4") == 2
    assert run.stderr.count("timestep_sensitivity (condition batches): 1/18 done, 0 successes") == 2
    assert run.stderr.count("timestep_sensitivity (condition batches): 18/18 done") == 2  # one line per batch
    assert sorted(p.name for p in sweep.iterdir() if p.is_dir()) == ["0", "1"]
    report = json.loads((reports / "timestep_sensitivity.json").read_text())
    assert report["timestep_s"] == 0.003 and "sim.timestep_s=0.003" in report["overrides"]  # the last job's
    assert [r["dt_ms"] for r in report["rows"]] == [2.0]
    assert (reports / "timestep_sensitivity.md").is_file() and (tmp_path / "reports.md").is_file()


def _record_size(tmp_path: Path, *args: str) -> dict:
    run = _benchmark("record_size", f"benchmark.report_dir={tmp_path}", f"hydra.run.dir={tmp_path / 'run'}", *args)
    assert run.returncode == 0, run.stderr[-3000:]
    return {r["kind"]: r for r in json.loads((tmp_path / "record_size.json").read_text())["rows"]}


def test_record_size_measures_the_committed_records_and_scales_them_to_the_paper_profile(tmp_path):
    rows = _record_size(tmp_path / "a")
    refine = sorted((ROOT / "results" / "refine_eval").glob("*/cmaes/*.json"))
    assert rows["refine_eval"]["measured"] == len(refine) > 0
    assert rows["refine_eval"]["MB"] == pytest.approx(sum(p.stat().st_size for p in refine) / 1e6)
    assert rows["refine_eval"]["paper: count"] == 500 + 3 * 100  # conf/profile/paper.yaml
    assert rows["experts"]["paper: count"] == 84 + 3 * 10
    # without kept videos the estimate drops by exactly their share
    no_video = _record_size(tmp_path / "b", "hardware.video.keep_per_setting=0")
    assert no_video["hardware trial (videos)"]["paper: MB"] == 0
    assert no_video["refine_eval"]["paper: MB"] == rows["refine_eval"]["paper: MB"]


@pytest.mark.slow
def test_rollout_speed_times_a_refinement_job_beside_the_batches(tmp_path):
    """rollout_speed at its smallest (batches of 2, one repeat, a refinement job of at most 32 rollouts): the job
    row's serial and threaded records agree, its profile pass ran the same mujoco.rollout calls as the timed runs
    (else the benchmark fails), and every row has every column (None where a row does not measure it)."""
    reports = tmp_path / "reports"
    run = _benchmark("rollout_speed", "benchmark.batches=[2]", "benchmark.repeats=1", "benchmark.job_budget=32",
                     "benchmark.job_repeats=1", f"benchmark.report_dir={reports}", f"hydra.run.dir={tmp_path / 'run'}")
    assert run.returncode == 0, run.stderr[-3000:]
    assert "load-robust (eff_cpu), of a refinement job" in run.stdout
    rows = json.loads((reports / "rollout_speed.json").read_text())["rows"]
    assert [(r["model"], r["batch"]) for r in rows] == [("pipeline", 2), ("pipeline", "job"), ("baseline", 2)]
    assert all(list(r) == list(rows[0]) for r in rows)
    batch, job = rows[0], rows[1]
    assert job["identical"] is True and batch["identical"] is True
    assert 1 <= job["job_evaluations"] <= 32 and isinstance(job["job_success"], bool)
    # the start point, at least one generation and the kept solution's re-run; a re-run is one rollout
    assert job["job_calls"] >= 3 and job["job_rollouts_run"] >= job["job_evaluations"] + 1
    assert 0 < job["small_call_fraction"] < 1 and 0 < job["schedule_eff"] <= 1 and 0 < job["python_fraction"] < 1
    assert job["eff_cpu"] > 0 and job["eval_cpu_s"] > 0
    assert job["rollouts_per_cpu_s"] is None and job["engine_over_bare"] is None
    assert batch["job_evaluations"] is None and batch["rollouts_per_cpu_s"] > 0


def test_the_markdown_report_is_rebuilt_from_its_json_with_a_column_for_every_row_key(tmp_path):
    """`python benchmarks/report_io.py DIR` rewrites each <name>.md and the index from the JSON alone; a key only
    some rows have still gets its column ("-" where a row lacks it, an explicit None stays None); a report
    from before the JSON named its script takes the longest benchmark name that prefixes its own."""
    out = tmp_path / "reports"
    out.mkdir()
    report = {"benchmark": "solve_rate_seed7", "commit": "abc1234", "overrides": ["benchmark.seed=7"],
              "run_at_utc": "2026-12-16 21:00", "timestep_s": 0.002, "intro": "Intro.",
              "rows": [{"setting": "grasp", "success": "9/10", "limit": None},
                       {"setting": "throw", "success": "4/5", "limit": None, "speed": 0.5}]}
    (out / "solve_rate_seed7.json").write_text(json.dumps(report))
    run = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "report_io.py"), str(out)], capture_output=True,
                         text=True, cwd=ROOT, timeout=60)
    assert run.returncode == 0, run.stderr[-3000:]
    md = (out / "solve_rate_seed7.md").read_text()
    assert "`python benchmarks/solve_rate.py benchmark.seed=7`" in md
    assert "Commit abc1234, run 2026-12-16 21:00 UTC, configured timestep 2 ms." in md
    assert "| setting | success | limit | speed |" in md
    assert "| grasp | 9/10 | None | - |" in md and "| throw | 4/5 | None | 0.5 |" in md
    assert md in (tmp_path / "reports.md").read_text()


def test_warmstart_targets_compare_the_mlp_with_random_without_a_neutral_row(monkeypatch):
    monkeypatch.syspath_prepend(str(ROOT / "benchmarks"))
    from warmstart import targets

    def row(start, refined, rate, mean):
        return {"setting": "throw45", "start": start, "refined_success": refined, "refined_rate": rate,
                "mean_rollouts_fail_at_budget": mean, "median_rollouts": float("nan"), "direct_success": "0/5",
                "direct_rate": 0.0}

    assert targets([row("random", "1/5", 0.2, 1251), row("mlp", "2/5", 0.4, 1104)]) == [
        "throw45 / mlp: vs random: refined 2/5 vs 1/5, mean rollouts 1104 vs 1251"]
    assert targets([row("random", "1/5", 0.2, 1251)]) == [
        "none judged: the starts include neither the neutral start nor both mlp and random"]
    lines = targets([row("neutral", "0/5", 0.0, 1500), row("random", "1/5", 0.2, 1251), row("mlp", "2/5", 0.4, 1104)])
    assert len(lines) == 1 and lines[0].startswith("throw45 / mlp: median rollouts nan vs neutral nan")
    assert "refined 2/5 vs neutral 0/5 (target >=: met)" in lines[0] and lines[0].endswith("1104 vs 1251")


def test_cocontraction_flags_both_cables_pulled_in_not_one(engine, monkeypatch):
    """report_io.cocontracted: both cables pulled in past taut load both motors to their force limit (the body is
    compressed); pulling one cable bends the body with the other slack."""
    monkeypatch.syspath_prepend(str(ROOT / "benchmarks"))
    from report_io import cocontracted

    nstep = engine.nstep_for(0.5)
    both = np.full((nstep, 2), 1.0)
    one = np.column_stack([np.ones(nstep), np.zeros(nstep)])
    traj = engine.run(np.stack([both, one]), np.array([0.3, 0.0]))  # the object out of reach
    limit = engine.scene.design.tendon_max_force_n
    assert traj.tendon_force[0, -1].min() > 0.75 * limit and traj.tendon_force[1, -1, 1] < 0.1 * limit
    assert cocontracted(traj, limit).tolist() == [True, False]
