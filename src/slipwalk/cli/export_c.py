"""``slipwalk export-c``: a scenario's MPC as a self-contained C99 library."""

from __future__ import annotations

import argparse

from .common import add_out_dir, add_scenario


def add(sub) -> None:
    """Register ``export-c`` on the subparsers ``sub``."""
    s = sub.add_parser(
        "export-c",
        help="write a scenario's MPC as a C99 library (header, sources, DAQP, Makefile)",
        description="Write the walking MPC of SCENARIO (its robot, gait, weights, friction "
        "cone and MPC settings baked in; turning, footstep plans, stride tracking and adaptive "
        "step timing included) as a self-contained C99 library: slipwalk_mpc.h, its sources, "
        "DAQP's sources and a Makefile whose default target builds libslipwalk_mpc.a with cc "
        "(docs/guide/export.md). The friction under the horizon (friction patches' from a floor "
        "map, an online estimate) is the caller's mu input of every tick.",
    )
    add_scenario(s)
    add_out_dir(s)
    s.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Write the export; exit status 0."""
    from ..export import export_c

    e = export_c(args.scenario, args.out, args.force)
    print(
        f"wrote {e.directory}: slipwalk_mpc.h, slipwalk_mpc.c, sw_data.c/.h, daqp/, Makefile "
        f"(scenario {e.source}: SW_N = {e.horizon}, SW_M = {e.footsteps}, "
        f"{e.step_samples} phases x 2 sides); build it: make -C {e.directory}"
    )
    for note in e.notes:
        print(f"note: {note}")
    return 0
