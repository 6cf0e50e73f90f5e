"""Figures; the only module that imports matplotlib (headless Agg backend)."""

from __future__ import annotations

import io
from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.patches import Rectangle  # noqa: E402

from . import metrics  # noqa: E402
from .output import write_bytes  # noqa: E402
from .replay import Replay  # noqa: E402
from .simulation import Run  # noqa: E402

FOOT_COLOURS = {"left": "tab:blue", "right": "tab:red"}


def save(fig: Figure, path: str | Path, formats: Sequence[str] = ("png",)) -> list[Path]:
    """Write ``fig`` as ``path`` with each suffix in ``formats``, atomically; closes it."""
    out = []
    base = Path(path)
    for fmt in formats:
        buf = io.BytesIO()
        fig.savefig(buf, format=fmt, dpi=130, bbox_inches="tight")
        out.append(write_bytes(base.with_suffix("." + fmt), buf.getvalue()))
    plt.close(fig)
    return out


def speed_panel(
    ax, run: Run, label: str = "actual $\\dot c_x$", colour=None, reference=True
) -> None:
    t = run["t"]
    if reference:
        ax.step(t, run["vx_ref"], where="pre", color="k", ls="--", lw=1.2, label="desired $v_x$")
    ax.plot(t, run["com_vx"], color=colour, lw=1.4, label=label)
    ax.set_ylabel("walking speed [m/s]")
    ax.grid(alpha=0.3)


def rcof_panel(ax, run: Run) -> None:
    t = run["t"]
    limit = metrics.mu_ap(run)
    ax.plot(t, run["rcof_x"], lw=1.3, color="tab:purple", label="RCoF x ($\\ddot c_x/g$)")
    ax.plot(t, run["rcof_y"], lw=1.3, color="tab:green", label="RCoF y ($\\ddot c_y/g$)")
    ax.step(t, limit, where="pre", color="k", lw=1.2, label="friction limit $\\pm\\mu_{ap}$")
    ax.step(t, -limit, where="pre", color="k", lw=1.2)
    ax.set_ylabel("required friction [-]")
    ax.grid(alpha=0.3)


def top_view(ax, run: Run, com: bool = True) -> None:
    """Feet as foot-sized rectangles (the initial previous foot dashed), ZMP and CoM."""
    r = run.scenario.params.robot
    L, W = r.foot_length, r.foot_width
    fs = run.footsteps
    x0, y0 = run.initial_previous
    ax.add_patch(
        Rectangle((x0 - L / 2, y0 - W / 2), L, W, fill=False, ls="--", ec=FOOT_COLOURS["left"])
    )
    for side, x, y in zip(fs["side"], fs["x"], fs["y"]):
        ax.add_patch(
            Rectangle(
                (x - L / 2, y - W / 2),
                L,
                W,
                fill=True,
                alpha=0.18,
                ec=FOOT_COLOURS[side],
                fc=FOOT_COLOURS[side],
            )
        )
    for side in ("left", "right"):
        ax.plot([], [], "s", color=FOOT_COLOURS[side], alpha=0.4, label=f"{side} footsteps")
    ax.plot(run["zmp_x"], run["zmp_y"], ".-", color="tab:orange", lw=0.9, ms=3, label="ZMP")
    if com:
        ax.plot(run["com_x"], run["com_y"], "-", color="k", lw=1.2, label="CoM")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(alpha=0.3)


def three_panels(run: Run, title: str) -> Figure:
    """Speed against command, RCoF against the friction limit, top view (figs. 3, 4, 7)."""
    fig, axes = plt.subplots(3, 1, figsize=(9, 10), gridspec_kw={"height_ratios": [1, 1, 1.1]})
    speed_panel(axes[0], run)
    axes[0].set_title("(a) desired and actual walking speed")
    axes[0].legend(loc="lower right", fontsize=8)
    rcof_panel(axes[1], run)
    axes[1].set_title("(b) required coefficient of friction")
    axes[1].legend(loc="lower right", fontsize=8, ncol=3)
    for ax in axes[:2]:
        ax.set_xlabel("time [s]")
    top_view(axes[2], run)
    axes[2].set_title("(c) footsteps, ZMP and CoM (top view)")
    axes[2].legend(loc="upper left", fontsize=8, ncol=4)
    fig.suptitle(title)
    fig.tight_layout()
    return fig


def overview(run: Run) -> Figure:
    s = run.scenario
    w = s.params.weights
    return three_panels(run, f"{s.name}: beta={w.beta:g}, gamma={w.gamma:g}, delta={w.delta:g}")


def delta_sweep(runs: Sequence[tuple[float, Run]], title: str) -> Figure:
    """Fig. 5: speed and RCoF (norm) for each delta on shared axes."""
    fig, axes = plt.subplots(2, 1, figsize=(9, 7), sharex=True)
    cmap = plt.get_cmap("viridis")
    ref = runs[0][1]
    axes[0].step(
        ref["t"], ref["vx_ref"], where="pre", color="k", ls="--", lw=1.2, label="desired $v_x$"
    )
    for i, (delta, run) in enumerate(runs):
        c = cmap(i / max(len(runs) - 1, 1))
        axes[0].plot(run["t"], run["com_vx"], color=c, lw=1.3, label=f"delta = {delta:g}")
        axes[1].plot(
            run["t"],
            (run["rcof_x"] ** 2 + run["rcof_y"] ** 2) ** 0.5,
            color=c,
            lw=1.3,
            label=f"delta = {delta:g}",
        )
    axes[1].step(
        ref["t"], metrics.mu_ap(ref), where="pre", color="k", lw=1.2, label="$\\mu_{ap}$ (per axis)"
    )
    axes[0].set_ylabel("walking speed [m/s]")
    axes[0].set_title("(a) desired and actual walking speed")
    axes[1].set_ylabel("RCoF $|\\ddot c|/g$ [-]")
    axes[1].set_xlabel("time [s]")
    axes[1].set_title("(b) required coefficient of friction")
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, ncol=4, loc="upper right")
    fig.suptitle(title)
    fig.tight_layout()
    return fig


def feet_com_zmp(run: Run, title: str) -> Figure:
    """Fig. 6: foot rectangles, CoM and ZMP."""
    fig, ax = plt.subplots(figsize=(10, 3.6))
    top_view(ax, run)
    ax.legend(loc="upper left", fontsize=8, ncol=4)
    ax.set_title(title)
    fig.tight_layout()
    return fig


def validation(replays: Sequence[tuple[str, Replay]], title: str) -> Figure:
    """MuJoCo replays: (a) stance-foot slip per contact, (b) measured force ratio per
    contact (touch-down impacts excluded) against the floor friction."""
    fig, axes = plt.subplots(2, 1, figsize=(9, 7), sharex=True)
    width = 0.8 / max(len(replays), 1)
    for k, (name, rep) in enumerate(replays):
        st = rep.steps
        x = st["t_on"] + (k - (len(replays) - 1) / 2) * width * 0.6
        axes[0].bar(x, np.maximum(st["slip"] * 1e3, 1e-4), width=width * 0.6, label=name)
        axes[1].plot(st["t_on"], st["max_ratio"], "o-", ms=4, lw=1.2, label=name)
    rep = replays[0][1]
    axes[1].step(rep.t, rep.mu, where="post", color="k", lw=1.4, label="floor $\\mu$")
    axes[0].set_yscale("log")
    axes[0].set_ylabel("stance-foot slip per contact [mm]")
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
