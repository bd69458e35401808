"""The per-condition jobs of the pipeline: a CMA-ES expert, and the NN-warm-started refinement.

Each job is a plain function of plain values (picklable for joblib and
dask) that builds its engine once per worker process and returns a
JSON-friendly record.
"""

from __future__ import annotations

import functools
import hashlib
import platform
import time
from typing import Any, Mapping, Optional, Sequence

import numpy as np

from ..actuation import neutral_p
from ..conditions import TaskCondition
from ..config import ProblemSpec
from ..optim.registry import refine, refiner_spec
from ..sim.cache import cached_engine

__all__ = ["refine_job", "condition_seed", "identity_seed", "machine_name"]


@functools.lru_cache(maxsize=1)
def machine_name() -> str:
    """The CPU model of this machine, as the OS reports it: a record names where it was computed, since another
    CPU's floating-point round-off can send a long search elsewhere (``benchmarks/reproducibility.py``)."""
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine() or "unknown"


def condition_seed(base_seed: int, set_index: int, index: int) -> int:
    """Optimizer seed of item ``index`` of set ``set_index`` (distinct, reproducible; the hardware trials)."""
    return int(base_seed) * 1_000_003 + 10_007 * int(set_index) + int(index)


def identity_seed(base_seed: int, stream: str, condition_id: str) -> int:
    """Optimizer seed (0 <= seed < 2**31) of a condition, from its identity, never from its position in a list.

    ``stream`` separates the uses of one condition (e.g. ``"experts/grasp"``, ``"refine/grasp"``), so that a
    condition refined alone, in a subset or in pieces gets the same seed as in the whole set.
    """
    blob = f"{int(base_seed)}/{stream}/{condition_id}".encode()
    return int.from_bytes(hashlib.sha256(blob).digest()[:4], "big") >> 1


def refine_job(spec: ProblemSpec, condition: dict, budget: int, seed: int, stop_on_success: bool,
               x0: Optional[Sequence[float]] = None, cost_overrides: Optional[Mapping[str, Any]] = None,
               method: str = "cmaes", method_options: Optional[Mapping[str, Any]] = None, *,
               nthread: int) -> dict:
    """One refiner (default CMA-ES) on one condition from ``x0``; returns its record.

    ``spec`` is the run's typed problem config (:func:`spirob_olr.config.problem_spec_from_cfg`, built once
    by the caller); the job parses no config. ``x0`` ((24,) raw p, or (k, 24) start candidates for CMA-ES, best
    first) defaults to the neutral start. ``method``
    names a refiner of ``spec.refiners`` (conf/refiner); every method gets the same start, budget (rollouts)
    and initial scale (``spec.sigma0``) and, where it batches, the same population size (its spec
    interpolates ``optimizer.popsize``); ``method_options`` are run-time options (e.g. WS-CMA-ES's source
    solutions). ``cost_overrides`` replace objective weights (the ablations). ``nthread`` (MuJoCo threads
    per rollout batch, ``parallel.nthread``) has no effect on the result. The record holds the condition,
    the kept p (first success when stopping there, else the best found) and the best p, the start point's
    outcome (for a warm start: the start executed directly; of k candidates: any of them, and the first alone),
    evaluations, evaluations to first
    success and wall time (s).
    """
    if cost_overrides:
        spec = spec.with_weights(cost_overrides)
    cond = TaskCondition.from_dict(condition)
    engine = cached_engine(spec.scene, int(nthread))
    problem = spec.problem(engine, cond)
    start = time.perf_counter()
    x_start = neutral_p() if x0 is None else np.asarray(x0, dtype=float)
    # stopping at the first success keeps that candidate; a full-budget run keeps the best found
    # (the paper's p^CMA) and judges only it
    res = refine(refiner_spec(spec.refiners, method), problem, x_start, int(budget), int(seed),
                 spec.sigma0, stop_on_success, judge_every=stop_on_success,
                 desc=cond.condition_id if method == "cmaes" else f"{method} {cond.condition_id}", name=method,
                 **dict(method_options or {}))
    wall = time.perf_counter() - start
    if stop_on_success:
        solution, success = (res.success_x if res.success else res.best_x), res.success
    else:
        solution, success = res.best_x, res.best_outcome["success"]
    # release figures of the kept solution (a deterministic re-run of a counted rollout)
    kept = problem.evaluate(solution[None], judge=False)
    return {
        "condition_id": cond.condition_id,
        "condition": cond.to_dict(),
        "xi": cond.xi.tolist(),
        "p": solution.tolist(),
        "best_p": res.best_x.tolist(),
        "best_cost": res.best_cost,
        "success": bool(success),
        "evaluations": res.evaluations,
        "evals_to_success": res.evals_to_success,
        "start_p": x_start.tolist(),
        "start_cost": res.start_cost,
        "start_success": res.start_success,
        "first_start_success": res.first_start_success,
        "start_candidates": 1 if x_start.ndim == 1 else len(x_start),
        "best_outcome": res.best_outcome,
        "outcome": {"success": bool(success), "release_speed_mps": float(kept.release_speed_mps[0]),
                    "direction_error_deg": float(kept.direction_error_deg[0]),
                    "hold_fraction": float(kept.hold_fraction[0]),
                    "cost": float(kept.cost[0])},
        "wall_time_s": wall,
        "budget": int(budget),
        "method": method,
        "seed": int(seed),
        "machine": machine_name(),
    }
