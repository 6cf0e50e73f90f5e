"""The friction estimator: contact readings in, a friction map and conservative values out.

Every control tick the robot's loop hands
[`FrictionEstimator.observe`][slipwalk.estimation.estimator.FrictionEstimator.observe] one
[`SoleReading`][slipwalk.estimation.estimator.SoleReading] per sole: what a force-torque sensor
and the kinematics measure. A loaded sole's force ratio ``r = |f_xy| / f_z`` is evidence about
the floor under it (the rule of
[`EstimatorParams`][slipwalk.estimation.params.EstimatorParams]): held still, ``mu >= r``;
sliding, ``mu <= r`` (Coulomb: a sliding sole carries exactly the floor's ``mu``), written into
the [`FrictionMap`][slipwalk.estimation.map.FrictionMap].

What the MPC and the controller's friction cones are given for a sole at a place
([`FrictionEstimator.value`][slipwalk.estimation.estimator.FrictionEstimator.value]), from the
prior ``p`` there (what the MPC was told):

- a cell where a sole slid: ``(1 - margin) * upper``;
- a cell walked on without a slip: ``max(lower, u)``, ``u`` the unknown cells' value;
- a cell nobody walked on: ``u = p``, or after a slip ``min(p, (1 - margin) r_last
  exp(recovery (t - t_last)))``, ``r_last`` the ratio of the last slip, ``t_last`` when it
  was detected (the walk speeds up again past a slippery stretch);

and for a sole, the least over the cells under it, never above the prior there (what the
MPC was told stays an upper bound: a drop it was told of in advance holds, however
grippy the cell was before).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError
from ..params import GRAVITY, check_positive
from .map import FrictionMap
from .params import EstimatorParams


@dataclass(frozen=True)
class SoleReading:
    """One sole at one control tick, as the robot measures it.

    Attributes:
        force: (3,) [N] the floor's force on the sole, world frame (z up).
        velocity: (2,) [m/s] the sole's horizontal velocity (kinematics).
        position: (2,) [m] the sole's centre.
        contact: the sole is meant to stand (not in swing) and touches the floor.
    """

    force: np.ndarray
    velocity: np.ndarray
    position: np.ndarray
    contact: bool = True

    @property
    def ratio(self) -> float:
        """``|f_xy| / f_z`` [-] (inf without a normal force)."""
        fz = float(self.force[2])
        return math.hypot(float(self.force[0]), float(self.force[1])) / fz if fz > 0 else math.inf

    @property
    def speed(self) -> float:
        """[m/s] horizontal speed."""
        return math.hypot(float(self.velocity[0]), float(self.velocity[1]))


@dataclass(frozen=True)
class Slip:
    """A detected slip.

    Attributes:
        sole: which sole (the key it was observed under).
        t_start: [s] the first reading above ``slip_speed`` of the streak.
        t: [s] when it was detected (``slip_ticks`` readings later).
        position: (2,) [m] where the sole was.
        ratio: [-] the least force ratio of the streak (the floor's ``mu`` or below).
    """

    sole: str
    t_start: float
    t: float
    position: tuple[float, float]
    ratio: float


class _Streak:
    """One sole's readings in a row: fast ones (a slip in the making), still ones."""

    __slots__ = ("fast", "still", "low", "start", "sliding")

    def __init__(self) -> None:
        self.fast = self.still = 0
        self.low = math.inf  # least ratio of the fast streak
        self.start = 0.0
        self.sliding = False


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
        self.t = t
        for name, s in soles.items():
            streak = self._streak.get(name)
            if streak is None:
                streak = self._streak[name] = _Streak()
            if not s.contact or s.force[2] < self.min_force:
                streak.fast = streak.still = 0
                streak.low, streak.sliding = math.inf, False
                continue
            r, v = s.ratio, s.speed
            if v > p.slip_speed:
                streak.still = 0
                if streak.fast == 0:
                    streak.start, streak.low = t, math.inf
                streak.fast += 1
                streak.low = min(streak.low, r)
                if streak.sliding:  # a slide goes on: every reading bounds mu
                    self.map.slid(s.position, self.half, r, t)
                elif streak.fast >= p.slip_ticks:
                    streak.sliding = True
                    self.map.slid(s.position, self.half, streak.low, t)
                    where = (float(s.position[0]), float(s.position[1]))
                    slip = Slip(name, streak.start, t, where, streak.low)
                    self.slips.append(slip)
                    new.append(slip)
            else:
                streak.fast, streak.sliding, streak.low = 0, False, math.inf
                if v < p.stick_speed:
                    streak.still += 1
                    if streak.still >= p.hold_ticks:
                        self.map.held(s.position, self.half, r, t)
                else:
                    streak.still = 0
        return new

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


__all__ = ["FrictionEstimator", "Slip", "SoleReading"]
