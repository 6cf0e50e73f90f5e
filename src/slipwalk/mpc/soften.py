"""The softened QP: slack on the ZMP, friction and terminal rows (an exact L1 penalty)."""

from __future__ import annotations

import numpy as np

from .qp import QP, RowBlock

SOFT_BLOCKS = ("zmp_", "friction", "terminal")
SLACK_PENALTY = 1e5  # [1/m, s^2/m] exact-penalty weight: 30 times the largest multiplier seen
# Keeps the softened Hessian positive definite. Its size does not touch exactness (the
# gradient of rho/2 s^2 vanishes at s = 0), but 1e-8 made the slack block so
# ill-conditioned that DAQP failed on most softened QPs (exit code 4, garbage slacks).
SLACK_REGULARISER = 1e-2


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
