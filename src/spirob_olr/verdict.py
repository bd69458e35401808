"""The one success verdict of a kept candidate: what solve, figures, replays and hardware checks report.

A kept candidate (a parameter vector p, or a command file made from one)
is a *verified success* when it passes the task's success test at the
engine's timestep and again at ``timestep / problem.verify_timestep_divisor``
(see :class:`~spirob_olr.problem.Problem`): a success that exists only at one
timestep is a numerical artefact. This is the rule
:meth:`Problem.evaluate <spirob_olr.problem.Problem.evaluate>` applies during
a search; this module applies it to one kept candidate and also returns its
rollout (for figures) and the verdict at the engine's timestep alone (what a
video of that rollout shows). Nothing else in the package decides success
(``tests/test_verdict.py`` checks it).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Callable, Optional

import numpy as np

from .problem import Evaluation, Problem
from .sim.engine import Trajectory

__all__ = ["Verdict", "judge_kept", "judge_replay", "verification_problem"]


@dataclass(frozen=True)
class Verdict:
    """The verdict of one candidate.

    success: verified success (passes at the engine's timestep and at the
        verification timestep).
    success_at_timestep: passes at the engine's timestep alone.
    evaluation: the candidate's :class:`~spirob_olr.problem.Evaluation` at
        the engine's timestep, a batch of one (cost, release figures,
        diverged); its ``success`` is ``success_at_timestep``.
    traj: the rollout at the engine's timestep, a batch of one.
    """

    success: bool
    success_at_timestep: bool
    evaluation: Evaluation
    traj: Trajectory

    @property
    def label(self) -> str:
        """'verified success' or 'failure' (figure titles, summaries)."""
        return "verified success" if self.success else "failure"


def verification_problem(problem: Problem) -> Problem:
    """The same problem at ``timestep / verify_timestep_divisor``, itself without a re-check."""
    return dataclasses.replace(problem, engine=problem.engine.finer(problem.verify_timestep_divisor),
                               verify_timestep_divisor=1)


def judge_replay(problem: Problem, rollout: Callable[[Problem], Trajectory],
                 traj: Optional[Trajectory] = None) -> Verdict:
    """Verdict of the candidate that ``rollout(problem)`` runs (one rollout on ``problem.engine``).

    ``rollout`` is called again with :func:`verification_problem` for the
    re-check, only when the candidate passes at the engine's timestep.
    ``traj`` reuses a rollout of it already run on ``problem.engine``.
    """
    traj = traj if traj is not None else rollout(problem)
    if traj.nbatch != 1:
        raise ValueError(f"judge_replay: the rollout must be a batch of one candidate, got {traj.nbatch}")
    ev = problem.score(traj)
    at_timestep = bool(ev.success[0])
    success = at_timestep
    if at_timestep and problem.verify_timestep_divisor > 1:
        fine = verification_problem(problem)
        success = bool(fine.score(rollout(fine)).success[0])
    return Verdict(success=success, success_at_timestep=at_timestep, evaluation=ev, traj=traj)


def judge_kept(problem: Problem, p: np.ndarray) -> Verdict:
    """Verdict of the parameter vector ``p`` (24,) (raw units) on ``problem``; agrees with
    ``problem.evaluate(p[None]).success[0]``."""
    p = np.asarray(p, dtype=float)
    if p.shape != (problem.dim,) or not np.all(np.isfinite(p)):
        raise ValueError(f"judge_kept: p must be a finite vector of shape ({problem.dim},), got shape {p.shape}")
    return judge_replay(problem, lambda pr: pr.rollout(p[None]))
