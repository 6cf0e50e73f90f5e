"""The files of one run: trajectory.csv, footsteps.csv, summary.json, overview.png."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from . import __version__, metrics
from .output import write_csv, write_json
from .simulation import COLUMNS, FOOTSTEP_COLUMNS, Run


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


def write_run(run: Run, out: str | Path, figure: bool = True) -> list[Path]:
    """Write the run's files into the existing folder ``out``; returns their paths."""
    out = Path(out)
    paths = [
        write_csv(out / "trajectory.csv", run.samples, COLUMNS),
        write_csv(out / "footsteps.csv", run.footsteps, FOOTSTEP_COLUMNS),
        write_json(out / "summary.json", summary(run)),
    ]
    if figure:
        from . import plotting

        paths += plotting.save(plotting.overview(run), out / "overview.png")
    return paths
