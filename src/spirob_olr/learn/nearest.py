"""Nearest-neighbour warm start: the expert p of the training condition nearest to the query xi.

The non-parametric alternative to the MLP warm start (ablation baseline):
no training, and it returns a real expert solution rather than an average
of several (the expert solutions are multimodal, which an MLP blurs).

Distance: Euclidean on xi standardized per dimension with the training set's
mean and (population) standard deviation, the same statistics the MLP's
input normalization uses (``Normalization.fit``); dimensions whose training
std is below ``STD_FLOOR`` (e.g. tau and the throw entries of a grasp-only
set) carry no information there and are left out of the distance. Without
standardization metres (positions ~0.1 m) and m/s or unit-vector entries
(~1) would not be comparable. Ties go to the lowest training index.

With ``mirror`` the candidates are the experts and their mirror images
(x -> -x, u_L <-> u_R: ``mirror_xi``, ``mirror_params``; the robot and the
task are mirror symmetric, so a mirrored expert solves the mirrored
condition), the same augmentation the MLP trains with: twice the experts,
and a throw expert to 135 deg serves a query to 45 deg.
"""

from __future__ import annotations

import numpy as np

from ..actuation import PARAM_DIM, mirror_params
from ..conditions import XI_DIM, mirror_xi
from .normalization import STD_FLOOR

__all__ = ["TAU_COLUMN", "nearest_indices", "nearest_expert", "nearest_experts"]

TAU_COLUMN = 2
"""Column of xi holding the task flag tau (0 grasp, 1 throw; see conditions.py)."""


def _as_matrix(name: str, value, columns: int) -> np.ndarray:
    arr = np.asarray(value, dtype=float)
    if arr.ndim != 2 or arr.shape[1] != columns:
        raise ValueError(f"{name} must have shape (n, {columns}), got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite, got {np.count_nonzero(~np.isfinite(arr))} non-finite entries")
    return arr


def _training_conditions(xi_train) -> np.ndarray:
    if np.asarray(xi_train).size == 0:
        raise ValueError("xi_train is empty: the nearest-neighbour warm start needs at least one training condition")
    return _as_matrix("xi_train", xi_train, XI_DIM)


def _distances(xi_train: np.ndarray, xi: np.ndarray, same_task: bool) -> np.ndarray:
    """(n, M) squared standardized distances of the query rows ``xi`` (n, 6) to ``xi_train`` (M, 6);
    inf to a training condition of another task when ``same_task`` (ValueError for a query whose task has none)."""
    train = _training_conditions(xi_train)
    query = _as_matrix("xi", xi, XI_DIM)
    std = train.std(axis=0)
    informative = std >= STD_FLOOR
    mean = train.mean(axis=0)
    scaled_train = (train[:, informative] - mean[informative]) / std[informative]
    scaled_query = (query[:, informative] - mean[informative]) / std[informative]
    dist2 = ((scaled_query[:, None, :] - scaled_train[None, :, :]) ** 2).sum(axis=-1)  # (n, M)
    if same_task:
        allowed = train[None, :, TAU_COLUMN] == query[:, None, TAU_COLUMN]
        orphans = np.flatnonzero(~allowed.any(axis=1))
        if orphans.size:
            taus = sorted({float(query[i, TAU_COLUMN]) for i in orphans})
            raise ValueError(f"no training condition has the task tau={taus} of query row(s) {orphans.tolist()} "
                             f"(training taus: {sorted(set(train[:, TAU_COLUMN].tolist()))}); pass same_task=False "
                             f"to allow other tasks")
        dist2 = np.where(allowed, dist2, np.inf)
    return dist2


def nearest_indices(xi_train: np.ndarray, xi: np.ndarray, same_task: bool = True) -> np.ndarray:
    """(n,) int: for each query row of ``xi`` (n, 6) the index of its nearest row of ``xi_train`` (M, 6), M >= 1.

    With ``same_task`` only training conditions with the query's tau
    (column TAU_COLUMN) are candidates; a query whose task has none raises
    ValueError. The standardization is fitted on all of ``xi_train``.
    """
    return np.argmin(_distances(xi_train, xi, same_task), axis=1)


def _with_mirrors(xi_train: np.ndarray, p_train: np.ndarray, mirror: bool) -> tuple[np.ndarray, np.ndarray]:
    train = _training_conditions(xi_train)
    params = _as_matrix("p_train", p_train, PARAM_DIM)
    if len(params) != len(train):
        raise ValueError(f"p_train has {len(params)} rows but xi_train has {len(train)}: one expert per training "
                         f"condition")
    if mirror:
        train, params = np.concatenate([train, mirror_xi(train)]), np.concatenate([params, mirror_params(params)])
    return train, params


def nearest_expert(xi_train: np.ndarray, p_train: np.ndarray, xi: np.ndarray, same_task: bool = True,
                   mirror: bool = False) -> np.ndarray:
    """(n, 24) raw p: the expert ``p_train`` (M, 24) of the training condition nearest to each query xi (n, 6).

    ``xi_train`` (M, 6) are the experts' conditions, row for row; see
    :func:`nearest_indices` for the distance and the task restriction.
    ``mirror`` adds the mirror image of every expert to the candidates (2M;
    the standardization is then fitted on all 2M conditions).
    """
    train, params = _with_mirrors(xi_train, p_train, mirror)
    return params[nearest_indices(train, xi, same_task)].copy()


def nearest_experts(xi_train: np.ndarray, p_train: np.ndarray, xi: np.ndarray, k: int, same_task: bool = True,
                    mirror: bool = False) -> list[np.ndarray]:
    """For each query xi (n, 6), a (k_i, 24) array: the p of its ``k`` nearest experts, nearest first.

    k_i = min(k, the number of candidates of the query's task): a task with fewer experts gives fewer
    starts, never a repeated one. Row 0 is :func:`nearest_expert`'s answer; ties go to the lower index.
    """
    if int(k) != k or k < 1:
        raise ValueError(f"k must be an integer >= 1, got {k!r}")
    train, params = _with_mirrors(xi_train, p_train, mirror)
    dist2 = _distances(train, xi, same_task)
    order = np.argsort(dist2, axis=1, kind="stable")[:, :int(k)]
    return [params[row[np.isfinite(d[row])]].copy() for row, d in zip(order, dist2)]
