"""Task conditions over the workspace and the robot's reach."""

from __future__ import annotations

from typing import Mapping, Optional, Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ..conditions import ReachMap, TaskCondition  # noqa: E402


def plot_conditions(reach: ReachMap, sets: Mapping[str, Sequence[TaskCondition]], length_m: float,
                    success: Optional[Mapping[str, Sequence[bool]]] = None, title: str = ""):
    """Reach (grey), the rest pose (black line) and each set's object positions.

    ``success`` maps a set name to per-condition flags: filled green = success,
    red cross = failure. Returns the Figure.
    """
    fig, ax = plt.subplots(figsize=(6.4, 6.4))
    cx, cz = reach.cell_centres()
    ax.contourf(cx, cz, reach.grid.astype(float), levels=[0.5, 1.5], colors=["0.88"])
    ax.plot([0, 0], [0, length_m], "k-", lw=3, label="rest pose")
    markers = {"train": "o", "test": "s"}
    for name, conds in sets.items():
        xy = np.array([[c.object_x_m, c.object_z_m] for c in conds]).reshape(-1, 2)
        if success and name in success:
            ok = np.asarray(success[name], dtype=bool)
            ax.scatter(*xy[ok].T, c="tab:green", s=22, marker=markers.get(name, "o"), label=f"{name}: success")
            ax.scatter(*xy[~ok].T, c="tab:red", s=30, marker="x", label=f"{name}: failure")
        else:
            ax.scatter(*xy.T, s=22, marker=markers.get(name, "o"), label=f"{name} ({len(xy)})")
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("z (m)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper right")
    ax.set_title(title or "object start positions over the reachable workspace (grey)")
    fig.tight_layout()
    return fig
