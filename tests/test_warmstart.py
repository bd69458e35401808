"""The warm start as a library: model directory round trip, nearest-expert proposals, and a physical check."""

import json
from pathlib import Path

import numpy as np
import pytest

from spirob_olr.actuation import DEFAULT_BOUNDS, mirror_params, neutral_p
from spirob_olr.cli import load_config
from spirob_olr.conditions import TaskCondition, mirror_xi
from spirob_olr.config import problem_spec_from_cfg
from spirob_olr.learn.config import START_KINDS, WarmStartConfig
from spirob_olr.learn.train import train_warmstart
from spirob_olr.pipeline.experts import read_expert_records
from spirob_olr.pipeline.warmstart import PAIRS_FILE, load_warm_start, save_training_pairs, training_records
from spirob_olr.sim import RolloutEngine
from spirob_olr.verdict import judge_kept

ROOT = Path(__file__).resolve().parents[1]


def synthetic_records(m: int, seed: int = 0) -> list[dict]:
    """m grasp 'expert records' at random positions with random p inside the box."""
    rng = np.random.default_rng(seed)
    out = []
    for i in range(m):
        xi = [rng.uniform(-0.2, 0.2), rng.uniform(0.0, 0.4), 0.0, 0.0, 0.0, 0.0]
        p = DEFAULT_BOUNDS.lower + rng.uniform(size=24) * (DEFAULT_BOUNDS.upper - DEFAULT_BOUNDS.lower)
        out.append({"condition_id": f"c{i}", "xi": xi, "p": p.tolist(), "success": bool(i % 2)})
    return out


@pytest.fixture(scope="module")
def model_dir(tmp_path_factory):
    records = synthetic_records(8)
    xi, p = np.array([r["xi"] for r in records]), np.array([r["p"] for r in records])
    config = WarmStartConfig(max_epochs=5, mirror_augment=False)
    work = tmp_path_factory.mktemp("ws")
    model = train_warmstart(xi, p, DEFAULT_BOUNDS, config, work / "lightning").model
    model.save(work / "model")
    save_training_pairs(work / "model", records)
    return work / "model", model, records


def test_round_trip_of_the_model_directory(model_dir):
    directory, model, records = model_dir
    ws = load_warm_start(directory)
    xi = np.array([r["xi"] for r in records])
    np.testing.assert_array_equal(ws.xi_train, xi)
    np.testing.assert_array_equal(ws.p_train, np.array([r["p"] for r in records]))
    np.testing.assert_allclose(ws.propose(xi, "mlp"), model.predict(xi), rtol=0, atol=1e-12)
    assert json.loads((directory / PAIRS_FILE).read_text())["condition_id"] == [r["condition_id"] for r in records]


def test_every_kind_gives_one_start_per_condition_inside_the_box(model_dir):
    ws = load_warm_start(model_dir[0])
    conditions = [TaskCondition.grasp(0.05, 0.2), TaskCondition.grasp(-0.1, 0.1)]
    for kind in START_KINDS:
        p = ws.propose(conditions, kind)
        assert p.shape == (2, 24)
        assert np.all(p >= DEFAULT_BOUNDS.lower) and np.all(p <= DEFAULT_BOUNDS.upper)
    np.testing.assert_array_equal(ws.propose(conditions, "neutral"), np.tile(neutral_p(), (2, 1)))
    with pytest.raises(ValueError, match="unknown warm start"):
        ws.propose(conditions, "mean")


def test_nearest_returns_the_training_p_and_the_mirror_its_mirror_image(model_dir):
    records = model_dir[2]
    ws = load_warm_start(model_dir[0])
    xi, p = np.array([r["xi"] for r in records]), np.array([r["p"] for r in records])
    np.testing.assert_array_equal(ws.propose(xi, "nearest"), p)
    np.testing.assert_array_equal(ws.propose(xi, "nearest_mirror"), p)
    np.testing.assert_array_equal(ws.propose(mirror_xi(xi), "nearest_mirror"), mirror_params(p))
    assert not np.array_equal(ws.propose(mirror_xi(xi), "nearest"), mirror_params(p))


def test_a_task_without_training_experts_starts_from_neutral_and_the_others_from_their_expert(model_dir):
    records = model_dir[2]  # grasp experts only, as when no throw expert verified
    ws = load_warm_start(model_dir[0])
    grasp = TaskCondition.from_xi(records[3]["xi"])
    throw = TaskCondition.throw(0.05, 0.2, 90.0, 0.5)
    for kind in ("nearest", "nearest_mirror"):
        starts = ws.propose([grasp, throw, grasp], kind)
        np.testing.assert_array_equal(starts[[0, 2]], np.array([records[3]["p"]] * 2))
        np.testing.assert_array_equal(starts[1], neutral_p())


def test_records_handed_in_replace_the_directory_pairs_and_no_pairs_is_a_clear_error(model_dir, tmp_path):
    directory, model, records = model_dir
    kept = training_records(records, successes_only=True)
    assert [r["condition_id"] for r in kept] == [f"c{i}" for i in range(1, 8, 2)]
    ws = load_warm_start(directory, records=kept)
    np.testing.assert_array_equal(ws.propose(np.array(kept[0]["xi"]), "nearest")[0], kept[0]["p"])
    no_pairs = tmp_path / "bare"
    model.save(no_pairs)
    with pytest.raises(ValueError, match=PAIRS_FILE):
        load_warm_start(no_pairs).propose(np.array(kept[0]["xi"]), "nearest")
    with pytest.raises(FileNotFoundError, match="train_warmstart"):
        load_warm_start(tmp_path / "missing")


def test_the_proposed_start_of_a_solved_training_condition_passes_the_verdict():
    """Physical: the committed 90 deg throw experts (no grasp expert verifies on the measured SpiRob); the
    nearest-expert start of a training condition whose expert is a verified success is that success again, and
    its mirror image solves the mirrored condition."""
    cfg = load_config([], str(ROOT / "conf"))
    records = read_expert_records(ROOT / "data" / "conditions", ROOT / "data" / "experts", ["throw90"])
    solved = [r for r in records if r["success"]]
    assert solved, "no committed throw90 expert is a verified success"
    ws = load_warm_start(records=training_records(records, successes_only=True))
    cond = TaskCondition.from_dict(solved[0]["condition"])
    spec = problem_spec_from_cfg(cfg)
    engine = RolloutEngine(spec.scene, nthread=2)
    p = ws.propose([cond], "nearest")[0]
    np.testing.assert_array_equal(p, solved[0]["p"])
    assert judge_kept(spec.problem(engine, cond), p).success
    mirrored = TaskCondition.from_xi(mirror_xi(cond.xi))
    p_mirror = ws.propose([mirrored], "nearest_mirror")[0]
    np.testing.assert_allclose(p_mirror, mirror_params(p))
    assert judge_kept(spec.problem(engine, mirrored), p_mirror).success


def test_start_ablations_refine_from_their_warm_start_and_cost_ablations_from_the_configured_one(model_dir, tmp_path):
    """Real refinements of 2 rollouts: each record's start is the one its ablation names."""
    import copy

    from spirob_olr.pipeline.checks import check_config
    from spirob_olr.pipeline.comparisons import START_ABLATIONS, random_starts, run_ablation

    cfg = copy.deepcopy(check_config(load_config(["profile=smoke"], str(ROOT / "conf"))))
    cfg["profile"]["grasp"]["refine_budget"] = 2
    spec = problem_spec_from_cfg(cfg)
    ws = load_warm_start(model_dir[0])
    conditions = [TaskCondition.grasp(-0.04, 0.40)]
    configured = ws.propose(conditions, "mlp")
    for name in ("nearest_start", "nearest_mirror_start", "no_nn", "no_gap"):
        rec = run_ablation(cfg, spec, "grasp", name, conditions, configured, tmp_path / name, warm_start=ws)[0]
        kind = START_ABLATIONS.get(name)
        expected = (random_starts(cfg, spec, "grasp", conditions) if kind == "random" else
                    configured if kind is None else ws.propose(conditions, kind))[0]
        np.testing.assert_allclose(rec["start_p"], expected)
        assert rec["evaluations"] <= 2
    with pytest.raises(ValueError, match="pass warm_start"):
        run_ablation(cfg, spec, "grasp", "nearest_start", conditions, configured, tmp_path / "x")


def test_the_mlp_cmaes_baseline_is_cmaes_from_the_mlp_start(model_dir, tmp_path):
    """The paper's CMA-ES + NN row as a baseline: the same record as refine_conditions from the MLP's p_hat."""
    import copy

    from spirob_olr.pipeline.checks import check_config
    from spirob_olr.pipeline.comparisons import run_baseline
    from spirob_olr.pipeline.refine import refine_conditions

    cfg = copy.deepcopy(check_config(load_config(["profile=smoke"], str(ROOT / "conf"))))
    cfg["profile"]["grasp"]["refine_budget"] = 2
    spec = problem_spec_from_cfg(cfg)
    ws = load_warm_start(model_dir[0])
    conditions = [TaskCondition.grasp(-0.12, 0.15)]
    p_hat = ws.propose(conditions, "mlp")
    base = run_baseline(cfg, spec, "grasp", "mlp_cmaes", conditions, p_hat, model_dir[2], tmp_path / "b")[0]
    ref = refine_conditions(cfg, spec, conditions, p_hat, tmp_path / "r", "grasp")[0]
    assert {k: v for k, v in base.items() if k not in ("wall_time_s", "checksum")} == \
        {k: v for k, v in ref.items() if k not in ("wall_time_s", "checksum")}


def test_start_candidates_are_the_k_nearest_nearest_first_and_one_start_for_the_other_kinds(model_dir):
    records = model_dir[2]
    ws = load_warm_start(model_dir[0])
    grasp, throw = TaskCondition.from_xi(records[3]["xi"]), TaskCondition.throw(0.05, 0.2, 90.0, 0.5)
    near, neutral = ws.candidates([grasp, throw], "nearest_mirror", 5)
    assert near.shape == (5, 24) and neutral.shape == (1, 24)  # the throw task has no expert: the neutral p alone
    np.testing.assert_array_equal(near[0], records[3]["p"])
    np.testing.assert_array_equal(near[0], ws.propose([grasp], "nearest_mirror")[0])
    assert len({tuple(row) for row in near}) == 5  # five distinct experts or mirror images
    np.testing.assert_array_equal(neutral[0], neutral_p())
    assert ws.candidates([grasp], "nearest", 50)[0].shape == (len(records), 24)  # at most every expert, once
    for kind in ("mlp", "neutral"):  # one start whatever k: start_candidates is an upper bound
        np.testing.assert_array_equal(ws.candidates([grasp], kind, 8)[0], ws.propose([grasp], kind))


def test_start_candidates_config_is_checked():
    assert WarmStartConfig(start="nearest_mirror", start_candidates=8).start_candidates == 8
    assert WarmStartConfig(start="mlp", start_candidates=8).start_candidates == 8  # an upper bound: mlp gives 1
    with pytest.raises(ValueError, match="model.start_candidates must be an integer >= 1, got 0"):
        WarmStartConfig(start="nearest", start_candidates=0)
