"""Spiral geometry and MJCF generation."""

import math

import mujoco
import numpy as np
import pytest

from spirob_olr.config import from_mapping, scene_from_cfg
from spirob_olr.robot import DesignError, SceneSpec, SpiralDesign, build_scene, solve_growth_rate
from spirob_olr.robot.mjcf import cable_rest_length

DESIGN_TOOL = SpiralDesign(length_m=0.46, base_width_m=0.084, tip_width_m=0.010, clamped_units=0)
DESIGNS = [
    DESIGN_TOOL,
    SpiralDesign(length_m=0.23, base_width_m=0.030, tip_width_m=0.007, clamped_units=0),
    SpiralDesign(length_m=0.30, base_width_m=0.050, tip_width_m=0.008, delta_theta_deg=20.0, clamped_units=0),
    SpiralDesign(length_m=0.60, base_width_m=0.100, tip_width_m=0.012, delta_theta_deg=45.0, clamped_units=0),
]


def test_the_default_design_is_the_measured_spirob_with_its_first_segment_clamped():
    """0.44 m, 100 -> 30 mm, 30 deg: 14 segments, the first in the mount, 13 hinges."""
    design = SpiralDesign()
    full, free = SpiralDesign(clamped_units=0).units(), design.units()
    assert full.n == 14 and free.n == 13
    np.testing.assert_allclose(free.length, full.length[1:], rtol=1e-12)
    assert free.width_proximal[0] == pytest.approx(full.width_distal[0], rel=1e-12)
    assert free.total_length == pytest.approx(design.length_m - full.length[0], rel=1e-9)


def test_default_design_matches_the_public_design_tool():
    """The design tool's defaults (b ~ 0.17, 30 deg) give about 24 units and gamma ~ 1.09."""
    units = DESIGN_TOOL.units()
    assert units.n == 24
    assert 1.08 < units.gamma < 1.11
    assert 0.15 < units.b < 0.19
    # the spiral edge relations of the design rule
    e = math.exp(2 * math.pi * units.b)
    assert units.a * (e - 1) == pytest.approx(0.010, rel=1e-9)
    assert units.a * math.exp(units.b * units.theta0) * (e - 1) == pytest.approx(0.084, rel=1e-9)


@pytest.mark.parametrize("design", DESIGNS, ids=lambda d: f"L{d.length_m}-dt{d.delta_theta_deg}")
def test_units_follow_gamma_and_meet_the_design(design):
    units = design.units()
    ratio_len = units.length[:-1] / units.length[1:]
    ratio_w = units.width_proximal[:-1] / units.width_proximal[1:]
    np.testing.assert_allclose(ratio_len, units.gamma, rtol=1e-9)
    np.testing.assert_allclose(ratio_w, units.gamma, rtol=1e-9)
    np.testing.assert_allclose(units.width_distal, units.width_proximal / units.gamma, rtol=1e-9)
    assert units.total_length == pytest.approx(design.length_m, rel=1e-6)
    assert units.width_proximal[0] == pytest.approx(design.base_width_m, rel=1e-9)
    assert units.width_distal[-1] == pytest.approx(design.tip_width_m, rel=1e-9)
    # the effective cut angle stays within half a unit of the nominal one
    nominal = math.radians(design.delta_theta_deg)
    assert abs(units.delta_theta - nominal) <= nominal / (2 * units.n) + 1e-12 or units.n == 1
    # mass decreases toward the tip, stiffness follows the measured profile, cable holes stay inside the body
    assert np.all(np.diff(units.mass) < 0)
    np.testing.assert_allclose(units.stiffness, np.interp(units.hinge_s, design.stiffness_profile_s,
                                                          design.stiffness_profile_nm_per_rad))
    faces_w = np.concatenate([units.width_proximal, units.width_distal[-1:]])
    assert np.all(units.face_hole_offset < 0.5 * faces_w)


@pytest.mark.parametrize("design", DESIGNS, ids=lambda d: f"L{d.length_m}-dt{d.delta_theta_deg}")
def test_mjcf_compiles_with_the_designed_chain(design):
    model = mujoco.MjModel.from_xml_string(build_scene(SceneSpec(design=design)))
    units = design.units()
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    n_hinges = sum(1 for j in range(model.njnt) if model.joint(j).name.startswith("joint"))
    assert n_hinges == units.n
    # straight rest pose: the tip sits at (0, L) and the hinge axes are normal to the plane
    np.testing.assert_allclose(data.site("tip").xpos, [0, 0, design.length_m], atol=1e-9)
    np.testing.assert_allclose(model.jnt_axis[:units.n], np.tile([0, -1, 0], (units.n, 1)))
    np.testing.assert_allclose(model.jnt_range[:units.n, 1], units.joint_limit)
    # unit masses as designed; the cable model's rest length equals MuJoCo's
    np.testing.assert_allclose(model.body_mass[[model.body(f"unit{i}").id for i in range(units.n)]],
                               units.mass, rtol=1e-6)
    np.testing.assert_allclose(data.ten_length, [cable_rest_length(units, -1.0), cable_rest_length(units, 1.0)],
                               rtol=1e-9)
    # the cables are slack at u = 0: no tension in the rest pose
    assert np.all(data.actuator_force == 0)


def test_body_samples_are_evenly_spaced_and_end_at_the_tip():
    design = SpiralDesign(n_body_samples=10)
    model = mujoco.MjModel.from_xml_string(build_scene(SceneSpec(design=design)))
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    z = np.array([data.site(f"sample{j}").xpos[2] for j in range(10)])
    np.testing.assert_allclose(z, design.units().total_length * np.arange(1, 11) / 10, atol=1e-9)


def test_growth_rate_bisection_inverts_the_length_formula():
    b = solve_growth_rate(0.46, 0.084, 0.010)
    e = math.exp(2 * math.pi * b)
    length = math.sqrt(1 + b * b) / b * 0.5 * (e + 1) / (e - 1) * (0.084 - 0.010)
    assert length == pytest.approx(0.46, rel=1e-9)


@pytest.mark.parametrize(
    "changes, fragment",
    [
        ({"tip_width_m": 0.12}, "tip_width_m (0.12)"),
        ({"length_m": 0.0}, "length_m must be a positive"),
        ({"length_m": -0.2}, "-0.2"),
        ({"delta_theta_deg": 120.0}, "delta_theta_deg must lie in [1, 90] degrees, got 120.0"),
        ({"delta_theta_deg": 0.0}, "got 0.0"),
        ({"length_m": 0.03}, "length_m (0.03) is too short"),
        ({"hole_fraction_tip": 1.2}, "hole_fraction_tip must lie in (0, 1), got 1.2"),
        ({"n_body_samples": 1}, "n_body_samples must be an integer >= 2, got 1"),
    ],
)
def test_bad_design_values_raise_a_clear_error(changes, fragment):
    with pytest.raises(DesignError) as err:
        SpiralDesign(**changes)
    assert fragment in str(err.value)


def test_unknown_config_keys_are_rejected_with_their_name():
    with pytest.raises(DesignError, match=r"robot\.lenght_m"):
        from_mapping(SpiralDesign, {"lenght_m": 0.4}, "robot")
    with pytest.raises(DesignError, match=r"object\.colour"):
        scene_from_cfg({"robot": {}, "object": {"colour": "red"}, "sim": {},
                        "actuation": {"motor": {"rate_limit_mm_s": 80.0}}})


def test_joint_damping_has_the_configured_damping_ratio_against_mujocos_inertia():
    """c_i = 2 zeta sqrt(k_i I_i), with I_i the joint-space inertia MuJoCo computes for the straight body."""
    from spirob_olr.sim import RolloutEngine

    for zeta in (0.3, 1.0):
        engine = RolloutEngine(SceneSpec(design=SpiralDesign(damping_ratio=zeta)))
        m, d = engine.model, mujoco.MjData(engine.model)
        mujoco.mj_forward(m, d)
        inertia = np.zeros((m.nv, m.nv))
        mujoco.mj_fullM(m, d, inertia)
        for i in range(engine.n_units):
            j = m.joint(f"joint{i}")
            dof = m.jnt_dofadr[j.id]
            ratio = m.dof_damping[dof] / (2 * np.sqrt(m.jnt_stiffness[j.id] * inertia[dof, dof]))
            # the design's plate inertia against the meshes' (the tip: 0.5 % apart)
            assert ratio == pytest.approx(zeta, rel=1e-2), i
