"""Robot geometry (log-spiral design) and MJCF scene generation."""

from .design import DesignError, SpiralDesign, UnitGeometry, solve_growth_rate
from .mjcf import ObjectSpec, ObstacleSpec, SceneSpec, SimOptions, body_sample_layout, build_scene

__all__ = [
    "DesignError", "SpiralDesign", "UnitGeometry", "solve_growth_rate",
    "ObjectSpec", "ObstacleSpec", "SceneSpec", "SimOptions", "body_sample_layout", "build_scene",
]
