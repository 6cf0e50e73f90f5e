"""Every installed solver agrees with DAQP on strictly convex cases; failures are reported."""

import numpy as np
import pytest

from slipwalk import solvers
from slipwalk.errors import SolveError, SolverNotFoundError
from slipwalk.mpc import WalkingMPC
from slipwalk.mpc.gait import Side, SupportState
from slipwalk.params import MPCParams
from slipwalk.scenario import load
from slipwalk.scenario.closed_loop import simulate

OTHERS = [s for s in solvers.available() if s != "daqp"]


@pytest.fixture(scope="module")
def states():
    """Tick inputs from a real closed-loop run, at phases where every footstep is used."""
    run = simulate(load("paper-s2"), keep_plans=True)
    return [p for p in run.plans if p.ctx.phase >= 2][::7]


@pytest.mark.parametrize("solver", OTHERS)
def test_solvers_agree_on_first_jerk_and_footsteps(solver, states):
    params = load("paper-s2").params  # gamma = 100: strictly convex in every variable used
    other = WalkingMPC(params, solver)
    for ref in states:
        b = other.solve(ref.theta, ref.ctx.phase, ref.ctx.side)
        np.testing.assert_allclose(b.jerk, ref.jerk, atol=1e-6)
        np.testing.assert_allclose(b.footsteps, ref.footsteps, atol=1e-6)


def test_unknown_solver_lists_installed():
    with pytest.raises(SolverNotFoundError, match="installed: daqp"):
        WalkingMPC(solver="no-such-solver")


@pytest.mark.parametrize("solver", solvers.available())
def test_infeasible_qp_raises_with_status(solver):
    # 2 m/s sideways into a 0.05 friction floor: no plan keeps the ZMP in the foot.
    mpc = WalkingMPC(MPCParams(), solver, on_infeasible="raise")
    com = np.array([[0.0, 0.0, 0.0], [0.0, 2.0, 0.0]])
    with pytest.raises(SolveError) as err:
        mpc.plan(com, SupportState((0.0, -0.1), (0.0, 0.1), Side.RIGHT, 2), (0.0, 0.0), 0.05)
    assert err.value.status != "optimal"
    assert err.value.problem is not None


@pytest.mark.parametrize("solver", solvers.available())
def test_infeasible_qp_gives_a_flagged_degraded_plan(solver):
    mpc = WalkingMPC(MPCParams(), solver)
    com = np.array([[0.0, 0.0, 0.0], [0.0, 2.0, 0.0]])
    plan = mpc.plan(com, SupportState((0.0, -0.1), (0.0, 0.1), Side.RIGHT, 2), (0.0, 0.0), 0.05)
    assert plan.degraded and plan.status == "degraded"
    kinds = {v.constraint for v in plan.violations}
    assert kinds <= {"zmp_x", "zmp_y", "friction_x", "friction_y"} and kinds
    assert all(v.amount > 0 for v in plan.violations)
    # the reported violations are the real ones of the hard QP
    worst = max(v.amount for v in plan.violations)
    assert plan.qp.excess(plan.u).max() == pytest.approx(worst)


def test_softened_qp_recovers_the_hard_solution(states):
    """Exact penalty: on feasible QPs the softened problem has the hard optimum."""
    from slipwalk.mpc.soften import soften
    from slipwalk.solvers import get

    for ref in states:
        soft = soften(ref.qp)
        sol = get("daqp").workspace(soft.H, soft.A).solve(soft.g, soft.lb, soft.ub)
        assert sol.optimal
        np.testing.assert_allclose(sol.x[: ref.u.size], ref.u, atol=1e-6)
        assert np.abs(sol.x[ref.u.size :]).max() < 1e-9


def test_polish_recovers_the_active_set_solution(states):
    """A solution 1e-5 off the optimum, on the right active set, polishes to the optimum."""
    from slipwalk.solvers.qpsolvers_backend import polish

    for ref in states:
        qp = ref.qp
        rough = ref.u + 1e-5 * np.random.default_rng(0).standard_normal(ref.u.size)
        z = polish(qp.H, qp.g, qp.A, qp.lb, qp.ub, rough)
        np.testing.assert_allclose(z, ref.u, atol=1e-8)
