"""``slipwalk sweep``: every point of a sweep file in closed loop, one results table."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .common import int_at_least, option_errors, path


def add_where(s: argparse.ArgumentParser) -> None:
    """--workers / --scheduler, shared with ``slipwalk envelope``."""
    where = s.add_mutually_exclusive_group()
    where.add_argument(
        "--workers",
        type=int_at_least(1),
        default=None,
        help="worker processes on this machine (default: its cores; 1: no Dask)",
    )
    where.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="send the points to a running Dask cluster (e.g. tcp://10.0.0.5:8786)",
    )


def add_folder(s: argparse.ArgumentParser, required: bool) -> None:
    s.add_argument("--out", required=required, type=path, help="the sweep's folder")
    again = s.add_mutually_exclusive_group()
    again.add_argument(
        "--resume", action="store_true", help="run only the points missing from --out"
    )
    again.add_argument(
        "--force", action="store_true", help="start again in a folder that holds a sweep"
    )


def add(sub) -> None:
    s = sub.add_parser(
        "sweep",
        help="run a grid of scenarios (a sweep file) into one results table",
        description="Run every point of a sweep file as `slipwalk run` would, into "
        "OUT/results.parquet (one row per point) and OUT/sweep.json. See docs/guide/sweeps.md.",
    )
    s.add_argument("spec", nargs="?", help="a sweep .toml file, or a bundled sweep's name")
    add_folder(s, required=False)
    add_where(s)
    s.add_argument("--list", action="store_true", help="list the bundled sweeps and exit")
    s.add_argument(
        "--dry-run", action="store_true", help="check every point and say what would run"
    )
    s.add_argument(
        "--show-point",
        type=int_at_least(0),
        metavar="N",
        help="print point N's scenario as a file for `slipwalk run`, and exit",
    )
    s.add_argument("--no-plots", action="store_true", help="skip the spec's [[plot]] figures")
    s.add_argument("--allow-failed", action="store_true", help="exit 0 even if some points failed")
    s.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from .. import sweep

    if args.list:
        for name, file in sweep.bundled().items():
            print(f"{name:14s} {sweep.load(file).description}")
        return 0
    if args.spec is None:
        return _usage("a sweep file or bundled name is required (or --list)")
    spec = sweep.load(args.spec)
    if args.show_point is not None:
        with option_errors({"point": "--show-point"}):
            spec.values(args.show_point)
        return _show_point(spec, args.show_point)
    if args.dry_run:
        spec.check()
        print(describe(spec))
        return 0
    if args.out is None:
        return _usage("--out is required")
    return execute(spec, args, plots=not args.no_plots)


def _usage(message: str) -> int:
    print(f"slipwalk: error: {message} (see slipwalk sweep --help)", file=sys.stderr)
    return 2


def describe(spec) -> str:
    """One line: points and what is swept."""
    axes = [f"{k} x {len(v)}" for k, v in spec.grid.items()]
    if spec.samples_grid:
        axes = [f"{spec.n} random draws from the grid of " + ", ".join(axes)]
    elif spec.n:
        axes.append(f"{spec.n} random draws of {', '.join(spec.random)}")
    return f"{Path(spec.source).stem}: {len(spec)} points ({'; '.join(axes)}), every one valid"


def _show_point(spec, point: int) -> int:
    from ..scenario.writer import dumps

    scenario = spec.scenario(point)
    values = ", ".join(f"{k} = {v!r}" for k, v in spec.values(point).items())
    print(dumps(scenario, header=f"point {point} of sweep {spec.source}: {values}"), end="")
    return 0


def _state(out: Path) -> str:
    """The state sweep.json records in ``out`` ("" if none)."""
    import json

    from ..sweep.driver import SPEC_FILE

    try:
        return str(json.loads((out / SPEC_FILE).read_text(encoding="utf-8")).get("state", ""))
    except (OSError, ValueError):
        return ""


def execute(spec, args: argparse.Namespace, plots: bool) -> int:
    """Run ``spec`` as the options say; print where the files are; the exit status."""
    from .. import sweep
    from ..sweep.store import RESULTS, status_counts

    out = Path(args.out)
    try:
        result = sweep.run(
            spec, out, workers=args.workers, scheduler=args.scheduler,
            resume=args.resume, force=args.force, plots=plots,
        )  # fmt: skip
    except KeyboardInterrupt:
        state = _state(out)
        if state == "complete":
            print(
                f"slipwalk: interrupted after the last point: {out / RESULTS} is complete "
                "(figures not drawn; --resume draws them)",
                file=sys.stderr,
            )
            return 130
        if state == "interrupted":
            written = status_counts(out / RESULTS)["written"]
            print(
                f"slipwalk: interrupted: {written} of {len(spec)} points are in "
                f"{out / RESULTS}; run again with --resume to finish",
                file=sys.stderr,
            )
            return 130
        raise
    print(
        f"{Path(spec.source).stem}: {result.ran} points run in {result.elapsed_s:.1f} s "
        f"({result.rate:.1f} points/s, {result.where}); {result.points} in the table, "
        f"{result.failed} failed, {result.degraded} degraded"
    )
    for p in [result.results, out / sweep.driver.SPEC_FILE, *result.figures]:
        print(f"  wrote {p}")
    if result.failed:
        df = sweep.read(result.results)
        first = df[df["status"] == "failed"].iloc[0]
        print(
            f"slipwalk: {result.failed} of {result.points} points failed (status 'failed', "
            f"column 'error'); first: point {first['point']}: {first['error']}",
            file=sys.stderr,
        )
        return 0 if args.allow_failed else 1
    return 0
