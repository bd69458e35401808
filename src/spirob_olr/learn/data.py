"""Expert pairs (xi_i, p_i^CMA) of Eq. (optimized_dataset) as a Lightning data module.

The split and the normalization are numpy only, in ``normalization``.
"""

from __future__ import annotations

import lightning as L
import numpy as np
import torch
from torch.utils.data import DataLoader, TensorDataset

from ..actuation import PARAM_DIM, ParamBounds, mirror_params
from ..conditions import XI_DIM, mirror_xi
from .normalization import BOUNDS_TOLERANCE, PARAM_COMPONENT_NAMES, Normalization, split_indices

__all__ = ["WarmStartDataModule"]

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
