"""The one exception tree of slipwalk.

Everything slipwalk raises on purpose derives from [`SlipwalkError`][slipwalk.errors.SlipwalkError],
so a controller can catch one type; the command line maps each branch to its own exit status (see
``cli.EXIT_CODES``).
"""

from __future__ import annotations

from typing import Any


def _shown(value: Any, limit: int = 160) -> str:
    """A one-line, bounded repr of ``value`` (arrays as lists; a bool as a scenario file
    spells it, ``true``)."""
    if hasattr(value, "tolist") and not isinstance(value, (str, bytes)):
        value = value.tolist()
    if isinstance(value, bool):
        return "true" if value else "false"
    try:
        text = " ".join(repr(value).split())
    except ValueError:  # an integer past Python's int-to-string limit (4300 digits)
        return f"an integer of {value.bit_length()} bits" if isinstance(value, int) else "?"
    return text if len(text) <= limit else text[: limit - 4] + " ..."


def _rebuilt(cls: type[Exception], args: tuple, state: dict) -> Exception:
    """An error of ``cls`` with ``args`` and attributes ``state``, its ``__init__`` not
    called again (its signature is its own)."""
    error = cls.__new__(cls)
    Exception.__init__(error, *args)
    error.__dict__.update(state)
    return error


class SlipwalkError(Exception):
    """Root of every error slipwalk raises on purpose."""

    def __reduce__(self) -> tuple:
        # a worker process's error reaches the parent pickled, whatever the subclass's
        # __init__ takes
        return _rebuilt, (type(self), self.args, dict(self.__dict__))


MISSING: Any = type("Missing", (), {"__repr__": lambda self: "MISSING"})()
"""The value of a [`ParameterError`][slipwalk.errors.ParameterError] whose key was not given."""


class ParameterError(SlipwalkError, ValueError):
    """A parameter, scenario key or API argument is out of its allowed set.

    Attributes:
        field: dotted name of the offending field (``gait.sample_time``).
        value: the value that was given ([`MISSING`][slipwalk.errors.MISSING]: none).
        allowed: what would have been accepted.
        hint: how to fix it, when there is more to say (the nearest valid value).
    """

    def __init__(self, field: str, value: Any, allowed: str, hint: str = "") -> None:
        self.field = field
        self.value = value
        self.allowed = allowed
        self.hint = hint
        message = (
            f"{field} is missing: expected {allowed}"
            if value is MISSING
            else f"{field} = {_shown(value)} is invalid: expected {allowed}"
        )
        if hint:
            message += f" ({hint})"
        super().__init__(message)


class ScenarioError(ParameterError):
    """A scenario file is malformed (unknown key, wrong type, bad value)."""


class SolverNotFoundError(SlipwalkError, LookupError):
    """The requested QP solver is unknown or not installed."""


class SolveError(SlipwalkError, RuntimeError):
    """A QP could not be turned into a verified plan.

    Attributes:
        status: the solver's own status name (``infeasible``, ...).
        problem: the [`slipwalk.mpc.qp.QP`][slipwalk.mpc.qp.QP] that failed, for post-mortem.
        solution: the raw [`slipwalk.solvers.QPSolution`][slipwalk.solvers.base.QPSolution], if any.
        violations: the worst constraint violations found, if the check failed.
    """

    def __init__(
        self,
        message: str,
        status: str,
        problem: Any = None,
        solution: Any = None,
        violations: Any = None,
    ) -> None:
        self.status = status
        self.problem = problem
        self.solution = solution
        self.violations = violations
        super().__init__(message)


class ExportError(SlipwalkError):
    """A C export could not be generated, built or run: no C compiler, a compile error,
    a program that failed, or prepared QPs not of the form the C core takes."""


class OutputError(SlipwalkError, OSError):
    """An output directory or file cannot be written without losing user data."""


class SlipwalkWarning(UserWarning):
    """Something in the input that is legal but most likely not what was meant (a
    command change after the end of the run); the command line prints it on one line."""
