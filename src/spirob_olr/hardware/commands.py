"""The ``spirob-olr hardware ...`` and ``spirob-olr render`` subcommands (registered by :mod:`spirob_olr.cli`).

Every command composes the Hydra config (``hardware`` section, e.g.
``hardware=dynamixel hardware.dynamixel.port=/dev/ttyUSB1``) and reads only
the files named on its command line.
"""

from __future__ import annotations

import json
import os
import sys
from pathlib import Path
from typing import Any, Optional

import numpy as np

os.environ.setdefault("MUJOCO_GL", "egl")  # headless rendering, before any mujoco rendering import here

__all__ = ["add_commands"]

RENDER_HELP = """Write an MP4 (or GIF, by the --out suffix) of one rollout from the overhead camera, headless.

Uses MuJoCo offscreen rendering with MUJOCO_GL=egl (Mesa's EGL; the default
when MUJOCO_GL is unset; osmesa is the fallback, or set MUJOCO_GL=osmesa).
`bash run.sh` installs Mesa's EGL when it is missing. The rollout comes from
a refinement record or solution.json (--record: its condition and p), a
parameter vector (--p), commands (--commands t,u_L,u_R CSV, --constant) or
an exported hardware file (--trial t_s,left_mm,right_mm CSV, zero-order hold).
Frame size, fps and the cutting-mat grid come from hardware.camera.
"""


def _load_p(value: str) -> np.ndarray:
    """p (24,) from comma-separated numbers, a .npy file or a JSON list / object with "p"."""
    path = Path(value)
    if path.is_file():
        if path.suffix == ".npy":
            p = np.load(path, allow_pickle=False)
        else:
            data = json.loads(path.read_text())
            p = data["p"] if isinstance(data, dict) else data
    else:
        try:
            p = [float(v) for v in value.split(",")]
        except ValueError:
            raise SystemExit(f"--p {value!r}: not a file and not comma-separated numbers") from None
    p = np.asarray(p, dtype=float).reshape(-1)
    if p.shape != (24,):
        raise SystemExit(f"--p: expected 24 numbers, got {p.size}")
    return p


def _record(path: str) -> dict:
    data = json.loads(Path(path).read_text())
    if not isinstance(data, dict) or "condition" not in data or "p" not in data:
        raise SystemExit(f"{path}: expected a record with 'condition' and 'p' (refinement record or solution.json)")
    return data


def _obstacle(values) -> Optional[Any]:
    from ..robot.mjcf import ObstacleSpec

    return None if values is None else ObstacleSpec(x_m=values[0], z_m=values[1], radius_m=values[2])


def render_commands(args, cfg, spec, engine) -> tuple[np.ndarray, tuple[float, float], Optional[Any]]:
    """What ``render`` rolls out: cable positions u (nstep, 2) at every physics step as the configured motors
    execute them (``--ideal-motors``: the commands themselves), the object start (m) and the obstacle."""
    from ..actuation import executed_commands
    from ..conditions import TaskCondition
    from .export import held_setpoints, read_trial_csv, zoh_commands

    motor = None if args.ideal_motors else spec.motor  # the motors every rollout of the pipeline simulates
    horizon = float(args.horizon if args.horizon is not None else cfg["horizon_s"])
    nstep = engine.nstep_for(horizon)
    obstacle = _obstacle(args.obstacle)
    object_xz = tuple(args.object) if args.object else (cfg["solve"]["x_m"], cfg["solve"]["z_m"])
    if args.record:
        rec = _record(args.record)
        cond = TaskCondition.from_dict(rec["condition"])
        obstacle = obstacle or cond.obstacle
        object_xz = (cond.object_x_m, cond.object_z_m)
        problem = spec.problem(engine, cond)
        commands = executed_commands(np.asarray(rec["p"], dtype=float)[None], problem.times, problem.horizon_s,
                                     spec.phase_width, motor)[0]
    elif args.p:
        commands = executed_commands(_load_p(args.p), np.arange(nstep) * engine.timestep, horizon, spec.phase_width,
                                     motor)[0]
    elif args.trial:
        t, mm = read_trial_csv(Path(args.trial))
        commands = zoh_commands(t, mm, float(engine.scene.design.stroke_mm), engine.timestep,
                                duration_s=len(t) * float(t[1] - t[0]) if len(t) > 1 else None, motor=motor)
    elif args.commands:
        table = np.loadtxt(args.commands, delimiter=",", skiprows=1, ndmin=2)
        if table.shape[1] != 3:
            raise SystemExit(f"{args.commands}: expected columns t,u_L,u_R, got {table.shape[1]}")
        commands = held_setpoints(table[:, 0], table[:, 1:], nstep, engine.timestep, motor)
    else:
        u = np.clip(np.asarray(args.constant, dtype=float), 0.0, 1.0)
        commands = held_setpoints(np.zeros(1), u[None], nstep, engine.timestep, motor)
    return commands, object_xz, obstacle


def cmd_render(args, cfg) -> int:
    from ..config import problem_spec_from_cfg
    from ..sim import RolloutEngine
    from ..viz import video
    from .spec import hardware_from_cfg

    hw, spec = hardware_from_cfg(cfg), problem_spec_from_cfg(cfg)
    engine = RolloutEngine(spec.scene, nthread=1)
    commands, object_xz, obstacle = render_commands(args, cfg, spec, engine)
    traj, path = video.render_rollout(engine, commands, object_xz, Path(args.out), hw.camera, obstacle=obstacle,
                                      fps=args.fps, size=args.size)
    n = len(video.frame_indices(len(traj.times), engine.timestep, args.fps or hw.camera.fps))
    print(f"wrote {path}: {n} frames, {traj.times[-1] + engine.timestep:.2f} s of simulation; "
          f"diverged: {bool(traj.diverged[0])}")
    return 1 if traj.diverged[0] else 0


def cmd_hw_export(args, cfg) -> int:
    from ..conditions import TaskCondition
    from .export import export_p, manifest_entry, write_manifest, write_trial_csv
    from .spec import hardware_from_cfg

    hw = hardware_from_cfg(cfg)
    out = Path(args.out)
    entries = []
    for i, path in enumerate(args.records):
        rec = _record(path)
        cond = TaskCondition.from_dict(rec["condition"])
        trial_id = f"trial_{i:02d}"
        meta = {"trial_id": trial_id, "condition": cond.to_dict(), "condition_id": cond.condition_id,
                "source": {"path": str(path), "success": rec.get("success")}, "p": list(map(float, rec["p"]))}
        trial = export_p(rec["p"], float(cfg["horizon_s"]), float(cfg["robot"]["stroke_mm"]), hw.export,
                         float(cfg["actuation"]["phase_width"]), meta)
        csv = write_trial_csv(trial, out / f"{trial_id}.csv")
        entries.append(manifest_entry(trial, trial_id, csv.name))
        print(f"{trial_id}: {cond.condition_id}: factor {trial.factor:.2f}, {trial.duration_s:.2f} s, "
              f"peak rate {trial.peak_rate_before_mm_s:.0f} -> {trial.peak_rate_mm_s:.1f} mm/s")
    write_manifest(entries, out / "manifest.json")
    print(f"wrote {len(entries)} trial file(s) and {out / 'manifest.json'}")
    return 0


def _manifest_trials(manifest: str, ids) -> list[dict]:
    from .export import read_manifest

    entries = read_manifest(Path(manifest))
    if ids:
        known = {e["trial_id"] for e in entries}
        unknown = sorted(set(ids) - known)
        if unknown:
            raise SystemExit(f"unknown trial id(s) {unknown}; the manifest has {sorted(known)}")
        entries = [e for e in entries if e["trial_id"] in ids]
    return entries


def cmd_hw_run(args, cfg) -> int:
    from ..conditions import TaskCondition
    from ..config import problem_spec_from_cfg
    from ..sim import RolloutEngine
    from .drivers import DynamixelDriver, RealClock, SimTwinDriver, VirtualClock
    from .export import read_trial_csv
    from .runner import execute_trial, write_log
    from .spec import hardware_from_cfg
    from .verify import reverify

    hw, spec = hardware_from_cfg(cfg), problem_spec_from_cfg(cfg)
    backend = args.backend or hw.backend
    dry_run = bool(args.dry_run or hw.dry_run)
    out = Path(args.out)
    stroke = float(cfg["robot"]["stroke_mm"])
    engine = RolloutEngine(spec.scene, nthread=int(cfg["parallel"]["nthread"])) if backend == "sim" else None
    status = 0
    for entry in _manifest_trials(args.manifest, args.trial):
        times, mm = read_trial_csv(Path(args.manifest).parent / entry["csv"])
        cond = TaskCondition.from_dict(entry["condition"])
        run_dir = out / entry["trial_id"]
        if backend == "sim":
            driver = SimTwinDriver(engine, (cond.object_x_m, cond.object_z_m), stroke, hw.export.max_rate_mm_s,
                                   hw.export.rate_hz, obstacle=cond.obstacle,
                                   camera=None if args.no_video else hw.camera, video_path=run_dir / "video.mp4",
                                   motor=spec.motor)  # the motors the pipeline's stage simulates
            clock = VirtualClock()
        else:
            driver = DynamixelDriver(hw.dynamixel, stroke, hw.export.max_rate_mm_s, hw.export.rate_hz, dry_run)
            clock = VirtualClock() if dry_run else RealClock()
        try:
            log, twin = execute_trial(driver, times, mm, clock, entry["trial_id"], video_path=args.video)
        except KeyboardInterrupt:
            print(f"{entry['trial_id']}: interrupted; both tendons returned to slack", file=sys.stderr)
            return 130
        write_log(log, run_dir / "log.json")
        line = (f"{entry['trial_id']}: {backend}{' (dry run)' if dry_run and backend != 'sim' else ''}, "
                f"{len(log.sent_mm)} commands, {log.n_limited} limited by the driver, log {run_dir / 'log.json'}")
        if twin is not None:
            sim = reverify(spec.problem(engine, cond), times, mm, stroke,
                           traj=twin.traj if log.n_limited == 0 else None)
            line += f"; simulator: {'success' if sim['success'] else 'FAIL'}"
            if twin.video_path:
                line += f"; video {twin.video_path}"
            status = status or (0 if sim["success"] else 2)
        print(line)
    return status


def cmd_hw_evaluate(args, cfg) -> int:
    from ..conditions import TaskCondition
    from ..config import problem_spec_from_cfg
    from ..jsonio import write_json_atomic
    from .spec import hardware_from_cfg
    from .video_eval import evaluate_video

    if args.manifest:
        if not args.trial:
            raise SystemExit("--manifest needs --trial ID")
        cond = TaskCondition.from_dict(_manifest_trials(args.manifest, [args.trial])[0]["condition"])
    elif args.record:
        cond = TaskCondition.from_dict(_record(args.record)["condition"])
    elif args.task == "grasp":
        cond = TaskCondition.grasp(0.0, 0.0)
    elif args.task == "throw":
        if args.direction_deg is None or args.v_min is None:
            raise SystemExit("--task throw needs --direction-deg and --v-min")
        cond = TaskCondition.throw(0.0, 0.0, args.direction_deg, args.v_min)
    else:
        raise SystemExit("say what the trial was: --manifest M --trial ID, --record R.json, or --task grasp|throw")
    hw, spec = hardware_from_cfg(cfg), problem_spec_from_cfg(cfg)
    ev = evaluate_video(Path(args.video), cond, hw.camera, hw.tracker, spec.grasp_spec, spec.max_direction_error_deg,
                        float(spec.scene.object.radius_m))
    result = ev.to_dict(tracks=args.tracks)
    if args.out:
        write_json_atomic(Path(args.out), result)
    if ev.task == "throw" and ev.velocity_mps is not None:
        detail = (f"release at {ev.release_time_s:.3f} s, v = ({ev.velocity_mps[0]:+.3f}, {ev.velocity_mps[1]:+.3f}) "
                  f"m/s, speed {ev.release_speed_mps:.3f} m/s, direction error {ev.direction_error_deg:.1f} deg")
    elif ev.task == "grasp":
        detail = f"enclosure {ev.coverage_deg:.0f} deg over the last {hw.tracker.grasp_hold_s} s"
    else:
        detail = "no release"
    print(f"{args.video}: {ev.task} {'success' if ev.success else 'failure'} ({ev.reason}); {detail}; "
          f"{ev.times_s.size} frames at {ev.fps:g} fps, {ev.calibration['px_per_m'][0]:.1f} px/m")
    return 0 if ev.success else 2


def add_commands(sub) -> None:
    """Register ``render`` and ``hardware {export, run, evaluate}`` on the CLI's subparsers."""
    import argparse

    p = sub.add_parser("render", help="MP4/GIF of a rollout, headless (MuJoCo offscreen, MUJOCO_GL=egl)",
                       description=RENDER_HELP, formatter_class=argparse.RawDescriptionHelpFormatter)
    src = p.add_mutually_exclusive_group()
    src.add_argument("--record", help="refinement record or solution.json (condition and p)")
    src.add_argument("--p", help="24 comma-separated numbers, a .npy or a JSON list / {'p': [...]}")
    src.add_argument("--commands", help="CSV with header and columns t,u_L,u_R (s, -, -), zero-order hold")
    src.add_argument("--trial", help="exported hardware file t_s,left_mm,right_mm (zero-order hold)")
    src.add_argument("--constant", nargs=2, type=float, metavar=("U_L", "U_R"), default=[1.0, 0.0])
    p.add_argument("--object", nargs=2, type=float, metavar=("X", "Z"), help="object start (m; default solve.*)")
    p.add_argument("--obstacle", nargs=3, type=float, metavar=("X", "Z", "R"), help="stationary cylinder (m)")
    p.add_argument("--horizon", type=float, help="seconds for --p, --commands, --constant (default horizon_s)")
    p.add_argument("--ideal-motors", action="store_true",
                   help="cables follow the commands exactly (no 100 Hz hold, no rate limit); default: the "
                        "configured motors (actuation.motor), as every rollout of the pipeline")
    p.add_argument("--fps", type=float, help="frame rate (default hardware.camera.fps)")
    p.add_argument("--size", nargs=2, type=int, metavar=("W", "H"), help="frame size in px (multiples of 16)")
    p.add_argument("--out", default="outputs/render/video.mp4", help=".mp4 or .gif")
    p.set_defaults(func=cmd_render)

    hw = sub.add_parser("hardware", help="hardware protocol: export, run (twin or Dynamixel), evaluate a video")
    hsub = hw.add_subparsers(dest="hardware_command", required=True)
    q = hsub.add_parser("export", help="records -> 100 Hz rate-limited tendon files (mm) + manifest.json")
    q.add_argument("records", nargs="+", help="refinement records / solution.json files")
    q.add_argument("--out", default="outputs/hardware/export")
    q.set_defaults(func=cmd_hw_export)
    q = hsub.add_parser("run", help="execute exported trials: sim twin (default) or dynamixel (hardware=dynamixel)",
                        description="Stream a manifest's trials at their command rate to the configured backend. "
                                    "Stroke and rate limits are enforced in the driver; Ctrl-C or any error ramps "
                                    "both tendons back to slack before exiting. Each execution is logged "
                                    "(commands sent, timestamps, video path).")
    q.add_argument("manifest", help="manifest.json from `hardware export` or the hardware_run stage")
    q.add_argument("--trial", nargs="+", help="trial id(s) to run (default all)")
    q.add_argument("--backend", choices=["sim", "dynamixel"], help="default hardware.backend")
    q.add_argument("--dry-run", action="store_true", help="dynamixel: open no port, send nothing, log the ticks")
    q.add_argument("--video", help="a real run: path of the video you record (goes into the log)")
    q.add_argument("--no-video", action="store_true", help="sim: do not film")
    q.add_argument("--out", default="outputs/hardware/runs")
    q.set_defaults(func=cmd_hw_run)
    q = hsub.add_parser("evaluate", help="judge a trial from its overhead video (grid calibration, tracking)")
    q.add_argument("video", help=".mp4 or .gif")
    q.add_argument("--manifest", help="the trial's manifest (with --trial)")
    q.add_argument("--trial", help="trial id in --manifest")
    q.add_argument("--record", help="a record with the trial's condition")
    q.add_argument("--task", choices=["grasp", "throw"])
    q.add_argument("--direction-deg", type=float, help="throw direction, deg from +x in the x-z plane")
    q.add_argument("--v-min", type=float, help="throw minimum release speed (m/s)")
    q.add_argument("--out", help="write the evaluation JSON here")
    q.add_argument("--tracks", action="store_true", help="include the per-frame tracks in --out")
    q.set_defaults(func=cmd_hw_evaluate)

