"""What every figure shares: the headless backend, fixed layouts in inches, saving."""

from __future__ import annotations

import io
import textwrap
from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from ..output import write_bytes  # noqa: E402

DPI = 130  # PNG resolution [dots per inch]
WIDTH = 11.0  # [in] figure width
LEFT, RIGHT = 0.95, 0.3  # [in] margins left (y labels) and right of every axes


def save(fig: Figure, path: str | Path, formats: Sequence[str] = ("png",)) -> list[Path]:
    """Write ``fig`` as ``path`` with each suffix in ``formats``, atomically; closes it."""
    out = []
    base = Path(path)
    for fmt in formats:
        buf = io.BytesIO()
        # Layouts are fixed in inches (_stack): no "tight" pass, which would draw twice.
        fig.savefig(buf, format=fmt, dpi=DPI)
        out.append(write_bytes(base.with_suffix("." + fmt), buf.getvalue()))
    plt.close(fig)
    return out


Windows = Sequence[tuple[tuple[float, float], str]]  # ((start, stop) [s], label)


def shade(ax, windows: Windows, text: bool) -> None:
    """Grey bands over the claim windows [s] of a time axis, labelled inside if ``text``."""
    for (start, stop), label in windows:
        ax.axvspan(start, stop, color="0.5", alpha=0.12, lw=0)
        if text and label:
            ax.annotate(
                label, ((start + stop) / 2, 0.03), xycoords=("data", "axes fraction"),
                ha="center", va="bottom", fontsize=8, color="0.3",
            )  # fmt: skip


def headroom(ax, top: float) -> None:
    """Stretch the y axis so that a one-row legend fits above the data (``top`` > 1)."""
    lo, hi = ax.get_ylim()
    ax.set_ylim(lo, lo + (hi - lo) * top)


def stack(
    heights: Sequence[float], gaps: Sequence[float], top: float, bottom: float
) -> tuple[Figure, list]:
    """A figure ``WIDTH`` wide with axes stacked top to bottom, every size in inches.

    heights: each axes' height; gaps: the space above each axes (the first is ignored,
    ``top`` is used); ``bottom``: below the last. Fixed margins instead of a layout
    engine: matplotlib's constrained layout costs more than drawing the figure.
    """
    H = top + sum(heights) + sum(gaps[1:]) + bottom
    fig = plt.figure(figsize=(WIDTH, H))
    axes, y = [], H - top
    for i, h in enumerate(heights):
        y -= (gaps[i] if i else 0.0) + h
        axes.append(fig.add_axes((LEFT / WIDTH, y / H, (WIDTH - LEFT - RIGHT) / WIDTH, h / H)))
    return fig, axes


def suptitle(fig: Figure, title: str) -> None:
    """A title wrapped to the figure's width (13 pt: about 9 characters an inch)."""
    text = textwrap.fill(title, width=int(9 * fig.get_figwidth()))
    fig.suptitle(text, fontsize=13, y=1 - 0.1 / fig.get_figheight(), va="top")
