"""Re-simulate the kept parameter vector of refinement records (the only place the figures run physics).

Records store the kept ``p`` but not its trajectory or release velocity; these
helpers roll ``p`` out again through a :class:`~spirob_olr.problem.Problem`
built by the caller, so the plotting functions stay pure (arrays in, Figure out).
A ``problem_factory`` maps a TaskCondition to its Problem, e.g.
``lambda c: spec.problem(engine, c)`` with the pipeline's ProblemSpec and
one shared RolloutEngine.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Mapping, Optional, Sequence

import numpy as np

from ..conditions import TaskCondition
from ..objectives import v_rel
from ..problem import Problem
from ..sim.engine import Trajectory
from .common import check_records, record_condition

__all__ = ["ProblemFactory", "Replay", "replay_record", "replay_records", "release_velocities", "pick_record"]

ProblemFactory = Callable[[TaskCondition], Problem]


@dataclass(frozen=True)
class Replay:
    """One record's kept ``p`` rolled out again.

    label: panel label; condition: the record's condition; success: the
    record's verified success flag (the pipeline judged it with the re-check
    at the finer timestep, the rule of :mod:`spirob_olr.verdict`; not
    re-judged here, which would cost the re-check again); traj: the rollout, a batch
    of one; release_index: step of t_rel^+ (first contact-free state after
    the last contact), -1 for a grasp, no release or a diverged rollout;
    object_radius_m: object radius of the scene (m); horizon_s: T (s).
    """

    label: str
    condition: TaskCondition
    success: bool
    traj: Trajectory
    release_index: int
    object_radius_m: float
    horizon_s: float

    @property
    def release_velocity(self) -> np.ndarray:
        """(2,) object velocity (x, z) at t_rel^+ (m/s); NaN without a release."""
        return v_rel(self.traj.object_vel, np.array([self.release_index]))[0]


def _params(record: Mapping) -> np.ndarray:
    p = np.asarray(record["p"], dtype=float)
    if p.ndim != 1 or not np.all(np.isfinite(p)):
        raise ValueError(f"record {record.get('condition_id', '?')}: p must be a finite vector, got shape {p.shape}")
    return p


def _rollout(problem_factory: ProblemFactory, record: Mapping) -> tuple[Problem, Trajectory, int]:
    """(problem, trajectory, release index) of the record's kept p, release found as Problem.score does."""
    problem = problem_factory(record_condition(record))
    traj = problem.rollout(_params(record)[None])
    release = int(problem.score(traj, judge=False).release_index[0])  # judge=False: no grasp retention re-run
    return problem, traj, release


def replay_record(problem_factory: ProblemFactory, record: Mapping, label: Optional[str] = None) -> Replay:
    """Roll out ``record["p"]`` on ``problem_factory(condition)``; ``label`` defaults to the condition id."""
    check_records([record], "replay_record", ("condition", "p", "success"))
    problem, traj, release = _rollout(problem_factory, record)
    cond = problem.condition
    return Replay(label=cond.condition_id if label is None else label, condition=cond,
                  success=bool(record["success"]), traj=traj, release_index=release,
                  object_radius_m=float(problem.engine.scene.object.radius_m), horizon_s=float(problem.horizon_s))


def replay_records(problem_factory: ProblemFactory, records: Sequence[Mapping],
                   labels: Optional[Sequence[str]] = None) -> list[Replay]:
    """:func:`replay_record` of each record (e.g. one chosen condition per setting), labels in order."""
    records = check_records(records, "replay_records", ("condition", "p", "success"))
    if labels is not None and len(labels) != len(records):
        raise ValueError(f"replay_records: {len(labels)} labels for {len(records)} records")
    return [replay_record(problem_factory, r, None if labels is None else labels[i]) for i, r in enumerate(records)]


def release_velocities(problem_factory: ProblemFactory, records: Sequence[Mapping]) -> np.ndarray:
    """(n, 2) release velocity (x, z) in m/s of each record's kept p, in record order.

    NaN rows for a grasp record, a throw without release and a diverged
    rollout. One rollout per record; trajectories are dropped as they go,
    so hundreds of records cost no more memory than one. A record that
    stores ``outcome.release_speed_mps`` must re-simulate to that speed
    (relative 1e-3), else ValueError: the factory does not match the run.
    """
    records = check_records(records, "release_velocities", ("condition", "p"))
    out = np.full((len(records), 2), np.nan)
    for i, record in enumerate(records):
        _, traj, release = _rollout(problem_factory, record)
        out[i] = v_rel(traj.object_vel, np.array([release]))[0]
        _check_reproduced(record, float(np.linalg.norm(out[i])))
    return out


def _check_reproduced(record: Mapping, speed_mps: float, rtol: float = 1e-3) -> None:
    """Raise when the record's stored release speed (``outcome.release_speed_mps``, written by the
    pipeline's job) differs from the re-simulated one: the factory's scene, horizon or actuation then
    differ from the run's, and the arrows would show another experiment. Records without it pass.
    The tolerance admits another CPU's round-off (5e-7 relative measured on a committed throw)."""
    stored = (record.get("outcome") or {}).get("release_speed_mps")
    if stored is None:
        return
    stored = float(stored)
    same = (np.isnan(stored) and np.isnan(speed_mps)) or (
        np.isfinite(stored) and np.isfinite(speed_mps) and abs(stored - speed_mps) <= rtol * max(abs(stored), 1e-9))
    if not same:
        raise ValueError(f"release_velocities: record {record.get('condition_id', '?')} stores release speed "
                         f"{stored} m/s but its p re-simulates to {speed_mps} m/s; build the problem_factory "
                         f"from the same config as the run")


def pick_record(records: Sequence[Mapping], success: Optional[bool] = True) -> Mapping:
    """A typical record to show: among those with ``success`` (all when None), the median by
    evaluations to success (no success sorts last), ties broken by condition id; deterministic.

    ValueError when no record has the requested outcome.
    """
    records = check_records(records, "pick_record", ("condition", "success"))
    pool = [r for r in records if success is None or bool(r["success"]) == success]
    if not pool:
        raise ValueError(f"pick_record: none of the {len(records)} records has success={success}")
    pool.sort(key=lambda r: (math.inf if r.get("evals_to_success") is None else r["evals_to_success"],
                             r.get("condition_id") or record_condition(r).condition_id))
    return pool[len(pool) // 2]
