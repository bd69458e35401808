"""One rollout engine per scene and thread count per process (pipeline workers, hardware trials)."""

from __future__ import annotations

import functools

from ..robot.mjcf import SceneSpec
from .engine import RolloutEngine

__all__ = ["cached_engine"]


@functools.lru_cache(maxsize=4)
def cached_engine(scene: SceneSpec, nthread: int) -> RolloutEngine:
    """One RolloutEngine per scene and thread count per worker process."""
    return RolloutEngine(scene, nthread=nthread)
