"""The QP of a tick whose feet turn: every constraint row in the frame of its foot.

The decision vector is the paper's, ``u = [J_x, F_x, J_y, F_y]`` in world axes; the yaws
are decided first ([`slipwalk.mpc.orientation`][slipwalk.mpc.orientation]). Each constraint bounds a
projection of a world vector ``v = (X u + e_x, Y u + e_y)`` (the ZMP minus its box centre, a step
between two feet, the CoM acceleration, the DCM minus its box centre) on a normal ``(a, b)`` given
in a foot's frame turned by the yaw ``phi`` of that row's foot:

    ``n = R(phi) (a, b)``,  ``n . v = cos(phi) (P u + e_P) + sin(phi) (Q u + e_Q)``

with ``P = a X + b Y`` and ``Q = -b X + a Y``. ``P``, ``Q`` (and H) do not depend on the
tick; ``e_P``, ``e_Q``, the gradient and the bounds are affine in the tick's parameter
vector. So the per-tick work is one matrix-vector product (as on the straight path), the
cosines and sines of one angle per sample, and ``A = diag(c) P + diag(s) Q``. With every
yaw zero this is the QP of [`slipwalk.mpc.qp.build`][slipwalk.mpc.qp.build] (tested): the
controller's QP of a key at zero yaws is this one's ([`horizon.zero_qp`][slipwalk.mpc.horizon.zero_qp]).

Which yaw each row takes (``docs/guide/turning.md``): a ZMP row its sample's box (the foot
it stands on, or the mean of two feet for a box between them, shrunk to fit, see
[`orientation.box_scale`][slipwalk.mpc.orientation.box_scale]); a reach row the foot the step is
placed from; a friction row its stance foot in single support and, in double support, the mean of
both feet's yaws with the polygon shrunk to fit inside either's
([`orientation.polygon_scale`][slipwalk.mpc.orientation.polygon_scale]; ``orientation = "stance"``),
or the world's (``"world"``); the terminal DCM row its box. The QP is written in the frame of the
stance foot (every position and velocity of the tick turned by minus its yaw), so its rows depend on
the yaws relative to that foot only.

Parameter vector of a tick ([`TickInputs.theta`][slipwalk.mpc.oriented.TickInputs.theta]):
``[com (6), stance (2), previous (2), reference (2 N), mu (N), plan (2 m)]``.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any, cast

import numpy as np

from ..params import GRAVITY, MPCParams
from .footplan import rest_layout
from .gait import Side
from .lipm import prediction
from .orientation import Orientation, YawWeights, yaw_weights
from .qp import QP, RowBlock
from .terms import Affine, Context, Indexing


@dataclass(frozen=True)
class TickInputs:
    """What changes every tick on the oriented path.

    com: (2, 3) CoM state per axis (position [m], velocity [m/s], acceleration [m/s²]).
    stance, previous: (2,) [m] foot centres. reference: (2, N) per axis: with
    ``velocity_tracking = "sample"`` the CoM velocity [m/s] wanted at the end of each
    sample; with ``"stride"`` where [m] the CoM should be at the end of each sample
    relative to where it was a stride (``2 S`` samples) before: the start position
    included when that is now or in the past, not when it is a predicted sample (long
    horizons). mu: (N,) ``mu_av``. plan: (2, m) [m] footsteps of a plan (track mode; zeros
    otherwise). Each may carry a trailing batch axis (probing).
    """

    com: np.ndarray
    stance: np.ndarray
    previous: np.ndarray
    reference: np.ndarray
    mu: np.ndarray
    plan: np.ndarray

    def theta(self) -> np.ndarray:
        """Flat parameter vector ``[com, stance, previous, reference, mu, plan]``."""
        return np.concatenate(
            [
                np.ravel(self.com),
                self.stance,
                self.previous,
                np.ravel(self.reference),
                self.mu,
                np.ravel(self.plan),
            ]
        )

    @classmethod
    def from_theta(cls, theta: np.ndarray, N: int, m: int) -> TickInputs:
        """Inverse of [`theta`][slipwalk.mpc.oriented.TickInputs.theta]; theta (10 + 3 N + 2 m,) or
        a batch (..., B)."""
        rest = theta.shape[1:]
        r, f = 10 + 2 * N, 10 + 3 * N
        return cls(
            theta[:6].reshape(2, 3, *rest),
            theta[6:8],
            theta[8:10],
            theta[10:r].reshape(2, N, *rest),
            theta[r:f],
            theta[f : f + 2 * m].reshape(2, m, *rest),
        )


def theta_size(N: int, m: int) -> int:
    """Length of the oriented parameter vector."""
    return 10 + 3 * N + 2 * m


@dataclass(frozen=True)
class OrientedContext:
    """What is fixed for one (phase, side, plan end): the straight context with the layout
    of a plan that ends ([`footplan.rest_layout`][slipwalk.mpc.footplan.rest_layout]), the terminal
    support, the yaw weights and which planned footsteps a plan pulls (``track`` mode).
    """

    ctx: Context
    terminal: np.ndarray  # (m + 2,) weights of the terminal constraint's support
    yaw: YawWeights
    steps_left: int | None  # plan footsteps still to land; None: no end in the horizon
    tracked: np.ndarray  # (m,) bool: planned footsteps pulled toward a plan
    half: np.ndarray  # (3,) [m] the box's halves and front (RobotParams.box_halves)
    fixed: bool  # a fixed plan: the footsteps are parameters, not decision variables

    @classmethod
    def create(
        cls, params: MPCParams, phase: int, side: int, steps_left: int | None, planned: bool
    ) -> OrientedContext:
        """planned: a plan is given (its footsteps are pulled in ``track`` mode)."""
        g = params.gait
        lay, terminal = rest_layout(g, phase, steps_left)
        pred = prediction(g.horizon, g.sample_time, params.robot.pendulum_height)
        ctx = Context(params, phase, Side(side), pred, lay, Indexing(g.horizon, g.footsteps))
        m = g.footsteps
        track = planned and params.footstep_plan.mode == "track"
        n_tracked = m if steps_left is None else min(steps_left, m)
        tracked = np.arange(m) < (n_tracked if track else 0)
        half = params.robot.box_halves
        half.setflags(write=False)
        fixed = planned and params.footstep_plan.mode == "fixed"
        yaw = yaw_weights(g, phase, lay, terminal, params.cone.facets)
        return cls(ctx, terminal, yaw, steps_left, tracked, half, fixed)


def _zeros(x: TickInputs, rows: int) -> np.ndarray:
    """(rows,) or (rows, B) zeros, matching the batch of ``x``."""
    return np.zeros((rows, *np.shape(x.mu)[1:]))


def _bound(values: np.ndarray, x: TickInputs) -> np.ndarray:
    """``values`` (r,) broadcast to (r,) or (r, B), matching the batch of ``x``."""
    v = np.asarray(values, dtype=float)
    batch = np.shape(x.mu)[1:]
    return v.reshape(len(v), *(1,) * len(batch)) + np.zeros((len(v), *batch))


def sample_velocity(ctx: Context, x: TickInputs, axis: int) -> Affine:
    """``C' - reference`` at the end of every sample [m/s] (the paper's term)."""
    p = ctx.pred
    return Affine(ctx.on_jerk(axis, p.vu), p.vs @ x.com[axis] - x.reference[axis])


def stride_velocity(ctx: Context, x: TickInputs, axis: int) -> Affine:
    """Mean CoM velocity over the stride ending at each sample minus the command's [m/s]:
    ``(C_i - C_i-2S - D_i) / (2 S T)`` (the start and D folded into ``reference``)."""
    p, g = ctx.pred, ctx.params.gait
    D = 2 * g.step_samples
    N = ctx.idx.N
    Mu, Ms = p.pu.copy(), p.ps.copy()
    for i in range(D, N):  # windows that start at a predicted sample (N > 2 S only)
        Mu[i] -= p.pu[i - D]
        Ms[i] -= p.ps[i - D]
    k = 1.0 / (D * g.sample_time)
    return Affine(k * ctx.on_jerk(axis, Mu), k * (Ms @ x.com[axis] - x.reference[axis]))


def stride_weight(N: int, D: int) -> float:
    """[-] what beta is multiplied by on the stride cost, so that it prices a velocity
    deficit the plan can change as the per-sample cost does: ``N / sum_i s_i²``, with
    ``s_i = min(i, D) / D`` the share of window ``i`` (of ``D = 2 S`` samples) that lies
    in the horizon (N samples).

    A deficit ``dv`` on every planned sample costs ``beta/2 N dv²`` per sample, but only
    ``beta/2 sum_i (s_i dv)²`` per stride window, since the part of a window already
    walked is fixed: 4.5 instead of 12 with the paper's N = 2 S = 12. Unscaled, the
    plan saw a third of the price and gave the velocity away to the other terms first:
    with gamma = 100, delta = 1 a 0.1 m/s sideways command was walked at 0.052 m/s with
    N = 12 and at 0.077 with N = 48, where windows in the past weigh little; scaled
    (2.66 at N = 12, 1.19 at N = 48) at 0.074 and 0.081.
    """
    return N / sum((min(i, D) / D) ** 2 for i in range(1, N + 1))


def cost_terms(octx: OrientedContext, x: TickInputs) -> Iterator[tuple[float, Affine]]:
    """Every weighted cost term over both axes; zero weights skipped. The paper's terms
    ([`slipwalk.mpc.costs`][slipwalk.mpc.costs]) with a velocity reference per sample (or per
    stride) and the pull of a plan (``track``)."""
    ctx = octx.ctx
    params = ctx.params
    w = params.weights
    N, m = ctx.idx.N, ctx.idx.m
    velocity, beta = sample_velocity, w.beta
    if params.velocity_tracking == "stride":
        velocity = stride_velocity
        beta = w.beta * stride_weight(N, 2 * params.gait.step_samples)
    k = ctx.rcof_scale()
    tracked = octx.tracked
    for axis in (0, 1):
        if beta > 0:
            yield beta, velocity(ctx, x, axis)
        if w.gamma > 0:
            yield w.gamma, ctx.zmp_offset(x, axis)  # type: ignore[arg-type]
        if w.delta > 0:
            a = ctx.acceleration(x, axis)  # type: ignore[arg-type]
            yield w.delta, Affine(k * a.M, k * a.e)
        yield w.alpha, Affine(ctx.on_jerk(axis, np.eye(N)), _zeros(x, N))
        yield w.footstep, Affine(ctx.on_foot(axis, np.eye(m)), _zeros(x, m) - x.stance[axis])
        if tracked.any():
            sel = np.eye(m)[tracked]
            yield (
                params.footstep_plan.weight,
                Affine(ctx.on_foot(axis, sel), -x.plan[axis][tracked]),
            )
        if axis == 0 and params.velocity_tracking == "stride" and STRIDE_EVEN > 0 and m > 1:
            yield STRIDE_EVEN * w.beta, even_steps(ctx, x)


# [1/m^2] per unit beta, "stride" mode: a stride window holds the mean of two steps, not
# how they share it. Without this term circle-grippy limped (steps of 0.6 and 0.35 m,
# 0.47 m apart at (0.5, 0.1, 0.2)); at 0.1 the steps differ by 0.14 m at most, tracking
# unchanged. Larger weights extrapolate the steps' growth: from 0.15 on, a start to
# 0.9 m/s drove the steps to their bound and the CoM past its feet.
STRIDE_EVEN = 0.1


def even_steps(ctx: Context, x: TickInputs) -> Affine:
    """The second difference of the step lengths along the stance foot, (1,) [m]:
    ``s_2 - 2 s_1 + s_0`` with ``s_j = (F_j - F_j-1)_x`` in the QP's frame (the stance
    foot's; ``F_0`` the stance, ``F_-1`` the previous foot). A stride window holds the mean
    of two steps only, so a long and a short step (a limp) cost nothing; this term does
    not mind steps that grow or shrink steadily, only alternation."""
    m = ctx.idx.m
    row = np.zeros((1, m))
    row[0, :2] = (-3.0, 1.0)  # F_1, F_2
    e = _zeros(x, 1)
    e[0] = e[0] + 3 * x.stance[0] - x.previous[0]
    return Affine(ctx.on_foot(0, row), e)


@dataclass(frozen=True)
class Family:
    """Constraint rows on the projections of one world vector ``(X u + e_x, Y u + e_y)``.

    normals: unit normals ``(a, b)`` in the frame of each row's foot, one block each (with
    its name and bounds). angle: which yaw the rows take, ``"support"``, ``"reach"``,
    ``"friction"`` or ``"terminal"``; scaled: the bounds scale with the box (ZMP, terminal).
    """

    X: Affine
    Y: Affine
    normals: tuple[tuple[float, float], ...]
    names: tuple[str, ...]
    lo: tuple[np.ndarray, ...]
    hi: tuple[np.ndarray, ...]
    angle: str
    scaled: bool


def _terminal_support(octx: OrientedContext, x: TickInputs, axis: int) -> Affine:
    """DCM ``c + c'/omega`` at the horizon end minus the centre of the terminal support."""
    ctx = octx.ctx
    p, w = ctx.pred, octx.terminal
    omega = ctx.params.robot.omega
    M = ctx.on_jerk(axis, p.pu[-1:] + p.vu[-1:] / omega) - ctx.on_foot(axis, w[None, 2:])
    known = w[0] * x.previous[axis] + w[1] * x.stance[axis]
    e = np.asarray((p.ps[-1] + p.vs[-1] / omega) @ x.com[axis] - known)
    return Affine(M, e[None])


def families(octx: OrientedContext, x: TickInputs) -> Iterator[Family]:
    """Every constraint family, in the order of
    [`constraints.blocks`][slipwalk.mpc.constraints.blocks]."""
    ctx = octx.ctx
    params = ctx.params
    r, g, m = params.robot, params.gait, ctx.idx.m
    axes = ((1.0, 0.0), (0.0, 1.0))
    lo, hi = r.zmp_bounds
    N = ctx.idx.N
    zlo = tuple(_bound(np.full(N, lo[a]), x) for a in (0, 1))
    zhi = tuple(_bound(np.full(N, hi[a]), x) for a in (0, 1))
    yield Family(
        ctx.zmp_offset(x, 0),  # type: ignore[arg-type]
        ctx.zmp_offset(x, 1),  # type: ignore[arg-type]
        axes, ("zmp_x", "zmp_y"), zlo, zhi, "support", True,
    )  # fmt: skip
    D = np.eye(m) - np.eye(m, k=-1)
    first = np.zeros(m)
    first[0] = 1.0
    steps = [Affine(ctx.on_foot(a, D), np.multiply.outer(first, -x.stance[a])) for a in (0, 1)]
    s = ctx.foot_sides()
    lat_lo = _bound(np.where(s > 0, g.min_step_width, -g.max_step_width), x)
    lat_hi = _bound(np.where(s > 0, g.max_step_width, -g.min_step_width), x)
    length = _bound(np.full(m, g.max_step_length), x)
    yield Family(
        steps[0], steps[1], axes, ("step_x", "step_y"),
        (-length, lat_lo), (length, lat_hi), "reach", False,
    )  # fmt: skip
    if params.friction_constraints:
        cone = params.cone
        bound = GRAVITY * cone.inner_factor * params.planned_friction * x.mu
        k = len(cone.normals)
        names = ("friction_x", "friction_y") if cone.kind == "pyramid" else tuple(
            f"friction_{i}" for i in range(k)
        )  # fmt: skip
        yield Family(
            ctx.acceleration(x, 0),  # type: ignore[arg-type]
            ctx.acceleration(x, 1),  # type: ignore[arg-type]
            cone.normals, names, (-bound,) * k, (bound,) * k, "friction", False,
        )  # fmt: skip
    if params.terminal_constraint:
        tlo = tuple(_bound(lo[a : a + 1], x) for a in (0, 1))
        thi = tuple(_bound(hi[a : a + 1], x) for a in (0, 1))
        yield Family(
            _terminal_support(octx, x, 0), _terminal_support(octx, x, 1),
            axes, ("terminal_x", "terminal_y"), tlo, thi, "terminal", True,
        )  # fmt: skip


@dataclass(frozen=True)
class Pieces:
    """The QP of a tick before its rows are turned: ``A = diag(c) P + diag(s) Q``,
    ``lb = lo scale - (c e_P + s e_Q)`` and likewise ``ub``, with ``c, s`` the cosine
    and sine of each row's yaw ``phi[index]`` and ``scale = scale[index]``
    ([`Orientation`][slipwalk.mpc.orientation.Orientation]).

    H (n, n), g (n,), P and Q (k, n), e_P, e_Q, lo, hi (k,) (or (., B) when probed);
    index: (k,) row -> entry of the tick's angle vector.
    """

    H: np.ndarray
    g: np.ndarray
    P: np.ndarray
    Q: np.ndarray
    e_p: np.ndarray
    e_q: np.ndarray
    lo: np.ndarray
    hi: np.ndarray
    index: np.ndarray
    blocks: tuple[RowBlock, ...]


def _angle_index(fam: Family, rows: int, N: int, m: int, world_friction: bool) -> np.ndarray:
    """(rows,) where the rows of ``fam`` read their yaw (and scale) in
    `Orientation.phi` ``[support (N), reach (m), terminal, friction (N), world]``."""
    if fam.angle == "friction" and world_friction:
        return np.full(rows, 2 * N + m + 1)
    start = {"support": 0, "reach": N, "terminal": N + m, "friction": N + m + 1}[fam.angle]
    return start + np.arange(rows)


def pieces(octx: OrientedContext, x: TickInputs) -> Pieces:
    """The [`Pieces`][slipwalk.mpc.oriented.Pieces] of a tick, assembled from the terms (the
    reference path)."""
    ctx = octx.ctx
    n = ctx.idx.n
    H = np.zeros((n, n))
    g: Any = 0.0
    for w, t in cost_terms(octx, x):
        H += w * t.M.T @ t.M
        g = g + w * t.M.T @ t.e
    N, m = ctx.idx.N, ctx.idx.m
    world = ctx.params.cone.orientation == "world"
    P, Q, e_p, e_q, lo, hi, index, blocks = [], [], [], [], [], [], [], []
    start = 0
    for fam in families(octx, x):
        rows = fam.X.M.shape[0]
        for (a, b), name, low, high in zip(fam.normals, fam.names, fam.lo, fam.hi, strict=True):
            P.append(a * fam.X.M + b * fam.Y.M)
            Q.append(-b * fam.X.M + a * fam.Y.M)
            e_p.append(a * fam.X.e + b * fam.Y.e)
            e_q.append(-b * fam.X.e + a * fam.Y.e)
            lo.append(low)
            hi.append(high)
            index.append(_angle_index(fam, rows, N, m, world))
            blocks.append(RowBlock(name, start, start + rows))
            start += rows
    return Pieces(
        H, g, np.vstack(P), np.vstack(Q), np.concatenate(e_p), np.concatenate(e_q),
        np.concatenate(lo), np.concatenate(hi), np.concatenate(index), tuple(blocks),
    )  # fmt: skip


SAME_ANGLE = 1e-12  # [rad] rows whose yaws moved less are reused (rounding of yaw differences)
# Folding costs about as much as four unfolded ticks: it pays for rows that keep serving
# (a steady turn), not for those of a plan's changing yaws (a few ticks each).
FOLD_AFTER = 4


@dataclass(frozen=True)
class Turned:
    """The rows of one set of yaws: phi (K,) the tick's angle vector, c and s (k,) the
    cosine and sine of each row's yaw, A (k, n) the turned rows. A tick whose angles are
    those of the last one of its key reuses them (walking straight at a heading)."""

    phi: np.ndarray
    c: np.ndarray
    s: np.ndarray
    A: np.ndarray


def turned_rows(P: np.ndarray, Q: np.ndarray, index: np.ndarray, phi: np.ndarray) -> Turned:
    """``A = diag(c) P + diag(s) Q`` for the angle vector ``phi``."""
    c, s = np.cos(phi)[index], np.sin(phi)[index]
    return Turned(phi, c, s, c[:, None] * P + s[:, None] * Q)


def turn(
    H: np.ndarray,
    g: np.ndarray,
    rows: Turned,
    e_p: np.ndarray,
    e_q: np.ndarray,
    lo: np.ndarray,
    hi: np.ndarray,
    scale: np.ndarray,
    blocks: tuple[RowBlock, ...],
) -> QP:
    """The QP with every row turned into its foot's frame (the formula of
    [`Pieces`][slipwalk.mpc.oriented.Pieces]; ``scale`` (k,) the box scale of each row)."""
    e = rows.c * e_p + rows.s * e_q
    return QP(H, g, rows.A, lo * scale - e, hi * scale - e, blocks)


def build(octx: OrientedContext, x: TickInputs, o: Orientation) -> QP:
    """The oriented QP of one tick from the terms (the plain reference path); ``x`` in
    the frame of the stance foot (`Orientation.frame`), as the QP is."""
    p = pieces(octx, x)
    rows = turned_rows(p.P, p.Q, p.index, o.phi)
    return turn(p.H, p.g, rows, p.e_p, p.e_q, p.lo, p.hi, o.scale[p.index], p.blocks)


@dataclass(frozen=True)
class FixedFeet:
    """A ``fixed`` plan's QP over the jerks alone: the footsteps are parameters (the
    plan's, in ``theta``), the rows about the footsteps only (reach: checked on the plan
    before) dropped, the others shifted by the footsteps' values.

    jerks: (2 N,) columns of u kept; feet: (2 m,) columns removed (``[F_x, F_y]``, the
    order of the plan in ``theta``, from ``plan``); rows: rows of A kept; H (2 N, 2 N) and
    H_feet (2 N, 2 m) the Hessian's blocks. S, s0: the oriented map
    ([`OrientedQP`][slipwalk.mpc.oriented.OrientedQP]) of the kept rows,
    ``[g; e_P; e_Q; lo; hi] = S @ theta + s0``, with the footsteps' part of ``g`` and of the
    rows (``H_feet``, ``P_feet``, ``Q_feet`` on the plan's columns) in it: a tick turns and
    evaluates it as any other key's, the footsteps shifting nothing after.
    """

    jerks: np.ndarray
    feet: np.ndarray
    rows: np.ndarray
    H: np.ndarray
    H_feet: np.ndarray
    blocks: tuple[RowBlock, ...]
    plan: int  # where the plan starts in theta
    # the row parts P, Q (`Pieces`) of the kept rows, on the jerks and on the feet
    P: np.ndarray
    Q: np.ndarray
    P_feet: np.ndarray
    Q_feet: np.ndarray
    S: np.ndarray  # the kept rows' oriented map, with the plan's columns folded in
    s0: np.ndarray

    @classmethod
    def of(
        cls,
        H: np.ndarray,
        P: np.ndarray,
        Q: np.ndarray,
        blocks: tuple[RowBlock, ...],
        N: int,
        m: int,
        S: np.ndarray,
        s0: np.ndarray,
    ) -> FixedFeet:
        n = H.shape[0]
        feet = np.concatenate([np.arange(N, N + m), np.arange(2 * N + m, n)])
        jerks = np.setdiff1d(np.arange(n), feet)
        rows, kept, start = [], [], 0
        for b in blocks:
            if b.name.startswith("step_"):
                continue
            rows.append(np.arange(b.start, b.stop))
            kept.append(RowBlock(b.name, start, start + b.stop - b.start))
            start += b.stop - b.start
        r = np.concatenate(rows)

        def block(M: np.ndarray, i: np.ndarray, j: np.ndarray) -> np.ndarray:
            out = np.ascontiguousarray(M[np.ix_(i, j)])
            out.setflags(write=False)
            return out

        for a in (jerks, feet, r):
            a.setflags(write=False)
        H_feet, P_feet, Q_feet = block(H, jerks, feet), block(P, r, feet), block(Q, r, feet)
        k, plan = P.shape[0], 10 + 3 * N
        pick = np.concatenate([jerks] + [n + j * k + r for j in range(4)])
        Sf = S[pick]
        cols = slice(plan, plan + len(feet))
        Sf[: len(jerks), cols] += H_feet
        Sf[len(jerks) : len(jerks) + len(r), cols] += P_feet
        Sf[len(jerks) + len(r) : len(jerks) + 2 * len(r), cols] += Q_feet
        Sf, sf0 = np.ascontiguousarray(Sf), s0[pick]
        for a in (Sf, sf0):
            a.setflags(write=False)
        return cls(
            jerks, feet, r, block(H, jerks, jerks), H_feet, tuple(kept), plan,
            block(P, r, jerks), block(Q, r, jerks), P_feet, Q_feet, Sf, sf0,
        )  # fmt: skip

    def expand(self, x: np.ndarray, theta: np.ndarray, n: int) -> np.ndarray:
        """The whole decision vector (n,) from the jerks ``x`` and the plan in ``theta``."""
        u = np.empty(n)
        u[self.jerks] = x
        u[self.feet] = theta[self.plan : self.plan + len(self.feet)]
        return u


class TurnedMap:
    """The rows of one key for one set of yaws, and once they repeat, the whole tick as
    one map ``[g; lb; ub] = S @ theta + s0`` (as on the straight path).

    phi, scale: the yaws and box scales ([`Orientation`][slipwalk.mpc.orientation.Orientation]) it
    is for; c, s, sc: (k,) each row's cosine, sine and box scale; A: the turned rows (a ``fixed``
    plan's kept rows, over the jerks alone); uses: ticks it served; S, s0: the folded map, None
    until it served `FOLD_AFTER` ticks ([`OrientedQP.qp`][slipwalk.mpc.oriented.OrientedQP.qp]).
    """

    __slots__ = ("phi", "scale", "c", "s", "sc", "A", "uses", "S", "s0")

    def __init__(self, phi, scale, c, s, sc, A) -> None:
        self.phi, self.scale, self.c, self.s, self.sc = phi, scale, c, s, sc
        self.A = A
        self.uses = 1
        self.S: np.ndarray | None = None
        self.s0: np.ndarray | None = None

    def same(self, o: Orientation) -> bool:
        """Whether ``o`` turns the rows as this map does (within `SAME_ANGLE`)."""
        if o.phi is self.phi and o.scale is self.scale:  # a memo's (rows.of_command)
            return True
        if np.abs(o.phi - self.phi).max() > SAME_ANGLE:
            return False
        return o.scale is self.scale or np.abs(o.scale - self.scale).max() <= SAME_ANGLE


@dataclass(frozen=True)
class OrientedQP:
    """The oriented QP of one (phase, side, plan end) as a function of the tick.

    ``[g; e_P; e_Q; lo; hi] = S @ theta + s0`` (S (n + 4k, p)); H, P, Q constant. A tick
    turns the rows ([`TurnedMap`][slipwalk.mpc.oriented.TurnedMap]); when a key's yaws repeat (a
    steady turn), the turn is folded into one map of ``theta`` to ``[g; lb; ub]``, so such a tick
    costs one product, as on the straight path. fixed: the reduction of a ``fixed`` plan.
    """

    H: np.ndarray
    P: np.ndarray
    Q: np.ndarray
    S: np.ndarray
    s0: np.ndarray
    index: np.ndarray
    blocks: tuple[RowBlock, ...]
    fixed: FixedFeet | None = None

    @classmethod
    def probe(cls, octx: OrientedContext) -> OrientedQP:
        """Evaluate [`pieces`][slipwalk.mpc.oriented.pieces] on the batch ``[0, e_1, ..., e_p]`` in
        one pass."""
        N, m = octx.ctx.idx.N, octx.ctx.idx.m
        p = theta_size(N, m)
        batch = pieces(octx, TickInputs.from_theta(np.hstack([np.zeros((p, 1)), np.eye(p)]), N, m))
        data = np.vstack([batch.g, batch.e_p, batch.e_q, batch.lo, batch.hi])
        if not np.all(np.isfinite(data)):
            raise AssertionError("the parametric form needs finite bounds")
        s0 = data[:, 0].copy()
        S = np.ascontiguousarray(data[:, 1:] - s0[:, None])
        for a in (batch.H, batch.P, batch.Q, S, s0, batch.index):
            a.setflags(write=False)
        fixed = None
        if octx.fixed:
            fixed = FixedFeet.of(batch.H, batch.P, batch.Q, batch.blocks, N, m, S, s0)
        return cls(batch.H, batch.P, batch.Q, S, s0, batch.index, batch.blocks, fixed)

    @property
    def n(self) -> int:
        """Number of decision variables (footsteps included)."""
        return self.H.shape[0]

    def rows(self, o: Orientation) -> TurnedMap:
        """The rows turned by the yaws ``o`` (a ``fixed`` plan's kept rows)."""
        f = self.fixed
        sc = o.scale[self.index]
        if f is None:
            t = turned_rows(self.P, self.Q, self.index, o.phi)
            return TurnedMap(o.phi, o.scale, t.c, t.s, sc, t.A)
        index = self.index[f.rows]
        t = turned_rows(f.P, f.Q, index, o.phi)
        return TurnedMap(o.phi, o.scale, t.c, t.s, sc[f.rows], t.A)

    def _map(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, int, int]:
        """The map ``[g; e_P; e_Q; lo; hi] = S @ theta + s0`` of the rows a tick turns (a
        ``fixed`` plan's: its own), H, and its numbers of variables and rows."""
        f = self.fixed
        if f is None:
            return self.S, self.s0, self.H, self.n, self.P.shape[0]
        return f.S, f.s0, f.H, len(f.jerks), len(f.rows)

    def fold(self, t: TurnedMap) -> None:
        """Fill ``t.S, t.s0``: the map of ``theta`` to the tick's ``[g; lb; ub]``."""
        S, s0, _, n, k = self._map()
        c, s, sc = t.c[:, None], t.s[:, None], t.sc[:, None]
        E = c * S[n : n + k] + s * S[n + k : n + 2 * k]
        e0 = t.c * s0[n : n + k] + t.s * s0[n + k : n + 2 * k]
        lo, hi = slice(n + 2 * k, n + 3 * k), slice(n + 3 * k, n + 4 * k)
        G, L, U = S[:n], sc * S[lo] - E, sc * S[hi] - E
        g0, l0, u0 = s0[:n], t.sc * s0[lo] - e0, t.sc * s0[hi] - e0
        t.S = np.ascontiguousarray(np.vstack([G, L, U]))
        t.s0 = np.concatenate([g0, l0, u0])

    def qp(
        self, theta: np.ndarray, o: Orientation, last: TurnedMap | None = None
    ) -> tuple[QP, TurnedMap]:
        """The QP of the tick ``theta`` whose yaws are ``o`` (over the jerks alone for a
        ``fixed`` plan), and its rows; ``last``: the key's rows of its previous tick,
        reused (and folded, once they served `FOLD_AFTER` ticks) if the yaws are the same
        (what [`rows.turned`][slipwalk.mpc.rows.turned] decides for a controller's key)."""
        t, _ = self.turned(o, last)
        return self.evaluate(theta, t), t

    def turned(
        self, o: Orientation, last: TurnedMap | None = None, fold_after: int = FOLD_AFTER
    ) -> tuple[TurnedMap, bool]:
        """The rows turned by ``o``, and whether they are new: ``last`` when its yaws are
        the same (within `SAME_ANGLE`), folded once it served ``fold_after`` ticks."""
        if last is not None and last.same(o):
            last.uses += 1
            if last.S is None and last.uses > fold_after:
                self.fold(last)
            return last, False
        return self.rows(o), True

    def evaluate(self, theta: np.ndarray, t: TurnedMap) -> QP:
        """The QP of the tick ``theta`` on the rows ``t``: one product with the folded map
        when ``t`` has one, else ``S @ theta`` turned row by row."""
        f = self.fixed
        blocks = self.blocks if f is None else f.blocks
        if t.S is not None:
            H = self.H if f is None else f.H
            r = t.S @ theta
            r += cast(np.ndarray, t.s0)
            n, k = H.shape[0], t.A.shape[0]
            return QP(H, r[:n], t.A, r[n : n + k], r[n + k :], blocks)
        S, s0, H, n, k = self._map()
        r = S @ theta
        r += s0
        e = t.c * r[n : n + k] + t.s * r[n + k : n + 2 * k]
        g, lb, ub = r[:n], t.sc * r[n + 2 * k : n + 3 * k] - e, t.sc * r[n + 3 * k :] - e
        return QP(H, g, t.A, lb, ub, blocks)


__all__ = [
    "Family",
    "FixedFeet",
    "OrientedContext",
    "OrientedQP",
    "Pieces",
    "TickInputs",
    "Turned",
    "TurnedMap",
    "build",
    "cost_terms",
    "families",
    "pieces",
    "theta_size",
    "stride_weight",
    "turn",
    "turned_rows",
]
