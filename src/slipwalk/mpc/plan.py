"""The MPC's answer for one tick: the decision vector and what follows from it."""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from ..params import GRAVITY
from ..solvers.base import QPSolution
from .lipm import Prediction
from .qp import QP
from .terms import Context


@dataclass(frozen=True)
class Violation:
    """A constraint row of the hard QP that a plan does not satisfy."""

    constraint: str  # block name: zmp_x, friction_y, step_x, terminal_x, ...
    sample: int  # row within the block: horizon sample (0 = first) or footstep index
    amount: float  # [m] or [m/s^2] by which the bound is exceeded


@dataclass
class Plan:
    """The MPC's answer for one tick.

    u: (2 (N + m),) decision vector ``[J_x, F_x, J_y, F_y]``. Arrays below are per
    horizon sample (N rows, state at the END of each sample) and axis (x, y) columns.
    """

    u: np.ndarray
    theta: np.ndarray  # (12 + N,) what it was planned from, see terms.Inputs.theta
    ctx: Context = field(repr=False)
    status: str = "optimal"
    solver: str = "daqp"
    solve_time: float = 0.0  # [s]
    iterations: int | None = None
    violations: tuple[Violation, ...] = ()  # non-empty only for a degraded plan
    qp: QP | None = field(default=None, repr=False)
    solution: QPSolution | None = field(default=None, repr=False)

    @property
    def com0(self) -> np.ndarray:
        """(2, 3) the CoM state it was planned from."""
        return self.theta[:6].reshape(2, 3)

    @property
    def stance(self) -> np.ndarray:
        return self.theta[6:8]

    @property
    def previous(self) -> np.ndarray:
        return self.theta[8:10]

    @property
    def command(self) -> np.ndarray:
        return self.theta[10:12]

    @property
    def mu(self) -> np.ndarray:
        return self.theta[12:]

    @property
    def degraded(self) -> bool:
        return bool(self.violations)

    def _axis(self, axis: int) -> tuple[np.ndarray, np.ndarray]:
        idx = self.ctx.idx
        return self.u[idx.jerk(axis)], self.u[idx.foot(axis)]

    @cached_property
    def jerks(self) -> np.ndarray:
        """(N, 2) [m/s^3]"""
        return np.column_stack([self._axis(a)[0] for a in (0, 1)])

    @property
    def jerk(self) -> np.ndarray:
        """(2,) [m/s^3] the jerk to apply over the next sample."""
        idx = self.ctx.idx
        return self.u[[idx.jerk(0).start, idx.jerk(1).start]]

    @cached_property
    def footsteps(self) -> np.ndarray:
        """(m, 2) [m] planned footstep positions, the next one first.

        A footstep that no horizon sample stands on (see :attr:`used_footsteps`; e.g.
        the second one right after a landing, in ``previous-foot`` mode) is set only by
        its reach constraint and the tiny regulariser, which pulls it to the stance foot.
        """
        return np.column_stack([self._axis(a)[1] for a in (0, 1)])

    def _predict(self, s: str, u: str) -> np.ndarray:
        p: Prediction = self.ctx.pred
        return np.column_stack(
            [getattr(p, s) @ self.com0[a] + getattr(p, u) @ self._axis(a)[0] for a in (0, 1)]
        )

    @property
    def used_footsteps(self) -> np.ndarray:
        """(m,) bool: which planned footsteps some horizon sample's support uses."""
        return np.asarray(self.ctx.layout.planned.any(axis=0))

    @cached_property
    def com(self) -> np.ndarray:
        """(N, 2) [m]"""
        return self._predict("ps", "pu")

    @cached_property
    def com_velocity(self) -> np.ndarray:
        """(N, 2) [m/s]"""
        return self._predict("vs", "vu")

    @cached_property
    def com_acceleration(self) -> np.ndarray:
        """(N, 2) [m/s^2]"""
        return self._predict("as_", "au")

    @cached_property
    def zmp(self) -> np.ndarray:
        """(N, 2) [m]"""
        return self._predict("zs", "zu")

    @property
    def rcof(self) -> np.ndarray:
        """(N, 2) [-] required friction ``c''/g = (c - z)/h`` per axis."""
        return self.com_acceleration / GRAVITY

    @cached_property
    def support(self) -> np.ndarray:
        """(N, 2) [m] centre of the ZMP box of each sample."""
        L = self.ctx.layout
        feet = np.vstack([self.previous, self.stance, self.footsteps])  # (m + 2, 2)
        return L.weights @ feet

    @property
    def double_support(self) -> np.ndarray:
        """(N,) bool"""
        return self.ctx.layout.double_support
