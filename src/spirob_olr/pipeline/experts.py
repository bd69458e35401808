"""Expert generation (paper Sec. III-B, dataset D): CMA-ES on every training condition."""

from __future__ import annotations

from pathlib import Path
from typing import Any, Callable, Mapping, Optional, Sequence, Union

import numpy as np

from ..conditions import TaskCondition, read_conditions
from ..config import ProblemSpec
from .jobs import identity_seed, refine_job
from .parallel import read_records, run_conditions
from .settings import task_profile

__all__ = ["generate_experts", "expert_dataset", "read_expert_records", "summarize"]


def generate_experts(cfg: Mapping[str, Any], spec: ProblemSpec, conditions: Sequence[TaskCondition], out_dir: Path,
                     setting: str, on_record: Optional[Callable[[dict], None]] = None) -> list[dict]:
    """Run (or resume) CMA-ES from the neutral start on every condition of ``setting``; one JSON each in ``out_dir``.

    ``spec`` is the run's problem config (:func:`~spirob_olr.config.problem_spec_from_cfg` of ``cfg``, built
    by the caller); ``cfg`` gives the profile, seed and parallel settings. The budget is the setting's task
    profile ``expert_budget``; each condition's seed comes from its identity
    (:func:`~spirob_olr.pipeline.jobs.identity_seed`).
    """
    stop = cfg["profile"]["expert_stop_on_success"]
    items = [(c.condition_id, {"spec": spec, "condition": c.to_dict(),
                               "budget": task_profile(cfg, setting)["expert_budget"],
                               "seed": identity_seed(cfg["seed"], f"experts/{setting}", c.condition_id),
                               "stop_on_success": stop})
             for c in conditions]
    return run_conditions(refine_job, items, out_dir, cfg["parallel"],
                          job_options={"nthread": int(cfg["parallel"]["nthread"])}, on_record=on_record,
                          desc=f"experts {setting}")


def expert_dataset(records: Sequence[dict]) -> tuple[np.ndarray, np.ndarray]:
    """(xi (M, 6), p (M, 24)) of the expert records: the paper's D = {(xi_i, p_i^CMA)}."""
    return np.array([r["xi"] for r in records]), np.array([r["p"] for r in records])


def summarize(records: Sequence[dict]) -> dict[str, float]:
    """Deterministic summary (no wall times): success of the kept solutions, evaluation statistics.

    Evaluations to success exist only for runs that stop at the first success.
    """
    successes = sum(bool(r["success"]) for r in records)
    wins = [r["evals_to_success"] for r in records if r["success"] and r["evals_to_success"] is not None]
    return {
        "n": len(records),
        "successes": successes,
        "success_rate": successes / max(1, len(records)),
        "median_evals_to_success": float(np.median(wins)) if wins else None,
        "p90_evals_to_success": float(np.percentile(wins, 90)) if wins else None,
        "mean_best_cost": float(np.mean([r["best_cost"] for r in records])),
        "total_evaluations": int(sum(r["evaluations"] for r in records)),
    }


def read_expert_records(conditions_dir: Union[str, Path], experts_dir: Union[str, Path],
                        settings: Sequence[str]) -> list[dict]:
    """The expert records of ``settings``, in training-condition order.

    ``conditions_dir/<setting>/train.json`` names the conditions, ``experts_dir/<setting>/<id>.json`` holds
    each expert's record (verified by :func:`~spirob_olr.pipeline.parallel.read_records`).
    """
    records = []
    for setting in settings:
        train = read_conditions(Path(conditions_dir) / setting / "train.json")
        records += read_records(Path(experts_dir) / setting, [c.condition_id for c in train])
    return records
