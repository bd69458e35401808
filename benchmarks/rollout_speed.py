"""Rollout throughput of the pipeline's model against the earlier default and against bare MuJoCo, and the
parallel efficiency of one optimizer batch on the pipeline's threads, in one run.

Two models, both composed from conf/ (overrides on the command line apply to both):

* ``pipeline``: the model as the pipeline runs it (its timestep, its motors);
* ``baseline``: the earlier default, ideal motors at 1 ms
  (``sim.timestep_s=0.001 actuation.motor.rate_limit_mm_s=null``).

One row per model and batch size (``benchmark.batches``: 16 is the CMA-ES population, 32 that after an IPOP
restart), on one grasp condition, random p uniform in the search box. Every repeat runs the variants
interleaved (serial rollout, bare stepping, serial evaluation, threaded evaluation), so a change of the
machine's load hits all of them alike; a figure is the median over ``benchmark.repeats`` repeats, with its
range (min-max) beside it.

* ``rollouts_per_cpu_s``: batch / CPU time (s) of :meth:`Problem.rollout` (commands through the motor model,
  then ``mujoco.rollout``) on 1 thread;
* ``engine_over_bare``: CPU time of a bare Python ``mj_step`` loop of the same model and commands over that of
  the serial rollout, per repeat (the physical limit here; > 1: the engine is the faster);
* ``eff_wall``: parallel efficiency by wall time, t_wall(1 thread) / (n t_wall(n threads)), of
  :meth:`Problem.evaluate` (the optimizers' batch: rollout, cost, success tests with their retention and
  finer-timestep re-check rollouts). Meaningful only on an otherwise idle machine: the 1-min load average at
  the start and at the end of the run is printed beside it;
* ``cpu_ratio``: CPU time of the serial evaluation over that of the threaded one (threading overhead: the
  extra CPU the same work costs on n threads; a preempted thread does not count, so load barely moves it);
* ``python_fraction`` s: share of the serial evaluation's CPU time spent outside ``mujoco.rollout`` (commands,
  trajectory arrays, costs, success tests), each call of it timed in every repeat;
  ``amdahl`` = 1 / (n (s + (1 - s) / n)), the bound that serial share puts on the wall efficiency;
* ``schedule_eff``: a profile pass times every rollout alone (its share of its call's CPU time), and each
  ``mujoco.rollout`` call of a repeat is replayed as its pool runs it (chunks of 1 for batches under 20 n, each taken
  by the first free thread, in order): T(1) / (n (T_python + sum of the calls' makespans)). Below ``amdahl`` by
  the uneven rollouts and the small re-check calls (a batch of 1 keeps a thread idle): ``small_call_fraction``
  is the share of T(1) in calls of fewer rollouts than threads;
* ``eff_cpu``: ``schedule_eff`` x ``cpu_ratio`` (per repeat), the load-robust parallel efficiency: what the wall
  efficiency would be on an idle machine, from CPU times only.

Targets (issue 20): pipeline / baseline rollouts per CPU-second >= 1.8 (batch 16); engine >= 0.9 x bare
stepping; parallel efficiency >= 0.85 on 2 threads, compared on ``eff_cpu`` of the pipeline at batch 16 (the
machine this runs on is shared, and the wall figure there measures its load, not the code).

    python benchmarks/rollout_speed.py [benchmark.batches=[16,32]] [benchmark.repeats=5] [benchmark.threads=2]
        [benchmark.report_dir=reports/benchmarks] [overrides...] [--multirun]

A Hydra app (defaults: conf/benchmark/rollout_speed.yaml): overrides are any config key; --multirun sweeps,
every job rewriting the report.
"""

from __future__ import annotations

import heapq
import os
import time
import types
from unittest import mock

import mujoco
import numpy as np
from hydra import compose
from mujoco import rollout as mj_rollout
from omegaconf import OmegaConf

from report_io import benchmark_main, uniform_params, write_benchmark_report
from spirob_olr.cli import InputError
from spirob_olr.conditions import TaskCondition
from spirob_olr.config import problem_spec_from_cfg
from spirob_olr.progress import ProgressLog
from spirob_olr.sim import RolloutEngine
from spirob_olr.sim import engine as engine_module

CONDITION = TaskCondition.grasp(-0.04, 0.40)
BASELINE = ["sim.timestep_s=0.001", "actuation.motor.rate_limit_mm_s=null"]


def cpu_and_wall(fn) -> tuple[float, float]:
    """(CPU s, wall s) of ``fn()``."""
    c, w = time.process_time(), time.perf_counter()
    fn()
    return time.process_time() - c, time.perf_counter() - w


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


def makespan(costs: np.ndarray, threads: int) -> float:
    """Time (s) ``threads`` workers take for tasks of ``costs`` (s) when each free worker takes the next one in
    order (``mujoco.rollout``'s pool with chunks of 1)."""
    free = [0.0] * threads
    for c in costs:
        heapq.heappush(free, heapq.heappop(free) + c)
    return max(free)


def timed_evaluate(problem, params: np.ndarray):
    """:meth:`Problem.evaluate` of ``params`` with each ``mujoco.rollout`` call of a serial engine timed: returns
    (the Evaluation, CPU s, wall s, [CPU s of each call])."""
    calls = []

    def timed(model, data, init, control, **kw):
        c = time.process_time()
        out = mj_rollout.rollout(model, data, init, control, **kw)
        calls.append(time.process_time() - c)
        return out

    with mock.patch.object(engine_module, "mj_rollout", types.SimpleNamespace(rollout=timed)):
        c, w = time.process_time(), time.perf_counter()
        ev = problem.evaluate(params)
        return ev, time.process_time() - c, time.perf_counter() - w, calls


def rollout_shares(problem, params: np.ndarray) -> list[np.ndarray]:
    """A serial :meth:`Problem.evaluate` of ``params`` with every rollout run alone: per ``mujoco.rollout`` call,
    (nbatch,) the shares of its rollouts in its CPU time (the results are the same, rollouts being independent)."""
    shares = []

    def one_at_a_time(model, data, init, control, *, control_spec, initial_warmstart):
        nbatch, nstep = control.shape[:2]
        state = np.empty((nbatch, nstep, mujoco.mj_stateSize(model, mujoco.mjtState.mjSTATE_FULLPHYSICS)))
        sensor = np.empty((nbatch, nstep, model.nsensordata))
        cpu = np.empty(nbatch)
        for b in range(nbatch):  # outputs written in place
            c = time.process_time()
            mj_rollout.rollout(model, data, init[b:b + 1], control[b:b + 1], control_spec=control_spec,
                               initial_warmstart=initial_warmstart[b:b + 1], state=state[b:b + 1],
                               sensordata=sensor[b:b + 1])
            cpu[b] = time.process_time() - c
        shares.append(cpu / cpu.sum())
        return state, sensor

    with mock.patch.object(engine_module, "mj_rollout", types.SimpleNamespace(rollout=one_at_a_time)):
        problem.evaluate(params)
    return shares


def same(a, b) -> bool:
    """Two Evaluations agree bit for bit (NaN where NaN)."""
    return all(np.array_equal(getattr(a, k), getattr(b, k), equal_nan=True) for k in a.__dataclass_fields__)


def spread(values) -> str:
    return f"{min(values):.2f}-{max(values):.2f}"


def measure(cfg, params: np.ndarray, threads: int, repeats: int) -> dict:
    """The row of one model and batch (see the module docstring), ``repeats`` interleaved repeats."""
    spec = problem_spec_from_cfg(cfg)
    serial, threaded = RolloutEngine(spec.scene, nthread=1), RolloutEngine(spec.scene, nthread=threads)
    one, many = spec.problem(serial, CONDITION), spec.problem(threaded, CONDITION)
    for engine in (serial, threaded):  # build the re-check engines and start the pools before timing
        engine.finer(one.verify_timestep_divisor).run(one.commands(params[:2])[:, :10], one.object_xz)
    many.rollout(params[:2])
    commands = one.commands(params)
    n, steps = len(params), params.shape[0] * commands.shape[1]
    shares = rollout_shares(one, params)
    roll, bare, cpu1, wall1, cpun, walln, python, span, lone, evals = ([] for _ in range(10))
    for _ in range(repeats):
        roll.append(cpu_and_wall(lambda: one.rollout(params))[0])
        bare.append(cpu_and_wall(lambda: bare_steps(serial, commands, one.object_xz))[0])
        ev, c, w, calls = timed_evaluate(one, params)
        evals.append(ev)
        cpu1.append(c), wall1.append(w), python.append(c - sum(calls))
        span.append(sum(makespan(t * share, threads) for t, share in zip(calls, shares, strict=True)))
        lone.append(sum(t for t, share in zip(calls, shares) if len(share) < threads) / c)
        c, w = cpu_and_wall(lambda: evals.append(many.evaluate(params)))
        cpun.append(c), walln.append(w)
    roll, bare, cpu1, python, span = map(np.array, (roll, bare, cpu1, python, span))
    eff_wall = np.array(wall1) / (threads * np.array(walln))
    cpu_ratio = cpu1 / np.array(cpun)
    s = python / cpu1
    schedule = cpu1 / (threads * (python + span))
    eff_cpu = schedule * cpu_ratio
    med = lambda x: float(np.median(x))  # noqa: E731
    return {"batch": n, "timestep_ms": serial.timestep * 1e3,
            "rate_limit_mm_s": cfg["actuation"]["motor"]["rate_limit_mm_s"],
            "rollouts_per_cpu_s": med(n / roll), "rollouts_per_cpu_s_range": spread(n / roll),
            "us_per_step_cpu": med(roll) / steps * 1e6, "bare_us_per_step_cpu": med(bare) / steps * 1e6,
            "engine_over_bare": med(bare / roll), "engine_over_bare_range": spread(bare / roll),
            "successes": int(evals[0].success.sum()), "eval_cpu_s": med(cpu1),
            "eff_wall": med(eff_wall), "eff_wall_range": spread(eff_wall),
            "cpu_ratio": med(cpu_ratio), "cpu_ratio_range": spread(cpu_ratio),
            "python_fraction": med(s), "python_fraction_range": f"{s.min():.3f}-{s.max():.3f}",
            "amdahl": med(1 / (threads * (s + (1 - s) / threads))), "small_call_fraction": med(lone),
            "schedule_eff": med(schedule),
            "eff_cpu": med(eff_cpu), "eff_cpu_range": spread(eff_cpu),
            "identical": all(same(evals[0], e) for e in evals)}  # serial and threaded results agree, every repeat


@benchmark_main("rollout_speed")
def main(cfg: dict, opts: dict, overrides: list[str]) -> None:
    """Measure the pipeline's model and the baseline (the same overrides, then ``BASELINE``); print and report."""
    for key in ("repeats", "threads"):
        if opts[key] < 1:
            raise InputError(f"benchmark.{key}={opts[key]}: must be >= 1")
    if not opts["batches"] or min(opts["batches"]) < 1:
        raise InputError(f"benchmark.batches={opts['batches']}: must be a non-empty list of batch sizes >= 1")
    baseline = OmegaConf.to_container(compose("benchmark/rollout_speed", [*overrides, *BASELINE]), resolve=True)
    n, load_start = opts["threads"], os.getloadavg()[0]
    print(f"1-min load average at the start: {load_start:.2f}", flush=True)
    jobs = [("pipeline", cfg, b) for b in opts["batches"]] + [("baseline", baseline, opts["batches"][0])]
    rows = []
    with ProgressLog(len(jobs), "rollout_speed (rows timed)", every_unit=True) as log:  # a line between rows only
        for name, model_cfg, batch in jobs:
            rows.append({"model": name, **measure(model_cfg, uniform_params(model_cfg, batch, 0), n,
                                                  opts["repeats"])})
            r = rows[-1]
            print(f"{name:8s} batch {batch}: dt {r['timestep_ms']:.2f} ms, rate limit {r['rate_limit_mm_s']} mm/s: "
                  f"{r['rollouts_per_cpu_s']:.1f} rollouts/CPU-s ({r['rollouts_per_cpu_s_range']}), "
                  f"{r['us_per_step_cpu']:.1f} us/step (bare mj_step {r['bare_us_per_step_cpu']:.1f}), engine/bare "
                  f"{r['engine_over_bare']:.2f} ({r['engine_over_bare_range']}); evaluate on {n} threads "
                  f"({r['successes']} successes): eff_wall {r['eff_wall']:.2f} ({r['eff_wall_range']}), cpu_ratio "
                  f"{r['cpu_ratio']:.2f} ({r['cpu_ratio_range']}), python_fraction {r['python_fraction']:.3f} "
                  f"(amdahl {r['amdahl']:.3f}), small_call_fraction {r['small_call_fraction']:.3f}, "
                  f"schedule_eff {r['schedule_eff']:.3f}, eff_cpu {r['eff_cpu']:.2f} "
                  f"({r['eff_cpu_range']}); "
                  f"results identical {r['identical']}", flush=True)
            log.update()
    pipe, base = rows[0], rows[-1]
    speedup = pipe["rollouts_per_cpu_s"] / base["rollouts_per_cpu_s"]
    load_end = os.getloadavg()[0]
    verdict = (f"pipeline / baseline rollouts per CPU-second: {speedup:.2f} (target >= 1.8); engine / bare "
               f"{pipe['engine_over_bare']:.2f} (target >= 0.9); parallel efficiency of a batch of {pipe['batch']} "
               f"on {n} threads, load-robust (eff_cpu) {pipe['eff_cpu']:.2f} (target >= 0.85; compared because the "
               f"wall figure, {pipe['eff_wall']:.2f}, measures the machine's load too: 1-min load average "
               f"{load_start:.1f} at the start, {load_end:.1f} at the end)")
    print(verdict)
    write_benchmark_report(
        "rollout_speed", cfg, overrides,
        intro=f"Random p, grasp {CONDITION.condition_id}; medians of {opts['repeats']} interleaved repeats, "
              f"ranges min-max. Baseline: `{' '.join(BASELINE)}`. Rollout figures are of `Problem.rollout` on 1 "
              f"thread (CPU time); efficiencies of `Problem.evaluate` on {n} threads: eff_wall = t_wall(1) / "
              f"(n t_wall(n)); cpu_ratio = CPU(1) / CPU(n); python_fraction = CPU share outside mujoco.rollout, "
              f"amdahl = its bound; schedule_eff = T(1) / (n (T_python + makespans of the rollouts, timed one by "
              f"one, on the pool)); eff_cpu = schedule_eff x cpu_ratio (load-robust). {verdict}.",
        rows=rows, report_dir=opts["report_dir"])


if __name__ == "__main__":
    main()
