"""DVC stage: the generated markdown reports with the paper's numbers beside ours."""

from common import ROOT, load_params, read_json

from spirob_olr.pipeline.report import grasp_report, throw_report


def main() -> None:
    cfg = load_params()
    metrics, timing = ROOT / "metrics", ROOT / "metrics" / "timing"
    settings = cfg["profile"]["settings"]
    conditions, warmstart = read_json(metrics / "conditions.json"), read_json(metrics / "warmstart.json")
    train_timing = read_json(timing / "warmstart.json")
    verify = cfg["success"]["verify_timestep_divisor"]

    def per_setting(kind: str, names, root=metrics) -> dict:
        return {name: read_json(root / kind / f"{name}.json") for name in names}

    (ROOT / "reports").mkdir(exist_ok=True)
    texts = {}
    if "grasp" in settings:
        budgets = {k: cfg["profile"]["grasp"][f"{k}_budget"] for k in ("expert", "refine")}
        texts["grasp"] = grasp_report(
            cfg["profile"]["name"], conditions, read_json(metrics / "experts" / "grasp.json"), warmstart,
            read_json(metrics / "refine" / "grasp.json"),
            {"refine": read_json(timing / "refine" / "grasp.json"), "warmstart": train_timing}, budgets, verify)
    throws = [n for n in settings if cfg["settings"][n]["task"] == "throw"]
    if throws:
        budgets = {k: cfg["profile"]["throw"][f"{k}_budget"] for k in ("expert", "refine")}
        texts["throw"] = throw_report(
            cfg["profile"]["name"], {n: cfg["settings"][n] for n in throws}, conditions,
            per_setting("experts", throws), warmstart, per_setting("refine", throws),
            {"refine": per_setting("refine", throws, timing), "warmstart": train_timing}, budgets, verify)
    for task in ("grasp", "throw"):  # a report of a task the profile does not run says so
        text = texts.get(task, f"# {task}\n\nThe `{cfg['profile']['name']}` profile runs no {task} setting.\n")
        (ROOT / "reports" / f"{task}.md").write_text(text)


if __name__ == "__main__":
    main()
