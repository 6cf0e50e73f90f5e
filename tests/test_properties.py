"""Property tests (hypothesis, derandomised, bounded) over states, commands, frictions, weights.

States are those of short closed-loop runs (every phase and side, both double-support
modes) with a random perturbation of the CoM; the properties are those of issue 5:
plans satisfy their constraints, mirrored inputs give mirrored plans, translating the
world shifts the plan and changes nothing else, the required friction of a plan never
exceeds the friction it was planned for, runs are deterministic to the bit.
"""

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from slipwalk.mpc import WalkingMPC
from slipwalk.mpc.controller import VERIFY_TOL
from slipwalk.mpc.gait import Side, SupportState
from slipwalk.params import GaitParams, MPCParams, Weights
from slipwalk.scenario import Push, Scenario, load
from slipwalk.scenario.closed_loop import simulate
from slipwalk.scenario.schedule import CommandSchedule, FrictionSchedule

TOL = 1e-6
SYM = 1e-7  # [m], [m/s^3]: mirrored and translated plans agree to this
PROPERTY = settings(
    derandomize=True,
    max_examples=150,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)


def _pool():
    """(com (2, 3), SupportState) of every tick of a few short runs."""
    out = []
    for mode in ("previous-foot", "midpoint"):
        params = MPCParams(
            gait=GaitParams(double_support_zmp=mode), weights=Weights(gamma=100, delta=1)
        )
        for vx, vy in ((0.0, 0.0), (0.6, 0.1), (1.0, -0.1)):
            sc = Scenario(
                "pool",
                2.4,
                params,
                FrictionSchedule.constant(0.6),
                CommandSchedule((0.0,), (vx,), (vy,)),
            )
            run = simulate(sc, keep_plans=True)
            for p in run.plans:
                support = SupportState(tuple(p.stance), tuple(p.previous), p.ctx.side, p.ctx.phase)
                out.append((p.com0.copy(), support))
    return out


POOL = _pool()
_MPCS: dict = {}


def mpc_for(params: MPCParams) -> WalkingMPC:
    if params not in _MPCS:
        _MPCS[params] = WalkingMPC(params)
    return _MPCS[params]


@st.composite
def ticks(draw, min_gamma=0.0):
    """(mpc, com, support, command, mu) of a random valid tick."""
    com, support = POOL[draw(st.integers(0, len(POOL) - 1))]
    scale = np.array([0.02, 0.2, 0.5])  # [m], [m/s], [m/s^2]
    noise = draw(
        st.lists(st.floats(-1.0, 1.0, allow_nan=False), min_size=6, max_size=6).map(np.array)
    )
    com = com + noise.reshape(2, 3) * scale
    weights = Weights(
        beta=draw(st.floats(0.1, 10.0)),
        gamma=draw(st.floats(min_gamma, 200.0)),
        delta=draw(st.floats(0.0, 200.0)),
    )
    params = MPCParams(
        gait=GaitParams(double_support_zmp=draw(st.sampled_from(["previous-foot", "midpoint"]))),
        weights=weights,
        terminal_constraint=draw(st.booleans()),
    )
    command = (draw(st.floats(-0.5, 1.2)), draw(st.floats(-0.3, 0.3)))
    mu_hi = draw(st.floats(0.2, 1.0))
    drop_at = draw(st.integers(0, params.gait.horizon))  # a drop known in advance
    mu = np.full(params.gait.horizon, mu_hi)
    mu[drop_at:] = draw(st.floats(0.1, mu_hi))
    return mpc_for(params), com, support, command, mu


def check_plan(plan, mpc):
    """Independent check of a non-degraded plan on its predicted trajectory."""
    p = mpc.params
    half = np.array([p.robot.foot_length, p.robot.foot_width]) / 2
    assert np.all(np.isfinite(plan.u))
    assert np.all(np.abs(plan.zmp - plan.support) <= half + TOL), "ZMP outside its box"
    limit = plan.mu * p.cone.inner_factor
    assert np.all(np.abs(plan.rcof) <= limit[:, None] + TOL), "RCoF above the cone"
    feet = np.vstack([plan.stance, plan.footsteps])
    g = p.gait
    assert np.all(np.abs(np.diff(feet[:, 0])) <= g.max_step_length + TOL)
    sides = plan.ctx.foot_sides()
    width = sides * np.diff(feet[:, 1])
    assert np.all(width >= g.min_step_width - TOL) and np.all(width <= g.max_step_width + TOL)
    if p.terminal_constraint:  # DCM at the end in the box of the last sample's step foot
        dcm = plan.com[-1] + plan.com_velocity[-1] / p.robot.omega
        foot = feet[int(plan.ctx.layout.step[-1])]
        assert np.all(np.abs(dcm - foot) <= half + TOL), "DCM outside the last foot"


@PROPERTY
@given(ticks())
def test_every_plan_satisfies_its_constraints(tick):
    mpc, com, support, command, mu = tick
    plan = mpc.plan(com, support, command, mu)
    excess = plan.qp.excess(plan.u)
    if plan.status == "optimal":
        assert excess.max() <= VERIFY_TOL
        check_plan(plan, mpc)
    else:  # degraded: the violations listed are exactly the rows that are violated
        assert plan.status in ("degraded", "recovered")
        assert len(plan.violations) == int(np.sum(excess > VERIFY_TOL))
        if plan.violations:
            assert plan.violations[0].amount == pytest.approx(excess.max(), rel=1e-12)
            kinds = {v.constraint.split("_")[0] for v in plan.violations}
            assert kinds <= {"zmp", "friction", "terminal"}  # step reach stays hard


def mirrored(com, support, command, mu):
    c = com.copy()
    c[1] *= -1
    s = SupportState(
        (support.stance[0], -support.stance[1]),
        (support.previous[0], -support.previous[1]),
        support.side.other,
        support.phase,
    )
    return c, s, (command[0], -command[1]), mu


@PROPERTY
@given(ticks(min_gamma=1.0))
def test_mirrored_inputs_give_mirrored_plans(tick):
    mpc, com, support, command, mu = tick
    a = mpc.plan(com, support, command, mu)
    b = mpc.plan(*mirrored(com, support, command, mu))
    if a.status != "optimal" or b.status != "optimal":
        assert a.status == b.status  # feasibility is mirror-symmetric too
        return
    np.testing.assert_allclose(b.footsteps[:, 0], a.footsteps[:, 0], atol=SYM)
    np.testing.assert_allclose(b.footsteps[:, 1], -a.footsteps[:, 1], atol=SYM)
    np.testing.assert_allclose(b.jerks[:, 0], a.jerks[:, 0], atol=SYM)
    np.testing.assert_allclose(b.jerks[:, 1], -a.jerks[:, 1], atol=SYM)


@PROPERTY
@given(ticks(min_gamma=1.0), st.floats(-5.0, 5.0), st.floats(-5.0, 5.0))
def test_translating_the_world_shifts_the_plan(tick, dx, dy):
    mpc, com, support, command, mu = tick
    a = mpc.plan(com, support, command, mu)
    c = com.copy()
    c[:, 0] += (dx, dy)
    s = SupportState(
        (support.stance[0] + dx, support.stance[1] + dy),
        (support.previous[0] + dx, support.previous[1] + dy),
        support.side,
        support.phase,
    )
    b = mpc.plan(c, s, command, mu)
    assert a.status == b.status
    if a.status != "optimal":
        return
    np.testing.assert_allclose(b.footsteps, a.footsteps + (dx, dy), atol=SYM)
    np.testing.assert_allclose(b.jerks, a.jerks, atol=SYM)


@PROPERTY
@given(ticks(), st.floats(0.05, 1.0))
def test_lower_friction_never_gives_a_plan_above_it(tick, factor):
    mpc, com, support, command, mu = tick
    low = mu * factor
    for m in (mu, low):
        plan = mpc.plan(com, support, command, m)
        bound = m * math.cos(math.pi / 4)
        over = np.abs(plan.rcof) > bound[:, None] + TOL
        if plan.status == "optimal":
            assert not over.any()
        else:  # only where the plan says so
            flagged = {(v.constraint, v.sample) for v in plan.violations}
            for i, axis in zip(*np.nonzero(over), strict=True):
                assert (f"friction_{'xy'[axis]}", int(i)) in flagged


def _scenarios():
    s2 = load("paper-s2")
    pushed = dataclasses.replace(
        s2,
        duration=4.2,
        pushes=(Push(1.8, (0.2, 0.6)),),
        ground=FrictionSchedule((0.0, 2.4), (0.56, 0.2)),
    )
    mid = dataclasses.replace(
        pushed,
        params=dataclasses.replace(
            s2.params,
            gait=GaitParams(double_support_zmp="midpoint"),
            terminal_constraint=True,
        ),
    )
    return [dataclasses.replace(s2, duration=3.0), pushed, mid]


@pytest.mark.filterwarnings(
    "ignore:friction.schedule:slipwalk.errors.SlipwalkWarning"
)  # cut short on purpose
@pytest.mark.parametrize("scenario", _scenarios(), ids=["s2", "push", "midpoint-terminal"])
def test_runs_are_deterministic_to_the_bit(scenario):
    a, b = simulate(scenario), simulate(scenario)
    c = simulate(scenario, mpc=WalkingMPC(scenario.params))
    for col, x in a.samples.items():
        if col in ("solve_us", "iterations"):  # wall time; warm-start history
            continue
        assert np.array_equal(x, b[col]), col
        assert np.array_equal(x, c[col]), col
    for col, x in a.footsteps.items():
        assert np.array_equal(x, b.footsteps[col]), col
    assert a.degraded == b.degraded


def test_property_states_cover_every_phase_side_and_mode():
    seen = {(s.phase, s.side) for _, s in POOL}
    g = GaitParams()
    assert seen == {(p, side) for p in range(g.step_samples) for side in Side}
