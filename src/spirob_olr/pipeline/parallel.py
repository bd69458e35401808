"""Per-condition work in parallel, checkpointed: one JSON file per finished condition.

A killed stage loses nothing: every condition's record is written atomically
as soon as it finishes, and a rerun skips the conditions whose file exists
with the same fingerprint. The fingerprint hashes the job's keyword arguments
(the caller passes only result-relevant values there: the typed problem
config :class:`~spirob_olr.config.ProblemSpec`, the condition, budget, seed,
start, method and its options, cost overrides) and the package's result-relevant source code, so a record from
another configuration or another version of the code is recomputed, never
reused, while settings that cannot change a result (``job_options``: e.g.
thread counts) never invalidate one.

Every record carries a checksum of its content: a truncated, garbage or
hand-edited record is named in a warning, moved aside to ``<name>.json.corrupt``
and recomputed (:func:`run_conditions`), or refused with an error naming the
file (:func:`read_records`).

joblib runs the jobs with the backend from the config: ``loky`` (processes
on this machine), or ``dask`` on a cluster (a LocalCluster when no scheduler
address is given). MLflow logging happens in the calling process only
(SQLite dislikes parallel writers): ``on_record`` sees each record as it
arrives.
"""

from __future__ import annotations

import contextlib
import dataclasses
import functools
import hashlib
import json
import logging
import os
from pathlib import Path
from typing import Any, Callable, Iterator, Mapping, Optional, Sequence

import numpy as np
from joblib import Parallel, delayed, parallel_config
from tqdm.auto import tqdm

from ..jsonio import jsonable, write_json_atomic
from ..optim.base import progress_enabled
from ..progress import ProgressLog
from ..sim.cache import cached_engine

__all__ = ["fingerprint", "jsonable", "run_conditions", "write_json_atomic", "read_records", "read_record",
           "record_checksum", "RecordError", "joblib_backend", "cached_engine", "source_fingerprint"]

log = logging.getLogger(__name__)


def _canonical(value: Any) -> Any:
    """A JSON-able stand-in for a value :mod:`json` cannot encode: a dataclass (e.g. the jobs'
    :class:`~spirob_olr.config.ProblemSpec`) as its type name and fields, a numpy array as a list, a numpy
    scalar as a Python number; anything else is an error, never its (address-bearing) repr."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {"__dataclass__": type(value).__qualname__,
                **{f.name: getattr(value, f.name) for f in dataclasses.fields(value)}}
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, Path):
        return str(value)
    raise TypeError(f"cannot fingerprint a {type(value).__name__}: pass plain values, dataclasses or arrays")


def fingerprint(*parts: Any) -> str:
    """Stable short hash of parts: JSON values, dataclasses (field by field) and numpy arrays, at any depth."""
    blob = json.dumps(parts, sort_keys=True, default=_canonical).encode()
    return hashlib.sha256(blob).hexdigest()[:16]


# Parts of the package that never change a per-condition result: editing a
# figure, the CLI, the report text, progress lines, stop handling or the
# hardware tools keeps the results.
RESULT_NEUTRAL_SOURCES = ("viz/", "hardware/", "cli.py", "tracking.py", "schema.py", "progress.py",
                          "pipeline/report.py", "pipeline/figures.py", "pipeline/provenance.py",
                          "pipeline/stopping.py", "pipeline/solve.py")


@functools.lru_cache(maxsize=1)
def source_fingerprint() -> str:
    """Hash of the package's Python files that can change a result (a code change invalidates results)."""
    package = Path(__file__).resolve().parents[1]
    digest = hashlib.sha256()
    for path in sorted(package.rglob("*.py")):
        if path.relative_to(package).as_posix().startswith(RESULT_NEUTRAL_SOURCES):
            continue
        digest.update(str(path.relative_to(package)).encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()[:16]


class RecordError(ValueError):
    """A per-condition record that cannot be trusted.

    ``kind``: "unreadable" (not a JSON object), "tampered" (content does not match its checksum) or
    "unverifiable" (no checksum: written by an older version).
    """

    def __init__(self, message: str, kind: str):
        super().__init__(message)
        self.kind = kind


def record_checksum(record: Mapping[str, Any]) -> str:
    """SHA-256 (16 hex digits) of a record's canonical JSON, its own ``checksum`` entry left out."""
    content = {k: v for k, v in record.items() if k != "checksum"}
    blob = json.dumps(content, sort_keys=True, allow_nan=False, separators=(",", ":")).encode()
    return hashlib.sha256(blob).hexdigest()[:16]


def read_record(path: Path) -> dict:
    """The record in ``path``, verified against its checksum; :class:`RecordError` naming the file otherwise."""
    path = Path(path)
    try:
        record = json.loads(path.read_text())
    except ValueError as err:  # JSONDecodeError, UnicodeDecodeError
        raise RecordError(f"unreadable record {path}: {err}", "unreadable") from None
    if not isinstance(record, dict):
        raise RecordError(f"unreadable record {path}: a JSON object was expected, got {type(record).__name__}",
                          "unreadable")
    if "checksum" not in record:
        raise RecordError(f"unverifiable record {path}: it has no checksum (written before records carried one)",
                          "unverifiable")
    if record["checksum"] != record_checksum(record):
        raise RecordError(f"tampered record {path}: its content does not match its checksum {record['checksum']}",
                          "tampered")
    return record


def read_records(directory: Path, ids: Sequence[str]) -> list[dict]:
    """The verified records of ``ids`` from ``directory`` (in that order); a missing or bad one is an error."""
    out = []
    for cid in ids:
        path = Path(directory) / f"{cid}.json"
        if not path.is_file():
            raise FileNotFoundError(f"missing result {path}: rerun the stage that writes it")
        try:
            out.append(read_record(path))
        except RecordError as err:
            raise RecordError(f"{err}; rerun the stage that writes it (`dvc repro`), which moves it aside "
                              "and recomputes it", err.kind) from None
    return out


def _reusable_record(path: Path, key: str) -> Optional[dict]:
    """The record in ``path`` if it is intact and was written under fingerprint ``key``, else None.

    A corrupt or tampered file is moved aside to ``<name>.json.corrupt`` (with a warning naming it) so that
    it is recomputed and never read again; a stale one (another fingerprint) is simply overwritten.
    """
    if not path.is_file():
        return None
    try:
        record = read_record(path)
    except RecordError as err:
        if err.kind == "unverifiable":
            log.info("%s; recomputing it", err)
            return None
        aside = path.with_name(path.name + ".corrupt")
        os.replace(path, aside)
        log.warning("%s; moved aside to %s and recomputing it", err, aside.name)
        return None
    if record.get("fingerprint") != key:
        log.info("stale record %s (another configuration or code version); recomputing it", path)
        return None
    return record


@contextlib.contextmanager
def joblib_backend(parallel: Mapping[str, Any]) -> Iterator[int]:
    """Activate the configured joblib backend; yields n_jobs."""
    backend, n_jobs = parallel["backend"], int(parallel["n_jobs"])
    if backend in ("loky", "threading", "sequential"):
        with parallel_config(backend=backend, n_jobs=n_jobs):
            yield n_jobs
    elif backend == "dask":
        from dask.distributed import Client, LocalCluster

        address = parallel.get("scheduler_address")
        with contextlib.ExitStack() as stack:
            if address:
                client = stack.enter_context(Client(address))
            else:
                cluster = stack.enter_context(LocalCluster(n_workers=max(1, n_jobs), threads_per_worker=1,
                                                           processes=True, dashboard_address=None))
                client = stack.enter_context(Client(cluster))
            with parallel_config(backend="dask", n_jobs=n_jobs):
                yield len(client.scheduler_info()["workers"]) or n_jobs
    else:
        raise ValueError(f"parallel.backend must be loky, threading, sequential or dask, got {backend!r}")


def _run_and_save(job: Callable[..., dict], kwargs: dict, path: str, key: str) -> dict:
    record = jsonable({**job(**kwargs), "fingerprint": key})
    record["checksum"] = record_checksum(record)
    write_json_atomic(Path(path), record, indent=None)
    return record


def run_conditions(
    job: Callable[..., dict],
    items: Sequence[tuple[str, dict]],
    out_dir: Path,
    parallel: Mapping[str, Any],
    *,
    key_parts: Any = None,
    job_options: Optional[Mapping[str, Any]] = None,
    on_record: Optional[Callable[[dict], None]] = None,
    desc: str = "conditions",
) -> list[dict]:
    """Run ``job(**kwargs, **job_options)`` for each ``(condition_id, kwargs)`` not already done; all records in order.

    A record's fingerprint hashes its ``kwargs``, ``key_parts`` (anything
    else that determines the results, e.g. an input file's hash) and the
    package's result-relevant source; ``job_options`` (values that cannot
    change a result, such as a thread count) are passed to every job but are
    not hashed. So ``kwargs`` must hold the result-relevant inputs only.
    """
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    options = dict(job_options or {})
    keys = {cid: fingerprint(key_parts, kwargs, source_fingerprint()) for cid, kwargs in items}
    done: dict[str, dict] = {}
    for cid, _ in items:
        record = _reusable_record(out_dir / f"{cid}.json", keys[cid])
        if record is not None:
            done[cid] = record
    todo = [(cid, {**kwargs, **options}) for cid, kwargs in items if cid not in done]
    bar = tqdm(total=len(items), initial=len(done), desc=desc, disable=not progress_enabled())
    # without a terminal (nohup, CI, a log file) one line per finished condition instead of the bar
    progress = ProgressLog(total=len(todo), desc=desc, every_unit=True)
    if done and progress.enabled:
        print(f"{desc}: {len(done)}/{len(items)} records reused, {len(todo)} to run", file=progress.stream,
              flush=True)
    if todo:
        with joblib_backend(parallel) as n_jobs:
            tasks = (delayed(_run_and_save)(job, kwargs, str(out_dir / f"{cid}.json"), keys[cid])
                     for cid, kwargs in todo)
            results = Parallel(n_jobs=n_jobs, return_as="generator_unordered")(tasks) if n_jobs != 1 else (
                _run_and_save(job, kwargs, str(out_dir / f"{cid}.json"), keys[cid]) for cid, kwargs in todo)
            for record in results:
                done[record["condition_id"]] = record
                if on_record is not None:
                    on_record(record)
                bar.update(1)
                progress.update(success=bool(record.get("success")))
    bar.close()
    return [done[cid] for cid, _ in items]
