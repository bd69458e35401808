"""DVC stage: one Lightning MLP xi -> p on the experts of every setting (weights as safetensors + JSON).

The model directory also keeps the training pairs (``training_pairs.json``) for the nearest-expert starts.

Also measures whether one model per task would predict better than the joint,
task-conditioned model (held-out error per task), and reports it.
"""

import numpy as np

from common import ROOT, atomic_folder, load_params, log_metrics, read_expert_records, stage_run, write_json
from spirob_olr.config import bounds_from_cfg
from spirob_olr.learn.compare import compare_joint_vs_separate
from spirob_olr.learn.config import WarmStartConfig
from spirob_olr.learn.train import train_warmstart
from spirob_olr.pipeline.experts import expert_dataset
from spirob_olr.pipeline.warmstart import save_training_pairs, training_records
from spirob_olr.strict import from_mapping
from spirob_olr.tracking import tracking_uri

VALIDATION_FILE = "validation.json"
"""The model directory's validation figures (per parameter group, joint vs separate models)."""
HEADLINE = ("n_train", "n_val", "train_loss", "val_loss", "val_mae", "epochs_run", "best_epoch", "n_pairs_by_task")


def headline(metrics: dict) -> dict:
    """The few figures ``dvc metrics show`` lists (one column each); the rest stays in the model directory."""
    return {k: metrics[k] for k in HEADLINE if k in metrics}


def main() -> None:
    cfg = load_params()
    experts = training_records(read_expert_records(cfg), cfg["model"]["successes_only"])
    if not experts:
        raise SystemExit("train_warmstart: no expert to train on (none is a verified success and "
                         "model.successes_only is true)")
    xi, p = expert_dataset(experts)
    bounds, config = bounds_from_cfg(cfg), from_mapping(WarmStartConfig, cfg["model"], "model")
    out = ROOT / "models" / "warmstart"
    outputs = [out, *(ROOT / "metrics" / name for name in ("warmstart.json", "warmstart_history.json",
                                                            "timing/warmstart.json"))]
    with stage_run(cfg, "train_warmstart", outputs=outputs) as run:
        result = train_warmstart(xi, p, bounds, config, work_dir=ROOT / "outputs" / "lightning",
                                 mlflow_tracking_uri=tracking_uri(ROOT / cfg["tracking"]["store"]),
                                 mlflow_run_id=run.info.run_id)
        metrics = {k: v for k, v in result.metrics.items() if k != "train_time_s"}
        metrics["n_pairs_by_task"] = {"grasp": int(np.sum(xi[:, 2] < 0.5)), "throw": int(np.sum(xi[:, 2] >= 0.5))}
        if len(xi) >= 2:
            metrics["joint_vs_separate"] = compare_joint_vs_separate(xi, p, bounds, config,
                                                                     ROOT / "outputs" / "lightning")
        with atomic_folder(out) as new:  # the old model stays until the new one is complete
            result.model.save(new)
            save_training_pairs(new, experts)  # the nearest-expert starts need them: the directory is self-contained
            write_json(new / VALIDATION_FILE, metrics)  # every figure, for the reports
        write_json(ROOT / "metrics" / "warmstart.json", headline(metrics))
        h = result.history  # rows for `dvc plots` (x: epoch)
        write_json(ROOT / "metrics" / "warmstart_history.json",
                   [{k: h[k][i] for k in h} for i in range(len(h.get("epoch", [])))])
        write_json(ROOT / "metrics" / "timing" / "warmstart.json", {"train_time_s": result.train_time_s})
        log_metrics({"train_time_s": result.train_time_s})


if __name__ == "__main__":
    main()
