"""Shared by the benchmarks: their Hydra app, their random parameter draws, a rollout measure, and their reports.

Every benchmark is a Hydra app (:func:`benchmark_main`) on conf/benchmark/<name>.yaml: the pipeline's config
(conf/config.yaml) plus the benchmark's own options under ``benchmark:``, with Hydra's command line, e.g.
``python benchmarks/timestep_sensitivity.py benchmark.samples=48 --multirun robot.damping_ratio=0.6,1.0``.
Benchmarks write their own figures: <benchmark.report_dir>/<name>.{json,md} (reports/benchmarks/ by
default), indexed in <benchmark.report_dir>.md (reports/benchmarks.md).

Figures are never pasted by hand: every run of a benchmark rewrites its
report with the commit, the overrides it ran with and the time it ran.
"""

from __future__ import annotations

import datetime
import json
import math
import os
import re
import subprocess
import sys
from pathlib import Path
from typing import Any, Callable, Mapping, Optional, Sequence

import numpy as np
import yaml

from spirob_olr.cli import EXIT_BAD_INPUT, InputError, input_error_line, load_config, solve_jobs
from spirob_olr.config import bounds_from_cfg

ROOT = Path(__file__).resolve().parents[1]
CONF = ROOT / "conf"

# task(cfg, opts, overrides): the pipeline config (without `benchmark`), the checked options, the job's overrides
Task = Callable[[dict, dict, list], None]
# validate(opts): raises InputError naming the key of an option whose value is out of range
Validate = Callable[[dict], None]


def _checked(key: str, value: Any, default: Any, allowed: Optional[Sequence[str]]) -> Any:
    """``value`` of option ``key`` if it has the type of ``default`` (a float option takes an int, as a float;
    a null default anything; a list's items that of its first item) and is one of ``allowed``; else InputError."""
    if isinstance(default, list):
        if not isinstance(value, list):
            raise InputError(f"{key}={value!r}: wrong type {type(value).__name__}; allowed: a list like {default}")
        return [_checked(key, item, default[0] if default else None, allowed) for item in value]
    if default is None:
        return value
    want = float if isinstance(default, float) else type(default)
    if want is float and isinstance(value, int) and not isinstance(value, bool):
        value = float(value)
    if not isinstance(value, want) or (isinstance(value, bool) and want is not bool):
        raise InputError(f"{key}={value!r}: wrong type {type(value).__name__}; allowed: a value of type "
                         f"{want.__name__}")
    if allowed is not None and value not in allowed:
        raise InputError(f"{key}={value!r}: not a known value; allowed: {', '.join(allowed)}")
    return value


def check_options(name: str, opts: Mapping[str, Any], choices: Optional[Mapping[str, Sequence[str]]] = None,
                  validate: Optional[Validate] = None) -> dict[str, Any]:
    """The composed ``benchmark`` options of benchmark ``name``, checked against the types of the values in
    conf/benchmark/<name>.yaml (and ``choices``: the allowed values of an option; ``name``, the report's, must be
    a file name), then by ``validate``; raises InputError naming the key. Unknown keys never get here:
    composition refuses them."""
    defaults = yaml.safe_load((CONF / "benchmark" / f"{name}.yaml").read_text())["benchmark"]
    checked = {key: _checked(f"benchmark.{key}", value, defaults.get(key), (choices or {}).get(key))
               for key, value in opts.items()}
    report_name = checked.get("name")  # benchmark.name, where a benchmark has it, names its report files
    if report_name is not None and not re.fullmatch(r"[A-Za-z0-9_]+", str(report_name)):
        raise InputError(f"benchmark.name={report_name!r}: allowed: null or letters, digits and _ (a file name)")
    if validate is not None:
        validate(checked)
    return checked


def _check_jobs(name: str, config_name: str, choices: Optional[Mapping[str, Sequence[str]]],
                validate: Optional[Validate]) -> None:
    """Compose and check the options of every job of the command line (a sweep expanded, as Hydra's basic
    sweeper does); on a bad one print one line naming the key and exit with status 2. Hydra's --help, --cfg,
    --info and the like run nothing and are not checked; an error that is not a bad option is Hydra's to report."""
    from hydra._internal.utils import get_args_parser  # Hydra's own command line: flags and overrides

    flags, unknown = get_args_parser().parse_known_args(sys.argv[1:])
    line = (f"unknown option(s) {unknown}; options are overrides, benchmark.<key>=<value> (conf/benchmark/"
            f"{name}.yaml)") if unknown else None
    if not line and not (flags.help or flags.hydra_help or flags.cfg or flags.info or flags.shell_completion):
        job: list[str] = list(flags.overrides)
        try:
            for job in solve_jobs(flags.overrides, flags.multirun or "hydra.mode=MULTIRUN" in flags.overrides):
                check_options(name, load_config(job, str(CONF), config_name)["benchmark"], choices, validate)
        except Exception as err:
            line = input_error_line(err, job, str(CONF), config_name)
            if line is not None and os.environ.get("HYDRA_FULL_ERROR") == "1":
                raise
    if line:
        print(f"{name}: error: {line}", file=sys.stderr)
        sys.exit(EXIT_BAD_INPUT)


def benchmark_main(name: str, choices: Optional[Mapping[str, Sequence[str]]] = None,
                   validate: Optional[Validate] = None) -> Callable[[Task], Callable]:
    """``@benchmark_main("<name>")`` on ``task(cfg, opts, overrides)`` gives ``main()``, the Hydra app of
    benchmarks/<name>.py: ``@hydra.main`` on conf/benchmark/<name>.yaml, Hydra's whole command line
    (``--multirun`` with the basic launcher, ``--cfg job``, ...; run and sweep directories under
    outputs/benchmarks/<name>/, conf/benchmark/common.yaml).

    First the options of every job (a sweep expanded) are composed and checked: a bad one prints one line
    naming the key and exits with status 2 before any work (the traceback with HYDRA_FULL_ERROR=1). Then each
    job calls ``task`` with the pipeline's config (a dict, without ``benchmark``), the checked options
    (``choices``: the allowed values of an option; ``validate``: range checks) and the job's overrides (for the
    report's command).
    """
    import hydra
    from hydra.core.hydra_config import HydraConfig
    from omegaconf import OmegaConf

    config_name = f"benchmark/{name}"

    def decorate(task: Task) -> Callable[[], None]:
        def job(config) -> None:
            cfg = OmegaConf.to_container(config, resolve=True)
            task(cfg, check_options(name, cfg.pop("benchmark"), choices, validate),
                 list(HydraConfig.get().overrides.task))

        app = hydra.main(config_path=str(CONF), config_name=config_name, version_base="1.3")(job)

        def main() -> None:
            _check_jobs(name, config_name, choices, validate)
            sys.argv.append(f"hydra.job.name={name}")  # the job is defined here, not in benchmarks/<name>.py
            app()

        main.__doc__ = task.__doc__
        return main

    return decorate


def override_text(value: Any) -> str:
    """``value`` as Hydra's override grammar writes it (a list without spaces)."""
    return f"[{','.join(map(override_text, value))}]" if isinstance(value, list) else str(value)


def with_options(opts: Mapping[str, Any], overrides: Sequence[str], keys: Sequence[str]) -> list[str]:
    """``overrides`` with the options ``keys`` spelled out first (``benchmark.<key>=<value>``): a report's
    command that names them even at their defaults."""
    given = {f"benchmark.{key}" for key in keys}
    return ([f"benchmark.{key}={override_text(opts[key])}" for key in keys]
            + [o for o in overrides if o.partition("=")[0] not in given])


COCONTRACTION_TENSION, COCONTRACTION_SHARE = 0.5, 0.10  # of the force limit; of the horizon


def cocontracted(traj, max_force_n: float) -> np.ndarray:
    """(nbatch,) bool: a Trajectory's two cables both above ``COCONTRACTION_TENSION`` of the motor force limit
    ``max_force_n`` (N) at once for more than ``COCONTRACTION_SHARE`` of its steps. Pulled together that hard, the
    cables compress the body, which buckles one way or the other (docs/decisions.md, 2026-12-22)."""
    both = (traj.tendon_force > COCONTRACTION_TENSION * max_force_n).all(axis=-1)
    return both.mean(axis=1) > COCONTRACTION_SHARE


def uniform_params(cfg: Mapping[str, Any], n: int, seed: int) -> np.ndarray:
    """(n, 24) parameter vectors drawn uniformly in the configured search box (``actuation.bounds``)."""
    bounds = bounds_from_cfg(cfg)
    return bounds.lower + np.random.default_rng(seed).uniform(size=(n, bounds.lower.size)) * (
        bounds.upper - bounds.lower)


def _git(*args: str) -> str:
    try:
        return subprocess.run(["git", *args], cwd=ROOT, capture_output=True, text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def _cell(value: Any) -> str:
    if isinstance(value, float):
        return "n/a" if not math.isfinite(value) else f"{value:.3g}" if abs(value) < 1e4 else f"{value:.0f}"
    return str(value)


def write_atomic(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` through a temporary beside it, so that a reader never sees half a report."""
    tmp = path.with_name(f"{path.name}.tmp{os.getpid()}")  # *.tmp<pid>: git-ignored
    tmp.write_text(text)
    os.replace(tmp, path)


def write_benchmark_report(name: str, cfg: Mapping[str, Any], overrides: Sequence[str], intro: str,
                           rows: Sequence[Mapping[str, Any]], report_dir: str | Path,
                           script: str | None = None, extra: Optional[Mapping[str, Any]] = None) -> Path:
    """Write the JSON and markdown report of benchmark ``name`` (run by ``benchmarks/<script or name>.py``)
    into ``report_dir`` (``benchmark.report_dir``; relative: to the repository root) and refresh its index,
    ``<report_dir>.md``; returns the markdown path. ``extra``: more top-level entries of the JSON alone
    (machine-readable figures that the markdown table leaves out)."""
    out = ROOT / report_dir
    out.mkdir(parents=True, exist_ok=True)
    # the reports themselves do not count: the first job of a sweep has already rewritten the index
    mine = [f":(exclude){p.relative_to(ROOT)}" for p in (out, out.parent / f"{out.name}.md") if p.is_relative_to(ROOT)]
    dirty = bool(_git("status", "--porcelain", "--untracked-files=no", "--", ".", *mine))
    commit = _git("rev-parse", "--short", "HEAD") + (" (uncommitted changes)" if dirty else "")
    report = {"benchmark": name, "script": script or name, "commit": commit, "overrides": list(overrides),
              "run_at_utc": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M"),
              "timestep_s": cfg["sim"]["timestep_s"], "intro": intro, "rows": list(rows), **dict(extra or {})}
    path = out / f"{name}.json"
    write_atomic(path, json.dumps(report, indent=2, default=str) + "\n")
    return rewrite_markdown(path)


def rewrite_markdown(json_path: Path) -> Path:
    """Write ``<name>.md`` beside a benchmark's JSON report from that JSON alone (its commit, command, time,
    intro and rows: a column for every key of any row), then refresh the index; returns the markdown path."""
    json_path = Path(json_path)
    report = json.loads(json_path.read_text())
    name, rows = report["benchmark"], report["rows"]
    # reports written before the JSON named its script: the longest benchmarks/<script>.py that prefixes the name
    script = report.get("script") or max((p.stem for p in Path(__file__).parent.glob("*.py")
                                          if name.startswith(p.stem)), key=len, default=name)
    keys = list(dict.fromkeys(k for r in rows for k in r))
    command = " ".join([f"python benchmarks/{script}.py", *report["overrides"]])
    lines = [f"## {name}", "", f"`{command}`", "",
             f"Commit {report['commit']}, run {report['run_at_utc']} UTC, configured timestep "
             f"{report['timestep_s'] * 1e3:g} ms.", "", report["intro"], ""]
    if keys:
        lines += ["| " + " | ".join(keys) + " |", "|" + " --- |" * len(keys)]
        lines += ["| " + " | ".join(_cell(r[k]) if k in r else "-" for k in keys) + " |" for r in rows]
    path = json_path.with_suffix(".md")
    write_atomic(path, "\n".join(lines) + "\n")
    refresh_index(path.parent)
    return path


def refresh_index(out: Path) -> Path:
    """Rewrite ``<out>.md``, the index of the benchmark reports in ``out``: every ``<out>/*.md``, sorted by name."""
    out = Path(out)
    parts = ["# Benchmarks", "", "Generated by the scripts under `benchmarks/`; each section is rewritten when its "
             "benchmark runs. Do not edit by hand.", ""]
    parts += [p.read_text() for p in sorted(out.glob("*.md"))]
    index = out.parent / f"{out.name}.md"
    write_atomic(index, "\n".join(parts))
    return index


if __name__ == "__main__":
    # python benchmarks/report_io.py [report_dir]: rewrite every markdown report and the index from the JSON
    # reports (after copying reports in from another clone)
    for report_json in sorted((ROOT / (sys.argv[1] if len(sys.argv) > 1 else "reports/benchmarks")).glob("*.json")):
        print(rewrite_markdown(report_json))
