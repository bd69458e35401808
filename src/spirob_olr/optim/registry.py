"""Every refiner by name behind one signature: :func:`refine` (method, problem, x0, budget, seed, scale, ...).

All methods search the unit box of the parameter box, start from the same
x0, which is always evaluation 1, and spend at most ``budget`` rollouts,
counted by the same :class:`~spirob_olr.optim.base.BudgetedObjective`
(a batch that would overshoot is truncated, so the count is exact; with
``stop_on_success`` a run ends with the batch that holds the first success).
The common initial ``scale`` (unit-box coordinates, in (0, 1]) sets each
method's own step knob; the budget is spent in each method's own batches:

- cmaes: sigma0 = scale (m0 = x0, C0 = I). x0 alone, then generations of
  ``popsize``; restarts from x0 when pycma stops or stalls.
- de: the initial population is x0 and max(5, popsize) - 1 draws of
  N(x0, scale^2 I), clipped to the box. One batch per generation, x0 first.
- nelder_mead: the initial simplex is x0 and x0 +- scale e_i. One rollout
  per step (sequential).
- spsa: perturbation c = scale (c_k = c / (k + 1)^gamma); the first step
  moves the largest coordinate by scale / 10. Batches of three: the
  iterate and iterate +- c_k Delta.
- turbo: the first trust region has side 2 * scale (x0 +- scale), weighted
  by the GP lengthscales afterwards. x0 alone, ``popsize`` Sobol points in
  the first TR, then batches of ``popsize``; restarts at x0.
- ws_cmaes: scale is validated but not used (mean, step and covariance come from the
  best ``gamma`` fraction of ``source_x``). x0 alone, then generations of
  ``popsize``; ends early if the cmaes package's stop criteria fire.

Method options (keyword arguments of :func:`refine` beyond the common ones):

- cmaes: ``popsize`` (16), ``stall_generations`` (0 = never restart on a stall), ``restart_kick``
  (0 = restart from x0), ``restart_popsize_factor`` (1; 2 = IPOP); see :class:`~spirob_olr.optim.cmaes.CMAESConfig`
- de: ``popsize`` (16)
- nelder_mead: none (``seed`` is unused: the method is deterministic)
- spsa: ``alpha`` (0.602), ``gamma`` (0.101): Spall's gain exponents
- turbo: ``popsize`` (16), ``n_candidates``, ``max_train``, ``success_tolerance``, ``failure_tolerance``,
  ``length_min``, ``length_max`` (see :func:`~spirob_olr.optim.turbo.refine_turbo`)
- ws_cmaes: ``source_x`` ((n, d) raw p of earlier tasks' solutions, e.g. the experts) and ``source_costs``
  ((n,)) are required; ``popsize`` (16), ``gamma`` (0.1), ``alpha`` (0.1)
"""

from __future__ import annotations

import inspect
from collections.abc import Callable

import numpy as np

from ..problem import Problem
from .base import RefineResult
from .baselines import _check_scale, refine_de, refine_nelder_mead, refine_spsa, refine_ws_cmaes
from .cmaes import CMAESConfig, refine_cmaes
from .turbo import refine_turbo

__all__ = ["REFINERS", "check_method", "method_options", "refine"]

COMMON = ("problem", "x0", "budget", "seed", "scale", "stop_on_success", "judge_every", "desc")


def _cmaes(problem, x0, budget, seed, scale, stop_on_success, judge_every, desc, *, popsize: int = 16,
           stall_generations: int = 0, restart_kick: float = 0.0, restart_popsize_factor: float = 1.0) -> RefineResult:
    config = CMAESConfig(sigma0=scale, popsize=popsize, stall_generations=stall_generations, restart_kick=restart_kick,
                         restart_popsize_factor=restart_popsize_factor)
    return refine_cmaes(problem, x0, budget, seed, config=config, stop_on_success=stop_on_success,
                        desc=desc or "CMA-ES", judge_every=judge_every)


def _de(problem, x0, budget, seed, scale, stop_on_success, judge_every, desc, *, popsize: int = 16) -> RefineResult:
    return refine_de(problem, x0, budget, seed, scale=scale, popsize=popsize, stop_on_success=stop_on_success,
                     desc=desc or "DE", judge_every=judge_every)


def _nelder_mead(problem, x0, budget, seed, scale, stop_on_success, judge_every, desc) -> RefineResult:
    return refine_nelder_mead(problem, x0, budget, seed, scale=scale, stop_on_success=stop_on_success,
                              desc=desc or "Nelder-Mead", judge_every=judge_every)


def _spsa(problem, x0, budget, seed, scale, stop_on_success, judge_every, desc, *, alpha: float = 0.602,
          gamma: float = 0.101) -> RefineResult:
    return refine_spsa(problem, x0, budget, seed, scale=scale, stop_on_success=stop_on_success, desc=desc or "SPSA",
                       alpha=alpha, gamma=gamma, judge_every=judge_every)


def _turbo(problem, x0, budget, seed, scale, stop_on_success, judge_every, desc, **options) -> RefineResult:
    return refine_turbo(problem, x0, budget, seed, scale=scale, stop_on_success=stop_on_success, desc=desc or "TuRBO-1",
                        judge_every=judge_every, **options)


# refine_turbo's own keywords are the adapter's options (one place to keep them)
_turbo.__signature__ = inspect.Signature(
    [inspect.Parameter(n, inspect.Parameter.POSITIONAL_OR_KEYWORD) for n in COMMON]
    + [p.replace(kind=inspect.Parameter.KEYWORD_ONLY) for n, p in inspect.signature(refine_turbo).parameters.items()
       if n not in COMMON])


def _ws_cmaes(problem, x0, budget, seed, scale, stop_on_success, judge_every, desc, *, source_x: np.ndarray,
              source_costs: np.ndarray, popsize: int = 16, gamma: float = 0.1, alpha: float = 0.1) -> RefineResult:
    return refine_ws_cmaes(problem, x0, budget, seed, source_x=source_x, source_costs=source_costs, popsize=popsize,
                           gamma=gamma, alpha=alpha, stop_on_success=stop_on_success, desc=desc or "WS-CMA-ES",
                           judge_every=judge_every)


REFINERS: dict[str, Callable[..., RefineResult]] = {
    "cmaes": _cmaes,
    "de": _de,
    "nelder_mead": _nelder_mead,
    "spsa": _spsa,
    "turbo": _turbo,
    "ws_cmaes": _ws_cmaes,
}
"""Name -> adapter ``(problem, x0, budget, seed, scale, stop_on_success, judge_every, desc, **options)``."""


def check_method(method: str) -> None:
    """ValueError naming ``method`` and the known ones unless it is a key of :data:`REFINERS`."""
    if method not in REFINERS:
        raise ValueError(f"unknown optimizer method {method!r}; known: {', '.join(sorted(REFINERS))}")


def method_options(method: str) -> dict[str, bool]:
    """The options ``method`` accepts beyond the common arguments: name -> required (no default)."""
    check_method(method)
    params = inspect.signature(REFINERS[method]).parameters
    return {n: p.default is inspect.Parameter.empty for n, p in params.items() if n not in COMMON}


def _check_options(method: str, options: dict) -> None:
    accepted = method_options(method)
    unknown = sorted(set(options) - set(accepted))
    if unknown:
        raise ValueError(f"optimizer method {method!r} got unknown option(s) {', '.join(unknown)}; "
                         f"it accepts: {', '.join(accepted) or 'none'}")
    missing = [n for n, required in accepted.items() if required and n not in options]
    if missing:
        raise ValueError(f"optimizer method {method!r} needs option(s) {', '.join(missing)}")


def refine(method: str, problem: Problem, x0: np.ndarray, budget: int, seed: int, scale: float,
           stop_on_success: bool, judge_every: bool = True, desc: str = "", **method_options) -> RefineResult:
    """Refine from ``x0`` ((d,) raw p) with the refiner named ``method`` (a key of :data:`REFINERS`).

    Args:
        budget: rollouts at most, x0 included (evaluation 1).
        seed: the run's seed (same seed, same run).
        scale: initial step in unit-box coordinates, in (0, 1]; how each
            method uses it is tabled in this module's docstring.
        stop_on_success: stop at the first candidate passing the success test.
        judge_every: False judges only the start and the final best.
        desc: progress-bar label (default: the method's name).
        method_options: the method's own options (module docstring);
            unknown or missing ones raise ValueError naming them.
    """
    check_method(method)
    _check_scale(scale)
    _check_options(method, method_options)
    return REFINERS[method](problem, x0, budget, seed, scale, stop_on_success, judge_every, desc, **method_options)
