"""``slipwalk bench``: timings, measured in one run, printed and optionally saved."""

from __future__ import annotations

import argparse

from .. import solvers
from .common import int_at_least, path


def add(sub) -> None:
    """Register ``bench`` on the subparsers ``sub``."""
    s = sub.add_parser(
        "bench",
        help="time what a controller pays per tick (plan(), the README loop, the internal loop, "
        "the solver, a plain assembly, the exported C core) and the horizon scaling",
        description="Time what a controller pays per MPC tick, every path on the same ticks "
        "and interleaved repeat by repeat in one run: the public plan(), the README's "
        "receding-horizon loop, simulate's internal loop, the solver call, a plain per-tick "
        "assembly and the exported C core; then the horizon scaling, a sweep serial and on "
        "2 workers, and a Talos walk with each whole-body controller (each skipped by its "
        "--no- option). Prints the tables; --json writes them. Timings are never a pass or "
        "fail: exit status 0 (docs/guide/bench.md).",
    )
    s.add_argument(
        "scenarios", nargs="*", help="scenario files or bundled names (default: paper ones)"
    )
    s.add_argument("--solver", action="append", default=None, help="solver to time (repeatable)")
    s.add_argument(
        "--repeat",
        type=int_at_least(1),
        default=5,
        help="closed-loop runs per scenario (default 5)",
    )
    s.add_argument("--no-scaling", action="store_true", help="skip the horizon-scaling table")
    s.add_argument(
        "--no-humanoid", action="store_true", help="skip the Talos walk (slipwalk[humanoid])"
    )
    s.add_argument(
        "--no-sweep", action="store_true", help="skip the sweep table (serial and 2 workers)"
    )
    s.add_argument(
        "--no-c", action="store_true", help="skip the exported C core (built with cc when found)"
    )
    s.add_argument("--json", type=path, help="also write the results to this JSON file")
    s.add_argument("--force", action="store_true", help="overwrite an existing --json file")
    s.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """The ``bench`` subcommand; its exit status."""
    from ..output import prepare_file, write_json
    from ..scenario import load
    from ..tools import bench

    scenarios = [load(n) for n in args.scenarios or bench.DEFAULT_SCENARIOS]
    names = args.solver or [solvers.DEFAULT]  # (an append option's default would grow)
    for s in names:
        solvers.get(s)
    if args.json:
        prepare_file(args.json, args.force, "--json")
    result = bench.run(
        scenarios,
        names,
        repeat=args.repeat,
        scaling=not args.no_scaling,
        sweeps=not args.no_sweep,
        humanoid=not args.no_humanoid,
        c=not args.no_c,
    )
    print(result.table())
    if args.json:
        write_json(args.json, result.to_dict())
        print(f"wrote {args.json}")
    return 0
