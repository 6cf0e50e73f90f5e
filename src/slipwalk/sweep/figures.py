"""Figures from a results table: axis labels with units, a spec's ``[[plot]]`` tables."""

from __future__ import annotations

import difflib
import re
from collections.abc import Iterable
from pathlib import Path
from typing import Any

from ..errors import ParameterError
from ..scenario.writer import COMMENTS
from .columns import describe
from .spec import Plot

SHORTHAND_LABELS = {
    "mu": "floor friction $\\mu_{av}$ [-]",
    "vx": "commanded forward speed $v_x$ [m/s]",
    "ground_factor": "k = real floor's $\\mu$ / planned $\\mu_{av}$ [-]",
}


def labels(columns: Iterable[str]) -> dict[str, str]:
    """Axis labels with units for ``columns``: the documented columns, the shorthands,
    and swept scenario keys (their unit from the scenario files' comments)."""
    known = {c.name: f"{c.name} [{c.unit}]" for c in describe()}
    out = {}
    for name in columns:
        if name in known:
            out[name] = known[name]
        elif name in SHORTHAND_LABELS:
            out[name] = SHORTHAND_LABELS[name]
        else:
            unit = re.match(r"\[([^\]]+)\]", COMMENTS.get(name, ""))
            out[name] = f"{name} [{unit.group(1)}]" if unit else name
    return out


def check_columns(df: Any, **names: str | None) -> None:
    """Every named column is in ``df``, and the plotted values (``y`` of a line plot,
    ``color`` of a heatmap) are numbers; a ParameterError names the option and column."""
    for option, name in names.items():
        if name is not None and name not in df.columns:
            columns = [str(c) for c in df.columns]
            close = difflib.get_close_matches(str(name), columns, n=1)
            guess = f"did you mean '{close[0]}'? " if close else ""
            raise ParameterError(
                f"--{option}", name, "a column of the results",
                f"{guess}the columns: {', '.join(columns)}",
            )  # fmt: skip
    value = "color" if names.get("color") else "y"
    name = names.get(value)
    if name is not None and not _numeric(df[name]):
        numbers = [str(c) for c in df.columns if _numeric(df[c])]
        raise ParameterError(f"--{value}", name, f"a numeric column: {', '.join(numbers)}")


def _numeric(column: Any) -> bool:
    return column.dtype.kind in "biuf"


def swept(df: Any) -> list[str]:
    """The columns of ``df`` that are swept values (not documented metric columns)."""
    documented = {c.name for c in describe()}
    return [str(c) for c in df.columns if c not in documented]


def figure(df: Any, plot: Plot, where: str = ""):
    """The matplotlib figure of ``plot`` drawn from the results ``df``; ``where`` names
    the filter its rows passed (said on the figure)."""
    from ..plotting import sweep as figures

    check_columns(df, x=plot.x, y=plot.y, hue=plot.hue, color=plot.color)
    names = labels(df.columns)
    shown = {plot.x, plot.y, plot.hue}
    over = [c for c in swept(df) if c not in shown and df[c].nunique(dropna=False) > 1]
    if plot.color is not None:
        return figures.heatmap(
            df, plot.x, plot.y, plot.color, labels=names, title=plot.title, over=over,
            where=where,
        )  # fmt: skip
    return figures.line(
        df, plot.x, plot.y, plot.hue, labels=names, title=plot.title, over=over, where=where
    )


def draw(results: str | Path, plot: Plot, path: str | Path) -> list[Path]:
    """Draw ``plot`` from the results file into ``path`` (PNG); returns the paths."""
    from ..plotting import save
    from .store import read

    return save(figure(read(results), plot), path)


__all__ = ["SHORTHAND_LABELS", "check_columns", "draw", "figure", "labels"]
