"""Training and test condition sets, sampled on the robot's measured reach."""

from __future__ import annotations

from typing import Any, Mapping

from ..conditions import ReachMap, TaskCondition, sample_conditions
from ..config import scene_from_cfg, workspace_from_cfg
from ..sim.engine import RolloutEngine

__all__ = ["build_reach_map", "grasp_condition_sets"]


def build_reach_map(cfg: Mapping[str, Any]) -> ReachMap:
    engine = RolloutEngine(scene_from_cfg(cfg), nthread=int(cfg["parallel"]["nthread"]))
    return ReachMap.build(engine, workspace_from_cfg(cfg))


def grasp_condition_sets(cfg: Mapping[str, Any], reach: ReachMap) -> dict[str, list[TaskCondition]]:
    """{"train": [...], "test": [...]} grasp conditions, seeded by the profile (different seeds per set)."""
    scene, ws, prof = scene_from_cfg(cfg), workspace_from_cfg(cfg), cfg["profile"]["grasp"]
    units, radius = scene.design.units(), scene.object.radius_m
    return {
        name: sample_conditions(prof[f"n_{name}"], prof[f"{name}_seed"], ws, reach, units, radius, task="grasp")
        for name in ("train", "test")
    }
