"""``slipwalk envelope``: the friction-speed envelope (bundled sweep), its figure and table."""

from __future__ import annotations

import argparse

from ..errors import ParameterError
from .common import OptionError
from .sweep import add_folder, add_where, execute


def add(sub) -> None:
    s = sub.add_parser(
        "envelope",
        help="how fast the MPC can walk against floor friction, per step timing",
        description="Run the bundled sweep 'envelope' (or --spec) into OUT, draw "
        "OUT/envelope.png and print the steady speed per friction and step timing.",
    )
    add_folder(s, required=True)
    add_where(s)
    s.add_argument(
        "--spec",
        default="envelope",
        help="a sweep over mu and gait.single_support (default: the bundled 'envelope')",
    )
    s.set_defaults(func=run, allow_failed=True)


def run(args: argparse.Namespace) -> int:
    from .. import plotting, sweep
    from ..sweep import envelope

    spec = sweep.load(args.spec)
    missing = [k for k in (envelope.MU, envelope.TIMING) if k not in spec.axes]
    if missing:
        wrong = ParameterError(
            "spec", args.spec, f"a sweep over {envelope.MU} and {envelope.TIMING}"
        )
        raise OptionError("--spec", wrong)
    status = execute(spec, args, plots=False)
    if status == 130:
        return status
    df = sweep.read(args.out)
    path = plotting.save(envelope.figure(df, spec), f"{args.out}/envelope.png")[0]
    print(f"  wrote {path}")
    print(_table(envelope.table(df)))
    at = envelope.speed_at(df, 0.2)
    print("speed at mu 0.2: " + ", ".join(f"{v:.3f} m/s (SS {k:g} s)" for k, v in at.items()))
    return status


def _table(t) -> str:
    """mu down, single-support times across: the steady speed [m/s]; a point with degraded
    plans marked ``*``."""
    from ..sweep.envelope import DEGRADED, MU, SPEED, TIMING

    pivot = t.pivot(index=MU, columns=TIMING, values=SPEED)
    bad = t.pivot(index=MU, columns=TIMING, values=DEGRADED) > 0
    lines = ["steady speed [m/s] by floor friction mu (rows) and single support [s] (columns)"]
    lines.append(f"{'mu':>7s}" + "".join(f"{c:>9g}" for c in pivot.columns))
    for mu, r in pivot.iterrows():
        cells = (f"{v:8.3f}" + ("*" if bad.loc[mu, c] else " ") for c, v in r.items())
        lines.append(f"{mu:>7g}" + "".join(cells))
    n = int(bad.to_numpy().sum())
    if n:
        lines.append(
            f"* {n} of {bad.size} points had degraded plans (a constraint violated; "
            f"column {DEGRADED} of the results)"
        )
    return "\n".join(lines)
