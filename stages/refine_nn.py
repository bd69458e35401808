"""DVC stage ``refine_nn@<setting>``: the paper's method, CMA-ES from the MLP's prediction p_hat, on every test
condition (resumable); a headline row of Table II beside refine_eval's default start."""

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
from spirob_olr.pipeline.comparisons import PAPER_METHOD, run_baseline


def main(setting: str) -> None:
    cfg = load_params()
    spec = problem_spec_from_cfg(cfg)  # the typed problem config, built once and handed to every job
    test = read_conditions(ROOT / "data" / "conditions" / setting / "test.json")
    with stage_run(cfg, f"refine_nn@{setting}", outputs=metric_files(f"refine_nn/{setting}")):
        records = run_baseline(cfg, spec, setting, PAPER_METHOD, test, nn_starts(test), read_expert_records(cfg),
                               ROOT / "results" / "refine_eval" / setting / PAPER_METHOD, on_record=log_condition_run)
        write_refine_metrics(f"refine_nn/{setting}", records)


if __name__ == "__main__":
    main(sys.argv[1])
