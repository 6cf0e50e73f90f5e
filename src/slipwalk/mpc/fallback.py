"""The last resort: a plan that stops on the current feet, defined for any finite input.

Used only when even the softened QP fails (the solver returns no verified optimum of a
problem that is feasible by construction). No solver is involved: the swing foot goes
back where it was and the feet then alternate in place, so every reach constraint holds
(the reverse of a step that was inside its box is inside the other side's box); the
jerks are the least-squares answer to "ZMP on the centre of each sample's support, CoM
velocity to zero", a fixed full-rank linear system. The plan is flagged ``fallback``
with every hard row it violates. The turning path, whose QP lives in the stance foot's
frame, uses [`unconstrained`][slipwalk.mpc.fallback.unconstrained] instead.
"""

from __future__ import annotations

import numpy as np

from .terms import Context

ZMP_WEIGHT = 1.0  # [1/m^2] ZMP on the support centre
VELOCITY_WEIGHT = 1.0  # [s^2/m^2] CoM velocity to rest
JERK_WEIGHT = 1e-3  # [s^6/m^2] full rank, and accelerations of a few m/s^2, not 10


def stop_in_place(ctx: Context, theta: np.ndarray) -> np.ndarray:
    """The decision vector of the plan that stops on the current feet.

    Args:
        ctx: the tick's (phase, side) context.
        theta: (12 + N,) the tick's parameter vector
            ([`terms.Inputs.theta`][slipwalk.mpc.terms.Inputs.theta]).

    Returns:
        (n,) ``[J_x, F_x, J_y, F_y]``, finite for every finite ``theta`` (zero jerks
        where the least squares would overflow).
    """
    idx, p, L = ctx.idx, ctx.pred, ctx.layout
    com, stance, previous = theta[:6].reshape(2, 3), theta[6:8], theta[8:10]
    u = np.zeros(idx.n)
    # planned footsteps: previous, stance, previous, ... (in place, sides alternating)
    feet = np.array([previous if j % 2 == 0 else stance for j in range(idx.m)])
    lhs = np.vstack(
        [
            np.sqrt(ZMP_WEIGHT) * p.zu,
            np.sqrt(VELOCITY_WEIGHT) * p.vu,
            np.sqrt(JERK_WEIGHT) * np.eye(idx.N),
        ]
    )
    for axis in (0, 1):
        centre = L.weights @ np.concatenate([[previous[axis], stance[axis]], feet[:, axis]])
        rhs = np.concatenate(
            [
                np.sqrt(ZMP_WEIGHT) * (centre - p.zs @ com[axis]),
                -np.sqrt(VELOCITY_WEIGHT) * (p.vs @ com[axis]),
                np.zeros(idx.N),
            ]
        )
        with np.errstate(all="ignore"):
            jerk = np.linalg.lstsq(lhs, rhs, rcond=None)[0] if np.all(np.isfinite(rhs)) else None
        if jerk is not None and np.all(np.isfinite(jerk)):
            u[idx.jerk(axis)] = jerk
        u[idx.foot(axis)] = feet[:, axis]
    return u


def unconstrained(H: np.ndarray, g: np.ndarray) -> np.ndarray:
    """The minimiser of a QP's cost with no constraint, ``-H^-1 g`` (H is positive
    definite by its regularisers): the last resort of the oriented (turning) path, whose
    QP is in the stance foot's frame and may have the footsteps fixed.

    Args:
        H: (n, n) the QP's Hessian. g: (n,) its gradient.

    Returns:
        (n,) finite for every finite ``g`` (zeros where the solve would overflow).
    """
    with np.errstate(all="ignore"):
        try:
            x = np.linalg.solve(H, -g)
        except np.linalg.LinAlgError:
            x = np.zeros(len(g))
    return x if np.all(np.isfinite(x)) else np.zeros(len(g))


__all__ = ["stop_in_place", "unconstrained"]
