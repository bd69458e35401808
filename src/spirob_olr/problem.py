"""One task condition as a batched black-box objective: p-batch -> costs, success flags, outcomes.

Every optimizer sees only this seam, so all of them share one evaluation path
and one budget accounting (one rollout = one evaluation).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Optional

import numpy as np

from .actuation import PHASE_WIDTH, MotorSpec, ParamBounds, executed_commands
from .conditions import TaskCondition
from .objectives import (
    ObjectiveWeights,
    find_release,
    grasp_cost,
    hold_fraction,
    hold_window_steps,
    release_direction_error_deg,
    throw_cost,
    throw_success,
    v_rel,
)
from .sim.engine import RolloutEngine, Trajectory
from .success import GraspSuccessSpec, grasp_success

__all__ = ["Problem", "FunctionProblem", "Evaluation"]


@dataclass(frozen=True)
class Evaluation:
    """Outcomes of a batch of parameter vectors, each array of shape (nbatch,).

    cost: J_grasp or J_throw; success: the task's success test; diverged:
    the rollout blew up (scored with the failure penalty, never a success).
    Throw only (NaN for grasps): release_speed_mps, direction_error_deg,
    hold_fraction (:func:`~spirob_olr.objectives.hold_fraction` over the
    configured hold window); release_index: t_rel^+ step or -1.
    """

    cost: np.ndarray
    success: np.ndarray
    diverged: np.ndarray
    release_speed_mps: np.ndarray
    direction_error_deg: np.ndarray
    release_index: np.ndarray
    hold_fraction: np.ndarray

    def __len__(self) -> int:
        return int(self.cost.shape[0])


@dataclass
class Problem:
    """Binds the rollout engine, one task condition and its cost.

    Args:
        engine: rollout engine of the scene.
        condition: task condition (object start, task, direction, v_min, obstacle).
        bounds: the parameter search box (raw p units).
        weights: outcome-cost weights.
        grasp_spec: grasp success thresholds.
        horizon_s: control horizon T (s).
        max_direction_error_deg: throw success threshold.
        min_hold_fraction: a throw succeeds only if the object touched the
            robot during at least this share of the ``weights.hold_window_s``
            before release (0 = no hold test, the paper's throw success). It
            tells a pick-and-throw from a strike of the whipping tip.
        phase_width: transition width of g(t)'s phase functions.
        motor: the tendon motors that execute u(t; p) (100 Hz hold and rate
            limit, :class:`~spirob_olr.actuation.MotorSpec`); None: ideal
            motors that follow u(t) exactly.
        verify_timestep_divisor: a candidate that passes its success test is
            re-simulated at ``timestep / verify_timestep_divisor`` and counts
            as a success only if it passes there too (1 = no re-check). A
            success that exists only at one timestep is a numerical artefact,
            not a solution; the re-check costs one finer rollout per passing
            candidate and is not counted as an evaluation.
        verify_worst_cost: a re-checked candidate that fails at the finer
            timestep is scored with the worse of its two costs, so a release
            that exists only at the default timestep stops attracting the
            search (False: the default-timestep cost, as for every other candidate).
    """

    engine: RolloutEngine
    condition: TaskCondition
    bounds: ParamBounds
    weights: ObjectiveWeights = field(default_factory=ObjectiveWeights)
    grasp_spec: GraspSuccessSpec = field(default_factory=GraspSuccessSpec)
    horizon_s: float = 3.5
    max_direction_error_deg: float = 5.0
    min_hold_fraction: float = 0.0
    phase_width: float = PHASE_WIDTH
    verify_worst_cost: bool = False
    # no default (keyword only): conf/ sets both, and an ideal motor or no re-check must be asked for
    motor: Optional[MotorSpec] = field(kw_only=True)
    verify_timestep_divisor: int = field(kw_only=True)

    def __post_init__(self) -> None:
        if int(self.verify_timestep_divisor) != self.verify_timestep_divisor or self.verify_timestep_divisor < 1:
            raise ValueError(f"success.verify_timestep_divisor must be a positive integer, got "
                             f"{self.verify_timestep_divisor!r}")
        if not 0.0 <= self.min_hold_fraction <= 1.0:
            raise ValueError(f"success.min_hold_fraction must lie in [0, 1], got {self.min_hold_fraction!r}")
        self.times = np.arange(self.engine.nstep_for(self.horizon_s)) * self.engine.timestep

    @property
    def dim(self) -> int:
        return int(self.bounds.lower.shape[0])

    @property
    def object_xz(self) -> tuple[float, float]:
        return (self.condition.object_x_m, self.condition.object_z_m)

    def commands(self, params: np.ndarray) -> np.ndarray:
        """(nbatch, nstep, 2) cable commands the motors execute at every physics step, for parameter vectors
        (nbatch, 24)."""
        return executed_commands(np.atleast_2d(params), self.times, self.horizon_s, self.phase_width, self.motor)

    def rollout(self, params: np.ndarray) -> Trajectory:
        return self.engine.run(self.commands(params), self.object_xz, self.condition.obstacle)

    def evaluate(self, params: np.ndarray, judge: bool = True) -> Evaluation:
        """Roll out ``params`` (nbatch, 24) and score them; ``judge=False`` skips success tests.

        Successes are confirmed at the finer verification timestep (see
        ``verify_timestep_divisor``); costs and release figures are those of
        the default timestep, except that ``verify_worst_cost`` scores a
        candidate that fails the re-check with the worse of its two costs.
        """
        params = np.atleast_2d(params)
        ev = self.score(self.rollout(params), judge)
        if judge and self.verify_timestep_divisor > 1 and ev.success.any():
            idx = np.flatnonzero(ev.success)
            fine = dataclasses.replace(self, engine=self.engine.finer(self.verify_timestep_divisor),
                                       verify_timestep_divisor=1)
            fine_ev = fine.evaluate(params[idx])
            success, cost = ev.success.copy(), ev.cost.copy()
            success[idx] = fine_ev.success
            if self.verify_worst_cost:
                cost[idx] = np.where(fine_ev.success, cost[idx], np.maximum(cost[idx], fine_ev.cost))
            ev = dataclasses.replace(ev, success=success, cost=cost)
        return ev

    def score(self, traj: Trajectory, judge: bool = True) -> Evaluation:
        n = traj.nbatch
        nan = np.full(n, np.nan)
        if self.condition.is_throw:
            d_des, v_min = np.asarray(self.condition.direction), self.condition.v_min_mps
            _, t_plus = find_release(traj.contact)
            v = np.where(traj.diverged[:, None], np.nan, v_rel(traj.object_vel, t_plus))
            held = hold_fraction(traj.contact, hold_window_steps(self.weights.hold_window_s, self.engine.timestep))
            held = np.where(traj.diverged, np.nan, held)
            success = throw_success(v, d_des, v_min, self.max_direction_error_deg) & ~traj.diverged
            if self.min_hold_fraction > 0:
                success &= held >= self.min_hold_fraction
            return Evaluation(
                cost=throw_cost(traj, d_des, v_min, self.weights, held),
                success=success,
                diverged=traj.diverged.copy(),
                release_speed_mps=np.linalg.norm(v, axis=-1),
                direction_error_deg=release_direction_error_deg(v, d_des),
                release_index=np.where(traj.diverged, -1, t_plus),
                hold_fraction=held,
            )
        success = (grasp_success(self.engine, traj, self.grasp_spec, self.condition.obstacle)
                   if judge else np.zeros(n, bool))
        return Evaluation(cost=grasp_cost(traj, self.weights), success=success, diverged=traj.diverged.copy(),
                          release_speed_mps=nan, direction_error_deg=nan.copy(),
                          release_index=np.full(n, -1), hold_fraction=nan.copy())


@dataclass
class FunctionProblem:
    """A known test function behind the Problem seam (for checking optimizers).

    fn: maps (nbatch, d) raw parameters to (nbatch,) costs; a candidate
    succeeds when its cost is at most ``success_below``.
    """

    fn: object
    bounds: ParamBounds
    success_below: float = -np.inf

    @property
    def dim(self) -> int:
        return int(self.bounds.lower.shape[0])

    def evaluate(self, params: np.ndarray, judge: bool = True) -> Evaluation:
        cost = np.asarray(self.fn(np.atleast_2d(params)), dtype=float)
        nan = np.full(cost.shape, np.nan)
        return Evaluation(cost=cost, success=cost <= self.success_below, diverged=np.zeros(cost.shape, bool),
                          release_speed_mps=nan, direction_error_deg=nan.copy(),
                          release_index=np.full(cost.shape, -1), hold_fraction=nan.copy())
