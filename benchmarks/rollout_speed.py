"""Rollout throughput of the engine against bare MuJoCo stepping, measured in one run.

Prints, for a batch of 16 rollouts of 3.5 s on the default scene:
  * time per rollout and per physics step with 1 thread and with all threads;
  * the engine's throughput per thread relative to a bare Python ``mj_step``
    loop of the same model (the physical limit of this model here);
  * parallel efficiency = t(1 thread) / (nthread * t(nthread threads)).
Targets: engine >= 0.9 x bare stepping per thread; efficiency >= 0.85 on 2 threads.

    python benchmarks/rollout_speed.py [--batch 16] [--repeats 3] [--threads N]
"""

from __future__ import annotations

import argparse
import os
import time

import mujoco
import numpy as np

from spirob_olr.robot import SceneSpec
from spirob_olr.sim import RolloutEngine

HORIZON_S = 3.5
OBJECT_XZ = (-0.04, 0.40)


def commands(nbatch: int, nstep: int, dt: float) -> np.ndarray:
    """Smooth, varied grasp-like commands (curls of different speeds and sides)."""
    t = np.arange(nstep) * dt
    rng = np.random.default_rng(0)
    out = np.empty((nbatch, nstep, 2))
    for b in range(nbatch):
        speed, side = rng.uniform(0.5, 3.0), rng.integers(2)
        out[b, :, side] = np.clip(t / speed, 0, 1)
        out[b, :, 1 - side] = rng.uniform(0, 0.4)
    return out


def bare_step_seconds(engine: RolloutEngine, cmds: np.ndarray) -> float:
    """Python loop of mj_step over the batch, from the same initial state."""
    model, data = engine.model, mujoco.MjData(engine.model)
    init = engine.initial_state(OBJECT_XZ)
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    start = time.perf_counter()
    for b in range(cmds.shape[0]):
        mujoco.mj_setState(model, data, init, spec)
        for k in range(cmds.shape[1]):
            data.ctrl[:] = cmds[b, k]
            mujoco.mj_step(model, data)
    return time.perf_counter() - start


def best_of(repeats: int, fn) -> float:
    return min(fn() for _ in range(repeats))


def timed(fn) -> float:
    start = time.perf_counter()
    fn()
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--batch", type=int, default=16)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--threads", type=int, default=os.cpu_count() or 1)
    args = parser.parse_args()

    serial = RolloutEngine(SceneSpec(), nthread=1)
    threaded = RolloutEngine(SceneSpec(), nthread=args.threads)
    nstep = serial.nstep_for(HORIZON_S)
    cmds = commands(args.batch, nstep, serial.timestep)
    threaded.run(cmds[:2], OBJECT_XZ)  # warm up the thread pool

    t_bare = best_of(args.repeats, lambda: bare_step_seconds(serial, cmds))
    t_one = best_of(args.repeats, lambda: timed(lambda: serial.run(cmds, OBJECT_XZ)))
    t_all = best_of(args.repeats, lambda: timed(lambda: threaded.run(cmds, OBJECT_XZ)))

    steps = args.batch * nstep
    print(f"model: {serial.n_units} units, nq={serial.model.nq}, timestep {serial.timestep * 1e3:.1f} ms, "
          f"{nstep} steps per {HORIZON_S} s rollout, batch {args.batch}")
    print(f"bare mj_step loop : {t_bare / args.batch * 1e3:7.1f} ms/rollout  {t_bare / steps * 1e6:6.1f} us/step")
    print(f"engine, 1 thread  : {t_one / args.batch * 1e3:7.1f} ms/rollout  {t_one / steps * 1e6:6.1f} us/step")
    print(f"engine, {args.threads} threads : {t_all / args.batch * 1e3:7.1f} ms/rollout  "
          f"{t_all / steps * 1e6:6.1f} us/step (wall)")
    ratio = t_bare / t_one
    efficiency = t_one / (args.threads * t_all)
    print(f"engine / bare throughput per thread: {ratio:.2f}  (target >= 0.90)")
    print(f"parallel efficiency on {args.threads} threads: {efficiency:.2f}  (target >= 0.85)")


if __name__ == "__main__":
    main()
