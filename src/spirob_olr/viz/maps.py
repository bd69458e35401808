"""Workspace maps (the paper's workspace figure): every test condition over the reachable workspace.

Each map shows the reach map (grey), the robot's rest pose (dark outline),
and every test object start coloured by the refinement outcome: filled green
circle = success, red cross = failure. A throw map adds the release velocity
of each condition's kept p as an arrow from its object start (green / red by
outcome) and the desired direction as a black arrow in the corner.

Artists carry a ``gid`` so tests and callers can find them: ``success``,
``failure``, ``train`` (scatter), ``release_velocity`` (quiver), ``desired_direction``,
``rest_pose``, ``reach``.
"""

from __future__ import annotations

import math
from typing import Mapping, Optional, Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ..conditions import ReachMap, TaskCondition, _rest_outline  # noqa: E402
from ..robot.design import UnitGeometry  # noqa: E402
from .common import FAILURE_COLOR, SUCCESS_COLOR, check_records, record_condition  # noqa: E402

__all__ = ["draw_reach", "draw_rest_pose", "draw_workspace_map", "plot_workspace_map", "plot_workspace_maps"]

DEFAULT_ARROW_M = 0.04  # drawn length of the median release speed (m): visible, yet shorter than the spacing of
# 100 starts over a ~0.45 m x 0.55 m workspace (~5 cm)


def draw_reach(ax, reach: ReachMap) -> None:
    """Reachable cells of ``reach`` as a light grey region."""
    cx, cz = reach.cell_centres()
    cs = ax.contourf(cx, cz, reach.grid.astype(float), levels=[0.5, 1.5], colors=["0.88"])
    cs.set_gid("reach")


def rest_polygon(units: UnitGeometry) -> np.ndarray:
    """(k, 2) closed outline (x, z) in m of the straight robot at rest, base mount included.

    Built from the same half-outline that conditions.overlaps_rest_pose keeps
    test objects away from, so the drawn pose is exactly the excluded body.
    """
    right = _rest_outline(units)
    left = right[::-1] * np.array([-1.0, 1.0])
    return np.vstack([right, left])


def draw_rest_pose(ax, units: UnitGeometry) -> None:
    """The robot at rest (straight along +z, base at the origin) as a filled dark outline."""
    poly = plt.Polygon(rest_polygon(units), closed=True, facecolor="0.35", edgecolor="black", lw=0.8,
                       alpha=0.85, label="rest pose", gid="rest_pose")
    ax.add_patch(poly)


def _check_velocity(release_velocity, n: int) -> Optional[np.ndarray]:
    if release_velocity is None:
        return None
    v = np.asarray(release_velocity, dtype=float)
    if v.shape != (n, 2):
        raise ValueError(f"release_velocity must have shape ({n}, 2) (one (v_x, v_z) in m/s per record), "
                         f"got {v.shape}")
    return v


def _draw_release_arrows(ax, xy: np.ndarray, ok: np.ndarray, v: np.ndarray, arrow_m: float) -> None:
    """Quiver of the finite release velocities; length proportional to speed, median speed = ``arrow_m``.

    Velocities are drawn rounded to 1 mm/s (far below a pixel): a replay on another CPU differs in the last
    digits (5e-7 relative measured, docs/decisions.md), and the figure file must not."""
    v = np.round(v, 3)
    has = np.all(np.isfinite(v), axis=1)
    if not has.any():
        return
    speed = np.linalg.norm(v[has], axis=1)
    median = float(np.median(speed)) or 1.0  # all-zero speeds: any scale draws zero-length arrows
    colors = np.where(ok[has], SUCCESS_COLOR, FAILURE_COLOR)
    q = ax.quiver(xy[has, 0], xy[has, 1], v[has, 0], v[has, 1], color=list(colors), angles="xy",
                  scale_units="xy", scale=median / arrow_m, width=0.004, zorder=3, gid="release_velocity")
    ax.quiverkey(q, 0.80, 0.03, median, f"{median:.2f} m/s", labelpos="E", coordinates="axes",
                 color="black", fontproperties={"size": 7})


def _draw_desired(ax, conds: Sequence[TaskCondition]) -> None:
    """One black arrow per distinct desired direction, from a fixed point in the upper-left corner."""
    dirs = sorted({c.direction for c in conds})
    for d in dirs:
        start = np.array([0.14, 0.84])
        ax.annotate("", xy=tuple(start + 0.11 * np.asarray(d)), xytext=tuple(start), xycoords="axes fraction",
                    arrowprops={"arrowstyle": "-|>", "color": "black", "lw": 2.0}, gid="desired_direction")
    label = ", ".join(f"{math.degrees(math.atan2(d[1], d[0])):.0f}°" for d in dirs)
    ax.text(0.03, 0.97, f"desired {label}", transform=ax.transAxes, fontsize=8, va="top")


def draw_workspace_map(ax, records: Sequence[Mapping], reach: ReachMap, units: UnitGeometry,
                       release_velocity=None, train: Optional[Sequence[TaskCondition]] = None,
                       title: Optional[str] = None, arrow_m: float = DEFAULT_ARROW_M, legend: bool = True):
    """Draw one workspace map on ``ax``; returns ``ax``.

    records: refinement records of one setting (all grasps, or throws), each
        with ``condition`` (TaskCondition.to_dict()) and ``success``.
    reach: the reach map; units: the robot's unit geometry (rest pose).
    release_velocity: optional (n, 2) m/s per record, NaN where none (see
        replay.release_velocities); only for throw records. Arrows start at
        the object start; the median speed is drawn ``arrow_m`` metres long.
    train: optional training conditions, drawn as small black dots.
    title: default "<task>: k/n verified success (r %)" (the records' verdicts).
    """
    records = check_records(records, "draw_workspace_map", ("condition", "success"))
    conds = [record_condition(r) for r in records]
    throws = {c.is_throw for c in conds}
    if len(throws) != 1:
        raise ValueError("draw_workspace_map: records mix grasps and throws; draw one setting per map")
    is_throw = throws.pop()
    v = _check_velocity(release_velocity, len(records))
    if v is not None and not is_throw:
        raise ValueError("draw_workspace_map: release_velocity is only for throw records, these are grasps")
    xy = np.array([[c.object_x_m, c.object_z_m] for c in conds])
    ok = np.array([bool(r["success"]) for r in records])
    draw_reach(ax, reach)
    draw_rest_pose(ax, units)
    if train:
        txy = np.array([[c.object_x_m, c.object_z_m] for c in train])
        ax.scatter(*txy.T, c="black", s=6, marker=".", label=f"train ({len(txy)})", gid="train", zorder=2)
    ax.scatter(*xy[ok].reshape(-1, 2).T, c=SUCCESS_COLOR, s=18, marker="o", label=f"verified success ({ok.sum()})",
               gid="success", zorder=4)
    ax.scatter(*xy[~ok].reshape(-1, 2).T, c=FAILURE_COLOR, s=28, marker="x", label=f"failure ({(~ok).sum()})",
               gid="failure", zorder=5)
    if is_throw:
        if v is not None:
            _draw_release_arrows(ax, xy, ok, v, arrow_m)
        _draw_desired(ax, conds)
    task = "throw" if is_throw else "grasp"
    ax.set_title(title or f"{task}: {ok.sum()}/{len(ok)} verified success ({100 * ok.mean():.1f} %)", fontsize=10)
    ax.set_aspect("equal")
    ax.set_xlabel("$P_{o,x}(0)$ (m)")
    ax.set_ylabel("$P_{o,z}(0)$ (m)")
    ax.grid(alpha=0.3)
    if legend:
        ax.legend(fontsize=7, loc="lower left")
    return ax


def plot_workspace_map(records: Sequence[Mapping], reach: ReachMap, units: UnitGeometry, release_velocity=None,
                       train: Optional[Sequence[TaskCondition]] = None, title: Optional[str] = None,
                       arrow_m: float = DEFAULT_ARROW_M):
    """Figure of one :func:`draw_workspace_map`."""
    fig, ax = plt.subplots(figsize=(5.6, 6.0))
    draw_workspace_map(ax, records, reach, units, release_velocity, train, title, arrow_m)
    fig.tight_layout()
    return fig


def plot_workspace_maps(settings: Mapping[str, Sequence[Mapping]], reach: ReachMap, units: UnitGeometry,
                        release_velocity: Optional[Mapping[str, np.ndarray]] = None,
                        train: Optional[Mapping[str, Sequence[TaskCondition]]] = None,
                        arrow_m: float = DEFAULT_ARROW_M, ncols: Optional[int] = None):
    """One workspace map per setting, side by side (the paper's figure: grasp, then each throw direction).

    settings: setting name (e.g. "grasp", "throw135") -> its records.
    release_velocity: setting name -> (n, 2) m/s (throw settings; missing = no arrows).
    train: setting name -> training conditions (optional).
    Panel titles are "<setting>: k/n verified success (r %)".
    """
    if not settings:
        raise ValueError("plot_workspace_maps: no settings given; pass {setting name: records}")
    names = list(settings)
    ncols = ncols or len(names)
    nrows = math.ceil(len(names) / ncols)
    fig, axes = plt.subplots(nrows, ncols, figsize=(4.4 * ncols, 4.9 * nrows), squeeze=False)
    for ax, name in zip(axes.flat, names):
        recs = check_records(settings[name], f"plot_workspace_maps[{name!r}]", ("condition", "success"))
        ok = np.array([bool(r["success"]) for r in recs])
        draw_workspace_map(ax, recs, reach, units, (release_velocity or {}).get(name), (train or {}).get(name),
                           f"{name}: {ok.sum()}/{len(ok)} verified success ({100 * ok.mean():.1f} %)", arrow_m)
    for ax in list(axes.flat)[len(names):]:
        ax.set_visible(False)
    fig.tight_layout()
    return fig
