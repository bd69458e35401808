"""The hardware stage's trials and the re-refinement of its obstacle grasps, checkpointed like every optimization.

A module of ``stages/hardware_run.py`` (it imports no ``common``, so a test imports it without arming the
stage's clean stop): the trials come from ``spirob_olr.hardware.trials``, the obstacle grasps are re-refined
by the pipeline's CMA-ES through :func:`spirob_olr.pipeline.parallel.run_conditions`, one record per
obstacle trial in ``<run_dir>/obstacle/<condition_id>.json``, reused when its fingerprint matches and
recomputed when it is corrupt, in parallel (``parallel``).
"""

from __future__ import annotations

import shutil
from pathlib import Path
from typing import Any, Iterable, Mapping

from spirob_olr.config import ProblemSpec
from spirob_olr.hardware.spec import hardware_from_cfg
from spirob_olr.hardware.trials import HARDWARE_SEED_SALT, Trial, apply_rerefinement, place_obstacles, select_trials
from spirob_olr.pipeline.jobs import condition_seed, refine_job
from spirob_olr.pipeline.parallel import run_conditions

__all__ = ["OBSTACLE_DIR", "hardware_trials", "clear_run_dir"]

OBSTACLE_DIR = "obstacle"
"""The folder of ``run_dir`` holding the obstacle re-refinement records (kept between runs: persist)."""


def hardware_trials(cfg: Mapping[str, Any], spec: ProblemSpec, records: Mapping[str, list],
                    run_dir: Path) -> list[Trial]:
    """The first N records of each setting as trials; the obstacle grasps re-refined with the obstacle in place.

    CMA-ES from the record's p, ``hardware.obstacle.budget`` rollouts, stopping at the first success, seeded
    by the trial's index (``condition_seed(seed, HARDWARE_SEED_SALT, index)``); the records go to
    ``run_dir/obstacle`` (see the module docstring), and records of conditions no longer among the trials
    are deleted there once every trial's record is written (a stop deletes nothing).
    """
    hw = hardware_from_cfg(cfg)
    trials = select_trials(records, hw.trials)
    placed = place_obstacles(trials, hw.obstacle, spec.scene.design.units(), float(spec.scene.object.radius_m))
    seeds = [condition_seed(int(cfg["seed"]), HARDWARE_SEED_SALT, trial.index) for trial, _ in placed]
    budget = int(hw.obstacle.budget)
    items = [(condition.condition_id, {"spec": spec, "condition": condition.to_dict(), "budget": budget, "seed": seed,
                                       "stop_on_success": True, "x0": trial.p.tolist()})
             for (trial, condition), seed in zip(placed, seeds)]
    ids = [cid for cid, _ in items]
    if len(set(ids)) != len(ids):
        raise ValueError(f"two obstacle trials share a condition id: {sorted(i for i in ids if ids.count(i) > 1)}")
    out_dir = Path(run_dir) / OBSTACLE_DIR
    done = run_conditions(refine_job, items, out_dir, cfg["parallel"],
                          job_options={"nthread": int(cfg["parallel"]["nthread"])}, desc="obstacle grasps")
    for stale in sorted(out_dir.glob("*.json")) if out_dir.is_dir() else []:
        if stale.stem not in ids:
            stale.unlink()
    for (trial, condition), seed, record in zip(placed, seeds, done):
        apply_rerefinement(trial, condition, record, seed, print)
    return trials


def clear_run_dir(run_dir: Path, keep: Iterable[str] = ()) -> None:
    """Delete everything in ``run_dir`` but its obstacle records and the entries named in ``keep``: the trial
    folders and files of an earlier run (the DVC output persists between runs, so a trial of an earlier run
    must not survive into this one). The stage calls it once the new trials are written, so a stop deletes
    nothing."""
    run_dir, keep = Path(run_dir), {OBSTACLE_DIR, *keep}
    if not run_dir.is_dir():
        return
    for path in sorted(run_dir.iterdir()):
        if path.name in keep:
            continue
        if path.is_dir() and not path.is_symlink():
            shutil.rmtree(path)
        else:
            path.unlink()
