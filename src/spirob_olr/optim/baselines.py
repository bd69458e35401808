"""Baseline refiners behind the same interface as CMA-ES (the paper's DE, SPSA and Nelder-Mead).

Every method starts from the same point, searches the same unit box, spends
the same budget counted the same way (the start point is evaluation 1) and
maps the same initial scale to its own knob: DE's initial population spread,
Nelder-Mead's simplex size, SPSA's perturbation size c. ``judge_every=False``
judges only the start and the final best, as for CMA-ES (see
:class:`BudgetedObjective`). ``optim.registry.refine`` calls all of them
with one signature.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import differential_evolution, minimize

from ..problem import Problem
from .base import BudgetedObjective, BudgetExhausted, RefineResult

__all__ = ["refine_de", "refine_nelder_mead", "refine_spsa", "refine_ws_cmaes"]


def _check_scale(scale: float) -> None:
    if not 0 < scale <= 1:
        raise ValueError(f"optimizer scale must lie in (0, 1] (unit-box coordinates), got {scale}")


def refine_de(problem: Problem, x0: np.ndarray, budget: int, seed: int, scale: float = 0.2, popsize: int = 16,
              stop_on_success: bool = False, desc: str = "DE", judge_every: bool = True) -> RefineResult:
    """scipy's differential evolution, vectorized (one generation = one batched rollout).

    The initial population is x0 plus ``popsize - 1`` points drawn from
    N(x0, scale^2 I) clipped to the box; ``polish=False``; the budget is
    enforced by the objective wrapper (scipy has no strict cap).
    """
    _check_scale(scale)
    objective = BudgetedObjective(problem, budget, stop_on_success, desc, judge_every)
    z0 = objective.to_unit(np.asarray(x0, dtype=float))
    rng = np.random.default_rng(seed)
    init = np.clip(z0 + scale * rng.standard_normal((max(5, popsize) - 1, z0.size)), 0.0, 1.0)
    try:
        differential_evolution(lambda z: objective(z.T), bounds=[(0.0, 1.0)] * z0.size,
                               init=np.vstack([z0, init]), vectorized=True, updating="deferred", polish=False,
                               maxiter=10**9, tol=0.0, atol=0.0, rng=np.random.default_rng(seed + 1))
    except BudgetExhausted:
        pass
    return objective.result([])


def refine_nelder_mead(problem: Problem, x0: np.ndarray, budget: int, seed: int, scale: float = 0.2,
                       stop_on_success: bool = False, desc: str = "Nelder-Mead",
                       judge_every: bool = True) -> RefineResult:
    """scipy's bounded, adaptive Nelder-Mead; the initial simplex is x0 and x0 +- scale e_i inside the box.

    Sequential by nature (one rollout per call). ``seed`` is unused (the method is deterministic).
    """
    _check_scale(scale)
    objective = BudgetedObjective(problem, budget, stop_on_success, desc, judge_every)
    z0 = objective.to_unit(np.asarray(x0, dtype=float))
    steps = np.where(z0 + scale <= 1.0, scale, -scale)
    simplex = np.vstack([z0, z0 + np.diag(steps)])
    try:
        minimize(lambda z: float(objective(z[None])[0]), z0, method="Nelder-Mead", bounds=[(0.0, 1.0)] * z0.size,
                 options={"initial_simplex": simplex, "maxfev": budget, "maxiter": 10**9, "xatol": 0.0,
                          "fatol": 0.0, "adaptive": True})
    except BudgetExhausted:
        pass
    return objective.result([])


def refine_spsa(problem: Problem, x0: np.ndarray, budget: int, seed: int, scale: float = 0.2,
                stop_on_success: bool = False, desc: str = "SPSA", alpha: float = 0.602,
                gamma: float = 0.101, judge_every: bool = True) -> RefineResult:
    """Simultaneous perturbation stochastic approximation with Spall's standard gains.

    a_k = a / (k + 1 + A)^alpha, c_k = c / (k + 1)^gamma with c = scale,
    A = 10 % of the expected iterations, and ``a`` set from the first
    gradient estimate so that the first step moves each coordinate by
    ``scale / 10`` (larger first steps oscillated on a 24-D sphere).
    Each iteration rolls out the iterate x, x + c_k Delta and x - c_k Delta
    (Rademacher Delta) as one batch of three: the iterate's own rollout is
    what records SPSA's progress (the perturbed points are a full c_k away).
    """
    _check_scale(scale)
    objective = BudgetedObjective(problem, budget, stop_on_success, desc, judge_every)
    z = objective.to_unit(np.asarray(x0, dtype=float))
    rng = np.random.default_rng(seed)
    iterations = max(1, budget // 3)
    big_a = 0.1 * iterations
    a = None
    try:
        for k in range(iterations + 1):
            c_k = scale / (k + 1) ** gamma
            delta = rng.choice([-1.0, 1.0], size=z.size)
            _, f_plus, f_minus = objective(np.clip(np.stack([z, z + c_k * delta, z - c_k * delta]), 0.0, 1.0))
            grad = (f_plus - f_minus) / (2.0 * c_k) * delta
            if a is None:
                norm = np.abs(grad).max()
                a = 0.1 * scale * (big_a + 1) ** alpha / norm if norm > 0 else scale
            z = np.clip(z - a / (k + 1 + big_a) ** alpha * grad, 0.0, 1.0)
    except BudgetExhausted:
        pass
    return objective.result([])


def refine_ws_cmaes(problem: Problem, x0: np.ndarray, budget: int, seed: int, source_x: np.ndarray,
                    source_costs: np.ndarray, popsize: int = 16, gamma: float = 0.1, alpha: float = 0.1,
                    stop_on_success: bool = False, desc: str = "WS-CMA-ES", judge_every: bool = True) -> RefineResult:
    """Warm-starting CMA-ES (Nomura et al. 2021, the ``cmaes`` package) from earlier tasks' solutions.

    The initial mean, step size and covariance come from the best ``gamma``
    fraction of ``source_x`` ((n, d) raw p, e.g. the expert dataset) with
    their ``source_costs`` ((n,)), instead of the NN prediction. ``x0`` is
    still rolled out first (evaluation 1), so every method's record starts
    from the same point; each population is one batched rollout.
    """
    from cmaes import CMA, get_warm_start_mgd

    objective = BudgetedObjective(problem, budget, stop_on_success, desc, judge_every)
    sources = objective.to_unit(np.asarray(source_x, dtype=float))
    mean, sigma, cov = get_warm_start_mgd(list(zip(sources, np.asarray(source_costs, dtype=float))), gamma, alpha)
    es = CMA(mean=np.clip(mean, 0.0, 1.0), sigma=sigma, cov=cov, bounds=np.tile([0.0, 1.0], (sources.shape[1], 1)),
             seed=int(seed), population_size=int(popsize))
    try:
        objective(objective.to_unit(np.asarray(x0, dtype=float))[None])
        while not es.should_stop():
            candidates = np.array([es.ask() for _ in range(es.population_size)])
            costs = objective(candidates)
            es.tell(list(zip(candidates, costs)))
    except BudgetExhausted:
        pass
    return objective.result([])
