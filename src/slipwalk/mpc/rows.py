"""Stage 3 of a tick: the rows, turned into the frames of their feet.

The yaws come first ([`slipwalk.mpc.orientation`][slipwalk.mpc.orientation]): a command turns
every planned foot by ``wz S T`` clipped to ``max_step_yaw``, a footstep plan gives its yaws;
then each constraint row takes the frame of its foot
([`oriented.OrientedQP.rows`][slipwalk.mpc.oriented.OrientedQP.rows]). Everything is in the
frame of the stance foot, so the rows depend on the yaws relative to it only: on a steady
turn, and walking straight at any heading, a key's yaws, rows and the solver's factor of
them repeat from step to step and are reused. With every yaw zero (the paper's feet) the
rows are the key's own, prepared with it ([`horizon.Entry`][slipwalk.mpc.horizon.Entry]
``zero``), and nothing is turned.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .horizon import Entry
from .orientation import Orientation, YawWeights, orient, orient_turn
from .oriented import FOLD_AFTER, SAME_ANGLE, TurnedMap


class TurnMemo:
    """What a key's last command tick derived from its relative yaws (the per-step turn
    ``d``, the previous foot's yaw minus the stance's ``delta``): the orientation (its
    relative parts are reused), and what the QP stage derived from it (in the stance frame:
    the per-sample reference of a command ``v``, the compact map of its parameters, the
    samples' reference displacements of a steady stride command)."""

    __slots__ = ("d", "delta", "orientation", "v", "reference", "compact", "uses", "step")

    def __init__(self, d: float, delta: float, o: Orientation) -> None:
        self.d, self.delta, self.orientation = d, delta, o
        self.v: tuple[float, float] | None = None
        self.reference: np.ndarray | None = None
        self.compact: Any = None  # problem.Compact: [g; lb; ub] of [com, stance, previous, v, mu]
        self.uses = 0
        self.step: Any = None  # (first sample's displacement, their sums) of a steady stride

    def same(self, d: float, delta: float) -> bool:
        """Whether a tick with these values has this memo's rows."""
        return d == self.d and abs(delta - self.delta) <= SAME_ANGLE


class PlanMemo:
    """A plan tick's orientation and its yaws relative to the stance foot (m + 4,): the
    rows' frames of the key's next tick with the same relative yaws (a turn in place, a
    straight walk) are these. The rows' frames read the first m + 2 (the feet the QP
    stands on) only; the last two shape the heading alone, so a tick whose yaws differ
    there only (a turn that ends beyond the feet the QP places) keeps the frames, and the
    rows with them, and takes its headings anew."""

    __slots__ = ("rel", "orientation")

    def __init__(self, rel: np.ndarray, o: Orientation) -> None:
        self.rel, self.orientation = rel, o

    def of(self, weights: YawWeights, yaws: np.ndarray, rel: np.ndarray) -> Orientation | None:
        """The orientation of the extended yaw vector ``yaws`` (``rel`` relative to the
        stance) with this memo's frames, None if the rows' yaws moved (within
        `SAME_ANGLE`)."""
        last = self.orientation
        m2 = len(last.yaws)
        moved = np.abs(rel - self.rel)
        if moved[:m2].max() > SAME_ANGLE:
            return None
        if moved[m2:].max() <= SAME_ANGLE:
            heading_end, heading_mid = last.heading_end, last.heading_mid
        else:  # as orientation.orient takes them
            h = weights.headings @ rel
            N = len(h) // 2
            heading_end, heading_mid = h[:N], h[N:]
            self.rel = np.concatenate([self.rel[:m2], rel[m2:]])  # the frames' own
        o = Orientation(yaws[:m2], float(yaws[1]), last.phi, last.scale, heading_end, heading_mid)
        self.orientation = o
        return o


def of_command(
    entry: Entry, previous: float, stance: float, d: float, half: np.ndarray, world: bool
) -> TurnMemo:
    """The yaws of a command tick whose feet have the yaws ``previous`` and ``stance``
    [rad] and whose planned feet each turn by ``d`` [rad]: the key's memo, reused while its
    relative yaws repeat (``world``: friction polygons in the world's axes, which turn with
    nothing)."""
    delta = previous - stance
    memo = entry.memo
    if type(memo) is TurnMemo and memo.same(d, delta) and not world:
        last = memo.orientation
        memo.orientation = Orientation(
            None, stance, last.phi, last.scale, last.heading_end, last.heading_mid,
            (previous, d, entry.octx.ctx.idx.m),
        )  # fmt: skip
        return memo
    o = orient_turn(entry.octx.yaw, previous, stance, d, half, world)
    memo = entry.memo = TurnMemo(d, delta, o)
    return memo


def of_plan(
    entry: Entry, yaws: np.ndarray, rel: np.ndarray, half: np.ndarray, world: bool
) -> Orientation:
    """The yaws of a plan tick from its extended yaw vector (m + 4,) [rad]
    ([`footplan.window`][slipwalk.mpc.footplan.window]) and the same relative to the stance
    foot ``rel`` (``yaws - yaws[1]``), reused while those repeat."""
    memo = entry.memo
    if type(memo) is PlanMemo and not world:
        o = memo.of(entry.octx.yaw, yaws, rel)
        if o is not None:
            return o
    o = orient(entry.octx.yaw, yaws, half, world)
    entry.memo = PlanMemo(rel, o)
    return o


def turned(entry: Entry, o: Orientation, fold_after: int = FOLD_AFTER) -> tuple[TurnedMap, bool]:
    """The key's rows turned by ``o``, and whether they are new (the solver refreshes its
    factor of them): the rows of its last tick when the yaws are the same (within
    `SAME_ANGLE`), folded into one map of the parameters once they served ``fold_after``
    ticks (a command's steady turn folds on the first reuse: its rows keep serving)."""
    last = entry.last
    t, new = entry.oriented().turned(o, last if type(last) is TurnedMap else None, fold_after)
    if new:
        entry.last = t
    return t, new


def zero(entry: Entry) -> bool:
    """The key's own rows (zero yaws) for a tick whose feet do not turn; whether they are
    new to its solver (it last solved turned rows)."""
    last = entry.last
    if last is entry.zero:
        return False
    entry.last = entry.zero
    return last is not None


__all__ = ["FOLD_AFTER", "PlanMemo", "TurnMemo", "of_command", "of_plan", "turned", "zero"]
