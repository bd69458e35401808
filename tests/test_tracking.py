"""MLflow setup on a temporary SQLite store: URI, experiment, stage runs, and the Lightning logger."""

import json
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest
from mlflow.tracking import MlflowClient

from spirob_olr import tracking
from spirob_olr.actuation import DEFAULT_BOUNDS, PARAM_LAYOUT, neutral_p
from spirob_olr.learn.config import WarmStartConfig
from spirob_olr.learn.train import train_warmstart


@pytest.fixture(scope="module")
def store_dir(tmp_path_factory):
    return tmp_path_factory.mktemp("store")  # one SQLite store per module: creating its tables takes seconds


@pytest.fixture
def store(store_dir, request):
    """(uri, experiment id) of an experiment named after the test."""
    uri = tracking.tracking_uri(store_dir / "mlflow.db")
    return uri, tracking.configure(uri, request.node.name)


def test_uri_is_absolute_even_from_a_relative_path(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    uri = tracking.tracking_uri(Path("sub/mlflow.db"))
    assert uri == f"sqlite:///{tmp_path.resolve()}/sub/mlflow.db" and uri.startswith("sqlite:////")
    assert (tmp_path / "sub").is_dir()


def test_configure_is_idempotent_puts_artifacts_beside_the_store_and_disables_telemetry(store_dir, store, request):
    uri, exp_id = store
    assert tracking.configure(uri, request.node.name) == exp_id
    assert tracking.configure(uri, "other") != exp_id
    location = MlflowClient(uri).get_experiment(exp_id).artifact_location
    assert location == (store_dir / "mlartifacts" / request.node.name).resolve().as_uri()
    assert os.environ["MLFLOW_DISABLE_TELEMETRY"] == "true"
    from mlflow.telemetry import get_telemetry_client
    assert get_telemetry_client() is None


@dataclass
class Inner:
    sigma0: float = 0.15
    popsize: int = 16


def test_flatten_params_joins_keys_stringifies_and_truncates():
    flat = tracking.flatten_params({"optimizer": Inner(), "robot": {"design": {"units": 24}}, "tags": [1, 2],
                                    "long": "x" * 7000, "none": None})
    assert flat["optimizer.sigma0"] == "0.15" and flat["optimizer.popsize"] == "16"
    assert flat["robot.design.units"] == "24" and flat["tags"] == "[1, 2]" and flat["none"] == "None"
    assert len(flat["long"]) == 6000 and flat["long"].endswith(tracking.TRUNCATION_MARK)
    with pytest.raises(ValueError, match="longer than 250"):
        tracking.flatten_params({"k" * 300: 1})


def test_stage_run_logs_params_metrics_and_artifacts(tmp_path, store_dir, store):
    uri, exp_id = store
    (tmp_path / "out").mkdir()
    (tmp_path / "out" / "a.json").write_text("{}")
    (tmp_path / "report.md").write_text("# report")
    with tracking.start_stage_run("experts", {"solve": {"budget": 800, "seed": 0}}, tags={"task": "grasp"}) as run:
        tracking.log_outputs({"success_rate": 0.9, "grasp": {"median_rollouts": 816}},
                             [tmp_path / "report.md", tmp_path / "out"])
        tracking.log_outputs({"success_rate": 0.95}, step=1)
        with pytest.raises(FileNotFoundError, match="missing"):
            tracking.log_outputs(artifacts=[tmp_path / "missing"])
    client = MlflowClient(uri)
    got = client.get_run(run.info.run_id)
    assert got.info.experiment_id == exp_id and got.info.run_name == "experts" and got.info.status == "FINISHED"
    assert got.data.params == {"solve.budget": "800", "solve.seed": "0"}
    assert got.data.tags["stage"] == "experts" and got.data.tags["task"] == "grasp"
    assert got.data.metrics == {"success_rate": 0.95, "grasp.median_rollouts": 816.0}
    assert [m.value for m in client.get_metric_history(run.info.run_id, "success_rate")] == [0.9, 0.95]
    assert sorted(a.path for a in client.list_artifacts(run.info.run_id)) == ["out", "report.md"]
    assert [a.path for a in client.list_artifacts(run.info.run_id, "out")] == ["out/a.json"]
    assert Path(got.info.artifact_uri.removeprefix("file://")).is_relative_to(store_dir.resolve() / "mlartifacts")


def test_failed_stage_is_marked_failed(store):
    uri, _ = store
    with pytest.raises(RuntimeError), tracking.start_stage_run("boom", {}) as run:
        raise RuntimeError("stage crashed")
    assert MlflowClient(uri).get_run(run.info.run_id).info.status == "FAILED"


def _pairs(m=20):
    rng = np.random.default_rng(0)
    xi = np.zeros((m, 6))
    xi[:, :2] = rng.uniform([-0.2, -0.1], [0.2, 0.45], (m, 2))
    p = np.tile(neutral_p(), (m, 1))
    p[:, 0] = 0.5 + xi[:, 0]
    return xi, p


def test_lightning_training_lands_in_the_stage_run(tmp_path, store):
    uri, exp_id = store
    config = WarmStartConfig(max_epochs=5, hidden_sizes=(16,), mirror_augment=False)
    with tracking.start_stage_run("warmstart", {"warmstart": config}) as run:
        res = train_warmstart(*_pairs(), DEFAULT_BOUNDS, config, tmp_path / "work", mlflow_tracking_uri=uri,
                              mlflow_run_id=run.info.run_id)
        tracking.log_outputs(artifacts=[res.model.save(tmp_path / "model")])
    client = MlflowClient(uri)
    assert [r.info.run_id for r in client.search_runs([exp_id])] == [run.info.run_id]  # no extra run
    got = client.get_run(run.info.run_id)
    assert got.info.status == "FINISHED" and got.data.params["warmstart.hidden_sizes"] == "(16,)"
    expected = {"train_loss", "val_loss", "val_mae", "n_train", "n_val", "train_time_s"} | {
        f"val_mae_{n}" for n in PARAM_LAYOUT}
    assert expected <= set(got.data.metrics)
    assert got.data.metrics["val_loss"] == pytest.approx(res.metrics["val_loss"])
    assert got.data.metrics["n_val"] == 3
    assert len(client.get_metric_history(run.info.run_id, "val_loss")) == 5 + 1  # per epoch, then the final
    assert [a.path for a in client.list_artifacts(run.info.run_id, "model")] == [
        "model/config.json", "model/normalization.json", "model/weights.safetensors"]


def test_training_without_a_run_id_opens_its_own_run(tmp_path, store):
    uri, _ = store
    config = WarmStartConfig(max_epochs=2, hidden_sizes=(8,), mirror_augment=False)
    train_warmstart(*_pairs(), DEFAULT_BOUNDS, config, tmp_path / "work", mlflow_tracking_uri=uri,
                    mlflow_experiment="warmstart-solo")
    client = MlflowClient(uri)
    exp = client.get_experiment_by_name("warmstart-solo")
    (run,) = client.search_runs([exp.experiment_id])
    assert run.info.status == "FINISHED" and run.data.params["model.max_epochs"] == "2"
    assert "val_mae_rho" in run.data.metrics and run.data.metrics["n_train"] == 17
    assert not list((tmp_path / "work").rglob("*.ckpt"))


@pytest.mark.parametrize("stop", [KeyboardInterrupt, lambda: SystemExit(143)])
def test_stopped_stage_ends_killed_with_its_open_nested_run(store, stop):
    uri, _ = store
    with pytest.raises((KeyboardInterrupt, SystemExit)), tracking.start_stage_run("stopped", {}) as run:
        with tracking.nested_run("cond-1", {"xi": [0.1, 0.2]}) as child:
            raise stop()
    client = MlflowClient(uri)
    assert client.get_run(run.info.run_id).info.status == "KILLED"
    got = client.get_run(child.info.run_id)
    assert got.info.status == "KILLED" and got.data.params == {"xi": "[0.1, 0.2]"}
    assert got.data.tags["mlflow.parentRunId"] == run.info.run_id
    import mlflow
    assert mlflow.active_run() is None


def test_git_commit_names_head_and_whether_tracked_files_changed(tmp_path):
    assert tracking.git_commit(tmp_path) == {"git_commit": "unknown", "git_dirty": "unknown"}
    import subprocess
    git = ["git", "-C", str(tmp_path), "-c", "user.name=t", "-c", "user.email=t@t"]
    subprocess.run([*git, "init", "-q"], check=True)
    (tmp_path / "a.txt").write_text("1")
    subprocess.run([*git, "add", "a.txt"], check=True)
    subprocess.run([*git, "commit", "-qm", "a"], check=True)
    head = subprocess.run([*git, "rev-parse", "HEAD"], capture_output=True, text=True, check=True).stdout.strip()
    assert tracking.git_commit(tmp_path) == {"git_commit": head, "git_dirty": "false"}
    (tmp_path / "a.txt").write_text("2")
    assert tracking.git_commit(tmp_path)["git_dirty"] == "true"


def test_a_stop_inside_a_nested_run_waits_for_the_block_then_ends_it_killed(store):
    """A stop signal during a nested run's block (all of it store writes) is held until the block ends, as the
    stop handler does (tracking.raise_after_write), so the block's logging completes and the run ends KILLED."""
    from spirob_olr.pipeline.stopping import StopRequested

    uri, _ = store
    with pytest.raises(StopRequested), tracking.start_stage_run("stopped-mid-log", {}) as run:
        with tracking.nested_run("cond-1") as child:
            assert tracking.raise_after_write(StopRequested(15))  # the signal arrives: held, not raised
            tracking.log_outputs({"success": 1.0})                # the rest of the block still runs
    client = MlflowClient(uri)
    got = client.get_run(child.info.run_id)
    assert got.info.status == "KILLED" and got.data.metrics == {"success": 1.0}
    assert client.get_run(run.info.run_id).info.status == "KILLED"


def _record(directory: Path, cid: str, success: bool) -> Path:
    """A per-condition record as the stages write it (checksum included)."""
    from spirob_olr.pipeline.parallel import record_checksum

    record = {"condition_id": cid, "method": "cmaes", "budget": 8, "seed": 1, "xi": [0.1, 0.2], "success": success,
              "evaluations": 3, "best_cost": -1.5, "evals_to_success": None, "p": [0.5] * 24}
    record["checksum"] = record_checksum(record)
    directory.mkdir(parents=True, exist_ok=True)
    path = directory / f"{cid}.json"
    path.write_text(json.dumps(record))
    return path


def _rebuilt(client, exp_id) -> dict:
    """{run name: run} of the rebuilt runs (active ones) of the experiment."""
    return {r.info.run_name: r for r in client.search_runs([exp_id], f"tags.{tracking.REBUILD_KEY} LIKE '%'")}


def test_rebuild_store_logs_stages_and_records_once_and_replaces_what_changed(tmp_path, store):
    """Run twice it adds nothing; a changed record replaces its run only; a changed metrics file its stage's
    runs; a tampered record stops the rebuild before any write; runs it did not log are left alone."""
    uri, exp_id = store
    (tmp_path / "metrics").mkdir()
    metrics = tmp_path / "metrics" / "experts.json"
    metrics.write_text(json.dumps({"successes": 2, "rate": {"grasp": 0.5}, "note": "text"}))
    records = [_record(tmp_path / "data", cid, True) for cid in ("c1", "c2")]
    snapshot = tracking.StageSnapshot("experts@grasp", {"optimizer": {"budget": 8}}, {"cmd": "x"},
                                      {"profile": "smoke"}, (metrics,), tuple(records))
    plain = tracking.StageSnapshot("build_model", {"optimizer": {"budget": 8}}, {"cmd": "y"})
    other = tracking.log_run(uri, "ignored", "someone else's run")  # another experiment
    with tracking.start_stage_run("experts@grasp", {}):  # a `dvc repro` run in the same experiment: not touched
        pass
    from spirob_olr.pipeline.parallel import RecordError, read_record

    args = (uri, MlflowClient(uri).get_experiment(exp_id).name, [snapshot, plain], tmp_path, read_record)
    assert tracking.rebuild_store(*args) == {"stages": 2, "conditions": 2, "logged_stages": 2,
                                             "logged_conditions": 2, "deleted": 0}
    client = MlflowClient(uri)
    runs = _rebuilt(client, exp_id)
    assert sorted(runs) == ["build_model", "c1", "c2", "experts@grasp"]
    stage = runs["experts@grasp"]
    assert stage.info.status == "FINISHED" and stage.data.params == {"optimizer.budget": "8"}
    assert stage.data.metrics == {"successes": 2.0, "rate.grasp": 0.5}
    assert stage.data.tags["stage"] == "experts@grasp" and stage.data.tags["profile"] == "smoke"
    assert json.loads(Path(client.download_artifacts(stage.info.run_id, "metrics/experts.json")).read_text()) == \
        json.loads(metrics.read_text())
    child = runs["c1"]
    assert child.data.tags["mlflow.parentRunId"] == stage.info.run_id and child.info.status == "FINISHED"
    assert child.data.params["condition_id"] == "c1" and child.data.params["xi.1"] == "0.2"
    assert child.data.metrics == {"success": 1.0, "evaluations": 3.0, "best_cost": -1.5}
    assert json.loads(Path(client.download_artifacts(child.info.run_id, "record.json")).read_text()) == \
        json.loads(records[0].read_text())
    ids = {name: r.info.run_id for name, r in runs.items()}

    assert tracking.rebuild_store(*args)["logged_conditions"] == 0  # idempotent
    assert {name: r.info.run_id for name, r in _rebuilt(client, exp_id).items()} == ids

    _record(tmp_path / "data", "c2", False)  # a re-run condition: a new record and checksum
    assert tracking.rebuild_store(*args) == {"stages": 2, "conditions": 2, "logged_stages": 0,
                                             "logged_conditions": 1, "deleted": 1}
    runs = _rebuilt(client, exp_id)
    assert runs["c2"].info.run_id != ids["c2"] and runs["c2"].data.metrics["success"] == 0.0
    assert {n: runs[n].info.run_id for n in ("c1", "experts@grasp", "build_model")} == \
        {n: ids[n] for n in ("c1", "experts@grasp", "build_model")}

    metrics.write_text(json.dumps({"successes": 1}))  # the stage's metrics changed: its runs are logged anew
    counts = tracking.rebuild_store(*args)
    assert (counts["logged_stages"], counts["logged_conditions"], counts["deleted"]) == (1, 2, 3)
    assert _rebuilt(client, exp_id)["experts@grasp"].data.metrics == {"successes": 1.0}
    assert len(_rebuilt(client, exp_id)) == 4

    records[0].write_text(records[0].read_text().replace('"budget": 8', '"budget": 9'))
    before = {r.info.run_id for r in client.search_runs([exp_id])}
    with pytest.raises(RecordError, match="tampered record .*c1.json"):
        tracking.rebuild_store(*args)
    assert {r.info.run_id for r in client.search_runs([exp_id])} == before
    assert len(client.search_runs([exp_id], "attributes.run_name = 'experts@grasp'")) == 2  # dvc's run kept
    assert client.get_run(other).info.status == "FINISHED"
