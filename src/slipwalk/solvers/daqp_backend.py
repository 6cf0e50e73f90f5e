"""DAQP through its own Python API: one ``daqp.Model`` per constant ``(H, A)``.

The model is set up once (the Cholesky factor of H and the LDP form of A are kept) and
each solve only updates the gradient and the bounds; the active set of the previous
solve of the same model is the warm start.
"""

from __future__ import annotations

import time

import daqp
import numpy as np

from .base import QPSolution

# [m], [m/s^2]: DAQP's default (1e-6) equals slipwalk's verification tolerance, so on
# QPs at the edge of feasibility DAQP returned rows violated by 1.0004e-6 with an
# "optimal" status and the plan was rejected; a tighter primal tolerance leaves margin.
PRIMAL_TOL = 1e-9

# From daqp's api/daqp.h (DAQP_EXIT_*).
STATUS = {
    2: "soft-optimal",
    1: "optimal",
    -1: "infeasible",
    -2: "cycling",
    -3: "unbounded",
    -4: "iteration-limit",
    -5: "nonconvex",
    -6: "overdetermined-initial-set",
    -7: "time-limit",
    -8: "unsupported",
}


class DaqpWorkspace:
    """A ``daqp.Model`` for one constant Hessian ``H`` (n, n) and row matrix ``A`` (r, n),
    set up on the first solve and only updated after."""

    def __init__(self, H: np.ndarray, A: np.ndarray) -> None:
        # daqp reads H and A in place (writable C buffers; copied only if they are not)
        self._H = np.require(H, dtype=float, requirements=["C", "W"])
        self._A = np.require(A, dtype=float, requirements=["C", "W"])
        self._model: daqp.Model | None = None

    def solve(
        self, g: np.ndarray, lb: np.ndarray, ub: np.ndarray, A: np.ndarray | None = None
    ) -> QPSolution:
        """min ``1/2 u'Hu + g'u`` s.t. ``lb <= A u <= ub``; g (n,), lb and ub (r,); ``A``
        (r, n), when given, replaces the rows (DAQP refreshes its factor of A only).

        Warm-started from this workspace's previous solve; never raises, a failure comes
        back in the solution's status.
        """
        start = time.perf_counter()
        if A is not None:  # new constraint rows: copied into the buffer DAQP was set up on
            self._A[...] = A
        if self._model is None:
            self._model = daqp.Model()
            code = self._model.setup(self._H, g, self._A, ub, lb)
            code = code[0] if isinstance(code, tuple) else code
            if code < 0:
                elapsed = time.perf_counter() - start
                self._model = None
                return QPSolution(
                    None, f"setup-failed ({STATUS.get(code, code)})", code, False, elapsed
                )
            self._model.settings = {"primal_tol": PRIMAL_TOL}
        elif A is not None:
            # refreshes DAQP's factor of A only (H's stays); the active set is kept
            self._model.update(A=self._A, f=g, bupper=ub, blower=lb)
        else:
            self._model.update(f=g, bupper=ub, blower=lb)
        x, fval, code, info = self._model.solve()  # x: a fresh float64 array
        elapsed = time.perf_counter() - start
        return QPSolution(
            x,
            STATUS.get(code) or f"code {code}",
            code,
            code == 1,
            elapsed,
            info["iterations"],
            info,
            fval,
        )


class DaqpBackend:
    """DAQP through its native API, the default backend.

    Attributes:
        name: ``"daqp"``.
    """

    name = "daqp"

    def workspace(self, H: np.ndarray, A: np.ndarray) -> DaqpWorkspace:
        """A workspace for constant ``H`` (n, n) and ``A`` (r, n)."""
        return DaqpWorkspace(H, A)


def solve_once(
    H: np.ndarray,
    g: np.ndarray,
    A: np.ndarray,
    lb: np.ndarray,
    ub: np.ndarray,
    sense: np.ndarray | None = None,
    primal_tol: float = PRIMAL_TOL,
) -> QPSolution:
    """One-shot ``daqp.solve`` with no workspace: the plain way, for comparison, and for
    QPs whose ``H`` changes at every solve (the whole-body controller's).

    ``lb``, ``ub`` (ms + r,): their first ms entries bound ``u[:ms]`` directly (DAQP's
    simple bounds), the rest the rows of ``A`` (r, n); ``sense`` (ms + r,) int32 DAQP's
    constraint types (0 inequality, 5 equality), None: all inequalities.
    """
    start = time.perf_counter()
    # daqp reads H and A in place and writes neither: C-contiguous float arrays pass as
    # they are (no copy)
    x, _, code, info = daqp.solve(
        np.ascontiguousarray(H, dtype=float), g, np.ascontiguousarray(A, dtype=float), ub, lb,
        sense, primal_tol=primal_tol,
    )  # fmt: skip
    elapsed = time.perf_counter() - start
    return QPSolution(
        np.asarray(x, dtype=float), STATUS.get(code, f"code {code}"), int(code), code == 1, elapsed,
        int(info.get("iterations", -1)), info,
    )  # fmt: skip
