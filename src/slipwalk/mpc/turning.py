"""One tick of the oriented MPC: yaws first, then the references, then the position QP.

:class:`WalkingMPC` sends a tick here when its feet have yaws, the command turns, a
footstep plan is given, or ``velocity_tracking = "stride"``; otherwise it keeps the
paper's axis-aligned path. This module prepares the tick (:func:`prepare`) and, for a
``fixed`` plan, removes the footsteps from the QP (:func:`fixed_feet`); solving and
checking is the controller's, as on the straight path.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..params import MPCParams
from . import footplan
from .gait import Layout
from .orientation import EXTRA_YAWS, Orientation, orient, orient_turn, step_turn
from .oriented import OrientedQP
from .qp import QP, RowBlock
from .tracking import StrideMemory, turned


@dataclass(slots=True)
class Tick:
    """A prepared tick of the oriented path, in the frame of the stance foot.

    key: (phase, side, plan footsteps left in the horizon or None, planned). theta: the
    oriented parameter vector (:class:`~slipwalk.mpc.oriented.TickInputs`) in the stance
    frame, whose ``mu`` part a terrain re-solve may overwrite (:attr:`mu`). base: (12 + N,)
    the axis-aligned parameter vector in the world (what :attr:`Plan.theta` reports).
    orientation: the yaws (:attr:`Orientation.frame` the stance foot's). feet: (2 m,)
    ``[F_x, F_y]`` of a ``fixed`` plan in the stance frame, else None. displacement: (2,)
    [m] the world reference displacement of the sample about to be executed and
    heading_velocity (2,) [m/s] its heading-frame reference (stride memory:
    :meth:`StrideMemory.executed`). wz: [rad/s] the commanded yaw rate. layout: the
    tick's support layout (a plan that ends changes it).
    """

    key: tuple[int, int, int | None, bool]
    theta: np.ndarray
    base: np.ndarray
    orientation: Orientation
    feet: np.ndarray | None
    displacement: np.ndarray
    heading_velocity: np.ndarray
    wz: float
    N: int
    layout: Layout
    rotation: np.ndarray | None  # (2, 2) world -> stance frame; None when the yaw is 0

    @property
    def mu(self) -> np.ndarray:
        """(N,) view of the ``mu`` part of :attr:`theta`."""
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
    which records the tick's CoM position. ``contexts(key)`` returns the key's
    :class:`OrientedContext`. Inputs are trusted (validated by the caller).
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
    octx = contexts(key)
    world = params.cone.orientation == "world"
    if planned:
        o = orient(octx.yaw, yaw_vector, octx.half, world)
    else:
        o = orient_turn(octx.yaw, yaws[0], yaws[1], step_turn(wz, g), octx.half, world)
    frame = o.frame
    R = None
    if frame != 0.0:
        c, s = math.cos(frame), math.sin(frame)
        R = np.array([[c, s], [-s, c]])  # world -> stance frame
    theta = np.empty(10 + 3 * N + 2 * m)
    ref = theta[10 : 10 + 2 * N].reshape(2, N)
    heading_v = _ZERO2
    displacement = _ZERO2
    if params.velocity_tracking == "stride":
        assert memory is not None
        if planned:
            velocity = footplan.plan_velocity(win.feet, phase, N, S, T).T
        else:
            ramp = memory.ramp(np.array(v), N)
            heading_v = ramp[:, 0]
            velocity = turned(o.heading_mid + frame, ramp)
        d = T * velocity
        displacement = d[:, 0].copy()
        ref[:] = _turn(R, memory.reference(com[:, 0], d))
    elif planned:
        ref[:] = _turn(R, footplan.plan_velocity(win.feet, phase, N, S, T).T)
    else:  # the heading relative to the stance foot: already in the QP's frame
        h = o.heading_end
        ch, sh = np.cos(h), np.sin(h)
        np.multiply(ch, v[0], out=ref[0])
        np.multiply(sh, v[0], out=ref[1])
        if v[1] != 0.0:
            ref[0] -= sh * v[1]
            ref[1] += ch * v[1]
    feet = None
    if planned:
        plan = _turn(R, win.feet[2 : 2 + m].T)
        theta[10 + 3 * N :] = plan.ravel()
        if params.footstep_plan.mode == "fixed":
            feet = theta[10 + 3 * N :].copy()
    else:
        theta[10 + 3 * N :] = 0.0
    base = np.empty(12 + N)
    base[:6] = com.ravel()
    base[6:8], base[8:10], base[10:12], base[12:] = stance, previous, v, mu
    if R is None:
        theta[:10] = base[:10]
    else:  # [c_x (3), c_y (3), stance, previous] as (2, 5) rows x and y, turned at once
        theta[_XY] = (R @ base[_XY].reshape(2, 5)).ravel()
    theta[10 + 2 * N : 10 + 3 * N] = mu
    return Tick(key, theta, base, o, feet, displacement, heading_v, wz, N, octx.ctx.layout, R)


_ZERO2 = np.zeros(2)
_ZERO2.setflags(write=False)


def _turn(R: np.ndarray | None, v: np.ndarray) -> np.ndarray:
    """(2, k) world vectors ``v`` in the stance frame (``R`` None: the same frame)."""
    return v if R is None else R @ v


_XY = np.array([0, 1, 2, 6, 8, 3, 4, 5, 7, 9])  # the x entries of theta[:10], then the y


@dataclass(frozen=True)
class FixedFeet:
    """The QP of one key with the footsteps removed (a ``fixed`` plan): rows that are about
    the footsteps only (reach) dropped, the rest shifted by the footsteps' values.

    jerks: (2 N,) columns of u kept; feet: (2 m,) columns removed (``[F_x, F_y]``); rows:
    rows of A kept; H (2 N, 2 N) and H_feet (2 N, 2 m) the Hessian's blocks.
    """

    jerks: np.ndarray
    feet: np.ndarray
    rows: np.ndarray
    H: np.ndarray
    H_feet: np.ndarray
    blocks: tuple[RowBlock, ...]

    @classmethod
    def of(cls, oqp: OrientedQP, N: int, m: int) -> FixedFeet:
        n = oqp.n
        cols = np.arange(n)
        feet = np.concatenate([np.arange(N, N + m), np.arange(2 * N + m, n)])
        jerks = np.setdiff1d(cols, feet)
        rows, blocks, start = [], [], 0
        for b in oqp.blocks:
            if b.name.startswith("step_"):
                continue
            rows.append(np.arange(b.start, b.stop))
            blocks.append(RowBlock(b.name, start, start + b.stop - b.start))
            start += b.stop - b.start
        H = np.ascontiguousarray(oqp.H[np.ix_(jerks, jerks)])
        H_feet = np.ascontiguousarray(oqp.H[np.ix_(jerks, feet)])
        for a in (H, H_feet):
            a.setflags(write=False)
        return cls(jerks, feet, np.concatenate(rows), H, H_feet, tuple(blocks))

    def columns(self, A: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The kept rows of ``A`` split into their jerk and footstep columns."""
        kept = A[self.rows]
        return np.ascontiguousarray(kept[:, self.jerks]), np.ascontiguousarray(kept[:, self.feet])

    def reduce(self, qp: QP, values: np.ndarray, cols: tuple[np.ndarray, np.ndarray]) -> QP:
        """The QP over the jerks alone, the footsteps at ``values`` (2 m,); ``cols`` is
        :meth:`columns` of ``qp.A``."""
        shift = cols[1] @ values
        return QP(
            self.H,
            qp.g[self.jerks] + self.H_feet @ values,
            cols[0],
            qp.lb[self.rows] - shift,
            qp.ub[self.rows] - shift,
            self.blocks,
        )

    def expand(self, x: np.ndarray, values: np.ndarray, n: int) -> np.ndarray:
        """The whole decision vector (n,) from the jerks ``x`` and the footsteps."""
        u = np.empty(n)
        u[self.jerks] = x
        u[self.feet] = values
        return u


__all__ = ["FixedFeet", "Tick", "prepare"]
