"""QP backends, chosen by name.

``daqp`` (its native API, the default and a hard dependency) and every solver that
qpsolvers finds installed (``pip install slipwalk[solvers]``). Only the backend modules
import a solver.
"""

from __future__ import annotations

import difflib

from ..errors import SolverNotFoundError
from .base import Backend, QPSolution, Workspace
from .daqp_backend import DaqpBackend
from .qpsolvers_backend import QpsolversBackend, installed

DEFAULT = "daqp"
KNOWN = ["clarabel", "osqp", "proxqp", "quadprog", "piqp", "highs", "scs", "cvxopt", "gurobi"]


def available() -> list[str]:
    """Names accepted by :func:`get`, the default first."""
    return [DEFAULT] + [s for s in installed() if s != DEFAULT]


def get(name: str) -> Backend:
    """The backend called ``name``; ``qpsolvers:NAME`` forces the qpsolvers route."""
    if name == DEFAULT:
        return DaqpBackend()
    solver = name.removeprefix("qpsolvers:")
    if solver in installed():
        return QpsolversBackend(solver)
    if solver in KNOWN:
        hint = "a solver qpsolvers can drive, but it is not installed; "
    else:
        close = difflib.get_close_matches(solver, KNOWN + available(), n=1)
        hint = f"did you mean {close[0]!r}? " if close else ""
    raise SolverNotFoundError(
        f"solver {name!r} is not available: {hint}installed: {', '.join(available())} "
        "(more through qpsolvers: pip install 'slipwalk[solvers]')"
    )


__all__ = ["Backend", "QPSolution", "Workspace", "available", "get", "DEFAULT"]
