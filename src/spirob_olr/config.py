"""Plain config mappings (composed by Hydra into params.yaml) -> typed specs.

The library never reads config files; stages and the CLI load params.yaml or
compose conf/ and hand the resulting mappings to these functions.
"""

from __future__ import annotations

from dataclasses import fields
from typing import Any, Mapping, TypeVar

from .robot.design import DesignError, SpiralDesign
from .robot.mjcf import ObjectSpec, ObstacleSpec, SceneSpec, SimOptions

__all__ = ["from_mapping", "scene_from_cfg"]

T = TypeVar("T")


def from_mapping(cls: type[T], values: Mapping[str, Any] | None, section: str) -> T:
    """Build dataclass ``cls`` from ``values``; unknown keys raise an error naming ``section.key``."""
    values = dict(values or {})
    known = {f.name for f in fields(cls)}
    unknown = sorted(set(values) - known)
    if unknown:
        raise DesignError(
            f"unknown key(s) {[f'{section}.{k}' for k in unknown]}; {section} accepts {sorted(known)}"
        )
    return cls(**values)


def scene_from_cfg(cfg: Mapping[str, Any]) -> SceneSpec:
    """SceneSpec from the ``robot``, ``object``, ``sim`` and optional ``obstacle`` sections."""
    obstacle = cfg.get("obstacle")
    return SceneSpec(
        design=from_mapping(SpiralDesign, cfg.get("robot"), "robot"),
        object=from_mapping(ObjectSpec, cfg.get("object"), "object"),
        sim=from_mapping(SimOptions, cfg.get("sim"), "sim"),
        obstacle=from_mapping(ObstacleSpec, obstacle, "obstacle") if obstacle else None,
    )
