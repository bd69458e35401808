"""Expert pairs (xi_i, p_i^CMA) of Eq. (optimized_dataset): validation, seeded split, normalization."""

from __future__ import annotations

from dataclasses import dataclass

import lightning as L
import numpy as np
import torch
from torch.utils.data import DataLoader, TensorDataset

from ..actuation import PARAM_DIM, PARAM_LAYOUT, ParamBounds, mirror_params
from ..conditions import XI_DIM, mirror_xi

__all__ = ["STD_FLOOR", "PARAM_COMPONENT_NAMES", "Normalization", "split_indices", "WarmStartDataModule"]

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


class WarmStartDataModule(L.LightningDataModule):
    """xi (M, 6) and p (M, 24) raw expert pairs; serves (xi, z) float32 batches, z in unit-box coordinates.

    The split and the normalization are computed once, at construction; the train loader
    reshuffles each epoch with its own generator seeded by ``seed``. ``mirror`` appends the
    mirror images of the training pairs (see WarmStartConfig.mirror_augment).
    """

    def __init__(self, xi, p, bounds: ParamBounds, val_fraction: float, batch_size: int, seed: int,
                 mirror: bool = False):
        super().__init__()
        xi, p = np.asarray(xi, dtype=float), np.asarray(p, dtype=float)
        if xi.ndim != 2 or xi.shape[1] != XI_DIM or len(xi) < 1:
            raise ValueError(f"xi must have shape (M, {XI_DIM}) with M >= 1, got {xi.shape}")
        if p.shape != (len(xi), PARAM_DIM):
            raise ValueError(f"p must have shape ({len(xi)}, {PARAM_DIM}) to match xi, got {p.shape}")
        for name, arr in (("xi", xi), ("p", p)):
            if not np.all(np.isfinite(arr)):
                raise ValueError(f"{name} has non-finite entries in rows {np.flatnonzero(~np.isfinite(arr).all(1))}")
        slack = BOUNDS_TOLERANCE * (bounds.upper - bounds.lower)
        outside = (p < bounds.lower - slack) | (p > bounds.upper + slack)
        if outside.any():
            names = sorted({PARAM_COMPONENT_NAMES[j] for j in np.flatnonzero(outside.any(0))})
            raise ValueError(f"p lies outside the bounds in rows {np.flatnonzero(outside.any(1))} for {names}")
        self.train_idx, self.val_idx = split_indices(len(xi), val_fraction, seed)
        if mirror:  # mirrored copies of the training pairs only, appended after the originals
            m = len(xi)
            xi = np.concatenate([xi, mirror_xi(xi[self.train_idx])])
            p = np.concatenate([p, mirror_params(p[self.train_idx])])
            self.train_idx = np.concatenate([self.train_idx, m + np.arange(len(self.train_idx))])
        self.normalization = Normalization.fit(xi[self.train_idx], bounds)
        z = np.clip(self.normalization.to_unit(p), 0.0, 1.0)
        self.xi, self.z = xi, z
        self.batch_size, self.seed = batch_size, seed

    def _dataset(self, idx: np.ndarray) -> TensorDataset:
        return TensorDataset(torch.as_tensor(self.xi[idx], dtype=torch.float32),
                             torch.as_tensor(self.z[idx], dtype=torch.float32))

    def train_dataloader(self) -> DataLoader:
        return DataLoader(self._dataset(self.train_idx), batch_size=min(self.batch_size, len(self.train_idx)),
                          shuffle=True, generator=torch.Generator().manual_seed(self.seed))

    def val_dataloader(self) -> DataLoader:
        return DataLoader(self._dataset(self.val_idx), batch_size=max(1, len(self.val_idx)))
