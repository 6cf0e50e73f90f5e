"""Any QP solver that qpsolvers knows, called through ``qpsolvers.solve_problem``.

Two-sided rows ``lb <= A u <= ub`` become ``G = [A; -A]``, ``h = [ub; -lb]``, less the
rows whose bound is infinite. These
backends keep no state between solves: they are the reference, not the fast path.
"""

from __future__ import annotations

import time

import numpy as np

from .base import QPSolution


def installed() -> list[str]:
    try:
        import qpsolvers
    except ImportError:
        return []
    return sorted(qpsolvers.available_solvers)


class QpsolversWorkspace:
    def __init__(self, solver: str, H: np.ndarray, A: np.ndarray) -> None:
        self._solver = solver
        self._H = np.array(H, dtype=float)  # some backends need writable arrays
        self._G = np.vstack([A, -A])

    def solve(self, g: np.ndarray, lb: np.ndarray, ub: np.ndarray) -> QPSolution:
        import qpsolvers

        h = np.concatenate([ub, -lb])
        finite = np.isfinite(h)  # one-sided rows (the softened QP): drop the infinite side
        problem = qpsolvers.Problem(self._H, g, self._G[finite], h[finite])
        start = time.perf_counter()
        try:
            sol = qpsolvers.solve_problem(problem, solver=self._solver, **_settings(self._solver))
        except Exception as exc:  # a backend's own error is reported, not leaked
            return QPSolution(None, f"error: {exc}", -100, False, time.perf_counter() - start)
        elapsed = time.perf_counter() - start
        found = bool(sol.found) and sol.x is not None
        x = None if sol.x is None else np.asarray(sol.x, dtype=float)
        return QPSolution(
            x, "optimal" if found else "not-found", 1 if found else -1, found, elapsed, raw=sol
        )


def _settings(solver: str) -> dict:
    """Tight tolerances so first-order and interior-point solvers agree to ~1e-8."""
    return {
        # polishing with a tiny delta recovers the active-set solution to ~1e-11
        "osqp": {
            "eps_abs": 1e-13,
            "eps_rel": 1e-13,
            "max_iter": 1000000,
            "polish": True,
            "polish_refine_iter": 50,
            "delta": 1e-10,
        },
        "proxqp": {"eps_abs": 1e-10, "eps_rel": 0.0},
        "clarabel": {
            "tol_gap_abs": 1e-12,
            "tol_gap_rel": 1e-12,
            "tol_feas": 1e-12,
            "tol_ktratio": 1e-10,
        },
        "scs": {"eps_abs": 1e-9, "eps_rel": 1e-9},
    }.get(solver, {})


class QpsolversBackend:
    def __init__(self, solver: str) -> None:
        self.name = solver
        self._solver = solver

    def workspace(self, H: np.ndarray, A: np.ndarray) -> QpsolversWorkspace:
        return QpsolversWorkspace(self._solver, H, A)
