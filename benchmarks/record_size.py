"""How big are the committed records? The quick profile measured, a larger profile estimated from it.

Every pipeline output is git-tracked (``cache: false`` in dvc.yaml), so the repository grows with the
profile. This measures the committed outputs of the default (quick) profile file by file, per kind of
record (its working-tree bytes and its zlib-compressed bytes, which is about what one re-run adds to .git),
and estimates another profile (``benchmark.estimate``, default ``paper``) from the mean size of each kind
times that profile's count of it: experts per setting, refinement records per setting and method,
ablation records, hardware trials (their JSON, and the videos of the first
``hardware.video.keep_per_setting`` trials of each setting) and the rest at its measured size.

    python benchmarks/record_size.py [benchmark.estimate=paper] [benchmark.limit_mb=50]
        [benchmark.report_dir=reports/benchmarks] [overrides...]

Overrides apply to both profiles, e.g. ``hardware.trials.n_grasp=50 hardware.trials.n_throw_per_direction=10``
(the paper's hardware protocol). Writes reports/benchmarks/record_size.{md,json}; no simulation.
"""

from __future__ import annotations

import json
import zlib
from pathlib import Path

from hydra import compose
from omegaconf import OmegaConf

from report_io import ROOT, benchmark_main, write_benchmark_report

VIDEOS = ("video.mp4", "clip.mp4")
FIXED = ("data/robot", "data/hardware", "models", "metrics", "reports", "plots")  # counted at their measured size


def measure(paths: list[Path]) -> tuple[int, int, int]:
    """(files, bytes, zlib-compressed bytes) of ``paths``."""
    raw = packed = 0
    for path in paths:
        data = path.read_bytes()
        raw += len(data)
        packed += len(zlib.compress(data, 6))
    return len(paths), raw, packed


def files(folder: Path, pattern: str = "*.json") -> list[Path]:
    return sorted(folder.glob(pattern)) if folder.is_dir() else []


def counts(cfg: dict) -> dict[str, int]:
    """Records of each kind that profile ``cfg`` writes (kind -> count)."""
    prof, hw = cfg["profile"], cfg["hardware"]
    tasks = {s: cfg["settings"][s]["task"] for s in prof["settings"]}
    throws = [s for s, t in tasks.items() if t == "throw"]
    n_test = {s: prof[t]["n_test"] for s, t in tasks.items()}
    baselines = sum(min(prof["baselines"]["n_test"], n_test[s]) for s in prof["baselines"]["settings"]) * len(
        prof["baselines"]["methods"])
    trials = hw["trials"]["n_grasp"] * ("grasp" in tasks) + hw["trials"]["n_throw_per_direction"] * len(throws)
    kept = min(hw["video"]["keep_per_setting"], hw["trials"]["n_grasp"]) * ("grasp" in tasks) + min(
        hw["video"]["keep_per_setting"], hw["trials"]["n_throw_per_direction"]) * len(throws)
    return {"conditions": sum(prof[t]["n_train"] + prof[t]["n_test"] for t in tasks.values()),
            "experts": sum(prof[t]["n_train"] for t in tasks.values()),
            "refine_eval": sum(n_test.values()), "baselines": baselines,
            "ablations": len(prof["ablations"]["names"]) * prof["ablations"]["n_test"],
            "hardware trial (JSON)": trials, "hardware trial (videos)": kept}


@benchmark_main("record_size")
def main(cfg: dict, opts: dict, overrides: list[str]) -> None:
    """Measure the committed records per kind and estimate ``benchmark.estimate``'s size from them."""
    conditions = [c for s in cfg["profile"]["settings"] for c in files(ROOT / "data" / "conditions" / s)]
    trials = [d for d in sorted((ROOT / "results" / "hardware").glob("*")) if d.is_dir() and d.name != "obstacle"]
    refine = ROOT / "results" / "refine_eval"
    groups = {
        "conditions": conditions,  # one JSON list per set: per condition = bytes / conditions
        "experts": [f for d in files(ROOT / "data" / "experts", "*") for f in files(d)],
        "refine_eval": [f for d in files(refine, "*") for f in files(d / "cmaes")],
        "baselines": [f for d in files(refine, "*") for m in files(d, "*") if m.name != "cmaes" for f in files(m)],
        "ablations": [f for d in files(ROOT / "results" / "ablations", "*") for f in files(d)],
        "hardware trial (JSON)": [f for d in trials for f in files(d, "*") if f.name not in VIDEOS]
                                 + files(ROOT / "results" / "hardware" / "obstacle"),
        "hardware trial (videos)": [f for d in trials for f in files(d, "*") if f.name in VIDEOS],
    }
    # the records on disk, counted: files per kind, conditions per set, trial folders (with videos)
    have = {kind: len(paths) for kind, paths in groups.items()}
    have["conditions"] = sum(len(json.loads(p.read_text())) for p in conditions)
    have["hardware trial (JSON)"] = len(trials)
    have["hardware trial (videos)"] = len({f.parent for f in groups["hardware trial (videos)"]})
    benchmark_reports = (ROOT / "reports" / "benchmarks", ROOT / "reports" / "benchmarks.md")  # not pipeline outputs
    other = [f for part in FIXED for f in (ROOT / part).rglob("*")
             if f.is_file() and not any(f == b or f.is_relative_to(b) for b in benchmark_reports)] + [
        ROOT / "data" / "conditions" / "reach.npz", *files(ROOT / "results" / "hardware")]
    # the estimated profile, composed in this Hydra app's own context with the same pipeline overrides
    pipeline_overrides = [o for o in overrides if not o.startswith(("benchmark.", "hydra."))]
    target = OmegaConf.to_container(compose("config", [f"profile={opts['estimate']}", *pipeline_overrides]),
                                    resolve=True)
    want = counts(target)
    rows, totals = [], {"quick": [0, 0], "estimate": [0, 0]}
    for kind, paths in groups.items():
        _, raw, packed = measure(paths)
        per = (raw / have[kind], packed / have[kind]) if have[kind] else (0.0, 0.0)
        rows.append({"kind": kind, "measured": have[kind], "MB": raw / 1e6, "MB zlib": packed / 1e6,
                     "kB per record": per[0] / 1e3, f"{opts['estimate']}: count": want[kind],
                     f"{opts['estimate']}: MB": per[0] * want[kind] / 1e6})
        totals["quick"][0] += raw
        totals["quick"][1] += packed
        totals["estimate"][0] += per[0] * want[kind]
    _, raw, packed = measure(other)
    rows.append({"kind": "the rest (" + ", ".join(FIXED) + ", reach map, hardware metrics)", "measured": 1,
                 "MB": raw / 1e6, "MB zlib": packed / 1e6, "kB per record": raw / 1e3,
                 f"{opts['estimate']}: count": 1, f"{opts['estimate']}: MB": raw / 1e6})
    totals["quick"][0] += raw
    totals["quick"][1] += packed
    totals["estimate"][0] += raw
    quick_mb, estimate_mb = totals["quick"][0] / 1e6, totals["estimate"][0] / 1e6
    verdict = "within" if estimate_mb <= opts["limit_mb"] else "over"
    lines = [f"committed outputs of profile {cfg['profile']['name']}: {quick_mb:.1f} MB "
             f"({totals['quick'][1] / 1e6:.1f} MB zlib-compressed, about what a re-run adds to .git)",
             f"estimated profile {opts['estimate']}: {estimate_mb:.1f} MB, {verdict} the {opts['limit_mb']:g} MB "
             f"limit"]
    for row in rows:
        print(f"{row['kind']:26.26s} {row['measured']:5d} {row['MB']:7.2f} MB  -> "
              f"{row[opts['estimate'] + ': count']:6d} {row[opts['estimate'] + ': MB']:7.2f} MB")
    for line in lines:
        print(line)
    intro = ("Working-tree bytes of every committed pipeline output, per kind of record; the estimate multiplies "
             "the mean size of a record of each kind by the estimated profile's count of it (hardware videos: "
             "the trials whose videos are kept, `hardware.video.keep_per_setting` per setting; the other "
             "trials keep their evaluations only). Compressed bytes: zlib level 6, as git stores objects.\n\n"
             + "\n".join(f"- {line}" for line in lines))
    write_benchmark_report("record_size", cfg, overrides, intro, rows, report_dir=opts["report_dir"])


if __name__ == "__main__":
    main()
