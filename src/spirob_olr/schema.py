"""Typed schema of the whole configuration (conf/ composed, or params.yaml).

Sections that mirror a library dataclass (robot, object, sim, objective,
success, optimizer, model) are derived from it field by field, so a value is
declared once. :func:`validate_config` merges a plain mapping into the
structured schema: an unknown key or a value of the wrong type fails with
the full key named (OmegaConf's message), before any work starts.
"""

from __future__ import annotations

import dataclasses
import typing
from dataclasses import dataclass, field
from typing import Any, Dict, List, Mapping, Optional

from omegaconf import MISSING, OmegaConf
from omegaconf.errors import OmegaConfBaseException

from .hardware.spec import CameraSpec, DynamixelSpec, ExportSpec, ObstaclePlan, TrackerSpec, TrialPlan
from .learn.config import WarmStartConfig
from .objectives import ObjectiveWeights
from .optim.cmaes import CMAESConfig
from .robot.design import DesignError, SpiralDesign
from .robot.mjcf import ObjectSpec, SimOptions
from .success import GraspSuccessSpec

__all__ = ["ConfigError", "validate_config", "Root"]


class ConfigError(DesignError):
    """A configuration value is unknown, mistyped or out of range; the message names the key."""


def _schema_of(cls: type, extra: tuple = ()) -> type:
    """A mutable, OmegaConf-friendly copy of dataclass ``cls`` (tuples become lists), plus ``extra`` fields."""
    hints = typing.get_type_hints(cls)
    specs = []
    for f in dataclasses.fields(cls):
        tp = hints[f.name]
        if f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING:
            specs.append((f.name, List[typing.get_args(tp)[0]] if typing.get_origin(tp) is tuple else tp,
                          field(default=MISSING)))
            continue
        default = f.default if f.default is not dataclasses.MISSING else f.default_factory()
        if typing.get_origin(tp) is tuple:
            tp, default = List[typing.get_args(tp)[0]], list(default)
            specs.append((f.name, tp, field(default_factory=lambda d=default: list(d))))
        else:
            specs.append((f.name, tp, field(default=default)))
    return dataclasses.make_dataclass(f"{cls.__name__}Schema", specs + list(extra))


RobotSchema = _schema_of(SpiralDesign)
ObjectSchema = _schema_of(ObjectSpec)
SimSchema = _schema_of(SimOptions)
ObjectiveSchema = _schema_of(ObjectiveWeights)
SuccessSchema = _schema_of(GraspSuccessSpec, extra=(("max_direction_error_deg", float, field(default=5.0)),
                                                   ("min_hold_fraction", float, field(default=0.0)),
                                                   ("verify_timestep_divisor", int, field(default=4)),
                                                   ("verify_worst_cost", bool, field(default=False))))
OptimizerSchema = _schema_of(CMAESConfig, extra=(
    ("name", str, field(default="cmaes")),
    ("budget", int, field(default=1500)),
    ("stop_on_success", bool, field(default=True)),
))
ModelSchema = _schema_of(WarmStartConfig)


@dataclass
class TaskSchema:
    name: str = "grasp"
    direction_deg: Optional[float] = None
    v_min_mps: float = 0.0


@dataclass
class MotorSchema:
    command_rate_hz: float = MISSING
    rate_limit_mm_s: Optional[float] = MISSING


@dataclass
class ActuationSchema:
    phase_width: float = 0.04
    motor: MotorSchema = field(default_factory=MotorSchema)
    bounds: Dict[str, List[float]] = field(default_factory=dict)


@dataclass
class ParallelSchema:
    backend: str = "loky"
    n_jobs: int = 1
    nthread: int = 2
    scheduler_address: Optional[str] = None


@dataclass
class TrackingSchema:
    store: str = "mlflow.db"
    experiment: str = "spirob-olr"


@dataclass
class TaskProfileSchema:
    """Condition counts, seeds and budgets of one task (for throws: per direction setting)."""

    n_train: int = 84
    n_test: int = 500
    train_seed: int = 1
    test_seed: int = 2
    expert_budget: int = 2000
    refine_budget: int = 2000


@dataclass
class BaselinesProfileSchema:
    """Which baseline refiners run on which settings, on the first n_test test conditions of each."""

    methods: List[str] = field(default_factory=lambda: ["de", "spsa", "turbo", "nelder_mead", "ws_cmaes",
                                                         "nearest_cmaes"])
    settings: List[str] = field(default_factory=lambda: ["grasp"])
    n_test: int = 5


@dataclass
class AblationsProfileSchema:
    """Which grasp ablations run, on the first n_test grasp test conditions."""

    names: List[str] = field(default_factory=lambda: ["no_wrap", "no_gap", "no_nn"])
    n_test: int = 8


@dataclass
class ProfileSchema:
    name: str = "quick"
    settings: List[str] = field(default_factory=lambda: ["grasp", "throw135", "throw45", "throw90"])
    grasp: TaskProfileSchema = field(default_factory=TaskProfileSchema)
    throw: TaskProfileSchema = field(default_factory=TaskProfileSchema)
    expert_stop_on_success: bool = False
    baselines: BaselinesProfileSchema = field(default_factory=BaselinesProfileSchema)
    ablations: AblationsProfileSchema = field(default_factory=AblationsProfileSchema)


@dataclass
class SettingSchema:
    """One task setting of the pipeline: grasp, or a throw direction (deg from +x in the x-z plane) and v_min."""

    task: str = "grasp"
    direction_deg: Optional[float] = None
    v_min_mps: Optional[float] = None


@dataclass
class SolveSchema:
    x_m: float = -0.04
    z_m: float = 0.40
    out: str = "outputs/solve"


@dataclass
class WorkspaceSchema:
    x_range_m: List[float] = field(default_factory=lambda: [-0.228, 0.227])
    z_range_m: List[float] = field(default_factory=lambda: [-0.100, 0.450])


HardwareTrialsSchema = _schema_of(TrialPlan)
HardwareObstacleSchema = _schema_of(ObstaclePlan)
HardwareExportSchema = _schema_of(ExportSpec)
HardwareCameraSchema = _schema_of(CameraSpec)
HardwareTrackerSchema = _schema_of(TrackerSpec)
HardwareDynamixelSchema = _schema_of(DynamixelSpec)


@dataclass
class HardwareSchema:
    """The hardware stage (spirob_olr.hardware.spec.HardwareConfig): backend, dry run, and its subsections."""

    backend: str = "sim"
    dry_run: bool = False
    n_jobs: int = 2
    real_video_dir: Optional[str] = None
    trials: HardwareTrialsSchema = field(default_factory=HardwareTrialsSchema)  # type: ignore[valid-type]
    obstacle: HardwareObstacleSchema = field(default_factory=HardwareObstacleSchema)  # type: ignore[valid-type]
    export: HardwareExportSchema = field(default_factory=HardwareExportSchema)  # type: ignore[valid-type]
    camera: HardwareCameraSchema = field(default_factory=HardwareCameraSchema)  # type: ignore[valid-type]
    tracker: HardwareTrackerSchema = field(default_factory=HardwareTrackerSchema)  # type: ignore[valid-type]
    dynamixel: HardwareDynamixelSchema = field(default_factory=HardwareDynamixelSchema)  # type: ignore[valid-type]


@dataclass
class Root:
    robot: Any = field(default_factory=RobotSchema)
    object: Any = field(default_factory=ObjectSchema)
    sim: Any = field(default_factory=SimSchema)
    task: TaskSchema = field(default_factory=TaskSchema)
    objective: Any = field(default_factory=ObjectiveSchema)
    success: Any = field(default_factory=SuccessSchema)
    actuation: ActuationSchema = field(default_factory=ActuationSchema)
    optimizer: Any = field(default_factory=OptimizerSchema)
    model: Any = field(default_factory=ModelSchema)
    profile: ProfileSchema = field(default_factory=ProfileSchema)
    tracking: TrackingSchema = field(default_factory=TrackingSchema)
    parallel: ParallelSchema = field(default_factory=ParallelSchema)
    solve: SolveSchema = field(default_factory=SolveSchema)
    workspace: WorkspaceSchema = field(default_factory=WorkspaceSchema)
    settings: Dict[str, SettingSchema] = field(default_factory=dict)
    hardware: HardwareSchema = field(default_factory=HardwareSchema)
    seed: int = 0
    horizon_s: float = 3.5


_SECTION_SCHEMAS = {"robot": RobotSchema, "object": ObjectSchema, "sim": SimSchema, "objective": ObjectiveSchema,
                    "success": SuccessSchema, "optimizer": OptimizerSchema, "model": ModelSchema}


def validate_config(cfg: Mapping[str, Any]) -> dict[str, Any]:
    """Type-check ``cfg`` against the schema; returns it as a plain dict (missing keys get defaults)."""
    root = OmegaConf.structured(Root)
    for name, schema in _SECTION_SCHEMAS.items():  # ``Any`` fields: attach their typed section schema
        OmegaConf.update(root, name, OmegaConf.structured(schema), merge=False)
    try:
        merged = OmegaConf.merge(root, OmegaConf.create(dict(cfg)))
    except OmegaConfBaseException as err:
        raise ConfigError(f"invalid configuration: {err}") from None
    return OmegaConf.to_container(merged, resolve=True)
