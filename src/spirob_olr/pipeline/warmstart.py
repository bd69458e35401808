"""The trained warm start as a library: load a model directory, propose a start p for new conditions.

A model directory (``models/warmstart`` of the pipeline) holds the MLP
(``weights.safetensors``, ``normalization.json``, ``config.json``) and the
expert pairs it was trained on (``training_pairs.json``, written by
:func:`save_training_pairs`), so it is self-contained: every kind of
:data:`~spirob_olr.learn.config.START_KINDS` can be proposed from it alone.

    from spirob_olr.pipeline.warmstart import load_warm_start
    ws = load_warm_start("models/warmstart")
    p0 = ws.propose(conditions, "nearest")          # (n, 24) raw p, one start per condition
    c0 = ws.candidates(conditions, "nearest_mirror", 8)  # n arrays (k_i, 24): the 8 nearest, refined as a first batch
    # then refine from p0, e.g. pipeline.refine.refine_conditions(cfg, spec, conditions, p0, out_dir, setting)

Kinds: ``mlp`` the paper's f_theta(xi) (Eq. nn_predict); ``nearest`` the kept
p of the training expert nearest to xi (standardized xi, same task;
``learn.nearest``); ``nearest_mirror`` the nearest of the experts and their
mirror images; ``neutral`` the neutral p (no warm start). A condition whose
task (grasp or throw) has no training expert, because none of that task's
experts verified, gets the neutral p from the nearest kinds: there is no
solution of the task to reuse, and the neutral p is what the experts start from. The uniformly
random start of the no-NN ablation needs the refinement seeds and lives in
``pipeline.comparisons.random_starts``.

The readers of the pipeline's condition sets and expert records are
``conditions.read_conditions`` and ``pipeline.experts.read_expert_records``.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Optional, Sequence, Union

import numpy as np

from ..actuation import PARAM_DIM, neutral_p
from ..conditions import XI_DIM, TaskCondition
from ..learn.config import START_KINDS
from ..learn.model import WEIGHTS_FILE, WarmStartModel
from ..learn.nearest import TAU_COLUMN, nearest_experts

__all__ = ["PAIRS_FILE", "WarmStart", "load_warm_start", "save_training_pairs", "training_records",
           "as_xi"]

PAIRS_FILE = "training_pairs.json"
"""The expert pairs of a model directory: ``{"condition_id": [M], "xi": [M x 6], "p": [M x 24]}``."""

Queries = Union[np.ndarray, Sequence[TaskCondition]]


def as_xi(conditions: Queries) -> np.ndarray:
    """(n, 6) xi of ``conditions``: TaskConditions, or an (n, 6) / (6,) array of xi already."""
    if len(conditions) and isinstance(conditions[0], TaskCondition):
        return np.stack([c.xi for c in conditions])
    xi = np.atleast_2d(np.asarray(conditions, dtype=float))
    if xi.ndim != 2 or xi.shape[1] != XI_DIM:
        raise ValueError(f"conditions must be TaskConditions or an (n, {XI_DIM}) array of xi, got shape {xi.shape}")
    return xi


@dataclass(frozen=True)
class WarmStart:
    """A trained warm start: the MLP and/or the expert pairs it learned from.

    model: the MLP (None: only the expert-based kinds can be proposed).
    xi_train (M, 6), p_train (M, 24): the training pairs, raw units (M = 0: only ``mlp`` and ``neutral``).
    """

    model: Optional[WarmStartModel]
    xi_train: np.ndarray
    p_train: np.ndarray

    def __post_init__(self) -> None:
        xi = np.asarray(self.xi_train, dtype=float).reshape(-1, XI_DIM)
        p = np.asarray(self.p_train, dtype=float).reshape(-1, PARAM_DIM)
        if len(xi) != len(p):
            raise ValueError(f"xi_train has {len(xi)} rows but p_train has {len(p)}: one p per condition")
        object.__setattr__(self, "xi_train", xi)
        object.__setattr__(self, "p_train", p)

    def propose(self, conditions: Queries, kind: str = "mlp") -> np.ndarray:
        """(n, 24) raw start p, inside the search box, for each condition (TaskConditions or (n, 6) xi).

        ``kind``: one of :data:`~spirob_olr.learn.config.START_KINDS` (see the module docstring; a nearest
        kind gives the neutral p to a condition whose task has no training pair).
        """
        if kind not in START_KINDS:
            raise ValueError(f"unknown warm start {kind!r}; known: {list(START_KINDS)}")
        xi = as_xi(conditions)
        if kind == "neutral":
            return np.tile(neutral_p(), (len(xi), 1))
        if kind == "mlp":
            if self.model is None:
                raise ValueError("warm start 'mlp' needs the trained model, and this WarmStart has none")
            return self.model.predict(xi)
        return np.stack([c[0] for c in self.candidates(xi, kind, 1)])

    def candidates(self, conditions: Queries, kind: str, k: int) -> list[np.ndarray]:
        """For each condition, a (k_i, 24) array of raw start p, best first (refined as one first batch).

        The nearest kinds give the ``k`` nearest experts (k_i = min(k, the task's experts); the neutral p alone
        for a task without any); ``mlp`` and ``neutral`` propose one start (k_i = 1) whatever ``k``.
        """
        if kind not in START_KINDS:
            raise ValueError(f"unknown warm start {kind!r}; known: {list(START_KINDS)}")
        if int(k) != k or k < 1:
            raise ValueError(f"the number of start candidates must be an integer >= 1, got {k!r}")
        xi = as_xi(conditions)
        if kind in ("mlp", "neutral"):
            return [p[None] for p in self.propose(xi, kind)]
        if not len(self.xi_train):
            raise ValueError(f"warm start {kind!r} needs the training pairs ({PAIRS_FILE} in the model directory, "
                             f"or records passed to load_warm_start), and this WarmStart has none")
        out = [neutral_p()[None] for _ in range(len(xi))]
        known = np.flatnonzero(np.isin(xi[:, TAU_COLUMN], self.xi_train[:, TAU_COLUMN]))  # others: neutral
        if known.size:
            found = nearest_experts(self.xi_train, self.p_train, xi[known], k, mirror=kind == "nearest_mirror")
            for i, starts in zip(known, found):
                out[i] = starts
        return out


def training_records(records: Sequence[dict], successes_only: bool) -> list[dict]:
    """The expert records the warm start learns from: the verified successes only, or all (the paper's D)."""
    return [r for r in records if r["success"]] if successes_only else list(records)


def save_training_pairs(model_dir: Union[str, Path], records: Sequence[dict]) -> Path:
    """Write the (xi, p) of expert ``records`` (dicts with condition_id, xi, p) as ``model_dir/PAIRS_FILE``."""
    path = Path(model_dir) / PAIRS_FILE
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps({"condition_id": [r["condition_id"] for r in records],
                                "xi": [list(map(float, r["xi"])) for r in records],
                                "p": [list(map(float, r["p"])) for r in records]}) + "\n")
    return path


def load_warm_start(model_dir: Optional[Union[str, Path]] = None,
                    records: Optional[Sequence[dict]] = None) -> WarmStart:
    """The warm start of ``model_dir`` (the MLP, and its training pairs when the directory holds them).

    ``records`` (expert records: dicts with xi and p) replace the directory's pairs, e.g. a subset of
    the experts; without ``model_dir`` the WarmStart has no MLP. At least one of the two is needed.
    """
    if model_dir is None and records is None:
        raise ValueError("load_warm_start needs a model directory or expert records")
    model = None
    xi, p = np.zeros((0, XI_DIM)), np.zeros((0, PARAM_DIM))
    if model_dir is not None:
        model_dir = Path(model_dir)
        if not (model_dir / WEIGHTS_FILE).is_file():
            raise FileNotFoundError(f"no trained warm start in {model_dir} (missing {WEIGHTS_FILE}): run the "
                                    f"train_warmstart stage")
        model = WarmStartModel.load(model_dir)
        if records is None and (model_dir / PAIRS_FILE).is_file():
            pairs = json.loads((model_dir / PAIRS_FILE).read_text())
            xi, p = np.asarray(pairs["xi"], dtype=float), np.asarray(pairs["p"], dtype=float)
    if records is not None:
        xi, p = np.array([r["xi"] for r in records], dtype=float), np.array([r["p"] for r in records], dtype=float)
    return WarmStart(model, xi, p)
