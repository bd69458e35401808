"""Per-condition records: keyed by their result-relevant inputs only, seeded by identity, verified on load.

Real refinements (the smoke config, 8 rollouts per condition), so a reused
record is told from a recomputed one by its file's modification time and its
wall time, which a rerun cannot reproduce.
"""

import copy
import json
import logging
import re
import shutil
from pathlib import Path

import numpy as np
import pytest

from spirob_olr.cli import load_config
from spirob_olr.conditions import TaskCondition
from spirob_olr.config import problem_spec_from_cfg
from spirob_olr.pipeline.checks import check_config
from spirob_olr.pipeline.comparisons import run_ablation
from spirob_olr.pipeline.experts import generate_experts
from spirob_olr.pipeline.parallel import RecordError, read_records, record_checksum
from spirob_olr.pipeline.refine import refine_conditions

ROOT = Path(__file__).resolve().parents[1]
CONDITIONS = [TaskCondition.grasp(-0.04, 0.40), TaskCondition.grasp(-0.12, 0.15)]
BUDGET = 8


def small(cfg):
    """The smoke config with an 8-rollout budget everywhere, one worker."""
    out = copy.deepcopy(cfg)
    for task in ("grasp", "throw"):
        out["profile"][task].update(expert_budget=BUDGET, refine_budget=BUDGET)
    out["parallel"]["n_jobs"] = 1
    return out


@pytest.fixture(scope="module")
def cfg():
    return small(check_config(load_config(["profile=smoke"], str(ROOT / "conf"))))


@pytest.fixture(scope="module")
def starts():
    return np.stack([np.full(24, 0.2), np.full(24, 0.4)])


@pytest.fixture(scope="module")
def refined(cfg, starts, tmp_path_factory):
    """One refinement of both conditions: (directory, records)."""
    out = tmp_path_factory.mktemp("refined")
    return out, refine_conditions(cfg, problem_spec_from_cfg(cfg), CONDITIONS, starts, out, "grasp")


def without_time(record):
    return {k: v for k, v in record.items() if k not in ("wall_time_s", "checksum")}


def mtimes(directory):
    return {p.name: p.stat().st_mtime_ns for p in sorted(Path(directory).glob("*.json"))}


def copy_of(directory, tmp_path):
    target = tmp_path / "records"
    shutil.copytree(directory, target)
    return target


def test_a_condition_refined_alone_or_in_a_set_gives_the_same_record(cfg, starts, refined, tmp_path):
    _, together = refined
    alone = refine_conditions(cfg, problem_spec_from_cfg(cfg), CONDITIONS[1:], starts[1:], tmp_path / "alone", "grasp")
    assert without_time(alone[0]) == without_time(together[1])
    assert together[0]["seed"] != together[1]["seed"]
    # the no-NN ablation's random start is the condition's own too
    spec = problem_spec_from_cfg(cfg)
    abl_set = run_ablation(cfg, spec, "grasp", "no_nn", CONDITIONS, starts, tmp_path / "abl_set")
    abl_one = run_ablation(cfg, spec, "grasp", "no_nn", CONDITIONS[1:], starts[1:], tmp_path / "abl_one")
    assert without_time(abl_one[0]) == without_time(abl_set[1])


def test_an_expert_generated_alone_or_in_a_set_gives_the_same_record(cfg, tmp_path):
    together = generate_experts(cfg, problem_spec_from_cfg(cfg), CONDITIONS, tmp_path / "set", "grasp")
    alone = generate_experts(cfg, problem_spec_from_cfg(cfg), CONDITIONS[1:], tmp_path / "one", "grasp")
    assert without_time(alone[0]) == without_time(together[1])


def changed(value):
    """A different value of the same kind."""
    if isinstance(value, bool):
        return not value
    if isinstance(value, int):
        return value + 3
    if isinstance(value, float):
        return 2 * value + 1
    if isinstance(value, str):
        return value + "_changed"
    if isinstance(value, list):
        return value + ["changed"]
    return "changed"


def leaves(section, prefix):
    for key, value in section.items():
        if isinstance(value, dict) and value:
            yield from leaves(value, f"{prefix}.{key}")
        else:
            yield f"{prefix}.{key}"


def with_value(cfg, dotted, value):
    out = copy.deepcopy(cfg)
    node = out
    *path, last = dotted.split(".")
    for key in path:
        node = node[key]
    node[last] = value
    return out


def lookup(cfg, dotted):
    node = cfg
    for key in dotted.split("."):
        node = node[key]
    return node


def neutral_keys():
    cfg = check_config(load_config(["profile=smoke"], str(ROOT / "conf")))
    keys = [k for section in ("parallel", "tracking", "hardware") for k in leaves(cfg[section], section)]
    keys += list(leaves(cfg["profile"]["baselines"], "profile.baselines"))
    keys += list(leaves(cfg["profile"]["ablations"], "profile.ablations"))
    return keys


@pytest.mark.parametrize("key", neutral_keys())
def test_a_setting_that_cannot_change_a_result_reuses_every_record(cfg, starts, refined, tmp_path, key):
    directory = copy_of(refined[0], tmp_path)
    before = mtimes(directory)
    other = with_value(cfg, key, changed(lookup(cfg, key)))
    again = refine_conditions(other, problem_spec_from_cfg(other), CONDITIONS, starts, directory, "grasp")
    assert mtimes(directory) == before, f"changing {key} recomputed a record"
    assert again == refined[1]  # wall times included: nothing was rerun


def test_experts_are_reused_when_every_neutral_setting_changes_at_once(cfg, tmp_path):
    first = generate_experts(cfg, problem_spec_from_cfg(cfg), CONDITIONS[:1], tmp_path, "grasp")
    before, other = mtimes(tmp_path), cfg
    for key in neutral_keys():
        other = with_value(other, key, changed(lookup(other, key)))
    assert generate_experts(other, problem_spec_from_cfg(other), CONDITIONS[:1], tmp_path, "grasp") == first
    assert mtimes(tmp_path) == before


def test_a_result_relevant_change_recomputes(cfg, starts, refined, tmp_path):
    directory = copy_of(refined[0], tmp_path)
    before = mtimes(directory)
    other = with_value(cfg, "objective.w_gap", 2 * cfg["objective"]["w_gap"] + 1)
    again = refine_conditions(other, problem_spec_from_cfg(other), CONDITIONS, starts, directory, "grasp")
    after = mtimes(directory)
    assert all(after[name] != before[name] for name in before)
    assert [r["fingerprint"] for r in again] != [r["fingerprint"] for r in refined[1]]


def damage_truncate(path):
    text = path.read_text()
    path.write_text(text[: len(text) // 2])


def damage_garbage(path):
    path.write_bytes(b"\x00\xff garbage \x89PNG")


def damage_edit(path):  # valid JSON, hand-edited: a failure turned into a success
    record = json.loads(path.read_text())
    record["success"] = not record["success"]
    path.write_text(json.dumps(record))


@pytest.mark.parametrize("damage", [damage_truncate, damage_garbage, damage_edit])
def test_a_damaged_record_is_named_moved_aside_and_recomputed(cfg, starts, refined, tmp_path, caplog, damage):
    directory = copy_of(refined[0], tmp_path)
    name = f"{CONDITIONS[0].condition_id}.json"
    damage(directory / name)
    with pytest.raises(RecordError, match=re.escape(name)):  # a reader is refused, naming the file
        read_records(directory, [c.condition_id for c in CONDITIONS])
    before = mtimes(directory)
    with caplog.at_level(logging.WARNING, logger="spirob_olr.pipeline.parallel"):
        again = refine_conditions(cfg, problem_spec_from_cfg(cfg), CONDITIONS, starts, directory, "grasp")
    assert any(name in r.getMessage() and r.levelno == logging.WARNING for r in caplog.records)
    assert (directory / f"{name}.corrupt").is_file()
    assert mtimes(directory)[name] != before[name]  # recomputed ...
    assert mtimes(directory)[CONDITIONS[1].condition_id + ".json"] == before[CONDITIONS[1].condition_id + ".json"]
    assert without_time(again[0]) == without_time(refined[1][0])  # ... to the same result
    assert again[0]["checksum"] == record_checksum(again[0])
    assert read_records(directory, [c.condition_id for c in CONDITIONS])[0] == again[0]


def test_a_record_from_another_config_is_recomputed_not_reused(cfg, starts, refined, tmp_path):
    directory = tmp_path / "records"
    other = with_value(cfg, "objective.w_gap", 2 * cfg["objective"]["w_gap"] + 1)
    stale = refine_conditions(other, problem_spec_from_cfg(other), CONDITIONS[:1], starts[:1], directory, "grasp")
    again = refine_conditions(cfg, problem_spec_from_cfg(cfg), CONDITIONS[:1], starts[:1], directory, "grasp")
    assert again[0]["fingerprint"] != stale[0]["fingerprint"]
    assert without_time(again[0]) == without_time(refined[1][0])
    assert not list(directory.glob("*.corrupt"))  # stale, not corrupt: simply overwritten
