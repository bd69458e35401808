"""How much does a throw's release direction depend on the timestep?

Rolls out the same random parameter vectors (uniform in the search box) for
two throw conditions at a coarse timestep and at a 4x finer one, and prints,
over the rollouts that release the object faster than 0.1 m/s, the median
release-direction difference and the fraction within the 5 deg success
tolerance. The throw success test is only meaningful where this is small.

    python benchmarks/timestep_sensitivity.py [--samples 96] [--timesteps 0.002 0.001] [overrides...]
"""

from __future__ import annotations

import argparse
import dataclasses

import numpy as np

from spirob_olr.cli import load_config
from spirob_olr.conditions import TaskCondition
from spirob_olr.config import bounds_from_cfg, problem_from_cfg, scene_from_cfg
from spirob_olr.objectives import release_direction_error_deg, release_velocity_of
from spirob_olr.sim import RolloutEngine

CONDITIONS = [TaskCondition.throw(0.10, 0.20, 90.0, 0.24), TaskCondition.throw(-0.10, 0.10, 45.0, 0.32)]


def release_velocities(cfg, timestep_s: float, params: np.ndarray) -> list[np.ndarray]:
    scene = scene_from_cfg(cfg)
    scene = dataclasses.replace(scene, sim=dataclasses.replace(scene.sim, timestep_s=timestep_s))
    engine = RolloutEngine(scene, nthread=cfg["parallel"]["nthread"])
    return [release_velocity_of(problem_from_cfg(cfg, engine, c).rollout(params)) for c in CONDITIONS]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--samples", type=int, default=96)
    parser.add_argument("--timesteps", type=float, nargs="+", default=[0.002, 0.001])
    parser.add_argument("--seed", type=int, default=0)
    args, overrides = parser.parse_known_args()
    cfg = load_config(overrides)
    bounds = bounds_from_cfg(cfg)
    params = bounds.lower + np.random.default_rng(args.seed).uniform(size=(args.samples, 24)) * (
        bounds.upper - bounds.lower)
    for dt in args.timesteps:
        coarse, fine = release_velocities(cfg, dt, params), release_velocities(cfg, dt / 4, params)
        for cond, v1, v2 in zip(CONDITIONS, coarse, fine):
            ok = (np.linalg.norm(v1, axis=1) > 0.1) & (np.linalg.norm(v2, axis=1) > 0)  # False for NaN
            diff = release_direction_error_deg(v1[ok], v2[ok])  # angle between the two release velocities
            print(f"dt {dt * 1e3:.2f} ms vs {dt * 250:.3f} ms, throw {cond.direction_deg:.0f} deg at "
                  f"({cond.object_x_m:+.2f}, {cond.object_z_m:+.2f}): {ok.sum()} releases, median direction "
                  f"difference {np.median(diff):.1f} deg, within 5 deg {np.mean(diff < 5):.2f}")


if __name__ == "__main__":
    main()
