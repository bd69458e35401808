"""DVC stage: physics card of the configured scene (metrics + probe-grasp figure)."""

import matplotlib.pyplot as plt

from common import ROOT, atomic_file, load_params, stage_run, write_json, write_text
from spirob_olr.config import scene_from_cfg
from spirob_olr.pipeline.physics import PROBE_OBJECT, physics_card, physics_markdown
from spirob_olr.pipeline.provenance import provenance_header, stamp
from spirob_olr.viz import plot_rollout


def main() -> None:
    params = load_params()
    outputs = [ROOT / "metrics" / "physics.json", ROOT / "plots" / "physics_probe_grasp.png",
               ROOT / "reports" / "physics.md"]
    with stage_run(params, "physics_check", outputs=outputs):
        scene = scene_from_cfg(params)
        metrics, grasp = physics_card(scene, params["horizon_s"], params["parallel"]["nthread"])
        fig = plot_rollout(grasp, 0, scene.object.radius_m,
                           title=f"hand-written ramp grasp, object at {PROBE_OBJECT} m")
        with atomic_file(ROOT / "plots" / "physics_probe_grasp.png") as tmp:
            fig.savefig(tmp, dpi=110)
        plt.close(fig)
        write_json(ROOT / "metrics" / "physics.json", metrics)
        write_text(ROOT / "reports" / "physics.md",
                   stamp(physics_markdown(metrics), provenance_header(ROOT, params, "physics_check")))


if __name__ == "__main__":
    main()
