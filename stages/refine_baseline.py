"""DVC stage ``refine_baseline@<method>-<setting>``: a baseline refiner from the paper's NN start (the MLP) and
refine_eval's budget."""

import sys

from common import (
    ROOT,
    load_params,
    log_condition_run,
    metric_files,
    nn_starts,
    read_conditions,
    read_expert_records,
    stage_run,
    write_refine_metrics,
)
from spirob_olr.config import problem_spec_from_cfg
from spirob_olr.pipeline.comparisons import run_baseline


def main(method: str, setting: str) -> None:
    cfg = load_params()
    spec = problem_spec_from_cfg(cfg)  # the typed problem config, built once and handed to every job
    test = read_conditions(ROOT / "data" / "conditions" / setting / "test.json")[:cfg["profile"]["baselines"]["n_test"]]
    relative = f"baselines/{setting}/{method}"
    with stage_run(cfg, f"refine_baseline@{method}-{setting}", outputs=metric_files(relative)):
        records = run_baseline(cfg, spec, setting, method, test, nn_starts(test), read_expert_records(cfg),
                               ROOT / "results" / "refine_eval" / setting / method, on_record=log_condition_run)
        write_refine_metrics(relative, records)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
