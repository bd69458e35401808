"""Refined p -> 100 Hz tendon-displacement files, stretched in time to respect the motors' rate limit.

The paper sent its refined commands at 100 Hz with the tendon displacement
rate limited to 80 mm/s, "temporally rescaled when needed while preserving
the normalized temporal profile". Here a displacement profile is a function
of normalized time s = t / T in [0, 1] (mm, both cables); stretching the
horizon T by a factor f keeps that function and divides every rate by f.
Our commands are functions of t / T only (:func:`spirob_olr.actuation.tendon_commands`),
so the stretched profile of p is exactly p's commands over the horizon f T.

Cable model: displacement (mm) = u * stroke_mm, u in [0, 1] (0 = slack).

The factor is the smallest f >= 1 for which the profile, resolved at
``fine_samples_per_period`` samples per command period, stays within the
limit: f = max(1, peak rate / limit). The 100 Hz samples are then checked
and f raised in the rare case a sample pair still exceeds it, so an export
never exceeds the limit, and a profile already within it is not touched.

Motors start from slack (0 mm) while a refined profile may start anywhere
in the stroke (the simulator steps to u(0) at t = 0). A file therefore
begins with a lead-in: both cables ramp together from slack to the
profile's first value at the rate limit, then hold it for ``settle_s``
(the body settles), then the profile follows. The lead-in is part of the
file, so the re-verification in simulation executes it too.

A profile of rate-limited motors (:func:`export_p` with a limited motor)
is the motors' own trajectory, so the file sends at each tick the position
one period ahead: motors moving toward it at their limit reach it at the
next tick along the very path the optimizer simulated (both move at the
limit and stop on arrival). Sending the positions themselves would delay
the whole execution by one command period.
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Optional

import numpy as np

from ..actuation import PHASE_WIDTH, MotorSpec, executed_commands, motor_positions
from .spec import ExportSpec, HardwareError

__all__ = ["Profile", "ExportedTrial", "displacement_profile", "peak_rate_mm_s", "rescale_factor", "sample_profile",
           "export_profile", "export_p", "sample_rate_mm_s", "zoh_commands", "zoh_step_count", "write_trial_csv",
           "read_trial_csv", "write_manifest", "read_manifest", "manifest_entry", "lead_in", "CSV_HEADER"]

Profile = Callable[[np.ndarray], np.ndarray]
"""Normalized time s (n,) in [0, 1] -> tendon displacement (n, 2) in mm, columns (left, right)."""

CSV_HEADER = "t_s,left_mm,right_mm"
_RATE_TOLERANCE = 1e-9  # relative; float round-off in differences of samples


@dataclass(frozen=True)
class ExportedTrial:
    """One trial as sent to the motors.

    times_s: (n,) command times k / rate_hz (s), the last one the end of the
        stretched horizon rounded up to the grid; displacement_mm: (n, 2)
        tendon displacement (left, right) in [0, stroke_mm], mm; factor: time
        stretch f >= 1; horizon_s: the original horizon T (s); rate_hz: command
        rate; stroke_mm: the cable stroke; peak_rate_before_mm_s: the
        original profile's peak rate; max_rate_mm_s: the limit; meta: free
        JSON-friendly information (condition, source record, ...).
    """

    times_s: np.ndarray
    displacement_mm: np.ndarray
    factor: float
    horizon_s: float
    rate_hz: float
    stroke_mm: float
    peak_rate_before_mm_s: float
    max_rate_mm_s: float
    profile_start_s: float = 0.0
    meta: dict = field(default_factory=dict)

    @property
    def duration_s(self) -> float:
        """Time of the last command (s)."""
        return float(self.times_s[-1])

    @property
    def peak_rate_mm_s(self) -> float:
        """Largest |difference| / period of the exported samples (mm/s)."""
        return sample_rate_mm_s(self.displacement_mm, self.rate_hz)


def displacement_profile(p, horizon_s: float, stroke_mm: float, phase_width: float = PHASE_WIDTH,
                         motor: Optional[MotorSpec] = None) -> Profile:
    """The displacement profile of p (24,): s (n,) -> stroke_mm * u(s T; p, T), (n, 2) mm.

    With a rate-limited ``motor`` the profile is what those motors execute of
    u (:func:`~spirob_olr.actuation.executed_commands`), the commands the
    optimizer refined: it is within the motor's rate limit by construction.
    """
    p = np.asarray(p, dtype=float)
    if p.ndim != 1:
        raise HardwareError(f"p must have shape (24,), got {p.shape}")
    if not (math.isfinite(stroke_mm) and stroke_mm > 0):
        raise HardwareError(f"stroke_mm must be positive, got {stroke_mm!r}")

    def profile(s: np.ndarray) -> np.ndarray:
        s = np.asarray(s, dtype=float)
        return stroke_mm * executed_commands(p, s * horizon_s, horizon_s, phase_width, motor)[0]

    return profile


def _fine_grid(horizon_s: float, spec: ExportSpec) -> np.ndarray:
    # n periods of the original horizon, each resolved by fine_samples_per_period intervals; when
    # horizon * rate is an integer the 100 Hz nodes are fine nodes, so unstretched samples are within
    # the fine estimate exactly
    periods = max(1, int(math.ceil(horizon_s * spec.rate_hz - 1e-9)))
    return np.linspace(0.0, 1.0, periods * int(spec.fine_samples_per_period) + 1)


def peak_rate_mm_s(profile: Profile, horizon_s: float, spec: ExportSpec) -> float:
    """Peak |d displacement / dt| (mm/s) of ``profile`` over the horizon, on the fine grid of ``spec``."""
    s = _fine_grid(horizon_s, spec)
    y = np.asarray(profile(s), dtype=float)
    if y.shape != (s.size, 2) or not np.all(np.isfinite(y)):
        raise HardwareError(f"a profile must return finite (n, 2) displacements, got shape {y.shape}")
    return float(np.abs(np.diff(y, axis=0)).max() / (horizon_s * (s[1] - s[0])))


def rescale_factor(profile: Profile, horizon_s: float, spec: ExportSpec) -> float:
    """Smallest time stretch f >= 1 that keeps ``profile`` within ``spec.max_rate_mm_s`` (fine-grid rate)."""
    return _stretch(peak_rate_mm_s(profile, horizon_s, spec), spec.max_rate_mm_s)


def _stretch(peak_mm_s: float, limit_mm_s: float) -> float:
    # a profile at the limit up to round-off (a rate-limited motor's) is not stretched
    return 1.0 if peak_mm_s <= limit_mm_s * (1 + _RATE_TOLERANCE) else peak_mm_s / limit_mm_s


def sample_profile(profile: Profile, horizon_s: float, factor: float, rate_hz: float) -> tuple[np.ndarray, np.ndarray]:
    """Samples of the profile stretched to ``factor * horizon_s`` at ``rate_hz``.

    Returns times (n,) = k / rate_hz, k = 0..ceil(f T rate), and
    displacements (n, 2) mm at s = min(t / (f T), 1) (the last sample is the
    profile's end, held).
    """
    duration = factor * horizon_s
    n = int(math.ceil(duration * rate_hz - 1e-9))
    times = np.arange(n + 1) / rate_hz
    return times, np.asarray(profile(np.minimum(times / duration, 1.0)), dtype=float)


def sample_rate_mm_s(displacement_mm: np.ndarray, rate_hz: float) -> float:
    """Largest |difference| between consecutive samples times the rate (mm/s); 0 for one sample."""
    d = np.asarray(displacement_mm, dtype=float)
    return float(np.abs(np.diff(d, axis=0)).max() * rate_hz) if len(d) > 1 else 0.0


def lead_in(first_mm: np.ndarray, max_step_mm: float) -> np.ndarray:
    """(m - 1, 2) samples ramping both cables together from slack (0 mm, before the file) toward
    ``first_mm`` (2,) in m equal steps of at most ``max_step_mm``; ``first_mm`` itself is the next sample.

    Empty when the first value is within one step of slack (m <= 1).
    """
    first = np.asarray(first_mm, dtype=float)
    m = int(math.ceil(float(first.max()) / max_step_mm - 1e-9)) if first.max() > 0 else 0
    return np.arange(1, m)[:, None] / m * first[None, :]


def export_profile(profile: Profile, horizon_s: float, stroke_mm: float, spec: ExportSpec,
                   meta: Optional[dict] = None, one_period_ahead: bool = False) -> ExportedTrial:
    """Stretch ``profile`` by the smallest admissible factor, sample it at ``spec.rate_hz`` and prepend the
    lead-in from slack.

    one_period_ahead: the profile is where rate-limited motors commanded at
    ``spec.rate_hz`` are; from ``profile_start_s`` each tick sends the next
    tick's sample (the last is held), the motors then at the first one
    (module docstring). A displacement outside [0, stroke_mm] is an error
    (the profile is not a cable command), not something to clip silently.
    """
    if not (math.isfinite(horizon_s) and horizon_s > 0):
        raise HardwareError(f"horizon_s must be positive, got {horizon_s!r}")
    peak = peak_rate_mm_s(profile, horizon_s, spec)
    factor = _stretch(peak, spec.max_rate_mm_s)
    limit = spec.max_rate_mm_s * (1 + _RATE_TOLERANCE)
    for _ in range(50):
        _, mm = sample_profile(profile, horizon_s, factor, spec.rate_hz)
        rate = sample_rate_mm_s(mm, spec.rate_hz)
        if rate <= limit:
            break
        # a stretched sample pair straddles a peak the fine grid underestimated: stretch a little more
        factor *= (rate / spec.max_rate_mm_s) * (1 + 1e-6)
    else:  # pragma: no cover - the stretch converges in one or two rounds
        raise HardwareError(f"could not bring the profile under {spec.max_rate_mm_s} mm/s")
    tol = 1e-9 * stroke_mm
    if mm.min() < -tol or mm.max() > stroke_mm + tol:
        raise HardwareError(f"profile displacement [{mm.min():.3f}, {mm.max():.3f}] mm leaves the stroke "
                            f"[0, {stroke_mm}] mm")
    mm = np.clip(mm, 0.0, stroke_mm)
    ramp = lead_in(mm[0], spec.max_rate_mm_s / spec.rate_hz)
    # the body settles at the first value before the profile starts (not needed from slack)
    n_hold = int(round(spec.settle_s * spec.rate_hz)) if mm[0].max() > 0 else 0
    hold = np.repeat(mm[:1], max(n_hold, 1) if one_period_ahead else n_hold, axis=0)
    if one_period_ahead:
        mm = np.concatenate([mm[1:], mm[-1:]])
    full = np.concatenate([ramp, hold, mm])
    return ExportedTrial(times_s=np.arange(len(full)) / spec.rate_hz, displacement_mm=full, factor=float(factor),
                         horizon_s=float(horizon_s), rate_hz=float(spec.rate_hz), stroke_mm=float(stroke_mm),
                         peak_rate_before_mm_s=peak, max_rate_mm_s=float(spec.max_rate_mm_s),
                         profile_start_s=(len(ramp) + len(hold)) / spec.rate_hz, meta=dict(meta or {}))


def export_p(p, horizon_s: float, stroke_mm: float, spec: ExportSpec, phase_width: float = PHASE_WIDTH,
             meta: Optional[dict] = None, motor: Optional[MotorSpec] = None) -> ExportedTrial:
    """:func:`export_profile` of the commands of a parameter vector p (24,) as ``motor`` executes them; a
    rate-limited motor's are sent one period ahead, which needs its command rate to be the file's."""
    limited = motor is not None and motor.limited
    if limited and not math.isclose(motor.command_rate_hz, spec.rate_hz):
        raise HardwareError(f"hardware.export.rate_hz = {spec.rate_hz} must equal the motors' "
                            f"actuation.motor.command_rate_hz = {motor.command_rate_hz}")
    return export_profile(displacement_profile(p, horizon_s, stroke_mm, phase_width, motor), horizon_s, stroke_mm,
                          spec, meta, one_period_ahead=limited)


def zoh_step_count(duration_s: float, dt: float) -> int:
    """Physics steps of a command file's execution of ``duration_s`` (s) at step ``dt`` (s), at least 1."""
    return max(1, int(round(duration_s / dt)))


def held_setpoints(times_s: np.ndarray, u: np.ndarray, nstep: int, dt: float,
                   motor: Optional[MotorSpec]) -> np.ndarray:
    """Cable positions u (nstep, 2) at every physics step ``dt`` (s) while ``motor`` executes setpoints ``u``
    (n, 2, normalized) each held from its time in ``times_s`` (n,) s until the next, as a rollout's motors do:
    a rate-limited motor is sent the held setpoint once per command period and follows it at its rate limit
    from its start position (:func:`~spirob_olr.actuation.motor_positions`); an ideal one (None or unlimited)
    is at the held setpoint."""
    if motor is None or not motor.limited:
        return zoh_commands(times_s, u, 1.0, dt, duration_s=nstep * dt)  # a stroke of 1: u itself
    period = 1.0 / motor.command_rate_hz
    setpoints = zoh_commands(times_s, u, 1.0, period, duration_s=nstep * dt + period)
    return motor_positions(setpoints[None], np.arange(nstep) * dt, motor)[0]


def zoh_commands(times_s: np.ndarray, displacement_mm: np.ndarray, stroke_mm: float, dt: float,
                 duration_s: Optional[float] = None, motor: Optional[MotorSpec] = None) -> np.ndarray:
    """Normalized cable positions u (nstep, 2) at every physics step while the motors execute a command file.

    Each command is held until the next (zero-order hold). An ideal motor
    (``motor`` None or unlimited) is at the held command; a rate-limited one
    moves toward it at its limit (:func:`~spirob_olr.actuation.motor_positions`),
    starting at the file's first command, and the file's rate must be the
    motor's command rate. times_s: (n,) increasing command times (s);
    displacement_mm: (n, 2); dt: physics step (s); duration_s: rollout
    length (default: the last command time), nstep = round(duration / dt).
    u = mm / stroke_mm.
    """
    times = np.asarray(times_s, dtype=float)
    mm = np.asarray(displacement_mm, dtype=float)
    if times.ndim != 1 or mm.shape != (times.size, 2):
        raise HardwareError(f"need times (n,) and displacements (n, 2), got {times.shape} and {mm.shape}")
    if times.size and np.any(np.diff(times) <= 0):
        raise HardwareError("command times must increase strictly")
    t = np.arange(zoh_step_count(times[-1] if duration_s is None else float(duration_s), dt)) * dt
    if motor is not None and motor.limited:
        period = np.diff(times)
        if times.size > 1 and not np.allclose(period, 1.0 / motor.command_rate_hz, rtol=1e-6):
            raise HardwareError(f"command file period {period.mean():.6f} s does not match the motors' "
                                f"actuation.motor.command_rate_hz = {motor.command_rate_hz}")
        at_file = dataclasses.replace(motor, start_limit=1.0)  # the motors start where the file does
        return motor_positions(np.clip(mm / stroke_mm, 0.0, 1.0)[None], t - times[0], at_file)[0]
    # the tolerance keeps a step that lands on a command time (up to round-off) on that command
    idx = np.clip(np.searchsorted(times, t + 1e-9 * dt, side="right") - 1, 0, times.size - 1)
    return np.clip(mm[idx] / stroke_mm, 0.0, 1.0)


def write_trial_csv(trial: ExportedTrial, path: Path) -> Path:
    """Write ``t_s,left_mm,right_mm`` (enough digits that the rate limit survives the round trip)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    table = np.column_stack([trial.times_s, trial.displacement_mm])
    tmp = path.with_name(f"{path.name}.tmp{os.getpid()}")  # then renamed: a stop never leaves half a file
    np.savetxt(tmp, table, delimiter=",", header=CSV_HEADER, comments="", fmt=["%.4f", "%.9f", "%.9f"])
    os.replace(tmp, path)
    return path


def read_trial_csv(path: Path) -> tuple[np.ndarray, np.ndarray]:
    """(times (n,) s, displacement (n, 2) mm) from a trial CSV; a wrong header or shape names the file."""
    path = Path(path)
    with open(path) as f:
        header = f.readline().strip()
    if header != CSV_HEADER:
        raise HardwareError(f"{path}: expected header {CSV_HEADER!r}, got {header!r}")
    table = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    if table.shape[1] != 3 or table.shape[0] < 1:
        raise HardwareError(f"{path}: expected rows t_s,left_mm,right_mm, got shape {table.shape}")
    if not np.all(np.isfinite(table)):
        raise HardwareError(f"{path}: non-finite values")
    return table[:, 0], table[:, 1:]


def manifest_entry(trial: ExportedTrial, trial_id: str, csv_path: str) -> dict:
    """The manifest row of one trial: id, file, factor, durations, rates and ``meta``."""
    return {"trial_id": trial_id, "csv": csv_path, "factor": trial.factor, "horizon_s": trial.horizon_s,
            "duration_s": trial.duration_s, "n_samples": int(trial.times_s.size), "rate_hz": trial.rate_hz,
            "stroke_mm": trial.stroke_mm, "max_rate_mm_s": trial.max_rate_mm_s,
            "peak_rate_before_mm_s": trial.peak_rate_before_mm_s, "peak_rate_mm_s": trial.peak_rate_mm_s,
            "profile_start_s": trial.profile_start_s, **trial.meta}


def write_manifest(entries: list[dict], path: Path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f"{path.name}.tmp{os.getpid()}")  # then renamed: a stop never leaves half a file
    tmp.write_text(json.dumps({"trials": entries}, indent=2, sort_keys=True) + "\n")
    os.replace(tmp, path)
    return path


def read_manifest(path: Path) -> list[dict]:
    """The trial entries of a manifest written by :func:`write_manifest`."""
    data = json.loads(Path(path).read_text())
    if not isinstance(data, dict) or not isinstance(data.get("trials"), list):
        raise HardwareError(f"{path}: not a hardware manifest (expected {{'trials': [...]}})")
    return data["trials"]
