"""Shared helpers of the thin DVC stage scripts: validated params, paths, JSON, the MLflow stage run.

Importing this module arms the clean stop (``spirob_olr.pipeline.stopping``): SIGTERM / SIGINT end
the stage and its workers within seconds, and the stage dies with the ``dvc repro`` that runs it.
"""

from __future__ import annotations

import contextlib
import json
import os
import shutil
import sys
from pathlib import Path
from typing import Any, Iterable, Iterator

import yaml

from spirob_olr.conditions import ConditionError, TaskCondition, read_conditions  # noqa: F401 (read_conditions)
from spirob_olr.errors import DesignError
from spirob_olr.pipeline import experts
from spirob_olr.pipeline.checks import check_config
from spirob_olr.pipeline.parallel import write_json_atomic
from spirob_olr.pipeline.stopping import arm_clean_stop, deferred_stop
from spirob_olr.tracking import (
    CONDITION_METRICS,
    condition_params,
    configure,
    git_commit,
    log_outputs,
    nested_run,
    start_stage_run,
    tracking_uri,
)

ROOT = Path(__file__).resolve().parents[1]
arm_clean_stop()  # every stage script imports this module first


EXIT_BAD_INPUT = 2  # as the spirob-olr CLI and argparse report a bad input


def load_params(path: Path = ROOT / "params.yaml") -> dict[str, Any]:
    """params.yaml, type-checked and validated before any work starts.

    A bad value ends the stage here, before any output is touched: one line on stderr naming the key, the
    value and what is allowed, exit status 2 (a traceback buried the key under 20 lines)."""
    with open(path) as f:
        raw = yaml.safe_load(f)
    try:
        return check_config(raw)
    except (DesignError, ConditionError) as err:  # ConfigError is a DesignError
        from spirob_olr.cli import input_error_line  # only on this path: the CLI imports Hydra

        print(f"{Path(sys.argv[0]).stem}: error: {Path(path).name}: {input_error_line(err)}", file=sys.stderr)
        raise SystemExit(EXIT_BAD_INPUT) from None


def write_json(path: Path, data: Any) -> None:
    write_json_atomic(path, data)


def _temporary(path: Path, tag: str = "") -> Path:
    """A sibling of ``path`` that git and DVC ignore (``*.tmp<pid>``), the suffix kept (savefig, np.savez go by it)."""
    return path.with_name(f"{path.stem}.tmp{os.getpid()}{tag}{path.suffix}")


@contextlib.contextmanager
def atomic_file(path: Path) -> Iterator[Path]:
    """A temporary path to write ``path`` to; renamed onto ``path`` once the block finished, removed if it
    failed: a stop or a failure leaves the old file whole (DVC does not delete it: the outputs persist)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = _temporary(path)
    try:
        yield tmp
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


def write_text(path: Path, text: str) -> None:
    with atomic_file(path) as tmp:
        tmp.write_text(text)


@contextlib.contextmanager
def atomic_folder(path: Path, keep: Iterable[str] = ()) -> Iterator[Path]:
    """A fresh temporary folder to build the folder ``path`` in; swapped in for ``path`` once the block
    finished, deleted if it failed. A stop or a failure leaves the old folder whole, and a finished one holds
    no stale file of an earlier run (the outputs persist: DVC no longer empties them). ``keep``: entries of
    the old folder moved into the new one (records reused between runs)."""
    path = Path(path)
    tmp, old = _temporary(path), _temporary(path, ".old")
    for leftover in (tmp, old):  # of a process with this pid that was SIGKILLed
        shutil.rmtree(leftover, ignore_errors=True)
    tmp.mkdir(parents=True)
    try:
        yield tmp
        with deferred_stop():  # a few renames: a stop waits for them
            for name in keep:
                if (path / name).exists() and not (tmp / name).exists():
                    os.replace(path / name, tmp / name)
            if path.exists():
                os.replace(path, old)
            os.replace(tmp, path)
        shutil.rmtree(old, ignore_errors=True)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def read_json(path: Path) -> Any:
    return json.loads(Path(path).read_text())


MODEL_DIR = ROOT / "models" / "warmstart"


def read_expert_records(cfg: dict) -> list[dict]:
    """The expert records of every setting of the profile, in training-condition order."""
    return experts.read_expert_records(ROOT / "data" / "conditions", ROOT / "data" / "experts",
                                         cfg["profile"]["settings"])


def _warm_start():
    # imported here: the model needs torch and Lightning (~5 s of CPU to import), which only the stages that
    # propose a start should pay
    from spirob_olr.pipeline.warmstart import load_warm_start

    return load_warm_start(MODEL_DIR)


def nn_starts(conditions: list[TaskCondition]):
    """(n, 24) the paper's warm start: the trained MLP's predictions p_hat for ``conditions``."""
    return _warm_start().propose(conditions, "mlp")


def warm_starts(cfg: dict, conditions: list[TaskCondition]):
    """The configured warm start of the trained model directory for ``conditions``: one (k_i, 24) array of
    ``model.start_candidates`` candidates of kind ``model.start`` per condition."""
    return _warm_start().candidates(conditions, cfg["model"]["start"], cfg["model"]["start_candidates"])


def metric_files(relative: str) -> list[Path]:
    """metrics/<relative>.json and its wall times metrics/timing/<relative>.json."""
    return [ROOT / "metrics" / f"{relative}.json", ROOT / "metrics" / "timing" / f"{relative}.json"]


def write_refine_metrics(relative: str, records: list[dict]) -> None:
    """refine_summary to metrics/<relative>.json, timing_summary to metrics/timing/<relative>.json; logged too."""
    from spirob_olr.pipeline.refine import refine_summary, timing_summary

    summary, timing = refine_summary(records), timing_summary(records)
    write_json(ROOT / "metrics" / f"{relative}.json", summary)
    write_json(ROOT / "metrics" / "timing" / f"{relative}.json", timing)
    log_metrics({**summary, **timing})


@contextlib.contextmanager
def stage_run(cfg: dict, stage: str, outputs: Iterable[Path] = ()):
    """The MLflow run of this stage in the configured SQLite store.

    It holds the whole resolved config (flattened params, and ``config/params.yaml`` as an
    artifact), the git commit (tags ``git_commit``, ``git_dirty``) and, once the block finished,
    the ``outputs`` (files or folders: metrics, reports, figures, models) as artifacts under their
    repository-relative folder. A stopped stage ends KILLED, a failed one FAILED.
    """
    import mlflow

    configure(tracking_uri(ROOT / cfg["tracking"]["store"]), cfg["tracking"]["experiment"])
    with start_stage_run(stage, cfg, tags={"profile": cfg["profile"]["name"], **git_commit(ROOT)}) as run:
        mlflow.log_text(yaml.safe_dump(cfg, sort_keys=False), "config/params.yaml")
        yield run
        for path in map(Path, outputs):
            folder = path.parent.relative_to(ROOT).as_posix() if path.is_relative_to(ROOT) else None
            log_outputs(artifacts=[path], artifact_path=folder if folder != "." else None)


def log_metrics(metrics: dict, step: int | None = None) -> None:
    """Log the numeric entries of ``metrics`` (None and strings are skipped)."""
    log_outputs({k: float(v) for k, v in metrics.items() if isinstance(v, (int, float)) and v is not None},
                step=step)


def log_condition_run(record: dict) -> None:
    """A nested MLflow run per finished condition: its identity as params, its outcome as metrics,
    the record itself as ``record.json``."""
    import mlflow

    # the same params and metrics as `spirob-olr mlflow-rebuild` logs from the committed record
    with nested_run(record["condition_id"], condition_params(record), tags={"condition_id": record["condition_id"]}):
        log_metrics({k: record.get(k) for k in CONDITION_METRICS})
        mlflow.log_dict(record, "record.json")
