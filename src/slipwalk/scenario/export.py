"""The data files of one run: trajectory.csv, footsteps.csv, summary.json."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from .._version import __version__
from ..output import write_csv, write_json
from . import metrics
from .closed_loop import COLUMNS, FOOTSTEP_COLUMNS, Run


def summary(run: Run) -> dict[str, Any]:
    """Everything ``summary.json`` holds."""
    return {
        "slipwalk_version": __version__,
        "scenario": run.scenario.to_dict(),
        "solver": run.solver,
        "metrics": metrics.summary(run),
        "degraded": [
            {
                "t": t,
                "violations": [
                    {"constraint": v.constraint, "sample": v.sample, "amount": v.amount}
                    for v in violations
                ],
            }
            for t, violations in run.degraded
        ],
        "initial_feet": {
            "stance": [float(run.footsteps["x"][0]), float(run.footsteps["y"][0])],
            "previous": run.initial_previous.tolist(),
        },
    }


def write_run(run: Run, out: str | Path) -> list[Path]:
    """Write the run's data files into the existing folder ``out``; returns their paths.

    The figure (``overview.png``) is drawn by the caller: [`slipwalk.plotting`][slipwalk.plotting]
    sits above this layer.
    """
    out = Path(out)
    return [
        write_csv(out / "trajectory.csv", run.samples, COLUMNS),
        write_csv(out / "footsteps.csv", run.footsteps, FOOTSTEP_COLUMNS),
        write_json(out / "summary.json", summary(run)),
    ]
