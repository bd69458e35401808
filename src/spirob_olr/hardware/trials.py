"""Which refined records become hardware trials, and the grasps that get an extra obstacle.

The stage hands in the refinement records of each setting (in condition-id
order); the first N of each become trials. A configured share of the grasp
trials gets a stationary cylinder beside the target (the paper's cluttered
grasps) and is re-refined with it in place from the record's p: the stage runs
the pipeline's CMA-ES and hands the records back (this package does not
import the pipeline).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any, Callable, Mapping, Optional, Sequence

import numpy as np

from ..conditions import TaskCondition, overlaps_rest_pose
from ..robot.design import UnitGeometry
from ..robot.mjcf import ObstacleSpec
from .spec import HardwareError, ObstaclePlan, TrialPlan

__all__ = ["Trial", "select_trials", "place_obstacle", "place_obstacles", "apply_rerefinement",
           "HARDWARE_SEED_SALT"]

HARDWARE_SEED_SALT = 7919  # separates the obstacle re-refinement seeds from the pipeline's


@dataclass
class Trial:
    """One hardware execution: id, setting, its index in the setting, condition, p (24,), the source
    record's id and success, and the obstacle step's outcome (None when it has none)."""

    trial_id: str
    setting: str
    index: int
    condition: TaskCondition
    p: np.ndarray
    source: dict = field(default_factory=dict)
    obstacle: Optional[dict] = None


def select_trials(records_by_setting: Mapping[str, Sequence[dict]], plan: TrialPlan) -> list[Trial]:
    """The first ``plan.n_grasp`` records of each grasp setting and ``plan.n_throw_per_direction`` of each
    throw setting, in the order given (only successful ones with ``plan.successful_only``). A record needs
    ``condition`` and ``p``."""
    trials = []
    for setting, records in records_by_setting.items():
        if not records:
            continue
        for i, rec in enumerate(records):
            if "condition" not in rec or "p" not in rec:
                raise HardwareError(f"record {i} of setting {setting!r} lacks 'condition' or 'p'")
        first = TaskCondition.from_dict(records[0]["condition"])
        n = plan.n_throw_per_direction if first.is_throw else plan.n_grasp
        usable = [r for r in records if r.get("success")] if plan.successful_only else list(records)
        for i, rec in enumerate(usable[:n]):
            cond = TaskCondition.from_dict(rec["condition"])
            p = np.asarray(rec["p"], dtype=float)
            if p.shape != (24,):
                raise HardwareError(f"record {rec.get('condition_id', i)!r}: p must have 24 entries, got {p.shape}")
            trials.append(Trial(trial_id=f"{setting}_{i:02d}", setting=setting, index=i, condition=cond, p=p,
                                source={"condition_id": rec.get("condition_id", cond.condition_id),
                                        "success": rec.get("success")}))
    return trials


def place_obstacle(condition: TaskCondition, plan: ObstaclePlan, units: UnitGeometry,
                   object_radius_m: float) -> Optional[ObstacleSpec]:
    """A cylinder beside the target: centre at ``radius + radius_obstacle + clearance`` from the object,
    across the line from the base to it, on the side away from the robot's axis (then the other side, then
    behind the object); None when each place overlaps the robot at rest."""
    p = np.array([condition.object_x_m, condition.object_z_m])
    norm = float(np.linalg.norm(p))
    along = p / norm if norm > 0 else np.array([0.0, 1.0])
    across = np.array([along[1], -along[0]])
    if across[0] * (p[0] if abs(p[0]) > 1e-9 else 1.0) < 0:
        across = -across  # outward: away from the robot's axis x = 0
    distance = object_radius_m + plan.radius_m + plan.clearance_m
    for direction in (across, -across, along):
        c = p + distance * direction
        if not overlaps_rest_pose(units, c[0], c[1], plan.radius_m):
            return ObstacleSpec(x_m=float(c[0]), z_m=float(c[1]), radius_m=float(plan.radius_m))
    return None


def place_obstacles(trials: list[Trial], plan: ObstaclePlan, units: UnitGeometry,
                    object_radius_m: float) -> list[tuple[Trial, TaskCondition]]:
    """The last ``round(fraction * n_grasps)`` grasp trials, each with its condition plus an obstacle.

    A trial with no free place (:func:`place_obstacle`) is marked ``obstacle = {"placed": False}`` and
    left out. The caller re-refines each returned condition (the hardware stage: the pipeline's CMA-ES
    from the trial's p with ``plan.budget`` rollouts, stopping at the first success, its seed salted with
    :data:`HARDWARE_SEED_SALT`) and hands the record to :func:`apply_rerefinement`.
    """
    grasps = [t for t in trials if not t.condition.is_throw]
    n = int(math.floor(plan.fraction * len(grasps) + 0.5))
    placed = []
    for t in grasps[len(grasps) - n:] if n else []:
        obstacle = place_obstacle(t.condition, plan, units, object_radius_m)
        if obstacle is None:
            t.obstacle = {"placed": False}
            continue
        placed.append((t, dataclasses.replace(t.condition, obstacle=obstacle)))
    return placed


def apply_rerefinement(trial: Trial, condition: TaskCondition, record: Mapping[str, Any], seed: int,
                       progress: Optional[Callable[[str], None]] = None) -> None:
    """Give ``trial`` its obstacle ``condition`` and the re-refined p of ``record`` (kept either way; its
    ``obstacle`` dict says whether the re-refinement succeeded, in how many rollouts, with which seed)."""
    obstacle = condition.obstacle
    trial.condition, trial.p = condition, np.asarray(record["p"], dtype=float)
    trial.trial_id = f"{trial.trial_id}_obst"
    trial.obstacle = {"placed": True, "x_m": obstacle.x_m, "z_m": obstacle.z_m, "radius_m": obstacle.radius_m,
                      "rerefine_success": bool(record["success"]), "evaluations": int(record["evaluations"]),
                      "evals_to_success": record["evals_to_success"], "seed": seed}
    if progress:
        progress(f"{trial.trial_id}: obstacle at ({obstacle.x_m:+.3f}, {obstacle.z_m:+.3f}) m, re-refined "
                 f"{'to success' if record['success'] else 'without success'} in {record['evaluations']} rollouts")
