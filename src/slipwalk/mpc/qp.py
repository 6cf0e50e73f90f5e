"""Assemble the QP ``min 1/2 u'Hu + g'u  s.t.  lb <= A u <= ub`` from terms.

Two paths give the same numbers:

* [`build`][slipwalk.mpc.qp.build] assembles from the cost and constraint terms for one tick (the
plain,
  readable reference);
* [`ParametricQP`][slipwalk.mpc.qp.ParametricQP] holds, for one (phase, side), the constant ``H``
and ``A`` and
  the matrices that map the tick's parameter vector ``theta``
  ([`Inputs.theta`][slipwalk.mpc.terms.Inputs.theta]) to ``g``, ``lb`` and ``ub``. The QP data are
  affine in ``theta``, so probing [`build`][slipwalk.mpc.qp.build] at ``theta = 0`` and at each unit
  vector recovers them exactly; the per-tick work is then three small matrix-vector products.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from . import constraints, costs
from .terms import Context, Inputs


@dataclass(frozen=True)
class RowBlock:
    """Rows ``start:stop`` of ``A`` are constraint block ``name``; row r is sample r.

    Its rows are zero outside the columns ``lo:hi`` (most blocks are about one axis:
    half the decision vector).
    """

    name: str
    start: int
    stop: int
    lo: int = 0
    hi: int | None = None


@dataclass(slots=True)
class QP:
    """H (n, n), g (n,), A (k, n), lb (k,), ub (k,); ``blocks`` name the rows of A."""

    H: np.ndarray
    g: np.ndarray
    A: np.ndarray
    lb: np.ndarray
    ub: np.ndarray
    blocks: tuple[RowBlock, ...]
    blockwise: bool = False  # A u one block at a time, each on its own columns

    def excess(self, u: np.ndarray) -> np.ndarray:
        """(k,) by how much each row of ``lb <= A u <= ub`` is violated (<= 0: holds)."""
        if self.blockwise:
            # about half the multiplications and half of A read, for a few calls more
            Au = np.empty(self.A.shape[0])
            for b in self.blocks:
                Au[b.start : b.stop] = self.A[b.start : b.stop, b.lo : b.hi] @ u[b.lo : b.hi]
        else:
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

    With batched inputs (see [`Inputs`][slipwalk.mpc.terms.Inputs]) g, lb and ub get a trailing
    batch axis.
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
        cols = np.flatnonzero(np.any(b.expr.M != 0, axis=0))
        c0, c1 = (int(cols[0]), int(cols[-1]) + 1) if cols.size else (0, 0)
        names.append(RowBlock(b.name, start, stop, c0, c1))
        start = stop
    return QP(H, g, np.vstack(rows), np.concatenate(lo), np.concatenate(hi), tuple(names))


SPLIT_ABOVE = 10_000  # entries of S[:, 12:] beyond which its non-zeros are kept apart
BLOCKWISE_ABOVE = 20_000  # entries of A beyond which the residual check goes block by block


@dataclass(frozen=True)
class ParametricQP:
    """The QP of one (phase, side) as a function of ``theta`` (p,).

    ``[g; lb; ub] = S @ theta + s0`` with S (n + 2k, p); H (n, n) and A (k, n) are
    constant. S is kept in two parts, because most of it is zero: the columns of the
    first ``head`` parameters (CoM, feet, command: dense) and, for the rest (one
    friction value per horizon sample, each entering a handful of bound rows), the
    non-zero entries only, so a tick costs one (n + 2k, head) product and one scatter.
    """

    H: np.ndarray
    A: np.ndarray
    S: np.ndarray  # (n + 2k, p) the whole map, for inspection and tests
    s0: np.ndarray
    blocks: tuple[RowBlock, ...]
    head: int  # parameters handled by the dense product
    S_head: np.ndarray  # (n + 2k, head)
    tail_rows: np.ndarray  # (t,) row of each non-zero of S[:, head:]
    tail_cols: np.ndarray  # (t,) its column, counted from ``head``
    tail_vals: np.ndarray  # (t,) its value

    @classmethod
    def probe(cls, ctx: Context) -> ParametricQP:
        """Evaluate [`build`][slipwalk.mpc.qp.build] on the batch ``[0, e_1, ..., e_p]`` in one
        pass (the plain reference; the controller's own is
        [`horizon.zero_qp`][slipwalk.mpc.horizon.zero_qp], from the oriented terms)."""
        p = 12 + ctx.idx.N
        batch = build(ctx, Inputs.from_theta(np.hstack([np.zeros((p, 1)), np.eye(p)])))
        data = np.vstack([batch.g, batch.lb, batch.ub])  # (n + 2k, 1 + p)
        return cls.of_data(batch.H, batch.A, data, batch.blocks)

    @classmethod
    def of_data(
        cls, H: np.ndarray, A: np.ndarray, data: np.ndarray, blocks: tuple[RowBlock, ...]
    ) -> ParametricQP:
        """The map from ``data`` (n + 2k, 1 + p): ``[g; lb; ub]`` at ``theta = 0`` and at each
        unit vector."""
        if not np.all(np.isfinite(data)):
            raise AssertionError("the parametric form needs finite bounds")
        p = data.shape[1] - 1
        s0 = data[:, 0].copy()
        S = data[:, 1:] - s0[:, None]
        head = 12
        rows, cols = np.nonzero(S[:, head:])
        # Dense when small (the scatter costs about what a product of 10^4 entries does)
        # or when a row depends on two tail parameters (the scatter would be wrong).
        if S.shape[0] * (p - head) < SPLIT_ABOVE or np.unique(rows).size != rows.size:
            head, rows, cols = p, rows[:0], cols[:0]
        S_head = np.ascontiguousarray(S[:, :head])
        vals = S[rows, head + cols]
        arrays = (H, A, S, s0, S_head, rows, cols, vals)
        for a in arrays:
            a.setflags(write=False)
        return cls(H, A, S, s0, blocks, head, S_head, rows, cols, vals)

    @property
    def n(self) -> int:
        """Number of decision variables."""
        return self.H.shape[0]

    def data(self, theta: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(g, lb, ub)`` for ``theta``; views into one fresh array."""
        n, k = self.n, self.A.shape[0]
        r = self.S_head @ theta[: self.head]
        r += self.s0
        if self.tail_rows.size:  # rows are distinct: a plain fancy add is exact
            r[self.tail_rows] += self.tail_vals * theta[self.head :][self.tail_cols]
        return r[:n], r[n : n + k], r[n + k :]

    def qp(self, theta: np.ndarray) -> QP:
        """The QP of the tick ``theta``."""
        g, lb, ub = self.data(theta)
        return QP(self.H, g, self.A, lb, ub, self.blocks, self.A.size > BLOCKWISE_ABOVE)
