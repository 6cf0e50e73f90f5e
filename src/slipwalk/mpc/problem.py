"""Stage 4 of a tick: the QP, from the tick's parameters.

The parameters are the CoM state, the feet, the references and the friction, in the frame
of the stance foot. The references: the command in the robot's heading frame, per sample
(turned by each sample's heading) or per stride ([`tracking`][slipwalk.mpc.tracking]: the
windows reach into the CoM's last stride, which its memory keeps), or a footstep plan's
feet's midpoints ([`footplan.plan_velocity`][slipwalk.mpc.footplan.plan_velocity]). The QP's
gradient and bounds are one affine map of them:

* zero yaws, per-sample reference: the key's own parametric QP of the compact parameters
  ``[com, stance, previous, command, mu]`` (the paper's; the command is every sample's
  reference);
* turned feet, per-sample reference: the same compact map once the key's rows repeat (the
  turn folded in, the reference through the headings: a steady turn costs one product, as
  walking straight does), the oriented map before;
* per-stride reference or a plan: the oriented map of the whole parameter vector
  ([`oriented.TickInputs`][slipwalk.mpc.oriented.TickInputs]), folded once its rows repeat.
"""

from __future__ import annotations

import math
from typing import cast

import numpy as np

from ..params import GaitParams
from . import footplan
from .horizon import Entry
from .orientation import Orientation
from .oriented import OrientedQP, TurnedMap
from .qp import BLOCKWISE_ABOVE, QP, ParametricQP
from .rows import TurnMemo
from .tracking import StrideMemory, turned

_XY = np.array([0, 1, 2, 6, 8, 3, 4, 5, 7, 9])  # the x entries of theta[:10], then the y
_ZERO2 = np.zeros(2)
_ZERO2.setflags(write=False)


class TickQP:
    """The QP of one tick and what the plan needs of it.

    qp: the QP solved (in the stance foot's frame; over the jerks alone for a ``fixed``
    plan). theta: what it was evaluated at (the compact or the whole parameter vector).
    base: (12 + N,) the compact parameters in the world (what `Plan.theta` reports).
    rotation: (2, 2) world -> stance frame, None when the stance yaw is 0. displacement and
    heading_velocity: (2,) the reference of the sample about to be executed (stride memory:
    [`StrideMemory.executed`][slipwalk.mpc.tracking.StrideMemory.executed]). mode: ``"zero"``,
    ``"compact"`` or ``"full"`` (the module docstring).
    """

    __slots__ = ("qp", "theta", "base", "rotation", "displacement", "heading_velocity", "mode",
                 "entry", "rows", "compact", "N")  # fmt: skip

    def __init__(self, qp, theta, base, rotation, mode, entry, rows=None, compact=None) -> None:
        self.qp, self.theta, self.base, self.rotation, self.mode = qp, theta, base, rotation, mode
        self.entry, self.rows, self.compact = entry, rows, compact
        self.displacement = self.heading_velocity = _ZERO2
        self.N = len(base) - 12

    def with_mu(self, mu: np.ndarray) -> QP:
        """The QP again with the friction ``mu`` (N,) (a floor's re-solve)."""
        N = self.N
        self.base[12:] = mu
        if self.mode == "zero":
            self.qp = cast(ParametricQP, self.entry.zero).qp(self.base)
        elif self.mode == "compact":
            self.theta[12:] = mu
            self.qp = self.compact.qp(self.theta)
        else:
            self.theta[10 + 2 * N : 10 + 3 * N] = mu
            self.qp = self.entry.oriented().evaluate(self.theta, self.rows)
        return self.qp

    def to_world(self, u: np.ndarray) -> np.ndarray:
        """The decision vector ``[J_x, F_x, J_y, F_y]`` (2 (N + m),) from the stance frame
        to the world."""
        return to_world(u, self.rotation)


def to_world(u: np.ndarray, R: np.ndarray | None) -> np.ndarray:
    """The decision vector ``[J_x, F_x, J_y, F_y]`` (2 (N + m),) from the stance frame of
    ``R`` (world -> stance, None: the world's) to the world."""
    return u if R is None else (R.T @ u.reshape(2, -1)).reshape(-1)


def rotation(frame: float) -> np.ndarray | None:
    """(2, 2) world -> the frame at yaw ``frame`` [rad]; None at 0."""
    if frame == 0.0:
        return None
    c, s = math.cos(frame), math.sin(frame)
    return np.array([[c, s], [-s, c]])


def zero(entry: Entry, base: np.ndarray) -> TickQP:
    """A tick with zero yaws and a per-sample reference: the key's own QP of the compact
    parameters ``base`` (12 + N,)."""
    assert entry.zero is not None  # a command key's
    return TickQP(entry.zero.qp(base), base, base, None, "zero", entry)


def _turned_state(base: np.ndarray, R: np.ndarray | None, out: np.ndarray) -> None:
    """``out[:10]``: ``base[:10]`` (com, stance, previous) in the stance frame."""
    if R is None:
        out[:10] = base[:10]
    else:  # [c_x (3), c_y (3), stance, previous] as (2, 5) rows x and y, turned at once
        out[_XY] = (R @ base[_XY].reshape(2, 5)).ravel()


def turner(R: np.ndarray) -> np.ndarray:
    """(10, 10) ``R`` on each (x, y) pair of ``[com (6), stance, previous]``."""
    c, s = R[0, 0], R[0, 1]
    out = np.zeros((10, 10))
    for i, j in ((0, 3), (1, 4), (2, 5), (6, 7), (8, 9)):
        out[i, i] = out[j, j] = c
        out[i, j], out[j, i] = s, -s
    return out


class _Folded:
    """Folded rows ``t`` as one affine map of a tick's compact parameters ``p``:
    ``[g; lb; ub] = S p + s0`` (``p`` kept in ``self.p``, filled by the subclass's ``of``)."""

    __slots__ = ("rows", "S", "s0", "H", "A", "blocks", "n", "k", "blockwise", "p")

    def __init__(
        self, oqp: OrientedQP, t: TurnedMap, S: np.ndarray, s0: np.ndarray, size: int
    ) -> None:
        f = oqp.fixed
        self.H, self.blocks = (oqp.H, oqp.blocks) if f is None else (f.H, f.blocks)
        self.rows, self.S, self.s0, self.A = t, S, s0, t.A
        self.n, self.k = self.H.shape[0], t.A.shape[0]
        self.blockwise = t.A.size > BLOCKWISE_ABOVE
        self.p = np.empty(size)

    def qp(self, p: np.ndarray) -> QP:
        r = self.S @ p
        r += self.s0
        n, k = self.n, self.k
        return QP(self.H, r[:n], self.A, r[n : n + k], r[n + k :], self.blocks, self.blockwise)


class Compact(_Folded):
    """Folded rows ``t`` as one map of the compact parameters ``[com, stance, previous,
    command, mu]`` in the stance frame: the reference of a command ``v`` in the heading
    frame is ``R(heading_i) v`` at each sample, folded in."""

    __slots__ = ()

    def __init__(self, oqp: OrientedQP, t: TurnedMap, heading: np.ndarray) -> None:
        S = t.S
        assert S is not None and t.s0 is not None
        N = len(heading)
        C = np.empty((S.shape[0], 12 + N))
        C[:, :10] = S[:, :10]
        Sx, Sy = S[:, 10 : 10 + N], S[:, 10 + N : 10 + 2 * N]
        ch, sh = np.cos(heading), np.sin(heading)
        C[:, 10] = Sx @ ch + Sy @ sh
        C[:, 11] = Sy @ ch - Sx @ sh
        C[:, 12:] = S[:, 10 + 2 * N : 10 + 3 * N]
        super().__init__(oqp, t, np.ascontiguousarray(C), t.s0, 12 + N)

    def of(self, base: np.ndarray, turn: np.ndarray | None) -> QP:
        """The QP of the compact parameters ``base`` (world), their state turned into the
        stance frame by ``turn`` ([`turner`][slipwalk.mpc.problem.turner]; None: the same
        frame)."""
        p = self.p
        if turn is None:
            p[:10] = base[:10]
        else:
            np.matmul(turn, base[:10], out=p[:10])
        p[10:] = base[10:]
        return self.qp(p)


class StrideCompact(_Folded):
    """Folded rows ``t`` of a steady stride command as one map of ``[com, stance, previous,
    the windows' starts (2 N), mu]`` in the stance frame: the reference ``R starts + ahead``
    with the samples' summed displacements ``ahead`` (2, N) [m] (stance frame) folded in."""

    __slots__ = ("starts", "local0", "disp", "step")

    def __init__(self, oqp: OrientedQP, t: TurnedMap, step: tuple[np.ndarray, np.ndarray]) -> None:
        local0, ahead = step
        self.step = step  # what it folded in (the memo's steady displacements)
        S = t.S
        assert S is not None and t.s0 is not None
        N = ahead.shape[1]
        s0 = t.s0 + S[:, 10 : 10 + 2 * N] @ ahead.ravel()
        super().__init__(oqp, t, np.ascontiguousarray(S[:, : 10 + 3 * N]), s0, 10 + 3 * N)
        self.starts = self.p[10 : 10 + 2 * N].reshape(2, N)
        self.local0 = local0
        self.disp: tuple[float, np.ndarray] | None = None  # (stance yaw, displacement in the world)

    def of(
        self, base: np.ndarray, turn: np.ndarray | None, R: np.ndarray | None, starts: np.ndarray
    ) -> QP:
        """The QP of the compact parameters ``base`` (world) and the windows' ``starts``
        (2, N) [m] (world), turned into the stance frame (``turn``, ``R``; None: the same
        frame)."""
        p = self.p
        if turn is None or R is None:
            p[:10] = base[:10]
            self.starts[:] = starts
        else:
            np.matmul(turn, base[:10], out=p[:10])
            np.matmul(R, starts, out=self.starts)
        p[10 + self.starts.size :] = base[12:]
        return self.qp(p)

    def displacement(self, frame: float, R: np.ndarray | None) -> np.ndarray:
        """(2,) [m] the executed sample's reference displacement in the world."""
        d = self.disp
        if d is None or d[0] != frame:
            d = self.disp = (frame, self.local0 if R is None else R.T @ self.local0)
        return d[1]


def command(
    entry: Entry, memo: TurnMemo, t: TurnedMap, base: np.ndarray, R: np.ndarray | None,
    turn: np.ndarray | None, stride: StrideMemory | None, sample_time: float,
) -> TickQP:  # fmt: skip
    """A command tick whose feet turn (or that tracks per stride): its parameters in the
    stance frame (``R`` world -> stance, ``turn`` its [`turner`][slipwalk.mpc.problem.turner];
    None: the same frame) and its QP on the rows ``t`` decided from ``memo``."""
    o = memo.orientation
    if stride is None and t.S is not None:  # the compact map of the folded rows
        c = memo.compact
        if c is None or c.rows is not t:
            c = memo.compact = Compact(entry.oriented(), t, o.heading_end)
        qp = c.of(base, turn)
        return TickQP(qp, c.p, base, R, "compact", entry, t, c)
    oqp = entry.oriented()
    N = len(o.heading_end)
    theta = np.empty(oqp.S.shape[1])
    ref = theta[10 : 10 + 2 * N].reshape(2, N)
    disp = heading_v = _ZERO2
    v = (float(base[10]), float(base[11]))
    if stride is not None:
        ramp, steady = stride.ramp(v, memo.d, N)
        heading_v = ramp[:, 0]
        if steady and memo.step is not None and memo.v == v:
            local0, ahead = memo.step
        else:  # the samples' displacements in the stance frame, and their sums
            local = sample_time * turned(o.heading_mid, ramp)
            local0, ahead = local[:, 0].copy(), np.cumsum(local, axis=1)
            if steady:
                memo.step, memo.v = (local0, ahead), v
        disp = local0 if R is None else R.T @ local0
        ref[:] = stride.reference_in(base[[0, 3]], ahead, R)
    elif memo.reference is not None and memo.v == v:
        ref[:] = memo.reference
    else:  # the heading relative to the stance foot: already in the QP's frame
        ref[:] = turned(o.heading_end, np.asarray(v))
        memo.reference, memo.v = ref.copy(), v
    theta[10 + 3 * N :] = 0.0
    _turned_state(base, R, theta)
    theta[10 + 2 * N : 10 + 3 * N] = base[12:]
    tq = TickQP(oqp.evaluate(theta, t), theta, base, R, "full", entry, t)
    tq.displacement, tq.heading_velocity = disp, heading_v
    return tq


class PlanFrame:
    """A footstep plan's window seen from one step's stance foot (it is the same for every
    tick of the step, so what follows from it alone is derived once, here): the window's
    feet and the plan's part of the parameters in the stance frame, the yaws relative to
    the stance foot, the reference velocity of every sample of the step
    ([`footplan.plan_velocity`][slipwalk.mpc.footplan.plan_velocity], (2, S + N - 1)), and the
    step's parameter vector, whose plan part is set here and the rest by each tick."""

    __slots__ = ("key", "win", "R", "feet", "plan", "rel", "velocity", "theta")

    def __init__(
        self, key, win: footplan.PlanWindow, R: np.ndarray | None, gait: GaitParams
    ) -> None:
        self.key, self.win, self.R = key, win, R
        self.feet = win.feet if R is None else win.feet @ R.T  # (m + 4, 2)
        m, N = gait.footsteps, gait.horizon
        self.plan = self.feet[2 : 2 + m].T.ravel()
        self.rel = win.yaws - win.yaws[1]
        self.velocity = footplan.plan_velocity(self.feet, N, gait.step_samples, gait.sample_time).T
        self.theta = np.empty(10 + 3 * N + 2 * m)
        self.theta[10 + 3 * N :] = self.plan


def plan(
    entry: Entry, o: Orientation, t: TurnedMap, base: np.ndarray, frame: PlanFrame,
    phase: int, stride: StrideMemory | None, sample_time: float,
) -> TickQP:  # fmt: skip
    """A footstep plan's tick: the reference of the plan's feet's midpoints (per sample or
    per stride), the plan's footsteps (pulled toward, or the ones landed), its QP."""
    oqp = entry.oriented()
    N = len(o.heading_end)
    R = frame.R
    theta = frame.theta
    ref = theta[10 : 10 + 2 * N].reshape(2, N)
    velocity = frame.velocity[:, phase : phase + N]  # the stance frame
    disp = _ZERO2
    if stride is not None:
        step = sample_time * velocity
        disp = step[:, 0] if R is None else R.T @ step[:, 0]
        ref[:] = stride.reference_in(base[[0, 3]], np.cumsum(step, axis=1), R)
    else:
        ref[:] = velocity
    _turned_state(base, R, theta)
    theta[10 + 2 * N : 10 + 3 * N] = base[12:]
    tq = TickQP(oqp.evaluate(theta, t), theta, base, R, "full", entry, t)
    tq.displacement = disp
    return tq


__all__ = [
    "Compact",
    "PlanFrame",
    "StrideCompact",
    "TickQP",
    "command",
    "plan",
    "rotation",
    "to_world",
    "turner",
    "zero",
]
