"""The pipeline's task settings: ``settings.<name>`` (grasp, or a throw direction and v_min) and their profile.

Every per-setting stage (``generate_experts@<name>``, ``refine_eval@<name>``)
looks its task, condition counts, seeds and budgets up here.
"""

from __future__ import annotations

import zlib
from typing import Any, Mapping

from ..conditions import ConditionError, TaskCondition
from ..errors import ConfigError

__all__ = ["setting_of", "task_profile", "setting_salt", "condition_kwargs"]


def setting_of(cfg: Mapping[str, Any], name: str) -> dict[str, Any]:
    """``cfg["settings"][name]``, validated: task grasp, or throw with a valid direction (deg) and v_min (m/s)."""
    settings = cfg.get("settings") or {}
    if name not in settings:
        raise ConfigError(f"setting {name!r} is not defined under settings; defined: {sorted(settings)}")
    spec = dict(settings[name])
    task = spec.get("task")
    if task == "grasp":
        if spec.get("direction_deg") is not None or spec.get("v_min_mps") is not None:
            raise ConfigError(f"settings.{name}: a grasp takes no direction_deg / v_min_mps, got {spec}")
    elif task == "throw":
        try:
            TaskCondition.throw(0.0, 0.0, spec.get("direction_deg"), spec.get("v_min_mps"))
        except (ConditionError, TypeError, ValueError) as err:
            raise ConfigError(f"settings.{name}: {err}") from None
    else:
        raise ConfigError(f"settings.{name}.task must be 'grasp' or 'throw', got {task!r}")
    return spec


def task_profile(cfg: Mapping[str, Any], name: str) -> dict[str, Any]:
    """The profile block (counts, seeds, budgets) of setting ``name``'s task."""
    return dict(cfg["profile"][setting_of(cfg, name)["task"]])


def setting_salt(name: str) -> int:
    """A stable small integer per setting name: separates the seeds of different settings."""
    return zlib.crc32(name.encode()) % 10_007


def condition_kwargs(cfg: Mapping[str, Any], name: str) -> dict[str, Any]:
    """Keyword arguments of :func:`spirob_olr.conditions.sample_conditions` for setting ``name``."""
    spec = setting_of(cfg, name)
    if spec["task"] == "grasp":
        return {"task": "grasp"}
    return {"task": "throw", "direction_deg": float(spec["direction_deg"]), "v_min_mps": float(spec["v_min_mps"])}
