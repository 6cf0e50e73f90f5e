"""Figures of MuJoCo replays: slip per contact and measured force ratio."""

from __future__ import annotations

from collections.abc import Sequence

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.figure import Figure

from ..physics.replay import Replay

SLIP_FLOOR = 1e-4  # [mm] log-scale floor of the slip bars


def validation(replays: Sequence[tuple[str, Replay]], title: str) -> Figure:
    """MuJoCo replays: (a) stance-foot slip per contact, (b) measured force ratio per
    contact (touch-down impacts excluded) against the floor friction."""
    fig, axes = plt.subplots(2, 1, figsize=(9, 7), sharex=True)
    width = 0.8 / max(len(replays), 1)
    for k, (name, rep) in enumerate(replays):
        st = rep.steps
        x = st["t_on"] + (k - (len(replays) - 1) / 2) * width * 0.6
        axes[0].bar(x, np.maximum(st["slip"] * 1e3, SLIP_FLOOR), width=width * 0.6, label=name)
        axes[1].plot(st["t_on"], st["max_ratio"], "o-", ms=4, lw=1.2, label=name)
    rep = replays[0][1]
    axes[1].step(rep.t, rep.mu, where="post", color="k", lw=1.4, label="floor $\\mu$")
    axes[0].set_yscale("log")
    axes[0].set_ylabel(f"stance-foot slip per contact [mm]\n(bars at {SLIP_FLOOR:g}: at most that)")
    axes[0].set_title("(a) distance each foot slides while it is on the floor")
    axes[1].set_ylabel("$|f_t| / f_n$ (max per contact)")
    axes[1].set_xlabel("touch-down time [s]")
    axes[1].set_title("(b) measured tangential/normal force ratio against the floor friction")
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle(title)
    fig.tight_layout()
    return fig
