"""MLflow from a clone (issue 38): a fresh `git clone` has no mlflow.db; `spirob-olr mlflow-rebuild` builds it
from the committed records and metrics (a run per DVC stage, a nested run per condition record), and a second
call adds nothing."""

import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from mlflow.tracking import MlflowClient

from spirob_olr.tracking import REBUILD_KEY

ROOT = Path(__file__).resolve().parents[1]
RECORD_DIRS = ("data/experts", "results/refine_eval", "results/ablations")

pytestmark = pytest.mark.slow  # a git clone and ~200 runs written to SQLite: ~30 s


def _rebuild(repo: Path) -> subprocess.CompletedProcess:
    done = subprocess.run([sys.executable, "-m", "spirob_olr.cli", "mlflow-rebuild", "--repo", str(repo)],
                          cwd=repo, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-3000:]
    return done


@pytest.fixture(scope="module")
def clone(tmp_path_factory) -> Path:
    if shutil.which("git") is None or not (ROOT / ".git").exists():
        pytest.skip("not a git checkout")
    dst = tmp_path_factory.mktemp("rebuild") / "clone"
    subprocess.run(["git", "clone", "-q", str(ROOT), str(dst)], check=True)
    assert not (dst / "mlflow.db").exists()  # git-ignored: a clone has no store
    return dst


def _runs(client: MlflowClient) -> list:
    experiment = client.get_experiment_by_name("spirob-olr")
    return client.search_runs([experiment.experiment_id], f"tags.{REBUILD_KEY} LIKE '%'", max_results=5000)


def test_the_rebuilt_store_holds_every_committed_record_once(clone):
    first = _rebuild(clone)
    client = MlflowClient(f"sqlite:///{clone / 'mlflow.db'}")
    runs = _runs(client)
    stages = {r.info.run_id: r for r in runs if "mlflow.parentRunId" not in r.data.tags}
    conditions = [r for r in runs if "mlflow.parentRunId" in r.data.tags]
    records = sorted(p for d in RECORD_DIRS for p in (clone / d).rglob("*.json"))
    assert len(conditions) == len(records) > 0 and "record files are no output" not in first.stderr
    assert {r.info.run_name for r in stages.values()} >= {"build_model", "sample_conditions", "train_warmstart",
                                                          "refine_eval@grasp", "report"}
    head = subprocess.run(["git", "rev-parse", "HEAD"], cwd=clone, capture_output=True, text=True).stdout.strip()
    by_stage = {}
    for run in conditions:  # each under the stage that wrote it, holding its record
        stage = stages[run.data.tags["mlflow.parentRunId"]]
        assert run.info.status == "FINISHED" and stage.info.status == "FINISHED"
        assert stage.data.tags["git_commit"] == head and stage.data.tags["profile"] == stage.data.params["profile.name"]
        by_stage.setdefault(stage.info.run_name, []).append(run)
    refine = next(r for r in stages.values() if r.info.run_name == "refine_eval@grasp")
    summary = json.loads((clone / "metrics" / "refine" / "grasp.json").read_text())
    assert refine.data.metrics["successes"] == summary["successes"]
    one = by_stage["refine_eval@grasp"][0]
    record = json.loads((clone / "results" / "refine_eval" / "grasp" / "cmaes" / f"{one.info.run_name}.json")
                        .read_text())
    assert json.loads(Path(client.download_artifacts(one.info.run_id, "record.json")).read_text()) == record
    assert one.data.metrics["evaluations"] == record["evaluations"]
    print(first.stdout.strip().splitlines()[0])  # its wall time, for the record

    second = _rebuild(clone)  # idempotent: the same runs, nothing added or replaced
    assert "logged now 0 + 0, replaced 0" in second.stdout
    assert sorted(r.info.run_id for r in _runs(client)) == sorted(r.info.run_id for r in runs)
