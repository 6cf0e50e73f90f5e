"""Foot orientations, decided before the position QP so that it stays linear.

The yaws of the next footsteps come first (Herdt et al. 2010 do the same with a small
QP on the trunk and feet yaws); every constraint row of the position QP is then written
in the frame of the foot it belongs to ([`slipwalk.mpc.oriented`][slipwalk.mpc.oriented]). Yaws are
in radians, counter-clockwise from the world x axis, and never wrapped: a robot walking circles
accumulates yaw.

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


TURN = 2.0 * math.pi  # [rad]


def nearest_yaw(yaw: float, reference: float) -> float:
    """[rad] the angle equal to ``yaw`` modulo 2 pi nearest to ``reference``: a measured yaw
    (an ``atan2``, in [-pi, pi]) brought onto the plan's unwrapped yaws."""
    return reference + math.remainder(yaw - reference, TURN)


def onto_reference(yaw: float, reference: float) -> float:
    """[rad] ``yaw`` itself while within pi of ``reference``, else with the whole turns
    added that bring it nearest: as `nearest_yaw`, but the same float when no turn is
    needed (a record of measured yaws that a walk which never wraps leaves unchanged)."""
    if abs(yaw - reference) <= math.pi:
        return yaw
    return yaw + TURN * round((reference - yaw) / TURN)


def step_turn(wz: float, gait: GaitParams) -> float:
    """[rad] the yaw increment of each footstep for a yaw rate ``wz`` [rad/s]: ``wz S T``
    clipped to ``+-max_step_yaw``."""
    b = gait.max_step_yaw
    return min(max(wz * gait.step_duration, -b), b)


def planned_yaws(stance_yaw: float, wz: float, gait: GaitParams) -> np.ndarray:
    """(m + 2,) [rad] yaws of the next footsteps, the first being where the swing foot
    lands: ``stance_yaw + j d`` with ``d`` = [`step_turn`][slipwalk.mpc.orientation.step_turn] (the
    exact optimum above)."""
    d = step_turn(wz, gait)
    return stance_yaw + d * np.arange(1.0, gait.footsteps + EXTRA_YAWS + 1)


def box_scale(delta: np.ndarray, half: np.ndarray) -> np.ndarray:
    """Scale of the foot box that fits, turned by ``+-delta`` [rad], inside a foot box.

    ``sigma = min(f / (f c + b s), b / (a s + b c))`` with ``c, s = |cos|, |sin| delta``,
    ``(a, b)`` the half box and ``f <= a`` its front (``half`` = ``(a, b, f)``,
    [`RobotParams.box_halves`][slipwalk.params.RobotParams.box_halves]).
    ``sigma B(mean yaw)`` lies in both feet's boxes when their yaws differ by ``2 delta``,
    so it lies in the Minkowski average of the two (the exact double-support box of
    ``midpoint`` mode, an octagon): a safe box. 1 when ``delta = 0``.
    """
    a, b, f = (float(h) for h in half)  # the shorter side, the front, bounds along the foot
    c, s = np.abs(np.cos(delta)), np.abs(np.sin(delta))
    return np.minimum(f / (f * c + b * s), b / (a * s + b * c))


@dataclass(frozen=True)
class YawWeights:
    """What the yaws of one phase's horizon are made of; all act on the extended yaw
    vector ``[previous, stance, F_1 .. F_m+2]`` (m + 4,).

    angles: (2 N + m + 1, m + 4) the yaws of the rows' frames: each sample's ZMP box (the
    layout's weights: one foot, or the mean of two), the foot each planned footstep is
    placed from, the terminal constraint's box, and each sample's friction polygon (its
    stance foot in single support; midway between both feet in double support, whichever
    the ZMP box is on). spread: the same shape, half the yaw difference of the two feet a
    row mixes (zero rows otherwise); two_feet: whether any row has two feet. headings:
    (2 N, m + 4) the heading at the end of each sample, then at its middle. Each row of
    ``angles`` and ``headings`` sums to 1, so they commute with a change of frame.
    facets: the friction polygon's, for [`polygon_scale`][slipwalk.mpc.orientation.polygon_scale].
    """

    angles: np.ndarray
    spread: np.ndarray
    two_feet: bool
    headings: np.ndarray
    facets: int
    # A command turns every planned foot by the same d: relative to the stance the yaw
    # vector is ``delta e_0 + d (0, 0, 1, 2, ...)`` (delta: previous minus stance), so the
    # angles and headings are ``delta a0 + d a1`` (with a trailing 0 for the world entry).
    a0: np.ndarray
    a1: np.ndarray
    h0: np.ndarray
    h1: np.ndarray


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


def yaw_weights(
    gait: GaitParams, phase: int, layout: Layout, terminal: np.ndarray, facets: int = 4
) -> YawWeights:
    """The [`YawWeights`][slipwalk.mpc.orientation.YawWeights] of a horizon starting ``phase``
    samples into a step.

    layout: the support layout of the horizon; terminal: (m + 2,) weights of the support
    that the terminal constraint uses (one foot, or two for a robot at rest); facets: of
    the friction polygon.
    """
    W = layout.weights
    N, m2 = W.shape
    width = m2 + EXTRA_YAWS
    S = gait.step_samples
    reach = np.eye(m2)[1 : m2 - 1]  # footstep j is placed from foot j - 1
    # the friction polygon of a sample on two feet (double support, at rest) is midway
    # between them, shrunk to fit both (`polygon_scale`), whatever the ZMP box is on
    friction = np.zeros((N, m2))
    for i, (step, two) in enumerate(zip(layout.step, layout.double_support, strict=True)):
        cols = (step, step + 1) if two else (step + 1,)
        friction[i, list(cols)] = 1.0 / len(cols)
    angles = np.zeros((2 * N + m2 - 1, width))
    angles[:, :m2] = np.vstack([W, reach, terminal[None], friction])
    spread = np.array([_spread(row) for row in angles])
    headings = np.array(
        [_heading_row(phase + i + 1, S, width) for i in range(N)]
        + [_heading_row(phase + i + 0.5, S, width) for i in range(N)]
    )
    e0 = np.eye(width)[0]
    inc = np.concatenate([[0.0, 0.0], np.arange(1.0, width - 1)])
    out = YawWeights(
        angles, spread, bool(spread.any()), headings, facets,
        np.append(angles @ e0, 0.0), np.append(angles @ inc, 0.0), headings @ e0, headings @ inc,
    )  # fmt: skip
    for a in (out.angles, out.spread, out.headings, out.a0, out.a1, out.h0, out.h1):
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


class Orientation:
    """The yaws of one tick and the frames they give each constraint row.

    The position QP is solved in the frame of the stance foot (yaw `frame`): its
    rows depend only on the yaws relative to it, which repeat from step to step on a
    steady turn, so the constraint matrix (and the solver's factor of it) is reused.

    Attributes:
        yaws: (m + 2,) [rad] previous, stance, planned footsteps 1..m (world).
        frame: [rad] the stance foot's yaw, the frame of the QP.
        phi: (2 N + m + 2,) [rad] the rows' yaws relative to `frame`: each
            sample's ZMP box, the foot each footstep is placed from, the terminal box,
            each sample's friction polygon, and the world (``-frame``, for
            ``orientation = "world"`` friction).
        scale: (2 N + m + 2,) [-] the size of each of those boxes relative to the sole
            ([`box_scale`][slipwalk.mpc.orientation.box_scale]) and of each polygon relative to the
            cone's ([`polygon_scale`][slipwalk.mpc.orientation.polygon_scale]); 1 unless it lies
            between two feet that differ.
        heading_end, heading_mid: (N,) [rad] the robot's heading relative to
            `frame` at the end and in the middle of each sample.
    """

    __slots__ = ("_yaws", "frame", "phi", "scale", "heading_end", "heading_mid", "_turn")

    def __init__(self, yaws, frame, phi, scale, heading_end, heading_mid, turn=None) -> None:
        self._yaws, self.frame, self.phi, self.scale = yaws, frame, phi, scale
        self.heading_end, self.heading_mid = heading_end, heading_mid
        self._turn = turn  # (previous, d, m): a command's yaws, formed when first read

    @property
    def yaws(self) -> np.ndarray:
        if self._yaws is None:
            previous, d, m = self._turn
            y = self.frame + d * np.arange(-1.0, m + 1)
            y[:2] = previous, self.frame
            self._yaws = y
        return self._yaws

    @property
    def support(self) -> np.ndarray:
        """(N,) [rad] world yaw of each sample's ZMP box (the CSV column ``support_yaw``)."""
        return self.phi[: len(self.heading_end)] + self.frame

    @property
    def friction(self) -> np.ndarray:
        """(N,) [rad] world yaw of each sample's friction polygon (``orientation =
        "stance"``; ``"world"`` keeps it at 0)."""
        N = len(self.heading_end)
        return self.phi[-1 - N : -1] + self.frame

    @property
    def planned(self) -> np.ndarray:
        """(m,) [rad] world yaws of the planned footsteps."""
        return self.yaws[2:]


def orient(
    weights: YawWeights, yaws: np.ndarray, half: np.ndarray, world: bool = False
) -> Orientation:
    """The [`Orientation`][slipwalk.mpc.orientation.Orientation] of a tick from its extended yaw
    vector (m + 4,) [rad] ``[previous, stance, F_1 .. F_m+2]`` (the last two only shape the
    heading); half: (2,) [m] the half sole; world: friction polygons stay in the world's axes."""
    frame = float(yaws[1])
    rel = yaws - frame
    phi = np.empty(weights.angles.shape[0] + 1)
    phi[:-1] = weights.angles @ rel
    phi[-1] = -frame if world else 0.0  # unused unless world: keeps phi equal across steps
    scale = _scale(weights, rel, half, len(phi))
    h = weights.headings @ rel
    N = len(h) // 2
    return Orientation(yaws[:-EXTRA_YAWS], frame, phi, scale, h[:N], h[N:])


def orient_turn(
    weights: YawWeights, previous: float, stance: float, d: float, half: np.ndarray, world: bool
) -> Orientation:
    """[`orient`][slipwalk.mpc.orientation.orient] for a command that turns every planned foot by
    ``d`` [rad] from the one before ([`planned_yaws`][slipwalk.mpc.orientation.planned_yaws]), from
    the previous and stance yaws [rad]; the same numbers with a few operations (the hot path of a
    turning command)."""
    delta = previous - stance
    phi = weights.a0 * delta
    phi += weights.a1 * d
    if world:
        phi[-1] = -stance
    rel = None
    if weights.two_feet:
        rel = np.concatenate([[delta, 0.0], d * np.arange(1.0, weights.angles.shape[1] - 1)])
    scale = _scale(weights, rel, half, len(phi))
    h = weights.h0 * delta
    h += weights.h1 * d
    N = len(h) // 2
    m = weights.angles.shape[1] - 2 - EXTRA_YAWS
    yaws = np.concatenate([[previous, stance], stance + d * np.arange(1.0, m + 1)])
    return Orientation(yaws, stance, phi, scale, h[:N], h[N:])


_ONES: dict[int, np.ndarray] = {}


def polygon_scale(delta: np.ndarray, facets: int) -> np.ndarray:
    """Scale of the friction polygon that fits, turned by ``+-delta`` [rad], inside the
    polygon: ``cos(pi/n) / cos(pi/n - |delta|)`` (its vertices, at ``pi/n`` from each
    facet's normal, come closest to a turned facet). So the polygon midway between two
    feet whose yaws differ by ``2 delta`` lies inside the polygon of either foot. 1 when
    ``delta = 0``."""
    a = math.pi / facets
    return math.cos(a) / np.cos(np.maximum(a - np.abs(delta), 0.0))


def _scale(weights: YawWeights, rel: np.ndarray | None, half: np.ndarray, n: int) -> np.ndarray:
    """(n,) the scales of the rows: [`box_scale`][slipwalk.mpc.orientation.box_scale] and
    [`polygon_scale`][slipwalk.mpc.orientation.polygon_scale] of their spread where a box or a
    polygon lies between two feet (``rel`` the yaw vector relative to the stance), else ones
    (shared)."""
    if weights.two_feet and rel is not None:
        spread = weights.spread @ rel
        if spread.any():
            N = len(weights.headings) // 2
            f = len(spread) - N  # the friction polygons' rows
            out = np.ones(n)
            out[:f] = box_scale(spread[:f], half)
            out[f:-1] = polygon_scale(spread[f:], weights.facets)
            return out
    ones = _ONES.get(n)
    if ones is None:
        ones = _ONES[n] = np.ones(n)
        ones.setflags(write=False)
    return ones


__all__ = [
    "EXTRA_YAWS",
    "Orientation",
    "YawWeights",
    "box_scale",
    "onto_reference",
    "orient",
    "polygon_scale",
    "orient_turn",
    "planned_yaws",
    "step_turn",
    "yaw_weights",
]
