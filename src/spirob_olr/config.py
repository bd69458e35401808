"""Plain config mappings (composed by Hydra into params.yaml) -> typed specs.

The library never reads config files; stages and the CLI load params.yaml or
compose conf/ and hand the resulting mappings to these functions.
"""

from __future__ import annotations

import copy
import dataclasses
from dataclasses import dataclass
from typing import Any, Mapping

from .actuation import MotorSpec, ParamBounds
from .conditions import TaskCondition, Workspace
from .objectives import ObjectiveWeights
from .optim import CMAESConfig
from .problem import Problem
from .robot.design import DesignError, SpiralDesign
from .robot.mjcf import ObjectSpec, ObstacleSpec, SceneSpec, SimOptions
from .sim.engine import RolloutEngine
from .strict import from_mapping
from .success import GraspSuccessSpec

__all__ = ["from_mapping", "scene_from_cfg", "weights_from_cfg", "bounds_from_cfg", "grasp_spec_from_cfg",
           "cmaes_from_cfg", "motor_from_cfg", "condition_from_cfg", "ProblemSpec", "problem_spec_from_cfg",
           "workspace_from_cfg"]


def scene_from_cfg(cfg: Mapping[str, Any]) -> SceneSpec:
    """SceneSpec from the ``robot``, ``object``, ``sim``, ``actuation.motor`` and optional ``obstacle`` sections."""
    obstacle = cfg.get("obstacle")  # optional, not a conf/ key: a scene with a fixed extra cylinder
    speed = cfg["actuation"]["motor"]["rate_limit_mm_s"]
    return SceneSpec(
        no_load_speed_mm_s=None if speed is None else float(speed),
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


@dataclass(frozen=True)
class ProblemSpec:
    """The typed, result-relevant config of a per-condition job: what builds its Problem and refines it.

    Built once per run from the config mapping (:func:`problem_spec_from_cfg`, at the stage, CLI command or
    benchmark) and handed down to every job; a record's fingerprint hashes it (its fields, arrays as lists),
    so it holds exactly what can change a result and nothing else.

    Args:
        scene: the robot, object and simulation options (and an optional fixed obstacle).
        bounds: the parameter search box (raw p units, (24,) each).
        weights: outcome-cost weights (``objective``).
        grasp_spec: grasp success thresholds (``success``).
        motor: the tendon motors that execute u(t; p) (``actuation.motor``, ``robot.stroke_mm``,
            ``sim.slack_fraction``).
        horizon_s: control horizon T (s).
        max_direction_error_deg: throw success threshold (deg).
        min_hold_fraction: throw hold test, in [0, 1] (0 = none).
        phase_width: transition width of g(t)'s phase functions (dimensionless).
        verify_timestep_divisor: successes are re-checked at timestep / this (1 = no re-check).
        verify_worst_cost: a failed re-check scores the worse of its two costs.
        sigma0: every refiner's initial step, unit-box coordinates in (0, 1] (``optimizer.sigma0``).
        refiners: ``cfg["refiners"]``: method name -> Hydra ``_target_`` spec (``optim.registry.refine``).
    """

    scene: SceneSpec
    bounds: ParamBounds
    weights: ObjectiveWeights
    grasp_spec: GraspSuccessSpec
    motor: MotorSpec
    horizon_s: float
    max_direction_error_deg: float
    min_hold_fraction: float
    phase_width: float
    verify_timestep_divisor: int
    verify_worst_cost: bool
    sigma0: float
    refiners: Mapping[str, Mapping[str, Any]]

    def problem(self, engine: RolloutEngine, condition: TaskCondition) -> Problem:
        """Problem binding ``engine`` and ``condition`` with this cost, search box and success tests."""
        return Problem(engine=engine, condition=condition, bounds=self.bounds, weights=self.weights,
                       grasp_spec=self.grasp_spec, horizon_s=self.horizon_s,
                       max_direction_error_deg=self.max_direction_error_deg, min_hold_fraction=self.min_hold_fraction,
                       phase_width=self.phase_width, motor=self.motor,
                       verify_timestep_divisor=self.verify_timestep_divisor, verify_worst_cost=self.verify_worst_cost)

    def with_weights(self, overrides: Mapping[str, Any]) -> "ProblemSpec":
        """This spec with objective weights ``overrides`` (e.g. ``{"w_gap": 0.0}``, an ablation) replaced."""
        known = {f.name for f in dataclasses.fields(ObjectiveWeights)}
        unknown = sorted(set(overrides) - known)
        if unknown:
            raise ValueError(f"cost overrides {unknown} are not objective weights; known: {sorted(known)}")
        return dataclasses.replace(self, weights=dataclasses.replace(self.weights, **overrides))


def problem_spec_from_cfg(cfg: Mapping[str, Any]) -> ProblemSpec:
    """The :class:`ProblemSpec` of the ``robot``, ``object``, ``sim`` (optional ``obstacle``), ``objective``,
    ``success``, ``actuation``, ``horizon_s``, ``optimizer.sigma0`` and ``refiners`` sections."""
    success = cfg["success"]
    return ProblemSpec(scene=scene_from_cfg(cfg), bounds=bounds_from_cfg(cfg), weights=weights_from_cfg(cfg),
                       grasp_spec=grasp_spec_from_cfg(cfg), motor=motor_from_cfg(cfg),
                       horizon_s=float(cfg["horizon_s"]),
                       max_direction_error_deg=float(success["max_direction_error_deg"]),
                       min_hold_fraction=float(success["min_hold_fraction"]),
                       phase_width=float(cfg["actuation"]["phase_width"]),
                       verify_timestep_divisor=int(success["verify_timestep_divisor"]),
                       verify_worst_cost=bool(success["verify_worst_cost"]),
                       sigma0=float(cfg["optimizer"]["sigma0"]),
                       refiners=copy.deepcopy({k: dict(v) for k, v in cfg["refiners"].items()}))


def workspace_from_cfg(cfg: Mapping[str, Any]) -> Workspace:
    return from_mapping(Workspace, {k: tuple(v) for k, v in cfg["workspace"].items()}, "workspace")
