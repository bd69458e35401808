"""One source of truth: a library dataclass that mirrors a conf/ group either has no default for a field
or the same value as the composed conf/ (a default that disagrees silently gives library callers, tests and
benchmarks another setting than the pipeline)."""

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from spirob_olr.actuation import DEFAULT_BOUNDS, MotorSpec, ParamBounds
from spirob_olr.cli import load_config
from spirob_olr.conditions import Workspace
from spirob_olr.hardware.spec import (
    CameraSpec,
    DynamixelSpec,
    ExportSpec,
    HardwareConfig,
    ObstaclePlan,
    TrackerSpec,
    TrialPlan,
    VideoPlan,
)
from spirob_olr.learn.config import WarmStartConfig
from spirob_olr.objectives import ObjectiveWeights
from spirob_olr.optim.cmaes import CMAESConfig
from spirob_olr.problem import Problem
from spirob_olr.robot.design import SpiralDesign
from spirob_olr.robot.mjcf import ObjectSpec, SimOptions
from spirob_olr.success import GraspSuccessSpec

ROOT = Path(__file__).resolve().parents[1]

# dataclass -> {field: its key in the composed config}; None: the whole section named by the class's entry
MIRRORS = {
    SpiralDesign: "robot",
    ObjectSpec: "object",
    SimOptions: "sim",
    ObjectiveWeights: "objective",
    GraspSuccessSpec: "success",
    CMAESConfig: "optimizer",
    WarmStartConfig: "model",
    Workspace: "workspace",
    TrialPlan: "hardware.trials",
    ObstaclePlan: "hardware.obstacle",
    VideoPlan: "hardware.video",
    ExportSpec: "hardware.export",
    CameraSpec: "hardware.camera",
    TrackerSpec: "hardware.tracker",
    DynamixelSpec: "hardware.dynamixel",
    HardwareConfig: "hardware",
    MotorSpec: {"command_rate_hz": "actuation.motor.command_rate_hz",
                "rate_limit_mm_s": "actuation.motor.rate_limit_mm_s",
                "stroke_mm": "robot.stroke_mm", "start_limit": "sim.slack_fraction"},
    Problem: {"horizon_s": "horizon_s", "weights": "objective", "grasp_spec": "success",
              "max_direction_error_deg": "success.max_direction_error_deg",
              "min_hold_fraction": "success.min_hold_fraction", "phase_width": "actuation.phase_width",
              "motor": "actuation.motor", "verify_timestep_divisor": "success.verify_timestep_divisor",
              "verify_worst_cost": "success.verify_worst_cost"},
}
# fields that are not configuration: the objects a Problem binds
NOT_CONFIG = {Problem: {"engine", "condition", "bounds"}}


@pytest.fixture(scope="module")
def cfg():
    return load_config([], str(ROOT / "conf"))


def _lookup(cfg, key):
    node = cfg
    for part in key.split("."):
        node = node[part]
    return node


def _plain(value):
    """A default as the config writes it: dataclasses as dicts, tuples as lists."""
    if dataclasses.is_dataclass(value):
        return {f.name: _plain(getattr(value, f.name)) for f in dataclasses.fields(value)}
    if isinstance(value, (tuple, list)):
        return [_plain(v) for v in value]
    return value


def _default(f):
    if f.default is not dataclasses.MISSING:
        return f.default
    if f.default_factory is not dataclasses.MISSING:
        return f.default_factory()
    return dataclasses.MISSING


def _cases():
    for cls, keys in MIRRORS.items():
        for f in dataclasses.fields(cls):
            if f.name in NOT_CONFIG.get(cls, ()):
                continue
            key = keys.get(f.name) if isinstance(keys, dict) else f"{keys}.{f.name}"
            yield pytest.param(cls, f, key, id=f"{cls.__name__}.{f.name}")


@pytest.mark.parametrize("cls, f, key", list(_cases()))
def test_a_library_default_equals_its_conf_value(cfg, cls, f, key):
    assert key is not None, f"{cls.__name__}.{f.name}: no conf key mapped (add it to MIRRORS or NOT_CONFIG)"
    conf_value = _lookup(cfg, key)
    default = _default(f)
    if default is dataclasses.MISSING:
        return
    plain = _plain(default)
    if isinstance(conf_value, dict) and isinstance(plain, dict):  # a nested spec: the fields it shares
        conf_value = {k: conf_value[k] for k in plain}
    assert plain == conf_value, f"{cls.__name__}.{f.name} defaults to {plain!r}, but {key} is {conf_value!r}"


def test_the_default_parameter_box_is_the_conf_box(cfg):
    conf_box = ParamBounds.from_dict(cfg["actuation"]["bounds"])
    assert np.array_equal(DEFAULT_BOUNDS.lower, conf_box.lower) and np.array_equal(DEFAULT_BOUNDS.upper, conf_box.upper)


def test_the_check_fails_on_a_disagreeing_default(cfg):
    """The check itself can fail: a dataclass whose default differs from conf/ is caught."""

    @dataclasses.dataclass
    class Drifted:
        timestep_s: float = 0.001

    f = dataclasses.fields(Drifted)[0]
    with pytest.raises(AssertionError, match="sim.timestep_s"):
        test_a_library_default_equals_its_conf_value(cfg, Drifted, f, "sim.timestep_s")


@pytest.mark.parametrize("missing", ["motor", "verify_timestep_divisor"])
def test_a_problem_names_its_motors_and_its_re_check(missing):
    """conf/ sets both (80 mm/s motors, re-check at timestep / 4): the library does not guess either."""
    given = {"motor": None, "verify_timestep_divisor": 1}
    del given[missing]
    with pytest.raises(TypeError, match=missing):
        Problem(None, None, None, **given)
