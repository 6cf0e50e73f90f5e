"""What every subcommand shares: one-line errors, typed options, the rule for bad values.

The rule, on every subcommand: **a bad option value is a usage error, exit status 2**,
said on one line that names the option (``slipwalk: error: argument --episodes: 0 is
below 1``). A value the option alone rules out (not a number, out of range, not finite)
is caught while parsing, by the option types below. A value that only the library can
judge (a ``--rate`` that is not a multiple of the scenario's ``1/T``, a ``--duration``
off the sample grid) is checked before any work, inside
[`option_errors`][slipwalk.cli.common.option_errors], which turns the library's
[`ParameterError`][slipwalk.errors.ParameterError] into an
[`OptionError`][slipwalk.cli.common.OptionError] naming the option. Errors in a scenario file or a
parameter are exit status 3; see ``cli.EXIT_CODES``.
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable, Iterator, Mapping
from contextlib import contextmanager
from typing import NoReturn

from .. import solvers
from ..errors import ParameterError


class Parser(argparse.ArgumentParser):
    """argparse with usage errors on one line, like every other slipwalk error."""

    def error(self, message: str) -> NoReturn:
        """Exit with status 2 and ``message`` on one line of stderr."""
        self.exit(2, f"slipwalk: error: {' '.join(message.split())} (see {self.prog} --help)\n")


class OptionError(ParameterError):
    """A command-line option's value, ruled out by the library: a usage error (exit 2).

    Attributes:
        option: the option as typed on the command line (``--rate``).
    """

    def __init__(self, option: str, error: ParameterError) -> None:
        self.option = option
        super().__init__(error.field, error.value, error.allowed, error.hint)
        self.args = (f"argument {option}: {error}",)


@contextmanager
def option_errors(options: Mapping[str, str]) -> Iterator[None]:
    """Turn a [`ParameterError`][slipwalk.errors.ParameterError] on one of ``options`` (field name
    -> option, such as ``{"stress.duration": "--duration"}``) raised in the block into an
    [`OptionError`][slipwalk.cli.common.OptionError].

    Any other error passes unchanged.
    """
    try:
        yield
    except OptionError:
        raise
    except ParameterError as exc:
        option = options.get(exc.field)
        if option is None:
            raise
        raise OptionError(option, exc) from exc


def _real(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"{text!r} is not a finite number")
    return value


def int_at_least(minimum: int) -> Callable[[str], int]:
    """An option type: an integer >= ``minimum``."""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None
        if value < minimum:
            raise argparse.ArgumentTypeError(f"{value} is below {minimum}")
        return value

    return parse


def positive(text: str) -> float:
    """An option type: a finite number > 0."""
    value = _real(text)
    if value <= 0:
        raise argparse.ArgumentTypeError(f"{text} is not above 0")
    return value


def nonnegative(text: str) -> float:
    """An option type: a finite number >= 0."""
    value = _real(text)
    if value < 0:
        raise argparse.ArgumentTypeError(f"{text} is below 0")
    return value


def path(text: str) -> str:
    """An option type: a path the file system can hold (each component at most its
    ``NAME_MAX`` bytes, the whole at most ``PATH_MAX``), refused while parsing rather than
    as an ``OSError`` after the work."""
    import os

    try:
        name_max = os.pathconf(".", "PC_NAME_MAX")
        path_max = os.pathconf(".", "PC_PATH_MAX")
    except (OSError, ValueError, AttributeError):
        name_max, path_max = 255, 4096
    raw = os.fsencode(text)
    if not raw:
        raise argparse.ArgumentTypeError("an empty path")
    if len(raw) >= path_max:
        raise argparse.ArgumentTypeError(
            f"a path of {len(raw)} bytes: the file system takes at most {path_max - 1}"
        )
    for part in raw.split(b"/"):
        if len(part) > name_max:
            shown = part[:24].decode(errors="replace")
            raise argparse.ArgumentTypeError(
                f"the name {shown}... is {len(part)} bytes: the file system takes at most "
                f"{name_max} per name"
            )
    return text


def add_scenario(s: argparse.ArgumentParser) -> None:
    """The positional scenario argument: a file or a bundled name."""
    s.add_argument("scenario", help="a scenario .toml file, or a bundled scenario's name")


def add_out_dir(s: argparse.ArgumentParser) -> None:
    """``--out DIR`` (required) and ``--force``."""
    s.add_argument(
        "--out", required=True, type=path, help="output directory (must be empty unless --force)"
    )
    s.add_argument(
        "--force", action="store_true", help="overwrite slipwalk's files in a non-empty --out"
    )


def add_solver(s: argparse.ArgumentParser) -> None:
    """``--solver NAME`` (case-insensitive), default DAQP."""
    s.add_argument(
        "--solver",
        default=solvers.DEFAULT,
        help="QP solver name, any case (default: daqp; see slipwalk.solvers.available())",
    )
