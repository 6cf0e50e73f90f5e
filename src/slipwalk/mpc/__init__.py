"""The model and the per-tick QP: the LIPM, the step timeline, the cost and constraint
terms, the QP (plain and parametric), the softened QP, the walking MPC itself, and the
capture bound of the LIPM (``capture``: the largest push any controller survives).

A tick is one path through a module per stage, entered once each and in order:
``horizon`` (the layout of the horizon: the tick's key), ``friction`` (the friction under
it), ``rows`` (the yaws, the rows in their feet's frames), ``problem`` (the QP from the
tick's parameters), ``solve`` (the solve and its verification) and ``plan``; walking
straight is the turning walk with zero yaws (``controller``).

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
