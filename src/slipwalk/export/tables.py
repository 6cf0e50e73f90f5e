"""What the C core needs, read from the Python controller's own prepared QPs.

One source of truth: for every (phase, side) the hard QP is
[`WalkingMPC.parametric`][slipwalk.mpc.controller.WalkingMPC.parametric]'s (``H``, ``A`` and the
affine map ``[g; lb; ub] = S theta + s0``); the softened QP is
[`soften`][slipwalk.mpc.soften.soften] applied to it, read back as constant ``H``, ``A`` and a
gather of the hard vectors (probed, then checked); the last resort is
[`stop_in_place`][slipwalk.mpc.fallback.stop_in_place], linear in ``theta`` (probed at the unit
vectors, then checked). Nothing here re-derives the maths.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ExportError, ParameterError
from ..mpc import WalkingMPC, transition
from ..mpc.controller import VERIFY_TOL
from ..mpc.fallback import stop_in_place
from ..mpc.gait import Side
from ..mpc.qp import QP, ParametricQP
from ..mpc.soften import attempts, penalty_for, soften
from ..params import MPCParams
from ..solvers.daqp_backend import PRIMAL_TOL

SIDES = (Side.RIGHT, Side.LEFT)  # the C side index: 0 right, 1 left


@dataclass(frozen=True)
class Sparse:
    """A matrix in compressed rows: ``shape``, ``ptr`` (rows + 1,), ``col`` and ``val``
    (nnz,)."""

    shape: tuple[int, int]
    ptr: np.ndarray
    col: np.ndarray
    val: np.ndarray

    @classmethod
    def of(cls, dense: np.ndarray) -> Sparse:
        rows, cols = np.nonzero(dense)  # row-major order
        ptr = np.searchsorted(rows, np.arange(dense.shape[0] + 1)).astype(np.int64)
        return cls(dense.shape, ptr, cols.astype(np.int64), dense[rows, cols].astype(float))

    def dense(self) -> np.ndarray:
        out = np.zeros(self.shape)
        rows = np.repeat(np.arange(self.shape[0]), np.diff(self.ptr))
        out[rows, self.col] = self.val
        return out


@dataclass(frozen=True)
class SoftForm:
    """The softened QP of a hard one: ``H`` (ns, ns) and ``A`` (ks, ns) constant, and its
    ``[g; lb; ub]`` (ns + 2 ks,) gathered from the hard ``[g; lb; ub]``: entry i copies
    entry ``source[i]``, or is ``value[attempt, i]`` where ``source[i] = -1`` (the slack
    penalty of each attempt, the slacks' bounds, the infinite sides)."""

    H: np.ndarray
    A: np.ndarray
    source: np.ndarray
    value: np.ndarray  # (2, ns + 2 ks): attempts with the penalty and a tenth of it

    @classmethod
    def probe(cls, pqp: ParametricQP, penalty: float) -> SoftForm:
        """Read [`soften`][slipwalk.mpc.soften.soften] back on coded vectors, then check the gather
        on random ones."""
        n, k = pqp.n, pqp.A.shape[0]
        size = n + 2 * k

        def softened(vec: np.ndarray, p: float) -> tuple[QP, np.ndarray]:
            qp = QP(pqp.H, vec[:n], pqp.A, vec[n : n + k], vec[n + k :], pqp.blocks)
            s = soften(qp, p)
            return s, np.concatenate([s.g, s.lb, s.ub])

        codes = np.arange(size) + 0.5
        first, a = softened(codes, penalty)
        _, b = softened(-codes, penalty)
        moved = a != b
        source = np.full(a.shape, -1, dtype=np.int64)
        source[moved] = np.rint(a[moved] - 0.5).astype(np.int64)
        value = np.vstack([np.where(moved, 0.0, softened(codes, p)[1]) for p in attempts(penalty)])
        rng = np.random.default_rng(0)
        for p, row in zip(attempts(penalty), value, strict=True):
            vec = rng.normal(size=size)
            s, got = softened(vec, p)
            gathered = np.where(source >= 0, vec[np.maximum(source, 0)], row)
            if not (np.array_equal(gathered, got) and np.array_equal(s.H, first.H)
                    and np.array_equal(s.A, first.A)):  # fmt: skip
                raise ExportError("soften() is not a gather of the hard QP's vectors")
        return cls(first.H, first.A, source, value)


@dataclass(frozen=True)
class KeyTables:
    """One (phase, side): the hard QP (``qp``: H, A, S, s0), its softened form and the
    last resort ``u = F theta + f0`` (F (n, p), f0 (n,))."""

    phase: int
    side: Side
    qp: ParametricQP
    soft: SoftForm
    F: np.ndarray
    f0: np.ndarray


def _last_resort(mpc: WalkingMPC, phase: int, side: Side) -> tuple[np.ndarray, np.ndarray]:
    """[`stop_in_place`][slipwalk.mpc.fallback.stop_in_place] as ``(F, f0)``, probed at 0 and the
    unit vectors of theta."""
    ctx = mpc.context(phase, side)
    p = 12 + mpc.horizon
    f0 = stop_in_place(ctx, np.zeros(p))
    F = np.column_stack([stop_in_place(ctx, e) - f0 for e in np.eye(p)])
    theta = np.random.default_rng(1).normal(size=p)
    theta[12:] = np.abs(theta[12:]) + 0.1
    want = stop_in_place(ctx, theta)
    if not np.allclose(F @ theta + f0, want, rtol=1e-9, atol=1e-9 * max(1.0, np.abs(want).max())):
        raise ExportError("fallback.stop_in_place is not affine in theta")
    return F, f0


def check_exportable(params: MPCParams) -> None:
    """Raise [`ParameterError`][slipwalk.errors.ParameterError] unless the fixed-timing,
    axis-aligned MPC of ``params`` is what the C core runs (the oriented path is not exported)."""
    if not isinstance(params, MPCParams):
        raise ParameterError("params", params, "an MPCParams")
    if params.velocity_tracking != "sample":
        raise ParameterError(
            "mpc.velocity_tracking", params.velocity_tracking,
            "'sample' for a C export (stride tracking plans every tick the oriented way, "
            "which is not exported)",
        )  # fmt: skip
    timing = params.step_timing
    if timing != "fixed":
        raise ParameterError(
            "mpc.step_timing", timing, "'fixed' for a C export (adaptive timing is not exported)"
        )


@dataclass(frozen=True)
class Tables:
    """Everything the generated C holds, for one ``MPCParams``.

    keys: ``[phase][side]`` (side 0 right, 1 left); lipm: ``(A (3, 3), B (3,))``;
    jerk_index (2,), foot_index (m, 2): positions in u; soft size (ns, ks).
    """

    params: MPCParams
    keys: tuple[tuple[KeyTables, KeyTables], ...]
    lipm: tuple[np.ndarray, np.ndarray]
    jerk_index: np.ndarray
    foot_index: np.ndarray
    verify_tol: float = VERIFY_TOL
    primal_tol: float = PRIMAL_TOL

    @property
    def n(self) -> int:
        return self.keys[0][0].qp.n

    @property
    def k(self) -> int:
        return self.keys[0][0].qp.A.shape[0]

    @property
    def soft_size(self) -> tuple[int, int]:
        s = self.keys[0][0].soft
        return s.H.shape[0], s.A.shape[0]

    @classmethod
    def of(cls, params: MPCParams) -> Tables:
        """Read every (phase, side) from a [`WalkingMPC`][slipwalk.mpc.controller.WalkingMPC] of
        ``params``."""
        check_exportable(params)
        mpc = WalkingMPC(params)
        penalty = penalty_for(params.weights)
        keys = []
        for phase in range(params.gait.step_samples):
            pair = []
            for side in SIDES:
                pqp = mpc.parametric(phase, side)
                F, f0 = _last_resort(mpc, phase, side)
                pair.append(KeyTables(phase, side, pqp, SoftForm.probe(pqp, penalty), F, f0))
            keys.append((pair[0], pair[1]))
        shapes = {(kt.qp.A.shape, kt.soft.A.shape) for pair in keys for kt in pair}
        if len(shapes) != 1:
            raise ExportError(f"the phases' QPs differ in size: {sorted(shapes)}")
        ctx = mpc.context(0, Side.RIGHT)
        return cls(
            params, tuple(keys), transition(params.gait.sample_time),
            ctx.jerk_index.copy(), ctx.foot_index.copy(),
        )  # fmt: skip
