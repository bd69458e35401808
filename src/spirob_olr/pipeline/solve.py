"""Solve one task condition with CMA-ES and write what a user needs to run it; tabulate a sweep of solves."""

from __future__ import annotations

import csv
import json
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping, Optional

import matplotlib.pyplot as plt
import numpy as np
from omegaconf import OmegaConf

from ..actuation import neutral_p, tendon_commands
from ..optim import RefineResult
from ..optim.registry import refine
from ..problem import Problem
from ..verdict import judge_kept
from ..viz import plot_rollout
from .parallel import write_json_atomic

__all__ = ["SolveResult", "solve_with", "write_solution", "commands_at_rate", "write_commands_csv",
           "COMMANDS_CSV_HEADER", "SWEEP_FIELDS", "sweep_rows", "write_sweep_summary"]

COMMANDS_CSV_HEADER = "t_s,u_L_setpoint,u_R_setpoint"
"""Columns of commands_100hz.csv: the setpoints u(t_k; p) in [0, 1] (fraction of robot.stroke_mm) sent to the
motors at t_k = k / 100 Hz. The motors (``actuation.motor``) hold each and move toward it at their rate limit,
so the executed cable positions lag them; ``spirob-olr simulate --commands`` replays the file through them."""


@dataclass
class SolveResult:
    refine: RefineResult
    wall_time_s: float

    @property
    def solution(self) -> np.ndarray:
        """The parameter vector to execute: the first success if any, else the lowest cost."""
        return self.refine.success_x if self.refine.success_x is not None else self.refine.best_x


def solve_with(problem: Problem, refiner: Mapping[str, Any], budget: int, seed: int, scale: float,
               stop_on_success: bool = True, x0: Optional[np.ndarray] = None, **options) -> SolveResult:
    """The refiner spec ``refiner`` (e.g. ``cfg["refiners"]["cmaes"]``, a conf/refiner node) from ``x0``
    (default: the neutral start) within ``budget`` rollouts; ``scale`` is the common initial step (unit box)."""
    start = time.perf_counter()
    res = refine(refiner, problem, neutral_p() if x0 is None else x0, budget, seed, scale, stop_on_success,
                      desc=problem.condition.condition_id, **options)
    return SolveResult(res, time.perf_counter() - start)


def commands_at_rate(problem: Problem, params: np.ndarray, rate_hz: float = 100.0) -> tuple[np.ndarray, np.ndarray]:
    """(times (n,) s, commands (n, 2)) of ``params`` sampled at ``rate_hz`` over the horizon, ends included."""
    times = np.arange(int(round(problem.horizon_s * rate_hz)) + 1) / rate_hz
    return times, tendon_commands(params[None], times, problem.horizon_s, problem.phase_width)[0]


def write_commands_csv(problem: Problem, params: np.ndarray, path: Path) -> Path:
    """The 100 Hz setpoints of ``params`` (24,) over the horizon as CSV (:data:`COMMANDS_CSV_HEADER`)."""
    times, u = commands_at_rate(problem, params)
    np.savetxt(path, np.column_stack([times, u]), delimiter=",", header=COMMANDS_CSV_HEADER, comments="",
               fmt="%.6f")
    return Path(path)


def write_solution(problem: Problem, result: SolveResult, out: Path) -> dict:
    """Write solution.json (p, outcome, metrics), commands_100hz.csv (:func:`write_commands_csv`) and solve.png
    into ``out``. ``cost`` is the cost of the saved p, ``best_cost`` the lowest the search saw (lower than
    ``cost`` when the first success is kept).

    ``success`` is the verified verdict of the kept p (:func:`~spirob_olr.verdict.judge_kept`: it must also
    pass at the verification timestep); ``success_at_timestep`` the test at the engine's timestep alone.
    solution.json is strict JSON: ``null`` means "not applicable", e.g. no release figures for a grasp or a
    throw without a release, no ``evals_to_success`` without a success during the search.
    """
    out = Path(out)
    p = result.solution
    verdict = judge_kept(problem, p)
    ev, traj = verdict.evaluation, verdict.traj
    res = result.refine
    summary = {
        "condition": problem.condition.to_dict(),
        "condition_id": problem.condition.condition_id,
        "p": p.tolist(),
        "cost": float(ev.cost[0]),
        "best_cost": res.best_cost,
        "success": verdict.success,
        "success_at_timestep": verdict.success_at_timestep,
        "verify_timestep_divisor": int(problem.verify_timestep_divisor),
        "evaluations": res.evaluations,
        "evals_to_success": res.evals_to_success,
        "start_cost": res.start_cost,
        "wall_time_s": result.wall_time_s,
        "release_speed_mps": float(ev.release_speed_mps[0]),
        "direction_error_deg": float(ev.direction_error_deg[0]),
        "hold_fraction": float(ev.hold_fraction[0]),
        "diverged": bool(ev.diverged[0]),
    }
    write_json_atomic(out / "solution.json", summary)  # NaN -> null
    write_commands_csv(problem, p, out / "commands_100hz.csv")
    c = problem.condition
    label = "grasp" if not c.is_throw else f"throw {c.direction_deg:.0f} deg, v_min {c.v_min_mps} m/s"
    fig = plot_rollout(traj, 0, problem.engine.scene.object.radius_m,
                       title=f"{label} at ({c.object_x_m:.3f}, {c.object_z_m:.3f}) m: {verdict.label}",
                       release_index=int(ev.release_index[0]) if c.is_throw else None)
    fig.savefig(out / "solve.png", dpi=110)
    plt.close(fig)
    return summary


SWEEP_FIELDS = ("job", "overrides", "condition_id", "success", "evaluations", "cost", "best_cost", "dir")
"""Columns of a solve sweep's summary: job number, its overrides (space-separated), the verified verdict,
rollouts spent, the saved p's cost, the lowest cost seen, and the job's output directory (null verdict and
figures: the job wrote no solution.json, e.g. it failed)."""


def sweep_rows(sweep_dir: Path, since: float = 0.0) -> list[dict]:
    """One row (:data:`SWEEP_FIELDS`) per job directory of a Hydra sweep, in job order.

    A job directory is a subdirectory of ``sweep_dir`` holding ``.hydra/overrides.yaml``; those written before
    ``since`` (a time.time() stamp, s) belong to an earlier sweep into the same directory and are left out.
    """
    rows = []
    for hydra_dir in Path(sweep_dir).glob("*/.hydra"):
        if (hydra_dir / "overrides.yaml").stat().st_mtime < since:
            continue
        job_dir = hydra_dir.parent
        solution = job_dir / "solution.json"
        summary = json.loads(solution.read_text()) if solution.exists() else {}
        rows.append({"job": int(OmegaConf.load(hydra_dir / "hydra.yaml").hydra.job.num),
                     "overrides": " ".join(OmegaConf.load(hydra_dir / "overrides.yaml")),
                     **{k: summary.get(k) for k in ("condition_id", "success", "evaluations", "cost", "best_cost")},
                     "dir": str(job_dir)})
    return sorted(rows, key=lambda row: row["job"])


def write_sweep_summary(rows: list[dict], sweep_dir: Path) -> None:
    """sweep_summary.json (strict JSON, a list of rows) and sweep_summary.csv (same columns) in ``sweep_dir``."""
    write_json_atomic(Path(sweep_dir) / "sweep_summary.json", rows)
    with open(Path(sweep_dir) / "sweep_summary.csv", "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=SWEEP_FIELDS)
        writer.writeheader()
        writer.writerows(rows)
