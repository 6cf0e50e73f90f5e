"""The model and the per-tick QP: the LIPM, the step timeline, the cost and constraint
terms, the QP (plain and parametric), the softened QP, and the walking MPC itself.

Imports only :mod:`slipwalk.params`, :mod:`slipwalk.errors` and :mod:`slipwalk.solvers`.
"""

from .controller import WalkingMPC
from .gait import Side, SupportState, initial_support
from .lipm import transition
from .plan import Plan, Violation

__all__ = [
    "Plan",
    "Side",
    "SupportState",
    "Violation",
    "WalkingMPC",
    "initial_support",
    "transition",
]
