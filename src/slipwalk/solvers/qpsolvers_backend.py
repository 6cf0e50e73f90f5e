"""Any QP solver that qpsolvers knows, called through ``qpsolvers.solve_problem``.

Two-sided rows ``lb <= A u <= ub`` become ``G = [A; -A]``, ``h = [ub; -lb]``, less the
rows whose bound is infinite. These
backends keep no state between solves: they are the reference, not the fast path.
"""

from __future__ import annotations

import time
import warnings

import numpy as np

from .base import QPSolution


def installed() -> list[str]:
    """Names of the solvers qpsolvers finds installed, sorted (empty without qpsolvers)."""
    try:
        import qpsolvers
    except ImportError:
        return []
    return sorted(qpsolvers.available_solvers)


class QpsolversWorkspace:
    """One solver through ``qpsolvers.solve_problem``; keeps no state between solves."""

    def __init__(self, solver: str, H: np.ndarray, A: np.ndarray) -> None:
        self._solver = solver
        self._H = np.array(H, dtype=float)  # some backends need writable arrays
        self._G = np.vstack([A, -A])

    def solve(
        self, g: np.ndarray, lb: np.ndarray, ub: np.ndarray, A: np.ndarray | None = None
    ) -> QPSolution:
        """As [`slipwalk.solvers.base.Workspace.solve`][slipwalk.solvers.base.Workspace.solve]; the
        answer is polished on the active set it identifies
        ([`polish`][slipwalk.solvers.qpsolvers_backend.polish]). A backend's own exception comes
        back as a failed solution."""
        import qpsolvers

        if A is not None:
            self._G = np.vstack([A, -A])
        h = np.concatenate([ub, -lb])
        finite = np.isfinite(h)  # one-sided rows (the softened QP): drop the infinite side
        problem = qpsolvers.Problem(self._H, g, self._G[finite], h[finite])
        start = time.perf_counter()
        try:
            with warnings.catch_warnings():  # its failures come back in the status instead
                warnings.simplefilter("ignore")
                sol = qpsolvers.solve_problem(
                    problem, solver=self._solver, **_settings(self._solver)
                )
        except Exception as exc:  # a backend's own error is reported, not leaked
            return QPSolution(None, f"error: {exc}", -100, False, time.perf_counter() - start)
        found = bool(sol.found) and sol.x is not None
        x = None if sol.x is None else np.asarray(sol.x, dtype=float)
        if found and x is not None:
            x = polish(self._H, g, self._G[: len(ub)], lb, ub, x)
        elapsed = time.perf_counter() - start
        status = "optimal" if found else _status(sol)
        return QPSolution(x, status, 1 if found else -1, found, elapsed, raw=sol)


def _status(sol) -> str:
    """The backend's own word for a failure, where qpsolvers passes it on."""
    extras = sol.extras or {}
    status = extras.get("status", getattr(extras.get("info"), "status", None))
    return "not found (no status from the backend)" if status is None else str(status)


POLISH_ACTIVE = 1e-4  # [m, m/s^2] rows this close to a bound are guessed active
POLISH_FEASIBLE = 1e-9


def polish(H, g, A, lb, ub, x: np.ndarray) -> np.ndarray:
    """Solve the equality QP on the rows active at ``x`` (as an active-set method ends).

    Interior-point and first-order solutions are accurate to their tolerance (~1e-6 on
    the jerks here); the active set they identify is right much earlier. The polished
    point is kept only if it is feasible and its multipliers have the right signs, so a
    wrong guess of the active set costs nothing but the attempt.
    """
    Ax = A @ x
    upper, lower = np.abs(Ax - ub) <= POLISH_ACTIVE, np.abs(Ax - lb) <= POLISH_ACTIVE
    act = upper | lower
    n, k = H.shape[0], int(act.sum())
    K = np.block([[H, A[act].T], [A[act], np.zeros((k, k))]])
    b = np.where(upper[act], ub[act], lb[act])
    sol, *_ = np.linalg.lstsq(K, np.concatenate([-g, b]), rcond=None)
    z, lam = sol[:n], sol[n:]
    # H z + g + A_act' lam = 0: an upper-active row needs lam >= 0, a lower one lam <= 0
    if np.any(np.where(upper[act], lam, -lam) < -1e-9):
        return x
    Az = A @ z
    if np.all(Az <= ub + POLISH_FEASIBLE) and np.all(Az >= lb - POLISH_FEASIBLE):
        return z
    return x


def _settings(solver: str) -> dict:
    """Tolerances tight enough for [`polish`][slipwalk.solvers.qpsolvers_backend.polish] to find the
    active set, not tighter.

    OSQP's own polishing is off: [`polish`][slipwalk.solvers.qpsolvers_backend.polish] does the
    same, and OSQP's prints a line to stdout (from C, verbose or not) that would end up in a user's
    piped output.
    """
    return {
        "osqp": {"eps_abs": 1e-7, "eps_rel": 1e-7, "max_iter": 100000, "polish": False},
        "proxqp": {"eps_abs": 1e-9, "eps_rel": 0.0},
        "clarabel": {"tol_gap_abs": 1e-10, "tol_gap_rel": 1e-10, "tol_feas": 1e-10},
        "scs": {"eps_abs": 1e-9, "eps_rel": 1e-9},
    }.get(solver, {})


class QpsolversBackend:
    """A solver qpsolvers drives (quadprog, OSQP, Clarabel, ProxQP, ...).

    Attributes:
        name: qpsolvers' name of the solver (``"osqp"``).
    """

    def __init__(self, solver: str) -> None:
        self.name = solver
        self._solver = solver

    def workspace(self, H: np.ndarray, A: np.ndarray) -> QpsolversWorkspace:
        """A workspace for constant ``H`` (n, n) and ``A`` (r, n)."""
        return QpsolversWorkspace(self._solver, H, A)
