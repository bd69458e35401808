"""Re-verification in simulation of an exported trial: the 100 Hz file, zero-order hold, from slack.

Rescaling (and the lead-in from slack) changes the dynamics, so every
exported trial is replayed as the motors would execute it and judged with
the pipeline's one verdict (:func:`spirob_olr.verdict.judge_replay`: for a
grasp enclosure and retention at the end of the file, for a throw the last
release, direction and speed) over the whole, stretched file, confirmed at
``timestep / verify_timestep_divisor`` like every success of the pipeline.
A trial that fails here is reported as such.
"""

from __future__ import annotations

from typing import Optional

import numpy as np

from ..problem import Problem
from ..sim.engine import Trajectory
from ..verdict import judge_replay
from .export import zoh_commands

__all__ = ["replay_file", "reverify"]


def replay_file(problem: Problem, times_s: np.ndarray, displacement_mm: np.ndarray, stroke_mm: float,
                engine=None) -> Trajectory:
    """Roll out a command file (times (n,) s, displacement (n, 2) mm) on ``engine`` (default: the problem's),
    from the problem's object start and obstacle; the rollout lasts n command periods."""
    engine = engine or problem.engine
    period = float(times_s[1] - times_s[0]) if len(times_s) > 1 else engine.timestep
    u = zoh_commands(times_s, displacement_mm, stroke_mm, engine.timestep, duration_s=len(times_s) * period,
                     motor=problem.motor)
    return engine.run(u[None], problem.object_xz, problem.condition.obstacle)


def reverify(problem: Problem, times_s: np.ndarray, displacement_mm: np.ndarray, stroke_mm: float,
             traj: Optional[Trajectory] = None) -> dict:
    """Judge an exported trial in simulation; returns a JSON-friendly outcome.

    Keys: success (confirmed at the finer timestep), success_coarse (at
    the default timestep alone), diverged, release_speed_mps and
    direction_error_deg (throws; None without a release), release_time_s,
    cost, duration_s. ``traj`` reuses a rollout of this file already run on
    the problem's engine (e.g. the twin's).
    """
    verdict = judge_replay(problem, lambda pr: replay_file(pr, times_s, displacement_mm, stroke_mm, pr.engine), traj)
    ev, traj = verdict.evaluation, verdict.traj
    success, coarse = verdict.success, verdict.success_at_timestep
    rel = int(ev.release_index[0])

    def num(x):
        x = float(x)
        return x if np.isfinite(x) else None

    return {"success": success, "success_coarse": coarse, "diverged": bool(ev.diverged[0]),
            "release_speed_mps": num(ev.release_speed_mps[0]), "direction_error_deg": num(ev.direction_error_deg[0]),
            "release_time_s": float(traj.times[rel]) if rel >= 0 else None, "cost": num(ev.cost[0]),
            "duration_s": float(traj.times[-1] + problem.engine.timestep)}
