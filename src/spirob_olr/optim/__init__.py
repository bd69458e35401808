"""Refiners behind one interface (see base.py)."""

from .base import BudgetedObjective, BudgetExhausted, RefineResult
from .cmaes import CMAESConfig, refine_cmaes

__all__ = ["BudgetedObjective", "BudgetExhausted", "RefineResult", "CMAESConfig", "refine_cmaes"]
