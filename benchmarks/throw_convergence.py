"""Are the throws the search finds converged in the timestep? Strikes against carried throws.

Runs CMA-ES on one throw condition from the neutral start (no stop at the
first success, no 0.5 ms re-check), keeps the last ``benchmark.keep`` candidates that
pass the throw test at the default timestep, and re-runs each at timestep /
2, / 4 and / 8. Prints, per candidate, the hold fraction (share of the
``objective.hold_window_s`` before release in contact: about 1 carried, well
below 1 a strike), the release speed and the direction error at each
timestep; then, for strikes and carried throws apart, how many still pass and
how far the direction moves between timestep / 4 and / 8.

    python benchmarks/throw_convergence.py [benchmark.x_m=0.2152 benchmark.z_m=0.1331
        benchmark.direction_deg=135 benchmark.v_min_mps=0.18] [benchmark.budget=1500] [benchmark.keep=40]
        [overrides...] [--multirun]

A Hydra app (defaults: conf/benchmark/throw_convergence.yaml); --multirun sweeps. Overrides are any config
key, e.g. objective.w_hold=10 to search for carried throws. It prints its figures and writes no report.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from report_io import benchmark_main
from spirob_olr.conditions import TaskCondition
from spirob_olr.config import problem_spec_from_cfg
from spirob_olr.pipeline.solve import solve_with
from spirob_olr.problem import Problem
from spirob_olr.progress import ProgressLog
from spirob_olr.sim import RolloutEngine

DIVISORS = (1, 2, 4, 8)
CARRIED = 0.8  # hold fraction from which a release counts as carried


@dataclasses.dataclass
class RecordingProblem(Problem):
    """A Problem that keeps every candidate passing its success test, in evaluation order."""

    passed: list = dataclasses.field(default_factory=list)

    def evaluate(self, params, judge=True):
        ev = super().evaluate(params, judge)
        if judge:
            self.passed.extend(np.atleast_2d(params)[ev.success])
        return ev


@benchmark_main("throw_convergence")
def main(cfg: dict, opts: dict, overrides: list[str]) -> None:
    """Search one throw condition, re-run the last passing candidates finer and print the figures."""
    spec = problem_spec_from_cfg(cfg)
    engine = RolloutEngine(spec.scene, nthread=cfg["parallel"]["nthread"])
    cond = TaskCondition.throw(opts["x_m"], opts["z_m"], opts["direction_deg"], opts["v_min_mps"])
    plain = dataclasses.replace(spec.problem(engine, cond), verify_timestep_divisor=1)
    problem = RecordingProblem(**{f.name: getattr(plain, f.name) for f in dataclasses.fields(Problem)})
    solve_with(problem, spec.refiners["cmaes"], opts["budget"], cfg["seed"], spec.sigma0,
               stop_on_success=False)
    if not problem.passed:
        print(f"no candidate of {opts['budget']} passes at {engine.timestep * 1e3:.1f} ms")
        return
    params = np.array(problem.passed[-opts["keep"]:])
    evs = {}
    with ProgressLog(len(DIVISORS), "throw_convergence (re-runs at timestep / 1, 2, 4, 8)", every_unit=True) as log:
        for k in DIVISORS:
            evs[k] = dataclasses.replace(plain, engine=engine.finer(k)).evaluate(params)
            log.update()
    held = evs[1].hold_fraction
    print(f"{len(problem.passed)} of {opts['budget']} candidates pass at {engine.timestep * 1e3:.1f} ms; "
          f"re-running the last {len(params)}")
    print(f"{'hold':>5s} {'speed m/s':>9s} " + " ".join(f"{'err at /' + str(k):>10s}" for k in DIVISORS))
    for i in np.argsort(held):
        print(f"{held[i]:5.2f} {evs[1].release_speed_mps[i]:9.2f} "
              + " ".join(f"{evs[k].direction_error_deg[i]:10.1f}" for k in DIVISORS))
    print(f"\n{'kind':8s} {'n':>3s} " + " ".join(f"{'pass /' + str(k):>8s}" for k in DIVISORS)
          + f" {'median |err/4 - err/8|':>23s} {'max':>6s}")
    for kind, sel in (("strike", held < CARRIED), ("carried", held >= CARRIED)):
        if not sel.any():
            print(f"{kind:8s} {0:3d}")
            continue
        drift = np.abs(evs[4].direction_error_deg[sel] - evs[8].direction_error_deg[sel])
        print(f"{kind:8s} {int(sel.sum()):3d} " + " ".join(f"{int(evs[k].success[sel].sum()):8d}" for k in DIVISORS)
              + f" {np.median(drift):19.1f} deg {drift.max():6.1f}")


if __name__ == "__main__":
    main()
