"""The softened QP: slack on the ZMP, friction and terminal rows (an exact L1 penalty)."""

from __future__ import annotations

import numpy as np

from ..params import Weights
from .qp import QP, RowBlock

SOFT_BLOCKS = ("zmp_", "friction", "terminal")
# [1/m, s^2/m] exact-penalty weights, each about 30 times the largest Lagrange multiplier
# seen on feasible ticks of its kind of cost (3.9e3 with ZMP-centring or CoM-ZMP terms,
# 342 with velocity tracking alone). The penalty must stay above the multipliers (then
# a feasible hard QP's solution is the softened one's), but not far above them: the
# softened QP's multipliers are of the penalty's size, and with velocity tracking alone
# the footsteps have no curvature but their 1e-6 regulariser (a nearly-LP QP), so a dual
# active-set solver recovers them from multipliers of 1e5 through an inverse curvature
# of 1e6; DAQP then returned, about once in 57 000 such softened QPs, a point that
# violates s >= 0 by up to 0.2 as "optimal" (stress episode 9095 of seed 7, and 21
# more in 10^5 episodes, every one with velocity tracking alone). 1e4 there: see
# docs/guide/stress.md, "Why episode 9095 ...".
SLACK_PENALTY = 1e5
NEARLY_LP_PENALTY = 1e4
# Keeps the softened Hessian positive definite; its size does not touch exactness (the
# gradient of reg/2 s^2 vanishes at s = 0, and above 0 it only adds to the penalty).
# At 1e-8 DAQP failed on most softened QPs; 1 gives fewer inaccurate answers than 1e-2.
SLACK_REGULARISER = 1.0  # [1/m^2, s^4/m^2]


def penalty_for(weights: Weights) -> float:
    """The slack penalty for a cost: `NEARLY_LP_PENALTY` when nothing but the
    regulariser gives the footsteps curvature (``gamma = delta = 0``), else
    `SLACK_PENALTY`."""
    return NEARLY_LP_PENALTY if weights.gamma == 0 and weights.delta == 0 else SLACK_PENALTY


def attempts(penalty: float) -> tuple[float, float]:
    """The penalties the softened re-solve tries in turn: ``penalty``, then a tenth of it
    (its multipliers, and so its round-off, ten times smaller). The exported C core tries
    the same two (``sw_data.h``)."""
    return penalty, penalty / 10


def soften(qp: QP, penalty: float = SLACK_PENALTY) -> QP:
    """``qp`` with a slack ``s >= 0`` on every ZMP, friction and terminal row.

    Variables ``[u (n); s (ks)]``; rows ``A_i u - s_i <= ub_i`` and ``A_i u + s_i >= lb_i``;
    cost ``+ penalty * sum(s) + SLACK_REGULARISER/2 ||s||^2``: an exact penalty, so
    whenever the hard QP is feasible its solution is the softened one's (as long as the
    penalty is above the multipliers; see [`penalty_for`][slipwalk.mpc.soften.penalty_for]).
    """
    n = qp.H.shape[0]
    soft = np.zeros(qp.A.shape[0], dtype=bool)
    for b in qp.blocks:
        if b.name.startswith(SOFT_BLOCKS):
            soft[b.start : b.stop] = True
    ks = int(soft.sum())
    As, hard = qp.A[soft], ~soft
    Is = np.eye(ks)
    H = np.block([[qp.H, np.zeros((n, ks))], [np.zeros((ks, n)), SLACK_REGULARISER * Is]])
    g = np.concatenate([qp.g, np.full(ks, penalty)])
    inf = np.full(ks, np.inf)
    A = np.vstack(
        [
            np.hstack([qp.A[hard], np.zeros((int(hard.sum()), ks))]),
            np.hstack([As, -Is]),
            np.hstack([As, Is]),
            np.hstack([np.zeros((ks, n)), Is]),
        ]
    )
    lb = np.concatenate([qp.lb[hard], -inf, qp.lb[soft], np.zeros(ks)])
    ub = np.concatenate([qp.ub[hard], qp.ub[soft], inf, inf])
    blocks = []
    start = 0
    for b in qp.blocks:
        if not b.name.startswith(SOFT_BLOCKS):
            blocks.append(RowBlock(b.name, start, start + b.stop - b.start))
            start += b.stop - b.start
    blocks.append(RowBlock("softened", start, A.shape[0]))
    return QP(H, g, A, lb, ub, tuple(blocks))
