"""``slipwalk scenarios``: the bundled scenarios."""

from __future__ import annotations

import argparse


def add(sub) -> None:
    s = sub.add_parser("scenarios", help="list the bundled scenarios")
    s.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..scenario import bundled, load

    for name, path in bundled().items():
        print(f"{name:22s} {load(path).description}")
    return 0
