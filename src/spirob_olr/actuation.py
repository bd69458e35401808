"""Tendon-command parameterization u(t; p) of the paper, Eqs. (pvector)-(tendon_commands).

A parameter vector p in R^24 maps to two normalized tendon commands
(u_L, u_R) in [0, 1] over a horizon T. Every function is pure numpy and
vectorized over a batch of parameter vectors.

Two pieces are our own choices, since the paper does not specify them:

* the search box :data:`DEFAULT_BOUNDS` and the start point :func:`neutral_p`;
* the five phase functions of the modulation g(t) (see :func:`phase_functions`).
"""

from __future__ import annotations

from dataclasses import dataclass
from math import factorial
from typing import Mapping, Optional

import numpy as np

__all__ = [
    "PARAM_NAMES",
    "PARAM_SIZES",
    "PARAM_LAYOUT",
    "PARAM_DIM",
    "PHASE_WIDTH",
    "unpack",
    "ParamBounds",
    "DEFAULT_BOUNDS",
    "neutral_p",
    "time_warp",
    "poly_signal",
    "phase_boundaries",
    "phase_functions",
    "modulation",
    "tendon_commands",
    "MotorSpec",
    "motor_positions",
    "executed_commands",
]

PARAM_NAMES = ("b0", "beta", "s0", "gamma", "kappa", "epsilon", "k_w", "c_w", "rho", "a")
PARAM_SIZES = (1, 4, 1, 4, 1, 1, 1, 1, 5, 5)
_ends = np.cumsum(PARAM_SIZES)
PARAM_LAYOUT = {n: slice(int(e - k), int(e)) for n, k, e in zip(PARAM_NAMES, PARAM_SIZES, _ends)}
"""name -> slice of p, in the order of Eq. (pvector)."""
PARAM_DIM = int(_ends[-1])  # 24

PHASE_WIDTH = 0.04
"""Transition width w of the phase functions, in units of normalized time t/T (our choice)."""


def unpack(p) -> dict[str, np.ndarray]:
    """Split p of shape (..., 24) into named parts.

    Scalars (b0, s0, kappa, epsilon, k_w, c_w) come back with shape (...),
    vectors (beta, gamma: (..., 4); rho, a: (..., 5)) with shape (..., k).
    """
    p = np.asarray(p, dtype=float)
    if p.shape[-1:] != (PARAM_DIM,):
        raise ValueError(f"p must have shape (..., {PARAM_DIM}), got {p.shape}")
    return {n: p[..., sl][..., 0] if sl.stop - sl.start == 1 else p[..., sl] for n, sl in PARAM_LAYOUT.items()}


@dataclass(frozen=True)
class ParamBounds:
    """Axis-aligned search box for p: lower, upper of shape (24,), lower < upper."""

    lower: np.ndarray
    upper: np.ndarray

    def __post_init__(self):
        lo, hi = np.asarray(self.lower, dtype=float), np.asarray(self.upper, dtype=float)
        if lo.shape != (PARAM_DIM,) or hi.shape != (PARAM_DIM,):
            raise ValueError(f"lower and upper must have shape ({PARAM_DIM},), got {lo.shape} and {hi.shape}")
        for name, sl in PARAM_LAYOUT.items():
            if not (np.all(np.isfinite(lo[sl])) and np.all(np.isfinite(hi[sl])) and np.all(lo[sl] < hi[sl])):
                raise ValueError(f"bounds for {name!r} need finite lo < hi, got lo={lo[sl]}, hi={hi[sl]}")
        object.__setattr__(self, "lower", lo)
        object.__setattr__(self, "upper", hi)

    @classmethod
    def from_dict(cls, spec: Mapping[str, object]) -> "ParamBounds":
        """Build from ``{name: (lo, hi)}`` for every name in :data:`PARAM_NAMES`.

        lo and hi are scalars (shared by all components of a vector
        parameter) or arrays with one entry per component.
        """
        unknown = sorted(set(spec) - set(PARAM_NAMES))
        if unknown:
            raise ValueError(f"unknown parameter name(s) in bounds: {', '.join(map(repr, unknown))}")
        lo, hi = np.empty(PARAM_DIM), np.empty(PARAM_DIM)
        for name, sl in PARAM_LAYOUT.items():
            if name not in spec:
                raise ValueError(f"bounds missing parameter {name!r}")
            pair, size = spec[name], sl.stop - sl.start
            if len(pair) != 2:
                raise ValueError(f"bounds for {name!r} must be a (lo, hi) pair, got {pair!r}")
            try:
                lo[sl], hi[sl] = np.broadcast_to(pair[0], size), np.broadcast_to(pair[1], size)
            except ValueError as err:
                raise ValueError(f"bounds for {name!r} need scalars or {size} entries: {err}") from None
        return cls(lo, hi)

    def contains(self, p) -> np.ndarray:
        """(...) bool: p of shape (..., 24) lies in the closed box."""
        p = np.asarray(p, dtype=float)
        return np.all((p >= self.lower) & (p <= self.upper), axis=-1)

    def clip(self, p) -> np.ndarray:
        """p of shape (..., 24) projected onto the box."""
        return np.clip(np.asarray(p, dtype=float), self.lower, self.upper)


DEFAULT_BOUNDS = ParamBounds.from_dict({
    "b0": (0.0, 1.0),
    "beta": (-4.0, 4.0),
    "s0": (-1.0, 1.0),
    "gamma": (-4.0, 4.0),
    "kappa": (0.0, 2.0),
    "epsilon": (-0.5, 0.5),
    "k_w": (1.0, 20.0),
    "c_w": (0.1, 0.9),
    "rho": (-2.0, 2.0),
    "a": (-1.0, 1.0),
})
"""Our search box (the paper gives no bounds): commands live in [0, 1], so
offsets stay in the unit range, polynomial coefficients may move a command
across its full range, k_w > 0 keeps the warp monotone, c_w keeps its centre
inside the horizon, and |rho| <= 2 limits the phase-length ratio to e^4."""


def mirror_params(p) -> np.ndarray:
    """p (..., 24) of the mirror-image motion: u_L and u_R swap.

    Negating the differential signal s (s0, gamma) and the bias epsilon
    swaps the two tendon commands exactly (the clip is symmetric); the robot
    is mirror symmetric about its axis, so this p at the mirrored condition
    (x -> -x) gives the mirrored rollout.
    """
    p = np.array(p, dtype=float)
    for name in ("s0", "gamma", "epsilon"):
        p[..., PARAM_LAYOUT[name]] *= -1.0
    return p


def neutral_p() -> np.ndarray:
    """(24,) start point (our choice): constant command 0.5 on both tendons.

    b0 = 0.5, beta = s0 = gamma = 0, kappa = 1, epsilon = 0, k_w = 5,
    c_w = 0.5, rho = 0 (five equal phases), a = 0.
    """
    p = np.zeros(PARAM_DIM)
    for name, value in {"b0": 0.5, "kappa": 1.0, "k_w": 5.0, "c_w": 0.5}.items():
        p[PARAM_LAYOUT[name]] = value
    return p


def _sigmoid(x):
    return 0.5 * (1.0 + np.tanh(0.5 * x))  # = 1 / (1 + e^-x), overflow-free


def time_warp(s, k_w, c_w) -> np.ndarray:
    """Normalized sigmoid time warp zeta (paper, definition below Eq. (pvector)).

    zeta(s) = (sigma(k_w (s - c_w)) - sigma(-k_w c_w)) / (sigma(k_w (1 - c_w)) - sigma(-k_w c_w)),
    so zeta(0) = 0, zeta(1) = 1 and zeta is increasing; eta = zeta - 1/2.

    Args:
        s: (nstep,) normalized time t/T in [0, 1].
        k_w: (nbatch,) warp strength, > 0.
        c_w: (nbatch,) warp centre, in units of t/T.
    Returns:
        (nbatch, nstep) zeta.
    """
    k_w = np.atleast_1d(np.asarray(k_w, dtype=float))[:, None]
    c_w = np.atleast_1d(np.asarray(c_w, dtype=float))[:, None]
    if np.any(k_w <= 0):
        raise ValueError(f"k_w must be > 0, got {k_w.ravel()}")
    lo, hi = _sigmoid(-k_w * c_w), _sigmoid(k_w * (1.0 - c_w))
    return (_sigmoid(k_w * (np.asarray(s, dtype=float)[None, :] - c_w)) - lo) / (hi - lo)


def poly_signal(offset, coeffs, eta) -> np.ndarray:
    """Shared / differential signal b(t) or s(t) (paper, Eq. below eta).

    offset + sum_{k=1..4} coeffs_k / k! * eta^k.

    Args:
        offset: (nbatch,) b0 or s0.
        coeffs: (nbatch, 4) beta or gamma.
        eta: (nbatch, nstep) warped time in [-1/2, 1/2].
    Returns:
        (nbatch, nstep).
    """
    coeffs = np.asarray(coeffs, dtype=float)
    k = np.arange(1, coeffs.shape[-1] + 1)
    scaled = coeffs / np.array([factorial(int(i)) for i in k])
    return np.asarray(offset, dtype=float)[:, None] + np.einsum("bk,bnk->bn", scaled, eta[..., None] ** k)


def phase_boundaries(rho) -> np.ndarray:
    """Phase boundaries 0 = c_0 < c_1 < ... < c_5 = 1 (our choice of g's phase structure).

    c_k = sum_{j<=k} softmax(rho)_j: phase k occupies a fraction softmax(rho)_k
    of the normalized horizon.

    Args:
        rho: (nbatch, 5).
    Returns:
        (nbatch, 6) boundaries in units of t/T.
    """
    rho = np.atleast_2d(np.asarray(rho, dtype=float))
    w = np.exp(rho - rho.max(axis=-1, keepdims=True))
    c = np.cumsum(w / w.sum(axis=-1, keepdims=True), axis=-1)
    c[:, -1] = 1.0
    return np.concatenate([np.zeros((rho.shape[0], 1)), c], axis=-1)


def phase_functions(rho, s, width: float = PHASE_WIDTH) -> np.ndarray:
    """The five smooth phase functions phi_k of g(t) (our choice; the paper does not define them).

    With boundaries c_k from :func:`phase_boundaries` and S_k = S((s - c_k) / width)
    for the logistic S:
        phi_1 = 1 - S_1,   phi_k = S_{k-1} - S_k (k = 2..4),   phi_5 = S_4.
    They telescope to sum exactly 1, each lies in [0, 1] (c_k increasing, S
    monotone), and all are C-infinity in s. phi_k is ~1 inside phase k and
    hands over to phi_{k+1} across c_k within a few widths.

    Args:
        rho: (nbatch, 5) phase-structure parameters.
        s: (nstep,) normalized time t/T.
        width: transition width w in units of t/T, > 0.
    Returns:
        (nbatch, nstep, 5).
    """
    if width <= 0:
        raise ValueError(f"width must be > 0, got {width}")
    c = phase_boundaries(rho)[:, 1:-1]  # (nbatch, 4) interior boundaries c_1..c_4
    S = _sigmoid((np.asarray(s, dtype=float)[None, :, None] - c[:, None, :]) / width)
    return np.concatenate([1.0 - S[..., :1], S[..., :-1] - S[..., 1:], S[..., -1:]], axis=-1)


def modulation(rho, a, s, width: float = PHASE_WIDTH) -> np.ndarray:
    """Modulation g = sum_k a_k phi_k (paper, Sec. "Actuation parameterization").

    Args:
        rho: (nbatch, 5) phase structure; a: (nbatch, 5) signed phase amplitudes;
        s: (nstep,) normalized time t/T; width: see :func:`phase_functions`.
    Returns:
        (nbatch, nstep) g, dimensionless.
    """
    return np.einsum("bnk,bk->bn", phase_functions(rho, s, width), np.atleast_2d(np.asarray(a, dtype=float)))


def tendon_commands(p, times, horizon_s: float, width: float = PHASE_WIDTH) -> np.ndarray:
    """Tendon commands u(t; p), Eq. (tendon_commands).

    u_L = clip_[0,1](b + kappa g s + epsilon),  u_R = clip_[0,1](b - kappa g s - epsilon),
    with b, s evaluated at eta(t) = zeta(t/T) - 1/2 and g at t/T.

    Args:
        p: (nbatch, 24) or (24,) parameter vectors (a single p gives nbatch = 1).
        times: (nstep,) sample times in seconds, within [0, horizon_s].
        horizon_s: actuation horizon T in seconds, > 0.
        width: phase transition width, see :func:`phase_functions`.
    Returns:
        (nbatch, nstep, 2) normalized commands [u_L, u_R] in [0, 1].
    """
    if not horizon_s > 0:
        raise ValueError(f"horizon_s must be > 0, got {horizon_s}")
    times = np.asarray(times, dtype=float)
    if times.ndim != 1:
        raise ValueError(f"times must have shape (nstep,), got {times.shape}")
    p = np.asarray(p, dtype=float)
    if p.ndim not in (1, 2):
        raise ValueError(f"p must have shape (24,) or (nbatch, 24), got {p.shape}")
    q = unpack(np.atleast_2d(p))
    s = times / horizon_s
    eta = time_warp(s, q["k_w"], q["c_w"]) - 0.5
    b = poly_signal(q["b0"], q["beta"], eta)
    diff = q["kappa"][:, None] * modulation(q["rho"], q["a"], s, width) * poly_signal(q["s0"], q["gamma"], eta) \
        + q["epsilon"][:, None]
    return np.clip(np.stack([b + diff, b - diff], axis=-1), 0.0, 1.0)


@dataclass(frozen=True)
class MotorSpec:
    """The tendon motors as the hardware has them (paper, hardware section).

    command_rate_hz: setpoints are sent at this rate and held between
        sends (zero-order hold); the paper's 100 Hz.
    rate_limit_mm_s: the motor moves its cable toward the held setpoint at
        most this fast (mm/s); the paper's 80 mm/s. None: an ideal motor
        that follows u(t) exactly at every physics step (no hold, no limit).
    stroke_mm: cable displacement of the full command range u in [0, 1]
        (the stroke limit: setpoints stay in [0, 1]).
    start_limit: the motors start at min(u(0), start_limit). With
        start_limit the command at which the straight body's cables just
        become taut (``sim.slack_fraction``), a rollout's straight rest start
        is a state the motors can really be in, and a profile that begins
        above it pulls in at the rate limit instead of jumping there.
    """

    command_rate_hz: float
    rate_limit_mm_s: Optional[float]
    stroke_mm: float
    start_limit: float

    def __post_init__(self) -> None:
        if not (np.isfinite(self.command_rate_hz) and self.command_rate_hz > 0):
            raise ValueError(f"actuation.motor.command_rate_hz must be > 0, got {self.command_rate_hz!r}")
        if self.rate_limit_mm_s is not None and not (np.isfinite(self.rate_limit_mm_s) and self.rate_limit_mm_s > 0):
            raise ValueError(f"actuation.motor.rate_limit_mm_s must be > 0 or null, got {self.rate_limit_mm_s!r}")
        if not (np.isfinite(self.stroke_mm) and self.stroke_mm > 0):
            raise ValueError(f"robot.stroke_mm must be > 0, got {self.stroke_mm!r}")
        if not 0.0 <= self.start_limit <= 1.0:
            raise ValueError(f"motor start_limit must lie in [0, 1], got {self.start_limit!r}")

    @property
    def limited(self) -> bool:
        """True when the motors hold setpoints and limit the rate (False: the ideal motor)."""
        return self.rate_limit_mm_s is not None

    @property
    def max_step(self) -> float:
        """Largest change of the normalized command within one command period."""
        return float(self.rate_limit_mm_s) / self.stroke_mm / self.command_rate_hz


def motor_positions(setpoints, times, spec: MotorSpec) -> np.ndarray:
    """Where rate-limited motors holding ``setpoints`` are at ``times``.

    Setpoint k is sent at t_k = k / command_rate_hz and held for one period;
    the motor moves toward it at the rate limit and stops on reaching it.
    Positions at the period boundaries follow the recursion
    m_{k+1} = m_k + clip(s_k - m_k, -r, r) (r: :attr:`MotorSpec.max_step`),
    one numpy step per command period for the whole batch; inside a period
    the position is m_k + clip(s_k - m_k, -r f, r f) for the elapsed
    fraction f, so any time grid (every physics step) is exact.

    Args:
        setpoints: (nbatch, nticks, 2) normalized commands in [0, 1] at t_k.
        times: (n,) s, >= 0; a time past the last period holds its setpoint.
        spec: a limited :class:`MotorSpec`.
    Returns:
        (nbatch, n, 2) normalized cable positions.
    """
    if not spec.limited:
        raise ValueError("motor_positions needs a rate-limited MotorSpec (rate_limit_mm_s set)")
    s = np.clip(np.asarray(setpoints, dtype=float), 0.0, 1.0)
    if s.ndim != 3 or s.shape[2] != 2:
        raise ValueError(f"setpoints must have shape (nbatch, nticks, 2), got {s.shape}")
    r = spec.max_step
    m = np.empty_like(s)
    m[:, 0] = np.minimum(s[:, 0], spec.start_limit)
    for k in range(s.shape[1] - 1):
        m[:, k + 1] = m[:, k] + np.clip(s[:, k] - m[:, k], -r, r)
    ticks = np.asarray(times, dtype=float) * spec.command_rate_hz
    k = np.clip(np.floor(ticks + 1e-9).astype(int), 0, s.shape[1] - 1)
    step = r * np.clip(ticks - k, 0.0, 1.0)[None, :, None]
    return m[:, k] + np.clip(s[:, k] - m[:, k], -step, step)


def executed_commands(p, times, horizon_s: float, width: float, motor: Optional[MotorSpec]) -> np.ndarray:
    """What the motors execute of p's commands, at ``times`` (n,) s: (nbatch, n, 2) normalized.

    An ideal motor (``motor`` None or unlimited) executes u(t; p) itself
    (:func:`tendon_commands`); a limited one holds u at its command times
    and follows it at the rate limit (:func:`motor_positions`).
    """
    if motor is None or not motor.limited:
        return tendon_commands(p, times, horizon_s, width)
    times = np.asarray(times, dtype=float)
    nticks = int(np.ceil(max(float(times.max(initial=0.0)), horizon_s) * motor.command_rate_hz - 1e-9)) + 1
    ticks = np.minimum(np.arange(nticks) / motor.command_rate_hz, horizon_s)
    return motor_positions(tendon_commands(p, ticks, horizon_s, width), times, motor)
