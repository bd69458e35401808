"""Every refiner through the registry (one signature) on known functions, and the nearest-neighbour warm start.

The direct calls of CMA-ES and the older baselines on the 24-D functions are in test_optim.py; these run
every method by name in 6-D (cheap enough for TuRBO's GP) and check what the registry adds: the shared
scale, the exact budget, determinism, stop-on-success and judge-only-the-best for every name alike.
"""

import inspect
from pathlib import Path

import numpy as np
import pytest
from hydra.utils import get_method

from boxes import SHIFT, X0, Box, D
from spirob_olr.actuation import mirror_params
from spirob_olr.cli import load_config
from spirob_olr.learn.nearest import nearest_expert, nearest_experts, nearest_indices
from spirob_olr.optim import method_options, refine, refiner_spec
from spirob_olr.problem import FunctionProblem

REFINERS = load_config([], str(Path(__file__).resolve().parents[1] / "conf"))["refiners"]
"""Every refiner's spec as the pipeline composes it (params.yaml's ``refiners``)."""
METHODS = sorted(REFINERS)
FIRST_BATCH = {"cmaes": 1, "de": 16, "nelder_mead": 1, "spsa": 3, "turbo": 1, "ws_cmaes": 1}
"""Rollouts in each method's first call of the objective (x0 is the first of them)."""
LAST_BATCH = {"cmaes": 16, "de": 16, "nelder_mead": 1, "spsa": 3, "turbo": 16, "ws_cmaes": 16}
"""Largest batch a method rolls out at once: what it may spend past its first success."""


BOX = Box(np.full(D, -1.0), np.full(D, 1.0))


def sphere(p):
    return np.sum((p - SHIFT) ** 2, axis=1)


def l1(p):
    return np.sum(np.abs(p - SHIFT), axis=1)


def options(method, fn=sphere):
    """WS-CMA-ES needs earlier solutions: 30 uninformative uniform points of the box with their costs."""
    if method != "ws_cmaes":
        return {}
    sources = np.random.default_rng(0).uniform(-1.0, 1.0, (30, D))
    return {"source_x": sources, "source_costs": fn(sources)}


class Recording(FunctionProblem):
    """Remembers every batch it evaluates and whether it was asked to judge it."""

    def __init__(self, fn, bounds, success_below=-np.inf):
        super().__init__(fn, bounds, success_below)
        self.batches, self.judged = [], []

    def evaluate(self, params, judge=True):
        self.batches.append(np.array(params, dtype=float))
        self.judged.append(judge)
        return super().evaluate(params, judge)


def run(method, problem, budget=101, seed=0, scale=0.2, stop_on_success=False, x0=X0, **kw):
    return refine(REFINERS[method], problem, x0, budget, seed, scale, stop_on_success, name=method,
                  **{**options(method, problem.fn), **kw})


@pytest.mark.parametrize("fn", [sphere, l1])
@pytest.mark.parametrize("method", METHODS)
def test_every_method_improves_within_the_exact_budget(method, fn):
    # 101 is a multiple of no batch size (16, 3), so the last batch is truncated
    res = run(method, FunctionProblem(fn, BOX), budget=101)
    assert res.evaluations == 101 == len(res.costs)
    assert res.costs[0] == pytest.approx(fn(X0[None])[0])  # x0 is evaluation 1
    assert res.best_cost < 0.75 * res.costs[0]  # every method reaches 0.53 or better here (seed 0)
    assert res.best_cost == pytest.approx(res.costs.min())
    assert BOX.contains(res.best_x) and fn(res.best_x[None])[0] == pytest.approx(res.best_cost)


@pytest.mark.parametrize("method", METHODS)
def test_budget_smaller_than_a_batch_is_exact(method):
    problem = Recording(sphere, BOX)
    res = run(method, problem, budget=7)
    assert res.evaluations == 7 == sum(len(b) for b in problem.batches)
    np.testing.assert_array_equal(problem.batches[0][0], X0)


@pytest.mark.parametrize("method", METHODS)
def test_same_seed_same_run(method):
    a = run(method, FunctionProblem(sphere, BOX), budget=60, seed=3)
    b = run(method, FunctionProblem(sphere, BOX), budget=60, seed=3)
    c = run(method, FunctionProblem(sphere, BOX), budget=60, seed=4)
    np.testing.assert_array_equal(a.costs, b.costs)
    if method == "nelder_mead":  # deterministic: the seed is unused
        np.testing.assert_array_equal(a.costs, c.costs)
    else:
        assert not np.array_equal(a.costs, c.costs)


@pytest.mark.parametrize("method", METHODS)
def test_stop_on_first_success(method):
    target = 0.6 * sphere(X0[None])[0]
    res = run(method, FunctionProblem(sphere, BOX, success_below=target), budget=2000, stop_on_success=True)
    assert res.success and res.evaluations < 2000
    # the batch in flight is rolled out whole, so at most one batch is spent past the first success
    assert 0 <= res.evaluations - res.evals_to_success < LAST_BATCH[method]
    assert not res.successes[: res.evals_to_success - 1].any() and res.successes[res.evals_to_success - 1]
    assert sphere(res.success_x[None])[0] <= target


@pytest.mark.parametrize("method", METHODS)
def test_a_successful_start_stops_at_evaluation_one(method):
    res = run(method, FunctionProblem(sphere, BOX, success_below=10.0), budget=500, stop_on_success=True)
    assert res.evals_to_success == 1 and res.start_success
    assert res.evaluations == FIRST_BATCH[method]
    np.testing.assert_array_equal(res.success_x, X0)


@pytest.mark.parametrize("method", METHODS)
def test_judge_only_the_start_and_the_final_best(method):
    problem = Recording(sphere, BOX, success_below=0.3)
    res = run(method, problem, budget=60, judge_every=False)
    assert problem.judged[0] and problem.judged[-1] and not any(problem.judged[1:-1])
    assert res.evaluations == 60  # the final judging re-runs a counted rollout
    assert res.best_outcome["success"] == bool(sphere(res.best_x[None])[0] <= 0.3)


INITIAL_POINTS = {"cmaes": 16, "de": 15, "nelder_mead": D, "spsa": 2, "turbo": 16}
"""Points each method draws from its scale-defined start around x0: the first generation, the rest of DE's
initial population, the simplex vertices, SPSA's first +- perturbation, TuRBO's initial design."""


@pytest.mark.parametrize("method", sorted(INITIAL_POINTS))  # WS-CMA-ES takes its steps from its sources
def test_the_common_scale_sets_the_first_steps(method):
    """The points drawn around x0 stay within a few ``scale`` of it (unit-box units; the box is 2 wide)."""
    spread = {}
    for scale in (0.02, 0.2):
        problem = Recording(sphere, BOX)
        run(method, problem, budget=1 + INITIAL_POINTS[method], scale=scale)
        first = np.vstack(problem.batches)[1:]
        assert len(first) == INITIAL_POINTS[method]
        spread[scale] = np.abs(first - X0).max() / 2.0
        # Nelder-Mead's simplex, SPSA's perturbation and TuRBO's first TR are exactly x0 +- scale
        bound = scale if method in ("nelder_mead", "spsa", "turbo") else 5 * scale
        assert spread[scale] <= bound + 1e-12
    assert spread[0.02] < 0.5 * spread[0.2]


def test_unknown_method_is_named_with_the_known_ones():
    with pytest.raises(ValueError, match=r"'bobyqa'.*cmaes, de, nelder_mead, spsa, turbo, ws_cmaes"):
        refiner_spec(REFINERS, "bobyqa")


def test_bad_options_and_scale_are_named():
    with pytest.raises(ValueError, match=r"'nelder_mead'.*popsize.*accepts: none"):
        run("nelder_mead", FunctionProblem(sphere, BOX), budget=10, popsize=8)
    with pytest.raises(ValueError, match=r"'turbo'.*sigma0.*n_candidates"):
        run("turbo", FunctionProblem(sphere, BOX), budget=10, sigma0=0.1)
    with pytest.raises(ValueError, match=r"'ws_cmaes' needs option\(s\) source_x, source_costs"):
        refine(REFINERS["ws_cmaes"], FunctionProblem(sphere, BOX), X0, 10, 0, 0.2, False, name="ws_cmaes")
    for method in METHODS:
        with pytest.raises(ValueError, match="scale"):
            run(method, FunctionProblem(sphere, BOX), budget=10, scale=1.5)
        with pytest.raises(ValueError, match="budget"):
            run(method, FunctionProblem(sphere, BOX), budget=0, scale=0.2)


def test_method_options_list_each_methods_knobs():
    assert method_options(REFINERS["cmaes"]) == {"popsize": False, "stall_generations": False, "restart_kick": False,
                                       "restart_popsize_factor": False}
    assert method_options(REFINERS["nelder_mead"]) == {}
    assert method_options(REFINERS["ws_cmaes"])["source_x"] is True
    assert {"popsize", "max_train", "n_candidates"} <= set(method_options(REFINERS["turbo"]))


def test_refiner_configs_are_the_one_source_of_each_methods_options():
    """conf/refiner/<method>.yaml names the function Hydra instantiates and every option's value; CMA-ES's
    values (and the shared population) are conf/optimizer's, and a library default left in a target's
    signature agrees with conf/."""
    optimizer = load_config([], str(Path(__file__).resolve().parents[1] / "conf"))["optimizer"]
    cmaes = REFINERS["cmaes"]
    assert {k: cmaes[k] for k in ("popsize", "stall_generations", "restart_kick", "restart_popsize_factor")} == {
        k: optimizer[k] for k in ("popsize", "stall_generations", "restart_kick", "restart_popsize_factor")}
    assert METHODS == ["cmaes", "de", "nelder_mead", "spsa", "turbo", "ws_cmaes"]
    for method in METHODS:
        spec = REFINERS[method]
        assert spec["_partial_"] is True
        params = inspect.signature(get_method(spec["_target_"])).parameters
        for key, value in spec.items():
            if not key.startswith("_"):
                assert params[key].default in (inspect.Parameter.empty, value), (method, key)
        if "popsize" in spec:
            assert spec["popsize"] == optimizer["popsize"]


def test_cmaes_options_reach_its_config():
    """popsize reaches pycma: with 8 the second batch after x0 starts at evaluation 10, not 18."""
    problem = Recording(sphere, BOX)
    run("cmaes", problem, budget=40, popsize=8)
    assert [len(b) for b in problem.batches[:3]] == [1, 8, 8]


# --- nearest-neighbour warm start ------------------------------------------------------------------

def grasp(x, z):
    return [x, z, 0.0, 0.0, 0.0, 0.0]


def throw(x, z, deg, v):
    return [x, z, 1.0, np.cos(np.radians(deg)), np.sin(np.radians(deg)), v]


def experts(m):
    """(m, 24) expert p, row i filled with i so a pick is readable."""
    return np.repeat(np.arange(m, dtype=float)[:, None], 24, axis=1)


def test_nearest_picks_the_expert_of_the_nearest_condition():
    xi_train = np.array([grasp(-0.10, 0.20), grasp(0.00, 0.25), grasp(0.10, 0.20), grasp(0.05, 0.30)])
    queries = np.array([grasp(0.09, 0.21), grasp(-0.12, 0.19), grasp(0.00, 0.25), grasp(0.04, 0.29)])
    p = nearest_expert(xi_train, experts(4), queries)
    assert p.shape == (4, 24)
    np.testing.assert_array_equal(p[:, 0], [2, 0, 1, 3])


def test_nearest_respects_the_task():
    """Queries beyond the training positions, where a condition of the other task is the nearer in xi."""
    xi_train = np.array([grasp(-0.10, 0.20), throw(0.10, 0.20, 90.0, 0.2)])
    grasp_query, throw_query = np.array([grasp(0.50, 0.20)]), np.array([throw(-0.50, 0.20, 90.0, 0.2)])
    # standardized: the grasp query is 6 std from the grasp in x, sqrt(4^2 + 3 * 2^2) = 5.3 from the throw
    assert nearest_indices(xi_train, grasp_query, same_task=False)[0] == 1
    assert nearest_indices(xi_train, grasp_query, same_task=True)[0] == 0
    assert nearest_indices(xi_train, throw_query, same_task=False)[0] == 0
    np.testing.assert_array_equal(nearest_expert(xi_train, experts(2), throw_query), experts(2)[[1]])


def test_nearest_standardizes_each_dimension():
    """z varies by 1 cm, v_min by 0.2 m/s: in raw units the query is nearer A, per standard deviation nearer B."""
    a, b = throw(0.05, 0.20, 90.0, 0.10), throw(0.05, 0.21, 90.0, 0.30)
    xi_train, query = np.array([a, b]), np.array([throw(0.05, 0.21, 90.0, 0.12)])
    raw = np.linalg.norm(xi_train - query, axis=1)
    assert np.argmin(raw) == 0  # the case discriminates: unnormalized distance would pick A
    np.testing.assert_array_equal(nearest_expert(xi_train, experts(2), query), experts(2)[[1]])


def test_nearest_ignores_dimensions_constant_over_the_training_set():
    """A grasp-only training set says nothing about tau or the throw entries: a throw query matches by position."""
    xi_train = np.array([grasp(-0.10, 0.20), grasp(0.10, 0.20)])
    query = np.array([throw(0.08, 0.20, 45.0, 0.3)])
    with np.errstate(all="raise"):  # no division by a zero std
        assert nearest_indices(xi_train, query, same_task=False)[0] == 1
    single = nearest_expert(xi_train[:1], experts(1), np.array([grasp(0.3, 0.3)]))  # one row: every std is zero
    np.testing.assert_array_equal(single, experts(1))


def test_nearest_errors_name_the_problem():
    xi_train, p_train = np.array([grasp(0.0, 0.2), grasp(0.1, 0.2)]), experts(2)
    with pytest.raises(ValueError, match="xi_train is empty"):
        nearest_expert(np.empty((0, 6)), np.empty((0, 24)), np.array([grasp(0.0, 0.2)]))
    with pytest.raises(ValueError, match=r"xi must have shape \(n, 6\), got \(6,\)"):
        nearest_expert(xi_train, p_train, np.array(grasp(0.0, 0.2)))
    with pytest.raises(ValueError, match=r"p_train must have shape \(n, 24\), got \(2, 23\)"):
        nearest_expert(xi_train, p_train[:, :23], np.array([grasp(0.0, 0.2)]))
    with pytest.raises(ValueError, match="p_train has 1 rows but xi_train has 2"):
        nearest_expert(xi_train, p_train[:1], np.array([grasp(0.0, 0.2)]))
    with pytest.raises(ValueError, match=r"tau=\[1.0\].*row\(s\) \[0\]"):
        nearest_expert(xi_train, p_train, np.array([throw(0.0, 0.2, 90.0, 0.2)]))
    with pytest.raises(ValueError, match="finite"):
        nearest_expert(xi_train, p_train, np.array([[np.nan, 0.2, 0.0, 0.0, 0.0, 0.0]]))


def test_k_nearest_are_ordered_by_distance_and_never_repeat_an_expert():
    xi_train = np.array([grasp(-0.10, 0.20), grasp(0.00, 0.25), grasp(0.10, 0.20), throw(0.05, 0.3, 90.0, 0.2)])
    query = np.array([grasp(0.09, 0.21), throw(0.0, 0.3, 90.0, 0.2)])
    found = nearest_experts(xi_train, experts(4), query, k=3)
    np.testing.assert_array_equal(found[0][:, 0], [2, 1, 0])  # the grasp query: its 3 grasps, nearest first
    np.testing.assert_array_equal(found[1][:, 0], [3])  # the throw task has one expert: one start, not three
    np.testing.assert_array_equal(found[0][0], nearest_expert(xi_train, experts(4), query[:1])[0])
    mirrored = nearest_experts(xi_train[:1], experts(1), np.array([grasp(0.10, 0.20)]), k=2, mirror=True)[0]
    np.testing.assert_array_equal(mirrored, np.stack([mirror_params(experts(1)[0]), experts(1)[0]]))
    with pytest.raises(ValueError, match="k must be an integer >= 1, got 0"):
        nearest_experts(xi_train, experts(4), query, k=0)


def test_cmaes_rolls_the_start_candidates_out_first_in_order_and_counts_them():
    """Candidates [far, near]: the near one succeeds at rollout 2, the start succeeded (not its first)."""
    near, far = X0 + 0.9 * (SHIFT - X0), np.full(D, -1.0)
    threshold = sphere(near[None])[0] + 1e-9
    problem = Recording(sphere, BOX, success_below=threshold)
    res = run("cmaes", problem, x0=np.stack([far, near]), budget=200, stop_on_success=True)
    np.testing.assert_allclose(problem.batches[0], np.stack([far, near]), rtol=0, atol=1e-12)  # via the unit box
    assert res.evals_to_success == 2 and res.start_success and not res.first_start_success
    assert res.start_cost == pytest.approx(sphere(near[None])[0], abs=1e-12)
    # no success among them: CMA-ES's mean starts at the better candidate, so its first generation is near it
    problem = Recording(sphere, BOX)
    run("cmaes", problem, x0=np.stack([far, near]), budget=17)
    assert np.abs(problem.batches[1].mean(axis=0) - near).max() < np.abs(problem.batches[1].mean(axis=0) - far).max()


def test_only_cmaes_takes_start_candidates():
    res = run("de", FunctionProblem(sphere, BOX), x0=X0[None], budget=20)  # (1, d) is one start
    assert res.evaluations == 20
    with pytest.raises(ValueError, match=r"'de' starts from one x0.*model.start_candidates"):
        run("de", FunctionProblem(sphere, BOX), x0=np.stack([X0, X0]), budget=20)
