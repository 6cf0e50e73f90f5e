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


def friction_usage(run: Run) -> np.ndarray:
    """(K,) [-] each sample's RCoF as a share of the friction constraint, 1 on its edge.

    The largest ``|n_k . rcof| / (mu_av cos(pi/n))`` over the cone's facet normals
    ``n_k``: for the paper's pyramid ``max(|rcof_x|, |rcof_y|) / mu_ap``.
    """
    cone = run.scenario.params.cone
    rcof = np.column_stack([run["rcof_x"], run["rcof_y"]])
    along = np.abs(rcof @ np.array(cone.normals).T).max(axis=1)
    return along / mu_ap(run)


def zmp_margins(run: Run) -> np.ndarray:
    """(K, 2) distance [m] from the ZMP to the edge of its box, per axis; < 0 is outside."""
    half = run.scenario.params.robot.half_foot
    off = np.column_stack([run["zmp_x"] - run["support_x"], run["zmp_y"] - run["support_y"]])
    return half - np.abs(off)


def step_lengths(run: Run) -> np.ndarray:
    """(F - 1,) forward length [m] of each step, landing foot minus the one before."""
    return np.diff(run.footsteps["x"])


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
    widths = np.abs(np.diff(run.footsteps["y"]))
    return {
        "samples": run.n,
        "speed": {
            "mean": float(speed.mean()),
            "min": float(speed.min()),
            "max": float(speed.max()),
            "mean_vx": float(vx.mean()),
            "mean_vy": float(vy.mean()),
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
        "fallback_samples": int((run["qp_status"] == "fallback").sum()),
        "wall_time_s": run.wall_time,
    }


def describe(run: Run) -> list[str]:
    """A few lines that say how a run went, as ``slipwalk run`` prints them: mean speed
    against the command, the largest required friction against its limit, degraded
    samples, steps and solve time."""
    s, T = summary(run), run.scenario.params.gait.sample_time
    vx, vy = s["speed"]["mean_vx"], s["speed"]["mean_vy"]
    cx, cy = float(run["vx_ref"].mean()), float(run["vy_ref"].mean())
    lateral = bool(np.any(run["vy_ref"] != 0))
    speed = (
        f"mean vx {vx:.3f}, vy {vy:.3f} m/s against a mean command of {cx:.3f}, {cy:.3f} m/s"
        if lateral
        else f"mean vx {vx:.3f} m/s against a mean command of {cx:.3f} m/s"
    )
    usage, limit = friction_usage(run), mu_ap(run)
    k = int(np.argmax(usage))
    worst = (
        f"{usage[k] * limit[k]:.3f} against mu_ap {limit[k]:.3f} (mu_av {run['mu_av'][k]:.3g}) "
        f"at t = {run['t'][k]:.1f} s"
    )
    if not run.scenario.params.friction_constraints:
        worst += ", not constrained (mpc.friction_constraints = false)"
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
