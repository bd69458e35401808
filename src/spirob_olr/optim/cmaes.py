"""CMA-ES refinement with pycma's ask/tell interface (the paper's optimizer)."""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import cma
import numpy as np

from ..problem import Problem
from .base import BudgetedObjective, BudgetExhausted, RefineResult

__all__ = ["CMAESConfig", "refine_cmaes"]


@dataclass(frozen=True)
class CMAESConfig:
    """sigma0: initial step size in unit-box coordinates (C0 = I there);
    popsize: candidates per generation, all rolled out in one batch;
    stall_generations: restart (fresh seed) after this many generations
    without improving the run's best cost by 1e-3 (0 = never);
    restart_kick: where a restart starts. 0 restarts from x0; > 0 from the
    best point so far plus a Gaussian kick of this standard deviation per
    coordinate of the unit box (an iterated local search: it keeps what the
    earlier runs found instead of searching x0's basin again);
    restart_popsize_factor: each restart multiplies the population by this
    factor (1 keeps it; 2 is IPOP-CMA-ES, Auger & Hansen 2005, pycma's own
    restart default: a larger population smooths a rugged landscape)."""

    sigma0: float
    popsize: int
    stall_generations: int
    restart_kick: float
    restart_popsize_factor: float

    def __post_init__(self) -> None:
        if not 0 < self.sigma0 <= 1:
            raise ValueError(f"optimizer.sigma0 must lie in (0, 1], got {self.sigma0}")
        if int(self.popsize) != self.popsize or self.popsize < 2:
            raise ValueError(f"optimizer.popsize must be an integer >= 2, got {self.popsize}")
        if int(self.stall_generations) != self.stall_generations or self.stall_generations < 0:
            raise ValueError(f"optimizer.stall_generations must be an integer >= 0, got {self.stall_generations}")
        if not 0 <= self.restart_kick <= 1:
            raise ValueError(f"optimizer.restart_kick must lie in [0, 1], got {self.restart_kick}")
        if not (np.isfinite(self.restart_popsize_factor) and self.restart_popsize_factor >= 1):
            raise ValueError(f"optimizer.restart_popsize_factor must be finite and >= 1, "
                             f"got {self.restart_popsize_factor}")


def refine_cmaes(problem: Problem, x0: np.ndarray, budget: int, seed: int, config: CMAESConfig,
                 stop_on_success: bool = False, desc: str = "CMA-ES", judge_every: bool = True) -> RefineResult:
    """Minimize the problem's cost from ``x0`` (raw p, (d,)) with m0 = x0, C0 = I.

    ``x0`` may be (k, d) start candidates, best first (e.g. the k nearest experts): they are rolled out as
    the first batch, in order (so the rollouts to a success count the candidates before it), and m0 is the
    one of lowest cost; the start's outcome in the result is the best of the batch.
    Exactly ``budget`` rollouts at most, x0 included (pycma's own
    ``maxfevals`` can overshoot by a population, so the wrapper counts).
    With ``stop_on_success`` it stops at the first candidate that passes
    the success test; ``judge_every=False`` judges only the start and the
    final best (see :class:`BudgetedObjective`). A run that stops (pycma's own criteria) or stalls
    restarts with a fresh seed until the budget is spent, from x0 or, with
    ``config.restart_kick``, from a kicked copy of the best point so far.
    Deterministic for a given seed (pycma is seeded with ``seed + 1``
    because its seed 0 means "from the clock").
    """
    objective = BudgetedObjective(problem, budget, stop_on_success, desc, judge_every)
    starts = np.atleast_2d(objective.to_unit(np.asarray(x0, dtype=float)))
    generations = []
    try:
        z0 = starts[int(np.argmin(objective(starts)))]
        for restart in itertools.count():
            start = z0
            if restart and config.restart_kick:
                kick = np.random.default_rng([int(seed), restart]).normal(0.0, config.restart_kick, z0.shape)
                start = np.clip(objective.to_unit(objective.best_x) + kick, 0.0, 1.0)
            popsize = int(round(config.popsize * config.restart_popsize_factor ** restart))
            es = cma.CMAEvolutionStrategy(start, config.sigma0, {
                "popsize": popsize, "bounds": [0.0, 1.0], "seed": int(seed) + 1 + 7919 * restart,
                "verbose": -9, "maxfevals": np.inf, "tolfun": 0.0, "tolfunhist": 0.0,
                "tolflatfitness": 10**9, "tolstagnation": 10**9, "tolx": 1e-9,
            })
            run_best, stalled = np.inf, 0
            while not es.stop() and not (config.stall_generations and stalled >= config.stall_generations):
                candidates = es.ask()
                costs = objective(np.array(candidates))
                es.tell(candidates, costs.tolist())
                stalled = 0 if costs.min() < run_best - 1e-3 else stalled + 1
                run_best = min(run_best, float(costs.min()))
                generations.append({"evaluations": objective.evaluations, "best_cost": objective.best_cost,
                                    "generation_best": float(costs.min()), "sigma": float(es.sigma),
                                    "restart": restart})
    except BudgetExhausted:
        pass
    return objective.result(generations, n_start=len(starts))
