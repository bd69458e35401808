"""The one refiner interface: batched objective, start, scale, box, budget, seed -> result.

Optimizers search the unit box z in [0, 1]^d, mapped affinely onto the
parameter box, so one initial scale means the same thing for every method
and every parameter (C0 = I in these coordinates). The start point counts
as the first evaluation, and no method may exceed its budget: the
:class:`BudgetedObjective` wrapper enforces both for every method alike.
"""

from __future__ import annotations

import os
import sys
from dataclasses import dataclass, field
from typing import Optional

import numpy as np
from tqdm.auto import tqdm

from ..actuation import ParamBounds
from ..problem import Evaluation, FunctionProblem, Problem
from ..progress import ProgressLog

__all__ = ["RefineResult", "BudgetedObjective", "BudgetExhausted", "progress_enabled"]


def progress_enabled() -> bool:
    """Progress bars on an interactive terminal, off under CI or when SPIROB_OLR_QUIET is set."""
    return sys.stderr.isatty() and not os.environ.get("CI") and not os.environ.get("SPIROB_OLR_QUIET")


class BudgetExhausted(Exception):
    """Raised by the objective when the evaluation budget is spent."""


@dataclass
class RefineResult:
    """Outcome of one refinement run.

    best_x: (d,) lowest-cost parameter vector (raw units); best_cost.
    success_x: first successful parameter vector, or None.
    evaluations: rollouts spent (the start point included).
    evals_to_success: evaluation count at the first success, or None.
    costs, successes: (evaluations,) per-evaluation history, in order.
    start_cost, start_success: the start's outcome (of a batch of start candidates: the lowest cost, any
    success); first_start_success: the first start's success alone.
    generations: per-iteration summaries (method specific).
    """

    best_x: np.ndarray
    best_cost: float
    success_x: Optional[np.ndarray]
    evaluations: int
    evals_to_success: Optional[int]
    costs: np.ndarray
    successes: np.ndarray
    start_cost: float
    start_success: bool
    first_start_success: bool
    best_outcome: dict = field(default_factory=dict)
    generations: list = field(default_factory=list)

    @property
    def success(self) -> bool:
        return self.evals_to_success is not None


class BudgetedObjective:
    """Counts every rollout, remembers the best and the first success, stops at the budget.

    Call with a batch of unit-box points (n, d); returns their costs. When
    fewer evaluations remain than requested, only the first ones are rolled
    out and :class:`BudgetExhausted` is raised after recording them (also
    raised at the first success when ``stop_on_success``).

    ``judge_every=False`` skips the success test (the grasp retention
    rollouts) during the search and judges only the start point and, at the
    end, the best candidate: for runs that keep the best-found solution
    rather than stopping at the first success.
    """

    def __init__(self, problem: "Problem | FunctionProblem", budget: int, stop_on_success: bool = False,
                 desc: str = "", judge_every: bool = True):
        if stop_on_success and not judge_every:
            raise ValueError("stop_on_success needs judge_every=True")
        if int(budget) != budget or budget < 1:
            raise ValueError(f"budget must be a positive integer number of rollouts, got {budget!r}")
        self.problem, self.budget, self.stop_on_success = problem, int(budget), stop_on_success
        self.judge_every = judge_every
        self.bounds: ParamBounds = problem.bounds
        self.costs: list[float] = []
        self.successes: list[bool] = []
        self.best_cost, self.best_x, self.best_outcome = np.inf, None, {}
        self.success_x, self.evals_to_success = None, None
        self._bar = tqdm(total=self.budget, desc=desc or "rollouts", leave=False, disable=not progress_enabled())
        # off a terminal (logs, CI, tests): a plain line at most every 30 s, so a long search is not silent
        self._log = ProgressLog(self.budget, f"{desc or 'rollouts'} (rollouts)", min_interval_s=30.0)

    def to_params(self, z: np.ndarray) -> np.ndarray:
        z = np.clip(np.asarray(z, dtype=float), 0.0, 1.0)
        return self.bounds.lower + z * (self.bounds.upper - self.bounds.lower)

    def to_unit(self, p: np.ndarray) -> np.ndarray:
        p = self.bounds.clip(p)
        return (p - self.bounds.lower) / (self.bounds.upper - self.bounds.lower)

    @property
    def evaluations(self) -> int:
        return len(self.costs)

    @property
    def remaining(self) -> int:
        return self.budget - self.evaluations

    def __call__(self, z: np.ndarray) -> np.ndarray:
        z = np.atleast_2d(z)
        if self.remaining <= 0 or (self.stop_on_success and self.evals_to_success is not None):
            raise BudgetExhausted
        take = min(len(z), self.remaining)
        params = self.to_params(z[:take])
        ev = self.problem.evaluate(params, judge=self.judge_every or self.evaluations == 0)
        self._record(params, ev)
        if take < len(z) or self.remaining <= 0 or (self.stop_on_success and self.evals_to_success is not None):
            raise BudgetExhausted
        return ev.cost

    def _record(self, params: np.ndarray, ev: Evaluation) -> None:
        start = self.evaluations
        self.costs.extend(ev.cost.tolist())
        self.successes.extend(ev.success.tolist())
        k = int(np.argmin(ev.cost))
        if ev.cost[k] < self.best_cost:
            self.best_cost, self.best_x = float(ev.cost[k]), params[k].copy()
            self.best_outcome = {
                "success": bool(ev.success[k]),
                "release_speed_mps": float(ev.release_speed_mps[k]),
                "direction_error_deg": float(ev.direction_error_deg[k]),
            }
        hits = np.flatnonzero(ev.success)
        if self.evals_to_success is None and hits.size:
            self.evals_to_success = start + int(hits[0]) + 1
            self.success_x = params[hits[0]].copy()
        self._bar.update(len(params))
        self._log.update(len(params), success=int(np.count_nonzero(ev.success)))
        self._bar.set_postfix(best=f"{self.best_cost:.3f}", success=self.evals_to_success is not None)

    def result(self, generations: list, n_start: int = 1) -> RefineResult:
        """The run's result; the start is its first ``n_start`` evaluations (a batch of start candidates: its
        outcome is the lowest cost and any success among them; ``first_start_success`` the first one's)."""
        self._bar.close()
        if not self.judge_every:  # judge the kept solution once (a deterministic re-run of a counted rollout)
            ev = self.problem.evaluate(self.best_x[None])
            self.best_outcome = {"success": bool(ev.success[0]), "release_speed_mps": float(ev.release_speed_mps[0]),
                                 "direction_error_deg": float(ev.direction_error_deg[0])}
        return RefineResult(
            best_x=self.best_x, best_cost=self.best_cost, success_x=self.success_x,
            evaluations=self.evaluations, evals_to_success=self.evals_to_success,
            costs=np.array(self.costs), successes=np.array(self.successes, dtype=bool),
            start_cost=min(self.costs[:n_start]), start_success=any(self.successes[:n_start]),
            first_start_success=self.successes[0],
            best_outcome=self.best_outcome, generations=generations,
        )
