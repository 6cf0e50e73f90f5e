"""``slipwalk stress``: the seeded failure campaign."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ..errors import OutputError
from .common import int_at_least, option_errors, positive


def add(sub) -> None:
    """Register ``stress`` on the subparsers ``sub``."""
    s = sub.add_parser(
        "stress",
        help="seeded campaign of randomised episodes; prints the table of failures",
        description="Randomised episodes (commands, friction drops known and unknown, pushes "
        "of growing size, both double-support modes), each without and with the terminal "
        "constraint. Exit status 1 if any exception was not handled.",
    )
    s.add_argument("--episodes", type=int_at_least(1), default=150, help="default: 150")
    s.add_argument("--seed", type=int_at_least(0), default=2017, help="default: 2017")
    s.add_argument("--duration", type=positive, default=6.0, help="[s] per episode, default 6.0")
    s.add_argument("--out", help="results file (.json); default: a new slipwalk-stress-*.json here")
    s.add_argument("--force", action="store_true", help="overwrite an existing --out file")
    s.set_defaults(func=run)


def _out(path: str | None, force: bool, seed: int, episodes: int) -> Path:
    """The file the stress results go to; checked before the campaign runs.

    An explicit ``--out`` is never overwritten without ``--force``; without ``--out`` a
    fresh name is chosen in the working directory, so nothing is ever overwritten.
    """
    from ..output import prepare_file

    if path is None:
        stem = f"slipwalk-stress-seed{seed}-n{episodes}"
        p, k = Path(f"{stem}.json"), 1
        while p.exists():
            p, k = Path(f"{stem}-{k}.json"), k + 1
        return p
    return prepare_file(path, force)


def run(args: argparse.Namespace) -> int:
    """The ``stress`` subcommand; its exit status."""
    from ..output import write_json
    from ..tools import stress

    options = {
        "stress.seed": "--seed",
        "stress.episodes": "--episodes",
        "stress.duration": "--duration",
    }
    with option_errors(options):
        campaign = stress.Campaign(seed=args.seed, episodes=args.episodes, duration=args.duration)
    out = _out(args.out, args.force, args.seed, args.episodes)
    result = stress.run(campaign)
    try:
        write_json(out, result.to_dict())
    except OSError as exc:
        raise OutputError(f"--out {out}: cannot write it ({exc.strerror})") from exc
    print(result.table())
    print(f"  wrote {out}")
    for r in result.unhandled:
        print(
            f"slipwalk: unhandled exception in episode {r.episode.index} (seed {r.episode.seed},"
            f" terminal {r.terminal}): {r.error}",
            file=sys.stderr,
        )
    return 1 if result.unhandled else 0
