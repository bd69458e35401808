"""The ``spirob-olr`` console script.

Every command composes the Hydra config in ``conf/`` (the one in the working
directory, else the repository's) and accepts Hydra-style overrides after its
options, e.g. ``spirob-olr model --out robot.xml robot.length_m=0.3``.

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
from pathlib import Path
from typing import Any, Optional, Sequence

import numpy as np
import yaml

__all__ = ["main", "load_config", "find_config_dir", "InputError", "check_solve_inputs",
           "EXIT_BAD_INPUT", "EXIT_NO_SUCCESS"]

EXIT_BAD_INPUT = 2
EXIT_NO_SUCCESS = 3

REPO_CONF = Path(__file__).resolve().parents[2] / "conf"


def find_config_dir(explicit: Optional[str] = None) -> Path:
    """``explicit``, else ./conf, else the repository's conf/ (editable installs)."""
    for candidate in ([Path(explicit)] if explicit else []) + [Path.cwd() / "conf", REPO_CONF]:
        if (candidate / "config.yaml").is_file():
            return candidate.resolve()
    raise SystemExit(f"no Hydra config found (looked for config.yaml in {explicit or './conf'} and {REPO_CONF})")


def load_config(overrides: Sequence[str] = (), config_dir: Optional[str] = None) -> dict[str, Any]:
    """Compose ``conf/config.yaml`` with Hydra overrides into a plain dict."""
    from hydra import compose, initialize_config_dir
    from omegaconf import OmegaConf

    with initialize_config_dir(config_dir=str(find_config_dir(config_dir)), version_base="1.3"):
        cfg = compose(config_name="config", overrides=list(overrides))
    return OmegaConf.to_container(cfg, resolve=True)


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
    # zero-order hold: the sample in force at each physics step
    t = np.arange(nstep) * dt
    idx = np.clip(np.searchsorted(times, t, side="right") - 1, 0, len(data) - 1)
    return np.clip(data[idx], 0.0, 1.0)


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
SOLVE_ALIASES = {"object.x": "solve.x_m", "object.z": "solve.z_m", "direction_deg": "task.direction_deg",
                 "v_min": "task.v_min_mps", "budget": "optimizer.budget", "seed": "seed"}


def rewrite_aliases(overrides: Sequence[str]) -> list[str]:
    out = []
    for item in overrides:
        key, sep, value = item.partition("=")
        out.append(f"{SOLVE_ALIASES.get(key, key)}{sep}{value}")
    return out


class InputError(ValueError):
    """A bad command-line input, one line: key, value and what is allowed."""


def check_solve_inputs(cfg: dict[str, Any]):
    """Validate the config and the condition of ``spirob-olr solve`` before any work; returns the TaskCondition.

    Raises :class:`InputError` (or the config's own ConfigError) naming the key. The object start must lie in
    the workspace box (``workspace``), within the robot's length of its base, and clear of the robot at rest;
    the reach map proper needs the simulator (its probe rollouts) and is the pipeline's sampling check.
    """
    from .conditions import ConditionError, overlaps_rest_pose
    from .config import condition_from_cfg, scene_from_cfg, workspace_from_cfg
    from .pipeline.checks import check_config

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
    try:
        return condition_from_cfg(cfg, x, z)
    except ConditionError as err:  # named by its field: name the command-line key too
        field = str(err).split(" ", 1)[0].split("=", 1)[0]
        key = {"v_min_mps": "v_min (task.v_min_mps)", "direction_deg": "direction_deg (task.direction_deg)"}.get(field)
        raise InputError(f"{key}: {err}" if key else str(err)) from None


def cmd_solve(args, cfg) -> int:
    from .config import cmaes_from_cfg, problem_from_cfg
    from .pipeline.solve import solve_condition, write_solution

    condition = check_solve_inputs(cfg)
    engine = _engine(cfg)
    problem = problem_from_cfg(cfg, engine, condition)
    opt = cfg["optimizer"]
    result = solve_condition(problem, cmaes_from_cfg(cfg), budget=opt["budget"], seed=cfg["seed"],
                             stop_on_success=opt["stop_on_success"])
    out = Path(args.out or cfg["solve"]["out"])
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

    p = sub.add_parser("solve", help="CMA-ES for one task condition (e.g. task=grasp object.x=0.1 object.z=0.3)",
                       description="Solve one condition from the neutral start. Overrides: task=grasp|throw, "
                                   "object.x=, object.z= (m), direction_deg=, v_min= (m/s), budget=, seed=, "
                                   "or any config key. Exit status: 0 verified success (it passes the success "
                                   "test at sim.timestep_s and at sim.timestep_s / success.verify_timestep_divisor), "
                                   f"{EXIT_NO_SUCCESS} no verified success within the budget, {EXIT_BAD_INPUT} "
                                   "bad input (object outside the workspace or reach, bad budget, unknown key "
                                   "or option, wrong type), checked before any work.")
    p.add_argument("--out", help="output directory (default: solve.out from the config)")
    p.set_defaults(func=cmd_solve)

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


def _known_keys(key: str, overrides: Sequence[str], config_dir: Optional[str]) -> str:
    """The keys next to ``key`` in the config composed without the override of ``key``."""
    try:
        node: Any = load_config([o for o in overrides if o.lstrip("+~").partition("=")[0] != key], config_dir)
    except Exception:  # another override is bad too: name the top-level keys of the defaults
        node = load_config([], config_dir)
    parts, where = key.split(".")[:-1], ""
    for part in parts:
        if not isinstance(node, dict) or part not in node:
            break
        node, where = node[part], f"{where}{part}."
    names = sorted(node) if isinstance(node, dict) else []
    return f"the keys of {where.rstrip('.') or 'the config'}: {', '.join(where + n for n in names)}"


def input_error_line(err: BaseException, overrides: Sequence[str] = (),
                     config_dir: Optional[str] = None) -> Optional[str]:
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
                    f"allowed: {_known_keys(key[1], overrides, config_dir)}")
        return first
    if isinstance(err, (InputError, DesignError, ConditionError)):  # ConfigError is a DesignError
        text = str(err)
        typed = re.search(r"Value '([^']*)' of type '(\w+)' could not be converted to (\w+)", text)
        key = re.search(r"full_key: (\S+)", text)
        if typed and key:
            alias = {v: k for k, v in SOLVE_ALIASES.items() if k != v}.get(key[1])
            name = f"{alias} ({key[1]})" if alias else key[1]
            return f"{name}={typed[1]!r}: wrong type {typed[2]}; allowed: a value of type {typed[3]}"
        return " ".join(text.split())
    return None


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Run the command; returns its exit status (see the module docstring)."""
    args, overrides = build_parser().parse_known_args(argv)
    verbose = args.verbose or "--verbose" in overrides or os.environ.get("HYDRA_FULL_ERROR") == "1"
    overrides = [o for o in overrides if o != "--verbose"]
    bad = [o for o in overrides if o.startswith("-")]
    if bad:
        print(f"spirob-olr: error: unknown option(s) {bad}; config overrides look like key=value", file=sys.stderr)
        return EXIT_BAD_INPUT
    if args.command == "solve":
        overrides = rewrite_aliases(overrides)
    try:
        cfg = load_config(overrides, args.config_dir)
        return args.func(args, cfg)
    except Exception as err:  # bad input: one line, unless asked for the traceback
        line = input_error_line(err, overrides, args.config_dir)
        if line is None or verbose:
            raise
        print(f"spirob-olr: error: {line}", file=sys.stderr)
        return EXIT_BAD_INPUT


if __name__ == "__main__":
    sys.exit(main())
