"""What the C core needs, read from the Python controller's own prepared QPs.

One source of truth: every QP the C solves is a key's
[`OrientedQP`][slipwalk.mpc.oriented.OrientedQP], probed by the Python controller itself
(``H``, the row parts ``P`` and ``Q``, and the affine map ``[g; e_P; e_Q; lo; hi] = S theta +
s0``; the rows of a tick are ``A = diag(c) P + diag(s) Q``, turned by the yaws of their feet,
zero when walking straight): per (phase, side) for a command, per (phase, side, plan
footsteps left in the horizon) for a footstep plan, per (candidate step timing, side) with
adaptive step timing. Beside them: the yaw weights each key decides its rows' frames with
([`orientation.YawWeights`][slipwalk.mpc.orientation.YawWeights]), the last resorts
([`stop_in_place`][slipwalk.mpc.fallback.stop_in_place], linear in theta, probed; and the
unconstrained minimiser), the rows the softened re-solve relaxes
([`soften`][slipwalk.mpc.soften.soften]'s blocks), the cost constant of each timing
([`timing.CostConstant`][slipwalk.mpc.timing.CostConstant]) and the step clock's decisions
([`timing.StepClock`][slipwalk.mpc.timing.StepClock], walked through every state it reaches).
Nothing here re-derives the maths.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ExportError, ParameterError
from ..mpc import WalkingMPC, transition
from ..mpc.controller import VERIFY_TOL
from ..mpc.fallback import stop_in_place
from ..mpc.footplan import variant
from ..mpc.gait import Side
from ..mpc.orientation import EXTRA_YAWS, YawWeights
from ..mpc.oriented import SAME_ANGLE, OrientedQP, theta_size
from ..mpc.soften import SLACK_REGULARISER, SOFT_BLOCKS, attempts, penalty_for
from ..mpc.terms import Context
from ..mpc.timing import FLOOR, RISE, CostConstant, StepClock, Timing
from ..mpc.tracking import REACH_MARGIN, STRIDE_ACCELERATION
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
        dense = np.asarray(dense, dtype=float).reshape(np.shape(dense)[0], -1)
        rows, cols = np.nonzero(dense)  # row-major order
        ptr = np.searchsorted(rows, np.arange(dense.shape[0] + 1)).astype(np.int64)
        shape = (int(dense.shape[0]), int(dense.shape[1]))
        return cls(shape, ptr, cols.astype(np.int64), dense[rows, cols].astype(float))

    def dense(self) -> np.ndarray:
        out = np.zeros(self.shape)
        rows = np.repeat(np.arange(self.shape[0]), np.diff(self.ptr))
        out[rows, self.col] = self.val
        return out


@dataclass(frozen=True)
class Key:
    """One QP the C core solves (see the module docstring), in the form its tick uses.

    n, k: variables and rows of the QP solved (a ``fixed`` plan's: the jerks alone, the
    reach rows left out). H (n, n); P, Q (k, n); S (n + 4 k, NP), s0 (n + 4 k,): ``[g; e_P;
    e_Q; lo; hi] = S theta + s0``; angle (k,): the entry of the tick's angle vector (and box
    scale) each row takes; soft (k,) bool: the rows the softened re-solve relaxes. A ``fixed``
    plan: Hf (n, 2 m), Pf, Qf (k, 2 m), the footsteps' columns (``theta``'s plan part is
    their value); jerks (n,) where u takes x. yaw: the weights the tick's yaws are decided
    with (None: zero yaws only, a step timing's). F (NV, 12 + N), f0 (NV,): the straight
    path's last resort ``u = F theta_s + f0`` (None where it has none); Hinv (n, n): the
    oriented one's, ``x = -Hinv g``. remaining [samples]: the current step's samples left,
    this one included. constant: a step timing's cost constant (None otherwise).
    """

    label: str
    n: int
    k: int
    H: np.ndarray
    P: np.ndarray
    Q: np.ndarray
    S: np.ndarray
    s0: np.ndarray
    angle: np.ndarray
    soft: np.ndarray
    yaw: YawWeights | None
    Hinv: np.ndarray
    remaining: int
    Hf: np.ndarray | None = None
    Pf: np.ndarray | None = None
    Qf: np.ndarray | None = None
    jerks: np.ndarray | None = None
    F: np.ndarray | None = None
    f0: np.ndarray | None = None
    constant: CostConstant | None = None

    @property
    def fixed(self) -> bool:
        return self.Hf is not None


def _soft_rows(blocks, k: int) -> np.ndarray:
    soft = np.zeros(k, dtype=bool)
    for b in blocks:
        if b.name.startswith(SOFT_BLOCKS):
            soft[b.start : b.stop] = True
    return soft


def key_of(
    oqp: OrientedQP,
    yaw: YawWeights | None,
    remaining: int,
    label: str,
    stop: tuple[np.ndarray, np.ndarray] | None = None,
    constant: CostConstant | None = None,
) -> Key:
    """The [`Key`][slipwalk.export.tables.Key] of a prepared oriented QP."""
    NV, K = oqp.n, oqp.P.shape[0]
    f = oqp.fixed
    if f is None:
        rows, g_rows, H, P, Q, blocks = np.arange(K), np.arange(NV), oqp.H, oqp.P, oqp.Q, oqp.blocks
    else:
        assert f.P is not None and f.Q is not None  # FixedFeet.of fills them
        rows, g_rows, H, P, Q, blocks = f.rows, f.jerks, f.H, f.P, f.Q, f.blocks
    n, k = len(g_rows), len(rows)
    S, s0 = oqp.S, oqp.s0
    pick = np.concatenate([g_rows] + [NV + j * K + rows for j in range(4)])
    extra = {}
    if f is not None:
        extra = dict(Hf=f.H_feet, Pf=f.P_feet, Qf=f.Q_feet, jerks=f.jerks)
    F, f0 = stop if stop is not None else (None, None)
    return Key(
        label, n, k, np.array(H), np.array(P), np.array(Q), np.ascontiguousarray(S[pick]),
        s0[pick].copy(), oqp.index[rows].copy(), _soft_rows(blocks, k), yaw,
        np.linalg.inv(H), remaining, F=F, f0=f0, constant=constant, **extra,
    )  # fmt: skip


def _stop(ctx: Context, p: int) -> tuple[np.ndarray, np.ndarray]:
    """[`stop_in_place`][slipwalk.mpc.fallback.stop_in_place] as ``(F, f0)``, probed at 0 and the
    unit vectors of the straight theta (p = 12 + N,), then checked on a random one."""
    f0 = stop_in_place(ctx, np.zeros(p))
    F = np.column_stack([stop_in_place(ctx, e) - f0 for e in np.eye(p)])
    theta = np.random.default_rng(1).normal(size=p)
    theta[12:] = np.abs(theta[12:]) + 0.1
    want = stop_in_place(ctx, theta)
    if not np.allclose(F @ theta + f0, want, rtol=1e-9, atol=1e-9 * max(1.0, np.abs(want).max())):
        raise ExportError("fallback.stop_in_place is not affine in theta")
    return F, f0


def check_exportable(params: MPCParams) -> None:
    """Raise [`ParameterError`][slipwalk.errors.ParameterError] unless ``params`` is an
    ``MPCParams`` (every mode the Python MPC plans is exported)."""
    if not isinstance(params, MPCParams):
        raise ParameterError("params", params, "an MPCParams")


@dataclass(frozen=True)
class Clock:
    """Adaptive step timing's decisions as data: every state ``(timing, walked)`` the
    [`StepClock`][slipwalk.mpc.timing.StepClock] reaches from any start phase, and per state its
    candidates in the order it solves them (the timing's index into ``timings``), the state
    after choosing each (its ``advance``) and whether the swing foot lands with it.

    start (S,): the state of a walk starting at each phase.
    """

    timings: tuple[Timing, ...]
    start: np.ndarray
    first: np.ndarray  # (states + 1,) offsets into the candidate lists
    candidate: np.ndarray  # index into timings
    next: np.ndarray  # the state after choosing it
    lands: np.ndarray  # bool

    @classmethod
    def of(cls, params: MPCParams) -> Clock:
        g = params.gait
        index: dict[tuple[Timing, int], int] = {}
        states: list[tuple[Timing, int]] = []
        timings: dict[Timing, int] = {}

        def state(timing: Timing, walked: int) -> int:
            key = (timing, walked)
            if key not in index:
                index[key] = len(states)
                states.append(key)
            return index[key]

        start = []
        for p in range(g.step_samples):
            c = StepClock(g, p)
            start.append(state(c.timing, c.walked))
        first, candidate, nxt, lands = [0], [], [], []
        i = 0
        while i < len(states):  # states grow while they are walked through
            timing, walked = states[i]
            clock = StepClock(g)
            clock.timing, clock.walked = timing, walked
            for cand in clock.candidates():
                after = StepClock(g)
                after.timing, after.walked = cand, walked
                ended = after.advance()
                candidate.append(timings.setdefault(cand, len(timings)))
                nxt.append(state(after.timing, after.walked))
                lands.append(ended)
            first.append(len(candidate))
            i += 1
        arr = lambda v, t=np.int64: np.array(v, dtype=t)  # noqa: E731
        return cls(
            tuple(timings), arr(start), arr(first), arr(candidate), arr(nxt), arr(lands, bool)
        )


@dataclass(frozen=True)
class Tables:
    """Everything the generated C holds, for one ``MPCParams``.

    keys: every QP (see the module docstring); command (S, 2): the key of a command tick per
    (phase, side); plan (S, 2, m + 3): the key of a plan tick per (phase, side, left + 1)
    (left -1: the plan's end beyond the horizon), -1 where none (None: no plan keys); timed
    (timings, 2) and clock: adaptive step timing (None otherwise); lipm: ``(A (3, 3), B (3,))``; jerk_index (2,), foot_index
    (m, 2): positions in u.
    """

    params: MPCParams
    keys: tuple[Key, ...]
    command: np.ndarray  # (S, 2)
    plan: np.ndarray | None  # (S, 2, m + 3)
    timed: np.ndarray | None  # (timings, 2)
    clock: Clock | None
    lipm: tuple[np.ndarray, np.ndarray]
    jerk_index: np.ndarray
    foot_index: np.ndarray
    verify_tol: float = VERIFY_TOL
    primal_tol: float = PRIMAL_TOL

    @property
    def n(self) -> int:
        """NV: the decision vector's length."""
        return 2 * (self.params.gait.horizon + self.params.gait.footsteps)

    @property
    def theta_size(self) -> int:
        g = self.params.gait
        return theta_size(g.horizon, g.footsteps)

    @property
    def angles(self) -> int:
        """K: the entries of a tick's angle vector (``Orientation.phi``)."""
        g = self.params.gait
        return 2 * g.horizon + g.footsteps + 2

    @property
    def penalties(self) -> tuple[float, float]:
        return attempts(penalty_for(self.params.weights))

    @classmethod
    def of(cls, params: MPCParams, plans: bool = False) -> Tables:
        """Read every key from a [`WalkingMPC`][slipwalk.mpc.controller.WalkingMPC] of
        ``params``; ``plans``: the keys of footstep plans too."""
        check_exportable(params)
        mpc = WalkingMPC(params)
        g = params.gait
        S, N, m = g.step_samples, g.horizon, g.footsteps
        p = 12 + N
        keys: list[Key] = []
        command = np.zeros((S, 2), dtype=np.int64)
        straight = params.velocity_tracking == "sample" and params.step_timing == "fixed"
        for phase in range(S):
            for s, side in enumerate(SIDES):
                entry = mpc.horizon_keys.command(phase, int(side))
                stop = _stop(entry.ctx, p) if straight else None
                command[phase, s] = len(keys)
                keys.append(key_of(entry.oriented(), entry.octx.yaw, S - phase,
                                   f"phase {phase}, {side.label}", stop))  # fmt: skip
        plan = None
        if plans:
            plan = np.full((S, 2, m + 3), -1, dtype=np.int64)
            for phase in range(S):
                last = (phase + N - 1) // S
                for s, side in enumerate(SIDES):
                    for left in [None, *range(0, min(last, m + 1) + 1)]:
                        if variant(g, phase, left) != left:
                            continue
                        entry = mpc.horizon_keys.plan(phase, int(side), left)
                        plan[phase, s, 0 if left is None else left + 1] = len(keys)
                        what = "beyond the horizon" if left is None else f"{left} left"
                        keys.append(key_of(entry.oriented(), entry.octx.yaw, S - phase,
                                           f"phase {phase}, {side.label}, plan {what}"))  # fmt: skip
        timed, clock = None, None
        if params.step_timing == "adaptive":
            clock = Clock.of(params)
            timed = np.zeros((len(clock.timings), 2), dtype=np.int64)
            for t, timing in enumerate(clock.timings):
                for s, side in enumerate(SIDES):
                    at = mpc.timed(timing, int(side))
                    if len(at.key) == 2:  # the phase's own QP and workspace
                        phase = at.key[0]
                        timed[t, s] = command[phase, s]
                        k0 = keys[command[phase, s]]
                        keys[command[phase, s]] = _with(k0, at.constant, _stop(at.ctx, p))
                        continue
                    timed[t, s] = len(keys)
                    keys.append(key_of(at.oriented(), None, timing[1],
                                       f"timing {timing}, {side.label}", _stop(at.ctx, p),
                                       at.constant))  # fmt: skip
        shapes = {(k.H.shape, k.P.shape) for k in keys}
        if len(shapes) > 2:
            raise ExportError(f"the keys' QPs have {len(shapes)} sizes: {sorted(shapes)}")
        ctx = mpc.context(0, Side.RIGHT)
        return cls(
            params, tuple(keys), command, plan, timed, clock, transition(g.sample_time),
            ctx.jerk_index.copy(), ctx.foot_index.copy(),
        )  # fmt: skip

    def constants(self) -> dict[str, float]:
        """The scalars the C core's tick reads (sw_data.h)."""
        p, g = self.params, self.params.gait
        return {
            "SAME_ANGLE": SAME_ANGLE, "MAX_STEP_YAW": g.max_step_yaw,
            "STEP_DURATION": g.step_duration, "MAX_STEP_LENGTH": g.max_step_length,
            "MIN_STEP_WIDTH": g.min_step_width, "MAX_STEP_WIDTH": g.max_step_width,
            "REACH_ALONG": REACH_MARGIN[0], "REACH_ACROSS": REACH_MARGIN[1],
            "STRIDE_ACCELERATION": STRIDE_ACCELERATION, "HALF_LENGTH": float(p.robot.box_halves[0]),
            "HALF_SOLE_WIDTH": float(p.robot.box_halves[1]), "FRONT_LENGTH": float(p.robot.box_halves[2]), "POLYGON_ANGLE": math.pi / p.cone.facets,
            "SLACK_REGULARISER": SLACK_REGULARISER, "RISE": RISE, "FLOOR": FLOOR,
        }  # fmt: skip


def _with(key: Key, constant: CostConstant | None, stop: tuple[np.ndarray, np.ndarray]) -> Key:
    """``key`` with a step timing's cost constant (a nominal timing is its phase's key)."""
    from dataclasses import replace

    return replace(key, constant=constant, F=stop[0], f0=stop[1])


__all__ = ["EXTRA_YAWS", "Clock", "Key", "Sparse", "Tables", "check_exportable", "key_of"]
