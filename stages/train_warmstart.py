"""DVC stage: Lightning MLP xi -> p on the grasp experts (weights as safetensors + JSON)."""

import shutil

from common import ROOT, load_params, log_metrics, read_conditions, stage_run, write_json

from spirob_olr.config import bounds_from_cfg
from spirob_olr.learn import WarmStartConfig, train_warmstart
from spirob_olr.pipeline.experts import expert_dataset
from spirob_olr.pipeline.parallel import read_records
from spirob_olr.strict import from_mapping
from spirob_olr.tracking import tracking_uri


def main() -> None:
    cfg = load_params()
    train = read_conditions(ROOT / "data" / "conditions" / "grasp" / "train.json")
    records = read_records(ROOT / "data" / "experts" / "grasp", [c.condition_id for c in train])
    xi, p = expert_dataset(records)
    out = ROOT / "models" / "warmstart"
    shutil.rmtree(out, ignore_errors=True)
    with stage_run(cfg, "train_warmstart", ("model", "profile")) as run:
        result = train_warmstart(xi, p, bounds_from_cfg(cfg), from_mapping(WarmStartConfig, cfg["model"], "model"),
                                 work_dir=ROOT / "outputs" / "lightning",
                                 mlflow_tracking_uri=tracking_uri(ROOT / cfg["tracking"]["store"]),
                                 mlflow_run_id=run.info.run_id)
        result.model.save(out)
        metrics = {k: v for k, v in result.metrics.items() if k != "train_time_s"}
        write_json(ROOT / "metrics" / "warmstart.json", metrics)
        write_json(ROOT / "metrics" / "timing" / "warmstart.json", {"train_time_s": result.train_time_s})
        log_metrics({"train_time_s": result.train_time_s})


if __name__ == "__main__":
    main()
