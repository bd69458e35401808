"""The report's figures from the pipeline's records (the only place the report stage runs physics).

Workspace maps (one per setting, throws with their release velocities),
execution sequences and command profiles of one typical test condition per
setting, the warm-start training curves and the anytime success curves of
every refinement method; plus the rows behind the curves for ``dvc plots``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Mapping, Sequence

from ..conditions import ReachMap, TaskCondition
from ..config import ProblemSpec
from ..sim.engine import RolloutEngine
from ..viz import (
    anytime_table,
    pick_record,
    plot_anytime,
    plot_command_profiles,
    plot_execution_sequences,
    plot_training_curves,
    plot_workspace_map,
    release_velocities,
    replay_record,
    save_figure,
)

__all__ = ["report_figures", "anytime_rows"]


def anytime_rows(records_by_method: Mapping[str, Sequence[Mapping]]) -> list[dict]:
    """Rows {method, evaluations, success_rate} of every method's anytime curve (for ``dvc plots``)."""
    return [{"method": method, **row} for method, records in records_by_method.items()
            for row in anytime_table(records)]


def report_figures(cfg: Mapping[str, Any], spec: ProblemSpec, records: Mapping[str, Mapping[str, Sequence[Mapping]]],
                   train: Mapping[str, Sequence[TaskCondition]], reach: ReachMap,
                   history: Mapping[str, Sequence[float]], out_dir: Path,
                   anytime: Mapping[str, Mapping[str, Sequence[Mapping]]],
                   best_epoch: int | None = None) -> dict[str, Path]:
    """Write the report's figures into ``out_dir``; returns {figure name: path}.

    spec: the run's problem config (the replays' scene, cost and success tests); cfg: the settings and
    ``parallel.nthread``.
    records: setting -> method -> refinement records (the "cmaes" method
    gives the workspace maps and sequences); train: setting -> training
    conditions; history: the warm-start TrainResult.history; anytime:
    setting -> method -> the records of the anytime curves (every method on
    the same conditions); best_epoch: the warm start's kept epoch (marked on its training curves).
    """
    out_dir = Path(out_dir)
    scene = spec.scene
    engine = RolloutEngine(scene, nthread=int(cfg["parallel"]["nthread"]))

    def factory(condition: TaskCondition):
        return spec.problem(engine, condition)

    paths: dict[str, Path] = {}
    replays = []
    for setting, by_method in records.items():
        recs = by_method["cmaes"]
        is_throw = cfg["settings"][setting]["task"] == "throw"
        velocity = release_velocities(factory, recs) if is_throw else None
        fig = plot_workspace_map(recs, reach, scene.design.units(), velocity, train.get(setting),
                                 title=f"{setting}: {sum(r['success'] for r in recs)}/{len(recs)} verified success")
        paths[f"workspace_{setting}"] = save_figure(fig, out_dir / f"workspace_{setting}.png")
        chosen = pick_record(recs, success=True if any(r["success"] for r in recs) else None)
        replays.append(replay_record(factory, chosen, label=setting))
    paths["sequences"] = save_figure(plot_execution_sequences(replays), out_dir / "sequences.png")
    paths["commands"] = save_figure(plot_command_profiles(replays), out_dir / "commands.png")
    if history.get("train_loss"):
        paths["training"] = save_figure(plot_training_curves(history, best_epoch=best_epoch),
                                        out_dir / "training.png")
    paths["anytime"] = save_figure(plot_anytime({s: dict(m) for s, m in anytime.items()}), out_dir / "anytime.png")
    return paths
