"""Warm-start predictor: config validation, split and normalization, real training, determinism, save/load."""

import pickle
import shutil

import numpy as np
import pytest
import torch

from spirob_olr.actuation import DEFAULT_BOUNDS, PARAM_DIM, PARAM_LAYOUT, neutral_p
from spirob_olr.learn.config import WarmStartConfig
from spirob_olr.learn.data import WarmStartDataModule
from spirob_olr.learn.model import WarmStartModel
from spirob_olr.learn.normalization import PARAM_COMPONENT_NAMES, split_indices
from spirob_olr.learn.train import train_warmstart

X_RANGE, Z_RANGE = (-0.228, 0.227), (-0.100, 0.450)  # the paper's grasp workspace (m)
VARYING = [PARAM_LAYOUT["b0"].start, PARAM_LAYOUT["beta"].start, PARAM_LAYOUT["kappa"].start]


def mapping(m: int, seed: int):
    """m grasp conditions in the workspace and a smooth p(x, z): three components vary, 21 stay at neutral_p."""
    rng = np.random.default_rng(seed)
    x, z = rng.uniform(*X_RANGE, m), rng.uniform(*Z_RANGE, m)
    xi = np.zeros((m, 6))
    xi[:, 0], xi[:, 1] = x, z
    xn, zn = (2 * x - sum(X_RANGE)) / np.ptp(X_RANGE), (2 * z - sum(Z_RANGE)) / np.ptp(Z_RANGE)  # in [-1, 1]
    p = np.tile(neutral_p(), (m, 1))
    p[:, VARYING[0]] = 0.5 + 0.3 * np.sin(np.pi * xn)
    p[:, VARYING[1]] = 3.0 * zn
    p[:, VARYING[2]] = 1.0 + 0.5 * xn * zn
    return xi, p


def fit(tmp_path, m=40, seed=0, **config):
    xi, p = mapping(m, seed=100 + m)
    config = WarmStartConfig(**{"max_epochs": 10, "seed": seed, "mirror_augment": False, **config})
    return train_warmstart(xi, p, DEFAULT_BOUNDS, config, tmp_path / f"work{seed}")


@pytest.mark.parametrize("field, value", [
    ("hidden_sizes", ()), ("hidden_sizes", (64, 0)), ("hidden_sizes", "64"), ("hidden_sizes", (32.5,)),
    ("activation", "gelu"), ("learning_rate", 0.0), ("learning_rate", float("nan")), ("weight_decay", -1e-4),
    ("max_epochs", 0), ("max_epochs", 2.5), ("batch_size", 0), ("batch_size", True), ("val_fraction", 0.0),
    ("val_fraction", 1.0), ("seed", -1), ("seed", 2**32), ("early_stopping_patience", -1),
    ("early_stopping_patience", 1.5),
])
def test_bad_config_names_the_field(field, value):
    with pytest.raises(ValueError, match=rf"model\.{field}\b"):
        WarmStartConfig(**{field: value})


def test_config_accepts_a_list_of_widths():
    assert WarmStartConfig(hidden_sizes=[64, 32]).hidden_sizes == (64, 32)


@pytest.mark.parametrize("m, n_val", [(1, 0), (2, 1), (3, 1), (100, 15)])
def test_split_sizes_and_seeding(m, n_val):
    train, val = split_indices(m, 0.15, seed=3)
    assert len(val) == n_val and len(train) == m - n_val
    np.testing.assert_array_equal(np.sort(np.concatenate([train, val])), np.arange(m))
    np.testing.assert_array_equal(split_indices(m, 0.15, seed=3)[1], val)
    if m == 100:
        assert not np.array_equal(split_indices(m, 0.15, seed=4)[1], val)


def test_normalization_uses_train_statistics_and_floors_constant_columns():
    xi, p = mapping(50, seed=1)
    dm = WarmStartDataModule(xi, p, DEFAULT_BOUNDS, 0.2, 8, seed=0)
    norm = dm.normalization
    np.testing.assert_allclose(norm.mean, xi[dm.train_idx].mean(0))
    np.testing.assert_allclose(norm.std[:2], xi[dm.train_idx, :2].std(0))
    np.testing.assert_array_equal(norm.std[2:], 1.0)  # tau, d, v_min are constant in a grasp-only set
    np.testing.assert_allclose(norm.from_unit(norm.to_unit(p)), p, atol=1e-12)
    assert dm.z.min() >= 0 and dm.z.max() <= 1
    assert len(PARAM_COMPONENT_NAMES) == PARAM_DIM and PARAM_COMPONENT_NAMES[1] == "beta[0]"


def test_data_module_rejects_targets_outside_the_bounds():
    xi, p = mapping(5, seed=1)
    p[3, PARAM_LAYOUT["k_w"]] = 25.0
    with pytest.raises(ValueError, match=r"rows \[3\].*k_w"):
        WarmStartDataModule(xi, p, DEFAULT_BOUNDS, 0.2, 8, seed=0)
    with pytest.raises(ValueError, match=r"shape \(5, 24\)"):
        WarmStartDataModule(xi, p[:, :10], DEFAULT_BOUNDS, 0.2, 8, seed=0)


def test_learns_a_smooth_mapping(tmp_path):
    xi, p = mapping(80, seed=0)
    res = train_warmstart(xi, p, DEFAULT_BOUNDS, WarmStartConfig(max_epochs=300, mirror_augment=False), tmp_path)
    xi_test, p_test = mapping(200, seed=1)
    norm = res.model.normalization
    z_hat, z_test, z_train = norm.to_unit(res.model.predict(xi_test)), norm.to_unit(p_test), norm.to_unit(p)
    mae_model = np.abs(z_hat - z_test)[:, VARYING].mean()
    mae_mean = np.abs(z_train[:, VARYING].mean(0) - z_test[:, VARYING]).mean()
    assert mae_model < 0.3 * mae_mean, (mae_model, mae_mean)
    constant = np.setdiff1d(np.arange(PARAM_DIM), VARYING)
    assert np.abs(z_hat - z_test)[:, constant].max() < 0.02
    m = res.metrics
    assert m["n_train"] == 68 and m["n_val"] == 12
    assert 0 < m["val_mae"] < 0.3 * mae_mean and 0 < m["train_loss"] < 0.01 and m["val_loss"] < 0.01
    assert set(PARAM_LAYOUT) == {k[len("val_mae_"):] for k in m if k.startswith("val_mae_")}
    assert m["val_mae_b0"] > m["val_mae_epsilon"]  # a varying group is harder than a constant one
    assert m["train_time_s"] == res.train_time_s > 0


def test_same_seed_gives_identical_weights_and_another_seed_differs(tmp_path):
    a, b, c = fit(tmp_path, seed=5), fit(tmp_path, seed=5), fit(tmp_path, seed=6)
    sa, sb, sc = (r.model.state_dict() for r in (a, b, c))
    assert sa.keys() == sb.keys() and all(torch.equal(sa[k], sb[k]) for k in sa)
    assert a.metrics["val_loss"] == b.metrics["val_loss"]
    assert not all(torch.equal(sa[k], sc[k]) for k in sa)


def test_predictions_stay_inside_the_bounds_far_outside_the_training_range(tmp_path):
    model = fit(tmp_path, learning_rate=0.05).model
    xi = np.random.default_rng(0).normal(scale=1e4, size=(500, 6))
    p_hat = model.predict(xi)
    assert p_hat.shape == (500, PARAM_DIM) and DEFAULT_BOUNDS.contains(p_hat).all()
    assert np.any(p_hat == DEFAULT_BOUNDS.upper) or np.any(p_hat == DEFAULT_BOUNDS.lower)  # saturated, not escaped
    assert model.predict(xi[0]).shape == (PARAM_DIM,)
    with pytest.raises(ValueError, match="shape"):
        model.predict(xi[:, :5])


def test_save_load_round_trip_without_pickle(tmp_path, monkeypatch):
    model = fit(tmp_path).model
    saved = model.save(tmp_path / "saved")
    assert sorted(f.name for f in saved.iterdir()) == ["config.json", "normalization.json", "weights.safetensors"]
    fresh = tmp_path / "copy"
    fresh.mkdir()
    for f in saved.iterdir():
        shutil.copy(f, fresh / f.name)

    def no_pickle(*args, **kwargs):
        raise AssertionError("load must not unpickle")

    for target, name in ((pickle, "load"), (pickle, "loads"), (torch, "load")):
        monkeypatch.setattr(target, name, no_pickle)
    loaded = WarmStartModel.load(fresh)
    xi, _ = mapping(30, seed=9)
    np.testing.assert_array_equal(loaded.predict(xi), model.predict(xi))
    assert loaded.config == model.config
    np.testing.assert_array_equal(loaded.normalization.std, model.normalization.std)
    assert not list(tmp_path.rglob("*.ckpt")) + list(tmp_path.rglob("*.pt")) + list(tmp_path.rglob("*.pkl"))


def test_single_pair_trains_without_validation(tmp_path):
    res = fit(tmp_path, m=1, max_epochs=3)
    assert res.metrics["n_train"] == 1 and res.metrics["n_val"] == 0
    assert np.isnan(res.metrics["val_loss"]) and np.isfinite(res.metrics["train_loss"])
    assert DEFAULT_BOUNDS.contains(res.model.predict(np.zeros((2, 6)))).all()


def test_mirror_augmentation_doubles_the_training_pairs_and_teaches_the_symmetry(tmp_path):
    """Trained on the left half only, the mirrored model predicts the mirrored p on the right."""
    from spirob_olr.actuation import mirror_params
    from spirob_olr.conditions import mirror_xi

    xi, p = mapping(60, seed=0)
    xi[:, 0] = -np.abs(xi[:, 0])  # left side only
    data = WarmStartDataModule(xi, p, DEFAULT_BOUNDS, 0.2, 8, seed=0, mirror=True)
    plain = WarmStartDataModule(xi, p, DEFAULT_BOUNDS, 0.2, 8, seed=0)
    assert len(data.train_idx) == 2 * len(plain.train_idx) and len(data.val_idx) == len(plain.val_idx)
    res = train_warmstart(xi, p, DEFAULT_BOUNDS, WarmStartConfig(max_epochs=200, mirror_augment=True), tmp_path)
    right = mirror_xi(xi[:10])
    norm = res.model.normalization
    err = np.abs(norm.to_unit(res.model.predict(right)) - norm.to_unit(mirror_params(p[:10]))).mean()
    assert err < 0.05, err


def test_early_stopping_keeps_the_weights_of_the_best_validation_epoch(tmp_path):
    """On targets that are pure noise the validation loss turns up soon: training stops `patience` epochs after
    its minimum and the kept weights are that epoch's (their validation loss is the curve's minimum)."""
    xi, _ = mapping(40, seed=3)
    p = DEFAULT_BOUNDS.lower + np.random.default_rng(0).uniform(size=(40, PARAM_DIM)) * (
        DEFAULT_BOUNDS.upper - DEFAULT_BOUNDS.lower)
    config = WarmStartConfig(max_epochs=300, early_stopping_patience=10, mirror_augment=False, val_fraction=0.25)
    res = train_warmstart(xi, p, DEFAULT_BOUNDS, config, tmp_path)
    val = np.array(res.history["val_loss"])
    m = res.metrics
    assert m["epochs_run"] == len(val) < 300
    assert m["best_epoch"] == int(np.argmin(val)) + 1 == m["epochs_run"] - 10
    assert m["val_loss"] == pytest.approx(val.min(), rel=1e-5) and val[-1] > val.min()
    assert not list(tmp_path.glob("checkpoints-*"))  # the checkpoint is read back, then removed
    full = train_warmstart(xi, p, DEFAULT_BOUNDS, WarmStartConfig(**{**config.__dict__, "early_stopping_patience": 0,
                                                                     "max_epochs": 30}), tmp_path)
    assert full.metrics["epochs_run"] == full.metrics["best_epoch"] == 30
