"""Refiners behind one interface (see base.py): CMA-ES (the paper's), the DE, Nelder-Mead, SPSA and TuRBO-1
baselines, and WS-CMA-ES (warm start from earlier tasks' solutions); ``refine(spec, ...)`` calls any of them
from its config (conf/refiner) with one signature (registry.py)."""

from .base import BudgetedObjective, BudgetExhausted, RefineResult
from .baselines import refine_de, refine_nelder_mead, refine_spsa, refine_ws_cmaes
from .cmaes import CMAESConfig, refine_cmaes
from .registry import method_options, refine, refiner_spec
from .turbo import refine_turbo

__all__ = ["BudgetExhausted", "BudgetedObjective", "CMAESConfig", "RefineResult", "refiner_spec",
           "method_options", "refine", "refine_cmaes", "refine_de", "refine_nelder_mead", "refine_spsa",
           "refine_turbo", "refine_ws_cmaes"]
