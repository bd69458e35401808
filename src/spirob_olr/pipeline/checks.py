"""Fail before any work starts: every config value checked, the offending key named."""

from __future__ import annotations

import math
from typing import Any, Mapping

from ..config import cmaes_from_cfg, problem_spec_from_cfg, workspace_from_cfg
from ..errors import ConfigError
from ..learn.config import START_KINDS, WarmStartConfig
from ..schema import validate_config
from ..strict import from_mapping
from .comparisons import ABLATIONS, BASELINES, PAPER_METHOD
from .settings import setting_of

__all__ = ["check_config", "KNOWN_OPTIMIZERS"]

KNOWN_OPTIMIZERS = ("cmaes",)


def check_config(cfg: Mapping[str, Any]) -> dict[str, Any]:
    """Type-check ``cfg`` and validate every value; returns the validated plain dict."""
    cfg = validate_config(cfg)
    if cfg["optimizer"]["name"] not in KNOWN_OPTIMIZERS:
        raise ConfigError(f"optimizer.name: unknown optimizer {cfg['optimizer']['name']!r}; "
                          f"known: {list(KNOWN_OPTIMIZERS)}")
    profile = cfg["profile"]
    if cfg["optimizer"]["budget"] < 1:
        raise ConfigError(f"optimizer.budget must be a positive number of rollouts, got {cfg['optimizer']['budget']}")
    if not profile["settings"]:
        raise ConfigError("profile.settings is empty: name at least one entry of settings")
    for name in profile["settings"]:
        task = setting_of(cfg, name)["task"]  # names the bad setting
        block = profile[task]
        for key in ("n_train", "n_test"):
            if block[key] < 1:
                raise ConfigError(f"profile.{task}.{key} must be >= 1 (an empty condition set), got {block[key]}")
        for key in ("expert_budget", "refine_budget"):
            if block[key] < 1:
                raise ConfigError(f"profile.{task}.{key} must be a positive number of rollouts, got {block[key]}")
    for method in profile["baselines"]["methods"]:
        if method not in BASELINES or method == PAPER_METHOD:
            known = [m for m in BASELINES if m != PAPER_METHOD]
            raise ConfigError(f"profile.baselines.methods: unknown baseline {method!r}; known: {known} "
                              f"({PAPER_METHOD!r}, the paper's method, runs on every test condition: refine_nn)")
    for name in profile["baselines"]["settings"]:
        if name not in profile["settings"]:
            raise ConfigError(f"profile.baselines.settings: {name!r} is not run by this profile "
                              f"(profile.settings = {profile['settings']})")
    for name in profile["ablations"]["names"]:
        if name not in ABLATIONS:
            raise ConfigError(f"profile.ablations.names: unknown ablation {name!r}; known: {list(ABLATIONS)}")
    if profile["ablations"]["cost_start"] not in START_KINDS:
        raise ConfigError(f"profile.ablations.cost_start: unknown warm start {profile['ablations']['cost_start']!r}; "
                          f"known: {list(START_KINDS)}")
    if profile["ablations"]["names"] and "grasp" not in profile["settings"]:
        raise ConfigError("profile.ablations.names: the ablations are on grasping; add grasp to profile.settings")
    for section in ("baselines", "ablations"):
        if profile[section]["n_test"] < 1:
            raise ConfigError(f"profile.{section}.n_test must be >= 1, got {profile[section]['n_test']}")
    if cfg["parallel"]["nthread"] < 1 or cfg["parallel"]["n_jobs"] == 0:
        raise ConfigError(f"parallel.nthread must be >= 1 and parallel.n_jobs != 0, got {cfg['parallel']}")
    if cfg["horizon_s"] <= 0:
        raise ConfigError(f"horizon_s must be positive, got {cfg['horizon_s']}")
    success = cfg["success"]  # the Problem's own success settings (checked there too, but only after set-up)
    if success["verify_timestep_divisor"] < 1:
        raise ConfigError(f"success.verify_timestep_divisor must be a positive integer (1 = no re-check), "
                          f"got {success['verify_timestep_divisor']}")
    if not 0.0 <= success["min_hold_fraction"] <= 1.0:
        raise ConfigError(f"success.min_hold_fraction must lie in [0, 1], got {success['min_hold_fraction']}")
    if not success["max_direction_error_deg"] > 0:
        raise ConfigError(f"success.max_direction_error_deg must be positive, got {success['max_direction_error_deg']}")
    scene = problem_spec_from_cfg(cfg).scene  # each constructor names its bad value
    cmaes_from_cfg(cfg)
    from_mapping(WarmStartConfig, cfg["model"], "model")  # names a bad model.* value (e.g. its start)
    ws = workspace_from_cfg(cfg)
    # the nearest point of the box must be within the robot's length of the base
    (x0, x1), (z0, z1) = ws.x_range_m, ws.z_range_m
    nearest = math.hypot(min(max(0.0, x0), x1), min(max(0.0, z0), z1))
    reach = scene.design.units().total_length  # the free body, past the clamped units
    if nearest > reach:
        raise ConfigError(f"workspace: the box {ws.x_range_m} x {ws.z_range_m} m lies outside the robot's reach "
                          f"({reach:.3f} m from the base)")
    return cfg
