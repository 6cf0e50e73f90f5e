"""Footstep plans: checking a plan against the reach rules, and what a plan that ends does.

A plan is a sequence of footsteps ``(x, y, yaw)`` [m, m, rad] in the world frame, the
steps after the current stance foot, sides alternating from the stance. When the plan
runs out the robot comes to rest: every horizon sample from the landing of the plan's last
foot on stands on both of its last two feet (a box between them, as in ``midpoint``
double support), and no foot lifts again.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from ..errors import ParameterError
from ..params import GaitParams
from .gait import Layout, layout


def check_plan(
    steps: np.ndarray,
    stance: tuple[float, float, float],
    side: int,
    gait: GaitParams,
    name: str = "footsteps",
    positions: bool = True,
    tol: float = 1e-9,
) -> None:
    """Raise a [`ParameterError`][slipwalk.errors.ParameterError] naming the first step the reach
    rules forbid.

    steps: (k, 3) the plan's footsteps; stance: (x, y, yaw) of the foot the first one is
    placed from, of side ``side`` (+1 left, -1 right). Each footstep must lie in the reach
    box of the foot before it, in that foot's frame (``|forward| <= max_step_length``,
    lateral between ``min_step_width`` and ``max_step_width`` on its own side), and turn
    by at most ``max_step_yaw`` from it. ``name[j]`` names the step. ``positions``: False
    checks the yaws only (a tracked plan, whose positions the MPC may change).
    """
    x0, y0, yaw0 = stance
    place = -side  # the side of the foot being placed
    for j, (x, y, yaw) in enumerate(np.asarray(steps, dtype=float)):
        c, s = math.cos(yaw0), math.sin(yaw0)
        dx, dy = x - x0, y - y0
        forward, lateral = c * dx + s * dy, -s * dx + c * dy
        where = f"{name}[{j}]"
        value = {"x": float(x), "y": float(y), "yaw": float(yaw)}
        label = "left" if place > 0 else "right"
        if abs(yaw - yaw0) > gait.max_step_yaw + tol:
            raise ParameterError(
                where, value,
                f"a yaw within gait.max_step_yaw = {gait.max_step_yaw:g} rad of the foot it is "
                f"placed from ({yaw0:.4g} rad); it turns by {yaw - yaw0:.4g} rad",
            )  # fmt: skip
        if not positions:
            pass
        elif abs(forward) > gait.max_step_length + tol:
            raise ParameterError(
                where, value,
                f"a step of at most gait.max_step_length = {gait.max_step_length:g} m along the "
                f"foot it is placed from; it is {forward:.4g} m",
            )  # fmt: skip
        lat = place * lateral  # towards the placed foot's own side
        if positions and not gait.min_step_width - tol <= lat <= gait.max_step_width + tol:
            raise ParameterError(
                where, value,
                f"a {label} foot {gait.min_step_width:g} to {gait.max_step_width:g} m to the "
                f"{label} of the foot it is placed from, in that foot's frame; it is "
                f"{lat:.4g} m",
            )  # fmt: skip
        x0, y0, yaw0, place = x, y, yaw, -place


@lru_cache(maxsize=512)
def rest_layout(gait: GaitParams, phase: int, steps_left: int | None) -> tuple[Layout, np.ndarray]:
    """The layout of a horizon whose plan has ``steps_left`` footsteps to land, and the
    weights (m + 2,) of the support the terminal constraint uses.

    None, or more steps than the horizon reaches: the usual layout (the terminal support is
    the last step's foot). Otherwise every sample from the start of step ``steps_left`` on
    stands on feet ``steps_left - 1`` and ``steps_left`` (weights 1/2 each; marked double
    support), and so does the terminal constraint.
    """
    base = layout(gait, phase)
    m = gait.footsteps
    if steps_left is None or steps_left > int(base.step[-1]):
        terminal = np.zeros(m + 2)
        terminal[int(base.step[-1]) + 1] = 1.0
        terminal.setflags(write=False)
        return base, terminal
    k = steps_left
    rest = base.step >= k
    W = base.weights.copy()
    W[rest] = 0.0
    W[rest, k] = W[rest, k + 1] = 0.5
    ds = base.double_support | rest
    step = np.where(rest, k, base.step)
    for a in (W, ds, step):
        a.setflags(write=False)
    terminal = W[-1].copy()
    terminal.setflags(write=False)
    return Layout(W, ds, step), terminal


def variant(gait: GaitParams, phase: int, steps_left: int | None) -> int | None:
    """The layout key of a tick: ``steps_left``, or None when the horizon does not reach
    the plan's end (then the tick's QP is the usual one)."""
    if steps_left is None:
        return None
    last = (phase + gait.horizon - 1) // gait.step_samples  # step of the last sample
    return steps_left if steps_left <= last else None


@dataclass(frozen=True)
class PlanWindow:
    """The part of a plan one tick sees, extended past its end by the robot at rest.

    feet: (m + 2 + extra, 2) [m] ``[previous, stance, F_1, ...]``; after the plan's last
    footstep the last two feet repeat alternately (the robot stands). yaws: the same for
    the yaws [rad]. steps_left: how many of the plan's footsteps are still to land.
    """

    feet: np.ndarray
    yaws: np.ndarray
    steps_left: int


def window(
    previous: tuple[float, float, float],
    stance: tuple[float, float, float],
    steps: np.ndarray,
    width: int,
) -> PlanWindow:
    """The [`PlanWindow`][slipwalk.mpc.footplan.PlanWindow] of ``steps`` (k, 3) seen from the feet
    ``previous`` and ``stance`` (x, y, yaw), ``width`` entries long (m + 2 + extra)."""
    k = len(steps)
    rows = np.empty((width, 3))
    rows[0], rows[1] = previous, stance
    used = min(k, width - 2)
    rows[2 : 2 + used] = steps[:used]
    if used < width - 2:  # at rest on the last two feet: they repeat, alternately
        last = 2 + used
        rows[last::2] = rows[last - 2]
        rows[last + 1 :: 2] = rows[last - 1]
    return PlanWindow(rows[:, :2], rows[:, 2], k)


def plan_velocity(feet: np.ndarray, N: int, S: int, T: float) -> np.ndarray:
    """(S + N - 1, 2) [m/s] the velocity of the feet's midpoint over each sample from the
    start of the step (a tick ``phase`` samples into it reads rows ``phase`` to ``phase + N``).

    The midpoint of the two feet is taken at each landing and joined linearly: over step
    ``s`` it moves by ``(F_s+1 - F_s-1) / 2`` in ``S T`` (``feet`` as in
    [`PlanWindow`][slipwalk.mpc.footplan.PlanWindow]; zero once the robot is at rest). The reference
    a plan gives the CoM.
    """
    before, after = _steps_of(N, S)
    out = feet[after] - feet[before]
    out *= 1.0 / (2 * S * T)
    return out


@lru_cache(maxsize=256)
def _steps_of(N: int, S: int) -> tuple[np.ndarray, np.ndarray]:
    """Rows of ``feet`` before and after the step of each sample from the step's start:
    s and s + 2."""
    s = np.arange(S + N - 1) // S
    return s, s + 2


__all__ = ["PlanWindow", "check_plan", "plan_velocity", "rest_layout", "variant", "window"]
