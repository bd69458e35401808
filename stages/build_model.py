"""DVC stage: the configured spiral design -> MJCF scene and unit table."""

from common import ROOT, load_params, stage_run, write_json, write_text
from spirob_olr.config import scene_from_cfg
from spirob_olr.robot import build_scene


def main() -> None:
    params = load_params()
    with stage_run(params, "build_model", outputs=[ROOT / "data" / "robot"]):
        scene = scene_from_cfg(params)
        out = ROOT / "data" / "robot"
        write_text(out / "spirob.xml", build_scene(scene))
        units = scene.design.units()
        write_json(out / "units.json", {
            "b": units.b, "a_m": units.a, "theta0_rad": units.theta0, "delta_theta_rad": units.delta_theta,
            "gamma": units.gamma, "length_m": units.length.tolist(),
            "width_proximal_m": units.width_proximal.tolist(), "face_hole_offset_m": units.face_hole_offset.tolist(),
            "channel_inset_m": units.channel_inset.tolist(),
            "mass_kg": units.mass.tolist(), "stiffness_nm_per_rad": units.stiffness.tolist(),
        })


if __name__ == "__main__":
    main()
