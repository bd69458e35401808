"""Typed schema of the configuration: the keys of every conf/ group, their types, none of their values.

conf/ holds every value once. Each group file composes onto its schema here
(``defaults: [/schema/<group>@_here_, _self_]``), registered in Hydra's
ConfigStore by :func:`register_schemas` (the ``hydra_plugins.spirob_olr``
plugin calls it whenever Hydra starts: the CLI, ``dvc exp run``, the
tests), so composition rejects an unknown key or a wrong type naming the
key, and a key a group file leaves out stays ``???`` (missing) instead of
silently taking a value from somewhere else.
:func:`validate_config` checks a whole composed mapping (params.yaml)
against :class:`Root`: a missing key, an unknown key or a wrong type fails
with the full key named, before any work starts.

Every field is required (``MISSING``) unless it genuinely has no conf/ value
(a grasp setting's direction). Sections that mirror a library dataclass
(``SpiralDesign``, ``CMAESConfig``, ``HardwareConfig``, ...) list exactly its
fields (tests/test_defaults.py checks the names); they are spelled out here,
not derived, so that this module imports nothing of the library and Hydra
can load it cheaply before any composition. Field order is the group
files' key order, which is the order of params.yaml.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Dict, List, Mapping, Optional

from omegaconf import MISSING, OmegaConf
from omegaconf.errors import MissingMandatoryValue, OmegaConfBaseException

from .errors import ConfigError

__all__ = ["ConfigError", "validate_config", "register_schemas", "Root", "GROUP_SCHEMAS", "SCHEMA_GROUP"]


@dataclass
class RobotSchema:
    """:class:`spirob_olr.robot.design.SpiralDesign`."""

    length_m: float = MISSING
    base_width_m: float = MISSING
    tip_width_m: float = MISSING
    delta_theta_deg: float = MISSING
    thickness_m: float = MISSING
    density_kg_m3: float = MISSING
    hole_fraction_base: float = MISSING
    hole_fraction_tip: float = MISSING
    clamped_units: int = MISSING
    stroke_mm: float = MISSING
    tendon_max_force_n: float = MISSING
    servo_position_gain_n_per_m: float = MISSING
    servo_reflected_mass_kg: float = MISSING
    stiffness_profile_s: List[float] = MISSING
    stiffness_profile_nm_per_rad: List[float] = MISSING
    damping_ratio: float = MISSING
    joint_limit_fraction: float = MISSING
    channel_closure_margin_deg: float = MISSING
    n_body_samples: int = MISSING


@dataclass
class ObjectSchema:
    """:class:`spirob_olr.robot.mjcf.ObjectSpec`."""

    radius_m: float = MISSING
    height_m: float = MISSING
    mass_kg: float = MISSING
    table_friction: float = MISSING
    contact_friction: float = MISSING
    linear_damping_ns_per_m: float = MISSING


@dataclass
class SimSchema:
    """:class:`spirob_olr.robot.mjcf.SimOptions`."""

    timestep_s: float = MISSING
    integrator: str = MISSING
    solver: str = MISSING
    cone: str = MISSING
    impratio: float = MISSING
    iterations: int = MISSING
    slack_fraction: float = MISSING
    contact_timeconst_s: float = MISSING
    limit_timeconst_s: float = MISSING


@dataclass
class ObjectiveSchema:
    """:class:`spirob_olr.objectives.ObjectiveWeights`."""

    w_wrap: float = MISSING
    w_gap: float = MISSING
    w_dir: float = MISSING
    w_vel: float = MISSING
    delta: float = MISSING
    failure_penalty: float = MISSING
    wrap_either_way: bool = MISSING
    speed_hinge: bool = MISSING
    speed_margin: float = MISSING
    direction_angle: bool = MISSING
    w_hold: float = MISSING
    hold_window_s: float = MISSING


@dataclass
class SuccessSchema:
    """:class:`spirob_olr.success.GraspSuccessSpec`, then the throw test and the re-check (``Problem``)."""

    near_distance_m: float = MISSING
    min_coverage_deg: float = MISSING
    min_units_in_contact: int = MISSING
    push_force_n: float = MISSING
    push_directions: int = MISSING
    push_duration_s: float = MISSING
    max_push_displacement_m: float = MISSING
    max_direction_error_deg: float = MISSING
    min_hold_fraction: float = MISSING
    verify_timestep_divisor: int = MISSING
    verify_worst_cost: bool = MISSING


@dataclass
class MotorSchema:
    """:class:`spirob_olr.actuation.MotorSpec` (stroke from ``robot``, start limit from ``sim``)."""

    command_rate_hz: float = MISSING
    rate_limit_mm_s: Optional[float] = MISSING


@dataclass
class ActuationSchema:
    phase_width: float = MISSING
    bounds: Dict[str, List[float]] = MISSING
    motor: MotorSchema = field(default_factory=MotorSchema)


@dataclass
class OptimizerSchema:
    """``name``, then :class:`spirob_olr.optim.cmaes.CMAESConfig`, then the budget and the stop rule."""

    name: str = MISSING
    sigma0: float = MISSING
    popsize: int = MISSING
    stall_generations: int = MISSING
    restart_kick: float = MISSING
    restart_popsize_factor: float = MISSING
    budget: int = MISSING
    stop_on_success: bool = MISSING


@dataclass
class ModelSchema:
    """:class:`spirob_olr.learn.config.WarmStartConfig`."""

    hidden_sizes: List[int] = MISSING
    activation: str = MISSING
    learning_rate: float = MISSING
    weight_decay: float = MISSING
    max_epochs: int = MISSING
    early_stopping_patience: int = MISSING
    batch_size: int = MISSING
    val_fraction: float = MISSING
    seed: int = MISSING
    mirror_augment: bool = MISSING
    successes_only: bool = MISSING
    start: str = MISSING
    start_candidates: int = MISSING


@dataclass
class TaskProfileSchema:
    """Condition counts, seeds and budgets of one task (for throws: per direction setting)."""

    n_train: int = MISSING
    n_test: int = MISSING
    train_seed: int = MISSING
    test_seed: int = MISSING
    expert_budget: int = MISSING
    refine_budget: int = MISSING


@dataclass
class BaselinesProfileSchema:
    """Which baseline refiners run on which settings, on the first n_test test conditions of each."""

    methods: List[str] = MISSING
    settings: List[str] = MISSING
    n_test: int = MISSING


@dataclass
class AblationsProfileSchema:
    """Which grasp ablations run, on the first n_test grasp test conditions; cost_start: the warm start of the
    cost ablations (no_wrap, no_gap), one of learn.config.START_KINDS."""

    names: List[str] = MISSING
    n_test: int = MISSING
    cost_start: str = MISSING


@dataclass
class ProfileSchema:
    name: str = MISSING
    settings: List[str] = MISSING
    grasp: TaskProfileSchema = field(default_factory=TaskProfileSchema)
    throw: TaskProfileSchema = field(default_factory=TaskProfileSchema)
    expert_stop_on_success: bool = MISSING
    baselines: BaselinesProfileSchema = field(default_factory=BaselinesProfileSchema)
    ablations: AblationsProfileSchema = field(default_factory=AblationsProfileSchema)


@dataclass
class TrackingSchema:
    store: str = MISSING
    experiment: str = MISSING


@dataclass
class ParallelSchema:
    backend: str = MISSING
    n_jobs: int = MISSING
    nthread: int = MISSING
    scheduler_address: Optional[str] = MISSING


@dataclass
class HardwareTrialsSchema:
    """:class:`spirob_olr.hardware.spec.TrialPlan`."""

    n_grasp: int = MISSING
    n_throw_per_direction: int = MISSING
    successful_only: bool = MISSING


@dataclass
class HardwareObstacleSchema:
    """:class:`spirob_olr.hardware.spec.ObstaclePlan`."""

    fraction: float = MISSING
    radius_m: float = MISSING
    clearance_m: float = MISSING
    budget: int = MISSING


@dataclass
class HardwareVideoSchema:
    """:class:`spirob_olr.hardware.spec.VideoPlan`."""

    keep_per_setting: int = MISSING


@dataclass
class HardwareExportSchema:
    """:class:`spirob_olr.hardware.spec.ExportSpec`."""

    rate_hz: float = MISSING
    max_rate_mm_s: float = MISSING
    fine_samples_per_period: int = MISSING
    settle_s: float = MISSING


@dataclass
class HardwareCameraSchema:
    """:class:`spirob_olr.hardware.spec.CameraSpec`."""

    width_px: int = MISSING
    height_px: int = MISSING
    fps: float = MISSING
    execution_fps: float = MISSING
    post_roll_s: float = MISSING
    grid_spacing_m: float = MISSING
    grid_line_width_m: float = MISSING
    height_m: float = MISSING
    grid_node_xz_m: List[float] = MISSING
    image_right_xz: List[float] = MISSING
    image_down_xz: List[float] = MISSING
    quality: int = MISSING


@dataclass
class HardwareTrackerSchema:
    """:class:`spirob_olr.hardware.spec.TrackerSpec`."""

    object_hue_deg: List[float] = MISSING
    robot_hue_deg: List[float] = MISSING
    min_saturation: float = MISSING
    min_value: float = MISSING
    object_height_m: float = MISSING
    robot_height_m: float = MISSING
    contact_tolerance_m: float = MISSING
    fit_window_s: float = MISSING
    slide_tolerance_m: float = MISSING
    min_release_travel_m: float = MISSING
    grasp_hold_s: float = MISSING


@dataclass
class HardwareDynamixelSchema:
    """:class:`spirob_olr.hardware.spec.DynamixelSpec`."""

    port: str = MISSING
    baudrate: int = MISSING
    ids: List[int] = MISSING
    spool_radius_m: float = MISSING
    ticks_per_rev: int = MISSING
    direction: List[int] = MISSING
    zero_at_open: bool = MISSING
    zero_ticks: List[int] = MISSING
    operating_mode: int = MISSING
    addr_operating_mode: int = MISSING
    addr_torque_enable: int = MISSING
    addr_goal_position: int = MISSING
    addr_present_position: int = MISSING


@dataclass
class HardwareSchema:
    """:class:`spirob_olr.hardware.spec.HardwareConfig`: backend, dry run, and its subsections."""

    backend: str = MISSING
    dry_run: bool = MISSING
    n_jobs: int = MISSING
    real_video_dir: Optional[str] = MISSING
    trials: HardwareTrialsSchema = field(default_factory=HardwareTrialsSchema)
    obstacle: HardwareObstacleSchema = field(default_factory=HardwareObstacleSchema)
    video: HardwareVideoSchema = field(default_factory=HardwareVideoSchema)
    export: HardwareExportSchema = field(default_factory=HardwareExportSchema)
    camera: HardwareCameraSchema = field(default_factory=HardwareCameraSchema)
    tracker: HardwareTrackerSchema = field(default_factory=HardwareTrackerSchema)
    dynamixel: HardwareDynamixelSchema = field(default_factory=HardwareDynamixelSchema)


@dataclass
class SettingSchema:
    """One task setting of the pipeline: grasp, or a throw direction (deg from +x in the x-z plane) and v_min.

    A grasp has no direction and no v_min: those two are the only fields with a value here (None)."""

    task: str = MISSING
    direction_deg: Optional[float] = None
    v_min_mps: Optional[float] = None


@dataclass
class SolveSchema:
    x_m: float = MISSING
    z_m: float = MISSING
    out: str = MISSING


@dataclass
class WorkspaceSchema:
    """:class:`spirob_olr.conditions.Workspace`."""

    x_range_m: List[float] = MISSING
    z_range_m: List[float] = MISSING


# conf/ group -> its schema (each group file composes onto /schema/<group>)
GROUP_SCHEMAS = {"robot": RobotSchema, "object": ObjectSchema, "sim": SimSchema, "objective": ObjectiveSchema,
                 "success": SuccessSchema, "actuation": ActuationSchema, "optimizer": OptimizerSchema,
                 "model": ModelSchema, "profile": ProfileSchema, "tracking": TrackingSchema,
                 "parallel": ParallelSchema, "hardware": HardwareSchema}
SCHEMA_GROUP = "schema"


@dataclass
class Root:
    """The whole composed configuration (params.yaml), in its key order."""

    robot: RobotSchema = field(default_factory=RobotSchema)
    object: ObjectSchema = field(default_factory=ObjectSchema)
    sim: SimSchema = field(default_factory=SimSchema)
    objective: ObjectiveSchema = field(default_factory=ObjectiveSchema)
    success: SuccessSchema = field(default_factory=SuccessSchema)
    actuation: ActuationSchema = field(default_factory=ActuationSchema)
    optimizer: OptimizerSchema = field(default_factory=OptimizerSchema)
    refiners: Dict[str, Any] = MISSING  # name -> a Hydra instantiation spec (conf/refiner): no schema of its own
    model: ModelSchema = field(default_factory=ModelSchema)
    profile: ProfileSchema = field(default_factory=ProfileSchema)
    tracking: TrackingSchema = field(default_factory=TrackingSchema)
    parallel: ParallelSchema = field(default_factory=ParallelSchema)
    hardware: HardwareSchema = field(default_factory=HardwareSchema)
    seed: int = MISSING
    horizon_s: float = MISSING
    solve: SolveSchema = field(default_factory=SolveSchema)
    settings: Dict[str, SettingSchema] = MISSING
    workspace: WorkspaceSchema = field(default_factory=WorkspaceSchema)


def register_schemas() -> None:
    """Store every group's schema in Hydra's ConfigStore as ``schema/<group>`` (idempotent)."""
    from hydra.core.config_store import ConfigStore

    cs = ConfigStore.instance()
    for group, schema in GROUP_SCHEMAS.items():
        cs.store(group=SCHEMA_GROUP, name=group, node=schema)


def validate_config(cfg: Mapping[str, Any]) -> dict[str, Any]:
    """Type-check ``cfg`` against :class:`Root`; returns it as a plain dict.

    Raises :class:`ConfigError` naming the key: unknown, of the wrong type, or missing (``???`` or absent).
    """
    try:
        merged = OmegaConf.merge(OmegaConf.structured(Root), OmegaConf.create(dict(cfg)))
        return OmegaConf.to_container(merged, resolve=True, throw_on_missing=True)
    except MissingMandatoryValue as err:
        raise ConfigError(f"missing configuration key {err.full_key}: conf/ must set it (no default)") from None
    except OmegaConfBaseException as err:
        raise ConfigError(f"invalid configuration: {err}") from None
