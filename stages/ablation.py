"""DVC stage ``ablation@<name>``: grasp refinement without A_wrap, without A_gap, or without the NN start."""

import sys

from common import (ROOT, load_params, log_condition_run, metric_files, nn_starts, read_conditions, stage_run,
                    write_refine_metrics)

from spirob_olr.pipeline.comparisons import run_ablation


def main(name: str) -> None:
    cfg = load_params()
    test = read_conditions(ROOT / "data" / "conditions" / "grasp" / "test.json")[:cfg["profile"]["ablations"]["n_test"]]
    with stage_run(cfg, f"ablation@{name}", outputs=metric_files(f"ablations/{name}")):
        records = run_ablation(cfg, "grasp", name, test, nn_starts(test), ROOT / "results" / "ablations" / name,
                               on_record=log_condition_run)
        write_refine_metrics(f"ablations/{name}", records)


if __name__ == "__main__":
    main(sys.argv[1])
