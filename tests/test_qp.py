"""The assembled QP: structure, parametric fast path against the plain assembly."""

import dataclasses
import itertools

import numpy as np
import pytest

from slipwalk.mpc.gait import Side, layout
from slipwalk.mpc.qp import ParametricQP, build
from slipwalk.mpc.terms import Context, Inputs
from slipwalk.params import FrictionCone, GaitParams, MPCParams, Weights


def random_inputs(rng, N):
    return Inputs(
        com=rng.normal(scale=[0.3, 0.5, 1.0], size=(2, 3)),
        stance=rng.normal(scale=0.3, size=2),
        previous=rng.normal(scale=0.3, size=2),
        vref=rng.normal(scale=0.5, size=2),
        mu=rng.uniform(0.1, 1.0, size=N),
    )


CONFIGS = [
    MPCParams(weights=Weights(gamma=100, delta=10)),
    MPCParams(gait=GaitParams(double_support_zmp="midpoint"), cone=FrictionCone("polygon", 8)),
    MPCParams(gait=GaitParams(horizon=16, footsteps=3), terminal_constraint=True),
]


@pytest.mark.parametrize("params", CONFIGS)
def test_parametric_matches_plain_assembly(params, rng):
    for phase, side in itertools.product(range(params.gait.step_samples), Side):
        ctx = Context.create(params, phase, side)
        pqp = ParametricQP.probe(ctx)
        for _ in range(3):
            x = random_inputs(rng, params.gait.horizon)
            plain, fast = build(ctx, x), pqp.qp(x.theta())
            for a, b in [
                (plain.H, fast.H),
                (plain.g, fast.g),
                (plain.A, fast.A),
                (plain.lb, fast.lb),
                (plain.ub, fast.ub),
            ]:
                np.testing.assert_allclose(a, b, atol=1e-9, rtol=0)


def test_hessian_is_positive_definite_even_without_gamma():
    ctx = Context.create(MPCParams(weights=Weights(beta=1, gamma=0, delta=0)), 0, Side.RIGHT)
    H = build(ctx, random_inputs(np.random.default_rng(0), 12)).H
    np.testing.assert_allclose(H, H.T, atol=1e-14)
    assert np.linalg.eigvalsh(H).min() > 0


def test_layout_previous_foot_and_midpoint():
    g = GaitParams()
    # phase 0, previous-foot: the DS sample belongs to the previous foot, then 5 SS on
    # the stance foot, then step 1's DS on the stance foot and 5 SS on footstep 1.
    W = layout(g, 0).weights
    assert W[0].tolist() == [1, 0, 0, 0]
    assert all(W[i].tolist() == [0, 1, 0, 0] for i in range(1, 7))
    assert all(W[i].tolist() == [0, 0, 1, 0] for i in range(7, 12))
    Wm = layout(GaitParams(double_support_zmp="midpoint"), 3).weights
    # phase 3: samples 0-2 SS on stance, sample 3 is step 1's DS: midpoint stance/F1
    assert Wm[3].tolist() == [0, 0.5, 0.5, 0]
    assert Wm[9].tolist() == [0, 0, 0.5, 0.5]
    np.testing.assert_allclose(Wm.sum(axis=1), 1.0)


def test_layout_transfer_puts_the_lift_off_row_in_the_foot_that_stays():
    """A row bounds the ZMP at its sample's end: the double support's last, at the lift-off,
    in the foot that stays (G1 campaign episode 102 of seed 20270303: the previous-foot
    plan asked for the transfer on one foot), its others in the previous foot's."""
    g = GaitParams(single_support=0.4, double_support=0.3, horizon=12)  # steps: 3 DS + 4 SS
    old = layout(g, 0).weights
    W = layout(dataclasses.replace(g, double_support_zmp="transfer"), 0).weights
    feet = W.argmax(axis=1).tolist()
    assert feet == [0, 0, 1, 1, 1, 1, 1, 1, 1, 2, 2, 2]  # rows 2 and 9: the lift-offs
    assert [i for i in range(12) if not np.array_equal(W[i], old[i])] == [2, 9]
    # a horizon that ends inside a double support: its last row is that support's last
    assert layout(dataclasses.replace(g, double_support_zmp="transfer"), 5).weights[11, 3] == 1
    # adapted timing (the step ends 3 samples from now, in its double support's last)
    adapted = layout(dataclasses.replace(g, double_support_zmp="transfer"), 2, remaining=3)
    assert adapted.weights.argmax(axis=1).tolist()[:6] == [1, 1, 1, 1, 1, 2]


def test_footstep_rows_alternate_sides():
    ctx = Context.create(MPCParams(), 2, Side.RIGHT)
    q = build(ctx, random_inputs(np.random.default_rng(1), 12))
    b = next(b for b in q.blocks if b.name == "step_y")
    lo, hi = q.lb[b.start : b.stop], q.ub[b.start : b.stop]
    stance_y = random_inputs(np.random.default_rng(1), 12).stance[1]
    # first planned foot is left of the right stance foot: y1 - ys in [0.2, 0.4]
    assert lo[0] + 0 == pytest.approx(0.2 + stance_y) and hi[0] == pytest.approx(0.4 + stance_y)
    # second is right of the first: y2 - y1 in [-0.4, -0.2]
    assert (lo[1], hi[1]) == pytest.approx((-0.4, -0.2))


def test_blockwise_residual_check_equals_the_dense_one():
    """Long horizons check A u block by block on each block's columns (issue 13): the
    columns left out are zero, so the residuals are those of the whole product."""
    import dataclasses

    from slipwalk.mpc.qp import BLOCKWISE_ABOVE

    params = MPCParams(gait=GaitParams(sample_time=0.02, single_support=0.5,
                                       double_support=0.1, horizon=60, footsteps=2))  # fmt: skip
    rng = np.random.default_rng(4)
    for phase in (0, 7, 29):
        pqp = ParametricQP.probe(Context.create(params, phase, Side.LEFT))
        assert pqp.A.size > BLOCKWISE_ABOVE and pqp.head == 12  # both long-horizon paths
        theta = np.concatenate([rng.normal(size=12), rng.uniform(0.2, 0.9, 60)])
        qp = pqp.qp(theta)
        assert qp.blockwise
        dense = dataclasses.replace(qp, blockwise=False)
        for b in qp.blocks:  # every row is zero outside its block's columns
            rows = pqp.A[b.start : b.stop]
            assert not rows[:, : b.lo].any() and not rows[:, b.hi :].any()
        for _ in range(5):
            u = rng.normal(size=pqp.n)
            np.testing.assert_allclose(qp.excess(u), dense.excess(u), rtol=1e-13, atol=1e-12)
        g, lb, ub = pqp.data(theta)  # the split product equals the whole map
        whole = pqp.S @ theta + pqp.s0
        np.testing.assert_allclose(np.concatenate([g, lb, ub]), whole, rtol=1e-13, atol=1e-12)
