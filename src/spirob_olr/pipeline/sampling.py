"""Training and test condition sets of each setting, sampled on the robot's measured reach."""

from __future__ import annotations

from typing import Any, Mapping

from ..conditions import ReachMap, TaskCondition, sample_conditions
from ..config import scene_from_cfg, workspace_from_cfg
from ..sim.engine import RolloutEngine
from .settings import condition_kwargs, setting_salt, task_profile

__all__ = ["build_reach_map", "condition_sets"]


def build_reach_map(cfg: Mapping[str, Any]) -> ReachMap:
    engine = RolloutEngine(scene_from_cfg(cfg), nthread=int(cfg["parallel"]["nthread"]))
    return ReachMap.build(engine, workspace_from_cfg(cfg))


def condition_sets(cfg: Mapping[str, Any], reach: ReachMap, setting: str) -> dict[str, list[TaskCondition]]:
    """{"train": [...], "test": [...]} conditions of ``setting``, seeded by its task's profile.

    Each set's seed combines the profile's seed with the setting name, so the
    throw directions get different positions and a set is unchanged when
    other settings are added or removed.
    """
    scene, ws, prof = scene_from_cfg(cfg), workspace_from_cfg(cfg), task_profile(cfg, setting)
    units, radius = scene.design.units(), scene.object.radius_m
    return {
        name: sample_conditions(prof[f"n_{name}"], [prof[f"{name}_seed"], setting_salt(setting)], ws, reach, units,
                                radius, **condition_kwargs(cfg, setting))
        for name in ("train", "test")
    }
