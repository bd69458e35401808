"""Does a failed throw search keep a release that exists only at its timestep?

Solves one throw condition from the neutral start (budget 3000, stop at the
first success) at each of ``benchmark.timesteps_s``, keeps its first success or else
its best p, and re-runs that p at the timestep / 1, 2, 4 and 8: direction
error (deg), release speed (m/s) and the first time (s) the object's path
leaves the search timestep's path by more than 5 mm. Then it draws
``benchmark.samples`` candidates around the kept p (N(0, sigma^2) per unit-box
coordinate of the search box) and prints, between the timestep and
timestep / 4, the median object end-position difference (mm), the share
above 10 mm and the median release-direction difference (deg): how much of
the neighbourhood the search was exploring is converged. The default
condition, (0.140, 0.135) at 135 deg / 0.18 m/s, is one that the 2 ms search
failed (reports/benchmarks/solve_rate_seed2024.md).

    python benchmarks/kept_release_convergence.py [benchmark.x_m=0.140 benchmark.z_m=0.135
        benchmark.direction_deg=135 benchmark.v_min_mps=0.18] [benchmark.timesteps_s=[0.002,0.001]]
        [benchmark.budget=3000] [benchmark.samples=48] [benchmark.sigma=0.05] [benchmark.seed=0]
        [overrides...] [--multirun]

A Hydra app (defaults: conf/benchmark/kept_release_convergence.yaml): overrides are any config key;
--multirun sweeps. It prints its figures and writes no report.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from report_io import benchmark_main
from spirob_olr.conditions import TaskCondition
from spirob_olr.config import problem_spec_from_cfg
from spirob_olr.objectives import release_direction_error_deg, release_velocity_of
from spirob_olr.pipeline.solve import solve_with
from spirob_olr.progress import ProgressLog
from spirob_olr.sim import RolloutEngine


@benchmark_main("kept_release_convergence")
def main(cfg: dict, opts: dict, overrides: list[str]) -> None:
    """Search at every timestep of ``benchmark.timesteps_s``, re-run the kept p finer and print the figures."""
    cond = TaskCondition.throw(opts["x_m"], opts["z_m"], opts["direction_deg"], opts["v_min_mps"])
    spec = problem_spec_from_cfg(cfg)
    with ProgressLog(len(opts["timesteps_s"]), "kept_release_convergence (timesteps)", every_unit=True) as log:
        for dt in opts["timesteps_s"]:
            scene = spec.scene
            engine = RolloutEngine(dataclasses.replace(scene, sim=dataclasses.replace(scene.sim, timestep_s=dt)),
                                   nthread=cfg["parallel"]["nthread"])
            problem = spec.problem(engine, cond)
            solved = solve_with(problem, spec.refiners["cmaes"], opts["budget"], cfg["seed"], spec.sigma0,
                                stop_on_success=True)
            print(f"\n{dt * 1e3:.2f} ms: search success={solved.refine.success} "
                  f"(first at {solved.refine.evals_to_success or '-'} of {opts['budget']} rollouts)")
            kept = solved.solution[None]
            base = problem.rollout(kept)
            print("  timestep ms  direction error deg  speed m/s  path leaves the search's by 5 mm at s")
            for div in (1, 2, 4, 8):
                fine = dataclasses.replace(problem, engine=engine.finer(div))
                traj = fine.rollout(kept)
                ev = fine.score(traj, judge=False)
                gap = np.linalg.norm(traj.object_pos[0, ::div][: base.object_pos.shape[1]] - base.object_pos[0], axis=1)
                leave = base.times[np.argmax(gap > 0.005)] if (gap > 0.005).any() else float("nan")
                print(f"  {dt / div * 1e3:11.3f}  {ev.direction_error_deg[0]:19.1f}  {ev.release_speed_mps[0]:9.2f}  "
                      f"{leave:.2f}")
            unit = (solved.solution - problem.bounds.lower) / (problem.bounds.upper - problem.bounds.lower)
            noise = np.random.default_rng(opts["seed"]).normal(0.0, opts["sigma"], (opts["samples"], unit.size))
            draws = np.clip(unit + noise, 0.0, 1.0)
            params = problem.bounds.lower + draws * (problem.bounds.upper - problem.bounds.lower)
            coarse = problem.rollout(params)
            fine = dataclasses.replace(problem, engine=engine.finer(4)).rollout(params)
            end_mm = 1e3 * np.linalg.norm(coarse.object_pos[:, -1] - fine.object_pos[:, -1], axis=1)
            v1, v4 = release_velocity_of(coarse), release_velocity_of(fine)
            ok = (np.linalg.norm(v1, axis=1) > 0) & (np.linalg.norm(v4, axis=1) > 0)  # False for NaN (no release)
            ddir = release_direction_error_deg(v1[ok], v4[ok])  # angle between the two release velocities
            print(f"  {opts['samples']} candidates around it, {dt * 1e3:.2f} vs {dt * 250:.3f} ms: end position "
                  f"differs by a median of {np.median(end_mm):.1f} mm ({np.mean(end_mm > 10):.0%} above 10 mm); "
                  f"release direction by {np.median(ddir):.1f} deg ({ok.sum()} releases)")
            log.update(success=solved.refine.success)


if __name__ == "__main__":
    main()
