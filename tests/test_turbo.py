"""TuRBO-1: the trust-region rules, the GP-guided search, restarts, the GP training cap and its RNG hygiene.

Budget, determinism and stop-on-success for TuRBO are checked with every other method in test_refiners.py.
"""

import numpy as np
import pytest
import torch

from boxes import SHIFT, X0, Box, D
from spirob_olr.optim.turbo import TrustRegion, refine_turbo
from spirob_olr.problem import FunctionProblem

BOX = Box(np.full(D, -1.0), np.full(D, 1.0))


def sphere(p):
    return np.sum((p - SHIFT) ** 2, axis=1)


class Recording(FunctionProblem):
    def __init__(self, fn, bounds):
        super().__init__(fn, bounds)
        self.batches = []

    def evaluate(self, params, judge=True):
        self.batches.append(np.array(params, dtype=float))
        return super().evaluate(params, judge)


def region(**kw):
    return TrustRegion(**{"length": 0.4, "best_cost": 1.0, "success_tolerance": 3, "failure_tolerance": 2,
                          "length_min": 0.1, "length_max": 1.6, **kw})


def test_successes_in_a_row_double_the_length_up_to_the_cap():
    tr = region()
    for cost in (0.9, 0.8):
        assert not tr.update(np.array([cost, 2.0]))
    assert tr.length == 0.4 and tr.successes == 2
    tr.update(np.array([0.7]))
    assert tr.length == 0.8 and tr.successes == 0 and tr.best_cost == 0.7
    tr = region(length=1.2)
    for cost in (0.9, 0.8, 0.7):
        tr.update(np.array([cost]))
    assert tr.length == 1.6


def test_failures_halve_the_length_and_trigger_a_restart_below_the_minimum():
    tr = region(length=0.4)
    assert not tr.update(np.array([1.0 - 5e-4]))  # a gain below 1e-3 of |best| is no success
    assert tr.failures == 1
    assert not tr.update(np.array([1.5]))
    assert tr.length == 0.2 and tr.failures == 0
    tr.update(np.array([0.5]))  # a success resets the failure count
    assert tr.successes == 1 and tr.failures == 0
    assert [tr.update(np.array([0.6])) for _ in range(4)] == [False, False, False, True]
    assert tr.length == 0.05  # 0.1 is not below length_min 0.1; the next halving is


def test_thompson_sampling_picks_what_the_gp_predicts_to_be_good():
    """GP fitted on 40 points of a 6-D sphere in unit coordinates, TR of side 0.8 around 0.5: the 16 picks beat
    the centre itself (0.175) and are 5x better on average than uniform points of the same box (0.09 vs 0.50)."""
    from torch.quasirandom import SobolEngine

    from spirob_olr.optim.turbo import fit_gp, thompson_candidates

    optimum = np.linspace(0.25, 0.75, D)

    def cost(z):
        return np.sum((z - optimum) ** 2, axis=1)

    z = np.random.default_rng(0).uniform(0.3, 0.7, (40, D))
    center = np.full(D, 0.5)
    torch.manual_seed(0)
    picks = thompson_candidates(fit_gp(z, cost(z)), center, 0.8, 16, 600, SobolEngine(D, scramble=True, seed=0))
    uniform = center + 0.8 * (np.random.default_rng(1).uniform(size=(200, D)) - 0.5)
    assert picks.shape == (16, D) and len(np.unique(picks, axis=0)) == 16  # without replacement
    assert ((picks >= 0) & (picks <= 1)).all()
    assert cost(picks).mean() < 0.75 * cost(center[None])[0]
    assert cost(picks).mean() < 0.4 * cost(uniform).mean()


def test_turbo_converges_on_a_sphere():
    """150 rollouts in 6-D: below 2 % of the start cost (0.05-0.3 % over seeds 0-4), the region shrunk."""
    res = refine_turbo(FunctionProblem(sphere, BOX), X0, budget=150, seed=0)
    assert res.evaluations == 150
    assert res.best_cost < 0.02 * res.costs[0]
    assert res.generations[-1]["length"] < 0.4


def test_a_flat_cost_shrinks_the_region_and_restarts_around_x0():
    """Nothing ever improves: every batch fails, the side halves each time, and each restart's
    initial design lies again within x0 +- scale."""
    problem = Recording(lambda p: np.ones(len(p)), BOX)
    res = refine_turbo(problem, X0, budget=1 + 16 * 9, seed=0, scale=0.2, length_min=0.15)
    assert res.evaluations == 145
    # failure_tolerance is ceil(6 / 16) = 1, so each run is its initial design and two batches (side 0.4 -> 0.2
    # -> 0.1 < 0.15); 145 = x0 + three runs of 48 rollouts, and the batch that spends the budget gets no summary
    restarts = [g["restart"] for g in res.generations]
    assert restarts == [0, 0, 1, 1, 2] and [g["length"] for g in res.generations[:2]] == [0.2, 0.1]
    batches = problem.batches
    assert len(batches[1]) == 16 and np.abs(batches[1] - X0).max() <= 2 * 0.2 + 1e-12  # raw = 2 x unit
    run1_design = batches[2 + restarts.index(1)]  # after x0, run 0's design and run 0's iterations
    assert len(run1_design) == 16 and np.abs(run1_design - X0).max() <= 2 * 0.2 + 1e-12


def test_the_gp_training_set_is_capped():
    res = refine_turbo(FunctionProblem(sphere, BOX), X0, budget=120, seed=1, max_train=24)
    assert max(g["train_points"] for g in res.generations) == 24
    assert res.best_cost < 0.5 * res.costs[0]


def test_non_finite_costs_are_recorded_and_do_not_stop_the_search():
    def half_infinite(p):
        return np.where(p[:, 0] > 0.1, np.inf, sphere(p))

    res = refine_turbo(FunctionProblem(half_infinite, BOX), X0, budget=80, seed=0)
    assert res.evaluations == 80 and np.isinf(res.costs).any()
    assert np.isfinite(res.best_cost) and res.best_cost < res.costs[0]


def test_callers_torch_rng_and_threads_are_left_alone():
    threads = torch.get_num_threads()
    torch.manual_seed(123)
    expected = torch.rand(3)
    torch.manual_seed(123)
    refine_turbo(FunctionProblem(sphere, BOX), X0, budget=40, seed=0)
    np.testing.assert_array_equal(torch.rand(3).numpy(), expected.numpy())
    assert torch.get_num_threads() == threads


@pytest.mark.parametrize("bad, match", [({"popsize": 0}, "popsize"), ({"scale": 0.0}, "scale"),
                                         ({"n_candidates": 8}, "n_candidates"), ({"max_train": 1}, "max_train"),
                                         ({"length_min": 2.0}, "length_min"), ({"failure_tolerance": 0},
                                                                               "failure_tolerance")])
def test_bad_settings_are_named(bad, match):
    with pytest.raises(ValueError, match=match):
        refine_turbo(FunctionProblem(sphere, BOX), X0, budget=20, seed=0, **bad)


def test_turbo_runs_on_the_real_problem_within_budget():
    """The grasp problem behind the same seam (34 rollouts: x0, the initial design, one TS batch, one more)."""
    from spirob_olr.actuation import DEFAULT_BOUNDS, neutral_p
    from spirob_olr.conditions import TaskCondition
    from spirob_olr.pipeline.physics import PROBE_OBJECT
    from spirob_olr.problem import Problem
    from spirob_olr.robot import SceneSpec
    from spirob_olr.sim import RolloutEngine

    problem = Problem(RolloutEngine(SceneSpec(), nthread=2), TaskCondition.grasp(*PROBE_OBJECT), DEFAULT_BOUNDS,
                      motor=None, verify_timestep_divisor=1)
    res = refine_turbo(problem, neutral_p(), budget=34, seed=0)
    assert res.evaluations == 34 and np.isfinite(res.costs).all()
    assert res.costs[0] == pytest.approx(problem.evaluate(neutral_p()[None]).cost[0])
    assert res.best_cost < res.costs[0] and DEFAULT_BOUNDS.contains(res.best_x)
