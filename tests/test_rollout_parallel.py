"""A batch's results do not depend on the rollout threads: Problem.evaluate on 1 and on 2 MuJoCo threads gives the
same costs and outcomes bit for bit (the parallel-efficiency figures of benchmarks/rollout_speed.py compare the
same work), and the engine's divergence flags catch NaN, infinite and out-of-bounds samples."""

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from spirob_olr.actuation import PARAM_LAYOUT, neutral_p
from spirob_olr.cli import load_config
from spirob_olr.conditions import TaskCondition
from spirob_olr.config import problem_spec_from_cfg
from spirob_olr.sim import RolloutEngine
from spirob_olr.sim.engine import DIVERGENCE_EXTENT_M, DIVERGENCE_SPEED_MPS
from spirob_olr.success import GraspSuccessSpec

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def spec():
    """The configured model (conf/config.yaml as the pipeline runs it)."""
    return problem_spec_from_cfg(load_config([], str(ROOT / "conf")))


def _params(spec, n: int, seed: int) -> np.ndarray:
    """(n, 24) p uniform in the configured search box."""
    lower, upper = spec.bounds.lower, spec.bounds.upper
    return lower + np.random.default_rng(seed).uniform(size=(n, lower.size)) * (upper - lower)


# A looser grasp test than the configured one. On the measured robot a full left curl catches the 15 mm object
# beside the middle of the body in the eye of its spiral, where it rattles (1 unit touching, ~180 deg of
# coverage): the configured test (240 deg, 3 units, 15 mm under 0.1 N) passes no such curl, and none of 16
# uniform p. This one passes the curl, so the grasp batch runs the retention pushes and the re-check at
# timestep / 4 (the thresholds do not matter here, only that those code paths run on both thread counts).
LOOSE = GraspSuccessSpec(min_coverage_deg=60.0, min_units_in_contact=1, push_duration_s=0.1,
                         max_push_displacement_m=0.05)


def _left_curl_p() -> np.ndarray:
    """p whose commands are the constant (u_L, u_R) = (1, 0): b0 = 1/2, kappa g s = 1/2."""
    p = neutral_p()
    p[PARAM_LAYOUT["s0"]] = 0.5
    p[PARAM_LAYOUT["a"]] = 1.0
    return p


@pytest.mark.parametrize("condition, n", [(TaskCondition.grasp(-0.12, 0.20), 16),
                                          (TaskCondition.throw(0.1, 0.2, 135.0, 0.18), 8)], ids=["grasp", "throw"])
def test_evaluate_is_bit_identical_on_1_and_2_threads(spec, condition, n):
    """n random p; the grasp's batch is a left curl and 15 random p with the loose grasp test: the curl passes
    it (at the timestep and at timestep / 4), so retention pushes and the finer-timestep re-check run too."""
    params = _params(spec, n, 0)
    if not condition.is_throw:
        spec = dataclasses.replace(spec, grasp_spec=LOOSE)
        params = np.vstack([_left_curl_p(), params[1:]])
    one, two = (spec.problem(RolloutEngine(spec.scene, nthread=k), condition).evaluate(params) for k in (1, 2))
    assert one.success.any() or condition.is_throw
    for key in one.__dataclass_fields__:
        a, b = getattr(one, key), getattr(two, key)
        assert a.dtype == b.dtype and np.array_equal(a, b, equal_nan=a.dtype.kind == "f"), key


def test_divergence_flags_catch_nan_inf_and_out_of_bounds_samples(spec):
    engine = RolloutEngine(spec.scene, nthread=2)
    problem = spec.problem(engine, TaskCondition.grasp(-0.04, 0.40))
    commands = problem.commands(_params(spec, 8, 1))[:, :50]
    commands, init, state, sensor = engine._simulate(commands, problem.object_xz, None, None, None)
    assert not engine._trajectory(commands, init, state, sensor).diverged.any()
    obj_pos, obj_vel = engine._sensor["object_pos"].start, engine._sensor["object_vel"].start
    sensor[1, 10, engine._samples[3]] = np.nan                       # a body sample
    sensor[2, 20, obj_pos] = np.inf                                  # the object's x
    sensor[3, 30, obj_vel + 2] = -np.inf                             # the object's z velocity
    sensor[4, 40, obj_vel] = 1.2 * DIVERGENCE_SPEED_MPS
    sensor[5, 0, engine._samples[0] + 2] = -1.2 * DIVERGENCE_EXTENT_M
    state[6, 5, 3] = np.nan                                          # a state entry
    diverged = engine._trajectory(commands, init, state, sensor).diverged
    assert diverged.tolist() == [False, True, True, True, True, True, True, False]
