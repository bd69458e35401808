"""MLflow setup: an absolute SQLite store, one experiment per pipeline, one run per stage, telemetry off; the
store rebuilt from committed records (:func:`rebuild_store`, ``spirob-olr mlflow-rebuild``).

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
import hashlib  # noqa: E402
import json  # noqa: E402
import subprocess  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from collections.abc import Callable, Iterable, Iterator, Mapping  # noqa: E402
from pathlib import Path  # noqa: E402
from urllib.parse import unquote  # noqa: E402

import mlflow  # noqa: E402
import yaml  # noqa: E402
from mlflow.exceptions import MlflowException  # noqa: E402
from mlflow.tracking import MlflowClient  # noqa: E402
from mlflow.utils.validation import MAX_ENTITY_KEY_LENGTH, MAX_PARAM_VAL_LENGTH  # noqa: E402

__all__ = ["tracking_uri", "disable_telemetry", "ensure_experiment", "configure", "flatten_params", "start_stage_run",
           "nested_run", "git_commit", "log_outputs", "CONDITION_METRICS", "condition_params", "numeric_metrics",
           "log_run", "StageSnapshot", "rebuild_store", "REBUILD_KEY", "uninterrupted", "raise_after_write"]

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


def ensure_experiment(uri: str, experiment_name: str) -> str:
    """The id of ``experiment_name`` in the store ``uri``, created if missing (MLflow's global state untouched).

    With a SQLite store a new experiment keeps its artifacts in <store dir>/mlartifacts/<experiment_name>.
    """
    disable_telemetry()
    client = MlflowClient(uri)
    experiment = client.get_experiment_by_name(experiment_name)
    if experiment is not None:
        return experiment.experiment_id
    store = _store_dir(uri)
    location = (store / "mlartifacts" / experiment_name).as_uri() if store else None
    try:
        return client.create_experiment(experiment_name, artifact_location=location)
    except MlflowException:  # created meanwhile by another process
        return client.get_experiment_by_name(experiment_name).experiment_id


def configure(uri: str, experiment_name: str) -> str:
    """Point MLflow at ``uri``, create or get ``experiment_name`` (:func:`ensure_experiment`), make it the
    active experiment; returns its id."""
    experiment_id = ensure_experiment(uri, experiment_name)
    mlflow.set_tracking_uri(uri)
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


_writing = 0  # depth of nested uninterrupted blocks (main thread)
_raise_after_write: BaseException | None = None


@contextlib.contextmanager
def uninterrupted():
    """A block a stop signal must not cut in half: a write to the tracking store (one abandoned mid-way left the
    SQLite store locked, and the stage's own KILLED update then waited out the lock, 30 s and more), or the
    renames that swap a finished output in (``pipeline.stopping.deferred_stop``). An exception handed to
    :func:`raise_after_write` inside the block is raised when the outermost block ends."""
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
    with uninterrupted():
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
    with uninterrupted():
        run = mlflow.start_run(run_name=stage_name, tags=all_tags)
    with _ended_by_outcome(run):
        with uninterrupted():
            mlflow.log_params(flatten_params(params))
        yield run


@contextlib.contextmanager
def nested_run(name: str, params: Mapping | None = None, tags: Mapping[str, object] | None = None):
    """A child run of the active run (one per condition), with ``params`` flattened; ends as :func:`start_stage_run`.

    Its block only logs to the store, so the whole block is one store write: a stop signal during it is raised
    when the block ends (a signal inside ``mlflow.log_dict``'s read of the run had left the store locked, and the
    run then ended FAILED on "database is locked" instead of KILLED)."""
    tags = {str(k): str(v) for k, v in (tags or {}).items()}
    with uninterrupted():
        run = mlflow.start_run(run_name=name, nested=True, tags=tags)
    with _ended_by_outcome(run), uninterrupted():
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
        with uninterrupted():
            mlflow.log_metrics({k: float(v) for k, v in _flatten(metrics, "")}, step=step)
    for path in map(Path, artifacts):
        if not (path.is_dir() or path.is_file()):
            raise FileNotFoundError(f"artifact {path} does not exist")
        with uninterrupted():  # logging an artifact reads the run from the store first
            if path.is_dir():
                mlflow.log_artifacts(str(path), artifact_path=f"{artifact_path}/{path.name}" if artifact_path
                                     else path.name)
            else:
                mlflow.log_artifact(str(path), artifact_path=artifact_path)


CONDITION_METRICS = ("success", "evaluations", "evals_to_success", "best_cost", "start_cost", "start_success",
                     "wall_time_s")
"""The entries of a per-condition record logged as its nested run's metrics."""


def condition_params(record: Mapping) -> dict[str, object]:
    """A per-condition record's identity as run params: condition id, method, budget, seed, xi (``xi.0`` ...)."""
    return {"condition_id": record["condition_id"], "method": record.get("method"), "budget": record.get("budget"),
            "seed": record.get("seed"), "xi": dict(enumerate(record["xi"]))}


def numeric_metrics(values: Mapping) -> dict[str, float]:
    """The numbers of ``values`` as metrics: nested keys joined with '.', bools as 0 / 1; None, strings and
    lists are left out."""
    return {k: float(v) for k, v in _flatten(values, "") if isinstance(v, (int, float))}


def _log_batches(client: MlflowClient, run_id: str, params: Mapping[str, str], metrics: Mapping[str, float]) -> None:
    """``params`` and ``metrics`` (step 0) in as few ``log_batch`` calls as MLflow's batch limits allow (100
    params, 1000 values a call): each call is one SQLite transaction, where ``log_param`` / ``log_metric`` take
    one per value, and a transaction is most of a write's time."""
    from mlflow.entities import Metric, Param
    from mlflow.utils.validation import MAX_ENTITIES_PER_BATCH, MAX_PARAMS_TAGS_PER_BATCH

    now = int(time.time() * 1000)
    items = [Param(k, v) for k, v in params.items()]
    values = [Metric(k, v, now, 0) for k, v in metrics.items()]
    while items or values:
        batch, items = items[:MAX_PARAMS_TAGS_PER_BATCH], items[MAX_PARAMS_TAGS_PER_BATCH:]
        room = MAX_ENTITIES_PER_BATCH - len(batch)
        client.log_batch(run_id, params=batch, metrics=values[:room])
        values = values[room:]


def _new_run(client: MlflowClient, experiment_id: str, name: str, params: Mapping | None = None,
             metrics: Mapping | None = None, tags: Mapping[str, object] | None = None, parent_run_id: str | None = None,
             files: Iterable[tuple[str | Path, str | None]] = (), texts: Mapping[str, str] | None = None) -> str:
    """A RUNNING run (the caller ends it): ``params`` flattened, numeric leaves of ``metrics``, ``tags``,
    ``files`` ((path, artifact folder or None) pairs), ``texts`` ({artifact file: text})."""
    from mlflow.store.artifact.artifact_repository_registry import get_artifact_repository

    all_tags = {str(k): str(v) for k, v in (tags or {}).items()}
    if parent_run_id is not None:
        all_tags["mlflow.parentRunId"] = parent_run_id
    run = client.create_run(experiment_id, run_name=name, tags=all_tags)
    _log_batches(client, run.info.run_id, flatten_params(params or {}), numeric_metrics(metrics or {}))
    # straight into the run's artifact folder: the client's log_text / log_artifact read the run from the store
    # first, a query per file
    artifacts = get_artifact_repository(run.info.artifact_uri)
    for path, folder in files:
        artifacts.log_artifact(str(path), folder)
    if texts:
        with tempfile.TemporaryDirectory() as tmp:
            for artifact_file, text in texts.items():
                local = Path(tmp) / artifact_file
                local.parent.mkdir(parents=True, exist_ok=True)
                local.write_text(text)
                folder = Path(artifact_file).parent.as_posix()
                artifacts.log_artifact(str(local), None if folder == "." else folder)
    return run.info.run_id


def log_run(uri: str, experiment: str, name: str, params: Mapping | None = None, metrics: Mapping | None = None,
            tags: Mapping[str, object] | None = None, artifacts: Iterable[str | Path] = (),
            parent_run_id: str | None = None, status: str | None = "FINISHED") -> str:
    """One run in ``experiment`` (created if missing) of the store ``uri``, through the client (no active run,
    MLflow's global state untouched): ``params`` flattened, the numeric leaves of ``metrics``, ``tags``, the files
    ``artifacts`` at the artifact root; nested in ``parent_run_id`` if given; ended with ``status`` (None: left
    RUNNING, for the caller to end). Returns its run id."""
    client = MlflowClient(uri)
    run_id = _new_run(client, ensure_experiment(uri, experiment), name, params, metrics, tags, parent_run_id,
                      [(path, None) for path in artifacts])
    if status is not None:
        client.set_terminated(run_id, status)
    return run_id


REBUILD_KEY = "rebuild_key"
"""Tag of the runs :func:`rebuild_store` logs: the identity of what a run was rebuilt from (stage or record)."""


@dataclasses.dataclass(frozen=True)
class StageSnapshot:
    """One committed DVC stage, as :func:`rebuild_store` logs it.

    name: the stage (``generate_experts@grasp``); config: the resolved config it ran with (params.yaml, logged
    flattened and as ``config/params.yaml``, as a stage run logs it); lock: its dvc.lock entry (hashed into the
    run's key with the config and the metrics, so a changed stage is logged again); tags: e.g. ``profile``,
    ``git_commit``, ``git_dirty``; metric_files: its metrics JSON files (their numbers as metrics, the files as
    artifacts); record_files: its per-condition records (one nested run each, the record as ``record.json``).
    """

    name: str
    config: Mapping
    lock: Mapping | None = None
    tags: Mapping[str, str] = dataclasses.field(default_factory=dict)
    metric_files: tuple[Path, ...] = ()
    record_files: tuple[Path, ...] = ()


def _key(*parts) -> str:
    return hashlib.sha256(json.dumps(parts, sort_keys=True, default=str).encode()).hexdigest()[:16]


def _search_all(client: MlflowClient, experiment_id: str, filter_string: str) -> list:
    runs, token = [], None
    while True:
        page = client.search_runs([experiment_id], filter_string, max_results=1000, page_token=token)
        runs.extend(page)
        token = page.token
        if not token:
            return runs


def rebuild_store(uri: str, experiment: str, stages: Iterable[StageSnapshot], root: str | Path,
                  read_record: Callable[[Path], Mapping]) -> dict[str, int]:
    """Log the committed ``stages`` into ``experiment`` of the store ``uri``: one run per stage (tags ``stage``
    and the snapshot's, params, metrics, artifacts under their folder relative to ``root``) and one nested run
    per record (named by its condition id; :func:`condition_params`, :data:`CONDITION_METRICS`, ``record.json``).

    Idempotent: every run carries a :data:`REBUILD_KEY` tag (stage: hash of its lock entry, config and metrics;
    record: stage, condition id and checksum). A finished run with the wanted key is kept, a run of the same
    stage with another key (or left unfinished by a stopped rebuild) is deleted and logged anew; runs that were
    not rebuilt (``dvc repro``'s, ``solve``'s) are left alone. Every file is read (records with ``read_record``,
    which verifies each against its checksum: :func:`spirob_olr.pipeline.parallel.read_record`, handed in by the
    caller since this module sits below the pipeline) before the store is written.

    Returns counts: ``stages``, ``conditions`` (runs wanted), ``logged_stages``, ``logged_conditions`` (logged
    now), ``deleted`` (runs replaced).
    """
    root = Path(root)
    plan = []
    for stage in stages:
        metrics = {Path(p): json.loads(Path(p).read_text()) for p in stage.metric_files}
        records = [read_record(p) for p in stage.record_files]
        named = {p.relative_to(root).as_posix(): m for p, m in metrics.items()}
        key = _key(stage.name, stage.lock, stage.config, named)
        children = {f"{stage.name}:{r['condition_id']}:{r['checksum']}": r for r in records}
        plan.append((stage, key, metrics, children))
    client = MlflowClient(uri)
    experiment_id = ensure_experiment(uri, experiment)
    rebuilt = _search_all(client, experiment_id, f"tags.{REBUILD_KEY} LIKE '%'")
    parents: dict[str, list] = {}
    children_of: dict[str, list] = {}
    for run in rebuilt:
        parent = run.data.tags.get("mlflow.parentRunId")
        if parent is None:
            parents.setdefault(run.data.tags.get("stage"), []).append(run)
        else:
            children_of.setdefault(parent, []).append(run)
    counts = dict.fromkeys(("stages", "conditions", "logged_stages", "logged_conditions", "deleted"), 0)

    def delete(run) -> None:
        for child in children_of.pop(run.info.run_id, []):
            delete(child)
        client.delete_run(run.info.run_id)
        counts["deleted"] += 1

    for stage, key, metrics, children in plan:
        counts["stages"] += 1
        counts["conditions"] += len(children)
        kept = None
        for run in parents.get(stage.name, []):
            if kept is None and run.data.tags[REBUILD_KEY] == key and run.info.status == "FINISHED":
                kept = run
            else:
                delete(run)
        if kept is None:
            merged = {}
            for values in metrics.values():
                merged.update(numeric_metrics(values))
            folders = [(p, p.parent.relative_to(root).as_posix() if p.parent != root else None) for p in metrics]
            parent_id = _new_run(client, experiment_id, stage.name, stage.config, merged,
                                 {"stage": stage.name, **stage.tags, REBUILD_KEY: key}, files=folders,
                                 texts={"config/params.yaml": yaml.safe_dump(dict(stage.config), sort_keys=False)})
            counts["logged_stages"] += 1
        else:
            parent_id = kept.info.run_id
        done = set()
        for run in children_of.get(parent_id, []):
            if run.data.tags[REBUILD_KEY] in children and run.info.status == "FINISHED":
                done.add(run.data.tags[REBUILD_KEY])
            else:
                delete(run)
        for child_key, record in children.items():
            if child_key in done:
                continue
            cid = record["condition_id"]
            child_id = _new_run(client, experiment_id, cid, condition_params(record),
                                {k: record.get(k) for k in CONDITION_METRICS},
                                {"condition_id": cid, REBUILD_KEY: child_key}, parent_run_id=parent_id,
                                texts={"record.json": json.dumps(record, indent=2)})
            client.set_terminated(child_id, "FINISHED")
            counts["logged_conditions"] += 1
        if kept is None:  # finished last: a rebuild stopped before this leaves it unfinished, to be logged anew
            client.set_terminated(parent_id, "FINISHED")
    return counts
