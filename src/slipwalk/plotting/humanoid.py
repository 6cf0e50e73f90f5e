"""Figures of humanoid runs: slip, force ratio against the floor, CoP margin, balance."""

from __future__ import annotations

from collections.abc import Sequence

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.figure import Figure
from matplotlib.ticker import FuncFormatter, NullFormatter

from ..physics.replay import Replay

SLIP_FLOOR = 1e-3  # [mm] log-scale floor of the slip bars


def humanoid_runs(runs: Sequence[tuple[str, Replay]], title: str) -> Figure:
    """Humanoid runs side by side: (a) sole slip per stance contact, (b) force ratio per
    contact against the floor's friction, (c) CoP margin per contact, (d) DCM error [mm]
    and (e) torso tilt [mrad] over time, a cross where a run fell."""
    fig, axes = plt.subplots(5, 1, figsize=(9, 12), sharex=True)
    width = 0.8 / max(len(runs), 1)
    for k, (name, rep) in enumerate(runs):
        st = rep.steps
        x = st["t_on"] + (k - (len(runs) - 1) / 2) * width * 0.5
        line = axes[1].plot(st["t_on"], st["max_ratio"], "o-", ms=4, lw=1.2,
                            label=f"{name}: robot (MuJoCo)")[0]  # fmt: skip
        color = line.get_color()
        plan = plan_ratio_per_contact(rep)
        if plan is not None:
            axes[1].plot(st["t_on"], plan, "s--", ms=3, lw=0.9, color=color, alpha=0.8,
                         label=f"{name}: plan (LIPM)")  # fmt: skip
        stood = st["t_off"] > st["t_on"]  # the last contact, just begun, has nothing to show
        axes[0].bar(x[stood], np.maximum(st["slip"][stood] * 1e3, SLIP_FLOOR), width=width * 0.5,
                    label=name, color=color)  # fmt: skip
        push = getattr(rep, "push", None)
        if push is not None and len(push) and np.any(push):
            on = np.flatnonzero(np.any(push != 0, axis=1))
            starts = on[np.r_[True, np.diff(on) > 1]]
            for j, i in enumerate(starts):
                for ax in axes:
                    ax.axvline(rep.t[i], color=color, ls="-.", lw=0.9, alpha=0.7,
                               label=f"{name}: push" if (j == 0 and ax is axes[0]) else None)  # fmt: skip
        axes[2].plot(st["t_on"], 1e3 * st["cop_margin"], "o-", ms=4, lw=1.2, color=color,
                     label=name)  # fmt: skip
        dcm = getattr(rep, "dcm_error", rep.com_error)
        axes[3].plot(rep.t, 1e3 * dcm, lw=1.2, color=color, label=f"{name}: DCM error")
        tilt = getattr(rep, "torso_tilt", None)
        if tilt is not None:
            axes[4].plot(rep.t, 1e3 * tilt, lw=1.2, color=color, label=f"{name}: torso tilt")
        if rep.fell:
            for ax in axes:
                ax.axvline(rep.fall_time, color=color, ls=":", lw=1.2)
            axes[3].plot([rep.fall_time], [1e3 * dcm[-1]], "x", ms=10, mew=2, color=color)
            if tilt is not None:
                axes[4].plot([rep.fall_time], [1e3 * tilt[-1]], "x", ms=10, mew=2, color=color)
    rep = runs[0][1]
    axes[1].step(rep.t, rep.mu, where="post", color="k", lw=1.4, label="floor $\\mu$")
    axes[0].set_yscale("log")
    axes[0].set_ylabel("sole slip per contact [mm]")
    axes[0].set_title("(a) distance each loaded sole slides; dotted: the fall")
    axes[1].set_ylabel("$|f_t| / f_n$ (max per contact)")
    axes[1].set_title("(b) force ratio per contact: the robot's (measured) and the plan's")
    axes[2].set_ylabel("CoP margin [mm]")
    axes[2].set_title("(c) smallest CoP distance to a sole edge in single support (0: on the edge)")
    for ax, unit in ((axes[3], "DCM error [mm]"), (axes[4], "torso tilt [mrad]")):
        ax.set_ylabel(unit)
        ax.set_yscale("log")  # >= 0, and spans decades before a fall
        ax.set_ylim(bottom=0.1)
        # decades only: within one decade, minor labels (6 x 10^0, 4 x 10^0 ...) clutter
        ax.yaxis.set_minor_formatter(NullFormatter())
        ax.yaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
    axes[3].set_title("(d) DCM tracking error: the whole robot's DCM against the plan's")
    axes[4].set_title("(e) torso tilt from upright")
    axes[4].set_xlabel("time [s]")
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle(title)
    fig.tight_layout()
    return fig


def plan_ratio_per_contact(rep: Replay) -> np.ndarray | None:
    """(contacts,) [-] the largest force ratio the plan asks (``|c''| / g``) while each
    contact of ``rep.steps`` stands; None for a replay that does not log it."""
    ratio = getattr(rep, "plan_ratio", None)
    if ratio is None or not len(ratio):
        return None
    st, t = rep.steps, rep.t
    out = np.full(len(st["t_on"]), np.nan)
    for k, (a, b) in enumerate(zip(st["t_on"], st["t_off"], strict=True)):
        inside = (t >= a) & (t <= (b if np.isfinite(b) else t[-1]))
        if inside.any():
            out[k] = float(np.max(ratio[inside]))
    return out


def humanoid_run(rep: Replay, title: str) -> Figure:
    """One humanoid run ([`humanoid_runs`][slipwalk.plotting.humanoid.humanoid_runs] of one)."""
    return humanoid_runs([(rep.run.scenario.name, rep)], title)


def frame_strip(frames: Sequence[tuple[str, Sequence[np.ndarray], Sequence[float]]],
                count: int = 6) -> Figure:  # fmt: skip
    """Rows of ``count`` video frames, one row per run: (name, frames, times [s])."""
    fig, axes = plt.subplots(len(frames), count, figsize=(2.2 * count, 1.9 * len(frames)),
                             squeeze=False)  # fmt: skip
    for r, (name, imgs, times) in enumerate(frames):
        pick: list[int] = (
            np.linspace(0, len(imgs) - 1, count).round().astype(int).tolist() if imgs else []
        )
        for c in range(count):
            ax = axes[r][c]
            ax.axis("off")
            if len(pick):
                ax.imshow(imgs[pick[c]])
                ax.set_title(f"{times[pick[c]]:.1f} s", fontsize=8)
        axes[r][0].text(-0.05, 0.5, name, transform=axes[r][0].transAxes, rotation=90,
                        ha="right", va="center", fontsize=9)  # fmt: skip
    fig.tight_layout()
    return fig
