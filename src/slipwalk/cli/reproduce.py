"""``slipwalk reproduce``: every paper scenario, the figures, the claims, the report."""

from __future__ import annotations

import argparse
import sys

from .. import solvers
from .common import add_out_dir, add_solver, int_at_least, path


def add(sub) -> None:
    """Register ``reproduce`` on the subparsers ``sub``."""
    s = sub.add_parser(
        "reproduce",
        help="run every paper scenario, redraw the paper's figures, check its claims",
        description="Run every bundled paper scenario once, write each run, the paper's "
        "figures 3-7 (PNG and SVG), claims.json, report.md and report.html into --out. "
        "Exit status 0 when every claim is inside its band, 1 otherwise.",
    )
    add_out_dir(s)
    add_solver(s)
    s.add_argument(
        "--jobs",
        type=int_at_least(1),
        default=None,
        help="processes drawing the figures and walking the humanoid experiments (default: "
        "one per available core; the results are those of one process)",
    )
    s.add_argument(
        "--readme",
        metavar="README.md",
        type=path,
        help="also rewrite the figure and claims table between the README's "
        "'<!-- reproduce:claims:start/end -->' markers, copying the figure to docs/",
    )
    s.add_argument(
        "--no-mujoco",
        action="store_true",
        help="skip everything in MuJoCo: the replay of scenario 2 and the Talos walks",
    )
    s.add_argument(
        "--no-humanoid",
        action="store_true",
        help="skip the Talos and G1 walks (slipwalk[humanoid]; most of reproduce's CPU time)",
    )
    s.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """The ``reproduce`` subcommand; its exit status."""
    from ..paper.experiment import said
    from ..paper.reproduce import readme_markers, reproduce, update_readme

    solvers.get(args.solver)  # fail before any work if the solver is missing
    if args.readme:
        readme_markers(args.readme)  # and if the README cannot take the block
    rep = reproduce(
        args.out,
        solver=args.solver,
        force=args.force,
        jobs=args.jobs,
        mujoco=not args.no_mujoco,
        humanoid=not (args.no_humanoid or args.no_mujoco),
    )
    for r in rep.results:
        print(f"  {r.id:4s} {'pass' if r.passed else 'FAIL'}  {r.measured}  [band: {r.band}]")
    if args.readme:
        command = f"slipwalk reproduce --out {args.out} --readme {args.readme}"
        print(f"updated {update_readme(args.readme, rep, command)}")
    n = len(rep.results)
    print(f"{n - len(rep.failed)} of {n} claims inside their bands, {rep.elapsed:.1f} s")
    print(f"made with {rep.made_with}")
    if rep.experiment is not None:
        print(f"MuJoCo: {rep.experiment.verdict_line}")
    elif not args.no_mujoco:
        print("MuJoCo: not installed (pip install 'slipwalk[mujoco]'): the replay was skipped")
    if rep.unknown_floor is not None:
        print(f"Unknown floor: {said(rep.unknown_floor.verdict)}")
    if rep.humanoid is not None:
        print(f"Talos: {rep.humanoid.verdict_line}")
        if rep.controllers is not None:
            print(f"Both controllers, every humanoid scenario: {rep.controllers.verdict_line}")
    elif not (args.no_humanoid or args.no_mujoco):
        print("Talos: not installed (pip install 'slipwalk[humanoid]'): the walks were skipped")
    html = rep.report_html.name if rep.report_html else "report.html"
    print(f"report: {rep.report_md} (and {html}, figures embedded)")
    if rep.failed:
        print(f"slipwalk: claims outside their bands: {', '.join(rep.failed)}", file=sys.stderr)
        return 1
    return 0
