"""The softened QP: slack on the ZMP, friction and terminal rows (an exact L1 penalty)."""

from __future__ import annotations

import numpy as np

from .qp import QP, RowBlock

SOFT_BLOCKS = ("zmp_", "friction", "terminal")
SLACK_PENALTY = 1e5  # [1/m, s^2/m] exact-penalty weight: 25 times the largest multiplier seen
# Keeps the softened Hessian positive definite; its size does not touch exactness (the
# gradient of reg/2 s^2 vanishes at s = 0, and above 0 it only adds to the penalty).
# It sets the scale of the numbers a dual active-set solver works with: DAQP starts
# from the unconstrained minimiser, where every slack is -SLACK_PENALTY/reg, and reaches
# s = 0 by cancellation. At 1e-8 DAQP failed on most softened QPs; at 1e-2 (slacks at
# -1e7 m) it still returned, once in 120 000 softened QPs of seed 7, a point violating
# s >= 0 by 2e-4 with a cost below the true optimum (stress episode 9095: beta-only
# weights, whose footsteps have only the 1e-6 regulariser as curvature and carry
# multipliers of 3e5). At 1 no softened QP of those 120 276 fails, the largest residual
# is 5e-10, and 138 solutions are more accurate (docs/guide/stress.md, "Root cause").
SLACK_REGULARISER = 1.0  # [1/m^2, s^4/m^2]


def soften(qp: QP) -> QP:
    """``qp`` with a slack ``s >= 0`` on every ZMP, friction and terminal row.

    Variables ``[u (n); s (ks)]``; rows ``A_i u - s_i <= ub_i`` and ``A_i u + s_i >= lb_i``;
    cost ``+ SLACK_PENALTY * sum(s)``: an exact penalty, so whenever the hard QP is
    feasible its solution is the softened one's (penalty above the multipliers).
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
    g = np.concatenate([qp.g, np.full(ks, SLACK_PENALTY)])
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
