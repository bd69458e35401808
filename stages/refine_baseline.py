"""DVC stage ``refine_baseline@<method>-<setting>``: a baseline refiner from the same NN start and budget."""

import sys

import numpy as np
from common import ROOT, load_params, log_metrics, read_conditions, stage_run, write_json

from spirob_olr.learn import WarmStartModel
from spirob_olr.pipeline.comparisons import run_baseline
from spirob_olr.pipeline.parallel import read_records
from spirob_olr.pipeline.refine import refine_summary, timing_summary


def expert_records(cfg) -> list[dict]:
    records = []
    for setting in cfg["profile"]["settings"]:
        train = read_conditions(ROOT / "data" / "conditions" / setting / "train.json")
        records += read_records(ROOT / "data" / "experts" / setting, [c.condition_id for c in train])
    return records


def main(method: str, setting: str) -> None:
    cfg = load_params()
    test = read_conditions(ROOT / "data" / "conditions" / setting / "test.json")[:cfg["profile"]["baselines"]["n_test"]]
    starts = WarmStartModel.load(ROOT / "models" / "warmstart").predict(np.stack([c.xi for c in test]))
    with stage_run(cfg, f"refine_baseline@{method}-{setting}", ("profile", "optimizer", "objective", "parallel")):
        records = run_baseline(cfg, setting, method, test, starts, expert_records(cfg),
                               ROOT / "results" / "refine_eval" / setting / method)
        summary, timing = refine_summary(records), timing_summary(records)
        write_json(ROOT / "metrics" / "baselines" / setting / f"{method}.json", summary)
        write_json(ROOT / "metrics" / "timing" / "baselines" / setting / f"{method}.json", timing)
        log_metrics({**summary, **timing})


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
