"""conf/ (Hydra) is the one source of truth: composing it must reproduce params.yaml."""

from pathlib import Path

import pytest
import yaml

from spirob_olr.cli import load_config, main
from spirob_olr.config import scene_from_cfg

ROOT = Path(__file__).resolve().parents[1]


def test_composed_conf_equals_committed_params():
    composed = load_config([], str(ROOT / "conf"))
    committed = yaml.safe_load((ROOT / "params.yaml").read_text())
    assert composed == committed, "params.yaml is stale: run `spirob-olr compose-params`"


def test_compose_params_check_detects_drift(tmp_path):
    stale = tmp_path / "params.yaml"
    stale.write_text("robot: {}\n")
    assert main(["--config-dir", str(ROOT / "conf"), "compose-params", "--out", str(stale), "--check"]) == 1
    assert main(["--config-dir", str(ROOT / "conf"), "compose-params", "--out", str(stale)]) == 0
    assert main(["--config-dir", str(ROOT / "conf"), "compose-params", "--out", str(stale), "--check"]) == 0


def test_params_build_a_valid_scene():
    scene = scene_from_cfg(yaml.safe_load((ROOT / "params.yaml").read_text()))
    assert scene.design.units().n == 13  # the measured SpiRob: 14 segments, the first in the mount


def test_override_with_a_typo_fails_at_composition():
    with pytest.raises(Exception, match="lenght_m"):
        load_config(["robot.lenght_m=0.3"], str(ROOT / "conf"))


def test_dvc_hydra_composition_equals_committed_params(tmp_path):
    """What `dvc exp run` composes (DVC's own Hydra integration) is exactly the committed params.yaml."""
    from dvc.utils.hydra import compose_and_dump

    out = tmp_path / "params.yaml"
    compose_and_dump(out, str(ROOT / "conf"), None, "config", str(ROOT), [])
    assert yaml.safe_load(out.read_text()) == yaml.safe_load((ROOT / "params.yaml").read_text())
    compose_and_dump(out, str(ROOT / "conf"), None, "config", str(ROOT), ["profile=smoke"])
    assert yaml.safe_load(out.read_text())["profile"]["name"] == "smoke"
