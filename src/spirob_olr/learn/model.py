"""Warm-start predictor p_hat = f_theta(xi) of Eq. (nn_predict): an MLP ending in a sigmoid.

The network sees xi standardized with the train-set statistics and outputs z in
(0, 1)^24, the unit box of the ParamBounds, so every prediction lies inside
the bounds whatever xi is. The loss is the MSE in these unit-box coordinates,
which weighs every parameter by its share of the search box (the space that
CMA-ES refines in, with C0 = I).
"""

from __future__ import annotations

import json
from dataclasses import asdict
from pathlib import Path

import lightning as L
import numpy as np
import torch
from safetensors.torch import load_file, save_file
from torch import nn

from ..actuation import PARAM_DIM
from ..conditions import XI_DIM
from .config import WarmStartConfig
from .normalization import Normalization

__all__ = ["WarmStartModel", "WEIGHTS_FILE", "NORMALIZATION_FILE", "CONFIG_FILE"]

WEIGHTS_FILE, NORMALIZATION_FILE, CONFIG_FILE = "weights.safetensors", "normalization.json", "config.json"
_ACTIVATIONS = {"silu": nn.SiLU, "relu": nn.ReLU, "tanh": nn.Tanh}


class WarmStartModel(L.LightningModule):
    """f_theta: raw xi (n, 6) -> unit-box z (n, 24); ``predict`` maps raw xi to raw p."""

    def __init__(self, config: WarmStartConfig, normalization: Normalization):
        super().__init__()
        self.config, self.normalization = config, normalization
        widths = (XI_DIM, *config.hidden_sizes)
        layers = []
        for w_in, w_out in zip(widths[:-1], widths[1:]):
            layers += [nn.Linear(w_in, w_out), _ACTIVATIONS[config.activation]()]
        self.net = nn.Sequential(*layers, nn.Linear(widths[-1], PARAM_DIM), nn.Sigmoid())
        # restored from normalization.json, so kept out of the weights file
        self.register_buffer("xi_mean", torch.as_tensor(normalization.mean, dtype=torch.float32), persistent=False)
        self.register_buffer("xi_std", torch.as_tensor(normalization.std, dtype=torch.float32), persistent=False)

    def forward(self, xi: torch.Tensor) -> torch.Tensor:
        """Raw xi (n, 6) float32 -> z (n, 24) in (0, 1)."""
        return self.net((xi - self.xi_mean) / self.xi_std)

    def set_output_bias(self, z_mean: np.ndarray) -> None:
        """Start the sigmoid at the mean target z_mean (24,) (clipped to [0.01, 0.99]) instead of 0.5."""
        z = np.clip(np.asarray(z_mean, dtype=float), 0.01, 0.99)
        with torch.no_grad():
            self.net[-2].bias.copy_(torch.as_tensor(np.log(z / (1 - z)), dtype=torch.float32))

    def _step(self, batch, name: str) -> torch.Tensor:
        xi, z = batch
        loss = nn.functional.mse_loss(self(xi), z)
        self.log(name, loss, on_step=False, on_epoch=True, batch_size=len(xi))
        return loss

    def training_step(self, batch, batch_idx):
        return self._step(batch, "train_loss")

    def validation_step(self, batch, batch_idx):
        return self._step(batch, "val_loss")

    def configure_optimizers(self):
        opt = torch.optim.AdamW(self.parameters(), lr=self.config.learning_rate,
                                weight_decay=self.config.weight_decay)
        return {"optimizer": opt, "lr_scheduler": torch.optim.lr_scheduler.CosineAnnealingLR(
            opt, T_max=self.config.max_epochs)}

    def predict_unit(self, xi) -> np.ndarray:
        """Raw xi (..., 6) -> unit-box z (..., 24), float64 numpy, no gradients."""
        xi = np.asarray(xi, dtype=float)
        if xi.shape[-1:] != (XI_DIM,) or not np.all(np.isfinite(xi)):
            raise ValueError(f"xi must be a finite array of shape (..., {XI_DIM}), got shape {xi.shape}")
        with torch.inference_mode():
            z = self(torch.as_tensor(xi.reshape(-1, XI_DIM), dtype=torch.float32, device=self.device))
        return z.cpu().numpy().astype(float).reshape(*xi.shape[:-1], PARAM_DIM)

    def predict(self, xi) -> np.ndarray:
        """Warm start p_hat: raw xi (n, 6) -> raw p (n, 24), always inside the bounds."""
        return self.normalization.from_unit(self.predict_unit(xi))

    def save(self, directory: str | Path) -> Path:
        """Write weights.safetensors, normalization.json and config.json into ``directory``; returns it."""
        directory = Path(directory)
        directory.mkdir(parents=True, exist_ok=True)
        save_file({k: v.detach().cpu().contiguous() for k, v in self.state_dict().items()}, directory / WEIGHTS_FILE)
        (directory / NORMALIZATION_FILE).write_text(json.dumps(self.normalization.to_dict(), indent=2) + "\n")
        (directory / CONFIG_FILE).write_text(json.dumps(asdict(self.config), indent=2) + "\n")
        return directory

    @classmethod
    def load(cls, directory: str | Path) -> "WarmStartModel":
        """Rebuild a saved model from safetensors + JSON only (nothing is unpickled); in eval mode."""
        directory = Path(directory)
        config = WarmStartConfig(**json.loads((directory / CONFIG_FILE).read_text()))
        model = cls(config, Normalization.from_dict(json.loads((directory / NORMALIZATION_FILE).read_text())))
        model.load_state_dict(load_file(directory / WEIGHTS_FILE), strict=True)
        return model.eval()
