import math

import numpy as np
import pytest

from spirob_olr.actuation import (
    DEFAULT_BOUNDS,
    PARAM_DIM,
    PARAM_LAYOUT,
    PARAM_NAMES,
    PHASE_WIDTH,
    ParamBounds,
    modulation,
    neutral_p,
    phase_boundaries,
    phase_functions,
    tendon_commands,
    time_warp,
    unpack,
)

T = 2.0


def sig(x):
    return 1.0 / (1.0 + math.exp(-x))


def make_p(**parts):
    p = neutral_p()
    for name, value in parts.items():
        p[PARAM_LAYOUT[name]] = value
    return p


def default_spec():
    return {"b0": (0, 1), "beta": (-4, 4), "s0": (-1, 1), "gamma": (-4, 4), "kappa": (0, 2),
            "epsilon": (-0.5, 0.5), "k_w": (1, 20), "c_w": (0.1, 0.9), "rho": (-2, 2), "a": (-1, 1)}


# --- layout and bounds ---------------------------------------------------------

def test_layout_is_contiguous_in_paper_order():
    sizes = [PARAM_LAYOUT[n].stop - PARAM_LAYOUT[n].start for n in PARAM_NAMES]
    assert sizes == [1, 4, 1, 4, 1, 1, 1, 1, 5, 5]
    assert PARAM_LAYOUT["b0"].start == 0 and PARAM_LAYOUT["a"].stop == PARAM_DIM == 24
    assert all(PARAM_LAYOUT[a].stop == PARAM_LAYOUT[b].start for a, b in zip(PARAM_NAMES, PARAM_NAMES[1:]))


def test_unpack_shapes_and_values():
    p = np.arange(2 * 3 * 24, dtype=float).reshape(2, 3, 24)
    q = unpack(p)
    assert q["b0"].shape == (2, 3) and q["beta"].shape == (2, 3, 4) and q["a"].shape == (2, 3, 5)
    assert q["s0"][0, 0] == 5 and list(q["gamma"][0, 0]) == [6, 7, 8, 9]
    assert q["kappa"][0, 0] == 10 and q["epsilon"][0, 0] == 11 and q["k_w"][0, 0] == 12 and q["c_w"][0, 0] == 13
    assert list(q["rho"][0, 0]) == [14, 15, 16, 17, 18] and q["a"][1, 2, -1] == 24 * 6 - 1
    with pytest.raises(ValueError, match="24"):
        unpack(np.zeros(23))


def test_default_bounds_and_neutral_p():
    lo, hi = DEFAULT_BOUNDS.lower, DEFAULT_BOUNDS.upper
    assert lo[PARAM_LAYOUT["k_w"]][0] == 1 and hi[PARAM_LAYOUT["k_w"]][0] == 20
    assert np.all(lo[PARAM_LAYOUT["rho"]] == -2) and np.all(hi[PARAM_LAYOUT["a"]] == 1)
    p = neutral_p()
    assert DEFAULT_BOUNDS.contains(p)
    q = unpack(p)
    assert (q["b0"], q["kappa"], q["epsilon"], q["k_w"], q["c_w"]) == (0.5, 1.0, 0.0, 5.0, 0.5)
    # the neutral start holds both tendons at 0.5
    np.testing.assert_allclose(tendon_commands(p, np.linspace(0, T, 7), T), 0.5, atol=1e-15)


def test_bounds_from_dict_vector_entries_clip_and_contains():
    spec = default_spec()
    spec["beta"] = ([-1, -2, -3, -4], [1, 2, 3, 4])
    b = ParamBounds.from_dict(spec)
    assert list(b.upper[PARAM_LAYOUT["beta"]]) == [1, 2, 3, 4]
    p = np.stack([neutral_p(), neutral_p()])
    p[1, PARAM_LAYOUT["beta"]] = 10.0
    assert list(b.contains(p)) == [True, False]
    assert list(b.clip(p)[1, PARAM_LAYOUT["beta"]]) == [1, 2, 3, 4]


@pytest.mark.parametrize("edit, key", [
    (lambda s: s.pop("c_w"), "c_w"),
    (lambda s: s.update(bogus=(0, 1)), "bogus"),
    (lambda s: s.update(kappa=(2, 2)), "kappa"),
    (lambda s: s.update(rho=([-1, -1, 3, -1, -1], 2)), "rho"),
    (lambda s: s.update(gamma=(-1, 1, 2)), "gamma"),
    (lambda s: s.update(a=([0, 0], [1, 1])), "'a'"),
])
def test_bounds_validation_names_the_key(edit, key):
    spec = default_spec()
    edit(spec)
    with pytest.raises(ValueError, match=key):
        ParamBounds.from_dict(spec)


# --- time warp -----------------------------------------------------------------

@pytest.mark.parametrize("k_w, c_w", [(1.0, 0.1), (5.0, 0.5), (20.0, 0.9), (20.0, 0.1)])
def test_eta_spans_minus_half_to_half(k_w, c_w):
    s = np.linspace(0, 1, 1001)
    eta = time_warp(s, [k_w], [c_w])[0] - 0.5
    assert eta[0] == pytest.approx(-0.5, abs=1e-15) and eta[-1] == pytest.approx(0.5, abs=1e-15)
    assert np.all(eta >= -0.5 - 1e-15) and np.all(eta <= 0.5 + 1e-15)
    assert np.all(np.diff(eta) > 0)


def test_time_warp_hand_value_and_rejects_nonpositive_k_w():
    # k_w = 4, c_w = 0.25 at s = 1/2: (sig(1) - sig(-1)) / (sig(3) - sig(-1))
    assert time_warp([0.5], [4.0], [0.25])[0, 0] == pytest.approx((sig(1) - sig(-1)) / (sig(3) - sig(-1)), rel=1e-13)
    with pytest.raises(ValueError, match="k_w"):
        time_warp([0.5], [0.0], [0.5])


# --- phase functions and modulation ---------------------------------------------

def test_phase_boundaries_hand_value_and_ordering():
    c = phase_boundaries([[0, 0, 0, 0, math.log(2)]])[0]
    np.testing.assert_allclose(c, [0, 1 / 6, 2 / 6, 3 / 6, 4 / 6, 1], atol=1e-15)
    rho = np.random.default_rng(0).uniform(-2, 2, size=(50, 5))
    c = phase_boundaries(rho)
    assert np.all(c[:, 0] == 0) and np.all(c[:, -1] == 1) and np.all(np.diff(c, axis=1) > 0)


def test_phase_functions_partition_of_unity_and_smooth():
    rho = np.random.default_rng(1).uniform(-2, 2, size=(20, 5))
    s = np.linspace(0, 1, 4001)
    ds, w = s[1] - s[0], PHASE_WIDTH
    phi = phase_functions(rho, s)
    assert phi.shape == (20, 4001, 5)
    np.testing.assert_allclose(phi.sum(axis=-1), 1.0, atol=1e-14)
    assert phi.min() >= 0 and phi.max() <= 1
    # |phi'| <= max S' = 1 / (4 w): no jumps
    assert np.abs(np.diff(phi, axis=1)).max() <= ds / (4 * w) * (1 + 1e-9)
    # |phi''| <= 2 max |S''| = 2 / (6 sqrt(3) w^2)
    assert np.abs(np.diff(phi, 2, axis=1)).max() <= ds ** 2 * 2 / (6 * math.sqrt(3) * w ** 2)


def test_modulation_picks_phase_amplitudes():
    a = np.array([[0.2, -0.1, 0.5, 0.3, -0.4]])
    rho = np.zeros((1, 5))  # boundaries 0, .2, .4, .6, .8, 1
    centres = np.array([0.1, 0.3, 0.5, 0.7, 0.9])
    np.testing.assert_allclose(modulation(rho, a, centres, width=0.004)[0], a[0], atol=1e-9)
    # at the boundary c_k the two neighbouring phases share equally
    np.testing.assert_allclose(modulation(rho, a, np.array([0.2, 0.4]), width=0.004)[0], [0.05, 0.2], atol=1e-12)


# --- tendon commands -------------------------------------------------------------

def test_zero_polynomials_give_clipped_offsets():
    # u = clip(b0 +- (kappa g s0 + eps)) with g = a_k at each phase centre
    a = [0.2, -0.1, 0.5, 0.3, -0.4]
    p = make_p(b0=0.4, s0=0.3, kappa=1.5, epsilon=0.05, a=a, rho=0.0)
    times = T * np.array([0.1, 0.3, 0.5, 0.7, 0.9])
    u = tendon_commands(p, times, T, width=0.004)
    assert u.shape == (1, 5, 2)
    d = [1.5 * ak * 0.3 + 0.05 for ak in a]  # 0.14, 0.005, 0.275, 0.185, -0.13
    np.testing.assert_allclose(u[0, :, 0], [0.4 + x for x in d], atol=1e-9)
    np.testing.assert_allclose(u[0, :, 1], [0.4 - x for x in d], atol=1e-9)


def test_shared_polynomial_at_start_middle_end():
    # b = b0 + beta_1 eta; symmetric warp (c_w = 1/2) gives eta(T/2) = 0
    p = make_p(b0=0.5, beta=[0.6, 0, 0, 0], s0=0.7, kappa=0.0, c_w=0.5, k_w=7.0)
    u = tendon_commands(p, [0.0, T / 2, T], T)[0]
    np.testing.assert_allclose(u[:, 0], [0.2, 0.5, 0.8], atol=1e-14)
    np.testing.assert_array_equal(u[:, 0], u[:, 1])


def test_factorial_scaling_and_asymmetric_warp():
    beta, gamma = [0.2, 0.8, 2.4, 3.84], [0.4, 1.6, -4.8, 3.84]
    p = make_p(b0=0.3, beta=beta, s0=0.1, gamma=gamma, kappa=0.5, epsilon=0.02, a=0.6, k_w=4.0, c_w=0.25)
    u = tendon_commands(p, [T, T / 2], T)[0]
    # t = T: eta = 1/2 -> c1/2 + c2/8 + c3/48 + c4/384; g = a = 0.6 (all phases equal)
    b_end = 0.3 + 0.1 + 0.1 + 0.05 + 0.01
    s_end = 0.1 + 0.2 + 0.2 - 0.1 + 0.01
    np.testing.assert_allclose(u[0], [b_end + 0.5 * 0.6 * s_end + 0.02, b_end - 0.5 * 0.6 * s_end - 0.02], atol=1e-14)
    # t = T/2 with k_w = 4, c_w = 1/4: eta = zeta - 1/2 by hand
    eta = (sig(1) - sig(-1)) / (sig(3) - sig(-1)) - 0.5
    b = 0.3 + 0.2 * eta + 0.8 * eta ** 2 / 2 + 2.4 * eta ** 3 / 6 + 3.84 * eta ** 4 / 24
    s = 0.1 + 0.4 * eta + 1.6 * eta ** 2 / 2 - 4.8 * eta ** 3 / 6 + 3.84 * eta ** 4 / 24
    np.testing.assert_allclose(u[1], [b + 0.3 * s + 0.02, b - 0.3 * s - 0.02], atol=1e-13)


def test_clipping_at_both_ends():
    u = tendon_commands(np.stack([make_p(b0=0.9, epsilon=0.3), make_p(b0=0.1, epsilon=0.3)]), [0.0, T], T)
    np.testing.assert_allclose(u[0], [[1.0, 0.6], [1.0, 0.6]], atol=1e-15)
    np.testing.assert_allclose(u[1], [[0.4, 0.0], [0.4, 0.0]], atol=1e-15)


def test_batch_matches_single():
    rng = np.random.default_rng(2)
    p = rng.uniform(DEFAULT_BOUNDS.lower, DEFAULT_BOUNDS.upper, size=(6, 24))
    times = np.linspace(0, T, 301)
    u = tendon_commands(p, times, T)
    assert u.shape == (6, 301, 2) and u.min() >= 0 and u.max() <= 1
    for i in range(6):
        np.testing.assert_array_equal(u[i], tendon_commands(p[i], times, T)[0])


def test_tendon_commands_argument_validation():
    with pytest.raises(ValueError, match="horizon_s"):
        tendon_commands(neutral_p(), [0.0], 0.0)
    with pytest.raises(ValueError, match="times"):
        tendon_commands(neutral_p(), np.zeros((2, 2)), T)
    with pytest.raises(ValueError, match="24"):
        tendon_commands(np.zeros((2, 23)), [0.0], T)
    with pytest.raises(ValueError, match="nbatch"):
        tendon_commands(np.zeros((2, 3, 24)), [0.0], T)
