"""Rollout throughput of the pipeline's model against the earlier default and against bare MuJoCo, and the
parallel efficiency on the pipeline's threads of one optimizer batch and of one refinement job, in one run.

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

One more row (model ``pipeline``, batch ``job``): the same efficiency figures (``eval_cpu_s`` through
``eff_cpu``) of one refinement job as the expert stage runs it, :func:`~spirob_olr.pipeline.jobs.refine_job`
(CMA-ES from the neutral start, seed 0, ``stop_on_success``, its first ``benchmark.job_budget`` rollouts) on a
throw condition, ``JOB_CONDITION``, with ``nthread=1`` and ``nthread=threads``, interleaved over
``benchmark.job_repeats`` repeats. A throw job, because throw jobs are over half the pipeline's job time (they
run 1000-1500 rollouts, grasp jobs a median of 177) and the grasp condition above is solved within its first
batch. The job's work: its generations, the start point's lone rollout, the success re-checks and the kept solution's
re-run, CMA-ES's own Python work counting in ``python_fraction``. ``job_evaluations`` / ``job_success``: the
record's rollouts counted against the budget and its verdict; ``job_rollouts_run`` / ``job_calls``: the
rollouts ``mujoco.rollout`` ran (retention pushes and re-checks included) in how many calls; ``identical``:
the records agree, wall time aside. The throughput columns are None there (and the job columns in the batch rows).

Targets (issue 20): pipeline / baseline rollouts per CPU-second >= 1.8 (batch 16); engine >= 0.9 x bare
stepping; parallel efficiency >= 0.85 on 2 threads, compared on ``eff_cpu`` of the job row, the pipeline's
workload (the machine this runs on is shared, and the wall figure there measures its load, not the code); the
batch-16 row's ``eff_cpu`` is kept beside it, to show what a batch's lone re-check rollout costs.

    python benchmarks/rollout_speed.py [benchmark.batches=[16,32]] [benchmark.repeats=5] [benchmark.threads=2]
        [benchmark.job_budget=300] [benchmark.job_repeats=3] [benchmark.report_dir=reports/benchmarks]
        [overrides...] [--multirun]

A Hydra app (defaults: conf/benchmark/rollout_speed.yaml): overrides are any config key; --multirun sweeps,
every job rewriting the report.
"""

from __future__ import annotations

import heapq
import json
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
from spirob_olr.pipeline.jobs import refine_job
from spirob_olr.progress import ProgressLog
from spirob_olr.sim import RolloutEngine
from spirob_olr.sim import engine as engine_module
from spirob_olr.sim.cache import cached_engine

CONDITION = TaskCondition.grasp(-0.04, 0.40)
JOB_CONDITION = TaskCondition.throw(0.10, 0.20, 90.0, 0.24)  # one of timestep_sensitivity's throws
JOB_SEED = 0  # the refinement job's CMA-ES seed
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
    spools = engine.qpos_slice.start + model.jnt_qposadr[[model.joint(f"spool_{s}").id for s in ("left", "right")]]
    stroke_m, taut = engine.scene.design.stroke_mm / 1000.0, engine.scene.sim.slack_fraction
    for b in range(commands.shape[0]):
        init[spools] = np.minimum(commands[b, 0], taut) * stroke_m  # the spools start as the engine starts them
        mujoco.mj_setState(model, data, init, spec)
        for k in range(commands.shape[1]):
            data.ctrl[:2] = commands[b, k]  # the two servo setpoints; the back-EMF actuators take none
            mujoco.mj_step(model, data)


def makespan(costs: np.ndarray, threads: int) -> float:
    """Time (s) ``threads`` workers take for tasks of ``costs`` (s) when each free worker takes the next one in
    order (``mujoco.rollout``'s pool with chunks of 1)."""
    free = [0.0] * threads
    for c in costs:
        heapq.heappush(free, heapq.heappop(free) + c)
    return max(free)


def timed_calls(work):
    """``work()`` (a batch evaluation, a refinement job) with each ``mujoco.rollout`` call of a serial engine
    timed: returns (its result, CPU s, wall s, [CPU s of each call])."""
    calls = []

    def timed(model, data, init, control, **kw):
        c = time.process_time()
        out = mj_rollout.rollout(model, data, init, control, **kw)
        calls.append(time.process_time() - c)
        return out

    with mock.patch.object(engine_module, "mj_rollout", types.SimpleNamespace(rollout=timed)):
        c, w = time.process_time(), time.perf_counter()
        out = work()
        return out, time.process_time() - c, time.perf_counter() - w, calls


def rollout_shares(work):
    """``work()`` on serial engines with every rollout run alone: returns (its result, per ``mujoco.rollout``
    call (nbatch,) the shares of its rollouts in its CPU time). The result is the same, rollouts being
    independent: the caller checks it, so that the shares are those of the calls it times."""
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
        out = work()
    return out, shares


def same(a, b) -> bool:
    """Two Evaluations agree bit for bit (NaN where NaN)."""
    return all(np.array_equal(getattr(a, k), getattr(b, k), equal_nan=True) for k in a.__dataclass_fields__)


def same_record(a: dict, b: dict) -> bool:
    """Two refinement records agree, their wall times aside (floats by their exact repr, NaN where NaN)."""
    text = lambda r: json.dumps({k: v for k, v in r.items() if k != "wall_time_s"}, sort_keys=True)  # noqa: E731
    return text(a) == text(b)


def checked_profile(matches: bool) -> None:
    """The profile pass must have run the rollouts of the timed calls (else its shares describe other calls)."""
    if not matches:
        raise RuntimeError("the profile pass (rollouts one at a time) gave another result than the serial run")


def spread(values) -> str:
    return f"{min(values):.2f}-{max(values):.2f}"


def parallel_figures(cpu1, wall1, calls, cpun, walln, shares: list[np.ndarray], threads: int) -> dict:
    """The efficiency columns of a workload from its repeats (see the module docstring): ``cpu1`` / ``wall1`` the
    serial run's CPU / wall s, ``calls`` its CPU s per ``mujoco.rollout`` call, ``cpun`` / ``walln`` the threaded
    run's, ``shares`` the profile pass's (:func:`rollout_shares`), one entry per call."""
    cpu1 = np.array(cpu1)
    python = cpu1 - np.array([sum(c) for c in calls])
    span = np.array([sum(makespan(t * share, threads) for t, share in zip(c, shares, strict=True)) for c in calls])
    lone = np.array([sum(t for t, share in zip(c, shares) if len(share) < threads) for c in calls]) / cpu1
    eff_wall = np.array(wall1) / (threads * np.array(walln))
    cpu_ratio = cpu1 / np.array(cpun)
    s = python / cpu1
    schedule = cpu1 / (threads * (python + span))
    eff_cpu = schedule * cpu_ratio
    med = lambda x: float(np.median(x))  # noqa: E731
    return {"eval_cpu_s": med(cpu1), "eff_wall": med(eff_wall), "eff_wall_range": spread(eff_wall),
            "cpu_ratio": med(cpu_ratio), "cpu_ratio_range": spread(cpu_ratio),
            "python_fraction": med(s), "python_fraction_range": f"{s.min():.3f}-{s.max():.3f}",
            "amdahl": med(1 / (threads * (s + (1 - s) / threads))), "small_call_fraction": med(lone),
            "schedule_eff": med(schedule),
            "eff_cpu": med(eff_cpu), "eff_cpu_range": spread(eff_cpu)}


def warm_up(problems, params: np.ndarray) -> None:
    """Build each problem's re-check engine and start its engine's pool before anything is timed."""
    for problem in problems:
        problem.engine.finer(problem.verify_timestep_divisor).run(problem.commands(params)[:, :10],
                                                                  problem.object_xz)
        problem.rollout(params)


def measure(cfg, params: np.ndarray, threads: int, repeats: int) -> dict:
    """The row of one model and batch (see the module docstring), ``repeats`` interleaved repeats."""
    spec = problem_spec_from_cfg(cfg)
    serial, threaded = RolloutEngine(spec.scene, nthread=1), RolloutEngine(spec.scene, nthread=threads)
    one, many = spec.problem(serial, CONDITION), spec.problem(threaded, CONDITION)
    warm_up([one, many], params[:2])
    commands = one.commands(params)
    n, steps = len(params), params.shape[0] * commands.shape[1]
    profiled, shares = rollout_shares(lambda: one.evaluate(params))
    roll, bare, cpu1, wall1, calls, cpun, walln, evals = ([] for _ in range(8))
    for _ in range(repeats):
        roll.append(cpu_and_wall(lambda: one.rollout(params))[0])
        bare.append(cpu_and_wall(lambda: bare_steps(serial, commands, one.object_xz))[0])
        ev, c, w, timed = timed_calls(lambda: one.evaluate(params))
        evals.append(ev), cpu1.append(c), wall1.append(w), calls.append(timed)
        c, w = cpu_and_wall(lambda: evals.append(many.evaluate(params)))
        cpun.append(c), walln.append(w)
    checked_profile(same(profiled, evals[0]))
    roll, bare = np.array(roll), np.array(bare)
    med = lambda x: float(np.median(x))  # noqa: E731
    return {"batch": n, "timestep_ms": serial.timestep * 1e3,
            "rate_limit_mm_s": cfg["actuation"]["motor"]["rate_limit_mm_s"],
            "rollouts_per_cpu_s": med(n / roll), "rollouts_per_cpu_s_range": spread(n / roll),
            "us_per_step_cpu": med(roll) / steps * 1e6, "bare_us_per_step_cpu": med(bare) / steps * 1e6,
            "engine_over_bare": med(bare / roll), "engine_over_bare_range": spread(bare / roll),
            "successes": int(evals[0].success.sum()),
            **parallel_figures(cpu1, wall1, calls, cpun, walln, shares, threads),
            "identical": all(same(evals[0], e) for e in evals)}  # serial and threaded results agree, every repeat


def measure_job(cfg, threads: int, repeats: int, budget: int) -> dict:
    """The job row (see the module docstring): one :func:`refine_job` on 1 and on ``threads`` threads, ``repeats``
    interleaved repeats, after a profile pass on 1 thread."""
    spec = problem_spec_from_cfg(cfg)
    job = lambda nthread: refine_job(spec, JOB_CONDITION.to_dict(), budget, JOB_SEED, True,  # noqa: E731
                                     nthread=nthread)  # x0 None: the neutral start, as the experts run
    # the engines refine_job picks up (cached per thread count)
    warm_up([spec.problem(cached_engine(spec.scene, k), JOB_CONDITION) for k in (1, threads)],
            uniform_params(cfg, 2, 0))
    profiled, shares = rollout_shares(lambda: job(1))
    cpu1, wall1, calls, cpun, walln, records = ([] for _ in range(6))
    for _ in range(repeats):
        record, c, w, timed = timed_calls(lambda: job(1))
        records.append(record), cpu1.append(c), wall1.append(w), calls.append(timed)
        c, w = cpu_and_wall(lambda: records.append(job(threads)))
        cpun.append(c), walln.append(w)
    checked_profile(same_record(profiled, records[0]))
    return {"batch": "job", "timestep_ms": cached_engine(spec.scene, 1).timestep * 1e3,
            "rate_limit_mm_s": cfg["actuation"]["motor"]["rate_limit_mm_s"],
            **parallel_figures(cpu1, wall1, calls, cpun, walln, shares, threads),
            "identical": all(same_record(records[0], r) for r in records),  # serial and threaded, every repeat
            "job_evaluations": records[0]["evaluations"], "job_success": records[0]["success"],
            "job_rollouts_run": int(sum(len(share) for share in shares)), "job_calls": len(shares)}


def validate(opts: dict) -> None:
    for key in ("repeats", "threads", "job_budget", "job_repeats"):
        if opts[key] < 1:
            raise InputError(f"benchmark.{key}={opts[key]}: allowed: an integer >= 1")
    if not opts["batches"] or min(opts["batches"]) < 1:
        raise InputError(f"benchmark.batches={opts['batches']}: allowed: a non-empty list of batch sizes >= 1")


@benchmark_main("rollout_speed", validate=validate)
def main(cfg: dict, opts: dict, overrides: list[str]) -> None:
    """Measure the pipeline's model and the baseline (the same overrides, then ``BASELINE``); print and report."""
    baseline = OmegaConf.to_container(compose("benchmark/rollout_speed", [*overrides, *BASELINE]), resolve=True)
    n, load_start = opts["threads"], os.getloadavg()[0]
    print(f"1-min load average at the start: {load_start:.2f}", flush=True)
    jobs = ([("pipeline", cfg, b) for b in opts["batches"]] + [("pipeline", cfg, "job")]
            + [("baseline", baseline, opts["batches"][0])])
    rows = []
    with ProgressLog(len(jobs), "rollout_speed (rows timed)", every_unit=True) as log:  # a line between rows only
        for name, model_cfg, batch in jobs:
            if batch == "job":
                rows.append({"model": name, **measure_job(model_cfg, n, opts["job_repeats"], opts["job_budget"])})
            else:
                rows.append({"model": name, **measure(model_cfg, uniform_params(model_cfg, batch, 0), n,
                                                      opts["repeats"])})
            r = rows[-1]
            head = (f"{name:8s} job (CMA-ES, seed {JOB_SEED}, budget {opts['job_budget']}): dt "
                    f"{r['timestep_ms']:.2f} ms, {r['job_evaluations']} evaluations, success {r['job_success']}, "
                    f"{r['job_rollouts_run']} rollouts in {r['job_calls']} mujoco.rollout calls; serial job "
                    f"{r['eval_cpu_s']:.1f} CPU-s; job on {n} threads" if batch == "job" else
                    f"{name:8s} batch {batch}: dt {r['timestep_ms']:.2f} ms, rate limit {r['rate_limit_mm_s']} mm/s: "
                    f"{r['rollouts_per_cpu_s']:.1f} rollouts/CPU-s ({r['rollouts_per_cpu_s_range']}), "
                    f"{r['us_per_step_cpu']:.1f} us/step (bare mj_step {r['bare_us_per_step_cpu']:.1f}), engine/bare "
                    f"{r['engine_over_bare']:.2f} ({r['engine_over_bare_range']}); evaluate on {n} threads "
                    f"({r['successes']} successes)")
            print(f"{head}: eff_wall {r['eff_wall']:.2f} ({r['eff_wall_range']}), cpu_ratio "
                  f"{r['cpu_ratio']:.2f} ({r['cpu_ratio_range']}), python_fraction {r['python_fraction']:.3f} "
                  f"(amdahl {r['amdahl']:.3f}), small_call_fraction {r['small_call_fraction']:.3f}, "
                  f"schedule_eff {r['schedule_eff']:.3f}, eff_cpu {r['eff_cpu']:.2f} "
                  f"({r['eff_cpu_range']}); "
                  f"results identical {r['identical']}", flush=True)
            log.update()
    keys = list(dict.fromkeys(k for r in rows for k in r))  # every row every column (None where not measured)
    rows = [{k: r.get(k) for k in keys} for r in rows]
    pipe, job, base = rows[0], rows[-2], rows[-1]
    speedup = pipe["rollouts_per_cpu_s"] / base["rollouts_per_cpu_s"]
    load_end = os.getloadavg()[0]
    verdict = (f"pipeline / baseline rollouts per CPU-second: {speedup:.2f} (target >= 1.8); engine / bare "
               f"{pipe['engine_over_bare']:.2f} (target >= 0.9); parallel efficiency on {n} threads, load-robust "
               f"(eff_cpu), of a refinement job ({job['job_evaluations']} evaluations, success "
               f"{job['job_success']}) {job['eff_cpu']:.2f} (target >= 0.85, compared here: the pipeline's "
               f"workload), of a batch of {pipe['batch']} {pipe['eff_cpu']:.2f} ({pipe['successes']} successes, "
               f"shown for the lone re-check's cost); eff_cpu because the wall figures, {job['eff_wall']:.2f} and "
               f"{pipe['eff_wall']:.2f}, measure the machine's load too: 1-min load average "
               f"{load_start:.1f} at the start, {load_end:.1f} at the end")
    print(verdict)
    write_benchmark_report(
        "rollout_speed", cfg, overrides,
        intro=f"Random p, grasp {CONDITION.condition_id}; medians of {opts['repeats']} interleaved repeats, "
              f"ranges min-max. Baseline: `{' '.join(BASELINE)}`. Rollout figures are of `Problem.rollout` on 1 "
              f"thread (CPU time); efficiencies of `Problem.evaluate` on {n} threads: eff_wall = t_wall(1) / "
              f"(n t_wall(n)); cpu_ratio = CPU(1) / CPU(n); python_fraction = CPU share outside mujoco.rollout, "
              f"amdahl = its bound; schedule_eff = T(1) / (n (T_python + makespans of the rollouts, timed one by "
              f"one, on the pool)); eff_cpu = schedule_eff x cpu_ratio (load-robust). Row `job`: the same "
              f"figures of one refinement job as the expert stage runs it (`refine_job`: CMA-ES from the neutral "
              f"start on throw {JOB_CONDITION.condition_id}, seed {JOB_SEED}, stopping at the first verified success, "
              f"its first {opts['job_budget']} rollouts; medians of {opts['job_repeats']} interleaved repeats), the "
              f"pipeline's workload, on which the efficiency target is compared; the batch rows show what one "
              f"batch's lone re-check costs. {verdict}.",
        rows=rows, report_dir=opts["report_dir"])


if __name__ == "__main__":
    main()
