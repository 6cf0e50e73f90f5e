"""A humanoid walk's whole-body controllers: one interface
([`WholeBodyController`][slipwalk.physics.humanoid.controllers.base.WholeBodyController]), two implementations, chosen by ``[robot]
controller``: ``"torque"`` ([`TorqueControl`][slipwalk.physics.humanoid.controllers.torque.TorqueControl], an inverse-dynamics QP per
tick, contact forces in the floor's friction cones, motors) and ``"position"``
([`PositionControl`][slipwalk.physics.humanoid.controllers.position.PositionControl], DCM feedback and whole-body IK, position servos).
"""

from .base import WholeBodyController
from .position import PositionControl
from .torque import TorqueControl

CONTROL: dict[str, type[PositionControl] | type[TorqueControl]] = {
    "torque": TorqueControl,
    "position": PositionControl,
}

__all__ = ["CONTROL", "PositionControl", "TorqueControl", "WholeBodyController"]
