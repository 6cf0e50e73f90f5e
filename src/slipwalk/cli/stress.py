"""``slipwalk stress``: the seeded failure campaign, and replaying or exporting one episode."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ..errors import OutputError, ParameterError
from .common import OptionError, int_at_least, option_errors, positive


def add(sub) -> None:
    """Register ``stress`` on the subparsers ``sub``."""
    s = sub.add_parser(
        "stress",
        help="seeded campaign of randomised episodes; prints the table of failures",
        description="Randomised episodes (commands, friction drops known and unknown, pushes "
        "sized against the capture bound of the state they meet, up to 1.2 times it, both double-support modes), each without and with the terminal "
        "constraint, on several worker processes. Exit status 1 if any episode was left "
        "without a plan or raised an unhandled exception. --replay and --export re-run "
        "one episode of the same campaign (same --seed, --episodes, --duration, --step-timing).",
    )
    s.add_argument("--episodes", type=int_at_least(1), default=150, help="default: 150")
    s.add_argument("--seed", type=int_at_least(0), default=2017, help="default: 2017")
    s.add_argument("--duration", type=positive, default=6.0, help="[s] per episode, default 6.0")
    s.add_argument(
        "--step-timing",
        choices=("fixed", "adaptive"),
        default="fixed",
        help="the MPC's step timing (default: fixed, the paper's)",
    )
    s.add_argument(
        "--workers",
        type=int_at_least(1),
        default=None,
        help="worker processes (default: every core)",
    )
    s.add_argument("--scheduler", help="Dask scheduler address (default: local processes)")
    s.add_argument(
        "--estimate",
        choices=("off", "online"),
        default="off",
        help="online: also walk every unknown drop with the friction estimator, on the "
        "LIPM's slip model (docs/guide/estimation.md), and count both ways",
    )
    s.add_argument("--out", help="results file (.json); default: a new slipwalk-stress-*.json here")
    s.add_argument("--force", action="store_true", help="overwrite an existing --out or --export")
    s.add_argument(
        "--replay",
        type=int_at_least(0),
        metavar="INDEX",
        help="re-run episode INDEX, print every tick's status",
    )
    s.add_argument(
        "--export",
        nargs=2,
        metavar=("INDEX", "FILE"),
        help="write episode INDEX as a scenario file that 'slipwalk run' reproduces",
    )
    s.add_argument(
        "--terminal",
        choices=("off", "on"),
        default="off",
        help="terminal constraint of the --export scenario (default: off)",
    )
    s.set_defaults(func=run)


OPTIONS = {
    "stress.seed": "--seed",
    "stress.episodes": "--episodes",
    "stress.duration": "--duration",
    "stress.estimate": "--estimate",
    "workers": "--workers",
    "scheduler": "--scheduler",
}


def _campaign(args: argparse.Namespace):
    """The campaign of ``args``; a value the library rules out names its option."""
    from ..tools import stress

    with option_errors(OPTIONS):
        return stress.Campaign(
            seed=args.seed,
            episodes=args.episodes,
            duration=args.duration,
            step_timing=args.step_timing,
            estimate=args.estimate,
        )


def _index(option: str, text: object, episodes: int) -> int:
    """An episode index of the campaign, or the usage error naming ``option``."""
    allowed = f"an episode index in [0, {episodes - 1}]"
    try:
        index = int(str(text))
    except ValueError:
        raise OptionError(option, ParameterError("index", text, allowed)) from None
    if not 0 <= index < episodes:
        raise OptionError(option, ParameterError("index", index, allowed))
    return index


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
    from dataclasses import asdict

    from ..output import streamed_json
    from ..tools import stress

    campaign = _campaign(args)
    if args.replay is not None and args.export is not None:
        raise OptionError(
            "--replay", ParameterError("replay", args.replay, "either --replay or --export")
        )
    if args.replay is not None:
        print(stress.replay_table(campaign, _index("--replay", args.replay, campaign.episodes)))
        return 0
    if args.export is not None:
        return _export(campaign, args)
    out = _out(args.out, args.force, args.seed, args.episodes)
    try:
        with streamed_json(out, {"campaign": asdict(campaign)}, "episodes") as (add, tail):
            with option_errors(OPTIONS):
                result = stress.run(
                    campaign,
                    workers=args.workers,
                    scheduler=args.scheduler,
                    sink=lambda r: add(r.to_dict()),
                    keep=False,
                )
            tail.update({k: v for k, v in result.to_dict().items() if k != "campaign"})
    except OSError as exc:
        raise OutputError(f"--out {out}: cannot write it ({exc.strerror})") from exc
    print(result.table())
    print(f"  wrote {out}")
    for n in result.notable:
        if n["error"]:
            what = "left without a plan" if n["error_kind"] == "solve" else "unhandled exception"
            print(
                f"slipwalk: {what} in episode {n['episode']} (seed {n['seed']}, terminal "
                f"{n['terminal']}): {n['error']}; replay: {n['replay']}",
                file=sys.stderr,
            )
    return 1 if result.solve_errors or result.unhandled else 0


def _export(campaign, args: argparse.Namespace) -> int:
    from ..output import prepare_file, write_text
    from ..scenario.writer import dumps

    index = _index("--export", args.export[0], campaign.episodes)
    path = prepare_file(args.export[1], args.force, option="--export")
    terminal = args.terminal == "on"
    scenario = campaign.episode(index).sized(terminal).scenario(terminal)
    replay = campaign.command(f"--replay {index}")
    header = (
        f"episode {index} of {campaign.command('')}(terminal {args.terminal}); "
        f"'slipwalk run' reproduces it bit for bit; ticks: {replay}"
    )
    try:
        write_text(path, dumps(scenario, header=header))
    except OSError as exc:
        raise OutputError(f"--export {path}: cannot write it ({exc.strerror})") from exc
    print(
        f"  wrote {path} (episode {index}, terminal {args.terminal}); run it: slipwalk run {path} --out DIR"
    )
    return 0
