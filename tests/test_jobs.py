"""The per-condition job gets its typed problem config handed in: it parses no config, and its fingerprint
hashes that config's content."""

import dataclasses
import sys
from pathlib import Path

import numpy as np
import pytest

import spirob_olr.config as config
import spirob_olr.strict as strict
from spirob_olr.cli import load_config
from spirob_olr.conditions import TaskCondition
from spirob_olr.config import problem_spec_from_cfg
from spirob_olr.jsonio import jsonable
from spirob_olr.pipeline.checks import check_config
from spirob_olr.pipeline.jobs import refine_job
from spirob_olr.pipeline.parallel import fingerprint

ROOT = Path(__file__).resolve().parents[1]
CONDITION = TaskCondition.grasp(-0.04, 0.40)


@pytest.fixture(scope="module")
def spec():
    return problem_spec_from_cfg(check_config(load_config(["profile=smoke"], str(ROOT / "conf"))))


def refuse_config_parsing(monkeypatch) -> None:
    """Make ``strict.from_mapping`` and every ``config.*_from_cfg`` raise, wherever the package bound them."""
    parsers = [strict.from_mapping] + [getattr(config, n) for n in dir(config) if n.endswith("_from_cfg")]

    def refuse(*args, **kwargs):
        raise AssertionError("config parsed inside the job")

    for name, module in list(sys.modules.items()):
        if name == "spirob_olr" or name.startswith("spirob_olr."):
            for attr, value in list(vars(module).items()):
                if any(value is parser for parser in parsers):
                    monkeypatch.setattr(module, attr, refuse)


def test_refine_job_parses_no_config(spec, monkeypatch):
    expected = refine_job(spec, CONDITION.to_dict(), 2, 0, True, nthread=2)
    refuse_config_parsing(monkeypatch)
    with pytest.raises(AssertionError, match="config parsed"):  # the trap is armed
        config.problem_spec_from_cfg({})
    record = refine_job(spec, CONDITION.to_dict(), 2, 0, True, nthread=2)
    assert record["evaluations"] == 2
    assert jsonable({k: v for k, v in record.items() if k != "wall_time_s"}) == \
        jsonable({k: v for k, v in expected.items() if k != "wall_time_s"})  # NaN (no release) as None


def test_cost_overrides_replace_weights_and_unknown_ones_are_named(spec):
    ablated = spec.with_weights({"w_gap": 0.0})
    assert ablated.weights.w_gap == 0.0 and spec.weights.w_gap != 0.0
    assert dataclasses.replace(ablated.weights, w_gap=spec.weights.w_gap) == spec.weights
    with pytest.raises(ValueError, match="w_gapp"):
        spec.with_weights({"w_gapp": 0.0})


def test_the_fingerprint_of_a_spec_is_its_content(spec):
    cfg = check_config(load_config(["profile=smoke"], str(ROOT / "conf")))
    assert fingerprint(spec) == fingerprint(problem_spec_from_cfg(cfg))  # rebuilt: the same key
    upper = spec.bounds.upper.copy()
    upper[0] += 1e-12  # below any printed precision: the arrays are hashed as numbers, not as their repr
    nudged = dataclasses.replace(spec, bounds=dataclasses.replace(spec.bounds, upper=upper))
    assert fingerprint(nudged) != fingerprint(spec)
    assert fingerprint(spec.with_weights({"w_wrap": 0.0})) != fingerprint(spec)
    with pytest.raises(TypeError, match="cannot fingerprint"):
        fingerprint({"engine": object()})
    assert fingerprint(np.float64(0.5), np.arange(3)) == fingerprint(0.5, [0, 1, 2])
