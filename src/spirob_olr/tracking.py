"""MLflow setup: an absolute SQLite store, one experiment per pipeline, one run per stage, telemetry off.

``import mlflow`` starts MLflow's telemetry client unless it is disabled in the
environment, so this module disables it before importing mlflow, and
:func:`configure` disables it again (and drops a client already started).
"""

from __future__ import annotations

import os

_TELEMETRY_OFF = {"MLFLOW_DISABLE_TELEMETRY": "true", "DO_NOT_TRACK": "true"}  # both read by mlflow 3.x
os.environ.update(_TELEMETRY_OFF)

import contextlib  # noqa: E402
import dataclasses  # noqa: E402
import subprocess  # noqa: E402
from collections.abc import Iterable, Iterator, Mapping  # noqa: E402
from pathlib import Path  # noqa: E402
from urllib.parse import unquote  # noqa: E402

import mlflow  # noqa: E402
from mlflow.exceptions import MlflowException  # noqa: E402
from mlflow.tracking import MlflowClient  # noqa: E402
from mlflow.utils.validation import MAX_ENTITY_KEY_LENGTH, MAX_PARAM_VAL_LENGTH  # noqa: E402

__all__ = ["tracking_uri", "disable_telemetry", "configure", "flatten_params", "start_stage_run", "nested_run",
           "git_commit", "log_outputs"]

TRUNCATION_MARK = "...[truncated]"


def tracking_uri(store_path: str | Path) -> str:
    """``sqlite:////abs/path/mlflow.db`` for the SQLite file ``store_path`` (resolved, parent created).

    A relative sqlite URI would name a different database in every working directory.
    """
    path = Path(store_path).expanduser().resolve()
    path.parent.mkdir(parents=True, exist_ok=True)
    return f"sqlite:///{path}"


def disable_telemetry() -> None:
    """Set MLFLOW_DISABLE_TELEMETRY=true and DO_NOT_TRACK=true and drop any telemetry client already running."""
    os.environ.update(_TELEMETRY_OFF)
    from mlflow.telemetry import set_telemetry_client

    set_telemetry_client()  # re-reads the environment: sets the client to None


def _store_dir(uri: str) -> Path | None:
    """Folder of the SQLite file of a ``sqlite:///<path>`` URI; None for other stores."""
    prefix = "sqlite:///"
    return Path(unquote(uri[len(prefix):].split("?")[0])).resolve().parent if uri.startswith(prefix) else None


def configure(uri: str, experiment_name: str) -> str:
    """Point MLflow at ``uri``, create or get ``experiment_name``, make it the active experiment; returns its id.

    With a SQLite store a new experiment keeps its artifacts in <store dir>/mlartifacts/<experiment_name>.
    """
    disable_telemetry()
    mlflow.set_tracking_uri(uri)
    client = MlflowClient(uri)
    experiment = client.get_experiment_by_name(experiment_name)
    if experiment is None:
        store = _store_dir(uri)
        location = (store / "mlartifacts" / experiment_name).as_uri() if store else None
        try:
            experiment_id = client.create_experiment(experiment_name, artifact_location=location)
        except MlflowException:  # created meanwhile by another process
            experiment_id = client.get_experiment_by_name(experiment_name).experiment_id
    else:
        experiment_id = experiment.experiment_id
    mlflow.set_experiment(experiment_id=experiment_id)
    return experiment_id


def _flatten(tree, prefix: str) -> Iterator[tuple[str, object]]:
    if dataclasses.is_dataclass(tree) and not isinstance(tree, type):
        tree = dataclasses.asdict(tree)
    if isinstance(tree, Mapping):
        for key, value in tree.items():
            yield from _flatten(value, f"{prefix}.{key}" if prefix else str(key))
    else:
        yield prefix, tree


def flatten_params(params: Mapping) -> dict[str, str]:
    """Nested mapping (dicts, dataclasses) -> {'a.b.c': str(value)}.

    Values longer than MLflow's limit (6000 characters) are cut and end in TRUNCATION_MARK;
    a key longer than MLflow's 250 characters is an error (cutting could merge two keys).
    """
    flat = {}
    for key, value in _flatten(params, ""):
        if len(key) > MAX_ENTITY_KEY_LENGTH:
            raise ValueError(f"param key longer than {MAX_ENTITY_KEY_LENGTH} characters: {key[:80]}...")
        text = str(value)
        if len(text) > MAX_PARAM_VAL_LENGTH:
            text = text[: MAX_PARAM_VAL_LENGTH - len(TRUNCATION_MARK)] + TRUNCATION_MARK
        flat[key] = text
    return flat


_writing = 0  # depth of nested _store_write blocks (main thread)
_raise_after_write: BaseException | None = None


@contextlib.contextmanager
def _store_write():
    """A write to the tracking store, which a stop signal must not cut in half: a write abandoned mid-way left
    the SQLite store locked, and the stage's own KILLED update then waited out the lock (30 s and more). An
    exception handed to :func:`raise_after_write` inside the block is raised when the outermost block ends."""
    global _writing, _raise_after_write
    _writing += 1
    try:
        yield
    finally:
        _writing -= 1
    if not _writing and _raise_after_write is not None:
        exc, _raise_after_write = _raise_after_write, None
        raise exc


def raise_after_write(exc: BaseException) -> bool:
    """During a tracking-store write, keep ``exc`` to raise when the write ends and return True; else False
    (the caller raises it). The stop handler (``pipeline/stopping.py``) calls it from the main thread."""
    global _raise_after_write
    if not _writing:
        return False
    _raise_after_write = exc
    return True


def _end_runs_down_to(run_id: str, status: str) -> None:
    """End the active runs (nested ones first) up to and including ``run_id`` with ``status``."""
    with _store_write():
        while (active := mlflow.active_run()) is not None:
            mlflow.end_run(status)
            if active.info.run_id == run_id:
                break


@contextlib.contextmanager
def _ended_by_outcome(run):
    """Yield ``run``; then end it (and runs nested in it still open) FINISHED, KILLED on
    ``KeyboardInterrupt`` / ``SystemExit`` (a stop signal, see ``pipeline/stopping.py``), else FAILED."""
    status = "FAILED"
    try:
        yield run
        status = "FINISHED"
    except (KeyboardInterrupt, SystemExit):
        status = "KILLED"
        raise
    finally:
        _end_runs_down_to(run.info.run_id, status)


@contextlib.contextmanager
def start_stage_run(stage_name: str, params: Mapping, tags: Mapping[str, object] | None = None):
    """Run named ``stage_name`` (tag ``stage`` too) in the active experiment, with ``params`` flattened.

    Yields the ``mlflow.ActiveRun``. The run (with any nested run still open) ends FINISHED;
    KILLED if the block is stopped (``KeyboardInterrupt`` or ``SystemExit``: SIGINT / SIGTERM,
    see ``pipeline/stopping.py``); FAILED if it raises anything else. Call :func:`configure` first.
    """
    all_tags = {"stage": stage_name, **{str(k): str(v) for k, v in (tags or {}).items()}}
    with _store_write():
        run = mlflow.start_run(run_name=stage_name, tags=all_tags)
    with _ended_by_outcome(run):
        with _store_write():
            mlflow.log_params(flatten_params(params))
        yield run


@contextlib.contextmanager
def nested_run(name: str, params: Mapping | None = None, tags: Mapping[str, object] | None = None):
    """A child run of the active run (one per condition), with ``params`` flattened; ends as :func:`start_stage_run`.

    Its block only logs to the store, so the whole block is one store write: a stop signal during it is raised
    when the block ends (a signal inside ``mlflow.log_dict``'s read of the run had left the store locked, and the
    run then ended FAILED on "database is locked" instead of KILLED)."""
    tags = {str(k): str(v) for k, v in (tags or {}).items()}
    with _store_write():
        run = mlflow.start_run(run_name=name, nested=True, tags=tags)
    with _ended_by_outcome(run), _store_write():
        if params:
            mlflow.log_params(flatten_params(params))
        yield run


def git_commit(repo_dir: str | Path) -> dict[str, str]:
    """Tags ``git_commit`` (HEAD's hash, or ``unknown`` outside a git checkout) and ``git_dirty``
    (``true`` when tracked files differ from HEAD) of the checkout at ``repo_dir``."""
    def git(*args: str) -> subprocess.CompletedProcess:
        return subprocess.run(["git", "-C", str(repo_dir), *args], capture_output=True, text=True)

    head = git("rev-parse", "HEAD")
    if head.returncode != 0:
        return {"git_commit": "unknown", "git_dirty": "unknown"}
    dirty = git("status", "--porcelain", "--untracked-files=no").stdout.strip()
    return {"git_commit": head.stdout.strip(), "git_dirty": "true" if dirty else "false"}


def log_outputs(metrics: Mapping | None = None, artifacts: Iterable[str | Path] = (),
                artifact_path: str | None = None, step: int | None = None) -> None:
    """Log into the active run: ``metrics`` (nested keys joined with '.', values float) and each
    path of ``artifacts`` (a file, or a directory logged as a folder of its own name) under ``artifact_path``."""
    if metrics:
        with _store_write():
            mlflow.log_metrics({k: float(v) for k, v in _flatten(metrics, "")}, step=step)
    for path in map(Path, artifacts):
        if not (path.is_dir() or path.is_file()):
            raise FileNotFoundError(f"artifact {path} does not exist")
        with _store_write():  # logging an artifact reads the run from the store first
            if path.is_dir():
                mlflow.log_artifacts(str(path), artifact_path=f"{artifact_path}/{path.name}" if artifact_path
                                     else path.name)
            else:
                mlflow.log_artifact(str(path), artifact_path=artifact_path)
