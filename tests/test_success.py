"""Success tests: explicit, physical, and not fooled by a whip."""

import numpy as np
import pytest

from spirob_olr.objectives import ObjectiveWeights, a_wrap, grasp_cost
from spirob_olr.pipeline.physics import ramp_commands
from spirob_olr.sim import Trajectory
from spirob_olr.success import GraspSuccessSpec, angular_coverage_rad, grasp_enclosure, grasp_retention, grasp_success

# How the measured SpiRob (0.388 m free body, 13 hinges with 29.4 deg limits) holds the paper's 15 mm object.
# A full left curl closes every hinge at its limit, into a spiral whose eye is wider than the object: the curl
# sweeps an object beside the body into the eye and cages it there. Measured at 2 ms with commands ramped from
# 0 to (1, 0) over 2 s; the servo first reels in the 160 mm of slack (2 s at 80 mm/s), so the loop closes at
# ~3.9 s, and the rollouts run 5 s (at 3.5 s the loop is still open: 54 deg, and a push moves the object 58 mm):
# - object from (-0.12, 0.20) (PROBE_OBJECT): ends at (-0.096, -0.014), coverage 181 deg, 1 unit touching;
# - object from (-0.15, 0.10): ends at (-0.099, -0.015), coverage 175 deg, no unit touching;
# - under the 0.1 N retention push (1.7 x table friction: a free object goes 0.25 m in 0.5 s) the caged object
#   moves at most 26 / 27 mm: it rattles across the eye and cannot leave it.
# No curl from a start clear of the body (nor CMA-ES, 1500 rollouts at each of 11 starts) meets the default
# test's 240 deg with 3 units touching: the best cages reach ~220 deg with one unit. So the curl is judged
# here by a cage test with thresholds measured on this robot, and the default test is shown to reject a cage.
NEAR, BESIDE, FAR = (-0.12, 0.20), (-0.15, 0.10), (0.2, 0.3)
CAGE = GraspSuccessSpec(min_coverage_deg=150.0, min_units_in_contact=0, max_push_displacement_m=0.05)
HORIZON_S = 5.0


@pytest.fixture(scope="module")
def curls(engine):
    """The full curl (1, 0) around the object beside the middle of the body, the same curl whose last command
    (its final 2 ms step) is (0, 0) (the robot lets go as the horizon ends), the full curl around the object
    beside the lower body, and the full curl with the object out of reach."""
    curl = ramp_commands(engine, HORIZON_S, 2.0, 1.0, 0.0)
    letting_go = curl.copy()
    letting_go[-1] = 0.0
    near = engine.run(np.stack([curl, letting_go]), NEAR)
    beside = engine.run(curl[None], BESIDE)
    far = engine.run(curl[None], FAR)
    return near, beside, far


def test_angular_coverage_of_known_point_sets():
    centre = np.zeros((1, 2))
    ring = np.stack([0.03 * np.array([np.cos(a), np.sin(a)]) for a in np.linspace(0, 2 * np.pi, 8, endpoint=False)])
    assert angular_coverage_rad(ring[None], centre, 0.04)[0] == pytest.approx(2 * np.pi * 7 / 8)
    half = ring[:5]  # 0 .. 180 deg
    assert angular_coverage_rad(half[None], centre, 0.04)[0] == pytest.approx(np.pi)
    assert angular_coverage_rad(ring[None] * 10, centre, 0.04)[0] == 0.0  # all too far


def test_a_curl_around_the_object_is_a_grasp(engine, curls):
    """The full curl cages the object it sweeps, from either start beside the body (the cage test: 150 deg,
    pushed at most 50 mm); the same curl holds nothing when the object is out of its reach."""
    near, beside, far = curls
    assert grasp_success(engine, near.select([0]), CAGE)[0]
    assert grasp_success(engine, beside, CAGE)[0]
    assert not grasp_success(engine, far, CAGE)[0]  # never touched it
    assert not grasp_enclosure(far, GraspSuccessSpec(min_coverage_deg=1.0, min_units_in_contact=0))[0]


def test_retention_discriminates_a_loose_hold(engine, curls):
    """The curl that lets go in its last step ends in the same cage (181 deg, 1 unit touching: enclosure
    passes), but the retention pushes hold its last command: its cables pay out, the loop opens and the object
    leaves (113 mm under 0.1 N); the curl that keeps its command keeps the object within 26 mm. The default
    test rejects the cage twice: its rattle is beyond 15 mm, and 181 deg with one unit touching is short of
    its enclosure (240 deg, 3 units)."""
    near, _, _ = curls
    np.testing.assert_array_equal(grasp_enclosure(near, CAGE), [True, True])
    np.testing.assert_array_equal(grasp_retention(engine, near, CAGE), [True, False])
    assert not grasp_retention(engine, near.select([0]), GraspSuccessSpec())[0]
    assert not grasp_enclosure(near, GraspSuccessSpec()).any()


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
                      cable_length=real.cable_length, motor_force=real.motor_force,
                      diverged=np.zeros(1, bool), final_state=real.final_state)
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
