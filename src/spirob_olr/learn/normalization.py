"""Normalization and the seeded split of expert pairs (numpy only: the nearest-expert start needs no torch)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..actuation import PARAM_DIM, PARAM_LAYOUT, ParamBounds
from ..conditions import XI_DIM

__all__ = ["STD_FLOOR", "PARAM_COMPONENT_NAMES", "BOUNDS_TOLERANCE", "Normalization", "split_indices"]

STD_FLOOR = 1e-6
"""Input columns with a train-set std below this (e.g. tau in a grasp-only set) are left unscaled (std := 1)."""

PARAM_COMPONENT_NAMES = tuple(
    name if sl.stop - sl.start == 1 else f"{name}[{i}]" for name, sl in PARAM_LAYOUT.items()
    for i in range(sl.stop - sl.start))
"""The 24 components of p by name, e.g. 'b0', 'beta[0]', ..., 'a[4]'."""

BOUNDS_TOLERANCE = 1e-9
"""Targets may exceed the box by this fraction of its width (round-off in the expert files)."""


@dataclass(frozen=True)
class Normalization:
    """Input standardization and output unit-box map.

    mean, std: (6,) train-set statistics of xi, in xi's units; std >= STD_FLOOR (floored ones set to 1).
    lower, upper: (24,) the ParamBounds box; z = (p - lower) / (upper - lower) in [0, 1].
    """

    mean: np.ndarray
    std: np.ndarray
    lower: np.ndarray
    upper: np.ndarray

    def __post_init__(self) -> None:
        for name, dim in (("mean", XI_DIM), ("std", XI_DIM), ("lower", PARAM_DIM), ("upper", PARAM_DIM)):
            arr = np.asarray(getattr(self, name), dtype=float)
            if arr.shape != (dim,) or not np.all(np.isfinite(arr)):
                raise ValueError(f"normalization {name} must be a finite ({dim},) array, got shape {arr.shape}")
            object.__setattr__(self, name, arr)
        if np.any(self.std < STD_FLOOR):
            raise ValueError(f"normalization std must be >= {STD_FLOOR}, got {self.std}")
        ParamBounds(self.lower, self.upper)  # validates lower < upper per parameter

    @classmethod
    def fit(cls, xi_train: np.ndarray, bounds: ParamBounds) -> "Normalization":
        """Statistics of xi_train (n, 6), n >= 1, and the box of ``bounds``."""
        std = xi_train.std(axis=0)
        return cls(xi_train.mean(axis=0), np.where(std < STD_FLOOR, 1.0, std), bounds.lower, bounds.upper)

    def to_unit(self, p: np.ndarray) -> np.ndarray:
        """Raw p (..., 24) -> unit-box z (..., 24)."""
        return (np.asarray(p, dtype=float) - self.lower) / (self.upper - self.lower)

    def from_unit(self, z: np.ndarray) -> np.ndarray:
        """Unit-box z (..., 24) -> raw p (..., 24), clipped into the box against round-off."""
        return np.clip(self.lower + np.asarray(z, dtype=float) * (self.upper - self.lower), self.lower, self.upper)

    def to_dict(self) -> dict:
        return {"xi_mean": self.mean.tolist(), "xi_std": self.std.tolist(), "p_lower": self.lower.tolist(),
                "p_upper": self.upper.tolist(), "param_names": list(PARAM_COMPONENT_NAMES)}

    @classmethod
    def from_dict(cls, d: dict) -> "Normalization":
        if tuple(d.get("param_names", ())) != PARAM_COMPONENT_NAMES:
            raise ValueError(f"normalization param_names {d.get('param_names')} do not match this package's "
                             f"parameter layout {list(PARAM_COMPONENT_NAMES)}")
        return cls(d["xi_mean"], d["xi_std"], d["p_lower"], d["p_upper"])


def split_indices(m: int, val_fraction: float, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """Seeded permutation of range(m) into (train, val) index arrays.

    n_val = round(val_fraction * m) clamped to [1, m - 1] for m >= 2; n_val = 0 for m = 1.
    """
    n_val = 0 if m < 2 else min(m - 1, max(1, round(val_fraction * m)))
    perm = np.random.default_rng(seed).permutation(m)
    return np.sort(perm[n_val:]), np.sort(perm[:n_val])
