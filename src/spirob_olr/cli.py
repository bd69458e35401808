"""The ``spirob-olr`` console script.

Every command composes the Hydra config in ``conf/`` (the one in the working
directory, else the repository's) and accepts Hydra-style overrides after its
options, e.g. ``spirob-olr model --out robot.xml robot.length_m=0.3``. ``solve``
is a Hydra app (``@hydra.main`` on ``conf/solve.yaml``) with Hydra's whole
grammar: ``spirob-olr solve --multirun setting=grasp,throw90 seed=0,1``.

Exit status: 0 done (for ``solve``: a verified success); 2 bad input (one line
naming the key, the value and what is allowed, before any work; the traceback
only with ``--verbose`` or ``HYDRA_FULL_ERROR=1``); 3 ``solve`` found no
verified success within its budget; 1 ``simulate``'s rollout diverged.

MLflow: ``dvc repro``'s stages log into ``tracking.store``; ``mlflow-rebuild``
rebuilds that store from a checkout's committed records (a fresh clone has
none); every ``solve`` (and sweep, its jobs nested) is a run of the experiment
``<tracking.experiment>-solve``.
"""

from __future__ import annotations

import argparse
import math
import os
import re
import sys
import time
from pathlib import Path
from typing import Any, Optional, Sequence

import numpy as np
import yaml
from hydra.experimental.callback import Callback

__all__ = ["main", "load_config", "find_config_dir", "InputError", "check_solve_inputs", "solve_jobs",
           "SweepSummary", "EXIT_BAD_INPUT", "EXIT_NO_SUCCESS"]

EXIT_BAD_INPUT = 2
EXIT_NO_SUCCESS = 3

REPO_CONF = Path(__file__).resolve().parents[2] / "conf"


def find_config_dir(explicit: Optional[str] = None) -> Path:
    """``explicit``, else ./conf, else the repository's conf/ (editable installs)."""
    for candidate in ([Path(explicit)] if explicit else []) + [Path.cwd() / "conf", REPO_CONF]:
        if (candidate / "config.yaml").is_file():
            return candidate.resolve()
    raise SystemExit(f"no Hydra config found (looked for config.yaml in {explicit or './conf'} and {REPO_CONF})")


def load_config(overrides: Sequence[str] = (), config_dir: Optional[str] = None,
                config_name: str = "config") -> dict[str, Any]:
    """Compose ``conf/<config_name>.yaml`` with Hydra overrides into a plain dict."""
    from hydra import compose, initialize_config_dir
    from omegaconf import OmegaConf

    with initialize_config_dir(config_dir=str(find_config_dir(config_dir)), version_base="1.3"):
        cfg = compose(config_name=config_name, overrides=list(overrides))
    return OmegaConf.to_container(cfg, resolve=True, throw_on_missing=True)  # a key a group file omits fails here


def _engine(cfg: dict[str, Any]):
    from .config import scene_from_cfg
    from .sim import RolloutEngine

    return RolloutEngine(scene_from_cfg(cfg), nthread=cfg["parallel"]["nthread"])


def cmd_model(args, cfg) -> int:
    from .config import scene_from_cfg
    from .robot import build_scene

    scene = scene_from_cfg(cfg)
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(build_scene(scene))
    units = scene.design.units()
    print(f"wrote {out}: {units.n} units, length {units.total_length:.3f} m, gamma {units.gamma:.4f}, "
          f"b {units.b:.4f}, delta-theta {np.degrees(units.delta_theta):.2f} deg")
    return 0


def _read_commands(args, nstep: int, dt: float, motor=None, stroke_mm: Optional[float] = None) -> np.ndarray:
    """(nstep, 2) cable positions u in [0, 1] at every physics step ``dt`` (s) while ``motor`` executes the
    commands of --constant or --commands: a .npy (n, 2) of u spread over the rollout, a CSV ``t_s,u_L,u_R``
    (s, then u; e.g. solve's commands_100hz.csv) or a hardware export CSV ``t_s,left_mm,right_mm`` (mm, u =
    mm / ``stroke_mm``). Each command is held until the next; a rate-limited ``motor`` (a MotorSpec, as the
    rollout's) is sent the held command at its command rate and follows it at its rate limit, an ideal one
    (None) is at the held command."""
    from .hardware.export import CSV_HEADER, held_setpoints, read_trial_csv

    if args.commands is None:
        times, data = np.zeros(1), np.clip(np.atleast_2d(args.constant), 0, 1)
    elif Path(args.commands).suffix == ".npy":
        path = Path(args.commands)
        data = np.load(path, allow_pickle=False)
        times = np.linspace(0, (nstep - 1) * dt, len(data))
    else:
        path = Path(args.commands)
        with open(path) as f:
            header = f.readline().strip()
        if header == CSV_HEADER:  # a hardware export file: displacements in mm
            times, mm = read_trial_csv(path)
            data = mm / stroke_mm
        else:
            table = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
            if table.shape[1] != 3:
                raise SystemExit(f"{path}: expected columns t_s,u_L,u_R, got {table.shape[1]} columns")
            times, data = table[:, 0], table[:, 1:]
    if data.ndim != 2 or data.shape[1] != 2:
        raise SystemExit(f"{args.commands}: expected (n, 2) commands, got shape {data.shape}")
    return held_setpoints(times, data, nstep, dt, motor)


def cmd_simulate(args, cfg) -> int:
    from .config import motor_from_cfg
    from .viz import plot_rollout

    engine = _engine(cfg)
    horizon = args.horizon if args.horizon is not None else cfg["horizon_s"]
    nstep = engine.nstep_for(horizon)
    motor = None if args.ideal_motors else motor_from_cfg(cfg)
    commands = _read_commands(args, nstep, engine.timestep, motor, float(cfg["robot"]["stroke_mm"]))
    traj = engine.run(commands[None], tuple(args.object))
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    np.savez_compressed(out / "trajectory.npz", **{k: v for k, v in traj.__dict__.items()})
    fig = plot_rollout(traj, 0, engine.scene.object.radius_m,
                       title=f"object start ({args.object[0]:.3f}, {args.object[1]:.3f}) m")
    fig.savefig(out / "rollout.png", dpi=120)
    motors = ("ideal motors" if motor is None or not motor.limited else
              f"motors: {motor.command_rate_hz:g} Hz hold, {motor.rate_limit_mm_s:g} mm/s (actuation.motor)")
    print(f"wrote {out / 'trajectory.npz'} and {out / 'rollout.png'} ({motors})")
    print(f"diverged: {bool(traj.diverged[0])}; tip at end {np.round(traj.tip[0, -1], 4).tolist()} m; "
          f"object at end {np.round(traj.object_pos[0, -1], 4).tolist()} m; "
          f"units touching the object at end: {int(traj.unit_contact[0, -1].sum())}")
    return 1 if traj.diverged[0] else 0


# Short aliases accepted by `spirob-olr solve`, rewritten to the config keys.
SOLVE_ALIASES = {"object.x": "solve.x_m", "object.z": "solve.z_m", "budget": "optimizer.budget"}


def rewrite_aliases(overrides: Sequence[str]) -> list[str]:
    out = []
    for item in overrides:
        key, sep, value = item.partition("=")
        out.append(f"{SOLVE_ALIASES.get(key, key)}{sep}{value}")
    return out


class InputError(ValueError):
    """A bad command-line input, one line: key, value and what is allowed."""


def check_solve_inputs(cfg: dict[str, Any]):
    """Validate the config of ``spirob-olr solve`` (conf/solve.yaml composed) before any work.

    Returns (the validated pipeline config, the TaskCondition of setting ``setting`` at (solve.x_m, solve.z_m)).
    Raises :class:`InputError` (or the config's own ConfigError) naming the key. The object start must lie in
    the workspace box (``workspace``), within the robot's length of its base, and clear of the robot at rest;
    the reach map proper needs the simulator (its probe rollouts) and is the pipeline's sampling check.
    """
    from .conditions import TaskCondition, overlaps_rest_pose
    from .config import scene_from_cfg, workspace_from_cfg
    from .optim.registry import method_options
    from .pipeline.checks import check_config
    from .pipeline.settings import setting_of

    cfg = dict(cfg)
    setting = cfg.pop("setting")  # solve's own keys (setting, method, warm_start); the rest is the pipeline's
    refiner = cfg.pop("method")
    warm_start = cfg.pop("warm_start")
    if setting not in (cfg.get("settings") or {}):
        raise InputError(f"setting={setting}: unknown setting; allowed: {', '.join(cfg.get('settings') or {})}")
    if refiner not in (cfg.get("refiners") or {}):
        raise InputError(f"method={refiner}: unknown refiner; allowed: {', '.join(cfg.get('refiners') or {})}")
    needs = [name for name, required in method_options(cfg["refiners"][refiner]).items() if required]
    if needs:
        solo = [name for name, spec in cfg["refiners"].items() if not any(method_options(spec).values())]
        raise InputError(f"method={refiner}: needs {', '.join(needs)} at run time (earlier solutions), which a "
                         f"solve does not have; allowed: {', '.join(solo)}")
    budget = cfg.get("optimizer", {}).get("budget")
    if isinstance(budget, bool) or not isinstance(budget, int) or budget < 1:
        raise InputError(f"budget (optimizer.budget)={budget!r}: must be a positive integer number of rollouts")
    cfg = check_config(cfg)
    x, z = cfg["solve"]["x_m"], cfg["solve"]["z_m"]
    ws = workspace_from_cfg(cfg)
    for alias, key, value, (lo, hi) in (("object.x", "solve.x_m", x, ws.x_range_m),
                                        ("object.z", "solve.z_m", z, ws.z_range_m)):
        if not (math.isfinite(value) and lo <= value <= hi):
            raise InputError(f"{alias} ({key})={value} m: outside the workspace, allowed [{lo}, {hi}] m "
                             f"(workspace.{key[-3]}_range_m)")
    scene = scene_from_cfg(cfg)
    reach = scene.design.units().total_length  # the free body, past the clamped units
    if math.hypot(x, z) > reach:
        raise InputError(f"object.x, object.z (solve.x_m, solve.z_m)=({x}, {z}) m: {math.hypot(x, z):.3f} m from "
                         f"the base, beyond the robot's reach; allowed: within the free body's {reach:.3f} m "
                         f"(robot.length_m={scene.design.length_m} less robot.clamped_units)")
    if overlaps_rest_pose(scene.design.units(), x, z, scene.object.radius_m):
        raise InputError(f"object.x, object.z (solve.x_m, solve.z_m)=({x}, {z}) m: the object overlaps the "
                         f"robot at rest; allowed: at least its radius + 5 mm clear of the body")
    if warm_start is not None:
        _check_warm_start(Path(warm_start), cfg["model"]["start"])
        k, kind = cfg["model"]["start_candidates"], cfg["model"]["start"]
        if k != 1 and refiner != "cmaes" and kind.startswith("nearest"):
            raise InputError(f"model.start_candidates={k}: method={refiner} starts from one p; allowed: 1 "
                             f"(several start candidates of model.start={kind} are CMA-ES's first batch)")
    spec = setting_of(cfg, setting)  # names a bad direction or v_min as settings.<setting>.<key>
    if spec["task"] == "grasp":
        return cfg, TaskCondition.grasp(x, z)
    return cfg, TaskCondition.throw(x, z, spec["direction_deg"], spec["v_min_mps"])


def _check_warm_start(model_dir: Path, kind: str) -> None:
    """InputError unless ``model_dir`` holds what warm start ``kind`` (model.start) needs."""
    from .learn.config import START_KINDS
    from .learn.model import WEIGHTS_FILE
    from .pipeline.warmstart import PAIRS_FILE

    if kind not in START_KINDS:
        raise InputError(f"model.start={kind}: unknown warm start; allowed: {', '.join(START_KINDS)}")
    needs = {"mlp": WEIGHTS_FILE, "nearest": PAIRS_FILE, "nearest_mirror": PAIRS_FILE}.get(kind, WEIGHTS_FILE)
    if not (model_dir / needs).is_file():
        raise InputError(f"warm_start={model_dir}: no {needs} there for model.start={kind}; allowed: a directory "
                         f"written by the train_warmstart stage (models/warmstart)")


def solve_and_report(cfg: dict[str, Any], out: Path, track: bool = True) -> int:
    """Solve the condition of ``cfg`` (conf/solve.yaml composed) with the refiner ``method`` names
    (conf/refiner, CMA-ES by
    default; the common initial step is optimizer.sigma0) from the neutral p, or with ``warm_start`` (a trained
    model directory) from its ``model.start`` proposal (``model.start_candidates`` of them); write it into
    ``out``; with ``track``, log it as an MLflow run (:func:`log_solve_run`); returns the exit status."""
    from .config import problem_spec_from_cfg
    from .pipeline.solve import solve_with, write_solution
    from .sim import RolloutEngine

    composed = cfg
    refiner, warm_start = cfg["method"], cfg["warm_start"]
    cfg, condition = check_solve_inputs(cfg)
    spec = problem_spec_from_cfg(cfg)
    refiner = spec.refiners[refiner]
    problem = spec.problem(RolloutEngine(spec.scene, nthread=cfg["parallel"]["nthread"]), condition)
    x0 = None  # the neutral start
    if warm_start is not None:
        from .pipeline.warmstart import load_warm_start

        x0 = load_warm_start(warm_start).candidates([condition], cfg["model"]["start"],
                                                    cfg["model"]["start_candidates"])[0]
    opt = cfg["optimizer"]
    result = solve_with(problem, refiner, budget=opt["budget"], seed=cfg["seed"], scale=spec.sigma0,
                        stop_on_success=opt["stop_on_success"], x0=x0)
    summary = write_solution(problem, result, out)
    n = summary["evaluations"]
    if summary["success"]:
        verdict = f"verified success after {n} rollouts (first success at {summary['evals_to_success']})"
    elif summary["success_at_timestep"]:
        verdict = (f"no verified success within {n} rollouts (the kept p passes at the engine's timestep but "
                   f"fails the re-check at timestep / {summary['verify_timestep_divisor']})")
    else:
        verdict = f"no verified success within {n} rollouts"
    # the saved p's cost (the first success's when one was found), not the lowest the search saw
    print(f"{condition.condition_id}: {verdict}, cost {summary['cost']:.3f}, {summary['wall_time_s']:.1f} s")
    print(f"wrote {out}/solution.json, commands_100hz.csv, solve.png")
    if track and log_solve_run(composed, out):
        print(f"logged to MLflow: {composed['tracking']['store']}, experiment {solve_experiment(composed)}")
    return 0 if summary["success"] else EXIT_NO_SUCCESS


SOLVE_METRICS = ("success", "success_at_timestep", "evaluations", "evals_to_success", "cost", "best_cost",
                 "start_cost", "wall_time_s")
"""The entries of solution.json a solve's MLflow run holds as metrics (``evaluations``: rollouts)."""


def solve_experiment(cfg: dict[str, Any]) -> str:
    """The MLflow experiment of ``solve`` runs: ``<tracking.experiment>-solve``, beside the pipeline's."""
    return f"{cfg['tracking']['experiment']}-solve"


def log_solve_run(cfg: dict[str, Any], out: Path, parent_run_id: Optional[str] = None,
                  tags: Optional[dict[str, str]] = None, name: Optional[str] = None) -> Optional[str]:
    """Log the solve written into ``out`` (its solution.json) as a run of :func:`solve_experiment` in the store
    ``tracking.store`` (relative to the working directory): ``cfg`` (the composed config) as params,
    :data:`SOLVE_METRICS` as metrics, solution.json and commands_100hz.csv as artifacts. The solution is on disk
    already, so a store that cannot be written is a warning, not a failure; returns the run id (None then)."""
    import json

    from mlflow.exceptions import MlflowException

    from .tracking import git_commit, log_run, tracking_uri

    summary = json.loads((Path(out) / "solution.json").read_text())
    store = cfg["tracking"]["store"]
    try:
        return log_run(tracking_uri(store), solve_experiment(cfg), name or summary["condition_id"], params=cfg,
                       metrics={k: summary.get(k) for k in SOLVE_METRICS},
                       tags={"command": "solve", "condition_id": summary["condition_id"],
                             "output_dir": str(Path(out).resolve()), **git_commit(REPO_CONF.parent), **(tags or {})},
                       artifacts=[Path(out) / "solution.json", Path(out) / "commands_100hz.csv"],
                       parent_run_id=parent_run_id)
    except (MlflowException, OSError) as err:
        print(f"spirob-olr: warning: {out} is written but not logged to the MLflow store {store}: "
              f"{str(err).strip().splitlines()[0] if str(err).strip() else type(err).__name__}", file=sys.stderr)
        return None


# @hydra.main returns nothing: the run (or, for --multirun, the SweepSummary callback) leaves its exit status here.
_solve_status = [EXIT_NO_SUCCESS]


def solve_job(cfg) -> int:
    """The Hydra task of ``spirob-olr solve``: one solve into this job's output directory (hydra.run / sweep dir)."""
    from hydra.core.hydra_config import HydraConfig
    from hydra.types import RunMode
    from omegaconf import OmegaConf

    hydra_cfg = HydraConfig.get()
    # a sweep's jobs run in parallel processes, and SQLite takes one writer: SweepSummary logs them at the end
    _solve_status[0] = solve_and_report(OmegaConf.to_container(cfg, resolve=True),
                                        Path(hydra_cfg.runtime.output_dir), track=hydra_cfg.mode != RunMode.MULTIRUN)
    return _solve_status[0]


class SweepSummary(Callback):
    """Hydra callback (``hydra.callbacks`` in conf/solve.yaml): at the end of a ``--multirun`` it writes
    sweep_summary.csv and .json (one row per job: overrides, success, rollouts, cost) into the sweep directory,
    and logs the sweep as an MLflow run with one nested run per job that wrote a solution (:func:`log_solve_run`).

    The exit status of the sweep is 0 when every job found a verified success, else 3.
    """

    def on_multirun_start(self, config, **kwargs) -> None:
        self.started = time.time()  # job directories written before this belong to an earlier sweep

    def on_multirun_end(self, config, **kwargs) -> None:
        from .pipeline.solve import sweep_rows, write_sweep_summary

        sweep_dir = Path(config.hydra.sweep.dir)
        rows = sweep_rows(sweep_dir, since=self.started)
        write_sweep_summary(rows, sweep_dir)
        solved = sum(bool(r["success"]) for r in rows)
        _solve_status[0] = 0 if rows and solved == len(rows) else EXIT_NO_SUCCESS
        print(f"sweep: {solved}/{len(rows)} jobs with a verified success; wrote {sweep_dir}/sweep_summary.csv, .json")
        self._log(config, rows, sweep_dir, solved)

    @staticmethod
    def _log(config, rows: list[dict], sweep_dir: Path, solved: int) -> None:
        from mlflow.exceptions import MlflowException
        from omegaconf import OmegaConf

        from .tracking import log_run, tracking_uri

        cfg = OmegaConf.to_container(config, resolve=False)
        cfg.pop("hydra", None)
        overrides = " ".join(config.hydra.overrides.task)
        try:  # the parent first, ended once its jobs are in: a stopped sweep leaves it RUNNING, not FINISHED
            parent = log_run(tracking_uri(cfg["tracking"]["store"]), solve_experiment(cfg), f"sweep {sweep_dir.name}",
                             params={"overrides": overrides, "sweep_dir": str(sweep_dir.resolve())},
                             metrics={"jobs": len(rows), "successes": solved}, tags={"command": "solve --multirun"},
                             status=None)
        except (MlflowException, OSError) as err:
            print(f"spirob-olr: warning: the sweep is not logged to MLflow: {str(err).strip()[:200]}", file=sys.stderr)
            return
        for row in rows:
            job_dir = Path(row["dir"])
            if (job_dir / "solution.json").is_file():
                job_cfg = OmegaConf.to_container(OmegaConf.load(job_dir / ".hydra" / "config.yaml"), resolve=True)
                log_solve_run(job_cfg, job_dir, parent_run_id=parent, name=f"job {row['job']}: {row['condition_id']}",
                              tags={"job": str(row["job"]), "overrides": row["overrides"]})
        from mlflow.tracking import MlflowClient

        MlflowClient(tracking_uri(cfg["tracking"]["store"])).set_terminated(parent, "FINISHED")
        print(f"logged to MLflow: {cfg['tracking']['store']}, experiment {solve_experiment(cfg)}, run "
              f"'sweep {sweep_dir.name}' with {sum(Path(r['dir'], 'solution.json').is_file() for r in rows)} jobs")


def _refuse_options(options: Sequence[str]) -> int:
    print(f"spirob-olr: error: unknown option(s) {list(options)}; config overrides look like key=value",
          file=sys.stderr)
    return EXIT_BAD_INPUT


def _is_hydra_override(item: str) -> bool:
    key = item.lstrip("+~").partition("=")[0]
    return key == "hydra" or key.startswith(("hydra.", "hydra/"))


def solve_jobs(overrides: Sequence[str], multirun: bool) -> list[list[str]]:
    """The overrides of every job Hydra will run: the one run, or the sweep expanded as Hydra's basic sweeper
    does (Hydra's own ``hydra.*`` overrides are not swept; they go to every job)."""
    if not multirun:
        return [list(overrides)]
    from hydra._internal.core_plugins.basic_sweeper import BasicSweeper
    from hydra.core.override_parser.overrides_parser import OverridesParser

    fixed = [o for o in overrides if _is_hydra_override(o)]
    swept = OverridesParser.create().parse_overrides([o for o in overrides if not _is_hydra_override(o)])
    return [fixed + job for batch in BasicSweeper.split_arguments(swept, None) for job in batch]


def solve_main(hydra_args: Sequence[str], out: Optional[str], config_dir: Optional[str], verbose: bool) -> int:
    """``spirob-olr solve``: check every job's input first (exit 2, one line), then run the Hydra app on them."""
    import hydra
    from hydra._internal.utils import get_args_parser  # Hydra's own command line: flags and overrides

    flags, unknown = get_args_parser().parse_known_args(list(hydra_args))
    if unknown:
        return _refuse_options(unknown)
    multirun = flags.multirun or "hydra.mode=MULTIRUN" in flags.overrides
    # --out: the one run's directory, or the sweep's (default ${solve.out}_sweep/<time>, conf/solve.yaml)
    overrides = rewrite_aliases(flags.overrides) + ([f"hydra.sweep.dir={out}" if multirun else f"solve.out={out}"]
                                                    if out else [])
    conf = find_config_dir(config_dir)
    inspects = bool(flags.help or flags.hydra_help or flags.cfg or flags.info or flags.shell_completion)
    if not inspects:  # a run or a sweep
        job = overrides
        try:
            for job in solve_jobs(overrides, multirun):
                check_solve_inputs(load_config(job, str(conf), "solve"))
        except Exception as err:
            return _bad_input(err, verbose, job, str(conf), "solve")
    app = hydra.main(config_path=str(conf), config_name="solve", version_base="1.3")(solve_job)
    given = set(flags.overrides)
    saved, sys.argv = sys.argv, ["spirob-olr solve", *[a for a in hydra_args if a not in given], *overrides]
    _solve_status[0] = EXIT_NO_SUCCESS
    try:
        app()  # reads sys.argv, as @hydra.main does
    finally:
        sys.argv = saved
    return 0 if inspects else _solve_status[0]


RECORD_DIRS = ("data/experts/", "results/refine_eval/", "results/ablations/")
"""Output folders of the per-condition stages: each JSON file in them is a record (one nested MLflow run)."""


def committed_stages(repo: Path) -> tuple[list, dict[str, Any], list[Path]]:
    """(a :class:`~spirob_olr.tracking.StageSnapshot` per stage of ``repo``'s dvc.yaml that has run (in dvc.lock, or
    with outputs on disk), the validated params.yaml, the record files no stage writes): each snapshot with the
    whole config, its dvc.lock entry, tags ``profile``, ``git_commit``, ``git_dirty``, its metrics files
    (``metrics:`` outputs) and its record files (the JSON files of its outputs under :data:`RECORD_DIRS`)."""
    from dvc.repo import Repo

    from .pipeline.checks import check_config
    from .tracking import StageSnapshot, git_commit

    for name in ("dvc.yaml", "dvc.lock", "params.yaml"):
        if not (repo / name).is_file():
            raise InputError(f"--repo={repo}: no {name} there; allowed: a checkout of the pipeline "
                             f"(dvc.yaml, dvc.lock, params.yaml)")
    cfg = check_config(yaml.safe_load((repo / "params.yaml").read_text()))
    lock = (yaml.safe_load((repo / "dvc.lock").read_text()) or {}).get("stages") or {}
    tags = {"profile": cfg["profile"]["name"], **git_commit(repo)}
    with Repo(str(repo)) as dvc_repo:  # expands foreach / matrix stages as `dvc repro` does
        stages = list(dvc_repo.index.stages)
    snapshots, claimed = [], set()
    for stage in stages:
        metric_files, record_files = [], []
        for out in stage.outs:
            rel, path = str(out.def_path), repo / str(out.def_path)
            if out.metric and path.is_file():
                metric_files.append(path)
            elif path.is_dir() and f"{rel}/".startswith(RECORD_DIRS):
                record_files.extend(sorted(path.glob("*.json")))
        if stage.name not in lock and not (metric_files or record_files):  # never run: nothing committed
            continue
        claimed.update(record_files)
        snapshots.append(StageSnapshot(stage.name, cfg, lock.get(stage.name), tags, tuple(metric_files),
                                       tuple(record_files)))
    orphans = sorted(p for d in RECORD_DIRS for p in (repo / d).rglob("*.json") if p not in claimed)
    return snapshots, cfg, orphans


def cmd_mlflow_rebuild(args) -> int:
    """``spirob-olr mlflow-rebuild``: the MLflow store of a checkout (``tracking.store`` of its params.yaml) from
    its committed records and metrics (:func:`~spirob_olr.tracking.rebuild_store`)."""
    from .pipeline.parallel import RecordError, read_record
    from .tracking import rebuild_store, tracking_uri

    start = time.perf_counter()
    repo = Path(args.repo).resolve()
    snapshots, cfg, orphans = committed_stages(repo)
    store = repo / cfg["tracking"]["store"]
    try:
        counts = rebuild_store(tracking_uri(store), cfg["tracking"]["experiment"], snapshots, repo, read_record)
    except RecordError as err:  # raised before the store is written
        raise InputError(f"{err}; allowed: a record as its stage wrote it (restore the committed file with git)") \
            from None
    print(f"{store}: experiment {cfg['tracking']['experiment']}: {counts['stages']} stage runs, "
          f"{counts['conditions']} condition runs from the committed records; logged now "
          f"{counts['logged_stages']} + {counts['logged_conditions']}, replaced {counts['deleted']}; "
          f"{time.perf_counter() - start:.1f} s")
    if orphans:  # e.g. the outputs of a stage removed from dvc.yaml: no stage run to nest them in
        folders = sorted({p.parent.relative_to(repo).as_posix() for p in orphans})
        print(f"spirob-olr: warning: {len(orphans)} record files are no output of a stage of dvc.yaml, not logged: "
              f"{', '.join(folders)}", file=sys.stderr)
    print(f"browse: mlflow ui --backend-store-uri {tracking_uri(store)}")
    return 0


def cmd_compose_params(args, cfg) -> int:
    text = yaml.safe_dump(cfg, sort_keys=False)
    out = Path(args.out)
    if args.check:
        current = out.read_text() if out.exists() else ""
        if current != text:
            print(f"{out} is out of date with conf/; run `spirob-olr compose-params`", file=sys.stderr)
            return 1
        print(f"{out} matches conf/")
        return 0
    out.write_text(text)
    print(f"wrote {out}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="spirob-olr", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--config-dir", help="Hydra config directory (default ./conf)")
    parser.add_argument("--verbose", action="store_true",
                        help="show the traceback of an error (also HYDRA_FULL_ERROR=1); may follow the command")
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("model", help="write the MJCF of the configured design")
    p.add_argument("--out", default="robot.xml")
    p.set_defaults(func=cmd_model)

    p = sub.add_parser("simulate", help="run one rollout and write the trajectory and a plot")
    src = p.add_mutually_exclusive_group()
    src.add_argument("--constant", nargs=2, type=float, metavar=("U_L", "U_R"), default=[1.0, 0.0],
                     help="constant commands in [0, 1] (default 1 0: full left pull)")
    src.add_argument("--commands", help=".npy (n, 2), CSV with header and columns t_s,u_L,u_R (s, -, -; solve's "
                                        "commands_100hz.csv) or a hardware export CSV t_s,left_mm,right_mm")
    p.add_argument("--ideal-motors", action="store_true",
                   help="cables follow the commands exactly (no 100 Hz hold, no rate limit); default: the "
                        "configured motors (actuation.motor), as in every rollout of the pipeline and solve")
    p.add_argument("--object", nargs=2, type=float, metavar=("X", "Z"), default=[-0.04, 0.40],
                   help="object start in metres (default -0.04 0.40)")
    p.add_argument("--horizon", type=float, help="seconds (default: horizon_s from the config)")
    p.add_argument("--out", default="outputs/simulate")
    p.set_defaults(func=cmd_simulate)

    # solve's --help is Hydra's (conf/solve.yaml, hydra.help): everything after `solve` but --out is Hydra's
    p = sub.add_parser("solve", add_help=False,
                       help="CMA-ES for one condition of a setting, a Hydra app (e.g. setting=throw90 object.x=0.1 "
                            "object.z=0.3; --multirun sweeps; --help for more)")
    p.add_argument("--out", help="output directory (default: solve.out from the config)")
    p.set_defaults(func=None)

    p = sub.add_parser("mlflow-rebuild", help="rebuild the MLflow store (tracking.store) of a checkout from its "
                                              "committed records and metrics; run twice, it adds nothing")
    p.add_argument("--repo", default=".", help="the checkout (default: the working directory)")
    p.set_defaults(func=None)

    p = sub.add_parser("compose-params", help="compose conf/ into params.yaml (what `dvc exp run` does)")
    p.add_argument("--out", default="params.yaml")
    p.add_argument("--check", action="store_true", help="exit 1 if the file differs from conf/")
    p.set_defaults(func=cmd_compose_params)

    from .hardware.commands import add_commands  # render, hardware {export, run, evaluate}

    add_commands(sub)
    return parser


def _override_value(overrides: Sequence[str], key: str) -> Optional[str]:
    for item in overrides:
        k, sep, value = item.lstrip("+~").partition("=")
        if sep and k == key:
            return value
    return None


def _known_keys(key: str, overrides: Sequence[str], config_dir: Optional[str], config_name: str) -> str:
    """The keys next to ``key`` in the config composed without the override of ``key``."""
    try:
        node: Any = load_config([o for o in overrides if o.lstrip("+~").partition("=")[0] != key], config_dir,
                                config_name)
    except Exception:  # another override is bad too: name the top-level keys of the defaults
        node = load_config([], config_dir, config_name)
    parts, where = key.split(".")[:-1], ""
    for part in parts:
        if not isinstance(node, dict) or part not in node:
            break
        node, where = node[part], f"{where}{part}."
    names = sorted(node) if isinstance(node, dict) else []
    return f"the keys of {where.rstrip('.') or 'the config'}: {', '.join(where + n for n in names)}"


def _wrong_type_line(key: str, text: str) -> Optional[str]:
    """``key=value: wrong type ...`` from OmegaConf's conversion message in ``text``, or None."""
    typed = re.search(r"Value '([^']*)' of type '(\w+)' could not be converted to (\w+)", text)
    if not typed:
        return None
    alias = {v: k for k, v in SOLVE_ALIASES.items()}.get(key)
    name = f"{alias} ({key})" if alias else key
    return f"{name}={typed[1]!r}: wrong type {typed[2]}; allowed: a value of type {typed[3]}"


def input_error_line(err: BaseException, overrides: Sequence[str] = (), config_dir: Optional[str] = None,
                     config_name: str = "config") -> Optional[str]:
    """One line for a bad-input error (key, value, what is allowed), or None when ``err`` is not one."""
    from hydra.errors import ConfigCompositionException, MissingConfigException

    from .conditions import ConditionError
    from .robot.design import DesignError

    first = str(err).strip().splitlines()[0] if str(err).strip() else type(err).__name__
    if isinstance(err, MissingConfigException):
        group = re.search(r"Could not find '([^'/]+)/([^']+)'", str(err))
        if group:
            options = ", ".join(err.options or [])
            return f"{group[1]}={group[2]}: unknown {group[1]}; allowed: {options}"
        return first
    if isinstance(err, ConfigCompositionException):
        key = re.search(r"Could not override '([^']+)'", str(err))
        if key:
            return (f"{key[1]}={_override_value(overrides, key[1])}: no such config key; "
                    f"allowed: {_known_keys(key[1], overrides, config_dir, config_name)}")
        merged = re.search(r"Error merging override ([^=\s]+)=", str(err))  # a typed group refused the value
        return (merged and _wrong_type_line(merged[1], str(err.__cause__))) or first
    if isinstance(err, (InputError, DesignError, ConditionError)):  # ConfigError is a DesignError
        key = re.search(r"full_key: (\S+)", str(err))
        return (key and _wrong_type_line(key[1], str(err))) or " ".join(str(err).split())
    return None


def _bad_input(err: Exception, verbose: bool, overrides: Sequence[str], config_dir: Optional[str],
               config_name: str = "config") -> int:
    """Bad input: print one line and return exit status 2; re-raise anything else, or anything with ``verbose``."""
    line = input_error_line(err, overrides, config_dir, config_name)
    if line is None or verbose:
        raise err
    print(f"spirob-olr: error: {line}", file=sys.stderr)
    return EXIT_BAD_INPUT


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Run the command; returns its exit status (see the module docstring)."""
    args, overrides = build_parser().parse_known_args(argv)
    verbose = args.verbose or "--verbose" in overrides or os.environ.get("HYDRA_FULL_ERROR") == "1"
    overrides = [o for o in overrides if o != "--verbose"]
    if args.command == "solve":
        return solve_main(overrides, args.out, args.config_dir, verbose)
    bad = [o for o in overrides if o.startswith("-")]
    if bad:
        return _refuse_options(bad)
    if args.command == "mlflow-rebuild":
        if overrides:
            print(f"spirob-olr: error: mlflow-rebuild takes no config overrides, got {overrides}; it reads the "
                  "checkout's params.yaml (--repo)", file=sys.stderr)
            return EXIT_BAD_INPUT
        try:
            return cmd_mlflow_rebuild(args)
        except Exception as err:
            return _bad_input(err, verbose, [], args.config_dir)
    try:
        cfg = load_config(overrides, args.config_dir)
        return args.func(args, cfg)
    except Exception as err:
        return _bad_input(err, verbose, overrides, args.config_dir)


if __name__ == "__main__":
    sys.exit(main())
