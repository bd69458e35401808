"""Baseline refiners and ablations (paper Tables II and III) on the first test conditions of a setting.

Every baseline gets what CMA-ES + NN gets: the same test conditions, the same
start (the NN prediction), budget, initial scale and paired optimizer seeds, so
only the refiner differs. ``mlp_cmaes`` (:data:`PAPER_METHOD`) is the paper's
CMA-ES + NN itself (CMA-ES from the MLP's p_hat); the ``refine_nn`` stage runs
it on every test condition of every setting, a headline row beside
``refine_eval``'s default start (``model.start``). Two starts
beyond the paper: ``nearest_cmaes`` (the nearest training condition's expert
p, then CMA-ES) and ``ws_cmaes`` (WS-CMA-ES warm-started from the expert
solutions).

Ablations (grasp): ``no_wrap`` (w_wrap = 0) and ``no_gap`` (w_gap = 0)
refine the ablated cost from the warm start ``profile.ablations.cost_start``
(the paper's: the MLP) and are judged by the same success test; ``no_nn`` starts CMA-ES from a seeded
uniform point of the search box; ``nearest_start`` and ``nearest_mirror_start``
start it from that warm start of the trained model directory
(``pipeline.warmstart``), whatever ``model.start`` is. The MLP-start row of
Table III is ``refine_nn``'s.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any, Callable, Mapping, Optional, Sequence

import numpy as np

from ..conditions import TaskCondition
from ..config import ProblemSpec
from ..learn.nearest import nearest_expert
from .refine import refine_conditions, refine_seed

if TYPE_CHECKING:  # the model needs torch; validating a config (pipeline.checks) imports this module
    from .warmstart import WarmStart

__all__ = ["BASELINES", "PAPER_METHOD", "ABLATIONS", "START_ABLATIONS", "run_baseline", "run_ablation",
           "random_starts"]

PAPER_METHOD = "mlp_cmaes"
"""The paper's CMA-ES + NN: the ``refine_nn`` stage, on every test condition (not a ``profile.baselines`` entry)."""
BASELINES = ("de", "spsa", "turbo", "nelder_mead", "ws_cmaes", "nearest_cmaes", PAPER_METHOD)
ABLATIONS = {"no_wrap": {"w_wrap": 0.0}, "no_gap": {"w_gap": 0.0}, "no_nn": {},
             "nearest_start": {}, "nearest_mirror_start": {}}
"""Ablation name -> objective weight overrides."""
START_ABLATIONS = {"no_nn": "random", "nearest_start": "nearest", "nearest_mirror_start": "nearest_mirror"}
"""Ablations that change the start only: name -> the start kind (``random``, or a WarmStart kind)."""


def run_baseline(cfg: Mapping[str, Any], spec: ProblemSpec, setting: str, method: str,
                 conditions: Sequence[TaskCondition], nn_starts: np.ndarray, experts: Sequence[dict], out_dir: Path,
                 on_record: Optional[Callable[[dict], None]] = None) -> list[dict]:
    """Refine ``conditions`` of ``setting`` with baseline ``method`` (one of :data:`BASELINES`), resumable.

    spec: the run's problem config (built by the caller from ``cfg``); nn_starts: (n, 24) the NN
    predictions (the start of every method but nearest_cmaes); experts: expert records of every setting (xi, p,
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
    elif method == PAPER_METHOD:
        refiner = "cmaes"
    elif method == "ws_cmaes":  # source solutions: the experts of this setting (same tau, direction, v_min)
        same = np.all(np.isclose(xi_train[:, 2:], conditions[0].xi[2:]), axis=1)
        if not same.any():
            raise ValueError(f"ws_cmaes on {setting}: no expert of this setting among the {len(experts)} given")
        options = {"source_x": p_train[same].tolist(),
                   "source_costs": [float(r["best_cost"]) for r, s in zip(experts, same) if s]}
    return refine_conditions(cfg, spec, conditions, starts, out_dir, setting, on_record=on_record, method=refiner,
                             method_options=options, label=method)


def random_starts(cfg: Mapping[str, Any], spec: ProblemSpec, setting: str,
                  conditions: Sequence[TaskCondition]) -> np.ndarray:
    """(n, 24) seeded uniform points of the search box ``spec.bounds`` (the no-NN ablation's starts), one per
    condition.

    Seeded by each condition's identity (its refinement seed), so a condition's start does not depend on
    which other conditions are run.
    """
    seeds = [refine_seed(cfg, setting, c.condition_id) for c in conditions]
    return np.stack([np.random.default_rng(s).uniform(spec.bounds.lower, spec.bounds.upper) for s in seeds])


def run_ablation(cfg: Mapping[str, Any], spec: ProblemSpec, setting: str, name: str,
                 conditions: Sequence[TaskCondition], nn_starts: np.ndarray, out_dir: Path,
                 on_record: Optional[Callable[[dict], None]] = None,
                 warm_start: Optional[WarmStart] = None) -> list[dict]:
    """CMA-ES on ``conditions`` under ablation ``name`` (one of :data:`ABLATIONS`), resumable.

    spec: the run's problem config (built by the caller from ``cfg``; the ablation's weights replace
    its own); nn_starts: (n, 24) the start of the cost ablations (``profile.ablations.cost_start``) of the conditions;
    warm_start: the trained warm start, needed by the start ablations other than ``no_nn``.
    """
    if name not in ABLATIONS:
        raise ValueError(f"unknown ablation {name!r}; known: {list(ABLATIONS)}")
    kind = START_ABLATIONS.get(name)
    if kind == "random":
        starts = random_starts(cfg, spec, setting, conditions)
    elif kind is not None:
        if warm_start is None:
            raise ValueError(f"ablation {name!r} starts from the {kind!r} warm start: pass warm_start")
        starts = warm_start.propose(conditions, kind)
    else:
        starts = nn_starts
    return refine_conditions(cfg, spec, conditions, starts, out_dir, setting, cost_overrides=ABLATIONS[name],
                             on_record=on_record)
