"""DVC stage ``hardware_run``: the paper's hardware protocol on the simulated twin (by default).

Reads the refined records ``results/refine_eval/<setting>/cmaes/*.json``
(condition-id order; a missing setting is skipped with a message), exports
the first N per setting to 100 Hz rate-limited files (the obstacle grasps
re-refined first, checkpointed in ``results/hardware/obstacle/<condition_id>.json``:
``stages/hardware_obstacles.py``), runs them on the
twin, evaluates the videos, and writes ``reports/hardware.md``, every figure in
``results/hardware/metrics.json`` (deterministic) and ``timing.json``, and their headline in
``metrics/hardware.json`` and ``metrics/timing/hardware.json``.
``--records DIR`` reads the records from ``DIR/<setting>/cmaes`` instead;
``--out DIR`` writes everything under DIR instead of the repository (and
logs no MLflow run): a trial run outside the pipeline. Every output persists
(``results/hardware`` also for its obstacle records): each file is rewritten atomically, and
the files of trials no longer run are deleted only once the new set is complete, so a stop
or a failure deletes nothing.
"""

import argparse
import contextlib
import os
import time
from pathlib import Path

from common import ROOT, load_params, log_metrics, metric_files, stage_run, write_json, write_text
from hardware_obstacles import clear_run_dir, hardware_trials
from spirob_olr.config import problem_spec_from_cfg
from spirob_olr.hardware.pipeline import hardware_summary, run_hardware_protocol
from spirob_olr.hardware.report import hardware_report
from spirob_olr.pipeline.parallel import read_record
from spirob_olr.pipeline.provenance import provenance_header, stamp

SETTINGS = ("grasp", "throw135", "throw45", "throw90")


def read_setting_records(records_root: Path, settings) -> tuple[dict, dict]:
    records, skipped = {}, {}
    for setting in settings:
        directory = records_root / setting / "cmaes"
        files = sorted(directory.glob("*.json")) if directory.is_dir() else []
        if not files:
            where = directory.relative_to(ROOT) if directory.is_relative_to(ROOT) else directory
            skipped[setting] = f"no records in {where}"
            print(f"hardware_run: skipping {setting}: {skipped[setting]}")
            continue
        records[setting] = [read_record(f) for f in files]  # verified: a damaged record is an error naming it
    return records, skipped


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--records", type=Path, default=ROOT / "results" / "refine_eval")
    parser.add_argument("--out", type=Path, default=ROOT)
    args = parser.parse_args()
    out = args.out.resolve()
    cfg = load_params()
    spec = problem_spec_from_cfg(cfg)  # the typed problem config, built once and handed down
    settings = [s for s in cfg["profile"]["settings"] if s in SETTINGS]
    records, skipped = read_setting_records(args.records, settings)
    start = time.perf_counter()
    tracked = out == ROOT
    outputs = [ROOT / "reports" / "hardware.md", *metric_files("hardware")]
    run_dir = out / "results" / "hardware"
    with stage_run(cfg, "hardware_run", outputs=outputs) if tracked else contextlib.nullcontext():
        trials = hardware_trials(cfg, spec, records, run_dir)
        export_dir = out / "data" / "hardware" / "export"
        metrics, results, timing = run_hardware_protocol(cfg, spec, trials, export_dir, run_dir, skipped)
        total_s = time.perf_counter() - start
        # every figure beside the trials; `dvc metrics show` lists the headline only (one column each)
        write_json(run_dir / "metrics.json", metrics)
        write_json(run_dir / "timing.json", {"total_wall_time_s": total_s, "trials": timing})
        # both outputs persist and are rewritten file by file (atomically): an earlier run's trials go only now,
        # once the new set is complete, so a stop deletes nothing
        ids = [t.trial_id for t in trials]
        clear_run_dir(run_dir, keep=[*ids, "trials.json", "metrics.json", "timing.json"])
        clear_run_dir(export_dir, keep=[*(f"{i}.csv" for i in ids), "manifest.json"])
        headline = {k: metrics[k] for k in ("backend", "n_trials", "sim_successes", "video_successes", "passed")}
        headline["max_rescale_factor"] = (metrics.get("rescale_factor") or {}).get("max")
        write_json(out / "metrics" / "hardware.json", headline)
        write_json(out / "metrics" / "timing" / "hardware.json", {"total_wall_time_s": total_s})
        write_text(out / "reports" / "hardware.md", stamp(
            hardware_report(metrics, results, hardware_summary(cfg), os.path.relpath(run_dir, out / "reports"),
                            metrics.get("real")),
            provenance_header(ROOT, cfg, "hardware_run")))
        if tracked:
            log_metrics({"sim_successes": metrics["sim_successes"], "video_successes": metrics["video_successes"],
                         "n_trials": metrics["n_trials"]})


if __name__ == "__main__":
    main()
