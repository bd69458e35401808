"""Evaluate an overhead video of a trial: calibrate, track, find the release, estimate its velocity, judge.

The paper judged hardware trials from the videos, with the cutting-mat
grid for calibration and "the same definitions and success thresholds" as
in simulation. Here, frame by frame:

1. calibration from the first frame's grid (:mod:`.calibration`);
2. the object centre (colour blob centroid, parallax-corrected to its top
   face) in metres, and its gap to the robot (distance to the nearest robot
   pixel minus the radius); contact = gap <= ``contact_tolerance_m``;
3. throw: the release is the last contact-to-separation transition, as
   :func:`spirob_olr.objectives.find_release` defines it on the simulator's
   contacts, that is followed by a slide (``min_release_travel_m``; a near
   miss of the resting object is not a release). The free slide is fitted
   per axis with a quadratic (constant deceleration: table friction) over
   ``fit_window_s`` and extended back frame by frame while the earlier
   positions stay on it (the robot often trails the object within the
   contact tolerance for a few frames); the separation instant is where the
   track leaves the slide, and the release velocity is the fit's derivative
   there. Direction error and speed use
   :func:`~spirob_olr.objectives.release_direction_error_deg` and
   :func:`~spirob_olr.objectives.throw_success` with the simulator's
   thresholds. Success needs contact before the release, then the release,
   direction and speed;
4. grasp: captured and retained at the end: over the last ``grasp_hold_s``
   every frame shows the object in contact and enclosed, robot pixels
   within ``near_distance_m`` of its centre covering at least
   ``min_coverage_deg`` around it (:func:`spirob_olr.success.angular_coverage_rad`,
   the simulator's enclosure measure applied to the robot's pixels).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Iterable, Optional

import numpy as np

from ..conditions import TaskCondition
from ..objectives import release_direction_error_deg, throw_success
from ..success import GraspSuccessSpec, angular_coverage_rad
from .calibration import GridCalibration, calibrate_grid
from .spec import CameraSpec, HardwareError, TrackerSpec
from .tracking import observe_frame, robot_distance_px

__all__ = ["VideoEvaluation", "SlideEstimate", "read_video", "estimate_release", "evaluate_frames",
           "evaluate_video", "GRAVITY_MPS2"]


@dataclass
class VideoEvaluation:
    """What the video says about one trial.

    times_s: (n,) frame times j / fps; object_xz: (n, 2) m (NaN where the
    object was not found); gap_m: (n,) object-robot gap; contact: (n,) bool;
    release_frame: first free frame after the last contact (-1: none);
    release_time_s: estimated separation instant; velocity_mps: (2,) or
    None; release_speed_mps, direction_error_deg: None without a release;
    coverage_deg: grasp, the smallest enclosure coverage over the hold
    window; success and reason (why it failed, or "ok").
    """

    task: str
    fps: float
    times_s: np.ndarray
    object_xz: np.ndarray
    gap_m: np.ndarray
    contact: np.ndarray
    calibration: dict
    release_frame: int = -1
    release_time_s: Optional[float] = None
    velocity_mps: Optional[np.ndarray] = None
    release_speed_mps: Optional[float] = None
    direction_error_deg: Optional[float] = None
    coverage_deg: Optional[float] = None
    success: bool = False
    reason: str = ""
    extra: dict = field(default_factory=dict)

    def to_dict(self, tracks: bool = False) -> dict:
        out = {"task": self.task, "fps": self.fps, "n_frames": int(self.times_s.size), "calibration": self.calibration,
               "release_frame": self.release_frame, "release_time_s": self.release_time_s,
               "velocity_mps": None if self.velocity_mps is None else [float(v) for v in self.velocity_mps],
               "release_speed_mps": self.release_speed_mps, "direction_error_deg": self.direction_error_deg,
               "coverage_deg": self.coverage_deg, "success": bool(self.success), "reason": self.reason,
               "frames_without_object": int(np.isnan(self.object_xz[:, 0]).sum()), **self.extra}
        if tracks:
            out["tracks"] = {"times_s": self.times_s.tolist(),
                             "object_xz": [[None if not np.isfinite(v) else float(v) for v in row]
                                           for row in self.object_xz],
                             "gap_m": [None if not np.isfinite(g) else float(g) for g in self.gap_m],
                             "contact": [bool(c) for c in self.contact]}
        return out


def read_video(path: Path) -> tuple[Iterable[np.ndarray], float]:
    """(an iterator over RGB frames (h, w, 3) uint8, fps) of an .mp4 or .gif."""
    import imageio.v2 as imageio

    path = Path(path)
    if not path.is_file():
        raise HardwareError(f"no video at {path}")
    reader = imageio.get_reader(path, format="FFMPEG" if path.suffix.lower() == ".mp4" else None)
    meta = reader.get_meta_data()
    fps = meta.get("fps") or (1000.0 / meta["duration"] if meta.get("duration") else None)
    if not fps:
        raise HardwareError(f"{path}: the video has no frame rate")

    def frames():
        try:
            for frame in reader:
                yield np.ascontiguousarray(np.asarray(frame)[..., :3])
        finally:
            reader.close()

    return frames(), float(fps)


def _gap_m(cal: GridCalibration, robot_mask: np.ndarray, object_px: np.ndarray, tracker: TrackerSpec,
           radius_m: float) -> float:
    """Object-robot gap (m): distance from the object centre to the nearest robot pixel, minus half a pixel
    (the pixel's edge) and the radius, both at the robot's height."""
    if not np.all(np.isfinite(object_px)):
        return float("nan")
    H, ho, hr = cal.camera_height_m, tracker.object_height_m, tracker.robot_height_m
    c = cal.principal_px
    at_robot_height = c + (object_px - c) * (H - ho) / (H - hr)
    d_px = robot_distance_px(robot_mask, at_robot_height)
    if not math.isfinite(d_px):
        return float("inf")
    m_per_px = float(np.mean(1.0 / cal.px_per_m)) * (H - hr) / H
    return (d_px - 0.5) * m_per_px - radius_m


def _coverage_deg(cal: GridCalibration, robot_mask: np.ndarray, centre_xz: np.ndarray, tracker: TrackerSpec,
                  near_distance_m: float) -> float:
    rows, cols = np.nonzero(robot_mask)
    if rows.size < 2 or not np.all(np.isfinite(centre_xz)):
        return 0.0
    pts = cal.to_world(np.column_stack([cols, rows]).astype(float), tracker.robot_height_m)
    return float(np.degrees(angular_coverage_rad(pts[None], np.asarray(centre_xz)[None], near_distance_m)[0]))


GRAVITY_MPS2 = 9.81  # the twin's table friction is a friction loss of table_friction * m * 9.81 N (robot.mjcf)


def _to_go(tau: np.ndarray, damping: float) -> np.ndarray:
    """Distance still to slide, per m/s^2 of friction deceleration, ``tau`` s before the stop under
    dv/dt = -a sgn(v) - b v (Coulomb plus viscous): (e^(b tau) - 1 - b tau) / b^2 (tau^2 / 2 at b = 0);
    0 for tau <= 0 (at rest)."""
    tau = np.maximum(tau, 0.0)
    if damping <= 0:
        return 0.5 * tau * tau
    return (np.expm1(damping * tau) - damping * tau) / damping ** 2


def _speed_before_stop(tau: float, damping: float) -> float:
    """Speed, per m/s^2 of friction deceleration, ``tau`` s before the stop (the derivative of :func:`_to_go`)."""
    tau = max(float(tau), 0.0)
    return tau if damping <= 0 else float(np.expm1(damping * tau) / damping)


@dataclass(frozen=True)
class _AxisFit:
    rest: float       # where the axis comes to rest (m)
    decel: float      # signed friction deceleration (m/s^2): the axis moves towards +x for decel > 0
    stop_s: float     # when it comes to rest (s)
    residual: np.ndarray

    def position(self, t: np.ndarray, damping: float) -> np.ndarray:
        return self.rest - self.decel * _to_go(self.stop_s - np.asarray(t, dtype=float), damping)

    def velocity(self, t: float, damping: float) -> float:
        return self.decel * _speed_before_stop(self.stop_s - t, damping)


def _fit_axis_on(t: np.ndarray, x: np.ndarray, stops: np.ndarray, decel: Optional[float],
                 damping: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """For each candidate stop time: (sse, rest, signed deceleration) of the free-slide law fitted to (t, x)."""
    h = _to_go(stops[:, None] - t[None, :], damping)  # (n_stops, m): x = rest - decel * h
    # linear least squares in (rest, decel) for each stop time
    m = t.size
    sh, shh = h.sum(axis=1), np.sum(h * h, axis=1)
    sx, shx = x.sum(), h @ x
    det = m * shh - sh * sh
    ok = det > 1e-18
    a = np.where(ok, (sh * sx - m * shx) / np.where(ok, det, 1.0), 0.0)
    if decel is not None:
        # the table's friction decelerates an axis by at most decel (the twin's per-joint friction loss: a
        # moving axis by exactly that, an axis that barely moves shows less between frames)
        a = np.clip(a, -abs(decel), abs(decel))
    rest = (sx + a * sh) / m
    sse = np.sum((x[None, :] + a[:, None] * h - rest[:, None]) ** 2, axis=1)
    return sse, rest, a


def _fit_slide(t: np.ndarray, xz: np.ndarray, t_lo: float, t_hi: float, step: float, decel: Optional[float],
               damping: float) -> list[_AxisFit]:
    """The free slide fitted per axis (each axis decelerates at its own constant rate until it rests: the
    twin's per-joint friction); the stop time by a grid search from ``t_lo`` to ``t_hi``, refined tenfold
    twice. Ties go to the earliest stop (an axis that does not move has no velocity)."""
    fits = []
    for axis in range(2):
        x = xz[:, axis]
        lo, hi, dt = t_lo, t_hi, step
        for _ in range(3):
            stops = np.arange(lo, hi + 0.5 * dt, dt)
            sse, rest, a = _fit_axis_on(t, x, stops, decel, damping)
            k = int(np.argmin(sse + 1e-15 * np.arange(stops.size)))
            lo, hi, dt = max(t_lo, stops[k] - dt), min(t_hi, stops[k] + dt), dt / 10.0
        fit = _AxisFit(rest=float(rest[k]), decel=float(a[k]), stop_s=float(stops[k]), residual=np.zeros(0))
        fits.append(dataclasses.replace(fit, residual=x - fit.position(t, damping)))
    return fits


@dataclass
class SlideEstimate:
    """The release as the start of the object's final free slide (see :func:`estimate_release`).

    first_frame: the first frame on the free slide; rest_frame: the first
    frame of the final rest (the last frame when it never rests);
    release_time_s: the separation instant; velocity_mps (2,) there;
    stop_s (2,): when each axis comes to rest; deceleration_mps2 (2,):
    signed, per axis; deceleration_source: "given" or "video";
    travel_m: from the release to the rest; max_residual_m: the largest
    distance of a slide frame from the fit.
    """

    first_frame: int
    rest_frame: int
    release_time_s: float
    velocity_mps: np.ndarray
    stop_s: np.ndarray
    deceleration_mps2: np.ndarray
    deceleration_source: str
    travel_m: float
    max_residual_m: float

    def summary(self) -> dict:
        return {"slide_first_frame": self.first_frame, "slide_rest_frame": self.rest_frame,
                "slide_frames": self.rest_frame - self.first_frame, "stop_s": [float(v) for v in self.stop_s],
                "deceleration_mps2": [float(v) for v in self.deceleration_mps2],
                "deceleration_source": self.deceleration_source, "slide_travel_m": self.travel_m,
                "slide_max_residual_m": self.max_residual_m}


def estimate_release(times: np.ndarray, xz: np.ndarray, found: np.ndarray, contact: np.ndarray,
                     tracker: TrackerSpec, deceleration_mps2: Optional[float] = None,
                     damping_per_s: float = 0.0) -> tuple[Optional[SlideEstimate], str]:
    """The release of a throw on the table from the object's track: (estimate, "ok") or (None, why not).

    After the release nothing pushes the object: it slides freely,
    decelerated by the table (Coulomb friction ``deceleration_mps2`` per axis,
    the twin's per-joint friction loss mu g, plus viscous ``damping_per_s``),
    and comes to rest. The estimate works back from that rest:

    1. the object is free (no contact) at its last tracked frame, and the
       final rest is the tail of frames within ``slide_tolerance_m`` of it;
    2. the free slide is fitted to the frames from the rest backwards, per
       axis (rest position, stop time; the deceleration too when it is not
       given), and extended one frame at a time while every frame lies
       within ``slide_tolerance_m`` of it: the first frame off it was still
       pushed by the robot (in the video the robot often trails the object
       within the contact tolerance during the whole slide, so the gap
       cannot time the separation at tens of frames per second);
    3. the separation instant lies between the last frame off the slide
       and the first on it: where the pre-release motion (that frame moved
       on with its velocity over ``fit_window_s``) meets the slide fitted
       back in time (position is continuous at the release);
    4. the release velocity is the slide's velocity there.

    A release needs a contact with the robot within ``fit_window_s`` of the
    slide, and a slide of at least ``min_release_travel_m``.
    """
    n = times.size
    tol = tracker.slide_tolerance_m
    dt = float(times[1] - times[0]) if n > 1 else 1.0
    if not found.any():
        return None, "the object is not found in the video"
    if not contact.any():
        return None, "the object is never in contact with the robot in the video: nothing was thrown"
    e = int(np.flatnonzero(found)[-1])
    if contact[e]:
        where = "at the end of the video" if e == n - 1 else f"where it was last seen ({times[e]:.2f} s)"
        return None, (f"the object is in contact with the robot {where}: the release, if any, is not filmed")
    r = e
    while r > 0 and found[r - 1] and np.linalg.norm(xz[r - 1] - xz[e]) <= tol:
        r -= 1
    if r == 0 or not found[r - 1]:
        return None, ("the object does not move before its final rest" if r == 0 else
                      f"the object is not tracked just before its final rest ({times[r]:.2f} s)")
    given = deceleration_mps2 is not None
    if given and not deceleration_mps2 > 0:
        raise HardwareError(f"the slide's deceleration must be positive, got {deceleration_mps2!r}")
    t_hi = times[e] + (0.0 if r < e else 1.0)  # a slide still going at the end may stop up to 1 s later
    step = dt / 4.0

    def fit_from(j: int) -> tuple[list[_AxisFit], float]:
        idx = np.arange(j, e + 1)
        fits = _fit_slide(times[idx], xz[idx], times[j] - dt, t_hi, step, deceleration_mps2, damping_per_s)
        return fits, float(np.hypot(fits[0].residual, fits[1].residual).max())

    j = r - 1
    fits, worst = fit_from(j)
    while j > 0 and found[j - 1]:
        trial, trial_worst = fit_from(j - 1)
        if trial_worst > tol:
            break
        j, fits, worst = j - 1, trial, trial_worst
    if not given and r - j < 3:  # three unknowns per axis: two slide frames fit any deceleration exactly
        return None, (f"the free slide spans {r - j} frame(s) at {1.0 / dt:g} fps: too few to measure its "
                      f"deceleration from the video (give the table's friction deceleration)")
    if j == 0 or not found[j - 1]:
        return None, (f"the object is not tracked before its free slide ({times[j]:.2f} s): the release is not in "
                      f"view")
    window = max(1, int(math.ceil(tracker.fit_window_s / dt - 1e-9)))
    if not contact[max(0, j - 1 - window):e + 1].any():
        return None, (f"no contact with the robot before the object's final slide ({times[j]:.2f} s): "
                      f"not a release")
    # the separation instant, between the last frame off the slide and the first on it: where the
    # pre-release motion (frame j - 1 moved on with its velocity over fit_window_s) meets the slide
    pre = np.flatnonzero(found[max(0, j - 1 - window):j]) + max(0, j - 1 - window)
    v_pre = (np.array([np.polyfit(times[pre], xz[pre, i], 1)[0] for i in range(2)]) if pre.size >= 2
             else np.zeros(2))
    idx = np.arange(j, e + 1)
    best = None
    for t0 in np.linspace(times[j - 1], times[j], 21):
        p0 = xz[j - 1] + v_pre * (t0 - times[j - 1])
        cand = _fit_slide(np.concatenate([[t0], times[idx]]), np.vstack([p0, xz[idx]]), t0 - dt, t_hi, step,
                          deceleration_mps2, damping_per_s)
        sse = float(sum(np.sum(f.residual ** 2) for f in cand))
        if best is None or sse < best[0] - 1e-15:
            best = (sse, float(t0), cand)
    _, t0, fits = best
    v = np.array([f.velocity(t0, damping_per_s) for f in fits])
    start = np.array([f.position(np.array([t0]), damping_per_s)[0] for f in fits])
    rest = np.array([f.rest for f in fits])
    travel = float(np.linalg.norm(rest - start))
    est = SlideEstimate(first_frame=int(j), rest_frame=int(r), release_time_s=t0, velocity_mps=v,
                        stop_s=np.array([f.stop_s for f in fits]),
                        deceleration_mps2=np.array([f.decel for f in fits]),
                        deceleration_source="given" if given else "video", travel_m=travel,
                        max_residual_m=worst)
    if travel < tracker.min_release_travel_m:
        return est, (f"the object slid {1000 * travel:.1f} mm after the robot's last push (< "
                     f"{1000 * tracker.min_release_travel_m:.1f} mm): not a release")
    return est, "ok"


def evaluate_frames(frames: Iterable[np.ndarray], fps: float, condition: TaskCondition, camera: CameraSpec,
                    tracker: TrackerSpec, grasp_spec: GraspSuccessSpec, max_direction_error_deg: float,
                    object_radius_m: float, slide_deceleration_mps2: Optional[float] = None,
                    slide_damping_per_s: float = 0.0) -> VideoEvaluation:
    """Evaluate a sequence of RGB frames taken at ``fps`` (frame j at j / fps s) of one trial.

    Throws: ``slide_deceleration_mps2`` is the table's friction deceleration
    of the sliding object per axis (mu g: ``table_friction * GRAVITY_MPS2``
    on the twin) and ``slide_damping_per_s`` its viscous part (damping /
    mass), the known physics of the free slide (:func:`estimate_release`);
    without it the deceleration is fitted from the video, which needs at
    least three frames of the slide before the rest.
    """
    if not fps > 0:
        raise HardwareError(f"fps must be positive, got {fps!r}")
    cal = None
    px, gaps, masks = [], [], []
    previous = None
    for frame in frames:
        if cal is None:
            cal = calibrate_grid(frame, camera, tracker)
        obs = observe_frame(frame, tracker, previous)
        if np.all(np.isfinite(obs.object_px)):
            previous = obs.object_px
        px.append(obs.object_px)
        gaps.append(_gap_m(cal, obs.robot_mask, obs.object_px, tracker, object_radius_m))
        masks.append(obs.robot_mask if not condition.is_throw else None)
        if len(masks) > int(math.ceil(tracker.grasp_hold_s * fps)) + 1:
            masks.pop(0)  # a grasp only needs the robot masks of the hold window
    if cal is None:
        raise HardwareError("the video has no frames")
    n = len(px)
    times = np.arange(n) / fps
    pxa = np.array(px, dtype=float)
    found = np.isfinite(pxa[:, 0])
    xz = np.full((n, 2), np.nan)
    if found.any():
        xz[found] = cal.to_world(pxa[found], tracker.object_height_m)
    gap = np.array(gaps, dtype=float)
    contact = found & (gap <= tracker.contact_tolerance_m)
    ev = VideoEvaluation(task="throw" if condition.is_throw else "grasp", fps=float(fps), times_s=times,
                         object_xz=xz, gap_m=gap, contact=contact, calibration=cal.summary())
    if condition.is_throw:
        return _judge_throw(ev, condition, tracker, max_direction_error_deg, found, slide_deceleration_mps2,
                            slide_damping_per_s)
    return _judge_grasp(ev, cal, masks, tracker, grasp_spec, found)


def _judge_throw(ev: VideoEvaluation, condition: TaskCondition, tracker: TrackerSpec, max_err: float,
                 found: np.ndarray, deceleration_mps2: Optional[float], damping_per_s: float) -> VideoEvaluation:
    est, why = estimate_release(ev.times_s, ev.object_xz, found, ev.contact, tracker, deceleration_mps2,
                                damping_per_s)
    if est is not None:
        ev.extra.update(est.summary())
    if why != "ok":
        ev.reason = f"no release measured: {why}"
        return ev
    v = est.velocity_mps
    ev.release_frame, ev.release_time_s, ev.velocity_mps = est.first_frame, est.release_time_s, v
    ev.release_speed_mps = float(np.linalg.norm(v))
    d = np.asarray(condition.direction)
    ev.direction_error_deg = float(release_direction_error_deg(v[None], d)[0])
    ok = bool(throw_success(v[None], d, condition.v_min_mps, max_err)[0])
    ev.success = ok
    if ok:
        ev.reason = "ok"
    elif ev.direction_error_deg >= max_err:
        ev.reason = f"direction error {ev.direction_error_deg:.1f} deg >= {max_err} deg"
    else:
        ev.reason = f"release speed {ev.release_speed_mps:.3f} m/s < v_min {condition.v_min_mps} m/s"
    return ev


def _judge_grasp(ev: VideoEvaluation, cal: GridCalibration, masks: list, tracker: TrackerSpec,
                 spec: GraspSuccessSpec, found: np.ndarray) -> VideoEvaluation:
    n = ev.times_s.size
    hold = max(1, int(math.ceil(tracker.grasp_hold_s * ev.fps)))
    idx = np.arange(max(0, n - hold), n)
    masks = masks[-len(idx):]
    coverage = [_coverage_deg(cal, m, ev.object_xz[i], tracker, spec.near_distance_m)
                for i, m in zip(idx, masks, strict=True)]
    ev.coverage_deg = float(min(coverage))
    if not found[idx].all():
        ev.reason = "object not visible at the end"
    elif not ev.contact[idx].all():
        ev.reason = "object not held at the end (no contact)"
    elif ev.coverage_deg < spec.min_coverage_deg:
        ev.reason = f"enclosure {ev.coverage_deg:.0f} deg < {spec.min_coverage_deg:.0f} deg at the end"
    else:
        ev.success, ev.reason = True, "ok"
    return ev


def evaluate_video(path: Path, condition: TaskCondition, camera: CameraSpec, tracker: TrackerSpec,
                   grasp_spec: GraspSuccessSpec, max_direction_error_deg: float,
                   object_radius_m: float, slide_deceleration_mps2: Optional[float] = None,
                   slide_damping_per_s: float = 0.0) -> VideoEvaluation:
    """:func:`evaluate_frames` of a video file (.mp4 or .gif); its frame rate comes from the file."""
    frames, fps = read_video(path)
    return evaluate_frames(frames, fps, condition, camera, tracker, grasp_spec, max_direction_error_deg,
                           object_radius_m, slide_deceleration_mps2, slide_damping_per_s)
