"""Pixels <-> metres on the table from the cutting mat's grid lines in one video frame (OpenCV + a lattice fit).

The camera looks down the table normal, so the table plane maps to the
image by a similarity (an affine map when pixels are not square): two
families of parallel, equally spaced lines. Their line pattern is found by
OpenCV image operations (colour masks of the robot and the object, a
median-filter line response) and fitted as a lattice: each family is a
spatial frequency vector k (cycles per pixel, normal to its lines) and a
phase, first from the peaks of the 2-D DFT (``cv2.dft``) and then refined
to sub-pixel precision by maximizing the Fourier amplitude of the line
response at k. The fit uses every visible line pixel, so the parts the
robot hides do not matter.

Grid coordinates (a, b) (cells; lines at integers) come from
``a = k_a . p - c_a``, ``b = k_b . p - c_b`` for a pixel p = (column, row);
family a is the one nearest the image's right axis and increases to the
right, b increases downward. World (x, z) = ``grid_node_xz_m + spacing *
((a - a0) image_right_xz + (b - b0) image_down_xz)`` with (a0, b0) the grid
node nearest the image centre: the grid fixes scale and angle, the camera
setup fixes the origin and the axis signs.

Raised points (the object's top face, the robot's top) are seen off their
table position by parallax; :meth:`GridCalibration.to_world` takes their
height above the table and the camera height and corrects it.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
from scipy.optimize import minimize

from .spec import CameraSpec, HardwareError, TrackerSpec
from .tracking import color_mask

__all__ = ["GridCalibration", "calibrate_grid", "line_response"]


@dataclass(frozen=True)
class GridCalibration:
    """The fitted map. k: (2, 2) frequency vectors (cycles/px) of families a, b (rows); c: (2,) their phases
    (cells); node_ab: (2,) the reference node's grid coordinates; spacing_m; node_xz_m, axes_xz (2, 2)
    (world directions of a and b); principal_px (2,) the image centre; camera_height_m; shape (h, w) px."""

    k: np.ndarray
    c: np.ndarray
    node_ab: np.ndarray
    spacing_m: float
    node_xz_m: np.ndarray
    axes_xz: np.ndarray
    principal_px: np.ndarray
    camera_height_m: float
    shape: tuple

    @property
    def px_per_m(self) -> np.ndarray:
        """(2,) pixels per metre along families a and b (the grid period in px / spacing)."""
        return 1.0 / (np.linalg.norm(self.k, axis=1) * self.spacing_m)

    @property
    def angle_deg(self) -> float:
        """Rotation of family a's normal from the image's right axis (deg)."""
        return float(np.degrees(np.arctan2(self.k[0, 1], self.k[0, 0])))

    def _table(self, px: np.ndarray) -> np.ndarray:
        ab = px @ self.k.T - self.c - self.node_ab
        return self.node_xz_m + self.spacing_m * (ab @ self.axes_xz)

    def to_world(self, px, height_m: float = 0.0) -> np.ndarray:
        """World (x, z) m (n, 2) of pixels (n, 2) (column, row) showing points ``height_m`` above the table."""
        px = np.atleast_2d(np.asarray(px, dtype=float))
        apparent = self._table(px)
        centre = self._table(self.principal_px[None, :])
        return centre + (apparent - centre) * (self.camera_height_m - height_m) / self.camera_height_m

    def to_pixels(self, xz, height_m: float = 0.0) -> np.ndarray:
        """Inverse of :meth:`to_world`: pixels (n, 2) of world points (n, 2) m at ``height_m``."""
        xz = np.atleast_2d(np.asarray(xz, dtype=float))
        centre = self._table(self.principal_px[None, :])
        apparent = centre + (xz - centre) * self.camera_height_m / (self.camera_height_m - height_m)
        ab = (apparent - self.node_xz_m) @ np.linalg.inv(self.axes_xz) / self.spacing_m + self.node_ab + self.c
        return np.linalg.solve(self.k, ab.T).T

    def summary(self) -> dict:
        return {"px_per_m": self.px_per_m.tolist(), "angle_deg": self.angle_deg, "spacing_m": self.spacing_m,
                "node_ab": self.node_ab.tolist(), "node_xz_m": self.node_xz_m.tolist()}


def line_response(gray: np.ndarray, background: np.ndarray) -> np.ndarray:
    """|gray - 5x5 median| on background pixels (bool mask), 0 elsewhere: thin lines of either polarity."""
    g = np.ascontiguousarray(gray, dtype=np.uint8)
    resp = np.abs(g.astype(np.float32) - cv2.medianBlur(g, 5).astype(np.float32))
    return np.where(background, resp, 0.0).astype(np.float32)


def _amplitude(k: np.ndarray, pts: np.ndarray, w: np.ndarray) -> complex:
    return np.sum(w * np.exp(-2j * np.pi * (pts @ k)))


def _coarse_peaks(resp: np.ndarray, background: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two fundamental frequency vectors (cycles/px, (col, row) order) from the windowed 2-D DFT."""
    h, w = resp.shape
    win = np.outer(np.hanning(h), np.hanning(w)).astype(np.float32)
    # zero mean on the background only: the masked-out robot would otherwise leave a low-frequency blob
    x = np.where(background, resp - resp[background].mean(), 0.0).astype(np.float32) * win
    spec = cv2.dft(x, flags=cv2.DFT_COMPLEX_OUTPUT)
    mag = np.fft.fftshift(cv2.magnitude(spec[..., 0], spec[..., 1]))
    fy = (np.arange(h) - h // 2) / h
    fx = (np.arange(w) - w // 2) / w
    FX, FY = np.meshgrid(fx, fy)
    radius = np.hypot(FX, FY)
    # a usable grid has at least 8 cells across the frame and lines at least 3 px apart
    mag = np.where((radius >= 8.0 / min(h, w)) & (radius <= 1.0 / 3.0), mag, 0.0)
    mag = np.where(FX > 0, mag, np.where((FX == 0) & (FY > 0), mag, 0.0))  # one of each conjugate pair

    # strong local maxima; the lattice of a grid's spectrum holds k_a, k_b, their harmonics and sums
    # (line crossings), so the fundamentals are the shortest strong, non-collinear pair
    peak = (mag == cv2.dilate(mag, np.ones((3, 3), np.uint8))) & (mag > 0.25 * mag.max())
    rows, cols = np.nonzero(peak)
    cand = np.column_stack([FX[rows, cols], FY[rows, cols]])
    cand = cand[np.argsort(np.hypot(cand[:, 0], cand[:, 1]))]
    if len(cand) < 2:
        raise HardwareError("no grid found: the frame's spectrum has fewer than two strong line frequencies")
    k1 = cand[0]
    sin = np.abs(cand[:, 0] * k1[1] - cand[:, 1] * k1[0]) / (np.hypot(*k1) * np.hypot(cand[:, 0], cand[:, 1]))
    others = cand[sin > np.sin(np.radians(30))]
    if not len(others):
        raise HardwareError("no grid found: all strong line frequencies are parallel (one line family)")
    return k1, others[0]


def calibrate_grid(frame: np.ndarray, camera: CameraSpec, tracker: TrackerSpec) -> GridCalibration:
    """Fit the grid of an RGB frame (h, w, 3) uint8; the robot and object are masked out by colour.

    Raises HardwareError when no two-family grid is found (too few line pixels).
    """
    frame = np.asarray(frame)
    if frame.ndim != 3 or frame.shape[2] != 3 or frame.dtype != np.uint8:
        raise HardwareError(f"a frame must be (h, w, 3) uint8 RGB, got {frame.shape} {frame.dtype}")
    h, w = frame.shape[:2]
    hsv = cv2.cvtColor(frame, cv2.COLOR_RGB2HSV)
    fg = color_mask(hsv, tracker.object_hue_deg, tracker) | color_mask(hsv, tracker.robot_hue_deg, tracker)
    fg = cv2.dilate(fg.astype(np.uint8), np.ones((7, 7), np.uint8)) > 0
    resp = line_response(cv2.cvtColor(frame, cv2.COLOR_RGB2GRAY), ~fg)
    rows, cols = np.nonzero(resp > 0)
    if rows.size < 0.05 * h * w:
        raise HardwareError(f"too few grid-line pixels ({rows.size}) to calibrate a {w}x{h} frame")
    pts = np.column_stack([cols, rows]).astype(float)
    wts = resp[rows, cols].astype(float)
    ks = []
    for k0 in _coarse_peaks(resp, ~fg):
        res = minimize(lambda k: -abs(_amplitude(k, pts, wts)), k0, method="Nelder-Mead",
                       options={"xatol": 1e-7, "fatol": 1e-9 * wts.sum(), "maxiter": 400})
        ks.append(res.x)
    k = np.array(ks)
    # family a is the one whose lines cross the image's right axis most, increasing to the right
    if abs(k[1, 0]) > abs(k[0, 0]):
        k = k[::-1]
    k[0] *= np.sign(k[0, 0])
    k[1] *= np.sign(k[1, 1])
    if abs(np.linalg.det(k)) < 1e-9:
        raise HardwareError("the two grid-line families are parallel: no grid found")
    periods = 1.0 / np.linalg.norm(k, axis=1)
    # the mat's grid is square: unequal periods mean a moire or harmonic was fitted, not the grid
    if abs(periods[0] / periods[1] - 1.0) > 0.05:
        raise HardwareError(f"grid periods {periods[0]:.2f} and {periods[1]:.2f} px disagree: no square grid found "
                            f"(a grid period under ~6 px aliases; use a larger frame or spacing)")
    c = np.array([-np.angle(_amplitude(ki, pts, wts)) / (2 * np.pi) for ki in k])
    principal = np.array([(w - 1) / 2.0, (h - 1) / 2.0])
    node_ab = np.rint(principal @ k.T - c)
    axes = np.array([camera.image_right_xz, camera.image_down_xz], dtype=float)
    return GridCalibration(k=k, c=c, node_ab=node_ab, spacing_m=float(camera.grid_spacing_m),
                           node_xz_m=np.array(camera.grid_node_xz_m, dtype=float), axes_xz=axes,
                           principal_px=principal, camera_height_m=float(camera.height_m), shape=(h, w))
