"""The last resort: a solver that always fails still leaves the controller with a plan,
flagged ``fallback`` in the plan, the run's files and the stress table (issue 14)."""

import json

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from slipwalk import cli, solvers
from slipwalk.mpc.controller import WalkingMPC
from slipwalk.mpc.gait import Side, SupportState
from slipwalk.params import MPCParams
from slipwalk.scenario import load, simulate
from slipwalk.solvers.base import QPSolution
from slipwalk.tools import stress


class _Failing:
    def solve(self, g, lb, ub, A=None):
        return QPSolution(None, "infeasible", -1, False, 0.0)


class _Garbage:
    """Says optimal, returns nonsense: the verification must catch it."""

    def __init__(self, n):
        self.n = n

    def solve(self, g, lb, ub, A=None):
        return QPSolution(np.full(self.n, 1e3), "optimal", 1, True, 0.0)


class AlwaysFails:
    name = "always-fails"

    def workspace(self, H, A):
        return _Failing()


class LiesOptimal:
    name = "lies-optimal"

    def workspace(self, H, A):
        return _Garbage(H.shape[0])


@pytest.fixture
def failing(monkeypatch):
    """``solvers.get`` knows two broken backends besides the real ones."""
    real = solvers.get
    broken = {"always-fails": AlwaysFails(), "lies-optimal": LiesOptimal()}
    monkeypatch.setattr(solvers, "get", lambda name=solvers.DEFAULT: broken.get(name) or real(name))
    return broken


def _support(phase=0, side=Side.RIGHT):
    y = 0.1 * side.value
    return SupportState((0.0, y), (0.0, -y), side, phase)


@pytest.mark.parametrize("solver", ["always-fails", "lies-optimal"])
def test_a_failing_solver_gives_a_flagged_plan_that_stops_on_the_feet(failing, solver):
    mpc = WalkingMPC(MPCParams(), solver=solver)
    com = np.array([[0.0, 0.3, 0.0], [-0.05, 0.1, 0.0]])
    plan = mpc.plan(com, _support(), (0.3, 0.0), 0.5)
    assert plan.status == "fallback" and plan.degraded == bool(plan.violations)
    assert np.all(np.isfinite(plan.u))
    # the feet stay where they are: the swing foot goes back to its old place
    assert np.allclose(plan.footsteps, [[0.0, 0.1], [0.0, -0.1]])
    assert not [v for v in plan.violations if v.constraint.startswith("step_")]
    assert abs(plan.com_velocity[-1, 0]) < 0.5 * com[0, 1]  # stopping (sideways it sways)
    with pytest.raises(Exception, match="returned status|said 'optimal'"):
        WalkingMPC(MPCParams(), solver=solver, on_infeasible="raise").plan(
            com, _support(), (0.3, 0.0), 0.5
        )


@settings(max_examples=40, deadline=None)
@given(
    st.lists(st.floats(-1e3, 1e3), min_size=6, max_size=6),
    st.integers(0, 5),
    st.sampled_from([Side.LEFT, Side.RIGHT]),
    st.floats(1e-3, 2.0),
)
def test_plan_is_defined_on_any_finite_input(com, phase, side, mu):
    """Whatever the state (even far outside anything feasible), the real solver chain
    and the last resort give a finite plan and never raise."""
    plan = _MPC.plan(np.reshape(com, (2, 3)), _support(phase, side), (1.0, -0.5), mu)
    assert plan.status in ("optimal", "recovered", "degraded", "fallback")
    assert np.all(np.isfinite(plan.u))
    assert plan.degraded == bool(plan.violations)


_MPC = WalkingMPC(MPCParams())


def test_fallback_in_every_output(failing, tmp_path, capsys, monkeypatch):
    """trajectory.csv's qp_status, summary.json's counts, the stress table."""
    from slipwalk.output import read_csv
    from slipwalk.scenario.export import write_run

    run = simulate(load("paper-s2"), solver="always-fails")
    assert set(run["qp_status"]) == {"fallback"} and run["degraded"].all()
    (tmp_path / "run").mkdir()
    write_run(run, tmp_path / "run")
    assert set(read_csv(tmp_path / "run" / "trajectory.csv")["qp_status"]) == {"fallback"}
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert summary["metrics"]["qp_status"] == {"fallback": run.n}

    # the campaign's controllers use the default solver: make every solver fail
    monkeypatch.setattr(solvers, "get", lambda name=solvers.DEFAULT: AlwaysFails())
    stress._MPCS.clear()
    out = tmp_path / "s.json"
    args = ["stress", "--episodes", "2", "--workers", "1", "--out", str(out)]
    assert cli.main(args) == 0  # every tick on the last resort, none without a plan
    stress._MPCS.clear()
    table = capsys.readouterr().out
    row = next(line for line in table.splitlines() if line.startswith("fallback plans"))
    assert row.split()[-2:] == ["120", "120"]
    d = json.loads(out.read_text())
    assert d["summary"]["terminal_off"]["fallback_samples"] == 120
    assert d["summary"]["terminal_on"]["solve_errors"] == 0
    assert {n["fallback"] for n in d["failed_or_degraded"]} == {60}


def test_episode_9095_exported_runs_on_the_last_resort_alone(failing):
    """The exported episode whose softened QP once failed (issue 14), with a solver that
    never answers: a plan on every tick, all flagged, the walk stays finite."""
    import tomllib

    from slipwalk.scenario import parse
    from slipwalk.scenario.writer import dumps

    ep = stress.Campaign(seed=7, episodes=10000).episode(9095)
    sc = parse(tomllib.loads(dumps(ep.scenario(False))))
    run = simulate(sc, solver="always-fails")
    assert set(run["qp_status"]) == {"fallback"} and run.n == 60
    assert all(np.all(np.isfinite(run[c])) for c in ("com_x", "com_y", "zmp_x", "zmp_y"))


def test_a_failed_softened_solve_is_retried_before_the_last_resort(monkeypatch):
    """The hard QP and the first softened QP fail; the retry (a tenth of the penalty) is
    solved by DAQP, so the plan is a verified softened one, not the last resort."""
    from slipwalk.mpc import soften as soften_module

    real = solvers.get(solvers.DEFAULT)
    penalties = []

    class FailsTwice:
        name = "fails-twice"

        def __init__(self):
            self.calls = 0

        def workspace(self, H, A):
            self.calls += 1
            return _Failing() if self.calls <= 2 else real.workspace(H, A)

    backend = FailsTwice()
    monkeypatch.setattr(solvers, "get", lambda name=solvers.DEFAULT: backend)
    spy = soften_module.soften
    monkeypatch.setattr(
        "slipwalk.mpc.solve.soften", lambda qp, p: penalties.append(p) or spy(qp, p)
    )
    mpc = WalkingMPC(MPCParams())  # velocity tracking alone: the nearly-LP penalty
    plan = mpc.plan(np.zeros((2, 3)), _support(), (0.3, 0.0), 0.5)
    assert plan.status == "recovered" and not plan.violations
    assert penalties == [soften_module.NEARLY_LP_PENALTY, soften_module.NEARLY_LP_PENALTY / 10]
    ref = WalkingMPC(MPCParams()).plan(np.zeros((2, 3)), _support(), (0.3, 0.0), 0.5)
    assert np.allclose(plan.u, ref.u, atol=1e-6)  # exact: the hard optimum comes back


def test_the_penalty_follows_the_cost():
    from slipwalk.mpc.soften import NEARLY_LP_PENALTY, SLACK_PENALTY, penalty_for
    from slipwalk.params import Weights

    assert penalty_for(Weights(beta=1.0)) == NEARLY_LP_PENALTY
    assert penalty_for(Weights(beta=1.0, gamma=100.0)) == SLACK_PENALTY
    assert penalty_for(Weights(beta=1.0, delta=1.0)) == SLACK_PENALTY


@pytest.mark.parametrize("name", ["circle-slippery", "plan-turn-in-place"])
def test_turning_runs_have_a_plan_on_every_tick_with_a_failing_solver(failing, name):
    """The oriented (turning) path has its own last resort (the cost's unconstrained
    minimiser in the stance frame): a failing solver never leaves it without a plan."""
    run = simulate(load(name), solver="always-fails")
    assert set(run["qp_status"]) == {"fallback"} and run["degraded"].all()
    assert all(np.all(np.isfinite(run[c])) for c in ("com_x", "com_y", "zmp_x", "zmp_y"))


def test_a_steady_turn_that_fails_is_solved_once_then_softened(failing):
    """A steady turn's tick (its rows folded) whose hard QP fails goes to the softened
    re-solve at once: the hard QP is solved once, not assembled and solved again."""
    hard = []

    class Counting:
        name = "counting-fails"

        def workspace(self, H, A):
            n = H.shape[0]

            class Fails:
                def solve(self, g, lb, ub, A=None):
                    hard.append(n)
                    return QPSolution(None, "infeasible", -1, False, 0.0)

            return Fails()

    failing["counting-fails"] = Counting()
    mpc = WalkingMPC(MPCParams(), solver="counting-fails")
    com = np.array([[0.0, 0.3, 0.0], [-0.05, 0.1, 0.0]])
    mpc.plan(com, _support(2), (0.3, 0.0, 0.4), 0.5)  # the key's rows, turned anew
    n = hard[0]
    del hard[:]
    plan = mpc.plan(com, _support(2), (0.3, 0.0, 0.4), 0.5)  # the same rows: folded
    assert plan.status == "fallback" and plan.orientation is not None
    assert hard.count(n) == 1 and len(hard) == 3  # once hard, twice softened
    assert np.all(np.isfinite(plan.u))
