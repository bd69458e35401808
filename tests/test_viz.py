"""Figure library: what each figure draws (counts, colours, data), on tiny records and short real rollouts."""

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from matplotlib.colors import to_rgba  # noqa: E402

from spirob_olr.actuation import DEFAULT_BOUNDS, PARAM_LAYOUT, mirror_params, neutral_p  # noqa: E402
from spirob_olr.conditions import ReachMap, TaskCondition  # noqa: E402
from spirob_olr.learn.config import WarmStartConfig
from spirob_olr.learn.train import train_warmstart  # noqa: E402
from spirob_olr.problem import Problem  # noqa: E402
from spirob_olr.robot import SceneSpec  # noqa: E402
from spirob_olr.sim import RolloutEngine  # noqa: E402
from spirob_olr.viz import (  # noqa: E402
    anytime_curve,
    anytime_table,
    pick_record,
    plot_anytime,
    plot_command_profiles,
    plot_execution_sequences,
    plot_training_curves,
    plot_workspace_map,
    plot_workspace_maps,
    release_velocities,
    replay_records,
    save_figure,
)
from spirob_olr.viz.common import FAILURE_COLOR, SUCCESS_COLOR  # noqa: E402
from spirob_olr.viz.snapshots import snapshot_indices  # noqa: E402

HORIZON_S = 0.4  # long enough for the curl below to hit the object and release it (~0.2 s on the spool servos)


@pytest.fixture(autouse=True)
def close_figures():
    yield
    plt.close("all")


@pytest.fixture(scope="module")
def engine():
    return RolloutEngine(SceneSpec(), nthread=1)


@pytest.fixture(scope="module")
def factory(engine):
    return lambda c: Problem(engine, c, DEFAULT_BOUNDS, horizon_s=HORIZON_S, motor=None, verify_timestep_divisor=1)


@pytest.fixture(scope="module")
def units():
    return SceneSpec().design.units()


@pytest.fixture(scope="module")
def reach():
    """A disc of radius 0.3 m around (0, 0.15) m on a 1 cm raster."""
    origin = np.array([-0.3, -0.15])
    i, j = np.indices((61, 61))
    x, z = origin[0] + 0.01 * i, origin[1] + 0.01 * j
    return ReachMap(grid=np.hypot(x, z - 0.15) <= 0.3, origin_m=origin, cell_m=0.01, tolerance_m=0.02)


def right_curl_p():
    """Constant (u_L, u_R) = (0, 1) from t = 0: the body whips right and knocks an object at x > 0 away.

    On the spool servos (issue 35) the right spool starts at the slack point (the start is capped there), so
    the cable is taut at once but reels in at most 80 mm/s: the tip sweeps right at about 0.6 m/s and flicks
    away an object beside the distal end (z 0.34-0.37 m) at about 0.2 s. An object lower down is pushed along
    and kept (no release within 1 s, measured for x 0.06-0.18, z 0.10-0.31), so the throws sit by the tip."""
    p = neutral_p()
    p[PARAM_LAYOUT["s0"]] = 0.5
    p[PARAM_LAYOUT["a"]] = 1.0
    return mirror_params(p)


def grasp_records(success):
    xs = np.linspace(-0.2, 0.2, len(success))
    return [{"condition": TaskCondition.grasp(x, 0.1 + 0.02 * i).to_dict(), "p": neutral_p().tolist(),
             "success": ok, "evals_to_success": 3 * i + 1 if ok else None, "budget": 40}
            for i, (x, ok) in enumerate(zip(xs, success))]


def throw_records(direction_deg=135.0):
    """Two releasing throws (right curl, object right of the distal end) and one that never touches (neutral p).

    Measured (horizon 0.3-0.6 s alike): (0.08, 0.37) is released at 0.198 s at 0.43 m/s, (0.12, 0.34) at
    0.196 s at 0.62 m/s; neutral p never touches (0.10, 0.20)."""
    spec = [((0.08, 0.37), right_curl_p(), True), ((0.12, 0.34), right_curl_p(), False),
            ((0.10, 0.20), neutral_p(), False)]
    return [{"condition": TaskCondition.throw(x, z, direction_deg, 0.2).to_dict(), "p": p.tolist(),
             "success": ok, "evals_to_success": 2 if ok else None, "budget": 10}
            for (x, z), p, ok in spec]


def by_gid(artists, gid):
    return [a for a in artists if a.get_gid() == gid]


def scatter(ax, gid):
    (coll,) = by_gid(ax.collections, gid)
    return coll.get_offsets()


# ---------------------------------------------------------------- workspace maps

def test_grasp_map_draws_every_condition_coloured_by_outcome(reach, units):
    success = [True, False, True, True, False, True, True]
    records = grasp_records(success)
    fig = plot_workspace_map(records, reach, units)
    ax = fig.axes[0]
    ok, bad = scatter(ax, "success"), scatter(ax, "failure")
    assert len(ok) + len(bad) == len(records)
    assert len(ok) == sum(success) and len(bad) == len(success) - sum(success)
    xy = np.array([[r["condition"]["object_x_m"], r["condition"]["object_z_m"]] for r in records])
    np.testing.assert_allclose(ok, xy[np.array(success)])
    np.testing.assert_allclose(by_gid(ax.collections, "success")[0].get_facecolor()[0], to_rgba(SUCCESS_COLOR))
    np.testing.assert_allclose(by_gid(ax.collections, "failure")[0].get_facecolor()[0], to_rgba(FAILURE_COLOR))
    assert not by_gid(ax.collections, "release_velocity") and not by_gid(ax.texts, "desired_direction")
    (rest,) = by_gid(ax.patches, "rest_pose")
    outline = rest.get_xy()
    assert outline[:, 1].max() == pytest.approx(units.total_length)  # the tip of the straight robot
    assert outline[:, 0].max() == pytest.approx(0.5 * units.width_proximal[0])  # base width
    assert len(by_gid(ax.collections, "reach")) == 1
    assert "5/7 verified success" in ax.get_title()


def test_throw_map_draws_one_arrow_per_release_along_its_velocity(reach, units):
    records = throw_records(45.0) + throw_records(45.0)[:2]
    v = np.array([[1.0, 0.5], [np.nan, np.nan], [0.0, -2.0], [-0.3, 0.3], [0.7, np.nan]])
    fig = plot_workspace_map(records, reach, units, release_velocity=v)
    ax = fig.axes[0]
    (q,) = by_gid(ax.collections, "release_velocity")
    finite = np.all(np.isfinite(v), axis=1)
    assert q.N == finite.sum() == 3
    np.testing.assert_allclose(np.column_stack([q.U, q.V]), v[finite])
    xy = np.array([[r["condition"]["object_x_m"], r["condition"]["object_z_m"]] for r in records])
    np.testing.assert_allclose(q.get_offsets(), xy[finite])  # arrows start at the object starts
    ok = np.array([r["success"] for r in records])
    want = [to_rgba(SUCCESS_COLOR if s else FAILURE_COLOR) for s in ok[finite]]
    np.testing.assert_allclose(q.get_facecolor(), want)
    (desired,) = by_gid(ax.texts, "desired_direction")  # one direction in this setting
    d = np.subtract(desired.xy, desired.xyann)
    assert np.degrees(np.arctan2(d[1], d[0])) == pytest.approx(45.0)
    assert len(scatter(ax, "success")) + len(scatter(ax, "failure")) == len(records)


def test_workspace_maps_one_panel_per_setting(reach, units):
    settings = {"grasp": grasp_records([True, False, True]), "throw135": throw_records(135.0),
                "throw90": throw_records(90.0)}
    v = {"throw135": np.array([[-1.0, 1.0], [0.5, 0.5], [np.nan, np.nan]])}
    fig = plot_workspace_maps(settings, reach, units, release_velocity=v,
                              train={"grasp": [TaskCondition.grasp(0.1, 0.1)]})
    axes = [ax for ax in fig.axes if ax.get_visible()]
    assert [ax.get_title().split(":")[0] for ax in axes] == list(settings)
    for ax, recs in zip(axes, settings.values()):
        assert len(scatter(ax, "success")) + len(scatter(ax, "failure")) == len(recs)
    assert [len(by_gid(ax.collections, "release_velocity")) for ax in axes] == [0, 1, 0]  # throw90: no velocities
    assert by_gid(axes[1].collections, "release_velocity")[0].N == 2
    assert len(scatter(axes[0], "train")) == 1


def test_workspace_map_rejects_bad_input(reach, units):
    with pytest.raises(ValueError, match="empty"):
        plot_workspace_map([], reach, units)
    with pytest.raises(ValueError, match=r"shape \(3, 2\)"):
        plot_workspace_map(throw_records(), reach, units, release_velocity=np.zeros((2, 2)))
    with pytest.raises(ValueError, match="mix grasps and throws"):
        plot_workspace_map(grasp_records([True]) + throw_records(), reach, units)
    with pytest.raises(ValueError, match="only for throw"):
        plot_workspace_map(grasp_records([True]), reach, units, release_velocity=np.zeros((1, 2)))
    with pytest.raises(ValueError, match=r"lacks key\(s\) \['success'\]"):
        plot_workspace_map([{"condition": TaskCondition.grasp(0.1, 0.1).to_dict()}], reach, units)
    with pytest.raises(ValueError, match="no settings"):
        plot_workspace_maps({}, reach, units)


# ---------------------------------------------------------------- re-simulation

def test_release_velocities_agree_with_the_problem_score(factory):
    records = throw_records() + grasp_records([True])
    v = release_velocities(factory, records)
    assert v.shape == (4, 2)
    for record, row in zip(records[:3], v):
        cond = TaskCondition.from_dict(record["condition"])
        ev = factory(cond).evaluate(np.asarray(record["p"])[None])
        if ev.release_index[0] >= 0:
            assert np.linalg.norm(row) == pytest.approx(ev.release_speed_mps[0], rel=1e-12)
        else:
            assert np.isnan(row).all()
    assert np.isfinite(v[:2]).all() and np.linalg.norm(v[:2], axis=1).min() > 0.1  # the curl throws
    assert np.isnan(v[2:]).all()  # never touched; a grasp has no release
    with pytest.raises(ValueError, match="empty"):
        release_velocities(factory, [])


def test_release_velocities_refuse_a_factory_that_does_not_reproduce_the_run(factory):
    record = throw_records()[0]
    speed = float(np.linalg.norm(release_velocities(factory, [record])[0]))
    same = dict(record, outcome={"success": True, "release_speed_mps": speed, "direction_error_deg": 1.0})
    assert np.isfinite(release_velocities(factory, [same])).all()
    other = dict(record, outcome={**same["outcome"], "release_speed_mps": 1.01 * speed})
    with pytest.raises(ValueError, match="same config"):
        release_velocities(factory, [other])
    # another CPU's round-off is not another config: a committed throw replayed 5e-7 (relative) off
    cpu = dict(record, outcome={**same["outcome"], "release_speed_mps": (1 + 5e-7) * speed})
    assert np.isfinite(release_velocities(factory, [cpu])).all()


def test_a_map_is_byte_identical_when_a_replay_differs_by_round_off(reach, units, tmp_path):
    # arrows are drawn at 1 mm/s, so a replay's round-off on another CPU (5e-7 relative measured,
    # docs/decisions.md), here exaggerated to 0.3 mm/s, leaves the figure file as it was
    records = throw_records(45.0)[:2]
    files = []
    for k, dv in enumerate((0.0, 3e-4)):
        v = np.array([[0.2001, 0.3002], [-0.4001 + dv, 0.6002 + dv]])
        fig = plot_workspace_map(records, reach, units, release_velocity=v)
        (q,) = by_gid(fig.axes[0].collections, "release_velocity")
        np.testing.assert_array_equal(np.column_stack([q.U, q.V]), [[0.2, 0.3], [-0.4, 0.6]])
        files.append(tmp_path / f"map{k}.png")
        fig.savefig(files[-1])
    assert files[0].read_bytes() == files[1].read_bytes()


# ---------------------------------------------------------------- sequences and command profiles

@pytest.fixture(scope="module")
def replays(factory):
    chosen = [grasp_records([True])[0], throw_records()[0]]
    return replay_records(factory, chosen, ["grasp", "throw 135"])


def test_replay_keeps_the_record_and_finds_the_release(replays, factory):
    grasp, throw = replays
    assert grasp.release_index == -1 and np.isnan(grasp.release_velocity).all()
    assert throw.release_index > 0 and throw.success
    np.testing.assert_allclose(throw.release_velocity, release_velocities(factory, throw_records()[:1])[0])
    assert throw.traj.times[-1] == pytest.approx(HORIZON_S - throw.traj.times[1])
    assert throw.object_radius_m == SceneSpec().object.radius_m


@pytest.mark.parametrize("fractions", [(0.0, 0.25, 0.5, 0.75, 1.0), (0.0, 0.5, 1.0)])
def test_sequences_draw_one_body_per_normalized_time_per_row(replays, fractions):
    fig = plot_execution_sequences(replays, fractions)
    axes = np.array(fig.axes).reshape(len(replays), len(fractions))
    assert [ax.get_title() for ax in axes[0]] == [f"t = {f:.2f}" for f in fractions]
    for row, r in zip(axes, replays):
        bodies = [line for ax in row for line in by_gid(ax.lines, "body")]
        assert len(bodies) == len(fractions)
        steps = snapshot_indices(len(r.traj.times), fractions)
        for line, k in zip(bodies, steps):
            np.testing.assert_allclose(line.get_xydata()[1:], r.traj.body[0, k])  # after the base point
        objects = [p for ax in row for p in by_gid(ax.patches, "object")]
        np.testing.assert_allclose([p.center for p in objects], r.traj.object_pos[0, steps])
        marked = [bool(by_gid(ax.lines, "release")) for ax in row]
        assert marked == [0 <= r.release_index <= k for k in steps]
    assert sum(bool(by_gid(ax.lines, "release")) for ax in axes[1]) >= 1  # the throw releases within the horizon
    xlims = {ax.get_xlim() for ax in fig.axes}
    assert len(xlims) == 1  # one scale for every frame


def test_sequences_reject_bad_fractions_and_no_replays(replays):
    with pytest.raises(ValueError, match=r"\[0, 1\]"):
        plot_execution_sequences(replays, (0.0, 1.5))
    with pytest.raises(ValueError, match="no replays"):
        plot_execution_sequences([])


def test_command_profiles_plot_both_tendons_and_the_release(replays):
    fig = plot_command_profiles(replays)
    assert len(fig.axes) == len(replays)
    for ax, r in zip(fig.axes, replays):
        (u_l,), (u_r,) = by_gid(ax.lines, "u_L"), by_gid(ax.lines, "u_R")
        assert len(u_l.get_xdata()) == len(r.traj.times)
        np.testing.assert_allclose(u_l.get_ydata(), r.traj.commands[0, :, 0])
        np.testing.assert_allclose(u_r.get_ydata(), r.traj.commands[0, :, 1])
        assert u_l.get_xdata()[0] == 0 and u_l.get_xdata()[-1] == pytest.approx(1.0)  # normalized time
        release = by_gid(ax.lines, "release")
        if r.release_index >= 0:
            assert release[0].get_xdata()[0] == pytest.approx(r.traj.times[r.release_index] / r.traj.times[-1])
        else:
            assert not release


# ---------------------------------------------------------------- anytime curves

def anytime_records(evals):
    return [{"condition_id": f"c{i}", "evals_to_success": e, "success": e is not None, "budget": 10}
            for i, e in enumerate(evals)]


def test_anytime_curve_counts_first_successes_within_n():
    records = anytime_records([1, 5, None, 3, 10])
    n, rate = anytime_curve(records)
    np.testing.assert_array_equal(n, np.arange(1, 11))
    np.testing.assert_allclose(rate, [0.2, 0.2, 0.4, 0.4, 0.6, 0.6, 0.6, 0.6, 0.6, 0.8])
    assert np.all(np.diff(rate) >= 0)
    assert rate[-1] == pytest.approx(np.mean([r["success"] for r in records]))
    table = anytime_table(records, budget=4)
    assert table == [{"evaluations": 1, "success_rate": 0.2}, {"evaluations": 2, "success_rate": 0.2},
                     {"evaluations": 3, "success_rate": 0.4}, {"evaluations": 4, "success_rate": 0.4}]


@pytest.mark.parametrize("evals, budget, match", [
    ([], None, "empty"), ([0], None, r"evals_to_success=0"), ([-2], None, "integer >= 1"),
    ([True], None, "evals_to_success=True"), ([2.5], None, "2.5"), ([3], 0, "budget must be"),
])
def test_anytime_curve_rejects_bad_values(evals, budget, match):
    with pytest.raises(ValueError, match=match):
        anytime_curve(anytime_records(evals), budget)


def test_anytime_curve_rejects_a_success_without_its_evaluation_count():
    with pytest.raises(ValueError, match="success=True but evals_to_success=None"):
        anytime_curve([{"evals_to_success": None, "success": True, "budget": 5}])


def test_plot_anytime_one_panel_per_setting_one_line_per_method():
    settings = {"grasp": {"cmaes": anytime_records([1, 2, None, 4]), "de": anytime_records([8, None, None, 9])},
                "throw45": {"cmaes": anytime_records([3, None]), "spsa": anytime_records([None, None]),
                            "turbo": anytime_records([2, 2])}}
    fig = plot_anytime(settings)
    axes = [ax for ax in fig.axes if ax.get_visible()]
    assert [ax.get_title() for ax in axes] == list(settings)
    for ax, methods in zip(axes, settings.values()):
        lines = [line for line in ax.lines if (line.get_gid() or "").startswith("anytime:")]
        assert [line.get_gid() for line in lines] == [f"anytime:{m}" for m in methods]
        for line, recs in zip(lines, methods.values()):
            y = np.asarray(line.get_ydata())
            assert len(y) == 10 and np.all(np.diff(y) >= 0)
            assert y[-1] == pytest.approx(np.mean([r["success"] for r in recs]))
    with pytest.raises(ValueError, match="no settings"):
        plot_anytime({})


# ---------------------------------------------------------------- training curves and history

def test_training_curves_plot_a_line_per_loss_with_the_epoch_count():
    history = {"epoch": [1, 2, 3, 4], "train_loss": [0.4, 0.2, 0.1, 0.05], "val_loss": [0.5, 0.3, 0.25, 0.24]}
    ax = plot_training_curves(history).axes[0]
    (train,), (val,) = by_gid(ax.lines, "train_loss"), by_gid(ax.lines, "val_loss")
    np.testing.assert_array_equal(train.get_xdata(), [1, 2, 3, 4])
    np.testing.assert_array_equal(val.get_ydata(), history["val_loss"])
    assert ax.get_yscale() == "log"
    only_train = plot_training_curves({"train_loss": [0.3, 0.2, 0.1]}).axes[0]
    assert len(only_train.lines) == 1 and list(only_train.lines[0].get_xdata()) == [1, 2, 3]
    with pytest.raises(ValueError, match=r"history\['val_loss'\] has 2 values, train_loss has 4"):
        plot_training_curves({**history, "val_loss": [0.5, 0.3]})
    with pytest.raises(ValueError, match="non-empty 'train_loss'"):
        plot_training_curves({"val_loss": [0.1]})


def _pairs(m):
    rng = np.random.default_rng(m)
    xi = np.zeros((m, 6))
    xi[:, 0], xi[:, 1] = rng.uniform(-0.2, 0.2, m), rng.uniform(0.0, 0.4, m)
    p = np.tile(neutral_p(), (m, 1))
    p[:, PARAM_LAYOUT["b0"].start] = 0.5 + 0.4 * xi[:, 0]
    return xi, p


def test_train_warmstart_returns_a_per_epoch_history(tmp_path):
    xi, p = _pairs(20)
    res = train_warmstart(xi, p, DEFAULT_BOUNDS, WarmStartConfig(max_epochs=4, mirror_augment=False,
                                                                 early_stopping_patience=0), tmp_path)
    h = res.history
    assert h["epoch"] == [1, 2, 3, 4]
    assert len(h["train_loss"]) == len(h["val_loss"]) == 4
    assert np.all(np.isfinite(h["train_loss"])) and np.all(np.isfinite(h["val_loss"]))
    assert all(type(v) is float for v in h["train_loss"] + h["val_loss"])  # JSON-ready plain floats
    # the last epoch's validation loss is the final-weights validation metric (float32 vs float64 sums)
    assert h["val_loss"][-1] == pytest.approx(res.metrics["val_loss"], rel=1e-5)
    assert len(by_gid(plot_training_curves(h).axes[0].lines, "train_loss")[0].get_xdata()) == 4
    assert by_gid(plot_training_curves(h, best_epoch=2).axes[0].lines, "best_epoch")[0].get_xdata()[0] == 2
    single = train_warmstart(xi[:1], p[:1], DEFAULT_BOUNDS, WarmStartConfig(max_epochs=2, mirror_augment=False),
                             tmp_path / "one")
    assert single.history["epoch"] == [1, 2] and len(single.history["train_loss"]) == 2
    assert "val_loss" not in single.history  # no validation pair: no NaN list


# ---------------------------------------------------------------- helpers

def test_save_figure_writes_the_file_and_closes_the_figure(tmp_path):
    fig = plot_training_curves({"train_loss": [0.3, 0.2]})
    path = save_figure(fig, tmp_path / "deep" / "curve.png")
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert not plt.fignum_exists(fig.number)


def test_pick_record_takes_the_median_success():
    records = grasp_records([True, True, False, True, True, True])  # evals_to_success 1, 4, -, 10, 13, 16
    assert pick_record(records)["evals_to_success"] == 10
    assert pick_record(records, success=False)["success"] is False
    with pytest.raises(ValueError, match="success=False"):
        pick_record(grasp_records([True]), success=False)
