"""Does a buckling body choose its side by the perturbation or by the timestep?

Both cables pulled past their slack stall both servos at their force limit, above every hinge's critical
tension (reports/physics.md): the straight body buckles sideways. For each timestep dt of
``benchmark.timesteps_s``, ``benchmark.runs`` rollouts hold both commands at ``benchmark.command`` from the
straight pose with every joint angle perturbed by N(0, ``benchmark.perturbation_rad``) (seeded), at dt and at
dt / 4. The side is the sign of the tip's x at the end of the horizon. Reported: the share of runs whose side is
the same at both timesteps (target: at least 95 %), and the share whose side follows the sign of the summed
perturbation at dt / 4 (what decides it physically, if anything simple does).

    python benchmarks/buckle_side.py [benchmark.timesteps_s=[0.0005,0.001,0.002]] [benchmark.runs=20]
        [benchmark.command=0.9] [benchmark.perturbation_rad=0.001] [benchmark.seed=1]
        [benchmark.report_dir=reports/benchmarks] [overrides...] [--multirun]

A Hydra app (defaults: conf/benchmark/buckle_side.yaml): overrides are any config key.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from report_io import benchmark_main, write_benchmark_report
from spirob_olr.actuation import motor_positions
from spirob_olr.config import motor_from_cfg, scene_from_cfg
from spirob_olr.sim import RolloutEngine

PARKED_OBJECT = (0.4, 0.0)  # out of the body's way


def buckled_tip_x(engine: RolloutEngine, motor, horizon_s: float, command: float, perturbation: np.ndarray):
    """(runs,) tip x (m) at the end of a co-contraction from the straight pose perturbed by ``perturbation``."""
    runs = perturbation.shape[0]
    ticks = int(round(horizon_s * motor.command_rate_hz)) + 1
    times = np.arange(engine.nstep_for(horizon_s)) * engine.timestep
    commands = np.repeat(motor_positions(np.full((1, ticks, 2), command), times, motor), runs, axis=0)
    init = np.tile(engine.initial_state(PARKED_OBJECT), (runs, 1))
    init[:, engine.qpos_slice.start:engine.qpos_slice.start + engine.n_units] += perturbation
    stroke_m = engine.scene.design.stroke_mm / 1000.0
    spools = engine.qpos_slice.start + engine.model.jnt_qposadr[[engine.model.joint(f"spool_{s}").id
                                                                 for s in ("left", "right")]]
    init[:, spools] = np.minimum(commands[:, 0], engine.scene.sim.slack_fraction) * stroke_m
    traj = engine.run(commands, initial_state=init)
    return np.where(traj.diverged, np.nan, traj.tip[:, -1, 0])


@benchmark_main("buckle_side")
def main(cfg: dict, opts: dict, overrides: list[str]) -> None:
    """Measure the buckle side's agreement at every timestep; print and report the table."""
    scene = scene_from_cfg(cfg)
    motor = motor_from_cfg(cfg)
    rng = np.random.default_rng(opts["seed"])
    n_joints = scene.design.units().n
    perturbation = rng.normal(0.0, opts["perturbation_rad"], (opts["runs"], n_joints))
    rows = []
    for dt in opts["timesteps_s"]:
        sides = []
        for divisor in (1, 4):
            sim = dataclasses.replace(scene.sim, timestep_s=dt / divisor)
            engine = RolloutEngine(dataclasses.replace(scene, sim=sim), nthread=cfg["parallel"]["nthread"])
            sides.append(np.sign(buckled_tip_x(engine, motor, cfg["horizon_s"], opts["command"], perturbation)))
        same = float(np.mean(sides[0] == sides[1]))
        follows = float(np.mean(sides[1] == np.sign(perturbation.sum(axis=1))))
        rows.append({"timestep_ms": dt * 1e3, "runs": opts["runs"], "same_side_at_dt_and_dt4": same,
                     "meets_95pct": same >= 0.95, "side_follows_summed_perturbation": follows})
        print(rows[-1], flush=True)
    write_benchmark_report(
        "buckle_side", cfg, overrides,
        intro=(f"{opts['runs']} co-contraction runs (both commands {opts['command']:g}: both servos stalled at "
               f"{cfg['robot']['tendon_max_force_n']:g} N) from the straight pose, joint angles perturbed by "
               f"N(0, {opts['perturbation_rad']:g} rad) (seed {opts['seed']}); the buckle side is the sign of the "
               "tip's x at the end. Target: the same side at dt and dt / 4 in at least 95 % of the runs."),
        rows=rows, report_dir=opts["report_dir"])


if __name__ == "__main__":
    main()
