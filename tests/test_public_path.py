"""The public per-tick path (issue 13): cheap validation that rejects exactly what the
field-by-field one rejects, lazily derived plan fields equal to their definitions, and
the README's receding-horizon loop giving the same closed loop as ``simulate``."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from slipwalk import Side, SupportState, WalkingMPC, initial_support, load, simulate, transition
from slipwalk.errors import ParameterError
from test_validation import TICKS

MPC = WalkingMPC()
N = MPC.horizon
GOOD = {
    "com": np.zeros((2, 3)),
    "support": SupportState((0.0, -0.1), (0.0, 0.1), Side.RIGHT, 2),
    "command": (0.5, 0.0),
    "mu": 0.5,
}


def _outcome(f, kwargs):
    """(error type, message) or the vector ``f`` returns."""
    try:
        return f(**kwargs)
    except ParameterError as exc:
        return (type(exc), str(exc))


def _same(kwargs):
    fast = _outcome(MPC.theta, kwargs)
    checked = _outcome(MPC._checked_theta, kwargs)
    if isinstance(checked, tuple):
        assert fast == checked, kwargs
    else:
        assert isinstance(fast, np.ndarray) and np.array_equal(fast, checked), kwargs


@pytest.mark.parametrize("bad", [t[0] for t in TICKS], ids=[t[1] for t in TICKS])
def test_fast_validation_raises_the_same_errors_on_the_bad_input_table(bad):
    kwargs = {**GOOD, **bad}
    assert isinstance(_outcome(MPC._checked_theta, kwargs), tuple)  # the table is bad input
    _same(kwargs)


NUMBERS = st.sampled_from([0.0, 1.0, -1.0, 0.5, np.nan, np.inf, -np.inf, 1e308, 3, 56.0, 10.0])
# arrays whose dtype is not a number's: the checked path refuses them, so must the fast one
ODD = st.sampled_from(["object", "complex", "U3"]).map(
    lambda kind: lambda n: np.array([0.5] * n, dtype=kind)
)
VALUES = st.one_of(
    NUMBERS,
    st.sampled_from([None, "1.0", "x", True, np.float32(0.5), np.float64(0.3), 2]),
    st.lists(NUMBERS, min_size=0, max_size=4).map(tuple),
    st.lists(NUMBERS, min_size=0, max_size=4),
    st.integers(0, 3).flatmap(lambda d: st.lists(NUMBERS, min_size=d, max_size=d).map(np.array)),
)
COMS = st.one_of(
    VALUES,
    st.lists(NUMBERS, min_size=6, max_size=6).map(lambda v: np.array(v).reshape(2, 3)),
    st.lists(st.sampled_from([0.0, 1.5, np.nan, np.inf]), min_size=6, max_size=6).map(
        lambda v: np.array(v, np.float32).reshape(2, 3)
    ),
    st.lists(NUMBERS, min_size=6, max_size=6).map(lambda v: np.array(v).reshape(3, 2)),
)
MUS = st.one_of(
    VALUES,
    st.lists(NUMBERS, min_size=N, max_size=N).map(np.array),
    st.lists(st.floats(0.01, 1.0), min_size=N, max_size=N).map(np.array),
    st.lists(st.floats(0.01, 1.0), min_size=N, max_size=N),
    ODD.map(lambda make: make(N)),
)
COMMANDS = st.one_of(VALUES, ODD.map(lambda make: make(2)))
SUPPORTS = st.one_of(
    st.just(GOOD["support"]),
    st.integers(0, 7).map(lambda k: SupportState((0.0, -0.1), (0.0, 0.1), Side.LEFT, k)),
    st.just(((0.0, -0.1), (0.0, 0.1))),
)


@settings(max_examples=400, deadline=None, derandomize=True)
@given(com=COMS, support=SUPPORTS, command=COMMANDS, mu=MUS)
def test_fast_validation_agrees_with_the_checked_one_everywhere(com, support, command, mu):
    _same({"com": com, "support": support, "command": command, "mu": mu})


@pytest.mark.parametrize("kind", ["object", "complex", "U3"])
def test_arrays_of_other_dtypes_are_refused_by_both_paths(kind):
    """An object array of 0.5 planned on the fast path (the checked one refuses it)."""
    for field, n in (("mu", N), ("command", 2)):
        kwargs = {**GOOD, field: np.array([0.5] * n, dtype=kind)}
        assert isinstance(_outcome(MPC._checked_theta, kwargs), tuple)
        _same(kwargs)


@settings(max_examples=100, deadline=None, derandomize=True)
@given(
    com=st.lists(st.floats(-2, 2), min_size=6, max_size=6).map(lambda v: np.array(v).reshape(2, 3)),
    command=st.tuples(st.floats(-1, 1), st.floats(-0.3, 0.3)),
    mu=st.floats(0.1, 1.0),
)
def test_good_inputs_take_the_fast_path(com, command, mu):
    assert MPC._fast_theta(com, GOOD["support"], command, mu) is not None


def test_lazy_fields_equal_their_definitions():
    run = simulate(load("paper-s2"), keep_plans=True)
    for plan in run.plans[::7]:
        ctx, u = plan.ctx, plan.u
        p, i = ctx.pred, ctx.idx
        J = [u[i.jerk(a)] for a in (0, 1)]
        F = [u[i.foot(a)] for a in (0, 1)]
        s = plan.theta[:6].reshape(2, 3)
        np.testing.assert_array_equal(plan.jerk, [J[0][0], J[1][0]])
        np.testing.assert_array_equal(plan.jerks, np.column_stack(J))
        np.testing.assert_array_equal(plan.footsteps, np.column_stack(F))
        for name, (ms, mu_) in {
            "com": (p.ps, p.pu),
            "com_velocity": (p.vs, p.vu),
            "com_acceleration": (p.as_, p.au),
            "zmp": (p.zs, p.zu),
        }.items():
            eager = np.column_stack([ms @ s[a] + mu_ @ J[a] for a in (0, 1)])
            np.testing.assert_allclose(getattr(plan, name), eager, rtol=0, atol=1e-12)
        assert plan.footsteps is plan.footsteps  # computed once, then kept


def test_repr_is_short():
    plan = WalkingMPC().plan(np.zeros((2, 3)), initial_support(MPC.params.gait), (1.0, 0.0), 0.56)
    text = repr(plan)
    assert len(text) < 200 and "\n" not in text
    assert text.startswith("Plan(status='optimal'") and "next footstep=(0.6, 0.1) m" in text


def test_advanced_validates_the_landing_like_the_constructor():
    g = MPC.params.gait
    end = SupportState((0.0, -0.1), (0.0, 0.1), Side.RIGHT, g.step_samples - 1)
    assert end.advanced(g, (0.5, 0.1)) == SupportState((0.5, 0.1), (0.0, -0.1), Side.LEFT, 0)
    for bad in [(np.nan, 0.1), (0.5,), "here", (0.5, np.float32(0.1))]:
        with pytest.raises(ParameterError) as fast:
            end.advanced(g, bad)
        with pytest.raises(ParameterError) as slow:
            SupportState(bad, (0.0, -0.1), Side.LEFT, 0)
        assert str(fast.value) == str(slow.value)
    mid = SupportState((0.0, -0.1), (0.0, 0.1), Side.RIGHT, 1)
    assert mid.advanced(g, (np.nan, 0.0)) == SupportState((0.0, -0.1), (0.0, 0.1), Side.RIGHT, 2)


@pytest.mark.parametrize("name", ["paper-s2", "paper-s1-beta"])
def test_readme_loop_gives_the_closed_loop_of_simulate(name):
    """The README's loop, fed the scenario's command and friction preview, is simulate."""
    sc = load(name)
    run = simulate(sc)
    mpc = WalkingMPC(sc.params)
    g = mpc.params.gait
    T = g.sample_time
    A, B = transition(T)
    com, support = np.zeros((2, 3)), initial_support(g)
    for k in range(run.n):
        mu = sc.friction.sampled((k + 1 + np.arange(N)) * T)
        plan = mpc.plan(com, support, sc.command.at(k * T), mu)
        com = com @ A.T + plan.jerk[:, None] * B
        support = support.advanced(g, tuple(plan.footsteps[0]))
        logged = np.array([[run[f"com_{a}"][k], run[f"com_v{a}"][k], run[f"com_a{a}"][k]]
                           for a in "xy"])  # fmt: skip
        np.testing.assert_allclose(com, logged, rtol=0, atol=1e-9)
    np.testing.assert_allclose(
        support.stance, (run.footsteps["x"][-1], run.footsteps["y"][-1]), rtol=0, atol=1e-9
    )
