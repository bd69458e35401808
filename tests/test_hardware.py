"""Hardware protocol: 100 Hz export with rate-limit rescaling, re-verification, drivers and the runner.

The Dynamixel backend is tested through dynamixel-sdk's real packet layer
against a fake protocol-2.0 servo pair on a pseudo-terminal (no motor is
attached here): the SDK opens the pty like a USB adapter, and the fake
parses every instruction packet, checks its CRC and answers with status
packets.
"""

import math
import os
import select
import threading
from pathlib import Path

import numpy as np
import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

from spirob_olr.actuation import DEFAULT_BOUNDS, tendon_commands
from spirob_olr.conditions import TaskCondition, overlaps_rest_pose
from spirob_olr.hardware.drivers import DriverError, DynamixelDriver, MotorDriver, SimTwinDriver, VirtualClock
from spirob_olr.hardware.export import (
    export_p,
    export_profile,
    peak_rate_mm_s,
    read_trial_csv,
    sample_rate_mm_s,
    write_trial_csv,
    zoh_commands,
)
from spirob_olr.hardware.runner import execute_trial
from spirob_olr.hardware.spec import (
    DynamixelSpec,
    ExportSpec,
    HardwareError,
    ObstaclePlan,
    TrialPlan,
    hardware_from_cfg,
)
from spirob_olr.hardware.trials import place_obstacle, select_trials
from spirob_olr.hardware.verify import reverify
from spirob_olr.pipeline.physics import PROBE_OBJECT, ramp_commands
from spirob_olr.problem import Problem
from spirob_olr.robot import SceneSpec
from spirob_olr.robot.design import DesignError
from spirob_olr.success import GraspSuccessSpec, grasp_success

STROKE = 320.0
SPEC = ExportSpec()  # 100 Hz, 80 mm/s, 20 fine samples per period, 0.5 s settle
T = 3.5


# ---------------------------------------------------------------- export

p_strategy = st.lists(st.floats(0.0, 1.0), min_size=24, max_size=24).map(
    lambda x: DEFAULT_BOUNDS.lower + np.array(x) * (DEFAULT_BOUNDS.upper - DEFAULT_BOUNDS.lower))


@settings(max_examples=30, deadline=None)
@given(p=p_strategy)
def test_export_never_exceeds_rate_or_stroke_and_keeps_the_normalized_profile(p):
    trial = export_p(p, T, STROKE, SPEC)
    mm = trial.displacement_mm
    assert sample_rate_mm_s(mm, SPEC.rate_hz) <= SPEC.max_rate_mm_s * (1 + 1e-9)
    assert mm.min() >= 0.0 and mm.max() <= STROKE
    # motors start from slack: the first command is within one step of it too
    assert mm[0].max() <= SPEC.max_rate_mm_s / SPEC.rate_hz + 1e-9
    np.testing.assert_allclose(np.diff(trial.times_s), 1.0 / SPEC.rate_hz)
    assert trial.factor >= 1.0
    # after the lead-in the file is p's profile on the stretched horizon, sample for sample
    start = int(round(trial.profile_start_s * SPEC.rate_hz))
    t = trial.times_s[start:] - trial.profile_start_s
    horizon = trial.factor * T
    expected = STROKE * tendon_commands(p, np.minimum(t, horizon), horizon)[0]
    np.testing.assert_allclose(mm[start:], expected, atol=1e-9)
    # the profile shape in normalized time is the original's
    s = np.minimum(t / horizon, 1.0)
    np.testing.assert_allclose(mm[start:], STROKE * tendon_commands(p, s * T, T)[0], atol=1e-9)


@settings(max_examples=30, deadline=None)
@given(p=p_strategy)
def test_the_factor_is_the_smallest_that_meets_the_limit(p):
    trial = export_p(p, T, STROKE, SPEC)
    if trial.factor > 1.0:
        def rate_at(f):  # fine-grid peak rate (mm/s) of the profile stretched to the horizon f T
            return peak_rate_mm_s(lambda s: STROKE * tendon_commands(p, s * T, T)[0], f * T, SPEC)
        assert rate_at(0.98 * trial.factor) > SPEC.max_rate_mm_s
        # f = peak / limit, raised slightly only where a 100 Hz sample pair straddles a peak the fine grid missed
        assert 1.0 <= trial.factor / (trial.peak_rate_before_mm_s / SPEC.max_rate_mm_s) < 1.01


@settings(max_examples=40, deadline=None)
@given(k=st.integers(1, 4), frac=st.floats(0.05, 0.95), phase=st.floats(0, 2 * math.pi),
       from_slack=st.booleans())
def test_a_profile_within_the_limit_is_unchanged(k, frac, phase, from_slack):
    """Sines with a peak rate below the limit: factor 1 and the profile's own 100 Hz samples."""
    amp = frac * SPEC.max_rate_mm_s * T / (2 * math.pi * k)  # peak rate 2 pi k A / T = frac * limit

    def profile(s):
        w = 2 * math.pi * k * np.asarray(s)
        y = amp * (1 - np.cos(w)) if from_slack else 100.0 + amp * np.sin(w + phase)
        return np.column_stack([y, 0.5 * y])

    trial = export_profile(profile, T, STROKE, SPEC)
    assert trial.factor == 1.0
    start = int(round(trial.profile_start_s * SPEC.rate_hz))
    own = profile(np.arange(int(T * SPEC.rate_hz) + 1) / (T * SPEC.rate_hz))
    np.testing.assert_allclose(trial.displacement_mm[start:], own, rtol=0, atol=1e-9)
    if from_slack:  # a profile that starts at slack needs no lead-in: the file is the profile
        assert start == 0 and trial.displacement_mm.shape == own.shape
    else:  # the lead-in from slack is within the limit, and the body rests at the first value before the profile
        lead = np.concatenate([np.zeros((1, 2)), trial.displacement_mm[:start + 1]])
        assert sample_rate_mm_s(lead, SPEC.rate_hz) <= SPEC.max_rate_mm_s + 1e-9
        np.testing.assert_array_equal(trial.displacement_mm[start - int(SPEC.settle_s * SPEC.rate_hz):start + 1],
                                      np.repeat(own[:1], int(SPEC.settle_s * SPEC.rate_hz) + 1, axis=0))


def test_a_ramp_is_stretched_by_its_rate_over_the_limit():
    """0 -> 320 mm in 1 s of a 3.5 s horizon is 320 mm/s: four times the limit."""
    trial = export_profile(lambda s: np.column_stack([STROKE * np.clip((s * T - 1.0), 0, 1), 0 * s]), T, STROKE,
                           SPEC)
    assert trial.factor == pytest.approx(4.0, rel=1e-6)
    assert trial.duration_s == pytest.approx(4 * T, abs=0.011)
    assert trial.profile_start_s == 0.0


def test_a_profile_outside_the_stroke_is_refused():
    with pytest.raises(HardwareError, match="leaves the stroke"):
        export_profile(lambda s: np.column_stack([400.0 * s, 0 * s]), T, STROKE, SPEC)


def test_csv_round_trip_keeps_the_limit(tmp_path):
    p = DEFAULT_BOUNDS.lower + 0.7 * (DEFAULT_BOUNDS.upper - DEFAULT_BOUNDS.lower)
    trial = export_p(p, T, STROKE, SPEC)
    t, mm = read_trial_csv(write_trial_csv(trial, tmp_path / "trial.csv"))
    np.testing.assert_allclose(mm, trial.displacement_mm, atol=1e-8)
    assert sample_rate_mm_s(mm, 100.0) <= SPEC.max_rate_mm_s + 1e-5
    (tmp_path / "bad.csv").write_text("t,u_L,u_R\n0,0,0\n")
    with pytest.raises(HardwareError, match="header"):
        read_trial_csv(tmp_path / "bad.csv")


def test_zero_order_hold_holds_each_command_for_its_period():
    times = np.arange(4) / 100.0
    mm = np.array([[0, 0], [32, 16], [64, 32], [96, 48]], dtype=float)
    u = zoh_commands(times, mm, STROKE, 0.002, duration_s=0.04)
    assert u.shape == (20, 2)
    np.testing.assert_allclose(u[:5], 0.0)
    np.testing.assert_allclose(u[5:10], [[0.1, 0.05]] * 5)  # step 5 is t = 0.01 s: the second command
    np.testing.assert_allclose(u[15:], [[0.3, 0.15]] * 5)


@pytest.mark.parametrize("bad, match", [({"export": {"max_rate_mm_s": -1}}, "max_rate_mm_s"),
                                        ({"camera": {"width_px": 300}}, "width_px"),
                                        ({"camera": {"post_roll_s": -0.5}}, "hardware.camera.post_roll_s"),
                                        ({"backend": "ros"}, "backend"),
                                        ({"dynamixel": {"ids": [1, 1]}}, "ids"),
                                        ({"tracker": {"fps": 3}}, "tracker.fps")])
def test_bad_hardware_settings_are_named(bad, match):
    hw = yaml.safe_load((Path(__file__).resolve().parents[1] / "params.yaml").read_text())["hardware"]
    for key, value in bad.items():
        hw[key] = {**hw[key], **value} if isinstance(value, dict) else value
    with pytest.raises(DesignError, match=match):
        hardware_from_cfg({"hardware": hw})


# ---------------------------------------------------------------- re-verification (physics)

def _problem(engine, condition, **kwargs):
    return Problem(engine=engine, condition=condition, bounds=DEFAULT_BOUNDS, **{"horizon_s": T, **kwargs},
                   verify_timestep_divisor=2, motor=None)


# The cage test of tests/test_success.py, whose thresholds were measured there on the measured SpiRob (issue 35):
# the full curl closes into a spiral whose eye (~90 mm) is wider than the 15 mm object, so it cages the object
# (coverage 181 deg, 0-1 units touching, moved at most 26 mm by the 0.1 N pushes) and no curl passes the default
# test (240 deg, 3 units, 15 mm). The curl's loop closes at ~3.9 s (the first 2 s reel in 160 mm of slack), so
# it is judged on a 5 s horizon.
CAGE = GraspSuccessSpec(min_coverage_deg=150.0, min_units_in_contact=0, max_push_displacement_m=0.05)
CURL_HORIZON_S = 5.0
FAR = (0.2, 0.3)  # out of the curl's reach


def test_a_slow_curl_still_grasps_after_rescaling(engine):
    """The probe curl (0 -> full left pull in 2 s of a 5 s horizon: 160 mm/s) stretched 2x to the 80 mm/s limit
    keeps the simulator's verdict: the caged object (the simulator's cage test on the unscaled curl) is still
    caged after the 10 s file (measured: 181 deg, the object ends within 0.03 mm of the unscaled curl's end),
    confirmed at the finer timestep; the object out of reach is held by neither."""
    curl = ramp_commands(engine, CURL_HORIZON_S, 2.0, 1.0, 0.0)[None]
    trial = export_profile(lambda s: np.column_stack([STROKE * np.clip(s * CURL_HORIZON_S / 2.0, 0, 1), 0 * s]),
                           CURL_HORIZON_S, STROKE, SPEC)
    assert trial.factor == pytest.approx(2.0, rel=1e-6)
    assert trial.duration_s == pytest.approx(2 * CURL_HORIZON_S, abs=0.011)  # the last command, within a period
    for xz, held in ((PROBE_OBJECT, True), (FAR, False)):
        assert grasp_success(engine, engine.run(curl, xz), CAGE)[0] == held  # the simulator, unscaled
        problem = _problem(engine, TaskCondition.grasp(*xz), horizon_s=CURL_HORIZON_S, grasp_spec=CAGE)
        out = reverify(problem, trial.times_s, trial.displacement_mm, STROKE)
        assert out["success"] == held, xz
        assert out["duration_s"] == pytest.approx(trial.times_s.size / SPEC.rate_hz)  # the whole file, replayed


# A verified throw90 success on the measured SpiRob (issue 35), found with `spirob-olr solve setting=throw90
# object.x=0.1526 object.z=0.0895` (CMA-ES, seed 0: verified after 289 rollouts at 2 ms and 0.5 ms).
THROW90_XZ = (0.1526, 0.0895)
THROW90_P = np.array([
    0.6461042061866916, 2.6240796396160935, -1.4184603544087873, 1.469219380542662,
    -1.8777288559473324, -0.4021335194727793, 1.8062725409323663, 2.113477369265625,
    -0.15825072284322905, -3.427031930626035, 0.9762384653263265, -0.3033547383070737,
    2.0453439515578014, 0.3038943126352292, 0.7700278682451649, -1.7171672237143856,
    -0.08177341603324084, -1.1616620981962578, -0.3559078011934689, 0.9537109261156285,
    0.21009302322088752, 0.7202412252372656, 0.03386003523771142, 0.9934241957197585])


def test_rescaling_a_strike_slows_the_release_and_is_flagged(engine):
    """A verified throw whose commands peak at 488 mm/s: exported unscaled (for motors without a limit) it
    still throws, since the spools (at most 80 mm/s, issue 35) still follow its reversal in time (measured:
    released at 0.31 m/s, 1.8 deg off). Stretched 6.1x to the 80 mm/s limit the reversal is quasi-static and
    the body only pushes the object along (measured: 3e-6 m/s at release): flagged, not hidden."""
    cond = TaskCondition.throw(*THROW90_XZ, 90.0, 0.24)
    fast = export_p(THROW90_P, T, STROKE, ExportSpec(max_rate_mm_s=1e6))
    slow = export_p(THROW90_P, T, STROKE, SPEC)
    assert fast.factor == 1.0 and slow.factor > 5.0
    assert slow.factor == pytest.approx(slow.peak_rate_before_mm_s / SPEC.max_rate_mm_s, rel=1e-2)
    problem = _problem(engine, cond)
    before = reverify(problem, fast.times_s, fast.displacement_mm, STROKE)
    after = reverify(problem, slow.times_s, slow.displacement_mm, STROKE)
    assert before["release_speed_mps"] > cond.v_min_mps and before["success"]
    assert not after["success"]  # flagged, not hidden
    assert after["release_speed_mps"] is None or after["release_speed_mps"] < 0.5 * before["release_speed_mps"]


# ---------------------------------------------------------------- trials and obstacles

def test_trials_take_the_first_successful_records_per_setting():
    grasp = [{"condition": TaskCondition.grasp(0.1 * i, 0.3).to_dict(), "p": [0.5] * 24, "success": i != 1}
             for i in range(4)]
    throw = [{"condition": TaskCondition.throw(0.0, 0.3, 90.0, 0.2).to_dict(), "p": [0.5] * 24, "success": True}]
    trials = select_trials({"grasp": grasp, "throw90": throw}, TrialPlan(n_grasp=2, n_throw_per_direction=3))
    assert [t.trial_id for t in trials] == ["grasp_00", "grasp_01", "throw90_00"]
    assert [t.condition.object_x_m for t in trials[:2]] == [0.0, pytest.approx(0.2)]  # record 1 failed
    with pytest.raises(HardwareError, match="24"):
        select_trials({"grasp": [{**grasp[0], "p": [0.5] * 3}]}, TrialPlan())


def test_the_obstacle_sits_beside_the_target_clear_of_robot_and_object():
    units = SceneSpec().design.units()
    plan = ObstaclePlan(clearance_m=0.05)
    for x, z in [(0.1, 0.3), (-0.15, 0.1), (0.0, 0.4), (0.05, 0.05)]:
        obs = place_obstacle(TaskCondition.grasp(x, z), plan, units, 0.015)
        assert obs is not None
        gap = math.hypot(obs.x_m - x, obs.z_m - z) - 0.015 - obs.radius_m
        assert gap == pytest.approx(0.05)
        assert not overlaps_rest_pose(units, obs.x_m, obs.z_m, obs.radius_m)


def _stage_module(name: str):
    """A module of ``stages/`` (one that arms no clean stop: not ``common`` or a stage script)."""
    import importlib
    import sys

    stages = str(Path(__file__).resolve().parents[1] / "stages")
    if stages not in sys.path:
        sys.path.insert(0, stages)
    return importlib.import_module(name)


def test_the_obstacle_rerefinements_are_checkpointed_and_reused(tmp_path, monkeypatch):
    """Real CMA-ES (2 rollouts): the first run writes one record per obstacle trial under run_dir/obstacle, a
    second run refines nothing and gives the trials the same obstacle outcome."""
    from spirob_olr.cli import load_config
    from spirob_olr.config import problem_spec_from_cfg
    from spirob_olr.pipeline.checks import check_config
    from spirob_olr.pipeline.jobs import refine_job

    obstacles = _stage_module("hardware_obstacles")
    root = Path(__file__).resolve().parents[1]
    cfg = check_config(load_config(["profile=smoke", "hardware.trials.n_grasp=3", "hardware.obstacle.fraction=0.34",
                                    "hardware.obstacle.budget=2", "parallel.n_jobs=1"], str(root / "conf")))
    spec = problem_spec_from_cfg(cfg)
    records = {"grasp": [{"condition": TaskCondition.grasp(x, z).to_dict(), "p": [0.5] * 24, "success": True}
                         for x, z in [(-0.04, 0.40), (0.1, 0.3), (-0.12, 0.15)]]}
    calls = []

    def counting_job(**kwargs):
        calls.append(kwargs["condition"])
        return refine_job(**kwargs)

    monkeypatch.setattr(obstacles, "refine_job", counting_job)
    first = obstacles.hardware_trials(cfg, spec, records, tmp_path)
    placed = [t for t in first if t.obstacle and t.obstacle["placed"]]
    assert len(calls) == 1 and [t.trial_id for t in placed] == ["grasp_02_obst"]
    saved = sorted(p.name for p in (tmp_path / obstacles.OBSTACLE_DIR).iterdir())
    assert saved == [f"{placed[0].condition.condition_id}.json"]
    assert placed[0].obstacle["evaluations"] <= 2

    again = obstacles.hardware_trials(cfg, spec, records, tmp_path)
    assert len(calls) == 1  # reused, not refined again
    assert [(t.trial_id, t.obstacle, t.p.tolist()) for t in again] == [(t.trial_id, t.obstacle, t.p.tolist())
                                                                        for t in first]


def test_the_hardware_run_dir_is_cleared_but_its_obstacle_records(tmp_path):
    obstacles = _stage_module("hardware_obstacles")
    (tmp_path / "grasp_00").mkdir()
    (tmp_path / "grasp_00" / "video.mp4").write_bytes(b"old")
    (tmp_path / "trials.json").write_text("[]")
    (tmp_path / obstacles.OBSTACLE_DIR).mkdir()
    (tmp_path / obstacles.OBSTACLE_DIR / "grasp_x_obst.json").write_text("{}")
    obstacles.clear_run_dir(tmp_path)
    assert [p.name for p in tmp_path.iterdir()] == [obstacles.OBSTACLE_DIR]
    assert (tmp_path / obstacles.OBSTACLE_DIR / "grasp_x_obst.json").is_file()
    obstacles.clear_run_dir(tmp_path / "missing")  # nothing there yet: nothing to do


def test_videos_beyond_keep_per_setting_are_evaluated_then_deleted_and_the_report_links_the_rest(tmp_path):
    """The same trial twice (index 0 keeps its videos, index 1 does not, keep_per_setting=1): the same
    evaluation, only the first's videos on disk, and the report links only those."""
    from spirob_olr.actuation import neutral_p
    from spirob_olr.cli import load_config
    from spirob_olr.config import problem_spec_from_cfg
    from spirob_olr.hardware.pipeline import hardware_summary, run_hardware_protocol
    from spirob_olr.hardware.report import hardware_report
    from spirob_olr.hardware.trials import Trial
    from spirob_olr.pipeline.checks import check_config

    root = Path(__file__).resolve().parents[1]
    # 25 fps, not 100: rendering the frames takes most of the time, and nothing asserted here depends on the rate
    cfg = check_config(load_config(["profile=smoke", "hardware.video.keep_per_setting=1", "hardware.n_jobs=1",
                                    "hardware.camera.fps=25", "hardware.camera.execution_fps=25"], str(root / "conf")))
    cond = TaskCondition.grasp(-0.04, 0.40)
    trials = [Trial(f"grasp_{i:02d}", "grasp", i, cond, neutral_p()) for i in range(2)]
    run_dir = tmp_path / "results" / "hardware"
    metrics, results, _ = run_hardware_protocol(cfg, problem_spec_from_cfg(cfg), trials, tmp_path / "export",
                                                run_dir, progress=lambda line: None)
    kept, dropped = run_dir / "grasp_00", run_dir / "grasp_01"
    assert {p.name for p in kept.glob("*.mp4")} == {"video.mp4", "clip.mp4"}
    assert not list(dropped.glob("*.mp4"))
    assert {p.name for p in dropped.iterdir()} == {"log.json", "evaluation.json", "clip_evaluation.json"}
    assert (kept / "evaluation.json").read_text() == (dropped / "evaluation.json").read_text()
    assert (kept / "clip_evaluation.json").read_text() == (dropped / "clip_evaluation.json").read_text()
    assert (results[0]["execution"]["video"], results[0]["clip"]["file"]) == ("grasp_00/video.mp4", "grasp_00/clip.mp4")
    assert results[1]["execution"]["video"] is None and results[1]["clip"]["file"] is None

    def evaluated(r):  # the verdicts, estimates and their comparison with the twin; not the file names
        return [r["video"], r["truth"], r["sim"], r["sim_unlimited_rate"], {**r["clip"], "file": None}]

    assert evaluated(results[0]) == evaluated(results[1])  # nothing but the files depends on the key
    report = hardware_report(metrics, results, hardware_summary(cfg), "../results/hardware")
    assert "[execution](../results/hardware/grasp_00/video.mp4)" in report
    assert "[clip](../results/hardware/grasp_00/clip.mp4)" in report
    assert "grasp_01/video.mp4" not in report and "grasp_01/clip.mp4" not in report
    with pytest.raises(DesignError, match="hardware.video.keep_per_setting"):
        hardware_from_cfg({"hardware": {**cfg["hardware"], "video": {"keep_per_setting": -1}}})


def _grasp_result(trial_id: str, refined: bool, file: bool, rerefined=None) -> dict:
    """A minimal per-trial result of the stage: the refined rollout's verdict (the clip's) and the file's."""
    obstacle = None if rerefined is None else {"placed": True, "rerefine_success": rerefined}
    condition = {"object_x_m": 0.05, "object_z_m": 0.2, **({"obstacle": {}} if obstacle else {})}
    truth = {"tracking_error_mm": None, "verdict_agrees": True}
    return {"trial_id": trial_id, "setting": "grasp", "task": "grasp", "condition": condition,
            "source": {"success": True}, "obstacle": obstacle,  # the source record: the obstacle-free one
            "export": {"factor": 1.0, "duration_s": 6.0, "peak_rate_before_mm_s": 80.0},
            "execution": {"n_limited": 0, "video": None}, "sim_unlimited_rate": {"success": False},
            "sim": {"success": file}, "video": {"success": True, "reason": "ok"}, "truth": truth,
            "clip": {"sim_success": refined, "video": {"success": True}, "truth": truth, "file": None}}


def test_the_report_counts_refined_successes_of_the_executed_p_and_flags_only_export_failures():
    """An obstacle grasp whose re-refinement found no success (its obstacle-free source record succeeded) fails
    before export: it is not counted as refined, nor flagged as failing after export."""
    from spirob_olr.hardware import report as hw_report

    results = [_grasp_result("grasp_00", True, False), _grasp_result("grasp_01", True, True),
               _grasp_result("grasp_02_obst", False, False, rerefined=False)]
    metrics = hw_report.summarize(results, ["grasp"], {})
    g = metrics["settings"]["grasp"]
    assert (g["refined_successes"], g["sim_successes"]) == (2, 1)
    assert g["flagged"] == ["grasp_00"] and g["failed_in_refinement"] == ["grasp_02_obst"]
    # kept: of the 2 refined successes; grasp_02_obst's video success is no refined success kept
    assert (g["refined_kept_sim"], g["refined_kept_video"]) == (1, 2)
    no_clip = {k: v for k, v in results[2].items() if k != "clip"}
    assert not hw_report.refined_success(no_clip)  # no clip: the re-refinement's verdict, not the source's
    summary = {"max_rate_mm_s": 80.0, "n_grasp": 3, "n_throw": 0, "successful_only": True, "camera": "320x320 px",
               "rate_hz": 100.0, "stroke_mm": 320.0, "settle_s": 0.5, "motor_rate_limit_mm_s": None,
               "execution_fps": 25.0, "post_roll_s": 1.0, "fps": 100.0, "videos_kept_per_setting": 0}
    report = hw_report.hardware_report(metrics, results, summary, "../results/hardware")
    assert "| 2/3 -> 0/3 -> 1/3 |" in report
    assert "Trials: the first 3 successful refined grasp records and 0 per throw direction, where" in report
    assert "| grasp | 2/3 | 1/2 (50 %) | 2/2 (100 %) |" in report
    flagged = next(line for line in report.splitlines() if "Flagged" in line)
    assert "`grasp_00`." in flagged and "`grasp_02_obst` fail in the refined rollout already" in flagged
    assert "`grasp_01`" not in flagged


def test_a_trial_passes_only_where_the_simulator_and_the_video_agree_and_the_report_lists_the_rest():
    """The video passing a grasp the simulator's test fails (grasp_00), and failing one it passes (grasp_02), are
    disagreements: neither counts as passed; only grasp_01, which both pass, does."""
    from spirob_olr.hardware import report as hw_report

    results = [_grasp_result("grasp_00", True, False), _grasp_result("grasp_01", True, True),
               _grasp_result("grasp_02", True, True), _grasp_result("grasp_03", True, False)]
    results[0]["sim"]["success_coarse"] = True  # passes at the engine timestep, fails the finer re-check
    results[2]["video"] = {"success": False, "reason": "object not held at the end (no contact)"}
    results[3]["video"] = {"success": False, "reason": "object not held at the end (no contact)"}  # both fail
    metrics = hw_report.summarize(results, ["grasp"], {})
    g = metrics["settings"]["grasp"]
    assert (g["sim_successes"], g["video_successes"], g["passed"], metrics["passed"]) == (2, 2, 1, 1)
    assert g["refined_kept"] == 1
    assert [(d["trial_id"], d["sim"], d["video"]) for d in g["disagreements"]] == [
        ("grasp_00", False, True), ("grasp_02", True, False)]
    summary = {"max_rate_mm_s": 80.0, "n_grasp": 4, "n_throw": 0, "successful_only": True, "camera": "320x320 px",
               "rate_hz": 100.0, "stroke_mm": 320.0, "settle_s": 0.5, "motor_rate_limit_mm_s": None,
               "execution_fps": 25.0, "post_roll_s": 1.0, "fps": 100.0, "videos_kept_per_setting": 0}
    report = hw_report.hardware_report(metrics, results, summary, "../results/hardware")
    assert "| ours, passed: the simulator's test and the twin video succeed | 1/4 (25 %) |" in report
    assert "| grasp | 4/4 | 2/4 (50 %) | 2/4 (50 %) | 1/4 (25 %) |" in report  # kept: sim, video, both
    assert "both say success: 1/4 trials." in report
    assert ("| grasp_00 | FAIL | success | simulator: passes at the engine timestep, fails the finer re-check |"
            in report)
    assert "| grasp_02 | success | fail | video: object not held at the end (no contact) |" in report
    assert "| grasp_01 |" not in report.split("## Where the simulator's test and the video disagree")[1].split(
        "## Trials")[0]
    assert "| grasp_03 | FAIL | fail |" not in report  # both fail: they agree


# ---------------------------------------------------------------- driver safety layer and runner

class RecordingDriver(MotorDriver):
    name = "recording"

    def __init__(self, fail_at=None, **kw):
        super().__init__(STROKE, 80.0, 100.0, **kw)
        self.written, self.fail_at, self.closed = [], fail_at, False

    def _open(self):
        pass

    def _write(self, command_mm):
        if self.fail_at is not None and len(self.written) == self.fail_at:
            self.fail_at = None
            raise DriverError("bus error")
        self.written.append(command_mm.copy())

    def _close(self):
        self.closed = True


def test_the_driver_enforces_stroke_and_rate_whatever_it_is_sent():
    d = RecordingDriver()
    d.open()
    sent, changed = d.send(500.0, -3.0)  # beyond the stroke, and a jump from slack
    assert changed and np.allclose(sent, [0.8, 0.0])  # 80 mm/s at 100 Hz: 0.8 mm per command
    for _ in range(1000):
        d.send(500.0, 0.0)
    assert d.last_mm[0] == pytest.approx(STROKE)
    assert np.abs(np.diff(np.array(d.written), axis=0)).max() <= 0.8 + 1e-12
    with pytest.raises(DriverError, match="finite"):
        d.send(float("nan"), 0.0)
    ramp = d.slack_ramp()
    assert ramp[-1].tolist() == [0.0, 0.0] and np.abs(np.diff(ramp, axis=0)).max() <= 0.8 + 1e-12


class InterruptingClock(VirtualClock):
    """Ctrl-C arrives while the runner waits for command ``at``."""

    def __init__(self, at_s):
        super().__init__()
        self.at_s = at_s

    def sleep_until(self, t_s):
        if self.at_s is not None and t_s >= self.at_s:
            self.at_s = None
            raise KeyboardInterrupt
        super().sleep_until(t_s)


def _ramp_file(n=200, top=120.0):
    times = np.arange(n) / 100.0
    y = np.minimum(np.arange(n) * 0.8, top)
    return times, np.column_stack([y, 0.5 * y])


@pytest.mark.parametrize("failure", ["ctrl-c", "device error"])
def test_an_interrupted_trial_returns_both_tendons_to_slack(failure):
    times, mm = _ramp_file()
    d = RecordingDriver(fail_at=150 if failure == "device error" else None)
    clock = InterruptingClock(1.5 if failure == "ctrl-c" else None)
    with pytest.raises(KeyboardInterrupt if failure == "ctrl-c" else DriverError):
        execute_trial(d, times, mm, clock, "t")
    written = np.array(d.written)
    assert written[-1].tolist() == [0.0, 0.0] and d.closed
    assert np.abs(np.diff(written, axis=0)).max() <= 0.8 + 1e-9  # the way down respects the rate limit too


def test_the_runner_logs_every_command_and_its_time():
    times, mm = _ramp_file(50)
    log, twin = execute_trial(RecordingDriver(), times, mm, VirtualClock(), "t")
    assert twin is None and log.completed and log.error is None and log.n_limited == 0
    np.testing.assert_allclose(log.planned_s, times)
    np.testing.assert_allclose(log.sent_s, times)
    np.testing.assert_allclose(log.sent_mm, mm)
    assert np.array(log.slack_mm)[-1].tolist() == [0.0, 0.0]
    with pytest.raises(DriverError, match="k / 100"):
        execute_trial(RecordingDriver(), times * 2, mm, VirtualClock(), "t")


def test_the_twin_executes_the_file_like_the_replay(engine):
    times, mm = _ramp_file(150, top=200.0)
    cond = TaskCondition.grasp(*PROBE_OBJECT)
    driver = SimTwinDriver(engine, PROBE_OBJECT, STROKE, 80.0, 100.0)
    log, twin = execute_trial(driver, times, mm, VirtualClock(), "t")
    replay = reverify(_problem(engine, cond), times, mm, STROKE)
    direct = reverify(_problem(engine, cond), times, mm, STROKE, traj=twin.traj)
    assert direct == replay
    assert twin.traj.tip.shape[1] == 750  # 150 commands x 5 physics steps


def test_the_post_roll_is_only_filmed_the_verdict_is_the_files(engine, tmp_path):
    """With a post-roll the twin films on after the file, the motors holding its last command, but the
    rollout the verdict judges is the file's, bit for bit: the same re-verification with or without it, and
    as the file's replay. Slow motors (60 mm/s behind the 80 mm/s ramp), still moving when the file ends,
    keep going to its last command and hold it."""
    import dataclasses

    from spirob_olr.actuation import MotorSpec
    from spirob_olr.hardware.spec import CameraSpec

    times, mm = _ramp_file(150, top=200.0)
    motor = MotorSpec(command_rate_hz=100.0, rate_limit_mm_s=60.0, stroke_mm=STROKE, start_limit=1.0)
    problem = dataclasses.replace(_problem(engine, TaskCondition.grasp(*PROBE_OBJECT)), motor=motor)
    twins = {}
    for post in (0.0, 1.0):
        cam = CameraSpec(width_px=64, height_px=64, post_roll_s=post)
        driver = SimTwinDriver(engine, PROBE_OBJECT, STROKE, 80.0, 100.0, camera=cam,
                               video_path=tmp_path / f"post{post:g}.mp4", video_fps=10.0, motor=motor)
        log, twins[post] = execute_trial(driver, times, mm, VirtualClock(), "t")
        assert log.n_limited == 0
    cut, rolled = twins[0.0], twins[1.0]
    for f in dataclasses.fields(cut.traj):
        np.testing.assert_array_equal(getattr(rolled.traj, f.name), getattr(cut.traj, f.name))
    verdicts = [reverify(problem, times, mm, STROKE, traj=t.traj) for t in (cut, rolled)]
    assert verdicts[0] == verdicts[1] == reverify(problem, times, mm, STROKE)
    assert cut.post_roll is None and cut.states.shape[0] == 750
    assert rolled.states.shape[0] == rolled.commands.shape[0] == 750 + 500  # 1 s of 2 ms steps
    np.testing.assert_array_equal(rolled.commands[:750], cut.commands)
    last = mm[-1] / STROKE
    assert cut.commands[-1, 0] < last[0] - 0.05  # the left motor is behind when the file ends ...
    np.testing.assert_allclose(rolled.commands[-250:], np.tile(last, (250, 1)))  # ... then reach it and hold
    filmed = rolled.filmed()
    assert filmed.times.size == 1250 and not filmed.diverged.any()
    np.testing.assert_array_equal(filmed.tip[0, :750], cut.traj.tip[0])
    np.testing.assert_array_equal(filmed.tip[0, 750:], rolled.post_roll.tip[0])
    # the first post-roll sample continues the file's last one (2 ms on), not a jump
    assert np.linalg.norm(filmed.tip[0, 750] - filmed.tip[0, 749]) < 2e-3
    with pytest.raises(DriverError, match="post_roll_s"):
        SimTwinDriver(engine, PROBE_OBJECT, STROKE, 80.0, 100.0, post_roll_s=-1.0)
    assert SimTwinDriver(engine, PROBE_OBJECT, STROKE, 80.0, 100.0, post_roll_s=1.0).post_roll_s == 0.0  # no camera


# ---------------------------------------------------------------- Dynamixel through the SDK on a pty

def crc16(data: bytes) -> int:
    """CRC-16 of Dynamixel protocol 2.0 (polynomial 0x8005, MSB first, initial 0)."""
    crc = 0
    for byte in data:
        crc ^= byte << 8
        for _ in range(8):
            crc = ((crc << 1) ^ 0x8005) & 0xFFFF if crc & 0x8000 else (crc << 1) & 0xFFFF
    return crc


def _stuff(body: bytes) -> bytes:
    return body.replace(b"\xff\xff\xfd", b"\xff\xff\xfd\xfd")


class FakeDynamixelBus(threading.Thread):
    """Two X-series servos answering protocol 2.0 on the master side of a pty."""

    ADDR_TORQUE, ADDR_MODE, ADDR_GOAL, ADDR_PRESENT = 64, 11, 116, 132

    def __init__(self, ids=(1, 2), present=(1000, -500)):
        super().__init__(daemon=True)
        self.master, self.slave = os.openpty()
        self.port = os.ttyname(self.slave)
        self.tables = {i: bytearray(256) for i in ids}
        for i, pos in zip(ids, present, strict=True):
            self.tables[i][self.ADDR_PRESENT:self.ADDR_PRESENT + 4] = int(pos).to_bytes(4, "little", signed=True)
        self.goals = {i: [] for i in ids}
        self.torque_log, self.bad_crc, self._halt, self._buf = [], 0, threading.Event(), b""

    def _status(self, dxl_id, params=b"", error=0):
        body = bytes([dxl_id]) + (len(params) + 4).to_bytes(2, "little") + bytes([0x55, error]) + _stuff(params)
        packet = b"\xff\xff\xfd\x00" + body
        os.write(self.master, packet + crc16(packet).to_bytes(2, "little"))

    def _handle(self, dxl_id, inst, params):
        if inst == 0x83:  # SYNC WRITE (broadcast, no reply): addr, len, then (id, data) per servo
            addr, n = int.from_bytes(params[0:2], "little"), int.from_bytes(params[2:4], "little")
            for k in range(4, len(params), n + 1):
                self._write(params[k], addr, params[k + 1:k + 1 + n])
            return
        if dxl_id not in self.tables:
            return  # nobody home: the SDK times out
        if inst == 0x01:  # PING
            self._status(dxl_id, (1020).to_bytes(2, "little") + bytes([52]))
        elif inst == 0x02:  # READ
            addr, n = int.from_bytes(params[0:2], "little"), int.from_bytes(params[2:4], "little")
            self._status(dxl_id, bytes(self.tables[dxl_id][addr:addr + n]))
        elif inst == 0x03:  # WRITE
            self._write(dxl_id, int.from_bytes(params[0:2], "little"), params[2:])
            self._status(dxl_id)

    def _write(self, dxl_id, addr, data):
        table = self.tables[dxl_id]
        table[addr:addr + len(data)] = data
        if addr == self.ADDR_GOAL:
            goal = int.from_bytes(data, "little", signed=True)
            self.goals[dxl_id].append(goal)
            table[self.ADDR_PRESENT:self.ADDR_PRESENT + 4] = data  # an ideal servo reaches its goal
        if addr == self.ADDR_TORQUE:
            self.torque_log.append((dxl_id, data[0]))

    def run(self):
        while not self._halt.is_set():
            ready, _, _ = select.select([self.master], [], [], 0.01)
            if ready:
                self._buf += os.read(self.master, 4096)
            while True:
                start = self._buf.find(b"\xff\xff\xfd\x00")
                if start < 0 or len(self._buf) < start + 7:
                    break
                length = int.from_bytes(self._buf[start + 5:start + 7], "little")
                end = start + 7 + length
                if len(self._buf) < end:
                    break
                packet, self._buf = self._buf[start:end], self._buf[end:]
                if crc16(packet[:-2]) != int.from_bytes(packet[-2:], "little"):
                    self.bad_crc += 1
                    continue
                payload = packet[8:-2].replace(b"\xff\xff\xfd\xfd", b"\xff\xff\xfd")
                self._handle(packet[4], packet[7], payload)

    def close(self):
        self._halt.set()
        self.join(1.0)
        os.close(self.master)
        os.close(self.slave)


@pytest.fixture
def bus():
    b = FakeDynamixelBus()
    b.start()
    yield b
    b.close()


def test_dynamixel_driver_streams_goal_positions_through_the_sdk(bus):
    spec = DynamixelSpec(port=bus.port, baudrate=1_000_000, spool_radius_m=0.01, direction=(1, -1))
    driver = DynamixelDriver(spec, STROKE, 80.0, 100.0)
    times, mm = _ramp_file(40)
    mm[25, 0] = 300.0  # a spike the exporter would never send: the driver must not pass it on
    log, _ = execute_trial(driver, times, mm, VirtualClock(), "dxl")
    assert bus.bad_crc == 0 and log.completed
    zero = np.array([1000, -500])  # the positions read at open are slack
    ticks_per_mm = 4096 / (2 * math.pi * 10.0)
    sent = np.array(log.sent_mm)
    expected = zero + np.rint(np.array([1, -1]) * sent * ticks_per_mm).astype(int)
    np.testing.assert_array_equal(np.array(bus.goals[1][:40]), expected[:, 0])
    np.testing.assert_array_equal(np.array(bus.goals[2][:40]), expected[:, 1])
    assert log.n_limited == 1 and sent[25, 0] == pytest.approx(sent[24, 0] + 0.8)
    assert bus.goals[1][-1] == 1000 and bus.goals[2][-1] == -500  # back to slack
    assert bus.tables[1][FakeDynamixelBus.ADDR_MODE] == 4  # extended position mode
    assert bus.torque_log[-2:] == [(1, 0), (2, 0)]  # torque off at the end


def test_ctrl_c_on_the_dynamixel_ramps_the_servos_to_slack(bus):
    driver = DynamixelDriver(DynamixelSpec(port=bus.port), STROKE, 80.0, 100.0)
    times, mm = _ramp_file(100)
    with pytest.raises(KeyboardInterrupt):
        execute_trial(driver, times, mm, InterruptingClock(0.6), "dxl")
    assert bus.goals[1][-1] == 1000 and bus.goals[2][-1] == -500
    ticks_per_mm = 4096 / (2 * math.pi * 10.0)
    steps = np.abs(np.diff(np.array(bus.goals[1]))) / ticks_per_mm
    assert steps.max() <= 0.8 + 1.0 / ticks_per_mm  # mm per command, plus one tick of rounding


def test_dynamixel_errors_name_the_device(bus):
    with pytest.raises(DriverError, match="ping ID 7"):
        DynamixelDriver(DynamixelSpec(port=bus.port, ids=(7, 2)), STROKE, 80.0, 100.0).open()
    with pytest.raises(DriverError, match="cannot open the serial port"):
        DynamixelDriver(DynamixelSpec(port="/dev/does-not-exist"), STROKE, 80.0, 100.0).open()
    with pytest.raises(DriverError, match="extended position"):
        DynamixelDriver(DynamixelSpec(operating_mode=3), STROKE, 80.0, 100.0)


def test_dynamixel_dry_run_touches_no_port():
    driver = DynamixelDriver(DynamixelSpec(port="/dev/does-not-exist", zero_ticks=(10, 20)), STROKE, 80.0, 100.0,
                             dry_run=True)
    times, mm = _ramp_file(20)
    log, _ = execute_trial(driver, times, mm, VirtualClock(), "dry")
    assert log.dry_run and log.completed
    ticks = np.array(log.extra["ticks_sent"])
    assert ticks[0].tolist() == [10, 20] and ticks[-1].tolist() == [10, 20]
    assert ticks.shape[0] == len(log.sent_mm) + len(log.slack_mm)


def test_the_cli_twin_runs_the_pipelines_motors(tmp_path, monkeypatch):
    """`spirob-olr hardware run` on the twin simulates the motors the hardware stage does (actuation.motor)."""
    import spirob_olr.hardware.drivers as drivers
    from spirob_olr.cli import load_config, main
    from spirob_olr.config import motor_from_cfg

    seen = {}

    class Stop(Exception):
        pass

    def capture(*args, **kwargs):
        seen.update(kwargs)
        raise Stop

    monkeypatch.setattr(drivers, "SimTwinDriver", capture)
    root = Path(__file__).resolve().parents[1]
    manifest = root / "data" / "hardware" / "export" / "manifest.json"
    with pytest.raises(Stop):
        main(["hardware", "run", str(manifest), "--no-video", "--out", str(tmp_path)])
    assert seen["motor"] == motor_from_cfg(load_config([], str(root / "conf")))
    assert seen["motor"].rate_limit_mm_s == 80.0


def test_a_log_names_the_video_beside_it_relative_to_its_folder(tmp_path):
    """A committed log is the same in every checkout: no absolute path to a video in the trial's folder."""
    import json

    from spirob_olr.hardware.runner import ExecutionLog, write_log

    inside = write_log(ExecutionLog("t", "sim", False, 100.0, video_path=str(tmp_path / "t" / "video.mp4")),
                       tmp_path / "t" / "log.json")
    assert json.loads(inside.read_text())["video_path"] == "video.mp4"
    elsewhere = write_log(ExecutionLog("u", "sim", False, 100.0, video_path="/videos/u.mp4"),
                          tmp_path / "u" / "log.json")
    assert json.loads(elsewhere.read_text())["video_path"] == "/videos/u.mp4"
