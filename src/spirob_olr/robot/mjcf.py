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
* Tendons are displacement-controlled: the drive reels cable to the target
  length ``L_rest + slack - u * stroke``; the actuator force is clamped to
  ``[-F_max, 0]`` so a cable pulls and never pushes, and goes slack whenever
  its path is shorter than the reeled-out length. ``slack`` is the cable
  slack at u = 0 in the straight pose (half the stroke by default), so
  ``u_L = 1, u_R = 0`` curls fully left while the right cable pays out, and
  equal commands above 1/2 co-contract (stiffen) a straight body.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Optional

import numpy as np

from .design import DesignError, SpiralDesign, UnitGeometry

__all__ = ["ObjectSpec", "ObstacleSpec", "SceneSpec", "SimOptions", "build_scene", "body_sample_layout"]

OBSTACLE_PARKED_X_M = 5.0  # where the obstacle waits, far outside every workspace, when unused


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
    slack at u = 0 as a fraction of the stroke; contact_timeconst_s and
    limit_timeconst_s: time constants of the soft contact and joint-limit
    constraints (MuJoCo solref, damping ratio 1); the rest are MuJoCo option
    names (see MuJoCo's XML reference).

    The 2 ms default here is the fast step the unit tests use. The project's
    config (``conf/sim/default.yaml``, what the pipeline, the CLI and the
    benchmarks run) sets 1 ms: at 2 ms a throw's release is not converged
    and the search learns to exploit its errors (README, "Solving one
    condition")."""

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


def _tendon_rest_length(units: UnitGeometry, side: float) -> float:
    """Straight-pose length (m) of the cable path base anchor -> mid-unit sites."""
    z = units.joint_z + 0.5 * units.length
    x = side * units.hole_offset
    pts = np.column_stack([np.concatenate([[side * units.hole_offset[0]], x]), np.concatenate([[-0.01], z])])
    return float(np.sum(np.linalg.norm(np.diff(pts, axis=0), axis=1)))


def build_scene(spec: SceneSpec) -> str:
    """Return the MJCF XML of the robot, the object and the optional obstacle."""
    d, obj, sim = spec.design, spec.object, spec.sim
    units = d.units()
    n = units.n
    stroke = d.stroke_mm / 1000.0
    slack = sim.slack_fraction * stroke
    samples = body_sample_layout(units, d.n_body_samples)
    friction_loss = obj.table_friction * obj.mass_kg * 9.81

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
        f'      <geom name="mount" type="box" size="{_vec(d.base_width_m / 2, d.thickness_m / 2, 0.01)}" '
        'pos="0 0 -0.012" contype="0" conaffinity="0" rgba="0.3 0.3 0.3 1"/>',
        f'      <site name="anchor_left" pos="{_vec(-units.hole_offset[0], 0, -0.01)}"/>',
        f'      <site name="anchor_right" pos="{_vec(units.hole_offset[0], 0, -0.01)}"/>',
    ]
    indent = "      "
    for i in range(n):
        z_pos = 0.0 if i == 0 else units.length[i - 1]
        lim = units.joint_limit
        lines += [
            f'{indent}<body name="unit{i}" pos="0 0 {_f(z_pos)}">',
            f'{indent}  <joint name="joint{i}" type="hinge" axis="0 -1 0" range="{_vec(-lim, lim)}" '
            f'stiffness="{_f(units.stiffness[i])}" damping="{_f(units.damping[i])}" '
            f'armature="{_f(units.armature[i])}"/>',
            f'{indent}  <geom name="unit{i}" type="mesh" mesh="unit{i}" mass="{_f(units.mass[i])}"/>',
            f'{indent}  <site name="left{i}" pos="{_vec(-units.hole_offset[i], 0, units.length[i] / 2)}"/>',
            f'{indent}  <site name="right{i}" pos="{_vec(units.hole_offset[i], 0, units.length[i] / 2)}"/>',
        ]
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
    for side in ("left", "right"):
        lines.append(f'    <spatial name="{side}" width="0.001">')
        lines.append(f'      <site site="anchor_{side}"/>')
        lines += [f'      <site site="{side}{i}"/>' for i in range(n)]
        lines.append("    </spatial>")
    lines += ["  </tendon>", "  <actuator>"]
    kp, kv, fmax = d.tendon_kp_n_per_m, d.tendon_kv_ns_per_m, d.tendon_max_force_n
    for side, sign in (("left", -1.0), ("right", 1.0)):
        rest = _tendon_rest_length(units, sign)
        # force = kp * (rest + slack - u * stroke - length) - kv * rate, clamped to [-fmax, 0]
        lines.append(
            f'    <general name="{side}" tendon="{side}" ctrlrange="0 1" ctrllimited="true" '
            f'forcerange="{_vec(-fmax, 0)}" forcelimited="true" gaintype="fixed" '
            f'gainprm="{_f(-kp * stroke)}" biastype="affine" biasprm="{_vec(kp * (rest + slack), -kp, -kv)}"/>'
        )
    lines += ["  </actuator>", "  <sensor>"]
    lines.append('    <framepos name="tip" objtype="site" objname="tip"/>')
    lines += [f'    <framepos name="sample{j}" objtype="site" objname="sample{j}"/>' for j in range(len(samples))]
    lines.append('    <framepos name="object_pos" objtype="site" objname="object"/>')
    lines.append('    <framelinvel name="object_vel" objtype="site" objname="object"/>')
    lines += [f'    <actuatorfrc name="force_{side}" actuator="{side}"/>' for side in ("left", "right")]
    lines += [
        f'    <contact name="touch{i}" geom1="unit{i}" geom2="object" data="found" num="1"/>' for i in range(n)
    ]
    lines += ["  </sensor>", "</mujoco>"]
    return "\n".join(lines) + "\n"


def tendon_rest_lengths(units: UnitGeometry) -> tuple[float, float]:
    """Straight-pose cable path lengths (left, right) in metres."""
    return _tendon_rest_length(units, -1.0), _tendon_rest_length(units, 1.0)

