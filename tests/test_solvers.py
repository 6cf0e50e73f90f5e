"""Every installed solver agrees with DAQP on strictly convex cases; failures are reported."""

import numpy as np
import pytest

from slipwalk import solvers
from slipwalk.errors import SolveError, SolverNotFoundError
from slipwalk.gait import Side, SupportState
from slipwalk.mpc import WalkingMPC
from slipwalk.params import MPCParams
from slipwalk.scenario import load
from slipwalk.simulation import simulate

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
    mpc = WalkingMPC(MPCParams(), solver)
    com = np.array([[0.0, 0.0, 0.0], [0.0, 2.0, 0.0]])
    with pytest.raises(SolveError) as err:
        mpc.plan(com, SupportState((0.0, -0.1), (0.0, 0.1), Side.RIGHT, 2), (0.0, 0.0), 0.05)
    assert err.value.status != "optimal"
    assert err.value.problem is not None
