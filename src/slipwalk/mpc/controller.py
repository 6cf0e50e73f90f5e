"""The walking MPC: measured state + support + command + friction -> verified Plan.

Per (phase, side) the QP is precomputed in parametric form (:class:`qp.ParametricQP`);
H and A depend on the phase only; one solver workspace per (phase, side) keeps its
factorisation and warm start across steps. A tick builds ``theta``, one
matrix-vector product (gradient and bounds), one solve and a residual check.
"""

from __future__ import annotations

from typing import cast

import numpy as np

from .. import solvers
from ..errors import ParameterError, SolveError
from ..params import MPCParams
from ..solvers.base import QPSolution
from .gait import Side, SupportState
from .plan import Plan, Violation
from .qp import QP, ParametricQP
from .fallback import stop_in_place
from .soften import soften
from .terms import Context

VERIFY_TOL = 1e-6  # [m], [m/s^2]: constraint residual accepted from a solver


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
    flagged ``degraded`` with every violation (``recovered`` if it violates none); if
    even that fails, the last resort :func:`fallback.stop_in_place` (status
    ``fallback``), so a plan is returned for any finite input. ``"raise"`` raises
    :class:`SolveError` instead.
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
        number. With ``on_infeasible="raise"``, raises :class:`SolveError` if the solver
        does not return a verified optimum; otherwise always returns a plan (see the
        class docstring for its statuses).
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
        status = "recovered"
        if self._problem(soft, sol) is None:
            u = cast(np.ndarray, sol.x)[: qp.H.shape[0]]
        else:  # the last resort, always defined: stop on the current feet
            u, status = stop_in_place(self._contexts[key], theta), "fallback"
        violations = tuple(Violation(*v) for v in qp.violations(u, VERIFY_TOL))
        if violations and status == "recovered":
            status = "degraded"
        return Plan(
            u, theta.copy(), self._contexts[key], status, self.backend.name,
            first.solve_time + sol.solve_time, sol.iterations, violations, qp, sol,
        )  # fmt: skip


def _worst(qp: QP, sol: QPSolution) -> list[tuple[str, int, float]] | None:
    if sol.x is None or not np.all(np.isfinite(sol.x)):
        return None
    return qp.violations(sol.x, VERIFY_TOL)
