"""The tendon motor model: 100 Hz hold, rate limit and stroke, inside the rollout and in the hardware export."""

import dataclasses

import numpy as np
import pytest

from spirob_olr.actuation import DEFAULT_BOUNDS, MotorSpec, executed_commands, motor_positions, tendon_commands
from spirob_olr.conditions import TaskCondition
from spirob_olr.hardware.export import export_p, sample_rate_mm_s, zoh_commands
from spirob_olr.hardware.spec import ExportSpec, HardwareError
from spirob_olr.problem import Problem

MOTOR = MotorSpec(command_rate_hz=100.0, rate_limit_mm_s=80.0, stroke_mm=320.0, start_limit=0.5)
T = 3.5


def random_p(n, seed=0):
    rng = np.random.default_rng(seed)
    return DEFAULT_BOUNDS.lower + rng.uniform(size=(n, 24)) * (DEFAULT_BOUNDS.upper - DEFAULT_BOUNDS.lower)


def test_executed_cables_never_move_faster_than_the_limit_nor_leave_the_stroke():
    times = np.arange(3500) * 1e-3
    m = executed_commands(random_p(64), times, T, 0.04, MOTOR)
    rate_mm_s = np.abs(np.diff(m, axis=1)).max() / 1e-3 * MOTOR.stroke_mm
    assert rate_mm_s <= 80.0 * (1 + 1e-9)
    assert m.min() >= 0.0 and m.max() <= 1.0
    ideal = tendon_commands(random_p(64), times, T)
    assert np.abs(np.diff(ideal, axis=1)).max() / 1e-3 * 320.0 > 300.0  # the limit is active for these p


def test_an_ideal_motor_executes_u_exactly():
    times = np.arange(1750) * 2e-3
    p = random_p(8)
    ideal = dataclasses.replace(MOTOR, rate_limit_mm_s=None)
    np.testing.assert_array_equal(executed_commands(p, times, T, 0.04, ideal), tendon_commands(p, times, T))
    np.testing.assert_array_equal(executed_commands(p, times, T, 0.04, None), tendon_commands(p, times, T))


def test_a_slow_setpoint_is_reached_one_period_after_it_is_sent():
    """Within the limit, the motor is at setpoint k at the end of period k (zero-order hold, no lag beyond it)."""
    k = np.arange(50)
    setpoints = np.stack([0.3 + 0.001 * k, 0.2 + 0.0005 * k], axis=-1)[None]  # 32 and 16 mm/s
    at_ticks = motor_positions(setpoints, (k[1:]) / 100.0, MOTOR)[0]
    np.testing.assert_allclose(at_ticks, setpoints[0, :-1], atol=1e-12)


def test_a_step_is_followed_at_the_limit_and_the_start_is_taut_at_most():
    setpoints = np.zeros((1, 300, 2))
    setpoints[:, :, 0], setpoints[:, :, 1] = 1.0, 0.2
    times = np.linspace(0.0, 2.99, 600)
    m = motor_positions(setpoints, times, MOTOR)[0]
    assert m[0, 0] == pytest.approx(0.5) and m[0, 1] == pytest.approx(0.2)  # start: min(u(0), taut point)
    expected = np.minimum(0.5 + times * 80.0 / 320.0, 1.0)  # a ramp at 80 mm/s up to the stroke
    np.testing.assert_allclose(m[:, 0], expected, atol=1e-12)
    np.testing.assert_allclose(m[:, 1], 0.2)


def test_bad_motor_settings_are_named():
    with pytest.raises(ValueError, match="rate_limit_mm_s"):
        MotorSpec(command_rate_hz=100.0, rate_limit_mm_s=-1.0, stroke_mm=320.0, start_limit=0.5)
    with pytest.raises(ValueError, match="command_rate_hz"):
        MotorSpec(command_rate_hz=0.0, rate_limit_mm_s=80.0, stroke_mm=320.0, start_limit=0.5)


def test_the_rollout_runs_what_the_motors_execute_and_the_export_needs_no_stretch(engine):
    """The problem's commands are the motors'; their export has factor 1, and the twin's replay of the
    file (lead-in, hold, rate-limited motors) ends where the optimizer's rollout ended."""
    cond = TaskCondition.throw(0.10, 0.20, 90.0, 0.24)
    problem = Problem(engine=engine, condition=cond, bounds=DEFAULT_BOUNDS, horizon_s=T,
                      motor=MOTOR, verify_timestep_divisor=1)
    p = random_p(4, seed=3)
    cmds = problem.commands(p)
    assert np.abs(np.diff(cmds, axis=1)).max() / engine.timestep * 320.0 <= 80.0 * (1 + 1e-9)
    traj = problem.rollout(p)
    spec = ExportSpec()
    for i in range(len(p)):
        trial = export_p(p[i], T, 320.0, spec, motor=MOTOR)
        assert trial.factor == 1.0
        assert sample_rate_mm_s(trial.displacement_mm, spec.rate_hz) <= 80.0 * (1 + 1e-9)
        n = len(trial.times_s)
        u = zoh_commands(trial.times_s, trial.displacement_mm, 320.0, engine.timestep, duration_s=n / 100.0,
                         motor=MOTOR)
        # after the lead-in and the hold, the file's motors are the optimizer's, step for step (no delay)
        start = int(round(trial.profile_start_s / engine.timestep))
        np.testing.assert_allclose(u[start:start + cmds.shape[1]], cmds[i], atol=1e-9)
        replay = engine.run(u[None], problem.object_xz)
        np.testing.assert_allclose(replay.object_pos[0, -1], traj.object_pos[i, -1], atol=2e-3)


def test_a_file_rate_other_than_the_motors_is_named_before_export():
    with pytest.raises(HardwareError, match=r"hardware.export.rate_hz = 50.0 must equal .*command_rate_hz = 100.0"):
        export_p(random_p(1, seed=0)[0], T, 320.0, ExportSpec(rate_hz=50.0), motor=MOTOR)
