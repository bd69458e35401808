"""Which joint damping ratio can the engine integrate, and how fast does the robot then throw under its motors?

For each damping ratio zeta (``robot.damping_ratio``), at the configured timestep dt:

* engine convergence, dt against dt / 4 (largest tip deviation over the
  horizon, mm) for hand-written commands on ideal motors: a 2 s grasp ramp
  around an object, a smooth free wave, a step, and a step followed by the
  antagonist's step (``diverged`` when the rollout blew up);
* release speeds of uniform random p under the configured motors on three
  throw conditions: releases faster than 0.05 m/s, their median, 90th
  percentile and maximum (m/s). The paper's hardware, under 80 mm/s,
  released at 0.56-0.96 m/s.

    python benchmarks/damping_sensitivity.py [benchmark.ratios=[0.13,0.3,0.6,1.0,1.5]] [benchmark.samples=48]
        [benchmark.seed=0] [benchmark.report_dir=reports/benchmarks] [overrides...] [--multirun]

A Hydra app (defaults: conf/benchmark/damping_sensitivity.yaml): overrides are any config key (e.g.
sim.timestep_s=0.001); --multirun sweeps, every job rewriting the report.
"""

from __future__ import annotations

import numpy as np

from report_io import benchmark_main, uniform_params, write_benchmark_report
from spirob_olr.conditions import TaskCondition
from spirob_olr.config import problem_spec_from_cfg
from spirob_olr.progress import ProgressLog
from spirob_olr.sim import RolloutEngine

GRASP_OBJECT, FAR_AWAY, STRIKE_OBJECT = (-0.04, 0.40), (0.35, 0.45), (0.125, 0.30)
THROWS = [TaskCondition.throw(0.10, 0.20, 90.0, 0.24), TaskCondition.throw(-0.10, 0.10, 45.0, 0.32),
          TaskCondition.throw(0.05, 0.30, 135.0, 0.18)]


def probe_commands(engine: RolloutEngine, horizon_s: float) -> dict[str, tuple[np.ndarray, tuple]]:
    t = np.arange(engine.nstep_for(horizon_s)) * engine.timestep
    zero = np.zeros_like(t)
    return {
        "grasp_ramp": (np.column_stack([np.clip(t / 2.0, 0, 1), zero]), GRASP_OBJECT),
        "free_wave": (np.column_stack([0.5 + 0.5 * np.sin(2 * np.pi * 0.3 * t) ** 2, np.full_like(t, 0.3)]),
                      FAR_AWAY),
        "step": (np.column_stack([(t > 0.5).astype(float), zero]), FAR_AWAY),
        "step_antagonist": (np.column_stack([((t > 0.5) & (t < 2.0)).astype(float), (t >= 2.0).astype(float)]),
                            STRIKE_OBJECT),
    }


def measure(cfg, zeta: float, params: np.ndarray) -> dict:
    cfg = {**cfg, "robot": {**cfg["robot"], "damping_ratio": zeta}}
    spec = problem_spec_from_cfg(cfg)  # the model of this damping ratio, every condition
    coarse = RolloutEngine(spec.scene, nthread=cfg["parallel"]["nthread"])
    fine = coarse.finer(4)
    row = {"damping_ratio": zeta}
    probes_c, probes_f = probe_commands(coarse, cfg["horizon_s"]), probe_commands(fine, cfg["horizon_s"])
    for name, (cmd, obj) in probes_c.items():
        a, b = coarse.run(cmd[None], obj), fine.run(probes_f[name][0][None], obj)
        dev = float(np.linalg.norm(a.tip[0] - b.tip[0, ::4], axis=-1).max() * 1e3)
        row[f"{name}_mm"] = "diverged" if a.diverged[0] or b.diverged[0] else round(dev, 1)
    speeds = np.concatenate([spec.problem(coarse, c).evaluate(params, judge=False).release_speed_mps
                             for c in THROWS])
    fast = speeds[np.isfinite(speeds) & (speeds > 0.05)]
    row.update({"releases": int(fast.size), "median_speed_mps": float(np.median(fast)) if fast.size else None,
                "p90_speed_mps": float(np.percentile(fast, 90)) if fast.size else None,
                "max_speed_mps": float(fast.max()) if fast.size else None})
    return row


@benchmark_main("damping_sensitivity")
def main(cfg: dict, opts: dict, overrides: list[str]) -> None:
    """Measure every damping ratio of ``benchmark.ratios``; print and report the table."""
    params = uniform_params(cfg, opts["samples"], opts["seed"])
    rows = []
    with ProgressLog(len(opts["ratios"]), "damping_sensitivity (damping ratios)", every_unit=True) as log:
        for zeta in opts["ratios"]:
            rows.append(measure(cfg, zeta, params))
            print(" ".join(f"{k}={v}" for k, v in rows[-1].items()), flush=True)
            log.update()
    motor = cfg["actuation"]["motor"]
    write_benchmark_report(
        "damping_sensitivity", cfg, overrides,
        intro=(f"Tip deviation (mm) at dt = {cfg['sim']['timestep_s'] * 1e3:g} ms against dt / 4 for hand-written "
               f"commands on ideal motors; release speeds of {opts['samples']} uniform random p "
               f"(seed {opts['seed']}) on "
               f"{len(THROWS)} throw conditions under the motors ({motor['command_rate_hz']:g} Hz, "
               f"{motor['rate_limit_mm_s']} mm/s). The configured ratio is {cfg['robot']['damping_ratio']}; the "
               "identified real SpiRob's is about 0.13; the paper's hardware released at 0.56-0.96 m/s."),
        rows=rows, report_dir=opts["report_dir"])


if __name__ == "__main__":
    main()
