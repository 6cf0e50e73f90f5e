"""``slipwalk scenarios``: the bundled scenarios, or one of them as TOML (``--show``)."""

from __future__ import annotations

import argparse


def add(sub) -> None:
    """Register ``scenarios`` on the subparsers ``sub``."""
    s = sub.add_parser(
        "scenarios",
        help="list the bundled scenarios, or print one (--show NAME)",
        description="List the bundled scenarios with their descriptions. With --show NAME, "
        "print that scenario's file as shipped; 'slipwalk init NAME FILE' copies it to edit.",
    )
    s.add_argument("--show", metavar="NAME", help="print this bundled scenario's TOML file")
    s.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """List the bundled scenarios, or print one; exit status 0."""
    from ..scenario import bundled, load
    from ..scenario.files import bundled_path

    if args.show is not None:
        print(bundled_path(args.show).read_text(encoding="utf-8"), end="")
        return 0
    for name, path in bundled().items():
        print(f"{name:22s} {load(path).description}")
    return 0
