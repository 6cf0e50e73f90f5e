"""The MPC's answer for one tick: the decision vector and what follows from it."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from ..params import GRAVITY
from ..solvers.base import QPSolution
from .lipm import Prediction
from .orientation import Orientation
from .qp import QP
from .terms import Context


@dataclass(frozen=True)
class Violation:
    """A constraint row of the hard QP that a plan does not satisfy."""

    constraint: str  # block name: zmp_x, friction_y, step_x, terminal_x, ...
    sample: int  # row within the block: horizon sample (0 = first) or footstep index
    amount: float  # [m] or [m/s^2] by which the bound is exceeded


@dataclass(repr=False)
class Plan:
    """The MPC's answer for one tick.

    Everything but the decision vector is derived from it when first read (and kept),
    so a controller that reads only [`jerk`][slipwalk.mpc.plan.Plan.jerk] and
    [`footsteps`][slipwalk.mpc.plan.Plan.footsteps] pays for those. Arrays are per horizon sample (N
    rows, the state at the END of each sample) and axis (x, y) columns.

    Attributes:
        u: (2 (N + m),) decision vector ``[J_x, F_x, J_y, F_y]`` [m/s^3, m].
        theta: (12 + N,) what it was planned from
            ([`terms.Inputs.theta`][slipwalk.mpc.terms.Inputs.theta]).
        ctx: the (phase, side) context: prediction matrices, support layout.
        status: ``"optimal"``; ``"degraded"`` (the hard QP had no verified solution:
            re-solved with slack, see `violations`); ``"recovered"`` (the solver
            failed but the re-solve violates nothing); ``"fallback"`` (even the re-solve
            failed: the last resort, [`fallback.stop_in_place`][slipwalk.mpc.fallback.stop_in_place],
            no solver; see `violations`).
        solver: name of the backend that solved it.
        solve_time: [s] the backend's time, re-solves included.
        iterations: the backend's iteration count, if it reports one.
        violations: every hard-constraint row the plan violates (degraded plans only).
        qp: the hard QP that was solved (for a ``fixed`` footstep plan, over the jerks
            alone). solution: the backend's raw answer.
        orientation: the yaws of the tick and of each constraint row's frame, None for
            the paper's axis-aligned feet (then every yaw is 0).
        yaw_rate: [rad/s] the commanded yaw rate ``wz`` it tracked (0 for the paper's
            axis-aligned feet).
        cost: with adaptive step timing, the plan's cost ``J`` (the QP's objective and
            its constant, [`CostConstant`][slipwalk.mpc.timing.CostConstant]); None otherwise.
    """

    u: np.ndarray
    theta: np.ndarray
    ctx: Context
    status: str = "optimal"
    solver: str = "daqp"
    solve_time: float = 0.0  # [s]
    iterations: int | None = None
    violations: tuple[Violation, ...] = ()
    qp: QP | None = None
    solution: QPSolution | None = None
    orientation: Orientation | None = None
    yaw_rate: float = 0.0  # [rad/s]
    cost: float | None = None  # the cost J of an adapted step's plan (step timing)

    def __repr__(self) -> str:
        jx, jy = self.jerk
        fx, fy = self.footsteps[0]
        return (
            f"Plan(status={self.status!r}, jerk=({jx:.4g}, {jy:.4g}) m/s^3, "
            f"next footstep=({fx:.4g}, {fy:.4g}) m, solve {1e6 * self.solve_time:.1f} us, "
            f"{len(self.violations)} violations)"
        )

    @property
    def com0(self) -> np.ndarray:
        """(2, 3) the CoM state it was planned from."""
        return self.theta[:6].reshape(2, 3)

    @property
    def stance(self) -> np.ndarray:
        """(2,) [m] the stance foot it was planned from."""
        return self.theta[6:8]

    @property
    def previous(self) -> np.ndarray:
        """(2,) [m] the previous stance foot it was planned from."""
        return self.theta[8:10]

    @property
    def command(self) -> np.ndarray:
        """(3,) the command it tracked, ``(vx, vy, wz)`` [m/s, m/s, rad/s] in the robot's
        heading frame (the form [`WalkingMPC.plan`][slipwalk.mpc.controller.WalkingMPC.plan]
        takes)."""
        return np.array([self.theta[10], self.theta[11], self.yaw_rate])

    @property
    def mu(self) -> np.ndarray:
        """(N,) [-] the available friction ``mu_av`` it was told, per horizon sample."""
        return self.theta[12:]

    @property
    def remaining(self) -> int:
        """[samples] until the swing foot lands, this tick's sample included (1: at its
        end): ``S - phase`` with fixed timing, the chosen candidate's with adaptive."""
        t = self.ctx.timing
        return self.ctx.params.gait.step_samples - self.ctx.phase if t is None else t[1]

    @property
    def timing(self) -> tuple[int, int, int, int]:
        """``(left, remaining, next_double, next_single)`` [samples]: the double-support
        samples the current step still has, [`remaining`][slipwalk.mpc.plan.Plan.remaining], the next step's double and
        single support ([`timing`][slipwalk.mpc.timing]; the gait's with fixed timing)."""
        t = self.ctx.timing
        if t is not None:
            return t
        g, p = self.ctx.params.gait, self.ctx.phase
        return (max(g.ds_samples - p, 0), g.step_samples - p, g.ds_samples, g.ss_samples)

    @property
    def degraded(self) -> bool:
        """Whether some hard constraint is violated (see `violations`)."""
        return bool(self.violations)

    def _axis(self, axis: int) -> tuple[np.ndarray, np.ndarray]:
        idx = self.ctx.idx
        return self.u[idx.jerk(axis)], self.u[idx.foot(axis)]

    @cached_property
    def jerks(self) -> np.ndarray:
        """(N, 2) [m/s^3] the planned jerk of every horizon sample."""
        return self.u[self.ctx.jerks_index]

    @property
    def jerk(self) -> np.ndarray:
        """(2,) [m/s^3] the jerk to apply over the next sample."""
        return self.u[self.ctx.jerk_index]

    @cached_property
    def footsteps(self) -> np.ndarray:
        """(m, 2) [m] planned footstep positions, the next one first.

        A footstep that no horizon sample stands on (see
        [`used_footsteps`][slipwalk.mpc.plan.Plan.used_footsteps]; e.g. the second one right after a
        landing, in ``previous-foot`` mode) is set only by its reach constraint and the tiny
        regulariser, which pulls it to the stance foot.
        """
        return self.u[self.ctx.foot_index]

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
        """(N, 2) [m] predicted CoM position."""
        return self._predict("ps", "pu")

    @cached_property
    def com_velocity(self) -> np.ndarray:
        """(N, 2) [m/s] predicted CoM velocity."""
        return self._predict("vs", "vu")

    @cached_property
    def com_acceleration(self) -> np.ndarray:
        """(N, 2) [m/s^2] predicted CoM acceleration."""
        return self._predict("as_", "au")

    @cached_property
    def zmp(self) -> np.ndarray:
        """(N, 2) [m] predicted ZMP."""
        return self._predict("zs", "zu")

    @property
    def rcof(self) -> np.ndarray:
        """(N, 2) [-] required friction ``c''/g = (c - z)/h`` per axis."""
        return self.com_acceleration / GRAVITY

    @cached_property
    def support(self) -> np.ndarray:
        """(N, 2) [m] the support each sample's ZMP box is placed on (a foot's centre or
        the midpoint of both; the box's front ``toe_margin`` shorter)."""
        L = self.ctx.layout
        feet = np.vstack([self.previous, self.stance, self.footsteps])  # (m + 2, 2)
        return L.weights @ feet

    @property
    def double_support(self) -> np.ndarray:
        """(N,) bool: which horizon samples are double support."""
        return self.ctx.layout.double_support

    @property
    def footstep_yaws(self) -> np.ndarray:
        """(m,) [rad] yaws of the planned footsteps (decided before the positions)."""
        o = self.orientation
        return o.planned.copy() if o is not None else np.zeros(self.ctx.idx.m)

    @property
    def support_yaw(self) -> np.ndarray:
        """(N,) [rad] yaw of the ZMP box of each sample (and of its friction polygon with
        ``orientation = "stance"``)."""
        o = self.orientation
        return o.support.copy() if o is not None else np.zeros(self.ctx.idx.N)

    @property
    def landing(self) -> tuple[float, float, float]:
        """(x, y, yaw) [m, m, rad] where the swing foot lands (the next footstep): what
        [`SupportState.advanced`][slipwalk.mpc.gait.SupportState.advanced] takes when the step
        ends."""
        x, y = self.footsteps[0]
        o = self.orientation
        return (float(x), float(y), float(o.planned[0]) if o is not None else 0.0)
