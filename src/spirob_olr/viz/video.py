"""Headless video of a rollout from the scene's overhead camera (MuJoCo offscreen rendering).

Rendering needs an OpenGL context without a display: this module defaults
``MUJOCO_GL`` to ``egl`` (Mesa's EGL, ``libEGL_mesa``) before MuJoCo's
rendering is imported, and creates its own context from the backend named
by ``MUJOCO_GL`` (``egl``, else ``osmesa`` as the fallback), so it works
whichever module imported ``mujoco`` first. ``run.sh`` installs Mesa's EGL
when it is missing.

The picture is the digital twin's camera: the MJCF "overhead" camera
(looking down the table normal, image right = +x, image down = +z) over a
cutting mat, i.e. the table's grid texture replaced by a green mat with
light grid lines every ``CameraSpec.grid_spacing_m`` (the lines the video
evaluation calibrates from), without shadows, reflections or specular
highlights (they would move the colour of the robot and the object the
tracker segments). Frames are sampled from the rollout's physics states at
the camera's frame rate and streamed to an MP4 (H.264) or a GIF.
"""

from __future__ import annotations

import copy
import os

os.environ.setdefault("MUJOCO_GL", "egl")

from pathlib import Path  # noqa: E402
from typing import Optional, Sequence  # noqa: E402

import mujoco  # noqa: E402
import numpy as np  # noqa: E402

__all__ = ["RenderError", "OffscreenRenderer", "twin_model", "frame_indices", "VideoWriter", "render_states",
           "render_rollout", "TABLE_HALF_SIZE_M", "MAT_RGB", "LINE_RGB"]

TABLE_HALF_SIZE_M = 0.5  # the MJCF table plane's half-size (robot/mjcf.py)
MAT_RGB = (64, 128, 90)  # a green cutting mat
LINE_RGB = (215, 228, 215)  # its light grid lines
_HIDDEN_FLAGS = ("mjRND_SHADOW", "mjRND_REFLECTION", "mjRND_SKYBOX", "mjRND_FOG", "mjRND_HAZE")


class RenderError(RuntimeError):
    """No headless OpenGL context, or a bad render request (the message says which)."""


def _gl_context(width: int, height: int):
    """A current offscreen GL context from MUJOCO_GL's backend (egl by default, osmesa as fallback)."""
    wanted = os.environ.get("MUJOCO_GL", "egl").strip().lower() or "egl"
    order = [wanted] + (["osmesa"] if wanted == "egl" else [])
    errors = []
    for name in order:
        try:
            if name == "egl":
                from mujoco.egl import GLContext
            elif name == "osmesa":
                if os.environ.get("PYOPENGL_PLATFORM", "").lower() == "egl" and wanted == "egl":
                    os.environ["PYOPENGL_PLATFORM"] = "osmesa"  # set by the failed EGL attempt, not the user
                from mujoco.osmesa import GLContext
            elif name == "glfw":
                from mujoco.glfw import GLContext
            else:
                raise RenderError(f"MUJOCO_GL={name!r} is not a headless backend (use egl or osmesa)")
            ctx = GLContext(width, height)
            ctx.make_current()
            return ctx, name
        except Exception as err:  # noqa: BLE001 - every backend failure is reported together below
            errors.append(f"{name}: {type(err).__name__}: {err}")
    raise RenderError("no headless OpenGL context (" + "; ".join(errors) + "). Install Mesa's EGL "
                      "(apt-get install libegl1 libegl-mesa0 libgl1; `bash run.sh` does it) or OSMesa "
                      "(libosmesa6) and set MUJOCO_GL=osmesa")


def twin_model(model: mujoco.MjModel, grid_spacing_m: float, grid_line_width_m: float) -> mujoco.MjModel:
    """A copy of ``model`` dressed for the twin's camera: cutting-mat table, no specular light.

    The mat's lines are centred on multiples of ``grid_spacing_m`` from the
    table plane's corner; the spacing must divide the plane's half-size
    (0.5 m), so a grid node sits at the plane's centre (x, z) = (0, 0.17) m,
    under the camera.
    """
    cells = TABLE_HALF_SIZE_M / grid_spacing_m
    if not (grid_spacing_m > 0 and abs(cells - round(cells)) < 1e-9):
        raise RenderError(f"grid_spacing_m={grid_spacing_m} must divide the table half-size {TABLE_HALF_SIZE_M} m")
    if not 0 < grid_line_width_m < grid_spacing_m / 2:
        raise RenderError(f"grid_line_width_m={grid_line_width_m} must lie in (0, grid_spacing_m / 2)")
    m = copy.deepcopy(model)
    tex, mat, table = m.texture("grid").id, m.material("grid").id, m.geom("table").id
    w, h, c = int(m.tex_width[tex]), int(m.tex_height[tex]), int(m.tex_nchannel[tex])
    img = np.empty((h, w, c), np.uint8)
    img[:] = MAT_RGB[:c]
    k = max(1, int(round(grid_line_width_m / grid_spacing_m * w / 2)))  # half a line at each tile edge
    for sl in (slice(0, k), slice(h - k, h)):
        img[sl, :, :] = LINE_RGB[:c]
        img[:, sl, :] = LINE_RGB[:c]
    m.tex_data[m.tex_adr[tex]:m.tex_adr[tex] + w * h * c] = img.ravel()
    # measured on MuJoCo 4.0: a plane with texuniform repeats its texture texrepeat / 2 times per metre,
    # starting at the plane's corner (tests/test_video.py checks this against the camera's projection)
    m.mat_texuniform[mat] = 1
    m.mat_texrepeat[mat] = [2.0 / grid_spacing_m, 2.0 / grid_spacing_m]
    m.mat_specular[mat] = 0.0
    m.geom_rgba[table] = [1.0, 1.0, 1.0, 1.0]  # the geom's default colour would tint the mat
    m.light_specular[:] = 0.0
    m.vis.headlight.specular[:] = 0.0
    m.vis.headlight.ambient[:] = 0.35
    m.vis.headlight.diffuse[:] = 0.4
    m.vis.quality.offsamples = 0  # no multisampling: 2x faster frames, same tracking accuracy (measured)
    return m


class OffscreenRenderer:
    """Renders qpos vectors of ``model`` from a fixed camera into (height, width, 3) uint8 RGB frames.

    Uses its own GL context (see the module docstring); sites and tendons
    are hidden. Close it (or use it as a context manager) to free the GL
    resources.
    """

    def __init__(self, model: mujoco.MjModel, width: int, height: int, camera: str = "overhead"):
        if width > model.vis.global_.offwidth or height > model.vis.global_.offheight:
            raise RenderError(f"frame {width}x{height} exceeds the model's offscreen buffer "
                              f"{model.vis.global_.offwidth}x{model.vis.global_.offheight}")
        self.model, self.width, self.height = model, int(width), int(height)
        try:
            cam_id = model.camera(camera).id
        except KeyError:
            raise RenderError(f"the model has no camera named {camera!r}") from None
        self._ctx, self.backend = _gl_context(self.width, self.height)
        self._con = mujoco.MjrContext(model, mujoco.mjtFontScale.mjFONTSCALE_100)
        mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN, self._con)
        self._scene = mujoco.MjvScene(model, maxgeom=1000)
        for flag in _HIDDEN_FLAGS:
            self._scene.flags[getattr(mujoco.mjtRndFlag, flag)] = 0
        self._cam = mujoco.MjvCamera()
        self._cam.type = mujoco.mjtCamera.mjCAMERA_FIXED
        self._cam.fixedcamid = cam_id
        self._opt = mujoco.MjvOption()
        self._opt.sitegroup[:] = 0
        self._opt.flags[mujoco.mjtVisFlag.mjVIS_TENDON] = 0
        self._pert = mujoco.MjvPerturb()
        self._data = mujoco.MjData(model)
        self._rect = mujoco.MjrRect(0, 0, self.width, self.height)
        self._rgb = np.empty((self.height, self.width, 3), np.uint8)

    def render(self, qpos: np.ndarray) -> np.ndarray:
        """The frame (height, width, 3) uint8 of joint positions ``qpos`` (nq,), top row first."""
        if self._con is None:
            raise RenderError("the renderer is closed")
        self._ctx.make_current()  # another renderer may have made its own context current since
        self._data.qpos[:] = qpos
        mujoco.mj_kinematics(self.model, self._data)
        mujoco.mj_camlight(self.model, self._data)
        mujoco.mjv_updateScene(self.model, self._data, self._opt, self._pert, self._cam,
                               mujoco.mjtCatBit.mjCAT_ALL, self._scene)
        mujoco.mjr_render(self._rect, self._scene, self._con)
        mujoco.mjr_readPixels(self._rgb, None, self._rect, self._con)
        return np.flipud(self._rgb).copy()  # OpenGL's first row is the bottom one

    def close(self) -> None:
        if self._con is not None:
            self._con.free()
            self._con = None
        if self._ctx is not None:
            self._ctx.free()
            self._ctx = None

    def __enter__(self) -> "OffscreenRenderer":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __del__(self) -> None:  # noqa: D105 - best effort; explicit close() is the rule
        try:
            self.close()
        except Exception:  # noqa: BLE001
            pass


def frame_indices(nstep: int, dt: float, fps: float) -> np.ndarray:
    """Physics-step indices of video frames j / fps (s) within a rollout of ``nstep`` steps of ``dt`` s."""
    if not fps > 0:
        raise RenderError(f"fps must be positive, got {fps!r}")
    duration = (nstep - 1) * dt
    n = int(np.floor(duration * fps + 1e-9)) + 1
    return np.minimum(np.rint(np.arange(n) / fps / dt).astype(int), nstep - 1)


class VideoWriter:
    """Streams frames to ``path``: .mp4 (H.264 via imageio-ffmpeg, ``quality`` 0-10) or .gif."""

    def __init__(self, path: Path, fps: float, quality: int = 9):
        import imageio.v2 as imageio

        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        suffix = self.path.suffix.lower()
        if suffix == ".mp4":
            self._w = imageio.get_writer(self.path, format="FFMPEG", mode="I", fps=float(fps), codec="libx264",
                                         quality=quality, macro_block_size=16, pixelformat="yuv420p")
        elif suffix == ".gif":
            self._w = imageio.get_writer(self.path, format="GIF", mode="I", duration=1000.0 / float(fps), loop=0)
        else:
            raise RenderError(f"video path must end in .mp4 or .gif, got {self.path.name!r}")

    def append(self, frame: np.ndarray) -> None:
        self._w.append_data(frame)

    def close(self) -> None:
        self._w.close()

    def __enter__(self) -> "VideoWriter":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def render_states(engine, states: np.ndarray, path: Path, camera, obstacle=None, fps: Optional[float] = None,
                  size: Optional[Sequence[int]] = None) -> Path:
    """Film one rollout's physics states (nstep, nstate) (from ``RolloutEngine.run_with_states``) to ``path``.

    camera: a :class:`~spirob_olr.hardware.spec.CameraSpec` (frame size,
    fps, mat grid, quality); ``fps`` / ``size`` (width, height) override it.
    Frame j shows the state at j / fps s (nearest physics step). Returns the path.
    """
    fps = float(fps or camera.fps)
    width, height = (int(size[0]), int(size[1])) if size is not None else (camera.width_px, camera.height_px)
    states = np.asarray(states)
    if states.ndim != 2 or states.shape[1] != engine.nstate:
        raise RenderError(f"states must have shape (nstep, {engine.nstate}), got {states.shape}")
    model = twin_model(engine.model_for(obstacle), camera.grid_spacing_m, camera.grid_line_width_m)
    qpos = states[:, engine.qpos_slice]
    quality = camera.quality
    with OffscreenRenderer(model, width, height) as renderer, VideoWriter(path, fps, quality) as writer:
        for k in frame_indices(len(states), engine.timestep, fps):
            writer.append(renderer.render(qpos[k]))
    return Path(path)


def render_rollout(engine, commands: np.ndarray, object_xz, path: Path, camera, obstacle=None,
                   fps: Optional[float] = None, size: Optional[Sequence[int]] = None):
    """Simulate commands (nstep, 2) from the object start (m) and film them; returns (Trajectory, path)."""
    traj, states = engine.run_with_states(np.asarray(commands, dtype=float)[None], object_xz, obstacle)
    return traj, render_states(engine, states[0], path, camera, obstacle, fps, size)
