"""slipwalk: walking patterns for biped robots that do not slip.

A linear MPC on the Linear Inverted Pendulum (Herdt et al. 2010) with the friction
terms and constraints of Khadiv et al. 2017: CoM jerk and footsteps over a preview
horizon, velocity tracking against ZMP centring against required friction.

The layers, each importing only those below it::

    cli                      thin subcommands
    paper, tools             the paper's reproduction; bench and stress
    plotting                 the only matplotlib user
    physics                  control-rate references, MuJoCo replay
    scenario                 scenario files, schedules, terrain, the closed loop, metrics
    mpc                      LIPM, step timeline, cost and constraint terms, QP, WalkingMPC
    solvers                  one module per QP backend
    params, errors, output   parameters, the exception tree, safe file writing
"""

from ._version import __version__
from .errors import (
    OutputError,
    ParameterError,
    ScenarioError,
    SlipwalkError,
    SlipwalkWarning,
    SolveError,
    SolverNotFoundError,
)
from .mpc import Plan, Side, SupportState, Violation, WalkingMPC, initial_support, transition
from .params import FrictionCone, GaitParams, MPCParams, RobotParams, Weights
from .scenario import Push, Run, Scenario, bundled, load, simulate

__all__ = [
    "FrictionCone", "GaitParams", "MPCParams", "OutputError", "ParameterError", "Plan", "Push",
    "RobotParams", "Run", "Scenario", "ScenarioError", "Side", "SlipwalkError",
    "SlipwalkWarning", "SolveError", "SolverNotFoundError", "SupportState", "Violation", "WalkingMPC", "Weights", "__version__",
    "bundled", "initial_support", "load", "simulate", "transition",
]  # fmt: skip
