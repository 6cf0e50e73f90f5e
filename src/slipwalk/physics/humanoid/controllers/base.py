"""What a humanoid walk asks of its whole-body controller, whichever its level.

The walk loop ([`slipwalk.physics.humanoid.walk`][slipwalk.physics.humanoid.walk]) owns the physics, the
measurements and the MPC; a controller turns the control-rate references and the
measurements into the actuators' commands, one tick at a time.
"""

from __future__ import annotations

from typing import Any, ClassVar, Protocol

import numpy as np

from ..measure import Recorder


class WholeBodyController(Protocol):
    """One walk's whole-body controller.

    Attributes:
        actuators: the MuJoCo actuators it commands (``build_model``'s ``actuators``).
        com: (3,) [m] the CoM it commanded at the last tick (the plan's plus feedback).
        zmp: (2,) [m] the ZMP it aimed at at the last tick (the DCM law's).
        solve_time: [s] its solver's time at the last tick (the IK's or the QP's).
        fallbacks: ticks solved by a fallback (the torque QP's weighted contacts).
    """

    actuators: ClassVar[str]
    com: np.ndarray
    zmp: np.ndarray
    solve_time: float
    fallbacks: int

    def start(self, data: Any, rec: Recorder) -> None:
        """Pose the robot at the pattern's first references, soles flat on the floor
        (``data.qpos``, ``data.ctrl``); ``rec`` measures the walk."""

    def begin(self) -> None:
        """The walk starts after the settling ticks (counters reset)."""

    def step(self, i: int, data: Any) -> None:
        """Tick ``i``'s commands into ``data.ctrl`` (``data`` after ``mj_step1``)."""


__all__ = ["WholeBodyController"]
