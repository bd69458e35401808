"""CMA-ES refinement with pycma's ask/tell interface (the paper's optimizer)."""

from __future__ import annotations

from dataclasses import dataclass

import cma
import numpy as np

from ..problem import Problem
from .base import BudgetedObjective, BudgetExhausted, RefineResult

__all__ = ["CMAESConfig", "refine_cmaes"]


@dataclass(frozen=True)
class CMAESConfig:
    """sigma0: initial step size in unit-box coordinates (C0 = I there);
    popsize: candidates per generation, all rolled out in one batch."""

    sigma0: float = 0.15
    popsize: int = 16

    def __post_init__(self) -> None:
        if not 0 < self.sigma0 <= 1:
            raise ValueError(f"optimizer.sigma0 must lie in (0, 1], got {self.sigma0}")
        if int(self.popsize) != self.popsize or self.popsize < 2:
            raise ValueError(f"optimizer.popsize must be an integer >= 2, got {self.popsize}")


def refine_cmaes(problem: Problem, x0: np.ndarray, budget: int, seed: int, config: CMAESConfig = CMAESConfig(),
                 stop_on_success: bool = False, desc: str = "CMA-ES") -> RefineResult:
    """Minimize the problem's cost from ``x0`` (raw p, (d,)) with m0 = x0, C0 = I.

    Exactly ``budget`` rollouts at most, x0 included (pycma's own
    ``maxfevals`` can overshoot by a population, so the wrapper counts).
    With ``stop_on_success`` it stops at the first candidate that passes
    the success test. Deterministic for a given seed (pycma is seeded with
    ``seed + 1`` because its seed 0 means "from the clock").
    """
    objective = BudgetedObjective(problem, budget, stop_on_success, desc)
    z0 = objective.to_unit(np.asarray(x0, dtype=float))
    generations = []
    try:
        objective(z0[None])
        es = cma.CMAEvolutionStrategy(z0, config.sigma0, {
            "popsize": int(config.popsize), "bounds": [0.0, 1.0], "seed": int(seed) + 1, "verbose": -9,
            "maxfevals": np.inf, "tolfun": 0.0, "tolfunhist": 0.0, "tolflatfitness": 10**9,
            "tolstagnation": 10**9, "tolx": 1e-9,
        })
        while not es.stop():
            candidates = es.ask()
            costs = objective(np.array(candidates))
            es.tell(candidates, costs.tolist())
            generations.append({"evaluations": objective.evaluations, "best_cost": objective.best_cost,
                                "generation_best": float(np.min(costs)), "sigma": float(es.sigma)})
    except BudgetExhausted:
        pass
    return objective.result(generations)
