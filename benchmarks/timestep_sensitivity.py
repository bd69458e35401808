"""Which physics timestep is converged? The model as the pipeline composes it, at dt against dt / 4.

Rolls out the same random parameter vectors (uniform in the search box) for
four throw conditions and two grasp conditions at each candidate timestep dt
and at dt / 4 (the success re-check's timestep), and measures:

* throws: over the rollouts that release the object faster than 0.1 m/s at
  both timesteps, the median release-direction difference and the share
  within 5 deg (the success tolerance);
* grasps: the end state's difference, max(object centre, every body
  sample) at the end of the horizon, median over the rollouts.

Criteria (issue 20): median direction difference <= 1.5 deg, >= 90 % within
5 deg, median grasp end-state difference <= 2 mm. The largest dt that meets
all three is printed; the table goes to reports/benchmarks/timestep_sensitivity.md.

The ``floor_*`` columns are the same figures at one timestep, dt, between p
and p moved by ``benchmark.floor_perturbation`` of each box width (random
sign, seeded): what any perturbation of a contact-rich rollout does, which no
timestep can bring the dt / 4 comparison below.

The ``free_*`` columns are the criteria's figures over the rollouts that do
not co-contract: co-contracted means both cables above half the motor force
limit (``robot.tendon_max_force_n``) at once for more than 10 % of the
horizon, at dt. Pulling both cables of the straight-ish body at the force
limit compresses the chain, which then buckles; which way it goes is decided
by small differences, the timestep's among them (docs/decisions.md,
2026-12-22), so the split shows how much of the dt / 4 difference is that.

    python benchmarks/timestep_sensitivity.py [benchmark.samples=144] [benchmark.timesteps_s=[0.0005,0.001,0.002,0.003]]
        [benchmark.seed=0] [benchmark.floor_perturbation=1e-9] [benchmark.report_dir=reports/benchmarks]
        [overrides...] [--multirun]

A Hydra app (defaults: conf/benchmark/timestep_sensitivity.yaml): overrides are any config key (e.g.
robot.damping_ratio=0.6); --multirun sweeps, every job rewriting the report.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from report_io import (
    COCONTRACTION_SHARE,
    COCONTRACTION_TENSION,
    benchmark_main,
    cocontracted,
    uniform_params,
    write_benchmark_report,
)
from spirob_olr.cli import InputError
from spirob_olr.conditions import TaskCondition
from spirob_olr.config import ProblemSpec, bounds_from_cfg, problem_spec_from_cfg
from spirob_olr.objectives import release_direction_error_deg, release_velocity_of
from spirob_olr.progress import ProgressLog
from spirob_olr.sim import RolloutEngine

THROWS = [TaskCondition.throw(0.10, 0.20, 90.0, 0.24), TaskCondition.throw(-0.10, 0.10, 45.0, 0.32),
          TaskCondition.throw(0.05, 0.30, 135.0, 0.18), TaskCondition.throw(-0.15, 0.25, 90.0, 0.24)]
GRASPS = [TaskCondition.grasp(-0.04, 0.40), TaskCondition.grasp(0.12, 0.15)]
MAX_MEDIAN_DIRECTION_DEG, MIN_WITHIN_5_DEG, MAX_GRASP_END_MM = 1.5, 0.90, 2.0


def rollouts(spec: ProblemSpec, nthread: int, timestep_s: float, params: np.ndarray,
             log: ProgressLog) -> tuple[list, list, np.ndarray]:
    """(release velocities (n, 2) per throw condition, end states (n, N + 1, 2) m per grasp condition,
    co-contracted (n,) bool per condition, throws then grasps) at ``timestep_s`` (s); ``log`` counts each
    condition's batch."""
    scene = dataclasses.replace(spec.scene, sim=dataclasses.replace(spec.scene.sim, timestep_s=timestep_s))
    engine = RolloutEngine(scene, nthread=nthread)
    releases, ends, masks = [], [], []
    for c in THROWS + GRASPS:
        traj = spec.problem(engine, c).rollout(params)
        if c.is_throw:
            releases.append(release_velocity_of(traj))
        else:
            ends.append(np.concatenate([traj.body[:, -1], traj.object_pos[:, -1, None]], axis=1))
        masks.append(cocontracted(traj, scene.design.tendon_max_force_n))
        log.update()
    return releases, ends, np.array(masks)


def differences(a: tuple, b: tuple, keep: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(release-direction differences (deg) over the rollouts releasing faster than 0.1 m/s in ``a`` and at all
    in ``b``, grasp end-state differences (mm), max over the object and body samples) of two :func:`rollouts`,
    over the rollouts ``keep`` ((n_conditions, n) bool, throws then grasps) selects."""
    diffs = []
    for v1, v2, k in zip(a[0], b[0], keep[:len(a[0])], strict=True):
        ok = (np.linalg.norm(v1, axis=1) > 0.1) & (np.linalg.norm(v2, axis=1) > 0) & k  # False for NaN
        diffs.append(release_direction_error_deg(v1[ok], v2[ok]))  # angle between the two release velocities
    end_mm = [1e3 * np.linalg.norm(e1[k] - e2[k], axis=-1).max(axis=1)
              for e1, e2, k in zip(a[1], b[1], keep[len(a[0]):], strict=True)]
    return np.concatenate(diffs), np.concatenate(end_mm)


def meets(row: dict, prefix: str = "") -> bool:
    """Whether the figures of ``row`` (keys prefixed by ``prefix``) meet the three criteria."""
    return bool(row[f"{prefix}median_direction_deg"] <= MAX_MEDIAN_DIRECTION_DEG
                and row[f"{prefix}within_5_deg"] >= MIN_WITHIN_5_DEG
                and row[f"{prefix}median_grasp_end_mm"] <= MAX_GRASP_END_MM)


def figures(diff: np.ndarray, end_mm: np.ndarray, prefix: str = "") -> dict:
    """The criteria's figures of :func:`differences`, keys prefixed by ``prefix``."""
    return {f"{prefix}releases": int(diff.size),
            f"{prefix}median_direction_deg": float(np.median(diff)) if diff.size else float("nan"),
            f"{prefix}within_5_deg": float(np.mean(diff < 5)) if diff.size else float("nan"),
            f"{prefix}median_grasp_end_mm": float(np.median(end_mm)) if end_mm.size else float("nan")}


def measure(spec: ProblemSpec, nthread: int, dt: float, params: np.ndarray, moved: np.ndarray,
            log: ProgressLog) -> dict:
    """The row of ``dt``: ``params`` at dt against dt / 4, and against ``moved`` (perturbed params) at dt."""
    at_dt = rollouts(spec, nthread, dt, params, log)
    at_quarter, everyone = rollouts(spec, nthread, dt / 4, params, log), np.ones_like(at_dt[2])
    diff, end_mm = differences(at_dt, at_quarter, everyone)
    row = {"dt_ms": dt * 1e3, **figures(diff, end_mm), "p90_grasp_end_mm": float(np.percentile(end_mm, 90))}
    row["meets_criteria"] = meets(row)
    row["cocontracted_share"] = float(at_dt[2].mean())
    row.update(figures(*differences(at_dt, at_quarter, ~at_dt[2]), prefix="free_"))
    row["free_meets_criteria"] = meets(row, "free_")
    return {**row, **figures(*differences(at_dt, rollouts(spec, nthread, dt, moved, log), everyone),
                             prefix="floor_")}


def validate(opts: dict) -> None:
    if not 0 < opts["floor_perturbation"] < 1:
        raise InputError(f"benchmark.floor_perturbation={opts['floor_perturbation']}: allowed: a fraction of the "
                         "box width in (0, 1)")


@benchmark_main("timestep_sensitivity", validate=validate)
def main(cfg: dict, opts: dict, overrides: list[str]) -> None:
    """Measure every dt of ``benchmark.timesteps_s`` against dt / 4; print and report the table."""
    params = uniform_params(cfg, opts["samples"], opts["seed"])
    bounds = bounds_from_cfg(cfg)
    signs = np.random.default_rng(opts["seed"] + 1).choice([-1.0, 1.0], size=params.shape)
    moved = np.clip(params + signs * opts["floor_perturbation"] * (bounds.upper - bounds.lower), bounds.lower,
                    bounds.upper)
    spec = problem_spec_from_cfg(cfg)
    rows = []
    units = len(opts["timesteps_s"]) * 3 * (len(THROWS) + len(GRASPS))  # a batch per condition: dt, dt / 4, moved
    with ProgressLog(units, "timestep_sensitivity (condition batches)", every_unit=True) as log:
        for dt in sorted(opts["timesteps_s"]):
            row = measure(spec, cfg["parallel"]["nthread"], dt, params, moved, log)
            rows.append(row)
            print(f"dt {row['dt_ms']:.2f} ms vs dt/4: {row['releases']} releases, median direction difference "
                  f"{row['median_direction_deg']:.2f} deg, within 5 deg {row['within_5_deg']:.2f}; grasp end state "
                  f"median {row['median_grasp_end_mm']:.2f} mm (p90 {row['p90_grasp_end_mm']:.2f}); "
                  f"{'meets' if row['meets_criteria'] else 'misses'} the criteria; floor (p moved "
                  f"{opts['floor_perturbation']:g} of the box, same dt): median direction "
                  f"{row['floor_median_direction_deg']:.2f} deg, within 5 deg {row['floor_within_5_deg']:.2f}, grasp "
                  f"end {row['floor_median_grasp_end_mm']:.2f} mm; without the {row['cocontracted_share']:.0%} "
                  f"co-contracted rollouts: {row['free_releases']} releases, median direction "
                  f"{row['free_median_direction_deg']:.2f} deg, within 5 deg {row['free_within_5_deg']:.2f}, grasp end "
                  f"{row['free_median_grasp_end_mm']:.2f} mm, {'meets' if row['free_meets_criteria'] else 'misses'}",
                  flush=True)
    passing = [r["dt_ms"] for r in rows if r["meets_criteria"]]
    verdict = f"largest dt meeting all criteria: {max(passing):.2f} ms" if passing else "no dt meets all criteria"
    free = [r for r in rows if r["free_meets_criteria"]]
    largest = max(free, key=lambda r: r["dt_ms"]) if free else None
    verdict += (f"; without co-contraction: largest dt meeting them {largest['dt_ms']:.2f} ms (on "
                f"{largest['free_releases']} releases)" if free else "; without co-contraction: none either")
    print(verdict)
    motor = cfg["actuation"]["motor"]
    write_benchmark_report(
        "timestep_sensitivity", cfg, overrides,
        intro=(f"{opts['samples']} uniform random p (seed {opts['seed']}); throws "
               f"{[c.condition_id for c in THROWS]}, "
               f"grasps {[c.condition_id for c in GRASPS]}; motors: {motor['command_rate_hz']} Hz hold, rate limit "
               f"{motor['rate_limit_mm_s']} mm/s. Criteria: median direction difference <= "
               f"{MAX_MEDIAN_DIRECTION_DEG} deg, >= {MIN_WITHIN_5_DEG:.0%} within 5 deg, median grasp end-state "
               f"difference <= {MAX_GRASP_END_MM} mm, each against dt / 4. {verdict}. The floor_ columns compare "
               f"p with p moved {opts['floor_perturbation']:g} of each box width (seed {opts['seed'] + 1}) at the "
               "same dt: the spread any perturbation causes, which a finer timestep cannot remove. The free_ "
               "columns: the same figures without the co-contracted rollouts (both cables above "
               f"{COCONTRACTION_TENSION:.0%} of the {cfg['robot']['tendon_max_force_n']} N force limit for more than "
               f"{COCONTRACTION_SHARE:.0%} of the horizon at dt; cocontracted_share: their share), where the "
               "compressed body buckles one way or the other."),
        rows=rows, report_dir=opts["report_dir"])


if __name__ == "__main__":
    main()
