"""The per-condition jobs of the pipeline: a CMA-ES expert, and the NN-warm-started refinement.

Each job is a plain function of plain values (picklable for joblib and
dask) that builds its engine once per worker process and returns a
JSON-friendly record.
"""

from __future__ import annotations

import time
from typing import Any, Mapping, Optional, Sequence

import numpy as np

from ..actuation import neutral_p
from ..conditions import TaskCondition
from ..config import cmaes_from_cfg, problem_from_cfg, scene_from_cfg
from ..optim import refine_cmaes
from ..optim.registry import method_options as registry_options
from ..optim.registry import refine
from .parallel import cached_engine

__all__ = ["refine_job", "condition_seed", "result_key"]

RESULT_SECTIONS = ("robot", "object", "sim", "objective", "success", "actuation", "optimizer", "horizon_s")
"""Config sections that determine a per-condition result (they enter its fingerprint)."""


def result_key(cfg: Mapping[str, Any]) -> dict:
    return {k: cfg[k] for k in RESULT_SECTIONS}


def condition_seed(base_seed: int, set_index: int, index: int) -> int:
    """Optimizer seed of condition ``index`` of condition set ``set_index`` (distinct, reproducible)."""
    return int(base_seed) * 1_000_003 + 10_007 * int(set_index) + int(index)


def refine_job(cfg: Mapping[str, Any], condition: dict, budget: int, seed: int, stop_on_success: bool,
               x0: Optional[Sequence[float]] = None, cost_overrides: Optional[Mapping[str, Any]] = None,
               method: str = "cmaes", method_options: Optional[Mapping[str, Any]] = None) -> dict:
    """One refiner (default CMA-ES, configured by ``optimizer``) on one condition from ``x0``; returns its record.

    ``x0`` defaults to the neutral start. ``method`` names a refiner of
    :data:`spirob_olr.optim.REFINERS` other than CMA-ES (the baselines): it
    gets the same start, budget and initial scale (``optimizer.sigma0``) and,
    where it batches, the same population size; ``method_options`` are its own
    options (e.g. WS-CMA-ES's source solutions). ``cost_overrides`` replace
    objective weights (the ablations). The record
    holds the condition, the kept p (first success when stopping there,
    else the best found) and the best p, the start
    point's outcome (for a warm start: the NN prediction executed directly),
    evaluations, evaluations to first success and wall time.
    """
    if cost_overrides:
        cfg = {**cfg, "objective": {**cfg["objective"], **cost_overrides}}
    cond = TaskCondition.from_dict(condition)
    engine = cached_engine(scene_from_cfg(cfg), int(cfg["parallel"]["nthread"]))
    problem = problem_from_cfg(cfg, engine, cond)
    start = time.perf_counter()
    x_start = neutral_p() if x0 is None else np.asarray(x0, dtype=float)
    # stopping at the first success keeps that candidate; a full-budget run keeps the best found
    # (the paper's p^CMA) and judges only it
    if method == "cmaes":
        res = refine_cmaes(problem, x_start, int(budget), int(seed), cmaes_from_cfg(cfg), stop_on_success,
                           desc=cond.condition_id, judge_every=stop_on_success)
    else:
        options = dict(method_options or {})
        if "popsize" in registry_options(method):
            options.setdefault("popsize", int(cfg["optimizer"]["popsize"]))
        res = refine(method, problem, x_start, int(budget), int(seed), float(cfg["optimizer"]["sigma0"]),
                     stop_on_success, judge_every=stop_on_success, desc=f"{method} {cond.condition_id}", **options)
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
        "best_outcome": res.best_outcome,
        "outcome": {"success": bool(success), "release_speed_mps": float(kept.release_speed_mps[0]),
                    "direction_error_deg": float(kept.direction_error_deg[0]),
                    "hold_fraction": float(kept.hold_fraction[0]),
                    "cost": float(kept.cost[0])},
        "wall_time_s": wall,
        "budget": int(budget),
        "method": method,
        "seed": int(seed),
    }
