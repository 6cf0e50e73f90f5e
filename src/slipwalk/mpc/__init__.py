"""The model and the per-tick QP: the LIPM, the step timeline, the cost and constraint
terms, the QP (plain and parametric), the softened QP, the walking MPC itself, and the
capture bound of the LIPM (``capture``: the largest push any controller survives).

Imports only [`slipwalk.params`][slipwalk.params], [`slipwalk.errors`][slipwalk.errors] and
[`slipwalk.solvers`][slipwalk.solvers].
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
