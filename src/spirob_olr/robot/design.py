"""Logarithmic-spiral geometry of a two-cable SpiRob.

The backbone follows the SpiRobs design rule: the two outer edges of the robot
are the log spiral ``rho(theta) = a exp(b theta)`` and its copy one turn
further out, so the width at polar angle ``theta`` is

    w(theta) = a exp(b theta) (exp(2 pi b) - 1)        [metres]

and the centreline is ``rho_c(theta) = 0.5 a (exp(2 pi b) + 1) exp(b theta)``
with arc length ``sqrt(1 + b^2) / b * (rho_c(theta_hi) - rho_c(theta_lo))``.
The robot spans ``theta in [0, theta0]`` (tip at 0, base at ``theta0``).

Inverse design: given total length, base width and tip width, the spiral
growth rate ``b`` is the root of a monotone function, found by bisection.
The body is cut every ``delta_theta`` into rigid units; consecutive units
shrink by the constant ratio ``gamma = exp(b delta_theta)``. The unit count is
``round(theta0 / delta_theta)`` and the cut angle is then adjusted to
``theta0 / n`` so that base width, tip width and length are met exactly.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import DesignError

__all__ = ["SpiralDesign", "UnitGeometry", "DesignError", "solve_growth_rate"]


@dataclass(frozen=True)
class SpiralDesign:
    """Design parameters of a planar two-cable SpiRob (SI units throughout).

    Geometry
        length_m: centreline length from base to tip.
        base_width_m, tip_width_m: body width at the base and the tip.
        delta_theta_deg: nominal spiral angle spanned by one rigid unit.
        thickness_m: extrusion depth normal to the task plane (table normal).
        density_kg_m3: effective material density of the printed units.
    Cables
        hole_fraction_base, hole_fraction_tip: lateral cable-hole position as
            a fraction of the local half-width, interpolated along the body.
        clamped_units: units held in the base mount (no hinge, not simulated):
            the generated body starts at the first free unit's proximal face.
        stroke_mm: tendon pull-in at command u = 1.
    Tendon servos (one per cable: a spool on the cable, see :mod:`.mjcf`)
        tendon_max_force_n: the servo's stall force (N), its force clamp.
        servo_position_gain_n_per_m: the position servo's gain (N per m of
            spool error) below voltage saturation.
        servo_reflected_mass_kg: the rotor's inertia reflected to the cable (kg).
    Joints (one hinge between consecutive units, axis normal to the plane)
        stiffness_profile_s, stiffness_profile_nm_per_rad: joint stiffness
            (N m/rad) at hinge positions s (arc-length fraction of the free
            body from its base hinge, in [0, 1], increasing); hinge ``i`` gets
            the piecewise-linear interpolation at its own s (held constant
            beyond the end knots).
        damping_ratio: joint ``i`` gets the damping ``c_i = 2 zeta sqrt(k_i I_i)``
            (N m s/rad) of damping ratio zeta, with I_i the inertia about the
            hinge of everything distal to it in the straight pose
            (:func:`distal_inertia`).
        joint_limit_fraction: joint range is +-fraction * delta_theta.
        channel_closure_margin_deg: how far past the joint limit (deg) the
            cable's free span between two units would close; > 0 keeps a
            short span where the faces meet (a span that closes at the limit
            itself makes the cable path kink there, and rollouts chatter).
    Sensing
        n_body_samples: evenly spaced centreline samples used by A_gap.
    """

    length_m: float = 0.44
    base_width_m: float = 0.10
    tip_width_m: float = 0.03
    delta_theta_deg: float = 30.0
    thickness_m: float = 0.015
    density_kg_m3: float = 1210.0
    hole_fraction_base: float = 0.9
    hole_fraction_tip: float = 0.5
    clamped_units: int = 1
    stroke_mm: float = 320.0
    tendon_max_force_n: float = 110.0
    servo_position_gain_n_per_m: float = 1.1e5
    servo_reflected_mass_kg: float = 1.0
    stiffness_profile_s: tuple = (0.0, 0.672, 0.857, 0.956)
    stiffness_profile_nm_per_rad: tuple = (0.404, 0.232, 0.285, 0.285)
    damping_ratio: float = 0.13
    joint_limit_fraction: float = 1.0
    channel_closure_margin_deg: float = 6.0
    n_body_samples: int = 20

    def __post_init__(self) -> None:
        positive = [
            "length_m", "base_width_m", "tip_width_m", "thickness_m",
            "density_kg_m3", "stroke_mm", "tendon_max_force_n", "servo_position_gain_n_per_m",
            "servo_reflected_mass_kg", "damping_ratio", "joint_limit_fraction",
        ]
        for name in positive:
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise DesignError(f"{name} must be a positive finite number, got {value!r}")
        knots_s, knots_k = tuple(self.stiffness_profile_s), tuple(self.stiffness_profile_nm_per_rad)
        object.__setattr__(self, "stiffness_profile_s", knots_s)
        object.__setattr__(self, "stiffness_profile_nm_per_rad", knots_k)
        if len(knots_s) < 1 or len(knots_s) != len(knots_k):
            raise DesignError(f"stiffness_profile_s and stiffness_profile_nm_per_rad need the same number (>= 1) "
                              f"of knots, got {len(knots_s)} and {len(knots_k)}")
        if not (all(0.0 <= v <= 1.0 for v in knots_s) and all(a < b for a, b in zip(knots_s, knots_s[1:]))):
            raise DesignError(f"stiffness_profile_s must increase within [0, 1], got {list(knots_s)}")
        if not all(math.isfinite(v) and v > 0 for v in knots_k):
            raise DesignError(f"stiffness_profile_nm_per_rad must be positive, got {list(knots_k)}")
        if not 0.0 <= self.channel_closure_margin_deg < 45.0:
            raise DesignError(f"channel_closure_margin_deg must lie in [0, 45), got {self.channel_closure_margin_deg!r}")
        if int(self.clamped_units) != self.clamped_units or self.clamped_units < 0:
            raise DesignError(f"clamped_units must be a non-negative integer, got {self.clamped_units!r}")
        if self.tip_width_m >= self.base_width_m:
            raise DesignError(
                f"tip_width_m ({self.tip_width_m}) must be smaller than "
                f"base_width_m ({self.base_width_m}): a SpiRob tapers toward the tip"
            )
        if not 1.0 <= self.delta_theta_deg <= 90.0:
            raise DesignError(f"delta_theta_deg must lie in [1, 90] degrees, got {self.delta_theta_deg}")
        if self.length_m <= 0.5 * (self.base_width_m - self.tip_width_m):
            raise DesignError(
                f"length_m ({self.length_m}) is too short for the widths: a log spiral "
                f"needs length > (base_width_m - tip_width_m) / 2 = "
                f"{0.5 * (self.base_width_m - self.tip_width_m):.4f}"
            )
        for name in ["hole_fraction_base", "hole_fraction_tip"]:
            value = getattr(self, name)
            if not 0.0 < value < 1.0:
                raise DesignError(f"{name} must lie in (0, 1), got {value}")
        if self.joint_limit_fraction > 2.0:
            raise DesignError(f"joint_limit_fraction must be <= 2, got {self.joint_limit_fraction}")
        if int(self.n_body_samples) != self.n_body_samples or self.n_body_samples < 2:
            raise DesignError(f"n_body_samples must be an integer >= 2, got {self.n_body_samples}")

    def units(self) -> "UnitGeometry":
        """Discretize the spiral into rigid units (see module docstring)."""
        return UnitGeometry.from_design(self)


def _length_for_growth_rate(b: float, base: float, tip: float) -> float:
    """Centreline length (m) of the spiral with growth rate ``b`` and the given widths."""
    e = math.exp(2.0 * math.pi * b)
    return math.sqrt(1.0 + b * b) / b * 0.5 * (e + 1.0) / (e - 1.0) * (base - tip)


def solve_growth_rate(length_m: float, base_width_m: float, tip_width_m: float) -> float:
    """Spiral growth rate b (1/rad) that gives the requested length and widths.

    The length decreases monotonically in b, from infinity (b -> 0) to
    (base - tip) / 2 (b -> infinity), so bisection on a bracket is exact.
    """
    lo, hi = 1e-4, 50.0
    if not _length_for_growth_rate(hi, base_width_m, tip_width_m) < length_m < _length_for_growth_rate(
        lo, base_width_m, tip_width_m
    ):
        raise DesignError(f"no spiral growth rate gives length_m={length_m} for these widths")
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if _length_for_growth_rate(mid, base_width_m, tip_width_m) > length_m:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def distal_inertia(length: np.ndarray, width: np.ndarray, mass: np.ndarray) -> np.ndarray:
    """(n,) kg m^2: inertia of units i..n-1 about hinge i (unit i's proximal end), body straight.

    Each unit is a uniform plate of its centreline length and mean width
    (length, width, mass: (n,) m, m, kg), centred half a unit past its
    hinge; the hinge axis is the plate's normal. This is the diagonal of the
    joint-space inertia matrix in the straight pose.
    """
    hinge = np.concatenate([[0.0], np.cumsum(length)[:-1]])
    centre = hinge + 0.5 * length
    own = mass * (length ** 2 + width ** 2) / 12.0
    return np.array([np.sum(own[i:] + mass[i:] * (centre[i:] - hinge[i]) ** 2) for i in range(len(length))])


@dataclass(frozen=True)
class UnitGeometry:
    """Per-unit geometry of the free body, base (index 0) to tip (index n-1). Arrays have shape (n,)
    unless noted.

    b: spiral growth rate (1/rad); a: spiral scale (m); theta0: base angle (rad);
    delta_theta: effective cut angle (rad); gamma = exp(b delta_theta).
    length: unit length along the centreline (m).
    width_proximal, width_distal: widths at the unit's two cut lines (m).
    face_hole_offset: (n + 1,) lateral cable-hole offset from the centreline
        at each face (m): face i is unit i's proximal face (hinge i), face n the tip.
    channel_inset: (n,) how far inside each unit's faces the cable's guide
        points sit at hinge i (m): ``h_i tan((joint_limit + margin) / 2)``, so
        the free cable between two units shrinks as the hinge closes and
        would vanish ``channel_closure_margin_deg`` past the limit.
    mass: unit mass (kg); stiffness (N m/rad) and damping (N m s/rad) of the
    hinge at the unit's proximal end; hinge_inertia: inertia about that
    hinge of everything distal to it, body straight (kg m^2,
    :func:`distal_inertia`); hinge_s: the hinge's arc-length fraction of the
    body (0 at the base hinge).
    joint_limit: joint range half-width (rad).
    """

    b: float
    a: float
    theta0: float
    delta_theta: float
    gamma: float
    length: np.ndarray
    width_proximal: np.ndarray
    width_distal: np.ndarray
    face_hole_offset: np.ndarray
    channel_inset: np.ndarray
    mass: np.ndarray
    hinge_inertia: np.ndarray
    hinge_s: np.ndarray
    stiffness: np.ndarray
    damping: np.ndarray
    joint_limit: float

    @property
    def n(self) -> int:
        return int(self.length.shape[0])

    @property
    def total_length(self) -> float:
        return float(self.length.sum())

    @property
    def joint_z(self) -> np.ndarray:
        """Position of each unit's proximal hinge along the straight body (m), shape (n,)."""
        return np.concatenate([[0.0], np.cumsum(self.length)[:-1]])

    def full_curl_tendon_travel(self) -> float:
        """Tendon pull-in (m) that brings every joint to its limit on one side.

        Small-angle estimate: each channelled hinge shortens its free span by
        about its hole offset times the limit; useful to size ``stroke_mm``.
        """
        return float(np.sum(self.face_hole_offset[:-1] * self.joint_limit))

    @classmethod
    def from_design(cls, d: SpiralDesign) -> "UnitGeometry":
        b = solve_growth_rate(d.length_m, d.base_width_m, d.tip_width_m)
        e = math.exp(2.0 * math.pi * b)
        a = d.tip_width_m / (e - 1.0)
        theta0 = math.log(d.base_width_m / d.tip_width_m) / b
        n_all = max(1, round(theta0 / math.radians(d.delta_theta_deg)))
        if d.clamped_units >= n_all:
            raise DesignError(f"clamped_units ({d.clamped_units}) must be smaller than the unit count ({n_all})")
        delta = theta0 / n_all
        theta_hi = (theta0 - delta * np.arange(n_all))[d.clamped_units:]
        theta_lo = theta_hi - delta

        def width(theta: np.ndarray) -> np.ndarray:
            return a * np.exp(b * theta) * (e - 1.0)

        def rho_c(theta: np.ndarray) -> np.ndarray:
            return 0.5 * a * (e + 1.0) * np.exp(b * theta)

        length = math.sqrt(1.0 + b * b) / b * (rho_c(theta_hi) - rho_c(theta_lo))
        w_prox, w_dist = width(theta_hi), width(theta_lo)
        faces_s = np.concatenate([[0.0], np.cumsum(length)]) / length.sum()  # (n + 1,) faces, base to tip
        faces_w = np.concatenate([w_prox, w_dist[-1:]])
        # cable hole fraction of the local half-width, interpolated along the body by arc length
        frac = d.hole_fraction_base + (d.hole_fraction_tip - d.hole_fraction_base) * faces_s
        face_hole_offset = frac * 0.5 * faces_w
        limit = d.joint_limit_fraction * delta
        w_mid = 0.5 * (w_prox + w_dist)
        mass = d.density_kg_m3 * d.thickness_m * length * w_mid  # trapezoid prism
        hinge_s = faces_s[:-1]
        stiffness = np.interp(hinge_s, d.stiffness_profile_s, d.stiffness_profile_nm_per_rad)
        inertia = distal_inertia(length, w_mid, mass)
        return cls(
            b=b, a=a, theta0=theta0, delta_theta=delta, gamma=math.exp(b * delta),
            length=length, width_proximal=w_prox, width_distal=w_dist,
            face_hole_offset=face_hole_offset, channel_inset=face_hole_offset[:-1] * math.tan(0.5 * (limit + math.radians(d.channel_closure_margin_deg))),
            mass=mass, hinge_inertia=inertia, hinge_s=hinge_s, stiffness=stiffness,
            damping=2.0 * d.damping_ratio * np.sqrt(stiffness * inertia), joint_limit=limit,
        )
