"""Friction over the ground (patches), read under the planned footsteps."""

import numpy as np
import pytest

from slipwalk.errors import ParameterError, ScenarioError
from slipwalk.mpc.friction import Patch, Terrain, horizon_friction
from slipwalk.mpc.gait import layout
from slipwalk.params import GaitParams
from slipwalk.scenario import load, metrics, parse
from slipwalk.scenario.closed_loop import simulate

HALF = np.array([0.1, 0.05])
STRIP = Terrain((Patch((3.0, 6.0), (-1e6, 1e6), 0.23),))


def test_sole_friction_is_the_lowest_under_it():
    assert STRIP.foot(np.array([4.0, 0.0]), HALF, 0.56) == 0.23  # inside
    assert STRIP.foot(np.array([2.95, 0.0]), HALF, 0.56) == 0.23  # straddles the edge
    assert STRIP.foot(np.array([2.85, 0.0]), HALF, 0.56) == 0.56  # just outside
    # inside a high-friction patch on a slippery default: the patch holds
    grip = Terrain((Patch((0.0, 1.0), (-1.0, 1.0), 0.9),))
    assert grip.foot(np.array([0.5, 0.0]), HALF, 0.2) == 0.9
    assert grip.foot(np.array([0.95, 0.0]), HALF, 0.2) == 0.2


def test_double_support_samples_stand_on_both_feet():
    lay = layout(GaitParams(), 0)  # sample 0 DS (prev, stance), 1-5 SS stance, 6 DS, 7-11 SS F1
    feet = np.array([[2.0, 0.1], [4.0, -0.1], [5.0, 0.1], [6.5, -0.1]])  # prev, stance, F1, F2
    mu = horizon_friction(STRIP, lay, feet, HALF, np.full(12, 0.56))
    assert mu.tolist() == [0.23] * 12  # every sample has a foot on the strip
    feet[1] = [2.5, -0.1]  # stance off the strip too
    mu = horizon_friction(STRIP, lay, feet, HALF, np.full(12, 0.56))
    assert mu[:6].tolist() == [0.56] * 6 and mu[6:].tolist() == [0.23] * 6


def test_patches_are_validated():
    with pytest.raises(ParameterError, match=r"min < max \(did you mean \[2, 3\]\?\)"):
        Patch((3.0, 2.0), (0.0, 1.0), 0.3)
    with pytest.raises(ParameterError, match=r"min < max$"):  # no order makes it a box
        Patch((2.0, 2.0), (0.0, 1.0), 0.3)
    # a fresh user's x = 0.5 read only "expected an array"
    with pytest.raises(ScenarioError, match=r"x = 0.5 is invalid: expected an array \[min, max\]"):
        parse({"duration": 1.2, "friction": {"patch": [{"x": 0.5, "mu": 0.3}]}})
    with pytest.raises(ParameterError, match="does not overlap"):
        Terrain((Patch((0.0, 2.0), (-1, 1), 0.3), Patch((1.0, 3.0), (-1, 1), 0.5)))
    with pytest.raises(ScenarioError, match=r"friction.patch\[0\].mu"):
        parse({"duration": 1.2, "friction": {"patch": [{"x": [0.0, 1.0]}]}})
    with pytest.raises(ScenarioError, match="one of the keys"):
        parse({"duration": 1.2, "friction": {"patch": [{"x": [0.0, 1.0], "mu": 0.3, "z": 1}]}})


@pytest.fixture(scope="module")
def patch_run():
    return simulate(load("slippery-patch"))


def test_required_friction_never_exceeds_the_floor_under_the_feet(patch_run):
    r = patch_run
    ap = r["mu_ground"] * r.scenario.params.cone.inner_factor
    assert np.all(np.abs(r["rcof_x"]) <= ap + 1e-6) and np.all(np.abs(r["rcof_y"]) <= ap + 1e-6)
    assert np.array_equal(r["mu_av"], r["mu_ground"])  # the plan knew the floor it stood on
    assert set(r["qp_status"]) == {"optimal"}


def test_steps_shorten_on_the_strip_and_recover_after(patch_run):
    fs = patch_run.footsteps
    length = np.diff(fs["x"])
    land = fs["x"][1:]
    on = (land > 3.1) & (land < 5.9)
    before, after = (land > 1.0) & (land < 2.9), land > 6.3
    assert length[on].mean() < 0.8 * length[before].mean()
    assert length[after].mean() > 0.9 * length[before].mean()
    assert metrics.zmp_margins(patch_run).min() >= -1e-6
