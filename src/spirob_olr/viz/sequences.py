"""Execution sequences (the paper's simulated-sequences figure) and the command profiles behind them.

Input is a list of :class:`~spirob_olr.viz.replay.Replay` (one chosen record
per setting, rolled out again by :func:`~spirob_olr.viz.replay.replay_records`).
The sequence figure has one row per replay and one column per normalized
time t = k / (nstep - 1) in ``fractions`` (default 0, 0.25, ..., 1): the body
centreline (base at the origin) and the object disc at that time. For a
throw the release point (object centre at t_rel^+) is marked with a red cross
in every panel at or after the release, with the release velocity (solid) and
desired direction (dashed) drawn from it, and the object's path after release
dotted.

Artists carry a ``gid``: ``body``, ``object``, ``release``, ``release_velocity``,
``desired_direction`` (sequences); ``u_L``, ``u_R``, ``release`` (profiles).
"""

from __future__ import annotations

from typing import Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .common import FAILURE_COLOR, SUCCESS_COLOR  # noqa: E402
from .replay import Replay  # noqa: E402
from .snapshots import DEFAULT_FRACTIONS, snapshot_indices  # noqa: E402

__all__ = ["plot_execution_sequences", "plot_command_profiles", "sequence_limits"]

MARGIN_M = 0.04
ARROW_S = 0.08  # release arrows drawn v * ARROW_S long (m per m/s): ~8 cm for a 1 m/s throw


def _check_replays(replays: Sequence[Replay], what: str) -> list[Replay]:
    replays = list(replays)
    if not replays:
        raise ValueError(f"{what}: no replays given; pass at least one (see viz.replay.replay_records)")
    for r in replays:
        if r.traj.nbatch != 1:
            raise ValueError(f"{what}: replay {r.label!r} must hold a batch of one rollout, got {r.traj.nbatch}")
    return replays


def _check_fractions(fractions: Sequence[float]) -> np.ndarray:
    f = np.asarray(fractions, dtype=float)
    if f.ndim != 1 or f.size == 0 or not np.all((f >= 0) & (f <= 1)):
        raise ValueError(f"fractions must be a non-empty list of normalized times in [0, 1], got {list(fractions)}")
    return f


def sequence_limits(replays: Sequence[Replay], margin_m: float = MARGIN_M) -> tuple[tuple[float, float], ...]:
    """Common (xlim, zlim) in m of the sequence panels: the body over the whole rollout, the object start
    and release point, padded by ``margin_m`` plus the object radius. A thrown object flying further
    leaves the panel rather than shrinking the robot."""
    pts = []
    for r in _check_replays(replays, "sequence_limits"):
        pts.append(np.vstack([[0.0, 0.0], r.traj.body[0].reshape(-1, 2), r.traj.object_pos[0, :1]]))
        if r.release_index >= 0:
            pts.append(r.traj.object_pos[0, [r.release_index]])
    pts = np.vstack(pts)
    pad = margin_m + max(r.object_radius_m for r in replays)
    lo, hi = pts.min(axis=0) - pad, pts.max(axis=0) + pad
    return (float(lo[0]), float(hi[0])), (float(lo[1]), float(hi[1]))


def _draw_release(ax, r: Replay) -> None:
    """Release cross, release velocity, desired direction and post-release path of the object."""
    k = r.release_index
    p = r.traj.object_pos[0, k]
    ax.plot(r.traj.object_pos[0, k:, 0], r.traj.object_pos[0, k:, 1], ":", color="0.4", lw=1)
    ax.plot(*p, "x", color="red", ms=8, mew=2, gid="release")
    v = r.release_velocity * ARROW_S
    ax.annotate("", xy=tuple(p + v), xytext=tuple(p), arrowprops={"arrowstyle": "-|>", "color": "red", "lw": 1.5},
                gid="release_velocity")
    if r.condition.direction is not None:
        d = np.asarray(r.condition.direction) * max(np.linalg.norm(v), 0.05)
        ax.annotate("", xy=tuple(p + d), xytext=tuple(p), gid="desired_direction",
                    arrowprops={"arrowstyle": "-|>", "color": "black", "lw": 1.2, "linestyle": "--"})


def _draw_frame(ax, r: Replay, k: int) -> None:
    body = np.vstack([[0.0, 0.0], r.traj.body[0, k]])
    ax.plot(body[:, 0], body[:, 1], "-", color="tab:blue", lw=3, solid_capstyle="round", gid="body")
    ax.plot(0, 0, "ks", ms=5)
    ax.add_patch(plt.Circle(tuple(r.traj.object_pos[0, k]), r.object_radius_m, color="tab:orange", alpha=0.8,
                            gid="object"))
    if 0 <= r.release_index <= k:
        _draw_release(ax, r)


def _row_label(r: Replay) -> str:
    c = r.condition
    outcome = "verified success" if r.success else "failure"
    return f"{r.label}\n({c.object_x_m:+.3f}, {c.object_z_m:+.3f}) m\n{outcome}"


def plot_execution_sequences(replays: Sequence[Replay], fractions: Sequence[float] = DEFAULT_FRACTIONS,
                             panel_in: float = 1.9):
    """Grid figure: one row per replay, one column per normalized time in ``fractions``.

    Every panel shares the same axis limits (:func:`sequence_limits`) and
    equal aspect, so frames compare at one scale. ``panel_in``: panel size in
    inches. Row labels (left) name the replay, its object start and the
    recorded verdict (green = verified success, red = failure).
    """
    replays = _check_replays(replays, "plot_execution_sequences")
    f = _check_fractions(fractions)
    xlim, zlim = sequence_limits(replays)
    aspect = (zlim[1] - zlim[0]) / (xlim[1] - xlim[0])
    fig, axes = plt.subplots(len(replays), len(f), figsize=(panel_in * len(f) + 1.2,
                                                            panel_in * aspect * len(replays) + 0.6),
                             squeeze=False, sharex=True, sharey=True)
    for row, r in zip(axes, replays):
        for ax, k in zip(row, snapshot_indices(len(r.traj.times), f)):
            _draw_frame(ax, r, int(k))
            ax.set_xlim(*xlim)
            ax.set_ylim(*zlim)
            ax.set_aspect("equal")
            ax.grid(alpha=0.25)
            ax.tick_params(labelsize=7)
        row[0].set_ylabel(_row_label(r), fontsize=8, color=SUCCESS_COLOR if r.success else FAILURE_COLOR)
    for ax, frac in zip(axes[0], f):
        ax.set_title(f"t = {frac:.2f}", fontsize=9)
    fig.tight_layout()
    return fig


def plot_command_profiles(replays: Sequence[Replay]):
    """u_L(t), u_R(t) of each replay, one panel per replay, against normalized time t / T.

    A vertical red line marks the release (t_rel^+) of a throw; the panel
    title gives the label and the horizon T.
    """
    replays = _check_replays(replays, "plot_command_profiles")
    fig, axes = plt.subplots(len(replays), 1, figsize=(6.4, 1.9 * len(replays) + 0.5), squeeze=False, sharex=True)
    for ax, r in zip(axes[:, 0], replays):
        t = r.traj.times / r.traj.times[-1] if r.traj.times[-1] > 0 else r.traj.times
        ax.plot(t, r.traj.commands[0, :, 0], color="tab:blue", label="$u_L$ (left)", gid="u_L")
        ax.plot(t, r.traj.commands[0, :, 1], color="tab:orange", label="$u_R$ (right)", gid="u_R")
        if r.release_index >= 0:
            ax.axvline(t[r.release_index], color="red", lw=1, ls="--", label="release", gid="release")
        ax.set_ylim(-0.05, 1.05)
        ax.set_ylabel("command u")
        ax.set_title(f"{r.label} (T = {r.horizon_s:g} s)", fontsize=9)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="upper right")
    axes[-1, 0].set_xlabel("normalized time t / T")
    fig.tight_layout()
    return fig
