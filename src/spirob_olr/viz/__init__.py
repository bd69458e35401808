"""Figures (matplotlib, headless Agg backend): rollouts, workspace maps, execution sequences, curves.

Plotting functions take plain values (records as dicts, arrays, Replays) and
return Figures; the only physics runs in :mod:`.replay`, which re-simulates
records' kept parameter vectors for the sequence and workspace figures.
"""

from .common import save_figure
from .curves import anytime_curve, anytime_table, plot_anytime, plot_training_curves
from .maps import draw_workspace_map, plot_workspace_map, plot_workspace_maps
from .replay import Replay, pick_record, release_velocities, replay_record, replay_records
from .sequences import plot_command_profiles, plot_execution_sequences
from .snapshots import plot_rollout

__all__ = [
    "plot_rollout",
    "save_figure",
    "anytime_curve", "anytime_table", "plot_anytime", "plot_training_curves",
    "draw_workspace_map", "plot_workspace_map", "plot_workspace_maps",
    "Replay", "pick_record", "release_velocities", "replay_record", "replay_records",
    "plot_command_profiles", "plot_execution_sequences",
]
