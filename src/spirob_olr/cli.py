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


def _read_commands(args, nstep: int, dt: float) -> np.ndarray:
    """(nstep, 2) commands from --constant or a file (.npy (n, 2) or CSV t,u_L,u_R), held between samples."""
    from .hardware.export import zoh_commands

    if args.commands is None:
        return np.tile(np.clip(args.constant, 0, 1), (nstep, 1))
    path = Path(args.commands)
    if path.suffix == ".npy":
        data = np.load(path, allow_pickle=False)
        times = np.linspace(0, (nstep - 1) * dt, len(data))
    else:
        table = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
        if table.shape[1] != 3:
            raise SystemExit(f"{path}: expected columns t,u_L,u_R, got {table.shape[1]} columns")
        times, data = table[:, 0], table[:, 1:]
    if data.ndim != 2 or data.shape[1] != 2:
        raise SystemExit(f"{path}: expected (n, 2) commands, got shape {data.shape}")
    return zoh_commands(times, data, 1.0, dt, duration_s=nstep * dt)  # u in [0, 1]: a stroke of 1


def cmd_simulate(args, cfg) -> int:
    from .viz import plot_rollout

    engine = _engine(cfg)
    horizon = args.horizon if args.horizon is not None else cfg["horizon_s"]
    nstep = engine.nstep_for(horizon)
    commands = _read_commands(args, nstep, engine.timestep)
    traj = engine.run(commands[None], tuple(args.object))
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    np.savez_compressed(out / "trajectory.npz", **{k: v for k, v in traj.__dict__.items()})
    fig = plot_rollout(traj, 0, engine.scene.object.radius_m,
                       title=f"object start ({args.object[0]:.3f}, {args.object[1]:.3f}) m")
    fig.savefig(out / "rollout.png", dpi=120)
    print(f"wrote {out / 'trajectory.npz'} and {out / 'rollout.png'}")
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
    reach = scene.design.length_m
    if math.hypot(x, z) > reach:
        raise InputError(f"object.x, object.z (solve.x_m, solve.z_m)=({x}, {z}) m: {math.hypot(x, z):.3f} m from "
                         f"the base, beyond the robot's reach; allowed: within robot.length_m={reach} m")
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


def solve_and_report(cfg: dict[str, Any], out: Path) -> int:
    """Solve the condition of ``cfg`` (conf/solve.yaml composed) with the refiner ``method`` names
    (conf/refiner, CMA-ES by
    default; the common initial step is optimizer.sigma0) from the neutral p, or with ``warm_start`` (a trained
    model directory) from its ``model.start`` proposal (``model.start_candidates`` of them); write it into
    ``out``; returns the exit status."""
    from .config import problem_spec_from_cfg
    from .pipeline.solve import solve_with, write_solution
    from .sim import RolloutEngine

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
    print(f"{condition.condition_id}: {verdict}, best cost {summary['best_cost']:.3f}, "
          f"{summary['wall_time_s']:.1f} s")
    print(f"wrote {out}/solution.json, commands_100hz.csv, solve.png")
    return 0 if summary["success"] else EXIT_NO_SUCCESS


# @hydra.main returns nothing: the run (or, for --multirun, the SweepSummary callback) leaves its exit status here.
_solve_status = [EXIT_NO_SUCCESS]


def solve_job(cfg) -> int:
    """The Hydra task of ``spirob-olr solve``: one solve into this job's output directory (hydra.run / sweep dir)."""
    from hydra.core.hydra_config import HydraConfig
    from omegaconf import OmegaConf

    _solve_status[0] = solve_and_report(OmegaConf.to_container(cfg, resolve=True),
                                        Path(HydraConfig.get().runtime.output_dir))
    return _solve_status[0]


class SweepSummary(Callback):
    """Hydra callback (``hydra.callbacks`` in conf/solve.yaml): at the end of a ``--multirun`` it writes
    sweep_summary.csv and .json (one row per job: overrides, success, rollouts, cost) into the sweep directory.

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
    overrides = rewrite_aliases(flags.overrides) + ([f"solve.out={out}"] if out else [])
    conf = find_config_dir(config_dir)
    inspects = bool(flags.help or flags.hydra_help or flags.cfg or flags.info or flags.shell_completion)
    if not inspects:  # a run or a sweep
        job = overrides
        try:
            for job in solve_jobs(overrides, flags.multirun or "hydra.mode=MULTIRUN" in overrides):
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
    src.add_argument("--commands", help=".npy (n, 2) or CSV with header and columns t,u_L,u_R (s, -, -)")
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
    try:
        cfg = load_config(overrides, args.config_dir)
        return args.func(args, cfg)
    except Exception as err:
        return _bad_input(err, verbose, overrides, args.config_dir)


if __name__ == "__main__":
    sys.exit(main())
