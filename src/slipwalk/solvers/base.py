"""What every QP backend returns, and the workspace interface the MPC drives."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np


@dataclass(slots=True)
class QPSolution:
    """A backend's answer, before slipwalk verifies it.

    Attributes:
        x: (n,) primal solution, or None when the backend gave none.
        status: backend status in words (``optimal``, ``infeasible``, ...).
        code: the backend's own status code.
        optimal: the backend claims optimality.
        solve_time: [s] wall time of the backend call.
        iterations: the backend's iteration count, if it says.
        raw: whatever the backend returned, untouched.
        objective: ``1/2 x'Hx + g'x`` at ``x``, if the backend says (None: compute it).
    """

    x: np.ndarray | None
    status: str
    code: int
    optimal: bool
    solve_time: float
    iterations: int | None = None
    raw: Any = None
    objective: float | None = None


class Workspace(Protocol):
    """A solver set up for one ``H`` (constant) and ``A``; ``g`` and the bounds change at
    every solve, ``A`` when given (same shape; rows turned with the feet)."""

    def solve(
        self, g: np.ndarray, lb: np.ndarray, ub: np.ndarray, A: np.ndarray | None = None
    ) -> QPSolution:
        """min ``1/2 u'Hu + g'u`` s.t. ``lb <= A u <= ub``; g (n,), lb and ub (r,)
        (``-inf``/``inf`` for a one-sided row); ``A`` (r, n), when given, replaces the
        constraint matrix from this solve on (same shape). Never raises for a failed
        solve."""
        ...


class Backend(Protocol):
    """A QP solver, by name; makes one [`Workspace`][slipwalk.solvers.base.Workspace] per constant
    ``(H, A)``.

    Attributes:
        name: the name [`slipwalk.solvers.get`][slipwalk.solvers.get] knows it by (lower case).
    """

    name: str

    def workspace(self, H: np.ndarray, A: np.ndarray) -> Workspace:
        """A workspace that keeps what it can (factorisation, active set) across solves."""
        ...
