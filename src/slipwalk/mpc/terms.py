"""Affine expressions of the decision vector, and the context they are built in.

The decision vector is ``u = [J_x (N), F_x (m), J_y (N), F_y (m)]``: jerks [m/s^3]
over the horizon and planned footstep positions [m]. Every cost is ``w/2 ||M u + e||²``
and every constraint ``lo <= M u + e <= hi`` for an [`Affine`][slipwalk.mpc.terms.Affine] ``(M,
e)``, so the assembler in [`slipwalk.mpc.qp`][slipwalk.mpc.qp] only sums and stacks.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from ..params import GRAVITY, MPCParams
from .gait import Layout, Side, layout
from .lipm import Prediction, prediction


@dataclass(frozen=True)
class Affine:
    """``M u + e``: M (k, n), e (k,)."""

    M: np.ndarray
    e: np.ndarray


@dataclass(frozen=True)
class Indexing:
    """Slices of the decision vector for N jerks and m footsteps per axis."""

    N: int
    m: int

    @property
    def n(self) -> int:
        return 2 * (self.N + self.m)

    def jerk(self, axis: int) -> slice:
        o = axis * (self.N + self.m)
        return slice(o, o + self.N)

    def foot(self, axis: int) -> slice:
        o = axis * (self.N + self.m) + self.N
        return slice(o, o + self.m)


@dataclass(frozen=True)
class Inputs:
    """What changes every tick.

    com: (2, 3) CoM state per axis (x, y) x (position [m], velocity [m/s], accel [m/s^2]).
    stance, previous: (2,) [m] foot centres. vref: (2,) [m/s]. mu: (N,) available
    friction ``mu_av`` at the end of each horizon sample. Every field may carry one more
    trailing axis (a batch of B ticks); the terms then return ``e`` of shape (k, B).
    """

    com: np.ndarray
    stance: np.ndarray
    previous: np.ndarray
    vref: np.ndarray
    mu: np.ndarray

    def theta(self) -> np.ndarray:
        """Flat parameter vector ``[com (6), stance, previous, vref, mu (N)]``."""
        return np.concatenate([np.ravel(self.com), self.stance, self.previous, self.vref, self.mu])

    @classmethod
    def from_theta(cls, theta: np.ndarray) -> Inputs:
        """Inverse of [`theta`][slipwalk.mpc.terms.Inputs.theta]; theta (12 + N,) or a batch (12 +
        N, B)."""
        rest = theta.shape[1:]
        return cls(
            theta[:6].reshape(2, 3, *rest), theta[6:8], theta[8:10], theta[10:12], theta[12:]
        )


@dataclass(frozen=True)
class Context:
    """What is fixed for a given (phase, side): prediction, support layout, params.

    ``timing``: an adapted step ([`timing`][slipwalk.mpc.timing]), ``(left, remaining, next_double,
    next_single)`` [samples]: double-support samples the current step still has, samples
    it still has (its landing, the first included), the next step's double and single
    support; None for the fixed timing (``phase`` says it all).
    """

    params: MPCParams
    phase: int
    side: Side
    pred: Prediction
    layout: Layout
    idx: Indexing
    timing: tuple[int, int, int, int] | None = None

    @classmethod
    def create(
        cls,
        params: MPCParams,
        phase: int,
        side: Side,
        timing: tuple[int, int, int, int] | None = None,
    ) -> Context:
        g = params.gait
        pred = prediction(g.horizon, g.sample_time, params.robot.pendulum_height)
        if timing is None:
            lay = layout(g, phase)
        else:
            left, remaining, next_double, next_single = timing
            lay = layout(g, g.ds_samples - left, remaining, next_double, next_single)
        return cls(params, phase, Side(side), pred, lay, Indexing(g.horizon, g.footsteps), timing)

    @cached_property
    def jerk_index(self) -> np.ndarray:
        """(2,) positions in ``u`` of the first jerk of each axis (what is applied)."""
        return np.array([self.idx.jerk(0).start, self.idx.jerk(1).start])

    @cached_property
    def foot_index(self) -> np.ndarray:
        """(m, 2) positions in ``u`` of the planned footsteps, one row (x, y) per step."""
        return np.column_stack([np.arange(self.idx.m) + self.idx.foot(a).start for a in (0, 1)])

    @cached_property
    def jerks_index(self) -> np.ndarray:
        """(N, 2) positions in ``u`` of the jerks, one row (x, y) per sample."""
        return np.column_stack([np.arange(self.idx.N) + self.idx.jerk(a).start for a in (0, 1)])

    def foot_sides(self) -> np.ndarray:
        """(m,) side sign of each planned footstep; sides alternate from the stance."""
        return self.side.value * (-1.0) ** np.arange(1, self.idx.m + 1)

    def on_jerk(self, axis: int, block: np.ndarray) -> np.ndarray:
        M = np.zeros((block.shape[0], self.idx.n))
        M[:, self.idx.jerk(axis)] = block
        return M

    def on_foot(self, axis: int, block: np.ndarray) -> np.ndarray:
        M = np.zeros((block.shape[0], self.idx.n))
        M[:, self.idx.foot(axis)] = block
        return M

    def zmp_offset(self, x: Inputs, axis: int) -> Affine:
        """ZMP minus the centre of each sample's support, (N,) [m]."""
        p, L = self.pred, self.layout
        known = L.known @ np.array([x.previous[axis], x.stance[axis]])
        M = self.on_jerk(axis, p.zu) + self.on_foot(axis, -L.planned)
        return Affine(M, p.zs @ x.com[axis] - known)

    def acceleration(self, x: Inputs, axis: int) -> Affine:
        """CoM acceleration at the end of each sample, (N,) [m/s^2]."""
        return Affine(self.on_jerk(axis, self.pred.au), self.pred.as_ @ x.com[axis])

    def rcof_scale(self) -> float:
        """``C - Z = (h/g) C''``: the factor from acceleration to CoM-ZMP distance [s^2]."""
        return self.params.robot.pendulum_height / GRAVITY
