"""DVC stage ``ablation@<name>``: grasp refinement without A_wrap, without A_gap, or from another start
(random: without the NN; the MLP, the nearest expert or the mirror-aware nearest expert)."""

import sys

from common import (
    MODEL_DIR,
    ROOT,
    load_params,
    log_condition_run,
    metric_files,
    read_conditions,
    stage_run,
    write_refine_metrics,
)
from spirob_olr.config import problem_spec_from_cfg
from spirob_olr.pipeline.comparisons import run_ablation
from spirob_olr.pipeline.warmstart import load_warm_start


def main(name: str) -> None:
    cfg = load_params()
    spec = problem_spec_from_cfg(cfg)  # the typed problem config, built once and handed to every job
    test = read_conditions(ROOT / "data" / "conditions" / "grasp" / "test.json")[:cfg["profile"]["ablations"]["n_test"]]
    with stage_run(cfg, f"ablation@{name}", outputs=metric_files(f"ablations/{name}")):
        warm_start = load_warm_start(MODEL_DIR)
        cost_starts = warm_start.propose(test, cfg["profile"]["ablations"]["cost_start"])
        records = run_ablation(cfg, spec, "grasp", name, test, cost_starts,
                               ROOT / "results" / "ablations" / name, on_record=log_condition_run,
                               warm_start=warm_start)
        write_refine_metrics(f"ablations/{name}", records)


if __name__ == "__main__":
    main(sys.argv[1])
