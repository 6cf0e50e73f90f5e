"""What the torque controller is asked to do at one control tick.

The references are plain arrays that the caller fills in place every tick (no objects
are made per tick), e.g. [`PatternReferences`][slipwalk.physics.humanoid.wbc.reference.PatternReferences]
from the walk's control-rate references (a pattern replayed or planned in the loop).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ....params import check_positive
from ..model import FEET


def _v3() -> np.ndarray:
    return np.zeros(3)


@dataclass(slots=True, eq=False)
class SoleReference:
    """One sole at one tick.

    Attributes:
        swing: the plan has this sole in the air now.
        position, velocity, acceleration: (3,) [m], [m/s], [m/s²] the sole centre's
            desired motion (used in swing; z = 0 on the floor).
        yaw, yaw_rate, yaw_acceleration: [rad], [rad/s], [rad/s²] its heading.
        mu: [-] the friction the planner was told under this sole (the controller's
            cones use ``mu * friction_margin``).
        liftoff_in: [s] time left before this sole's planned lift-off (inf: none soon);
            the controller unloads the sole over the last ``lift_ramp`` of it.
        swing_progress: [-] elapsed share of the swing, 0 to 1 (0 on the floor).
    """

    swing: bool = False
    position: np.ndarray = field(default_factory=_v3)
    velocity: np.ndarray = field(default_factory=_v3)
    acceleration: np.ndarray = field(default_factory=_v3)
    yaw: float = 0.0
    yaw_rate: float = 0.0
    yaw_acceleration: float = 0.0
    mu: float = 1.0
    liftoff_in: float = float("inf")
    swing_progress: float = 0.0


@dataclass(slots=True, eq=False)
class TickReference:
    """The whole robot at one tick.

    Attributes:
        com, com_velocity, com_acceleration: (3,) [m], [m/s], [m/s²] the planned CoM
            (z: the LIPM's constant height).
        zmp: (2,) [m] the planned ZMP (the DCM feedback moves it).
        heading: [rad] the yaw the pelvis and the torso face.
        soles: side -> [`SoleReference`][slipwalk.physics.humanoid.wbc.reference.SoleReference] (``right``, ``left``).
        t: [s] the reference's time (for logs).
    """

    com: np.ndarray = field(default_factory=_v3)
    com_velocity: np.ndarray = field(default_factory=_v3)
    com_acceleration: np.ndarray = field(default_factory=_v3)
    zmp: np.ndarray = field(default_factory=lambda: np.zeros(2))
    heading: float = 0.0
    soles: dict[str, SoleReference] = field(
        default_factory=lambda: {s: SoleReference() for s in FEET}
    )
    t: float = 0.0


def mean_angle(a: float, b: float) -> float:
    """[rad] the circular mean of two angles."""
    return math.atan2(math.sin(a) + math.sin(b), math.cos(a) + math.cos(b))


class PatternReferences:
    """[`TickReference`][slipwalk.physics.humanoid.wbc.reference.TickReference] at every tick of a pattern: a run planned beforehand, or
    one the MPC plans in the loop (its arrays filled one sample ahead of the ticks).

    Args:
        ref: the control-rate references (``slipwalk.physics.control.ControlTrajectory``).
        swing: (n, 2) the planned swing flags per (right, left).
        since: (n, 2) [s] time since lift-off per (right, left).
        share: (n, 2) [-] the planned share of the weight per (right, left).
        single_support: [s] the planned swing duration.
        double_support: [s] the planned double-support duration.
        mu: side -> (n,) [-] the friction the planner was told under each sole.
        durations: (n, 2) [s] each tick's planned swing duration per (right, left), 0 when
            not in swing (adaptive step timing: `Pattern.swing_duration`); None: every
            swing lasts ``single_support``.
        liftoff_wait: [s] at most, at most one MPC sample: how long a planned lift-off
            waits for the plan's ZMP to enter the stance sole (0: it lifts on time).
        half_foot: (2,) [m] the half length and width of the sole box the plan's ZMP is
            bounded in (the LIPM's ``half_foot``); None: no wait.
        swing_speed: [m/s] a lift-off waits only while the swing can still cover its
            travel (from where the sole rests to ``ref.target``) at this mean speed.

    A sole's time to its lift-off is read from the plan's weight share: in double support
    the trailing sole (not ``ref.side``) hands its share over linearly and lifts when it
    reaches zero, so ``liftoff_in = share * double_support``; a robot at rest keeps both
    shares at 1/2 and lifts nothing.

    The jerk MPC's ZMP is continuous and bounded at the sample instants only: over the
    first single-support sample it moves from the double-support box into the stance sole,
    outside that sole at first (the whole sample on G1: 6 to 9 cm at lift-off). A robot on
    one sole cannot put its CoP there, so the lifting sole stays on the floor (a contact)
    until the plan's ZMP is in the stance sole, at most ``liftoff_wait`` and as long as
    the swing still covers its travel, from where the sole rests to the plan's target, at
    ``swing_speed`` (a long step's swing has no time to give: on G1 the wait then made the
    swing leg's torques saturate; twice the feet's distance along the stance sole, the
    travel of a straight gait's swing, overstates a turned plan's outer swing, 0.49 m for
    0.45, and understates a straight gait's first, 0.41 m for 0.46); its force ramps
    down over the controller's ``lift_ramp`` before that instant instead of before the
    double support's end. The swing then runs on the plan's swing references compressed
    into the time left: ``tau = (since - wait) D / (D - wait)`` for a swing of ``D``.
    """

    def __init__(
        self,
        ref: Any,
        swing: np.ndarray,
        since: np.ndarray,
        share: np.ndarray,
        single_support: float,
        double_support: float,
        mu: dict[str, np.ndarray],
        durations: np.ndarray | None = None,
        liftoff_wait: float = 0.0,
        half_foot: Any = None,
        swing_speed: float = 1.0,
    ) -> None:
        self.ref, self.swing, self.since, self.share = ref, swing, since, share
        self.T, self.ds = single_support, double_support
        self.durations = durations
        self.mu = mu
        self.tick = TickReference()
        self.wait = float(liftoff_wait) if half_foot is not None else 0.0
        self.swing_speed = check_positive("swing_speed", swing_speed)
        self.half = np.array(half_foot if half_foot is not None else (0.0, 0.0), dtype=float)
        # per sole (right, left), this swing: the tick its lift-off waits for (None: not
        # known yet) and [s] the planned swing's time when it lifted (None: not yet)
        self.entry: list[int | None] = [None, None]
        self.lifted: list[float | None] = [None, None]

    def __len__(self) -> int:
        return int(self.ref.n)

    def at(self, i: int) -> TickReference:
        """The references of tick ``i`` (the same object, refilled)."""
        r, out = self.ref, self.tick
        out.t = float(r.t[i])
        out.com[:] = r.com[i]
        out.com_velocity[:] = r.dcom[i]
        out.com_acceleration[:] = r.ddcom[i]
        out.zmp[:] = r.cop[i]
        double = r.phase[i] == "DS"
        for k, s in enumerate(FEET):
            o = out.soles[s]
            p, v, a = r.feet[s]
            o.swing = bool(self.swing[i, k])
            o.position[:] = p[i]
            o.velocity[:] = v[i]
            o.acceleration[:] = a[i]
            o.yaw = float(r.yaw[s][i])
            o.yaw_rate = float(r.yaw_rate[s][i])
            o.yaw_acceleration = float(r.yaw_acceleration[s][i])
            o.mu = float(self.mu[s][i])
            trailing = double and r.side[i] != s
            o.liftoff_in = float(self.share[i, k]) * self.ds if trailing else float("inf")
            if trailing and o.liftoff_in < self.wait:
                # the double support ends within this sample: if its plan's ZMP is outside
                # the leading sole then, the lift-off will wait (the sole is not unloaded yet)
                end = min(i + round(o.liftoff_in * r.rate), r.n - 1)
                lead = r.side[i]
                if not self._inside(end, lead) and self._slack(i, i, s, self.T) > 0.0:
                    o.liftoff_in += self.wait
            T = self.T if self.durations is None else float(self.durations[i, k]) or self.T
            o.swing_progress = min(float(self.since[i, k]) / T, 1.0) if o.swing else 0.0
            if self.wait > 0.0:
                self._wait(i, k, o, T)
        out.heading = mean_angle(out.soles["right"].yaw, out.soles["left"].yaw)
        return out

    def _inside(self, i: int, stance: str) -> bool:
        """Whether the plan's ZMP at tick ``i`` is in the ``stance`` sole's box."""
        r = self.ref
        dx, dy = r.cop[i] - r.feet[stance][0][i, :2]
        c, s = math.cos(r.yaw[stance][i]), math.sin(r.yaw[stance][i])
        tol = 1e-6  # [m] the MPC's own bound is met to its solver's tolerance
        return (
            abs(c * dx + s * dy) <= self.half[0] + tol
            and abs(c * dy - s * dx) <= self.half[1] + tol
        )

    def _slack(self, i: int, i0: int, side: str, D: float) -> float:
        """[s] how long the lift-off of ``side`` (at rest at tick ``i0``) may wait: its
        swing of ``D`` still covers its travel, from where it rests to where tick ``i``'s
        plan lands it (``ref.target``), at ``swing_speed``; 0 where no plan says."""
        x0, y0 = self.ref.feet[side][0][i0, :2].tolist()
        tx, ty = self.ref.target[i].tolist()
        if not (math.isfinite(tx) and math.isfinite(ty)):
            return 0.0
        return D - math.hypot(tx - x0, ty - y0) / self.swing_speed

    def _wait(self, i: int, k: int, o: SoleReference, D: float) -> None:
        """Sole ``k`` planned in swing: held until the plan's ZMP is in the stance sole, then
        on the swing references compressed into the time left (see the class)."""
        if not o.swing:
            self.entry[k] = self.lifted[k] = None
            return
        r, side, since = self.ref, FEET[k], float(self.since[i, k])
        rate = float(r.rate)
        if self.lifted[k] is None:
            if self.entry[k] is None:  # the swing's first tick: the rows of its sample are planned
                stance, j = FEET[1 - k], i
                slack = self._slack(i, i - round(since * rate), side, D)
                end = min(i + round((min(self.wait, slack) - since) * rate), r.n - 1)
                while j < end and not self._inside(j, stance):
                    j += 1
                self.entry[k] = j
            entry = self.entry[k]
            assert entry is not None  # set above
            if i < entry:
                i0 = i - round(since * rate)  # the planned lift-off: the sole rests there
                o.swing, o.swing_progress = False, 0.0
                o.position[:] = r.feet[side][0][i0]
                o.velocity[:] = 0.0
                o.acceleration[:] = 0.0
                o.yaw, o.yaw_rate, o.yaw_acceleration = float(r.yaw[side][i0]), 0.0, 0.0
                o.liftoff_in = (entry - i) / rate
                return
            self.lifted[k] = since
        wait = self.lifted[k]
        if not wait:
            return
        f = D / max(D - wait, 1.0 / rate)  # the swing's speed-up
        tau = min((since - wait) * f, since)
        x = i - (since - tau) * rate  # the tick of the plan's swing at tau, between two rows
        j0 = int(x)
        w = x - j0
        j1 = min(j0 + 1, i)
        p, v, a = r.feet[side]
        o.position[:] = (1.0 - w) * p[j0] + w * p[j1]
        o.velocity[:] = f * ((1.0 - w) * v[j0] + w * v[j1])
        o.acceleration[:] = f * f * ((1.0 - w) * a[j0] + w * a[j1])
        y, dy, ddy = r.yaw[side], r.yaw_rate[side], r.yaw_acceleration[side]
        o.yaw = float((1.0 - w) * y[j0] + w * y[j1])
        o.yaw_rate = f * float((1.0 - w) * dy[j0] + w * dy[j1])
        o.yaw_acceleration = f * f * float((1.0 - w) * ddy[j0] + w * ddy[j1])
        o.swing_progress = min(tau / D, 1.0)


__all__ = ["PatternReferences", "SoleReference", "TickReference", "mean_angle"]
