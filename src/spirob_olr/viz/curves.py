"""Curves: warm-start training history and anytime success of the refiners.

Anytime success after n evaluations is the fraction of a setting's test
conditions whose first success came within n rollouts (``evals_to_success <= n``;
a record without success never counts). For records that stop at the first
success (the refinement evaluation) the curve ends, at n = budget, at the
success rate.
"""

from __future__ import annotations

import math
from numbers import Integral
from typing import Mapping, Optional, Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .common import check_records, method_style  # noqa: E402

__all__ = ["anytime_curve", "anytime_table", "plot_anytime", "plot_training_curves"]


def _evals_to_success(records: Sequence[Mapping], what: str) -> np.ndarray:
    """(n,) float evaluations to first success, inf where there was none; ValueError on a bad value."""
    out = np.full(len(records), np.inf)
    for i, r in enumerate(records):
        e = r["evals_to_success"]
        if e is None:
            if r.get("success"):
                raise ValueError(f"{what}: record {i} ({r.get('condition_id', '?')}) has success=True but "
                                 f"evals_to_success=None; its first success cannot be placed on the curve")
            continue
        if isinstance(e, bool) or not isinstance(e, Integral) or e < 1:
            raise ValueError(f"{what}: record {i} ({r.get('condition_id', '?')}) has evals_to_success={e!r}; "
                             f"expected None or an integer >= 1")
        out[i] = e
    return out


def _budget(records: Sequence[Mapping], budget: Optional[int], what: str) -> int:
    if budget is None:
        if any("budget" not in r for r in records):
            raise ValueError(f"{what}: pass budget=..., some records lack a 'budget' key")
        budget = max(r["budget"] for r in records)
    if isinstance(budget, bool) or not isinstance(budget, Integral) or budget < 1:
        raise ValueError(f"{what}: budget must be an integer >= 1 (evaluations), got {budget!r}")
    return int(budget)


def anytime_curve(records: Sequence[Mapping], budget: Optional[int] = None) -> tuple[np.ndarray, np.ndarray]:
    """(n_grid, rate): n_grid = 1, 2, ..., budget evaluations (int, (budget,)); rate[j] = fraction of
    records with ``evals_to_success <= n_grid[j]`` (float in [0, 1], non-decreasing).

    records: refinement records with ``evals_to_success`` (None or int >= 1)
    and ``success``; budget: grid end (default: the largest record budget).
    """
    records = check_records(records, "anytime_curve", ("evals_to_success",))
    budget = _budget(records, budget, "anytime_curve")
    first = np.sort(_evals_to_success(records, "anytime_curve"))
    n_grid = np.arange(1, budget + 1)
    # count of first successes at or before each n: searchsorted on the sorted firsts, O(n log n)
    rate = np.searchsorted(first, n_grid, side="right") / len(records)
    return n_grid, rate


def anytime_table(records: Sequence[Mapping], budget: Optional[int] = None) -> list[dict]:
    """Rows ``{"evaluations": n, "success_rate": r}`` of :func:`anytime_curve` (for a DVC plot CSV / JSON)."""
    n_grid, rate = anytime_curve(records, budget)
    return [{"evaluations": int(n), "success_rate": float(r)} for n, r in zip(n_grid, rate)]


def plot_anytime(settings: Mapping[str, Mapping[str, Sequence[Mapping]]], budget: Optional[int] = None,
                 log_x: bool = True, ncols: Optional[int] = None):
    """Success rate vs evaluations, one panel per setting, one step line per method.

    settings: setting name (e.g. "grasp", "throw135") -> {method name (e.g.
        "cmaes", "de") -> its records}. budget: common grid end; default per
        panel, the largest budget among that panel's records, so every
        method of a setting is drawn over the same range.
    log_x: logarithmic evaluation axis (a warm start often succeeds within
        tens of rollouts of a thousands-rollout budget).
    Each line's label ends with its final success rate.
    """
    if not settings:
        raise ValueError("plot_anytime: no settings given; pass {setting: {method: records}}")
    names = list(settings)
    ncols = ncols or min(len(names), 4)
    nrows = math.ceil(len(names) / ncols)
    fig, axes = plt.subplots(nrows, ncols, figsize=(4.2 * ncols, 3.4 * nrows), squeeze=False, sharey=True)
    for ax, name in zip(axes.flat, names):
        methods = settings[name]
        if not methods:
            raise ValueError(f"plot_anytime: setting {name!r} has no methods")
        all_recs = [r for recs in methods.values() for r in recs]
        panel_budget = budget if budget is not None else _budget(
            check_records(all_recs, f"plot_anytime[{name!r}]", ("evals_to_success",)), None, "plot_anytime")
        for i, (method, recs) in enumerate(methods.items()):
            n_grid, rate = anytime_curve(check_records(recs, f"plot_anytime[{name!r}][{method!r}]",
                                                       ("evals_to_success",)), panel_budget)
            label, color = method_style(method, i)
            ax.step(n_grid, rate, where="post", color=color, lw=1.6, label=f"{label} ({100 * rate[-1]:.1f} %)",
                    gid=f"anytime:{method}")
        if log_x:
            ax.set_xscale("log")
        ax.set_xlim(1, panel_budget)
        ax.set_ylim(-0.02, 1.02)
        ax.set_title(name, fontsize=10)
        ax.set_xlabel("evaluations (rollouts)")
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=7, loc="upper left")
    for ax in axes[:, 0]:
        ax.set_ylabel("success rate")
    for ax in list(axes.flat)[len(names):]:
        ax.set_visible(False)
    fig.tight_layout()
    return fig


def _history_series(history: Mapping[str, Sequence[float]]) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    if "train_loss" not in history or len(history["train_loss"]) == 0:
        raise ValueError(f"plot_training_curves: history needs a non-empty 'train_loss' list, got keys "
                         f"{sorted(history)}")
    series = {k: np.asarray(history[k], dtype=float) for k in ("train_loss", "val_loss") if len(history.get(k, []))}
    n = len(series["train_loss"])
    epochs = np.asarray(history.get("epoch", np.arange(1, n + 1)), dtype=float)
    for k, v in {"epoch": epochs, **series}.items():
        if v.shape != (n,):
            raise ValueError(f"plot_training_curves: history[{k!r}] has {v.size} values, train_loss has {n}")
    return epochs, series


def plot_training_curves(history: Mapping[str, Sequence[float]], title: str = "warm-start training",
                         best_epoch: int | None = None):
    """Train and validation loss (unit-box MSE) per epoch.

    history: plain dict of lists, as TrainResult.history: ``train_loss``
    (required), optional ``val_loss`` (same length) and ``epoch`` (default
    1..E). Log y axis when every value is positive. best_epoch: the epoch
    whose weights were kept (early stopping), marked by a vertical line.
    """
    epochs, series = _history_series(history)
    fig, ax = plt.subplots(figsize=(5.6, 3.6))
    styles = {"train_loss": ("train", "tab:blue"), "val_loss": ("validation", "tab:orange")}
    for key, values in series.items():
        label, color = styles[key]
        ax.plot(epochs, values, color=color, lw=1.5, label=f"{label} (final {values[-1]:.3g})", gid=key)
    if best_epoch is not None:
        ax.axvline(best_epoch, color="0.4", ls="--", lw=1, label=f"kept: epoch {best_epoch}", gid="best_epoch")
    values = np.concatenate(list(series.values()))
    if np.all(np.isfinite(values) & (values > 0)):
        ax.set_yscale("log")
    ax.set_xlabel("epoch")
    ax.set_ylabel("loss (unit-box MSE)")
    ax.set_title(title, fontsize=10)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig
