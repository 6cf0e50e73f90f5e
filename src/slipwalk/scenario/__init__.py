"""Scenarios and the closed loop: scenario files, friction and command schedules, the
terrain, the closed-loop simulation on the LIPM, its metrics and its files.

Imports [`slipwalk.mpc`][slipwalk.mpc] and the bottom layer, nothing above.
"""

from .closed_loop import Run, Walker, simulate
from .definition import Push, Scenario
from .files import bundled, load, parse

__all__ = ["Push", "Run", "Scenario", "Walker", "bundled", "load", "parse", "simulate"]
