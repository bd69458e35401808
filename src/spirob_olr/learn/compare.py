"""One task-conditioned warm-start model or one model per task? A held-out comparison."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..actuation import ParamBounds
from .config import WarmStartConfig
from .normalization import split_indices
from .train import train_warmstart

__all__ = ["TAU_INDEX", "compare_joint_vs_separate"]

TAU_INDEX = 2
"""Column of the task flag tau in xi = [x, z, tau, d_x, d_z, v_min] (0 grasp, 1 throw)."""


def compare_joint_vs_separate(xi: np.ndarray, p: np.ndarray, bounds: ParamBounds, config: WarmStartConfig,
                              work_dir: str | Path, holdout_fraction: float = 0.2, seed: int = 0) -> dict[str, float]:
    """Held-out unit-box MAE per task of a joint model (all tasks, xi carries tau) and of per-task models.

    xi (M, 6), p (M, 24) raw expert pairs. Per task, a seeded ``holdout_fraction``
    of its pairs (at least one, when it has two or more) is held out; the joint
    model trains on every other pair, each per-task model on its task's others.
    Returns ``<task>_joint_mae``, ``<task>_separate_mae`` and ``<task>_n_holdout``
    for every task with a held-out pair (grasp, throw). The MAE is over all 24
    components in unit-box coordinates (0 = exact; random guessing scores 1/3).
    """
    xi, p = np.asarray(xi, dtype=float), np.asarray(p, dtype=float)
    if xi.ndim != 2 or len(xi) != len(p) or len(xi) < 2:
        raise ValueError(f"need at least two (xi, p) pairs of equal count, got xi {xi.shape}, p {p.shape}")
    if not 0 < holdout_fraction < 1:
        raise ValueError(f"holdout_fraction must lie in (0, 1), got {holdout_fraction}")
    is_throw = xi[:, TAU_INDEX] >= 0.5
    tasks = {name: np.flatnonzero(mask) for name, mask in (("grasp", ~is_throw), ("throw", is_throw)) if mask.any()}
    held = {}
    for k, (name, idx) in enumerate(tasks.items()):
        _, hold = split_indices(len(idx), holdout_fraction, seed + k)
        if len(hold):
            held[name] = idx[hold]
    held_all = np.concatenate(list(held.values())) if held else np.array([], dtype=int)
    train_mask = np.ones(len(xi), bool)
    train_mask[held_all] = False
    z = (p - bounds.lower) / (bounds.upper - bounds.lower)

    def fit(mask: np.ndarray):
        return train_warmstart(xi[mask], p[mask], bounds, config, work_dir).model

    joint = fit(train_mask)
    out: dict[str, float] = {}
    for name, hold in held.items():
        own = np.zeros(len(xi), bool)
        own[tasks[name]] = True
        separate = fit(own & train_mask)
        for label, model in (("joint", joint), ("separate", separate)):
            out[f"{name}_{label}_mae"] = float(np.abs(model.predict_unit(xi[hold]) - z[hold]).mean())
        out[f"{name}_n_holdout"] = int(len(hold))
    return out
