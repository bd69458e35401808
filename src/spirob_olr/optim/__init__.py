"""Refiners behind one interface (see base.py): CMA-ES (the paper's) and the DE, Nelder-Mead and SPSA baselines."""

from .base import BudgetedObjective, BudgetExhausted, RefineResult
from .baselines import refine_de, refine_nelder_mead, refine_spsa
from .cmaes import CMAESConfig, refine_cmaes

__all__ = ["BudgetedObjective", "BudgetExhausted", "RefineResult", "CMAESConfig", "refine_cmaes", "refine_de",
           "refine_nelder_mead", "refine_spsa"]
