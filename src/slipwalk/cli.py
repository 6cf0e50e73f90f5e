"""Command line: thin subcommands that parse arguments and call the library."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import NoReturn

from . import __version__, solvers
from .errors import OutputError, ParameterError, SlipwalkError, SolveError, SolverNotFoundError

# Exit status per error branch; 1 is reserved for "ran, but a check failed".
EXIT_CODES: dict[type, int] = {
    ParameterError: 3,
    SolveError: 4,
    OutputError: 5,
    SolverNotFoundError: 6,
}


def _cmd_scenarios(args: argparse.Namespace) -> int:
    from .scenario import bundled, load

    for name, path in bundled().items():
        print(f"{name:22s} {load(path).description}")
    return 0


def _cmd_run(args: argparse.Namespace) -> int:
    from .export import write_run
    from .output import prepare_dir
    from .scenario import load
    from .simulation import simulate

    scenario = load(args.scenario)
    solvers.get(args.solver)  # fail before any work if the solver is missing
    out = prepare_dir(args.out, args.force)
    run = simulate(scenario, solver=args.solver)
    paths = write_run(run, out, figure=not args.no_figure)
    steps = len(run.footsteps["x"]) - 1
    print(f"{scenario.name}: {run.n} samples, {steps} steps, solver {run.solver}")
    for p in paths:
        print(f"  wrote {p}")
    return 0


def _stress_out(path: str | None, force: bool, seed: int, episodes: int) -> Path:
    """The file the stress results go to; checked before the campaign runs.

    An explicit ``--out`` is never overwritten without ``--force``; without ``--out`` a
    fresh name is chosen in the working directory, so nothing is ever overwritten.
    """
    if path is None:
        stem = f"slipwalk-stress-seed{seed}-n{episodes}"
        p, k = Path(f"{stem}.json"), 1
        while p.exists():
            p, k = Path(f"{stem}-{k}.json"), k + 1
        return p
    p = Path(path)
    if p.is_dir():
        raise OutputError(f"--out {p}: is a directory; give a file name such as {p}/stress.json")
    if p.exists() and not force:
        raise OutputError(f"--out {p}: file exists; pass --force to overwrite it")
    try:
        p.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputError(f"--out {p}: cannot create its folder ({exc.strerror})") from exc
    return p


def _cmd_stress(args: argparse.Namespace) -> int:
    from . import stress
    from .output import write_json

    campaign = stress.Campaign(seed=args.seed, episodes=args.episodes, duration=args.duration)
    out = _stress_out(args.out, args.force, args.seed, args.episodes)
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


class _Parser(argparse.ArgumentParser):
    """argparse with usage errors on one line, like every other slipwalk error."""

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"slipwalk: error: {' '.join(message.split())} (see {self.prog} --help)\n")


def _int_at_least(minimum: int):
    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None
        if value < minimum:
            raise argparse.ArgumentTypeError(f"{value} is below {minimum}")
        return value

    return parse


def parser() -> argparse.ArgumentParser:
    p = _Parser(prog="slipwalk", description="Friction-aware walking pattern generation.")
    p.add_argument("--version", action="version", version=f"slipwalk {__version__}")
    sub = p.add_subparsers(dest="command", required=True)

    s = sub.add_parser("scenarios", help="list the bundled scenarios")
    s.set_defaults(func=_cmd_scenarios)

    s = sub.add_parser("run", help="simulate one scenario in closed loop and write its files")
    s.add_argument("scenario", help="a scenario .toml file, or a bundled scenario's name")
    s.add_argument("--out", required=True, help="output directory (must be empty unless --force)")
    s.add_argument(
        "--force", action="store_true", help="overwrite slipwalk's files in a non-empty --out"
    )
    s.add_argument("--solver", default=solvers.DEFAULT, help="QP solver name (default: daqp)")
    s.add_argument("--no-figure", action="store_true", help="skip overview.png")
    s.set_defaults(func=_cmd_run)

    s = sub.add_parser(
        "stress",
        help="seeded campaign of randomised episodes; prints the table of failures",
        description="Randomised episodes (commands, friction drops known and unknown, pushes "
        "of growing size, both double-support modes), each without and with the terminal "
        "constraint. Exit status 1 if any exception was not handled.",
    )
    s.add_argument("--episodes", type=_int_at_least(1), default=150, help="default: 150")
    s.add_argument("--seed", type=_int_at_least(0), default=2017, help="default: 2017")
    s.add_argument("--duration", type=float, default=6.0, help="[s] per episode, default 6.0")
    s.add_argument("--out", help="results file (.json); default: a new slipwalk-stress-*.json here")
    s.add_argument("--force", action="store_true", help="overwrite an existing --out file")
    s.set_defaults(func=_cmd_stress)
    return p


def main(argv: Sequence[str] | None = None) -> int:
    args = parser().parse_args(argv)
    try:
        return args.func(args)
    except SlipwalkError as exc:
        code = next((c for t, c in EXIT_CODES.items() if isinstance(exc, t)), 2)
        print(f"slipwalk: error: {' '.join(str(exc).split())}", file=sys.stderr)
        return code
    except KeyboardInterrupt:
        print("slipwalk: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
