"""MJCF scene generation: a spiral design plus a scene -> MuJoCo XML string.

Frames and conventions (the paper's x-z task plane, robot base at the origin):

* world x is the paper's x (to the robot's right), world z is the paper's z
  (the robot points along +z at rest); world y is the table normal, so every
  hinge axis is along y. Gravity is along -y: it presses the object onto the
  table and does no work in the plane; table friction on the object is
  modelled as joint friction loss ``mu m g`` on its two planar slides.
* The left tendon runs on the -x side, the right on the +x side; hinge axes
  are ``(0, -1, 0)`` so a positive joint angle bends toward the left (a
  counter-clockwise turn in the x-z plane drawn with x right and z up).
* Each cable runs through a channel along every unit: guide points at both
  faces of each unit, at the hole offset, inset by ``h tan(limit / 2)`` so
  only the gap between two units is free and it shrinks as they close
  (``UnitGeometry.channel_inset``).
* Each cable ends on its servo's spool, a slide joint below the mount (after
  the robot's bodies, so the robot joints keep their qpos indices). The
  cable is an inextensible tendon of fixed length (a one-sided limit: it
  pulls, it goes slack, it never pushes). The servo is a position servo on
  the spool: drive ``clamp(kp (u * stroke - q), -F_stall, F_stall)``
  (voltage saturation) plus back-EMF ``-c qdot`` with
  ``c = F_stall / v_no_load``, the sum clamped to ``F_stall`` (the current
  limit). The spool, and with it a taut cable, can never reel in faster
  than the no-load speed, the motor's force never exceeds its limit, and a
  stalled servo holds instead of storing displacement. The cable length gives
  ``slack`` at u = 0 in the straight pose (``sim.slack_fraction`` of the
  stroke): ``u_L = 1, u_R = 0`` curls fully left while the right cable pays
  out, and equal commands above 1/2 co-contract a straight body.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Optional

import numpy as np

from .design import DesignError, SpiralDesign, UnitGeometry

__all__ = ["ObjectSpec", "ObstacleSpec", "SceneSpec", "SimOptions", "build_scene", "body_sample_layout",
           "SPOOL_GAP_M", "cable_rest_length"]

OBSTACLE_PARKED_X_M = 5.0  # where the obstacle waits, far outside every workspace, when unused
SPOOL_GAP_M = 0.01  # cable between the spool (at q = 0) and the mount's guide point


@dataclass(frozen=True)
class ObjectSpec:
    """The manipulated cylinder, axis normal to the table.

    radius_m, height_m, mass_kg; table_friction: Coulomb coefficient against
    the table; contact_friction: against the robot; linear_damping_ns_per_m:
    small viscous drag on the planar slides (air, table compliance).
    """

    radius_m: float = 0.015
    height_m: float = 0.03
    mass_kg: float = 0.02
    table_friction: float = 0.3
    contact_friction: float = 0.7
    linear_damping_ns_per_m: float = 0.01

    def __post_init__(self) -> None:
        for name in ["radius_m", "height_m", "mass_kg"]:
            if not getattr(self, name) > 0:
                raise DesignError(f"object.{name} must be positive, got {getattr(self, name)}")
        for name in ["table_friction", "contact_friction", "linear_damping_ns_per_m"]:
            if not getattr(self, name) >= 0:
                raise DesignError(f"object.{name} must be non-negative, got {getattr(self, name)}")


@dataclass(frozen=True)
class ObstacleSpec:
    """A stationary cylinder in the task plane (x_m, z_m: centre; radius_m)."""

    x_m: float
    z_m: float
    radius_m: float = 0.015

    def __post_init__(self) -> None:
        if not self.radius_m > 0:
            raise DesignError(f"obstacle.radius_m must be positive, got {self.radius_m}")


@dataclass(frozen=True)
class SimOptions:
    """Physics options. timestep_s: integration step; slack_fraction: cable
    slack at u = 0 as a fraction of the stroke; contact_timeconst_s: time
    constant of the soft contact (MuJoCo solref, damping ratio 1);
    limit_timeconst_s: time constant of the joint limits (the units' faces
    meeting) and of the cables' inextensibility (the same form); the rest are MuJoCo option names (see
    MuJoCo's XML reference). The project's values are ``conf/sim/default.yaml``."""

    timestep_s: float = 0.002
    integrator: str = "implicitfast"
    solver: str = "Newton"
    cone: str = "elliptic"
    impratio: float = 10.0
    iterations: int = 50
    slack_fraction: float = 0.5
    contact_timeconst_s: float = 0.01
    limit_timeconst_s: float = 0.004

    def __post_init__(self) -> None:
        if not 0 < self.timestep_s <= 0.01:
            raise DesignError(f"sim.timestep_s must lie in (0, 0.01] s, got {self.timestep_s}")
        if not 0 <= self.slack_fraction <= 1:
            raise DesignError(f"sim.slack_fraction must lie in [0, 1], got {self.slack_fraction}")
        for name in ("contact_timeconst_s", "limit_timeconst_s"):
            if not getattr(self, name) > 0:
                raise DesignError(f"sim.{name} must be positive, got {getattr(self, name)}")


@dataclass(frozen=True)
class SceneSpec:
    """Everything that goes into one MJCF model."""

    design: SpiralDesign = field(default_factory=SpiralDesign)
    object: ObjectSpec = field(default_factory=ObjectSpec)
    sim: SimOptions = field(default_factory=SimOptions)
    obstacle: Optional[ObstacleSpec] = None
    no_load_speed_mm_s: Optional[float] = 80.0
    """The servos' no-load cable speed (``actuation.motor.rate_limit_mm_s``); None: no back-EMF (an ideal drive)."""

    def __post_init__(self) -> None:
        if self.no_load_speed_mm_s is not None and not self.no_load_speed_mm_s > 0:
            raise DesignError(f"actuation.motor.rate_limit_mm_s must be > 0 or null, got {self.no_load_speed_mm_s!r}")


def body_sample_layout(units: UnitGeometry, n_samples: int) -> list[tuple[int, float]]:
    """Where the N evenly spaced centreline samples sit.

    Sample j (j = 1..N) is at arc length ``j * L / N`` from the base, so the
    last one is the tip. Returns ``(unit index, local z in metres)`` pairs.
    """
    joint_z = units.joint_z
    out = []
    for j in range(1, n_samples + 1):
        s = j * units.total_length / n_samples
        i = int(np.clip(np.searchsorted(joint_z, s, side="right") - 1, 0, units.n - 1))
        out.append((i, float(min(s - joint_z[i], units.length[i]))))
    return out


def _f(x: float) -> str:
    return f"{x:.9g}"


def _vec(*xs: float) -> str:
    return " ".join(_f(x) for x in xs)


def _unit_mesh(i: int, units: UnitGeometry, thickness: float) -> str:
    """Trapezoid prism: proximal width at z=0, distal width at z=length."""
    hp, hd, ln, ht = units.width_proximal[i] / 2, units.width_distal[i] / 2, units.length[i], thickness / 2
    verts = []
    for z, h in ((0.0, hp), (ln, hd)):
        for x in (-h, h):
            for y in (-ht, ht):
                verts += [x, y, z]
    return f'    <mesh name="unit{i}" vertex="{_vec(*verts)}"/>'


def _channel_points(units: UnitGeometry, side: float) -> list[tuple[str, int, tuple[float, float]]]:
    """The cable's guide points: (body, unit index or -1 for the mount, (x, z) in that body's frame)."""
    h, e = units.face_hole_offset, units.channel_inset
    pts = [("base", -1, (side * h[0], -e[0]))]
    for i in range(units.n):
        distal_inset = e[i + 1] if i + 1 < units.n else 0.0
        pts.append((f"unit{i}", i, (side * h[i], e[i])))
        pts.append((f"unit{i}", i, (side * h[i + 1], units.length[i] - distal_inset)))
    return pts


def cable_rest_length(units: UnitGeometry, side: float) -> float:
    """Straight-pose path length (m) from the spool at q = 0 through every guide point (side -1 left, +1 right)."""
    pts = _channel_points(units, side)
    xz = np.array([(x, z + (units.joint_z[i] if i >= 0 else 0.0)) for _, i, (x, z) in pts])
    return SPOOL_GAP_M + float(np.sum(np.linalg.norm(np.diff(xz, axis=0), axis=1)))


def build_scene(spec: SceneSpec) -> str:
    """Return the MJCF XML of the robot, its two servos, the object and the optional obstacle."""
    d, obj, sim = spec.design, spec.object, spec.sim
    units = d.units()
    n = units.n
    stroke = d.stroke_mm / 1000.0
    slack = sim.slack_fraction * stroke
    samples = body_sample_layout(units, d.n_body_samples)
    friction_loss = obj.table_friction * obj.mass_kg * 9.81
    fmax = d.tendon_max_force_n
    back_emf = 0.0 if spec.no_load_speed_mm_s is None else fmax / (spec.no_load_speed_mm_s / 1000.0)
    points = {side: _channel_points(units, sign) for side, sign in (("left", -1.0), ("right", 1.0))}

    def sites(unit: int, indent: str) -> list[str]:
        out = []
        for side, pts in points.items():
            k = 0
            for _, i, (x, z) in pts:
                if i == unit:
                    out.append(f'{indent}<site name="{side}{unit}_{k}" pos="{_vec(x, 0, z)}"/>')
                    k += 1
        return out

    base_width = units.width_proximal[0]
    lines = [
        '<mujoco model="spirob">',
        '  <compiler angle="radian" autolimits="true"/>',
        f'  <option timestep="{_f(sim.timestep_s)}" integrator="{sim.integrator}" solver="{sim.solver}" '
        f'cone="{sim.cone}" impratio="{_f(sim.impratio)}" iterations="{sim.iterations}" gravity="0 -9.81 0"/>',
        '  <visual><global offwidth="960" offheight="720"/></visual>',
        "  <default>",
        f'    <joint limited="true" solreflimit="{_f(sim.limit_timeconst_s)} 1" solimplimit="0.99 0.999 0.001"/>',
        f'    <geom contype="1" conaffinity="2" condim="3" friction="{_f(obj.contact_friction)} 0.005 0.0001" '
        f'solref="{_f(sim.contact_timeconst_s)} 1" rgba="0.85 0.55 0.25 1"/>',
        '    <site size="0.002" rgba="0.2 0.2 0.9 1"/>',
        "  </default>",
        "  <asset>",
        '    <texture name="grid" type="2d" builtin="checker" rgb1="0.82 0.85 0.82" rgb2="0.72 0.76 0.72" '
        'width="300" height="300" mark="edge" markrgb="0.3 0.3 0.3"/>',
        '    <material name="grid" texture="grid" texrepeat="20 20" texuniform="false"/>',
    ]
    lines += [_unit_mesh(i, units, d.thickness_m) for i in range(n)]
    lines += [
        "  </asset>",
        "  <worldbody>",
        '    <light pos="0 1.5 0.2" dir="0 -1 0" directional="true"/>',
        '    <camera name="overhead" pos="0 1.3 0.17" xyaxes="1 0 0 0 0 -1" fovy="35"/>',
        f'    <geom name="table" type="plane" size="0.5 0.5 0.01" pos="0 {_f(-d.thickness_m / 2)} 0.17" '
        'zaxis="0 1 0" material="grid" contype="0" conaffinity="0"/>',
        '    <body name="base" pos="0 0 0">',
        f'      <geom name="mount" type="box" size="{_vec(base_width / 2, d.thickness_m / 2, 0.01)}" '
        'pos="0 0 -0.012" contype="0" conaffinity="0" rgba="0.3 0.3 0.3 1"/>',
    ]
    lines += sites(-1, "      ")
    indent = "      "
    for i in range(n):
        z_pos = 0.0 if i == 0 else units.length[i - 1]
        lim = units.joint_limit
        lines += [
            f'{indent}<body name="unit{i}" pos="0 0 {_f(z_pos)}">',
            f'{indent}  <joint name="joint{i}" type="hinge" axis="0 -1 0" range="{_vec(-lim, lim)}" '
            f'stiffness="{_f(units.stiffness[i])}" damping="{_f(units.damping[i])}"/>',
            f'{indent}  <geom name="unit{i}" type="mesh" mesh="unit{i}" mass="{_f(units.mass[i])}"/>',
        ]
        lines += sites(i, indent + "  ")
        for j, (unit, local_z) in enumerate(samples):
            if unit == i:
                lines.append(f'{indent}  <site name="sample{j}" pos="0 0 {_f(local_z)}" rgba="0 0 0 0"/>')
        if i == n - 1:
            lines.append(f'{indent}  <site name="tip" pos="0 0 {_f(units.length[i])}"/>')
        indent += "  "
    for i in reversed(range(n)):
        indent = indent[:-2]
        lines.append(f"{indent}</body>")
    lines.append("    </body>")
    for side, pts in points.items():
        x, z = pts[0][2]
        # the spool: q metres of cable reeled in moves its site q further from the mount
        lines += [
            f'    <body name="spool_{side}" pos="{_vec(x, 0, z - SPOOL_GAP_M)}">',
            f'      <joint name="spool_{side}" type="slide" axis="0 0 -1" limited="false" '
            f'actuatorfrcrange="{_vec(-fmax, fmax)}"/>',
            f'      <inertial pos="0 0 0" mass="{_f(d.servo_reflected_mass_kg)}" diaginertia="1e-6 1e-6 1e-6"/>',
            f'      <site name="spool_{side}" pos="0 0 0"/>',
            "    </body>",
        ]
    lines += [
        '    <body name="object" pos="0 0 0">',
        f'      <joint name="object_x" type="slide" axis="1 0 0" limited="false" '
        f'frictionloss="{_f(friction_loss)}" damping="{_f(obj.linear_damping_ns_per_m)}"/>',
        f'      <joint name="object_z" type="slide" axis="0 0 1" limited="false" '
        f'frictionloss="{_f(friction_loss)}" damping="{_f(obj.linear_damping_ns_per_m)}"/>',
        f'      <joint name="object_yaw" type="hinge" axis="0 1 0" limited="false" '
        f'frictionloss="{_f(friction_loss * obj.radius_m * 0.5)}"/>',
        f'      <geom name="object" type="cylinder" size="{_vec(obj.radius_m, obj.height_m / 2)}" '
        f'zaxis="0 1 0" mass="{_f(obj.mass_kg)}" contype="2" conaffinity="3" rgba="0.2 0.6 0.9 1"/>',
        '      <site name="object" pos="0 0 0"/>',
        "    </body>",
    ]
    obstacle = spec.obstacle or ObstacleSpec(x_m=OBSTACLE_PARKED_X_M, z_m=0.0)
    lines += [
        f'    <body name="obstacle" pos="{_vec(obstacle.x_m, 0, obstacle.z_m)}">',
        f'      <geom name="obstacle" type="cylinder" size="{_vec(obstacle.radius_m, obj.height_m / 2)}" '
        'zaxis="0 1 0" contype="2" conaffinity="1" rgba="0.5 0.5 0.5 1"/>',
        "    </body>",
        "  </worldbody>",
        "  <tendon>",
    ]
    for side, sign in (("left", -1.0), ("right", 1.0)):
        cable = cable_rest_length(units, sign) + slack
        lines.append(f'    <spatial name="{side}" width="0.001" limited="true" range="{_vec(0.0, cable)}" '
                     f'solreflimit="{_f(sim.limit_timeconst_s)} 1" solimplimit="0.99 0.999 0.001">')
        lines.append(f'      <site site="spool_{side}"/>')
        counts: dict[int, int] = {}
        for _, i, _xz in points[side]:
            k = counts[i] = counts.get(i, -1) + 1
            lines.append(f'      <site site="{side}{i}_{k}"/>')
        lines.append("    </spatial>")
    lines += ["  </tendon>", "  <actuator>"]
    kp = d.servo_position_gain_n_per_m
    for side in ("left", "right"):
        # drive voltage: kp (u * stroke - q), saturated at the stall force
        lines.append(
            f'    <general name="{side}" joint="spool_{side}" ctrlrange="0 1" ctrllimited="true" '
            f'forcerange="{_vec(-fmax, fmax)}" forcelimited="true" gaintype="fixed" '
            f'gainprm="{_f(kp * stroke)}" biastype="affine" biasprm="{_vec(0.0, -kp, 0.0)}"/>'
        )
    for side in ("left", "right"):
        # back-EMF -c qdot, outside the voltage clamp; the joint's actuatorfrcrange is the current limit on the sum
        lines.append(
            f'    <general name="{side}_back_emf" joint="spool_{side}" ctrllimited="false" gaintype="fixed" '
            f'gainprm="0" biastype="affine" biasprm="{_vec(0.0, 0.0, -back_emf)}"/>'
        )
    lines += ["  </actuator>", "  <sensor>"]
    lines.append('    <framepos name="tip" objtype="site" objname="tip"/>')
    lines += [f'    <framepos name="sample{j}" objtype="site" objname="sample{j}"/>' for j in range(len(samples))]
    lines.append('    <framepos name="object_pos" objtype="site" objname="object"/>')
    lines.append('    <framelinvel name="object_vel" objtype="site" objname="object"/>')
    lines += [f'    <tendonlimitfrc name="tension_{side}" tendon="{side}"/>' for side in ("left", "right")]
    lines += [f'    <tendonpos name="path_{side}" tendon="{side}"/>' for side in ("left", "right")]
    lines += [f'    <jointpos name="spool_{side}" joint="spool_{side}"/>' for side in ("left", "right")]
    lines += [f'    <jointactuatorfrc name="motor_{side}" joint="spool_{side}"/>' for side in ("left", "right")]
    lines += [
        f'    <contact name="touch{i}" geom1="unit{i}" geom2="object" data="found" num="1"/>' for i in range(n)
    ]
    lines += ["  </sensor>", "</mujoco>"]
    return "\n".join(lines) + "\n"
