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
    SlipwalkError: 7,  # any other (a missing optional dependency, ...)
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
    if args.rate is not None:
        _check_rate(args.rate, args.swing_apex, scenario)
    out = prepare_dir(args.out, args.force)
    run = simulate(scenario, solver=args.solver)
    paths = write_run(run, out, figure=not args.no_figure)
    if args.rate is not None:
        paths += _write_control(run, out, args.rate, args.swing_apex)
    steps = len(run.footsteps["x"]) - 1
    print(f"{scenario.name}: {run.n} samples, {steps} steps, solver {run.solver}")
    for p in paths:
        print(f"  wrote {p}")
    return _report_degraded(run, args.allow_degraded)


def _report_degraded(run, allowed: bool) -> int:
    """A run with degraded plans is said so on stderr; exit 1 unless the user allows it."""
    if not run.degraded:
        return 0
    t, worst = max(((t, v) for t, vs in run.degraded for v in vs), key=lambda tv: tv[1].amount)
    print(
        f"slipwalk: {len(run.degraded)} of {run.n} samples degraded (constraints violated); "
        f"worst {worst.constraint}[{worst.sample}] by {worst.amount:.3g} in the plan of "
        f"t = {t:.2f} s; see the degraded/violation columns of trajectory.csv",
        file=sys.stderr,
    )
    return 0 if allowed else 1


def _cmd_bench(args: argparse.Namespace) -> int:
    from . import bench
    from .output import prepare_file, write_json
    from .scenario import load

    scenarios = [load(n) for n in args.scenarios or bench.DEFAULT_SCENARIOS]
    names = args.solver or [solvers.DEFAULT]  # (an append option's default would grow)
    for s in names:
        solvers.get(s)
    if args.json:
        prepare_file(args.json, args.force, "--json")
    result = bench.run(
        scenarios, names, repeat=args.repeat, scaling=not args.no_scaling,
        progress=lambda m: print(m, file=sys.stderr),
    )  # fmt: skip
    print(result.table())
    if args.json:
        write_json(args.json, result.to_dict())
        print(f"wrote {args.json}")
    return 0


def _cmd_reproduce(args: argparse.Namespace) -> int:
    from .reproduce import readme_markers, reproduce, update_readme

    solvers.get(args.solver)  # fail before any work if the solver is missing
    if args.readme:
        readme_markers(args.readme)  # and if the README cannot take the block
    rep = reproduce(
        args.out,
        solver=args.solver,
        force=args.force,
        progress=lambda msg: print(msg, file=sys.stderr, flush=True),
        jobs=args.jobs,
        mujoco=not args.no_mujoco,
    )
    for r in rep.results:
        print(f"  {r.id:4s} {'pass' if r.passed else 'FAIL'}  {r.measured}  [band: {r.band}]")
    if args.readme:
        command = f"slipwalk reproduce --out {args.out} --readme {args.readme}"
        print(f"updated {update_readme(args.readme, rep, command)}")
    n = len(rep.results)
    print(f"{n - len(rep.failed)} of {n} claims inside their bands, {rep.elapsed:.1f} s")
    if rep.experiment is not None:
        print(f"MuJoCo: {rep.experiment.verdict[1]}")
    html = rep.report_html.name if rep.report_html else "report.html"
    print(f"report: {rep.report_md} (and {html}, figures embedded)")
    if rep.failed:
        print(f"slipwalk: claims outside their bands: {', '.join(rep.failed)}", file=sys.stderr)
        return 1
    return 0


# --- control-rate output and MuJoCo validation (issue 6) ---------------------------


def _check_rate(rate: float, apex: float, scenario) -> None:
    from .control import SwingParams, per_sample

    per_sample(rate, scenario.params.gait.sample_time)
    SwingParams(apex=apex)


def _write_control(run, out, rate: float, apex: float) -> list:
    import io

    import numpy as np

    from .control import SwingParams, control_trajectory
    from .output import write_bytes, write_csv

    ref = control_trajectory(run, rate, SwingParams(apex=apex))
    buf = io.BytesIO()
    np.savez(buf, **ref.tsid_arrays())  # type: ignore[arg-type]
    return [
        write_bytes(out / "control.npz", buf.getvalue()),
        write_csv(out / "control.csv", ref.columns()),
    ]


def _cmd_validate(args: argparse.Namespace) -> int:
    from .output import prepare_dir
    from .replay import ReplayParams, check_mu
    from .scenario import load
    from .validation import validate, write_validation

    scenario = load(args.scenario)
    solvers.get(args.solver)
    if args.ground_mu is not None:
        check_mu(args.ground_mu)
    out = prepare_dir(args.out, args.force)
    rep = validate(scenario, args.ground_mu, args.solver, ReplayParams())
    paths = write_validation(rep, out, figure=not args.no_figure)
    s = rep.summary()
    floor = f"mu {args.ground_mu:g}" if args.ground_mu is not None else "the scenario's floor"
    print(
        f"{scenario.name} on {floor}: total slip {1e3 * s['total_slip']:.3f} mm, "
        f"max force ratio {s['max_ratio']:.3f} ({100 * s['max_usage']:.0f}% of mu), "
        f"max CoM error {1e3 * s['max_com_error']:.2f} mm, fell: {s['fell']}"
    )
    for p in paths:
        print(f"  wrote {p}")
    return 0


def _add_validate(sub) -> None:
    s = sub.add_parser(
        "validate", help="plan a scenario, replay it in MuJoCo on a real floor, measure slip"
    )
    s.add_argument("scenario", help="a scenario .toml file, or a bundled scenario's name")
    s.add_argument(
        "--ground-mu",
        type=float,
        default=None,
        help="floor friction (> 0); default: the scenario's own ground",
    )
    s.add_argument("--out", required=True, help="output directory (must be empty unless --force)")
    s.add_argument(
        "--force", action="store_true", help="overwrite slipwalk's files in a non-empty --out"
    )
    s.add_argument("--solver", default=solvers.DEFAULT, help="QP solver name (default: daqp)")
    s.add_argument("--no-figure", action="store_true", help="skip validation.png")
    s.set_defaults(func=_cmd_validate)


# --- end of issue 6 -------------------------------------------------------------------


def _stress_out(path: str | None, force: bool, seed: int, episodes: int) -> Path:
    """The file the stress results go to; checked before the campaign runs.

    An explicit ``--out`` is never overwritten without ``--force``; without ``--out`` a
    fresh name is chosen in the working directory, so nothing is ever overwritten.
    """
    from .output import prepare_file

    if path is None:
        stem = f"slipwalk-stress-seed{seed}-n{episodes}"
        p, k = Path(f"{stem}.json"), 1
        while p.exists():
            p, k = Path(f"{stem}-{k}.json"), k + 1
        return p
    return prepare_file(path, force)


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
    s.add_argument(
        "--allow-degraded",
        action="store_true",
        help="exit 0 even if some plans were degraded (constraints violated)",
    )
    s.add_argument(
        "--rate",
        type=float,
        default=None,
        help="also write control.npz/control.csv at this rate [Hz], a multiple of 1/T (e.g. 1000)",
    )
    s.add_argument(
        "--swing-apex", type=float, default=0.05, help="swing-foot apex height [m] for --rate"
    )
    s.set_defaults(func=_cmd_run)

    s = sub.add_parser("bench", help="time the MPC iteration against a plain implementation")
    s.add_argument(
        "scenarios", nargs="*", help="scenario files or bundled names (default: paper ones)"
    )
    s.add_argument("--solver", action="append", default=None, help="solver to time (repeatable)")
    s.add_argument(
        "--repeat",
        type=_int_at_least(1),
        default=5,
        help="closed-loop runs per scenario (default 5)",
    )
    s.add_argument("--no-scaling", action="store_true", help="skip the horizon-scaling table")
    s.add_argument("--json", help="also write the results to this JSON file")
    s.add_argument("--force", action="store_true", help="overwrite an existing --json file")
    s.set_defaults(func=_cmd_bench)

    s = sub.add_parser(
        "reproduce",
        help="run every paper scenario, redraw the paper's figures, check its claims",
        description="Run every bundled paper scenario once, write each run, the paper's "
        "figures 3-7 (PNG and SVG), claims.json, report.md and report.html into --out. "
        "Exit status 0 when every claim is inside its band, 1 otherwise.",
    )
    s.add_argument("--out", required=True, help="output directory (must be empty unless --force)")
    s.add_argument(
        "--force", action="store_true", help="overwrite slipwalk's files in a non-empty --out"
    )
    s.add_argument("--solver", default=solvers.DEFAULT, help="QP solver name (default: daqp)")
    s.add_argument(
        "--jobs",
        type=_int_at_least(1),
        default=None,
        help="processes drawing the figures (default: one per available core)",
    )
    s.add_argument(
        "--readme",
        metavar="README.md",
        help="also rewrite the figure and claims table between the README's "
        "'<!-- reproduce:claims:start/end -->' markers, copying the figure to docs/",
    )
    s.add_argument("--no-mujoco", action="store_true", help="skip the MuJoCo replay of scenario 2")
    s.set_defaults(func=_cmd_reproduce)

    _add_validate(sub)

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
