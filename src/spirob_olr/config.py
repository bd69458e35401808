"""Plain config mappings (composed by Hydra into params.yaml) -> typed specs.

The library never reads config files; stages and the CLI load params.yaml or
compose conf/ and hand the resulting mappings to these functions.
"""

from __future__ import annotations

from typing import Any, Mapping

from .actuation import MotorSpec, ParamBounds
from .conditions import TaskCondition, Workspace
from .objectives import ObjectiveWeights
from .optim import CMAESConfig
from .problem import Problem
from .robot.design import DesignError, SpiralDesign
from .robot.mjcf import ObjectSpec, ObstacleSpec, SceneSpec, SimOptions
from .strict import from_mapping
from .success import GraspSuccessSpec

__all__ = ["from_mapping", "scene_from_cfg", "weights_from_cfg", "bounds_from_cfg", "grasp_spec_from_cfg",
           "cmaes_from_cfg", "motor_from_cfg", "condition_from_cfg", "problem_from_cfg", "workspace_from_cfg"]

def scene_from_cfg(cfg: Mapping[str, Any]) -> SceneSpec:
    """SceneSpec from the ``robot``, ``object``, ``sim`` and optional ``obstacle`` sections."""
    obstacle = cfg.get("obstacle")  # optional, not a conf/ key: a scene with a fixed extra cylinder
    return SceneSpec(
        design=from_mapping(SpiralDesign, cfg["robot"], "robot"),
        object=from_mapping(ObjectSpec, cfg["object"], "object"),
        sim=from_mapping(SimOptions, cfg["sim"], "sim"),
        obstacle=from_mapping(ObstacleSpec, obstacle, "obstacle") if obstacle else None,
    )


def weights_from_cfg(cfg: Mapping[str, Any]) -> ObjectiveWeights:
    return from_mapping(ObjectiveWeights, cfg["objective"], "objective")


def bounds_from_cfg(cfg: Mapping[str, Any]) -> ParamBounds:
    return ParamBounds.from_dict(cfg["actuation"]["bounds"])


def motor_from_cfg(cfg: Mapping[str, Any]) -> MotorSpec:
    """The tendon motors of ``actuation.motor``; stroke from ``robot``, start limit = ``sim.slack_fraction``."""
    motor = cfg["actuation"]["motor"]
    rate = motor["rate_limit_mm_s"]
    return MotorSpec(command_rate_hz=float(motor["command_rate_hz"]),
                     rate_limit_mm_s=None if rate is None else float(rate),
                     stroke_mm=float(cfg["robot"]["stroke_mm"]), start_limit=float(cfg["sim"]["slack_fraction"]))


_THROW_SUCCESS_KEYS = ("max_direction_error_deg", "min_hold_fraction", "verify_timestep_divisor", "verify_worst_cost")


def grasp_spec_from_cfg(cfg: Mapping[str, Any]) -> GraspSuccessSpec:
    values = {k: v for k, v in cfg["success"].items()
              if k not in _THROW_SUCCESS_KEYS}
    return from_mapping(GraspSuccessSpec, values, "success")


def cmaes_from_cfg(cfg: Mapping[str, Any]) -> CMAESConfig:
    opt = cfg["optimizer"]
    if opt["name"] != "cmaes":
        raise DesignError(f"optimizer.name must be 'cmaes' here, got {opt['name']!r}")
    return CMAESConfig(sigma0=opt["sigma0"], popsize=opt["popsize"], stall_generations=opt["stall_generations"],
                       restart_kick=opt["restart_kick"], restart_popsize_factor=opt["restart_popsize_factor"])


def condition_from_cfg(cfg: Mapping[str, Any], x_m: float, z_m: float) -> TaskCondition:
    """TaskCondition of the configured task at object start (x_m, z_m)."""
    task = cfg["task"]
    if task["name"] == "grasp":
        return TaskCondition.grasp(x_m, z_m)
    if task["name"] == "throw":
        if task["direction_deg"] is None:
            raise DesignError("task.direction_deg must be set for task=throw")
        return TaskCondition.throw(x_m, z_m, task["direction_deg"], task["v_min_mps"])
    raise DesignError(f"task.name must be 'grasp' or 'throw', got {task['name']!r}")


def problem_from_cfg(cfg: Mapping[str, Any], engine, condition: TaskCondition) -> Problem:
    """Problem binding ``engine`` and ``condition`` with the configured cost, box and success tests."""
    return Problem(engine=engine, condition=condition, bounds=bounds_from_cfg(cfg),
                   weights=weights_from_cfg(cfg), grasp_spec=grasp_spec_from_cfg(cfg),
                   horizon_s=float(cfg["horizon_s"]),
                   max_direction_error_deg=float(cfg["success"]["max_direction_error_deg"]),
                   min_hold_fraction=float(cfg["success"]["min_hold_fraction"]),
                   phase_width=float(cfg["actuation"]["phase_width"]), motor=motor_from_cfg(cfg),
                   verify_timestep_divisor=int(cfg["success"]["verify_timestep_divisor"]),
                   verify_worst_cost=bool(cfg["success"]["verify_worst_cost"]))


def workspace_from_cfg(cfg: Mapping[str, Any]) -> Workspace:
    return from_mapping(Workspace, {k: tuple(v) for k, v in cfg["workspace"].items()}, "workspace")
