"""One verdict: a kept candidate is a success only if it also passes at the verification timestep,
and no module of the package decides success another way."""

import ast
import json
from pathlib import Path

import numpy as np
import pytest

from spirob_olr.actuation import DEFAULT_BOUNDS, PARAM_LAYOUT, neutral_p
from spirob_olr.conditions import TaskCondition
from spirob_olr.hardware.verify import reverify
from spirob_olr.pipeline.physics import PROBE_OBJECT
from spirob_olr.pipeline.solve import commands_at_rate
from spirob_olr.problem import Problem
from spirob_olr.success import GraspSuccessSpec
from spirob_olr.verdict import judge_kept, judge_replay

PACKAGE = Path(__file__).resolve().parents[1] / "src" / "spirob_olr"
# The modules that may compute a success flag: the Problem (the search's batched test and its re-check)
# and the verdict (a kept candidate). Every other module asks one of them.
DECIDERS = {"problem.py", "verdict.py"}
# Modules that run a search: they call Problem.evaluate with the success test on, which is the verdict of
# every candidate they see (optim/base.py's BudgetedObjective counts and records them).
SEARCHERS = {"optim/base.py"}
SUCCESS_TESTS = {"grasp_success", "grasp_enclosure", "grasp_retention", "throw_success"}
# Where the success tests themselves live, and the video estimator, which judges a filmed trial from the
# release it measures in the video (no simulated candidate to re-score).
TEST_MODULES = {"success.py", "objectives.py", "hardware/video_eval.py"}


def _judge_false(call: ast.Call) -> bool:
    """The call passes judge=False (positionally second or by keyword): no success test is run."""
    args = [a for a in call.args[1:2]] + [k.value for k in call.keywords if k.arg == "judge"]
    return any(isinstance(a, ast.Constant) and a.value is False for a in args)


def success_deciders(package: Path = PACKAGE) -> list[str]:
    """'module:line what' for every call in ``package`` outside DECIDERS that computes a success flag itself."""
    found = []
    for path in sorted(package.rglob("*.py")):
        rel = path.relative_to(package).as_posix()
        if rel in DECIDERS:
            continue
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if not isinstance(node, ast.Call):
                continue
            f = node.func
            name = f.attr if isinstance(f, ast.Attribute) else f.id if isinstance(f, ast.Name) else ""
            if name in SUCCESS_TESTS and rel not in TEST_MODULES:
                found.append(f"{rel}:{node.lineno} {name}()")
            elif name == "score" and isinstance(f, ast.Attribute) and not _judge_false(node):
                found.append(f"{rel}:{node.lineno} .score() with the success test")
            elif (name == "evaluate" and isinstance(f, ast.Attribute) and rel not in SEARCHERS
                  and not _judge_false(node)):
                found.append(f"{rel}:{node.lineno} {ast.unparse(f.value)}.evaluate() with the success test")
    return sorted(found)


def test_no_module_decides_success_another_way():
    assert success_deciders() == []


def test_the_deciders_check_sees_a_second_verdict(tmp_path):
    """The check is not vacuous: a module that re-scores a kept p with the success test is reported."""
    fake = tmp_path / "spirob_olr"
    fake.mkdir()
    (fake / "rogue.py").write_text("def f(self, problem, traj, p):\n    a = problem.score(traj)\n"
                                   "    b = self.problem.evaluate(p[None], judge=True)\n"
                                   "    c = problem.score(traj, judge=False), problem.evaluate(p, False)\n"
                                   "    d = grasp_success(problem.engine, traj, None)\n"
                                   "    return a, b, c, d\n")
    assert success_deciders(fake) == ["rogue.py:2 .score() with the success test",
                                  "rogue.py:3 self.problem.evaluate() with the success test",
                                  "rogue.py:5 grasp_success()"]


def _curl_p(s0, a, gamma0=0.0):
    """p of a curl: s0 = 1/2, a = 1 holds (u_L, u_R) = (1, 0); s0 = 1/4, gamma_0 = 1/2 ramps to it."""
    p = neutral_p()
    p[PARAM_LAYOUT["s0"]] = s0
    p[PARAM_LAYOUT["gamma"].start] += gamma0
    p[PARAM_LAYOUT["a"]] = a
    return p


def test_the_verdict_is_the_problems_verified_success(engine):
    """judge_kept = pass at the timestep AND at timestep / 4, as Problem.evaluate; success_at_timestep is the
    test at the timestep alone; the cost and release figures are those of the timestep."""
    cond = TaskCondition.grasp(*PROBE_OBJECT)
    loose = GraspSuccessSpec(min_coverage_deg=60.0, min_units_in_contact=1, push_duration_s=0.1,
                             max_push_displacement_m=0.05)  # loose, so that a curl passes
    rng = np.random.default_rng(0)
    box = DEFAULT_BOUNDS
    params = np.vstack([_curl_p(0.25, 1.0, 0.5), _curl_p(0.5, 1.0), neutral_p(),
                        box.lower + rng.uniform(size=(3, box.lower.size)) * (box.upper - box.lower)])
    verified = Problem(engine, cond, box, grasp_spec=loose, verify_timestep_divisor=4, motor=None)
    at_dt = Problem(engine, cond, box, grasp_spec=loose, motor=None, verify_timestep_divisor=1).evaluate(params)
    at_fine = Problem(engine.finer(4), cond, box, grasp_spec=loose,
                      motor=None, verify_timestep_divisor=1).evaluate(params)
    ev = verified.evaluate(params)
    assert at_dt.success.any() and not at_dt.success.all()  # the re-check runs, and a failure is seen
    for k in range(len(params)):
        v = judge_kept(verified, params[k])
        assert v.success == bool(ev.success[k]) == bool(at_dt.success[k] and at_fine.success[k])
        assert v.success_at_timestep == bool(at_dt.success[k])
        assert v.evaluation.cost[0] == pytest.approx(at_dt.cost[k])
        np.testing.assert_array_equal(v.traj.object_pos, verified.rollout(params[k][None]).object_pos)
        assert v.label == ("verified success" if v.success else "failure")
    with pytest.raises(ValueError, match="shape"):
        judge_kept(verified, params[:2])


def test_hardware_reverification_uses_the_verdict(engine):
    """reverify's success is judge_replay's: the same flags as the verdict of the replayed file."""
    cond = TaskCondition.grasp(*PROBE_OBJECT)
    problem = Problem(engine, cond, DEFAULT_BOUNDS, verify_timestep_divisor=4, motor=None)
    p = _curl_p(0.5, 1.0)
    times, u = commands_at_rate(problem, p)
    out = reverify(problem, times, 10.0 * u, 10.0)
    from spirob_olr.hardware.verify import replay_file

    v = judge_replay(problem, lambda pr: replay_file(pr, times, 10.0 * u, 10.0, pr.engine))
    assert out["success"] == v.success and out["success_coarse"] == v.success_at_timestep
    json.dumps(out, allow_nan=False)
