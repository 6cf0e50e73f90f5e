"""Validation runs: plan, replay in MuJoCo, write the measurements."""

from __future__ import annotations

import dataclasses
import warnings
from pathlib import Path
from typing import Any

import numpy as np

from .._version import __version__
from ..errors import SlipwalkWarning
from ..output import write_csv, write_json
from ..params import RobotParams
from ..scenario.files import Scenario, load
from ..scenario.limits import before_walking
from ..scenario.ranges import STEP_LIMITS
from ..scenario.shortfall import warning as shortfall_warning
from .estimate import summary as estimate_summary
from .replay import STEP_COLUMNS, Replay, check_mu, contacts, replay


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


def with_robot(scenario: Scenario, model: str) -> Scenario:
    """``scenario`` planned for the robot ``model``: its mass, CoM height and sole size,
    and its legs' step limits ([`STEP_LIMITS`][slipwalk.scenario.ranges]); a scenario
    already written for that model keeps its own numbers. Step limits it replaces are
    said in one [`SlipwalkWarning`][slipwalk.errors.SlipwalkWarning], old and new.

    The gait's timing and the command stay: what goes beyond what ``model`` is tested to
    walk ([`untested`][slipwalk.scenario.ranges.untested]) is said before it walks."""
    p = scenario.params
    if p.robot.model == model:
        return scenario
    reach: dict[str, Any] = STEP_LIMITS.get(model, {})
    changed = [
        f"gait.{k} {getattr(p.gait, k):g} -> {v:g} m"
        for k, v in reach.items()
        if getattr(p.gait, k) != v
    ]
    if changed:
        warnings.warn(
            f"{', '.join(changed)}: the scenario's step limits replaced by those of {model} "
            f'(to keep its own, write [robot] model = "{model}" in it)',
            SlipwalkWarning,
            stacklevel=2,
        )
    gait = dataclasses.replace(p.gait, **reach)
    return dataclasses.replace(
        scenario, params=dataclasses.replace(p, robot=RobotParams.of_model(model), gait=gait)
    )


def validate(
    scenario: Scenario | str,
    ground_mu: float | None = None,
    solver: str = "daqp",
    params: Any = None,
    robot: str | None = None,
    frame: Any = None,
    progress: bool | None = None,
    controller: str | None = None,
) -> Replay:
    """Walk ``scenario`` in MuJoCo on a floor of friction ``ground_mu`` (None: the
    scenario's own ground, ``friction.ground`` or else ``friction.schedule``), the MPC
    re-planning every sample from the measured state
    ([`.loop.PlanningLoop`][slipwalk.physics.loop.PlanningLoop]).

    With a robot (``robot``, or the scenario's ``[robot] model``) the MPC plans for that
    robot and it walks ([`slipwalk.physics.humanoid.walk`][slipwalk.physics.humanoid.walk];
    ``params`` a ``HumanoidParams``, ``frame`` a video recorder, ``controller`` ``"torque"``
    or ``"position"``, default the scenario's ``[robot] controller``); otherwise the
    point-mass biped walks ([`.replay.replay`][slipwalk.physics.replay.replay], ``params`` a
    [`ReplayParams`][slipwalk.physics.replay.ReplayParams]). What no controller can give
    the robot ([`before_walking`][slipwalk.scenario.limits.before_walking]: a gait or command
    beyond what the robot is tested to walk, a push beyond its capture bound, a plan that
    degrades on the LIPM alone, no lateral margin) is said
    first, each in one [`SlipwalkWarning`][slipwalk.errors.SlipwalkWarning].
    """
    s = load(scenario) if isinstance(scenario, (str, Path)) else scenario
    if ground_mu is not None:
        check_mu(ground_mu)
    if robot:
        s = with_robot(s, robot)
    say_before_walking(before_walking(s))  # the user's choice, said first
    if s.params.robot.model:
        from .humanoid import walk

        return walk(s, None, ground_mu, params, frame, progress, solver, controller)
    return replay(s, ground_mu, params, solver)


def say_before_walking(lines: list[str]) -> None:
    """Warn of each of ``lines`` ([`before_walking`][slipwalk.scenario.limits.before_walking]),
    as ``validate`` does."""
    for line in lines:
        warnings.warn(f"before walking: {line}", SlipwalkWarning, stacklevel=3)


def after_walking(rep: Replay, solver: str = "daqp") -> list[str]:
    """What ``slipwalk validate`` warns of once ``rep`` is walked, one line each: the
    command it falls short of ([`shortfall.warning`][slipwalk.scenario.shortfall.warning]),
    a steady force ratio at the floor's mu (`reached_mu`)."""
    lines = [shortfall_warning(rep.run, solver), reached_mu(worst_contact(rep))]
    return [line for line in lines if line]


def report(rep: Replay) -> dict[str, Any]:
    """What ``validation.json`` holds: the scenario, the replay settings, the summary,
    and with ``[friction] estimate = "online"`` the estimator's (``estimation``:
    [`summary`][slipwalk.physics.estimate.summary])."""
    out = {
        "slipwalk_version": __version__,
        "scenario": rep.run.scenario.to_dict(),
        "replay": dataclasses.asdict(rep.params),
        "summary": rep.summary(),
        "worst_contact": worst_contact(rep),
        "worst_transient": rep.worst_transient(),
        "units": "slip, displacement, cop_margin, com and dcm error [m]; ratios [-]; "
        "loads [weights]; tilt [rad]; times [s]",
    }
    estimate = getattr(rep, "estimate", None)
    if estimate is not None:
        out["estimation"] = estimate_summary(estimate, rep, contacts(rep.run))
    return out


def write_validation(rep: Replay, out: str | Path) -> list[Path]:
    """``steps.csv`` (one row per foot contact), ``replay.csv`` (per control sample) and
    ``validation.json`` into the existing folder ``out`` (the figure is the caller's)."""
    out = Path(out)
    return [
        write_csv(out / "steps.csv", rep.steps, STEP_COLUMNS),
        write_csv(out / "replay.csv", rep.sample_columns()),
        write_json(out / "validation.json", report(rep)),
    ]


def worst_contact(rep: Replay) -> dict[str, Any]:
    """The stance contact whose force ratio came closest to (or beyond) the floor's
    friction under that sole, and the instant it did: index, side, t_on [s], t [s], ratio
    ``|f_t|/f_n`` then, mu (the floor's friction under that sole then), usage = ratio / mu
    (the contact's ``max_usage``); every value None when no contact carried a load."""
    st = rep.steps
    usage = np.where(np.isnan(st["max_usage"]), -np.inf, st["max_usage"])
    k = int(np.argmax(usage))
    if not np.isfinite(usage[k]):
        return dict.fromkeys(("index", "side", "t_on", "t", "ratio", "mu", "usage"))
    side, t_on, t_off = str(st["side"][k]), float(st["t_on"][k]), float(st["t_off"][k])
    start = t_on + (rep.params.impact_window if st["index"][k] > 0 else 0.0)
    window = (rep.t >= start - 1e-9) & (rep.t <= t_off + 1e-9)
    window &= ~rep.transients()
    ratio, mu = rep.ratio(side), rep.mu_feet[side]
    u = np.where(window & ~np.isnan(ratio), ratio / mu, -np.inf)
    i = int(np.argmax(u))
    return {
        "index": int(st["index"][k]),
        "side": side,
        "t_on": t_on,
        "t": float(rep.t[i]),
        "ratio": float(ratio[i]),
        "mu": float(mu[i]),
        "usage": float(u[i]),
    }


REACHED = 0.99  # [-] of the floor's mu: a sole at its friction slides


def reached_mu(worst: dict[str, Any]) -> str:
    """What to warn of when a sole's steady force ratio (`worst_contact`) reached
    `REACHED` of the floor's friction; "" if none did. A touch-down or a lift-off at mu
    (`Replay.worst_transient`) is said in the summary line, not warned of: a landing sole skids
    a few micrometres on every floor (``talos-s2``'s, at 0.07, on 5 % of the weight)."""
    if worst["index"] is None or worst["usage"] < REACHED:
        return ""
    return (
        "the measured force ratio reached the floor's friction (its sole slides): "
        f"contact {worst['index']} ({worst['side']} foot) at {worst['t']:.3f} s, ratio "
        f"{worst['ratio']:.3f} on mu {worst['mu']:g}"
    )


__all__ = [
    "REACHED",
    "after_walking",
    "friction_blind",
    "reached_mu",
    "report",
    "say_before_walking",
    "validate",
    "with_robot",
    "worst_contact",
    "write_validation",
]
