"""Success tests: explicit, physical, and not fooled by a whip."""

import numpy as np
import pytest

from spirob_olr.objectives import ObjectiveWeights, a_wrap, grasp_cost
from spirob_olr.pipeline.physics import ramp_commands
from spirob_olr.sim import Trajectory
from spirob_olr.success import GraspSuccessSpec, angular_coverage_rad, grasp_enclosure, grasp_retention, grasp_success


# Where the measured SpiRob (0.388 m free body, 13 hinges at 29.4 deg) grasps with a one-sided curl. A full
# left curl closes every hinge at its limit into a loop of ~45 mm centreline radius about (-0.105, 0.005).
# Measured at 2 ms (5 s horizon, commands ramped from 0 to (u, 0) over 2 s; the ramp first reels in the 160 mm of
# slack, so the loop closes at ~3.9 s and has settled by 4 s):
# - PINCH (-0.02, 0.07): the base units sweep the object into the crook between the base (units 0-2 touch it)
#   and the closing tip: coverage 252 deg at u = 1 and 250 deg at u = 0.94 (236 deg at u = 0.9: no longer a
#   grasp), and it moves 1.5 mm under 0.1 N and 2 mm under 10 N.
# - CAGE (-0.13, 0.04): the loop sweeps the object into its eye, which is wider than the object: coverage 215 deg,
#   no unit touching at the end, and a 0.1 N push moves it 25 mm inside the loop (it cannot leave it).
PINCH, CAGE, FAR = (-0.02, 0.07), (-0.13, 0.04), (0.2, 0.3)
HORIZON_S = 5.0


@pytest.fixture(scope="module")
def curls(engine):
    """Full curl (1, 0) and partial curl (0.94, 0) around the pinched object, the full curl with the object
    caged in its eye, and the full curl with the object far away."""
    cmds = np.stack([ramp_commands(engine, HORIZON_S, 2.0, 1.0, 0.0),
                     ramp_commands(engine, HORIZON_S, 2.0, 0.94, 0.0)])
    near = engine.run(cmds, PINCH)
    cage = engine.run(cmds[:1], CAGE)
    far = engine.run(cmds[:1], FAR)
    return near, cage, far


def test_angular_coverage_of_known_point_sets():
    centre = np.zeros((1, 2))
    ring = np.stack([0.03 * np.array([np.cos(a), np.sin(a)]) for a in np.linspace(0, 2 * np.pi, 8, endpoint=False)])
    assert angular_coverage_rad(ring[None], centre, 0.04)[0] == pytest.approx(2 * np.pi * 7 / 8)
    half = ring[:5]  # 0 .. 180 deg
    assert angular_coverage_rad(half[None], centre, 0.04)[0] == pytest.approx(np.pi)
    assert angular_coverage_rad(ring[None] * 10, centre, 0.04)[0] == 0.0  # all too far


def test_a_curl_around_the_object_is_a_grasp(engine, curls):
    """The full and the partial curl both hold the pinched object (default test: 240 deg, 3 units, 0.1 N);
    the same curl holds nothing when the object is out of its reach, or rattles loose in its eye."""
    near, cage, far = curls
    spec = GraspSuccessSpec()
    np.testing.assert_array_equal(grasp_success(engine, near, spec), [True, True])
    assert not grasp_success(engine, far, spec)[0]  # never touched it
    assert not grasp_success(engine, cage, spec)[0]  # caught, but neither touched nor covered enough


def test_retention_discriminates_a_loose_hold(engine, curls):
    """With the enclosure thresholds relaxed (180 deg, no unit required in contact), the object caged in the
    loop's eye passes enclosure too, and only the push tells the two apart: the pinched object stays within
    15 mm, the caged one rattles 25 mm across the loop."""
    near, cage, _ = curls
    lax = GraspSuccessSpec(min_coverage_deg=180.0, min_units_in_contact=0)
    assert grasp_enclosure(near, lax).all() and grasp_enclosure(cage, lax).all()
    assert not grasp_enclosure(cage, GraspSuccessSpec())[0]  # the default enclosure test already rejects it
    np.testing.assert_array_equal(grasp_retention(engine, near, lax), [True, True])
    assert not grasp_retention(engine, cage, lax)[0]
    # a push three times the default still does not move the pinched object out of tolerance
    np.testing.assert_array_equal(grasp_retention(engine, near, GraspSuccessSpec(push_force_n=0.3)), [True, True])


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
