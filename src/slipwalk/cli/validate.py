"""``slipwalk validate``: plan a scenario, replay it in MuJoCo, measure slip."""

from __future__ import annotations

import argparse
from pathlib import Path

from .. import solvers
from .common import add_out_dir, add_scenario, add_solver, positive


def add(sub) -> None:
    """Register ``validate`` on the subparsers ``sub``."""
    s = sub.add_parser(
        "validate", help="plan a scenario, replay it in MuJoCo on a real floor, measure slip"
    )
    add_scenario(s)
    s.add_argument(
        "--ground-mu",
        type=positive,
        default=None,
        help="floor friction (> 0); default: the scenario's own ground",
    )
    add_out_dir(s)
    add_solver(s)
    s.add_argument("--no-figure", action="store_true", help="skip validation.png")
    s.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """The ``validate`` subcommand; its exit status."""
    from ..output import staged_dir
    from ..physics.replay import ReplayParams, check_mu
    from ..physics.validation import validate, write_validation
    from ..scenario import load

    scenario = load(args.scenario)
    solvers.get(args.solver)
    if args.ground_mu is not None:
        check_mu(args.ground_mu)
    with staged_dir(args.out, args.force) as work:
        rep = validate(scenario, args.ground_mu, args.solver, ReplayParams())
        paths = write_validation(rep, work)
        if not args.no_figure:
            from .. import plotting

            title = f"{scenario.name}: slip and force ratio in MuJoCo"
            paths += plotting.save(
                plotting.validation([(scenario.name, rep)], title), work / "validation.png"
            )
    paths = [Path(args.out) / p.relative_to(work) for p in paths]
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
