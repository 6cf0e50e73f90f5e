"""QP backends, chosen by name.

``daqp`` (its native API, the default and a hard dependency) and every solver that
qpsolvers finds installed (``pip install slipwalk[solvers]``). Only the backend modules
import a solver.
"""

from __future__ import annotations

import difflib

from ..errors import ParameterError, SolverNotFoundError
from .base import Backend, QPSolution, Workspace
from .daqp_backend import DaqpBackend
from .qpsolvers_backend import QpsolversBackend, installed

DEFAULT = "daqp"
KNOWN = ["clarabel", "osqp", "proxqp", "quadprog", "piqp", "highs", "scs", "cvxopt", "gurobi"]
EXTRA = ("clarabel", "osqp", "proxqp", "quadprog")  # what ``slipwalk[solvers]`` installs
INSTALL_HINT = "pip install 'slipwalk[solvers]'"


def available() -> list[str]:
    """Names accepted by [`get`][slipwalk.solvers.get], the default first."""
    return [DEFAULT] + [s for s in installed() if s != DEFAULT]


def get(name: str) -> Backend:
    """The backend called ``name``, in any case (``"DAQP"``, ``"osqp"``).

    ``qpsolvers:NAME`` forces the qpsolvers route.

    Raises:
        ParameterError: ``name`` is not a string.
        SolverNotFoundError: no such solver is installed; the message lists those that
            are, suggests the nearest name, and tells how to install more when some are
            missing.
    """
    if not isinstance(name, str):
        raise ParameterError("solver", name, f"a solver name: {', '.join(available())}")
    key = name.strip().lower()
    if key == DEFAULT:
        return DaqpBackend()
    solver = key.removeprefix("qpsolvers:")
    if solver in installed():
        return QpsolversBackend(solver)
    missing = [s for s in EXTRA if s not in installed()]
    if solver in KNOWN:
        hint = "a solver qpsolvers can drive, but it is not installed; "
    else:
        close = difflib.get_close_matches(solver, KNOWN + available(), n=1)
        hint = f"did you mean {close[0]!r}? " if close else ""
    more = f" (to add {', '.join(missing)}: {INSTALL_HINT})" if missing else ""
    raise SolverNotFoundError(
        f"solver {name!r} is not available: {hint}installed: {', '.join(available())}{more}"
    )


__all__ = ["DEFAULT", "Backend", "QPSolution", "Workspace", "available", "get"]
