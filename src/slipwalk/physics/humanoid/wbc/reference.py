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

    A sole's time to its lift-off is read from the plan's weight share: in double support
    the trailing sole (not ``ref.side``) hands its share over linearly and lifts when it
    reaches zero, so ``liftoff_in = share * double_support``; a robot at rest keeps both
    shares at 1/2 and lifts nothing.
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
    ) -> None:
        self.ref, self.swing, self.since, self.share = ref, swing, since, share
        self.T, self.ds = single_support, double_support
        self.durations = durations
        self.mu = mu
        self.tick = TickReference()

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
            T = self.T if self.durations is None else float(self.durations[i, k]) or self.T
            o.swing_progress = min(float(self.since[i, k]) / T, 1.0) if o.swing else 0.0
        out.heading = mean_angle(out.soles["right"].yaw, out.soles["left"].yaw)
        return out


__all__ = ["PatternReferences", "SoleReference", "TickReference", "mean_angle"]
