"""Sweeps: many closed-loop runs over a grid of scenario values, here or on a cluster.

``load`` a sweep file (or a bundled sweep by name), ``run`` it into a folder, ``read``
the results as a DataFrame. [`map_unordered`][slipwalk.sweep.executor.map_unordered] (in
[`.executor`][slipwalk.sweep.executor]) is the engine, also for other campaigns. Layer 8: imports
the layers below it, nothing above.
"""

from .columns import METRICS, TIMING_COLUMNS, Column
from .driver import SweepResult, run
from .executor import ExecutorError, ItemFailed, map_unordered
from .runner import run_point
from .spec import SweepError, SweepSpec, bundled, load, parse_sweep
from .store import read

__all__ = [
    "METRICS",
    "TIMING_COLUMNS",
    "Column",
    "ExecutorError",
    "ItemFailed",
    "SweepError",
    "SweepResult",
    "SweepSpec",
    "bundled",
    "load",
    "map_unordered",
    "parse_sweep",
    "read",
    "run",
    "run_point",
]
