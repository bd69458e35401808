"""Does the learn step earn its place? Refinement from each warm start on the same conditions, seeds and budget.

Starts (``benchmark.starts``): ``neutral`` (no warm start), ``random`` (a seeded uniform
point of the search box, the no-NN ablation's start), ``mlp`` (the paper's
f_theta, the trained model in ``models/warmstart``), ``nearest`` (the kept p of
the nearest training expert) and ``nearest_mirror`` (the nearest of the experts
and their mirror images: the task is mirror symmetric in x, so the mirrored
expert solves the mirrored condition, and an expert of one mode is never
averaged with another as an MLP regression does); ``nearest_k`` and ``nearest_mirror_k``
propose the ``benchmark.candidates`` nearest of those, which CMA-ES rolls out as its first
batch, nearest first (``model.start_candidates`` in the pipeline). Every start refines with
CMA-ES (``optimizer``) on the first ``benchmark.n_grasp`` grasp and
``benchmark.n_throw`` test conditions of every throw setting (``profile.settings``; the committed
``data/conditions``, or with ``benchmark.held_out_seed`` a test set that seed draws on the committed
reach map, in place of every task's ``test_seed``), with the refinement seeds of ``refine_eval`` and one
budget per task, stopping at the first verified success.

Per setting and start: direct success (the start executed without refinement,
judged by ``verdict.judge_kept``; of k candidates: any of them, and the first alone),
refined success, median and 90th-percentile rollouts to success (the start is rollout 1), the mean rollouts with
a failure counted at the budget, and wall time per condition. Then the expert-count
curve on the first ``benchmark.curve_n_test`` grasp test conditions: the grasp experts
(verified successes, ``model.successes_only``) cut to nested seeded subsets of
``benchmark.curve_sizes`` experts (every throw expert kept), the MLP retrained on each
subset (``model`` config) and the nearest experts taken from it.

    python benchmarks/warmstart.py [benchmark.n_grasp=10] [benchmark.n_throw=3] [benchmark.grasp_budget=300]
        [benchmark.throw_budget=300] [benchmark.curve_sizes=[3,6,11,22]] [benchmark.curve_n_test=6]
        [benchmark.curve_starts=[mlp,nearest]] [benchmark.candidates=8]
        [benchmark.starts=[neutral,random,mlp,nearest,nearest_mirror,nearest_mirror_k]]
        [benchmark.subset_seed=0] [benchmark.held_out_seed=null] [benchmark.report_dir=reports/benchmarks]
        [benchmark.name=null] [overrides...] [--multirun]

The default size is sized for at most 30 minutes on 2 cores; the pipeline's sizes are
``benchmark.n_grasp=30 benchmark.n_throw=8 benchmark.grasp_budget=1000 benchmark.throw_budget=1500``.

A Hydra app (defaults: conf/benchmark/warmstart.yaml); --multirun sweeps, every job rewriting the report.
Overrides are any config key, e.g. optimizer.sigma0=0.1. Writes reports/benchmarks/warmstart.{md,json}
(with a held-out seed: warmstart_held_out.{md,json}; ``benchmark.name`` names another, so a run at another
size does not overwrite the default one).
"""

from __future__ import annotations

import copy
import tempfile
import time
from pathlib import Path

import numpy as np

from report_io import ROOT, benchmark_main, with_options, write_benchmark_report
from spirob_olr.cli import InputError
from spirob_olr.conditions import ReachMap, read_conditions
from spirob_olr.config import ProblemSpec, problem_spec_from_cfg
from spirob_olr.learn.config import WarmStartConfig
from spirob_olr.learn.train import train_warmstart
from spirob_olr.pipeline.comparisons import random_starts
from spirob_olr.pipeline.experts import expert_dataset, read_expert_records
from spirob_olr.pipeline.jobs import refine_job
from spirob_olr.pipeline.parallel import cached_engine
from spirob_olr.pipeline.refine import refine_seed
from spirob_olr.pipeline.sampling import condition_sets
from spirob_olr.pipeline.settings import setting_of
from spirob_olr.pipeline.warmstart import WarmStart, load_warm_start, training_records
from spirob_olr.progress import ProgressLog
from spirob_olr.strict import from_mapping
from spirob_olr.verdict import judge_kept

STARTS = ("neutral", "random", "mlp", "nearest", "nearest_mirror", "nearest_k", "nearest_mirror_k")
# the options that size the run, named in the report's command even at their defaults
SIZE_KEYS = ("n_grasp", "n_throw", "grasp_budget", "throw_budget", "starts", "candidates", "curve_sizes",
             "curve_n_test", "curve_starts", "subset_seed", "held_out_seed")


def starts_for(ws: WarmStart, cfg: dict, spec: ProblemSpec, setting: str, conditions: list, kind: str,
               candidates: int) -> list[np.ndarray]:
    """Per condition of ``setting``, the (k, 24) start p of ``kind`` (k = ``candidates`` for the ``_k`` kinds, else
    1)."""
    if kind == "random":
        return [p[None] for p in random_starts(cfg, spec, setting, conditions)]
    if kind.endswith("_k"):
        return ws.candidates(conditions, kind.removesuffix("_k"), candidates)
    return [p[None] for p in ws.propose(conditions, kind)]


def run_start(cfg: dict, spec: ProblemSpec, setting: str, conditions: list, starts: list, budget: int,
              log: ProgressLog) -> list[dict]:
    """Refine every condition from its (k, 24) start candidates; each record gains ``direct`` (any candidate's
    verdict is a success); ``log`` counts each refinement."""
    nthread = int(cfg["parallel"]["nthread"])
    engine = cached_engine(spec.scene, nthread)
    out = []
    for cond, x0 in zip(conditions, starts):
        problem = spec.problem(engine, cond)
        direct = any(judge_kept(problem, x).success for x in x0)
        rec = refine_job(spec, cond.to_dict(), budget, refine_seed(cfg, setting, cond.condition_id), True,
                         x0=x0.tolist(), nthread=nthread)
        if rec["start_success"] != direct:
            raise RuntimeError(f"{cond.condition_id}: the refinement's start verdict disagrees with judge_kept")
        out.append({**rec, "direct": direct})
        log.update(success=rec["success"])
    return out


def summarize(records: list[dict], budget: int) -> dict:
    """Direct / refined success, rollouts to success (median, p90; mean with failures at the budget), walls."""
    n = len(records)
    wins = np.array([r["evals_to_success"] for r in records if r["success"]], dtype=float)
    cost = np.array([r["evals_to_success"] if r["success"] else budget for r in records], dtype=float)
    direct = sum(r["direct"] for r in records)
    first = sum(r["first_start_success"] for r in records)
    walls = np.array([r["wall_time_s"] for r in records])
    return {"direct_success": f"{direct}/{n}", "direct_rate": direct / n, "direct_first": f"{first}/{n}",
            "refined_success": f"{len(wins)}/{n}", "refined_rate": len(wins) / n,
            "median_rollouts": float(np.median(wins)) if len(wins) else float("nan"),
            "p90_rollouts": float(np.percentile(wins, 90)) if len(wins) else float("nan"),
            "mean_rollouts_fail_at_budget": float(cost.mean()),
            "median_wall_s": float(np.median(walls)), "total_wall_s": float(walls.sum())}


def curve_warm_start(cfg: dict, spec: ProblemSpec, records: list[dict], size: int, seed: int,
                     work: Path) -> WarmStart:
    """The MLP retrained on, and the nearest experts of, ``size`` seeded grasp experts plus every throw expert."""
    grasp = [r for r in records if r["xi"][2] < 0.5]
    keep = {grasp[i]["condition_id"] for i in np.random.default_rng(seed).permutation(len(grasp))[:size]}
    subset = [r for r in records if r["xi"][2] >= 0.5 or r["condition_id"] in keep]
    xi, p = expert_dataset(subset)
    config = from_mapping(WarmStartConfig, cfg["model"], "model")
    model = train_warmstart(xi, p, spec.bounds, config, work / f"lightning{size}").model
    return WarmStart(model, xi, p)


def validate(opts: dict) -> None:
    if opts["candidates"] < 1:
        raise InputError(f"benchmark.candidates={opts['candidates']}: allowed: an integer >= 1")


@benchmark_main("warmstart", choices={"starts": STARTS, "curve_starts": STARTS[2:]}, validate=validate)
def main(cfg: dict, opts: dict, overrides: list[str]) -> None:
    """Refine from every start, then the expert-count curve; print and report the tables and the targets."""
    settings = list(cfg["profile"]["settings"])
    spec = problem_spec_from_cfg(cfg)  # built once, handed to every refinement
    records = training_records(read_expert_records(ROOT / "data" / "conditions", ROOT / "data" / "experts",
                                                   settings), cfg["model"]["successes_only"])
    ws = load_warm_start(ROOT / "models" / "warmstart", records=records)
    budgets = {"grasp": opts["grasp_budget"], "throw": opts["throw_budget"]}
    tasks = {setting: setting_of(cfg, setting)["task"] for setting in settings}
    test_sets = test_conditions(cfg, settings, opts["held_out_seed"])
    tests = {}  # setting -> its test conditions, read first for the progress total
    for setting, task in tasks.items():
        tests[setting] = test_sets[setting][:opts["n_grasp"] if task == "grasp" else opts["n_throw"]]
    curve_tests = test_sets["grasp"][:opts["curve_n_test"]]
    refinements = (len(opts["starts"]) * sum(map(len, tests.values()))
                   + len(opts["curve_sizes"]) * len(opts["curve_starts"]) * len(curve_tests))
    rows, curve, began = [], [], time.perf_counter()
    with ProgressLog(refinements, "warmstart (condition refinements)", every_unit=True) as log:
        for setting, conditions in tests.items():
            task = tasks[setting]
            for kind in opts["starts"]:
                recs = run_start(cfg, spec, setting, conditions,
                                 starts_for(ws, cfg, spec, setting, conditions, kind, opts["candidates"]),
                                 budgets[task], log)
                rows.append({"setting": setting, "start": kind, "experts": len(ws.xi_train),
                             **summarize(recs, budgets[task])})
                print_row(rows[-1])
        with tempfile.TemporaryDirectory() as tmp:
            for size in opts["curve_sizes"]:
                sub = curve_warm_start(cfg, spec, records, size, opts["subset_seed"], Path(tmp))
                for kind in opts["curve_starts"]:
                    recs = run_start(cfg, spec, "grasp", curve_tests,
                                     starts_for(sub, cfg, spec, "grasp", curve_tests, kind, opts["candidates"]),
                                     opts["grasp_budget"], log)
                    curve.append({"setting": "grasp (curve)", "start": kind, "experts": len(sub.xi_train),
                                  "grasp_experts": size, **summarize(recs, opts["grasp_budget"])})
                    print_row(curve[-1])
    total = time.perf_counter() - began
    verdicts = targets(rows)
    print(f"\ntotal wall time {total / 60:.1f} min")
    for line in verdicts:
        print(line)
    grasp_count = sum(r["xi"][2] < 0.5 for r in records)
    source = ("data/conditions" if opts["held_out_seed"] is None else
              f"a held-out test set drawn with seed {opts['held_out_seed']} on data/conditions/reach.npz")
    intro = (f"CMA-ES from each start, stop at the first verified success; the first {opts['n_grasp']} grasp and "
             f"{opts['n_throw']} test conditions per throw setting ({source}), refine_eval's seeds, budgets "
             f"grasp {opts['grasp_budget']}, throw {opts['throw_budget']} rollouts (the start is rollout 1). "
             f"{len(records)} training experts ({grasp_count} grasp; verified successes: model.successes_only = "
             f"{cfg['model']['successes_only']}). Direct: the start executed alone, judged by verdict.judge_kept (`_k` "
             f"starts: any of their {opts['candidates']} candidates; `direct_first`: the first alone). "
             f"Median / p90 rollouts: over the successes; mean rollouts counts a failure at the budget. Curve rows "
             f"(`grasp (curve)`): the first {opts['curve_n_test']} grasp test conditions, the MLP retrained and the "
             f"nearest experts taken on `grasp_experts` seeded grasp experts (seed {opts['subset_seed']}) plus every "
             f"throw expert. Total wall time {total / 60:.1f} min on this machine.\n\nTargets:\n\n"
             + "\n".join(f"- {v}" for v in verdicts))
    name = opts["name"] or ("warmstart" if opts["held_out_seed"] is None else "warmstart_held_out")
    write_benchmark_report(name, cfg, with_options(opts, overrides, SIZE_KEYS), intro, rows + curve,
                           report_dir=opts["report_dir"], script="warmstart")


def test_conditions(cfg: dict, settings: list, held_out_seed) -> dict:
    """setting -> its test conditions: the committed set, or the set ``held_out_seed`` draws in place of every
    task's ``test_seed`` (the committed reach map, the setting's salt, as ``sample_conditions`` stage does)."""
    if held_out_seed is None:
        return {s: read_conditions(ROOT / "data" / "conditions" / s / "test.json") for s in settings}
    held = copy.deepcopy(cfg)
    for task in ("grasp", "throw"):
        if held["profile"][task]["test_seed"] == held_out_seed or held["profile"][task]["train_seed"] == held_out_seed:
            raise InputError(f"benchmark.held_out_seed={held_out_seed}: profile.{task} already draws a set with it; "
                             "allowed: null or an unused seed")
        held["profile"][task]["test_seed"] = held_out_seed
    reach = ReachMap.from_npz(ROOT / "data" / "conditions" / "reach.npz")
    return {s: condition_sets(held, reach, s)["test"] for s in settings}


def print_row(r: dict) -> None:
    print(f"{r['setting']:14s} {r['start']:16s} experts={r['experts']:3d} direct={r['direct_success']:>6s} "
          f"(first {r['direct_first']:>6s}) "
          f"refined={r['refined_success']:>6s} median={r['median_rollouts']:6.0f} p90={r['p90_rollouts']:6.0f} "
          f"mean(fail=budget)={r['mean_rollouts_fail_at_budget']:6.0f} wall/cond={r['median_wall_s']:5.1f} s",
          flush=True)


def targets(rows: list[dict]) -> list[str]:
    """The issue's targets, judged on the rows: a start against the neutral one where both ran, the MLP against
    the random start where both ran; one line per judged (setting, start), or a line saying none could be."""
    by = {(r["setting"], r["start"]): r for r in rows}
    out = []
    for (setting, start), r in by.items():
        neutral, random_, mlp = by.get((setting, "neutral")), by.get((setting, "random")), by.get((setting, "mlp"))
        if start in ("neutral", "random"):
            continue
        parts = []
        if neutral is not None:
            ratio = r["median_rollouts"] / neutral["median_rollouts"]
            speed = ("n/a: the neutral start solved none" if np.isnan(neutral["median_rollouts"]) else
                     "met" if ratio <= 0.7 else "not met")
            floor = 0.7 if setting == "grasp" else 0.3
            parts += [f"median rollouts {r['median_rollouts']:.0f} vs neutral {neutral['median_rollouts']:.0f} "
                      f"(x{ratio:.2f}; target <= 0.7: {speed})",
                      f"refined {r['refined_success']} vs neutral {neutral['refined_success']} (target >=: "
                      f"{'met' if r['refined_rate'] >= neutral['refined_rate'] else 'not met'})",
                      f"direct {r['direct_success']} (target >= {floor:.0%}: "
                      f"{'met' if r['direct_rate'] >= floor else 'not met'})"]
        if start == "mlp" and random_ is not None:
            parts.append(f"vs random: refined {r['refined_success']} vs {random_['refined_success']}, mean rollouts "
                         f"{r['mean_rollouts_fail_at_budget']:.0f} vs {random_['mean_rollouts_fail_at_budget']:.0f}")
        elif mlp is not None and neutral is not None:
            parts.append(f"vs mlp median {mlp['median_rollouts']:.0f}, refined {mlp['refined_success']}")
        if parts:
            out.append(f"{setting} / {start}: " + "; ".join(parts))
    return out or ["none judged: the starts include neither the neutral start nor both mlp and random"]


if __name__ == "__main__":
    main()
