"""Does the MuJoCo model of the measured SpiRob (conf/robot/measured_spirob.yaml) match its measurements?

The data (conf/benchmark/measured_spirob.yaml, from the master's thesis repository arben24/spirob-mjlab-sysid)
are a static load test and free-vibration ring-downs of its joints 1, 8, 11 and 13 (our hinges 0, 7, 10, 12).
Per measured joint:

* the fit: the linear stiffness k (N m/rad) that minimises the RMS angle error over the joint's static points
  below the joint limit, a mass m (kg) hung at lever r (m) loading the joint with m g r cos(theta); beside it the
  configured stiffness at that hinge (the model's);
* the static test on the model: every other robot hinge locked at 0 by a joint equality, cables slack (servo
  setpoints 0), the hanging force m g fixed in the world, in the plane and perpendicular to the straight body,
  applied at r from the tested hinge on its distal unit; simulated to rest; the RMS error (deg) of the rest angle
  against the measured deflections (target: at most ``benchmark.static_target_deg``);
* the ring-down on the model: the same locking, the hinge released at rest from ``benchmark.ringdown_start_deg``;
  zeta from the logarithmic decrement of successive peaks, omega_n (rad/s) from the damped period, at
  ``benchmark.timestep_s`` and zeta again at the pipeline's ``sim.timestep_s`` (implicit integration damps
  numerically at coarse steps); target |zeta_model - zeta_measured| <= ``benchmark.zeta_target``.
  The locks are soft (MuJoCo's constraint time constant, at least 2 timesteps, critically damped): at the
  fast tip hinge (about 400 rad/s) they take part in the oscillation and add damping at 0.5 ms; at
  ``benchmark.timestep_s=0.0001`` they do not.

    python benchmarks/measured_spirob.py [benchmark.timestep_s=0.0005] [benchmark.ringdown_start_deg=3.0]
        [benchmark.report_dir=reports/benchmarks] [overrides...]

A Hydra app (defaults: conf/benchmark/measured_spirob.yaml, which always selects robot=measured_spirob):
overrides are any config key. Writes <benchmark.report_dir>/measured_spirob.{json,md}.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np
from scipy.optimize import brentq, minimize_scalar

from report_io import benchmark_main, write_benchmark_report
from spirob_olr.config import scene_from_cfg
from spirob_olr.robot import build_scene

G = 9.81  # m/s^2, the load test's gravity
OBJECT_PARKED_X_M = 0.4  # the object's start, out of the robot's reach with one hinge free


def static_points(joint: dict, limit_deg: float) -> tuple[np.ndarray, np.ndarray]:
    """A measured joint's static points below the limit: (deflection (p,) rad, hanging mass (p,) kg)."""
    deg, grams = np.asarray(joint["deflection_deg"], float), np.asarray(joint["mass_g"], float)
    keep = deg < limit_deg
    return np.radians(deg[keep]), grams[keep] * 1e-3


def linear_deflection(k: float, torque_nm: float) -> float:
    """Rest angle (rad, in [0, pi/2)) of a linear spring k (N m/rad) under a world-fixed load of torque
    ``torque_nm`` (N m) at theta = 0: the root of k theta = torque cos(theta)."""
    return brentq(lambda t: k * t - torque_nm * math.cos(t), 0.0, 0.5 * math.pi)


def fit_stiffness(lever_m: float, deflection_rad: np.ndarray, mass_kg: np.ndarray) -> tuple[float, float]:
    """(k N m/rad, RMS angle error rad) of the linear spring that best fits the points (p,) rad, (p,) kg
    hung at ``lever_m`` (least squares in the angle)."""
    torque = mass_kg * G * lever_m

    def rms(k: float) -> float:
        return float(np.sqrt(np.mean([(linear_deflection(k, t) - x) ** 2 for t, x in zip(torque, deflection_rad)])))

    best = minimize_scalar(rms, bounds=(1e-3, 100.0), method="bounded", options={"xatol": 1e-9})
    return float(best.x), float(best.fun)


def locked_model(cfg: dict, hinge: int, timestep_s: float) -> mujoco.MjModel:
    """The configured scene at ``timestep_s`` (s), the object parked at x = 0.4 m, every robot hinge but
    ``hinge`` held at 0 by a joint equality (as stiff as the joint limits allow at this step)."""
    spec = mujoco.MjSpec.from_string(build_scene(scene_from_cfg(cfg)))
    spec.option.timestep = timestep_s
    spec.body("object").pos = [OBJECT_PARKED_X_M, 0.0, 0.0]
    n = sum(1 for j in spec.joints if j.name.startswith("joint"))
    for i in range(n):
        if i != hinge:
            spec.add_equality(type=mujoco.mjtEq.mjEQ_JOINT, name1=f"joint{i}", name=f"lock{i}",
                              solref=[2.0 * timestep_s, 1.0], solimp=[0.99, 0.999, 0.001, 0.5, 2.0])
    return spec.compile()


def _robot_dofs(model: mujoco.MjModel) -> np.ndarray:
    """(n,) dof indices of the robot hinges joint0..joint{n-1}, base to tip."""
    return np.array([model.jnt_dofadr[j] for j in range(model.njnt) if model.joint(j).name.startswith("joint")])


def static_deflection(model: mujoco.MjModel, hinge: int, lever_m: float, mass_kg: float, max_s: float,
                      rest_speed_deg_s: float) -> tuple[float, float]:
    """Rest angle (deg) of ``hinge`` under the hanging force ``mass_kg * G`` (N) along -x (perpendicular to the
    straight body, fixed in the world), applied ``lever_m`` (m) from the hinge on its distal unit; from rest at
    0, simulated until every robot joint is slower than ``rest_speed_deg_s`` (at most ``max_s`` s). Also the
    largest deviation (deg) of a locked hinge at rest."""
    data = mujoco.MjData(model)
    body = model.body(f"unit{hinge}").id
    dofs, force = _robot_dofs(model), np.array([-mass_kg * G, 0.0, 0.0])
    chunk = max(1, round(0.05 / model.opt.timestep))
    mujoco.mj_forward(model, data)
    while data.time < max_s:
        for _ in range(chunk):
            point = data.xpos[body] + data.xmat[body].reshape(3, 3) @ np.array([0.0, 0.0, lever_m])
            data.xfrc_applied[body, :3] = force
            data.xfrc_applied[body, 3:] = np.cross(point - data.xipos[body], force)  # the shift to the COM
            mujoco.mj_step(model, data)
        if np.abs(data.qvel[dofs]).max() < math.radians(rest_speed_deg_s):
            break
    angles = np.degrees(data.qpos[dofs])
    return float(angles[hinge]), float(np.abs(np.delete(angles, hinge)).max())


def ring_down(model: mujoco.MjModel, hinge: int, start_deg: float, periods: float) -> tuple[float, float]:
    """(omega_n rad/s, zeta) of ``hinge`` released at rest from ``start_deg`` (deg), recorded for ``periods``
    undamped periods 2 pi sqrt(M_hh / k) of the locked model: zeta from the logarithmic decrement of the
    successive maxima (a line through their logs), omega_n from their mean spacing (the damped period).
    NaN with fewer than 2 maxima."""
    data = mujoco.MjData(model)
    dof = model.jnt_dofadr[model.joint(f"joint{hinge}").id]
    data.qpos[model.jnt_qposadr[model.joint(f"joint{hinge}").id]] = math.radians(start_deg)
    mujoco.mj_forward(model, data)
    inertia = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, inertia)
    omega = math.sqrt(model.jnt_stiffness[model.joint(f"joint{hinge}").id] / inertia[dof, dof])
    dt = model.opt.timestep
    angle = [data.qpos[dof]]
    for _ in range(int(periods * 2 * math.pi / omega / dt)):
        mujoco.mj_step(model, data)
        angle.append(data.qpos[dof])
    a = np.asarray(angle)
    # maxima: the release itself, then every interior local maximum above zero (parabolic interpolation)
    t_peak, a_peak = [0.0], [a[0]]
    for i in np.flatnonzero((a[1:-1] > a[:-2]) & (a[1:-1] >= a[2:]) & (a[1:-1] > 1e-3 * a[0])) + 1:
        den = a[i - 1] - 2 * a[i] + a[i + 1]
        shift = 0.5 * (a[i - 1] - a[i + 1]) / den if den else 0.0
        t_peak.append((i + shift) * dt)
        a_peak.append(a[i] - 0.25 * (a[i - 1] - a[i + 1]) * shift)
    if len(a_peak) < 2:
        return float("nan"), float("nan")
    decrement = -np.polyfit(np.arange(len(a_peak)), np.log(a_peak), 1)[0]
    zeta = decrement / math.sqrt(4 * math.pi ** 2 + decrement ** 2)
    omega_d = 2 * math.pi / float(np.mean(np.diff(t_peak)))
    return omega_d / math.sqrt(1 - zeta ** 2), float(zeta)


def measure_joint(cfg: dict, opts: dict, joint: dict) -> tuple[dict, dict]:
    """One measured joint: its report row and the per-point detail (model and measured deflections, deg)."""
    hinge = joint["joint"] - 1
    deflection, mass = static_points(joint, opts["limit_deg"])
    k_fit, _ = fit_stiffness(joint["lever_m"], deflection, mass)
    fine = locked_model(cfg, hinge, opts["timestep_s"])
    rest = [static_deflection(fine, hinge, joint["lever_m"], m, opts["static_max_s"], opts["rest_speed_deg_s"])
            for m in mass]
    model_deg = np.array([r[0] for r in rest])
    omega, zeta = ring_down(fine, hinge, opts["ringdown_start_deg"], opts["ringdown_periods"])
    _, zeta_sim = ring_down(locked_model(cfg, hinge, cfg["sim"]["timestep_s"]), hinge,
                            opts["ringdown_start_deg"], opts["ringdown_periods"])
    row = {"joint": joint["joint"], "hinge": hinge, "k_fit_nm_per_rad": k_fit,
           "k_model_nm_per_rad": float(fine.jnt_stiffness[fine.joint(f"joint{hinge}").id]),
           "static_rmse_deg": float(np.sqrt(np.mean((model_deg - np.degrees(deflection)) ** 2))),
           "zeta_model": zeta, "zeta_model_at_sim_dt": zeta_sim, "zeta_measured": joint["zeta"],
           "omega_n_model": omega, "omega_n_measured": joint["omega_n_rad_s"]}
    detail = {"joint": joint["joint"], "mass_g": (mass * 1e3).tolist(),
              "measured_deg": np.degrees(deflection).tolist(), "model_deg": model_deg.tolist(),
              "locked_max_deviation_deg": max(r[1] for r in rest)}
    return row, detail


@benchmark_main("measured_spirob")
def main(cfg: dict, opts: dict, overrides: list[str]) -> None:
    """Fit, load and ring down every measured joint of ``benchmark.joints``; print and report the table."""
    rows, details = [], []
    for joint in opts["joints"]:
        row, detail = measure_joint(cfg, opts, joint)
        rows.append(row)
        details.append(detail)
        print(" ".join(f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v}" for k, v in row.items()), flush=True)
    verdicts = []
    for r in rows:
        static_ok = r["static_rmse_deg"] <= opts["static_target_deg"]
        zeta_ok = abs(r["zeta_model"] - r["zeta_measured"]) <= opts["zeta_target"]
        verdicts.append(f"joint {r['joint']}: static {'met' if static_ok else 'NOT met'}, "
                        f"zeta {'met' if zeta_ok else 'NOT met'}")
    write_benchmark_report(
        "measured_spirob", cfg, overrides,
        intro=(f"The measured SpiRob (arben24/spirob-mjlab-sysid) against its model (robot=measured_spirob). "
               f"k_fit: the least-squares linear stiffness of each joint's static load test below "
               f"{opts['limit_deg']:g} deg (torque m g r cos(theta)); k_model: the configured one at that hinge. "
               f"On the model, every other hinge locked and the cables slack: the rest angle under the hanging "
               f"load (static_rmse_deg, target <= {opts['static_target_deg']:g} deg) and a ring-down from "
               f"{opts['ringdown_start_deg']:g} deg (zeta from the logarithmic decrement, omega_n (rad/s) from the "
               f"damped period) at {opts['timestep_s'] * 1e3:g} ms and zeta at the configured "
               f"{cfg['sim']['timestep_s'] * 1e3:g} ms (target |zeta_model - zeta_measured| <= "
               f"{opts['zeta_target']:g}). " + "; ".join(verdicts) + ". The source's omega_n and J are for its "
               "own test rig (J estimated); the model's omega_n is the locked chain's."),
        rows=rows, report_dir=opts["report_dir"], extra={"static_points": details})


if __name__ == "__main__":
    main()
