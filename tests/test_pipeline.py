"""The pipeline machinery: checkpoint/resume, config checks before work, the dask cluster path,
and (slow) the smoke profile end to end through DVC in a temporary copy of the repository."""

import json
import os
import shutil
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pytest
import yaml
from hydra.errors import ConfigCompositionException

from spirob_olr.cli import load_config
from spirob_olr.conditions import TaskCondition
from spirob_olr.config import problem_spec_from_cfg
from spirob_olr.pipeline import parallel as par
from spirob_olr.pipeline.checks import check_config
from spirob_olr.pipeline.jobs import refine_job
from spirob_olr.schema import ConfigError

ROOT = Path(__file__).resolve().parents[1]
CONDITIONS = [TaskCondition.grasp(-0.04, 0.40), TaskCondition.grasp(-0.12, 0.15)]


@pytest.fixture(scope="module")
def cfg():
    return check_config(load_config(["profile=smoke"], str(ROOT / "conf")))


def items(cfg, budget=20):
    spec = problem_spec_from_cfg(cfg)
    return [(c.condition_id, {"spec": spec, "condition": c.to_dict(), "budget": budget, "seed": i,
                              "stop_on_success": False}) for i, c in enumerate(CONDITIONS)]


def strip_time(records):
    # the checksum covers the wall time too
    return [{k: v for k, v in r.items() if k not in ("wall_time_s", "checksum")} for r in records]


def test_finished_conditions_are_reused_and_stale_ones_recomputed(cfg, tmp_path, monkeypatch):
    calls = []

    def counting_job(**kwargs):
        calls.append(kwargs["condition"]["object_x_m"])
        return refine_job(**kwargs)

    serial = {**cfg["parallel"], "n_jobs": 1}
    nthread = {"nthread": int(cfg["parallel"]["nthread"])}
    first = par.run_conditions(counting_job, items(cfg), tmp_path, serial, key_parts={"v": 1}, job_options=nthread)
    assert len(calls) == 2 and all((tmp_path / f"{c.condition_id}.json").is_file() for c in CONDITIONS)
    # a "killed" run: one file lost, the other kept -> only the lost one is recomputed
    (tmp_path / f"{CONDITIONS[1].condition_id}.json").unlink()
    again = par.run_conditions(counting_job, items(cfg), tmp_path, serial, key_parts={"v": 1}, job_options=nthread)
    assert calls == [-0.04, -0.12, -0.12]
    assert strip_time(again) == strip_time(first)
    # a different configuration never reuses the old files
    par.run_conditions(counting_job, items(cfg), tmp_path, serial, key_parts={"v": 2}, job_options=nthread)
    assert len(calls) == 5
    assert all(r["evaluations"] == 20 for r in first)


@pytest.mark.slow  # a dask LocalCluster and a loky pool, each starting worker processes: 15-20 s under load
def test_dask_local_cluster_gives_the_same_records_as_loky(cfg, tmp_path):
    loky = par.run_conditions(refine_job, items(cfg), tmp_path / "loky",
                              {**cfg["parallel"], "backend": "loky", "n_jobs": 2, "nthread": 1}, key_parts=0,
                              job_options={"nthread": 1})
    dask = par.run_conditions(refine_job, items(cfg), tmp_path / "dask",
                              {**cfg["parallel"], "backend": "dask", "n_jobs": 2, "nthread": 1,
                               "scheduler_address": None}, key_parts=0, job_options={"nthread": 1})
    assert strip_time(dask) == strip_time(loky)


@pytest.mark.parametrize("override, key", [
    ("optimizer.budget=-5", "optimizer.budget"),
    ("profile.grasp.refine_budget=0", "profile.grasp.refine_budget"),
    ("profile.throw.expert_budget=-1", "profile.throw.expert_budget"),
    ("profile.settings=[grasp,throw7]", "throw7"),
    ("profile.settings=[]", "profile.settings"),
    ("settings.throw90.v_min_mps=-0.2", "settings.throw90"),
    ("settings.throw45.task=juggle", "settings.throw45.task"),
    ("optimizer.name=adam", "optimizer.name"),
    ("profile.grasp.n_test=0", "profile.grasp.n_test"),
    ("workspace.z_range_m=[2.0,3.0]", "workspace"),
    ("robot.length_m=-0.1", "robot.length_m"),
    ("optimizer.popsize=many", "optimizer.popsize"),
    ("profile.baselines.methods=[de,mlp_cmaes]", "refine_nn"),  # the paper's method is its own stage
    ("model.early_stopping_patience=-1", "model.early_stopping_patience"),
])
def test_bad_values_fail_before_work_with_the_key_named(override, key):
    # a wrong type fails at composition already (the schema in the ConfigStore), the rest at check_config
    with pytest.raises((ConfigError, ValueError, ConfigCompositionException)) as err:
        check_config(load_config([override], str(ROOT / "conf")))
    assert key in str(err.value)


# the committed quick-profile outputs: a copy that runs another profile starts without them
PIPELINE_OUTPUTS = ("data/", "results/", "models/", "metrics/", "plots/", "reports/")
# ... but the benchmarks' reports are inputs of the pipeline (the report stage shows the reproducibility spread)
PIPELINE_INPUTS = ("reports/benchmarks/",)


def _copy_repo(dst: Path) -> None:
    """Tracked and untracked-but-not-ignored files of the checkout, committed in a fresh git repo, without the
    pipeline's committed outputs (``PIPELINE_OUTPUTS``), so the copy's own runs are all it holds."""
    files = subprocess.run(["git", "ls-files", "-co", "--exclude-standard"], cwd=ROOT, check=True,
                           capture_output=True, text=True).stdout.split()
    for rel in files:
        if (ROOT / rel).is_file() and (rel.startswith(PIPELINE_INPUTS) or not rel.startswith(PIPELINE_OUTPUTS)):
            (dst / rel).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(ROOT / rel, dst / rel)
    for cmd in (["git", "init", "-q"], ["git", "add", "-A"],
                ["git", "-c", "user.name=t", "-c", "user.email=t@t", "commit", "-qm", "copy"]):
        subprocess.run(cmd, cwd=dst, check=True)


def _smoke(dst: Path) -> str:
    env = {**os.environ, "PATH": f"{Path(sys.executable).parent}{os.pathsep}{os.environ['PATH']}",
           "SPIROB_OLR_QUIET": "1", "MLFLOW_DISABLE_TELEMETRY": "true"}
    _copy_repo(dst)
    # one hardware trial per setting, not the default nine: the twin's videos dominate the smoke run's time.
    # the default start (nearest expert): none of the smoke profile's two throw experts verifies, so its throws
    # start from the neutral p
    subprocess.run([sys.executable, "-m", "spirob_olr.cli", "compose-params", "profile=smoke",
                    "hardware.trials.n_grasp=1", "hardware.trials.n_throw_per_direction=1"], cwd=dst, env=env,
                   check=True)
    subprocess.run(["dvc", "repro", "-q"], cwd=dst, env=env, check=True)
    return subprocess.run(["dvc", "repro"], cwd=dst, env=env, check=True, capture_output=True, text=True).stdout


def _metrics(dst: Path) -> dict:
    """Every deterministic metrics file (wall-clock times under metrics/timing/ excluded)."""
    root = dst / "metrics"
    return {p.relative_to(root).as_posix(): json.loads(p.read_text()) for p in sorted(root.rglob("*.json"))
            if p.relative_to(root).parts[0] != "timing"}


@pytest.mark.slow
def test_smoke_pipeline_reproduces(tmp_path):
    """dvc repro of the smoke profile in two copies at once: the rerun does nothing, metrics are identical."""
    a, b = tmp_path / "a", tmp_path / "b"
    # side by side: each run keeps about one core busy (one joblib worker; imports and DVC are serial), so two
    # take little more wall time than one, and equal metrics then also show that load does not change a result
    with ThreadPoolExecutor(2) as pool:
        out, _ = pool.map(_smoke, (a, b))
    assert "Data and pipelines are up to date" in out
    assert _metrics(a) == _metrics(b)
    metrics = _metrics(a)
    params = yaml.safe_load((a / "params.yaml").read_text())
    assert params["profile"]["name"] == "smoke" and params["profile"]["settings"] == ["grasp", "throw90"]
    refine = metrics["refine/grasp.json"]
    grasp = (a / "reports" / "grasp.md").read_text()
    assert f"`model.start` | {refine['successes']}/{refine['n']} " in grasp
    nn = metrics["refine_nn/grasp.json"]  # the paper's method on every test condition, beside our default start
    assert f"(the paper's method: from the MLP's prediction) | {nn['successes']}/{nn['n']} " in grasp
    throw = metrics["refine/throw90.json"]
    assert f"`model.start` | {throw['successes']}/{throw['n']} " in (a / "reports" / "throw.md").read_text()
    assert (a / "mlflow.db").is_file()
    for setting, m in (("grasp", refine), ("throw90", throw)):
        assert len(list((a / "results" / "refine_eval" / setting / "cmaes").glob("*.json"))) == m["n"]
    # Table II compares the baselines with CMA-ES on the same first conditions; Table III the ablations
    comparisons = (a / "reports" / "comparisons.md").read_text()
    base = params["profile"]["baselines"]
    for method in base["methods"]:
        m = metrics[f"baselines/{base['settings'][0]}/{method}.json"]
        assert m["n"] == base["n_test"]
        assert f"{m['successes']}/{m['n']} (" in comparisons
    assert "without NN (random start)" in comparisons
    # figures: one workspace map per setting, and the anytime rows end at each method's success rate
    assert sorted(p.name for p in (a / "reports" / "figures").glob("workspace_*.png")) == [
        f"workspace_{s}.png" for s in sorted(params["profile"]["settings"])]
    rows = json.loads((a / "plots" / "anytime" / "grasp.json").read_text())
    assert rows[-1]["success_rate"] == pytest.approx(refine["success_rate"])
    assert "](figures/workspace_grasp.png)" in (a / "reports" / "grasp.md").read_text()
    # the hardware protocol ran on the twin and says so
    hardware = metrics["hardware.json"]
    assert hardware["n_trials"] >= 1 and "simulated twin" in (a / "reports" / "hardware.md").read_text()
    # one warm-start model trained on the verified expert successes of both tasks (model.successes_only)
    assert params["model"]["successes_only"]
    assert metrics["warmstart.json"]["n_pairs_by_task"] == {"grasp": metrics["experts/grasp.json"]["successes"],
                                                           "throw": metrics["experts/throw90.json"]["successes"]}


def test_baselines_start_where_they_should_and_spend_the_same_budget(cfg, tmp_path):
    from spirob_olr.pipeline.comparisons import random_starts, run_baseline

    small = {**cfg, "profile": {**cfg["profile"], "grasp": {**cfg["profile"]["grasp"], "refine_budget": 3}}}
    experts = [{"xi": c.xi.tolist(), "p": np.full(24, 0.1 * (k + 1)).tolist(), "best_cost": -1.0 - k}
               for k, c in enumerate(CONDITIONS)]
    target = [TaskCondition.grasp(-0.11, 0.16)]  # nearest to CONDITIONS[1]
    nn = np.array([r["p"] for r in experts[:1]])  # the "NN prediction": expert 0's p
    spec = problem_spec_from_cfg(cfg)
    near = run_baseline(small, spec, "grasp", "nearest_cmaes", target, nn, experts, tmp_path / "near")
    assert near[0]["start_p"] == experts[1]["p"] and near[0]["method"] == "cmaes"
    de = run_baseline(small, spec, "grasp", "de", target, nn, experts, tmp_path / "de")
    assert de[0]["start_p"] == experts[0]["p"] and de[0]["method"] == "de" and de[0]["evaluations"] <= 3
    with pytest.raises(ValueError, match="no expert of this setting"):
        run_baseline(small, spec, "grasp", "ws_cmaes", [TaskCondition.throw(0.1, 0.2, 90.0, 0.24)], nn, experts,
                     tmp_path / "ws")
    with pytest.raises(ValueError, match="unknown baseline 'adam'"):
        run_baseline(small, spec, "grasp", "adam", target, nn, experts, tmp_path / "x")
    three = [TaskCondition.grasp(-0.1 + 0.05 * k, 0.2) for k in range(3)]
    starts, box = random_starts(cfg, spec, "grasp", three), spec.bounds
    np.testing.assert_array_equal(starts, random_starts(cfg, spec, "grasp", three))  # seeded
    np.testing.assert_array_equal(starts[2:], random_starts(cfg, spec, "grasp", three[2:]))  # by identity, not position
    assert starts.shape == (3, 24) and len({tuple(s) for s in starts}) == 3
    assert np.all((starts >= box.lower) & (starts <= box.upper))
