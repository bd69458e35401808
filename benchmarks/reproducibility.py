"""Do the committed records reproduce on this machine? A seeded sample of them re-run, compared bit for bit.

Takes a seeded sample of the committed refinement records (results/refine_eval/<setting>/cmaes/*.json, every
setting of ``profile.settings``) and, with ``benchmark.experts`` > 0, of the expert records
(data/experts/<setting>/*.json), and re-runs each with the library function its DVC stage calls
(``pipeline.refine.refine_conditions``, ``pipeline.experts.generate_experts``): the record's own condition and
start (``start_p``: the warm-start candidates), the seed the stage derives from the condition's identity, and
the composed config (conf/, which is params.yaml). The sample is stratified by the committed verdict: it holds
failures and successes in about the setting's proportion, at least one of each where the setting has both.

Per record: the same inputs (the re-run's fingerprint, which hashes config, condition, seed, start and the
result-relevant source, equals the committed one), bit-identical (p, best cost and evaluations equal), the same
start cost (the first batch, the start candidates, rolled out alike) and a verdict that flips. Per setting: the
headline figures of ``refine_summary`` (the figures of metrics/refine/<setting>.json: successes, median rollouts
to success, mean and median release-direction error of the throws) over the sample, committed and re-run, and
over the whole set with the sampled records replaced by their re-runs. The searches branch on floating-point
round-off, so another CPU (or another numpy / MuJoCo build) can end a long search elsewhere; the report names
this machine's CPU and the machine of the records where they carry one.

    python benchmarks/reproducibility.py [benchmark.per_setting=6] [benchmark.experts=0] [benchmark.seed=0]
        [benchmark.settings=[]] [benchmark.results=results/refine_eval] [benchmark.experts_dir=data/experts]
        [benchmark.rerun_dir=outputs/benchmarks/reproducibility/records] [benchmark.report_dir=reports/benchmarks]
        [overrides...]

A Hydra app (defaults: conf/benchmark/reproducibility.yaml). The re-runs are written, one JSON each as it
finishes, under ``benchmark.rerun_dir`` (git-ignored): a killed run resumes there, and a second run on this
machine reuses them (the report counts them; delete the folder for fresh re-runs). About 8 min on 2 cores at
the defaults (the committed wall times of the sample are printed first).
"""

from __future__ import annotations

import os
import platform
import zlib
from pathlib import Path

import numpy as np
import yaml

from report_io import CONF, ROOT, _git, benchmark_main, override_text, with_options, write_benchmark_report
from spirob_olr.cli import InputError
from spirob_olr.conditions import TaskCondition
from spirob_olr.config import problem_spec_from_cfg
from spirob_olr.pipeline.experts import generate_experts, summarize
from spirob_olr.pipeline.parallel import read_record, source_fingerprint
from spirob_olr.pipeline.refine import refine_conditions, refine_summary

# the headline figures compared, per kind of record (keys of refine_summary / experts.summarize)
HEADLINES = {"refine": ("successes", "median_evals_to_success", "mean_direction_error_deg",
                        "median_direction_error_deg"),
             "experts": ("successes", "median_evals_to_success", "mean_best_cost")}


def this_machine() -> dict:
    """CPU model (/proc/cpuinfo, else ``platform``), logical CPUs, its widest x86 vector extension, and the
    builds whose round-off a rollout depends on."""
    import mujoco

    model, flags = None, set()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            key, _, value = line.partition(":")
            if key.strip() == "model name" and model is None:
                model = value.strip()
            elif key.strip() == "flags" and not flags:
                flags = set(value.split())
    except OSError:  # not Linux
        pass
    model = model or platform.processor() or platform.machine()
    simd = next((f for f in ("avx512f", "avx2", "avx", "sse4_2") if f in flags), "unknown")
    return {"cpu_model": model, "logical_cpus": os.cpu_count(), "widest_simd": simd, "arch": platform.machine(),
            "python": platform.python_version(), "numpy": np.__version__, "mujoco": mujoco.__version__}


def stratified(records: list[dict], k: int, rng: np.random.Generator) -> list[int]:
    """Indices (sorted) of ``k`` of ``records``, failures and successes in about their proportion, at least one of
    each where both exist and ``k`` >= 2; all of them where ``k`` >= their number."""
    if k >= len(records):
        return list(range(len(records)))
    fails = [i for i, r in enumerate(records) if not r["success"]]
    wins = [i for i, r in enumerate(records) if r["success"]]
    n_fail = int(round(k * len(fails) / len(records)))
    if fails and wins and k >= 2:
        n_fail = min(max(n_fail, 1), k - 1)
    n_fail = max(min(n_fail, len(fails)), k - len(wins))
    picked = list(rng.choice(fails, n_fail, replace=False)) if n_fail else []
    picked += list(rng.choice(wins, k - n_fail, replace=False)) if k > n_fail else []
    return sorted(int(i) for i in picked)


def compare(setting: str, kind: str, old: dict, new: dict, reused: bool) -> dict:
    """One sampled record, committed vs re-run."""
    def direction(r: dict):
        return (r.get("outcome") or {}).get("direction_error_deg")

    return {"setting": setting, "records": kind, "condition_id": old["condition_id"],
            "same_inputs": old.get("fingerprint") == new.get("fingerprint"),
            "identical": (old["p"] == new["p"] and old["best_cost"] == new["best_cost"]
                          and old["evaluations"] == new["evaluations"]),
            "same_start_cost": old["start_cost"] == new["start_cost"],
            # round-off (1e-15) or another search (of the order of the box, 1)
            "p_max_abs_diff": float(np.max(np.abs(np.subtract(old["p"], new["p"])))),
            "committed_success": bool(old["success"]), "rerun_success": bool(new["success"]),
            "committed_evaluations": old["evaluations"], "rerun_evaluations": new["evaluations"],
            "committed_best_cost": old["best_cost"], "rerun_best_cost": new["best_cost"],
            "committed_direction_error_deg": direction(old), "rerun_direction_error_deg": direction(new),
            "committed_wall_time_s": old["wall_time_s"], "rerun_wall_time_s": new["wall_time_s"],
            "reused_rerun": reused}


def moved(a, b, digits: str = ".3g") -> str:
    """``a -> b`` for a table cell (n/a for a figure that does not exist)."""
    def text(v):
        return "n/a" if v is None else f"{v:{digits}}" if isinstance(v, float) else str(v)

    return text(a) if a == b else f"{text(a)} -> {text(b)}"


def validate(opts: dict) -> None:
    for key in ("per_setting", "experts"):
        if opts[key] < (1 if key == "per_setting" else 0):
            raise InputError(f"benchmark.{key}={opts[key]}: allowed: an integer >= {1 if key == 'per_setting' else 0}")
    known = list(yaml.safe_load((CONF / "config.yaml").read_text())["settings"])
    for name in opts["settings"]:
        if name not in known:
            raise InputError(f"benchmark.settings={override_text(opts['settings'])}: {name!r} is not a setting; "
                             f"allowed: a list of {', '.join(known)} ([]: every setting of profile.settings)")


@benchmark_main("reproducibility", validate=validate)
def main(cfg: dict, opts: dict, overrides: list[str]) -> None:
    """Re-run the sampled records; print and report how many reproduce and how far the headline figures move."""
    params_path = ROOT / "params.yaml"
    params = yaml.safe_load(params_path.read_text()) if params_path.is_file() else {}
    not_params = sorted(k for k in set(cfg) | set(params) if cfg.get(k) != params.get(k))
    spec = problem_spec_from_cfg(cfg)
    plan = []  # (setting, kind, every committed record, sampled indices)
    for setting in opts["settings"] or cfg["profile"]["settings"]:
        for kind, folder, k in (("refine", ROOT / opts["results"] / setting / "cmaes", opts["per_setting"]),
                                ("experts", ROOT / opts["experts_dir"] / setting, opts["experts"])):
            if k == 0:
                continue
            records = [read_record(p) for p in sorted(folder.glob("*.json"))]
            if not records:
                raise SystemExit(f"no records under {folder}: run `dvc repro` first")
            # a stream per setting and kind: a setting's sample does not depend on which others run
            rng = np.random.default_rng([opts["seed"], zlib.crc32(f"{kind}/{setting}".encode())])
            plan.append((setting, kind, records, stratified(records, k, rng)))
    estimate = sum(records[i]["wall_time_s"] for _, _, records, picked in plan for i in picked)
    print(f"re-running {sum(len(p) for *_, p in plan)} records: {estimate:.0f} s of committed wall time", flush=True)

    machine = this_machine()
    compared, summaries = [], {}
    for setting, kind, records, picked in plan:
        old = [records[i] for i in picked]
        conditions = [TaskCondition.from_dict(r["condition"]) for r in old]
        out = ROOT / opts["rerun_dir"] / setting / kind
        before = {p.name: p.stat().st_mtime_ns for p in out.glob("*.json")} if out.is_dir() else {}
        if kind == "refine":
            new = refine_conditions(cfg, spec, conditions, [np.asarray(r["start_p"], dtype=float) for r in old],
                                    out, setting)
        else:  # the experts start from the neutral p, as their stage does
            new = generate_experts(cfg, spec, conditions, out, setting)
        rows = [compare(setting, kind, o, n, before.get(f"{o['condition_id']}.json")
                        == (out / f"{o['condition_id']}.json").stat().st_mtime_ns) for o, n in zip(old, new)]
        compared += rows
        summary = refine_summary if kind == "refine" else summarize
        by_id = {n["condition_id"]: n for n in new}
        summaries.setdefault(setting, {})[kind] = {
            "n": len(records), "sampled": [o["condition_id"] for o in old],
            "sample_committed": summary(old), "sample_rerun": summary(new),
            "set_committed": summary(records),
            "set_with_reruns": summary([by_id.get(r["condition_id"], r) for r in records])}
        for r in rows:
            print(f"{setting:9s} {kind:7s} {r['condition_id']:44s} same inputs={r['same_inputs']!s:5} "
                  f"identical={r['identical']!s:5} success {moved(r['committed_success'], r['rerun_success'])}  "
                  f"evals {moved(r['committed_evaluations'], r['rerun_evaluations'])}  "
                  f"best cost {moved(r['committed_best_cost'], r['rerun_best_cost'])}", flush=True)

    table = []
    for setting, kinds in summaries.items():
        for kind, s in kinds.items():
            rows = [r for r in compared if r["setting"] == setting and r["records"] == kind]
            row = {"setting": setting, "records": kind, "sampled": f"{len(rows)}/{s['n']}",
                   "same inputs": sum(r["same_inputs"] for r in rows),
                   "bit-identical": sum(r["identical"] for r in rows),
                   "same start cost": sum(r["same_start_cost"] for r in rows),
                   "flips": sum(r["committed_success"] != r["rerun_success"] for r in rows)}
            for key in HEADLINES[kind]:
                if key in s["sample_committed"] or key in s["sample_rerun"]:
                    row[f"sample {key}"] = moved(s["sample_committed"].get(key), s["sample_rerun"].get(key))
            for key in ("successes", "mean_direction_error_deg"):
                if key in s["set_committed"]:
                    row[f"setting {key}"] = moved(s["set_committed"].get(key), s["set_with_reruns"].get(key))
            table.append(row)
            print(" ".join(f"{k}={v}" for k, v in row.items()), flush=True)

    flips = [r for r in compared if r["committed_success"] != r["rerun_success"]]
    differ = [r for r in compared if not r["identical"]]
    # records name the CPU that computed them (`machine`, since 2026-12-24); older ones do not
    stamped = ", ".join(sorted({str(r["machine"]) for _, _, rs, _ in plan for r in rs if "machine" in r}))
    results_commit = _git("log", "-1", "--format=%h", "--", opts["results"], opts["experts_dir"])
    results_dirty = bool(_git("status", "--porcelain", "--", opts["results"], opts["experts_dir"]))
    n = len(compared)
    config_note = f"differs from params.yaml in {', '.join(not_params)}" if not_params else "is params.yaml"
    lines = [
        f"A seeded sample (seed {opts['seed']}; {opts['per_setting']} refinement records per setting, "
        f"{opts['experts']} expert records; stratified by the committed verdict) of the committed records "
        f"({opts['results']}, {opts['experts_dir']}; last changed in commit {results_commit}"
        f"{', with uncommitted changes' if results_dirty else ''}) re-run with the library function of their stage "
        f"(refine_conditions / generate_experts), each from its own condition, start and seed, and the committed "
        f"config (conf/, which {config_note}); result-relevant library source {source_fingerprint()}.",
        "",
        f"- this machine: {machine['cpu_model']}, {machine['logical_cpus']} logical CPUs, widest SIMD "
        f"{machine['widest_simd']}; Python {machine['python']}, numpy {machine['numpy']}, MuJoCo {machine['mujoco']}",
        "- the machine that wrote the records: " + (stamped or "not recorded (the records carry no machine field)"),
        f"- same inputs (fingerprint): {sum(r['same_inputs'] for r in compared)}/{n}; bit-identical (p, best cost, "
        f"evaluations): {len(compared) - len(differ)}/{n}; same start cost: "
        f"{sum(r['same_start_cost'] for r in compared)}/{n}; verdicts that flip: {len(flips)}/{n}"
        + (f"; re-runs read back from {opts['rerun_dir']} (an earlier run of this benchmark, this machine): "
           f"{sum(r['reused_rerun'] for r in compared)}"
           if any(r["reused_rerun"] for r in compared) else ""),
    ]
    other = [r for r in compared if not r["same_inputs"]]
    lines += [f"- other inputs than the committed record (another config or code version, so not the machine's "
              f"difference alone): {len(other)}/{n}"] if other else []
    lines += [f"- flips: {r['setting']} {r['records']} {r['condition_id']}: committed "
              f"{'success' if r['committed_success'] else 'failure'}, re-run "
              f"{'success' if r['rerun_success'] else 'failure'}" for r in flips]
    lines += [f"- differs: {r['setting']} {r['records']} {r['condition_id']}: kept p by up to "
              f"{r['p_max_abs_diff']:.2g}, evaluations {moved(r['committed_evaluations'], r['rerun_evaluations'])}, "
              f"best cost {moved(r['committed_best_cost'], r['rerun_best_cost'], '.6g')}"
              + ("" if r["committed_direction_error_deg"] is None else
                 f", direction error {moved(r['committed_direction_error_deg'], r['rerun_direction_error_deg'])} deg")
              for r in differ]
    lines += ["", "Per setting: `sample` figures over the sampled records, committed -> re-run (one value: "
              "equal); `setting` figures over the whole set (as metrics/refine/<setting>.json and "
              "metrics/experts/<setting>.json), the sampled records replaced by their re-runs. Rollouts: median "
              "evaluations to success."]
    print("\n".join(lines[2:5]))
    write_benchmark_report(
        "reproducibility", cfg, with_options(opts, overrides, ["per_setting", "experts", "seed"]),
        intro="\n".join(lines), rows=table, report_dir=opts["report_dir"],
        extra={"machine": machine, "records_machine": stamped or None, "records_commit": results_commit,
               "source_fingerprint": source_fingerprint(),
               "records_uncommitted_changes": results_dirty, "config_differs_from_params": not_params,
               "settings": summaries, "records": compared})


if __name__ == "__main__":
    main()
