"""Step timing adaptation: each tick also chooses when the swing foot lands.

A landing time is a support layout: the prepared QP of phase ``p`` says "the current step
ends ``S - p`` samples from now", so landing ``r`` samples from now (the current sample
included: ``r = 1`` lands at its end) is the QP whose current step keeps ``r`` horizon
samples ([`gait.layout`][slipwalk.mpc.gait.layout] with ``remaining = r``; the next step as the candidate says,
later steps the gait's). Every cost term and constraint row of the fixed-timing QP is in
it unchanged, friction included. A tick solves a few such candidates from the same
parameter vector ``theta`` and keeps the one of least cost; the costs are comparable (the
same weights over the same N samples), once the constant part of each one, which depends
on the layout, is added ([`CostConstant`][slipwalk.mpc.timing.CostConstant]). docs/formulation.md explains the choice
and its measurements.

The candidates ([`StepClock.candidates`][slipwalk.mpc.timing.StepClock.candidates]): the last plan's timing first (one sample
nearer now), which an undisturbed tick solves alone; when its cost rose or it has no
verified optimum, every landing time of the single-support window ([`window`][slipwalk.mpc.timing.window]), with
the double support ended now, and the next step's double and single support as planned
or the shortest. Landing is final only when the chosen candidate is ``r = 1``.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np

from ..params import GaitParams
from .costs import terms
from .terms import Context, Inputs

Timing = tuple[int, int, int, int]  # (left, remaining, next_double, next_single), Context


def window(gait: GaitParams, left: int, done: int) -> tuple[int, int]:
    """``(lo, hi)`` [samples]: the landing times allowed for a step with ``left``
    double-support samples still to come and ``done`` single-support samples walked.

    Counted from the current sample (1: at its end); the step's single support then lasts
    within ``[min_ss_samples, max_ss_samples]``.
    """
    return max(1, left + gait.min_ss_samples - done), left + gait.max_ss_samples - done


QUINTIC_PEAK = 10 / np.sqrt(3)  # [-] a rest-to-rest quintic's peak acceleration d / D² times this


def quintic_reach(accel: float, D: float) -> float:
    """[m] the farthest a rest-to-rest quintic of ``D`` [s] moves peaking at ``accel``
    [m/s²]: ``accel D² / QUINTIC_PEAK``."""
    return accel * D * D / QUINTIC_PEAK


RISE = 1.5  # [-] a tick whose planned timing costs this many times the last plan's ...
FLOOR = 0.01  # [-] ... plus this, or has no optimum, compares the other timings


class StepClock:
    """The timing of the step being walked, as the plans choose it (one per walk).

    ``timing`` is the last plan's (as seen from the sample about to be planned), ``walked``
    the single-support samples the step has had. Each tick solves the planned timing;
    only when it has no verified optimum or its cost ``J`` rose above ``RISE`` times the
    last plan's plus ``FLOOR`` (a push, a friction drop, a new command: the plan the
    robot was following no longer fits) are the other timings solved too
    ([`candidates`][slipwalk.mpc.timing.StepClock.candidates]) and the cheapest kept. Undisturbed walking keeps the gait's
    timing and pays one solve per tick; so does the first tick of a walk (no cost to
    compare with yet) unless its planned timing has no optimum.
    """

    def __init__(
        self, gait: GaitParams, phase: int = 0, swing_acceleration: float | None = None
    ) -> None:
        self.gait = gait
        self.swing_acceleration = swing_acceleration  # [m/s²] see `fits`; None: any swing
        self.aim: np.ndarray | None = None  # (2,) [m] the last plan's next footstep
        ds, ss = gait.ds_samples, gait.ss_samples
        self.timing: Timing = (max(ds - phase, 0), gait.step_samples - phase, ds, ss)
        self.walked = max(phase - ds, 0)
        self.cost: float | None = None  # J of the last plan
        self._softened = False  # the last plan was softened (no cost)
        self._lifts = range(gait.min_ds_samples, ds + 1)  # double supports allowed

    @property
    def lands(self) -> bool:
        """Whether the step ends with the sample planned last."""
        return self.timing[1] == 1

    @property
    def single(self) -> bool:
        """Whether the sample planned last is a single-support one."""
        return self.timing[0] == 0

    def candidates(self) -> Iterator[Timing]:
        """The planned timing (its landing clipped into [`window`][slipwalk.mpc.timing.window]) first, then the
        others a disturbed tick compares: every landing time of the window (nearest
        first); in double support, also with the double support ended now (if
        ``min_double_support`` allows: the swing foot lifts at once); each with the next
        step's double and single support as planned or the shortest allowed. Lazily:
        an undisturbed tick takes the first alone."""
        g = self.gait
        left, remaining, nd, ns = self.timing
        lo, hi = window(g, left, self.walked)
        r = min(max(remaining, lo), hi)
        first = (left, r, nd, ns)
        yield first
        nexts = [(d, q) for d in dict.fromkeys((nd, g.min_ds_samples))
                 for q in dict.fromkeys((ns, g.min_ss_samples))]  # fmt: skip
        elapsed = g.ds_samples - left  # double-support samples walked (left > 0)
        lifts = [x for x in range(left, -1, -1) if x == left or x + elapsed in self._lifts]
        for lift in lifts:
            lo, hi = window(g, lift, self.walked)
            for q in sorted(range(lo, hi + 1), key=lambda q: (abs(q - r), q)):
                for d, s in nexts:
                    if (lift, q, d, s) != first:
                        yield (lift, q, d, s)

    def fits(self, timing: Timing, previous: np.ndarray, footstep: np.ndarray) -> bool:
        """Whether the leg can swing from ``previous`` to ``footstep`` (2,) [m] in the single
        support ``timing`` gives the step (the samples walked in it included): a
        rest-to-rest quintic over the travel ``d`` in ``T`` peaks at ``QUINTIC_PEAK d / T²``,
        at most ``swing_acceleration`` (a faster swing lands late, moving, and slides); a
        swing in the air re-aimed from the last plan's footstep adds the quintic of the
        move over the time left ``D``, its peak at most that too."""
        a = self.swing_acceleration
        if a is None:
            return True
        left, remaining, _, _ = timing
        T = (self.walked + remaining - left) * self.gait.sample_time
        if math.dist(footstep, previous) > quintic_reach(a, T):
            return False
        if not self.walked or self.aim is None:
            return True
        return math.dist(footstep, self.aim) <= quintic_reach(a, remaining * self.gait.sample_time)

    def more(self, cost: float | None) -> bool:
        """Whether a tick whose planned timing costs ``cost`` (None: no optimum) compares
        the others too."""
        if cost is None or self._softened:
            return True
        return self.cost is not None and cost > RISE * self.cost + FLOOR

    def chose(self, timing: Timing, cost: float | None, footstep: np.ndarray | None = None) -> None:
        """The tick's plan has ``timing``, cost ``cost`` (None: a softened plan, after which
        the next tick compares every timing) and next footstep ``footstep`` (2,) [m]."""
        self.timing, self.cost, self._softened = timing, cost, cost is None
        self.aim = None if footstep is None else np.array(footstep[:2], dtype=float)

    def advance(self) -> bool:
        """The sample planned last has been walked; True if the step ended with it (the
        next one starts as the last plan had it)."""
        left, remaining, nd, ns = self.timing
        if remaining == 1:
            g = self.gait
            self.timing, self.walked = (nd, nd + ns, g.ds_samples, g.ss_samples), 0
            self.aim = None
            return True
        self.walked += left == 0
        self.timing = (max(left - 1, 0), remaining - 1, nd, ns)
        return False


@dataclass(frozen=True)
class CostConstant:
    """The part of a tick's cost ``J`` that the QP leaves out: ``J = 1/2 u'Hu + g'u +
    value(theta)``.

    The QP's objective omits the terms of ``J`` that do not depend on ``u``; with ZMP
    centring they depend on the layout (the known feet's weights), so candidates of
    different timings are compared on ``J`` itself. Every cost residual is affine in
    ``theta`` (in its first 12 entries: the friction enters no cost), so the constant is a
    quadratic ``1/2 h'Qh + q'h + c`` of ``h = theta[:12]``.
    """

    Q: np.ndarray  # (12, 12)
    q: np.ndarray  # (12,)
    c: float

    @classmethod
    def probe(cls, ctx: Context) -> CostConstant:
        """Evaluate the cost residuals at ``theta = 0`` and each unit vector (exact: they
        are affine in ``theta``)."""
        r = _residuals(ctx)
        e0, E = r[:, 0], r[:, 1:] - r[:, :1]
        Q, q = E.T @ E, E.T @ e0
        for arr in (Q, q):
            arr.setflags(write=False)
        return cls(Q, q, 0.5 * float(e0 @ e0))

    def value(self, theta: np.ndarray) -> float:
        """The constant for ``theta`` (12 + N,)."""
        h = theta[:12]
        return float(h @ (0.5 * (self.Q @ h) + self.q)) + self.c


def _residuals(ctx: Context) -> np.ndarray:
    """(k, 13) every cost residual at ``theta = 0`` and at each of the 12 unit vectors of
    the CoM, feet and command, scaled by the square root of its weight."""
    N, head = ctx.idx.N, 12
    batch = np.zeros((head + N, 1 + head))
    batch[:head, 1:] = np.eye(head)
    return np.vstack([np.sqrt(w) * t.e for w, t in terms(ctx, Inputs.from_theta(batch))])


__all__ = ["QUINTIC_PEAK", "CostConstant", "StepClock", "Timing", "quintic_reach", "window"]
