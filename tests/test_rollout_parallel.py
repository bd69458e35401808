"""A batch's results do not depend on the rollout threads: Problem.evaluate on 1 and on 2 MuJoCo threads gives the
same costs and outcomes bit for bit (the parallel-efficiency figures of benchmarks/rollout_speed.py compare the
same work), and the engine's divergence flags catch NaN, infinite and out-of-bounds samples."""

from pathlib import Path

import numpy as np
import pytest

from spirob_olr.cli import load_config
from spirob_olr.conditions import TaskCondition
from spirob_olr.config import problem_spec_from_cfg
from spirob_olr.sim import RolloutEngine
from spirob_olr.sim.engine import DIVERGENCE_EXTENT_M, DIVERGENCE_SPEED_MPS

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def spec():
    """The configured model (conf/config.yaml as the pipeline runs it)."""
    return problem_spec_from_cfg(load_config([], str(ROOT / "conf")))


def _params(spec, n: int, seed: int) -> np.ndarray:
    """(n, 24) p uniform in the configured search box."""
    lower, upper = spec.bounds.lower, spec.bounds.upper
    return lower + np.random.default_rng(seed).uniform(size=(n, lower.size)) * (upper - lower)


@pytest.mark.parametrize("condition, n", [(TaskCondition.grasp(-0.04, 0.40), 16),
                                          (TaskCondition.throw(0.1, 0.2, 135.0, 0.18), 8)], ids=["grasp", "throw"])
def test_evaluate_is_bit_identical_on_1_and_2_threads(spec, condition, n):
    """n random p; the grasp's 16 hold a success, so retention pushes and the finer-timestep re-check run too."""
    params = _params(spec, n, 0)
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
