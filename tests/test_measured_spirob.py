"""The measured SpiRob (conf/robot/measured_spirob.yaml) against its data (conf/benchmark/measured_spirob.yaml):
the configured stiffness is the fit of the static load test, and the benchmark's test rig on the MuJoCo model
(benchmarks/measured_spirob.py: one hinge free, the others locked) gives the spring's static deflection and the
configured damping ratio."""

import math
import sys
from pathlib import Path

import numpy as np
import pytest

from spirob_olr.cli import load_config
from spirob_olr.config import scene_from_cfg

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))
import measured_spirob as bench  # noqa: E402  (benchmarks/ is not a package)


@pytest.fixture(scope="module")
def composed():
    """(pipeline config on robot=measured_spirob, the benchmark's options)."""
    cfg = load_config([], str(ROOT / "conf"), "benchmark/measured_spirob")
    return cfg, cfg.pop("benchmark")


def _joint(opts, number):
    return next(j for j in opts["joints"] if j["joint"] == number)


def test_configured_stiffness_profile_is_the_fit_of_the_measured_data(composed):
    cfg, opts = composed
    units = scene_from_cfg(cfg).design.units()
    assert units.n == 13  # the source's 13 joints
    fits, knots = [], []
    for joint in opts["joints"]:
        k, _ = bench.fit_stiffness(joint["lever_m"], *bench.static_points(joint, opts["limit_deg"]))
        fits.append(round(k, 3))
        knots.append(round(float(units.hinge_s[joint["joint"] - 1]), 3))
    assert cfg["robot"]["stiffness_profile_nm_per_rad"] == fits
    assert cfg["robot"]["stiffness_profile_s"] == knots


def test_model_static_deflection_of_joint_13_is_the_linear_spring_prediction(composed):
    cfg, opts = composed
    joint, hinge = _joint(opts, 13), 12
    k = float(scene_from_cfg(cfg).design.units().stiffness[hinge])
    mass_kg = 0.180  # the source's 15 deg point
    expected = math.degrees(bench.linear_deflection(k, mass_kg * bench.G * joint["lever_m"]))
    model = bench.locked_model(cfg, hinge, opts["timestep_s"])
    angle, locked = bench.static_deflection(model, hinge, joint["lever_m"], mass_kg, opts["static_max_s"],
                                            opts["rest_speed_deg_s"])
    assert angle == pytest.approx(expected, abs=0.1) and 10.0 < angle < 25.0
    assert locked < 0.1  # the other hinges stay put


def test_model_ring_down_of_joint_8_has_the_configured_damping_ratio(composed):
    cfg, opts = composed
    hinge = 7
    model = bench.locked_model(cfg, hinge, opts["timestep_s"])
    omega, zeta = bench.ring_down(model, hinge, opts["ringdown_start_deg"], opts["ringdown_periods"])
    assert zeta == pytest.approx(0.13, abs=0.02)
    assert np.isfinite(omega) and omega > 0
