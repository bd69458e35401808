"""Baseline refiners and ablations (paper Tables II and III) on the first test conditions of a setting.

Every baseline gets what CMA-ES + NN gets in ``refine_eval``: the same test
conditions, the same start (the NN prediction), budget, initial scale and
paired optimizer seeds, so only the refiner differs. Two starts beyond the
paper: ``nearest_cmaes`` (the nearest training condition's expert p, then
CMA-ES) and ``ws_cmaes`` (WS-CMA-ES warm-started from the expert solutions).

Ablations (grasp): ``no_wrap`` (w_wrap = 0) and ``no_gap`` (w_gap = 0)
refine the ablated cost from the NN start and are judged by the same success
test; ``no_nn`` starts CMA-ES from a seeded uniform point of the search box.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Callable, Mapping, Optional, Sequence

import numpy as np

from ..conditions import TaskCondition
from ..config import bounds_from_cfg
from ..learn.nearest import nearest_expert
from .refine import refine_conditions, refine_seed

__all__ = ["BASELINES", "ABLATIONS", "run_baseline", "run_ablation", "random_starts"]

BASELINES = ("de", "spsa", "turbo", "nelder_mead", "ws_cmaes", "nearest_cmaes")
ABLATIONS = {"no_wrap": {"w_wrap": 0.0}, "no_gap": {"w_gap": 0.0}, "no_nn": {}}


def run_baseline(cfg: Mapping[str, Any], setting: str, method: str, conditions: Sequence[TaskCondition],
                 nn_starts: np.ndarray, experts: Sequence[dict], out_dir: Path,
                 on_record: Optional[Callable[[dict], None]] = None) -> list[dict]:
    """Refine ``conditions`` of ``setting`` with baseline ``method`` (one of :data:`BASELINES`), resumable.

    nn_starts: (n, 24) the NN predictions (the start of every method but
    nearest_cmaes); experts: expert records of every setting (xi, p,
    best_cost), the training data of the NN.
    """
    if method not in BASELINES:
        raise ValueError(f"unknown baseline {method!r}; known: {list(BASELINES)}")
    xi_train = np.array([r["xi"] for r in experts])
    p_train = np.array([r["p"] for r in experts])
    starts, refiner, options = np.asarray(nn_starts, dtype=float), method, {}
    if method == "nearest_cmaes":
        starts = nearest_expert(xi_train, p_train, np.stack([c.xi for c in conditions]))
        refiner = "cmaes"
    elif method == "ws_cmaes":  # source solutions: the experts of this setting (same tau, direction, v_min)
        same = np.all(np.isclose(xi_train[:, 2:], conditions[0].xi[2:]), axis=1)
        if not same.any():
            raise ValueError(f"ws_cmaes on {setting}: no expert of this setting among the {len(experts)} given")
        options = {"source_x": p_train[same].tolist(),
                   "source_costs": [float(r["best_cost"]) for r, s in zip(experts, same) if s]}
    return refine_conditions(cfg, conditions, starts, out_dir, setting, on_record=on_record, method=refiner,
                             method_options=options)


def random_starts(cfg: Mapping[str, Any], setting: str, conditions: Sequence[TaskCondition]) -> np.ndarray:
    """(n, 24) seeded uniform points of the search box (the no-NN ablation's starts), one per condition.

    Seeded by each condition's identity (its refinement seed), so a condition's start does not depend on
    which other conditions are run.
    """
    bounds = bounds_from_cfg(cfg)
    seeds = [refine_seed(cfg, setting, c.condition_id) for c in conditions]
    return np.stack([np.random.default_rng(s).uniform(bounds.lower, bounds.upper) for s in seeds])


def run_ablation(cfg: Mapping[str, Any], setting: str, name: str, conditions: Sequence[TaskCondition],
                 nn_starts: np.ndarray, out_dir: Path,
                 on_record: Optional[Callable[[dict], None]] = None) -> list[dict]:
    """CMA-ES on ``conditions`` under ablation ``name`` (one of :data:`ABLATIONS`), resumable."""
    if name not in ABLATIONS:
        raise ValueError(f"unknown ablation {name!r}; known: {list(ABLATIONS)}")
    starts = random_starts(cfg, setting, conditions) if name == "no_nn" else nn_starts
    return refine_conditions(cfg, conditions, starts, out_dir, setting, cost_overrides=ABLATIONS[name],
                             on_record=on_record)
