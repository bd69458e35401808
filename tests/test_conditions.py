"""Task conditions xi, workspace, rest-pose overlap, simulator reach map and condition sampling."""

import json
import math
import re

import numpy as np
import pytest

from spirob_olr.conditions import (
    ConditionError,
    ReachMap,
    TaskCondition,
    Workspace,
    overlaps_rest_pose,
    sample_conditions,
)
from spirob_olr.robot import ObstacleSpec, SceneSpec
from spirob_olr.sim import RolloutEngine

UNITS = SceneSpec().design.units()
RADIUS = SceneSpec().object.radius_m
L = UNITS.total_length


@pytest.fixture(scope="module")
def reach():
    return ReachMap.build(RolloutEngine(SceneSpec(), nthread=2))


def test_xi_layout_grasp_has_zero_throw_entries():
    c = TaskCondition.grasp(0.1, 0.3)
    np.testing.assert_array_equal(c.xi, [0.1, 0.3, 0.0, 0.0, 0.0, 0.0])
    assert c.xi.shape == (6,) and c.task == 0 and c.direction is None and c.direction_deg is None


def test_xi_layout_throw_direction_from_plus_x():
    c = TaskCondition.throw(-0.05, 0.35, 135.0, 0.24)
    s = math.sqrt(0.5)
    np.testing.assert_allclose(c.xi, [-0.05, 0.35, 1.0, -s, s, 0.24], atol=1e-15)
    np.testing.assert_allclose(TaskCondition.throw(0, 0.3, 90.0, 0.3).direction, (0.0, 1.0), atol=1e-15)
    assert c.direction_deg == pytest.approx(135.0)


CONDITIONS = [
    TaskCondition.grasp(0.1, 0.3),
    TaskCondition.grasp(-0.12345678, 0.05, obstacle=ObstacleSpec(0.02, 0.2, 0.01)),
    TaskCondition.throw(-0.05, 0.35, 135.0, 0.18),
    TaskCondition.throw(0.07, 0.2, 45.0, 0.32),
]


@pytest.mark.parametrize("c", CONDITIONS)
def test_round_trips(c):
    assert TaskCondition.from_xi(c.xi, obstacle=c.obstacle) == c
    d = json.loads(json.dumps(c.to_dict()))
    assert TaskCondition.from_dict(d) == c
    assert re.fullmatch(r"[a-z0-9+\-._]+", c.condition_id)
    assert TaskCondition.from_dict(d).condition_id == c.condition_id


def test_condition_ids_are_distinct_and_readable():
    ids = [c.condition_id for c in CONDITIONS] + [TaskCondition.grasp(0.1, 0.30000001).condition_id]
    assert len(set(ids)) == len(ids)
    assert ids[0].startswith("grasp_x+0.1000_z+0.3000_")
    assert ids[2].startswith("throw_x-0.0500_z+0.3500_d135.0_v0.180_")
    assert "obst" in ids[1]


@pytest.mark.parametrize(
    "make, named",
    [
        (lambda: TaskCondition(0.1, 0.2, task=2), "2"),
        (lambda: TaskCondition.from_xi([0.1, 0.2, 0.5, 0, 0, 0]), "0.5"),
        (lambda: TaskCondition(0.1, 0.2, task=1, direction=(1.0, 1.0), v_min_mps=0.2), "1.414"),
        (lambda: TaskCondition(0.1, 0.2, task=1, direction=(0.0, 0.0), v_min_mps=0.2), "direction"),
        (lambda: TaskCondition.throw(0.1, 0.2, 90.0, -0.1), "-0.1"),
        (lambda: TaskCondition.throw(0.1, 0.2, 90.0, float("inf")), "inf"),
        (lambda: TaskCondition(0.1, 0.2, task=0, v_min_mps=0.25), "0.25"),
        (lambda: TaskCondition(0.1, 0.2, task=0, direction=(0.0, 1.0)), "direction"),
        (lambda: TaskCondition.grasp(float("nan"), 0.2), "object_x_m"),
        (lambda: TaskCondition.grasp(0.1, None), "object_z_m"),
        (lambda: TaskCondition.from_dict({"object_x_m": 0.1, "object_z_m": 0.2, "colour": 1}), "colour"),
        (lambda: Workspace(x_range_m=(0.2, -0.2)), "x_range_m"),
    ],
)
def test_validation_errors_name_the_bad_value(make, named):
    with pytest.raises(ConditionError, match=re.escape(named)):
        make()


def test_workspace_bounds():
    ws = Workspace()
    assert ws.x_range_m == (-0.228, 0.227) and ws.z_range_m == (-0.100, 0.450)
    np.testing.assert_array_equal(
        ws.contains([-0.228, 0.227, 0.0, 0.2275, 0.0, 0.0], [-0.1, 0.45, 0.2, 0.2, -0.1001, 0.4501]),
        [True, True, True, False, False, False],
    )
    assert ws.validate(TaskCondition.grasp(0.0, 0.2)).object_z_m == 0.2
    with pytest.raises(ConditionError, match="object_z_m=0.46"):
        ws.validate(TaskCondition.grasp(0.0, 0.46))
    with pytest.raises(ConditionError, match="object_x_m=-0.3"):
        ws.validate(TaskCondition.grasp(-0.3, 0.2))


def test_rest_pose_overlap():
    # width at the base joint and half-way along unit 5, by linear interpolation
    z5 = UNITS.joint_z[5] + 0.5 * UNITS.length[5]
    half5 = 0.25 * (UNITS.width_proximal[5] + UNITS.width_distal[5])
    gap = RADIUS + 0.005
    x = np.array([0.0, 0.2, half5 + gap - 1e-4, -(half5 + gap - 1e-4), half5 + gap + 1e-4, 0.0, 0.0, 0.0, 0.0])
    z = np.array([0.2, 0.2, z5, z5, z5, L + gap - 1e-4, L + gap + 1e-4, -0.022 - gap + 1e-4, -0.022 - gap - 1e-4])
    np.testing.assert_array_equal(
        overlaps_rest_pose(UNITS, x, z, RADIUS), [True, False, True, True, False, True, False, True, False]
    )
    assert overlaps_rest_pose(UNITS, 0.0, 0.2, RADIUS).shape == ()
    assert overlaps_rest_pose(UNITS, np.zeros((3, 4)), 0.2, RADIUS).shape == (3, 4)


def test_reach_map_physical_points(reach):
    """The measured SpiRob (issue 35): a free body of L = 0.388 m, so the graspable arc is [L / 3, L - 0.085]
    = [0.129, 0.303] m. A full curl (every hinge at 29.4 deg) holds that arc at (-0.105, 0.063) to
    (-0.143, -0.030) m, and its mirror image. Measured with probes that have settled (ramps from the slack
    point held to 2.5 s, or from 0 held to 5 s): the points below as asserted, the farthest reachable cell at
    0.310 m (bound 0.328 m) and 41-42 % of the workspace (the 0.46 m robot of the paper's design reached more
    of the same box)."""
    x = [0.0, -0.12, 0.12, 0.0, 0.0, 0.0, 0.22, -0.227]
    z = [0.30, 0.05, 0.05, 0.20, 0.36, 1.0, 0.44, 0.45]
    # mid-body at rest (twice), both full-curl regions; the tip region (no body left to wrap) and
    # beyond the arm's length: no
    np.testing.assert_array_equal(reach.reachable(x, z), [True, True, True, True, False, False, False, False])
    # no graspable point lies farther from the base than L - wrap margin
    cx, cz = reach.cell_centres()
    assert np.hypot(cx, cz)[reach.grid].max() <= L - 0.085 + reach.tolerance_m + reach.cell_m
    assert 0.3 < reach.fraction_of_workspace() < 0.9


def test_reach_map_is_mirror_symmetric_within_one_cell(reach):
    g = reach.grid
    cx, _ = reach.cell_centres()
    np.testing.assert_allclose(cx[::-1], -cx, atol=1e-12)  # mirroring maps cells onto cells
    grown = g.copy()
    for axis in (0, 1):
        for shift in (-1, 1):
            grown |= np.roll(g, shift, axis=axis)
    assert np.all(grown[::-1][g]) and np.all(grown[g[::-1]])


def test_reach_map_npz_round_trip(reach, tmp_path):
    path = tmp_path / "reach.npz"
    reach.to_npz(path)
    back = ReachMap.from_npz(path)
    np.testing.assert_array_equal(back.grid, reach.grid)
    np.testing.assert_array_equal(back.origin_m, reach.origin_m)
    assert (back.cell_m, back.tolerance_m) == (reach.cell_m, reach.tolerance_m)
    pts = np.random.default_rng(0).uniform([-0.3, -0.15], [0.3, 0.5], size=(500, 2))
    np.testing.assert_array_equal(back.reachable(pts[:, 0], pts[:, 1]), reach.reachable(pts[:, 0], pts[:, 1]))


def test_sampler_is_deterministic_and_filters(reach):
    ws = Workspace()
    a = sample_conditions(84, 7, ws, reach, UNITS, RADIUS)
    assert a == sample_conditions(84, 7, ws, reach, UNITS, RADIUS)
    assert a[:20] == sample_conditions(20, np.random.default_rng(7), ws, reach, UNITS, RADIUS)
    b = sample_conditions(84, 8, ws, reach, UNITS, RADIUS)
    assert len(a) == len(b) == 84 and not set(c.xi.tobytes() for c in a) & set(c.xi.tobytes() for c in b)
    xz = np.array([c.xi[:2] for c in a])
    assert np.all(ws.contains(xz[:, 0], xz[:, 1]))
    assert not np.any(overlaps_rest_pose(UNITS, xz[:, 0], xz[:, 1], RADIUS))
    assert np.all(reach.reachable(xz[:, 0], xz[:, 1]))
    assert all(c.task == 0 for c in a)
    # the draw covers both sides of the robot
    assert (xz[:, 0] < -0.05).any() and (xz[:, 0] > 0.05).any()


def test_sampler_throw_and_errors(reach):
    ws = Workspace()
    t = sample_conditions(10, 1, ws, reach, UNITS, RADIUS, task="throw", direction_deg=45.0, v_min_mps=0.32)
    assert all(c.task == 1 and c.v_min_mps == 0.32 and c.direction_deg == pytest.approx(45.0) for c in t)
    empty = ReachMap(np.zeros_like(reach.grid), reach.origin_m, reach.cell_m, reach.tolerance_m)
    with pytest.raises(ConditionError, match="found only 0 of 5"):
        sample_conditions(5, 0, ws, empty, UNITS, RADIUS, max_tries=2000)
    with pytest.raises(ConditionError, match="direction_deg"):
        sample_conditions(5, 0, ws, reach, UNITS, RADIUS, task="throw")
    with pytest.raises(ConditionError, match="'lift'"):
        sample_conditions(5, 0, ws, reach, UNITS, RADIUS, task="lift")
