"""Friction estimation in a closed loop: the estimator a
[`Walker`][slipwalk.scenario.closed_loop.Walker] plans with, ``adapt_delta``'s second
controller, and the LIPM's slip model.

The LIPM has no contacts to measure, so [`simulate`][slipwalk.scenario.closed_loop.simulate]
with ``[friction] estimate = "online"`` gives the estimator what the soles of a robot on a
Coulomb floor would read (the slip model,
[`lipm_readings`][slipwalk.scenario.estimated.lipm_readings]): at the end of every sample the
force the plan asks of the floor, ``m (c''_x, c''_y, g)``, on the sample's stance sole (both
soles in double support, each at that ratio), against the real floor under it (``ground`` and
every patch, ``ground_patch`` included); within the cone it holds, beyond it it slides and
reads the force saturated on the cone
([`slipwalk.estimation.coulomb`][slipwalk.estimation.coulomb]). The CoM follows the plan
regardless (the LIPM has no slip dynamics): the model tells the estimator, and
``ground_exceeded`` counts, where a real robot would have slid. The readings at a sample's
end reach the estimator after the plan made at that instant, as a robot's do (a slide that
begins then is detected readings later): the first plan on a floor that changes there is
made on the old belief.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..estimation import FrictionEstimator, SoleReading, coulomb
from ..mpc.controller import WalkingMPC
from ..params import GRAVITY
from .definition import Scenario


def estimator_of(scenario: Scenario, mass: float | None = None) -> FrictionEstimator | None:
    """The estimator of a walk of ``scenario`` (None unless ``estimate = "online"``);
    ``mass`` [kg] the walking robot's (default: the scenario's)."""
    if not scenario.estimation.online:
        return None
    robot = scenario.params.robot
    return FrictionEstimator(
        scenario.estimation.params, robot.half_foot, robot.mass if mass is None else mass
    )


def adapted_mpc(
    scenario: Scenario, solver: str, on_infeasible: str = "soften"
) -> WalkingMPC | None:
    """The controller with ``delta = adapt_delta`` (planned with while the estimate is
    uncertain), or None without ``adapt_delta``; ``solver`` and ``on_infeasible`` as the
    loop's own controller's."""
    e = scenario.estimation
    if not (e.online and e.adapt_delta):
        return None
    p = scenario.params
    return WalkingMPC(
        dataclasses.replace(p, weights=dataclasses.replace(p.weights, delta=e.adapt_delta)),
        solver,
        on_infeasible,
    )


def lipm_readings(
    scenario: Scenario,
    feet: dict[str, np.ndarray],
    acceleration: np.ndarray,
    t: float,
) -> dict[str, SoleReading]:
    """The slip model's readings at the end of a sample at ``t`` [s]: each standing sole
    ``feet[name]`` (2,) [m] asked for ``m (c''_x, c''_y, g)`` (``acceleration`` (2,)
    [m/s^2]) on the real floor under it (see the module's docstring)."""
    robot = scenario.params.robot
    half, mass = robot.half_foot, robot.mass
    ground = scenario.real_ground.at(t)  # as ``ground_exceeded`` reads it
    terrain = scenario.real_terrain
    demand = mass * np.array([acceleration[0], acceleration[1], GRAVITY])
    slide = 2.0 * scenario.estimation.params.slip_speed
    out = {}
    for name, centre in feet.items():
        mu = terrain.foot(centre, half, ground) if terrain else ground
        out[name] = coulomb(demand, mu, centre, slide)
    return out


def repeat(params) -> int:
    """Readings per sample the slip model hands the estimator: enough for its rule to
    decide (``max(slip_ticks, hold_ticks)``), as a sensor at the control rate would."""
    return max(params.slip_ticks, params.hold_ticks)


__all__ = ["adapted_mpc", "estimator_of", "lipm_readings", "repeat"]
