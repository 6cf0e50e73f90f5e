"""Foot orientations, decided before the position QP so that it stays linear.

The yaws of the next footsteps come first (Herdt et al. 2010 do the same with a small
QP on the trunk and feet yaws); every constraint row of the position QP is then written
in the frame of the foot it belongs to (:mod:`slipwalk.mpc.oriented`). Yaws are in
radians, counter-clockwise from the world x axis, and never wrapped: a robot walking
circles accumulates yaw.

The planner solves, exactly,
``min sum_j (theta_j - theta_{j-1} - wz S T)²  s.t.  |theta_j - theta_{j-1}| <= max_step_yaw``
over the yaws ``theta_1..`` of the next footsteps, ``theta_0`` the stance foot's yaw (fixed
while it is on the floor): the problem separates in the increments, whose optimum is the
clipped ``wz S T`` (S T the step duration). So the feet turn at ``wz`` on average, at most
``max_step_yaw`` per step.

The robot's heading (the frame of the command: vx forward, vy left) is the mean yaw of the
two feet at each landing, linear in time between landings. Everything here is a pure
function of the yaws and the gait; the matrices that depend on the phase only are built
once per phase and cached.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..params import GaitParams
from .gait import Layout

# Yaws of [previous, stance, F_1 .. F_m] are a "yaw vector" (m + 2,); the heading needs two
# footsteps more than the position QP plans (it interpolates to the landing after the last
# one), so the planner returns ``m + 2`` planned yaws.
EXTRA_YAWS = 2


def step_turn(wz: float, gait: GaitParams) -> float:
    """[rad] the yaw increment of each footstep for a yaw rate ``wz`` [rad/s]: ``wz S T``
    clipped to ``+-max_step_yaw``."""
    b = gait.max_step_yaw
    return min(max(wz * gait.step_duration, -b), b)


def planned_yaws(stance_yaw: float, wz: float, gait: GaitParams) -> np.ndarray:
    """(m + 2,) [rad] yaws of the next footsteps, the first being where the swing foot
    lands: ``stance_yaw + j d`` with ``d`` = :func:`step_turn` (the exact optimum above)."""
    d = step_turn(wz, gait)
    return stance_yaw + d * np.arange(1, gait.footsteps + EXTRA_YAWS + 1)


def box_scale(delta: np.ndarray, half: np.ndarray) -> np.ndarray:
    """Scale of the foot box that fits, turned by ``+-delta`` [rad], inside a foot box.

    ``sigma = min(a / (a c + b s), b / (a s + b c))`` with ``c, s = |cos|, |sin| delta`` and
    ``(a, b)`` the half sole. ``sigma B(mean yaw)`` lies in both feet's boxes when their
    yaws differ by ``2 delta``, so it lies in the Minkowski average of the two (the exact
    double-support box of ``midpoint`` mode, an octagon): a safe box. 1 when ``delta = 0``.
    """
    a, b = float(half[0]), float(half[1])
    c, s = np.abs(np.cos(delta)), np.abs(np.sin(delta))
    return np.minimum(a / (a * c + b * s), b / (a * s + b * c))


@dataclass(frozen=True)
class YawWeights:
    """What the yaws of one phase's horizon are made of; all act on a yaw vector.

    support: (N, m + 2) the yaw of each sample's ZMP box (the layout's weights: one foot,
    or the mean of two). spread: (N, m + 2) half the yaw difference of a two-foot box
    (zero rows for one foot). heading_end, heading_mid: (N, m + 2 + EXTRA_YAWS) the
    heading at the end and at the middle of each sample. terminal: (m + 2,) the foot (or
    the two-foot box) the terminal DCM constraint refers to, terminal_spread (m + 2,)
    half the yaw difference of that box. two_feet: (N,) bool, the sample's box is between
    two feet.
    """

    support: np.ndarray
    spread: np.ndarray
    heading_end: np.ndarray
    heading_mid: np.ndarray
    terminal: np.ndarray
    terminal_spread: np.ndarray
    two_feet: np.ndarray


def _heading_row(q: float, S: int, width: int) -> np.ndarray:
    """Weights on ``[theta_-1, theta_0, theta_1, ...]`` of the heading ``q`` samples after
    the current step began: ``(t_s + t_s+1)/2 + tau (t_s+2 - t_s)/2`` for step ``s``."""
    s = int(q // S)
    tau = q / S - s
    row = np.zeros(width)
    row[s] += 0.5 - tau / 2
    row[s + 1] += 0.5
    row[s + 2] += tau / 2
    return row


def yaw_weights(gait: GaitParams, phase: int, layout: Layout, terminal: np.ndarray) -> YawWeights:
    """The :class:`YawWeights` of a horizon starting ``phase`` samples into a step.

    layout: the support layout of the horizon; terminal: (m + 2,) weights of the support
    that the terminal constraint uses (one foot, or two for a robot at rest).
    """
    W = layout.weights
    N, width = W.shape[0], W.shape[1] + EXTRA_YAWS
    S = gait.step_samples
    spread = np.array([_spread(row) for row in W])
    end = np.array([_heading_row(phase + i + 1, S, width) for i in range(N)])
    mid = np.array([_heading_row(phase + i + 0.5, S, width) for i in range(N)])
    terminal = np.array(terminal, dtype=float)
    out = YawWeights(
        W, spread, end, mid, terminal, _spread(terminal), np.asarray(spread.any(axis=1))
    )
    for a in (out.spread, out.heading_end, out.heading_mid, out.terminal, out.terminal_spread):
        a.setflags(write=False)
    return out


def _spread(weights: np.ndarray) -> np.ndarray:
    """Weights of half the yaw difference of the two feet a support row mixes (zero for a
    support on one foot)."""
    out = np.zeros(len(weights))
    cols = np.flatnonzero(weights)
    if cols.size == 2:
        out[cols[0]], out[cols[1]] = -0.5, 0.5
    return out


@dataclass(frozen=True)
class Orientation:
    """The yaws of one tick and the frames they give each constraint row.

    yaws: (m + 2,) [rad] previous, stance, planned footsteps 1..m. support: (N,) [rad] yaw
    of each sample's ZMP box (the CSV column ``support_yaw``). scale: (N,) [-] size of that
    box relative to the sole (``box_scale``; 1 unless it is between two feet that differ).
    friction: (N,) [rad] yaw of each sample's friction polygon (its support's, or 0 for
    ``orientation = "world"``). terminal: [rad] yaw of the terminal constraint's box,
    terminal_scale its size. heading_end, heading_mid: (N,) [rad] the robot's heading at
    the end and in the middle of each sample (the frame of the command).
    """

    yaws: np.ndarray
    support: np.ndarray
    scale: np.ndarray
    friction: np.ndarray
    terminal: float
    terminal_scale: float
    heading_end: np.ndarray
    heading_mid: np.ndarray

    @property
    def reach(self) -> np.ndarray:
        """(m,) [rad] yaw of the foot each planned footstep is placed from."""
        return self.yaws[1:-1]

    @property
    def planned(self) -> np.ndarray:
        """(m,) [rad] yaws of the planned footsteps."""
        return self.yaws[2:]

    @property
    def turning(self) -> bool:
        """Whether any yaw of the tick is non-zero (else the axis-aligned QP applies)."""
        return bool(np.any(self.yaws != 0.0) or np.any(self.heading_mid != 0.0))


def orient(
    weights: YawWeights,
    yaws: np.ndarray,
    half: np.ndarray,
    world_friction: bool,
) -> Orientation:
    """The :class:`Orientation` of a tick from its yaw vector.

    yaws: (m + 2 + EXTRA_YAWS,) [rad] ``[previous, stance, F_1 .. F_m+2]`` (the last two
    only shape the heading). half: (2,) [m] the half sole.
    """
    m2 = weights.support.shape[1]
    feet = yaws[:m2]
    support = weights.support @ feet
    if weights.two_feet.any():
        scale = box_scale(weights.spread @ feet, half)
    else:
        scale = np.ones(len(support))
    t_spread = np.array(float(weights.terminal_spread @ feet))
    return Orientation(
        yaws=feet,
        support=support,
        scale=scale,
        friction=np.zeros(len(support)) if world_friction else support,
        terminal=float(weights.terminal @ feet),
        terminal_scale=float(box_scale(t_spread, half)),
        heading_end=weights.heading_end @ yaws,
        heading_mid=weights.heading_mid @ yaws,
    )


def rotation(yaw: float) -> np.ndarray:
    """(2, 2) the rotation by ``yaw`` [rad]: heading frame -> world."""
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s], [s, c]])


__all__ = [
    "EXTRA_YAWS",
    "Orientation",
    "YawWeights",
    "box_scale",
    "orient",
    "planned_yaws",
    "rotation",
    "step_turn",
    "yaw_weights",
]
