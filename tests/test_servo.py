"""The tendon servos as physical drives: bounds that hold in every rollout, on random and co-contracted p.

The servo model (``spirob_olr.robot.mjcf``): a spool on a slide joint, driven by a voltage-saturated position
servo with back-EMF damping, the sum clamped to the stall force; the cable an inextensible tendon ending on the
spool. These tests roll out 144 random p (a third of them co-contracted: both commands high) through the
configured motors and check what a real servo guarantees.
"""

from pathlib import Path

import numpy as np
import pytest

from spirob_olr.actuation import DEFAULT_BOUNDS, executed_commands
from spirob_olr.cli import load_config
from spirob_olr.config import motor_from_cfg, scene_from_cfg
from spirob_olr.robot.mjcf import SPOOL_GAP_M
from spirob_olr.sim import RolloutEngine

ROOT = Path(__file__).resolve().parents[1]
HORIZON_S = 3.5
N_RANDOM = 144
WINDOW_S = 0.01


@pytest.fixture(scope="module")
def setup():
    cfg = load_config([], str(ROOT / "conf"))
    engine = RolloutEngine(scene_from_cfg(cfg), nthread=2)
    motor = motor_from_cfg(cfg)
    rng = np.random.default_rng(35)
    p = DEFAULT_BOUNDS.lower + rng.random((N_RANDOM, 24)) * (DEFAULT_BOUNDS.upper - DEFAULT_BOUNDS.lower)
    p[: N_RANDOM // 3, 0] = rng.uniform(0.75, 1.0, N_RANDOM // 3)  # b0 high: both cables pulled at once
    times = np.arange(engine.nstep_for(HORIZON_S)) * engine.timestep
    commands = executed_commands(p, times, HORIZON_S, cfg["actuation"]["phase_width"], motor)
    traj, states = engine.run_with_states(commands, (0.05, 0.30))
    return dict(cfg=cfg, engine=engine, motor=motor, p=p, commands=commands, traj=traj, states=states)


def window_mean(x: np.ndarray, w: int) -> np.ndarray:
    """Mean over every window of w samples along axis 1."""
    c = np.cumsum(np.pad(x, ((0, 0), (1, 0), (0, 0))), axis=1)
    return (c[:, w:] - c[:, :-w]) / w


def test_no_random_or_cocontracted_rollout_diverges(setup):
    assert not setup["traj"].diverged.any()


def test_the_spool_never_reels_in_faster_than_the_rate_limit(setup):
    """Over any 10 ms window the spool, and with it the cable it holds, moves in at most the 80 mm/s limit
    (5 % for the servo's compliance); a stalled servo holds, it stores no displacement to release later."""
    eng, states = setup["engine"], setup["states"]
    spool = states[:, :, 1 + eng._spool_qpos]
    w = int(round(WINDOW_S / eng.timestep))
    speed = (spool[:, w:] - spool[:, :-w]) / WINDOW_S * 1000.0  # mm/s, > 0 reels in
    limit = setup["motor"].rate_limit_mm_s
    assert speed.max() <= 1.05 * limit
    assert speed.max() > 0.9 * limit  # the bound is reached, not vacuous


def test_the_motor_force_stays_within_its_limit_and_the_tension_near_it(setup):
    """The servo's own force stays within the stall force at every step; the cable's tension, averaged over any
    10 ms, within 1.25x of it (what is left is the spool's inertia)."""
    traj, eng = setup["traj"], setup["engine"]
    fmax = eng.scene.design.tendon_max_force_n
    assert np.abs(traj.motor_force).max() <= fmax * (1 + 1e-9)
    w = int(round(WINDOW_S / eng.timestep))
    assert window_mean(traj.tendon_force, w).max() <= 1.25 * fmax
    assert traj.tendon_force.min() >= 0.0  # a cable pulls, it never pushes


def test_a_slack_cable_pulls_nothing(setup):
    """Where the cable's path in the robot is shorter than the cable paid out, its tension is zero."""
    traj, eng, states = setup["traj"], setup["engine"], setup["states"]
    spool = states[:, :, 1 + eng._spool_qpos]
    paid_out = eng.model.tendon_range[:, 1] - SPOOL_GAP_M - spool  # cable between the mount and the tip
    slack = traj.cable_length < paid_out - 1e-3
    assert slack.any()
    assert np.all(traj.tendon_force[slack] == 0.0)
