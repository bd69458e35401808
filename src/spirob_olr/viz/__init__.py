"""Figures of rollouts (matplotlib, headless Agg backend)."""

from .snapshots import plot_rollout

__all__ = ["plot_rollout"]
