"""``slipwalk run``: one scenario in closed loop, its files, optionally control-rate output."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .. import solvers
from ..errors import ParameterError
from .common import (
    OptionError,
    add_out_dir,
    add_scenario,
    add_solver,
    nonnegative,
    option_errors,
    positive,
)

ESTIMATE_NOTE = (
    'estimate = "online": the LIPM has no measured contacts, so the estimator read the '
    "soles of the stated slip model (docs/guide/estimation.md); for measured contacts "
    "run slipwalk validate"
)


def add(sub) -> None:
    """Register ``run`` on the subparsers ``sub``."""
    s = sub.add_parser(
        "run",
        help="simulate one scenario in closed loop and write its files",
        description="Simulate SCENARIO in closed loop on the LIPM (the MPC re-planning every "
        "sample), print a summary and write trajectory.csv, footsteps.csv, summary.json and "
        "overview.png into --out; with --rate, also control-rate references (control.npz, "
        "control.csv) for a whole-body controller. A walk that reaches less than 90 %% of its "
        "command says so, naming what holds it back. Exit status 0, or 1 when plans were "
        "degraded (unless --allow-degraded).",
    )
    add_scenario(s)
    add_out_dir(s)
    add_solver(s)
    s.add_argument("--no-figure", action="store_true", help="skip overview.png")
    s.add_argument(
        "--allow-degraded",
        action="store_true",
        help="exit 0 even if some plans were degraded (constraints violated)",
    )
    s.add_argument(
        "--rate",
        type=positive,
        default=None,
        help="also write control.npz/control.csv at this rate [Hz], a multiple of 1/T (e.g. 1000)",
    )
    s.add_argument(
        "--swing-apex",
        type=nonnegative,
        default=None,
        help="swing-foot apex height [m] of the --rate output (default 0.05)",
    )
    s.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """The ``run`` subcommand; its exit status."""
    from ..output import staged_dir
    from ..scenario import load, simulate
    from ..scenario.export import write_run
    from ..scenario.metrics import describe

    if args.swing_apex is not None and args.rate is None:
        raise OptionError(
            "--swing-apex",
            ParameterError("swing.apex", args.swing_apex, "--rate too: it shapes that output"),
        )
    args.swing_apex = 0.05 if args.swing_apex is None else args.swing_apex
    scenario = load(args.scenario)
    solvers.get(args.solver)  # fail before any work if the solver is missing
    if args.rate is not None:
        with option_errors({"rate": "--rate", "swing.apex": "--swing-apex"}):
            _check_rate(args.rate, args.swing_apex, scenario)
    with staged_dir(args.out, args.force) as work:
        result = simulate(scenario, solver=args.solver)
        paths = write_run(result, work)
        if not args.no_figure:
            from .. import plotting

            paths += plotting.save(plotting.overview(result), work / "overview.png")
        if args.rate is not None:
            paths += _write_control(result, work, args.rate, args.swing_apex)
    paths = [Path(args.out) / p.relative_to(work) for p in paths]
    warn_shortfall(result, args.solver)
    warn_untested(scenario)
    if scenario.estimation.online:
        print(ESTIMATE_NOTE)
    print("\n".join(describe(result)))
    for p in paths:
        print(f"  wrote {p}")
    return max(report_lost(result), report_degraded(result, args.allow_degraded))


def warn_shortfall(run, solver: str) -> None:
    """A walk that reaches less than 90 % of its command says so, with what holds it back
    ([`slipwalk.scenario.shortfall`][slipwalk.scenario.shortfall])."""
    import warnings

    from ..errors import SlipwalkWarning
    from ..scenario.shortfall import warning

    text = warning(run, solver)
    if text:
        warnings.warn(text, SlipwalkWarning, stacklevel=2)


def warn_untested(scenario) -> None:
    """A humanoid's gait or command beyond what its robot is tested to walk is said, as
    `validate` says it before walking: the LIPM plans it, the robot may not walk it."""
    import warnings

    from ..errors import SlipwalkWarning
    from ..scenario.ranges import untested_keys

    keys = untested_keys(scenario)
    if keys:
        warnings.warn(
            f"{keys}: the LIPM plans it; on the robot ('slipwalk validate') it may fall",
            SlipwalkWarning, stacklevel=2,
        )  # fmt: skip


def report_lost(run) -> int:
    """A walk whose CoM leaves its feet behind is said so on stderr: exit 1."""
    if run.lost is None:
        return 0
    t, d = run.lost
    print(
        f"slipwalk: {run.scenario.name} loses its balance at t = {t:.2f} s: its DCM is "
        f"{d:.2f} m from the ZMP box, beyond what its {run.scenario.params.gait.footsteps} "
        f"planned footsteps reach ({run.reach:.2f} m), though its plans say they hold: the "
        "MPC's horizon does not see it ([weights] gamma > 0 keeps the ZMP centred, "
        "[mpc] terminal_constraint = true bounds the DCM)",
        file=sys.stderr,
    )
    return 1


def report_degraded(run, allowed: bool) -> int:
    """A run with degraded plans is said so on stderr, with the keys that decide the rows
    (as `validate` says it before walking); exit 1 unless the user allows it."""
    from ..scenario.limits import degraded_why

    if not run.degraded:
        return 0
    t, worst = max(((t, v) for t, vs in run.degraded for v in vs), key=lambda tv: tv[1].amount)
    print(
        f"slipwalk: {len(run.degraded)} of {run.n} samples degraded (constraints violated); "
        f"worst {worst.constraint}[{worst.sample}] by {worst.amount:.3g} "
        f"{'m/s^2' if worst.constraint.startswith('friction') else 'm'} in the plan of "
        f"t = {t:.2f} s; see the degraded/violation columns of trajectory.csv\n"
        f"slipwalk: {degraded_why(run.scenario, run)}",
        file=sys.stderr,
    )
    return 0 if allowed else 1


def _check_rate(rate: float, apex: float, scenario) -> None:
    from ..physics.control import SwingParams, per_sample

    per_sample(rate, scenario.params.gait.sample_time)
    SwingParams(apex=apex)


def _write_control(run, out, rate: float, apex: float) -> list:
    import io

    import numpy as np

    from ..output import write_bytes, write_csv
    from ..physics.control import SwingParams, control_trajectory

    ref = control_trajectory(run, rate, SwingParams(apex=apex))
    buf = io.BytesIO()
    np.savez(buf, **ref.tsid_arrays())  # type: ignore[arg-type]
    return [
        write_bytes(out / "control.npz", buf.getvalue()),
        write_csv(out / "control.csv", ref.columns()),
    ]
