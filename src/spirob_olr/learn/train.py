"""Supervised regression of the warm-start predictor on expert pairs, optionally tracked in MLflow."""

from __future__ import annotations

import math
import os
import sys
import tempfile
import time
import warnings
from dataclasses import asdict, dataclass, field
from pathlib import Path

import lightning as L
import numpy as np
import torch
from lightning.pytorch.callbacks import EarlyStopping, ModelCheckpoint
from lightning.pytorch.loggers import MLFlowLogger

from ..actuation import PARAM_LAYOUT, ParamBounds
from .config import WarmStartConfig
from .data import WarmStartDataModule
from .model import WarmStartModel

__all__ = ["TrainResult", "train_warmstart", "unit_box_errors"]

DEFAULT_EXPERIMENT = "warmstart"


@dataclass(frozen=True)
class TrainResult:
    """model: the trained predictor (eval mode); metrics: see :func:`train_warmstart`; train_time_s: fit wall time.

    history: per-epoch curves as plain JSON-ready lists: ``epoch`` (ints 1, 2, ..., epochs run),
    ``train_loss`` (floats: mean unit-box MSE over the epoch's training batches, weights changing within the
    epoch) and ``val_loss`` (unit-box MSE on the validation pairs after the epoch); ``val_loss`` is
    left out when there is no validation pair (M = 1), so the lists hold no NaN.
    """

    model: WarmStartModel
    metrics: dict[str, float]
    train_time_s: float
    history: dict[str, list[float]] = field(default_factory=dict)


class _EpochHistory(L.Callback):
    """Copies the epoch-level train_loss / val_loss that the model logs into plain lists.

    Read-only: it only reads ``trainer.callback_metrics``, so training is bit-identical with or
    without it. on_train_epoch_end runs after the epoch's validation loop, so both are the
    values of the same epoch.
    """

    def __init__(self) -> None:
        self.history: dict[str, list[float]] = {"epoch": [], "train_loss": [], "val_loss": []}

    def on_train_epoch_end(self, trainer, pl_module) -> None:
        metrics = trainer.callback_metrics
        self.history["epoch"].append(trainer.current_epoch + 1)
        for key in ("train_loss", "val_loss"):
            if key in metrics:
                self.history[key].append(float(metrics[key]))

    def result(self) -> dict[str, list[float]]:
        return {k: list(v) for k, v in self.history.items() if v}


class _BatchedMLFlowLogger(MLFlowLogger):
    """MLFlowLogger that keeps metrics in memory until :meth:`flush` (called at the end of fit): one
    SQLite write per epoch costs ~20 ms, more than the epoch itself. With ``keep_run_open`` the
    run belongs to the caller, who ends it."""

    def __init__(self, *, keep_run_open: bool, **kwargs):
        super().__init__(**kwargs)
        self._keep_run_open, self._pending = keep_run_open, []

    def log_metrics(self, metrics, step=None) -> None:
        from mlflow.entities import Metric

        now_ms = int(time.time() * 1000)
        self._pending += [Metric(key=k, value=float(v), timestamp=now_ms, step=step or 0) for k, v in metrics.items()]

    def flush(self) -> None:
        if self._pending:
            self.experiment.log_batch(self.run_id, metrics=self._pending)
            self._pending = []

    def finalize(self, status: str = "success") -> None:
        self.flush()
        if not self._keep_run_open:
            super().finalize(status)


def _mean(a: np.ndarray) -> float:
    return float(a.mean()) if a.size else math.nan


def unit_box_errors(model: WarmStartModel, xi: np.ndarray, z: np.ndarray, prefix: str) -> dict[str, float]:
    """Errors on xi (n, 6) against unit-box targets z (n, 24): ``<prefix>_loss`` (MSE),
    ``<prefix>_mae`` (all 24 components) and ``<prefix>_mae_<name>`` per PARAM_LAYOUT group; NaN for n = 0."""
    err = model.predict_unit(xi) - z
    out = {f"{prefix}_loss": _mean(err**2), f"{prefix}_mae": _mean(np.abs(err))}
    out.update({f"{prefix}_mae_{name}": _mean(np.abs(err[:, sl])) for name, sl in PARAM_LAYOUT.items()})
    return out


def train_warmstart(xi, p, bounds: ParamBounds, config: WarmStartConfig, work_dir: str | Path,
                    mlflow_tracking_uri: str | None = None, mlflow_experiment: str | None = None,
                    mlflow_run_id: str | None = None) -> TrainResult:
    """Fit f_theta on raw expert pairs xi (M, 6), p (M, 24) inside ``bounds``; deterministic for a config.seed.

    Returned (and, with a tracking URI, logged) metrics, losses and MAEs in unit-box units:
    train_loss, val_loss, val_mae, val_mae_<name> for every PARAM_LAYOUT name (computed with the
    kept weights; the val ones are NaN when M = 1 leaves no validation pair), n_train, n_val,
    train_time_s, epochs_run and best_epoch (the 1-based epoch whose weights are kept: the lowest
    validation loss with ``config.early_stopping_patience`` > 0, else the last). Per-epoch
    train_loss/val_loss curves are logged too, and returned in ``TrainResult.history`` (see
    :class:`TrainResult`).

    MLflow: with ``mlflow_run_id`` the metrics go into that existing run, which stays open;
    otherwise a new run is made in ``mlflow_experiment`` (default 'warmstart') with the config
    as params. ``work_dir`` is Lightning's default_root_dir; the best epoch's checkpoint lives in a
    temporary folder under it and is removed once read back.
    """
    data = WarmStartDataModule(xi, p, bounds, config.val_fraction, config.batch_size, config.seed,
                               mirror=config.mirror_augment)
    logger = None
    if mlflow_tracking_uri is not None:
        from .. import tracking

        if mlflow_run_id is None:
            experiment = mlflow_experiment or DEFAULT_EXPERIMENT
            tracking.configure(mlflow_tracking_uri, experiment)
            logger = _BatchedMLFlowLogger(experiment_name=experiment, tracking_uri=mlflow_tracking_uri,
                                          keep_run_open=False)
            logger.log_hyperparams(tracking.flatten_params({"model": asdict(config)}))
        else:
            tracking.disable_telemetry()
            logger = _BatchedMLFlowLogger(tracking_uri=mlflow_tracking_uri, run_id=mlflow_run_id, keep_run_open=True)
    threads = torch.get_num_threads()
    torch.set_num_threads(1)  # bit-identical reductions; a small MLP gains nothing from threads
    try:
        L.seed_everything(config.seed, workers=True, verbose=False)
        model = WarmStartModel(config, data.normalization)
        model.set_output_bias(data.z[data.train_idx].mean(axis=0))
        history = _EpochHistory()
        early_stop = config.early_stopping_patience > 0 and len(data.val_idx) > 0
        Path(work_dir).mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryDirectory(dir=work_dir, prefix="checkpoints-") as checkpoint_dir:
            best = ModelCheckpoint(dirpath=checkpoint_dir, monitor="val_loss", mode="min", save_top_k=1,
                                   save_weights_only=True) if early_stop else None
            callbacks = [history, *((EarlyStopping(monitor="val_loss", mode="min",
                                                   patience=config.early_stopping_patience), best)
                                    if early_stop else ())]
            trainer = L.Trainer(
                max_epochs=config.max_epochs, deterministic=True, accelerator="cpu", devices=1,
                enable_progress_bar=sys.stderr.isatty() and not os.environ.get("CI"), enable_model_summary=False,
                log_every_n_steps=1, default_root_dir=str(work_dir), enable_checkpointing=early_stop,
                logger=logger or False, num_sanity_val_steps=0, limit_val_batches=None if len(data.val_idx) else 0,
                callbacks=callbacks)
            with warnings.catch_warnings():
                warnings.filterwarnings("ignore", message=".*does not have many workers.*")  # in-memory tensors
                start = time.perf_counter()
                trainer.fit(model, datamodule=data)
                train_time_s = time.perf_counter() - start
            epochs_run = trainer.current_epoch
            best_epoch = epochs_run
            if best is not None and best.best_model_path:
                checkpoint = torch.load(best.best_model_path, map_location="cpu", weights_only=True)
                model.load_state_dict(checkpoint["state_dict"])
                best_epoch = int(checkpoint["epoch"]) + 1
    finally:
        torch.set_num_threads(threads)
    model.eval()
    tr, va = data.train_idx, data.val_idx
    metrics = {"train_loss": unit_box_errors(model, data.xi[tr], data.z[tr], "train")["train_loss"],
               **unit_box_errors(model, data.xi[va], data.z[va], "val"),
               "n_train": len(tr), "n_val": len(va), "train_time_s": train_time_s,
               "epochs_run": int(epochs_run), "best_epoch": int(best_epoch)}
    if logger is not None:
        logger.log_metrics(metrics, step=trainer.global_step)
        logger.flush()
    return TrainResult(model, metrics, train_time_s, history.result())
