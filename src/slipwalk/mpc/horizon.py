"""Stage 1 of a tick: the layout of the horizon, as a key, and what each key keeps.

Which feet each horizon sample stands on depends on the phase of the step and the stance
side ([`gait.layout`][slipwalk.mpc.gait.layout]), on where a footstep plan ends
([`footplan.rest_layout`][slipwalk.mpc.footplan.rest_layout]) and, with adaptive step timing,
on the candidate timing ([`timing`][slipwalk.mpc.timing]). That is the tick's key. Per key the
QP is prepared on first use and kept ([`Entry`][slipwalk.mpc.horizon.Entry]): the oriented
context, the QP at zero yaws over the compact parameters ``[com, stance, previous, command,
mu]`` (the paper's parametric QP, probed from the oriented terms), the whole oriented QP
(on the first tick whose feet turn), the solver workspace and the rows of its last tick.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

from ..params import MPCParams
from .footplan import variant
from .gait import Side
from .orientation import yaw_weights
from .oriented import OrientedContext, OrientedQP, TickInputs, pieces, theta_size
from .qp import ParametricQP, RowBlock
from .terms import Context
from .timing import CostConstant, Timing


class Entry:
    """What one key keeps.

    octx: its [`OrientedContext`][slipwalk.mpc.oriented.OrientedContext]; zero: its QP at zero
    yaws over the compact parameters (a [`ParametricQP`][slipwalk.mpc.qp.ParametricQP]); the
    whole [`OrientedQP`][slipwalk.mpc.oriented.OrientedQP] from
    [`oriented`][slipwalk.mpc.horizon.Entry.oriented]; workspace: the solver's (its
    factorisation and warm start); last, memo: the rows of its last tick and what decided
    them (the rows stage); constant: a step timing's cost constant.
    """

    __slots__ = ("key", "octx", "zero", "_oriented", "workspace", "last", "memo", "constant")

    def __init__(self, key, octx: OrientedContext, zero: ParametricQP | None) -> None:
        self.key, self.octx, self.zero = key, octx, zero
        self._oriented: OrientedQP | None = None
        self.workspace: Any = None  # a solvers.Workspace
        self.last: Any = None  # rows.turned's TurnedMap, or zero
        self.memo: Any = None  # rows.TurnMemo or rows.PlanMemo
        self.constant: CostConstant | None = None

    @property
    def ctx(self) -> Context:
        return self.octx.ctx

    def oriented(self) -> OrientedQP:
        """The key's whole oriented QP (probed on first use)."""
        if self._oriented is None:
            self._oriented = OrientedQP.probe(self.octx)
        return self._oriented

    def forget(self) -> None:
        """Forget the warm start and the rows (keep the prepared QPs)."""
        self.workspace = self.last = self.memo = None


def zero_qp(octx: OrientedContext) -> ParametricQP:
    """The oriented QP of ``octx`` at zero yaws (``A = P``, ``lb = lo - e_P``), as a map of
    the compact parameters ``[com (6), stance, previous, command (vx, vy), mu (N)]`` (the
    command is every sample's reference): [`oriented.pieces`][slipwalk.mpc.oriented.pieces]
    evaluated on the batch ``[0, e_1, ..., e_p]``."""
    ctx = octx.ctx
    N, m = ctx.idx.N, ctx.idx.m
    p = 12 + N
    E = np.zeros((theta_size(N, m), p))  # compact -> the oriented parameter vector
    E[:10, :10] = np.eye(10)
    E[10 : 10 + N, 10] = E[10 + N : 10 + 2 * N, 11] = 1.0
    E[10 + 2 * N : 10 + 3 * N, 12:] = np.eye(N)
    batch = E @ np.hstack([np.zeros((p, 1)), np.eye(p)])
    pc = pieces(octx, TickInputs.from_theta(batch, N, m))
    data = np.vstack([pc.g, pc.lo - pc.e_p, pc.hi - pc.e_p])
    blocks = []
    for b in pc.blocks:  # the columns each block's rows reach (the blockwise check)
        cols = np.flatnonzero(np.any(pc.P[b.start : b.stop] != 0, axis=0))
        c0, c1 = (int(cols[0]), int(cols[-1]) + 1) if cols.size else (0, 0)
        blocks.append(RowBlock(b.name, b.start, b.stop, c0, c1))
    return ParametricQP.of_data(pc.H, pc.P, data, tuple(blocks))


class Horizon:
    """Every key of one controller's ticks, each prepared on first use."""

    def __init__(self, params: MPCParams) -> None:
        self.params = params
        self.gait = params.gait
        self._entries: dict = {}
        self._shared: dict[tuple[int, int], ParametricQP] = {}  # (phase, side) -> zero QP

    def command(self, phase: int, side: int) -> Entry:
        """The key of a command tick: (phase, side)."""
        key = (phase, side)
        entry = self._entries.get(key)
        return entry if entry is not None else self._command(phase, side)

    def zero(self, phase: int, side: int) -> ParametricQP:
        """The (phase, side) QP at zero yaws."""
        zero = self.command(phase, side).zero
        assert zero is not None  # a command key has one
        return zero

    def _command(self, phase: int, side: int) -> Entry:
        octx = OrientedContext.create(self.params, phase, side, None, False)
        zero = zero_qp(octx)
        twin = self._shared.get((phase, -side))
        # H and A do not depend on the side: both sides share one copy (half the memory,
        # which is what long horizons at fine sample times run out of)
        if twin is not None and np.array_equal(twin.H, zero.H) and np.array_equal(twin.A, zero.A):
            zero = dataclasses.replace(zero, H=twin.H, A=twin.A)
        self._shared[(phase, side)] = zero
        entry = self._entries[(phase, side)] = Entry((phase, side), octx, zero)
        return entry

    def plan(self, phase: int, side: int, steps_left: int | None) -> Entry:
        """The key of a footstep plan's tick: (phase, side, its end in the horizon or
        None, planned)."""
        key = (phase, side, variant(self.gait, phase, steps_left), True)
        entry = self._entries.get(key)
        if entry is None:
            octx = OrientedContext.create(self.params, phase, side, key[2], True)
            entry = self._entries[key] = Entry(key, octx, None)
        return entry

    def timed(self, timing: Timing, side: int) -> Entry:
        """The key of an adapted step ``timing = (left, remaining, next_double,
        next_single)`` [samples]: a layout of the fixed timing is its phase's (the same QP,
        workspace and warm start), any other one its own; with its cost constant."""
        key = (*timing, side)
        entry = self._entries.get(key)
        if entry is not None:
            return entry
        g = self.gait
        left, remaining, next_double, next_single = timing
        p = g.step_samples - remaining
        nominal = next_double == g.ds_samples and next_single == g.ss_samples
        if nominal and p >= 0 and max(g.ds_samples - p, 0) == left:
            entry = self.command(p, side)
        else:
            ctx = Context.create(self.params, g.ds_samples - left, Side(side), timing)
            octx = timed_context(self.params, ctx)
            entry = Entry(key, octx, zero_qp(octx))
        if entry.constant is None:
            entry.constant = CostConstant.probe(entry.ctx)
        self._entries[key] = entry
        return entry

    def reset(self) -> None:
        for entry in self._entries.values():
            entry.forget()


def timed_context(params: MPCParams, ctx: Context) -> OrientedContext:
    """The oriented context of a step timing's layout (zero yaws: adaptive timing plans the
    axis-aligned MPC): the terminal support is the last sample's foot."""
    g, lay = params.gait, ctx.layout
    m = g.footsteps
    terminal = np.zeros(m + 2)
    terminal[int(lay.step[-1]) + 1] = 1.0
    terminal.setflags(write=False)
    yaw = yaw_weights(g, max(ctx.phase, 0), lay, terminal, params.cone.facets)
    half = params.robot.box_halves
    half.setflags(write=False)
    return OrientedContext(ctx, terminal, yaw, None, np.zeros(m, dtype=bool), half, False)


__all__ = ["Entry", "Horizon", "timed_context", "zero_qp"]
