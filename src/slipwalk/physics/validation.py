"""Validation runs: plan, replay in MuJoCo, write the measurements."""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any

from .._version import __version__
from ..output import write_csv, write_json
from ..scenario.closed_loop import simulate
from ..scenario.files import Scenario, load
from .replay import STEP_COLUMNS, Replay, ReplayParams, check_mu, replay


def friction_blind(scenario: Scenario) -> Scenario:
    """The same MPC with the friction terms off: delta = 0, no friction constraints
    (Herdt et al. 2010)."""
    p = scenario.params
    return dataclasses.replace(
        scenario,
        name=f"{scenario.name}-friction-blind",
        params=dataclasses.replace(
            p, weights=dataclasses.replace(p.weights, delta=0.0), friction_constraints=False
        ),
    )


def validate(
    scenario: Scenario | str,
    ground_mu: float | None = None,
    solver: str = "daqp",
    params: ReplayParams | None = None,
) -> Replay:
    """Plan ``scenario`` in closed loop and replay it on a floor of friction ``ground_mu``
    (None: the scenario's own ground, ``friction.ground`` or else ``friction.schedule``)."""
    s = load(scenario) if isinstance(scenario, (str, Path)) else scenario
    if ground_mu is not None:
        check_mu(ground_mu)
    return replay(simulate(s, solver=solver), ground_mu, params)


def report(rep: Replay) -> dict[str, Any]:
    """What ``validation.json`` holds: the scenario, the replay settings, the summary."""
    return {
        "slipwalk_version": __version__,
        "scenario": rep.run.scenario.to_dict(),
        "replay": dataclasses.asdict(rep.params),
        "summary": rep.summary(),
        "units": "slip, displacement, cop_margin, com error [m]; ratios [-]; loads [weights]",
    }


def write_validation(rep: Replay, out: str | Path) -> list[Path]:
    """``steps.csv`` (one row per foot contact), ``replay.csv`` (per control sample) and
    ``validation.json`` into the existing folder ``out`` (the figure is the caller's)."""
    out = Path(out)
    return [
        write_csv(out / "steps.csv", rep.steps, STEP_COLUMNS),
        write_csv(out / "replay.csv", rep.sample_columns()),
        write_json(out / "validation.json", report(rep)),
    ]


__all__ = ["friction_blind", "report", "validate", "write_validation"]
