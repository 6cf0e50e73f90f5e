"""Command line: thin subcommands that parse arguments and call the library.

One module per subcommand, each with ``add(subparsers)`` that registers it and a
``run(args) -> exit status``. Errors reach the user on one line, never as a traceback.
"""

from __future__ import annotations

import os
import signal
import sys
import threading
import warnings
from collections.abc import Sequence

from .._version import __version__
from ..errors import (
    OutputError,
    ParameterError,
    SlipwalkError,
    SlipwalkWarning,
    SolveError,
    SolverNotFoundError,
)
from . import (
    bench,
    envelope,
    export_c,
    init,
    plot,
    reproduce,
    run,
    scenarios,
    stress,
    sweep,
    tune,
    validate,
)
from .common import OptionError, Parser

COMMANDS = (
    scenarios, init, run, bench, reproduce, validate, stress, sweep, envelope, tune, plot,
    export_c,
)  # fmt: skip

# Exit status per error branch; 1 is reserved for "ran, but a check failed".
EXIT_CODES: dict[type, int] = {
    OptionError: 2,  # a bad option value is a usage error (cli/common.py), before ParameterError
    ParameterError: 3,
    SolveError: 4,
    OutputError: 5,
    SolverNotFoundError: 6,
    SlipwalkError: 7,  # any other (a missing optional dependency, ...)
}


DEBUG = "SLIPWALK_DEBUG"  # set to 1: an unexpected exception shows its traceback


def parser() -> Parser:
    """The ``slipwalk`` argument parser, every subcommand of ``COMMANDS`` registered."""
    p = Parser(prog="slipwalk", description="Friction-aware walking pattern generation.")
    p.add_argument("--version", action="version", version=f"slipwalk {__version__}")
    sub = p.add_subparsers(dest="command", required=True)
    for command in COMMANDS:
        command.add(sub)
    return p


def _closed_pipe() -> int:
    """The reader of stdout went away (``| head``): end quietly, as Unix tools do.

    stdout is pointed at /dev/null so that the interpreter's final flush does not raise
    again on the way out.
    """
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError):
        pass
    return 0


def _terminated(signum, frame) -> None:
    """SIGTERM ends the command like Ctrl-C does: cleanup blocks run, nothing is half-written."""
    raise KeyboardInterrupt


_show_warning = warnings.showwarning


def _warning(message, category, filename, lineno, file=None, line=None) -> None:
    """slipwalk's own warnings on one line of stderr, like its errors; others as usual."""
    if issubclass(category, SlipwalkWarning):
        print(f"slipwalk: warning: {' '.join(str(message).split())}", file=sys.stderr)
    else:
        _show_warning(message, category, filename, lineno, file, line)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line with ``argv`` (default: ``sys.argv[1:]``); the exit status."""
    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGTERM, _terminated)
    try:
        with warnings.catch_warnings():
            warnings.showwarning = _warning
            args = parser().parse_args(argv)
            return args.func(args)
    except BrokenPipeError:
        return _closed_pipe()
    except SlipwalkError as exc:
        code = next((c for t, c in EXIT_CODES.items() if isinstance(exc, t)), 2)
        print(f"slipwalk: error: {' '.join(str(exc).split())}", file=sys.stderr)
        return code
    except KeyboardInterrupt:
        print("slipwalk: interrupted", file=sys.stderr)
        return 130
    except Exception as exc:  # a bug: still one line, the traceback only when asked for
        if os.environ.get(DEBUG, "") not in ("", "0"):
            raise
        print(
            f"slipwalk: internal error: {type(exc).__name__}: {' '.join(str(exc).split())} "
            f"(a bug in slipwalk: please report it with the command; {DEBUG}=1 shows the "
            "traceback)",
            file=sys.stderr,
        )
        return EXIT_CODES[SlipwalkError]


if __name__ == "__main__":
    sys.exit(main())
