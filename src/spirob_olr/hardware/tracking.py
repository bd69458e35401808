"""Per-frame segmentation (OpenCV HSV masks): the object's centre and the robot's pixels.

The object is the largest blob of its hue (nearest the previous position
when several are present) that the frame edge does not cut; its centre is
the blob's centroid (image moments, sub-pixel). With the value floor above
the shading of the cylinder's side, the blob is the object's top face. The robot is every pixel of its hue; the distance
from the object centre to the nearest robot pixel (OpenCV distance
transform) minus the object radius is the object-robot gap the release and
contact tests use.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import cv2
import numpy as np

from .spec import TrackerSpec

__all__ = ["color_mask", "FrameObservation", "observe_frame", "robot_distance_px"]


def color_mask(hsv: np.ndarray, hue_deg: tuple[float, float], tracker: TrackerSpec) -> np.ndarray:
    """(h, w) bool: pixels of an OpenCV HSV image (H 0-179, S and V 0-255) within ``hue_deg`` (deg, 0-360)
    and above the tracker's saturation and value floors."""
    lo, hi = (int(np.floor(hue_deg[0] / 2.0)), int(np.ceil(hue_deg[1] / 2.0)))
    s0, v0 = int(round(255 * tracker.min_saturation)), int(round(255 * tracker.min_value))
    return cv2.inRange(hsv, (lo, s0, v0), (min(hi, 179), 255, 255)) > 0


@dataclass(frozen=True)
class FrameObservation:
    """One frame: object centre (2,) px (NaN when not found), its blob area (px), and the robot mask."""

    object_px: np.ndarray
    object_area_px: int
    robot_mask: np.ndarray


def observe_frame(frame: np.ndarray, tracker: TrackerSpec, previous_px: Optional[np.ndarray] = None,
                  min_area_px: int = 4) -> FrameObservation:
    """Segment an RGB frame (h, w, 3) uint8."""
    hsv = cv2.cvtColor(frame, cv2.COLOR_RGB2HSV)
    obj = color_mask(hsv, tracker.object_hue_deg, tracker).astype(np.uint8)
    robot = color_mask(hsv, tracker.robot_hue_deg, tracker)
    n, labels, stats, centroids = cv2.connectedComponentsWithStats(obj, connectivity=8)
    h, w = obj.shape
    x0, y0 = stats[1:, cv2.CC_STAT_LEFT], stats[1:, cv2.CC_STAT_TOP]
    x1, y1 = x0 + stats[1:, cv2.CC_STAT_WIDTH], y0 + stats[1:, cv2.CC_STAT_HEIGHT]
    inside = (x0 > 0) & (y0 > 0) & (x1 < w) & (y1 < h)  # a blob cut by the frame edge has a biased centroid
    areas = stats[1:, cv2.CC_STAT_AREA]
    centre, area = np.full(2, np.nan), 0
    ok = np.flatnonzero((areas >= min_area_px) & inside) + 1
    if ok.size:
        if previous_px is not None and np.all(np.isfinite(previous_px)) and ok.size > 1:
            # several blobs (e.g. the object split by a robot unit above it): keep the nearest to the last fix
            best = ok[np.argmin(np.linalg.norm(centroids[ok] - previous_px, axis=1))]
        else:
            best = ok[np.argmax(areas[ok - 1])]
        centre, area = centroids[best].astype(float), int(stats[best, cv2.CC_STAT_AREA])
    return FrameObservation(object_px=centre, object_area_px=area, robot_mask=robot)


def robot_distance_px(robot_mask: np.ndarray, point_px: np.ndarray) -> float:
    """Distance (px) from a point (column, row) to the nearest robot pixel; inf without robot pixels."""
    if not robot_mask.any() or not np.all(np.isfinite(point_px)):
        return float("inf")
    dist = cv2.distanceTransform((~robot_mask).astype(np.uint8), cv2.DIST_L2, cv2.DIST_MASK_PRECISE)
    h, w = dist.shape
    x = float(np.clip(point_px[0], 0, w - 1))
    y = float(np.clip(point_px[1], 0, h - 1))
    # bilinear: the centre lies between pixels
    x0, y0 = int(np.floor(x)), int(np.floor(y))
    x1, y1 = min(x0 + 1, w - 1), min(y0 + 1, h - 1)
    fx, fy = x - x0, y - y0
    top = (1 - fx) * dist[y0, x0] + fx * dist[y0, x1]
    bottom = (1 - fx) * dist[y1, x0] + fx * dist[y1, x1]
    return float((1 - fy) * top + fy * bottom)
