"""The MPC in the physics loop (:class:`PlanningLoop`): fed the LIPM's own states, it is
the closed loop of ``simulate`` and its references are those of ``control_trajectory``."""

import numpy as np
import pytest

from slipwalk import load, simulate
from slipwalk.physics.control import FEET, control_trajectory, weight_shares
from slipwalk.physics.loop import PlanningLoop


def _lipm_loop(scenario, rate=1000.0):
    """Drive a PlanningLoop with the exact LIPM state; the feet land where their
    references end."""
    loop = PlanningLoop(scenario, rate)
    com = np.zeros(6)
    com[0], com[3] = scenario.start.x, scenario.start.y
    while not loop.done:
        i = (loop.k + 1) * loop.r
        feet = {s: np.array([*loop.ref.feet[s][0][i, :2], loop.ref.yaw[s][i]]) for s in FEET}
        loop.sample(com[[0, 3]], com[[1, 4]], feet)
        com = loop.walker.predict(com)
    return loop, loop.finish()


@pytest.mark.parametrize("name", ["paper-s2", "talos-s2", "talos-turn", "slippery-patch"])
def test_fed_the_lipm_it_is_the_closed_loop(name):
    scenario = load(name)
    run = simulate(scenario)
    loop, walked = _lipm_loop(scenario)
    assert walked.n == run.n
    for c in ("com_x", "com_y", "com_vx", "com_vy", "zmp_x", "zmp_y", "target_x", "target_y"):
        np.testing.assert_allclose(walked[c], run[c], atol=1e-9, err_msg=c)
    for c in ("x", "y", "yaw", "t_land"):
        np.testing.assert_allclose(walked.footsteps[c], run.footsteps[c], atol=1e-9, err_msg=c)
    ref = control_trajectory(run, 1000.0)
    np.testing.assert_allclose(loop.ref.com, ref.com, atol=1e-9)
    np.testing.assert_allclose(loop.ref.ddcom, ref.ddcom, atol=1e-9)
    np.testing.assert_allclose(loop.ref.cop, ref.cop, atol=1e-9)
    for s in FEET:
        for q in range(3):
            np.testing.assert_allclose(loop.ref.feet[s][q], ref.feet[s][q], atol=1e-8)
        np.testing.assert_allclose(loop.ref.yaw[s], ref.yaw[s], atol=1e-9)
    assert list(loop.ref.phase) == list(ref.phase) and list(loop.ref.side) == list(ref.side)
    share, swing, since = weight_shares(ref, run)
    assert np.array_equal(loop.swing, swing)
    np.testing.assert_allclose(loop.since, since, atol=1e-12)
    np.testing.assert_allclose(loop.share, share, atol=1e-12)


def test_the_plan_starts_from_the_measured_state():
    """A measured state off the plan is what the next tick plans from, and a foot
    measured to land off its target is the stance foot the MPC then uses."""
    scenario = load("paper-s2")
    loop = PlanningLoop(scenario, 1000.0)
    feet = {s: np.array([0.0, 0.1 if s == "left" else -0.1, 0.0]) for s in FEET}
    loop.sample(np.zeros(2), np.zeros(2), feet)
    plan = loop.sample(np.array([0.01, 0.002]), np.array([0.3, -0.05]), feet)
    assert plan.com0[:, 0] == pytest.approx([0.01, 0.002])
    assert plan.com0[:, 1] == pytest.approx([0.3, -0.05])
    S = scenario.params.gait.step_samples
    while loop.walker.phase != S - 1:
        loop.sample(np.zeros(2), np.zeros(2), feet)
    off = {**feet, "left": np.array([0.123, 0.2, 0.0])}  # the left foot swung and landed here
    plan = loop.sample(np.zeros(2), np.zeros(2), off)
    assert plan.stance == pytest.approx([0.123, 0.2])
    assert loop.ref.feet["left"][0][loop.k * loop.r, :2] == pytest.approx([0.123, 0.2])
