"""DVC stage: reach map and seeded training / test grasp conditions."""

import matplotlib.pyplot as plt
from common import ROOT, load_params, write_json

from spirob_olr.pipeline.sampling import build_reach_map, grasp_condition_sets
from spirob_olr.viz.workspace import plot_conditions


def main() -> None:
    cfg = load_params()
    out = ROOT / "data" / "conditions"
    reach = build_reach_map(cfg)
    out.mkdir(parents=True, exist_ok=True)
    reach.to_npz(out / "reach.npz")
    sets = grasp_condition_sets(cfg, reach)
    for name, conditions in sets.items():
        write_json(out / "grasp" / f"{name}.json", [c.to_dict() for c in conditions])
    fig = plot_conditions(reach, {name: c for name, c in sets.items()}, cfg["robot"]["length_m"])
    fig.savefig(out / "grasp" / "conditions.png", dpi=110)
    plt.close(fig)
    write_json(ROOT / "metrics" / "conditions.json", {
        "grasp_train": len(sets["train"]), "grasp_test": len(sets["test"]),
        "reach_fraction_of_workspace": reach.fraction_of_workspace(),
    })


if __name__ == "__main__":
    main()
