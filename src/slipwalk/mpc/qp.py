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
from typing import Any

import numpy as np

from . import constraints, costs
from .terms import Context, Inputs


@dataclass(frozen=True)
class RowBlock:
    """Rows ``start:stop`` of ``A`` are constraint block ``name``; row r is sample r."""

    name: str
    start: int
    stop: int


@dataclass(slots=True)
class QP:
    """H (n, n), g (n,), A (k, n), lb (k,), ub (k,); ``blocks`` name the rows of A."""

    H: np.ndarray
    g: np.ndarray
    A: np.ndarray
    lb: np.ndarray
    ub: np.ndarray
    blocks: tuple[RowBlock, ...]

    def excess(self, u: np.ndarray) -> np.ndarray:
        """(k,) by how much each row of ``lb <= A u <= ub`` is violated (<= 0: holds)."""
        Au = self.A @ u
        out = np.subtract(Au, self.ub)
        return np.maximum(out, np.subtract(self.lb, Au), out=out)

    def violations(self, u: np.ndarray, tol: float) -> list[tuple[str, int, float]]:
        """``(block, row within block, amount)`` for every row violated by more than tol."""
        excess = self.excess(u)
        out = []
        for b in self.blocks:
            for r in np.flatnonzero(excess[b.start : b.stop] > tol):
                out.append((b.name, int(r), float(excess[b.start + r])))
        return sorted(out, key=lambda v: -v[2])


def _column(bound: np.ndarray, e: np.ndarray) -> np.ndarray:
    """``bound`` (k,) or (k, B) shaped to broadcast against ``e`` (k,) or (k, B)."""
    return bound.reshape(bound.shape + (1,) * (e.ndim - bound.ndim))


def build(ctx: Context, x: Inputs) -> QP:
    """The QP of one tick, assembled from the terms (reference path).

    With batched inputs (see :class:`Inputs`) g, lb and ub get a trailing batch axis.
    """
    n = ctx.idx.n
    H = np.zeros((n, n))
    g: Any = 0.0  # (n,) or (n, B) once the first term is added
    for w, t in costs.terms(ctx, x):
        H += w * t.M.T @ t.M
        g = g + w * t.M.T @ t.e
    rows, lo, hi, names = [], [], [], []
    start = 0
    for b in constraints.blocks(ctx, x):
        e = b.expr.e
        rows.append(b.expr.M)
        lo.append(_column(b.lo, e) - e)
        hi.append(_column(b.hi, e) - e)
        stop = start + b.expr.M.shape[0]
        names.append(RowBlock(b.name, start, stop))
        start = stop
    return QP(H, g, np.vstack(rows), np.concatenate(lo), np.concatenate(hi), tuple(names))


@dataclass(frozen=True)
class ParametricQP:
    """The QP of one (phase, side) as a function of ``theta`` (p,).

    ``[g; lb; ub] = S @ theta + s0`` with S (n + 2k, p): one matrix-vector product per
    tick gives all the data that change; H (n, n) and A (k, n) are constant.
    """

    H: np.ndarray
    A: np.ndarray
    S: np.ndarray
    s0: np.ndarray
    blocks: tuple[RowBlock, ...]

    @classmethod
    def probe(cls, ctx: Context) -> ParametricQP:
        """Evaluate :func:`build` on the batch ``[0, e_1, ..., e_p]`` in one pass."""
        p = 12 + ctx.idx.N
        batch = build(ctx, Inputs.from_theta(np.hstack([np.zeros((p, 1)), np.eye(p)])))
        data = np.vstack([batch.g, batch.lb, batch.ub])  # (n + 2k, 1 + p)
        if not np.all(np.isfinite(data)):
            raise AssertionError("the parametric form needs finite bounds")
        s0 = data[:, 0].copy()
        S = data[:, 1:] - s0[:, None]
        for a in (batch.H, batch.A, S, s0):
            a.setflags(write=False)
        return cls(batch.H, batch.A, S, s0, batch.blocks)

    @property
    def n(self) -> int:
        return self.H.shape[0]

    def data(self, theta: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(g, lb, ub)`` for ``theta``; views into one fresh array."""
        n, k = self.n, self.A.shape[0]
        r = self.S @ theta + self.s0
        return r[:n], r[n : n + k], r[n + k :]

    def qp(self, theta: np.ndarray) -> QP:
        g, lb, ub = self.data(theta)
        return QP(self.H, g, self.A, lb, ub, self.blocks)
