"""Physical behaviour of the simulated SpiRob: it curls, wraps, holds limits, converges."""

import dataclasses
from pathlib import Path

import mujoco
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from spirob_olr.actuation import motor_positions
from spirob_olr.cli import load_config
from spirob_olr.config import motor_from_cfg
from spirob_olr.objectives import a_wrap
from spirob_olr.pipeline.physics import ramp_commands
from spirob_olr.robot import ObstacleSpec, SceneSpec, SimOptions, SpiralDesign
from spirob_olr.sim import RolloutEngine

HORIZON_S = 3.5
ROOT = Path(__file__).resolve().parents[1]
FAR_AWAY = (0.35, 0.45)  # object parked outside the robot's sweep
GRASP_OBJECT = (-0.04, 0.40)  # just beyond the tip: a left curl moves away from it


@pytest.fixture(scope="module")
def motor():
    """The configured tendon motors (``actuation.motor``), composed once: a Hydra composition takes ~0.5 s."""
    return motor_from_cfg(load_config([], str(ROOT / "conf")))


def ramp(engine, duration_s, left=1.0, right=0.0, horizon_s=HORIZON_S):
    """(nstep, 2) commands ramping linearly from 0 to (left, right) over duration_s."""
    return ramp_commands(engine, horizon_s, duration_s, left, right)


def constant(engine, left, right, horizon_s=HORIZON_S):
    return np.tile([left, right], (engine.nstep_for(horizon_s), 1)).astype(float)


def test_left_pull_curls_left_right_pull_curls_right(engine):
    traj = engine.run(np.stack([ramp(engine, 1.5, 1, 0), ramp(engine, 1.5, 0, 1)]), FAR_AWAY)
    assert not traj.diverged.any()
    q_left, q_right = traj.joint_angle[0, -1], traj.joint_angle[1, -1]
    # every joint bends toward the pulled side (positive = left)
    assert np.all(q_left > 0) and np.all(q_right < 0)
    # a spiral: the measured joints (base about as stiff as the tip, the base's cable lever 5x the tip's) curl
    # from the base, whose joints close to their limits, and the tip comes back below the base
    limit = engine.model.jnt_range[: engine.n_units, 1]
    assert np.all(q_left[:3] > 0.97 * limit[:3])
    assert q_left.sum() > np.pi
    tip_l, tip_r = traj.tip[0, -1], traj.tip[1, -1]
    assert tip_l[0] < -0.03 and tip_r[0] > 0.03
    assert tip_l[1] < 0.0
    # mirror symmetry between the two sides
    np.testing.assert_allclose(tip_l, tip_r * [-1, 1], atol=1e-6)
    np.testing.assert_allclose(traj.body[0], traj.body[1] * [-1, 1], atol=1e-6)


def test_slack_cables_leave_the_body_straight_and_both_pulled_buckle_it(engine):
    """Below the slack point nothing pulls. Above it the servos pull an inextensible cable against a straight
    body and stall at their force limit, beyond every hinge's critical tension (T_crit = k / inset, 31-105 N):
    the body buckles sideways and stays inside its limits."""
    traj = engine.run(np.stack([constant(engine, 0.3, 0.3), constant(engine, 0.9, 0.9)]), FAR_AWAY)
    length = engine.scene.design.units().total_length
    assert np.abs(traj.joint_angle[0]).max() < 1e-9 and np.all(traj.tendon_force[0] == 0.0)
    np.testing.assert_allclose(traj.tip[0, -1], [0.0, length], atol=1e-6)
    fmax = engine.scene.design.tendon_max_force_n
    np.testing.assert_allclose(traj.tendon_force[1, -1], fmax, rtol=0.01)
    assert np.abs(traj.joint_angle[1, -1]).max() > 0.1  # buckled
    assert np.degrees(np.abs(traj.joint_angle[1]) - engine.model.jnt_range[: engine.n_units, 1]).max() < 5.0


def test_zero_command_returns_to_the_rest_pose(engine):
    """Curl fully (the servo reels in the 160 mm from taut to u = 1 in 2 s), release at 2.5 s; 12.5 s later the
    elastic body is back at rest (the base, 5 rad/s at zeta 0.13, rings down over seconds)."""
    cmd = constant(engine, 1.0, 0.0, horizon_s=15.0)
    cmd[engine.nstep_for(2.5):] = 0.0
    traj = engine.run(cmd[None], FAR_AWAY)
    assert traj.joint_angle[0, engine.nstep_for(2.4)].sum() > np.pi  # it was curled
    assert np.degrees(np.abs(traj.joint_angle[0, -1])).max() < 1.0
    # the slowest mode (the whole body on its base hinge) is still ringing down: within 15 mm (about 2 deg)
    assert np.linalg.norm(traj.tip[0, -1] - [0.0, engine.scene.design.units().total_length]) < 0.015


def test_joint_limits_hold_under_maximal_command(engine):
    # full pull on one cable, and full pull against a taut antagonist (both servos stalled)
    cmds = np.stack([constant(engine, 1, 0), constant(engine, 1, 0.6), ramp(engine, 0.5, 1, 0)])
    traj = engine.run(cmds, FAR_AWAY)
    limit = engine.model.jnt_range[: engine.n_units, 1]
    excess_deg = np.degrees(np.abs(traj.joint_angle) - limit)
    fmax = engine.scene.design.tendon_max_force_n
    np.testing.assert_allclose(traj.tendon_force[1, -1], fmax, rtol=0.01)
    # steady state: within 3 deg of the limit at the servos' full force (MuJoCo's soft limit on a light tip)
    assert excess_deg[:, -engine.nstep_for(0.5):].max() < 3.0
    # a fast (0.5 s) ramp to full pull overshoots the soft limit by at most 3 deg
    assert excess_deg[2].max() < 3.0


def test_a_ramp_curl_sweeps_a_near_object_toward_the_base(engine):
    """A slow one-sided curl closes from the base: it sweeps an object beside the body into the base's eye,
    winding the tip more than half a turn around it."""
    traj = engine.run(ramp(engine, 2.0, 1.0, 0.0)[None], (-0.12, 0.20))
    assert not traj.diverged[0]
    assert a_wrap(traj.tip, traj.object_pos, upto=-1)[0] > np.pi
    assert traj.contact[0].any()
    assert np.linalg.norm(traj.object_pos[0, -1]) < np.linalg.norm([-0.12, 0.20]) - 0.05


def test_obstacle_blocks_the_body(engine):
    obstacle = ObstacleSpec(x_m=-0.10, z_m=0.25, radius_m=0.015)
    cmd = ramp(engine, 2.0, 1.0, 0.0)[None]
    free = engine.run(cmd, FAR_AWAY)
    blocked = engine.run(cmd, FAR_AWAY, obstacle=obstacle)
    assert np.abs(free.tip - blocked.tip).max() > 0.02
    # no body sample passes through the obstacle (samples lie on the centreline,
    # so they stay at least the obstacle radius away, minus contact softness)
    dist = np.linalg.norm(blocked.body[0] - [obstacle.x_m, obstacle.z_m], axis=-1)
    assert dist.min() > obstacle.radius_m - 0.003
    # the default model is untouched by the per-call obstacle
    assert engine.model.body("obstacle").pos[0] > 1.0


def test_object_slides_with_table_friction():
    """A pushed object stops after v^2 / (2 mu g), like a puck on a table."""
    scene = SceneSpec()
    engine = RolloutEngine(scene)
    model, data = engine.model, mujoco.MjData(engine.model)
    adr = model.jnt_dofadr[model.joint("object_x").id]
    data.qpos[model.jnt_qposadr[model.joint("object_z").id]] = 0.3
    data.qpos[model.jnt_qposadr[model.joint("object_x").id]] = 0.3
    v0 = 0.3
    data.qvel[adr] = v0
    for _ in range(int(1.0 / model.opt.timestep)):
        mujoco.mj_step(model, data)
    expected = v0**2 / (2 * scene.object.table_friction * 9.81)
    assert data.qpos[model.jnt_qposadr[model.joint("object_x").id]] - 0.3 == pytest.approx(expected, rel=0.1)
    assert abs(data.qvel[adr]) < 1e-3


@pytest.mark.slow
def test_default_timestep_converges():
    """Default 2 ms vs 0.5 ms: tip and object agree within 3 mm for a grasp ramp and a smooth free motion (one
    cable; with both taut the body buckles, and which way is not a convergence question: benchmarks/buckle_side.py)."""
    fine_dt = SimOptions().timestep_s / 4
    coarse = RolloutEngine(SceneSpec(), nthread=2)
    fine = RolloutEngine(SceneSpec(sim=dataclasses.replace(SimOptions(), timestep_s=fine_dt)), nthread=2)

    def commands(eng):
        t = np.arange(eng.nstep_for(HORIZON_S)) * eng.timestep
        grasp = np.column_stack([np.clip(t / 2.0, 0, 1), np.zeros_like(t)])
        wave = 0.5 + 0.5 * np.sin(2 * np.pi * 0.3 * t) ** 2
        free = np.column_stack([wave, np.zeros_like(t)])  # antagonist paid out: a taut one co-contracts and buckles
        return grasp, free

    for k, obj in enumerate([GRASP_OBJECT, FAR_AWAY]):
        a = coarse.run(commands(coarse)[k][None], obj)
        b = fine.run(commands(fine)[k][None], obj)
        for name in ["tip", "object_pos"]:
            err = np.linalg.norm(getattr(a, name)[0] - getattr(b, name)[0, ::4], axis=-1)
            assert err.max() < 0.003, (k, name, err.max())


def test_threaded_and_serial_rollouts_are_identical():
    rng = np.random.default_rng(3)
    serial, threaded = RolloutEngine(SceneSpec(), nthread=1), RolloutEngine(SceneSpec(), nthread=2)
    knots = rng.uniform(0, 1, size=(6, 8, 2))
    t = np.linspace(0, 1, serial.nstep_for(HORIZON_S))
    cmds = np.stack([np.column_stack([np.interp(t, np.linspace(0, 1, 8), k[:, i]) for i in range(2)])
                     for k in knots])
    a, b = serial.run(cmds, (-0.05, 0.35)), threaded.run(cmds, (-0.05, 0.35))
    for field in dataclasses.fields(a):
        np.testing.assert_array_equal(getattr(a, field.name), getattr(b, field.name), err_msg=field.name)
    # and a rollout's result does not depend on its batch neighbours
    single = threaded.run(cmds[3:4], (-0.05, 0.35))
    np.testing.assert_array_equal(single.tip[0], b.tip[3])


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(
    knots=st.lists(st.tuples(st.floats(0, 1), st.floats(0, 1)), min_size=2, max_size=12),
    x=st.floats(-0.2, 0.2),
    z=st.floats(0.1, 0.45),
)
def test_random_commands_never_diverge(engine, motor, knots, x, z):
    """Piecewise-constant random setpoints, switching instantly, as the motors execute them (100 Hz hold, 80 mm/s:
    ``actuation.motor``): the hardest inputs the robot can get. Ideal motors switching instantly are harder than
    that: at 2 ms an antagonist step (setpoints (0.69, 0) then (0, 1), object at (-0.19, 0.31)) strikes the object
    at 9 m/s and MuJoCo resets the unstable step, which the engine flags as diverged (``test_blow_up_...``)."""
    n = engine.nstep_for(HORIZON_S)
    ticks = int(round(HORIZON_S * motor.command_rate_hz))
    setpoints = np.repeat(np.array(knots), -(-ticks // len(knots)), axis=0)[:ticks]
    cmd = motor_positions(setpoints[None], engine.timestep * np.arange(n), motor)[0]
    obj = (x, z) if abs(x) > 0.06 else (x, z + 0.5)  # never start inside the body
    traj = engine.run(cmd[None], obj)
    assert not traj.diverged[0]
    assert np.isfinite(traj.body).all() and np.abs(traj.body).max() < 0.5
    assert np.abs(traj.object_vel).max() < 10.0


def test_blow_up_is_flagged_not_raised(tmp_path, monkeypatch):
    """An unstable design (absurd servo gain and force, coarse step) diverges and is flagged."""
    monkeypatch.chdir(tmp_path)  # MuJoCo writes its warning log to the working directory
    design = SpiralDesign(tendon_max_force_n=1e9, servo_position_gain_n_per_m=1e12)
    eng = RolloutEngine(SceneSpec(design=design, sim=SimOptions(timestep_s=0.01, integrator="Euler")))
    good = RolloutEngine(SceneSpec())
    cmd = np.tile([1.0, 0.0], (200, 1))[None]
    assert eng.run(cmd, FAR_AWAY).diverged[0]
    assert not good.run(cmd, FAR_AWAY).diverged[0]


def test_bad_command_shapes_are_rejected(engine):
    with pytest.raises(ValueError, match=r"\(nbatch, nstep, 2\)"):
        engine.run(np.zeros((10, 2)), FAR_AWAY)
    with pytest.raises(ValueError, match="NaN"):
        engine.run(np.full((1, 10, 2), np.nan), FAR_AWAY)


def test_mirrored_parameters_at_the_mirrored_condition_give_the_mirrored_rollout(engine):
    """The exact symmetry behind the warm start's mirror augmentation."""
    from spirob_olr.actuation import DEFAULT_BOUNDS, mirror_params, tendon_commands
    from spirob_olr.conditions import TaskCondition, mirror_xi

    rng = np.random.default_rng(5)
    p = DEFAULT_BOUNDS.lower + rng.uniform(size=(3, 24)) * (DEFAULT_BOUNDS.upper - DEFAULT_BOUNDS.lower)
    t = np.arange(engine.nstep_for(HORIZON_S)) * engine.timestep
    u, u_m = tendon_commands(p, t, HORIZON_S), tendon_commands(mirror_params(p), t, HORIZON_S)
    np.testing.assert_allclose(u_m, u[..., ::-1], atol=1e-12)
    a = engine.run(u, (0.12, 0.25))
    b = engine.run(u_m, (-0.12, 0.25))
    np.testing.assert_allclose(b.object_pos, a.object_pos * [-1, 1], atol=1e-6)
    np.testing.assert_allclose(b.tip, a.tip * [-1, 1], atol=1e-6)
    cond = TaskCondition.throw(0.12, 0.25, 45.0, 0.3)
    np.testing.assert_allclose(mirror_xi(cond.xi), TaskCondition.throw(-0.12, 0.25, 135.0, 0.3).xi, atol=1e-12)
