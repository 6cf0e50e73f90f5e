"""Turning at control rate and in the MuJoCo replay: the soles' yaw references (issue 10)."""

from functools import cache

import numpy as np
import pytest

from slipwalk.physics.control import control_trajectory
from slipwalk.scenario import load, parse
from slipwalk.scenario.closed_loop import simulate

RATE = 1000.0


@cache
def circle():
    d = {
        "duration": 6.0,
        "start": {"x": 0.4, "y": -0.3, "yaw": 0.6},
        "weights": {"gamma": 10.0},
        "command": [{"t": 0.0, "vx": 0.5, "wz": 0.45}],
    }
    run = simulate(parse(d))
    return run, control_trajectory(run, RATE)


def test_sole_yaw_is_held_on_the_floor_and_lands_on_the_footstep():
    run, ref = circle()
    g = run.scenario.params.gait
    r = round(RATE * g.sample_time)
    fs = run.footsteps
    lands = np.round(fs["t_land"] / g.sample_time).astype(int) * r
    for j in range(1, len(fs["x"])):
        side = str(fs["side"][j])
        i = lands[j]
        assert ref.yaw[side][i] == pytest.approx(fs["yaw"][j], abs=1e-9)
        assert ref.yaw_rate[side][i] == pytest.approx(0.0, abs=1e-9)
        assert ref.yaw_acceleration[side][i] == pytest.approx(0.0, abs=1e-6)
        # then held until it lifts again, one step of double support after the next landing
        lift = (lands[j + 1] + g.ds_samples * r) if j + 1 < len(lands) else ref.n - 1
        held = ref.yaw[side][i : min(lift, ref.n - 1) + 1]
        assert np.all(held == held[0])
        assert np.all(ref.feet[side][0][i : min(lift, ref.n - 1) + 1, 2] == 0.0)


def test_swing_yaw_is_smooth():
    """The yaw's derivatives are those of its samples (continuous up to acceleration)."""
    _, ref = circle()
    dt = 1.0 / RATE
    for side in ("left", "right"):
        y, dy, ddy = ref.yaw[side], ref.yaw_rate[side], ref.yaw_acceleration[side]
        np.testing.assert_allclose(np.diff(y) / dt, (dy[1:] + dy[:-1]) / 2, atol=2e-4)
        np.testing.assert_allclose(np.diff(dy) / dt, (ddy[1:] + ddy[:-1]) / 2, atol=5e-2)
        assert np.abs(np.diff(ddy)).max() < 0.5  # [rad/s^2] per ms: no jump


def test_tsid_arrays_and_columns_carry_the_yaws():
    _, ref = circle()
    arrays = ref.tsid_arrays()
    cols = ref.columns()
    for f, side in (("RF", "right"), ("LF", "left")):
        np.testing.assert_array_equal(arrays[f"yaw_{f}"], ref.yaw[side])
        np.testing.assert_array_equal(cols[f"dyaw_{f}"], ref.yaw_rate[side])
        assert arrays[f"x_{f}"].shape == (3, ref.n)


def test_no_foot_lifts_once_a_plan_is_done():
    run = simulate(load("plan-turn-in-place"))
    ref = control_trajectory(run, RATE)
    rest = ref.t >= run.footsteps["t_land"][-1]
    for side in ("left", "right"):
        assert np.all(ref.feet[side][0][rest, 2] == 0.0)
        assert np.ptp(ref.yaw[side][rest]) == 0.0 and np.ptp(ref.feet[side][0][rest, 0]) == 0.0


def test_replay_turns_the_soles_and_does_not_slip():
    pytest.importorskip("mujoco")
    from slipwalk.physics.replay import replay

    run, ref = circle()
    rep = replay(run)
    s = rep.summary()
    assert not s["fell"]
    assert s["total_slip"] < 0.005  # [m] over the run, the floor's friction being ample
    assert s["min_cop_margin"] >= -1e-3  # CoP inside its sole, in the sole's frame
    for side in ("left", "right"):
        np.testing.assert_allclose(rep.yaw[side], ref.yaw[side][: len(rep.t)], atol=0.01)
