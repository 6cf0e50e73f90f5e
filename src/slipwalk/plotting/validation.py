"""Figures of MuJoCo replays: slip per contact and measured force ratio."""

from __future__ import annotations

from collections.abc import Sequence

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.figure import Figure

from ..physics.replay import Replay

SLIP_FLOOR = 1e-4  # [mm] log-scale floor of the slip bars


def validation(replays: Sequence[tuple[str, Replay]], title: str) -> Figure:
    """MuJoCo replays: (a) stance-foot slip per contact [mm], log scale, (b) the measured
    force ratio ``|f_t|/f_n`` per contact (touch-down impacts excluded) against the floor
    friction; both against the contact's touch-down time [s]."""
    fig, axes = plt.subplots(2, 1, figsize=(9, 7.4))
    width = 0.8 / max(len(replays), 1)
    for k, (name, rep) in enumerate(replays):
        st = rep.steps
        x = st["t_on"] + (k - (len(replays) - 1) / 2) * width * 0.6
        axes[0].bar(x, np.maximum(st["slip"] * 1e3, SLIP_FLOOR), width=width * 0.6, label=name)
        colour = axes[0].patches[-1].get_facecolor()
        # hollow markers after the first pattern: the floor line stays visible through them
        axes[1].plot(
            st["t_on"], st["max_ratio"], "o-", ms=5, lw=1.0, color=colour, label=name,
            mfc=colour if k == 0 else "none", zorder=2,
        )  # fmt: skip
    rep = replays[0][1]
    axes[1].step(
        rep.t, rep.mu, where="post", color="k", lw=2.2, alpha=0.55, zorder=3,
        label="floor friction $\\mu$: above it a foot slides",
    )  # fmt: skip
    axes[0].set_yscale("log")
    top = max(float(np.max(r.steps["slip"])) * 1e3 for _, r in replays)
    axes[0].set_ylim(SLIP_FLOOR / 2, max(top, SLIP_FLOOR) * 300)  # room for the note above
    axes[0].set_ylabel("slip per contact [mm], log scale")
    axes[0].set_title("(a) distance each stance foot slides while it is on the floor")
    axes[0].text(
        0.99, 0.97, f"bars at {SLIP_FLOOR:g} mm: no slip measured (below {SLIP_FLOOR:g} mm)",
        transform=axes[0].transAxes, ha="right", va="top", fontsize=8, color="0.3",
    )  # fmt: skip
    axes[1].set_ylabel("$|f_t| / f_n$, largest per contact [-]")
    axes[1].set_title("(b) measured tangential / normal force ratio against the floor friction")
    lo = min(float(np.min(r.steps["t_on"])) for _, r in replays) - 0.5
    hi = max(float(np.max(r.t)) for _, r in replays) + 0.5
    for ax in axes:
        ax.set_xlim(lo, hi)
        ax.set_xlabel("touch-down time of the contact [s]")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc="upper left" if ax is axes[0] else "best")
    fig.suptitle(title)
    fig.tight_layout()
    return fig
