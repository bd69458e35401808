"""Metrics and the markdown report of the hardware stage, with the paper's hardware numbers beside ours."""

from __future__ import annotations

from typing import Any, Mapping, Optional, Sequence

import numpy as np

__all__ = ["PAPER_HARDWARE", "refined_success", "passed", "disagreements", "summarize", "hardware_report"]

PAPER_HARDWARE = {
    "grasp": {"successes": 50, "n": 50},
    "throw135": {"trial": 1, "direction_deg": 135.0, "direction_error_deg": 4.4, "release_speed_mps": 0.956,
                 "successes": 10, "n": 10},
    "throw45": {"trial": 2, "direction_deg": 45.0, "direction_error_deg": 3.8, "release_speed_mps": 0.555,
                "successes": 10, "n": 10},
    "throw90": {"trial": 3, "direction_deg": 90.0, "direction_error_deg": 4.6, "release_speed_mps": 0.827,
                "successes": 10, "n": 10},
}
"""Table (hardware) of the paper: grasp n/N; per direction mean direction error (deg), mean release speed
(m/s), n/N."""


def _stats(values: Sequence[float]) -> Optional[dict]:
    v = np.asarray([x for x in values if x is not None and np.isfinite(x)], dtype=float)
    if not v.size:
        return None
    return {"mean": float(v.mean()), "median": float(np.median(v)), "max": float(v.max()), "min": float(v.min()),
            "n": int(v.size)}


def _mean(values) -> Optional[float]:
    s = _stats(values)
    return None if s is None else s["mean"]


def _accuracy(truths: Sequence[dict]) -> dict:
    """Estimator accuracy over comparisons from :func:`spirob_olr.hardware.protocol.compare_to_truth`."""
    track = [t["tracking_error_mm"] for t in truths if t.get("tracking_error_mm")]
    frames = np.array([t["n_frames"] for t in track], dtype=float)
    throws = [t for t in truths if "release_found_sim" in t]
    return {
        "n_videos": len(truths),
        "tracking_error_mm": ({"mean": float(np.average([t["mean"] for t in track], weights=frames)),
                               "median_of_videos": float(np.median([t["median"] for t in track])),
                               "p95_max": float(max(t["p95"] for t in track)),
                               "max": float(max(t["max"] for t in track)), "n_frames": int(frames.sum())}
                              if track else None),
        "verdict_agreement": {"agree": int(sum(t["verdict_agrees"] for t in truths)), "n": len(truths)},
        "throws": len(throws),
        "releases_sim": int(sum(t["release_found_sim"] for t in throws)),
        "releases_video": int(sum(t["release_found_video"] for t in throws)),
        "releases_both": int(sum("velocity_error_mps" in t for t in throws)),
        "velocity_error_mps": _stats([t.get("velocity_error_mps") for t in throws]),
        "speed_error_mps": _stats([t.get("speed_error_mps") for t in throws]),
        "relative_speed_error": _stats([abs(t["speed_error_mps"]) / t["sim_release_speed_mps"]
                                        for t in throws if "speed_error_mps" in t and t["sim_release_speed_mps"] > 0]),
        "velocity_angle_deg": _stats([t.get("velocity_angle_deg") for t in throws]),
        "direction_error_diff_deg": _stats([abs(t["direction_error_diff_deg"]) for t in throws
                                            if t.get("direction_error_diff_deg") is not None]),
        "release_time_error_s": _stats([abs(t["release_time_error_s"]) for t in throws
                                        if "release_time_error_s" in t]),
    }


def refined_success(result: Mapping[str, Any]) -> bool:
    """The verdict of the trial's p as the refinement simulated it, on the trial's own problem (its obstacle
    included): the clip's re-judged verdict, else the obstacle re-refinement's, else the source record's.

    An obstacle grasp's source record is the obstacle-free one: its success says nothing of the re-refined p.
    """
    if "clip" in result:
        return bool(result["clip"]["sim_success"])
    obstacle = result.get("obstacle") or {}
    if obstacle.get("placed"):
        return bool(obstacle["rerefine_success"])
    return bool(result["source"].get("success"))


def passed(result: Mapping[str, Any]) -> bool:
    """A trial passes only where the simulator's test on the executed file and the video both say success."""
    return bool(result["sim"]["success"]) and bool(result["video"]["success"])


def disagreements(results: Sequence[dict]) -> list[dict]:
    """The trials whose simulator's test and video verdict differ: trial_id, sim and video (bools), the video's
    reason and sim_coarse (the simulator's verdict at the engine timestep alone, before the finer re-check)."""
    return [{"trial_id": r["trial_id"], "sim": bool(r["sim"]["success"]), "video": bool(r["video"]["success"]),
             "video_reason": r["video"].get("reason"), "sim_coarse": r["sim"].get("success_coarse")}
            for r in results if bool(r["sim"]["success"]) != bool(r["video"]["success"])]


def summarize(results: Sequence[dict], settings: Sequence[str], skipped: Mapping[str, str]) -> dict:
    """Deterministic metrics of the stage from the per-trial results (wall times excluded).

    ``passed``: trials that both the simulator's test and the video pass (:func:`passed`); ``disagreements``:
    the trials where the two differ (:func:`disagreements`); ``flagged``: trials whose refined rollout
    succeeds (:func:`refined_success`) and whose executed file fails; ``failed_in_refinement``: trials whose
    refined rollout fails already (not export failures).
    """
    per = {}
    for setting in settings:
        rs = [r for r in results if r["setting"] == setting]
        if not rs:
            continue
        ex = [r["export"] for r in rs]
        entry: dict[str, Any] = {
            "n": len(rs),
            "task": rs[0]["task"],
            "refined_successes": int(sum(refined_success(r) for r in rs)),
            "rescale_factor": _stats([e["factor"] for e in ex]),
            "duration_s": _stats([e["duration_s"] for e in ex]),
            "n_rescaled": int(sum(e["factor"] > 1.0 for e in ex)),
            "commands_limited_by_driver": int(sum(r["execution"]["n_limited"] for r in rs)),
            "peak_rate_mm_s": _stats([e["peak_rate_before_mm_s"] for e in ex]),
            "sim_successes_unlimited_rate": int(sum(r["sim_unlimited_rate"]["success"] for r in rs)),
            "sim_successes": int(sum(r["sim"]["success"] for r in rs)),
            "video_successes": int(sum(r["video"]["success"] for r in rs)),
            "passed": int(sum(passed(r) for r in rs)),
            "disagreements": disagreements(rs),
            "refined_kept_sim": int(sum(refined_success(r) and r["sim"]["success"] for r in rs)),
            "refined_kept_video": int(sum(refined_success(r) and r["video"]["success"] for r in rs)),
            "refined_kept": int(sum(refined_success(r) and passed(r) for r in rs)),
            "flagged": [r["trial_id"] for r in rs if refined_success(r) and not r["sim"]["success"]],
            "failed_in_refinement": [r["trial_id"] for r in rs if not refined_success(r)],
            "obstacle_trials": int(sum(bool(r["obstacle"] and r["obstacle"].get("placed")) for r in rs)),
        }
        if rs[0]["task"] == "throw":
            entry.update({
                "video_releases": int(sum(r["video"]["release_speed_mps"] is not None for r in rs)),
                "video_mean_direction_error_deg": _mean([r["video"]["direction_error_deg"] for r in rs]),
                "video_mean_release_speed_mps": _mean([r["video"]["release_speed_mps"] for r in rs]),
                "sim_releases": int(sum(r["sim"]["release_speed_mps"] is not None for r in rs)),
                "sim_mean_direction_error_deg": _mean([r["sim"]["direction_error_deg"] for r in rs]),
                "sim_mean_release_speed_mps": _mean([r["sim"]["release_speed_mps"] for r in rs]),
                "clip_video_successes": int(sum(r["clip"]["video"]["success"] for r in rs if "clip" in r)),
                "clip_sim_successes": int(sum(r["clip"]["sim_success"] for r in rs if "clip" in r)),
            })
        else:
            entry.update({"clip_video_successes": int(sum(r["clip"]["video"]["success"] for r in rs if "clip" in r)),
                          "clip_sim_successes": int(sum(r["clip"]["sim_success"] for r in rs if "clip" in r))})
        obst = [r["obstacle"] for r in rs if r["obstacle"] and r["obstacle"].get("placed")]
        if obst:
            entry["obstacle_rerefine_successes"] = int(sum(o["rerefine_success"] for o in obst))
        per[setting] = entry
    all_factors = [r["export"]["factor"] for r in results]
    return {
        "backend": "sim",
        "n_trials": len(results),
        "settings": per,
        "skipped_settings": dict(skipped),
        "rescale_factor": _stats(all_factors),
        "sim_successes": int(sum(r["sim"]["success"] for r in results)),
        "video_successes": int(sum(r["video"]["success"] for r in results)),
        "passed": int(sum(passed(r) for r in results)),
        "estimator_on_executions": _accuracy([r["truth"] for r in results]),
        "estimator_on_clips": _accuracy([r["clip"]["truth"] for r in results if "clip" in r]),
    }


def _f(value, fmt="{:.2f}") -> str:
    return "n/a" if value is None else fmt.format(value)


def _nn(k: int, n: int) -> str:
    return f"{k}/{n} ({100.0 * k / n:.0f} %)" if n else "n/a"


def _stat(s: Optional[dict], fmt="{:.2f}") -> str:
    if not s:
        return "n/a"
    return f"{fmt.format(s['median'])} (range {fmt.format(s['min'])}-{fmt.format(s['max'])})"


def _video_links(result: Mapping[str, Any], video_dir: str) -> str:
    """Markdown links to a trial's videos that stayed on disk (``execution.video``, ``clip.file``)."""
    files = [("execution", result["execution"].get("video")), ("clip", (result.get("clip") or {}).get("file"))]
    links = [f"[{name}]({video_dir}/{path})" for name, path in files if path]
    return ", ".join(links) or "not kept"


def hardware_report(metrics: Mapping[str, Any], results: Sequence[dict], hw_summary: Mapping[str, Any],
                    video_dir: str, real: Optional[Mapping[str, Any]] = None) -> str:
    """The markdown report: the paper's hardware table beside ours, export, re-verification, estimator accuracy.

    hw_summary: the hardware settings worth stating (rate, limit, camera,
    counts, videos kept per setting); video_dir: the trials' run directory
    relative to the report (the links to the videos that stayed); real:
    optional evaluations of supplied real-run videos ({trial_id: evaluation dict}).
    """
    S = metrics["settings"]
    lines = ["# Hardware validation: whole-body grasping and pick-and-throw", ""]
    source = "a supplied real run (video evaluation)" if real else "the simulated twin"
    kept = "successful " if hw_summary["successful_only"] else ""
    lines += [
        f"**Our numbers come from {source}**: the MuJoCo digital twin executes the exported 100 Hz command files "
        "(tendon displacement rate limited to "
        f"{hw_summary['max_rate_mm_s']:g} mm/s, profiles stretched in time where needed), its overhead camera "
        "films the execution over a cutting-mat grid, and success, release speed and direction error are "
        "measured from that video (`spirob-olr hardware evaluate`); a trial passes only where the simulator's "
        "test on the executed file says success too. No physical robot was run"
        + (" for the twin columns; the real-run column evaluates the supplied videos." if real else ".")
        + " The paper's numbers are from its physical SpiRob.", "",
        f"Trials: the first {hw_summary['n_grasp']} {kept}refined grasp records and {hw_summary['n_throw']} per "
        f"throw direction, where that many exist (the paper: 50 grasps, 10 throws per direction). Camera "
        f"{hw_summary['camera']}.", ""]
    if metrics["skipped_settings"]:
        lines += ["Skipped settings (no refined records): "
                  + ", ".join(f"`{k}` ({v})" for k, v in metrics["skipped_settings"].items()), ""]

    lines += ["## (a) Whole-body grasping", "",
              "| | success n/N |", "| --- | --- |"]
    g = S.get("grasp")
    if g:
        lines += [f"| ours, passed: the simulator's test and the twin video succeed | {_nn(g['passed'], g['n'])} |",
                  f"| ours, twin video | {_nn(g['video_successes'], g['n'])} |",
                  f"| ours, simulator's test on the executed file | {_nn(g['sim_successes'], g['n'])} |"]
    else:
        lines += ["| ours | not run (no grasp records) |"]
    if real and "grasp" in real:
        lines += [f"| ours, real run (video) | {_nn(real['grasp']['successes'], real['grasp']['n'])} |"]
    lines += [f"| paper (hardware) | {_nn(PAPER_HARDWARE['grasp']['successes'], PAPER_HARDWARE['grasp']['n'])} |", ""]
    if g and g.get("obstacle_trials"):
        lines += [f"{g['obstacle_trials']} of the {g['n']} grasps had an extra stationary cylinder beside the "
                  f"target; their p was re-refined with it in place "
                  f"({g.get('obstacle_rerefine_successes', 0)} re-refined to a success).", ""]

    lines += ["## (b) Pick-and-throw", "",
              "| trial | target direction | direction error (deg) | release speed (m/s) | success n/N | source |",
              "| --- | --- | --- | --- | --- | --- |"]
    for setting, paper in PAPER_HARDWARE.items():
        if setting == "grasp":
            continue
        t = S.get(setting)
        label = f"Trial {paper['trial']}"
        if t:
            lines.append(f"| {label} | {paper['direction_deg']:.0f} deg | "
                         f"{_f(t['video_mean_direction_error_deg'], '{:.1f}')} | "
                         f"{_f(t['video_mean_release_speed_mps'], '{:.3f}')} | {_nn(t['video_successes'], t['n'])} | "
                         f"ours, twin video ({t['video_releases']}/{t['n']} releases seen) |")
            lines.append(f"| | | {_f(t['sim_mean_direction_error_deg'], '{:.1f}')} | "
                         f"{_f(t['sim_mean_release_speed_mps'], '{:.3f}')} | {_nn(t['sim_successes'], t['n'])} | "
                         f"ours, simulator on the executed file ({t['sim_releases']}/{t['n']} releases) |")
            lines.append(f"| | | | | {_nn(t['passed'], t['n'])} | ours, passed: simulator and video both succeed |")
        else:
            lines.append(f"| {label} | {paper['direction_deg']:.0f} deg | n/a | n/a | n/a | ours: not run |")
        lines.append(f"| | | {paper['direction_error_deg']:.1f} | {paper['release_speed_mps']:.3f} | "
                     f"{_nn(paper['successes'], paper['n'])} | paper (hardware) |")
    lines += ["", "Direction errors and speeds are means over the trials with a release (the paper averages its "
              "ten executions per direction).", ""]

    lines += ["## Refined successes the executed file keeps", "",
              "Of the trials whose p succeeds as the refinement simulated it, the share that still succeeds when "
              "the exported file is executed on the twin.", "",
              "| setting | refined successes | kept: simulator's test on the file | kept: video | kept: both |",
              "| --- | --- | --- | --- | --- |"]
    for setting, t in S.items():
        lines.append(f"| {setting} | {t['refined_successes']}/{t['n']} | "
                     f"{_nn(t['refined_kept_sim'], t['refined_successes'])} | "
                     f"{_nn(t['refined_kept_video'], t['refined_successes'])} | "
                     f"{_nn(t['refined_kept'], t['refined_successes'])} |")
    lines.append("")

    lines += ["## Export: 100 Hz, rate limit, temporal rescaling", "",
              f"Every profile is sampled at {hw_summary['rate_hz']:g} Hz and stretched in time by the smallest factor "
              f"that keeps both cables within {hw_summary['max_rate_mm_s']:g} mm/s (stroke "
              f"{hw_summary['stroke_mm']:g} mm, displacement = u x stroke); a lead-in ramps the cables from slack to "
              f"the profile's first value at the limit and holds it {hw_summary['settle_s']:g} s.", "",
              "| setting | trials | peak cable rate mm/s | factor | file duration s | "
              "simulator success: refined -> 100 Hz, no limit -> executed file |",
              "| --- | --- | --- | --- | --- | --- |"]
    for setting, t in S.items():
        lines.append(f"| {setting} | {t['n']} | {_stat(t['peak_rate_mm_s'], '{:.0f}')} | "
                     f"{_stat(t['rescale_factor'])} | {_stat(t['duration_s'], '{:.1f}')} | "
                     f"{t['refined_successes']}/{t['n']} -> "
                     f"{t['sim_successes_unlimited_rate']}/{t['n']} -> "
                     f"{t['sim_successes']}/{t['n']} |")
    lines += ["", "Medians with ranges. The middle column replays each p at 100 Hz (zero-order hold) on ideal "
              "motors, without the limit: the step from it to the executed file is what the rate limit (stretch "
              "and lead-in) costs."]
    if hw_summary.get("motor_rate_limit_mm_s") is not None:
        n_stretched = sum(t["n_rescaled"] for t in S.values())
        lines += ["", f"The optimizer simulated these motors ({hw_summary['motor_command_rate_hz']:g} Hz hold, "
                      f"{hw_summary['motor_rate_limit_mm_s']:g} mm/s, `actuation.motor`), so it refined what they "
                      f"execute: {n_stretched} of {metrics['n_trials']} profiles needed a stretch (the stage "
                      "checks that none does), and the executed file differs from the refined rollout only by the "
                      "lead-in from slack and the settling hold: each sample is where the motors are one command "
                      f"period ({1000 / hw_summary['rate_hz']:g} ms) later, which they reach at the next tick along "
                      "the path the optimizer simulated."]
    flagged = [x for t in S.values() for x in t["flagged"]]
    unrefined = [x for t in S.values() for x in t["failed_in_refinement"]]
    lines += ["", "Re-verification replays each file as the motors execute it (zero-order hold at 100 Hz, from "
              "slack, over the whole stretched duration) with the pipeline's own success tests. "
              + (f"Flagged (the refined rollout succeeds, the executed file fails): "
                 f"{', '.join(f'`{x}`' for x in flagged)}." if flagged else "No trial fails after export.")
              + (f" Not export failures: {', '.join(f'`{x}`' for x in unrefined)} fail in the refined rollout "
                 "already (the p as the refinement simulated it, obstacle included)." if unrefined else ""), ""]

    lines += ["## Video evaluation against the twin's ground truth", "",
              "Calibration from the mat grid (OpenCV, lattice fit), object tracking (colour blob, parallax "
              "corrected), release = the start of the object's final free slide, worked back from where it comes "
              "to rest (per-axis friction fit; the twin's table friction bounds the deceleration), release velocity "
              "= the slide's velocity there. Executions: the exported trials as filmed at "
              f"{hw_summary['execution_fps']:g} fps and for {hw_summary['post_roll_s']:g} s after the file's last "
              "command, the motors holding it (the simulator's verdict is the file's); clips: the unscaled refined "
              f"rollouts at {hw_summary['fps']:g} fps (fast releases).", "",
              "| | executions | clips |", "| --- | --- | --- |"]
    ea, ca = metrics["estimator_on_executions"], metrics["estimator_on_clips"]

    def acc_row(label, key, fmt="{:.2f}", field="mean"):
        def cell(a):
            v = a.get(key)
            return "n/a" if not v else f"{fmt.format(v[field])} (max {fmt.format(v['max'])}, n={v['n']})"
        return f"| {label} | {cell(ea)} | {cell(ca)} |"

    def track(a):
        t = a.get("tracking_error_mm")
        return "n/a" if not t else f"mean {t['mean']:.2f}, max {t['max']:.2f} ({t['n_frames']} frames)"

    lines += [f"| tracking error (mm) | {track(ea)} | {track(ca)} |",
              f"| releases seen: video / simulator | {ea['releases_video']}/{ea['releases_sim']} | "
              f"{ca['releases_video']}/{ca['releases_sim']} |",
              acc_row("release velocity error (m/s)", "velocity_error_mps", "{:.3f}"),
              acc_row("relative speed error", "relative_speed_error", "{:.3f}"),
              acc_row("velocity direction error (deg)", "velocity_angle_deg", "{:.2f}"),
              acc_row("|direction error video - sim| (deg)", "direction_error_diff_deg", "{:.2f}"),
              acc_row("|release time error| (s)", "release_time_error_s", "{:.3f}"),
              f"| verdict agrees with the simulator | {ea['verdict_agreement']['agree']}/"
              f"{ea['verdict_agreement']['n']} | {ca['verdict_agreement']['agree']}/{ca['verdict_agreement']['n']} |",
              ""]

    # a trial counts as passed only where both verdicts say success; the ones that differ are listed
    dis = [d for t in S.values() for d in t["disagreements"]]
    lines += ["## Where the simulator's test and the video disagree", "",
              f"A trial counts as passed only where the simulator's test on the executed file and the twin video "
              f"both say success: {metrics['passed']}/{metrics['n_trials']} trials.", ""]
    if dis:
        lines += ["| trial | simulator's test | video | note |", "| --- | --- | --- | --- |"]
        for d in dis:
            why = (f"video: {d['video_reason']}" if not d["video"] else
                   "simulator: passes at the engine timestep, fails the finer re-check" if d.get("sim_coarse")
                   else "simulator: fails at the engine timestep already")
            lines.append(f"| {d['trial_id']} | {'success' if d['sim'] else 'FAIL'} | "
                         f"{'success' if d['video'] else 'fail'} | {why} |")
    else:
        lines += ["The two agree on every trial."]
    lines.append("")

    lines += ["## Trials", "",
              f"Every execution and clip was filmed and evaluated; the videos of the first "
              f"{hw_summary['videos_kept_per_setting']} trials of each setting stay on disk "
              "(`hardware.video.keep_per_setting`), the others' were deleted after evaluation.", "",
              "| trial | condition | factor | duration s | sim | video | video reason | videos |",
              "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    for r in results:
        c = r["condition"]
        cond = f"({c['object_x_m']:+.3f}, {c['object_z_m']:+.3f})" + (" + obstacle" if "obstacle" in c else "")
        sim = "success" if r["sim"]["success"] else "FAIL"
        vid = "success" if r["video"]["success"] else "fail"
        lines.append(f"| {r['trial_id']} | {cond} | {r['export']['factor']:.2f} | {r['export']['duration_s']:.1f} | "
                     f"{sim} | {vid} | {r['video']['reason']} | {_video_links(r, video_dir)} |")
    lines.append("")
    return "\n".join(lines)
