"""DVC stage ``refine_eval@<setting>``: warm start (``model.start``) + CMA-ES refinement on every test condition
(resumable)."""

import sys

from common import (
    ROOT,
    load_params,
    log_condition_run,
    metric_files,
    read_conditions,
    stage_run,
    warm_starts,
    write_refine_metrics,
)
from spirob_olr.config import problem_spec_from_cfg
from spirob_olr.pipeline.refine import refine_conditions


def main(setting: str) -> None:
    cfg = load_params()
    spec = problem_spec_from_cfg(cfg)  # the typed problem config, built once and handed to every job
    test = read_conditions(ROOT / "data" / "conditions" / setting / "test.json")
    starts = warm_starts(cfg, test)
    with stage_run(cfg, f"refine_eval@{setting}", outputs=metric_files(f"refine/{setting}")):
        records = refine_conditions(cfg, spec, test, starts, ROOT / "results" / "refine_eval" / setting / "cmaes",
                                    setting, on_record=log_condition_run)
        write_refine_metrics(f"refine/{setting}", records)


if __name__ == "__main__":
    main(sys.argv[1])
