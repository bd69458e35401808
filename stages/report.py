"""DVC stage: the generated markdown reports and their figures, with the paper's numbers beside ours."""

import numpy as np

from common import ROOT, atomic_folder, load_params, read_conditions, read_json, stage_run, write_json, write_text
from spirob_olr.conditions import ReachMap
from spirob_olr.config import ProblemSpec, problem_spec_from_cfg
from spirob_olr.pipeline.comparisons import PAPER_METHOD
from spirob_olr.pipeline.figures import anytime_rows, report_figures
from spirob_olr.pipeline.parallel import read_records
from spirob_olr.pipeline.provenance import provenance_header, stamp
from spirob_olr.pipeline.refine import refine_summary, timing_summary
from spirob_olr.pipeline.report import comparisons_report, grasp_report, spread_section, throw_report

FIGURES = {  # report -> figures it shows, with captions
    "grasp": [("workspace_grasp", "Test positions over the reachable workspace, green = success"),
              ("sequences", "Execution sequences of one typical test condition per setting (t = 0 ... T)"),
              ("commands", "Their tendon commands"), ("training", "Warm-start training curves"),
              ("anytime", "Success rate against rollouts (anytime curves)")],
    "throw": [("workspace_{setting}", "{setting}: test positions, success, and the release velocity (arrows)"),
              ("sequences", "Execution sequences (release marked)"), ("anytime", "Anytime curves")],
    "comparisons": [("anytime", "Success rate against rollouts, every method on the same conditions")],
}


def figures_section(task: str, paths: dict, settings: list[str]) -> str:
    lines = ["", "## Figures", ""]
    for name, caption in FIGURES[task]:
        for setting in settings if "{setting}" in name else [None]:
            key = name.format(setting=setting)
            if key in paths:
                lines += [f"![{caption.format(setting=setting)}](figures/{paths[key].name})", ""]
    return "\n".join(lines)


def report(cfg: dict, spec: ProblemSpec) -> None:
    metrics, timing = ROOT / "metrics", ROOT / "metrics" / "timing"
    settings = cfg["profile"]["settings"]
    conditions = read_json(metrics / "conditions.json")
    warmstart = read_json(ROOT / "models" / "warmstart" / "validation.json")
    train_timing = read_json(timing / "warmstart.json")
    verify = cfg["success"]["verify_timestep_divisor"]
    spread_file = ROOT / "reports" / "benchmarks" / "reproducibility.json"  # how far another CPU moves the figures
    reproducibility = read_json(spread_file) if spread_file.is_file() else None

    def per_setting(kind: str, names, root=metrics) -> dict:
        return {name: read_json(root / kind / f"{name}.json") for name in names}

    def with_medians(summaries: dict, method: str) -> dict:  # throws: the median release speed, robust to flings
        out = {}
        for name, m in summaries.items():
            speeds = [r["outcome"]["release_speed_mps"] for r in records[name][method]
                      if r["outcome"].get("release_speed_mps") is not None]
            out[name] = {**m, "median_release_speed_mps": float(np.median(speeds)) if speeds else None}
        return out

    prof = cfg["profile"]
    records, train, ids = {}, {}, {}
    for setting in settings:
        test = read_conditions(ROOT / "data" / "conditions" / setting / "test.json")
        ids[setting] = [c.condition_id for c in test]
        train[setting] = read_conditions(ROOT / "data" / "conditions" / setting / "train.json")
        records[setting] = {method: read_records(ROOT / "results" / "refine_eval" / setting / method, ids[setting])
                            for method in ("cmaes", PAPER_METHOD)}
    # Table II / anytime curves: every method on the same first test conditions
    compared = {}
    for setting in prof["baselines"]["settings"]:
        first = ids[setting][:prof["baselines"]["n_test"]]
        compared[setting] = {m: records[setting][m][:len(first)] for m in (PAPER_METHOD, "cmaes")}
        for method in prof["baselines"]["methods"]:
            compared[setting][method] = read_records(ROOT / "results" / "refine_eval" / setting / method, first)
    ablated = {}
    if prof["ablations"]["names"]:
        first = ids["grasp"][:prof["ablations"]["n_test"]]
        ablated = {"mlp_start": records["grasp"][PAPER_METHOD][:len(first)],  # the paper's method: refine_nn's
                   "cmaes": records["grasp"]["cmaes"][:len(first)]}
        for name in prof["ablations"]["names"]:
            ablated[name] = read_records(ROOT / "results" / "ablations" / name, first)
    anytime = {s: compared.get(s, m) for s, m in records.items()}
    rows = read_json(metrics / "warmstart_history.json")
    history = {k: [row[k] for row in rows] for k in (rows[0] if rows else {})}
    reach = ReachMap.from_npz(ROOT / "data" / "conditions" / "reach.npz")
    # both folders built aside and swapped in once complete: a stop keeps the old ones, none keeps a stale file
    with atomic_folder(ROOT / "plots" / "anytime") as curves, atomic_folder(ROOT / "reports" / "figures") as figures:
        for setting, by_method in anytime.items():
            write_json(curves / f"{setting}.json", anytime_rows(by_method))
        paths = report_figures(cfg, spec, records, train, reach, history, figures, anytime,
                               best_epoch=warmstart.get("best_epoch"))

    texts = {}
    if "grasp" in settings:
        budgets = {k: cfg["profile"]["grasp"][f"{k}_budget"] for k in ("expert", "refine")}
        texts["grasp"] = grasp_report(
            cfg["profile"]["name"], conditions, read_json(metrics / "experts" / "grasp.json"), warmstart,
            read_json(metrics / "refine" / "grasp.json"), read_json(metrics / "refine_nn" / "grasp.json"),
            {"refine": read_json(timing / "refine" / "grasp.json"),
             "refine_nn": read_json(timing / "refine_nn" / "grasp.json"), "warmstart": train_timing}, budgets, verify,
            cfg["model"]["start"], cfg["model"]["start_candidates"], cfg["sim"]["timestep_s"])
        texts["grasp"] += spread_section(reproducibility, ["grasp"]) + figures_section("grasp", paths, ["grasp"])
    throws = [n for n in settings if cfg["settings"][n]["task"] == "throw"]
    if throws:
        budgets = {k: cfg["profile"]["throw"][f"{k}_budget"] for k in ("expert", "refine")}
        texts["throw"] = throw_report(
            cfg["profile"]["name"], {n: cfg["settings"][n] for n in throws}, conditions,
            per_setting("experts", throws), warmstart, with_medians(per_setting("refine", throws), "cmaes"),
            with_medians(per_setting("refine_nn", throws), PAPER_METHOD),
            {"refine": per_setting("refine", throws, timing), "refine_nn": per_setting("refine_nn", throws, timing),
             "warmstart": train_timing}, budgets, verify,
            cfg["objective"]["speed_hinge"], cfg["objective"]["speed_margin"], cfg["objective"]["direction_angle"],
            cfg["model"]["start"],
            cfg["model"]["start_candidates"])
        texts["throw"] += spread_section(reproducibility, throws) + figures_section("throw", paths, throws)
    def summary(recs):
        return {**refine_summary(recs), **timing_summary(recs)}

    texts["comparisons"] = comparisons_report(
        prof["name"], {s: {m: summary(r) for m, r in by.items()} for s, by in compared.items()},
        {name: summary(r) for name, r in ablated.items()},
        {s: prof[cfg["settings"][s]["task"]]["refine_budget"] for s in settings}, train_timing.get("train_time_s"),
        cfg["model"]["start"], cfg["model"]["start_candidates"], prof["ablations"]["cost_start"])
    texts["comparisons"] += figures_section("comparisons", paths, [])
    header = provenance_header(ROOT, cfg, "report")  # config, code, and whether the inputs were stale
    write_text(ROOT / "reports" / "comparisons.md", stamp(texts["comparisons"], header))
    for task in ("grasp", "throw"):  # a report of a task the profile does not run says so
        text = texts.get(task, f"# {task}\n\nThe `{cfg['profile']['name']}` profile runs no {task} setting.\n")
        write_text(ROOT / "reports" / f"{task}.md", stamp(text, header))


def main() -> None:
    cfg = load_params()
    spec = problem_spec_from_cfg(cfg)  # the typed problem config of the replayed figures, built once
    outputs = [ROOT / "reports" / f"{name}.md" for name in ("grasp", "throw", "comparisons")]
    with stage_run(cfg, "report", outputs=[*outputs, ROOT / "reports" / "figures", ROOT / "plots" / "anytime"]):
        report(cfg, spec)


if __name__ == "__main__":
    main()
