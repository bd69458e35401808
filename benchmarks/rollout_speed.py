"""Rollout throughput of the pipeline's model against the earlier default and against bare MuJoCo, in one run.

Two models, both composed from conf/ (overrides on the command line apply to both):

* ``pipeline``: the model as the pipeline runs it (its timestep, its motors);
* ``baseline``: the earlier default, ideal motors at 1 ms
  (``sim.timestep_s=0.001 actuation.motor.rate_limit_mm_s=null``).

For each, a batch of random p (uniform in the search box) on one grasp
condition, as the optimizers run them (:meth:`Problem.rollout`: commands
through the motor model, then ``mujoco.rollout``), and prints

* rollouts per CPU-second on 1 thread (CPU time, so a loaded machine
  still gives a fair ratio);
* the engine's CPU time per step against a bare Python ``mj_step`` loop of
  the same model and the same commands (the physical limit here);
* parallel efficiency t(1 thread) / (n t(n threads)), wall time (needs an
  otherwise idle machine; the load average is printed beside it).

Targets (issue 20): pipeline / baseline rollouts per CPU-second >= 1.8;
engine >= 0.9 x bare stepping; efficiency >= 0.85 on 2 threads.

    python benchmarks/rollout_speed.py [benchmark.batch=16] [benchmark.repeats=3] [benchmark.threads=2]
        [benchmark.report_dir=reports/benchmarks] [overrides...] [--multirun]

A Hydra app (defaults: conf/benchmark/rollout_speed.yaml): overrides are any config key; --multirun sweeps,
every job rewriting the report.
"""

from __future__ import annotations

import os
import time

import mujoco
import numpy as np
from hydra import compose
from omegaconf import OmegaConf

from report_io import benchmark_main, uniform_params, write_benchmark_report
from spirob_olr.conditions import TaskCondition
from spirob_olr.config import problem_spec_from_cfg
from spirob_olr.progress import ProgressLog
from spirob_olr.sim import RolloutEngine

CONDITION = TaskCondition.grasp(-0.04, 0.40)
BASELINE = ["sim.timestep_s=0.001", "actuation.motor.rate_limit_mm_s=null"]


def cpu_and_wall(fn) -> tuple[float, float]:
    c, w = time.process_time(), time.perf_counter()
    fn()
    return time.process_time() - c, time.perf_counter() - w


def best_of(repeats: int, fn) -> tuple[float, float]:
    runs = [cpu_and_wall(fn) for _ in range(repeats)]
    return min(r[0] for r in runs), min(r[1] for r in runs)


def bare_steps(engine: RolloutEngine, commands: np.ndarray, object_xz) -> None:
    """A Python loop of mj_step over the batch, from the same initial state."""
    model, data = engine.model, mujoco.MjData(engine.model)
    init = engine.initial_state(object_xz)
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    for b in range(commands.shape[0]):
        mujoco.mj_setState(model, data, init, spec)
        for k in range(commands.shape[1]):
            data.ctrl[:] = commands[b, k]
            mujoco.mj_step(model, data)


def measure(cfg, params: np.ndarray, threads: int, repeats: int) -> dict:
    spec = problem_spec_from_cfg(cfg)
    serial, threaded = RolloutEngine(spec.scene, nthread=1), RolloutEngine(spec.scene, nthread=threads)
    one, many = spec.problem(serial, CONDITION), spec.problem(threaded, CONDITION)
    many.rollout(params[:2])  # warm up the thread pool
    n = len(params)
    cpu_one, wall_one = best_of(repeats, lambda: one.rollout(params))
    _, wall_many = best_of(repeats, lambda: many.rollout(params))
    commands = one.commands(params)
    cpu_bare, _ = best_of(1, lambda: bare_steps(serial, commands, one.object_xz))
    steps = n * commands.shape[1]
    return {"timestep_ms": serial.timestep * 1e3, "rate_limit_mm_s": cfg["actuation"]["motor"]["rate_limit_mm_s"],
            "rollouts_per_cpu_s": n / cpu_one, "us_per_step_cpu": cpu_one / steps * 1e6,
            "bare_us_per_step_cpu": cpu_bare / steps * 1e6, "engine_over_bare": cpu_bare / cpu_one,
            "parallel_efficiency": wall_one / (threads * wall_many)}


@benchmark_main("rollout_speed")
def main(cfg: dict, opts: dict, overrides: list[str]) -> None:
    """Measure the pipeline's model and the baseline (the same overrides, then ``BASELINE``); print and report."""
    baseline = OmegaConf.to_container(compose("benchmark/rollout_speed", [*overrides, *BASELINE]), resolve=True)
    rows = []
    with ProgressLog(2, "rollout_speed (models timed)", every_unit=True) as log:  # a line between timings only
        for name, model_cfg in (("pipeline", cfg), ("baseline", baseline)):
            params = uniform_params(model_cfg, opts["batch"], 0)
            rows.append({"model": name, **measure(model_cfg, params, opts["threads"], opts["repeats"])})
            r = rows[-1]
            print(f"{name:8s}: dt {r['timestep_ms']:.2f} ms, rate limit {r['rate_limit_mm_s']} mm/s: "
                  f"{r['rollouts_per_cpu_s']:.1f} rollouts/CPU-s, {r['us_per_step_cpu']:.1f} us/step "
                  f"(bare mj_step {r['bare_us_per_step_cpu']:.1f}), engine/bare {r['engine_over_bare']:.2f}, "
                  f"efficiency on {opts['threads']} threads {r['parallel_efficiency']:.2f}", flush=True)
            log.update()
    speedup = rows[0]["rollouts_per_cpu_s"] / rows[1]["rollouts_per_cpu_s"]
    load = os.getloadavg()[0]
    verdict = (f"pipeline / baseline rollouts per CPU-second: {speedup:.2f} (target >= 1.8); engine / bare "
               f"{rows[0]['engine_over_bare']:.2f} (target >= 0.9); parallel efficiency "
               f"{rows[0]['parallel_efficiency']:.2f} (target >= 0.85; 1-min load average {load:.1f} at the end)")
    print(verdict)
    write_benchmark_report("rollout_speed", cfg, overrides,
                           intro=f"Batch of {opts['batch']} random p, grasp {CONDITION.condition_id}, best of "
                                 f"{opts['repeats']}. Baseline: `{' '.join(BASELINE)}`. {verdict}.", rows=rows,
                           report_dir=opts["report_dir"])


if __name__ == "__main__":
    main()
