"""slipwalk: walking patterns for biped robots that do not slip.

A linear MPC on the Linear Inverted Pendulum (Herdt et al. 2010) with the friction
terms and constraints of Khadiv et al. 2017: CoM jerk and footsteps over a preview
horizon, velocity tracking against ZMP centring against required friction.
"""

from importlib.metadata import PackageNotFoundError, version

from .errors import ParameterError, ScenarioError, SlipwalkError, SolveError, SolverNotFoundError
from .gait import Side, SupportState
from .mpc import Plan, WalkingMPC
from .params import FrictionCone, GaitParams, MPCParams, RobotParams, Weights
from .scenario import Scenario, load
from .simulation import Run, simulate

try:
    __version__ = version("slipwalk")
except PackageNotFoundError:  # running from a source tree
    __version__ = "0+unknown"

__all__ = [
    "FrictionCone", "GaitParams", "MPCParams", "ParameterError", "Plan", "RobotParams", "Run",
    "Scenario", "ScenarioError", "Side", "SlipwalkError", "SolveError", "SolverNotFoundError",
    "SupportState", "WalkingMPC", "Weights", "load", "simulate", "__version__",
]  # fmt: skip
