"""MLflow for everything: after real stage runs (smoke profile, temporary copy of the repository), the SQLite
store holds, per stage, the whole resolved config, the git commit, the outputs as artifacts, and one nested
run per condition with that condition's record."""

import json
import subprocess
import sys
from pathlib import Path

import pytest
import yaml
from mlflow.tracking import MlflowClient

from spirob_olr.conditions import TaskCondition
from spirob_olr.pipeline.checks import check_config
from spirob_olr.tracking import flatten_params
from test_pipeline import _copy_repo
from test_stop import _env

GRASPS = [(-0.04, 0.40), (-0.12, 0.15)]

pytestmark = pytest.mark.slow  # real stage runs in a copy of the repository


@pytest.fixture(scope="module")
def repo(tmp_path_factory) -> Path:
    """build_model and generate_experts@grasp (two conditions, 32 rollouts each) run in a copy."""
    dst = tmp_path_factory.mktemp("mlflow") / "repo"
    _copy_repo(dst)
    env = _env()
    subprocess.run([sys.executable, "-m", "spirob_olr.cli", "compose-params", "profile=smoke",
                    "profile.grasp.expert_budget=32"], cwd=dst, env=env, check=True, capture_output=True)
    (dst / "data" / "conditions" / "grasp").mkdir(parents=True, exist_ok=True)
    (dst / "data" / "conditions" / "grasp" / "train.json").write_text(
        json.dumps([TaskCondition.grasp(x, z).to_dict() for x, z in GRASPS]))
    for stage in (["stages/build_model.py"], ["stages/generate_experts.py", "grasp"]):
        subprocess.run([sys.executable, *stage], cwd=dst, env=env, check=True, capture_output=True)
    return dst


@pytest.fixture(scope="module")
def client(repo) -> MlflowClient:
    return MlflowClient(f"sqlite:///{repo / 'mlflow.db'}")


def _run(client, name):
    experiment = client.get_experiment_by_name("spirob-olr")
    (run,) = client.search_runs([experiment.experiment_id], f"attributes.run_name = '{name}'")
    return run


def _artifact(client, run_id, path) -> str:
    return Path(client.download_artifacts(run_id, path)).read_text()


def test_a_stage_run_holds_the_whole_config_the_commit_and_its_outputs(repo, client):
    cfg = check_config(yaml.safe_load((repo / "params.yaml").read_text()))  # as the stage sees it: defaults filled
    run = _run(client, "generate_experts@grasp")
    assert run.info.status == "FINISHED"
    assert run.data.params == flatten_params(cfg)  # every key of the resolved config, not a few sections
    assert run.data.params["profile.grasp.expert_budget"] == "32" and run.data.params["profile.name"] == "smoke"
    assert yaml.safe_load(_artifact(client, run.info.run_id, "config/params.yaml")) == cfg
    head = subprocess.run(["git", "rev-parse", "HEAD"], cwd=repo, capture_output=True, text=True).stdout.strip()
    assert run.data.tags["git_commit"] == head and run.data.tags["git_dirty"] in ("true", "false")
    assert run.data.tags["stage"] == "generate_experts@grasp" and run.data.tags["profile"] == "smoke"
    for relative in ("metrics/experts/grasp.json", "metrics/timing/experts/grasp.json"):
        assert json.loads(_artifact(client, run.info.run_id, relative)) == json.loads((repo / relative).read_text())
    summary = json.loads((repo / "metrics" / "experts" / "grasp.json").read_text())
    assert run.data.metrics["successes"] == summary["successes"]


def test_each_condition_has_its_own_nested_run_with_its_record(repo, client):
    parent = _run(client, "generate_experts@grasp")
    children = client.search_runs([parent.info.experiment_id],
                                  f"tags.mlflow.parentRunId = '{parent.info.run_id}'")
    records = {p.stem: json.loads(p.read_text()) for p in (repo / "data" / "experts" / "grasp").glob("*.json")}
    assert sorted(c.info.run_name for c in children) == sorted(records) and len(records) == len(GRASPS)
    for child in children:
        record = records[child.info.run_name]
        assert child.info.status == "FINISHED"
        assert child.data.params["condition_id"] == record["condition_id"]
        assert child.data.params["budget"] == "32" and child.data.params["xi.0"] == str(record["xi"][0])
        assert child.data.metrics["success"] == float(record["success"])
        assert child.data.metrics["evaluations"] == record["evaluations"]
        assert json.loads(_artifact(client, child.info.run_id, "record.json")) == record
    # the per-condition values are not squeezed into the parent's metrics any more
    assert "evaluations" not in parent.data.metrics


def test_stages_without_records_log_their_output_files(repo, client):
    run = _run(client, "build_model")
    assert run.info.status == "FINISHED"
    assert sorted(a.path for a in client.list_artifacts(run.info.run_id, "data/robot")) == [
        "data/robot/spirob.xml", "data/robot/units.json"]
    assert _artifact(client, run.info.run_id, "data/robot/spirob.xml") == (repo / "data/robot/spirob.xml").read_text()
