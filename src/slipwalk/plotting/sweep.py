"""Figures of sweep results (a pandas DataFrame, one row per point): line plots, heatmaps
and the friction-speed envelope.

Where several rows share the plotted coordinates (other swept keys vary too), the mean
over them is drawn and the title says how many rows each value averages. Failed points
(empty metrics) are left out of the means.
"""

from __future__ import annotations

import textwrap
from collections.abc import Mapping, Sequence
from typing import Any

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.colors import TwoSlopeNorm
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

Labels = Mapping[str, str]  # column -> axis label with its unit


def _label(labels: Labels | None, column: str) -> str:
    return (labels or {}).get(column, column)


def _averaged(df: Any, keys: Sequence[str], value: str) -> tuple[Any, int]:
    """``df`` grouped by ``keys``: the mean of ``value``, and the most rows in one group."""
    groups = df.groupby(list(keys), sort=True, dropna=False)[value]
    return groups.mean().reset_index(), int(groups.size().max()) if len(df) else 0


def _title(fig: Figure, title: str, rows: int, over: Sequence[str], where: str) -> None:
    """The title, then what the reader cannot see: the rows kept and what was averaged."""
    notes = [f"rows with {where}"] if where else []
    if rows > 1:
        what = f" over {', '.join(over)}" if over else ""
        notes.append(f"each value the mean of up to {rows} rows{what}")
    text = "\n".join(
        textwrap.fill(t, width=int(9 * fig.get_figwidth())) for t in [title, *notes] if t
    )
    if text:
        fig.suptitle(text, fontsize=11)


def _numeric(values: Any) -> bool:
    return bool(np.issubdtype(np.asarray(values).dtype, np.number))


def line(
    df: Any,
    x: str,
    y: str,
    hue: str | None = None,
    *,
    labels: Labels | None = None,
    title: str = "",
    over: Sequence[str] = (),
    where: str = "",
) -> Figure:
    """``y`` against ``x``, one line per value of ``hue`` (or one line).

    ``over``: the other swept columns the means run over; ``where``: the filter the rows
    passed (both said under the title).
    """
    keys = [x] if hue is None else [hue, x]
    data, rows = _averaged(df, keys, y)
    fig, ax = plt.subplots(figsize=(8, 5), layout="constrained")
    for name, part in data.groupby(hue, sort=True) if hue else [(None, data)]:
        xs = part[x].to_numpy()
        xs = xs if _numeric(xs) else xs.astype(str)
        label = None if hue is None else f"{_label(labels, hue)} = {_tick(name)}"
        ax.plot(xs, part[y].to_numpy(), "o-", ms=4, lw=1.5, label=label)
    ax.set_xlabel(_label(labels, x))
    ax.set_ylabel(_label(labels, y))
    ax.grid(alpha=0.3)
    if hue is not None:
        ax.legend(fontsize=9)
    _title(fig, title, rows, over, where)
    return fig


def heatmap(
    df: Any,
    x: str,
    y: str,
    color: str,
    *,
    labels: Labels | None = None,
    title: str = "",
    cmap: str = "viridis",
    over: Sequence[str] = (),
    where: str = "",
) -> Figure:
    """``color`` over the grid of ``x`` (columns) and ``y`` (rows), each cell written in.

    The axes are the values themselves, evenly spaced (a grid of delta = 0, 1, 10, 100
    stays legible); an empty cell (failed points only) is left white.
    """
    data, rows = _averaged(df, [y, x], color)
    table = data.pivot(index=y, columns=x, values=color)
    values = table.to_numpy(dtype=float)
    width = min(max(1.0 + 0.8 * values.shape[1], 6.0), 14.0)
    height = min(max(1.2 + 0.55 * values.shape[0], 4.0), 10.0)
    fig, ax = plt.subplots(figsize=(width, height), layout="constrained")
    finite = values[np.isfinite(values)]
    norm = None
    if finite.size and finite.min() < 0 < finite.max():  # a sign that matters: centre on 0
        cmap, norm = "RdBu", TwoSlopeNorm(0.0, finite.min(), finite.max())
    image = ax.imshow(
        np.ma.masked_invalid(values), origin="lower", aspect="auto", cmap=cmap, norm=norm
    )
    ax.set_xticks(range(values.shape[1]), [_tick(v) for v in table.columns])
    ax.set_yticks(range(values.shape[0]), [_tick(v) for v in table.index])
    ax.set_xlabel(_label(labels, x))
    ax.set_ylabel(_label(labels, y))
    if values.size <= 400:
        for (i, j), v in np.ndenumerate(values):
            if np.isfinite(v):
                shade = image.cmap(image.norm(v))
                dark = 0.299 * shade[0] + 0.587 * shade[1] + 0.114 * shade[2] < 0.5
                ax.text(
                    j, i, _cell(v, finite), ha="center", va="center", fontsize=8,
                    color="white" if dark else "black",
                )  # fmt: skip
    fig.colorbar(image, ax=ax, label=_label(labels, color))
    _title(fig, title, rows, over, where)
    return fig


def _cell(v: float, finite: np.ndarray) -> str:
    """A cell's value, 3 significant digits; rounding noise (|v| below 1e-9 of the
    range) shown as 0."""
    scale = float(np.abs(finite).max()) if finite.size else 1.0
    return "0" if abs(v) <= 1e-9 * max(scale, 1e-300) else f"{v:.3g}"


def _tick(v: Any) -> str:
    return f"{v:g}" if isinstance(v, (float, np.floating)) else str(v)


def envelope(
    df: Any,
    *,
    mu: str = "mu",
    timing: str = "gait.single_support",
    speed: str = "steady_vx_mean",
    step: str = "steady_step_length_mean",
    margin: str = "steady_rcof_margin",
    degraded: str = "degraded_samples",
    floors: Sequence[float] = (),
    floors_label: str = "",
    reach: Mapping[Any, float] | None = None,
    labels: Labels | None = None,
    title: str = "",
) -> Figure:
    """The friction-speed envelope: (a) the speed the MPC settles to against mu, one
    curve per step timing, (b) the step length, (c) the RCoF margin left on the floor.
    Points whose ``degraded`` count is above 0 get an open marker.

    floors: mu of vertical marks (the paper's two floors), named ``floors_label`` in the
    legend. reach: per timing value,
    the speed [m/s] the step length bound allows (drawn dashed in (a)).
    """
    fig, axes = plt.subplots(3, 1, figsize=(9, 10), sharex=True, layout="constrained")
    panels = (
        (speed, "(a) steady walking speed the friction-aware MPC settles to"),
        (step, "(b) steady step length"),
        (margin, "(c) friction left unused on the floor, worst sample"),
    )
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    groups = list(df.groupby(timing, sort=True))
    for k, (value, part) in enumerate(groups):
        part = part.sort_values(mu)
        colour = colours[k % len(colours)]
        name = f"{_label(labels, timing)} = {_tick(value)}"
        bad = part[degraded].to_numpy() > 0 if degraded in part else np.zeros(len(part), bool)
        for ax, (column, _) in zip(axes, panels):
            ax.plot(part[mu], part[column], "o-", ms=3.5, lw=1.6, color=colour, label=name)
            ax.plot(part[mu][bad], part[column][bad], "o", ms=8, mfc="white", color=colour)
        if reach is not None and value in reach:
            axes[0].axhline(reach[value], color=colour, ls="--", lw=0.9, alpha=0.7)
    for ax, (column, panel) in zip(axes, panels):
        for at in floors:
            ax.axvline(at, color="tab:brown", ls=":", lw=1.5)
        ax.set_ylabel(_label(labels, column))
        ax.set_title(panel, fontsize=10, loc="left")
        ax.grid(alpha=0.3)
    for at in floors:
        axes[0].annotate(
            f"$\\mu$ = {at:g}", (at, 0.02), xycoords=("data", "axes fraction"),
            rotation=90, ha="right", va="bottom", fontsize=8, color="tab:brown",
        )  # fmt: skip
    axes[2].axhline(0.0, color="k", lw=0.8)
    axes[-1].set_xlabel(_label(labels, mu))
    handles, texts = axes[0].get_legend_handles_labels()
    if floors:
        handles.append(Line2D([], [], color="tab:brown", ls=":", lw=1.5))
        texts.append(floors_label)
    if reach is not None:
        handles.append(Line2D([], [], color="0.4", ls="--", lw=0.9))
        texts.append("reach limit: max step length / step duration")
    if degraded in df and (df[degraded] > 0).any():
        handles.append(Line2D([], [], color="0.4", marker="o", ms=8, mfc="white", ls=""))
        texts.append("open marker: some plans degraded (constraints violated)")
    axes[1].legend(handles, texts, fontsize=8, loc="lower right")
    if title:
        fig.suptitle(textwrap.fill(title, width=int(9 * fig.get_figwidth())), fontsize=12)
    return fig


__all__ = ["envelope", "heatmap", "line"]
