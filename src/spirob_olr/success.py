"""Explicit, physical success tests.

Throw (the paper's test): release-direction error below 5 deg and release
speed at least v_min (see :func:`spirob_olr.objectives.throw_success`).

Grasp. The paper counts a trial as successful when "the robot reached the
target and maintained whole-body enclosure at the end of the control
horizon". We make that physical with two tests on the final state:

1. Enclosure: the body surrounds the object. Body samples within
   ``near_distance_m`` of the object centre are projected to polar angles
   about it; their angular coverage (2 pi minus the largest empty gap) must be
   at least ``min_coverage_deg``, and at least ``min_units_in_contact`` units
   must touch the object.
2. Retention: from the final state, holding the final commands, the object is
   pushed with ``push_force_n`` in each of ``push_directions`` directions for
   ``push_duration_s``; it must stay within ``max_push_displacement_m`` of its
   final position in every direction. The default push, 0.1 N, is 1.7 times
   the object's table friction (mu m g = 0.059 N): a free object accelerates
   at 2 m/s^2 under it and leaves the 15 mm tolerance within 0.15 s, so only
   an object the body really holds passes.

A whip that flings the object and sweeps the tip around it earns A_wrap but
fails both tests unless the object ends held; the retention rollouts are
only run for candidates that pass the enclosure test.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .sim.engine import RolloutEngine, Trajectory

__all__ = ["GraspSuccessSpec", "angular_coverage_rad", "grasp_enclosure", "grasp_retention", "grasp_success"]


@dataclass(frozen=True)
class GraspSuccessSpec:
    """Thresholds of the grasp success test (metres, degrees, newtons, seconds)."""

    near_distance_m: float = 0.045
    min_coverage_deg: float = 240.0
    min_units_in_contact: int = 3
    push_force_n: float = 0.1
    push_directions: int = 8
    push_duration_s: float = 0.5
    max_push_displacement_m: float = 0.015

    def __post_init__(self) -> None:
        for name in ["near_distance_m", "min_coverage_deg", "push_force_n", "push_duration_s",
                     "max_push_displacement_m"]:
            if not getattr(self, name) > 0:
                raise ValueError(f"success.{name} must be positive, got {getattr(self, name)}")
        if not 0 < self.min_coverage_deg <= 360:
            raise ValueError(f"success.min_coverage_deg must lie in (0, 360], got {self.min_coverage_deg}")
        if int(self.push_directions) < 1:
            raise ValueError(f"success.push_directions must be >= 1, got {self.push_directions}")


def angular_coverage_rad(points: np.ndarray, centre: np.ndarray, near_distance_m: float) -> np.ndarray:
    """Angular coverage (rad) of the points near a centre.

    points: (nbatch, N, 2) m; centre: (nbatch, 2) m. Points farther than
    ``near_distance_m`` are ignored; coverage = 2 pi - largest gap between
    consecutive polar angles (0 with fewer than two near points).
    """
    rel = points - centre[:, None, :]
    near = np.linalg.norm(rel, axis=-1) <= near_distance_m
    angles = np.where(near, np.arctan2(rel[..., 1], rel[..., 0]), np.inf)
    angles = np.sort(angles, axis=1)
    coverage = np.zeros(points.shape[0])
    for b in range(points.shape[0]):
        a = angles[b][np.isfinite(angles[b])]
        if a.size >= 2:
            gaps = np.diff(np.concatenate([a, [a[0] + 2 * np.pi]]))
            coverage[b] = 2 * np.pi - gaps.max()
    return coverage


def grasp_enclosure(traj: Trajectory, spec: GraspSuccessSpec) -> np.ndarray:
    """(nbatch,) bool: the final state encloses the object (test 1)."""
    points = np.concatenate([traj.body[:, -1], traj.tip[:, -1:]], axis=1)
    coverage = angular_coverage_rad(points, traj.object_pos[:, -1], spec.near_distance_m)
    touching = traj.unit_contact[:, -1].sum(axis=-1)
    return (~traj.diverged) & (np.degrees(coverage) >= spec.min_coverage_deg) & (
        touching >= spec.min_units_in_contact)


def grasp_retention(engine: RolloutEngine, traj: Trajectory, spec: GraspSuccessSpec, obstacle=None) -> np.ndarray:
    """(nbatch,) bool: the object stays held under pushes in every direction (test 2)."""
    nbatch = traj.nbatch
    ndir = int(spec.push_directions)
    nstep = max(1, engine.nstep_for(spec.push_duration_s))
    angles = 2 * np.pi * np.arange(ndir) / ndir
    force = spec.push_force_n * np.column_stack([np.cos(angles), np.sin(angles)])  # (ndir, 2)
    states = np.repeat(traj.final_state, ndir, axis=0)
    hold = np.repeat(traj.commands[:, -1:, :], ndir, axis=0).repeat(nstep, axis=1)
    push = np.tile(force, (nbatch, 1))[:, None, :].repeat(nstep, axis=1)
    pushed = engine.run(hold, obstacle=obstacle, initial_state=states, object_force=push)
    start = np.repeat(traj.object_pos[:, -1], ndir, axis=0)
    moved = np.linalg.norm(pushed.object_pos - start[:, None, :], axis=-1).max(axis=1)
    held = (moved <= spec.max_push_displacement_m) & ~pushed.diverged
    return held.reshape(nbatch, ndir).all(axis=1)


def grasp_success(engine: RolloutEngine, traj: Trajectory, spec: GraspSuccessSpec, obstacle=None) -> np.ndarray:
    """(nbatch,) bool: enclosure and retention; retention runs only where enclosure holds."""
    ok = grasp_enclosure(traj, spec)
    idx = np.flatnonzero(ok)
    if idx.size:
        ok[idx] = grasp_retention(engine, traj.select(idx), spec, obstacle)
    return ok
