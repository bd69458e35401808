"""The config schema (spirob_olr.schema): every conf/ group composes onto it; a key a group file leaves out is
missing (never a value from somewhere else) and names itself; its sections list the library's fields."""

import dataclasses
import shutil
from pathlib import Path

import pytest
import yaml
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf

from spirob_olr import schema
from spirob_olr.cli import load_config
from spirob_olr.errors import ConfigError
from spirob_olr.schema import GROUP_SCHEMAS, validate_config
from test_defaults import MIRRORS

ROOT = Path(__file__).resolve().parents[1]
CONF = ROOT / "conf"


def _compose(config_dir: Path, overrides=()):
    with initialize_config_dir(config_dir=str(config_dir), version_base="1.3"):
        return compose(config_name="config", overrides=list(overrides))


@pytest.mark.parametrize("group, option", [(p.parent.name, p.stem) for p in sorted(CONF.glob("*/*.yaml"))
                                           if p.parent.name in GROUP_SCHEMAS])
def test_every_group_file_composes_onto_its_schema(group, option):
    cfg = _compose(CONF, [f"{group}={option}"])
    assert OmegaConf.get_type(cfg[group]) is GROUP_SCHEMAS[group]
    assert not OmegaConf.missing_keys(cfg), f"{group}={option} leaves keys unset"


def test_every_group_has_a_schema():
    """Every group but those of Hydra instantiation specs (``_target_``: typed by their target's signature);
    conf/benchmark/ holds the benchmarks' own configs (Hydra apps), not a group of config.yaml."""
    groups = {p.name for p in CONF.iterdir() if p.is_dir()} - {"benchmark"}
    specs = {g for g in groups if all("_target_" in (yaml.safe_load(f.read_text()) or {})
                                      for f in (CONF / g).glob("*.yaml"))}
    assert groups - specs == set(GROUP_SCHEMAS)


def test_a_key_a_group_file_leaves_out_is_missing_and_named(tmp_path):
    conf = tmp_path / "conf"
    shutil.copytree(CONF, conf)
    robot = conf / "robot" / "measured_spirob.yaml"  # the default robot
    robot.write_text("".join(line for line in robot.read_text().splitlines(keepends=True)
                             if not line.startswith("damping_ratio:")))
    cfg = _compose(conf)
    assert OmegaConf.missing_keys(cfg) == {"robot.damping_ratio"}  # not SpiralDesign's default
    with pytest.raises(ConfigError, match=r"robot\.damping_ratio"):
        validate_config(OmegaConf.to_container(cfg))
    with pytest.raises(Exception, match=r"robot\.damping_ratio"):  # the CLI's composition refuses it too
        load_config([], str(conf))


def test_a_wrong_type_fails_at_composition():
    with pytest.raises(Exception, match="hardware.camera.width_px"):
        load_config(["hardware.camera.width_px=wide"], str(CONF))


@pytest.mark.parametrize("key", ["seed", "settings", "hardware.tracker.grasp_hold_s"])
def test_validate_config_names_a_missing_key(key):
    cfg = load_config([], str(CONF))
    *parents, last = key.split(".")
    node = cfg
    for part in parents:
        node = node[part]
    del node[last]
    with pytest.raises(ConfigError, match=key.replace(".", r"\.")):
        validate_config(cfg)


def test_the_composed_config_validates_unchanged():
    cfg = load_config([], str(CONF))
    assert validate_config(cfg) == {**cfg, "settings": {name: {"direction_deg": None, "v_min_mps": None, **spec}
                                                        for name, spec in cfg["settings"].items()}}


# schema section (mirrored by a library dataclass, tests/test_defaults.py MIRRORS) -> its keys that are not fields
EXTRA_KEYS = {
    "robot": (), "object": (), "sim": (), "objective": (), "model": (), "workspace": (),
    "success": ("max_direction_error_deg", "min_hold_fraction", "verify_timestep_divisor", "verify_worst_cost"),
    "optimizer": ("name", "budget", "stop_on_success"),
    "hardware": (), "hardware.trials": (), "hardware.obstacle": (), "hardware.video": (), "hardware.export": (),
    "hardware.camera": (),
    "hardware.tracker": (), "hardware.dynamixel": (),
}


def _schema_fields(key: str) -> list[str]:
    node = schema.Root
    for part in key.split("."):
        node = {f.name: f for f in dataclasses.fields(node)}[part].default_factory
    return [f.name for f in dataclasses.fields(node)]


@pytest.mark.parametrize("key", list(EXTRA_KEYS))
def test_a_schema_section_lists_exactly_its_library_fields(key):
    library = next(cls for cls, section in MIRRORS.items() if section == key)
    assert set(_schema_fields(key)) - set(EXTRA_KEYS[key]) == {f.name for f in dataclasses.fields(library)}
