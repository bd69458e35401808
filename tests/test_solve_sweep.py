"""`spirob-olr solve` as a Hydra app: `--multirun` sweeps (Hydra's grammar, the joblib launcher, their own
directory, one job directory, summary row and nested MLflow run per job; a bad job stops the whole sweep before
any work), the pipeline's setting names, and the trained warm start as the start point."""

import csv
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml
from mlflow.tracking import MlflowClient

from spirob_olr.cli import EXIT_BAD_INPUT, EXIT_NO_SUCCESS, check_solve_inputs, load_config, solve_jobs

ROOT = Path(__file__).resolve().parents[1]


def _solve(*args):
    return subprocess.run([sys.executable, "-m", "spirob_olr.cli", "solve", *args], capture_output=True, text=True,
                          cwd=ROOT, timeout=120)


def test_a_two_job_sweep_writes_one_directory_and_one_summary_row_per_job(tmp_path):
    """Two rollouts per job cannot grasp: both jobs run, each into its own directory of the sweep's own
    directory (beside solve.out, not in it), and the sweep exits 3; MLflow holds the sweep and its jobs."""
    store = tmp_path / "mlflow.db"
    run = _solve("--multirun", f"solve.out={tmp_path / 'solve'}", "seed=0,1", "budget=2", "parallel.n_jobs=2",
                 "parallel.nthread=1", f"tracking.store={store}")
    assert run.returncode == EXIT_NO_SUCCESS, run.stderr[-3000:]
    assert "sweep: 0/2 jobs with a verified success" in run.stdout
    assert "Joblib.Parallel(n_jobs=2," in run.stdout + run.stderr  # the launcher's own log line
    assert not (tmp_path / "solve").exists()  # single runs' directory: untouched
    (out,) = (tmp_path / "solve_sweep").iterdir()  # solve_sweep/<date>_<time>
    jobs = sorted(p for p in out.iterdir() if p.is_dir())
    assert [p.name for p in jobs] == ["0", "1"]
    for seed, job in enumerate(jobs):
        assert f"seed={seed}" in yaml.safe_load((job / ".hydra" / "overrides.yaml").read_text())
        assert json.loads((job / "solution.json").read_text())["evaluations"] == 2
        assert not list(job.glob("*.log"))  # nothing logs through `logging`: no empty solve.log
    rows = json.loads((out / "sweep_summary.json").read_text())
    with open(out / "sweep_summary.csv", newline="") as f:
        table = list(csv.DictReader(f))
    assert [r["job"] for r in rows] == [0, 1] and [r["job"] for r in table] == ["0", "1"]
    for seed, (row, line) in enumerate(zip(rows, table)):
        assert set(row) == {"job", "overrides", "condition_id", "success", "evaluations", "cost", "best_cost", "dir"}
        assert f"seed={seed}" in row["overrides"] and "optimizer.budget=2" in row["overrides"]
        assert row["success"] is False and row["evaluations"] == 2 and row["best_cost"] > 0
        assert row["cost"] == json.loads((jobs[seed] / "solution.json").read_text())["cost"]
        assert Path(row["dir"]) == jobs[seed]
        assert line["overrides"] == row["overrides"] and float(line["best_cost"]) == row["best_cost"]
    client = MlflowClient(f"sqlite:///{store}")
    experiment = client.get_experiment_by_name("spirob-olr-solve")
    (sweep,) = client.search_runs([experiment.experiment_id], f"attributes.run_name = 'sweep {out.name}'")
    assert sweep.info.status == "FINISHED" and sweep.data.metrics == {"jobs": 2.0, "successes": 0.0}
    children = client.search_runs([experiment.experiment_id], f"tags.mlflow.parentRunId = '{sweep.info.run_id}'")
    by_job = {int(c.data.tags["job"]): c for c in children}
    assert sorted(by_job) == [0, 1]
    for seed, child in by_job.items():
        solution = json.loads((jobs[seed] / "solution.json").read_text())
        assert child.data.params["seed"] == str(seed) and child.data.metrics["evaluations"] == 2
        assert child.data.metrics["cost"] == solution["cost"] and child.data.metrics["success"] == 0.0
        assert json.loads(Path(client.download_artifacts(child.info.run_id, "solution.json")).read_text()) == solution


def test_out_names_the_sweep_directory_of_a_multirun(tmp_path):
    run = _solve("hydra.mode=MULTIRUN", "--out", str(tmp_path / "mine"), "--cfg", "hydra")  # as --multirun does
    assert run.returncode == 0, run.stderr[-2000:]
    assert yaml.safe_load(run.stdout)["hydra"]["sweep"]["dir"] == str(tmp_path / "mine")


def test_a_sweep_with_one_bad_job_fails_before_any_work(tmp_path):
    out = tmp_path / "sweep"
    run = _solve("--multirun", "--out", str(out), "object.x=-0.12,2.0", "budget=2")
    assert run.returncode == EXIT_BAD_INPUT and run.stderr.count("\n") == 1, run.stderr
    assert "object.x (solve.x_m)=2.0 m: outside the workspace" in run.stderr
    assert not out.exists()


def test_the_sweep_expands_as_hydra_does_and_hydra_overrides_go_to_every_job():
    jobs = solve_jobs(["setting=grasp,throw90", "seed=range(2)", "hydra.launcher.n_jobs=1"], multirun=True)
    assert jobs == [["hydra.launcher.n_jobs=1", "setting=grasp", "seed=0"],
                    ["hydra.launcher.n_jobs=1", "setting=grasp", "seed=1"],
                    ["hydra.launcher.n_jobs=1", "setting=throw90", "seed=0"],
                    ["hydra.launcher.n_jobs=1", "setting=throw90", "seed=1"]]
    assert solve_jobs(["seed=1"], multirun=False) == [["seed=1"]]


def test_setting_names_one_of_the_pipelines_task_settings():
    """`setting=` takes the names of `settings` in conf/config.yaml, with their direction and v_min."""
    _, throw = check_solve_inputs(load_config(["setting=throw45", "solve.x_m=0.05", "solve.z_m=0.3"],
                                              str(ROOT / "conf"), "solve"))
    assert throw.is_throw and throw.direction_deg == pytest.approx(45.0) and throw.v_min_mps == 0.32
    assert (throw.object_x_m, throw.object_z_m) == (0.05, 0.3)
    _, grasp = check_solve_inputs(load_config([], str(ROOT / "conf"), "solve"))
    assert not grasp.is_throw


@pytest.mark.skipif(not (ROOT / "models" / "warmstart" / "weights.safetensors").is_file(), reason="no trained model")
def test_warm_start_starts_from_the_models_proposal(tmp_path):
    """With one rollout the kept p is the start: the MLP's proposal for the condition, not the neutral p."""
    from spirob_olr.actuation import neutral_p
    from spirob_olr.pipeline.warmstart import load_warm_start

    run = _solve("--out", str(tmp_path), "warm_start=models/warmstart", "model.start=mlp",
                 "budget=1", "parallel.nthread=2", f"tracking.store={tmp_path / 'mlflow.db'}")
    assert run.returncode in (0, EXIT_NO_SUCCESS), run.stderr[-3000:]
    p = json.loads((tmp_path / "solution.json").read_text())["p"]
    _, condition = check_solve_inputs(load_config([], str(ROOT / "conf"), "solve"))
    proposal = load_warm_start(ROOT / "models" / "warmstart").propose([condition], "mlp")[0]
    np.testing.assert_allclose(p, proposal, rtol=1e-6)
    assert not np.allclose(p, neutral_p())
