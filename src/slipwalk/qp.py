"""Assemble the QP ``min 1/2 u'Hu + g'u  s.t.  lb <= A u <= ub`` from terms.

Two paths give the same numbers:

* :func:`build` assembles from the cost and constraint terms for one tick (the plain,
  readable reference);
* :class:`ParametricQP` holds, for one (phase, side), the constant ``H`` and ``A`` and
  the matrices that map the tick's parameter vector ``theta`` (:meth:`Inputs.theta`) to
  ``g``, ``lb`` and ``ub``. The QP data are affine in ``theta``, so probing
  :func:`build` at ``theta = 0`` and at each unit vector recovers them exactly; the
  per-tick work is then three small matrix-vector products.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import constraints, costs
from .terms import Context, Inputs


@dataclass(frozen=True)
class RowBlock:
    """Rows ``start:stop`` of ``A`` are constraint block ``name``; row r is sample r."""

    name: str
    start: int
    stop: int


@dataclass(frozen=True)
class QP:
    """H (n, n), g (n,), A (k, n), lb (k,), ub (k,); ``blocks`` name the rows of A."""

    H: np.ndarray
    g: np.ndarray
    A: np.ndarray
    lb: np.ndarray
    ub: np.ndarray
    blocks: tuple[RowBlock, ...]

    def violations(self, u: np.ndarray, tol: float) -> list[tuple[str, int, float]]:
        """``(block, row within block, amount)`` for every row violated by more than tol."""
        Au = self.A @ u
        excess = np.maximum(Au - self.ub, self.lb - Au)
        out = []
        for b in self.blocks:
            for r in np.flatnonzero(excess[b.start : b.stop] > tol):
                out.append((b.name, int(r), float(excess[b.start + r])))
        return sorted(out, key=lambda v: -v[2])

    def objective(self, u: np.ndarray) -> float:
        return float(0.5 * u @ self.H @ u + self.g @ u)


def build(ctx: Context, x: Inputs) -> QP:
    """The QP of one tick, assembled from the terms (reference path)."""
    n = ctx.idx.n
    H = np.zeros((n, n))
    g = np.zeros(n)
    for w, t in costs.terms(ctx, x):
        H += w * t.M.T @ t.M
        g += w * t.M.T @ t.e
    rows, lo, hi, names = [], [], [], []
    start = 0
    for b in constraints.blocks(ctx, x):
        rows.append(b.expr.M)
        lo.append(b.lo - b.expr.e)
        hi.append(b.hi - b.expr.e)
        stop = start + b.expr.M.shape[0]
        names.append(RowBlock(b.name, start, stop))
        start = stop
    return QP(H, g, np.vstack(rows), np.concatenate(lo), np.concatenate(hi), tuple(names))


@dataclass(frozen=True)
class ParametricQP:
    """The QP of one (phase, side) as a function of ``theta``.

    ``g = G @ theta + g0``, ``lb = L @ theta + l0``, ``ub = U @ theta + u0``;
    G (n, p), L and U (k, p).
    """

    H: np.ndarray
    A: np.ndarray
    G: np.ndarray
    g0: np.ndarray
    L: np.ndarray
    l0: np.ndarray
    U: np.ndarray
    u0: np.ndarray
    blocks: tuple[RowBlock, ...]

    @classmethod
    def probe(cls, ctx: Context) -> ParametricQP:
        N = ctx.idx.N
        p = 12 + N
        base = build(ctx, Inputs.from_theta(np.zeros(p)))
        if not (np.all(np.isfinite(base.lb)) and np.all(np.isfinite(base.ub))):
            raise AssertionError("parametric form needs finite bounds")
        G = np.empty((base.g.size, p))
        L = np.empty((base.lb.size, p))
        U = np.empty((base.ub.size, p))
        for j in range(p):
            e = np.zeros(p)
            e[j] = 1.0
            qj = build(ctx, Inputs.from_theta(e))
            G[:, j] = qj.g - base.g
            L[:, j] = qj.lb - base.lb
            U[:, j] = qj.ub - base.ub
        arrays = [base.H, base.A, G, base.g, L, base.lb, U, base.ub]
        for a in arrays:
            a.setflags(write=False)
        return cls(*arrays, blocks=base.blocks)

    def qp(self, theta: np.ndarray) -> QP:
        return QP(
            self.H,
            self.G @ theta + self.g0,
            self.A,
            self.L @ theta + self.l0,
            self.U @ theta + self.u0,
            self.blocks,
        )
