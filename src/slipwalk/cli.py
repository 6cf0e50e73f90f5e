"""Command line: thin subcommands that parse arguments and call the library."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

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
    if args.rate is not None:
        _check_rate(args.rate, args.swing_apex, scenario)
    out = prepare_dir(args.out, args.force)
    run = simulate(scenario, solver=args.solver)
    paths = write_run(run, out, figure=not args.no_figure)
    if args.rate is not None:
        paths += _write_control(run, out, args.rate, args.swing_apex)
    print(
        f"{scenario.name}: {run.n} samples, {len(run.footsteps['x']) - 1} steps, solver {run.solver}"
    )
    for p in paths:
        print(f"  wrote {p}")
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
    np.savez(buf, **ref.tsid_arrays())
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


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="slipwalk", description="Friction-aware walking pattern generation."
    )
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
        "--rate",
        type=float,
        default=None,
        help="also write control.npz/control.csv at this rate [Hz], a multiple of 1/T (e.g. 1000)",
    )
    s.add_argument(
        "--swing-apex", type=float, default=0.05, help="swing-foot apex height [m] for --rate"
    )
    s.set_defaults(func=_cmd_run)

    _add_validate(sub)
    return p


def main(argv: Sequence[str] | None = None) -> int:
    args = parser().parse_args(argv)
    try:
        return args.func(args)
    except SlipwalkError as exc:
        code = next((c for t, c in EXIT_CODES.items() if isinstance(exc, t)), 2)
        print(f"slipwalk: error: {exc}", file=sys.stderr)
        return code
    except KeyboardInterrupt:
        print("slipwalk: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
