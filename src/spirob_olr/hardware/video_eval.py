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

__all__ = ["VideoEvaluation", "read_video", "evaluate_frames", "evaluate_video"]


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


def _release_transitions(contact: np.ndarray) -> np.ndarray:
    """Frame indices of every contact-to-free transition (the first free frame after a contact)."""
    c = np.asarray(contact, dtype=bool)
    return np.flatnonzero(c[:-1] & ~c[1:]) + 1


def _fit(times: np.ndarray, xz: np.ndarray, idx: np.ndarray, t0: float) -> np.ndarray:
    """Per-axis polynomial coefficients (2, deg + 1) in (t - t0): quadratic (constant deceleration) from 4
    frames, a line below."""
    deg = 2 if idx.size >= 4 else 1
    return np.array([np.polyfit(times[idx] - t0, xz[idx, i], deg) for i in range(2)])


def _predict(coef: np.ndarray, t: float) -> np.ndarray:
    return np.array([np.polyval(c, t) for c in coef])


def _free_slide(times: np.ndarray, xz: np.ndarray, found: np.ndarray, start: int, window_s: float,
                earliest: int, tol_m: float) -> tuple[np.ndarray, float, np.ndarray]:
    """Fit the free slide that begins near frame ``start``; returns (coefficients in t - t_sep, t_sep, frames).

    The slide's frames are the found frames in [start, start + window]; the
    fit is then extended backwards frame by frame while the earlier
    positions still lie on it (within ``tol_m``): in the video the robot
    often trails the object by less than the contact tolerance for a few
    frames after the real separation, and that motion is still the free
    slide. The separation instant is halfway between the first frame on
    the slide and the last one off it.
    """
    idx = np.flatnonzero(found & (times >= times[start]) & (times <= times[start] + window_s + 1e-9))
    t_ref = times[start]
    coef = _fit(times, xz, idx, t_ref)
    j = start - 1
    while j >= earliest and found[j]:
        if np.linalg.norm(_predict(coef, times[j] - t_ref) - xz[j]) > tol_m:
            break
        idx = np.concatenate([[j], idx])
        coef = _fit(times, xz, idx, t_ref)
        j -= 1
    first = idx[0]
    t_sep = 0.5 * (times[first] + times[first - 1]) if first > 0 else times[first]
    return _fit(times, xz, idx, t_sep), float(t_sep), idx


def evaluate_frames(frames: Iterable[np.ndarray], fps: float, condition: TaskCondition, camera: CameraSpec,
                    tracker: TrackerSpec, grasp_spec: GraspSuccessSpec, max_direction_error_deg: float,
                    object_radius_m: float) -> VideoEvaluation:
    """Evaluate a sequence of RGB frames taken at ``fps`` (frame j at j / fps s) of one trial."""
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
        return _judge_throw(ev, condition, tracker, max_direction_error_deg, found)
    return _judge_grasp(ev, cal, masks, tracker, grasp_spec, found)


def _judge_throw(ev: VideoEvaluation, condition: TaskCondition, tracker: TrackerSpec, max_err: float,
                 found: np.ndarray) -> VideoEvaluation:
    times, xz = ev.times_s, ev.object_xz
    window = int(round(tracker.fit_window_s * ev.fps))
    # the release is the last contact-to-free transition followed by a slide: a near miss (the robot passing
    # within the contact tolerance of the resting object) is a transition without motion
    release = -1
    for t_plus in _release_transitions(ev.contact)[::-1]:
        after = np.flatnonzero(found[t_plus:t_plus + window + 1]) + t_plus
        if after.size >= 2 and np.linalg.norm(xz[after[-1]] - xz[after[0]]) >= tracker.min_release_travel_m:
            release = int(t_plus)
            break
    if release < 0 or ev.contact[-1]:
        ev.reason = "no release seen (no contact followed by a free slide, or in contact at the end)"
        return ev
    free = np.flatnonzero(found[release:release + window + 1])
    if free.size < 2:
        ev.reason = "release seen, but fewer than two free frames to measure its velocity"
        return ev
    last_contact = int(np.flatnonzero(ev.contact[:release])[-1])
    earliest = max(0, last_contact - window)
    coef, t_sep, idx = _free_slide(times, xz, found, release, tracker.fit_window_s, earliest,
                                   tracker.slide_tolerance_m)
    ev.release_frame, ev.release_time_s = release, t_sep
    v = np.array([np.polyval(np.polyder(c), 0.0) for c in coef])
    ev.velocity_mps = v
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
    ev.extra["fit_frames"] = int(idx.size)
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
                   object_radius_m: float) -> VideoEvaluation:
    """:func:`evaluate_frames` of a video file (.mp4 or .gif); its frame rate comes from the file."""
    frames, fps = read_video(path)
    return evaluate_frames(frames, fps, condition, camera, tracker, grasp_spec, max_direction_error_deg,
                           object_radius_m)
