"""Figures of the friction estimator: its estimate against the real floor over time and
along the path, and the unknown-floor experiment (oracle, unknown, estimated)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.figure import Figure

from ..physics.replay import Replay, contacts, stance_sides
from .base import suptitle

SLIP_FLOOR = 1e-4  # [mm] log-scale floor of the slip bars
CASES = ("oracle", "unknown", "estimated")  # the experiment's three walks, in this order
LABELS = {
    "oracle": "friction known in advance (oracle)",
    "unknown": "unknown, no estimation",
    "estimated": "unknown, estimated on line",
}
COLOURS = {"oracle": "tab:green", "unknown": "tab:red", "estimated": "tab:blue"}


def _stance(rep: Replay) -> tuple[np.ndarray, np.ndarray]:
    """(n,) the real floor's friction under the stance sole and its force ratio."""
    side = stance_sides(rep.run, rep.t)
    right = side == "right"
    mu = np.where(right, rep.mu_feet["right"], rep.mu_feet["left"])
    ratio = np.where(right, rep.ratio("right"), rep.ratio("left"))
    return mu, ratio


def time_panel(ax, rep: Replay) -> None:
    """The estimate over time: the real floor under the stance sole, the friction the MPC
    used (``mu_estimate``), the estimator's bounds there, the measured force ratio and
    the detected slips."""
    assert rep.estimate is not None
    cols = rep.sample_columns()
    t = rep.t
    mu, ratio = _stance(rep)
    high = float(np.nanmax(np.concatenate([mu, cols["mu_estimate"], ratio])))
    ax.plot(t, ratio, color="0.6", lw=0.6, label="measured force ratio $|f_t|/f_n$")
    ax.step(t, mu, where="post", color="k", lw=2.4, alpha=0.45, label="real floor $\\mu$")
    ax.step(
        t, cols["mu_estimate"], where="post", color="tab:blue", lw=1.5,
        label="$\\mu$ the MPC used (mu_estimate)",
    )  # fmt: skip
    ax.step(t, cols["mu_lower"], where="post", color="tab:cyan", lw=0.9, ls="--",
            label="bound: largest ratio that held ($\\mu \\geq$)")  # fmt: skip
    upper = np.where(np.isfinite(cols["mu_upper"]), cols["mu_upper"], np.nan)
    ax.step(t, upper, where="post", color="tab:red", lw=0.9, ls="--",
            label="bound: least friction that slid ($\\mu \\leq$)")  # fmt: skip
    for j, slip in enumerate(rep.estimate.estimator.slips):
        ax.axvline(
            slip.t, color="tab:red", lw=0.8, ls=":", label="slip detected" if j == 0 else None
        )
    ax.set_ylim(0, 1.8 * high)  # the legend's room above the curves
    ax.set_xlim(0, float(t[-1]))
    ax.set_xlabel("time [s]")
    ax.set_ylabel("friction [-]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="upper right", ncol=2)  # inside the axes: no tick label hidden


def path_panel(ax, rep: Replay) -> None:
    """The estimate along the path: each friction-map cell walked on (its lower bound,
    the friction that slid there) at its x, and the real floor under each stance contact."""
    assert rep.estimate is not None
    table = rep.estimate.estimator.map.table()
    xs, mus = [], []
    for _, side, t_on, t_off in contacts(rep.run):
        inside = (rep.t >= t_on - 1e-9) & (rep.t <= t_off + 1e-9)
        if not inside.any():
            continue
        xs.append(float(rep.feet[side][inside, 0][0]))
        mus.append(float(np.min(rep.mu_feet[side][inside])))
    order = np.argsort(xs)
    ax.plot(np.array(xs)[order], np.array(mus)[order], "s-", color="k", alpha=0.6, ms=4, lw=1.5,
            label="real floor under each contact")  # fmt: skip
    ax.plot(table.x, table.lower, "^", color="tab:blue", ms=4, mfc="none",
            label="cell: largest ratio that held ($\\mu \\geq$)")  # fmt: skip
    slid = np.isfinite(table.upper)
    ax.plot(table.x[slid], table.upper[slid], "v", color="tab:red", ms=5,
            label="cell: least friction that slid ($\\mu \\approx$)")  # fmt: skip
    ax.set_ylim(0, 1.6 * max(max(mus), float(np.max(table.lower, initial=0.0))))
    ax.set_xlabel("x along the path [m]")
    ax.set_ylabel("friction [-]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="upper right", ncol=2)


def estimate(rep: Replay, title: str) -> Figure:
    """One walk with the estimator (``slipwalk validate``'s ``estimate.png``): the
    estimate against the real floor (a) over time, (b) along the path."""
    fig, axes = plt.subplots(2, 1, figsize=(10, 7.6))
    time_panel(axes[0], rep)
    axes[0].set_title("(a) over time, under the stance sole")
    path_panel(axes[1], rep)
    axes[1].set_title("(b) along the path: the friction map's cells")
    suptitle(fig, title)
    fig.tight_layout(rect=(0, 0, 1, 0.95))
    return fig


def _speed(rep: Replay, window: float) -> np.ndarray:
    """(n,) [m/s] the measured forward CoM speed, a running mean over ``window`` [s]
    (centred; at the ends over the part of the window inside the walk, not its zeros)."""
    v = rep.dcom[:, 0]
    k = max(int(round(window / float(rep.t[1] - rep.t[0]))), 1)
    box = np.ones(k)
    return np.convolve(v, box, mode="same") / np.convolve(np.ones_like(v), box, mode="same")


def unknown_floor(rows: Sequence[tuple[str, Mapping[str, Replay]]], title: str) -> Figure:
    """The unknown-floor experiment, one row pair per robot (``rows``: (robot, case ->
    walk), cases ``oracle``, ``unknown``, ``estimated``): (a) the estimate over time,
    (b) along the path, (c) slip per contact of the three walks [mm] (log scale), (d)
    their forward speed (a running mean over a step)."""
    n = len(rows)
    fig, axes = plt.subplots(2 * n, 2, figsize=(13, 7.4 * n), squeeze=False)
    for r, (robot, walks) in enumerate(rows):
        a, b = axes[2 * r], axes[2 * r + 1]
        est = walks["estimated"]
        time_panel(a[0], est)
        a[0].set_title(f"{robot} (a) the estimate over time, under the stance sole")
        path_panel(a[1], est)
        a[1].set_title(f"{robot} (b) the estimate along the path")
        step = est.run.scenario.params.gait.step_duration
        width = 0.8 / len(CASES)
        for k, case in enumerate(CASES):
            rep = walks[case]
            st = rep.steps
            ended = (
                st["t_on"] < rep.t[-1] - 1e-9
            )  # a contact the walk's end cut at touch-down: none
            st = {key: v[ended] for key, v in st.items()}
            x = st["t_on"] + (k - 1) * width * 0.6
            s = rep.summary()
            label = f"{LABELS[case]}: {1e3 * s['total_slip']:.3g} mm" + (
                f", fell at {s['fall_time']:.2f} s" if s["fell"] else ""
            )
            b[0].bar(x, np.maximum(st["slip"] * 1e3, SLIP_FLOOR), width=width * 0.6,
                     color=COLOURS[case], label=label)  # fmt: skip
            b[1].plot(rep.t, _speed(rep, step), color=COLOURS[case], lw=1.3, label=LABELS[case])
        b[0].set_yscale("log")
        top = max(1e3 * float(np.max(walks[c].steps["slip"], initial=0.0)) for c in CASES)
        b[0].set_ylim(SLIP_FLOOR / 2, max(top, SLIP_FLOOR) * 300)  # room for the note
        b[0].text(
            0.99, 0.97, f"bars at {SLIP_FLOOR:g} mm: no slip measured (below {SLIP_FLOOR:g} mm)",
            transform=b[0].transAxes, ha="right", va="top", fontsize=7, color="0.3",
        )  # fmt: skip
        b[0].set_ylabel("slip per contact [mm], log scale")
        b[0].set_xlabel("touch-down time of the contact [s]")
        b[0].set_title(f"{robot} (c) slip per contact; total in the legend")
        b[1].set_ylabel("forward CoM speed [m/s]")
        b[1].set_xlabel("time [s]")
        b[1].set_title(f"{robot} (d) forward speed, mean over a step")
        for ax in b:
            ax.grid(alpha=0.3)
            ax.legend(fontsize=7, loc="lower left")
    suptitle(fig, title)
    fig.tight_layout(rect=(0, 0, 1, 1 - 0.5 / fig.get_figheight()))
    return fig


__all__ = ["CASES", "estimate", "path_panel", "time_panel", "unknown_floor"]
