"""Torque-level whole-body control: one inverse-dynamics QP per control tick, contact
forces at the soles' corners in linearised friction cones, MuJoCo's own dynamics, DAQP.

``reference`` (what one tick asks), ``dynamics`` (M, h, Jacobians read from MuJoCo),
``contact`` (corners, cones, contact switching), ``tasks`` (least-squares rows), ``qp``
(the assembly), ``controller`` (the tick: feedback, assembly, solve, torques). The door
is [`TorqueController`][slipwalk.physics.humanoid.wbc.TorqueController] with [`TorqueParams`][slipwalk.physics.humanoid.wbc.TorqueParams] and [`TickReference`][slipwalk.physics.humanoid.wbc.TickReference].
"""

from .controller import TorqueController, TorqueParams
from .reference import PatternReferences, SoleReference, TickReference

__all__ = [
    "PatternReferences",
    "SoleReference",
    "TickReference",
    "TorqueController",
    "TorqueParams",
]
