"""Physics card of a scene: the checks a user looks at before trusting rollouts."""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

from ..objectives import a_wrap
from ..robot.mjcf import SceneSpec
from ..sim.engine import RolloutEngine, Trajectory

PARKED_OBJECT = (0.35, 0.45)  # outside the robot's sweep
PROBE_OBJECT = (-0.12, 0.20)  # beside the middle of the body, on the left


def ramp_commands(engine: RolloutEngine, horizon_s: float, duration_s: float, left: float, right: float):
    """(nstep, 2) commands ramping linearly from 0 to (left, right) over ``duration_s``."""
    t = np.arange(engine.nstep_for(horizon_s)) * engine.timestep
    return np.clip(t / duration_s, 0.0, 1.0)[:, None] * np.array([left, right])


def hinge_table(scene: SceneSpec) -> list[dict[str, float]]:
    """One row per hinge, base to tip: where it sits, its stiffness, the cable's free span and its buckling tension.

    With both cables taut at tension T, each free over a and b (m) on either side of the hinge, the hinge feels
    the destabilising stiffness T 2ab / (a + b): the cable takes the shortcut. Channels leave a = b = the channel
    inset e, so the hinge buckles above T_crit = k / e (N).
    """
    units = scene.design.units()
    fmax = scene.design.tendon_max_force_n
    rows = []
    for i in range(units.n):
        t_crit = float(units.stiffness[i] / units.channel_inset[i])
        rows.append({"hinge": i, "s": float(units.hinge_s[i]), "width_mm": float(units.width_proximal[i] * 1e3),
                     "stiffness_nm_per_rad": float(units.stiffness[i]), "damping_nms_per_rad": float(units.damping[i]),
                     "channel_inset_mm": float(units.channel_inset[i] * 1e3), "critical_tension_n": t_crit,
                     "critical_over_force_limit": t_crit / fmax})
    return rows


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

    hinges = hinge_table(scene)
    design = scene.design
    metrics = {
        "n_units": units.n,
        "servo_stall_force_n": design.tendon_max_force_n,
        "servo_no_load_speed_mm_s": scene.no_load_speed_mm_s,
        "servo_back_emf_ns_per_m": (None if scene.no_load_speed_mm_s is None
                                    else design.tendon_max_force_n / (scene.no_load_speed_mm_s / 1000.0)),
        "min_critical_tension_n": min(h["critical_tension_n"] for h in hinges),
        "hinges_below_force_limit": sum(h["critical_tension_n"] < design.tendon_max_force_n for h in hinges),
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
        "hinges": hinges,
    }
    return metrics, grasp


def physics_markdown(metrics: dict[str, Any]) -> str:
    """The physics card as a markdown report: the servos, the hinge table, the probe rollouts."""
    fmax = metrics["servo_stall_force_n"]
    lines = [
        "# Physics card",
        "",
        f"{metrics['n_units']} hinges, free body {metrics['length_m']:.3f} m, {metrics['robot_mass_kg'] * 1e3:.0f} g.",
        "",
        "## Tendon servos",
        "",
        f"Stall force (the force limit) {fmax:g} N, no-load cable speed {metrics['servo_no_load_speed_mm_s']} mm/s, "
        f"back-EMF damping {metrics['servo_back_emf_ns_per_m']} N s/m (their ratio): a taut cable cannot reel in "
        "faster than the no-load speed, and pulls less the faster it moves.",
        "",
        "## Hinges: stiffness and buckling under both cables",
        "",
        "Both cables taut at tension T buckle hinge i above T_crit = k_i / e_i (e_i: the channel inset, the free "
        f"cable on each side of the hinge). {metrics['hinges_below_force_limit']} of {metrics['n_units']} hinges "
        f"buckle below the {fmax:g} N force limit (lowest T_crit {metrics['min_critical_tension_n']:.0f} N): pulling "
        "both cables to the limit buckles the body sideways.",
        "",
        "| hinge | s | width (mm) | k (N m/rad) | c (N m s/rad) | inset (mm) | T_crit (N) | T_crit / force limit |",
        "| --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    lines += [f"| {h['hinge']} | {h['s']:.3f} | {h['width_mm']:.1f} | {h['stiffness_nm_per_rad']:.3f} | "
              f"{h['damping_nms_per_rad']:.2e} | {h['channel_inset_mm']:.2f} | {h['critical_tension_n']:.0f} | "
              f"{h['critical_over_force_limit']:.2f} |" for h in metrics["hinges"]]
    lines += [
        "",
        "## Probe rollouts",
        "",
        f"- one cable pulled fully (1.5 s ramp): tip at ({metrics['full_curl_tip_x_m']:.3f}, "
        f"{metrics['full_curl_tip_z_m']:.3f}) m, total curl {metrics['full_curl_total_angle_deg']:.0f} deg, worst "
        f"joint-limit excess {metrics['joint_limit_excess_deg']:.1f} deg;",
        f"- ramp grasp of an object at {PROBE_OBJECT} m: tip sweep {metrics['ramp_grasp_tip_sweep_rad']:.2f} rad, "
        f"{metrics['ramp_grasp_units_in_contact']} units in contact at the end;",
        f"- the same at a 4x finer timestep: tip within {metrics['timestep_tip_deviation_mm']:.1f} mm, object within "
        f"{metrics['timestep_object_deviation_mm']:.1f} mm; diverged: {metrics['diverged']}.",
        "",
    ]
    return "\n".join(lines)
