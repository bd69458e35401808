"""Are the tasks solvable in our physics? CMA-ES from the neutral start, no warm start.

Seeded random grasp positions and positions for each throw setting of the
paper (135 deg / 0.18 m/s, 45 deg / 0.32 m/s, 90 deg / 0.24 m/s), each solved
within a stated budget (stop at the first success). Prints success counts,
median evaluations to success and wall time, then re-runs every success at a
4x and an 8x smaller timestep: a success that only exists at the default
timestep is not a success. The success test itself already demands a pass
at timestep / success.verify_timestep_divisor (4 by default), so the 4x
column confirms that check and the 8x column is the independent one.
Targets: >= 9/10 grasps and >= 4/5 throws per direction. Each row also
prints r, the start distance of the object from the robot base (m): throws
from close to the base fail far more often (docs/decisions.md, "the solve-rate benchmark, and the
object's distance from the base").

    python benchmarks/solve_rate.py [benchmark.grasps=10] [benchmark.throws=5] [benchmark.grasp_budget=1500]
        [benchmark.throw_budget=3000] [benchmark.seed=2024] [benchmark.name=null] [benchmark.out=results.json]
        [benchmark.report_dir=reports/benchmarks] [overrides...] [--multirun]

A Hydra app (defaults: conf/benchmark/solve_rate.yaml); --multirun sweeps (benchmark.seed=2024,3024: one
report per seed). Overrides are any config key, e.g. constant-population restarts
optimizer.restart_popsize_factor=1 (the default 2 is IPOP); the throw-search
switches (docs/decisions.md, "three throw-search switches, kept off") optimizer.restart_kick=0.25,
success.verify_worst_cost=true and objective.speed_margin=0.1; the paper's
direction term objective.direction_angle=false; or the hold requirement
objective.w_hold=10 success.min_hold_fraction=0.8. Each throw row
also prints the kept release's hold fraction ("held": the share of the
objective.hold_window_s before release in contact; about 1 carried, well
below 1 a strike).
"""

from __future__ import annotations

import dataclasses
import json
import time

import numpy as np

from report_io import benchmark_main, with_options, write_benchmark_report
from spirob_olr.conditions import ReachMap, Workspace, sample_conditions
from spirob_olr.config import problem_spec_from_cfg
from spirob_olr.pipeline.solve import solve_with
from spirob_olr.progress import ProgressLog
from spirob_olr.sim import RolloutEngine

THROW_SETTINGS = [(135.0, 0.18), (45.0, 0.32), (90.0, 0.24)]  # paper's trials 1-3
# the paper's hardware table: release speed (m/s) and direction error (deg) per direction, 10/10 each
PAPER_HARDWARE = {135.0: (0.956, 4.4), 45.0: (0.555, 3.8), 90.0: (0.827, 4.6)}


@benchmark_main("solve_rate")
def main(cfg: dict, opts: dict, overrides: list[str]) -> None:
    """Solve every sampled position, re-run every success finer; print and report the table."""
    spec = problem_spec_from_cfg(cfg)
    scene = spec.scene
    engine = RolloutEngine(scene, nthread=cfg["parallel"]["nthread"])
    fine, finer = engine.finer(4), engine.finer(8)
    reach = ReachMap.build(engine)
    units, radius = scene.design.units(), scene.object.radius_m

    groups = [("grasp", None, None, opts["grasps"], opts["grasp_budget"])]
    groups += [("throw", d, v, opts["throws"], opts["throw_budget"]) for d, v in THROW_SETTINGS]
    rows = []
    with ProgressLog(sum(g[3] for g in groups), "solve_rate (conditions solved)", every_unit=True) as log:
        for k, (task, direction, v_min, count, budget) in enumerate(groups):
            conditions = sample_conditions(count, opts["seed"] + k, Workspace(), reach, units, radius, task=task,
                                           direction_deg=direction, v_min_mps=v_min)
            for cond in conditions:
                problem = spec.problem(engine, cond)
                solved = solve_with(problem, spec.refiners["cmaes"], budget, cfg["seed"], spec.sigma0,
                                    stop_on_success=True)
                res = solved.refine
                fine_ok = finer_ok = None
                if res.success:  # judged with the configured verification switched off: each timestep alone
                    fine_ok, finer_ok = (bool(dataclasses.replace(spec.problem(e, cond), verify_timestep_divisor=1)
                                              .evaluate(res.success_x[None]).success[0]) for e in (fine, finer))
                kept = problem.evaluate(solved.solution[None], judge=False)  # the first success, else the best
                dir_err, speed = float(kept.direction_error_deg[0]), float(kept.release_speed_mps[0])
                held = float(kept.hold_fraction[0])
                label = task if task == "grasp" else f"throw {direction:.0f}/{v_min}"
                rows.append({"setting": label, "condition_id": cond.condition_id, "x_m": cond.object_x_m,
                             "z_m": cond.object_z_m,
                             "base_distance_m": float(np.hypot(cond.object_x_m, cond.object_z_m)),
                             "success": res.success, "evals_to_success": res.evals_to_success,
                             "evaluations": res.evaluations, "wall_time_s": solved.wall_time_s,
                             "fine_timestep_success": fine_ok, "finer_timestep_success": finer_ok,
                             "best_cost": res.best_cost,
                             "direction_error_deg": None if np.isnan(dir_err) else dir_err,
                             "release_speed_mps": None if np.isnan(speed) else speed,
                             "hold_fraction": None if np.isnan(held) else held})
                r = rows[-1]
                print(f"{label:16s} ({r['x_m']:+.3f}, {r['z_m']:+.3f}) r={r['base_distance_m']:.3f}  "
                      f"success={r['success']!s:5}  evals={r['evals_to_success'] or '-':>5}  "
                      f"{r['wall_time_s']:6.1f} s  "
                      f"dt/4={'-' if fine_ok is None else fine_ok}  dt/8={'-' if finer_ok is None else finer_ok}"
                      + ("" if task == "grasp" else f"  kept: {dir_err:.1f} deg, {speed:.2f} m/s, held {held:.2f}"),
                      flush=True)
                log.update(success=res.success)

    print(f"\nbudgets: grasp {opts['grasp_budget']}, throw {opts['throw_budget']} rollouts; "
          f"timestep {engine.timestep * 1e3:.1f} ms (re-checks at {fine.timestep * 1e3:.2f} and "
          f"{finer.timestep * 1e3:.3f} ms); success verified at timestep / "
          f"{cfg['success']['verify_timestep_divisor']}")
    print(f"{'setting':16s} {'success':>8s} {'median evals':>13s} {'median wall s':>14s} {'still at dt/4':>14s} "
          f"{'still at dt/8':>14s}")
    summary = []
    for label in dict.fromkeys(r["setting"] for r in rows):
        grp = [r for r in rows if r["setting"] == label]
        wins = [r for r in grp if r["success"]]
        med = np.median([r["evals_to_success"] for r in wins]) if wins else float("nan")
        wall = np.median([r["wall_time_s"] for r in grp])
        still = sum(bool(r["fine_timestep_success"]) for r in wins)
        still8 = sum(bool(r["finer_timestep_success"]) for r in wins)
        print(f"{label:16s} {len(wins):>4d}/{len(grp):<3d} {med:13.0f} {wall:14.1f} {still:>9d}/{len(wins):<4d} "
              f"{still8:>9d}/{len(wins)}")
        row = {"setting": label, "success": f"{len(wins)}/{len(grp)}", "median_evals": float(med),
               "median_wall_s": float(wall), "still_at_dt/4": f"{still}/{len(wins)}",
               "still_at_dt/8": f"{still8}/{len(wins)}"}
        if label != "grasp":
            direction = float(label.split()[1].split("/")[0])
            speeds = [r["release_speed_mps"] for r in wins]
            errors = [r["direction_error_deg"] for r in wins]
            row.update({"median_release_speed_mps": float(np.median(speeds)) if wins else float("nan"),
                        "mean_direction_error_deg": float(np.mean(errors)) if wins else float("nan"),
                        "paper_hw_speed_mps": PAPER_HARDWARE[direction][0],
                        "paper_hw_direction_error_deg": PAPER_HARDWARE[direction][1]})
        summary.append(row)
    write_benchmark_report(
        opts["name"] or f"solve_rate_seed{opts['seed']}", cfg, with_options(opts, overrides, ["seed"]),
        intro=(f"CMA-ES from the neutral start, stop at the first verified success; budgets grasp "
               f"{opts['grasp_budget']}, throw {opts['throw_budget']} rollouts; {opts['grasps']} grasp positions and "
               f"{opts['throws']} per throw direction (seed {opts['seed']}); timestep {engine.timestep * 1e3:g} ms, "
               f"success "
               f"verified at timestep / {cfg['success']['verify_timestep_divisor']}, every success re-run alone at "
               f"dt/4 and dt/8. Release speed and direction error: the successes. Targets >= 9/10 grasps, >= 4/5 "
               f"throws per direction."),
        rows=summary, report_dir=opts["report_dir"], script="solve_rate")
    if opts["out"]:
        with open(opts["out"], "w") as f:
            json.dump({"rows": rows, "overrides": overrides, "time": time.strftime("%Y-%m-%d %H:%M")}, f, indent=2)


if __name__ == "__main__":
    main()
