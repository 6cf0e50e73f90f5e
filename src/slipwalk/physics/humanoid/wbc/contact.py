"""The contact model: each sole on the floor is its four corner points, each point's
force in a linearised friction cone, and the switching of a sole on and off the floor.

A corner force ``f_k`` (world axes) acts at ``r_k`` from the sole site; the sole's
wrench at the site is ``w = W f`` with ``W = [I I I I; [r_1]x ... [r_4]x]`` (6, 12),
and its generalised force ``J^T W f`` (``J`` the site's 6-row Jacobian). The cone of a
corner is the polygon of ``facets`` sides inscribed in the circle of radius
``mu' = mu * margin``, its apex at the corner's least normal force ``f_min``:
``n_j . f_t <= mu' cos(pi / facets) (f_z - f_min)`` for the outward normals ``n_j``
(turned with the sole). Inscribed, its vertices are on the circle, so a corner's ratio
and therefore a sole's total (a sum of vectors in one convex cone) stay within ``mu'``,
the cone the controller was given; circumscribed, the vertices reached
``mu' / cos(pi / facets)`` (1.08 mu' with 8 sides), and the forward direction is a
vertex. The apex at ``f_min``: a corner barely pressed holds no friction, and a sole's
total ratio stays ``mu' 4 f_min / F_z`` below ``mu'``, a margin against an absolute
error of the tangential force that grows as the sole's load ``F_z`` shrinks. The
simulator's soft contact lifts a barely pressed corner off (at zero depth a corner
carries about ``Jdot qd / R``, tens of newtons on Talos' foot); a light sole in double
support, left on an edge with its tangential force unchanged, then slides at mu
(docs/guide/stress.md, seed 20270202's Talos 97). Four such corners bound the twist
about the vertical:
``|M_z| <= sum_k mu' (f_zk - f_min) |r_k|``.
"""

from __future__ import annotations

import math

import numpy as np

from ..model import FEET


def corners(length: float, width: float) -> np.ndarray:
    """(4, 3) [m] the sole's corners in its own frame (site at the centre, z = 0)."""
    a, b = length / 2, width / 2
    return np.array([[a, b, 0.0], [a, -b, 0.0], [-a, -b, 0.0], [-a, b, 0.0]])


def cone_normals(facets: int) -> np.ndarray:
    """(facets, 2) unit outward normals of the cone's sides, in the sole's frame."""
    a = 2 * np.pi * (np.arange(facets) + 0.5) / facets
    return np.column_stack([np.cos(a), np.sin(a)])


def cone_rows(normals: np.ndarray, yaw: float, mu: float, out: np.ndarray) -> np.ndarray:
    """The cone of one corner, ``G f <= 0``: (facets, 3) rows into ``out``, the normals
    (facets, 2) turned by the sole's ``yaw`` [rad], the polygon inscribed in the circle of
    friction ``mu`` (margin included): ``G[:, 2] = -mu cos(pi / facets)``."""
    c, s = math.cos(yaw), math.sin(yaw)
    np.matmul(normals, ((c, s), (-s, c)), out=out[:, :2])
    out[:, 2] = -mu * math.cos(math.pi / len(normals))
    return out


class ContactSwitch:
    """Which soles the QP holds on the floor, and the cap on their normal force.

    A sole planned to lift is unloaded before it does: its corners' largest normal force
    ramps linearly to zero over the last ``lift_ramp`` [s] before the planned lift-off,
    from ``lift_from`` [N] (a corner's share of the whole weight: the ramp then unloads
    the sole whatever it carries; from the loose ``full`` cap it would bind only in its
    last ticks, and a sole still carrying a tenth of the weight would drop it in two),
    then the sole becomes a swing task. A swinging sole lands when the floor pushes it
    (its measured normal force above ``touchdown_force`` [N]) in the second half of its
    swing or after its planned landing, or at the latest ``late_landing`` [s] after the
    planned landing; its cap then ramps up from ``land_floor`` of the full cap over
    ``land_ramp`` [s]. The ramps keep the forces continuous: no sole gets or loses its
    load in one tick.
    """

    def __init__(
        self,
        dt: float,
        full: float,
        lift_ramp: float,
        land_ramp: float,
        land_floor: float,
        touchdown_force: float,
        late_landing: float,
        lift_from: float | None = None,
    ) -> None:
        self.dt, self.full = dt, full
        self.lift_from = full if lift_from is None else min(lift_from, full)
        self.lift_ramp, self.land_ramp, self.land_floor = lift_ramp, land_ramp, land_floor
        self.touchdown_force, self.late_landing = touchdown_force, late_landing
        self.on = dict.fromkeys(FEET, True)
        self.since_landing = dict.fromkeys(FEET, np.inf)  # [s] since touch-down
        self.late = dict.fromkeys(FEET, 0.0)  # [s] planned on the floor, still in the air
        self.cap = dict.fromkeys(FEET, full)  # [N] largest normal force per corner

    def reset(self) -> None:
        """Both soles on the floor, fully loaded."""
        for s in FEET:
            self.on[s], self.since_landing[s], self.late[s] = True, np.inf, 0.0
            self.cap[s] = self.full

    def update(self, soles, normal: dict[str, float]) -> None:
        """One tick: ``soles`` side -> [`SoleReference`][slipwalk.physics.humanoid.wbc.reference.SoleReference], ``normal``
        side -> [N] the measured normal force."""
        for s in FEET:
            r = soles[s]
            if self.on[s]:
                # the plan's lift-off; a sole that landed early (the second half of its
                # planned swing) stays down
                if r.swing and r.swing_progress < 0.5:
                    self.on[s] = False
                    self.late[s] = 0.0
                else:
                    self.since_landing[s] += self.dt
            else:
                landing = r.swing_progress > 0.5 or not r.swing
                if not r.swing:
                    self.late[s] += self.dt
                if (landing and normal[s] > self.touchdown_force) or (
                    self.late[s] > self.late_landing
                ):
                    self.on[s], self.since_landing[s] = True, 0.0
            if self.on[s]:
                land = self.land_floor + (1.0 - self.land_floor) * min(
                    self.since_landing[s] / self.land_ramp, 1.0
                )
                self.cap[s] = self.full * land
                if not r.swing and r.liftoff_in < self.lift_ramp:
                    lift = max(r.liftoff_in / self.lift_ramp, 0.0)
                    self.cap[s] = min(self.cap[s], self.lift_from * lift)
            else:
                self.cap[s] = 0.0

    @property
    def contacts(self) -> list[str]:
        """The soles held on the floor, in `FEET` order."""
        return [s for s in FEET if self.on[s]]


__all__ = ["ContactSwitch", "cone_normals", "cone_rows", "corners"]
