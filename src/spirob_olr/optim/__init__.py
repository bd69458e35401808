"""Refiners behind one interface (see base.py): CMA-ES (the paper's), the DE, Nelder-Mead, SPSA and TuRBO-1
baselines, and WS-CMA-ES (warm start from earlier tasks' solutions); ``refine(method, ...)`` calls any of them
by name with one signature (registry.py)."""

from .base import BudgetedObjective, BudgetExhausted, RefineResult
from .baselines import refine_de, refine_nelder_mead, refine_spsa, refine_ws_cmaes
from .cmaes import CMAESConfig, refine_cmaes
from .registry import REFINERS, check_method, method_options, refine
from .turbo import refine_turbo

__all__ = ["REFINERS", "BudgetExhausted", "BudgetedObjective", "CMAESConfig", "RefineResult", "check_method",
           "method_options", "refine", "refine_cmaes", "refine_de", "refine_nelder_mead", "refine_spsa",
           "refine_turbo", "refine_ws_cmaes"]
