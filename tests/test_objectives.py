import dataclasses
import math
import warnings

import numpy as np
import pytest

from spirob_olr.objectives import (
    ObjectiveWeights,
    a_dir,
    a_gap,
    a_vel,
    a_wrap,
    find_release,
    grasp_cost,
    hold_fraction,
    hold_window_steps,
    j_enc,
    j_grasp,
    j_throw,
    release_direction_error_deg,
    release_velocity_of,
    throw_cost,
    throw_success,
    v_rel,
)
from spirob_olr.sim.engine import Trajectory

PENALTY = ObjectiveWeights().failure_penalty

NSTEP = 201
W = ObjectiveWeights()
PAPER = ObjectiveWeights(speed_hinge=False, speed_margin=0.0, direction_angle=False)  # the paper's A_vel and A_dir
HINGE = ObjectiveWeights(speed_hinge=True, speed_margin=0.0, direction_angle=False)  # hinge at v_min, paper A_dir


def circle(centre, radius, theta0, turns, nstep=NSTEP):
    """(1, nstep, 2) points at angle theta0 + 2 pi turns t/T about a (nstep, 2) or (2,) centre."""
    th = theta0 + 2 * np.pi * turns * np.linspace(0, 1, nstep)
    return (np.asarray(centre) + radius * np.stack([np.cos(th), np.sin(th)], axis=-1))[None]


def moving_centre(nstep=NSTEP):
    t = np.linspace(0, 1, nstep)
    return np.stack([0.3 + 0.5 * t, 0.1 - 0.2 * t], axis=-1)


def ring(centre, radius, n=12):
    """(1, nstep, n, 2) body samples evenly spread on a circle about a (nstep, 2) centre."""
    th = np.linspace(0, 2 * np.pi, n, endpoint=False)
    return (centre[:, None, :] + radius * np.stack([np.cos(th), np.sin(th)], axis=-1)[None])[None]


# --- weights ---------------------------------------------------------------------

def test_weights_defaults_and_from_dict():
    assert (W.w_wrap, W.w_gap, W.w_dir, W.w_vel, W.delta, W.failure_penalty) == (1.0, 20.0, 50.0, 150.0, 1e-3, 200.0)
    w = ObjectiveWeights.from_dict({"w_gap": 3, "failure_penalty": 50.0})
    assert (w.w_gap, w.failure_penalty, w.w_wrap) == (3.0, 50.0, 1.0)
    with pytest.raises(ValueError, match="w_gapp"):
        ObjectiveWeights.from_dict({"w_gapp": 1.0})


@pytest.mark.parametrize("field", ["w_wrap", "w_gap", "w_dir", "w_vel", "delta", "failure_penalty"])
def test_weights_must_be_finite_and_non_negative(field):
    with pytest.raises(ValueError, match=field):
        ObjectiveWeights(**{field: -1.0})
    with pytest.raises(ValueError, match=field):
        ObjectiveWeights(**{field: float("nan")})


@pytest.mark.parametrize("field", ["delta", "failure_penalty"])
def test_regularizer_and_penalty_must_be_positive(field):
    with pytest.raises(ValueError, match=field):
        ObjectiveWeights(**{field: 0.0})


def test_a_zero_weight_switches_a_term_off():
    """The ablations (without A_wrap, without A_gap) set one weight to zero."""
    assert ObjectiveWeights(w_wrap=0.0).w_wrap == 0.0 and ObjectiveWeights(w_gap=0.0).w_gap == 0.0


# --- enclosure -------------------------------------------------------------------

@pytest.mark.parametrize("theta0", [0.3, np.pi, -np.pi, np.pi - 1e-9])
def test_ccw_loop_sweeps_two_pi_even_across_the_seam(theta0):
    obj = np.broadcast_to([0.2, 0.1], (1, NSTEP, 2))
    sweep = a_wrap(circle([0.2, 0.1], 0.05, theta0, 1.0), obj)
    assert sweep.shape == (1, NSTEP)
    assert sweep[0, -1] == pytest.approx(2 * np.pi, abs=1e-9)
    assert sweep[0, 0] == 0 and sweep[0, NSTEP // 2] == pytest.approx(np.pi, abs=1e-9)


def test_cw_loop_and_moving_object_and_per_item_index():
    c = moving_centre()
    tip = np.concatenate([circle(c, 0.04, 2.0, 1.0), circle(c, 0.04, -3.0, -1.0), circle(c, 0.04, 1.0, 1.5)])
    obj = np.broadcast_to(c, (3, NSTEP, 2))
    np.testing.assert_allclose(a_wrap(tip, obj, upto=-1), [2 * np.pi, -2 * np.pi, 3 * np.pi], atol=1e-9)
    # (nbatch,) evaluation indices: quarter, half and full horizon
    np.testing.assert_allclose(a_wrap(tip, obj, upto=[50, 100, 200]), [np.pi / 2, -np.pi, 3 * np.pi], atol=1e-9)


def test_a_gap_of_body_on_circle_is_radius():
    c = moving_centre()
    gap = a_gap(ring(c, 0.07), c[None])
    assert gap.shape == (1, NSTEP)
    np.testing.assert_allclose(gap, 0.07, rtol=1e-12)


def test_j_enc_and_j_grasp_hand_values():
    c = moving_centre()
    tip, body, obj = circle(c, 0.05, 0.0, 1.0), ring(c, 0.05), c[None]
    # full loop, gap 0.05 m: -1 * 2 pi + 20 * 0.05
    assert j_grasp(tip, body, obj)[0] == pytest.approx(-2 * np.pi + 1.0, abs=1e-9)
    assert j_enc(tip, body, obj, upto=100)[0] == pytest.approx(-np.pi + 1.0, abs=1e-9)
    w = ObjectiveWeights(w_wrap=2.0, w_gap=10.0)
    assert j_enc(tip, body, obj, w)[0, 50] == pytest.approx(-2.0 * np.pi / 2 + 0.5, abs=1e-9)


def test_diverged_grasp_gets_penalty_without_warnings():
    c = moving_centre()
    tip = np.concatenate([circle(c, 0.05, 0.0, 1.0), np.full((1, NSTEP, 2), np.nan)])
    body = np.concatenate([ring(c, 0.05), np.full((1, NSTEP, 12, 2), np.inf)])
    obj = np.concatenate([c[None], np.full((1, NSTEP, 2), np.inf)])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        cost = j_grasp(tip, body, obj, diverged=np.array([True, True]))
    np.testing.assert_array_equal(cost, [PENALTY, PENALTY])


# --- release ---------------------------------------------------------------------

def test_find_release_uses_last_separation_and_rejects_no_release():
    contact = np.array([
        [0, 1, 1, 0, 0, 1, 1, 0, 0],  # two separations: the last one (6 -> 7)
        [1, 1, 1, 1, 0, 0, 0, 0, 0],  # in contact from the start
        [0, 0, 0, 0, 0, 0, 0, 0, 1],  # contact only at the final step: no separation
        [0, 1, 1, 0, 0, 0, 1, 1, 1],  # regained contact until the end: no release
        [0, 0, 0, 0, 0, 0, 0, 0, 0],  # never in contact
        [1, 1, 1, 1, 1, 1, 1, 1, 0],  # separation at the very last step
    ], dtype=bool)
    t_minus, t_plus = find_release(contact)
    np.testing.assert_array_equal(t_minus, [6, 3, -1, -1, -1, 7])
    np.testing.assert_array_equal(t_plus, [7, 4, -1, -1, -1, 8])


def test_v_rel_reads_object_velocity_after_release():
    vel = np.arange(2 * 5 * 2, dtype=float).reshape(2, 5, 2)
    v = v_rel(vel, np.array([3, -1]))
    np.testing.assert_array_equal(v[0], [6.0, 7.0])
    assert np.all(np.isnan(v[1]))


def test_a_dir_aligned_opposite_and_a_vel():
    d = np.array([0.6, 0.8])
    v = np.array([2 * d, -2 * d, [0.8, -0.6]])
    delta = 1e-3
    np.testing.assert_allclose(a_dir(v, d, delta), [1 - 2 / (2 + delta), 1 + 2 / (2 + delta), 1.0], atol=1e-15)
    assert a_dir(v[:1], d, delta)[0] < 1e-3 and a_dir(v[1:2], d, delta)[0] == pytest.approx(2, abs=1e-3)
    # direction is normalized: a non-unit d_des gives the same value
    np.testing.assert_allclose(a_dir(v, 5 * d, delta), a_dir(v, d, delta), atol=1e-15)
    np.testing.assert_allclose(a_vel(v, 1.5), [-0.5, -0.5, 0.5], atol=1e-15)


def test_direction_error_degrees():
    d = np.array([1.0, 0.0])
    v = np.array([[3.0, 0.0], [0.0, 2.0], [-1.0, 0.0], [1.0, -1.0], [0.0, 0.0]])
    err = release_direction_error_deg(v, d)
    np.testing.assert_allclose(err[:4], [0.0, 90.0, 180.0, 45.0], atol=1e-12)
    assert np.isnan(err[4])


def test_throw_success_boundaries():
    d = np.array([0.0, 1.0])  # straight up

    def at(deg, speed):
        r = math.radians(deg)
        return [speed * math.sin(r), speed * math.cos(r)]

    v = np.array([at(4.9, 2.5), at(5.1, 2.5), at(-4.9, 2.5), at(0.0, 1.999), at(0.0, 2.0), [np.nan, np.nan]])
    np.testing.assert_array_equal(throw_success(v, d, v_min=2.0), [True, False, True, False, True, False])
    np.testing.assert_array_equal(throw_success(v[:2], d, v_min=2.0, max_dir_err_deg=6.0), [True, True])


# --- pick-and-throw cost -----------------------------------------------------------

def throw_scene():
    """Three copies of one rollout: tip half-loops about a fixed object at 0.05 m, body at 0.05 m.

    Item 0 releases at 120 -> 121 with v = (0, 3) m/s; item 1 never separates;
    item 2 is like item 0 but diverged.
    """
    c = np.broadcast_to([0.3, 0.0], (NSTEP, 2))
    tip = np.repeat(circle(c, 0.05, 0.0, 0.5), 3, axis=0)
    body = np.repeat(ring(c, 0.05), 3, axis=0)
    obj = np.repeat(c[None], 3, axis=0)
    vel = np.zeros((3, NSTEP, 2))
    vel[:, 121] = [0.0, 3.0]
    contact = np.zeros((3, NSTEP), dtype=bool)
    contact[:, 40:121] = True
    contact[1, 121:] = True
    return tip, body, obj, vel, contact, np.array([False, False, True])


def test_j_throw_hand_value_and_failures():
    tip, body, obj, vel, contact, diverged = throw_scene()
    cost = j_throw(tip, body, obj, vel, contact, d_des=[0.0, 1.0], v_min=2.5, diverged=diverged, weights=PAPER)
    # J_enc(t^- = 120): sweep pi * 120/200, gap 0.05; aligned 3 m/s vs v_min 2.5
    expected = -np.pi * 0.6 + 20 * 0.05 + 50 * (1 - 3 / (3 + 1e-3)) + 150 * (2.5 - 3.0)
    assert cost[0] == pytest.approx(expected, abs=1e-9)
    np.testing.assert_array_equal(cost[1:], [PENALTY, PENALTY])


def test_speed_hinge_charges_only_a_shortfall():
    """Paper's A_vel pays for every m/s above v_min; the hinge stops paying at v_min."""
    d = np.array([0.0, 1.0])
    v = np.array([0.5 * d, 1.5 * d, 4.0 * d])
    np.testing.assert_allclose(a_vel(v, 1.5), [1.0, 0.0, -2.5], atol=1e-15)
    np.testing.assert_allclose(a_vel(v, 1.5, hinge=True), [1.0, 0.0, 0.0], atol=1e-15)
    # in J_throw: the same rollout released 3 m/s over v_min = 2.5 earns no speed bonus with the hinge
    tip, body, obj, vel, contact, diverged = throw_scene()
    paper = j_throw(tip, body, obj, vel, contact, [0.0, 1.0], 2.5, diverged, PAPER)
    hinged = j_throw(tip, body, obj, vel, contact, [0.0, 1.0], 2.5, diverged, HINGE)
    assert hinged[0] == pytest.approx(paper[0] + 150 * 0.5, abs=1e-9)
    slow = j_throw(tip, body, obj, vel, contact, [0.0, 1.0], 3.5, diverged, HINGE)
    assert slow[0] == pytest.approx(hinged[0] + 150 * 0.5, abs=1e-9)  # a 0.5 m/s shortfall is charged
    np.testing.assert_array_equal(hinged[1:], [PENALTY, PENALTY])


def test_speed_margin_charges_up_to_the_raised_reference():
    """With a margin the hinge charges releases just above v_min; the paper's term only shifts."""
    d = np.array([0.0, 1.0])
    v = np.array([1.5 * d, 1.6 * d, 2.0 * d])  # at v_min = 1.5, 1/15 over it, and past 1.2 v_min = 1.8
    np.testing.assert_allclose(a_vel(v, 1.5, hinge=True, margin=0.2), [0.3, 0.2, 0.0], atol=1e-12)
    np.testing.assert_allclose(a_vel(v, 1.5, margin=0.2) - a_vel(v, 1.5), 0.3, atol=1e-12)
    tip, body, obj, vel, contact, diverged = throw_scene()  # released at 3 m/s
    w = ObjectiveWeights(speed_hinge=True, direction_angle=False, speed_margin=0.25)
    at_edge = j_throw(tip, body, obj, vel, contact, [0.0, 1.0], 2.5, diverged, w)  # reference 3.125 m/s
    plain = j_throw(tip, body, obj, vel, contact, [0.0, 1.0], 2.5, diverged, HINGE)
    assert at_edge[0] == pytest.approx(plain[0] + 150 * 0.125, abs=1e-9)
    with pytest.raises(ValueError, match="speed_margin"):
        ObjectiveWeights(speed_margin=-0.1)


def test_direction_angle_is_linear_near_zero_and_agrees_at_0_90_180():
    """The angle form equals the paper's term at 0, 90 and 180 deg but charges small errors linearly."""
    d = np.array([0.0, 1.0])
    angles = np.radians([0.0, 5.0, 10.0, 90.0, 180.0])
    v = 2.0 * np.stack([np.sin(angles), np.cos(angles)], axis=-1)  # 2 m/s at each angle from d
    delta = 1e-9
    paper, angle = a_dir(v, d, delta), a_dir(v, d, delta, angle=True)
    np.testing.assert_allclose(angle, 2 * angles / np.pi, atol=1e-8)
    np.testing.assert_allclose(angle[[0, 3, 4]], paper[[0, 3, 4]], atol=1e-6)
    # 5 deg: the paper's term is 1 - cos 5 deg = 0.0038, the angle form 1/18 = 0.056
    assert paper[1] == pytest.approx(1 - math.cos(math.radians(5)), abs=1e-6)
    assert angle[1] / paper[1] > 14
    # halving the error halves the angle form but quarters the paper's term
    assert angle[2] / angle[1] == pytest.approx(2, rel=1e-6)
    assert paper[2] / paper[1] == pytest.approx(4, rel=1e-2)
    # delta acts as in the paper's term: a slow release counts as 90 deg off whatever its direction,
    # a fast aimed one costs delta / (|v| + delta); a NaN (no release) stays NaN
    slow, fast = np.array([[0.0, 0.0], [1e-3, 0.0], [0.0, 1e-3]]), np.array([[0.0, 0.5]])
    np.testing.assert_allclose(a_dir(slow, d, 1e-3, angle=True), [1.0, 1.0, 0.5], atol=1e-12)
    np.testing.assert_allclose(a_dir(fast, d, 1e-3, angle=True), a_dir(fast, d, 1e-3), atol=1e-12)
    assert np.isnan(a_dir(np.full((1, 2), np.nan), d, angle=True)[0])
    # in J_throw the flag swaps only the direction term
    tip, body, obj, vel, contact, diverged = throw_scene()
    vel = vel.copy()
    vel[0, 121] = 3.0 * np.array([math.sin(math.radians(10)), math.cos(math.radians(10))])
    w = HINGE
    paper_cost = j_throw(tip, body, obj, vel, contact, d, 2.5, diverged, w)
    angle_cost = j_throw(tip, body, obj, vel, contact, d, 2.5, diverged, ObjectiveWeights(speed_hinge=True,
                                                                                            direction_angle=True))
    s = 3.0 / (3.0 + 1e-3)
    assert angle_cost[0] - paper_cost[0] == pytest.approx(50 * s * (1 / 9 - (1 - math.cos(math.radians(10)))), abs=1e-9)
    np.testing.assert_array_equal(angle_cost[1:], [PENALTY, PENALTY])


def test_hold_fraction_tells_a_carried_release_from_a_strike():
    """Share of the window ending at t_rel^- in contact: ~1 carried, contact time / window for a strike."""
    contact = np.zeros((5, 40), dtype=bool)
    contact[0, 5:30] = True                  # carried for 25 steps, released at step 30
    contact[1, 27:30] = True                 # a 3-step strike
    contact[2, [20, 22, 24, 26, 28, 29]] = True  # chattering contact, 6 of the last 10 states
    contact[3, 0:4] = True                   # released at step 4: the window reaches before t = 0
    # row 4: never in contact -> no release
    np.testing.assert_allclose(hold_fraction(contact, 10), [1.0, 0.3, 0.6, 0.4, 0.0], atol=1e-12)
    np.testing.assert_allclose(hold_fraction(contact[:1], 25), [1.0])
    np.testing.assert_allclose(hold_fraction(contact[:1], 50), [0.5])
    contact[0, -1] = True                    # contact regained at the end: no release, 0
    assert hold_fraction(contact[:1], 10)[0] == 0.0
    assert hold_window_steps(0.1, 0.002) == 50 and hold_window_steps(0.1, 0.0005) == 200
    assert hold_window_steps(1e-4, 0.002) == 1


def test_hold_term_charges_the_unheld_share_of_the_window():
    tip, body, obj, vel, contact, diverged = throw_scene()  # row 0: in contact for steps 40-120, release at 121
    w = HINGE
    base = j_throw(tip, body, obj, vel, contact, [0.0, 1.0], 2.5, diverged, w)
    dt = 0.01
    held = dataclasses.replace(HINGE, w_hold=10.0, hold_window_s=0.4)   # 40 steps, all in contact
    long = dataclasses.replace(HINGE, w_hold=10.0, hold_window_s=1.62)  # 162 steps, 81 in contact
    def held_of(w):
        return hold_fraction(contact, hold_window_steps(w.hold_window_s, dt))

    cost = j_throw(tip, body, obj, vel, contact, [0.0, 1.0], 2.5, diverged, held, held_of(held))
    assert cost[0] == pytest.approx(base[0])
    cost = j_throw(tip, body, obj, vel, contact, [0.0, 1.0], 2.5, diverged, long, held_of(long))
    assert cost[0] == pytest.approx(base[0] + 10.0 * 0.5, abs=1e-9)
    np.testing.assert_array_equal(cost[1:], [PENALTY, PENALTY])
    with pytest.raises(ValueError, match="hold fraction"):
        j_throw(tip, body, obj, vel, contact, [0.0, 1.0], 2.5, diverged, long)
    with pytest.raises(ValueError, match="hold_window_s"):
        ObjectiveWeights(hold_window_s=0.0)


def test_trajectory_wrappers():
    tip, body, obj, vel, contact, diverged = throw_scene()
    nbatch, nstep = contact.shape
    unit_contact = np.zeros((nbatch, nstep, 4), dtype=bool)
    unit_contact[..., 2] = contact
    traj = Trajectory(
        times=np.linspace(0, 2, nstep), commands=np.full((nbatch, nstep, 2), 0.5), tip=tip, body=body,
        object_pos=obj, object_vel=vel, unit_contact=unit_contact, joint_angle=np.zeros((nbatch, nstep, 4)),
        tendon_force=np.zeros((nbatch, nstep, 2)), cable_length=np.full((nbatch, nstep, 2), 0.39),
        motor_force=np.zeros((nbatch, nstep, 2)), diverged=diverged, final_state=np.zeros((nbatch, 1)))
    cost = throw_cost(traj, [0.0, 1.0], 2.5, PAPER)
    assert cost[0] == pytest.approx(-np.pi * 0.6 + 1.0 + 50 * (1 - 3 / 3.001) + 150 * (2.5 - 3.0), abs=1e-9)
    np.testing.assert_array_equal(cost[1:], [PENALTY, PENALTY])
    # grasp: half loop at T, item 2 diverged
    np.testing.assert_allclose(grasp_cost(traj), [-np.pi + 1.0, -np.pi + 1.0, PENALTY], atol=1e-9)
    v = release_velocity_of(traj)
    np.testing.assert_array_equal(v[0], [0.0, 3.0])
    assert np.all(np.isnan(v[1:]))
    np.testing.assert_array_equal(throw_success(v, [0.0, 1.0], 2.5), [True, False, False])


def test_either_way_wrap_makes_mirror_images_cost_the_same():
    """A clockwise loop (an object on the right, wrapped by a right curl) costs the same as its
    counter-clockwise mirror image by default; the paper's signed sweep charges the clockwise one."""
    obj = np.broadcast_to([0.2, 0.1], (1, NSTEP, 2))
    ccw, cw = circle([0.2, 0.1], 0.05, 0.0, 1.0), circle([0.2, 0.1], 0.05, 0.0, -1.0)
    body = np.broadcast_to(np.asarray(obj)[:, :, None, :] + 0.03, (1, NSTEP, 3, 2))
    either, signed = ObjectiveWeights(), ObjectiveWeights(wrap_either_way=False)
    assert j_enc(ccw, body, obj, either, upto=-1)[0] == pytest.approx(j_enc(cw, body, obj, either, upto=-1)[0])
    gap = 20.0 * 0.03 * np.sqrt(2)
    assert j_enc(ccw, body, obj, signed, upto=-1)[0] == pytest.approx(-2 * np.pi + gap)
    assert j_enc(cw, body, obj, signed, upto=-1)[0] == pytest.approx(2 * np.pi + gap)
