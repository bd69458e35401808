"""Re-verification in simulation of an exported trial: the 100 Hz file, zero-order hold, from slack.

Rescaling (and the lead-in from slack) changes the dynamics, so every
exported trial is replayed as the motors would execute it and judged with
the pipeline's own success tests (:meth:`spirob_olr.problem.Problem.score`:
for a grasp enclosure and retention at the end of the file, for a throw the
last release, direction and speed) over the whole, stretched file. A
success is confirmed at ``timestep / verify_timestep_divisor`` like every
success of the pipeline. A trial that fails here is reported as such.
"""

from __future__ import annotations

import dataclasses
from typing import Optional

import numpy as np

from ..problem import Problem
from ..sim.engine import Trajectory
from .export import zoh_commands

__all__ = ["replay_file", "reverify"]


def replay_file(problem: Problem, times_s: np.ndarray, displacement_mm: np.ndarray, stroke_mm: float,
                engine=None) -> Trajectory:
    """Roll out a command file (times (n,) s, displacement (n, 2) mm) on ``engine`` (default: the problem's),
    from the problem's object start and obstacle; the rollout lasts n command periods."""
    engine = engine or problem.engine
    period = float(times_s[1] - times_s[0]) if len(times_s) > 1 else engine.timestep
    u = zoh_commands(times_s, displacement_mm, stroke_mm, engine.timestep, duration_s=len(times_s) * period)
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
    traj = traj if traj is not None else replay_file(problem, times_s, displacement_mm, stroke_mm)
    ev = problem.score(traj)
    success = bool(ev.success[0])
    coarse = success
    divisor = int(problem.verify_timestep_divisor)
    if success and divisor > 1:
        fine_engine = problem.engine.finer(divisor)
        fine = dataclasses.replace(problem, engine=fine_engine, verify_timestep_divisor=1)
        success = bool(fine.score(replay_file(fine, times_s, displacement_mm, stroke_mm, fine_engine)).success[0])
    rel = int(ev.release_index[0])

    def num(x):
        x = float(x)
        return x if np.isfinite(x) else None

    return {"success": success, "success_coarse": coarse, "diverged": bool(ev.diverged[0]),
            "release_speed_mps": num(ev.release_speed_mps[0]), "direction_error_deg": num(ev.direction_error_deg[0]),
            "release_time_s": float(traj.times[rel]) if rel >= 0 else None, "cost": num(ev.cost[0]),
            "duration_s": float(traj.times[-1] + problem.engine.timestep)}
