"""The columns of ``results.parquet``: names, units, and where each value comes from.

Every run metric is a leaf of
[`slipwalk.scenario.metrics.summary`][slipwalk.scenario.metrics.summary] (the ``metrics`` block of
``slipwalk run``'s ``summary.json``), flattened under the name given in `METRICS`; a leaf without an
entry there (a metric added later) gets its path joined with ``_``. The ``steady_*`` columns are
computed by the sweep over the steady window.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..scenario import Run
from ..scenario.metrics import in_window, step_lengths


@dataclass(frozen=True)
class Column:
    """One results column.

    Attributes:
        name: the column's name.
        unit: its unit (``-`` for counts and ratios).
        source: the summary leaf it is read from (``speed.mean_vx``), or ``sweep``.
        doc: what it holds.
        integer: a count (int64; null on a failed point).
    """

    name: str
    unit: str
    source: str
    doc: str
    integer: bool = False


def _c(name: str, unit: str, source: str, doc: str, integer: bool = False) -> Column:
    return Column(name, unit, source, doc, integer)


POINT_COLUMNS = (
    _c("point", "-", "sweep", "the point's id: its position in the sweep (0, 1, ...)", True),
)
STATUS_COLUMNS = (
    _c("status", "-", "sweep", '"ok", "degraded" (some plans violated a constraint) or "failed"'),
    _c("error", "-", "sweep", 'why the point failed ("" unless status is "failed")'),
)
METRICS: tuple[Column, ...] = (
    _c("samples", "-", "samples", "executed MPC samples", True),
    _c("speed_mean", "m/s", "speed.mean", "mean CoM speed, the norm of (c'x, c'y)"),
    _c("speed_min", "m/s", "speed.min", "lowest CoM speed"),
    _c("speed_max", "m/s", "speed.max", "highest CoM speed"),
    _c("vx_mean", "m/s", "speed.mean_vx", "mean forward CoM velocity c'x"),
    _c("vy_mean", "m/s", "speed.mean_vy", "mean lateral CoM velocity c'y"),
    _c("forward_mean", "m/s", "speed.mean_forward", "mean CoM velocity forward, in the heading frame"),
    _c("lateral_mean", "m/s", "speed.mean_lateral", "mean CoM velocity to the left, heading frame"),
    _c("yaw_rate_mean", "rad/s", "speed.mean_yaw_rate", "mean rate of the heading"),
    _c("rcof_max", "-", "rcof.max", "max required friction, the norm of (c''x, c''y) / g"),
    _c("rcof_max_x", "-", "rcof.max_x", "max abs(c''x) / g"),
    _c("rcof_max_y", "-", "rcof.max_y", "max abs(c''y) / g"),
    _c("rcof_usage_max", "-", "rcof.max_usage", "max per-axis RCoF / the cone's bound mu_ap"),
    _c(
        "ground_exceeded_samples", "-", "rcof.samples_above_ground_mu",
        "samples whose required friction is above the real floor's mu", True,
    ),
    _c("zmp_margin_min_x", "m", "zmp_margin.min_x", "least distance ZMP - sole edge, x (< 0 outside)"),
    _c("zmp_margin_min_y", "m", "zmp_margin.min_y", "least distance ZMP - sole edge, y"),
    _c("zmp_margin_mean_x", "m", "zmp_margin.mean_x", "mean distance ZMP - sole edge, x"),
    _c("zmp_margin_mean_y", "m", "zmp_margin.mean_y", "mean distance ZMP - sole edge, y"),
    _c("steps", "-", "steps.count", "steps taken", True),
    _c("step_length_mean", "m", "steps.length_mean", "mean forward step length"),
    _c("step_length_min", "m", "steps.length_min", "shortest forward step"),
    _c("step_length_max", "m", "steps.length_max", "longest forward step"),
    _c("step_width_mean", "m", "steps.width_mean", "mean lateral distance between feet"),
    _c("qp_optimal", "-", "qp_status.optimal", "ticks solved at the first try", True),
    _c("qp_recovered", "-", "qp_status.recovered", "ticks re-solved softened, no violation", True),
    _c("qp_degraded", "-", "qp_status.degraded", "ticks whose plan violates a hard row", True),
    _c("qp_fallback", "-", "qp_status.fallback", "ticks on the last resort: the softened QP failed", True),
    _c("infeasible_qps", "-", "sweep", "qp_recovered + qp_degraded + qp_fallback: the hard QP failed", True),
    _c("degraded_samples", "-", "degraded_samples", "samples whose plan was degraded", True),
    _c("solve_us_median", "us", "solve_us.median", "median QP solve time (timing)"),
    _c("solve_us_p90", "us", "solve_us.p90", "90th percentile solve time (timing)"),
    _c("solve_us_p99", "us", "solve_us.p99", "99th percentile solve time (timing)"),
    _c("solve_us_max", "us", "solve_us.max", "longest solve (timing)"),
    _c("solve_us_mean", "us", "solve_us.mean", "mean solve time (timing)"),
    _c("wall_time_s", "s", "wall_time_s", "the closed loop's wall time (timing)"),
)  # fmt: skip
STEADY: tuple[Column, ...] = (
    _c("steady_from_s", "s", "sweep", "start of the steady window (steady_from, or half the run)"),
    _c("steady_vx_mean", "m/s", "sweep", "mean c'x over the whole steps landing in the window"),
    _c("steady_speed_mean", "m/s", "sweep", "mean CoM speed over the same samples"),
    _c("steady_step_length_mean", "m", "sweep", "mean length of the steps landing in the window"),
    _c("steady_rcof_max", "-", "sweep", "max required friction (norm) in the window"),
    _c(
        "steady_rcof_margin", "-", "sweep",
        "least (real floor's mu - required friction) in the window; < 0: the floor would not carry it",
    ),
)  # fmt: skip
TIMING: tuple[Column, ...] = (
    _c("point_time_s", "s", "sweep", "the whole point on its worker: scenario, run, metrics (timing)"),
)  # fmt: skip
TIMING_COLUMNS = frozenset(c.name for c in (*METRICS, *TIMING) if c.doc.endswith("(timing)"))
"""Columns that are measured times: they differ between runs; every other column is
the same, bit for bit, wherever and however often the sweep runs."""

_BY_SOURCE = {c.source: c.name for c in METRICS if c.source != "sweep"}


def flatten(summary: Mapping[str, Any]) -> dict[str, Any]:
    """The metric columns of a run from its summary
    ([`metrics.summary`][slipwalk.scenario.metrics.summary])."""
    out: dict[str, Any] = {c.name: 0 for c in METRICS if c.source.startswith("qp_status.")}

    def walk(prefix: str, node: Mapping[str, Any]) -> None:
        for key, value in node.items():
            path = f"{prefix}.{key}" if prefix else key
            if isinstance(value, Mapping):
                walk(path, value)
            else:
                out[_BY_SOURCE.get(path, path.replace(".", "_"))] = value

    walk("", summary)
    out["infeasible_qps"] = out["qp_recovered"] + out["qp_degraded"] + out["qp_fallback"]
    return out


def steady(run: Run, start: float | None) -> dict[str, Any]:
    """The ``steady_*`` columns of ``run`` for a window from ``start`` [s] to the end
    (None: half the duration). Speeds are averaged over whole steps (first to last
    landing in the window) when two steps land in it, else over the window."""
    duration = run.scenario.duration
    start = duration / 2 if start is None else float(start)
    t = run["t"]
    window = in_window(t, start, duration + 1.0)
    lands = run.footsteps["t_land"][1:]
    inside = lands >= start - 1e-9
    whole = window
    if inside.sum() >= 2:
        first, last = lands[inside][0], lands[inside][-1]
        whole = (t > first + 1e-9) & (t <= last + 1e-9)
    rcof = np.hypot(run["rcof_x"], run["rcof_y"])
    nan = float("nan")
    lengths = step_lengths(run)[inside]
    return {
        "steady_from_s": start,
        "steady_vx_mean": float(run["com_vx"][whole].mean()) if whole.any() else nan,
        "steady_speed_mean": (
            float(np.hypot(run["com_vx"], run["com_vy"])[whole].mean()) if whole.any() else nan
        ),
        "steady_step_length_mean": float(lengths.mean()) if lengths.size else nan,
        "steady_rcof_max": float(rcof[window].max()) if window.any() else nan,
        "steady_rcof_margin": (
            float((run["mu_ground"] - rcof)[window].min()) if window.any() else nan
        ),
    }


def describe() -> list[Column]:
    """Every documented column except the swept ones, in table order."""
    return [*POINT_COLUMNS, *STATUS_COLUMNS, *METRICS, *STEADY, *TIMING]


__all__ = ["METRICS", "STEADY", "TIMING_COLUMNS", "Column", "describe", "flatten", "steady"]
