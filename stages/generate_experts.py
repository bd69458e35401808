"""DVC stage ``generate_experts@<setting>``: CMA-ES experts for every training condition (resumable)."""

import sys

import numpy as np

from common import (
    ROOT,
    load_params,
    log_condition_run,
    log_metrics,
    metric_files,
    read_conditions,
    stage_run,
    write_json,
)
from spirob_olr.config import problem_spec_from_cfg
from spirob_olr.pipeline.experts import generate_experts, summarize


def main(setting: str) -> None:
    cfg = load_params()
    spec = problem_spec_from_cfg(cfg)  # the typed problem config, built once and handed to every job
    conditions = read_conditions(ROOT / "data" / "conditions" / setting / "train.json")
    with stage_run(cfg, f"generate_experts@{setting}", outputs=metric_files(f"experts/{setting}")):
        records = generate_experts(cfg, spec, conditions, ROOT / "data" / "experts" / setting, setting,
                                   on_record=log_condition_run)
        summary = summarize(records)
        walls = [r["wall_time_s"] for r in records]
        timing = {"total_wall_time_s": float(np.sum(walls)), "median_wall_time_s": float(np.median(walls))}
        write_json(ROOT / "metrics" / "experts" / f"{setting}.json", summary)
        write_json(ROOT / "metrics" / "timing" / "experts" / f"{setting}.json", timing)
        log_metrics({**summary, **timing})


if __name__ == "__main__":
    main(sys.argv[1])
