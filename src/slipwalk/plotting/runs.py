"""Figures of closed-loop runs: speed, required friction, top views (figs. 3 to 7), and
walks that turn (velocity in the heading frame, friction in the feet's frames)."""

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


def _mark_events(ax, run: Run, label: bool = True) -> None:
    """Pushes (a dashed line at the sample they hit) and degraded samples (red bands:
    a plan that violated a hard constraint), so a reader sees why the curves jump."""
    for j, p in enumerate(run.scenario.pushes):
        text = (
            f"push, $\\Delta v$ = ({p.dv[0]:.2g}, {p.dv[1]:.2g}) m/s" if label and j == 0 else None
        )
        ax.axvline(p.t, color="tab:purple", ls="--", lw=1.2, label=text)
    T = run.scenario.params.gait.sample_time
    bad = np.flatnonzero(run["degraded"] > 0)
    for j, k in enumerate(bad):
        t = float(run["t"][k])
        text = "degraded plan (constraint violated)" if label and j == 0 else None
        ax.axvspan(t - T, t, color="tab:red", alpha=0.18, lw=0, label=text)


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
    """RCoF per axis (CoM acceleration / g) against the pyramid's per-axis bound; for a
    run that turns, along and across the frame of each sample's friction polygon (its
    stance foot's, or the world's)."""
    t = run["t"]
    limit = metrics.mu_ap(run)
    if run.scenario.turning:
        r = metrics.rcof_in_support(run)
        frame = "world" if run.scenario.params.cone.orientation == "world" else "stance foot"
        labels = (f"RCoF along the {frame}", f"RCoF across the {frame}")
    else:
        r = np.column_stack([run["rcof_x"], run["rcof_y"]])
        labels = ("RCoF x ($\\ddot c_x/g$)", "RCoF y ($\\ddot c_y/g$)")
    ax.plot(t, r[:, 0], lw=1.3, color="tab:purple", label=labels[0])
    ax.plot(t, r[:, 1], lw=1.3, color="tab:green", label=labels[1])
    # the limit holds at each sample end t, from t until the next one
    ax.step(t, limit, where="post", color="k", lw=1.2, label="friction limit $\\pm\\mu_{ap}$")
    ax.step(t, -limit, where="post", color="k", lw=1.2)
    ax.set_ylabel("required friction [-]")
    ax.set_xlabel("time [s]")
    ax.set_xlim(0, run.scenario.duration)
    ax.grid(alpha=0.3)


def _feet(run: Run) -> list[tuple[str, float, float, bool, float]]:
    """(side, x, y, is_initial_previous, yaw [rad]) of every foot the run stood on."""
    x0, y0 = run.initial_previous
    fs = run.footsteps
    other = "left" if str(fs["side"][0]) == "right" else "right"
    first = [(other, float(x0), float(y0), True, float(run.initial_previous_yaw))]
    return first + [
        (s, float(x), float(y), False, float(t))
        for s, x, y, t in zip(fs["side"], fs["x"], fs["y"], fs["yaw"], strict=True)
    ]


def _patches(ax, run: Run) -> None:
    """The terrain's friction patches, shaded, labelled once, and the patches of the real
    floor the MPC is not told (``ground_patch``), hatched, labelled once."""
    for i, p in enumerate(run.scenario.terrain.patches):
        ax.add_patch(
            Rectangle(
                (p.x[0], p.y[0]), p.x[1] - p.x[0], p.y[1] - p.y[0], color="tab:brown",
                alpha=0.15, lw=0, label=f"friction patch (mu_av = {p.mu:g})" if i == 0 else None,
            )
        )  # fmt: skip
    for i, p in enumerate(run.scenario.ground_patches):
        ax.add_patch(
            Rectangle(
                (p.x[0], p.y[0]), p.x[1] - p.x[0], p.y[1] - p.y[0], fill=False,
                edgecolor="tab:purple", hatch="//", lw=0.8,
                label=f"unannounced patch (real mu {p.mu:g}, not told)" if i == 0 else None,
            )
        )  # fmt: skip


def top_view(ax, run: Run, com: bool = True, xlim: tuple[float, float] | None = None) -> None:
    """Feet as foot-sized rectangles turned by their yaw (the initial previous foot
    dashed), friction patches, ZMP and CoM.

    True scale (equal aspect); ``xlim`` [m] shows one stretch of a long walk.
    """
    r = run.scenario.params.robot
    L, W = r.foot_length, r.foot_width
    feet = _feet(run)
    _patches(ax, run)
    for side, x, y, initial, yaw in feet:
        ax.add_patch(
            Rectangle(
                (x - L / 2, y - W / 2),
                L,
                W,
                angle=float(np.degrees(yaw)),
                rotation_point="center",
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
    ys = [y for _, _, y, _, _ in feet]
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
    side = next(side for side, _, _, initial, _ in _feet(run) if initial)
    handles.insert(2, Patch(fill=False, ls="--", ec=FOOT_COLOURS[side]))
    labels.insert(2, f"{side} foot at t = 0")
    fig.legend(handles, labels, loc="lower center", bbox_to_anchor=(0.5, 0.0), fontsize=9, ncol=6)
    return axes


def _row_height(run: Run, rows) -> float:
    """[in] height of a true-scale top-view row in a figure ``WIDTH`` wide."""
    W = run.scenario.params.robot.foot_width
    ys = [y for _, _, y, _, _ in _feet(run)]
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
        _mark_events(ax, run)
        headroom(ax, 1.3)
        ax.legend(loc="upper left", fontsize=8, ncol=5)
    _top_rows(fig, axes[2:], run, rows, "(c) footsteps, ZMP and CoM, top view")
    suptitle(fig, title)
    return fig


def overview(run: Run) -> Figure:
    """``overview.png`` of ``slipwalk run``: [`three_panels`][slipwalk.plotting.runs.three_panels]
    titled with the scenario's name and weights, or
    [`turning_panels`][slipwalk.plotting.runs.turning_panels] for a run that turns, starts at a
    heading, follows a plan or tracks per stride."""
    s = run.scenario
    w = s.params.weights
    title = f"{s.name}: $\\beta$ = {w.beta:g}, $\\gamma$ = {w.gamma:g}, $\\delta$ = {w.delta:g}"
    return turning_panels(run, title) if s.turning else three_panels(run, title)


def heading_speed_panel(ax, run: Run, compare: tuple[str, Run] | None = None) -> None:
    """CoM velocity in the heading frame (forward, left), its mean over each stride, and
    the command, against time; ``compare``: (label, run) whose forward stride mean is
    drawn too."""
    t = run["t"]
    v = metrics.heading_velocity(run)
    if compare is not None:
        label, other = compare
        f = metrics.stride_mean(metrics.heading_velocity(other)[:, 0], other)
        ax.plot(other["t"], f, color="0.45", lw=1.8, label=f"forward, {label}")
    for k, (name, colour) in enumerate((("forward", "tab:blue"), ("lateral", "tab:green"))):
        ref = run["vx_ref" if k == 0 else "vy_ref"]
        if k == 1 and not np.any(ref) and not np.any(np.abs(v[:, 1]) > 0.05):
            continue
        ax.plot(t, v[:, k], color=colour, lw=0.7, alpha=0.5)
        ax.plot(t, metrics.stride_mean(v[:, k], run), color=colour, lw=1.8,
                label=f"{name}, mean over a stride")  # fmt: skip
        if not run.scenario.footsteps:
            ax.step(t, ref, where="pre", color=colour, ls="--", lw=1.2, label=f"desired {name}")
    ax.set_ylabel("CoM velocity, heading frame [m/s]")
    ax.set_xlabel("time [s]")
    ax.set_xlim(0, run.scenario.duration)
    ax.grid(alpha=0.3)


def _turning(ax, run: Run) -> None:
    """Shade the time the command turns (wz != 0)."""
    t, wz = run["t"], run["wz_ref"]
    on = wz != 0
    if not on.any():
        return
    T = run.scenario.params.gait.sample_time
    edges = np.flatnonzero(np.diff(np.concatenate([[0], on.astype(int), [0]])))
    rates = ", ".join(f"{w:g}" for w in dict.fromkeys(wz[on].tolist()))
    for i, (a, b) in enumerate(zip(edges[::2], edges[1::2], strict=True)):
        ax.axvspan(t[a] - T, t[b - 1], color="tab:orange", alpha=0.08, lw=0,
                   label=f"turning, wz = {rates} rad/s" if i == 0 else None)  # fmt: skip


def turning_panels(run: Run, title: str, compare: tuple[str, Run] | None = None) -> Figure:
    """A walk that turns: (a) velocity in the heading frame against the command, (b) RCoF
    in the stance foot's frame against its bound, (c) top view with turned feet.

    compare: (label, run) of the same command elsewhere: its forward speed in (a), its
    CoM path in (c), in grey.
    """
    r = run.scenario.params.robot
    feet = _feet(run)
    xs = [x for _, x, _, _, _ in feet] + list(run["com_x"])
    ys = [y for _, _, y, _, _ in feet] + list(run["com_y"])
    if compare is not None:
        xs += list(compare[1]["com_x"])
        ys += list(compare[1]["com_y"])
    pad = r.foot_length / 2 + 0.15
    xlim, ylim = (min(xs) - pad, max(xs) + pad), (min(ys) - pad, max(ys) + pad)
    width = WIDTH - LEFT - RIGHT
    h_top = min(width * (ylim[1] - ylim[0]) / (xlim[1] - xlim[0]), 9.0)
    fig, axes = stack([2.4, 2.4, h_top], [0, 0.85, 0.85], 1.0, 0.95)
    ax_v, ax_r, ax_t = axes
    heading_speed_panel(ax_v, run, compare)
    ax_v.set_title("(a) CoM velocity in the heading frame (vx forward, vy left) and command")
    rcof_panel(ax_r, run)
    ax_r.set_title("(b) required friction in the frame of each sample's stance foot")
    for ax in (ax_v, ax_r):
        _turning(ax, run)
        _mark_friction_changes(ax, run)
        _mark_events(ax, run)
        headroom(ax, 1.3)
        ax.legend(loc="upper left", fontsize=8, ncol=4)
    if compare is not None:
        label, other = compare
        ax_t.plot(other["com_x"], other["com_y"], color="0.55", lw=1.2, label=f"CoM, {label}")
    top_view(ax_t, run)
    ax_t.set_xlim(*xlim)
    ax_t.set_ylim(*ylim)
    ax_t.set_title("(c) footsteps (turned with their yaw), ZMP and CoM, top view, true scale")
    handles, labels = ax_t.get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", bbox_to_anchor=(0.5, 0.0), fontsize=9, ncol=5)
    suptitle(fig, title)
    return fig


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
