"""Success tests: explicit, physical, and not fooled by a whip."""

import numpy as np
import pytest

from spirob_olr.objectives import ObjectiveWeights, a_wrap, grasp_cost
from spirob_olr.pipeline.physics import PROBE_OBJECT, ramp_commands
from spirob_olr.sim import Trajectory
from spirob_olr.success import GraspSuccessSpec, angular_coverage_rad, grasp_enclosure, grasp_retention, grasp_success


@pytest.fixture(scope="module")
def curls(engine):
    """Full curl (1, 0), partial curl (0.8, 0) around the probe object, and the object far away."""
    cmds = np.stack([ramp_commands(engine, 3.5, 2.0, 1.0, 0.0), ramp_commands(engine, 3.5, 2.0, 0.8, 0.0)])
    near = engine.run(cmds, PROBE_OBJECT)
    far = engine.run(cmds[:1], (0.2, 0.3))
    return near, far


def test_angular_coverage_of_known_point_sets():
    centre = np.zeros((1, 2))
    ring = np.stack([0.03 * np.array([np.cos(a), np.sin(a)]) for a in np.linspace(0, 2 * np.pi, 8, endpoint=False)])
    assert angular_coverage_rad(ring[None], centre, 0.04)[0] == pytest.approx(2 * np.pi * 7 / 8)
    half = ring[:5]  # 0 .. 180 deg
    assert angular_coverage_rad(half[None], centre, 0.04)[0] == pytest.approx(np.pi)
    assert angular_coverage_rad(ring[None] * 10, centre, 0.04)[0] == 0.0  # all too far


def test_a_curl_around_the_object_is_a_grasp(engine, curls):
    near, far = curls
    spec = GraspSuccessSpec()
    np.testing.assert_array_equal(grasp_success(engine, near, spec), [True, True])
    assert not grasp_success(engine, far, spec)[0]  # never touched it


def test_retention_discriminates_a_loose_hold(engine, curls):
    """The partial curl encloses the object but cannot resist a push of three times the default."""
    near, _ = curls
    strong = GraspSuccessSpec(push_force_n=0.3)
    assert grasp_enclosure(near, strong).all()
    np.testing.assert_array_equal(grasp_retention(engine, near, strong), [True, False])


def test_a_free_object_fails_retention(engine):
    """With no robot contact, the 0.1 N push (1.7 x table friction) carries the object away."""
    traj = engine.run(np.zeros((1, 10, 2)), (0.2, 0.3))
    assert not grasp_retention(engine, traj, GraspSuccessSpec())[0]


def test_whip_loophole_earns_sweep_but_no_success(engine):
    """A flung object that the tip circles once while it flies away: the cost rewards the
    sweep but A_gap grows with the distance, and neither success test passes."""
    n, real = 200, engine.run(np.zeros((1, 200, 2)), (0.2, 0.3))
    t = np.linspace(0, 1, n)
    obj = np.column_stack([0.1 + 0.3 * t, 0.3 + 0.0 * t])[None]
    tip = obj + 0.05 * np.stack([np.cos(2 * np.pi * t), np.sin(2 * np.pi * t)], axis=-1)[None]
    body = np.repeat(real.body, 1, axis=0)  # the body stays where the real robot is (straight)
    traj = Trajectory(times=real.times, commands=real.commands, tip=tip, body=body, object_pos=obj,
                      object_vel=np.zeros_like(obj), unit_contact=np.zeros_like(real.unit_contact),
                      joint_angle=real.joint_angle, tendon_force=real.tendon_force,
                      cable_length=real.cable_length, motor_force=real.motor_force, diverged=np.zeros(1, bool), final_state=real.final_state)
    assert a_wrap(tip, obj)[0, -1] == pytest.approx(2 * np.pi, abs=1e-6)
    held = ObjectiveWeights()
    # the gap term charges for an object far from the body
    assert grasp_cost(traj, held)[0] > -2 * np.pi + held.w_gap * 0.2
    assert not grasp_enclosure(traj, GraspSuccessSpec())[0]


def test_bad_success_thresholds_are_named():
    with pytest.raises(ValueError, match="min_coverage_deg"):
        GraspSuccessSpec(min_coverage_deg=400)
    with pytest.raises(ValueError, match="push_force_n"):
        GraspSuccessSpec(push_force_n=0)
