"""Every constraint holds at every sample of closed-loop runs (issue 2)."""

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from slipwalk.mpc.gait import Side, SupportState
from slipwalk.params import MPCParams, Weights
from slipwalk.scenario import Scenario, load, metrics
from slipwalk.scenario.closed_loop import simulate
from slipwalk.scenario.schedule import CommandSchedule, FrictionSchedule

TOL = 1e-6


def support_from_footsteps(run):
    """(K, 2) centre of each executed sample's ZMP box, rebuilt from footsteps.csv and the
    timing alone (not from slipwalk's layout): sample k is in step k // S, phase k % S.

    With adaptive step timing the step of sample k is the last footstep landed by its
    start (``t_land``), and whether it is double support is the run's ``phase`` column,
    which must lie within the gait's double support of that step."""
    g = run.scenario.params.gait
    S, ds, T = g.step_samples, g.ds_samples, g.sample_time
    feet = np.column_stack([run.footsteps["x"], run.footsteps["y"]])
    k = np.round(run["t"] / T).astype(int) - 1
    if run.scenario.params.step_timing == "fixed":
        step, phase = k // S, k % S
        is_ds = phase < ds
    else:
        landed = np.round(run.footsteps["t_land"] / T).astype(int)
        step = np.searchsorted(landed, k, side="right") - 1
        phase = k - landed[step]
        is_ds = run["phase"] == "DS"
        assert np.all(phase[is_ds] < ds), "a double support longer than the gait's"
    stance = feet[step]
    previous = np.where((step > 0)[:, None], feet[np.maximum(step - 1, 0)], run.initial_previous)
    if g.double_support_zmp == "previous-foot":
        ds_centre = previous
    elif g.double_support_zmp == "transfer":  # the last, ending at the lift-off: the stance
        ds_centre = np.where((phase == ds - 1)[:, None], stance, previous)
    else:
        ds_centre = (previous + stance) / 2
    return np.where(is_ds[:, None], ds_centre, stance)


def assert_constraints_hold(run):
    g = run.scenario.params.gait
    centre = support_from_footsteps(run)
    np.testing.assert_allclose(
        centre, np.column_stack([run["support_x"], run["support_y"]]), atol=1e-12
    )
    zmp = np.column_stack([run["zmp_x"], run["zmp_y"]])
    margins = run.scenario.params.robot.half_foot - np.abs(zmp - centre)
    assert margins.min() >= -TOL, "ZMP left its box"
    limit = metrics.mu_ap(run)
    assert np.all(np.abs(run["rcof_x"]) <= limit + TOL)
    assert np.all(np.abs(run["rcof_y"]) <= limit + TOL)
    fs = run.footsteps
    assert np.all(np.abs(np.diff(fs["x"])) <= g.max_step_length + TOL)
    sides = np.where(fs["side"] == "left", 1.0, -1.0)
    assert np.all(sides[1:] == -sides[:-1]), "sides must alternate"
    width = sides[1:] * np.diff(fs["y"])
    assert np.all(width >= g.min_step_width - TOL) and np.all(width <= g.max_step_width + TOL)


def test_paper_scenarios_satisfy_every_constraint(paper_runs):
    for name, run in paper_runs.items():
        if run.scenario.turning:  # checked in the feet's frames in test_turning.py
            continue
        s = run.scenario
        if s.ground is not None or s.ground_patches:  # a floor the MPC is not told about:
            continue  # a test of robustness, not of planning (test_estimation_loop.py)
        if name == "push-timing-ice":  # a push it loses on purpose: test_step_timing.py
            continue  # asserts its degraded samples and its friction rows at every sample
        assert set(run["qp_status"]) == {"optimal"}, name
        assert_constraints_hold(run)


@pytest.mark.parametrize("mode", ["midpoint", "transfer"])
@pytest.mark.parametrize("name", ["paper-s1-gamma", "paper-s2"])
def test_midpoint_mode_satisfies_every_constraint(name, mode):
    sc = load(name)
    ds = {"double_support": 0.2} if mode == "transfer" else {}  # it needs two samples
    gait = dataclasses.replace(sc.params.gait, double_support_zmp=mode, **ds)
    run = simulate(dataclasses.replace(sc, params=dataclasses.replace(sc.params, gait=gait)))
    assert_constraints_hold(run)


def test_start_and_timeline_convention(paper_runs):
    run = paper_runs["paper-s1-gamma"]
    # t = 0: right foot just became stance, sample 0 is its DS sample with the left foot
    # as previous foot; rows hold the state at the END of each sample.
    assert run["t"][0] == pytest.approx(0.1)
    assert run["phase"][:7].tolist() == ["DS"] + ["SS"] * 5 + ["DS"]
    assert run["side"][0] == "right" and run["side"][6] == "left"
    assert run.footsteps["index"][0] == 0 and run.footsteps["side"][0] == "right"
    assert (run.footsteps["x"][0], run.footsteps["y"][0]) == (0.0, -0.1)
    assert run["support_y"][0] == pytest.approx(0.1)  # previous-foot mode: DS on the left foot
    np.testing.assert_allclose(
        run.footsteps["t_land"][1:], 0.6 * np.arange(1, len(run.footsteps["x"]))
    )


def _lateral(vy):
    return Scenario(
        "lateral",
        6.0,
        MPCParams(weights=Weights(gamma=100, delta=1)),
        FrictionSchedule.constant(0.7),
        CommandSchedule((0.0, 1.2), (0.0, 0.3), (0.0, vy)),
    )


def test_mirror_symmetry_of_lateral_commands():
    right = SupportState((0.0, -0.1), (0.0, 0.1), Side.RIGHT)
    left = SupportState((0.0, 0.1), (0.0, -0.1), Side.LEFT)
    a = simulate(_lateral(0.2), initial=right)
    b = simulate(_lateral(-0.2), initial=left)
    np.testing.assert_allclose(a.footsteps["x"], b.footsteps["x"], atol=1e-7)
    np.testing.assert_allclose(a.footsteps["y"], -b.footsteps["y"], atol=1e-7)
    np.testing.assert_allclose(a["com_y"], -b["com_y"], atol=1e-7)
    assert a["com_y"][-1] > 0.2  # it did walk sideways


@pytest.mark.filterwarnings(
    "ignore:friction.schedule:slipwalk.errors.SlipwalkWarning"
)  # cut short on purpose
def test_push_degrades_gracefully_and_is_recorded():
    """A lateral push too big for the ZMP box gives flagged degraded samples, not a crash."""
    from slipwalk.scenario import Push
    from slipwalk.scenario.export import summary

    sc = dataclasses.replace(load("paper-s2"), duration=3.0, pushes=(Push(1.5, (0.0, 1.2)),))
    run = simulate(sc)
    bad = run["degraded"].astype(bool)
    assert bad.any()
    assert all(run["violation"][bad]) and not any(run["violation"][~bad])
    assert {s for s in run["qp_status"][bad]} == {"degraded"}
    assert run["t"][bad].min() > 1.5  # nothing degraded before the push
    s = summary(run)
    assert s["metrics"]["degraded_samples"] == bad.sum() == len(s["degraded"])
    assert s["degraded"][0]["violations"][0]["amount"] > 0


def test_unknown_friction_drop_is_logged():
    """The plan sees 0.56, the ground has 0.23 from 2 s: the log shows where it was exceeded."""
    sc = dataclasses.replace(
        load("paper-s2"), duration=4.2, friction=FrictionSchedule.constant(0.56),
        ground=FrictionSchedule((0.0, 2.0), (0.56, 0.23)),
    )  # fmt: skip
    run = simulate(sc)
    need = np.hypot(run["rcof_x"], run["rcof_y"])
    ground = np.where(run["t"] < 2.0 - 1e-9, 0.56, 0.23)  # at the change the lower holds
    assert np.array_equal(run["mu_ground"], ground)
    assert np.array_equal(run["ground_exceeded"].astype(bool), need > ground + 1e-9)
    assert run["ground_exceeded"][run["t"] > 2.0].any()
    assert not run["ground_exceeded"][run["t"] < 2.0].any()
    assert np.all(run["mu_av"] == 0.56)


def test_every_controller_of_a_walker_raises_as_the_one_it_was_given(tmp_path):
    """A weight table's bin controllers and ``adapt_delta``'s cautious one are built by the
    Walker: they take the given controller's ``on_infeasible`` (and backend), so a walk with
    ``on_infeasible="raise"`` does not soften on the samples of another bin."""
    from slipwalk.mpc.controller import WalkingMPC
    from slipwalk.scenario.closed_loop import Walker
    from slipwalk.scenario.estimated import estimator_of

    (tmp_path / "tab.toml").write_text(
        '[provenance]\nrobot = "biped"\n'
        "[[bin]]\nmu = [0.1, 0.3]\nbeta = 1.0\ngamma = 100.0\ndelta = 50.0\n"
        "[[bin]]\nmu = [0.3, 0.7]\nbeta = 1.0\ngamma = 10.0\ndelta = 0.5\n"
    )
    text = (Path(__file__).parents[1] / "src/slipwalk/data/scenarios/paper-s2.toml").read_text()
    path = tmp_path / "s.toml"
    path.write_text(text.replace("beta = 1.0\ngamma = 100.0\ndelta = 1.0", 'table = "tab.toml"'))
    sc = load(str(path))
    w = Walker(sc, WalkingMPC(sc.params, on_infeasible="raise"))
    low = w._weighted(w.K - 1)  # paper-s2's 0.23 at the end: the first bin's weights
    assert low is not w.mpc and low.params.weights.delta == 50.0
    assert low.on_infeasible == "raise"

    ice = load("unknown-ice")
    ice = dataclasses.replace(ice, estimation=dataclasses.replace(ice.estimation, adapt_delta=50.0))
    w = Walker(ice, WalkingMPC(ice.params, on_infeasible="raise"), friction=estimator_of(ice))
    assert w.cautious is not None and w.cautious.on_infeasible == "raise"
