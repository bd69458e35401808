"""The Problem seam on the real engine, and the `spirob-olr solve` command."""

import dataclasses
import json

import numpy as np
import pytest

from spirob_olr.actuation import DEFAULT_BOUNDS, PARAM_LAYOUT, neutral_p, tendon_commands
from spirob_olr.cli import main
from spirob_olr.conditions import TaskCondition
from spirob_olr.pipeline.physics import PROBE_OBJECT
from spirob_olr.problem import Problem
from spirob_olr.robot import SceneSpec, SimOptions, SpiralDesign
from spirob_olr.sim import RolloutEngine


def left_curl_p():
    """p whose commands are the constant (u_L, u_R) = (1, 0): b0 = 1/2, kappa g s = 1/2."""
    p = neutral_p()
    p[PARAM_LAYOUT["s0"]] = 0.5
    p[PARAM_LAYOUT["a"]] = 1.0
    return p


def smooth_left_curl_p():
    """p whose commands go smoothly from (1/2, 1/2) to (1, 0): s(t) = 1/4 + eta(t) / 2, g = 1."""
    p = neutral_p()
    p[PARAM_LAYOUT["s0"]] = 0.25
    p[PARAM_LAYOUT["gamma"].start] = 0.5
    p[PARAM_LAYOUT["a"]] = 1.0
    return p


def uniform_params(box, n, seed):
    """(n, 24) parameter vectors drawn uniformly from the search box ``box``."""
    return box.lower + np.random.default_rng(seed).uniform(size=(n, box.lower.size)) * (box.upper - box.lower)


def test_grasp_problem_scores_a_curl_better_than_a_straight_body(engine):
    problem = Problem(engine, TaskCondition.grasp(*PROBE_OBJECT), DEFAULT_BOUNDS, motor=None, verify_timestep_divisor=1)
    params = np.stack([neutral_p(), smooth_left_curl_p()])
    u = problem.commands(params)
    np.testing.assert_allclose(u, tendon_commands(params, problem.times, 3.5))
    np.testing.assert_allclose(u[1, [0, -1]], [[0.5, 0.5], [1.0, 0.0]], atol=1e-3)
    np.testing.assert_allclose(u[1].sum(axis=1), 1.0, atol=1e-9)  # purely differential
    ev = problem.evaluate(params)
    assert len(ev) == 2 and np.isfinite(ev.cost).all() and not ev.diverged.any()
    assert ev.cost[1] < ev.cost[0] - 5.0  # wrapped (several rad of sweep) vs. straight
    assert not ev.success[0]  # a straight body holds nothing
    assert np.isnan(ev.release_speed_mps).all()


def test_throw_problem_without_contact_gets_the_penalty(engine):
    problem = Problem(engine, TaskCondition.throw(0.15, 0.30, 90.0, 0.24), DEFAULT_BOUNDS,
                      motor=None, verify_timestep_divisor=1)
    ev = problem.evaluate(neutral_p()[None])
    assert ev.cost[0] == problem.weights.failure_penalty
    assert not ev.success[0] and ev.release_index[0] == -1


def test_a_diverged_rollout_is_scored_as_a_failure(tmp_path, monkeypatch):
    """A servo of 1e9 N/m with no force limit on the 1 kg spool, explicit Euler at 10 ms: the drive's
    natural frequency (3e4 rad/s) is far past 2 / dt, and the rollout blows up in its first step."""
    monkeypatch.chdir(tmp_path)
    design = SpiralDesign(servo_position_gain_n_per_m=1e9, tendon_max_force_n=1e9)
    bad = RolloutEngine(SceneSpec(design=design, sim=SimOptions(timestep_s=0.01, integrator="Euler")))
    for cond in [TaskCondition.grasp(*PROBE_OBJECT), TaskCondition.throw(*PROBE_OBJECT, 90.0, 0.2)]:
        problem = Problem(bad, cond, DEFAULT_BOUNDS, motor=None, verify_timestep_divisor=1)
        ev = problem.evaluate(left_curl_p()[None])
        assert ev.diverged[0] and not ev.success[0]
        assert ev.cost[0] == problem.weights.failure_penalty


def test_solve_command_writes_solution_commands_and_figure(tmp_path, mlflow_store):
    """The object sits beside the middle of the body (the measured robot's free body reaches 0.388 m; solve
    refuses an object beyond it)."""
    out = tmp_path / "solve"
    main(["solve", "--out", str(out), "object.x=-0.12", "object.z=0.20", "budget=33", "parallel.nthread=2",
          f"tracking.store={mlflow_store}"])  # its run goes to a store of the test's own
    summary = json.loads((out / "solution.json").read_text())
    assert summary["condition"]["object_x_m"] == -0.12 and summary["evaluations"] <= 33
    assert len(summary["p"]) == 24
    table = np.loadtxt(out / "commands_100hz.csv", delimiter=",", skiprows=1)
    assert table.shape == (351, 3)  # 0 .. 3.5 s at 100 Hz
    np.testing.assert_allclose(np.diff(table[:, 0]), 0.01)
    assert ((table[:, 1:] >= 0) & (table[:, 1:] <= 1)).all()
    assert (out / "solve.png").stat().st_size > 10_000


@pytest.mark.parametrize("method", ["refine_cmaes", "refine_de", "refine_nelder_mead", "refine_spsa"])
def test_every_refiner_runs_on_the_real_problem_within_budget(engine, method):
    import spirob_olr.optim as optim

    refine = getattr(optim, method)
    problem = Problem(engine, TaskCondition.grasp(*PROBE_OBJECT), DEFAULT_BOUNDS, motor=None, verify_timestep_divisor=1)
    # CMA-ES as before its defaults went to conf/: sigma0 0.15, one run
    options = {"config": optim.CMAESConfig(0.15, 16, 0, 0.0, 1.0)} if method == "refine_cmaes" else {}
    res = refine(problem, neutral_p(), budget=34, seed=0, **options)
    assert res.evaluations == 34 and np.isfinite(res.costs).all()
    assert res.costs[0] == pytest.approx(problem.evaluate(neutral_p()[None]).cost[0])
    assert res.best_cost <= res.costs[0]


def test_a_success_counts_only_if_it_also_passes_at_the_finer_timestep(engine):
    """success.verify_timestep_divisor: success = pass at dt AND pass at dt / k; costs stay those of dt.

    On the measured robot a left curl catches the probe object in the eye of its spiral, where it rattles
    (one unit touching at the end, 156-183 deg of coverage): the loose test below passes both curls at dt and
    at dt / 4, and passes none of 64 uniform draws from the search box. So the batch is the two curls, the
    straight body and 16 curls perturbed by 10 % of the box (seed 0): 3 of the 16 pass at dt (draws 0, 11, 14),
    and draw 14 ends with no unit touching at dt / 4."""
    from spirob_olr.success import GraspSuccessSpec

    cond = TaskCondition.grasp(*PROBE_OBJECT)
    loose = GraspSuccessSpec(min_coverage_deg=60.0, min_units_in_contact=1, push_duration_s=0.1,
                             max_push_displacement_m=0.05)  # loose, so that some candidates pass
    rng = np.random.default_rng(0)  # a draw with candidates that pass at dt but not at dt / 4
    box = DEFAULT_BOUNDS
    perturbed = left_curl_p() + 0.1 * rng.standard_normal((16, box.lower.size)) * (box.upper - box.lower)
    params = np.vstack([smooth_left_curl_p(), left_curl_p(), neutral_p(), np.clip(perturbed, box.lower, box.upper)])
    plain = Problem(engine, cond, box, grasp_spec=loose, motor=None, verify_timestep_divisor=1)
    fine = Problem(engine.finer(4), cond, box, grasp_spec=loose, motor=None, verify_timestep_divisor=1)
    verified = Problem(engine, cond, box, grasp_spec=loose, verify_timestep_divisor=4, motor=None)
    at_dt, ev = plain.evaluate(params), verified.evaluate(params)
    passed = at_dt.success
    assert passed.any()  # the re-check is exercised
    # the finer timestep only for the candidates that pass at dt (4 rollouts' cost each; a rollout does not depend
    # on its batch neighbours): elsewhere neither the verdict nor the cost below reads it
    fine_ev = fine.evaluate(params[passed])
    at_fine, fine_cost = np.zeros_like(passed), np.full(len(params), np.nan)
    at_fine[passed], fine_cost[passed] = fine_ev.success, fine_ev.cost
    np.testing.assert_array_equal(ev.success, passed & at_fine)
    np.testing.assert_array_equal(ev.cost, at_dt.cost)
    # verify_worst_cost: only the candidates that fail the re-check take the worse of the two costs
    fragile = passed & ~at_fine
    assert fragile.any()
    worst = dataclasses.replace(verified, verify_worst_cost=True).evaluate(params)
    np.testing.assert_array_equal(worst.success, ev.success)
    np.testing.assert_array_equal(worst.cost, np.where(fragile, np.maximum(at_dt.cost, fine_cost), at_dt.cost))
    assert engine.finer(4) is engine.finer(4) and engine.finer(1) is engine
    with pytest.raises(ValueError, match="verify_timestep_divisor"):
        Problem(engine, cond, box, verify_timestep_divisor=0, motor=None)


def test_min_hold_fraction_fails_released_throws_that_were_not_held(engine):
    """success.min_hold_fraction: a throw succeeds only if the object was carried before its release."""
    cond = TaskCondition.throw(*PROBE_OBJECT, direction_deg=90.0, v_min_mps=0.0)
    box = DEFAULT_BOUNDS
    params = uniform_params(box, 16, seed=1)
    loose = Problem(engine, cond, box, max_direction_error_deg=180.0,
                    motor=None, verify_timestep_divisor=1)  # every release passes
    ev = loose.evaluate(params)
    released = ev.release_index >= 0
    assert released.any()
    np.testing.assert_array_equal(ev.success, released & ~ev.diverged)
    held = ev.hold_fraction
    assert ((held >= 0) & (held <= 1) | np.isnan(held)).all()
    strict = dataclasses.replace(loose, min_hold_fraction=0.5).evaluate(params)
    np.testing.assert_array_equal(strict.success, ev.success & (held >= 0.5))
    assert 0 < strict.success.sum() < ev.success.sum()  # some releases were carried, some were strikes
    np.testing.assert_array_equal(strict.cost, ev.cost)  # the test alone leaves the cost alone
    with pytest.raises(ValueError, match="min_hold_fraction"):
        Problem(engine, cond, box, min_hold_fraction=1.5, motor=None, verify_timestep_divisor=1)


def test_every_release_costs_less_than_no_release(engine):
    """objective.failure_penalty lies above any release's cost: a rank-based search prefers touching and
    releasing the object in any direction to never releasing it (the no-release plateau is flat)."""
    box = DEFAULT_BOUNDS
    params = uniform_params(box, 16, seed=2)
    cond = TaskCondition.throw(*PROBE_OBJECT, direction_deg=90.0, v_min_mps=0.32)
    traj = Problem(engine, cond, box, motor=None, verify_timestep_divisor=1).rollout(params)
    worst_error = 0.0
    for direction in (0.0, 90.0, 180.0, 270.0):
        problem = Problem(engine, TaskCondition.throw(*PROBE_OBJECT, direction, 0.32), box,
                          motor=None, verify_timestep_divisor=1)
        ev = problem.score(traj, judge=False)
        released = ev.release_index >= 0
        assert 0 < released.sum() < len(params)
        np.testing.assert_array_equal(ev.cost[~released], problem.weights.failure_penalty)
        assert (ev.cost[released] < problem.weights.failure_penalty).all()
        worst_error = max(worst_error, np.nanmax(ev.direction_error_deg[released]))
    assert worst_error > 120.0  # releases far off d_des were among them
