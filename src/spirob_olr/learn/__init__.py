"""Learn step of optimize-learn-refine: the neural warm start p_hat = f_theta(xi), Eq. (nn_predict)."""

from .config import ACTIVATIONS, START_KINDS, WarmStartConfig
from .data import PARAM_COMPONENT_NAMES, Normalization, WarmStartDataModule, split_indices
from .model import WarmStartModel
from .train import TrainResult, train_warmstart, unit_box_errors

__all__ = [
    "ACTIVATIONS",
    "START_KINDS",
    "WarmStartConfig",
    "PARAM_COMPONENT_NAMES",
    "Normalization",
    "WarmStartDataModule",
    "split_indices",
    "WarmStartModel",
    "TrainResult",
    "train_warmstart",
    "unit_box_errors",
]
