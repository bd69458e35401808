"""`spirob-olr` on bad input: one line naming the key, the value and what is allowed, exit 2, before any
work (for a sweep: before any job); no verified success: exit 3; solution.json is strict JSON, its cost the one
printed, and the solve an MLflow run; `simulate` replays a command file through the configured motors."""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

import spirob_olr.cli as cli
from spirob_olr.cli import EXIT_BAD_INPUT, EXIT_NO_SUCCESS, main

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture
def no_engine(monkeypatch):
    """Fail the test if a command gets as far as building the rollout engine."""
    def refuse(cfg):
        raise AssertionError("the engine was built before the input was checked")

    monkeypatch.setattr(cli, "_engine", refuse)


@pytest.mark.parametrize("overrides, expected", [
    (["object.x=2.0", "object.z=2.0"], ["object.x", "2.0", "outside the workspace", "[-0.228, 0.227]"]),
    (["object.x=0.2", "object.z=0.44"], ["object.x, object.z", "(0.2, 0.44)", "reach", "robot.length_m=0.44"]),
    (["object.x=0.0", "object.z=0.2"], ["(0.0, 0.2)", "overlaps the robot at rest"]),
    (["budget=-5"], ["optimizer.budget", "-5", "positive integer"]),
    (["budget=abc"], ["optimizer.budget", "'abc'"]),  # a wrong type or not a positive integer
    (["budget=2.5"], ["optimizer.budget", "2.5"]),
    (["object.x=abc"], ["object.x (solve.x_m)", "'abc'", "Float"]),
    (["setting=foo"], ["setting=foo", "unknown setting", "grasp, throw135, throw45, throw90"]),
    (["task=throw"], ["task=throw", "no such config key", "setting, settings"]),  # one vocabulary: settings
    (["profile=nope"], ["profile=nope", "paper, quick, smoke"]),
    (["optimizer.budgetx=3"], ["optimizer.budgetx=3", "no such config key", "optimizer.budget,"]),
    (["sim.timestep_s=fast"], ["sim.timestep_s", "'fast'", "Float"]),
    (["setting=throw90", "settings.throw90.v_min_mps=-1"], ["settings.throw90", "v_min_mps", ">= 0", "-1.0"]),
    (["--multirun", "seed=0,1", "object.x=-0.12,0.3"], ["object.x (solve.x_m)=0.3", "outside the workspace"]),
    (["success.verify_timestep_divisor=0"], ["success.verify_timestep_divisor", "positive integer", "got 0"]),
    (["--bogus"], ["--bogus", "key=value"]),
    (["warm_start=models/none"], ["warm_start=models/none", "training_pairs.json", "train_warmstart"]),
    (["warm_start=models/warmstart", "method=de"], ["model.start_candidates=8", "method=de", "allowed: 1"]),
    (["method=bobyqa"], ["method=bobyqa", "unknown refiner", "cmaes, de, nelder_mead, spsa, turbo, ws_cmaes"]),
    (["method=ws_cmaes"], ["method=ws_cmaes", "source_x", "allowed: cmaes, de, nelder_mead, spsa, turbo"]),
])
def test_bad_solve_input_is_one_line_and_exit_2_before_any_work(overrides, expected, no_engine, capsys, tmp_path):
    assert main(["solve", "--out", str(tmp_path / "out"), *overrides]) == EXIT_BAD_INPUT
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("spirob-olr: error: "), err
    for text in expected:
        assert text in err, (text, err)
    assert not (tmp_path / "out").exists()


def _run(*args, env=None):
    return subprocess.run([sys.executable, "-m", "spirob_olr.cli", *args], capture_output=True, text=True,
                          cwd=ROOT, timeout=300, env={**os.environ, **(env or {})})


@pytest.mark.slow  # three CLI processes: ~15 s
def test_the_traceback_only_with_verbose_or_hydra_full_error():
    quiet = _run("solve", "budget=abc")
    assert quiet.returncode == EXIT_BAD_INPUT and "Traceback" not in quiet.stderr
    assert quiet.stderr.strip().count("\n") == 0 and "optimizer.budget" in quiet.stderr
    for run in (_run("solve", "budget=abc", "--verbose"), _run("solve", "setting=foo", env={"HYDRA_FULL_ERROR": "1"})):
        assert run.returncode != 0 and "Traceback" in run.stderr


def test_no_verified_success_exits_3_and_writes_strict_json(tmp_path):
    """Two rollouts from the straight start cannot grasp: the summary says so, the status is 3, and the
    grasp's release figures are null (not applicable) in a strict-JSON solution.json; the printed cost is the
    saved p's; no empty log file; the solve is a run of the MLflow store with its outcome and solution.json."""
    from mlflow.tracking import MlflowClient

    out, store = tmp_path / "solve", tmp_path / "mlflow.db"
    run = _run("solve", "--out", str(out), "budget=2", "parallel.nthread=2", f"tracking.store={store}")
    assert run.returncode == EXIT_NO_SUCCESS, run.stderr[-2000:]
    assert "no verified success within 2 rollouts" in run.stdout
    text = (out / "solution.json").read_text()
    saved = json.loads(text)
    assert f"cost {saved['cost']:.3f}," in run.stdout
    assert sorted(p.name for p in out.iterdir()) == [".hydra", "commands_100hz.csv", "solution.json", "solve.png"]
    client = MlflowClient(f"sqlite:///{store}")
    (logged,) = client.search_runs([client.get_experiment_by_name("spirob-olr-solve").experiment_id])
    assert logged.info.status == "FINISHED" and logged.info.run_name == saved["condition_id"]
    assert logged.data.metrics["evaluations"] == 2 and logged.data.metrics["success"] == 0.0
    assert logged.data.metrics["cost"] == saved["cost"] and logged.data.metrics["best_cost"] == saved["best_cost"]
    assert logged.data.params["optimizer.budget"] == "2" and logged.data.params["setting"] == "grasp"
    assert json.loads(Path(client.download_artifacts(logged.info.run_id, "solution.json")).read_text()) == saved

    def refuse(name):
        raise ValueError(f"solution.json holds {name}, which is not JSON")

    summary = json.loads(text, parse_constant=refuse)
    assert summary["success"] is False and summary["evaluations"] == 2
    assert summary["release_speed_mps"] is None and summary["direction_error_deg"] is None
    assert summary["hold_fraction"] is None and summary["evals_to_success"] is None
    assert "NaN" not in text


def test_simulate_holds_each_file_command_until_the_next(tmp_path):
    """`simulate --commands` holds every CSV sample up to the next one (the export's zero-order hold)."""
    import argparse

    import numpy as np

    path = tmp_path / "commands.csv"
    path.write_text("t,u_L,u_R\n0,0,0\n0.01,1,0\n0.02,0.5,0.5\n")
    u = cli._read_commands(argparse.Namespace(commands=str(path), constant=None), nstep=30, dt=0.001)
    assert u.shape == (30, 2)
    np.testing.assert_array_equal(u[:10], 0.0)
    np.testing.assert_array_equal(u[10:20], [[1.0, 0.0]] * 10)
    np.testing.assert_array_equal(u[20:], [[0.5, 0.5]] * 10)
    path.write_text("t,u_L,u_R\n0,0,0\n0,1,0\n")
    assert main(["simulate", "--commands", str(path), "--horizon", "0.01"]) == EXIT_BAD_INPUT  # times must increase


def _throw_problem():
    """A throw problem of the configured scene and motors, and a p (24,) whose commands the motors cannot follow."""
    import numpy as np

    from spirob_olr.conditions import TaskCondition
    from spirob_olr.config import problem_spec_from_cfg
    from spirob_olr.sim import RolloutEngine

    spec = problem_spec_from_cfg(cli.load_config([], str(ROOT / "conf")))
    problem = spec.problem(RolloutEngine(spec.scene, nthread=2), TaskCondition.throw(-0.04, 0.4, 90.0, 0.24))
    rng = np.random.default_rng(3)
    return problem, problem.bounds.lower + rng.random(24) * (problem.bounds.upper - problem.bounds.lower)


def test_simulate_replays_solves_commands_through_the_configured_motors(tmp_path):
    """solve's commands_100hz.csv holds the 100 Hz setpoints (its header says so); `simulate --commands` runs
    them through actuation.motor (hold, rate limit), so the cables move as in the solve's own rollout;
    --ideal-motors follows the file itself, which is another, faster motion."""
    import argparse

    import numpy as np

    from spirob_olr.config import motor_from_cfg
    from spirob_olr.pipeline.solve import write_commands_csv

    problem, p = _throw_problem()
    path = write_commands_csv(problem, p, tmp_path / "commands_100hz.csv")
    assert path.read_text().splitlines()[0] == "t_s,u_L_setpoint,u_R_setpoint"
    nstep, dt = len(problem.times), problem.engine.timestep
    motor = motor_from_cfg(cli.load_config([], str(ROOT / "conf")))
    args = argparse.Namespace(commands=str(path), constant=None)
    executed = problem.commands(p)[0]
    np.testing.assert_allclose(cli._read_commands(args, nstep, dt, motor), executed, atol=2e-6)  # CSV: 6 decimals
    ideal = cli._read_commands(args, nstep, dt)
    assert np.abs(ideal - executed).max() > 0.1  # the file is not what the motors execute
    out = tmp_path / "sim"
    assert main(["simulate", "--commands", str(path), "--horizon", "0.6", "--out", str(out)]) == 0
    np.testing.assert_allclose(np.load(out / "trajectory.npz")["commands"][0], executed[:300], atol=2e-6)
    assert main(["simulate", "--commands", str(path), "--horizon", "0.6", "--ideal-motors", "--out", str(out)]) == 0
    np.testing.assert_allclose(np.load(out / "trajectory.npz")["commands"][0], ideal[:300], atol=1e-12)


def test_simulate_reads_a_hardware_export_file_in_mm(tmp_path):
    """A hardware export CSV (t_s,left_mm,right_mm) is read in mm of the configured stroke, not as u."""
    import argparse

    import numpy as np

    from spirob_olr.hardware.export import ExportedTrial, write_trial_csv

    times = np.arange(5) * 0.01
    mm = np.column_stack([np.linspace(0, 32, 5), np.zeros(5)])  # 0 .. 32 mm of a 320 mm stroke
    trial = ExportedTrial(times_s=times, displacement_mm=mm, factor=1.0, horizon_s=0.04, rate_hz=100.0,
                          stroke_mm=320.0, peak_rate_before_mm_s=800.0, max_rate_mm_s=800.0)
    path = write_trial_csv(trial, tmp_path / "trial_00.csv")
    u = cli._read_commands(argparse.Namespace(commands=str(path), constant=None), nstep=25, dt=0.002,
                           stroke_mm=320.0)
    np.testing.assert_allclose(u[::5, 0], [0.0, 0.025, 0.05, 0.075, 0.1])
