"""Physics card of a scene: the checks a user looks at before trusting rollouts."""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

from ..objectives import a_wrap
from ..robot.mjcf import SceneSpec
from ..sim.engine import RolloutEngine, Trajectory

PARKED_OBJECT = (0.35, 0.45)  # outside the robot's sweep
PROBE_OBJECT = (-0.04, 0.40)  # beside the distal third, on the left


def ramp_commands(engine: RolloutEngine, horizon_s: float, duration_s: float, left: float, right: float):
    """(nstep, 2) commands ramping linearly from 0 to (left, right) over ``duration_s``."""
    t = np.arange(engine.nstep_for(horizon_s)) * engine.timestep
    return np.clip(t / duration_s, 0.0, 1.0)[:, None] * np.array([left, right])


def physics_card(scene: SceneSpec, horizon_s: float, nthread: int) -> tuple[dict[str, Any], Trajectory]:
    """Key physical figures of ``scene`` and the probe grasp rollout.

    Returns (metrics, grasp trajectory): geometry, full-curl tip position,
    the hand-written ramp grasp (tip sweep, units in contact), worst joint
    limit excess, the tip/object deviation from a 4x finer timestep, and
    the rollout cost.
    """
    engine = RolloutEngine(scene, nthread=nthread)
    units = scene.design.units()
    curl = engine.run(ramp_commands(engine, horizon_s, 1.5, 1.0, 0.0)[None], PARKED_OBJECT)
    grasp_cmd = ramp_commands(engine, horizon_s, 2.0, 1.0, 0.0)[None]
    grasp = engine.run(grasp_cmd, PROBE_OBJECT)
    fine_sim = dataclasses.replace(scene.sim, timestep_s=scene.sim.timestep_s / 4)
    fine_engine = RolloutEngine(dataclasses.replace(scene, sim=fine_sim), nthread=nthread)
    fine = fine_engine.run(ramp_commands(fine_engine, horizon_s, 2.0, 1.0, 0.0)[None], PROBE_OBJECT)
    limit = engine.model.jnt_range[: engine.n_units, 1]
    excess = np.degrees(np.abs(curl.joint_angle) - limit).max()

    def deviation_mm(name):
        return float(np.linalg.norm(getattr(grasp, name)[0] - getattr(fine, name)[0, ::4], axis=-1).max() * 1e3)

    metrics = {
        "n_units": units.n,
        "gamma": units.gamma,
        "length_m": units.total_length,
        "robot_mass_kg": float(units.mass.sum()),
        "full_curl_tip_x_m": float(curl.tip[0, -1, 0]),
        "full_curl_tip_z_m": float(curl.tip[0, -1, 1]),
        "full_curl_total_angle_deg": float(np.degrees(curl.joint_angle[0, -1].sum())),
        "joint_limit_excess_deg": float(excess),
        "ramp_grasp_tip_sweep_rad": float(a_wrap(grasp.tip, grasp.object_pos, upto=-1)[0]),
        "ramp_grasp_units_in_contact": int(grasp.unit_contact[0, -1].sum()),
        "timestep_tip_deviation_mm": deviation_mm("tip"),
        "timestep_object_deviation_mm": deviation_mm("object_pos"),
        "diverged": bool(curl.diverged.any() or grasp.diverged.any() or fine.diverged.any()),
    }
    return metrics, grasp
