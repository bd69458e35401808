"""Strict JSON files written atomically: the records, manifests and results of the pipeline and hardware."""

from __future__ import annotations

import json
import math
import os
from pathlib import Path
from typing import Any, Optional

__all__ = ["jsonable", "write_json_atomic"]


def jsonable(data: Any) -> Any:
    """``data`` with NaN / inf floats replaced by None (strict JSON), recursively."""
    if isinstance(data, float):
        return data if math.isfinite(data) else None
    if isinstance(data, dict):
        return {k: jsonable(v) for k, v in data.items()}
    if isinstance(data, (list, tuple)):
        return [jsonable(v) for v in data]
    return data


def write_json_atomic(path: Path, data: Any, indent: Optional[int] = 2) -> None:
    """Write ``data`` (made strict-JSON by :func:`jsonable`) so that a reader never sees a partial file.

    ``indent=None`` writes one compact line (the per-condition records: they are committed to git, in numbers).
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(path.suffix + f".tmp{os.getpid()}")
    separators = None if indent is not None else (",", ":")
    tmp.write_text(json.dumps(jsonable(data), indent=indent, sort_keys=True, allow_nan=False,
                              separators=separators) + "\n")
    os.replace(tmp, path)
