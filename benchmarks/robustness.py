"""Do the refined successes survive a model that is a little wrong? Eight seeded perturbed models.

Takes the verified successes of the committed refinement records
(results/refine_eval/<setting>/cmaes/*.json) and judges each kept p again,
with the one verdict (re-check at timestep / divisor), on 8 perturbed models.
Each model draws, uniformly and independently (seeded):

* robot mass (``robot.density_kg_m3``) and object mass, x [0.8, 1.2] each;
* joint stiffness (every knot of ``robot.stiffness_profile_nm_per_rad``), x [0.8, 1.2];
* object friction, against the robot and the table, x [0.7, 1.3] each;
* object start, shifted by [-5, 5] mm in x and in z.

Prints and reports the share of successes that still succeed, per setting
and per model, and split by whether the kept p co-contracts on the nominal
model (both cables near the force limit at once, ``report_io.cocontracted``).
No target yet (issue 20): the next step is to optimize for it.

    python benchmarks/robustness.py [benchmark.models=8] [benchmark.seed=0] [benchmark.results=results/refine_eval]
        [benchmark.report_dir=reports/benchmarks] [overrides...] [--multirun]

A Hydra app (defaults: conf/benchmark/robustness.yaml): overrides are any config key; --multirun sweeps,
every job rewriting the report.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from report_io import (
    COCONTRACTION_SHARE,
    COCONTRACTION_TENSION,
    ROOT,
    benchmark_main,
    cocontracted,
    write_benchmark_report,
)
from spirob_olr.conditions import TaskCondition
from spirob_olr.config import problem_spec_from_cfg
from spirob_olr.pipeline.parallel import read_record
from spirob_olr.progress import ProgressLog
from spirob_olr.sim import RolloutEngine
from spirob_olr.verdict import judge_kept


def perturbation(rng: np.random.Generator) -> dict:
    return {"robot_mass": rng.uniform(0.8, 1.2), "object_mass": rng.uniform(0.8, 1.2),
            "stiffness": rng.uniform(0.8, 1.2), "contact_friction": rng.uniform(0.7, 1.3),
            "table_friction": rng.uniform(0.7, 1.3), "dx_mm": rng.uniform(-5, 5), "dz_mm": rng.uniform(-5, 5)}


def perturbed_cfg(cfg: dict, k: dict) -> dict:
    robot, obj = dict(cfg["robot"]), dict(cfg["object"])
    robot["density_kg_m3"] *= k["robot_mass"]
    robot["stiffness_profile_nm_per_rad"] = [v * k["stiffness"] for v in robot["stiffness_profile_nm_per_rad"]]
    obj["mass_kg"] *= k["object_mass"]
    obj["contact_friction"] *= k["contact_friction"]
    obj["table_friction"] *= k["table_friction"]
    return {**cfg, "robot": robot, "object": obj}


def shifted(cond: TaskCondition, k: dict) -> TaskCondition:
    return dataclasses.replace(cond, object_x_m=cond.object_x_m + k["dx_mm"] / 1e3,
                               object_z_m=cond.object_z_m + k["dz_mm"] / 1e3)


@benchmark_main("robustness")
def main(cfg: dict, opts: dict, overrides: list[str]) -> None:
    """Judge the kept successes again on ``benchmark.models`` perturbed models; print and report the shares."""
    cases = {}  # per setting: (condition, kept p (24,)) of each verified success
    for setting in cfg["profile"]["settings"]:
        folder = ROOT / opts["results"] / setting / "cmaes"
        rs = [read_record(p) for p in sorted(folder.glob("*.json"))]
        cases[setting] = [(TaskCondition.from_dict(r["condition"]), np.asarray(r["p"])) for r in rs if r["success"]]
        if not rs:
            raise SystemExit(f"no refinement records under {folder}: run `dvc repro refine_eval` first")
    nominal = problem_spec_from_cfg(cfg)
    nominal_engine = RolloutEngine(nominal.scene, nthread=cfg["parallel"]["nthread"])

    def squeezes(cond: TaskCondition, p: np.ndarray) -> bool:
        traj = nominal.problem(nominal_engine, cond).rollout(p[None])
        return bool(cocontracted(traj, nominal.scene.design.tendon_max_force_n)[0])

    squeezed = {s: np.array([squeezes(c, p) for c, p in cs], dtype=bool) for s, cs in cases.items()}
    kept = {s: np.zeros(len(cs), dtype=int) for s, cs in cases.items()}  # per record: models it still succeeds on
    rng = np.random.default_rng(opts["seed"])
    models = [perturbation(rng) for _ in range(opts["models"])]
    rows = []
    with ProgressLog(len(models), "robustness (perturbed models)", every_unit=True) as log:
        for m, k in enumerate(models):
            spec = problem_spec_from_cfg(perturbed_cfg(cfg, k))  # one perturbed model, every condition
            engine = RolloutEngine(spec.scene, nthread=cfg["parallel"]["nthread"])
            row = {"model": m, **{key: round(float(v), 3) for key, v in k.items()}}
            for setting, cs in cases.items():
                ok = np.array([judge_kept(spec.problem(engine, shifted(c, k)), p).success for c, p in cs], dtype=int)
                kept[setting] += ok
                row[setting] = f"{ok.sum()}/{len(cs)}"
            rows.append(row)
            print(" ".join(f"{key}={val}" for key, val in row.items()), flush=True)
            log.update()
    total = {s: int(kept[s].sum()) for s in cases}
    share = ", ".join(f"{s} {total[s]}/{len(cases[s]) * len(models)} "
                      f"({total[s] / max(1, len(cases[s]) * len(models)):.0%})" for s in cases)
    print("still succeeding:", share)

    def split(s: str, flag: bool) -> str:
        n, won = int(np.sum(squeezed[s] == flag)) * len(models), int(kept[s][squeezed[s] == flag].sum())
        return f"{won}/{n}" + (f" ({won / n:.0%})" if n else "")

    by_squeeze = "; ".join(f"{s} co-contracted {split(s, True)}, others {split(s, False)}" for s in cases)
    print("still succeeding, by co-contraction of the kept p on the nominal model:", by_squeeze)
    write_benchmark_report(
        "robustness", cfg, overrides,
        intro=(f"The verified successes of {opts['results']} (per setting: "
               f"{', '.join(f'{s} {len(cs)}' for s, cs in cases.items())}) judged again on {len(models)} perturbed "
               f"models (seed {opts['seed']}; factors per model in the table: robot and object mass x[0.8, 1.2], joint "
               f"stiffness x[0.8, 1.2], friction x[0.7, 1.3], object start +-5 mm). Still succeeding over all "
               f"models: {share}. Split by whether the kept p co-contracts on the nominal model (both cables above "
               f"{COCONTRACTION_TENSION:.0%} of the motor force limit at once for more than {COCONTRACTION_SHARE:.0%} "
               f"of the horizon, where the compressed body buckles): {by_squeeze}."),
        rows=rows, report_dir=opts["report_dir"])


if __name__ == "__main__":
    main()
