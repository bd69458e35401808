"""One hardware trial end to end on the digital twin: export, execute, re-verify, film, evaluate, compare.

:func:`run_trial` is a plain function of plain values (picklable for
joblib). For a trial it

1. exports p to a 100 Hz, rate-limited file (:mod:`.export`);
2. executes the file on the twin through the runner and its safety layer
   (:class:`~.drivers.SimTwinDriver`, virtual clock), filming it at the
   camera's ``execution_fps`` and for ``post_roll_s`` after the file's
   last command (the motors holding it: a release at the end of the file
   is filmed sliding to rest);
3. re-verifies the executed rollout with the pipeline's success tests
   (:mod:`.verify`) over the file's duration (the post-roll is only
   filmed), and, for comparison, the same p sent at 100 Hz without the
   rate limit (``sim_unlimited_rate``);
4. evaluates the video (:mod:`.video_eval`) and compares it with the
   twin's ground truth (object track, release, velocity, verdict);
5. films and evaluates a validation clip: the unscaled rollout of p as the
   refinement simulated it, at the camera's ``fps``; fast releases that
   the rescaled executions no longer have test the velocity estimate.

Outputs go to ``export_dir/<trial_id>.csv`` and ``run_dir/<trial_id>/``
(video.mp4, log.json, evaluation.json, clip.mp4, clip_evaluation.json). The two
videos stay only for the first ``hardware.video.keep_per_setting`` trials of each
setting (:class:`~.spec.VideoPlan`); the others' are deleted once evaluated, and
the result names a video file only where it stays.
"""

from __future__ import annotations

import dataclasses
import time
from pathlib import Path
from typing import Any, Optional

import numpy as np

from ..config import ProblemSpec
from ..jsonio import write_json_atomic
from ..objectives import find_release
from ..sim.cache import cached_engine
from ..verdict import judge_replay
from .drivers import SimTwinDriver, VirtualClock
from .export import export_p, manifest_entry, write_trial_csv
from .runner import execute_trial, write_log
from .spec import HardwareConfig
from .trials import Trial
from .verify import reverify
from .video_eval import GRAVITY_MPS2, VideoEvaluation, evaluate_video

__all__ = ["run_trial", "compare_to_truth", "evaluate_real_video"]

UNLIMITED = 1e12  # mm/s: a rate limit no profile reaches


def _angle_deg(a: np.ndarray, b: np.ndarray) -> float:
    cross = a[0] * b[1] - a[1] * b[0]
    return float(np.degrees(np.arctan2(abs(cross), float(a @ b))))


def compare_to_truth(est: VideoEvaluation, traj, dt: float, sim_success: bool,
                     sim_direction_error_deg: Optional[float]) -> dict:
    """The video estimate against the simulator's ground truth of the filmed rollout (batch of one).

    Keys: tracking_error_mm {mean, median, p95, max, n_frames} over frames
    where the object was found; for throws with a release in both:
    velocity_error_mps (|v_video - v_sim|), speed_error_mps (signed),
    velocity_angle_deg (between the two vectors), direction_error_diff_deg
    (video minus sim), release_time_error_s; release_found_sim/video;
    verdict_agrees (video success == simulator success).
    """
    from ..viz.video import frame_indices

    n = min(est.times_s.size, len(frame_indices(len(traj.times), dt, est.fps)))
    k = frame_indices(len(traj.times), dt, est.fps)[:n]
    truth = traj.object_pos[0, k]
    err = np.linalg.norm(est.object_xz[:n] - truth, axis=1) * 1000.0
    ok = np.isfinite(err)
    out: dict[str, Any] = {
        "tracking_error_mm": ({"mean": float(err[ok].mean()), "median": float(np.median(err[ok])),
                               "p95": float(np.percentile(err[ok], 95)), "max": float(err[ok].max()),
                               "n_frames": int(ok.sum())} if ok.any() else None),
        "verdict_agrees": bool(est.success) == bool(sim_success),
        "sim_success": bool(sim_success), "video_success": bool(est.success),
    }
    if est.task == "throw":
        _, t_plus = find_release(traj.contact)
        tp = int(t_plus[0])
        out["release_found_sim"], out["release_found_video"] = tp >= 0, est.velocity_mps is not None
        if tp >= 0 and est.velocity_mps is not None and not traj.diverged[0]:
            v_sim = traj.object_vel[0, tp]
            v_est = np.asarray(est.velocity_mps)
            out.update({"velocity_error_mps": float(np.linalg.norm(v_est - v_sim)),
                        "speed_error_mps": float(np.linalg.norm(v_est) - np.linalg.norm(v_sim)),
                        "velocity_angle_deg": _angle_deg(v_est, v_sim),
                        "sim_velocity_mps": v_sim.tolist(), "sim_release_speed_mps": float(np.linalg.norm(v_sim)),
                        "direction_error_diff_deg": (float(est.direction_error_deg - sim_direction_error_deg)
                                                     if sim_direction_error_deg is not None else None),
                        "release_time_error_s": float(est.release_time_s - traj.times[tp])})
    return out


def _evaluate(path: Path, condition, spec: ProblemSpec, hw: HardwareConfig, twin: bool = True) -> VideoEvaluation:
    """The video evaluation of ``path``. The twin's table friction is the model's (``object.table_friction``,
    ``object.linear_damping_ns_per_m``): it bounds the fitted slide deceleration. A real video (``twin`` False)
    fits the deceleration from the video alone."""
    obj = spec.scene.object
    known = {"slide_deceleration_mps2": obj.table_friction * GRAVITY_MPS2,
             "slide_damping_per_s": obj.linear_damping_ns_per_m / obj.mass_kg} if twin else {}
    return evaluate_video(path, condition, hw.camera, hw.tracker, spec.grasp_spec, spec.max_direction_error_deg,
                          float(obj.radius_m), **known)


def _kept_video(path: Path, keep: bool, trial_id: str) -> Optional[str]:
    """``<trial_id>/<file name>`` of an evaluated video that stays; one that does not is deleted (None)."""
    path = Path(path)
    if keep:
        return f"{trial_id}/{path.name}"
    path.unlink(missing_ok=True)
    return None


def run_trial(spec: ProblemSpec, hw: HardwareConfig, trial: Trial, export_dir: str, run_dir: str, nthread: int,
              clip: bool = True) -> dict:
    """Run one trial on the twin (steps 1-5 of the module docstring); returns its JSON-friendly result.

    spec: the run's problem config (scene, cost, success tests, motors); nthread: MuJoCo threads per
    rollout batch (``parallel.nthread``, no effect on the result). The result's ``timing`` entry holds
    wall-clock seconds (not deterministic; the stage keeps it apart from the metrics).
    """
    from ..viz.video import render_states

    timing = {}
    t0 = time.perf_counter()
    engine = cached_engine(spec.scene, int(nthread))
    problem = spec.problem(engine, trial.condition)
    stroke = float(engine.scene.design.stroke_mm)
    out_dir = Path(run_dir) / trial.trial_id
    out_dir.mkdir(parents=True, exist_ok=True)
    meta = {"trial_id": trial.trial_id, "setting": trial.setting, "condition": trial.condition.to_dict(),
            "condition_id": trial.condition.condition_id, "source": trial.source, "obstacle": trial.obstacle,
            "p": trial.p.tolist()}
    exported = export_p(trial.p, problem.horizon_s, stroke, hw.export, problem.phase_width, meta, problem.motor)
    csv = write_trial_csv(exported, Path(export_dir) / f"{trial.trial_id}.csv")
    entry = manifest_entry(exported, trial.trial_id, csv.name)
    timing["export_s"] = time.perf_counter() - t0

    t0 = time.perf_counter()
    driver = SimTwinDriver(engine, problem.object_xz, stroke, hw.export.max_rate_mm_s, hw.export.rate_hz,
                           obstacle=trial.condition.obstacle, camera=hw.camera, video_path=out_dir / "video.mp4",
                           motor=problem.motor)
    log, twin = execute_trial(driver, exported.times_s, exported.displacement_mm, VirtualClock(), trial.trial_id)
    write_log(log, out_dir / "log.json")
    timing["execute_and_film_s"] = time.perf_counter() - t0

    t0 = time.perf_counter()
    # the twin ran exactly the file unless its safety layer changed a command: then replay the file itself
    sim = reverify(problem, exported.times_s, exported.displacement_mm, stroke,
                   traj=twin.traj if log.n_limited == 0 else None)
    # the same p at 100 Hz on ideal motors (no rate limit, no stretch, no lead-in): separates what the
    # zero-order hold costs from what the rate limit costs
    unlimited = dataclasses.replace(hw.export, max_rate_mm_s=UNLIMITED, settle_s=0.0)
    free = export_p(trial.p, problem.horizon_s, stroke, unlimited, problem.phase_width)
    sim_unlimited = reverify(dataclasses.replace(problem, motor=None), free.times_s, free.displacement_mm, stroke)
    timing["reverify_s"] = time.perf_counter() - t0

    t0 = time.perf_counter()
    est = _evaluate(twin.video_path, trial.condition, spec, hw)
    write_json_atomic(out_dir / "evaluation.json", est.to_dict(tracks=True))
    # the ground truth of what was filmed (file and post-roll); the verdict it is compared with is the file's
    truth = compare_to_truth(est, twin.filmed(), engine.timestep, sim["success_coarse"], sim["direction_error_deg"])
    keep = hw.video.keeps(trial.index)
    video = _kept_video(twin.video_path, keep, trial.trial_id)
    timing["evaluate_s"] = time.perf_counter() - t0

    result = {"trial_id": trial.trial_id, "setting": trial.setting, "condition": trial.condition.to_dict(),
              "condition_id": trial.condition.condition_id, "task": "throw" if trial.condition.is_throw else "grasp",
              "source": trial.source, "obstacle": trial.obstacle, "export": entry,
              "execution": {"backend": log.backend, "completed": log.completed, "n_commands": len(log.sent_mm),
                            "n_limited": log.n_limited, "video": video,
                            "log": f"{trial.trial_id}/log.json", "fps": est.fps,
                            "post_roll_s": driver.post_roll_s},
              "sim": sim, "sim_unlimited_rate": sim_unlimited, "video": est.to_dict(), "truth": truth}
    if clip:
        t0 = time.perf_counter()
        traj_c, states_c = engine.run_with_states(problem.commands(trial.p[None]), problem.object_xz,
                                                  trial.condition.obstacle)
        verdict_c = judge_replay(problem, lambda pr: pr.rollout(trial.p[None]), traj_c)
        ev_c = verdict_c.evaluation
        path = render_states(engine, states_c[0], out_dir / "clip.mp4", hw.camera, obstacle=trial.condition.obstacle,
                             fps=hw.camera.fps)
        est_c = _evaluate(path, trial.condition, spec, hw)
        write_json_atomic(out_dir / "clip_evaluation.json", est_c.to_dict(tracks=True))
        dir_c = float(ev_c.direction_error_deg[0])
        # the filmed rollout is the one at the engine's timestep: the estimator is compared with its verdict there
        result["clip"] = {"sim_success": verdict_c.success, "video": est_c.to_dict(),
                          "file": _kept_video(path, keep, trial.trial_id),
                          "truth": compare_to_truth(est_c, traj_c, engine.timestep, verdict_c.success_at_timestep,
                                                    dir_c if np.isfinite(dir_c) else None)}
        timing["clip_s"] = time.perf_counter() - t0
    result["timing"] = timing
    return result


def evaluate_real_video(spec: ProblemSpec, hw: HardwareConfig, condition, path: Path) -> dict:
    """The video evaluation of a supplied real-run video of a trial (no ground truth)."""
    return _evaluate(Path(path), condition, spec, hw, twin=False).to_dict()
