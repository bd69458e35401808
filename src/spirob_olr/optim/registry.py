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

Each method is config: ``conf/refiner/<method>.yaml`` holds the ``_target_`` that Hydra instantiates
(``_partial_``) and the method's options; ``conf/config.yaml`` composes them all under ``refiners``
(params.yaml), so CMA-ES is built like every other method and its values (and the population of de,
turbo and ws_cmaes) interpolate ``optimizer``. Callers hand a spec in (``cfg["refiners"][method]``, see
:func:`refiner_spec`); keyword arguments of :func:`refine` override its options, and run-time data
(WS-CMA-ES's ``source_x`` (n, d) raw p and ``source_costs`` (n,)) is passed there too.
``spirob-olr solve refiner=de`` picks one for a solve.
"""

from __future__ import annotations

import inspect
from collections.abc import Mapping
from typing import Any

import numpy as np
from hydra.utils import get_method, instantiate

from ..problem import Problem
from .base import RefineResult
from .baselines import _check_scale, refine_ws_cmaes
from .cmaes import CMAESConfig, refine_cmaes

__all__ = ["refiner_spec", "method_options", "refine", "cmaes_refiner", "ws_cmaes_refiner"]

COMMON = ("problem", "x0", "budget", "seed", "scale", "stop_on_success", "judge_every", "desc")


def cmaes_refiner(problem: Problem, x0: np.ndarray, budget: int, seed: int, *, scale: float, popsize: int,
                  stall_generations: int, restart_kick: float, restart_popsize_factor: float,
                  stop_on_success: bool = False, judge_every: bool = True, desc: str = "CMA-ES") -> RefineResult:
    """CMA-ES with sigma0 = ``scale`` (:class:`~spirob_olr.optim.cmaes.CMAESConfig` for the other options)."""
    config = CMAESConfig(sigma0=scale, popsize=popsize, stall_generations=stall_generations, restart_kick=restart_kick,
                         restart_popsize_factor=restart_popsize_factor)
    return refine_cmaes(problem, x0, budget, seed, config, stop_on_success, desc, judge_every)


def ws_cmaes_refiner(problem: Problem, x0: np.ndarray, budget: int, seed: int, *, scale: float, source_x: np.ndarray,
                     source_costs: np.ndarray, popsize: int, gamma: float, alpha: float, stop_on_success: bool = False,
                     judge_every: bool = True, desc: str = "WS-CMA-ES") -> RefineResult:
    """WS-CMA-ES; ``scale`` is validated by :func:`refine` but not used (the sources set the first steps)."""
    return refine_ws_cmaes(problem, x0, budget, seed, source_x=source_x, source_costs=source_costs, popsize=popsize,
                           gamma=gamma, alpha=alpha, stop_on_success=stop_on_success, desc=desc,
                           judge_every=judge_every)


def refiner_spec(refiners: Mapping[str, Mapping[str, Any]], method: str) -> Mapping[str, Any]:
    """The spec of ``method`` among ``refiners`` (``cfg["refiners"]``); ValueError naming it and the known ones."""
    if method not in refiners:
        raise ValueError(f"unknown optimizer method {method!r}; known: {', '.join(sorted(refiners))}")
    return refiners[method]


def _accepted(spec: Mapping[str, Any], given: Mapping[str, Any] = ()) -> dict[str, bool]:
    """The options the ``_target_`` of ``spec`` accepts beyond the common arguments: name -> required (set
    neither in ``spec`` nor in ``given``, and without a default)."""
    params = inspect.signature(get_method(spec["_target_"])).parameters
    return {n: p.default is inspect.Parameter.empty and n not in spec and n not in given
            for n, p in params.items() if n not in COMMON}


def method_options(spec: Mapping[str, Any]) -> dict[str, bool]:
    """The options the refiner ``spec`` accepts beyond the common arguments: name -> required (not set in it)."""
    return _accepted(spec)


def refine(spec: Mapping[str, Any], problem: Problem, x0: np.ndarray, budget: int, seed: int, scale: float,
           stop_on_success: bool, judge_every: bool = True, desc: str = "", name: str = "",
           **options) -> RefineResult:
    """Refine from ``x0`` ((d,) raw p) with the refiner ``spec`` (a ``conf/refiner`` node: ``_target_``,
    ``_partial_``, options; e.g. ``refiner_spec(cfg["refiners"], "de")``). CMA-ES also takes (k, d) start
    candidates, evaluated as its first batch; a (1, d) x0 is one start for every method.

    Args:
        budget: rollouts at most, x0 included (evaluation 1).
        seed: the run's seed (same seed, same run).
        scale: initial step in unit-box coordinates, in (0, 1]; how each
            method uses it is tabled in this module's docstring.
        stop_on_success: stop at the first candidate passing the success test.
        judge_every: False judges only the start and the final best.
        desc: progress-bar label (default: the method's).
        name: the method's name in error messages (default: the ``_target_``).
        options: the method's own options, over the spec's values; unknown or missing ones raise ValueError
            naming them.
    """
    name = name or spec["_target_"]
    accepted = _accepted(spec, options)
    unknown = sorted(set(options) - set(accepted))
    if unknown:
        raise ValueError(f"optimizer method {name!r} got unknown option(s) {', '.join(unknown)}; "
                         f"it accepts: {', '.join(accepted) or 'none'}")
    missing = [n for n, required in accepted.items() if required]
    if missing:
        raise ValueError(f"optimizer method {name!r} needs option(s) {', '.join(missing)}")
    _check_scale(scale)
    x0 = np.asarray(x0, dtype=float)
    if x0.ndim == 2 and len(x0) == 1:
        x0 = x0[0]
    if x0.ndim != 1 and get_method(spec["_target_"]) is not cmaes_refiner:
        raise ValueError(f"optimizer method {name!r} starts from one x0, got start candidates of shape {x0.shape} "
                         f"(model.start_candidates > 1 is for CMA-ES)")
    # the configured options through instantiate (a functools.partial of the target); the given ones, arrays
    # included (OmegaConf, which instantiate uses, holds no arrays), at the call
    refiner = instantiate({k: v for k, v in spec.items() if k not in options})
    return refiner(problem, x0, budget, seed, scale=scale, stop_on_success=stop_on_success, judge_every=judge_every,
                   **({"desc": desc} if desc else {}), **options)
