"""Velocity references of a tick: the command in the heading frame, per sample or per stride.

A command ``(vx, vy)`` is in the robot's heading frame (vx forward, vy to the left, as a
joystick or ROS ``cmd_vel``); the heading turns over the horizon
([`slipwalk.mpc.orientation`][slipwalk.mpc.orientation]), so the reference turns with it:

* ``"sample"``: the CoM velocity wanted at the end of each sample, ``R(h_i) v``;
* ``"stride"``: the CoM's displacement over the stride (two steps, ``2 S`` samples)
  ending at each sample, ``sum_q T R(h_q) v`` over the samples of that window. A stride is
  a whole period of the sway of walking (the CoM swings towards each stance foot in turn),
  so asking its mean velocity to match leaves the sway free, where the per-sample cost
  fights it (and loses most of a lateral command). The windows reach up to ``2 S - 1``
  samples into the past: [`StrideMemory`][slipwalk.mpc.tracking.StrideMemory] keeps those positions
  and displacements.

A stride window holds the CoM to the reference's displacement, so it follows a change of
the reference exactly, where the per-sample cost trades it against the rest: a step of
the command from rest to 1 m/s drove the CoM to its friction and reach limits within the
first step, and a command beyond what the steps can reach kept pushing until the QP had
no solution. So in ``"stride"`` mode the command is first brought within the steps' reach
([`within_reach`][slipwalk.mpc.tracking.within_reach]) and followed at most at
`STRIDE_ACCELERATION`.
"""

from __future__ import annotations

import math

import numpy as np

from ..params import GaitParams

STRIDE_ACCELERATION = 1.0  # [m/s^2] per axis of the heading frame, "stride" mode
# A stride window keeps pushing while its mean lags: at exactly what the steps reach, a lag
# (the first steps from rest) is never made up and the CoM outruns its feet. Shares of the
# reach a "stride" command is brought within, along the step and across it (measured: at
# 0.95 across, 0.8 m/s forward, 0.05 m/s to the left and 0.5 rad/s still lost feasibility).
REACH_MARGIN = (0.95, 0.9)  # [-] (along, across)


def turned(heading: np.ndarray, v: np.ndarray) -> np.ndarray:
    """(2, N) the heading-frame velocity ``v``, (2,) or (2, N), in world axes at each
    heading (N,) [rad]."""
    c, s = np.cos(heading), np.sin(heading)
    return np.array([c * v[0] - s * v[1], s * v[0] + c * v[1]])


def within_reach(v: tuple[float, float], d: float, gait: GaitParams) -> tuple[float, float]:
    """The heading-frame command ``v`` [m/s], scaled down (direction kept) to
    `REACH_MARGIN` of what the steps reach when each turns by ``d`` [rad].

    A step of length ``L = |v| S T`` along the path is seen from the foot it is placed
    from at the angle ``phi = atan2(vy, vx) + d/2`` (the chord of a turn leans by half
    the turn): both feet, left and right, must fit ``|L cos phi| <= max_step_length`` and
    ``|L sin phi| <= (max_step_width - min_step_width) / 2``. Walking straight forward this
    is ``max_step_length / (S T)``, sideways ``(max_step_width - min_step_width) / (2 S T)``;
    turning towards a sideways command it is less (at 0.5 rad/s, 0.6 m/s forward and
    0.1 m/s to the left reach past the paper's widths).
    """
    vx, vy = v
    L = math.hypot(vx, vy) * gait.step_duration
    if L == 0.0:
        return v
    phi = math.atan2(vy, vx) + d / 2
    along, across = abs(L * math.cos(phi)), abs(L * math.sin(phi))
    k = 1.0
    if along > 0.0:
        k = min(k, REACH_MARGIN[0] * gait.max_step_length / along)
    if across > 0.0:
        k = min(k, REACH_MARGIN[1] * (gait.max_step_width - gait.min_step_width) / 2 / across)
    return (k * vx, k * vy) if k < 1.0 else v


class StrideMemory:
    """What the stride windows of the coming ticks need from the past.

    starts: (2, 2 S) [m], entry i: where the window ending at horizon sample i of the
    coming tick starts (the CoM ``2 S`` samples before its end), plus the reference
    displacements of its samples already executed; the last entry is filled with the
    tick's own position. velocity: (2,) [m/s] the heading-frame reference of the last
    executed sample. Before the first tick the robot stood still where it starts.
    """

    def __init__(self, gait: GaitParams) -> None:
        self.stride = 2 * gait.step_samples  # [samples]
        self.sample_time = gait.sample_time
        self.gait = gait
        self.starts: np.ndarray | None = None
        self.velocity = (0.0, 0.0)
        self._steady: dict[tuple[float, float, int], np.ndarray] = {}
        self._reach: dict[tuple[tuple[float, float], float], tuple[float, float]] = {}

    def ramp(self, command: tuple[float, float], d: float, N: int) -> tuple[np.ndarray, bool]:
        """(2, N) [m/s] the heading-frame reference of each horizon sample: the command
        within the steps' reach ([`within_reach`][slipwalk.mpc.tracking.within_reach], each step
        turning by ``d`` [rad]), approached from the last reference at most at
        `STRIDE_ACCELERATION`; and whether it is that command throughout (steady)."""
        target = self._reach.get((command, d))
        if target is None:
            if len(self._reach) > 256:  # a command that keeps changing
                self._reach.clear()
            target = self._reach[(command, d)] = within_reach(command, d, self.gait)
        if target == self.velocity:
            key = (*target, N)
            steady = self._steady.get(key)
            if steady is None:
                steady = self._steady[key] = np.repeat(np.array(target)[:, None], N, axis=1)
                steady.setflags(write=False)
            return steady, True
        step = STRIDE_ACCELERATION * self.sample_time * np.arange(1, N + 1)
        last = np.array(self.velocity)
        change = np.clip((np.array(target) - last)[:, None], -step, step)
        return last[:, None] + change, False

    def reference(self, position: np.ndarray, displacements: np.ndarray) -> np.ndarray:
        """(2, N) [`TickInputs`][slipwalk.mpc.oriented.TickInputs] ``reference`` of the tick
        whose CoM is at ``position`` (2,) [m] and whose samples' reference displacements
        are ``displacements`` (2, N) [m] (call once per tick, then
        [`executed`][slipwalk.mpc.tracking.StrideMemory.executed])."""
        D = self.stride
        if self.starts is None:
            self.starts = np.repeat(np.asarray(position, float)[:, None], D, axis=1)
        self.starts[:, -1] = position
        N = displacements.shape[1]
        ahead = np.cumsum(displacements, axis=1)  # (2, N) from now to the end of sample i
        if N <= D:
            return self.starts[:, :N] + ahead
        # windows that start at a predicted sample (long horizons): the displacement alone
        return np.concatenate([self.starts + ahead[:, :D], ahead[:, D:] - ahead[:, : N - D]], 1)

    def window_starts(self, position: np.ndarray, N: int) -> np.ndarray:
        """(2, N) [m] where the windows ending at the coming tick's first N samples start
        (``N <= 2 S``), the tick's CoM at ``position`` (2,) [m] the last one."""
        if self.starts is None:
            self.starts = np.repeat(np.asarray(position, float)[:, None], self.stride, axis=1)
        self.starts[:, -1] = position
        return self.starts[:, :N]

    def reference_in(
        self, position: np.ndarray, ahead: np.ndarray, R: np.ndarray | None
    ) -> np.ndarray:
        """[`reference`][slipwalk.mpc.tracking.StrideMemory.reference] in another frame: ``R``
        (2, 2) world -> that frame (None: the world), ``ahead`` (2, N) [m] the cumulative
        reference displacements from now to the end of each sample, in that frame."""
        D = self.stride
        if self.starts is None:
            self.starts = np.repeat(np.asarray(position, float)[:, None], D, axis=1)
        self.starts[:, -1] = position
        N = ahead.shape[1]
        if N <= D:
            s = self.starts[:, :N]
            return (s if R is None else R @ s) + ahead
        # windows that start at a predicted sample (long horizons): the displacement alone
        out = ahead.copy()
        out[:, :D] += self.starts if R is None else R @ self.starts
        out[:, D:] -= ahead[:, : N - D]
        return out

    def executed(self, displacement: np.ndarray, velocity: np.ndarray) -> None:
        """Record the reference displacement (2,) [m] and heading-frame velocity (2,)
        [m/s] of the sample just executed: every window moves one sample on."""
        starts = self.starts
        if starts is not None:
            starts[:, :-1] = starts[:, 1:] + displacement[:, None]
        self.velocity = (float(velocity[0]), float(velocity[1]))


__all__ = [
    "REACH_MARGIN",
    "STRIDE_ACCELERATION",
    "StrideMemory",
    "turned",
    "within_reach",
]
