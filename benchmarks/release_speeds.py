"""What can the model throw at 80 mm/s? Release speeds of bang-bang commands, and of the refined throws.

Two parts, both under the configured servos (``actuation.motor``, ``robot.tendon_max_force_n``):

* bang-bang: the object starts beside the body (a grid of ``benchmark.objects``, left of the body, so a left
  curl picks it up and carries it); the left cable is commanded fully in (u_L = 1) until t1, then either
  released (``curl_release``: u_L = 0, the elastic body recoils) or reversed (``reversal``: u_L = 0, u_R = 1),
  for every t1 of ``benchmark.switch_times_s``. One row per command family: releases faster than 0.05 m/s,
  their median, 90th percentile and maximum (m/s), and the command and object of the fastest.
* refined: the release speeds of the verified successes of ``results/refine_eval/<setting>/<refiner>/``
  (``benchmark.records``), per throw setting, beside the paper's hardware releases (0.956 m/s at 135 deg,
  0.555 m/s at 45 deg, 0.827 m/s at 90 deg) and the setting's v_min.

    python benchmarks/release_speeds.py [benchmark.switch_times_s=[...]] [benchmark.objects=[[x,z],...]]
        [benchmark.records=results/refine_eval] [benchmark.refiner=cmaes] [benchmark.report_dir=reports/benchmarks]
        [overrides...] [--multirun]

A Hydra app (defaults: conf/benchmark/release_speeds.yaml): overrides are any config key.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from report_io import ROOT, benchmark_main, write_benchmark_report
from spirob_olr.actuation import motor_positions
from spirob_olr.config import motor_from_cfg, scene_from_cfg
from spirob_olr.objectives import release_velocity_of
from spirob_olr.sim import RolloutEngine

PAPER_RELEASE_MPS = {135.0: 0.956, 45.0: 0.555, 90.0: 0.827}  # the paper's hardware, 10/10 throws each


def bang_bang(engine: RolloutEngine, motor, horizon_s: float, switch_s: float, family: str) -> np.ndarray:
    """(nstep, 2) commands as the motors execute them: u_L = 1 until ``switch_s``, then the family's switch."""
    ticks = np.arange(int(round(horizon_s * motor.command_rate_hz)) + 1) / motor.command_rate_hz
    after = ticks >= switch_s
    setpoints = np.column_stack([(~after).astype(float),
                                 (after if family == "reversal" else np.zeros_like(after)).astype(float)])
    times = np.arange(engine.nstep_for(horizon_s)) * engine.timestep
    return motor_positions(setpoints[None], times, motor)[0]


def speed_row(name: str, speeds: np.ndarray, labels: list[str]) -> dict:
    ok = np.isfinite(speeds) & (speeds > 0.05)
    fast = speeds[ok]
    best = labels[int(np.nanargmax(np.where(ok, speeds, np.nan)))] if fast.size else None
    return {"commands": name, "rollouts": int(speeds.size), "releases": int(fast.size),
            "median_mps": float(np.median(fast)) if fast.size else None,
            "p90_mps": float(np.percentile(fast, 90)) if fast.size else None,
            "max_mps": float(fast.max()) if fast.size else None, "fastest": best}


def refined_rows(cfg: dict, records: Path, refiner: str) -> list[dict]:
    rows = []
    for setting, spec in cfg["settings"].items():
        if spec["task"] != "throw":
            continue
        speeds = []
        for path in sorted((records / setting / refiner).glob("*.json")):
            record = json.loads(path.read_text())
            if record.get("success"):
                speeds.append(record["outcome"]["release_speed_mps"])
        speeds = np.array(speeds)
        rows.append({"commands": f"refined {setting} ({refiner}, verified successes)", "rollouts": None,
                     "releases": int(speeds.size), "median_mps": float(np.median(speeds)) if speeds.size else None,
                     "p90_mps": float(np.percentile(speeds, 90)) if speeds.size else None,
                     "max_mps": float(speeds.max()) if speeds.size else None,
                     "v_min_mps": spec["v_min_mps"],
                     "paper_hardware_mps": PAPER_RELEASE_MPS.get(spec["direction_deg"])})
    return rows


@benchmark_main("release_speeds")
def main(cfg: dict, opts: dict, overrides: list[str]) -> None:
    """Bang-bang release speeds and the refined throws' releases; print and report the table."""
    engine = RolloutEngine(scene_from_cfg(cfg), nthread=cfg["parallel"]["nthread"])
    motor = motor_from_cfg(cfg)
    rows = []
    for family in ("curl_release", "reversal"):
        commands, objects, labels = [], [], []
        for t1 in opts["switch_times_s"]:
            cmd = bang_bang(engine, motor, cfg["horizon_s"], t1, family)
            for obj in opts["objects"]:
                commands.append(cmd)
                objects.append(obj)
                labels.append(f"t1 = {t1:g} s, object at ({obj[0]:g}, {obj[1]:g}) m")
        speeds = np.full(len(commands), np.nan)
        for obj in {tuple(o) for o in objects}:  # one rollout batch per object start
            idx = [i for i, o in enumerate(objects) if tuple(o) == obj]
            traj = engine.run(np.stack([commands[i] for i in idx]), obj)
            speeds[idx] = np.linalg.norm(release_velocity_of(traj), axis=-1)
        rows.append(speed_row(family, speeds, labels))
        print(rows[-1], flush=True)
    rows += refined_rows(cfg, ROOT / opts["records"], opts["refiner"])
    for row in rows[2:]:
        print(row, flush=True)
    write_benchmark_report(
        "release_speeds", cfg, overrides,
        intro=(f"Release speeds (m/s) under the servos ({cfg['robot']['tendon_max_force_n']:g} N stall force, "
               f"{motor.rate_limit_mm_s} mm/s no-load speed): bang-bang commands (the left cable fully in until t1 "
               f"in {list(opts['switch_times_s'])} s, then released or reversed) with the object starting beside "
               f"the body at {len(opts['objects'])} positions, and the refined throws' verified successes. "
               "The paper's hardware released at 0.956 m/s (135 deg), 0.555 m/s (45 deg) and 0.827 m/s (90 deg) "
               "under the same 80 mm/s limit."),
        rows=rows, report_dir=opts["report_dir"])


if __name__ == "__main__":
    main()
