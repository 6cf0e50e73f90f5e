"""The walking MPC: measured state + support + command + friction -> verified Plan.

Per (phase, side) the QP is precomputed in parametric form (:class:`qp.ParametricQP`);
H and A depend on the phase only; one solver workspace per (phase, side) keeps its
factorisation and warm start across steps. A tick builds ``theta``, one
matrix-vector product (gradient and bounds), one solve and a residual check.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from typing import cast

import numpy as np

from . import solvers
from .errors import ParameterError, SolveError
from .gait import Side, SupportState
from .lipm import Prediction
from .params import GRAVITY, MPCParams
from .qp import QP, ParametricQP, RowBlock
from .solvers.base import QPSolution
from .terms import Context

VERIFY_TOL = 1e-6  # [m], [m/s^2]: constraint residual accepted from a solver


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


def _floats(name: str, value: object, allowed: str) -> np.ndarray:
    """``value`` as a float array, or a ParameterError naming ``name``."""
    try:
        return np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ParameterError(name, value, allowed) from exc


def as_com(com: object) -> np.ndarray:
    """Validate a CoM state as a (2, 3) float array (axis x (pos, vel, acc))."""
    allowed = "shape (2, 3): (x, y) x (position, velocity, acceleration)"
    a = _floats("com", com, f"numbers of {allowed}")
    if a.shape != (2, 3):
        raise ParameterError("com", a.shape, allowed)
    if not np.all(np.isfinite(a)):
        raise ParameterError("com", a.tolist(), "finite numbers")
    return a


class WalkingMPC:
    """Friction-aware walking MPC (Khadiv et al. 2017 on Herdt et al. 2010).

    ``plan`` is the per-tick call; everything that does not depend on the tick's state
    is built on first use of each phase and side and kept. A plan is always checked
    against the hard constraints; if the solver fails or the check does,
    ``on_infeasible = "soften"`` re-solves with slack (:func:`soften`) and returns a plan
    flagged ``degraded`` with every violation, ``"raise"`` raises :class:`SolveError`.
    """

    def __init__(
        self,
        params: MPCParams | None = None,
        solver: str = solvers.DEFAULT,
        on_infeasible: str = "soften",
    ) -> None:
        self.params = params if params is not None else MPCParams()
        if not isinstance(self.params, MPCParams):
            raise ParameterError("params", params, "an MPCParams")
        if on_infeasible not in ("soften", "raise"):
            raise ParameterError("on_infeasible", on_infeasible, "'soften' or 'raise'")
        self.on_infeasible = on_infeasible
        self.backend = solvers.get(solver)
        self._qps: dict[tuple[int, int], ParametricQP] = {}
        self._contexts: dict[tuple[int, int], Context] = {}
        # One workspace per (phase, side), not per phase: H and A do not depend on the
        # side, but the active set does (lateral rows mirror), so the warm start from
        # the same phase two steps back is the one that matches.
        self._workspaces: dict[tuple[int, int], solvers.Workspace] = {}

    @property
    def horizon(self) -> int:
        return self.params.gait.horizon

    def context(self, phase: int, side: int) -> Context:
        key = (phase, int(side))  # int keys: an IntEnum hashes through Python code
        if key not in self._contexts:
            self._contexts[key] = Context.create(self.params, phase, Side(side))
        return self._contexts[key]

    def parametric(self, phase: int, side: int) -> ParametricQP:
        key = (phase, int(side))
        if key not in self._qps:
            self._qps[key] = ParametricQP.probe(self.context(phase, side))
        return self._qps[key]

    def prepare(self) -> WalkingMPC:
        """Build every phase's QP data and workspace now rather than on first use."""
        for phase in range(self.params.gait.step_samples):
            for side in Side:
                self._workspace((phase, int(side)), self.parametric(phase, side))
        return self

    def reset(self) -> WalkingMPC:
        """Forget the solvers' warm starts (keeps the precomputed QP data), so that the
        next run does not depend on what this controller solved before."""
        self._workspaces.clear()
        return self

    def _workspace(self, key: tuple[int, int], pqp: ParametricQP) -> solvers.Workspace:
        ws = self._workspaces.get(key)
        if ws is None:
            ws = self._workspaces[key] = self.backend.workspace(pqp.H, pqp.A)
        return ws

    def theta(self, com: np.ndarray, support: SupportState, command, mu) -> np.ndarray:
        """Validated parameter vector of a tick (see :meth:`terms.Inputs.theta`)."""
        com = as_com(com)
        if not isinstance(support, SupportState):
            raise ParameterError("support", support, "a SupportState")
        support.check_phase(self.params.gait)
        v = _floats("command", command, "a finite (vx, vy) pair [m/s]")
        if v.shape != (2,) or not np.all(np.isfinite(v)):
            raise ParameterError("command", command, "a finite (vx, vy) pair [m/s]")
        N = self.horizon
        allowed = f"a finite friction > 0, or {N} of them (one per horizon sample)"
        m = _floats("mu", mu, allowed)
        m = np.broadcast_to(m, (N,)) if m.ndim == 0 else m
        if m.shape != (N,) or not np.all(np.isfinite(m)) or np.any(m <= 0):
            raise ParameterError("mu", mu, allowed)
        return np.concatenate([com.ravel(), support.stance, support.previous, v, m])

    def plan(self, com, support: SupportState, command, mu) -> Plan:
        """Solve one tick.

        com: (2, 3) CoM state, rows x and y, columns position [m], velocity [m/s],
        acceleration [m/s^2]. command: (vx, vy) [m/s], held over the horizon.
        mu: available friction ``mu_av`` at the end of each horizon sample, (N,) or one
        number. Raises :class:`SolveError` if the solver does not return a verified
        optimum.
        """
        theta = self.theta(com, support, command, mu)
        return self.solve(theta, support.phase, int(support.side))

    def solve(self, theta: np.ndarray, phase: int, side: int) -> Plan:
        """:meth:`plan` on an already validated ``theta``; ``side`` a :class:`Side` or
        its value (+1 left, -1 right; plain ints are the faster dictionary keys)."""
        key = (phase, side)
        pqp = self._qps.get(key) or self.parametric(phase, side)
        ws = self._workspaces.get(key) or self._workspace(key, pqp)
        qp = pqp.qp(theta)
        sol = ws.solve(qp.g, qp.lb, qp.ub)
        problem = self._problem(qp, sol)
        if problem is None:
            return Plan(
                cast(np.ndarray, sol.x), theta.copy(), self._contexts[key], sol.status, self.backend.name,
                sol.solve_time, sol.iterations, (), qp, sol,
            )  # fmt: skip
        where = f"phase {phase}, stance {Side(side).label}"
        if self.on_infeasible == "raise":
            raise SolveError(f"{problem} ({where})", sol.status, qp, sol, _worst(qp, sol))
        return self._soften(qp, sol, theta, key, f"{problem} ({where})")

    def _problem(self, qp: QP, sol: QPSolution) -> str | None:
        """Why ``sol`` is not a verified optimum of ``qp``, or None if it is."""
        name = self.backend.name
        if not sol.optimal or sol.x is None:
            return f"{name} returned status {sol.status!r}"
        # A NaN or inf anywhere in x reaches some row (every variable is in one), and
        # makes the worst excess NaN or inf, which fails the comparison.
        worst = np.maximum.reduce(qp.excess(sol.x))
        if not worst <= VERIFY_TOL:
            if not np.all(np.isfinite(sol.x)):
                return f"{name} returned a non-finite solution with status {sol.status!r}"
            block, row, amount = qp.violations(sol.x, VERIFY_TOL)[0]
            return f"{name} said {sol.status!r} but {block}[{row}] is violated by {amount:.3g}"
        return None

    def _soften(self, qp: QP, first: QPSolution, theta, key, problem: str) -> Plan:
        """Re-solve with slack on the ZMP, friction and terminal rows (exact L1 penalty)."""
        soft = soften(qp)
        sol = self.backend.workspace(soft.H, soft.A).solve(soft.g, soft.lb, soft.ub)
        if self._problem(soft, sol) is not None:
            raise SolveError(
                f"{problem}; the softened QP failed too: {self._problem(soft, sol)}",
                sol.status,
                qp,
                first,
                _worst(soft, sol),
            )
        u = cast(np.ndarray, sol.x)[: qp.H.shape[0]]
        violations = tuple(Violation(*v) for v in qp.violations(u, VERIFY_TOL))
        return Plan(
            u, theta.copy(), self._contexts[key], "degraded" if violations else "recovered",
            self.backend.name, first.solve_time + sol.solve_time, sol.iterations, violations, qp, sol,
        )  # fmt: skip


SOFT_BLOCKS = ("zmp_", "friction", "terminal")
SLACK_PENALTY = 1e5  # [1/m, s^2/m] exact-penalty weight: 30 times the largest multiplier seen
# Keeps the softened Hessian positive definite. Its size does not touch exactness (the
# gradient of rho/2 s^2 vanishes at s = 0), but 1e-8 made the slack block so
# ill-conditioned that DAQP failed on most softened QPs (exit code 4, garbage slacks).
SLACK_REGULARISER = 1e-2


def soften(qp: QP) -> QP:
    """``qp`` with a slack ``s >= 0`` on every ZMP, friction and terminal row.

    Variables ``[u (n); s (ks)]``; rows ``A_i u - s_i <= ub_i`` and ``A_i u + s_i >= lb_i``;
    cost ``+ SLACK_PENALTY * sum(s)``: an exact penalty, so whenever the hard QP is
    feasible its solution is the softened one's (penalty above the multipliers).
    """
    n = qp.H.shape[0]
    soft = np.zeros(qp.A.shape[0], dtype=bool)
    for b in qp.blocks:
        if b.name.startswith(SOFT_BLOCKS):
            soft[b.start : b.stop] = True
    ks = int(soft.sum())
    As, hard = qp.A[soft], ~soft
    Is = np.eye(ks)
    H = np.block([[qp.H, np.zeros((n, ks))], [np.zeros((ks, n)), SLACK_REGULARISER * Is]])
    g = np.concatenate([qp.g, np.full(ks, SLACK_PENALTY)])
    inf = np.full(ks, np.inf)
    A = np.vstack(
        [
            np.hstack([qp.A[hard], np.zeros((int(hard.sum()), ks))]),
            np.hstack([As, -Is]),
            np.hstack([As, Is]),
            np.hstack([np.zeros((ks, n)), Is]),
        ]
    )
    lb = np.concatenate([qp.lb[hard], -inf, qp.lb[soft], np.zeros(ks)])
    ub = np.concatenate([qp.ub[hard], qp.ub[soft], inf, inf])
    blocks = []
    start = 0
    for b in qp.blocks:
        if not b.name.startswith(SOFT_BLOCKS):
            blocks.append(RowBlock(b.name, start, start + b.stop - b.start))
            start += b.stop - b.start
    blocks.append(RowBlock("softened", start, A.shape[0]))
    return QP(H, g, A, lb, ub, tuple(blocks))


def _worst(qp: QP, sol: QPSolution) -> list[tuple[str, int, float]] | None:
    if sol.x is None or not np.all(np.isfinite(sol.x)):
        return None
    return qp.violations(sol.x, VERIFY_TOL)
