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
GRASP_OBJECT = (-0.04, 0.40)  # in reach on the left, beside the distal third of the body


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
    # a spiral: the total curl exceeds one and a half turns, tighter toward the tip
    assert q_left.sum() > 3 * np.pi
    assert q_left[-6:].mean() > q_left[:6].mean()
    tip_l, tip_r = traj.tip[0, -1], traj.tip[1, -1]
    assert tip_l[0] < -0.05 and tip_r[0] > 0.05
    assert tip_l[1] < 0.15  # the tip has curled back toward the base
    # mirror symmetry between the two sides
    np.testing.assert_allclose(tip_l, tip_r * [-1, 1], atol=1e-6)
    np.testing.assert_allclose(traj.body[0], traj.body[1] * [-1, 1], atol=1e-6)


@pytest.mark.parametrize("level", [0.3, 0.7, 1.0])
def test_equal_pulls_keep_the_body_straight(engine, level):
    traj = engine.run(constant(engine, level, level)[None], FAR_AWAY)
    assert np.abs(traj.joint_angle).max() < 1e-9
    np.testing.assert_allclose(traj.tip[0, -1], [0.0, 0.46], atol=1e-6)
    if level > 0.5:  # above the slack point both cables are taut and co-contract
        assert np.all(traj.tendon_force[0, -1] > 1.0)
    else:
        assert np.all(traj.tendon_force[0, -1] == 0.0)


def test_zero_command_returns_to_the_rest_pose(engine):
    """Curl fully, release at 1.5 s; 5.5 s later the elastic body is back at rest."""
    cmd = ramp(engine, 1.0, 1.0, 0.0, horizon_s=7.0)
    cmd[engine.nstep_for(1.5):] = 0.0
    traj = engine.run(cmd[None], FAR_AWAY)
    assert traj.joint_angle[0, engine.nstep_for(1.4)].sum() > np.pi  # it was curled
    assert np.degrees(np.abs(traj.joint_angle[0, -1])).max() < 1.0
    assert np.linalg.norm(traj.tip[0, -1] - [0.0, 0.46]) < 0.005


def test_joint_limits_hold_under_maximal_command(engine):
    # full pull on one cable, and full pull against a partly taut antagonist (60 N on both)
    cmds = np.stack([constant(engine, 1, 0), constant(engine, 1, 0.3), ramp(engine, 0.5, 1, 0)])
    traj = engine.run(cmds, FAR_AWAY)
    limit = engine.model.jnt_range[: engine.n_units, 1]
    excess_deg = np.degrees(np.abs(traj.joint_angle) - limit)
    # the drive's full force on one cable, nearly on the other (where the curl stops depends on which joints
    # reach their limits first)
    assert traj.tendon_force[1, -1].max() == pytest.approx(60.0) and traj.tendon_force[1, -1].min() > 50.0
    # steady state: within 0.5 deg of the limit even at the drive's full force
    assert excess_deg[:, -engine.nstep_for(0.5):].max() < 0.5
    # a fast (0.5 s) ramp to full pull overshoots the soft limit by at most 3 deg
    assert excess_deg[2].max() < 3.0


def test_ramp_command_wraps_the_tip_around_an_object(engine):
    traj = engine.run(ramp(engine, 2.0, 1.0, 0.0)[None], GRASP_OBJECT)
    assert not traj.diverged[0]
    assert a_wrap(traj.tip, traj.object_pos, upto=-1)[0] > 2 * np.pi
    # the object ends enclosed, touching several units at once
    assert traj.unit_contact[0, -1].sum() >= 3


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
    """Default 2 ms vs 0.5 ms: tip and object agree within 3 mm for a grasp ramp and a smooth free motion."""
    fine_dt = SimOptions().timestep_s / 4
    coarse = RolloutEngine(SceneSpec(), nthread=2)
    fine = RolloutEngine(SceneSpec(sim=dataclasses.replace(SimOptions(), timestep_s=fine_dt)), nthread=2)

    def commands(eng):
        t = np.arange(eng.nstep_for(HORIZON_S)) * eng.timestep
        grasp = np.column_stack([np.clip(t / 2.0, 0, 1), np.zeros_like(t)])
        wave = 0.5 + 0.5 * np.sin(2 * np.pi * 0.3 * t) ** 2
        free = np.column_stack([wave, np.full_like(t, 0.3)])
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
    """An unstable design (absurd cable stiffness, coarse step) diverges and is flagged."""
    monkeypatch.chdir(tmp_path)  # MuJoCo writes its warning log to the working directory
    design = SpiralDesign(tendon_kp_n_per_m=1e9, tendon_kv_ns_per_m=0.0, tendon_max_force_n=1e9,
                          armature_tip_kgm2=0.0)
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
