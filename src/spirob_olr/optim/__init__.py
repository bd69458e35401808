"""Refiners behind one interface (see base.py): CMA-ES (the paper's), the DE, Nelder-Mead and SPSA
baselines, and WS-CMA-ES (warm start from earlier tasks' solutions)."""

from .base import BudgetedObjective, BudgetExhausted, RefineResult
from .baselines import refine_de, refine_nelder_mead, refine_spsa, refine_ws_cmaes
from .cmaes import CMAESConfig, refine_cmaes

__all__ = ["BudgetedObjective", "BudgetExhausted", "RefineResult", "CMAESConfig", "refine_cmaes", "refine_de",
           "refine_nelder_mead", "refine_spsa", "refine_ws_cmaes"]
