"""Does a failed throw search keep a release that exists only at its timestep?

Solves one throw condition from the neutral start (budget 3000, stop at the
first success) at each of ``--timesteps``, keeps its first success or else
its best p, and re-runs that p at the timestep / 1, 2, 4 and 8: direction
error (deg), release speed (m/s) and the first time (s) the object's path
leaves the search timestep's path by more than 5 mm. Then it draws
``--samples`` candidates around the kept p (N(0, sigma^2) per unit-box
coordinate of the search box) and prints, between the timestep and
timestep / 4, the median object end-position difference (mm), the share
above 10 mm and the median release-direction difference (deg): how much of
the neighbourhood the search was exploring is converged. The default
condition, (0.140, 0.135) at 135 deg / 0.18 m/s, is one that the 2 ms search
failed (README, "Solving one condition").

    python benchmarks/kept_release_convergence.py [--x 0.140 --z 0.135 --direction 135 --v-min 0.18]
        [--timesteps 0.002 0.001] [--budget 3000] [--samples 48] [--sigma 0.05] [overrides...]
"""

from __future__ import annotations

import argparse
import dataclasses

import numpy as np

from spirob_olr.cli import load_config
from spirob_olr.conditions import TaskCondition
from spirob_olr.config import problem_from_cfg, scene_from_cfg
from spirob_olr.objectives import release_direction_error_deg, release_velocity_of
from spirob_olr.pipeline.solve import solve_with
from spirob_olr.sim import RolloutEngine


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--x", type=float, default=0.140, help="object start x (m)")
    parser.add_argument("--z", type=float, default=0.135, help="object start z (m)")
    parser.add_argument("--direction", type=float, default=135.0, help="desired release direction (deg)")
    parser.add_argument("--v-min", type=float, default=0.18, help="minimum release speed (m/s)")
    parser.add_argument("--timesteps", type=float, nargs="+", default=[0.002, 0.001])
    parser.add_argument("--budget", type=int, default=3000)
    parser.add_argument("--samples", type=int, default=48)
    parser.add_argument("--sigma", type=float, default=0.05, help="unit-box standard deviation of the candidates")
    parser.add_argument("--seed", type=int, default=0, help="seed of the candidates")
    args, overrides = parser.parse_known_args()
    cfg = load_config(overrides)
    cond = TaskCondition.throw(args.x, args.z, args.direction, args.v_min)
    for dt in args.timesteps:
        scene = scene_from_cfg(cfg)
        engine = RolloutEngine(dataclasses.replace(scene, sim=dataclasses.replace(scene.sim, timestep_s=dt)),
                               nthread=cfg["parallel"]["nthread"])
        problem = problem_from_cfg(cfg, engine, cond)
        solved = solve_with(problem, cfg["refiners"]["cmaes"], args.budget, cfg["seed"], cfg["optimizer"]["sigma0"],
                   stop_on_success=True)
        print(f"\n{dt * 1e3:.2f} ms: search success={solved.refine.success} "
              f"(first at {solved.refine.evals_to_success or '-'} of {args.budget} rollouts)")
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
        draws = np.clip(unit + np.random.default_rng(args.seed).normal(0.0, args.sigma, (args.samples, unit.size)),
                        0.0, 1.0)
        params = problem.bounds.lower + draws * (problem.bounds.upper - problem.bounds.lower)
        coarse, fine = problem.rollout(params), dataclasses.replace(problem, engine=engine.finer(4)).rollout(params)
        end_mm = 1e3 * np.linalg.norm(coarse.object_pos[:, -1] - fine.object_pos[:, -1], axis=1)
        v1, v4 = release_velocity_of(coarse), release_velocity_of(fine)
        ok = (np.linalg.norm(v1, axis=1) > 0) & (np.linalg.norm(v4, axis=1) > 0)  # False for NaN (no release)
        ddir = release_direction_error_deg(v1[ok], v4[ok])  # angle between the two release velocities
        print(f"  {args.samples} candidates around it, {dt * 1e3:.2f} vs {dt * 250:.3f} ms: end position differs "
              f"by a median of {np.median(end_mm):.1f} mm ({np.mean(end_mm > 10):.0%} above 10 mm); release "
              f"direction by {np.median(ddir):.1f} deg ({ok.sum()} releases)")


if __name__ == "__main__":
    main()
