"""What every subcommand shares: the one-line argparse errors, typed options."""

from __future__ import annotations

import argparse
from typing import NoReturn

from .. import solvers


class Parser(argparse.ArgumentParser):
    """argparse with usage errors on one line, like every other slipwalk error."""

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"slipwalk: error: {' '.join(message.split())} (see {self.prog} --help)\n")


def int_at_least(minimum: int):
    """An argparse type: an integer >= ``minimum``."""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None
        if value < minimum:
            raise argparse.ArgumentTypeError(f"{value} is below {minimum}")
        return value

    return parse


def add_scenario(s: argparse.ArgumentParser) -> None:
    s.add_argument("scenario", help="a scenario .toml file, or a bundled scenario's name")


def add_out_dir(s: argparse.ArgumentParser) -> None:
    s.add_argument("--out", required=True, help="output directory (must be empty unless --force)")
    s.add_argument(
        "--force", action="store_true", help="overwrite slipwalk's files in a non-empty --out"
    )


def add_solver(s: argparse.ArgumentParser) -> None:
    s.add_argument("--solver", default=solvers.DEFAULT, help="QP solver name (default: daqp)")
