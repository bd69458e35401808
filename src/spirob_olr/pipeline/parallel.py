"""Per-condition work in parallel, checkpointed: one JSON file per finished condition.

A killed stage loses nothing: every condition's record is written atomically
as soon as it finishes, and a rerun skips the conditions whose file exists
with the same fingerprint (a hash of the configuration, the job's inputs and
the package's source code), so stale files from another configuration or
another version of the code are recomputed, never reused.

joblib runs the jobs with the backend from the config: ``loky`` (processes
on this machine), or ``dask`` on a cluster (a LocalCluster when no scheduler
address is given). MLflow logging happens in the calling process only
(SQLite dislikes parallel writers): ``on_record`` sees each record as it
arrives.
"""

from __future__ import annotations

import contextlib
import functools
import hashlib
import json
import math
import os
from pathlib import Path
from typing import Any, Callable, Iterator, Mapping, Optional, Sequence

from joblib import Parallel, delayed, parallel_config
from tqdm.auto import tqdm

from ..optim.base import progress_enabled

__all__ = ["fingerprint", "jsonable", "run_conditions", "write_json_atomic", "read_records", "joblib_backend",
           "cached_engine"]


def fingerprint(*parts: Any) -> str:
    """Stable short hash of JSON-serializable parts."""
    blob = json.dumps(parts, sort_keys=True, default=str).encode()
    return hashlib.sha256(blob).hexdigest()[:16]


# Parts of the package that never change a per-condition result: editing a
# figure, the CLI, the report text or the hardware tools keeps the results.
RESULT_NEUTRAL_SOURCES = ("viz/", "hardware/", "cli.py", "tracking.py", "schema.py", "pipeline/report.py",
                          "pipeline/figures.py")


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


def jsonable(data: Any) -> Any:
    """``data`` with NaN / inf floats replaced by None (strict JSON), recursively."""
    if isinstance(data, float):
        return data if math.isfinite(data) else None
    if isinstance(data, dict):
        return {k: jsonable(v) for k, v in data.items()}
    if isinstance(data, (list, tuple)):
        return [jsonable(v) for v in data]
    return data


def write_json_atomic(path: Path, data: Any) -> None:
    """Write ``data`` (made strict-JSON by :func:`jsonable`) so that a reader never sees a partial file."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(path.suffix + f".tmp{os.getpid()}")
    tmp.write_text(json.dumps(jsonable(data), indent=2, sort_keys=True, allow_nan=False) + "\n")
    os.replace(tmp, path)


def read_records(directory: Path, ids: Sequence[str]) -> list[dict]:
    """The records of ``ids`` from ``directory`` (in that order); a missing one is an error."""
    out = []
    for cid in ids:
        path = Path(directory) / f"{cid}.json"
        if not path.is_file():
            raise FileNotFoundError(f"missing result {path}: rerun the stage that writes it")
        out.append(json.loads(path.read_text()))
    return out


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
    write_json_atomic(Path(path), record)
    return record


def run_conditions(
    job: Callable[..., dict],
    items: Sequence[tuple[str, dict]],
    out_dir: Path,
    parallel: Mapping[str, Any],
    key_parts: Any,
    on_record: Optional[Callable[[dict], None]] = None,
    desc: str = "conditions",
) -> list[dict]:
    """Run ``job(**kwargs)`` for each ``(condition_id, kwargs)`` not already done; return all records in order.

    ``key_parts`` (the config that determines the results) enters every
    record's fingerprint together with its kwargs and the package source.
    """
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    keys = {cid: fingerprint(key_parts, kwargs, source_fingerprint()) for cid, kwargs in items}
    done: dict[str, dict] = {}
    for cid, _ in items:
        path = out_dir / f"{cid}.json"
        if path.is_file():
            record = json.loads(path.read_text())
            if record.get("fingerprint") == keys[cid]:
                done[cid] = record
    todo = [(cid, kwargs) for cid, kwargs in items if cid not in done]
    bar = tqdm(total=len(items), initial=len(done), desc=desc, disable=not progress_enabled())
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
    bar.close()
    return [done[cid] for cid, _ in items]


@functools.lru_cache(maxsize=4)
def cached_engine(scene, nthread: int):
    """One RolloutEngine per scene and thread count per worker process."""
    from ..sim.engine import RolloutEngine

    return RolloutEngine(scene, nthread=nthread)
