"""What the torque controller is asked to do at one control tick.

The references are plain arrays that the caller fills in place every tick (no objects
are made per tick): from a pattern computed beforehand
(:func:`tick_references`) or from an MPC running in the loop.
"""

from __future__ import annotations

from dataclasses import dataclass, field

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
        soles: side -> :class:`SoleReference` (``right``, ``left``).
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
    return float(np.arctan2(np.sin(a) + np.sin(b), np.cos(a) + np.cos(b)))


class PatternReferences:
    """:class:`TickReference` at every tick of a pattern computed beforehand.

    Args:
        ref: the control-rate references (``slipwalk.physics.control.ControlTrajectory``).
        swing: (n, 2) planned swing flags per (right, left).
        swing_time: (n, 2) [s] time since lift-off per (right, left).
        single_support: [s] the planned swing duration.
        mu: side -> (n,) [-] the friction the planner was told under each sole, or one
            (n,) array for both.
    """

    def __init__(
        self,
        ref,
        swing: np.ndarray,
        swing_time: np.ndarray,
        single_support: float,
        mu,
    ) -> None:
        self.ref, self.swing, self.since, self.T = ref, swing, swing_time, single_support
        self.mu = mu if isinstance(mu, dict) else {s: np.asarray(mu) for s in FEET}
        n = ref.n
        dt = 1.0 / ref.rate
        # [s] to each sole's next lift-off: ticks to the next False -> True swing edge
        self.liftoff_in = {}
        for k, s in enumerate(FEET):
            out = np.full(n, np.inf)
            nxt = np.inf
            for i in range(n - 1, -1, -1):
                if swing[i, k] and (i == 0 or not swing[i - 1, k]):
                    nxt = i
                out[i] = (nxt - i) * dt if not swing[i, k] else 0.0
            self.liftoff_in[s] = out
        self.tick = TickReference()

    def __len__(self) -> int:
        return self.ref.n

    def at(self, i: int) -> TickReference:
        """The references of tick ``i`` (the same object, refilled)."""
        r, out = self.ref, self.tick
        out.t = float(r.t[i])
        out.com[:] = r.com[i]
        out.com_velocity[:] = r.dcom[i]
        out.com_acceleration[:] = r.ddcom[i]
        out.zmp[:] = r.cop[i]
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
            o.liftoff_in = float(self.liftoff_in[s][i])
            o.swing_progress = min(float(self.since[i, k]) / self.T, 1.0) if o.swing else 0.0
        out.heading = mean_angle(out.soles["right"].yaw, out.soles["left"].yaw)
        return out


__all__ = ["PatternReferences", "SoleReference", "TickReference", "mean_angle"]
