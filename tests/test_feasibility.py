"""Recursive feasibility: start-up, the terminal DCM constraint, the softened re-solve.

Measured facts (formulation.md, "Traps"): from rest with the CoM between the feet the
first samples must move the ZMP onto a foot; that needs friction. The default start is
feasible in both double-support modes, with and without the terminal constraint, for
every command tried down to mu_av = 0.14; below about 0.13 (previous-foot) / 0.137
(midpoint) the start from rest is infeasible although stepping in place stays feasible
down to at least 0.10.
"""

import itertools

import numpy as np
import pytest

from slipwalk.mpc import WalkingMPC
from slipwalk.mpc.gait import initial_support
from slipwalk.params import GRAVITY, GaitParams, MPCParams, RobotParams, Weights
from slipwalk.scenario import Scenario
from slipwalk.scenario.closed_loop import simulate
from slipwalk.scenario.schedule import CommandSchedule, FrictionSchedule

MODES = ("previous-foot", "midpoint")


def _scenario(mode, terminal, vx, vy, mu, duration=1.2, friction=None):
    params = MPCParams(
        gait=GaitParams(double_support_zmp=mode),
        weights=Weights(beta=1, gamma=100, delta=1),
        terminal_constraint=terminal,
    )
    return Scenario(
        "start",
        duration,
        params,
        friction or FrictionSchedule.constant(mu),
        CommandSchedule((0.0,), (vx,), (vy,)),
    )


def test_the_start_is_double_support_with_the_com_between_the_feet():
    g = GaitParams()
    s = initial_support(g)
    assert s.phase == 0 and s.is_double_support(g)
    com = np.zeros(2)  # simulate's default CoM: at rest at the origin
    lo = np.minimum(s.stance, s.previous) - np.array([0.1, 0.05])
    hi = np.maximum(s.stance, s.previous) + np.array([0.1, 0.05])
    assert np.all(lo <= com) and np.all(com <= hi)
    assert s.stance[1] < com[1] < s.previous[1]


@pytest.mark.parametrize("mode,terminal", list(itertools.product(MODES, (False, True))))
def test_start_up_is_feasible_over_commands_and_frictions(mode, terminal):
    mpc = None
    for vx, vy, mu in itertools.product(
        (-0.5, 0.0, 0.5, 1.0, 1.5), (-0.3, 0.0, 0.3), (0.14, 0.3, 0.56, 0.9)
    ):
        sc = _scenario(mode, terminal, vx, vy, mu)
        mpc = mpc if mpc is not None and mpc.params == sc.params else WalkingMPC(sc.params)
        run = simulate(sc, mpc=mpc)
        assert set(run["qp_status"]) == {"optimal"}, (vx, vy, mu, list(run["qp_status"]))


def test_first_sample_makes_the_zmp_jump_onto_the_previous_foot():
    """previous-foot mode: sample 0 belongs to the left foot, whose inner edge is 5 cm
    from the CoM. In one sample z = c - (h/g) c'' reaches it only with
    |c''| >= 0.05 / (h/g - T^2/6), i.e. an RCoF of 0.064 (mu_av >= 0.090)."""
    r, g = RobotParams(), GaitParams()
    need = 0.05 / (r.com_height / GRAVITY - g.sample_time**2 / 6) / GRAVITY
    assert need == pytest.approx(0.0638, abs=1e-4)
    run = simulate(_scenario("previous-foot", False, 0.0, 0.0, 0.56), keep_plans=True)
    first = run.plans[0]
    assert first.zmp[0, 1] >= 0.05 - 1e-6
    assert abs(first.rcof[0, 1]) >= need - 1e-6
    low = simulate(_scenario("previous-foot", False, 0.0, 0.0, 0.8 * need / np.sqrt(0.5)))
    assert low["qp_status"][0] == "degraded"  # below the bound: infeasible, flagged


@pytest.mark.parametrize("mode", MODES)
def test_start_from_rest_needs_more_friction_than_stepping_in_place(mode):
    """A known limit, measured: at mu_av = 0.12 the first step from rest is infeasible,
    stepping in place once under way is not (the friction drop is known in advance)."""
    start = simulate(_scenario(mode, False, 0.0, 0.0, 0.12, duration=3.0))
    assert set(start["qp_status"][:6]) == {"degraded"}
    assert set(start["qp_status"][12:]) == {"optimal"}
    steady = simulate(
        _scenario(mode, False, 0.0, 0.0, None, 6.0, FrictionSchedule((0.0, 3.0), (0.6, 0.12)))
    )
    assert set(steady["qp_status"]) == {"optimal"}


def test_terminal_constraint_holds_on_every_executed_plan():
    sc = _scenario("previous-foot", True, 1.0, 0.1, 0.56, duration=3.0)
    run = simulate(sc, keep_plans=True)
    half = np.array([0.1, 0.05])
    omega = sc.params.robot.omega
    for p in run.plans:
        assert p.status == "optimal"
        dcm = p.com[-1] + p.com_velocity[-1] / omega
        foot = np.vstack([p.stance, p.footsteps])[int(p.ctx.layout.step[-1])]
        assert np.all(np.abs(dcm - foot) <= half + 1e-6)


@pytest.mark.parametrize(
    "mode,vx,vy,mu",
    [
        # SLACK_REGULARISER = 1e-8: DAQP exit code 4 on the softened QP at t = 0.2 s
        ("previous-foot", -0.5, -0.3, 0.1),
        # DAQP primal tolerance = verification tolerance: softened row off by 1.0004e-6
        ("midpoint", 0.0, 0.0, 0.13700412714947013),
    ],
)
def test_softened_qps_that_used_to_fail_now_give_flagged_plans(mode, vx, vy, mu):
    for terminal in (False, True):
        run = simulate(_scenario(mode, terminal, vx, vy, mu))  # no SolveError
        bad = run["degraded"].astype(bool)
        assert all(run["violation"][bad]) and not any(run["violation"][~bad])
        assert set(run["qp_status"]) <= {"optimal", "degraded", "recovered"}
        assert "optimal" not in set(run["qp_status"][:1]) or mu > 0.13
