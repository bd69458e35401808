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

    python benchmarks/rollout_speed.py [--batch 16] [--repeats 3] [--threads 2] [overrides...]
"""

from __future__ import annotations

import argparse
import os
import time

import mujoco
import numpy as np

from report_io import uniform_params, write_benchmark_report
from spirob_olr.cli import load_config
from spirob_olr.conditions import TaskCondition
from spirob_olr.config import problem_from_cfg, scene_from_cfg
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
    scene = scene_from_cfg(cfg)
    serial, threaded = RolloutEngine(scene, nthread=1), RolloutEngine(scene, nthread=threads)
    one, many = problem_from_cfg(cfg, serial, CONDITION), problem_from_cfg(cfg, threaded, CONDITION)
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


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--batch", type=int, default=16)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--threads", type=int, default=min(2, os.cpu_count() or 1))
    args, overrides = parser.parse_known_args()
    rows = []
    for name, extra in (("pipeline", []), ("baseline", BASELINE)):
        cfg = load_config([*overrides, *extra])
        params = uniform_params(cfg, args.batch, 0)
        rows.append({"model": name, **measure(cfg, params, args.threads, args.repeats)})
        r = rows[-1]
        print(f"{name:8s}: dt {r['timestep_ms']:.2f} ms, rate limit {r['rate_limit_mm_s']} mm/s: "
              f"{r['rollouts_per_cpu_s']:.1f} rollouts/CPU-s, {r['us_per_step_cpu']:.1f} us/step "
              f"(bare mj_step {r['bare_us_per_step_cpu']:.1f}), engine/bare {r['engine_over_bare']:.2f}, "
              f"efficiency on {args.threads} threads {r['parallel_efficiency']:.2f}", flush=True)
    speedup = rows[0]["rollouts_per_cpu_s"] / rows[1]["rollouts_per_cpu_s"]
    load = os.getloadavg()[0]
    verdict = (f"pipeline / baseline rollouts per CPU-second: {speedup:.2f} (target >= 1.8); engine / bare "
               f"{rows[0]['engine_over_bare']:.2f} (target >= 0.9); parallel efficiency "
               f"{rows[0]['parallel_efficiency']:.2f} (target >= 0.85; 1-min load average {load:.1f} at the end)")
    print(verdict)
    write_benchmark_report("rollout_speed", load_config(overrides), overrides,
                           intro=f"Batch of {args.batch} random p, grasp {CONDITION.condition_id}, best of "
                                 f"{args.repeats}. Baseline: `{' '.join(BASELINE)}`. {verdict}.", rows=rows)


if __name__ == "__main__":
    main()
