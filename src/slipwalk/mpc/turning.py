"""One tick of the oriented MPC: yaws first, then the references, then the position QP.

:class:`WalkingMPC` sends a tick here when its feet have yaws, the command turns, a
footstep plan is given, or ``velocity_tracking = "stride"``; otherwise it keeps the
paper's axis-aligned path. This module prepares the tick (:func:`prepare`) and, for a
``fixed`` plan, removes the footsteps from the QP (:func:`fixed_feet`); solving and
checking is the controller's, as on the straight path.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..params import MPCParams
from . import footplan
from .orientation import EXTRA_YAWS, Orientation, orient, planned_yaws
from .oriented import OrientedQP
from .qp import QP, RowBlock
from .tracking import StrideMemory, turned


@dataclass
class Tick:
    """A prepared tick of the oriented path.

    key: (phase, side, plan footsteps left in the horizon or None, planned). theta: the
    oriented parameter vector (:class:`~slipwalk.mpc.oriented.TickInputs`), whose ``mu``
    part a terrain re-solve may overwrite (see :attr:`mu`). orientation: the yaws.
    feet: (2 m,) ``[F_x, F_y]`` of a ``fixed`` plan, else None. displacement: (2,) [m] the
    reference displacement of the sample about to be executed and heading_velocity (2,)
    [m/s] its heading-frame reference (stride memory: :meth:`StrideMemory.executed`).
    command: (2,) [m/s] the (vx, vy) commanded (zero with a plan). wz: [rad/s].
    """

    key: tuple[int, int, int | None, bool]
    theta: np.ndarray
    orientation: Orientation
    feet: np.ndarray | None
    displacement: np.ndarray
    heading_velocity: np.ndarray
    command: np.ndarray
    wz: float
    N: int

    @property
    def mu(self) -> np.ndarray:
        """(N,) view of the ``mu`` part of :attr:`theta`."""
        r = 10 + 2 * self.N
        return self.theta[r : r + self.N]

    @property
    def com(self) -> np.ndarray:
        """(2, 3) the CoM state planned from."""
        return self.theta[:6].reshape(2, 3)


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
    g, r = params.gait, params.robot
    N, m, S, T = g.horizon, g.footsteps, g.step_samples, g.sample_time
    planned = steps is not None
    if planned:
        win = footplan.window(
            (previous[0], previous[1], yaws[0]), (stance[0], stance[1], yaws[1]),
            steps, m + 2 + EXTRA_YAWS,
        )  # fmt: skip
        left = footplan.variant(g, phase, win.steps_left)
        yaw_vector = win.yaws
        velocity = footplan.plan_velocity(win.feet, phase, N, S, T).T  # (2, N) world
        v = np.zeros(2)
        wz = 0.0
    else:
        left = None
        wz = float(command[2])
        yaw_vector = np.concatenate([yaws, planned_yaws(yaws[1], wz, g)])
        v = np.array(command[:2], dtype=float)
    key = (phase, side, left, planned)
    octx = contexts(key)
    o = orient(octx.yaw, yaw_vector, r.half_foot, params.cone.orientation == "world")
    stride = params.velocity_tracking == "stride"
    heading_v = np.zeros(2)
    if stride:
        assert memory is not None
        if not planned:
            ramp = memory.ramp(v, N)
            heading_v = ramp[:, 0]
            velocity = turned(o.heading_mid, ramp)
        d = T * velocity
        reference = memory.reference(com[:, 0], d)
        displacement = d[:, 0].copy()
    else:
        if not planned:
            velocity = turned(o.heading_end, v)
        reference = velocity
        displacement = np.zeros(2)
    plan = np.zeros((2, m))
    feet = None
    if planned:
        plan = win.feet[2 : 2 + m].T
        if params.footstep_plan.mode == "fixed":
            feet = plan.ravel()
    theta = np.concatenate([com.ravel(), stance, previous, reference.ravel(), mu, plan.ravel()])
    return Tick(key, theta, o, feet, displacement, heading_v, v, wz, N)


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

    def reduce(self, qp: QP, values: np.ndarray) -> QP:
        """The QP over the jerks alone, the footsteps at ``values`` (2 m,)."""
        A = qp.A[self.rows]
        shift = A[:, self.feet] @ values
        return QP(
            self.H,
            qp.g[self.jerks] + self.H_feet @ values,
            np.ascontiguousarray(A[:, self.jerks]),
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
