"""DVC stage ``refine_eval@<setting>``: NN warm start + CMA-ES refinement on every test condition (resumable)."""

import sys

import numpy as np
from common import ROOT, load_params, log_metrics, read_conditions, stage_run, write_json

from spirob_olr.learn import WarmStartModel
from spirob_olr.pipeline.refine import refine_conditions, refine_summary, timing_summary


def main(setting: str) -> None:
    cfg = load_params()
    test = read_conditions(ROOT / "data" / "conditions" / setting / "test.json")
    model = WarmStartModel.load(ROOT / "models" / "warmstart")
    starts = model.predict(np.stack([c.xi for c in test]))
    with stage_run(cfg, f"refine_eval@{setting}", ("profile", "optimizer", "objective", "success", "parallel")):
        records = refine_conditions(cfg, test, starts, ROOT / "results" / "refine_eval" / setting / "cmaes", setting,
                                    on_record=lambda r: log_metrics(
                                        {"success": r["success"], "evals_to_success": r["evals_to_success"],
                                         "nn_direct_success": r["start_success"]}))
        summary, timing = refine_summary(records), timing_summary(records)
        write_json(ROOT / "metrics" / "refine" / f"{setting}.json", summary)
        write_json(ROOT / "metrics" / "timing" / "refine" / f"{setting}.json", timing)
        log_metrics({**summary, **timing})


if __name__ == "__main__":
    main(sys.argv[1])
