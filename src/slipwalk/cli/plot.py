"""``slipwalk plot``: a line plot or a heatmap from a sweep's results table."""

from __future__ import annotations

import argparse
from pathlib import Path

from .common import option_errors, path


def add(sub) -> None:
    s = sub.add_parser(
        "plot",
        help="draw a line plot or heatmap from a sweep's results.parquet",
        description="Line plot of --y against --x (one line per --hue value), or with "
        "--color a heatmap of that column over --x and --y. Rows sharing the plotted "
        "values are averaged (the title says so); --where keeps only some rows.",
    )
    s.add_argument("results", help="a results.parquet, or the sweep folder holding it")
    s.add_argument("--x", required=True, help="column on the x axis (e.g. mu)")
    s.add_argument("--y", required=True, help="column on the y axis (e.g. vx_mean)")
    kind = s.add_mutually_exclusive_group()
    kind.add_argument("--hue", help="one line per value of this column")
    kind.add_argument("--color", help="heatmap: colour cells by this column")
    s.add_argument(
        "--where",
        action="append",
        default=[],
        metavar="COLUMN=VALUE",
        help="keep only the rows with this value (repeatable)",
    )
    s.add_argument("--title", default="", help="the figure's title")
    s.add_argument("--out", type=path, help="the PNG to write (default: beside the results, named "
                   "after the columns)")  # fmt: skip
    s.add_argument("--force", action="store_true", help="overwrite an existing --out")
    s.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..errors import ParameterError
    from ..output import prepare_file
    from ..plotting import save
    from ..sweep import read
    from ..sweep.figures import check_columns, figure
    from ..sweep.spec import Plot

    df = read(args.results)
    plot = Plot(x=args.x, y=args.y, hue=args.hue, color=args.color, title=args.title)
    options = {f"--{o}": f"--{o}" for o in ("x", "y", "hue", "color", "where")}
    with option_errors(options):  # a bad value of one of them is a usage error (exit 2)
        for condition in args.where:
            df = _where(df, condition)
        check_columns(df, x=plot.x, y=plot.y, hue=plot.hue, color=plot.color)
    folder = Path(args.results) if Path(args.results).is_dir() else Path(args.results).parent
    out = Path(args.out) if args.out else folder / plot.name
    fmt = out.suffix.lower().lstrip(".") or "png"
    if fmt not in FORMATS:
        raise ParameterError("--out", str(out), f"a file name ending in {', '.join(FORMATS)}")
    out = prepare_file(out.with_suffix("." + fmt), args.force)
    path = save(figure(df, plot, ", ".join(args.where)), out, (fmt,))[0]
    print(f"wrote {path} ({len(df)} rows)")
    return 0


FORMATS = ("png", "svg", "pdf")


def _where(df, condition: str):
    """Rows of ``df`` whose COLUMN equals VALUE (numbers compared as numbers)."""
    from ..errors import ParameterError

    column, sep, text = condition.partition("=")
    if not sep or column not in df.columns:
        raise ParameterError(
            "--where", condition, f"COLUMN=VALUE with a column of: {', '.join(df.columns)}"
        )
    values = df[column]
    try:
        kept = df[values.astype(float) == float(text)]
    except (TypeError, ValueError):
        kept = df[values.astype(str) == text]
    if kept.empty:
        shown = ", ".join(str(v) for v in sorted(set(values.tolist()), key=str)[:20])
        raise ParameterError("--where", condition, f"a value {column} takes: {shown}")
    return kept
