"""Refinement evaluation (paper Eq. nn_init): CMA-ES from m0 = the warm start, C0 = I on unseen conditions.

The warm start is the paper's p_hat = f_theta(xi) or another start of ``pipeline.warmstart`` (``model.start``).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Callable, Mapping, Optional, Sequence

import numpy as np

from ..conditions import TaskCondition
from ..config import ProblemSpec
from .jobs import identity_seed, refine_job
from .parallel import run_conditions
from .settings import task_profile

__all__ = ["refine_conditions", "refine_seed", "refine_summary", "timing_summary"]


def refine_conditions(cfg: Mapping[str, Any], spec: ProblemSpec, conditions: Sequence[TaskCondition],
                      starts: np.ndarray, out_dir: Path, setting: str, stop_on_success: bool = True,
                      cost_overrides: Optional[Mapping[str, Any]] = None,
                      on_record: Optional[Callable[[dict], None]] = None, method: str = "cmaes",
                      method_options: Optional[Mapping[str, Any]] = None, label: Optional[str] = None) -> list[dict]:
    """Refine every condition of ``setting`` from its start ``starts[i]`` ((n, 24) raw p, the warm start; or n
    arrays (k_i, 24) of start candidates, best first, which CMA-ES rolls out as its first batch).

    ``spec`` is the run's problem config (:func:`~spirob_olr.config.problem_spec_from_cfg` of ``cfg``, built
    by the caller); ``cfg`` gives the profile, seed and parallel settings.
    Resumable (one JSON per condition in ``out_dir``); the budget is the
    setting's task profile ``refine_budget``. The start is evaluation 1 of
    each run, so a record's ``start_success`` is the warm start executed
    directly, without refinement. ``method`` and ``method_options`` pick
    another refiner (see :func:`~spirob_olr.pipeline.jobs.refine_job`); the
    optimizer seeds are those of the CMA-ES run of the same setting, so
    methods are compared on paired seeds; a seed comes from the condition's
    identity (:func:`~spirob_olr.pipeline.jobs.identity_seed`), so refining
    one condition alone, a subset or the set in pieces gives the same records. ``label`` names the run in
    progress lines (default: ``method``).
    """
    budget = task_profile(cfg, setting)["refine_budget"]
    items = [(c.condition_id, {"spec": spec, "condition": c.to_dict(), "budget": budget,
                               "seed": refine_seed(cfg, setting, c.condition_id),
                               "stop_on_success": stop_on_success, "x0": np.asarray(starts[i], dtype=float).tolist(),
                               "cost_overrides": dict(cost_overrides or {}),
                               **({} if method == "cmaes" else {"method": method,
                                                                "method_options": dict(method_options or {})})})
             for i, c in enumerate(conditions)]
    return run_conditions(refine_job, items, out_dir, cfg["parallel"],
                          job_options={"nthread": int(cfg["parallel"]["nthread"])}, on_record=on_record,
                          desc=f"{label or method} {setting}")


def refine_seed(cfg: Mapping[str, Any], setting: str, condition_id: str) -> int:
    """The optimizer seed of test condition ``condition_id`` of ``setting`` (shared by every refiner: paired)."""
    return identity_seed(cfg["seed"], f"refine/{setting}", condition_id)


def refine_summary(records: Sequence[dict]) -> dict[str, Any]:
    """Deterministic metrics: refined success, evaluations to success, and the start alone (``nn_direct_*``:
    the warm start executed directly, whichever ``model.start`` it is: any of its candidates; ``_first``: the
    first candidate alone)."""
    n = len(records)
    wins = np.array([r["evals_to_success"] for r in records if r["success"]], dtype=float)
    direct = np.array([r["start_success"] for r in records], dtype=bool)
    return {
        "n": n,
        "successes": int(len(wins)),
        "success_rate": len(wins) / max(1, n),
        "median_evals_to_success": float(np.median(wins)) if len(wins) else None,
        "p90_evals_to_success": float(np.percentile(wins, 90)) if len(wins) else None,
        "nn_direct_successes": int(direct.sum()),
        "nn_direct_success_rate": float(direct.mean()) if n else 0.0,
        "nn_direct_first_successes": int(sum(r["first_start_success"] for r in records)),
        "nn_direct_mean_cost": float(np.mean([r["start_cost"] for r in records])),
        "refined_mean_best_cost": float(np.mean([r["best_cost"] for r in records])),
        **_release_summary(records),
    }


def _release_summary(records: Sequence[dict]) -> dict[str, Any]:
    """Throws: mean release-direction error (deg) and speed (m/s) of the kept solutions, over every trial
    with a release (None for grasps), and their median hold fraction (about 1: the object was carried to
    its release; well below 1: a strike). A trial without a release has no direction; it is counted apart."""
    released = [r["outcome"] for r in records if r.get("outcome", {}).get("direction_error_deg") is not None]
    if not released:
        return {}
    return {
        "n_released": len(released),
        "mean_direction_error_deg": float(np.mean([o["direction_error_deg"] for o in released])),
        "median_direction_error_deg": float(np.median([o["direction_error_deg"] for o in released])),
        "mean_release_speed_mps": float(np.mean([o["release_speed_mps"] for o in released])),
        "median_hold_fraction": float(np.median([o["hold_fraction"] for o in released])),
    }


def timing_summary(records: Sequence[dict]) -> dict[str, float]:
    """Wall-clock figures (not deterministic, kept apart from the metrics)."""
    walls = np.array([r["wall_time_s"] for r in records])
    win_walls = np.array([r["wall_time_s"] for r in records if r["success"]])
    return {
        "median_wall_time_s": float(np.median(walls)),
        "median_wall_time_success_s": float(np.median(win_walls)) if len(win_walls) else None,
        "total_wall_time_s": float(walls.sum()),
    }
