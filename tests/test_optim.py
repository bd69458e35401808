"""The budgeted CMA-ES refiner on known functions."""

import dataclasses

import cma
import numpy as np
import pytest

from spirob_olr.actuation import ParamBounds
from spirob_olr.optim import CMAESConfig, refine_cmaes
from spirob_olr.problem import FunctionProblem

D = 24
BOX = ParamBounds(np.full(D, -1.0), np.full(D, 1.0))
SHIFT = np.linspace(-0.5, 0.5, D)
# one run, no restarts (the pipeline's settings come from conf/optimizer/cmaes.yaml)
PLAIN = CMAESConfig(sigma0=0.15, popsize=16, stall_generations=0, restart_kick=0.0, restart_popsize_factor=1.0)


def sphere(p):
    return np.sum((p - SHIFT) ** 2, axis=1)


def nonsmooth(p):
    return np.sum(np.abs(p - SHIFT), axis=1) + np.floor(4 * np.abs(p[:, 0]))


@pytest.mark.parametrize("fn", [sphere, nonsmooth])
def test_cmaes_improves_within_the_exact_budget(fn):
    x0 = np.zeros(D)
    res = refine_cmaes(FunctionProblem(fn, BOX), x0, budget=300, seed=1, config=PLAIN)
    assert res.evaluations == 300 == len(res.costs)
    assert res.costs[0] == pytest.approx(fn(x0[None])[0])  # the start point counts
    assert res.best_cost < 0.5 * res.costs[0]
    assert res.best_cost == pytest.approx(res.costs.min())
    assert BOX.contains(res.best_x)


def test_budget_not_a_multiple_of_the_population_is_not_exceeded():
    res = refine_cmaes(FunctionProblem(sphere, BOX), np.zeros(D), budget=50, seed=0, config=PLAIN)
    assert res.evaluations == 50


def test_stop_on_first_success():
    problem = FunctionProblem(sphere, BOX, success_below=1.0)
    res = refine_cmaes(problem, np.zeros(D), budget=2000, seed=0, config=PLAIN, stop_on_success=True)
    # the generation in flight is rolled out as one batch, so at most a population is spent after it
    assert res.success and 0 <= res.evaluations - res.evals_to_success < PLAIN.popsize
    assert res.evaluations < 2000
    assert sphere(res.success_x[None])[0] <= 1.0
    assert not res.successes[: res.evals_to_success - 1].any() and res.successes[res.evals_to_success - 1]


def test_same_seed_same_run_different_seed_different_run():
    a = refine_cmaes(FunctionProblem(sphere, BOX), np.zeros(D), budget=100, seed=3, config=PLAIN)
    b = refine_cmaes(FunctionProblem(sphere, BOX), np.zeros(D), budget=100, seed=3, config=PLAIN)
    c = refine_cmaes(FunctionProblem(sphere, BOX), np.zeros(D), budget=100, seed=4, config=PLAIN)
    np.testing.assert_array_equal(a.costs, b.costs)
    assert not np.array_equal(a.costs, c.costs)


def test_restart_kick_restarts_from_the_best_point_so_far(monkeypatch):
    """Plain restarts go back to x0; with restart_kick they start near what earlier runs found."""
    starts = []

    class Recording(cma.CMAEvolutionStrategy):
        def __init__(self, x0, *args, **kwargs):
            starts.append(np.array(x0, dtype=float))
            super().__init__(x0, *args, **kwargs)

    monkeypatch.setattr(cma, "CMAEvolutionStrategy", Recording)  # the module refine_cmaes uses
    distance = {}
    for kick in (0.0, 0.05):
        starts.clear()
        config = dataclasses.replace(PLAIN, sigma0=0.1, popsize=4, stall_generations=1, restart_kick=kick)
        res = refine_cmaes(FunctionProblem(sphere, BOX), np.zeros(D), 400, seed=0, config=config)
        assert res.evaluations == 400 and len(starts) > 5  # exact budget over many restarts (stall_generations=1)
        np.testing.assert_allclose(starts[0], 0.5)  # the first run starts at x0 = 0, the box centre
        distance[kick] = [np.linalg.norm(2 * s - 1 - SHIFT) for s in starts]
    assert np.allclose(distance[0.0], distance[0.0][0])  # every plain restart is back at x0
    later = np.mean(distance[0.05][len(distance[0.05]) // 2:])
    assert later < 0.9 * distance[0.0][0]  # the kicked restarts keep the progress of earlier runs
    with pytest.raises(ValueError, match="restart_kick"):
        dataclasses.replace(PLAIN, restart_kick=1.5)


def test_restart_popsize_factor_grows_the_population_each_restart(monkeypatch):
    """IPOP: factor 2 doubles the population at every restart; the budget stays exact."""
    popsizes = []

    class Recording(cma.CMAEvolutionStrategy):
        def __init__(self, x0, sigma0, opts):
            popsizes.append(opts["popsize"])
            super().__init__(x0, sigma0, opts)

    monkeypatch.setattr(cma, "CMAEvolutionStrategy", Recording)
    config = dataclasses.replace(PLAIN, sigma0=0.1, popsize=4, stall_generations=1, restart_popsize_factor=2.0)
    res = refine_cmaes(FunctionProblem(sphere, BOX), np.zeros(D), 400, seed=0, config=config)
    assert res.evaluations == 400 and len(popsizes) >= 3
    assert popsizes == [4 * 2**k for k in range(len(popsizes))]
    with pytest.raises(ValueError, match="restart_popsize_factor"):
        dataclasses.replace(PLAIN, restart_popsize_factor=0.5)


def test_bad_budget_and_settings_are_named():
    with pytest.raises(ValueError, match="budget"):
        refine_cmaes(FunctionProblem(sphere, BOX), np.zeros(D), budget=0, seed=0, config=PLAIN)
    with pytest.raises(ValueError, match="sigma0"):
        dataclasses.replace(PLAIN, sigma0=-0.1)


def test_judge_only_the_start_and_the_final_best():
    """Full-budget runs that keep the best found skip the success test during the search."""
    judged = []

    def fn(p):
        return sphere(p)

    class Counting(FunctionProblem):
        def evaluate(self, params, judge=True):
            judged.append(judge)
            return super().evaluate(params, judge)

    res = refine_cmaes(Counting(fn, BOX, success_below=1.0), np.zeros(D), budget=200, seed=0, config=PLAIN,
                       judge_every=False)
    assert judged[0] and judged[-1] and not any(judged[1:-1])
    assert res.best_outcome["success"] == bool(sphere(res.best_x[None])[0] <= 1.0)
    with pytest.raises(ValueError, match="judge_every"):
        refine_cmaes(FunctionProblem(fn, BOX), np.zeros(D), budget=10, seed=0, config=PLAIN, stop_on_success=True,
                     judge_every=False)


# --- baseline refiners (DE, Nelder-Mead, SPSA) on the same known functions --------------

from spirob_olr.optim import refine_de, refine_nelder_mead, refine_spsa  # noqa: E402

BASELINES = [refine_de, refine_nelder_mead, refine_spsa]


@pytest.mark.parametrize("method", BASELINES, ids=lambda m: m.__name__)
@pytest.mark.parametrize("fn", [sphere, nonsmooth])
@pytest.mark.parametrize("budget", [97, 400])
def test_baselines_improve_on_the_start_and_never_exceed_the_budget(method, fn, budget):
    x0 = np.zeros(D)
    res = method(FunctionProblem(fn, BOX), x0, budget=budget, seed=2)
    assert res.evaluations == budget == len(res.costs)
    assert res.costs[0] == pytest.approx(fn(x0[None])[0])  # the start point is evaluation 1
    assert res.best_cost < res.costs[0]
    assert BOX.contains(res.best_x)


@pytest.mark.parametrize("method", BASELINES, ids=lambda m: m.__name__)
def test_baselines_are_deterministic_and_stop_on_success(method):
    a = method(FunctionProblem(sphere, BOX), np.zeros(D), budget=120, seed=5)
    b = method(FunctionProblem(sphere, BOX), np.zeros(D), budget=120, seed=5)
    np.testing.assert_array_equal(a.costs, b.costs)
    start = sphere(np.zeros((1, D)))[0]
    res = method(FunctionProblem(sphere, BOX, success_below=0.9 * start), np.zeros(D), budget=2000, seed=0,
                 stop_on_success=True)
    assert res.success and res.evaluations < 2000


def test_baseline_scale_is_validated():
    with pytest.raises(ValueError, match="scale"):
        refine_de(FunctionProblem(sphere, BOX), np.zeros(D), budget=10, seed=0, scale=0.0)


def test_ws_cmaes_uses_good_source_solutions():
    """Warm-started from solutions near the optimum, WS-CMA-ES beats a cold start with the same budget."""
    from spirob_olr.optim import refine_ws_cmaes

    rng = np.random.default_rng(0)
    sources = np.clip(SHIFT + 0.05 * rng.standard_normal((40, D)), -1, 1)
    x0 = np.zeros(D)
    warm = refine_ws_cmaes(FunctionProblem(sphere, BOX), x0, budget=150, seed=1, source_x=sources,
                           source_costs=sphere(sources))
    cold = refine_cmaes(FunctionProblem(sphere, BOX), x0, budget=150, seed=1, config=PLAIN)
    assert warm.evaluations == 150 and warm.costs[0] == pytest.approx(sphere(x0[None])[0])
    assert warm.best_cost < 0.5 * cold.best_cost
