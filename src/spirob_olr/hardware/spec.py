"""Typed settings of the hardware stage (the ``hardware`` config section), validated on construction.

Each dataclass is one subsection of ``hardware`` in ``conf/hardware/*.yaml``;
:func:`hardware_from_cfg` builds them all from the composed config and names
any bad key or value. Units are in the field names (m, mm, s, Hz, deg, px).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Mapping, Optional

from ..robot.design import DesignError
from ..strict import from_mapping

__all__ = ["ExportSpec", "TrialPlan", "ObstaclePlan", "VideoPlan", "CameraSpec", "TrackerSpec", "DynamixelSpec",
           "HardwareConfig", "hardware_from_cfg", "BACKENDS", "HardwareError", "check_post_roll_s"]

BACKENDS = ("sim", "dynamixel")


class HardwareError(DesignError):
    """A hardware setting, trial file or device reply is invalid; the message names the bad value."""


def _positive(section: str, obj: Any, *names: str) -> None:
    for name in names:
        value = getattr(obj, name)
        if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
            raise HardwareError(f"hardware.{section}.{name} must be a positive number, got {value!r}")


def check_post_roll_s(value, name: str, error: type[HardwareError] = HardwareError) -> float:
    """The post-roll (s) as a float; ``error`` naming ``name`` unless it is a finite number >= 0 (the camera
    config and the twin's own argument share this rule)."""
    if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0):
        raise error(f"{name} must be a number >= 0, got {value!r}")
    return float(value)


def _unit_pair(section: str, name: str, value) -> tuple[float, float]:
    if len(value) != 2:
        raise HardwareError(f"hardware.{section}.{name} must have two entries, got {value!r}")
    pair = (float(value[0]), float(value[1]))
    if abs(math.hypot(*pair) - 1.0) > 1e-6:
        raise HardwareError(f"hardware.{section}.{name} must be a unit vector (x, z), got {value!r}")
    return pair


@dataclass(frozen=True)
class ExportSpec:
    """Command export: sample rate (Hz), tendon-displacement rate limit (mm/s), the rate estimate's
    resolution (fine samples per command period used to find the profile's peak rate), and the hold
    (s) after the lead-in from slack to the profile's first value."""

    rate_hz: float = 100.0
    max_rate_mm_s: float = 80.0
    fine_samples_per_period: int = 20
    settle_s: float = 0.5

    def __post_init__(self) -> None:
        _positive("export", self, "rate_hz", "max_rate_mm_s", "fine_samples_per_period")
        if not self.settle_s >= 0:
            raise HardwareError(f"hardware.export.settle_s must be >= 0, got {self.settle_s!r}")
        if int(self.fine_samples_per_period) != self.fine_samples_per_period:
            raise HardwareError(f"hardware.export.fine_samples_per_period must be an integer, got "
                                f"{self.fine_samples_per_period!r}")


@dataclass(frozen=True)
class TrialPlan:
    """How many refined records to execute: grasps, and throws per direction setting (the first N of each,
    in condition-id order; the paper ran 50 grasps and 10 throws per direction); successful_only: skip
    records whose refinement did not succeed in simulation (one would not run those on a robot)."""

    n_grasp: int = 30
    n_throw_per_direction: int = 10
    successful_only: bool = True

    def __post_init__(self) -> None:
        for name in ("n_grasp", "n_throw_per_direction"):
            value = getattr(self, name)
            if int(value) != value or value < 0:
                raise HardwareError(f"hardware.trials.{name} must be a non-negative integer, got {value!r}")


@dataclass(frozen=True)
class ObstaclePlan:
    """Grasps with an extra stationary cylinder beside the target (the paper's cluttered trials).

    fraction: share of the grasp trials that get one (rounded); radius_m:
    its radius; clearance_m: free gap between the object's and the
    obstacle's surfaces; budget: CMA-ES rollouts to re-refine the trial's p
    with the obstacle in place (from the record's p; the start is
    evaluation 1, so a p that already succeeds costs one rollout).
    """

    fraction: float = 0.34
    radius_m: float = 0.015
    clearance_m: float = 0.05
    budget: int = 200

    def __post_init__(self) -> None:
        if not 0.0 <= self.fraction <= 1.0:
            raise HardwareError(f"hardware.obstacle.fraction must lie in [0, 1], got {self.fraction!r}")
        _positive("obstacle", self, "radius_m", "budget")
        if not self.clearance_m >= 0:
            raise HardwareError(f"hardware.obstacle.clearance_m must be >= 0, got {self.clearance_m!r}")


@dataclass(frozen=True)
class VideoPlan:
    """Which trial videos stay on disk (the records stay small): the first ``keep_per_setting`` trials of each
    setting (by their index in it) keep ``video.mp4`` and ``clip.mp4``. Every trial's videos are rendered
    and evaluated all the same (``evaluation.json``, ``clip_evaluation.json``); the others' are deleted
    after evaluation. No result depends on it."""

    keep_per_setting: int = 2

    def __post_init__(self) -> None:
        value = self.keep_per_setting
        if isinstance(value, bool) or not isinstance(value, int) or value < 0:
            raise HardwareError(f"hardware.video.keep_per_setting must be an integer >= 0, got {value!r}")

    def keeps(self, index: int) -> bool:
        """Whether the trial at ``index`` of its setting keeps its videos."""
        return int(index) < self.keep_per_setting


@dataclass(frozen=True)
class CameraSpec:
    """The overhead camera and the cutting-mat grid it is calibrated from.

    width_px, height_px: frame size (multiples of 16, for the H.264 encoder);
    fps: frame rate of the twin's camera for short clips (the estimator's
    validation on unscaled rollouts, ``spirob-olr render``); execution_fps:
    its frame rate for executions of exported trials (frames cost ~15 ms
    each here; a stretched trial can last minutes);
    post_roll_s: how long the twin keeps simulating and filming an
    execution after the file's last command, the motors holding it (a real
    camera keeps filming after the motors stop: a release at the end of the
    file is still seen sliding to rest); the simulator's verdict is over the
    file alone; grid_spacing_m: spacing of the mat's grid lines;
    grid_line_width_m: their width (the twin's mat); height_m: camera height
    above the table surface (for the parallax of raised points);
    grid_node_xz_m: world (x, z) of the grid node nearest the image centre
    (fixes the origin, which the grid alone cannot); image_right_xz,
    image_down_xz: world directions of the image's right and down axes
    (fix which grid family is x and the signs; the grid gives the exact
    angle); quality: ffmpeg quality 0-10 of written videos.
    The twin's defaults match the MJCF "overhead" camera (1.3 m above the
    robot plane, 7.5 mm above the table surface) and the mat it renders.
    """

    width_px: int = 320
    height_px: int = 320
    fps: float = 100.0
    execution_fps: float = 100.0
    post_roll_s: float = 1.0
    grid_spacing_m: float = 0.02
    grid_line_width_m: float = 0.0015
    height_m: float = 1.3075
    grid_node_xz_m: tuple[float, float] = (0.0, 0.17)
    image_right_xz: tuple[float, float] = (1.0, 0.0)
    image_down_xz: tuple[float, float] = (0.0, 1.0)
    quality: int = 9

    def __post_init__(self) -> None:
        _positive("camera", self, "width_px", "height_px", "fps", "execution_fps", "grid_spacing_m",
                  "grid_line_width_m", "height_m")
        check_post_roll_s(self.post_roll_s, "hardware.camera.post_roll_s")
        for name in ("width_px", "height_px"):
            value = getattr(self, name)
            if int(value) != value or value % 16:
                raise HardwareError(f"hardware.camera.{name} must be an integer multiple of 16, got {value!r}")
        if not self.grid_line_width_m < self.grid_spacing_m / 2:
            raise HardwareError(f"hardware.camera.grid_line_width_m must be below half the spacing, got "
                                f"{self.grid_line_width_m!r}")
        if len(self.grid_node_xz_m) != 2:
            raise HardwareError(f"hardware.camera.grid_node_xz_m must be (x, z), got {self.grid_node_xz_m!r}")
        object.__setattr__(self, "grid_node_xz_m", (float(self.grid_node_xz_m[0]), float(self.grid_node_xz_m[1])))
        right = _unit_pair("camera", "image_right_xz", self.image_right_xz)
        down = _unit_pair("camera", "image_down_xz", self.image_down_xz)
        if abs(right[0] * down[0] + right[1] * down[1]) > 1e-6:
            raise HardwareError(f"hardware.camera.image_right_xz {right} and image_down_xz {down} must be "
                                "orthogonal")
        object.__setattr__(self, "image_right_xz", right)
        object.__setattr__(self, "image_down_xz", down)
        if int(self.quality) != self.quality or not 0 <= self.quality <= 10:
            raise HardwareError(f"hardware.camera.quality must be an integer in [0, 10], got {self.quality!r}")


@dataclass(frozen=True)
class TrackerSpec:
    """Video segmentation and the release / velocity / grasp estimates.

    object_hue_deg, robot_hue_deg: hue ranges (deg, 0-360) of the object and
    the robot; min_saturation, min_value: in [0, 1], below them a pixel is
    background; object_height_m, robot_height_m: height of the object's top
    face and of the robot's top above the table (parallax correction);
    contact_tolerance_m: object-robot gap below which they touch in the
    video; fit_window_s: span of the pre-release velocity estimate, and how far back
    before the final slide a contact with the robot must lie for a release;
    slide_tolerance_m: how far an earlier position may lie off the fitted
    slide and still belong to it (about the tracking noise);
    min_release_travel_m: travel over the fit window that makes a
    contact-to-free transition a release (a near miss does not move the
    object); grasp_hold_s: final span over which the enclosure must hold
    for a grasp.
    """

    object_hue_deg: tuple[float, float] = (180.0, 230.0)
    robot_hue_deg: tuple[float, float] = (15.0, 60.0)
    min_saturation: float = 0.35
    min_value: float = 0.7
    object_height_m: float = 0.0225
    robot_height_m: float = 0.015
    contact_tolerance_m: float = 0.004
    fit_window_s: float = 0.05
    slide_tolerance_m: float = 0.0015
    min_release_travel_m: float = 0.003
    grasp_hold_s: float = 0.3

    def __post_init__(self) -> None:
        for name in ("object_hue_deg", "robot_hue_deg"):
            lo, hi = getattr(self, name)
            if not 0 <= lo < hi <= 360:
                raise HardwareError(f"hardware.tracker.{name} must be (lo, hi) with 0 <= lo < hi <= 360, got "
                                    f"{getattr(self, name)!r}")
            object.__setattr__(self, name, (float(lo), float(hi)))
        for name in ("min_saturation", "min_value"):
            if not 0 <= getattr(self, name) <= 1:
                raise HardwareError(f"hardware.tracker.{name} must lie in [0, 1], got {getattr(self, name)!r}")
        _positive("tracker", self, "contact_tolerance_m", "fit_window_s", "slide_tolerance_m",
                  "min_release_travel_m", "grasp_hold_s")
        for name in ("object_height_m", "robot_height_m"):
            if not getattr(self, name) >= 0:
                raise HardwareError(f"hardware.tracker.{name} must be >= 0, got {getattr(self, name)!r}")


@dataclass(frozen=True)
class DynamixelSpec:
    """Two Dynamixel servos (protocol 2.0, X series control table) reeling the cables on spools.

    port, baudrate: the serial link; ids: (left, right) motor IDs;
    spool_radius_m: cable spool radius (mm -> rad); ticks_per_rev: encoder
    ticks per turn; direction: +1 or -1 per motor (which way reels in);
    zero_at_open: take the positions read at start as slack (0 mm), else
    use zero_ticks; operating_mode: 4 = extended position (multi-turn, a
    320 mm stroke is several spool turns), 3 = position; addr_*: control
    table addresses (X series defaults).
    """

    port: str = "/dev/ttyUSB0"
    baudrate: int = 1_000_000
    ids: tuple[int, int] = (1, 2)
    spool_radius_m: float = 0.01
    ticks_per_rev: int = 4096
    direction: tuple[int, int] = (1, -1)
    zero_at_open: bool = True
    zero_ticks: tuple[int, int] = (0, 0)
    operating_mode: int = 4
    addr_operating_mode: int = 11
    addr_torque_enable: int = 64
    addr_goal_position: int = 116
    addr_present_position: int = 132

    def __post_init__(self) -> None:
        _positive("dynamixel", self, "baudrate", "spool_radius_m", "ticks_per_rev")
        if len(self.ids) != 2 or len(set(self.ids)) != 2 or not all(0 <= int(i) <= 252 for i in self.ids):
            raise HardwareError(f"hardware.dynamixel.ids must be two distinct IDs in [0, 252], got {self.ids!r}")
        if len(self.direction) != 2 or any(d not in (1, -1) for d in self.direction):
            raise HardwareError(f"hardware.dynamixel.direction must be two entries of +1 or -1, got "
                                f"{self.direction!r}")
        if len(self.zero_ticks) != 2:
            raise HardwareError(f"hardware.dynamixel.zero_ticks must have two entries, got {self.zero_ticks!r}")
        if self.operating_mode not in (3, 4):
            raise HardwareError(f"hardware.dynamixel.operating_mode must be 3 (position) or 4 (extended "
                                f"position), got {self.operating_mode!r}")
        for name in ("ids", "direction", "zero_ticks"):
            object.__setattr__(self, name, tuple(int(v) for v in getattr(self, name)))


@dataclass(frozen=True)
class HardwareConfig:
    """The whole ``hardware`` section: backend ("sim" twin or "dynamixel"), dry_run (no device I/O),
    n_jobs (trials run in parallel by the stage, processes), real_video_dir (a real run's videos,
    ``<trial_id>.mp4``, evaluated beside the twin when set) and the subsections."""

    backend: str = "sim"
    dry_run: bool = False
    n_jobs: int = 2
    real_video_dir: Optional[str] = None
    trials: TrialPlan = field(default_factory=TrialPlan)
    obstacle: ObstaclePlan = field(default_factory=ObstaclePlan)
    video: VideoPlan = field(default_factory=VideoPlan)
    export: ExportSpec = field(default_factory=ExportSpec)
    camera: CameraSpec = field(default_factory=CameraSpec)
    tracker: TrackerSpec = field(default_factory=TrackerSpec)
    dynamixel: DynamixelSpec = field(default_factory=DynamixelSpec)

    def __post_init__(self) -> None:
        if self.backend not in BACKENDS:
            raise HardwareError(f"hardware.backend must be one of {list(BACKENDS)}, got {self.backend!r}")
        if int(self.n_jobs) != self.n_jobs or self.n_jobs < 1:
            raise HardwareError(f"hardware.n_jobs must be a positive integer, got {self.n_jobs!r}")


SECTIONS = {"trials": TrialPlan, "obstacle": ObstaclePlan, "video": VideoPlan, "export": ExportSpec,
            "camera": CameraSpec, "tracker": TrackerSpec, "dynamixel": DynamixelSpec}


def hardware_from_cfg(cfg: Mapping[str, Any]) -> HardwareConfig:
    """HardwareConfig from ``cfg["hardware"]`` and every one of its subsections (the schema guarantees them)."""
    hw = dict(cfg["hardware"])
    parts = {name: from_mapping(cls, hw.pop(name), f"hardware.{name}") for name, cls in SECTIONS.items()}
    return from_mapping(HardwareConfig, {**hw, **parts}, "hardware")
