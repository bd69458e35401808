"""Do the servos and the cables keep their limits, and is the model healthy, at each timestep and closure margin?

For each configuration, random p (uniform in the search box; a third co-contracted: b0 in [0.75, 1], both cables
pulled) are rolled out through the configured motors on one object start. Configurations: every timestep of
``benchmark.timesteps_s`` at the configured closure margin, and every closure margin of ``benchmark.margins_deg``
(``robot.channel_closure_margin_deg``) at the configured timestep. Per configuration:

* ``diverged``: rollouts that blew up;
* ``spool_mm_s``: the fastest spool reel-in over any 10 ms window (the servo's bound: the no-load speed);
* ``taut_path_mm_s`` / ``over_limit_share``: the fastest shortening of a cable's path in the robot over a 10 ms window
  in which it stays taut, and the share of rollouts where that exceeds 1.05 x the rate limit (the path includes
  the soft tendon constraint's stretch);
* ``stretch_mm``: the largest stretch of a cable beyond its length (the constraint's violation);
* ``motor_n``: the largest servo force (its bound: the stall force); ``tension_10ms_n``: the largest 10 ms mean
  cable tension (target: 1.25 x the stall force) and ``tension_peak_n`` its peak;
* ``limit_overshoot_deg``: how far any joint goes past its limit (max, median over rollouts);
* ``rollouts_per_cpu_s``.

    python benchmarks/servo_limits.py [benchmark.samples=48] [benchmark.seed=0]
        [benchmark.timesteps_s=[0.0005,0.001,0.002]] [benchmark.margins_deg=[0,1.5,3,6]]
        [benchmark.report_dir=reports/benchmarks] [overrides...]

A Hydra app (defaults: conf/benchmark/servo_limits.yaml): overrides are any config key.
"""

from __future__ import annotations

import copy
import time

import numpy as np

from report_io import benchmark_main, uniform_params, write_benchmark_report
from spirob_olr.actuation import executed_commands
from spirob_olr.config import motor_from_cfg, scene_from_cfg
from spirob_olr.robot.mjcf import SPOOL_GAP_M
from spirob_olr.sim import RolloutEngine

OBJECT_XZ = (0.05, 0.30)
WINDOW_S = 0.01


def window_mean(x: np.ndarray, w: int) -> np.ndarray:
    """Mean over every window of w samples along axis 1."""
    c = np.cumsum(np.pad(x, ((0, 0), (1, 0), (0, 0))), axis=1)
    return (c[:, w:] - c[:, :-w]) / w


def measure(cfg: dict, params: np.ndarray) -> dict:
    engine = RolloutEngine(scene_from_cfg(cfg), nthread=1)
    motor = motor_from_cfg(cfg)
    times = np.arange(engine.nstep_for(cfg["horizon_s"])) * engine.timestep
    commands = executed_commands(params, times, cfg["horizon_s"], cfg["actuation"]["phase_width"], motor)
    start = time.process_time()
    traj, states = engine.run_with_states(commands, OBJECT_XZ)
    cpu = time.process_time() - start
    w = int(round(WINDOW_S / engine.timestep))
    spool = states[:, :, engine.qpos_slice.start + engine.model.jnt_qposadr[
        [engine.model.joint(f"spool_{s}").id for s in ("left", "right")]]]
    spool_speed = (spool[:, w:] - spool[:, :-w]) / WINDOW_S * 1e3
    path_speed = -(traj.cable_length[:, w:] - traj.cable_length[:, :-w]) / WINDOW_S * 1e3
    slack = np.cumsum(np.pad(traj.tendon_force <= 0.0, ((0, 0), (1, 0), (0, 0))), axis=1)
    taut = (slack[:, w + 1:] - slack[:, 1:-w]) == 0  # taut over the whole window
    taut_speed = np.where(taut, path_speed, 0.0).max(axis=(1, 2))
    stretch = traj.cable_length + spool + SPOOL_GAP_M - engine.model.tendon_range[:, 1]
    over = np.degrees(np.abs(traj.joint_angle) - engine.model.jnt_range[: engine.n_units, 1]).max(axis=(1, 2))
    ok = ~traj.diverged
    return {
        "diverged": int(traj.diverged.sum()),
        "spool_mm_s": float(spool_speed[ok].max()),
        "taut_path_mm_s": float(taut_speed[ok].max()),
        "over_limit_share": float(np.mean(taut_speed[ok] > 1.05 * motor.rate_limit_mm_s)),
        "stretch_mm": float(stretch[ok].max() * 1e3),
        "motor_n": float(np.abs(traj.motor_force[ok]).max()),
        "tension_10ms_n": float(window_mean(traj.tendon_force[ok], w).max()),
        "tension_peak_n": float(traj.tendon_force[ok].max()),
        "limit_overshoot_max_deg": float(over[ok].max()),
        "limit_overshoot_median_deg": float(np.median(over[ok])),
        "rollouts_per_cpu_s": float(len(params) / cpu),
    }


@benchmark_main("servo_limits")
def main(cfg: dict, opts: dict, overrides: list[str]) -> None:
    """Measure every configuration; print and report the table."""
    params = uniform_params(cfg, opts["samples"], opts["seed"])
    rng = np.random.default_rng(opts["seed"] + 1)
    params[: len(params) // 3, 0] = rng.uniform(0.75, 1.0, len(params) // 3)  # b0: both cables pulled
    configs = [("timestep_s", dt) for dt in opts["timesteps_s"]] + [("margin_deg", m) for m in opts["margins_deg"]]
    rows = []
    for key, value in configs:
        run = copy.deepcopy(cfg)
        if key == "timestep_s":
            run["sim"]["timestep_s"] = value
        else:
            run["robot"]["channel_closure_margin_deg"] = value
        row = {"timestep_ms": run["sim"]["timestep_s"] * 1e3,
               "closure_margin_deg": run["robot"]["channel_closure_margin_deg"], **measure(run, params)}
        rows.append(row)
        print(row, flush=True)
    motor = cfg["actuation"]["motor"]
    write_benchmark_report(
        "servo_limits", cfg, overrides,
        intro=(f"{opts['samples']} random p (seed {opts['seed']}; a third co-contracted), object at {OBJECT_XZ} m, "
               f"through the servos ({cfg['robot']['tendon_max_force_n']:g} N stall force, {motor['rate_limit_mm_s']} "
               f"mm/s no-load speed). Bounds: spool and taut cable at most 1.05 x {motor['rate_limit_mm_s']} mm/s over "
               f"any 10 ms, motor force at most the stall force, 10 ms mean tension at most 1.25 x it."),
        rows=rows, report_dir=opts["report_dir"])


if __name__ == "__main__":
    main()
