"""Hyperparameters of the warm-start predictor (the paper gives no architecture: all our choices)."""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass
from numbers import Real

__all__ = ["WarmStartConfig", "ACTIVATIONS", "START_KINDS"]

ACTIVATIONS = ("silu", "relu", "tanh")
START_KINDS = ("mlp", "nearest", "nearest_mirror", "neutral")
"""Warm starts of the refinement (``spirob_olr.pipeline.warmstart``): the MLP prediction, the nearest
training expert, the nearest of the experts and their mirror images, the neutral p."""
_MAX_SEED = 2**32 - 1  # numpy's and Lightning's seed range


def _is_int(value, minimum: int, maximum: float = math.inf) -> bool:
    return (isinstance(value, Real) and not isinstance(value, bool) and math.isfinite(value)
            and float(value).is_integer() and minimum <= value <= maximum)


def _is_real(value) -> bool:
    return isinstance(value, Real) and not isinstance(value, bool) and math.isfinite(value)


@dataclass(frozen=True)
class WarmStartConfig:
    """MLP f_theta: xi (6,) -> hidden layers -> sigmoid -> p in unit-box coordinates (24,).

    hidden_sizes: widths of the hidden layers (a list is accepted, stored as a tuple).
    activation: one of ``ACTIVATIONS``.
    learning_rate, weight_decay: AdamW; the rate decays along a cosine over max_epochs.
    early_stopping_patience: stop once the validation loss has not improved for this many epochs and keep
        the weights of the best validation epoch (Lightning's EarlyStopping and ModelCheckpoint); 0 trains
        all max_epochs and keeps the last weights. Ignored without validation pairs.
    batch_size: minibatch size (capped at the training-set size).
    val_fraction: share of the pairs held out for validation, in (0, 1).
    seed: seeds the train/val split, the initialization and the shuffling.
    mirror_augment: add the mirror image of every training pair.
    successes_only: train on the experts whose kept solution is a verified
        success (a failed expert's p teaches a command that does not solve
        its condition); False trains on every expert, as the paper's D.
    start: the warm start the refinement stages use, one of ``START_KINDS``
        (not a training setting: the model directory serves every kind).
    start_candidates: at most how many starts of that kind CMA-ES evaluates as its first batch, best first
        (the k nearest experts; ``mlp`` and ``neutral`` propose one whatever k).
    Errors name the field as ``model.<field>``, its key in params.yaml.
    """

    hidden_sizes: tuple[int, ...] = (128, 128)
    activation: str = "silu"
    learning_rate: float = 3e-3
    weight_decay: float = 1e-4
    max_epochs: int = 400
    early_stopping_patience: int = 50
    batch_size: int = 32
    val_fraction: float = 0.15
    seed: int = 0
    mirror_augment: bool = True
    successes_only: bool = True
    start: str = "nearest_mirror"
    start_candidates: int = 8

    def __post_init__(self) -> None:
        if self.start not in START_KINDS:
            raise ValueError(f"model.start must be one of {START_KINDS}, got {self.start!r}")
        if not _is_int(self.start_candidates, 1):
            raise ValueError(f"model.start_candidates must be an integer >= 1, got {self.start_candidates!r}")
        object.__setattr__(self, "start_candidates", int(self.start_candidates))
        for name in ("mirror_augment", "successes_only"):
            if not isinstance(getattr(self, name), bool):
                raise ValueError(f"model.{name} must be true or false, got {getattr(self, name)!r}")
        sizes = self.hidden_sizes
        sizes = tuple(sizes) if isinstance(sizes, Iterable) and not isinstance(sizes, (str, bytes)) else ()
        if not sizes or not all(_is_int(h, 1) for h in sizes):
            raise ValueError(f"model.hidden_sizes must be a non-empty sequence of integers >= 1, "
                             f"got {self.hidden_sizes!r}")
        object.__setattr__(self, "hidden_sizes", tuple(int(h) for h in sizes))
        if self.activation not in ACTIVATIONS:
            raise ValueError(f"model.activation must be one of {ACTIVATIONS}, got {self.activation!r}")
        if not (_is_real(self.learning_rate) and self.learning_rate > 0):
            raise ValueError(f"model.learning_rate must be a finite number > 0, got {self.learning_rate!r}")
        if not (_is_real(self.weight_decay) and self.weight_decay >= 0):
            raise ValueError(f"model.weight_decay must be a finite number >= 0, got {self.weight_decay!r}")
        for name, lo, hi in (("max_epochs", 1, math.inf), ("early_stopping_patience", 0, math.inf),
                             ("batch_size", 1, math.inf), ("seed", 0, _MAX_SEED)):
            if not _is_int(getattr(self, name), lo, hi):
                raise ValueError(f"model.{name} must be an integer in [{lo}, {hi}], got {getattr(self, name)!r}")
            object.__setattr__(self, name, int(getattr(self, name)))
        if not (_is_real(self.val_fraction) and 0 < self.val_fraction < 1):
            raise ValueError(f"model.val_fraction must lie in (0, 1), got {self.val_fraction!r}")
