"""Step timing (issue 20): the same push with fixed and adaptive timing, floor by floor."""

from __future__ import annotations

from collections.abc import Sequence

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.figure import Figure
from matplotlib.patches import Rectangle

from ..scenario import Run
from .base import WIDTH, suptitle
from .runs import FOOT_COLOURS, _feet

TIMINGS = {"fixed": ("0.45", "--"), "adaptive": ("tab:green", "-")}  # colour, line style


def _degraded(run: Run) -> list[float]:
    """[s] the start of every degraded sample."""
    T = run.scenario.params.gait.sample_time
    return [float(run["t"][k]) - T for k in np.flatnonzero(run["degraded"] > 0)]


def _lateral(ax, runs: dict[str, Run]) -> None:
    """(a) the lateral CoM (thick) and ZMP (thin) of both timings, and the push."""
    for timing, run in runs.items():
        colour, ls = TIMINGS[timing]
        ax.plot(run["t"], run["com_y"], ls, color=colour, lw=1.8, label=f"{timing} timing")
        ax.plot(run["t"], run["zmp_y"], ls, color=colour, lw=0.7, alpha=0.7)
    run = next(iter(runs.values()))
    for p in run.scenario.pushes:
        size = run.scenario.params.robot.mass * np.hypot(*p.dv)
        ax.axvline(p.t, color="tab:purple", ls=":", lw=1.4, label=f"push, {size:.0f} N s")
    ax.set_ylabel("y [m]")
    ax.grid(alpha=0.3)


def _phases(ax, runs: dict[str, Run], label: bool) -> None:
    """(b) each timing's support phases over time: single support as a bar of the stance
    foot's colour, double support blank; a tick at every landing, the step's duration
    above it; degraded plans (a hard constraint violated) hatched in red."""
    for row, run in enumerate(runs.values()):
        T = run.scenario.params.gait.sample_time
        y = len(runs) - 1 - row
        single = run["phase"] == "SS"
        for k in np.flatnonzero(single):
            ax.add_patch(Rectangle((run["t"][k] - T, y - 0.3), T, 0.6, lw=0,
                                   fc=FOOT_COLOURS[str(run["side"][k])], alpha=0.55))  # fmt: skip
        for t in _degraded(run):
            ax.add_patch(Rectangle((t, y - 0.42), T, 0.84, fill=False, hatch="////", lw=0,
                                   ec="tab:red", label="degraded plan" if label else None))  # fmt: skip
            label = False  # labelled once
        lands = run.footsteps["t_land"][1:]
        ax.plot(lands, np.full(len(lands), y), "|", color="k", ms=16, mew=1.5)
        for a, b in zip(run.footsteps["t_land"][:-1], lands, strict=True):
            ax.annotate(f"{b - a:.1f}", ((a + b) / 2, y + 0.33), ha="center", va="bottom",
                        fontsize=7)  # fmt: skip
    ax.set_yticks(range(len(runs)), list(runs)[::-1])
    ax.set_ylim(-0.6, len(runs) - 0.1)
    ax.grid(alpha=0.3, axis="x")


def _top(ax, runs: dict[str, Run], span: tuple[float, float]) -> None:
    """(c) footsteps and CoM of both timings, top view, true scale, over ``span`` [s]."""
    run = next(iter(runs.values()))
    r = run.scenario.params.robot
    L, W = r.foot_length, r.foot_width
    xs = []
    for timing, run in runs.items():
        colour, ls = TIMINGS[timing]
        t = run["t"]
        keep = (t >= span[0]) & (t <= span[1])
        ax.plot(run["com_x"][keep], run["com_y"][keep], ls, color=colour, lw=1.4)
        lands = np.concatenate([[0.0], run.footsteps["t_land"]])
        for (side, x, y, initial, _), t0 in zip(_feet(run), lands, strict=True):
            if initial or not span[0] - 0.8 <= t0 <= span[1]:
                continue
            filled = timing == "adaptive"
            ax.add_patch(Rectangle((x - L / 2, y - W / 2), L, W, fill=filled, alpha=0.35 if
                                   filled else 1.0, ec=FOOT_COLOURS[side], fc=FOOT_COLOURS[side],
                                   ls=ls, lw=1.0))  # fmt: skip
            xs.append(x)
        xs += list(run["com_x"][keep])
    ax.set_aspect("equal", adjustable="datalim")
    ax.update_datalim([(min(xs) - L, 0.0), (max(xs) + L, 0.0)])
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.grid(alpha=0.3)


def step_timing(
    cases: Sequence[tuple[str, dict[str, Run]]], title: str, span: tuple[float, float]
) -> Figure:
    """One column per floor: (a) lateral CoM and ZMP, fixed timing against adaptive, the
    push and the degraded plans; (b) the support phases and landing times of each; (c)
    the footsteps (adaptive filled, fixed outlined) and CoM, top view, over ``span`` [s].

    cases: (floor label, {"fixed": run, "adaptive": run}) per column.
    """
    n = len(cases)
    left, gap, right = 0.75, 0.55, 0.25  # [in]
    w = (WIDTH - left - right - gap * (n - 1)) / n
    heights, gaps, top, bottom = (2.2, 1.0, 2.4), (0.0, 0.5, 0.75), 1.0, 0.85
    H = top + sum(heights) + sum(gaps) + bottom
    fig = plt.figure(figsize=(WIDTH, H))
    for c, (label, runs) in enumerate(cases):
        x0 = left + c * (w + gap)
        y = H - top
        axes = []
        for h, g in zip(heights, gaps, strict=True):
            y -= g + h
            axes.append(fig.add_axes((x0 / WIDTH, y / H, w / WIDTH, h / H)))
        ax_y, ax_p, ax_t = axes
        _lateral(ax_y, runs)
        ax_y.set_title(f"{label}\n(a) lateral CoM (thick) and ZMP (thin)", fontsize=10)
        _phases(ax_p, runs, c == 0)
        ax_p.set_xlim(*ax_y.get_xlim())
        ax_p.set_title("(b) single support (stance foot's colour) and landings [s]", fontsize=10)
        ax_p.set_xlabel("t [s]")
        _top(ax_t, runs, span)
        ax_t.set_title("(c) footsteps and CoM, top view, true scale", fontsize=10)
        if c:
            ax_y.sharey(fig.axes[0])
    handles, labels = fig.axes[0].get_legend_handles_labels()
    more, more_labels = fig.axes[1].get_legend_handles_labels()
    for side in ("left", "right"):
        more.append(Rectangle((0, 0), 1, 1, fc=FOOT_COLOURS[side], alpha=0.45))
        more_labels.append(f"{side} foot (adaptive filled, fixed outlined)")
    fig.legend(handles + more, labels + more_labels, loc="lower center", ncol=4, fontsize=8,
               bbox_to_anchor=(0.5, 0.0))  # fmt: skip
    suptitle(fig, title)
    return fig


__all__ = ["step_timing"]
