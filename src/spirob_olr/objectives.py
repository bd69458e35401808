"""Outcome costs of the paper, Eqs. (phi)-(Jthrow): whole-body grasping and pick-and-throw.

Every function takes plain numpy arrays batched as in
:class:`spirob_olr.sim.engine.Trajectory` (positions (x, z) in m in the task
plane, velocities in m/s, index k of a time axis = state at ``times[k]``);
:func:`grasp_cost`, :func:`throw_cost` and :func:`release_velocity_of` are
thin wrappers that take a Trajectory.

A diverged rollout always gets ``failure_penalty`` and never counts as a
successful throw; so does a pick-and-throw rollout without a release.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Mapping

import numpy as np

__all__ = [
    "ObjectiveWeights",
    "a_wrap",
    "a_gap",
    "j_enc",
    "j_grasp",
    "find_release",
    "v_rel",
    "a_dir",
    "a_vel",
    "hold_window_steps",
    "hold_fraction",
    "j_throw",
    "release_direction_error_deg",
    "throw_success",
    "grasp_cost",
    "throw_cost",
    "release_velocity_of",
]


@dataclass(frozen=True)
class ObjectiveWeights:
    """Fixed cost weights (paper: "all objective weights remain fixed across experiments").

    w_wrap: 1/rad, weight of the tip sweep A_wrap in J_enc.
    w_gap: 1/m, weight of the body-object gap A_gap in J_enc.
    w_dir: dimensionless, weight of the direction term A_dir.
    w_vel: s/m, weight of the speed term A_vel.
    delta: m/s, regularizer of A_dir's denominator.
    failure_penalty: cost of a diverged rollout or of a throw without release.
        Keep it above the largest cost a release can score (J_enc(t_rel^-)
        <= w_gap x robot length, plus 2 w_dir, w_vel (1 + speed_margin) v_min
        and w_hold):
        below it, a release far off d_des ranks below not touching the
        object at all, and a rank-based search drifts onto the flat
        no-release plateau.
    wrap_either_way: score the sweep's magnitude |A_wrap| in J_enc (default),
        not its counter-clockwise value. The robot and the task are mirror
        symmetric, but the paper's signed sweep is not: an object on the
        right is wrapped clockwise (A_wrap < 0) and would be charged for it.
        False restores the paper's signed term.
    speed_hinge: score the speed term as max(0, v_min - |v_rel|) instead of
        the paper's v_min - |v_rel|. The paper's term keeps paying for speed
        without bound, so with any w_vel > 0 the optimum trades release
        direction for more speed (see :func:`a_vel`). False is the paper's term.
    speed_margin: dimensionless; the speed term's reference is
        (1 + speed_margin) v_min instead of v_min. The success test still asks
        for |v_rel| >= v_min. With the hinge, a search stops being charged at
        its reference, so with no margin it parks releases right at v_min,
        where the test's re-check at a finer timestep fails about half the
        time; a margin keeps them clear of the edge. For the paper's linear
        term it only shifts every cost by a constant. 0 is the paper's term.
    direction_angle: score the direction error by its angle theta (2 theta / pi)
        instead of the paper's 1 - cos theta (see :func:`a_dir`). Both are 0
        when aligned, 1 at 90 deg and 2 opposite, but 1 - cos theta is flat
        near zero (~theta^2 / 2: 5 deg costs 0.004, against 0.056), so the few
        degrees that decide the success test (< 5 deg) weigh almost nothing
        beside the enclosure term. False is the paper's term.
    w_hold: dimensionless, weight of the hold term 1 - :func:`hold_fraction`
        in J_throw (0, the default, is the paper's J_throw). It charges a
        release that was not preceded by a hold: a strike of the whipping tip
        launches the object after a few ms of contact, and its direction is
        not converged in the timestep (README, "Solving one condition").
    hold_window_s: s, the window before t_rel^- over which the hold is measured
        (also used by the throw success test's ``success.min_hold_fraction``).
    Weights must be >= 0 (0 switches a term off: the ablations), delta,
    failure_penalty and hold_window_s > 0. The values are our choice (the
    paper does not list them).
    """

    w_wrap: float = 1.0
    w_gap: float = 20.0
    w_dir: float = 50.0
    w_vel: float = 150.0
    delta: float = 1e-3
    failure_penalty: float = 200.0
    wrap_either_way: bool = True
    speed_hinge: bool = True
    speed_margin: float = 0.1
    direction_angle: bool = True
    w_hold: float = 0.0
    hold_window_s: float = 0.1

    def __post_init__(self):
        for f in fields(self):
            if f.name in _FLAGS:
                continue
            value = getattr(self, f.name)
            strict = f.name in ("delta", "failure_penalty", "hold_window_s")
            if not (np.isfinite(value) and (value > 0 if strict else value >= 0)):
                bound = "> 0" if strict else ">= 0"
                raise ValueError(f"ObjectiveWeights.{f.name} must be finite and {bound}, got {value!r}")

    @classmethod
    def from_dict(cls, spec: Mapping[str, float]) -> "ObjectiveWeights":
        """Override defaults from ``{field: value}``; unknown keys are rejected."""
        unknown = sorted(set(spec) - {f.name for f in fields(cls)})
        if unknown:
            raise ValueError(f"unknown ObjectiveWeights field(s): {', '.join(map(repr, unknown))}")
        return cls(**{k: v if k in _FLAGS else float(v) for k, v in spec.items()})


_FLAGS = ("wrap_either_way", "speed_hinge", "direction_angle")  # the boolean fields of ObjectiveWeights


def _at(x: np.ndarray, index) -> np.ndarray:
    """x (nbatch, nstep, ...) at time index ``index`` (int or (nbatch,) ints) -> (nbatch, ...)."""
    idx = np.broadcast_to(np.asarray(index, dtype=int), x.shape[:1])
    return x[np.arange(x.shape[0]), idx]


def a_wrap(tip, obj, upto=None) -> np.ndarray:
    """Signed tip angular sweep about the moving object centre, Eqs. (phi), (Awrap).

    phi_raw = atan2(tip_z - obj_z, tip_x - obj_x), unwrapped along time to phi~;
    A_wrap(t_e) = phi~(t_e) - phi~(0), positive counter-clockwise (x toward z).

    Args:
        tip: (nbatch, nstep, 2) tip position (x, z), m.
        obj: (nbatch, nstep, 2) object centre (x, z), m.
        upto: None, or the evaluation index t_e (int or (nbatch,) ints).
    Returns:
        rad, (nbatch, nstep) for every t_e, or (nbatch,) at ``upto``.
    """
    d = np.asarray(tip, dtype=float) - np.asarray(obj, dtype=float)
    phi = np.unwrap(np.arctan2(d[..., 1], d[..., 0]), axis=-1)
    sweep = phi - phi[:, :1]
    return sweep if upto is None else _at(sweep, upto)


def a_gap(body, obj) -> np.ndarray:
    """Mean body-sample distance to the object centre, Eq. (Agap).

    Args:
        body: (nbatch, nstep, N, 2) body samples (x, z), m.
        obj: (nbatch, nstep, 2) object centre, m.
    Returns:
        (nbatch, nstep) m.
    """
    d = np.asarray(body, dtype=float) - np.asarray(obj, dtype=float)[:, :, None, :]
    return np.linalg.norm(d, axis=-1).mean(axis=-1)


def j_enc(tip, body, obj, weights: ObjectiveWeights = ObjectiveWeights(), upto=None) -> np.ndarray:
    """Enclosure cost J_enc = -w_wrap A_wrap + w_gap A_gap, Eq. (Jenc).

    With ``weights.wrap_either_way`` the sweep enters as |A_wrap| (see
    :class:`ObjectiveWeights`). Shapes as in :func:`a_wrap` / :func:`a_gap`;
    returns (nbatch, nstep), or (nbatch,) at time index ``upto``.
    """
    sweep = a_wrap(tip, obj)
    if weights.wrap_either_way:
        sweep = np.abs(sweep)
    j = -weights.w_wrap * sweep + weights.w_gap * a_gap(body, obj)
    return j if upto is None else _at(j, upto)


def _failed(cost, failed, weights: ObjectiveWeights) -> np.ndarray:
    return np.where(failed, weights.failure_penalty, cost)


def j_grasp(tip, body, obj, diverged=None, weights: ObjectiveWeights = ObjectiveWeights()) -> np.ndarray:
    """Grasping cost J_grasp = J_enc(T), Eq. (Jgrasp), at the last time index.

    diverged: optional (nbatch,) bool; those rollouts get ``failure_penalty``.
    Returns (nbatch,).
    """
    with np.errstate(invalid="ignore"):  # diverged rollouts may hold NaN / inf
        cost = j_enc(tip, body, obj, weights, upto=-1)
    return _failed(cost, False if diverged is None else diverged, weights)


def find_release(contact) -> tuple[np.ndarray, np.ndarray]:
    """Release indices t_rel^- and t_rel^+ (paper, "Pick-and-throw cost").

    The release is the final contact-to-separation transition: t_rel^- is
    the last in-contact index and t_rel^+ = t_rel^- + 1 the first
    contact-free state after it. A rollout has no release (both indices -1)
    when it is never in contact, or when it is in contact at its final step
    (contact was regained, or never lost, so no separation follows the last
    contact).

    Args:
        contact: (nbatch, nstep) bool, any robot unit touches the object.
    Returns:
        (t_minus, t_plus), each (nbatch,) int.
    """
    contact = np.asarray(contact, dtype=bool)
    nstep = contact.shape[1]
    last = nstep - 1 - np.argmax(contact[:, ::-1], axis=1)
    released = contact.any(axis=1) & ~contact[:, -1]
    return np.where(released, last, -1), np.where(released, last + 1, -1)


def v_rel(object_vel, t_plus) -> np.ndarray:
    """Release velocity v_rel = dP_o/dt at t_rel^+, Eq. (vrel).

    Args:
        object_vel: (nbatch, nstep, 2) object velocity, m/s.
        t_plus: (nbatch,) int from :func:`find_release`, -1 for no release.
    Returns:
        (nbatch, 2) m/s, NaN where there is no release.
    """
    t_plus = np.asarray(t_plus)
    v = _at(np.asarray(object_vel, dtype=float), np.maximum(t_plus, 0))
    return np.where((t_plus >= 0)[:, None], v, np.nan)


def _unit(d_des) -> np.ndarray:
    d = np.asarray(d_des, dtype=float)
    n = np.linalg.norm(d, axis=-1, keepdims=True)
    if np.any(n == 0):
        raise ValueError("d_des must be a non-zero direction")
    return d / n


def a_dir(v_rel, d_des, delta: float = ObjectiveWeights.delta, angle: bool = False) -> np.ndarray:
    """Direction term A_dir = 1 - v_rel . d / (|v_rel| + delta), Eq. (Avel); ~0 aligned, ~2 opposite.

    With s = |v_rel| / (|v_rel| + delta) and theta the angle between v_rel
    and d (rad), the paper's term is (1 - s) + s (1 - cos theta): a slow
    release (s -> 0) counts as 90 deg off. With ``angle`` it is
    (1 - s) + s (2 / pi) theta: the same at 0, 90 and 180 deg and for slow
    releases, but linear in the error near zero, where the paper's term is
    quadratic (see :class:`ObjectiveWeights`).

    Args:
        v_rel: (nbatch, 2) m/s; d_des: (2,) or (nbatch, 2) desired direction
        (normalized here); delta: m/s, > 0.
    Returns:
        (nbatch,) dimensionless, in [0, 2]; NaN where v_rel is NaN.
    """
    v = np.asarray(v_rel, dtype=float)
    speed = np.linalg.norm(v, axis=-1)
    if angle:
        s = speed / (speed + delta)
        theta = np.radians(np.where(speed > 0, release_direction_error_deg(v, d_des), 90.0))
        return (1.0 - s) + s * (2.0 / np.pi) * theta
    return 1.0 - np.sum(v * _unit(d_des), axis=-1) / (speed + delta)


def a_vel(v_rel, v_min, hinge: bool = False, margin: float = 0.0) -> np.ndarray:
    """Speed term A_vel = v_ref - |v_rel|, Eq. (Avel) with v_ref = v_min; with ``hinge`` max(0, v_ref - |v_rel|).

    The paper's term is linear: every extra m/s above v_min lowers the cost
    by w_vel, so a faster release always wins over a better-aimed one. The
    hinge charges only a shortfall, which is what the success test asks for
    (|v_rel| >= v_min). ``margin`` raises the reference to
    v_ref = (1 + margin) v_min (see ObjectiveWeights.speed_margin).
    v_rel (nbatch, 2), v_min m/s -> (nbatch,) m/s.
    """
    shortfall = (1.0 + margin) * v_min - np.linalg.norm(np.asarray(v_rel, dtype=float), axis=-1)
    return np.maximum(shortfall, 0.0) if hinge else shortfall


def hold_window_steps(window_s: float, timestep_s: float) -> int:
    """Number of physics steps in a hold window of ``window_s`` seconds (at least 1)."""
    return max(1, int(round(window_s / timestep_s)))


def hold_fraction(contact, window_steps: int) -> np.ndarray:
    """Share of the ``window_steps`` states ending at t_rel^- in which the object touches the robot.

    A throw that picked the object up and carried it scores about 1; a strike
    (a whipping tip hits the object and launches it after a few ms of
    contact) scores about contact time / window. States before t = 0 count
    as contact-free, and a rollout without a release scores 0.

    Args:
        contact: (nbatch, nstep) bool, any robot unit touches the object.
        window_steps: window length in steps (:func:`hold_window_steps`).
    Returns:
        (nbatch,) in [0, 1].
    """
    contact = np.asarray(contact, dtype=bool)
    t_minus, _ = find_release(contact)
    counts = np.concatenate([np.zeros((contact.shape[0], 1)), np.cumsum(contact, axis=1)], axis=1)
    rows, first = np.arange(contact.shape[0]), np.maximum(t_minus - int(window_steps) + 1, 0)
    held = (counts[rows, t_minus + 1] - counts[rows, first]) / int(window_steps)
    return np.where(t_minus >= 0, held, 0.0)


def j_throw(tip, body, obj, object_vel, contact, d_des, v_min, diverged=None,
            weights: ObjectiveWeights = ObjectiveWeights(), held=None) -> np.ndarray:
    """Pick-and-throw cost, Eq. (Jthrow).

    J_throw = J_enc(t_rel^-) + w_dir A_dir + w_vel A_vel, plus
    w_hold (1 - :func:`hold_fraction`) when ``weights.w_hold`` > 0;
    ``failure_penalty`` without a release (:func:`find_release`) or when ``diverged``.

    Args:
        tip, obj, object_vel: (nbatch, nstep, 2); body: (nbatch, nstep, N, 2);
        contact: (nbatch, nstep) bool; d_des: (2,) or (nbatch, 2) desired
        release direction; v_min: m/s speed reference; diverged: optional (nbatch,) bool;
        held: (nbatch,) :func:`hold_fraction` over ``weights.hold_window_s``,
            needed only for the hold term (the caller knows the timestep).
    Returns:
        (nbatch,).
    """
    t_minus, t_plus = find_release(contact)
    with np.errstate(invalid="ignore"):  # NaN release velocity / diverged states are masked below
        v = v_rel(object_vel, t_plus)
        cost = (j_enc(tip, body, obj, weights, upto=np.maximum(t_minus, 0))
                + weights.w_dir * a_dir(v, d_des, weights.delta, weights.direction_angle)
                + weights.w_vel * a_vel(v, v_min, weights.speed_hinge, weights.speed_margin))
    if weights.w_hold:
        if held is None:
            raise ValueError("j_throw needs the hold fraction (held) when weights.w_hold > 0")
        cost = cost + weights.w_hold * (1.0 - np.asarray(held, dtype=float))
    failed = t_minus < 0 if diverged is None else (t_minus < 0) | np.asarray(diverged, dtype=bool)
    return _failed(cost, failed, weights)


def release_direction_error_deg(v_rel, d_des) -> np.ndarray:
    """Angle between v_rel (nbatch, 2) and d_des ((2,) or (nbatch, 2)) in degrees, (nbatch,), in [0, 180].

    NaN for a zero or NaN velocity (direction undefined).
    """
    v, d = np.asarray(v_rel, dtype=float), _unit(d_des)
    d = np.broadcast_to(d, v.shape)
    cross = v[..., 0] * d[..., 1] - v[..., 1] * d[..., 0]
    angle = np.degrees(np.arctan2(np.abs(cross), np.sum(v * d, axis=-1)))
    return np.where(np.linalg.norm(v, axis=-1) > 0, angle, np.nan)


def throw_success(v_rel, d_des, v_min, max_dir_err_deg: float = 5.0) -> np.ndarray:
    """(nbatch,) bool: direction error < ``max_dir_err_deg`` and |v_rel| >= v_min (m/s).

    A NaN v_rel (no release, or diverged via :func:`release_velocity_of`) is not a success.
    """
    err = release_direction_error_deg(v_rel, d_des)
    return (err < max_dir_err_deg) & (np.linalg.norm(np.asarray(v_rel, dtype=float), axis=-1) >= v_min)


def grasp_cost(traj, weights: ObjectiveWeights = ObjectiveWeights()) -> np.ndarray:
    """:func:`j_grasp` of a :class:`~spirob_olr.sim.engine.Trajectory`, (nbatch,)."""
    return j_grasp(traj.tip, traj.body, traj.object_pos, traj.diverged, weights)


def throw_cost(traj, d_des, v_min, weights: ObjectiveWeights = ObjectiveWeights(), held=None) -> np.ndarray:
    """:func:`j_throw` of a :class:`~spirob_olr.sim.engine.Trajectory`, (nbatch,); ``held`` as there."""
    return j_throw(traj.tip, traj.body, traj.object_pos, traj.object_vel, traj.contact,
                   d_des, v_min, traj.diverged, weights, held)


def release_velocity_of(traj) -> np.ndarray:
    """(nbatch, 2) release velocity of a Trajectory, m/s; NaN without release or when diverged."""
    v = v_rel(traj.object_vel, find_release(traj.contact)[1])
    return np.where(np.asarray(traj.diverged, dtype=bool)[:, None], np.nan, v)
