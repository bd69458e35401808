"""Task conditions xi of the paper, Eq. (task_condition), and where they may be drawn from.

A condition is ``xi = [P_o,x(0), P_o,z(0), tau, d_x, d_z, v_min]`` (metres,
task flag, unit release direction in the x-z plane, m/s); tau = 0 is
whole-body grasping and tau = 1 pick-and-throw, and the throw entries are
zero for grasping. Positions are robot-centred: base at the origin, robot
straight along +z at rest, x to the robot's right.

Train and test sets are drawn by :func:`sample_conditions` with different
seeds from the paper's workspace box (:class:`Workspace`), keeping only
object positions that do not overlap the robot at rest and that the robot
can reach (:class:`ReachMap`, measured on the simulator).
"""

from __future__ import annotations

import hashlib
import json
import math
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Optional, Union

import numpy as np
from scipy.ndimage import distance_transform_edt

from .robot.design import UnitGeometry
from .robot.mjcf import OBSTACLE_PARKED_X_M, ObstacleSpec
from .strict import from_mapping

__all__ = [
    "ConditionError",
    "GRASP",
    "THROW",
    "TaskCondition",
    "Workspace",
    "MOUNT_DEPTH_M",
    "overlaps_rest_pose",
    "ReachMap",
    "probe_commands",
    "sample_conditions",
]

GRASP, THROW = 0, 1
XI_DIM = 6
UNIT_TOLERANCE = 1e-6
MOUNT_DEPTH_M = 0.022  # the base mount spans z in [-0.022, 0] m, full base width (mjcf.py)


class ConditionError(ValueError):
    """A task condition, workspace or sampling request is invalid; the message names the bad value."""


def _finite(name: str, value) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ConditionError(f"{name} must be a finite number, got {value!r}") from None
    if not math.isfinite(v):
        raise ConditionError(f"{name} must be a finite number, got {value!r}")
    return v


@dataclass(frozen=True)
class TaskCondition:
    """One manipulation condition.

    object_x_m, object_z_m: object start P_o(0) (m).
    task: 0 = grasp, 1 = throw (the paper's tau).
    direction: desired release direction d_des, a unit (d_x, d_z) tuple for
        a throw; None for a grasp (a zero vector is accepted and stored as None).
    v_min_mps: minimum release speed (m/s); 0 for a grasp.
    obstacle: optional stationary cylinder of the scene (not part of xi).
    """

    object_x_m: float
    object_z_m: float
    task: int = GRASP
    direction: Optional[tuple[float, float]] = None
    v_min_mps: float = 0.0
    obstacle: Optional[ObstacleSpec] = None

    def __post_init__(self) -> None:
        set_ = lambda k, v: object.__setattr__(self, k, v)  # noqa: E731
        set_("object_x_m", _finite("object_x_m", self.object_x_m))
        set_("object_z_m", _finite("object_z_m", self.object_z_m))
        if self.task not in (GRASP, THROW):
            raise ConditionError(f"task (tau) must be 0 (grasp) or 1 (throw), got {self.task!r}")
        set_("task", int(self.task))
        set_("v_min_mps", _finite("v_min_mps", self.v_min_mps))
        d = None
        if self.direction is not None:
            arr = np.asarray(self.direction, dtype=float)
            if arr.shape != (2,) or not np.all(np.isfinite(arr)):
                raise ConditionError(f"direction must be a finite 2-vector (d_x, d_z), got {self.direction!r}")
            d = None if not arr.any() else (float(arr[0]), float(arr[1]))
        set_("direction", d)
        if self.task == GRASP:
            if d is not None or self.v_min_mps != 0.0:
                raise ConditionError(
                    f"a grasp has zero throw entries, got direction={d} and v_min_mps={self.v_min_mps}"
                )
            return
        if d is None:
            raise ConditionError("a throw needs a nonzero unit direction, got a zero/missing direction")
        norm = math.hypot(*d)
        if abs(norm - 1.0) > UNIT_TOLERANCE:
            raise ConditionError(
                f"direction must have unit length (tolerance {UNIT_TOLERANCE}), got {d} with norm {norm}"
            )
        if self.v_min_mps < 0:
            raise ConditionError(f"v_min_mps must be >= 0, got {self.v_min_mps}")

    @classmethod
    def grasp(cls, x_m: float, z_m: float, obstacle: Optional[ObstacleSpec] = None) -> "TaskCondition":
        return cls(x_m, z_m, GRASP, None, 0.0, obstacle)

    @classmethod
    def throw(cls, x_m: float, z_m: float, direction_deg: float, v_min_mps: float) -> "TaskCondition":
        """Throw toward ``direction_deg``, measured from +x toward +z (90 = straight ahead along +z)."""
        a = math.radians(_finite("direction_deg", direction_deg))
        return cls(x_m, z_m, THROW, (math.cos(a), math.sin(a)), v_min_mps)

    @property
    def is_throw(self) -> bool:
        return self.task == THROW

    @property
    def direction_deg(self) -> Optional[float]:
        """Release direction in degrees from +x, in (-180, 180]; None for a grasp."""
        return None if self.direction is None else math.degrees(math.atan2(self.direction[1], self.direction[0]))

    @property
    def xi(self) -> np.ndarray:
        """(6,) ``[P_o,x, P_o,z, tau, d_x, d_z, v_min]``, Eq. (task_condition)."""
        d = self.direction or (0.0, 0.0)
        return np.array([self.object_x_m, self.object_z_m, float(self.task), d[0], d[1], self.v_min_mps])

    @classmethod
    def from_xi(cls, xi, obstacle: Optional[ObstacleSpec] = None) -> "TaskCondition":
        """Inverse of :attr:`xi`; tau must be exactly 0 or 1."""
        xi = np.asarray(xi, dtype=float)
        if xi.shape != (XI_DIM,):
            raise ConditionError(f"xi must have shape ({XI_DIM},), got {xi.shape}")
        x, z, tau, dx, dz, v_min = (float(v) for v in xi)
        return cls(x, z, tau, (dx, dz), v_min, obstacle)

    def to_dict(self) -> dict:
        """JSON-friendly dict (numbers and lists); ``obstacle`` only when present."""
        out = {
            "object_x_m": self.object_x_m,
            "object_z_m": self.object_z_m,
            "task": self.task,
            "direction": list(self.direction or (0.0, 0.0)),
            "v_min_mps": self.v_min_mps,
        }
        if self.obstacle is not None:
            out["obstacle"] = {k: float(v) for k, v in asdict(self.obstacle).items()}
        return out

    @classmethod
    def from_dict(cls, values: dict) -> "TaskCondition":
        """Inverse of :meth:`to_dict`; unknown keys raise ConditionError naming them."""
        known = {"object_x_m", "object_z_m", "task", "direction", "v_min_mps", "obstacle"}
        unknown = sorted(set(values) - known)
        if unknown:
            raise ConditionError(f"unknown condition key(s) {unknown}; accepted: {sorted(known)}")
        values = dict(values)
        obstacle = values.pop("obstacle", None)
        if obstacle is not None:
            values["obstacle"] = from_mapping(ObstacleSpec, obstacle, "obstacle")
        if values.get("direction") is not None:
            values["direction"] = tuple(values["direction"])
        return cls(**values)

    @property
    def condition_id(self) -> str:
        """Deterministic, filesystem-safe id: readable prefix plus 8 hex digits of the exact values.

        e.g. ``grasp_x+0.1000_z+0.3000_1a2b3c4d`` or ``throw_x-0.0500_z+0.3500_d135.0_v0.240_...``.
        """
        parts = ["throw" if self.is_throw else "grasp", f"x{self.object_x_m:+.4f}", f"z{self.object_z_m:+.4f}"]
        if self.is_throw:
            parts += [f"d{self.direction_deg:.1f}", f"v{self.v_min_mps:.3f}"]
        if self.obstacle is not None:
            parts.append("obst")
        digest = hashlib.sha1(json.dumps(self.to_dict(), sort_keys=True).encode()).hexdigest()[:8]
        return "_".join(parts + [digest])


def mirror_xi(xi) -> np.ndarray:
    """xi (..., 6) of the mirror-image condition: P_o,x and d_x change sign."""
    return np.asarray(xi, dtype=float) * np.array([-1.0, 1.0, 1.0, -1.0, 1.0, 1.0])


@dataclass(frozen=True)
class Workspace:
    """Robot-centred box of object start positions (m), bounds inclusive; defaults are the paper's."""

    x_range_m: tuple[float, float] = (-0.228, 0.227)
    z_range_m: tuple[float, float] = (-0.100, 0.450)

    def __post_init__(self) -> None:
        for name in ("x_range_m", "z_range_m"):
            lo, hi = (_finite(f"{name}[{i}]", v) for i, v in enumerate(getattr(self, name)))
            if not lo < hi:
                raise ConditionError(f"{name} must be (low, high) with low < high, got {(lo, hi)}")
            object.__setattr__(self, name, (lo, hi))

    def contains(self, x, z) -> np.ndarray:
        """Bool array, broadcast shape of ``x`` and ``z`` (m)."""
        (x0, x1), (z0, z1) = self.x_range_m, self.z_range_m
        x, z = np.asarray(x, dtype=float), np.asarray(z, dtype=float)
        return (x >= x0) & (x <= x1) & (z >= z0) & (z <= z1)

    def validate(self, condition: TaskCondition) -> TaskCondition:
        """Return ``condition``; raise ConditionError naming a coordinate outside the box."""
        for name, value, (lo, hi) in (
            ("object_x_m", condition.object_x_m, self.x_range_m),
            ("object_z_m", condition.object_z_m, self.z_range_m),
        ):
            if not lo <= value <= hi:
                raise ConditionError(f"{name}={value} lies outside the workspace range [{lo}, {hi}] m")
        return condition


def _rest_outline(units: UnitGeometry) -> np.ndarray:
    """(k, 2) right half (x >= 0) of the rest-pose outline: mount bottom, up the side, across the tip."""
    z = np.concatenate([units.joint_z, [units.total_length]])
    half = 0.5 * np.concatenate([units.width_proximal, [units.width_distal[-1]]])
    mount = [[0.0, -MOUNT_DEPTH_M], [half[0], -MOUNT_DEPTH_M]]
    return np.concatenate([mount, np.column_stack([half, z]), [[0.0, z[-1]]]])


def overlaps_rest_pose(units: UnitGeometry, x, z, radius_m: float, clearance_m: float = 0.005) -> np.ndarray:
    """Whether an object disc at (x, z) (m) comes within ``clearance_m`` of the robot at rest.

    The straight robot occupies ``|x| <= w(z) / 2`` for ``0 <= z <= L``, with
    the width w linear within each unit (units.width_proximal -> width_distal),
    plus the base mount ``|x| <= w_base / 2`` for z in [-MOUNT_DEPTH_M, 0].
    Returns a bool array of the broadcast shape of ``x`` and ``z``.
    """
    x, z = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(z, dtype=float))
    p = np.stack([np.abs(x).ravel(), z.ravel()], axis=-1)  # mirror symmetric: fold to x >= 0
    outline = _rest_outline(units)
    zn, half = outline[1:-1, 1], outline[1:-1, 0]  # increasing z from the mount bottom to the tip
    inside = (p[:, 1] >= zn[0]) & (p[:, 1] <= zn[-1]) & (p[:, 0] <= np.interp(p[:, 1], zn, half))
    a, ab = outline[:-1], np.diff(outline, axis=0)  # (s, 2) segments of the outline
    ap = p[:, None, :] - a[None]
    t = np.clip((ap * ab).sum(-1) / (ab * ab).sum(-1), 0.0, 1.0)
    dist = np.linalg.norm(ap - t[..., None] * ab, axis=-1).min(axis=1)
    return (inside | (dist <= radius_m + clearance_m)).reshape(x.shape)


PROBE_GRID = 17  # (u_L, u_R) targets: a PROBE_GRID x PROBE_GRID lattice on [0, 1]^2
PROBE_RAMP_S = 1.0  # ramp start -> target over this time, then hold
PROBE_HORIZON_S = 3.5  # probe rollout length: the task horizon (a servo needs 2 s from taut to full pull)
PROBE_SETTLE_S = 3.0  # only poses held from this time on count as reach
PROBE_OBJECT_XZ = (1.0, 1.0)  # object parked outside the sweep of a half-metre robot


def probe_commands(nstep: int, dt: float, start: float) -> np.ndarray:
    """(n_probe, nstep, 2) the fixed probe commands of :meth:`ReachMap.build` (dt in s): each cable ramps from
    min(target, ``start``) (the command at which the straight body's cables are taut, ``sim.slack_fraction``,
    where a task's motors may start) to its target."""
    t = dt * np.arange(nstep)
    g = np.linspace(0.0, 1.0, PROBE_GRID)
    targets = np.stack(np.meshgrid(g, g, indexing="ij"), axis=-1).reshape(-1, 2)
    begin = np.minimum(targets, start)
    shape = np.clip(t / PROBE_RAMP_S, 0.0, 1.0)
    return begin[:, None, :] + shape[None, :, None] * (targets - begin)[:, None, :]


@dataclass(frozen=True, eq=False)
class ReachMap:
    """Where the robot can hold its body around an object, measured on the simulator.

    Reach means "a held command can put a graspable part of the body there":
    a grasp must hold the object at the end of the horizon, so places the
    body only sweeps through while whipping do not count; and it needs body
    beyond the object to wrap around it, so only centreline samples with arc
    length in [L / 3, L - wrap_margin_m] count (the stiff proximal third
    cannot wrap; ``wrap_margin_m`` ~ 240 deg of body around a 15 mm object,
    the coverage the grasp success test asks for). Construction
    (:meth:`build`): a fixed, deterministic probe set (:func:`probe_commands`)
    is rolled out with the object parked at PROBE_OBJECT_XZ and any obstacle
    parked far away: ramps over 1 s to each (u_L, u_R) of a 17 x 17 lattice on
    [0, 1]^2 from where the straight body's cables are taut (or from the target
    below that), then held (289 rollouts of 3.5 s, the task horizon). Every
    position of those body samples in the settled part (t >= 3 s) of every
    non-diverged rollout marks its raster cell as
    visited. A cell is reachable when its centre lies within ``tolerance_m``
    of a visited cell centre (Euclidean distance transform).

    grid: (nx, nz) bool, reachable cells.
    origin_m: (2,) centre (x, z) of cell [0, 0] (m); cell [i, j] has centre
        ``origin_m + cell_m * (i, j)``. Cell centres lie on multiples of
        cell_m, and the x extent is symmetric about 0, so mirroring x maps
        cells onto cells. The grid covers the workspace padded by tolerance_m;
        points outside it are unreachable.
    cell_m, tolerance_m: cell edge and reach tolerance (m).
    """

    grid: np.ndarray
    origin_m: np.ndarray
    cell_m: float
    tolerance_m: float

    @classmethod
    def build(cls, engine, workspace: Workspace = Workspace(), cell_m: float = 0.005,
              tolerance_m: float = 0.02, wrap_margin_m: float = 0.085, batch: int = 96) -> "ReachMap":
        """Run the probe rollouts on ``engine`` (a RolloutEngine) and rasterize the graspable body."""
        (x0, x1), (z0, z1) = workspace.x_range_m, workspace.z_range_m
        kx = math.ceil((max(-x0, x1) + tolerance_m) / cell_m)
        kz0, kz1 = math.floor((z0 - tolerance_m) / cell_m), math.ceil((z1 + tolerance_m) / cell_m)
        origin = np.array([-kx * cell_m, kz0 * cell_m])
        visited = np.zeros((2 * kx + 1, kz1 - kz0 + 1), dtype=bool)
        commands = probe_commands(engine.nstep_for(PROBE_HORIZON_S), engine.timestep, engine.scene.sim.slack_fraction)
        settled = engine.nstep_for(PROBE_SETTLE_S)
        parked = ObstacleSpec(x_m=OBSTACLE_PARKED_X_M, z_m=0.0)
        length = engine.scene.design.units().total_length  # the free body
        arc = length * np.arange(1, engine.n_samples + 1) / engine.n_samples
        graspable = np.flatnonzero((arc >= length / 3) & (arc <= length - wrap_margin_m))
        if graspable.size == 0:
            raise ConditionError(f"wrap_margin_m={wrap_margin_m} leaves no graspable body samples")
        for start in range(0, len(commands), batch):
            traj = engine.run(commands[start:start + batch], PROBE_OBJECT_XZ, obstacle=parked)
            pts = traj.body[~traj.diverged][:, settled:][:, :, graspable].reshape(-1, 2)
            idx = np.rint((pts - origin) / cell_m).astype(int)
            ok = np.all((idx >= 0) & (idx < visited.shape), axis=1)
            visited[idx[ok, 0], idx[ok, 1]] = True
        grid = visited.any() & (distance_transform_edt(~visited, sampling=cell_m) <= tolerance_m + 1e-12)
        return cls(grid=grid, origin_m=origin, cell_m=float(cell_m), tolerance_m=float(tolerance_m))

    def reachable(self, x, z) -> np.ndarray:
        """Bool array of the broadcast shape of ``x`` and ``z`` (m)."""
        x, z = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(z, dtype=float))
        i = np.rint((x - self.origin_m[0]) / self.cell_m)
        j = np.rint((z - self.origin_m[1]) / self.cell_m)
        ok = (i >= 0) & (i < self.grid.shape[0]) & (j >= 0) & (j < self.grid.shape[1])
        out = np.zeros(x.shape, dtype=bool)
        out[ok] = self.grid[i[ok].astype(int), j[ok].astype(int)]
        return out

    def cell_centres(self) -> tuple[np.ndarray, np.ndarray]:
        """(nx, nz) x and z of every cell centre (m)."""
        i, j = np.indices(self.grid.shape)
        return self.origin_m[0] + self.cell_m * i, self.origin_m[1] + self.cell_m * j

    def fraction_of_workspace(self, workspace: Workspace = Workspace()) -> float:
        """Fraction of the cells with centres inside ``workspace`` that are reachable."""
        inside = workspace.contains(*self.cell_centres())
        return float(self.grid[inside].mean())

    def to_npz(self, path) -> None:
        np.savez(path, grid=self.grid, origin_m=self.origin_m, cell_m=self.cell_m, tolerance_m=self.tolerance_m)

    @classmethod
    def from_npz(cls, path) -> "ReachMap":
        with np.load(path, allow_pickle=False) as f:
            return cls(grid=f["grid"].astype(bool), origin_m=f["origin_m"].astype(float),
                       cell_m=float(f["cell_m"]), tolerance_m=float(f["tolerance_m"]))


def sample_conditions(
    n: int,
    rng_or_seed,
    workspace: Workspace,
    reach: ReachMap,
    units: UnitGeometry,
    radius_m: float,
    task: str = "grasp",
    direction_deg: Optional[float] = None,
    v_min_mps: Optional[float] = None,
    max_tries: Optional[int] = None,
    clearance_m: float = 0.005,
) -> list[TaskCondition]:
    """Draw ``n`` conditions with object positions uniform over the admissible part of ``workspace``.

    Rejection sampling: candidates are drawn uniformly in the workspace box in
    batches of 256 and kept, in draw order, when inside the workspace, not
    overlapping the rest pose (:func:`overlaps_rest_pose` with ``radius_m``,
    ``clearance_m``) and reachable. Deterministic for a seed; the first k of
    n draws equal a k-draw with the same seed. For throws every condition gets
    the same ``direction_deg`` and ``v_min_mps``. Draw train and test sets with
    different seeds. ``max_tries`` (default 1000 n) caps the candidates drawn.
    """
    if int(n) != n or n < 0:
        raise ConditionError(f"n must be a non-negative integer, got {n!r}")
    if task == "grasp":
        if direction_deg is not None or v_min_mps is not None:
            raise ConditionError(f"grasp takes no direction_deg/v_min_mps, got {direction_deg}, {v_min_mps}")
        make = TaskCondition.grasp
    elif task == "throw":
        if direction_deg is None or v_min_mps is None:
            raise ConditionError(f"throw needs direction_deg and v_min_mps, got {direction_deg}, {v_min_mps}")
        TaskCondition.throw(0.0, 0.0, direction_deg, v_min_mps)  # validate once, before sampling
        make = lambda x, z: TaskCondition.throw(x, z, direction_deg, v_min_mps)  # noqa: E731
    else:
        raise ConditionError(f"task must be 'grasp' or 'throw', got {task!r}")
    rng = rng_or_seed if isinstance(rng_or_seed, np.random.Generator) else np.random.default_rng(rng_or_seed)
    max_tries = 1000 * max(int(n), 1) if max_tries is None else int(max_tries)
    lo = [workspace.x_range_m[0], workspace.z_range_m[0]]
    hi = [workspace.x_range_m[1], workspace.z_range_m[1]]
    kept: list[np.ndarray] = []
    count, tries = 0, 0
    while count < n and tries < max_tries:
        size = min(256, max_tries - tries)
        p = rng.uniform(lo, hi, size=(size, 2))
        tries += size
        x, z = p[:, 0], p[:, 1]
        ok = workspace.contains(x, z) & reach.reachable(x, z)
        ok &= ~overlaps_rest_pose(units, x, z, radius_m, clearance_m)
        kept.append(p[ok])
        count += int(ok.sum())
    if count < n:
        raise ConditionError(
            f"found only {count} of {n} admissible object positions in {tries} draws (max_tries={max_tries}); "
            f"reachable fraction of the workspace is {reach.fraction_of_workspace(workspace):.3f}"
        )
    pts = np.concatenate(kept)[:n] if kept else np.zeros((0, 2))
    return [make(float(x), float(z)) for x, z in pts]


def read_conditions(path: Union[str, Path]) -> list[TaskCondition]:
    """A condition set written by the sample_conditions stage (a JSON list of TaskCondition dicts)."""
    return [TaskCondition.from_dict(d) for d in json.loads(Path(path).read_text())]
