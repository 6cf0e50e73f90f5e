"""The friction estimator: contact readings in, a friction map and conservative values out.

Every control tick the robot's loop hands
[`FrictionEstimator.observe`][slipwalk.estimation.estimator.FrictionEstimator.observe] one
[`SoleReading`][slipwalk.estimation.estimator.SoleReading] per sole: what a force-torque sensor
and the kinematics measure. A loaded sole is evidence about the floor under it (the rule of
[`EstimatorParams`][slipwalk.estimation.params.EstimatorParams]): held still, ``mu >= r``
with ``r = |f_xy| / f_z`` its force ratio; sliding, ``mu`` is the friction its contact
dissipates at ([`contact_motion`][slipwalk.estimation.estimator.contact_motion]: Coulomb, a
sliding contact point carries exactly the floor's ``mu``; a sole that twists while it slides
carries less than ``mu`` as a net force, the rest as a moment), written into the
[`FrictionMap`][slipwalk.estimation.map.FrictionMap].

What the MPC and the controller's friction cones are given for a sole at a place
([`FrictionEstimator.value`][slipwalk.estimation.estimator.FrictionEstimator.value]), from the
prior ``p`` there (what the MPC was told):

- a cell where a sole slid: ``(1 - margin) * upper``;
- a cell walked on without a slip: ``max(lower, u)``, ``u`` the unknown cells' value;
- a cell nobody walked on: ``u = p``, or after a slip ``min(p, (1 - margin) r_last
  exp(recovery (t - t_last)))``, ``r_last`` the friction of the last slip, ``t_last`` when
  it was detected (the walk speeds up again past a slippery stretch);

and for a sole, the least over the cells under it, never above the prior there (what the
MPC was told stays an upper bound: a drop it was told of in advance holds, however
grippy the cell was before).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, replace

import numpy as np

from ..errors import ParameterError
from ..params import GRAVITY, check_positive
from .map import FrictionMap
from .params import EstimatorParams


@dataclass(frozen=True)
class SoleReading:
    """One sole at one control tick, as the robot measures it.

    The sole is a rigid rectangle on the floor (its half sizes are the estimator's): its
    material at a point ``p`` of the floor moves at ``velocity + spin z x (p - position)``
    (horizontally; a sole rolling about an edge moves its bottom face up and down there,
    not along the floor).

    Attributes:
        force: (3,) [N] the floor's force on the sole, world frame (z up).
        velocity: (2,) [m/s] the horizontal velocity of the centre of the sole's bottom
            face (kinematics).
        position: (2,) [m] that centre.
        contact: the sole is meant to stand (not in swing) and touches the floor.
        spin: [rad/s] the sole's yaw rate (kinematics).
        cop: (2,) [m] its centre of pressure (force-torque sensor); None: its centre.
        moment: [N m] the floor's moment on the sole about the vertical through its CoP
            (force-torque sensor).
        yaw: [rad] the sole's heading (its corners).
    """

    force: np.ndarray
    velocity: np.ndarray
    position: np.ndarray
    contact: bool = True
    spin: float = 0.0  # [rad/s]
    cop: np.ndarray | None = None
    moment: float = 0.0  # [N m]
    yaw: float = 0.0  # [rad]

    @property
    def ratio(self) -> float:
        """``|f_xy| / f_z`` [-] (inf without a normal force)."""
        fz = float(self.force[2])
        return math.hypot(float(self.force[0]), float(self.force[1])) / fz if fz > 0 else math.inf

    @property
    def speed(self) -> float:
        """[m/s] the horizontal speed of the sole's centre."""
        return math.hypot(float(self.velocity[0]), float(self.velocity[1]))

    def velocity_at(self, point: np.ndarray) -> np.ndarray:
        """(2,) [m/s] the velocity of the sole's material at ``point`` (2,) [m] of the floor."""
        d = np.asarray(point, dtype=float) - self.position
        return self.velocity + self.spin * np.array([-d[1], d[0]])


_SIGNS = ((-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0))  # the corners, in the sole


_Frame = tuple[float, float, float, float, float, float]


def _cop_in_sole(reading: SoleReading, hx: float, hy: float) -> _Frame:
    """The sole's heading (cos, sin), its CoP [m] from its centre (world axes), and the CoP
    in the sole (0 to 1 from its back to its front, from its right to its left edge, not
    clipped); ``hx``, ``hy`` [m] its half length and half width."""
    cx, cy = float(reading.position[0]), float(reading.position[1])
    px, py = (cx, cy) if reading.cop is None else (float(reading.cop[0]), float(reading.cop[1]))
    co, si = math.cos(reading.yaw), math.sin(reading.yaw)
    dx, dy = px - cx, py - cy
    ux, uy = 0.5 * (1.0 + (co * dx + si * dy) / hx), 0.5 * (1.0 + (-si * dx + co * dy) / hy)
    return co, si, dx, dy, ux, uy


def _cornered(frame: _Frame, hx: float, hy: float, corner: float) -> bool:
    ux, uy = frame[4], frame[5]
    return min(ux, 1.0 - ux) * 2.0 * hx < corner and min(uy, 1.0 - uy) * 2.0 * hy < corner


def on_corner(reading: SoleReading, half: np.ndarray, corner: float) -> bool:
    """Whether the sole's CoP is nearer than ``corner`` [m] to one of its corners, along both
    its length and its width (or beyond): it stands on that corner. ``half``: (2,) [m] its
    half length and half width."""
    if reading.cop is None:
        return False
    hx, hy = float(half[0]), float(half[1])
    return _cornered(_cop_in_sole(reading, hx, hy), hx, hy, corner)


def contact_motion(reading: SoleReading, half: np.ndarray) -> tuple[float, float]:
    """How fast a sole's contact slides [m/s], and the friction [-] it slides at.

    The load is spread over the sole's four corners so that it presses at the CoP (the
    CoP's bilinear weights ``w_i`` in the sole, ``sum w_i = 1``; a CoP on an edge loads
    that edge's two corners only). The contact's speed is ``S = sum w_i |v_i|``, ``v_i``
    the sole's velocity at corner ``i``: a sole turning about the corner it stands on, or
    rolling about the edge it stands on, has ``S = 0`` however fast its centre moves.

    Each corner that slides carries ``mu`` times its load (Coulomb), so the power the
    floor's friction dissipates, ``D = -(f_xy . v_cop + moment spin)``, is ``mu f_z S``:
    the friction is ``D / (f_z S)``, never below the force ratio ``r`` (``|f_xy| <= mu f_z``
    whatever the motion). In translation it is ``r``; a sole pivoting on its heel while
    its toe slides carries far less than ``mu`` as a net force (its ratio mixes the corner
    that holds with the one that slides). Whatever the pressure under the sole,
    ``r <= mu <= D / (f_z |v_cop|)`` (the load-weighted mean of the contact points'
    velocities is ``v_cop``). Four corners carry a CoP in a one-parameter family of shares
    (``w + t (1, -1, 1, -1)``, ``w`` the bilinear weights, ``S``'s); the friction is read
    as ``D / (f_z S_max)`` with the share that moves fastest: in that bracket and never
    above ``mu`` whatever the floor's split (a sole on three corners, or on four), ``mu``
    itself when the corners carry that share.

    Args:
        reading: the sole's reading.
        half: (2,) [m] the sole's half length and half width.
    """
    hx, hy = float(half[0]), float(half[1])
    return _motion(reading, hx, hy, _cop_in_sole(reading, hx, hy))


def _motion(reading: SoleReading, hx: float, hy: float, frame: _Frame) -> tuple[float, float]:
    """`contact_motion` with the sole's half sizes and its CoP in the sole given."""
    # scalar arithmetic: this runs for every sole at every control tick
    vx, vy, w = float(reading.velocity[0]), float(reading.velocity[1]), float(reading.spin)
    co, si, dx, dy, ux, uy = frame
    ux, uy = min(max(ux, 0.0), 1.0), min(max(uy, 0.0), 1.0)
    speed = 0.0
    weights, speeds = [0.0] * 4, [0.0] * 4
    for i, (sx, sy) in enumerate(_SIGNS):
        weights[i] = (ux if sx > 0 else 1.0 - ux) * (uy if sy > 0 else 1.0 - uy)
        ox, oy = co * sx * hx - si * sy * hy, si * sx * hx + co * sy * hy  # corner - centre
        speeds[i] = math.hypot(vx - w * oy, vy + w * ox)
        speed += weights[i] * speeds[i]
    r = reading.ratio
    fz = float(reading.force[2])
    if w == 0.0 or speed <= 0.0 or fz <= 0.0:
        return speed, r  # without a spin the friction dissipated is at most r (Cauchy-Schwarz)
    f = reading.force
    dissipated = -(float(f[0]) * (vx - w * dy) + float(f[1]) * (vy + w * dx) + reading.moment * w)
    # four corners carry a CoP in a one-parameter family of shares, w + t (1, -1, 1, -1)
    # (the bilinear ones at t = 0; a sole on three corners at an end): the friction is read
    # with the share that moves fastest, never above mu whichever the floor's split is
    c = speeds[0] - speeds[1] + speeds[2] - speeds[3]
    most = speed + max(c * min(weights[1], weights[3]), -c * min(weights[0], weights[2]))
    return speed, max(r, dissipated / (fz * most))


SLIP_KINDS = ("slide", "creep")


@dataclass(frozen=True)
class Slip:
    """A detected slip.

    Attributes:
        sole: which sole (the key it was observed under).
        t_start: [s] a slide: the first reading above ``slip_speed`` of the streak; a
            creep: the first reading that counted in its path.
        t: [s] when it was detected.
        position: (2,) [m] where the sole was.
        ratio: [-] the friction it slid at
            ([`contact_motion`][slipwalk.estimation.estimator.contact_motion], never above
            the floor's ``mu``): a slide, the most of its streak (raised while it goes on);
            a creep, the mean over its path (weighted by distance).
        kind: ``"slide"`` (the speed rule) or ``"creep"`` (the distance rule).
    """

    sole: str
    t_start: float
    t: float
    position: tuple[float, float]
    ratio: float
    kind: str = "slide"


class _Streak:
    """One sole's readings while it stands: fast ones in a row (a slide in the making),
    still ones in a row, and the creep path of the contact (slower than a slide)."""

    __slots__ = (
        "fast", "still", "high", "cells", "start", "sliding", "slip", "path", "work", "since",
        "last",
    )  # fmt: skip

    def __init__(self) -> None:
        self.fast = self.still = 0
        self.high = 0.0  # the most friction read in the fast streak, on its cells
        self.cells: list[tuple[int, int]] = []  # the map's cells under the sole then
        self.start = 0.0
        self.sliding = False
        self.slip = -1  # the slide's index in the estimator's slips, while it goes on
        self.lift()

    def lift(self) -> None:
        """A new contact begins (the sole is unloaded or in swing): no creep yet."""
        self.path = self.work = 0.0  # [m], [m] the creep's distance and friction x distance
        self.since = self.last = math.nan  # [s] its first counted reading, the last reading


class FrictionEstimator:
    """Estimate the floor's friction on line from the soles' readings.

    Args:
        params: the detection rule and what the MPC is given.
        half: (2,) [m] the soles' half length and half width (their box on the map).
        mass: [kg] the robot's mass (``min_load`` is a fraction of its weight).

    Attributes:
        map: the friction map.
        slips: every slip detected, in order.
    """

    def __init__(self, params: EstimatorParams, half: np.ndarray, mass: float) -> None:
        if not isinstance(params, EstimatorParams):
            raise ParameterError("params", params, "an EstimatorParams")
        self.params = params
        self.half = np.asarray(half, dtype=float).reshape(2)
        if not np.all(self.half > 0):
            raise ParameterError("half", self.half, "(2,) half sizes > 0 [m]")
        self.min_force = params.min_load * check_positive("mass", mass) * GRAVITY  # [N]
        self.map = FrictionMap(params.cell, params.tolerance)
        self.slips: list[Slip] = []
        self.t = 0.0  # [s] the last reading
        self._streak: dict[str, _Streak] = {}

    @property
    def last_slip(self) -> Slip | None:
        return self.slips[-1] if self.slips else None

    def observe(self, t: float, soles: Mapping[str, SoleReading]) -> list[Slip]:
        """Read every sole at ``t`` [s]; the slips detected at this reading."""
        p, new = self.params, []
        hx, hy = float(self.half[0]), float(self.half[1])
        self.t = t
        for name, s in soles.items():
            streak = self._streak.get(name)
            if streak is None:
                streak = self._streak[name] = _Streak()
            frame = None
            if s.contact and not s.force[2] < self.min_force:
                frame = _cop_in_sole(s, hx, hy)
                if s.cop is not None and _cornered(frame, hx, hy, p.corner):
                    frame = None
            if frame is None:  # no evidence: unloaded, in swing, or on one corner
                streak.fast = streak.still = 0
                streak.high, streak.sliding = 0.0, False
                streak.lift()
                continue
            v, mu = _motion(s, hx, hy, frame)
            dt, streak.last = t - streak.last, t  # NaN at the contact's first reading
            if v > p.slip_speed:
                streak.still = 0
                if streak.fast == 0:
                    streak.start, streak.high = t, 0.0
                streak.fast += 1
                # every reading is at most the mu of the floor under the sole
                # (contact_motion), the nearer the more of it slides: a slide carries the
                # most its streak read on the same cells (moved onto others, it may be
                # on another floor: what it read before says nothing of theirs)
                cells = self.map.keys(s.position, self.half)
                if cells != streak.cells:
                    streak.cells, streak.high, streak.slip = cells, 0.0, -1
                was, streak.high = streak.high, max(streak.high, mu)
                if streak.sliding:  # a slide goes on: a reading above it raises it
                    self.map.slid(s.position, self.half, streak.high, t, was)
                    if streak.high > was and streak.slip >= 0:
                        self.slips[streak.slip] = replace(
                            self.slips[streak.slip], ratio=streak.high
                        )
                elif streak.fast >= p.slip_ticks:
                    streak.sliding = True
                    streak.path = streak.work = 0.0  # what crept so far is part of the slide
                    new.append(self._slip(name, s, streak.start, t, streak.high, "slide"))
                    streak.slip = len(self.slips) - 1
                continue
            streak.fast, streak.sliding, streak.high = 0, False, 0.0
            if v < p.stick_speed:
                streak.still += 1
                if streak.still >= p.hold_ticks:
                    self.map.held(s.position, self.half, s.ratio, t)
                continue
            streak.still = 0
            if dt > 0.0:  # a creep: slower than a slide, not still; its path adds up
                if streak.path == 0.0:
                    streak.since = t
                streak.path += v * dt
                streak.work += mu * v * dt
                if streak.path >= p.creep_distance:
                    ratio = streak.work / streak.path
                    new.append(self._slip(name, s, streak.since, t, ratio, "creep"))
                    streak.path = streak.work = 0.0
        return new

    def _slip(
        self, name: str, s: SoleReading, start: float, t: float, ratio: float, kind: str
    ) -> Slip:
        """Record a slip of sole ``name`` read as ``s`` at ``t`` [s] at friction ``ratio``."""
        self.map.slid(s.position, self.half, ratio, t)
        where = (float(s.position[0]), float(s.position[1]))
        slip = Slip(name, start, t, where, ratio, kind)
        self.slips.append(slip)
        return slip

    def unknown(self, prior: float, t: float | None = None) -> float:
        """The value of a cell nobody walked on, whose prior is ``prior``, at ``t`` [s]
        (default: the last reading's time)."""
        t = self.t if t is None else t
        last = self.last_slip
        if last is None:
            return prior
        # capped: past e^700 the rise has long reached the prior (and exp would overflow)
        rise = math.exp(min(self.params.recovery * max(t - last.t, 0.0), 700.0))
        return min(prior, (1.0 - self.params.margin) * last.ratio * rise)

    def value(self, centre: np.ndarray, prior: float, t: float | None = None) -> float:
        """The friction [-] the MPC and the cones assume for a sole at ``centre`` (2,)
        [m] at ``t`` [s] (default: the last reading's), where the prior (what the MPC was
        told) is ``prior``."""
        u = self.unknown(prior, t)
        keep = 1.0 - self.params.margin
        out = math.inf
        for cell in self.map.under(centre, self.half):
            if cell is None:
                v = u
            elif cell.slips:
                v = keep * cell.upper
            else:
                v = max(cell.lower, u)
            out = min(out, v)
        return min(out, prior)

    def uncertain(self, t: float | None = None) -> bool:
        """Whether a slip was detected within the last ``unsure`` seconds at ``t`` [s]
        (default: the last reading's time)."""
        t = self.t if t is None else t
        last = self.last_slip
        return last is not None and t - last.t <= self.params.unsure

    def bounds(self, centre: np.ndarray) -> tuple[float, float]:
        """(lower, upper) on the lowest friction under a sole at ``centre`` (2,) [m]."""
        return self.map.bounds(centre, self.half)


__all__ = ["SLIP_KINDS", "FrictionEstimator", "Slip", "SoleReading", "contact_motion", "on_corner"]
