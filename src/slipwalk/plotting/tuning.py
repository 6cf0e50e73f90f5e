"""A weight tune's figure: the share of the command reached against friction, the tuned
weights against the paper's and a bundled scenario's (``slipwalk tune``)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

from .base import plt


def tuned_speed(
    mu: Sequence[float],
    lines: Mapping[str, Sequence[float]],
    feasible: Mapping[str, Sequence[bool]],
    title: str = "",
    held_out: Mapping[str, tuple[Sequence[float], Sequence[float]]] | None = None,
):
    """The figure: for each weight set (``lines``: label -> (B,) mean tracked share [-] at
    the bins' frictions ``mu`` (B,) [-]), a line, its infeasible bins (``feasible``: label
    -> (B,) bool; a fall, a slip over the bound) as open markers; ``held_out``: label ->
    (frictions, shares) of held-out walks, a second panel."""
    panels = 2 if held_out else 1
    fig, axes = plt.subplots(1, panels, figsize=(5.5 * panels, 4.0), squeeze=False)
    ax = axes[0][0]
    for i, (label, y) in enumerate(lines.items()):
        color = f"C{i}"
        ax.plot(mu, y, "-", color=color, label=label)
        ok = list(feasible.get(label, [True] * len(y)))
        ax.plot([m for m, f in zip(mu, ok) if f], [v for v, f in zip(y, ok) if f], "o", color=color)
        bad = [(m, v) for m, v, f in zip(mu, y, ok) if not f]
        if bad:
            ax.plot(*zip(*bad), "o", mfc="white", color=color)
    _axes(
        ax, "(bin centre)", "mean over walks", "tuning floors (open: a fall or slip over the bound)"
    )
    if held_out:
        ax2 = axes[0][1]
        for i, (label, (m, y)) in enumerate(held_out.items()):
            ax2.plot(m, y, "o", color=f"C{i}", alpha=0.6, ms=4, label=label)
        _axes(ax2, "at the start", "per walk", "held-out floors")
    if title:
        fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return fig


def _axes(ax, mu: str, tracked: str, title: str) -> None:
    """A panel's labels (told friction ``mu`` against the share tracked ``tracked``),
    limits, grid, legend and title."""
    ax.set_xlabel(f"told friction $\\mu_{{av}}$ {mu} [-]")
    ax.set_ylabel(f"command tracked, {tracked} [-]")
    ax.set_ylim(0, 1.05)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="lower right")
    ax.set_title(title, fontsize=9)


__all__ = ["tuned_speed"]
