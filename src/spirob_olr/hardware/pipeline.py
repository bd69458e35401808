"""The hardware stage's work: the twin runs of the trials, their evaluation, metrics.

The stage script reads the records and the config and hands them in; this
module writes the exported files, the manifest, the run directories and
the per-trial results under the directories it is given.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Callable, Mapping, Optional, Sequence

from joblib import Parallel, delayed

from ..config import ProblemSpec
from ..jsonio import write_json_atomic
from .export import write_manifest
from .protocol import evaluate_real_video, run_trial
from .report import summarize
from .spec import hardware_from_cfg
from .trials import Trial

__all__ = ["run_hardware_protocol", "hardware_summary"]


def hardware_summary(cfg: Mapping[str, Any]) -> dict:
    """The settings the report states (rates, limits, camera, trial counts)."""
    hw = hardware_from_cfg(cfg)
    cam = hw.camera
    motor = cfg["actuation"]["motor"]
    return {"motor_rate_limit_mm_s": motor["rate_limit_mm_s"], "motor_command_rate_hz": motor["command_rate_hz"],
            "rate_hz": hw.export.rate_hz, "max_rate_mm_s": hw.export.max_rate_mm_s, "settle_s": hw.export.settle_s,
            "stroke_mm": float(cfg["robot"]["stroke_mm"]), "n_grasp": hw.trials.n_grasp,
            "successful_only": hw.trials.successful_only,
            "n_throw": hw.trials.n_throw_per_direction, "fps": cam.fps, "execution_fps": cam.execution_fps,
            "post_roll_s": cam.post_roll_s,
            "camera": f"{cam.width_px}x{cam.height_px} px, grid {1000 * cam.grid_spacing_m:g} mm",
            "videos_kept_per_setting": hw.video.keep_per_setting}


def run_hardware_protocol(cfg: Mapping[str, Any], spec: ProblemSpec, trials: Sequence[Trial], export_dir: Path,
                          run_dir: Path, skipped: Optional[Mapping[str, str]] = None,
                          progress: Callable[[str], None] = print) -> tuple[dict, list[dict], dict]:
    """Export, run on the twin, evaluate ``trials``; returns (metrics, results, timing).

    spec: the run's problem config (:func:`~spirob_olr.config.problem_spec_from_cfg`, built by the caller);
    cfg: the ``hardware`` and ``parallel`` settings.
    trials: :func:`~spirob_olr.hardware.trials.select_trials` of the refined
    records, the obstacle grasps already re-refined (the stage). Writes
    ``export_dir/<trial_id>.csv`` + ``manifest.json`` and
    ``run_dir/<trial_id>/...`` + ``run_dir/trials.json``.
    """
    hw = hardware_from_cfg(cfg)
    if not trials:
        raise ValueError("no hardware trials: every setting is missing or empty")
    export_dir, run_dir = Path(export_dir), Path(run_dir)
    export_dir.mkdir(parents=True, exist_ok=True)
    run_dir.mkdir(parents=True, exist_ok=True)
    nthread = int(cfg["parallel"]["nthread"])
    jobs = (delayed(run_trial)(spec, hw, t, str(export_dir), str(run_dir), nthread) for t in trials)
    results = []
    for r in Parallel(n_jobs=min(hw.n_jobs, len(trials)), return_as="generator")(jobs):
        progress(f"{r['trial_id']}: factor {r['export']['factor']:.2f}, {r['export']['duration_s']:.1f} s; "
                 f"simulator {'success' if r['sim']['success'] else 'FAIL'}, video "
                 f"{'success' if r['video']['success'] else 'fail'} ({r['video']['reason']})")
        results.append(r)
    write_manifest([r["export"] for r in results], export_dir / "manifest.json")
    motor = spec.motor
    if motor.limited and motor.rate_limit_mm_s <= hw.export.max_rate_mm_s:
        # the optimizer refined what these motors execute: no profile may need a stretch
        stretched = [r["trial_id"] for r in results if r["export"]["factor"] != 1.0]
        if stretched:
            raise ValueError(f"profiles refined under the motor model were stretched at export: {stretched}")
    timing = {r["trial_id"]: r.pop("timing") for r in results}
    write_json_atomic(run_dir / "trials.json", results)
    settings = list(dict.fromkeys(t.setting for t in trials))
    metrics = summarize(results, settings, skipped or {})
    if hw.real_video_dir:
        metrics["real"] = _real_run(spec, hw, results)
    return metrics, results, timing


def _real_run(spec: ProblemSpec, hw, results: Sequence[dict]) -> dict:
    """Evaluate supplied real-run videos ``<real_video_dir>/<trial_id>.mp4`` (missing ones are listed)."""
    from ..conditions import TaskCondition

    out: dict[str, Any] = {"missing": []}
    for r in results:
        path = Path(hw.real_video_dir) / f"{r['trial_id']}.mp4"
        if not path.is_file():
            out["missing"].append(r["trial_id"])
            continue
        ev = evaluate_real_video(spec, hw, TaskCondition.from_dict(r["condition"]), path)
        s = out.setdefault(r["setting"], {"n": 0, "successes": 0, "trials": {}})
        s["n"] += 1
        s["successes"] += int(ev["success"])
        s["trials"][r["trial_id"]] = ev
    return out
