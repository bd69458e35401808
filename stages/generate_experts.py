"""DVC stage: CMA-ES experts for every training grasp condition (resumable, one JSON each)."""

import numpy as np
from common import ROOT, load_params, log_condition_run, log_metrics, read_conditions, stage_run, write_json

from spirob_olr.pipeline.experts import generate_experts, summarize


def main() -> None:
    cfg = load_params()
    conditions = read_conditions(ROOT / "data" / "conditions" / "grasp" / "train.json")
    with stage_run(cfg, "generate_experts", ("profile", "optimizer", "objective", "success", "parallel")):
        records = generate_experts(cfg, conditions, ROOT / "data" / "experts" / "grasp", on_record=log_condition_run)
        summary = summarize(records)
        write_json(ROOT / "metrics" / "experts_grasp.json", summary)
        walls = [r["wall_time_s"] for r in records]
        timing = {"total_wall_time_s": float(np.sum(walls)), "median_wall_time_s": float(np.median(walls))}
        write_json(ROOT / "metrics" / "timing" / "experts_grasp.json", timing)
        log_metrics({**summary, **timing})


if __name__ == "__main__":
    main()
