"""Offscreen rendering (MuJoCo, EGL) and the video evaluation checked against the simulator's ground truth.

Nothing here is skipped when rendering is unavailable: a missing EGL/OSMesa
is a failure with the install hint in the message.
"""

import dataclasses
import math
import os

import imageio.v2 as imageio
import numpy as np
import pytest

from spirob_olr.actuation import DEFAULT_BOUNDS, tendon_commands
from spirob_olr.conditions import TaskCondition
from spirob_olr.hardware.calibration import calibrate_grid
from spirob_olr.hardware.drivers import SimTwinDriver, VirtualClock
from spirob_olr.hardware.export import export_p
from spirob_olr.hardware.protocol import compare_to_truth
from spirob_olr.hardware.runner import execute_trial
from spirob_olr.hardware.spec import CameraSpec, ExportSpec, HardwareError, TrackerSpec
from spirob_olr.hardware.tracking import observe_frame
from spirob_olr.hardware.verify import reverify
from spirob_olr.hardware.video_eval import estimate_release, evaluate_frames, evaluate_video
from spirob_olr.objectives import find_release, release_direction_error_deg
from spirob_olr.pipeline.physics import PROBE_OBJECT, ramp_commands
from spirob_olr.problem import Problem
from spirob_olr.robot import SceneSpec
from spirob_olr.success import GraspSuccessSpec, grasp_success
from spirob_olr.viz.video import OffscreenRenderer, frame_indices, render_rollout, render_states, twin_model

CAM = CameraSpec()  # 320 x 320 px, 20 mm grid
TRACKER = TrackerSpec()
SIZE = CAM.width_px
FOCAL_PX = (SIZE / 2) / math.tan(math.radians(35.0 / 2))  # the MJCF overhead camera: fovy 35 deg
CAM_Y, CAM_Z = 1.3, 0.17  # its position above the robot plane (y) and over the table (z)


def pinhole_px(xz, height_above_plane=0.0):
    """Pixel (column, row) of world points (n, 2) at height y above the robot plane (pixel centres integer)."""
    xz = np.atleast_2d(xz)
    d = CAM_Y - height_above_plane
    return np.column_stack([(SIZE - 1) / 2 + FOCAL_PX * xz[:, 0] / d,
                            (SIZE - 1) / 2 + FOCAL_PX * (xz[:, 1] - CAM_Z) / d])


@pytest.fixture(scope="module")
def renderer(engine):
    with OffscreenRenderer(twin_model(engine.model, CAM.grid_spacing_m, CAM.grid_line_width_m), SIZE, SIZE) as r:
        yield r


def _qpos(engine, object_xz):
    q = np.zeros(engine.model.nq)
    adr = engine.model.jnt_qposadr[engine.model.joint("object_x").id]
    q[adr:adr + 2] = object_xz
    return q


def test_rendering_is_headless_egl(renderer):
    frame = renderer.render(np.zeros(renderer.model.nq))
    assert os.environ["MUJOCO_GL"] in ("egl", "osmesa")  # spirob_olr.viz.video defaults it to egl
    assert renderer.backend in ("egl", "osmesa")  # osmesa: the fallback where Mesa's EGL is missing
    assert frame.shape == (SIZE, SIZE, 3) and frame.dtype == np.uint8 and frame.std() > 5


def test_states_of_a_rollout_match_its_trajectory(engine):
    cmds = ramp_commands(engine, 0.2, 0.1, 1.0, 0.0)[None]
    traj, states = engine.run_with_states(cmds, PROBE_OBJECT)
    plain = engine.run(cmds, PROBE_OBJECT)
    np.testing.assert_array_equal(traj.tip, plain.tip)
    assert states.shape == (1, len(traj.times), engine.nstate)
    q = states[0][:, engine.qpos_slice]
    np.testing.assert_allclose(q[:, :engine.n_units], traj.joint_angle[0])  # the same time axis
    np.testing.assert_allclose(states[0, :, 0], traj.times, atol=1e-12)


def test_the_mat_grid_calibrates_to_the_camera_projection(renderer, engine):
    """The rendered grid, fitted by the calibration, gives the pinhole camera's scale and mapping."""
    cal = calibrate_grid(renderer.render(_qpos(engine, (1.0, 1.0))), CAM, TRACKER)
    table_px_per_m = FOCAL_PX / (CAM_Y + SceneSpec().design.thickness_m / 2)
    np.testing.assert_allclose(cal.px_per_m, table_px_per_m, rtol=2e-3)
    assert abs(cal.angle_deg) < 0.05
    pts = np.array([[0.0, 0.17], [0.15, 0.4], [-0.2, -0.05], [0.25, 0.0]])
    np.testing.assert_allclose(cal.to_pixels(pts, 0.0075), pinhole_px(pts), atol=0.3)  # table top: 7.5 mm below
    np.testing.assert_allclose(cal.to_world(pinhole_px(pts, 0.015), 0.0225), pts, atol=2e-4)  # a raised point


def test_a_frame_without_a_grid_is_refused():
    flat = np.full((SIZE, SIZE, 3), 120, np.uint8)
    with pytest.raises(HardwareError, match="grid"):
        calibrate_grid(flat, CAM, TRACKER)


def test_the_tracker_finds_the_object_within_a_millimetre(renderer, engine):
    cal = calibrate_grid(renderer.render(_qpos(engine, (1.0, 1.0))), CAM, TRACKER)
    for xz in [(0.2, 0.4), (-0.2, -0.05), (0.05, 0.25), (-0.15, 0.35)]:
        obs = observe_frame(renderer.render(_qpos(engine, xz)), TRACKER)
        est = cal.to_world(obs.object_px, TRACKER.object_height_m)[0]
        assert np.linalg.norm(est - xz) < 1e-3, (xz, est)


def test_render_rollout_writes_mp4_and_gif(engine, tmp_path):
    cmds = ramp_commands(engine, 0.3, 0.2, 1.0, 0.0)
    traj, path = render_rollout(engine, cmds, PROBE_OBJECT, tmp_path / "a.mp4", CAM, fps=50)
    reader = imageio.get_reader(path, format="FFMPEG")
    frames = [f for f in reader]
    assert reader.get_meta_data()["fps"] == pytest.approx(50)
    assert len(frames) == len(frame_indices(len(traj.times), engine.timestep, 50)) == 15
    assert frames[0].shape == (SIZE, SIZE, 3)
    # a frame that repeats the last would be merged in a GIF: the body must move in every frame. A ramp from 0
    # spends its first 2 s reeling in the slack (issue 35); a full pull from t = 0 starts the spool at the slack
    # point, and the body curls at once
    moving = np.tile([1.0, 0.0], (engine.nstep_for(0.3), 1))
    _, gif = render_rollout(engine, moving, PROBE_OBJECT, tmp_path / "a.gif", CAM, fps=10, size=(160, 160))
    assert len(imageio.mimread(gif)) == 3
    with pytest.raises(Exception, match="mp4 or .gif"):
        render_rollout(engine, cmds, PROBE_OBJECT, tmp_path / "a.avi", CAM)


# A verified throw90 success on the measured SpiRob (issue 35), found with `spirob-olr solve setting=throw90
# object.x=0.1526 object.z=0.0895` (CMA-ES, seed 0: verified after 289 rollouts at 2 ms and 0.5 ms). The spool
# servos cannot flick an object at 1.7 m/s as the old ideal motors did (no cable moves faster than 80 mm/s), so
# the strike of these tests is this throw: with ideal motors at the commands it releases the object at
# 0.30 m/s, 88 deg, at 2.11 s (2.61 s as an exported file, after its 0.5 s settle).
THROW90_XZ = (0.1526, 0.0895)
THROW90_HORIZON_S = 3.5
THROW90_P = np.array([
    0.6461042061866916, 2.6240796396160935, -1.4184603544087873, 1.469219380542662,
    -1.8777288559473324, -0.4021335194727793, 1.8062725409323663, 2.113477369265625,
    -0.15825072284322905, -3.427031930626035, 0.9762384653263265, -0.3033547383070737,
    2.0453439515578014, 0.3038943126352292, 0.7700278682451649, -1.7171672237143856,
    -0.08177341603324084, -1.1616620981962578, -0.3559078011934689, 0.9537109261156285,
    0.21009302322088752, 0.7202412252372656, 0.03386003523771142, 0.9934241957197585])


def _strike(engine, duration=3.0):
    """THROW90_P's commands at every step for ``duration`` s (of its 3.5 s horizon): released at 2.11 s."""
    t = np.arange(engine.nstep_for(duration)) * engine.timestep
    return tendon_commands(THROW90_P, t, THROW90_HORIZON_S)[0]


def test_the_release_velocity_from_the_video_matches_the_simulator(engine, tmp_path):
    """The throw released at 0.30 m/s, filmed at 100 fps: the video measures its velocity within 10 % and
    3 deg (measured: 4.5 %, 1.9 deg, the release 0.018 s early; the object tracked within 0.3 mm on average)."""
    traj, path = render_rollout(engine, _strike(engine), THROW90_XZ, tmp_path / "strike.mp4", CAM, fps=100)
    _, t_plus = find_release(traj.contact)
    v_sim = traj.object_vel[0, t_plus[0]]
    assert np.linalg.norm(v_sim) > 0.24  # the throw90 speed it was solved for
    direction = math.degrees(math.atan2(v_sim[1], v_sim[0]))
    cond = TaskCondition.throw(*THROW90_XZ, direction + 3.0, 0.24)  # 3 deg off: a success in both
    ev = evaluate_video(path, cond, CAM, TRACKER, GraspSuccessSpec(), 5.0, 0.015)
    assert ev.velocity_mps is not None
    v = np.asarray(ev.velocity_mps)
    assert np.linalg.norm(v - v_sim) < 0.1 * np.linalg.norm(v_sim)
    assert release_direction_error_deg(v[None], v_sim)[0] < 3.0
    # the free slide is fitted back to where the track leaves it: within a few frames of the separation
    assert abs(ev.release_time_s - traj.times[t_plus[0]]) < 0.03
    assert ev.success and ev.direction_error_deg == pytest.approx(3.0, abs=3.0)
    k = frame_indices(len(traj.times), engine.timestep, 100)
    err = np.linalg.norm(ev.object_xz - traj.object_pos[0, k], axis=1)
    assert np.nanmean(err) < 1e-3 and np.isfinite(err).mean() > 0.9
    slow = TaskCondition.throw(*THROW90_XZ, direction, 2 * np.linalg.norm(v_sim))  # faster than it went: fail
    assert not evaluate_video(path, slow, CAM, TRACKER, GraspSuccessSpec(), 5.0, 0.015).success


def _strike_file():
    """The throw as the exporter writes it for unlimited motors (factor 1, 0.5 s settle at its first command):
    times (401,) s, displacement (401, 2) mm of the 320 mm stroke. The twin releases it at 2.61 s."""
    trial = export_p(THROW90_P, THROW90_HORIZON_S, 320.0, ExportSpec(max_rate_mm_s=1e6))
    assert trial.factor == 1.0
    return trial.times_s, trial.displacement_mm


def _execute(engine, times, mm, object_xz, tmp_path, post_roll_s, fps):
    """The file executed on the twin (ideal motors, no rate limit) and filmed at ``fps`` with a post-roll."""
    cam = dataclasses.replace(CAM, post_roll_s=post_roll_s)
    driver = SimTwinDriver(engine, object_xz, 320.0, 1e6, 100.0, camera=cam,
                           video_path=tmp_path / f"post{post_roll_s:g}.mp4", video_fps=fps)
    return execute_trial(driver, times, mm, VirtualClock(), "t")[1]


def test_a_release_at_the_end_of_the_file_is_filmed_in_the_post_roll(engine, tmp_path):
    """A file that ends 0.02 s after the release (issue 20): filmed only while the file lasts, the object is
    still touching the robot in the last frame (25 fps); with the post-roll (the motors hold the last
    command) the video shows the slide and measures the simulator's release. The file's rollout, and so the
    simulator's verdict on it, is the same with and without the post-roll. The file is the exported throw90
    success (released at 0.31 m/s; measured with the post-roll: 2.3 % and 1.0 deg off, 0.024 s late, the
    object tracked within 0.23 mm median)."""
    xz = THROW90_XZ
    times, mm = _strike_file()
    driver = SimTwinDriver(engine, xz, 320.0, 1e6, 100.0)
    _, long = execute_trial(driver, times, mm, VirtualClock(), "t")
    _, t_plus = find_release(long.traj.contact)
    t_rel = long.traj.times[t_plus[0]]
    n = int(math.ceil((t_rel + 0.02) * 100))  # the rollout is causal: a shorter file releases at the same step
    v_sim = long.traj.object_vel[0, t_plus[0]]
    direction = math.degrees(math.atan2(v_sim[1], v_sim[0]))
    cond = TaskCondition.throw(*xz, direction, 0.24)
    judged = {}
    for post in (0.0, 1.0):
        twin = _execute(engine, times[:n], mm[:n], xz, tmp_path, post, 25.0)
        judged[post] = twin, evaluate_video(twin.video_path, cond, CAM, TRACKER, GraspSuccessSpec(), 5.0, 0.015,
                                            0.3 * 9.81, 0.5)
    (cut, ev_cut), (rolled, ev) = judged[0.0], judged[1.0]
    assert cut.post_roll is None and not ev_cut.success and "not filmed" in ev_cut.reason
    assert ev.success, ev.reason
    v = np.asarray(ev.velocity_mps)
    assert np.linalg.norm(v - v_sim) < 0.05 * np.linalg.norm(v_sim)
    assert release_direction_error_deg(v[None], v_sim)[0] < 2.0
    assert abs(ev.release_time_s - t_rel) < 0.04  # one frame
    for name in ("object_pos", "object_vel", "unit_contact", "tip", "commands"):
        np.testing.assert_array_equal(getattr(rolled.traj, name), getattr(cut.traj, name))
    assert len(rolled.states) == len(rolled.traj.times) + 500  # 1 s of 2 ms steps
    assert not rolled.post_roll.contact.any()  # the motors hold: the robot does not touch it again
    truth = compare_to_truth(ev, rolled.filmed(), engine.timestep, True, None)
    assert truth["release_found_sim"] and truth["tracking_error_mm"]["n_frames"] == ev.times_s.size
    assert truth["tracking_error_mm"]["median"] < 1.0 and truth["velocity_error_mps"] < 0.1


# The cage test of tests/test_success.py, whose thresholds were measured there on the measured SpiRob (issue 35):
# the full curl closes into a spiral whose eye (~90 mm) is wider than the 15 mm object, so it cages the object
# (coverage 181 deg, 0-1 units touching, moved at most 26 mm by the 0.1 N pushes) and no curl passes the default
# test (240 deg, 3 units, 15 mm). The curl's loop closes at ~3.9 s (the first 2 s reel in 160 mm of slack), so
# it is judged on a 5 s horizon. The video judge takes its coverage threshold (and near distance) from the spec;
# it has no push test, and its contact is the tracker's 4 mm gap.
CAGE = GraspSuccessSpec(min_coverage_deg=150.0, min_units_in_contact=0, max_push_displacement_m=0.05)
CURL_HORIZON_S = 5.0
FAR = (0.2, 0.3)  # out of the curl's reach


def test_a_grasp_stays_held_through_the_post_roll(engine, tmp_path):
    """The grasp judge looks at the video's last grasp_hold_s, all in the post-roll, and agrees with the
    simulator's verdict on the file. The probe curl as a 5 s file (0 -> 320 mm in 2 s) cages the object, and
    the motors hold the last command through the post-roll: the video still sees it held and enclosed
    (measured: gap -1.2 mm, i.e. touching in the image, robot pixels over 330 deg around it). The same file
    whose last command is slack lets go: the simulator's push test, holding that command, moves the object
    118 mm (> 50 mm), and in the post-roll the cables pay out and the loop opens (measured: the gap grows from
    30 to 35 mm over the hold window): the video judges no grasp either. Filmed without the post-roll, the
    hold window would be the file's last 0.3 s, still curled: the video would call it a grasp (measured)."""
    times = np.arange(int(CURL_HORIZON_S * 100)) / 100.0
    curl = np.column_stack([320.0 * np.clip(times / 2.0, 0, 1), 0 * times])  # the probe curl, as a file
    letting_go = curl.copy()
    letting_go[-1] = 0.0
    cond = TaskCondition.grasp(*PROBE_OBJECT)
    problem = Problem(engine=engine, condition=cond, bounds=DEFAULT_BOUNDS, horizon_s=CURL_HORIZON_S,
                      grasp_spec=CAGE, verify_timestep_divisor=2, motor=None)
    judged = []
    for name, mm in (("curl", curl), ("letting_go", letting_go)):
        (tmp_path / name).mkdir()
        twin = _execute(engine, times, mm, PROBE_OBJECT, tmp_path / name, 1.0, 10.0)
        ev = evaluate_video(twin.video_path, cond, CAM, TRACKER, CAGE, 5.0, 0.015)
        assert ev.times_s[-1] > times[-1] + 0.9
        judged.append((reverify(problem, times, mm, 320.0, traj=twin.traj)["success"], ev.success, ev.reason))
    assert judged[0] == (True, True, "ok")
    assert judged[1][:2] == (False, False) and "no contact" in judged[1][2]


def test_a_held_object_is_a_grasp_in_the_video_and_a_far_one_is_not(engine, renderer):
    """The full curl filmed at 20 fps: the video's verdict is the simulator's (the cage test on the same
    rollout). The caged object is a grasp in both (measured: 181 deg and 1 unit touching in the simulator;
    in the video touching, robot pixels over 336 deg around it); the object out of reach is in neither (the
    video: no contact)."""
    cmds = ramp_commands(engine, CURL_HORIZON_S, 2.0, 1.0, 0.0)[None]
    verdicts = []
    for xz in (PROBE_OBJECT, FAR):
        traj, states = engine.run_with_states(cmds, xz)
        k = frame_indices(states.shape[1], engine.timestep, 20)
        frames = (renderer.render(states[0, i, engine.qpos_slice]) for i in k)
        ev = evaluate_frames(frames, 20.0, TaskCondition.grasp(*xz), CAM, TRACKER, CAGE, 5.0, 0.015)
        verdicts.append((bool(grasp_success(engine, traj, CAGE)[0]), ev.success, ev.reason))
    assert verdicts[0] == (True, True, "ok")
    assert verdicts[1][:2] == (False, False) and "no contact" in verdicts[1][2]


def test_render_states_checks_its_input(engine, tmp_path):
    with pytest.raises(Exception, match="states must have shape"):
        render_states(engine, np.zeros((3, 2)), tmp_path / "x.mp4", CAM)


def test_cli_render_writes_a_video(tmp_path):
    from spirob_olr.cli import main

    out = tmp_path / "clip.gif"
    assert main(["render", "--constant", "1", "0", "--horizon", "0.2", "--fps", "20", "--out", str(out)]) == 0
    assert len(imageio.mimread(out)) == 4


# --- the throw estimate on synthetic tracks: a push, then the twin's free slide (per-axis friction) ----------

MU_G, DAMPING = 0.3 * 9.81, 0.5  # the default object: table_friction 0.3, damping 0.01 N s/m on 0.02 kg


def _slide_track(v_rel, fps, t_rel=1.0137, push_s=0.3, duration=2.0, noise_m=3e-4, trailing=True, seed=0):
    """(times, xz, found, contact, truth release velocity): the robot drives the object at a constant
    acceleration up to ``v_rel`` at ``t_rel``, then it slides free (each axis: dv/dt = -mu g sgn v - b v, a
    fine Euler integration) and rests; tracked at ``fps`` with Gaussian noise. ``trailing``: the robot stays
    within the contact tolerance during the whole slide (what the twin's videos show)."""
    dt = 1e-4
    t = np.arange(0.0, duration, dt)
    v_rel = np.asarray(v_rel, dtype=float)
    x, v = np.array([0.05, 0.2]), np.zeros(2)
    pos = np.empty((t.size, 2))
    for k, tk in enumerate(t):
        pos[k] = x
        if tk < t_rel - push_s:
            v = np.zeros(2)
        elif tk < t_rel:
            v = v_rel * (tk - (t_rel - push_s)) / push_s
        else:
            a = -MU_G * np.sign(v) - DAMPING * v
            v_new = v + a * dt
            v = np.where(np.sign(v_new) != np.sign(v), 0.0, v_new)
        x = x + v * dt
    times = np.arange(int(duration * fps)) / fps
    k = np.minimum(np.rint(times / dt).astype(int), t.size - 1)
    xz = pos[k] + np.random.default_rng(seed).normal(0.0, noise_m, (times.size, 2))
    moving = np.concatenate([[False], np.linalg.norm(np.diff(pos[k], axis=0), axis=1) > 1e-6])
    contact = (times >= t_rel - push_s) & ((times < t_rel) | (trailing & moving))
    return times, xz, np.ones(times.size, bool), contact, v_rel


@pytest.mark.parametrize("fps", [25.0, 100.0])
@pytest.mark.parametrize("v_rel", [(0.0, 0.45), (-0.2, 0.2), (0.35, 0.35), (0.02, 0.25)])
@pytest.mark.parametrize("seed", [0, 1])
def test_the_release_velocity_of_a_free_slide_is_estimated(fps, v_rel, seed):
    """Slow releases (0.25-0.5 m/s: slides of 10-35 mm that stop within 2-4 frames at 25 fps) with the robot
    trailing within the contact tolerance, the table's deceleration given. The estimate runs high (the slide is
    extended back into the last pushed frame or two: +15 to +40 % here), never low by more than 10 %:
    speed within [0.9, 1.45] x the truth, direction within 10 deg (25 fps) / 4 deg (100 fps), release time
    within 0.08 s (early: up to 7 frames at 100 fps for the slowest slides, where the push and the slide
    differ by less than the tracking tolerance)."""
    t_rel = 1.0137 + 0.013 * seed
    times, xz, found, contact, v_true = _slide_track(v_rel, fps, t_rel=t_rel, seed=seed)
    est, why = estimate_release(times, xz, found, contact, TRACKER, MU_G, DAMPING)
    assert why == "ok", why
    ratio = np.linalg.norm(est.velocity_mps) / np.linalg.norm(v_true)
    assert 0.9 <= ratio <= 1.45, (est.velocity_mps, v_true)
    assert release_direction_error_deg(est.velocity_mps[None], v_true)[0] < (10.0 if fps < 50 else 4.0)
    assert -0.08 <= est.release_time_s - t_rel <= 1.0 / fps
    assert est.deceleration_source == "given"


def test_the_deceleration_fitted_from_the_video_needs_enough_slide_frames():
    times, xz, found, contact, v_true = _slide_track((0.35, 0.35), 100.0)
    est, why = estimate_release(times, xz, found, contact, TRACKER)
    assert why == "ok" and est.deceleration_source == "video"
    assert 0.9 <= np.linalg.norm(est.velocity_mps) / np.linalg.norm(v_true) <= 1.45
    np.testing.assert_allclose(np.abs(est.deceleration_mps2), MU_G, rtol=0.25)
    times, xz, found, contact, _ = _slide_track((0.0, 0.25), 25.0)  # stops within two frames
    est, why = estimate_release(times, xz, found, contact, TRACKER)
    assert est is None and "too few" in why


def test_the_old_transition_rule_would_miss_a_trailed_slide_and_the_slide_fit_does_not():
    """The robot touches the object until it has stopped: no contact-to-free transition precedes the slide."""
    times, xz, found, contact, v_true = _slide_track((0.0, 0.3), 25.0)
    last = int(np.flatnonzero(contact)[-1])
    assert np.linalg.norm(xz[-1] - xz[last + 1]) < TRACKER.min_release_travel_m  # nothing slides after it
    est, why = estimate_release(times, xz, found, contact, TRACKER, MU_G, DAMPING)
    assert why == "ok" and abs(est.velocity_mps[1] - 0.3) < 0.075


def test_a_throw_the_video_cannot_show_is_a_stated_failure():
    times, xz, found, contact, _ = _slide_track((0.0, 0.4), 25.0)
    held = contact.copy()
    held[-1] = True  # in contact at the last frame: the release (if any) is after the video
    est, why = estimate_release(times, xz, found, held, TRACKER, MU_G, DAMPING)
    assert est is None and "not filmed" in why
    resting = np.repeat(xz[:1], times.size, axis=0)  # touched, never moved
    est, why = estimate_release(times, resting, found, contact, TRACKER, MU_G, DAMPING)
    assert est is None and "does not move" in why
    est, why = estimate_release(times, xz, found, np.zeros_like(contact), TRACKER, MU_G, DAMPING)
    assert est is None and "never in contact" in why
    lost = found.copy()
    lost[:int(np.flatnonzero(contact)[-1])] = False  # not tracked before the slide
    est, why = estimate_release(times, xz, lost, contact, TRACKER, MU_G, DAMPING)
    assert est is None and "not tracked" in why


def test_render_rolls_out_what_the_configured_motors_execute(tmp_path):
    """A full left pull from slack: through the motors the cable moves at most 80 mm/s (0.25 of the 320 mm stroke
    per second), as in every rollout of the pipeline; --ideal-motors jumps to the command at once."""
    import argparse
    from pathlib import Path

    from spirob_olr.cli import load_config
    from spirob_olr.config import problem_spec_from_cfg
    from spirob_olr.hardware.commands import render_commands
    from spirob_olr.sim import RolloutEngine

    cfg = load_config([], str(Path(__file__).resolve().parents[1] / "conf"))
    spec = problem_spec_from_cfg(cfg)
    engine = RolloutEngine(spec.scene, nthread=1)
    args = argparse.Namespace(record=None, p=None, trial=None, commands=None, constant=[1.0, 0.0], horizon=0.5,
                              object=None, obstacle=None, ideal_motors=False)
    limited, _, _ = render_commands(args, cfg, spec, engine)
    rate = cfg["actuation"]["motor"]["rate_limit_mm_s"] / cfg["robot"]["stroke_mm"]  # stroke fractions per s
    steps = np.abs(np.diff(limited[:, 0]))
    assert steps.max() <= rate * engine.timestep * (1 + 1e-9) and limited[-1, 0] < 0.7
    ideal, _, _ = render_commands(argparse.Namespace(**{**vars(args), "ideal_motors": True}), cfg, spec, engine)
    np.testing.assert_array_equal(ideal[:, 0], 1.0)
