"""DVC stage: reach map and seeded training / test conditions of every setting of the profile."""

from common import ROOT, atomic_folder, load_params, stage_run, write_json
from spirob_olr.pipeline.sampling import build_reach_map, condition_sets
from spirob_olr.viz.workspace import plot_conditions


def main() -> None:
    cfg = load_params()
    out = ROOT / "data" / "conditions"
    with stage_run(cfg, "sample_conditions", outputs=[out, ROOT / "metrics" / "conditions.json"]):
        reach = build_reach_map(cfg)
        counts = {}
        with atomic_folder(out) as new:  # swapped in whole once every setting is written
            reach.to_npz(new / "reach.npz")
            for setting in cfg["profile"]["settings"]:
                sets = condition_sets(cfg, reach, setting)
                for name, conditions in sets.items():
                    write_json(new / setting / f"{name}.json", [c.to_dict() for c in conditions])
                fig = plot_conditions(reach, sets, cfg["robot"]["length_m"],
                                      title=f"{setting}: object start positions")
                fig.savefig(new / setting / "conditions.png", dpi=110)
                fig.clf()
                counts[setting] = {name: len(c) for name, c in sets.items()}
        write_json(ROOT / "metrics" / "conditions.json",
                   {"settings": counts, "reach_fraction_of_workspace": reach.fraction_of_workspace()})


if __name__ == "__main__":
    main()
