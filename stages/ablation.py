"""DVC stage ``ablation@<name>``: grasp refinement without A_wrap, without A_gap, or without the NN start."""

import sys

import numpy as np
from common import ROOT, load_params, log_metrics, read_conditions, stage_run, write_json

from spirob_olr.learn import WarmStartModel
from spirob_olr.pipeline.comparisons import run_ablation
from spirob_olr.pipeline.refine import refine_summary, timing_summary


def main(name: str) -> None:
    cfg = load_params()
    test = read_conditions(ROOT / "data" / "conditions" / "grasp" / "test.json")[:cfg["profile"]["ablations"]["n_test"]]
    starts = WarmStartModel.load(ROOT / "models" / "warmstart").predict(np.stack([c.xi for c in test]))
    with stage_run(cfg, f"ablation@{name}", ("profile", "optimizer", "objective", "parallel")):
        records = run_ablation(cfg, "grasp", name, test, starts, ROOT / "results" / "ablations" / name)
        summary, timing = refine_summary(records), timing_summary(records)
        write_json(ROOT / "metrics" / "ablations" / f"{name}.json", summary)
        write_json(ROOT / "metrics" / "timing" / "ablations" / f"{name}.json", timing)
        log_metrics({**summary, **timing})


if __name__ == "__main__":
    main(sys.argv[1])
