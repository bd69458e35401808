"""Batched rollout engine and typed trajectories."""

from .engine import RolloutEngine, Trajectory

__all__ = ["RolloutEngine", "Trajectory"]
