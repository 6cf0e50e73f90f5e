"""Figures of closed-loop runs: speed, required friction, top views (figs. 3 to 7)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from matplotlib.figure import Figure
from matplotlib.patches import Patch, Rectangle

from ..scenario import Run, metrics
from .base import LEFT, RIGHT, WIDTH, Windows, headroom, shade, stack, suptitle

FOOT_COLOURS = {"left": "tab:blue", "right": "tab:red"}
ROW_SPAN = 5.0  # [m] longest stretch of walk on one top-view row (keeps feet legible)
FIG6_ROW_SPAN = 2.4  # [m] fig. 6 is the top view alone: shorter rows, drawn larger
# one colour each, told apart also where curves overlap (delta 0 and 1 nearly do)
SWEEP_COLOURS = ("k", "tab:blue", "tab:green", "tab:orange", "tab:red", "tab:purple")


def friction_changes(run: Run) -> list[tuple[float, float, float]]:
    """(t, mu_av before, mu_av after) of each change of the friction the MPC was told."""
    sched = run.scenario.friction
    return [
        (t, sched.mu[i - 1], sched.mu[i])
        for i, t in enumerate(sched.times)
        if i > 0 and sched.mu[i] != sched.mu[i - 1] and t < run.scenario.duration
    ]


def _mark_friction_changes(ax, run: Run, label: bool = True) -> None:
    for j, (t, a, b) in enumerate(friction_changes(run)):
        text = f"friction drops, $\\mu_{{av}}$ {a:g} $\\to$ {b:g} (t = {t:g} s)"
        ax.axvline(t, color="tab:brown", ls=":", lw=1.5, label=text if label and j == 0 else None)


def speed_panel(
    ax, run: Run, label: str = "actual $\\dot c_x$", colour=None, reference=True
) -> None:
    """Desired and actual forward CoM velocity [m/s] against time [s]; the lateral one
    too when the run is commanded sideways."""
    t = run["t"]
    if reference:
        ax.step(t, run["vx_ref"], where="pre", color="k", ls="--", lw=1.2, label="desired $v_x$")
    ax.plot(t, run["com_vx"], color=colour, lw=1.4, label=label)
    lateral = reference and bool(np.any(run["vy_ref"] != 0))
    if lateral:  # a lateral command: show how it is tracked
        ax.step(
            t, run["vy_ref"], where="pre", color="tab:green", ls="--", lw=1.0, label="desired $v_y$"
        )
        ax.plot(t, run["com_vy"], color="tab:green", lw=1.0, label="actual $\\dot c_y$")
    ax.set_ylabel(
        "CoM velocity $\\dot c_x$, $\\dot c_y$ [m/s]"
        if lateral
        else "walking speed $\\dot c_x$ [m/s]"
    )
    ax.set_xlabel("time [s]")
    ax.set_xlim(0, run.scenario.duration)
    ax.grid(alpha=0.3)


def rcof_panel(ax, run: Run) -> None:
    """RCoF per axis (CoM acceleration / g) against the pyramid's per-axis bound."""
    t = run["t"]
    limit = metrics.mu_ap(run)
    ax.plot(t, run["rcof_x"], lw=1.3, color="tab:purple", label="RCoF x ($\\ddot c_x/g$)")
    ax.plot(t, run["rcof_y"], lw=1.3, color="tab:green", label="RCoF y ($\\ddot c_y/g$)")
    # the limit holds at each sample end t, from t until the next one
    ax.step(t, limit, where="post", color="k", lw=1.2, label="friction limit $\\pm\\mu_{ap}$")
    ax.step(t, -limit, where="post", color="k", lw=1.2)
    ax.set_ylabel("required friction [-]")
    ax.set_xlabel("time [s]")
    ax.set_xlim(0, run.scenario.duration)
    ax.grid(alpha=0.3)


def _feet(run: Run) -> list[tuple[str, float, float, bool]]:
    """(side, x, y, is_initial_previous) of every foot the run stood on."""
    x0, y0 = run.initial_previous
    fs = run.footsteps
    first = [("left" if y0 > fs["y"][0] else "right", float(x0), float(y0), True)]
    return first + [
        (s, float(x), float(y), False) for s, x, y in zip(fs["side"], fs["x"], fs["y"], strict=True)
    ]


def top_view(ax, run: Run, com: bool = True, xlim: tuple[float, float] | None = None) -> None:
    """Feet as foot-sized rectangles (the initial previous foot dashed), ZMP and CoM.

    True scale (equal aspect); ``xlim`` [m] shows one stretch of a long walk.
    """
    r = run.scenario.params.robot
    L, W = r.foot_length, r.foot_width
    feet = _feet(run)
    for side, x, y, initial in feet:
        ax.add_patch(
            Rectangle(
                (x - L / 2, y - W / 2),
                L,
                W,
                fill=not initial,
                ls="--" if initial else "-",
                alpha=0.25 if not initial else 1.0,
                ec=FOOT_COLOURS[side],
                fc=FOOT_COLOURS[side],
                lw=1.0,
            )
        )
    for side in ("left", "right"):
        ax.plot(
            [], [], "s", color=FOOT_COLOURS[side], alpha=0.4, ms=8,
            label=f"{side} foot ({L * 100:g} x {W * 100:g} cm)",
        )  # fmt: skip
    ax.plot(run["zmp_x"], run["zmp_y"], ".-", color="tab:orange", lw=0.9, ms=3, label="ZMP")
    if com:
        ax.plot(run["com_x"], run["com_y"], "-", color="k", lw=1.2, label="CoM")
    for t, _, _ in friction_changes(run):
        x_change = float(np.interp(t, run["t"], run["com_x"]))
        ax.axvline(
            x_change, color="tab:brown", ls=":", lw=1.5,
            label="CoM at the friction drop",
        )  # fmt: skip
    ys = [y for _, _, y, _ in feet]
    ax.set_ylim(min(ys) - W / 2 - 0.06, max(ys) + W / 2 + 0.06)
    if xlim is not None:
        ax.set_xlim(*xlim)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_aspect("equal", adjustable="box")
    ax.grid(alpha=0.3)


def _x_rows(run: Run, max_span: float) -> list[tuple[float, float]]:
    # rows overlap a little; all have the same length, so the scale is the same
    """Split the walk's x extent [m] into equal rows no longer than ``max_span``."""
    L = run.scenario.params.robot.foot_length
    xs = np.concatenate([[run.initial_previous[0]], run.footsteps["x"], run["com_x"]])
    lo, hi = float(xs.min()) - L / 2 - 0.1, float(xs.max()) + L / 2 + 0.1
    n = max(1, int(np.ceil((hi - lo) / max_span)))
    step = (hi - lo) / n
    pad = 0.05 if n > 1 else 0.0
    return [(lo + i * step - pad, lo + (i + 1) * step + pad) for i in range(n)]


def _top_rows(fig, row_axes, run: Run, rows, title: str):
    axes = []
    for i, (ax, xlim) in enumerate(zip(row_axes, rows, strict=True)):
        top_view(ax, run, xlim=xlim)
        if i < len(rows) - 1:
            ax.set_xlabel("")
        axes.append(ax)
    part = f" (walk split into {len(rows)} rows, true scale)" if len(rows) > 1 else " (true scale)"
    axes[0].set_title(title + part)
    handles, labels = axes[0].get_legend_handles_labels()
    side = next(side for side, *_, initial in _feet(run) if initial)
    handles.insert(2, Patch(fill=False, ls="--", ec=FOOT_COLOURS[side]))
    labels.insert(2, f"{side} foot at t = 0")
    fig.legend(handles, labels, loc="lower center", bbox_to_anchor=(0.5, 0.0), fontsize=9, ncol=6)
    return axes


def _row_height(run: Run, rows) -> float:
    """[in] height of a true-scale top-view row in a figure ``WIDTH`` wide."""
    W = run.scenario.params.robot.foot_width
    ys = [y for _, _, y, _ in _feet(run)]
    y_span = max(ys) - min(ys) + W + 0.12
    x_span = rows[0][1] - rows[0][0]
    return (WIDTH - LEFT - RIGHT) * y_span / x_span


def three_panels(run: Run, title: str, windows: Windows = ()) -> Figure:
    """Speed against command, RCoF against the friction limit, top view (figs. 3, 4, 7).

    windows: claim windows [s] shaded on the time axes, each with its label.
    """
    rows = _x_rows(run, ROW_SPAN)
    h_row = _row_height(run, rows)
    fig, axes = stack(
        [2.6, 2.6] + [h_row] * len(rows), [0, 0.85, 0.85] + [0.3] * (len(rows) - 1), 1.0, 0.95
    )
    ax_v, ax_r = axes[:2]
    speed_panel(ax_v, run)
    ax_v.set_title("(a) desired and actual walking speed")
    rcof_panel(ax_r, run)
    ax_r.set_title("(b) required coefficient of friction (RCoF) and friction limit")
    for ax in (ax_v, ax_r):
        shade(ax, windows, text=ax is ax_v)
        _mark_friction_changes(ax, run)
        headroom(ax, 1.3)
        ax.legend(loc="upper left", fontsize=8, ncol=5)
    _top_rows(fig, axes[2:], run, rows, "(c) footsteps, ZMP and CoM, top view")
    suptitle(fig, title)
    return fig


def overview(run: Run) -> Figure:
    """``overview.png`` of ``slipwalk run``: :func:`three_panels` titled with the
    scenario's name and weights."""
    s = run.scenario
    w = s.params.weights
    return three_panels(
        run,
        f"{s.name}: $\\beta$ = {w.beta:g}, $\\gamma$ = {w.gamma:g}, $\\delta$ = {w.delta:g}",
    )


def delta_sweep(runs: Sequence[tuple[float, Run]], title: str, windows: Windows = ()) -> Figure:
    """Fig. 5: (a) speed [m/s], (b) and (c) the RCoF per axis, ``|c''_x|/g`` and
    ``|c''_y|/g``, against the pyramid's per-axis limit ``mu_ap``; one colour per delta."""
    fig, axes = stack([2.7, 2.2, 2.2], [0, 0.85, 0.85], 1.0, 0.6)
    ref = runs[0][1]
    axes[0].step(
        ref["t"], ref["vx_ref"], where="pre", color="0.4", ls="--", lw=1.4, label="desired $v_x$"
    )
    for i, (delta, run) in enumerate(runs):
        style = {
            "color": SWEEP_COLOURS[i % len(SWEEP_COLOURS)],
            "lw": 1.3,
            "ls": (0, (4, 2)) if i == 0 else "-",  # dashed: visible where delta 1 covers it
            "label": f"$\\delta$ = {delta:g}",
            "zorder": 3 if i == 0 else 2,
        }
        axes[0].plot(run["t"], run["com_vx"], **style)
        axes[1].plot(run["t"], np.abs(run["rcof_x"]), **style)
        axes[2].plot(run["t"], np.abs(run["rcof_y"]), **style)
    limit = metrics.mu_ap(ref)
    for ax in axes[1:]:
        ax.step(
            ref["t"], limit, where="post", color="0.4", lw=1.4,
            label=f"friction limit per axis $\\mu_{{ap}}$ = {limit.max():.3g}",
        )  # fmt: skip
        ax.set_ylim(0, limit.max() * 1.1)
    axes[0].set_ylabel("walking speed $\\dot c_x$ [m/s]")
    axes[0].set_title("(a) desired and actual walking speed")
    axes[1].set_ylabel("$|\\ddot c_x|/g$ [-]")
    axes[1].set_title("(b) required coefficient of friction, forward (x)")
    axes[2].set_ylabel("$|\\ddot c_y|/g$ [-]")
    axes[2].set_title("(c) required coefficient of friction, lateral (y)")
    for ax in axes:
        shade(ax, windows, text=ax is axes[0])
        ax.set_xlim(0, ref.scenario.duration)
        ax.set_xlabel("time [s]")
        ax.grid(alpha=0.3)
        headroom(ax, 1.25)
        ax.legend(fontsize=8, ncol=8, loc="upper left")
    suptitle(fig, title)
    return fig


def feet_com_zmp(run: Run, title: str) -> Figure:
    """Fig. 6: foot rectangles, CoM and ZMP (top view, true scale, in rows of at most
    ``FIG6_ROW_SPAN`` so that the feet are large enough to read)."""
    rows = _x_rows(run, FIG6_ROW_SPAN)
    h_row = _row_height(run, rows)
    fig, axes = stack([h_row] * len(rows), [0] + [0.3] * (len(rows) - 1), 1.0, 0.95)
    _top_rows(fig, axes, run, rows, "footsteps, ZMP and CoM")
    suptitle(fig, title)
    return fig
