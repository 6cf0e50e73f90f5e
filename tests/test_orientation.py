"""The yaw planner, the boxes between two feet, the heading and the turned QP (issue 10)."""

import dataclasses
import math

import daqp
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from slipwalk.mpc import oriented, qp
from slipwalk.mpc.orientation import box_scale, orient, orient_turn, planned_yaws, step_turn
from slipwalk.mpc.terms import Context, Inputs
from slipwalk.params import FrictionCone, GaitParams, MPCParams, RobotParams, Weights


@settings(max_examples=60, deadline=None)
@given(
    wz=st.floats(-3.0, 3.0),
    bound=st.floats(0.01, 1.5),
    stance=st.floats(-10.0, 10.0),
)
def test_planned_yaws_solve_the_yaw_qp(wz, bound, stance):
    """``min sum (t_j - t_j-1 - wz S T)^2  s.t. |t_j - t_j-1| <= b``, solved as a QP."""
    gait = GaitParams(max_step_yaw=bound)
    got = planned_yaws(stance, wz, gait)
    n = len(got)
    D = np.eye(n) - np.eye(n, k=-1)  # increments t_j - t_j-1, t_0 = stance
    target = np.full(n, wz * gait.step_duration)
    target[0] += stance
    e0 = np.zeros(n)
    e0[0] = stance
    # rows D t: t_1 within b of the stance, every later increment within b
    x, _, code, _ = daqp.solve(D.T @ D, -D.T @ target, D.copy(), e0 + bound, e0 - bound)
    assert code == 1
    np.testing.assert_allclose(got, x, atol=1e-9)
    assert np.all(np.abs(np.diff(np.concatenate([[stance], got]))) <= bound + 1e-12)


def test_step_turn_saturates_at_the_bound():
    g = GaitParams()
    assert step_turn(0.4, g) == pytest.approx(0.4 * 0.6)
    assert step_turn(2.0, g) == g.max_step_yaw and step_turn(-2.0, g) == -g.max_step_yaw


@pytest.mark.parametrize("delta", [0.0, 0.05, 0.1, 0.175, 0.3])
def test_box_between_two_turned_feet_fits_in_both(delta):
    """The box of ``scale`` at the mean yaw lies inside both feet's boxes (so in their
    Minkowski average), and no larger box of that shape does."""
    half = np.array([0.1, 0.05])
    s = float(box_scale(np.array(delta), np.array([0.1, 0.05, 0.1])))
    corners = s * half * np.array([[1, 1], [1, -1], [-1, 1], [-1, -1]])
    for turn in (delta, -delta):  # each foot is turned by +-delta from the mean yaw
        c, w = math.cos(turn), math.sin(turn)
        local = corners @ np.array([[c, -w], [w, c]])  # the corners in that foot's frame
        assert np.all(np.abs(local) <= half + 1e-12)
    c, w = math.cos(delta), math.sin(delta)
    worst = np.abs(corners @ np.array([[c, -w], [w, c]])).max(axis=0)
    assert np.any(np.isclose(worst, half, atol=1e-12)), "the scale is the largest that fits"
    if delta == 0.0:
        assert s == 1.0


@pytest.mark.parametrize("delta", [0.0, 0.1, 0.175, 0.3])
@pytest.mark.parametrize("toe", [0.03, 0.08, 0.099])
def test_a_turned_box_with_a_short_toe_fits_in_both_feet(delta, toe):
    """The same with the box's front ``toe`` shorter (``RobotParams.box_halves``): the
    symmetric scale put a turned corner up to 9 mm past the front of a 0.2 m sole."""
    r = RobotParams(foot_length=0.2, foot_width=0.1, toe_margin=toe)
    lo, hi = r.zmp_bounds
    s = float(box_scale(np.array(delta), r.box_halves))
    corners = s * np.array([[x, y] for x in (lo[0], hi[0]) for y in (lo[1], hi[1])])
    for turn in (delta, -delta):
        c, w = math.cos(turn), math.sin(turn)
        local = corners @ np.array([[c, -w], [w, c]])
        assert np.all(local >= lo - 1e-12) and np.all(local <= hi + 1e-12)
    if delta == 0.0:
        assert s == 1.0
    # a symmetric box gives the symmetric formula's scale, bit for bit
    whole = RobotParams(foot_length=0.2, foot_width=0.1)
    a, b = whole.zmp_box
    c, w = abs(math.cos(delta)), abs(math.sin(delta))
    assert box_scale(np.array(delta), whole.box_halves) == min(
        a / (a * c + b * w), b / (a * w + b * c)
    )


def test_heading_is_the_feet_mean_at_landings_and_turns_at_wz():
    p = MPCParams()
    g = p.gait
    S, T, wz = g.step_samples, g.sample_time, 0.4
    for phase in range(S):
        octx = oriented.OrientedContext.create(p, phase, -1, None, False)
        o = orient_turn(octx.yaw, 0.9 - step_turn(wz, g), 0.9, step_turn(wz, g), octx.half, False)
        h = o.heading_end + o.frame
        # the heading rises by wz per second, continuously across landings
        np.testing.assert_allclose(np.diff(h), wz * T, atol=1e-12)
        k = S - phase - 1  # the end of this step: the next foot lands
        yaws = np.concatenate([[o.yaws[0], o.yaws[1]], o.planned])
        assert h[k] == pytest.approx((yaws[1] + yaws[2]) / 2, abs=1e-12)


def test_orient_turn_is_orient_of_the_planned_yaws():
    for mode in ("previous-foot", "midpoint"):
        p = MPCParams(gait=GaitParams(double_support_zmp=mode))
        for phase in range(p.gait.step_samples):
            octx = oriented.OrientedContext.create(p, phase, 1, None, False)
            yv = np.concatenate([[0.3, 0.5], planned_yaws(0.5, 0.4, p.gait)])
            for world in (False, True):
                a = orient(octx.yaw, yv, octx.half, world)
                b = orient_turn(octx.yaw, 0.3, 0.5, step_turn(0.4, p.gait), octx.half, world)
                for f in ("yaws", "phi", "scale", "heading_end", "heading_mid"):
                    np.testing.assert_allclose(getattr(a, f), getattr(b, f), atol=1e-14)


PARAMS = [
    MPCParams(weights=Weights(gamma=100.0, delta=1.0)),
    MPCParams(terminal_constraint=True, cone=FrictionCone("polygon", 8)),
    MPCParams(gait=GaitParams(double_support_zmp="midpoint"), weights=Weights(gamma=3.0)),
    # a toe shorter than the heel (G1's ankle), the terminal box too
    MPCParams(
        robot=RobotParams(toe_margin=0.05),
        gait=GaitParams(double_support_zmp="midpoint"),
        terminal_constraint=True,
    ),
]


def _inputs(rng, N, m):
    com = rng.normal(size=(2, 3))
    stance, previous = rng.normal(size=2), rng.normal(size=2)
    return (
        com,
        stance,
        previous,
        rng.normal(size=2),
        rng.uniform(0.2, 0.8, N),
        rng.normal(size=(2, m)),
    )


@pytest.mark.parametrize("params", PARAMS)
def test_turned_qp_at_zero_yaw_is_the_axis_aligned_one(params, rng):
    N, m = params.gait.horizon, params.gait.footsteps
    for phase in range(params.gait.step_samples):
        for side in (1, -1):
            com, stance, previous, v, mu, _ = _inputs(rng, N, m)
            a = qp.build(Context.create(params, phase, side), Inputs(com, stance, previous, v, mu))
            octx = oriented.OrientedContext.create(params, phase, side, None, False)
            x = oriented.TickInputs(
                com, stance, previous, np.tile(v[:, None], N), mu, np.zeros((2, m))
            )
            o = orient(octx.yaw, np.zeros(m + 4), octx.half)
            for b in (
                oriented.build(octx, x, o),
                oriented.OrientedQP.probe(octx).qp(x.theta(), o)[0],
            ):
                assert [r.name for r in b.blocks] == [r.name for r in a.blocks]
                for name in ("H", "g", "A", "lb", "ub"):
                    np.testing.assert_allclose(
                        getattr(b, name), getattr(a, name), atol=1e-9, rtol=0
                    )


def _without_feet(q, v, N, m):
    """``q`` with its footsteps fixed at ``v`` (2 m,): the plain reduction."""
    n = q.H.shape[0]
    feet = np.r_[N : N + m, 2 * N + m : n]
    jerks = np.setdiff1d(np.arange(n), feet)
    keep = np.concatenate(
        [np.arange(b.start, b.stop) for b in q.blocks if not b.name.startswith("step_")]
    )
    shift = q.A[np.ix_(keep, feet)] @ v
    H = q.H[np.ix_(jerks, jerks)]
    g = q.g[jerks] + q.H[np.ix_(jerks, feet)] @ v
    return qp.QP(H, g, q.A[np.ix_(keep, jerks)], q.lb[keep] - shift, q.ub[keep] - shift, ())


@pytest.mark.parametrize("params", PARAMS + [MPCParams(cone=FrictionCone(orientation="world"))])
@pytest.mark.parametrize("mode", ["fixed", "track"])
def test_precomputed_turned_qp_equals_the_plain_one(params, mode, rng):
    params = dataclasses.replace(
        params, footstep_plan=dataclasses.replace(params.footstep_plan, mode=mode)
    )
    N, m = params.gait.horizon, params.gait.footsteps
    for phase in (0, 3):
        for planned in (False, True):
            octx = oriented.OrientedContext.create(
                params, phase, -1, 1 if planned else None, planned
            )
            pqp = oriented.OrientedQP.probe(octx)
            for _ in range(3):
                com, stance, previous, _, mu, plan = _inputs(rng, N, m)
                x = oriented.TickInputs(com, stance, previous, rng.normal(size=(2, N)), mu, plan)
                o = orient(octx.yaw, rng.uniform(-0.3, 0.3, m + 4) + 2.0, octx.half, True)
                a = oriented.build(octx, x, o)
                if octx.fixed:
                    a = _without_feet(a, plan.ravel(), N, m)
                b, turned = pqp.qp(x.theta(), o)
                for _ in range(oriented.FOLD_AFTER):  # the same yaws: the rows reused,
                    c, again = pqp.qp(x.theta(), o, turned)  # then folded
                assert again is turned and turned.S is not None
                for name in ("H", "g", "A", "lb", "ub"):
                    np.testing.assert_allclose(
                        getattr(b, name), getattr(a, name), atol=1e-9, rtol=0
                    )
                    np.testing.assert_allclose(
                        getattr(c, name), getattr(a, name), atol=1e-9, rtol=0
                    )


def test_rows_are_the_projections_on_the_feet_axes(rng):
    """A ZMP row of the turned QP is the ZMP offset projected on its foot's axes, a reach
    row the step in the placing foot's frame, a friction row a facet of the polygon turned
    with the support: evaluated on a random u against the definitions."""
    params = dataclasses.replace(PARAMS[0], cone=FrictionCone("polygon", 6))
    N, m = params.gait.horizon, params.gait.footsteps
    octx = oriented.OrientedContext.create(params, 2, 1, None, False)
    ctx = octx.ctx
    com, stance, previous, _, mu, _ = _inputs(rng, N, m)
    x = oriented.TickInputs(com, stance, previous, np.zeros((2, N)), mu, np.zeros((2, m)))
    o = orient(octx.yaw, rng.uniform(-0.4, 0.4, m + 4), octx.half)
    Q = oriented.build(octx, x, o)
    u = rng.normal(size=ctx.idx.n)
    Au = Q.A @ u
    e = {b.name: (Q.ub - Au)[b.start : b.stop] for b in Q.blocks}  # ub - A u
    jx, jy = u[ctx.idx.jerk(0)], u[ctx.idx.jerk(1)]
    fx, fy = u[ctx.idx.foot(0)], u[ctx.idx.foot(1)]
    p = ctx.pred
    z = np.column_stack([p.zs @ com[0] + p.zu @ jx, p.zs @ com[1] + p.zu @ jy])
    feet = np.vstack([previous, stance, np.column_stack([fx, fy])])
    centre = ctx.layout.weights @ feet
    psi = o.phi[:N]
    fwd = np.cos(psi) * (z - centre)[:, 0] + np.sin(psi) * (z - centre)[:, 1]
    half = params.robot.half_foot
    # ub = bound - e and A u + e is the projection: ub - A u = bound - projection
    np.testing.assert_allclose(half[0] * o.scale[:N] - e["zmp_x"], fwd, atol=1e-9)
    lat = -np.sin(psi) * (z - centre)[:, 0] + np.cos(psi) * (z - centre)[:, 1]
    np.testing.assert_allclose(half[1] * o.scale[:N] - e["zmp_y"], lat, atol=1e-9)
    step = np.diff(feet[1:], axis=0)  # F_j - F_j-1, from the stance on
    yaw = o.phi[N : N + m]
    along = np.cos(yaw) * step[:, 0] + np.sin(yaw) * step[:, 1]
    np.testing.assert_allclose(params.gait.max_step_length - e["step_x"], along, atol=1e-9)
    acc = np.column_stack([p.as_ @ com[0] + p.au @ jx, p.as_ @ com[1] + p.au @ jy])
    # the polygon: on the stance foot, or midway between two feet, shrunk to fit both
    fr = slice(N + m + 1, 2 * N + m + 1)
    bound = 9.81 * params.cone.inner_factor * mu * o.scale[fr]
    L = ctx.layout
    for i in range(N):
        feet = (L.step[i], L.step[i] + 1) if L.double_support[i] else (L.step[i] + 1,)
        assert o.phi[fr][i] == pytest.approx(np.mean(o.yaws[list(feet)] - o.frame), abs=1e-12)
    for k, (cx, cy) in enumerate(params.cone.normals):
        a = np.arctan2(cy, cx) + o.phi[fr]
        facet = np.cos(a) * acc[:, 0] + np.sin(a) * acc[:, 1]
        np.testing.assert_allclose(bound - e[f"friction_{k}"], facet, atol=1e-9)


@pytest.mark.parametrize("facets", [4, 6, 8])
@pytest.mark.parametrize("delta", [0.0, 0.1, 0.175, 0.3])
def test_polygon_between_two_turned_feet_fits_in_both(facets, delta):
    """The friction polygon at the mean yaw, scaled by ``polygon_scale``, lies inside the
    polygon of each foot (turned by +-delta), and no larger one does."""
    from slipwalk.mpc.orientation import polygon_scale

    s = float(polygon_scale(np.array(delta), facets))
    apothem = math.cos(math.pi / facets)
    # vertices of the scaled polygon (apothem s * cos(pi/n)), at the mean yaw 0
    k = np.arange(facets)
    r = s * apothem / math.cos(math.pi / facets)
    vertices = r * np.column_stack(
        [np.cos((2 * k + 1) * math.pi / facets), np.sin((2 * k + 1) * math.pi / facets)]
    )
    worst = 0.0
    for turn in (delta, -delta):
        normals = np.column_stack(
            [np.cos(2 * np.pi * k / facets + turn), np.sin(2 * np.pi * k / facets + turn)]
        )
        along = (vertices @ normals.T).max()
        assert along <= apothem + 1e-12
        worst = max(worst, along)
    assert worst == pytest.approx(apothem, abs=1e-12)
    if delta == 0.0:
        assert s == 1.0
