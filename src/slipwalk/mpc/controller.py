"""The walking MPC: measured state + support + command + friction -> verified Plan.

Per (phase, side) the QP is precomputed in parametric form
([`qp.ParametricQP`][slipwalk.mpc.qp.ParametricQP]); H and A depend on the phase only; one solver
workspace per (phase, side) keeps its factorisation and warm start across steps. A tick builds
``theta``, one matrix-vector product (gradient and bounds), one solve and a residual check.

A tick whose feet have yaws, whose command turns, that follows a footstep plan or tracks
the velocity per stride goes the oriented way ([`slipwalk.mpc.turning`][slipwalk.mpc.turning]): the
yaws are decided first, then the rows of A are turned into the feet's frames (H stays constant, so
the solver refreshes its factor of A only, and only when the angles changed).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Iterable
from typing import cast

import numpy as np
from numpy.typing import ArrayLike

from .. import solvers
from ..errors import ParameterError, SolveError
from ..params import MPCParams
from ..solvers.base import QPSolution
from . import footplan
from .fallback import stop_in_place, unconstrained
from .gait import Side, SupportState
from .oriented import OrientedContext, OrientedQP, TurnedMap
from .plan import Plan, Violation
from .qp import QP, ParametricQP
from .soften import attempts, penalty_for, soften
from .terms import Context
from .timing import CostConstant
from .tracking import StrideMemory
from .turning import PlanMemo, Tick, TurnMemo, prepare

_SCALARS = (float, int, np.float64)
VERIFY_TOL = 1e-6  # [m], [m/s^2]: constraint residual accepted from a solver
COMMAND_FORMS = "a finite (vx, vy) [m/s] or (vx, vy, wz) [m/s, m/s, rad/s]"  # plan()'s command


def _floats(name: str, value: object, allowed: str) -> np.ndarray:
    """``value`` as a float array, or a ParameterError naming ``name``: numbers only (a
    string such as ``"0.5"`` is not one, nor an integer beyond float range)."""
    try:
        raw = np.asarray(value)
        if raw.dtype.kind not in "biuf":  # str, bytes, None, objects, huge ints
            raise TypeError(f"not numbers: {raw.dtype}")
        return raw.astype(float)
    except (TypeError, ValueError, OverflowError) as exc:
        raise ParameterError(name, value, allowed) from exc


class _Timed:
    """What a landing time keeps (`WalkingMPC.solve_timed`): its context,
    parametric QP, cost constant and the key of its workspace; a nominal layout is its
    phase's (the same QP and workspace)."""

    __slots__ = ("ctx", "qp", "constant", "key")

    def __init__(self, ctx: Context, qp: ParametricQP, constant: CostConstant, key) -> None:
        self.ctx, self.qp, self.constant, self.key = ctx, qp, constant, key


class _Oriented:
    """What the oriented path keeps per key: context, parametric QP, the rows of the key's
    last tick and the solver workspace set up with them."""

    __slots__ = ("ctx", "qp", "last", "workspace", "memo")

    def __init__(self, ctx: OrientedContext, qp: OrientedQP) -> None:
        self.ctx, self.qp = ctx, qp
        self.last: TurnedMap | None = None
        self.workspace: solvers.Workspace | None = None
        self.memo: TurnMemo | PlanMemo | None = None  # see turning.prepare


def as_com(com: object) -> np.ndarray:
    """Validate a CoM state as a (2, 3) float array (axis x (pos, vel, acc))."""
    allowed = "shape (2, 3): (x, y) x (position, velocity, acceleration)"
    a = _floats("com", com, f"numbers of {allowed}")
    if a.shape != (2, 3):
        raise ParameterError("com", a.shape, allowed)
    if not np.all(np.isfinite(a)):
        raise ParameterError("com", a.tolist(), "finite numbers")
    return a


class WalkingMPC:
    """Friction-aware walking MPC (Khadiv et al. 2017 on Herdt et al. 2010).

    ``plan`` is the per-tick call; everything that does not depend on the tick's state
    is built on first use of each phase and side and kept. A plan is always checked
    against the hard constraints; if the solver fails or the check does,
    ``on_infeasible = "soften"`` re-solves with slack ([`soften`][slipwalk.mpc.soften.soften]) and
    returns a plan flagged ``degraded`` with every violation (``recovered`` if it violates none); if
    even that fails, the last resort [`fallback.stop_in_place`][slipwalk.mpc.fallback.stop_in_place]
    (status ``fallback``), so a plan is returned for any finite input. ``"raise"`` raises
    [`SolveError`][slipwalk.errors.SolveError] instead.
    """

    def __init__(
        self,
        params: MPCParams | None = None,
        solver: str = solvers.DEFAULT,
        on_infeasible: str = "soften",
    ) -> None:
        self.params = params if params is not None else MPCParams()
        if not isinstance(self.params, MPCParams):
            raise ParameterError("params", params, "an MPCParams")
        if on_infeasible not in ("soften", "raise"):
            raise ParameterError("on_infeasible", on_infeasible, "'soften' or 'raise'")
        self.on_infeasible = on_infeasible
        self.backend = solvers.get(solver)
        self._qps: dict[tuple[int, int], ParametricQP] = {}
        self._contexts: dict[tuple[int, int], Context] = {}
        # One workspace per (phase, side), not per phase: H and A do not depend on the
        # side, but the active set does (lateral rows mirror), so the warm start from
        # the same phase two steps back is the one that matches.
        self._workspaces: dict[tuple, solvers.Workspace] = {}
        self._step_samples = self.params.gait.step_samples
        self._writable: dict[int, tuple[np.ndarray, np.ndarray]] = {}  # id(A) -> (H, A)
        self._oriented: dict[tuple, _Oriented] = {}
        self._timed: dict[tuple[int, int, int, int, int], _Timed] = {}
        self._sample_tracking = self.params.velocity_tracking == "sample"
        self._stride = None if self._sample_tracking else StrideMemory(self.params.gait)
        # plan()'s axis-aligned path; adaptive step timing is refused on the other one
        self._planar = self._sample_tracking and self.params.step_timing == "fixed"

    @property
    def horizon(self) -> int:
        return self.params.gait.horizon

    def context(self, phase: int, side: int) -> Context:
        key = (phase, int(side))  # int keys: an IntEnum hashes through Python code
        if key not in self._contexts:
            self._contexts[key] = Context.create(self.params, phase, Side(side))
        return self._contexts[key]

    def parametric(self, phase: int, side: int) -> ParametricQP:
        """The precomputed QP of ``phase`` [samples] with stance ``side``."""
        key = (phase, int(side))
        if key not in self._qps:
            pqp = ParametricQP.probe(self.context(phase, side))
            twin = self._qps.get((phase, -int(side)))
            # H and A do not depend on the side: both sides share one copy (half the
            # memory, which is what long horizons at fine sample times run out of)
            if twin is not None and np.array_equal(twin.H, pqp.H) and np.array_equal(twin.A, pqp.A):
                pqp = dataclasses.replace(pqp, H=twin.H, A=twin.A)
            self._qps[key] = pqp
        return self._qps[key]

    def prepare(self) -> WalkingMPC:
        """Build every phase's QP data and workspace now rather than on first use."""
        for phase in range(self.params.gait.step_samples):
            for side in Side:
                self._workspace((phase, int(side)), self.parametric(phase, side))
        return self

    def reset(self) -> WalkingMPC:
        """Forget the solvers' warm starts and the stride memory of
        [`plan`][slipwalk.mpc.controller.WalkingMPC.plan] (keeps the precomputed QP data), so that
        the next run does not depend on what this controller solved before."""
        self._workspaces.clear()
        self._writable.clear()
        for entry in self._oriented.values():
            entry.last = entry.workspace = entry.memo = None
        return self.new_walk()

    def new_walk(self) -> WalkingMPC:
        """Forget what [`plan`][slipwalk.mpc.controller.WalkingMPC.plan] remembers of the walk so
        far (the CoM's last stride, for ``velocity_tracking = "stride"``): the next call starts a
        walk from rest."""
        if self._stride is not None:
            self._stride = StrideMemory(self.params.gait)
        return self

    def _workspace(self, key: tuple, pqp: ParametricQP) -> solvers.Workspace:
        ws = self._workspaces.get(key)
        if ws is None:
            # one writable copy of (H, A) per phase, shared by both sides' workspaces
            # (DAQP reads them in place and never writes them)
            copies = self._writable.get(id(pqp.A))
            if copies is None:
                copies = self._writable[id(pqp.A)] = (
                    np.array(pqp.H, dtype=float, order="C"),
                    np.array(pqp.A, dtype=float, order="C"),
                )
            ws = self._workspaces[key] = self.backend.workspace(*copies)
        return ws

    def theta(
        self, com: ArrayLike, support: SupportState, command: ArrayLike, mu: float | ArrayLike
    ) -> np.ndarray:
        """Validated parameter vector of a tick, (12 + N,) (see
        [`terms.Inputs.theta`][slipwalk.mpc.terms.Inputs.theta]).

        Inputs already of the usual types (a (2, 3) float array, a SupportState, a pair,
        a number or an (N,) array) are copied into one vector and checked once; anything
        else, and any vector that fails the check, goes through the field-by-field
        validation, which raises the [`ParameterError`][slipwalk.errors.ParameterError] naming the
        field.
        """
        fast = self._fast_theta(com, support, command, mu)
        return fast if fast is not None else self._checked_theta(com, support, command, mu)

    def _fast_theta(self, com, support, command, mu) -> np.ndarray | None:
        """The parameter vector if every input is of a usual type and valid, else None."""
        if type(support) is not SupportState or support.phase >= self._step_samples:
            return None
        if type(com) is not np.ndarray or com.shape != (2, 3) or com.dtype.kind not in "biuf":
            return None
        if not (
            (type(command) is tuple and len(command) == 2)
            or (type(command) is np.ndarray and command.shape == (2,))
        ):
            return None
        if type(mu) in _SCALARS:
            if not mu > 0:  # (NaN too; inf is caught below)
                return None
        elif not (type(mu) is np.ndarray and mu.shape == (self.horizon,) and mu.min() > 0):
            return None
        out = np.empty(12 + self.horizon)
        try:
            out[:6] = com.reshape(6)
            out[6:8] = support.stance
            out[8:10] = support.previous
            out[10:12] = command
            out[12:] = mu
        except (TypeError, ValueError, OverflowError):
            return None
        # one pass: a NaN or inf anywhere makes the dot product non-finite
        return out if math.isfinite(out @ out) else None

    def _checked_theta(self, com, support, command, mu) -> np.ndarray:
        """[`theta`][slipwalk.mpc.controller.WalkingMPC.theta] field by field: raises the error that
        names the bad input."""
        com = as_com(com)
        if not isinstance(support, SupportState):
            raise ParameterError("support", support, "a SupportState")
        support.check_phase(self.params.gait)
        v = _floats("command", command, "a finite (vx, vy) pair [m/s]")
        if v.shape != (2,) or not np.all(np.isfinite(v)):
            raise ParameterError("command", command, "a finite (vx, vy) pair [m/s]")
        N = self.horizon
        allowed = f"a finite friction > 0, or {N} of them (one per horizon sample)"
        m = _floats("mu", mu, allowed)
        m = np.broadcast_to(m, (N,)) if m.ndim == 0 else m
        if m.shape != (N,) or not np.all(np.isfinite(m)) or np.any(m <= 0):
            raise ParameterError("mu", mu, allowed)
        return np.concatenate([com.ravel(), support.stance, support.previous, v, m])

    def plan(
        self,
        com: ArrayLike,
        support: SupportState,
        command: ArrayLike,
        mu: float | ArrayLike,
        footsteps: ArrayLike | None = None,
    ) -> Plan:
        """Solve one tick: the plan from the measured CoM state and the feet.

        Args:
            com: (2, 3) CoM state, rows x and y, columns position [m], velocity [m/s],
                acceleration [m/s^2].
            support: where the feet are (with their yaws) and the phase of the step.
            command: (vx, vy) [m/s] or (vx, vy, wz) [m/s, m/s, rad/s] in the robot's
                heading frame (vx forward, vy to the left, wz counter-clockwise; as ROS
                ``cmd_vel``), held over the horizon. Not used with ``footsteps``.
            mu: available friction ``mu_av`` [-] at the end of each horizon sample,
                (N,) or one number.
            footsteps: a footstep plan, (k, 3) the next footsteps ``(x, y, yaw)`` [m, m,
                rad] in the world frame (sides alternating from the swing foot); fewer
                than the horizon reaches and the robot comes to rest on its last two
                feet. Followed as ``params.footstep_plan.mode`` says.

        Returns:
            The verified [`Plan`][slipwalk.mpc.plan.Plan]. By default (``on_infeasible="soften"``) a
            tick whose hard QP has no verified solution is re-solved with slack and returned with
            ``status = "degraded"`` and its ``violations`` (``"recovered"`` when the re-solve
            violates nothing); if even that fails, the last resort
            [`fallback.stop_in_place`][slipwalk.mpc.fallback.stop_in_place] with ``status =
            "fallback"``. So a plan is returned for any finite input; check ``plan.status``.

        Raises:
            ParameterError: an input is malformed (the error names it), or the
                parameters adapt the step timing (``step_timing = "adaptive"``: a step's
                timing is chosen across ticks, plan with [`Walker`][slipwalk.scenario.closed_loop.Walker]).
            SolveError: with ``on_infeasible="raise"``, instead of degrading.
        """
        if footsteps is None and self._planar and not getattr(support, "turned", False):
            if type(command) is tuple and len(command) == 3 and command[2] == 0:
                command = command[:2]
            elif type(command) is np.ndarray and command.shape == (3,) and command[2] == 0:
                command = command[:2]
            if not (hasattr(command, "__len__") and len(command) == 3):  # type: ignore[arg-type]
                try:
                    theta = self.theta(com, support, command, mu)
                except ParameterError as exc:
                    if exc.field != "command":
                        raise
                    raise ParameterError("command", command, COMMAND_FORMS) from None
                return self._solve(theta, support.phase, int(support.side))
        return self._plan_oriented(com, support, command, mu, footsteps)

    def _plan_oriented(self, com, support, command, mu, footsteps) -> Plan:
        """[`plan`][slipwalk.mpc.controller.WalkingMPC.plan] the oriented way: inputs validated, the
        tick prepared and solved."""
        if self.params.step_timing != "fixed":
            raise ParameterError(
                "mpc.step_timing", self.params.step_timing,
                "'fixed' for WalkingMPC.plan(): an adaptive step's timing is chosen across "
                "ticks, so plan it with slipwalk.scenario.Walker (or solve_timed and a "
                "timing.StepClock), which keeps the step's clock",
            )  # fmt: skip
        c = _floats("command", command, COMMAND_FORMS)
        if c.shape not in ((2,), (3,)) or not np.all(np.isfinite(c)):
            raise ParameterError("command", command, COMMAND_FORMS)
        theta = self.theta(com, support, c[:2], mu)
        steps = None if footsteps is None else self._check_footsteps(footsteps, support)
        wz = float(c[2]) if c.shape == (3,) else 0.0
        tick = self.prepare_tick(
            theta[:6].reshape(2, 3), theta[6:8], theta[8:10],
            (support.previous_yaw, support.stance_yaw), support.phase, int(support.side),
            (float(c[0]), float(c[1]), wz), theta[12:], steps, self._stride,
        )  # fmt: skip
        plan = self.solve_tick(tick)
        if self._stride is not None:
            self._stride.executed(tick.displacement, tick.heading_velocity)
        return plan

    def _check_footsteps(self, footsteps: ArrayLike, support: SupportState) -> np.ndarray:
        """The plan as a (k, 3) float array, or the ParameterError naming the bad step."""
        allowed = "a (k, 3) array of footsteps (x [m], y [m], yaw [rad]), k >= 0"
        f = _floats("footsteps", footsteps, allowed)
        if f.size == 0:
            return np.zeros((0, 3))
        if f.ndim != 2 or f.shape[1] != 3 or not np.all(np.isfinite(f)):
            raise ParameterError("footsteps", footsteps, allowed)
        fixed = self.params.footstep_plan.mode == "fixed"
        # a fixed plan's steps are the landed ones: the whole chain must be reachable; a
        # tracked one need only keep its yaws (the positions stay decision variables)
        footplan.check_plan(
            f, (*support.stance, support.stance_yaw), int(support.side), self.params.gait,
            positions=fixed,
        )  # fmt: skip
        return f

    def prepare_tick(
        self,
        com: np.ndarray,
        stance: np.ndarray,
        previous: np.ndarray,
        yaws: tuple[float, float],
        phase: int,
        side: int,
        command: tuple[float, float, float],
        mu: np.ndarray,
        steps: np.ndarray | None,
        memory: StrideMemory | None,
    ) -> Tick:
        """The oriented tick of already validated inputs
        ([`turning.prepare`][slipwalk.mpc.turning.prepare]); the closed loop's entry point, with its
        own stride ``memory``."""
        return prepare(
            self.params, com, stance, previous, yaws, phase, side, command, mu, steps,
            memory, self._oriented_get,
        )  # fmt: skip

    def _oriented_get(self, key: tuple) -> _Oriented:
        return self._oriented.get(key) or self._oriented_entry(key)

    def _oriented_entry(self, key: tuple) -> _Oriented:
        phase, side, left, planned = key
        octx = OrientedContext.create(self.params, phase, side, left, planned)
        entry = self._oriented[key] = _Oriented(octx, OrientedQP.probe(octx))
        return entry

    def solve_tick(self, tick: Tick) -> Plan:
        """Solve a prepared oriented tick; the plan is in the world frame, its ``qp`` in
        the stance foot's."""
        key = tick.key
        entry = self._oriented.get(key) or self._oriented_entry(key)
        qp, rows = entry.qp.qp(tick.theta, tick.orientation, entry.last)
        new_rows = rows is not entry.last
        entry.last = rows
        ws = entry.workspace
        if ws is None:
            ws = entry.workspace = self.backend.workspace(qp.H, np.array(qp.A))
        sol = ws.solve(qp.g, qp.lb, qp.ub, qp.A if new_rows else None)
        problem = self._problem(qp, sol)
        violations: tuple[Violation, ...] = ()
        if problem is None:
            x, status, time, iterations = (
                cast(np.ndarray, sol.x),
                sol.status,
                sol.solve_time,
                sol.iterations,
            )
        else:
            phase, side = key[0], key[1]
            where = f"phase {phase}, stance {Side(side).label}"
            if self.on_infeasible == "raise":
                raise SolveError(f"{problem} ({where})", sol.status, qp, sol, _worst(qp, sol))
            x, status, sol, time, violations = self._softened(
                qp, sol, lambda: unconstrained(qp.H, qp.g)
            )
            iterations = sol.iterations
        fixed = entry.qp.fixed
        if fixed is not None:
            x = fixed.expand(x, tick.theta, entry.qp.n)
        return Plan(
            tick.to_world(x), tick.base, entry.ctx.ctx, status, self.backend.name, time,
            iterations, violations, qp, sol, tick.orientation, tick.wz,
        )  # fmt: skip

    def solve(self, theta: np.ndarray, phase: int, side: int) -> Plan:
        """[`plan`][slipwalk.mpc.controller.WalkingMPC.plan] on an already validated ``theta`` (12 +
        N,), which the plan keeps a copy of; ``side`` a [`Side`][slipwalk.mpc.gait.Side] or its
        value (+1 left, -1 right; plain ints are the faster dictionary keys)."""
        return self._solve(theta.copy(), phase, side)

    def _solve(self, theta: np.ndarray, phase: int, side: int) -> Plan:
        """[`solve`][slipwalk.mpc.controller.WalkingMPC.solve] on a ``theta`` the plan may keep as
        it is (not copied)."""
        key = (phase, side)
        pqp = self._qps.get(key) or self.parametric(phase, side)
        ws = self._workspaces.get(key) or self._workspace(key, pqp)
        qp = pqp.qp(theta)
        sol = ws.solve(qp.g, qp.lb, qp.ub)
        problem = self._problem(qp, sol)
        if problem is None:
            return Plan(
                cast(np.ndarray, sol.x), theta, self._contexts[key], sol.status, self.backend.name,
                sol.solve_time, sol.iterations, (), qp, sol,
            )  # fmt: skip
        if self.on_infeasible == "raise":
            where = f"phase {phase}, stance {Side(side).label}"
            raise SolveError(f"{problem} ({where})", sol.status, qp, sol, _worst(qp, sol))
        return self._soften(qp, sol, theta, self._contexts[key])

    def timed(self, timing: tuple[int, int, int, int], side: int) -> _Timed:
        """The QP of an adapted step ``timing = (left, remaining, next_double,
        next_single)`` [samples] (see [`Context`][slipwalk.mpc.terms.Context]), stance ``side``: a layout of the fixed
        timing is its phase's (same QP, same workspace and warm start); any other one is
        built on first use and kept ([`reset`][slipwalk.mpc.controller.WalkingMPC.reset] keeps it too)."""
        key = (*timing, side)
        entry = self._timed.get(key)
        if entry is not None:
            return entry
        g = self.params.gait
        left, remaining, next_double, next_single = timing
        p = self._step_samples - remaining
        nominal_next = next_double == g.ds_samples and next_single == g.ss_samples
        where: tuple
        if nominal_next and p >= 0 and max(g.ds_samples - p, 0) == left:
            ctx, pqp, where = self.context(p, side), self.parametric(p, side), (p, side)
        else:
            ctx = Context.create(self.params, g.ds_samples - left, Side(side), timing)
            pqp, where = ParametricQP.probe(ctx), (timing, side)
        entry = self._timed[key] = _Timed(ctx, pqp, CostConstant.probe(ctx), where)
        return entry

    def solve_timed(
        self,
        theta: np.ndarray,
        side: int,
        timings: Iterable[tuple[int, int, int, int]],
        more: Callable[[float | None], bool] | None = None,
    ) -> Plan:
        """[`solve`][slipwalk.mpc.controller.WalkingMPC.solve] for the adapted steps ``timings`` (the planned one first; any
        iterable, taken lazily: [`StepClock.candidates`][slipwalk.mpc.timing.StepClock.candidates]): the verified plan of least cost ``J`` (the QP's
        objective plus [`CostConstant`][slipwalk.mpc.timing.CostConstant]), its timing in [`Plan.timing`][slipwalk.mpc.plan.Plan.timing]
        and ``J`` in `Plan.cost`. ``more(J)`` (J of the first, None if it has no
        optimum) says whether the others are solved too (None: always). If no candidate
        has a verified optimum, the first one is softened as [`solve`][slipwalk.mpc.controller.WalkingMPC.solve] does.
        ``theta`` is kept by the plan (not copied)."""
        found: list[tuple[float, int, _Timed, QP, QPSolution]] = []
        first = None
        spent = 0.0
        for timing in timings:
            entry = self._timed.get((*timing, side)) or self.timed(timing, side)
            pqp = entry.qp
            ws = self._workspaces.get(entry.key) or self._workspace(entry.key, pqp)
            qp = pqp.qp(theta)
            sol = ws.solve(qp.g, qp.lb, qp.ub)
            spent += sol.solve_time
            cost = None
            if sol.optimal and sol.x is not None:
                cost = sol.objective
                if cost is None:
                    x = sol.x
                    cost = 0.5 * float(x @ (pqp.H @ x)) + float(qp.g @ x)
                cost += entry.constant.value(theta)
                if math.isfinite(cost):
                    found.append((cost, len(found), entry, qp, sol))
            if first is None:
                first = (entry, qp, sol, timing)
                if more is not None and not more(cost):
                    break
        for cost, _, entry, qp, sol in sorted(found, key=lambda f: f[:2]):
            if self._problem(qp, sol) is None:
                return Plan(
                    cast(np.ndarray, sol.x), theta, entry.ctx, sol.status, self.backend.name,
                    spent, sol.iterations, (), qp, sol, cost=cost,
                )  # fmt: skip
        if first is None:
            raise ParameterError("timings", timings, "at least one step timing (timing.StepClock)")
        entry, qp, sol, timing = first
        if self.on_infeasible == "raise":
            problem = self._problem(qp, sol) or "no candidate step timing verified"
            where = f"timing {timing}, stance {Side(side).label}"
            raise SolveError(f"{problem} ({where})", sol.status, qp, sol, _worst(qp, sol))
        plan = self._soften(qp, sol, theta, entry.ctx)
        plan.solve_time += spent - sol.solve_time
        return plan

    def _problem(self, qp: QP, sol: QPSolution) -> str | None:
        """Why ``sol`` is not a verified optimum of ``qp``, or None if it is."""
        name = self.backend.name
        if not sol.optimal or sol.x is None:
            return f"{name} returned status {sol.status!r}"
        # A NaN or inf anywhere in x reaches some row (every variable is in one), and
        # makes the worst excess NaN or inf, which fails the comparison.
        worst = np.maximum.reduce(qp.excess(sol.x))
        if not worst <= VERIFY_TOL:
            if not np.all(np.isfinite(sol.x)):
                return f"{name} returned a non-finite solution with status {sol.status!r}"
            block, row, amount = qp.violations(sol.x, VERIFY_TOL)[0]
            return f"{name} said {sol.status!r} but {block}[{row}] is violated by {amount:.3g}"
        return None

    def _soften(self, qp: QP, first: QPSolution, theta, ctx: Context) -> Plan:
        """Re-solve with slack on the ZMP, friction and terminal rows (exact L1 penalty);
        the last resort stops on the current feet."""
        u, status, sol, spent, violations = self._softened(
            qp, first, lambda: stop_in_place(ctx, theta)
        )
        return Plan(
            u, theta, ctx, status, self.backend.name, spent, sol.iterations, violations, qp, sol,
        )  # fmt: skip

    def _softened(
        self, qp: QP, first: QPSolution, last_resort: Callable[[], np.ndarray]
    ) -> tuple[np.ndarray, str, QPSolution, float, tuple[Violation, ...]]:
        """The softened re-solve: (u, status, its solution, the solve time of every
        attempt, violations of the hard QP).

        If the solver fails on it, once more with a tenth of the penalty (its
        multipliers, and so its round-off, ten times smaller); if that fails too,
        ``last_resort()`` (status ``fallback``): a plan is always returned.
        """
        status, penalty, spent = "recovered", penalty_for(self.params.weights), first.solve_time
        for attempt in attempts(penalty):
            soft = soften(qp, attempt)
            sol = self.backend.workspace(soft.H, soft.A).solve(soft.g, soft.lb, soft.ub)
            spent += sol.solve_time
            if self._problem(soft, sol) is None:
                u = cast(np.ndarray, sol.x)[: qp.H.shape[0]]
                break
        else:  # the last resort, always defined
            u, status = last_resort(), "fallback"
        violations = tuple(Violation(*v) for v in qp.violations(u, VERIFY_TOL))
        if violations and status == "recovered":
            status = "degraded"
        return u, status, sol, spent, violations


def _worst(qp: QP, sol: QPSolution) -> list[tuple[str, int, float]] | None:
    if sol.x is None or not np.all(np.isfinite(sol.x)):
        return None
    return qp.violations(sol.x, VERIFY_TOL)
