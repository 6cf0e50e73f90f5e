"""``slipwalk stress``: the seeded failure campaign, and replaying or exporting one episode."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from pathlib import Path

from ..errors import OutputError, ParameterError
from .common import OptionError, int_at_least, nonnegative, option_errors, path, positive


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
    s.add_argument(
        "--robot",
        choices=("talos", "g1"),
        help="the robot campaign: humanoid walks in MuJoCo (docs/guide/stress.md#robot); "
        "without it, the point-mass campaign",
    )
    s.add_argument(
        "--controller",
        choices=("torque", "position"),
        help="--robot: the whole-body controller (default: torque)",
    )
    s.add_argument(
        "--max-push",
        type=nonnegative,
        help="--robot: the largest push drawn, as a fraction of its capture bound (default 1.0)",
    )
    s.add_argument(
        "--resume",
        action="store_true",
        help="--robot: finish an interrupted campaign from its journal (FILE.json.partial)",
    )
    s.add_argument(
        "--episodes", type=int_at_least(1), help="default: 150 (point mass), 400 (--robot)"
    )
    s.add_argument(
        "--seed", type=int_at_least(0), help="default: 2017 (point mass), 2024 (--robot)"
    )
    s.add_argument(
        "--duration",
        type=positive,
        help="[s] per episode, default 6.0 (point mass); --robot: drawn from 6 to 8 s",
    )
    s.add_argument(
        "--step-timing",
        choices=("fixed", "adaptive"),
        help="point mass: the MPC's step timing (default: fixed, the paper's); --robot draws "
        "it per episode",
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
        help="online: also walk every unknown drop with the friction estimator, on the "
        "LIPM's slip model (docs/guide/estimation.md), and count both ways",
    )
    s.add_argument(
        "--out", type=path, help="results file (.json); default: a new slipwalk-stress-*.json here"
    )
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
        help="point mass: terminal constraint of the --export scenario (default: off)",
    )
    s.set_defaults(func=run)


OPTIONS = {
    "stress.seed": "--seed",
    "stress.episodes": "--episodes",
    "stress.duration": "--duration",
    "stress.estimate": "--estimate",
    "stress.max_push": "--max-push",
    "workers": "--workers",
    "scheduler": "--scheduler",
}
ROBOT_ONLY = ("--controller", "--max-push", "--resume")
POINT_MASS_ONLY = ("--step-timing", "--estimate", "--terminal")


def _given(args: argparse.Namespace, option: str) -> bool:
    value = getattr(args, option[2:].replace("-", "_"))
    return value is not None and value is not False


_CAMPAIGN = ("seed", "episodes", "duration", "step_timing", "estimate")
_ROBOT_CAMPAIGN = ("robot", "controller", "seed", "episodes", "duration", "max_push")


def _given_values(args: argparse.Namespace, fields: tuple[str, ...]) -> dict:
    """The campaign's fields given on the command line; the others keep the campaign's
    own defaults (the two campaigns' differ)."""
    return {f: getattr(args, f) for f in fields if getattr(args, f) is not None}


def _campaign(args: argparse.Namespace):
    """The campaign of ``args``; a value the library rules out names its option."""
    from ..tools import stress

    for option in ROBOT_ONLY:
        if _given(args, option):
            raise OptionError(option, ParameterError(option[2:], True, "only with --robot"))
    with option_errors(OPTIONS):
        return stress.Campaign(**_given_values(args, _CAMPAIGN))


def _robot_campaign(args: argparse.Namespace):
    """The robot campaign of ``args``."""
    from ..campaign import RobotCampaign

    for option in POINT_MASS_ONLY:
        if _given(args, option):
            raise OptionError(
                option,
                ParameterError(
                    option[2:], getattr(args, option[2:].replace("-", "_")),
                    "not with --robot (its episodes draw their step timing and floors)",
                ),
            )  # fmt: skip
    with option_errors(OPTIONS):
        return RobotCampaign(**_given_values(args, _ROBOT_CAMPAIGN))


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


def _export_file(text: str) -> str:
    """``--export``'s FILE, refused as the ``path`` option type refuses a path (one
    option takes both INDEX and FILE, so no option type can check FILE alone)."""
    try:
        return path(text)
    except argparse.ArgumentTypeError as exc:
        allowed = "a path the file system can hold"
        raise OptionError("--export", ParameterError("file", text, allowed, str(exc))) from None


def _out(path: str | None, force: bool, seed: int, episodes: int) -> Path:
    """The file the stress results go to; checked before the campaign runs.

    An explicit ``--out`` is never overwritten without ``--force``; without ``--out`` a
    fresh name is chosen in the working directory, so nothing is ever overwritten.
    """
    from ..output import prepare_file

    if path is None:
        return _fresh(f"slipwalk-stress-seed{seed}-n{episodes}", Path.exists)
    return prepare_file(path, force)


def _fresh(stem: str, taken: Callable[[Path], bool]) -> Path:
    """``STEM.json`` here, or ``STEM-1.json``, ``STEM-2.json``, ...: the first not ``taken``."""
    p, k = Path(f"{stem}.json"), 1
    while taken(p):
        p, k = Path(f"{stem}-{k}.json"), k + 1
    return p


def run(args: argparse.Namespace) -> int:
    """The ``stress`` subcommand; its exit status."""
    from dataclasses import asdict

    from ..output import streamed_json
    from ..tools import stress

    if args.replay is not None and args.export is not None:
        raise OptionError(
            "--replay", ParameterError("replay", args.replay, "either --replay or --export")
        )
    if args.robot is not None:
        return _robot(_robot_campaign(args), args)
    campaign = _campaign(args)
    if args.replay is not None:
        print(stress.replay_table(campaign, _index("--replay", args.replay, campaign.episodes)))
        return 0
    if args.export is not None:
        return _export(campaign, args)
    out = _out(args.out, args.force, campaign.seed, campaign.episodes)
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
    path = prepare_file(_export_file(args.export[1]), args.force, option="--export")
    terminal = args.terminal == "on"
    args.terminal = args.terminal or "off"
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


def _robot(campaign, args: argparse.Namespace) -> int:
    """``stress --robot``: the campaign, or one episode replayed or exported."""
    from .. import campaign as robot_campaign
    from ..output import prepare_file, write_text
    from ..scenario.writer import dumps

    if args.replay is not None:
        index = _index("--replay", args.replay, campaign.episodes)
        r = robot_campaign.replay(campaign, index)
        print(_episode_line(r))
        print(
            f"  export: {campaign.command(f'--export {index} stress-{campaign.robot}-{index}.toml')}"
        )
        return 1 if r["error"] else 0
    if args.export is not None:
        index = _index("--export", args.export[0], campaign.episodes)
        path = prepare_file(_export_file(args.export[1]), args.force, option="--export")
        ep = campaign.episode(index).sized()
        header = (
            f"episode {index} of {campaign.command('')}; 'slipwalk validate' walks it to the "
            f"campaign's figures; the campaign's record: {campaign.command(f'--replay {index}')}"
        )
        try:
            write_text(path, dumps(ep.scenario(), header=header))
        except OSError as exc:
            raise OutputError(f"--export {path}: cannot write it ({exc.strerror})") from exc
        print(f"  wrote {path} (episode {index}); walk it: slipwalk validate {path} --out DIR")
        return 0
    out = _robot_out(args, campaign)
    try:
        with option_errors(OPTIONS):
            summary = robot_campaign.run(
                campaign, out, workers=args.workers, scheduler=args.scheduler, resume=args.resume
            )
    except OSError as exc:
        raise OutputError(f"--out {out}: cannot write it ({exc.strerror})") from exc
    except KeyboardInterrupt:
        journal = robot_campaign.journal_of(out)
        lines = journal.read_text(encoding="utf-8").count("\n") if journal.exists() else 0
        if lines > 1:  # the campaign's head and at least one record
            print(
                f"slipwalk: interrupted; the episodes walked so far are kept in {journal}: "
                f"{campaign.command(f'--out {out} --resume')} finishes the campaign",
                file=sys.stderr,
            )
        else:
            print("slipwalk: interrupted before the first episode ended", file=sys.stderr)
        return 130
    print(summary.table())
    print(f"  wrote {out}")
    return 1 if summary.errors else 0


def _robot_out(args: argparse.Namespace, campaign) -> Path:
    """The robot campaign's results file: ``--out`` (new, ``--force`` to overwrite, or the
    one an interrupted run with ``--resume`` was writing), else a new name here."""
    from ..campaign import journal_of
    from ..output import prepare_file

    if args.resume and args.out is None:
        raise OptionError(
            "--resume", ParameterError("resume", True, "with the --out it was writing")
        )
    if args.out is None:
        stem = f"slipwalk-stress-{campaign.robot}-seed{campaign.seed}-n{campaign.episodes}"
        return _fresh(stem, lambda p: p.exists() or journal_of(p).exists())
    if args.resume:
        if not journal_of(args.out).exists():
            raise OutputError(
                f"--out {args.out}: no {journal_of(args.out).name} beside it: nothing to resume"
            )
        return Path(args.out)
    out = prepare_file(args.out, args.force)
    if args.force:  # only once --out is known to take the results: a refused --out keeps it
        journal_of(out).unlink(missing_ok=True)
    return out


def _episode_line(r: dict) -> str:
    """One episode's record in a few lines."""
    if r["error"]:
        return f"episode {r['index']}: {r['error']}"
    push = (
        f"push {r['impulse']:.1f} N s at {r['push_t']:g} s ({r['push_fraction']:.2f} of its "
        f"bound {r['push_bound']:.1f} N s)" if r["push_t"] is not None else "no push"
    )  # fmt: skip
    walked = (
        f"fell at {r['fall_time']:.2f} s ({r['fall_reason']}; cause: {r['fall_cause']})"
        if r["fell"] else f"walked {r['walked']:g} s"
    )  # fmt: skip
    lipm = "feasible" if r["lipm_feasible"] else f"degraded {r['lipm_degraded']} samples"
    lines = [
        f"episode {r['index']} (seed {r['seed']}): {r['robot']}, {r['controller']} control, "
        f"{r['category']} floor, {r['command']}, {r['timing']} timing, {push}",
        f"  {walked}; total slip {r['total_slip'] * 1e3:.3f} mm, max usage "
        f"{r['max_usage']:.3f} of mu, max cone usage {r['max_cone_usage']:.3f} "
        f"(touch-down {r['max_touchdown_cone_usage']:.3f}), LIPM "
        f"{lipm}, "
        f"plans {r['plan_status']}",
    ]
    if not r["known_floor"]:
        lines.append(
            f"  estimator: {r['detections']} slips detected; without it: total slip "
            f"{r['without_slip'] * 1e3:.3f} mm{', fell' if r['without_fell'] else ''}"
        )
    return "\n".join(lines)
