"""DVC stage: the generated markdown report with the paper's numbers beside ours."""

from common import ROOT, load_params, read_json

from spirob_olr.pipeline.report import grasp_report


def main() -> None:
    cfg = load_params()
    metrics = ROOT / "metrics"
    text = grasp_report(
        profile=cfg["profile"]["name"],
        conditions=read_json(metrics / "conditions.json"),
        experts=read_json(metrics / "experts_grasp.json"),
        warmstart=read_json(metrics / "warmstart.json"),
        refine=read_json(metrics / "refine_grasp.json"),
        timing={"refine": read_json(metrics / "timing" / "refine_grasp.json"),
                "warmstart": read_json(metrics / "timing" / "warmstart.json")},
        budgets={"expert": cfg["profile"]["expert_budget"], "refine": cfg["profile"]["refine_budget"]},
    )
    (ROOT / "reports").mkdir(exist_ok=True)
    (ROOT / "reports" / "grasp.md").write_text(text)


if __name__ == "__main__":
    main()
