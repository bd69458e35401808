"""Shared helpers of the thin DVC stage scripts: validated params, paths, JSON."""

from __future__ import annotations

import contextlib
import json
from pathlib import Path
from typing import Any

import yaml

from spirob_olr.conditions import TaskCondition
from spirob_olr.pipeline.checks import check_config
from spirob_olr.pipeline.parallel import read_records, write_json_atomic
from spirob_olr.tracking import configure, log_outputs, start_stage_run, tracking_uri

ROOT = Path(__file__).resolve().parents[1]


def load_params(path: Path = ROOT / "params.yaml") -> dict[str, Any]:
    """params.yaml, type-checked and validated before any work starts."""
    with open(path) as f:
        return check_config(yaml.safe_load(f))


def write_json(path: Path, data: Any) -> None:
    write_json_atomic(path, data)


def read_json(path: Path) -> Any:
    return json.loads(Path(path).read_text())


def read_conditions(path: Path) -> list[TaskCondition]:
    """A condition set written by the sample_conditions stage."""
    return [TaskCondition.from_dict(d) for d in read_json(path)]


def read_expert_records(cfg: dict) -> list[dict]:
    """The expert records of every setting of the profile, in training-condition order."""
    records = []
    for setting in cfg["profile"]["settings"]:
        train = read_conditions(ROOT / "data" / "conditions" / setting / "train.json")
        records += read_records(ROOT / "data" / "experts" / setting, [c.condition_id for c in train])
    return records


def nn_starts(conditions: list[TaskCondition]):
    """(n, 24) warm-start predictions p_hat of the trained model for ``conditions``."""
    import numpy as np

    from spirob_olr.learn import WarmStartModel

    return WarmStartModel.load(ROOT / "models" / "warmstart").predict(np.stack([c.xi for c in conditions]))


def write_refine_metrics(relative: str, records: list[dict]) -> None:
    """refine_summary to metrics/<relative>.json, timing_summary to metrics/timing/<relative>.json; logged too."""
    from spirob_olr.pipeline.refine import refine_summary, timing_summary

    summary, timing = refine_summary(records), timing_summary(records)
    write_json(ROOT / "metrics" / f"{relative}.json", summary)
    write_json(ROOT / "metrics" / "timing" / f"{relative}.json", timing)
    log_metrics({**summary, **timing})


@contextlib.contextmanager
def stage_run(cfg: dict, stage: str, sections: tuple[str, ...]):
    """An MLflow run for this stage in the configured SQLite store, with the named config sections as params."""
    configure(tracking_uri(ROOT / cfg["tracking"]["store"]), cfg["tracking"]["experiment"])
    params = {name: cfg[name] for name in sections}
    with start_stage_run(stage, params, tags={"profile": cfg["profile"]["name"]}) as run:
        yield run


def log_metrics(metrics: dict, step: int | None = None) -> None:
    """Log the numeric entries of ``metrics`` (None and strings are skipped)."""
    log_outputs({k: float(v) for k, v in metrics.items() if isinstance(v, (int, float)) and v is not None},
                step=step)


def log_condition_run(record: dict) -> None:
    """A nested MLflow run per finished condition."""
    import mlflow

    with mlflow.start_run(run_name=record["condition_id"], nested=True):
        mlflow.log_params({f"xi.{i}": v for i, v in enumerate(record["xi"])})
        log_metrics({"success": record["success"], "evaluations": record["evaluations"],
                     "evals_to_success": record["evals_to_success"], "best_cost": record["best_cost"],
                     "start_cost": record["start_cost"], "start_success": record["start_success"],
                     "wall_time_s": record["wall_time_s"]})
