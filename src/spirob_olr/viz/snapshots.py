"""The robot and object drawn at a few normalized times, beside the command curves."""

from __future__ import annotations

from typing import Optional, Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ..sim.engine import Trajectory  # noqa: E402

DEFAULT_FRACTIONS = (0.0, 0.25, 0.5, 0.75, 1.0)


def snapshot_indices(nstep: int, fractions: Sequence[float]) -> np.ndarray:
    """Step indices of the normalized times ``fractions`` (0 = start, 1 = last step)."""
    return np.round(np.asarray(fractions) * (nstep - 1)).astype(int)


def plot_rollout(
    traj: Trajectory,
    index: int = 0,
    object_radius_m: float = 0.015,
    fractions: Sequence[float] = DEFAULT_FRACTIONS,
    title: Optional[str] = None,
    release_index: Optional[int] = None,
):
    """Figure with the body (centreline samples, base at the origin) and the object
    at each normalized time in ``fractions`` (left), and u_L(t), u_R(t) (right).

    ``release_index``, when given, marks the object at that step with a cross.
    Returns the matplotlib Figure (the caller saves and closes it).
    """
    fig, (ax, axu) = plt.subplots(1, 2, figsize=(11, 4.8), gridspec_kw={"width_ratios": [1.1, 1]})
    steps = snapshot_indices(len(traj.times), fractions)
    colors = plt.cm.viridis(np.linspace(0.0, 0.9, len(steps)))
    for k, color in zip(steps, colors):
        body = np.vstack([[0.0, 0.0], traj.body[index, k]])
        ax.plot(body[:, 0], body[:, 1], "-", color=color, lw=3, solid_capstyle="round",
                label=f"t = {traj.times[k] / traj.times[-1]:.2f}")
        ax.add_patch(plt.Circle(traj.object_pos[index, k], object_radius_m, color=color, alpha=0.35))
    if release_index is not None and release_index >= 0:
        ax.plot(*traj.object_pos[index, release_index], "rx", ms=10, mew=2, label="release")
    ax.plot(0, 0, "ks", ms=8)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("z (m)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="best")
    if traj.diverged[index]:
        ax.set_title("DIVERGED rollout", color="red")
    axu.plot(traj.times, traj.commands[index, :, 0], label="$u_L$ (left)")
    axu.plot(traj.times, traj.commands[index, :, 1], label="$u_R$ (right)")
    axu.set_xlabel("t (s)")
    axu.set_ylabel("command u")
    axu.set_ylim(-0.05, 1.05)
    axu.grid(alpha=0.3)
    axu.legend()
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    return fig
