"""Stage 5 of a tick: the solve and its verification.

One solver workspace per key keeps its factorisation and warm start across steps (set up
on the key's first solve; its factor of the rows refreshed when they are turned anew). A
solution is accepted only if the solver says optimal and every row of the hard QP holds to
`VERIFY_TOL`; on a floor of patches, only if its footsteps stand on the friction it
assumed (else it is solved again with less, [`friction.Floor`][slipwalk.mpc.friction.Floor]).
A tick without a verified optimum is re-solved with slack ([`soften`][slipwalk.mpc.soften.soften])
and flagged ``degraded`` with every violation (``recovered`` if it violates none); if even
that fails, the last resort (status ``fallback``). With adaptive step timing the candidate
timings are solved as [`timing.StepClock`][slipwalk.mpc.timing.StepClock] asks and the
verified one of least cost kept.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable
from typing import cast

import numpy as np

from .. import solvers
from ..errors import SolveError
from ..params import MPCParams
from ..solvers.base import QPSolution
from .friction import consistent
from .gait import Side
from .horizon import Entry
from .plan import Violation
from .qp import QP
from .soften import attempts, penalty_for, soften
from .timing import FLOOR, RISE

VERIFY_TOL = 1e-6  # [m], [m/s^2]: constraint residual accepted from a solver


class Solved:
    """A tick's answer: x (n,) the QP's variables (the stance frame), status, the solver's
    last solution, the time of every solve [s], iterations, the hard rows violated, and a
    step timing's cost ``J`` (None otherwise)."""

    __slots__ = ("x", "status", "solution", "time", "iterations", "violations", "cost", "index")

    def __init__(self, x, status, solution, time, iterations, violations=(), cost=None) -> None:
        self.x, self.status, self.solution, self.time = x, status, solution, time
        self.iterations, self.violations, self.cost = iterations, violations, cost
        self.index = 0


class Solver:
    """The backend, its workspaces and the verification of one controller."""

    def __init__(self, params: MPCParams, solver: str, on_infeasible: str) -> None:
        self.params = params
        self.backend = solvers.get(solver)
        self.on_infeasible = on_infeasible
        self._writable: dict[int, tuple[np.ndarray, np.ndarray]] = {}  # id(A) -> (H, A)

    def reset(self) -> None:
        self._writable.clear()

    def workspace(self, entry: Entry, qp: QP) -> solvers.Workspace:
        """The key's workspace (created on first use). A key's own rows share one writable
        copy of (H, A) between both sides of a phase (DAQP reads them in place and never
        writes them); turned rows are copied in by each solve that brings them."""
        ws: solvers.Workspace | None = entry.workspace
        if ws is None:
            if entry.zero is not None and qp.A is entry.zero.A:
                copies = self._writable.get(id(qp.A))
                if copies is None:
                    copies = self._writable[id(qp.A)] = (
                        np.array(qp.H, dtype=float, order="C"),
                        np.array(qp.A, dtype=float, order="C"),
                    )
                ws = self.backend.workspace(*copies)
            else:
                ws = self.backend.workspace(qp.H, np.array(qp.A))
            entry.workspace = ws
        return ws

    def problem(self, qp: QP, sol: QPSolution) -> str | None:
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

    def first(self, entry: Entry, qp: QP, new_rows: bool) -> tuple[QPSolution, str | None]:
        """The hard QP solved on the key's workspace (warm-started), and why it is not
        verified (None: it is)."""
        ws = entry.workspace or self.workspace(entry, qp)
        sol = ws.solve(qp.g, qp.lb, qp.ub, qp.A if new_rows else None)
        return sol, self.problem(qp, sol)

    def verified(
        self, entry: Entry, qp: QP, new_rows: bool, last_resort: Callable[[], np.ndarray]
    ) -> Solved:
        """The verified solution of the key's hard QP, or the softened re-solve's, or the
        last resort's ``last_resort()`` (the module docstring)."""
        sol, problem = self.first(entry, qp, new_rows)
        if problem is None:
            return Solved(cast(np.ndarray, sol.x), sol.status, sol, sol.solve_time, sol.iterations)
        self.check(problem, entry, qp, sol)
        return self.softened(qp, sol, last_resort)

    def check(self, problem: str, entry: Entry, qp: QP, sol: QPSolution) -> None:
        """Raise the [`SolveError`][slipwalk.errors.SolveError] of ``problem`` with
        ``on_infeasible = "raise"`` (else nothing: the caller softens)."""
        if self.on_infeasible != "raise":
            return
        key = entry.key
        if len(key) == 5:  # a step timing's
            where = f"timing {key[:4]}, stance {Side(key[4]).label}"
        else:
            where = f"phase {key[0]}, stance {Side(key[1]).label}"
        raise SolveError(f"{problem} ({where})", sol.status, qp, sol, _worst(qp, sol))

    def on_floor(
        self, entry: Entry, tick, floor, mu: np.ndarray, new_rows: bool,
        last_resort: Callable[[], np.ndarray], footsteps: Callable[[np.ndarray], np.ndarray],
    ) -> tuple[Solved, np.ndarray, np.ndarray]:  # fmt: skip
        """[`verified`][slipwalk.mpc.solve.Solver.verified] on a floor: solved again while the
        plan's own footsteps (``footsteps(x)``, world) stand on less friction than assumed
        (values only decrease: it ends); the answer, the friction it assumed and the one its
        feet stand on."""
        spent = 0.0
        for i in range(floor.iterations):
            qp = tick.qp if i == 0 else tick.with_mu(mu)
            out = self.verified(entry, qp, new_rows and i == 0, last_resort)
            spent += out.time
            actual = floor.actual(footsteps(out.x))
            if consistent(mu, actual):
                break
            used, mu = mu, np.minimum(mu, actual)
        else:
            mu = used
        out.time = spent
        return out, mu, actual

    def softened(self, qp: QP, first: QPSolution, last_resort: Callable[[], np.ndarray]) -> Solved:
        """The softened re-solve: slack on the ZMP, friction and terminal rows (an exact L1
        penalty). If the solver fails on it, once more with a tenth of the penalty (its
        multipliers, and so its round-off, ten times smaller); if that fails too,
        ``last_resort()`` (status ``fallback``): an answer is always returned."""
        status, penalty, spent = "recovered", penalty_for(self.params.weights), first.solve_time
        for attempt in attempts(penalty):
            soft = soften(qp, attempt)
            sol = self.backend.workspace(soft.H, soft.A).solve(soft.g, soft.lb, soft.ub)
            spent += sol.solve_time
            if self.problem(soft, sol) is None:
                u = cast(np.ndarray, sol.x)[: qp.H.shape[0]]
                break
        else:  # the last resort, always defined
            u, status = last_resort(), "fallback"
        violations = tuple(Violation(*v) for v in qp.violations(u, VERIFY_TOL))
        if violations and status == "recovered":
            status = "degraded"
        return Solved(u, status, sol, spent, sol.iterations, violations)

    def timed(
        self, candidates: Iterable[tuple[Entry, QP]], theta: np.ndarray,
        more: Callable[[float | None], bool] | None, last_resort: Callable[[Entry], np.ndarray],
        fits: Callable[[Entry, np.ndarray], bool] | None = None,
    ) -> tuple[Solved, Entry, QP]:  # fmt: skip
        """Adaptive step timing: each candidate's QP (the planned timing first; lazily)
        solved on its key's workspace; the verified one of least cost ``J`` (the QP's
        objective plus the timing's cost constant) among those whose solution ``x`` the
        robot can walk (``fits(entry, x)``; None: all) and whose ``J`` is within
        ``RISE`` times the least of the optimal ones (plus ``FLOOR``:
        [`timing`][slipwalk.mpc.timing]), else among all;
        ``more(J)`` (J of the first, None if it has no optimum) says whether the others are
        solved too (they are when the first does not fit). If no candidate has a verified
        optimum, the first one is softened."""
        found: list[tuple[bool, float, int, Entry, QP, QPSolution]] = []
        first = None
        spent = 0.0
        for entry, qp in candidates:
            sol, _ = self.first(entry, qp, False)
            spent += sol.solve_time
            cost, fit = None, True
            if sol.optimal and sol.x is not None:
                cost = sol.objective
                if cost is None:
                    x = sol.x
                    cost = 0.5 * float(x @ (qp.H @ x)) + float(qp.g @ x)
                cost += cast(object, entry.constant).value(theta)  # type: ignore[attr-defined]
                if math.isfinite(cost):
                    fit = fits is None or fits(entry, sol.x)
                    found.append((not fit, cost, len(found), entry, qp, sol))
            if first is None:
                first = (entry, qp, sol)
                if fit and more is not None and not more(cost):
                    break
        # a walkable candidate first if it costs at most what makes a plan "no longer fit"
        afford = RISE * min((f[1] for f in found), default=0.0) + FLOOR
        for _, cost, _, entry, qp, sol in sorted(
            found, key=lambda f: (f[0] or f[1] > afford, f[1], f[2])
        ):
            if self.problem(qp, sol) is None:
                out = Solved(cast(np.ndarray, sol.x), sol.status, sol, spent, sol.iterations)
                out.cost = cost
                return out, entry, qp
        if first is None:
            raise ValueError("at least one step timing")
        entry, qp, sol = first
        problem = self.problem(qp, sol) or "no candidate step timing verified"
        self.check(problem, entry, qp, sol)
        out = self.softened(qp, sol, lambda: last_resort(entry))
        out.time += spent - sol.solve_time
        return out, entry, qp


def _worst(qp: QP, sol: QPSolution) -> list[tuple[str, int, float]] | None:
    if sol.x is None or not np.all(np.isfinite(sol.x)):
        return None
    return qp.violations(sol.x, VERIFY_TOL)


__all__ = ["VERIFY_TOL", "Solved", "Solver"]
