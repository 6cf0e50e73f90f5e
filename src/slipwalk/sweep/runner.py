"""One point of a sweep: its scenario, the closed loop of ``slipwalk run``, one row.

[`run_point`][slipwalk.sweep.runner.run_point] is what a worker runs; it depends on the spec and the
point id only, so a row is the same wherever it is computed. Each worker keeps a few controllers
(their precomputed QPs), reset before every point: no warm start crosses from one point to the next,
and the plans are those of a fresh controller, as ``slipwalk run`` builds.
"""

from __future__ import annotations

import json
import time
from collections import OrderedDict
from typing import Any

from ..mpc.controller import WalkingMPC
from ..params import MPCParams
from ..scenario import metrics, simulate
from .columns import METRICS, STEADY, flatten, steady
from .spec import SweepSpec

CONTROLLERS = 4  # controllers kept per process (one per distinct MPCParams)
_controllers: OrderedDict[tuple[MPCParams, str], WalkingMPC] = OrderedDict()


def controller(params: MPCParams, solver: str = "daqp") -> WalkingMPC:
    """A controller for ``params``, reset (warm starts forgotten); kept per process for
    reuse (its precomputed QPs), the last ``CONTROLLERS``."""
    key = (params, solver)
    mpc = _controllers.pop(key, None)
    if mpc is None:
        mpc = WalkingMPC(params, solver)
    _controllers[key] = mpc
    while len(_controllers) > CONTROLLERS:
        _controllers.popitem(last=False)
    return mpc.reset()


def cell(value: Any) -> Any:
    """A swept value as a table cell: numbers, booleans and strings as they are, arrays
    and tables as their JSON text."""
    if isinstance(value, (list, dict, tuple)):
        return json.dumps(value, sort_keys=True)
    return value


def run_point(spec: SweepSpec, point: int) -> dict[str, Any]:
    """The results row of ``point``: its id, swept values, status, error, metrics.

    A point whose run raises is a row with status ``failed``, the error, and empty
    metrics; it never raises (but for Ctrl-C).
    """
    started = time.perf_counter()
    values = spec.values(point)
    row: dict[str, Any] = {"point": point, **{k: cell(v) for k, v in values.items()}}
    try:
        scenario = spec.scenario(point)
        run = simulate(scenario, solver=spec.solver, mpc=controller(scenario.params, spec.solver))
        row["status"] = "degraded" if run.degraded else "ok"
        row["error"] = ""
        row.update(flatten(metrics.summary(run)))
        row.update(steady(run, spec.steady_from))
    except Exception as exc:
        row.update(failed_row(f"{type(exc).__name__}: {' '.join(str(exc).split())}"))
    row["point_time_s"] = time.perf_counter() - started
    return row


def failed_row(error: str) -> dict[str, Any]:
    """Status, error and empty metrics of a point that failed."""
    return {
        "status": "failed",
        "error": error,
        **{c.name: None for c in (*METRICS, *STEADY)},
    }


__all__ = ["CONTROLLERS", "cell", "controller", "failed_row", "run_point"]
