"""Summaries of a run that the command line, the report, sweeps and tests share."""

from __future__ import annotations

from collections import Counter
from typing import Any

import numpy as np

from .closed_loop import Run


def distribution(values: np.ndarray) -> dict[str, float]:
    """median, p90, p99, max, mean of ``values`` (empty -> NaN)."""
    v = np.asarray(values, dtype=float)
    if v.size == 0:
        return {k: float("nan") for k in ("median", "p90", "p99", "max", "mean")}
    return {
        "median": float(np.median(v)),
        "p90": float(np.percentile(v, 90)),
        "p99": float(np.percentile(v, 99)),
        "max": float(v.max()),
        "mean": float(v.mean()),
    }


def mu_ap(run: Run) -> np.ndarray:
    """(K,) the cone's per-axis bound on the RCoF at each sample, ``mu_av cos(pi/n)``."""
    return run["mu_av"] * run.scenario.params.cone.inner_factor


def in_frame(vx: np.ndarray, vy: np.ndarray, yaw: np.ndarray) -> np.ndarray:
    """(K, 2) world vectors ``(vx, vy)`` expressed in frames turned by ``yaw`` [rad]
    (unchanged, not recomputed, where every yaw is 0)."""
    if not np.any(yaw):
        return np.column_stack([vx, vy])
    c, s = np.cos(yaw), np.sin(yaw)
    return np.column_stack([c * vx + s * vy, -s * vx + c * vy])


def heading_velocity(run: Run) -> np.ndarray:
    """(K, 2) [m/s] the CoM velocity in the robot's heading frame (forward, left): what
    ``vx_ref, vy_ref`` command."""
    return in_frame(run["com_vx"], run["com_vy"], run["heading"])


def stride_mean(values: np.ndarray, run: Run) -> np.ndarray:
    """(K,) the mean of ``values`` (K,) over the stride (two steps) ending at each sample;
    NaN for the first samples."""
    w = 2 * run.scenario.params.gait.step_samples
    out = np.full(len(values), np.nan)
    if len(values) >= w:
        c = np.cumsum(np.concatenate([[0.0], values]))
        out[w - 1 :] = (c[w:] - c[:-w]) / w
    return out


def friction_usage(run: Run) -> np.ndarray:
    """(K,) [-] each sample's RCoF as a share of the friction constraint, 1 on its edge.

    The largest ``|n_k . rcof| / (mu_av cos(pi/n))`` over the cone's facet normals
    ``n_k`` in the polygon's frame ([`rcof_in_support`][slipwalk.scenario.metrics.rcof_in_support]):
    for the paper's pyramid ``max(|rcof_x|, |rcof_y|) / mu_ap``.
    """
    cone = run.scenario.params.cone
    rcof = rcof_in_support(run)
    along = np.abs(rcof @ np.array(cone.normals).T).max(axis=1)
    return along / mu_ap(run)


def zmp_margins(run: Run) -> np.ndarray:
    """(K, 2) distance [m] from the ZMP to the edge of its box, along and across the box's
    foot (its ``support_yaw``); < 0 is outside."""
    half = run.scenario.params.robot.half_foot
    off = in_frame(
        run["zmp_x"] - run["support_x"], run["zmp_y"] - run["support_y"], run["support_yaw"]
    )
    return half - np.abs(off)


def rcof_in_support(run: Run) -> np.ndarray:
    """(K, 2) the RCoF in the frame of each sample's friction polygon (its support foot
    with ``orientation = "stance"``, the world with ``"world"``)."""
    world = run.scenario.params.cone.orientation == "world"
    yaw = np.zeros(run.n) if world else run["support_yaw"]
    return in_frame(run["rcof_x"], run["rcof_y"], yaw)


def step_lengths(run: Run) -> np.ndarray:
    """(F - 1,) forward length [m] of each step, along the foot it is placed from."""
    fs = run.footsteps
    return in_frame(np.diff(fs["x"]), np.diff(fs["y"]), fs["yaw"][:-1])[:, 0]


def step_widths(run: Run) -> np.ndarray:
    """(F - 1,) lateral distance [m] of each step from the foot it is placed from, in that
    foot's frame."""
    fs = run.footsteps
    return np.abs(in_frame(np.diff(fs["x"]), np.diff(fs["y"]), fs["yaw"][:-1])[:, 1])


def in_window(t: np.ndarray, start: float, stop: float) -> np.ndarray:
    """(K,) bool: times ``t`` [s] in ``[start, stop)``, 1e-9 s slack against rounding."""
    t = np.asarray(t, dtype=float)
    return (t >= start - 1e-9) & (t < stop - 1e-9)


def summary(run: Run) -> dict[str, Any]:
    """The metrics block of ``summary.json``."""
    vx, vy = run["com_vx"], run["com_vy"]
    speed = np.hypot(vx, vy)
    rcof = np.hypot(run["rcof_x"], run["rcof_y"])
    margins = zmp_margins(run)
    steps = step_lengths(run)
    widths = step_widths(run)
    heading = heading_velocity(run)
    T = run.scenario.params.gait.sample_time
    turned = float(run["heading"][-1] - run["heading"][0])
    return {
        "samples": run.n,
        "speed": {
            "mean": float(speed.mean()),
            "min": float(speed.min()),
            "max": float(speed.max()),
            "mean_vx": float(vx.mean()),
            "mean_vy": float(vy.mean()),
            "mean_forward": float(heading[:, 0].mean()),  # heading frame
            "mean_lateral": float(heading[:, 1].mean()),
            "mean_yaw_rate": turned / (T * max(run.n - 1, 1)),  # [rad/s]
        },
        "rcof": {
            "max": float(rcof.max()),
            "max_x": float(np.abs(run["rcof_x"]).max()),
            "max_y": float(np.abs(run["rcof_y"]).max()),
            "max_usage": float(friction_usage(run).max()),
            "samples_above_ground_mu": int(run["ground_exceeded"].sum()),
        },
        "zmp_margin": {
            "min_x": float(margins[:, 0].min()),
            "min_y": float(margins[:, 1].min()),
            "mean_x": float(margins[:, 0].mean()),
            "mean_y": float(margins[:, 1].mean()),
        },
        "steps": {
            "count": int(steps.size),
            "length_mean": float(steps.mean()) if steps.size else float("nan"),
            "length_min": float(steps.min()) if steps.size else float("nan"),
            "length_max": float(steps.max()) if steps.size else float("nan"),
            "width_mean": float(widths.mean()) if widths.size else float("nan"),
        },
        "solve_us": distribution(run["solve_us"]),
        "qp_status": dict(Counter(run["qp_status"].tolist())),
        "degraded_samples": int(run["degraded"].sum()),
        "wall_time_s": run.wall_time,
    }


def describe(run: Run) -> list[str]:
    """A few lines that say how a run went, as ``slipwalk run`` prints them: mean speed
    against the command, the largest required friction against its limit, degraded
    samples, steps and solve time."""
    s, T = summary(run), run.scenario.params.gait.sample_time
    sp = s["speed"]
    # commands are in the robot's heading frame (vx forward, vy left): so is the speed
    vx, vy, wz = sp["mean_forward"], sp["mean_lateral"], sp["mean_yaw_rate"]
    cx, cy = float(run["vx_ref"].mean()), float(run["vy_ref"].mean())
    cw = float(run["wz_ref"].mean())
    lateral = bool(np.any(run["vy_ref"] != 0))
    turning = bool(np.any(run["wz_ref"] != 0))
    if run.scenario.footsteps:
        speed = (
            f"mean forward {vx:.3f}, lateral {vy:.3f} m/s, yaw rate {wz:.3f} rad/s, "
            f"following a plan of {len(run.scenario.footsteps)} footsteps"
        )
    elif lateral or turning:
        speed = (
            f"mean forward {vx:.3f}, lateral {vy:.3f} m/s"
            + (f", yaw rate {wz:.3f} rad/s" if turning else "")
            + f" against a mean command of {cx:.3f}, {cy:.3f} m/s"
            + (f", {cw:.3f} rad/s" if turning else "")
            + " (heading frame)"
        )
    else:
        speed = f"mean forward {vx:.3f} m/s against a mean command of {cx:.3f} m/s"
    usage, limit = friction_usage(run), mu_ap(run)
    k = int(np.argmax(usage))
    worst = (
        f"{usage[k] * limit[k]:.3f} against mu_ap {limit[k]:.3f} (mu_av {run['mu_av'][k]:.3g}) "
        f"at t = {run['t'][k]:g} s"  # k T exactly (4.64 at 0.08 s), no float noise
    )
    params = run.scenario.params
    if not params.friction_constraints:
        worst += ", not constrained (mpc.friction_constraints = false)"
    elif params.planned_friction < 1:  # the rows plan within the controller's cone margin
        worst += (
            f", planned within robot.friction_margin {params.planned_friction:g} of it "
            f"({params.planned_friction * limit[k]:.3f})"
        )
    above = s["rcof"]["samples_above_ground_mu"]
    floor = f"; above the real floor's mu at {above} samples" if above else ""
    n, bad = run.n, s["degraded_samples"]
    degraded = f"{bad} of {n} samples (constraints violated)" if bad else f"none of {n} samples"
    steps = s["steps"]
    step = f", mean length {steps['length_mean']:.3f} m" if steps["count"] else ""
    solve = s["solve_us"]  # [us]
    return [
        f"{run.scenario.name}: {n} samples ({n * T:g} s), solver {run.solver}",
        f"  speed     {speed}",
        f"  RCoF      max {s['rcof']['max']:.3f} (norm); per axis at most "
        f"{100 * usage[k]:.0f} % of the limit: {worst}{floor}",
        f"  degraded  {degraded}",
        f"  steps     {steps['count']}{step}",
        f"  solve     median {solve['median']:.1f} us per QP, {1e-3 * run['solve_us'].sum():.1f} ms "
        f"in all; closed loop {run.wall_time:.2f} s",
    ]
