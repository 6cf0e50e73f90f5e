"""One tick of the oriented MPC: yaws first, then the references, then the position QP.

[`WalkingMPC`][slipwalk.mpc.controller.WalkingMPC] sends a tick here when its feet have yaws, the
command turns, a footstep plan is given, or ``velocity_tracking = "stride"``; otherwise it keeps the
paper's axis-aligned path. This module prepares the tick
([`prepare`][slipwalk.mpc.turning.prepare]); its QP is
[`OrientedQP`][slipwalk.mpc.oriented.OrientedQP]'s, solving and checking the controller's, as on the
straight path.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..params import MPCParams
from . import footplan
from .gait import Layout
from .orientation import EXTRA_YAWS, Orientation, orient, orient_turn, step_turn
from .oriented import SAME_ANGLE
from .tracking import StrideMemory, turned


@dataclass(slots=True)
class Tick:
    """A prepared tick of the oriented path, in the frame of the stance foot.

    key: (phase, side, plan footsteps left in the horizon or None, planned). theta: the
    oriented parameter vector ([`TickInputs`][slipwalk.mpc.oriented.TickInputs]) in the stance
    frame, whose ``mu`` part a terrain re-solve may overwrite
    ([`mu`][slipwalk.mpc.turning.Tick.mu]). base: (12 + N,) the axis-aligned parameter vector in the
    world (what `Plan.theta` reports). orientation: the yaws (`Orientation.frame` the stance
    foot's). displacement: (2,) [m] the world reference displacement of the sample about to be
    executed and heading_velocity (2,) [m/s] its heading-frame reference (stride memory:
    [`StrideMemory.executed`][slipwalk.mpc.tracking.StrideMemory.executed]). wz: [rad/s] the
    commanded yaw rate. layout: the tick's support layout (a plan that ends changes it).
    """

    key: tuple[int, int, int | None, bool]
    theta: np.ndarray
    base: np.ndarray
    orientation: Orientation
    displacement: np.ndarray
    heading_velocity: np.ndarray
    wz: float
    N: int
    layout: Layout
    rotation: np.ndarray | None  # (2, 2) world -> stance frame; None when the yaw is 0

    @property
    def mu(self) -> np.ndarray:
        """(N,) view of the ``mu`` part of `theta`."""
        r = 10 + 2 * self.N
        return self.theta[r : r + self.N]

    def to_world(self, u: np.ndarray) -> np.ndarray:
        """The decision vector ``[J_x, F_x, J_y, F_y]`` (2 (N + m),) from the stance frame
        to the world."""
        if self.rotation is None:
            return u
        return (self.rotation.T @ u.reshape(2, -1)).reshape(-1)


def prepare(
    params: MPCParams,
    com: np.ndarray,
    stance: np.ndarray,
    previous: np.ndarray,
    yaws: tuple[float, float],
    phase: int,
    side: int,
    command: tuple[float, float, float],
    mu: np.ndarray,
    steps: np.ndarray | None,
    memory: StrideMemory | None,
    contexts,
) -> Tick:
    """Decide the yaws of a tick, its references and its parameter vector.

    com (2, 3); stance, previous (2,) [m]; yaws: (previous, stance) [rad]; command:
    (vx, vy, wz) in the heading frame; mu (N,); steps: (k, 3) the plan's next footsteps
    (x, y, yaw), None without a plan; memory: the stride memory (stride tracking only),
    which records the tick's CoM position. ``contexts(key)`` returns the key's entry: its
    [`OrientedContext`][slipwalk.mpc.oriented.OrientedContext] as ``ctx`` and a ``memo`` slot this
    function keeps ([`TurnMemo`][slipwalk.mpc.turning.TurnMemo],
    [`PlanMemo`][slipwalk.mpc.turning.PlanMemo]). Inputs are trusted (validated by the caller).
    """
    g = params.gait
    N, m, S, T = g.horizon, g.footsteps, g.step_samples, g.sample_time
    planned = steps is not None
    v = (float(command[0]), float(command[1]))
    if steps is not None:
        win = footplan.window(
            (previous[0], previous[1], yaws[0]), (stance[0], stance[1], yaws[1]),
            steps, m + 2 + EXTRA_YAWS,
        )  # fmt: skip
        left = footplan.variant(g, phase, win.steps_left)
        yaw_vector = win.yaws
        v, wz = (0.0, 0.0), 0.0
    else:
        left = None
        wz = float(command[2])
    key = (phase, side, left, planned)
    entry = contexts(key)
    octx = entry.ctx
    world = params.cone.orientation == "world"
    stride = params.velocity_tracking == "stride"
    memo = None
    if planned:
        rel = yaw_vector - yaw_vector[1]
        last_plan = entry.memo
        if isinstance(last_plan, PlanMemo) and last_plan.same(rel) and not world:
            o = last_plan.reuse(yaw_vector)
        else:
            o = orient(octx.yaw, yaw_vector, octx.half, world)
            entry.memo = PlanMemo(rel, o)
    else:
        # On a steady turn the key's yaws relative to its stance foot, and so its rows
        # and its reference in that foot's frame, are those of its last tick: reused.
        d, delta = step_turn(wz, g), yaws[0] - yaws[1]
        memo = entry.memo if isinstance(entry.memo, TurnMemo) else None
        if memo is not None and memo.same(d, delta, v) and not world:
            absolute = yaws[1] + d * _STEPS[: m + 2]
            absolute[0] = yaws[0]
            last = memo.orientation
            o = Orientation(
                absolute, yaws[1], last.phi, last.scale, last.heading_end, last.heading_mid
            )
        else:
            o = orient_turn(octx.yaw, yaws[0], yaws[1], d, octx.half, world)
            memo = entry.memo = TurnMemo(d, delta, v, o)
    frame = o.frame
    R = None
    if frame != 0.0:
        c, s = math.cos(frame), math.sin(frame)
        R = np.array([[c, s], [-s, c]])  # world -> stance frame
    theta = np.empty(10 + 3 * N + 2 * m)
    ref = theta[10 : 10 + 2 * N].reshape(2, N)
    heading_v = _ZERO2
    displacement = _ZERO2
    if stride:
        assert memory is not None
        if planned:
            step = T * footplan.plan_velocity(win.feet, phase, N, S, T).T  # world
        else:
            ramp, steady = memory.ramp(v, d, N)
            heading_v = ramp[:, 0]
            if steady and memo is not None and memo.step is not None:
                local = memo.step
            else:  # the samples' displacements in the stance frame
                local = T * turned(o.heading_mid, ramp)
                if steady and memo is not None:
                    memo.step = local
            step = local if R is None else R.T @ local
        displacement = step[:, 0].copy()
        ref[:] = _turn(R, memory.reference(com[:, 0], step))
    elif planned:
        ref[:] = _turn(R, footplan.plan_velocity(win.feet, phase, N, S, T).T)
    elif memo is not None and memo.reference is not None:
        ref[:] = memo.reference
    else:  # the heading relative to the stance foot: already in the QP's frame
        ref[:] = turned(o.heading_end, np.asarray(v))
        if memo is not None:
            memo.reference = ref.copy()
    if planned:
        theta[10 + 3 * N :] = _turn(R, win.feet[2 : 2 + m].T).ravel()
    else:
        theta[10 + 3 * N :] = 0.0
    base = np.concatenate((com.reshape(6), stance, previous, v, mu))
    if R is None:
        theta[:10] = base[:10]
    else:  # [c_x (3), c_y (3), stance, previous] as (2, 5) rows x and y, turned at once
        theta[_XY] = (R @ base[_XY].reshape(2, 5)).ravel()
    theta[10 + 2 * N : 10 + 3 * N] = mu
    return Tick(key, theta, base, o, displacement, heading_v, wz, N, octx.ctx.layout, R)


class TurnMemo:
    """What a key's last command tick derived from its relative yaws (the per-step turn
    ``d``, the previous foot's yaw minus the stance's ``delta``) and its command ``v``:
    the orientation (its relative parts are reused), and in the stance frame the
    per-sample reference (``"sample"`` tracking) or the samples' reference displacements
    of a steady command (``"stride"``), filled by the first tick that needs them."""

    __slots__ = ("d", "delta", "v", "orientation", "reference", "step")

    def __init__(self, d: float, delta: float, v: tuple[float, float], o: Orientation) -> None:
        self.d, self.delta, self.v, self.orientation = d, delta, v, o
        self.reference: np.ndarray | None = None
        self.step: np.ndarray | None = None

    def same(self, d: float, delta: float, v: tuple[float, float]) -> bool:
        """Whether a tick with these values has this memo's rows and reference."""
        return d == self.d and v == self.v and abs(delta - self.delta) <= SAME_ANGLE


class PlanMemo:
    """A plan tick's orientation and its yaws relative to the stance foot (m + 4,): the
    rows' frames of the key's next tick with the same relative yaws (a turn in place, a
    straight walk) are these."""

    __slots__ = ("rel", "orientation")

    def __init__(self, rel: np.ndarray, o: Orientation) -> None:
        self.rel, self.orientation = rel, o

    def same(self, rel: np.ndarray) -> bool:
        return bool(np.abs(rel - self.rel).max() <= SAME_ANGLE)

    def reuse(self, yaws: np.ndarray) -> Orientation:
        """The orientation of the extended yaw vector ``yaws`` with this memo's frames."""
        last = self.orientation
        m2 = len(last.yaws)
        return Orientation(
            yaws[:m2], float(yaws[1]), last.phi, last.scale, last.heading_end, last.heading_mid
        )


_STEPS = np.arange(-1.0, 64.0)  # previous (overwritten), stance, then one turn per footstep
_STEPS[:2] = 0.0
_STEPS.setflags(write=False)
_ZERO2 = np.zeros(2)
_ZERO2.setflags(write=False)


def _turn(R: np.ndarray | None, v: np.ndarray) -> np.ndarray:
    """(2, k) world vectors ``v`` in the stance frame (``R`` None: the same frame)."""
    return v if R is None else R @ v


_XY = np.array([0, 1, 2, 6, 8, 3, 4, 5, 7, 9])  # the x entries of theta[:10], then the y


__all__ = ["PlanMemo", "Tick", "TurnMemo", "prepare"]
