"""The walking MPC: measured state + support + command + friction -> verified Plan.

One per-tick path, a module per stage, entered once each and in order:
[`horizon`][slipwalk.mpc.horizon] (the layout of the horizon: the tick's key and what it
keeps), [`friction`][slipwalk.mpc.friction] (the friction under it),
[`rows`][slipwalk.mpc.rows] (the yaws, and the rows turned into the feet's frames),
[`problem`][slipwalk.mpc.problem] (the QP from the tick's parameters),
[`solve`][slipwalk.mpc.solve] (the solve and its verification) and
[`plan`][slipwalk.mpc.plan] (the plan, in the world). Walking straight is the turning walk
with zero yaws: its rows are the key's own and its parameters the compact ``[com, stance,
previous, command, mu]``, so it costs one matrix-vector product, one solve and a residual
check, as does a steady turn once its rows repeat.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable
from typing import cast

import numpy as np
from numpy.typing import ArrayLike

from .. import solvers
from ..errors import ParameterError
from ..params import RANGES, MPCParams
from . import footplan, problem, rows
from .fallback import stop_in_place, unconstrained
from .friction import Floor, consistent
from .gait import Side, SupportState
from .horizon import Entry, Horizon
from .orientation import EXTRA_YAWS, step_turn
from .plan import Plan
from .qp import ParametricQP
from .solve import VERIFY_TOL, Solver
from .terms import Context
from .timing import Timing
from .tracking import StrideMemory

_SCALARS = (float, int, np.float64)
COMMAND_FORMS = "a finite (vx, vy) [m/s] or (vx, vy, wz) [m/s, m/s, rad/s]"  # plan()'s command
__all__ = ["COMMAND_FORMS", "VERIFY_TOL", "WalkingMPC", "as_com"]


def _floats(name: str, value: object, allowed: str) -> np.ndarray:
    """``value`` as a float array, or a ParameterError naming ``name``: numbers only (a
    string such as ``"0.5"`` is not one, nor an integer beyond float range)."""
    try:
        raw = np.asarray(value)
        if raw.dtype.kind in "iuf":  # not bool, str, bytes, None, objects, huge ints
            return raw.astype(float)
    except (TypeError, ValueError, OverflowError) as exc:
        raise ParameterError(name, value, allowed) from exc
    hint = (
        "numbers, not booleans" if raw.dtype.kind == "b"
        else f"numbers, not dtype {raw.dtype}" if isinstance(value, np.ndarray) else ""
    )  # fmt: skip
    raise ParameterError(name, value, allowed, hint)


def as_com(com: object) -> np.ndarray:
    """Validate a CoM state as a (2, 3) float array (axis x (pos, vel, acc))."""
    allowed = "shape (2, 3): (x, y) x (position, velocity, acceleration)"
    a = _floats("com", com, f"numbers of {allowed}")
    if a.shape != (2, 3):
        raise ParameterError("com", com, allowed, f"it has shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ParameterError("com", a.tolist(), "finite numbers")
    return a


MU_MAX = RANGES["friction.schedule.mu"].hi  # [-] the most friction a scenario may tell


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
        # One key per (phase, side), not per phase: H and A do not depend on the side, but
        # the active set does (lateral rows mirror), so the warm start from the same phase
        # two steps back is the one that matches.
        self.horizon_keys = Horizon(self.params)
        self.solver = Solver(self.params, solver, on_infeasible)
        self.backend = self.solver.backend
        p = self.params
        self._step_samples = p.gait.step_samples
        self._sample_tracking = p.velocity_tracking == "sample"
        self._stride = None if self._sample_tracking else StrideMemory(p.gait)
        self._world = p.cone.orientation == "world"
        self._half = p.robot.box_halves
        self._half.setflags(write=False)
        self._frame: problem.PlanFrame | None = None  # the last plan tick's window
        self._R: tuple[float, np.ndarray | None, np.ndarray | None] = (0.0, None, None)

    @property
    def horizon(self) -> int:
        return self.params.gait.horizon

    def context(self, phase: int, side: int) -> Context:
        """The (phase, side) context: prediction matrices, support layout."""
        return self.horizon_keys.command(phase, int(side)).ctx

    def parametric(self, phase: int, side: int) -> ParametricQP:
        """The prepared QP of ``phase`` [samples] with stance ``side`` at zero yaws, a map of
        the compact parameters (see [`theta`][slipwalk.mpc.controller.WalkingMPC.theta])."""
        return self.horizon_keys.zero(phase, int(side))

    def prepare(self) -> WalkingMPC:
        """Build every phase's QP data and workspace now rather than on first use."""
        for phase in range(self.params.gait.step_samples):
            for side in Side:
                entry = self.horizon_keys.command(phase, int(side))
                zero = self.horizon_keys.zero(phase, int(side))
                self.solver.workspace(entry, zero.qp(np.zeros(12 + self.horizon)))
        return self

    def reset(self) -> WalkingMPC:
        """Forget the solvers' warm starts and the stride memory of
        [`plan`][slipwalk.mpc.controller.WalkingMPC.plan] (keeps the precomputed QP data), so that
        the next run does not depend on what this controller solved before."""
        self.horizon_keys.reset()
        self.solver.reset()
        return self.new_walk()

    def new_walk(self) -> WalkingMPC:
        """Forget what [`plan`][slipwalk.mpc.controller.WalkingMPC.plan] remembers of the walk so
        far (the CoM's last stride, for ``velocity_tracking = "stride"``): the next call starts a
        walk from rest."""
        if self._stride is not None:
            self._stride = StrideMemory(self.params.gait)
        return self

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
        if type(com) is not np.ndarray or com.shape != (2, 3) or com.dtype.kind not in "iuf":
            return None
        if not (
            (
                type(command) is tuple
                and len(command) == 2
                and type(command[0]) in _SCALARS
                and type(command[1]) in _SCALARS
            )
            or (
                type(command) is np.ndarray
                and command.shape == (2,)
                and command.dtype.kind in "iuf"
            )
        ):
            return None
        if type(mu) in _SCALARS:
            if not 0 < mu <= MU_MAX:  # (NaN too)
                return None
        elif not (
            type(mu) is np.ndarray and mu.shape == (self.horizon,) and mu.dtype.kind in "iuf"
            and mu.min() > 0 and mu.max() <= MU_MAX
        ):  # fmt: skip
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
        allowed = f"a finite friction > 0, at most {MU_MAX:g}, or {N} of them (one per sample)"
        m = _floats("mu", mu, allowed)
        m = np.broadcast_to(m, (N,)) if m.ndim == 0 else m
        if m.shape != (N,) or not np.all((m > 0) & (m <= MU_MAX)):
            # 11 or more reads as a percentage; just past the limit is just past it
            big = np.all(np.isfinite(m)) and np.any(m >= MU_MAX + 1)
            hint = (
                f"shape {m.shape}" if m.shape != (N,)
                else "a friction coefficient, not a percentage" if big else ""
            )  # fmt: skip
            raise ParameterError("mu", mu, allowed, hint)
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
        if footsteps is None and self._sample_tracking and not getattr(support, "turned", False):
            if type(command) is tuple and len(command) == 3 and command[2] == 0:
                command = command[:2]
            elif type(command) is np.ndarray and command.shape == (3,) and command[2] == 0:
                command = command[:2]
            if not (hasattr(command, "__len__") and len(command) == 3):  # type: ignore[arg-type]
                self._fixed_timing()
                try:
                    theta = self.theta(com, support, command, mu)
                except ParameterError as exc:
                    if exc.field != "command":
                        raise
                    raise ParameterError("command", command, COMMAND_FORMS, exc.hint) from None
                return self._straight(theta, support.phase, int(support.side))
        self._fixed_timing()
        c = _floats("command", command, COMMAND_FORMS)
        if c.shape not in ((2,), (3,)) or not np.all(np.isfinite(c)):
            raise ParameterError("command", command, COMMAND_FORMS)
        theta = self.theta(com, support, c[:2], mu)
        steps = None if footsteps is None else self._check_footsteps(footsteps, support)
        wz = float(c[2]) if c.shape == (3,) else 0.0
        return self.tick(
            theta, (support.previous_yaw, support.stance_yaw), support.phase,
            int(support.side), wz, steps, self._stride,
        )  # fmt: skip

    def _fixed_timing(self) -> None:
        if self.params.step_timing != "fixed":
            raise ParameterError(
                "mpc.step_timing", self.params.step_timing,
                "'fixed' for WalkingMPC.plan(): an adaptive step's timing is chosen across "
                "ticks, so plan it with slipwalk.scenario.Walker (or solve_timed and a "
                "timing.StepClock), which keeps the step's clock",
            )  # fmt: skip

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

    def tick(
        self,
        base: np.ndarray,
        yaws: tuple[float, float],
        phase: int,
        side: int,
        wz: float = 0.0,
        steps: np.ndarray | None = None,
        memory: StrideMemory | None = None,
        floor: Floor | None = None,
    ) -> Plan:
        """One tick on already validated inputs, through the stages in order (the closed
        loop's entry point, with its own stride ``memory`` and ``floor``).

        base: (12 + N,) ``[com (6), stance (2), previous (2), command (vx, vy), mu (N)]``
        in the world (the command in the heading frame, the friction told at each sample:
        a ``floor`` reads its patches under the feet instead), kept by the plan (not
        copied); yaws: (previous, stance) [rad]; phase [samples]; side +1 left, -1 right;
        wz [rad/s] the commanded yaw rate; steps: (k, 3) a footstep plan's next footsteps
        (x, y, yaw), None without one (with one, the command is not used).
        """
        if steps is None and memory is None and wz == 0.0 and yaws[0] == 0.0 and yaws[1] == 0.0:
            return self._straight(base, phase, side, floor)
        H = self.horizon_keys
        g = self.params.gait
        # 1. the layout of the horizon
        frame = None
        if steps is not None:
            base[10:12] = 0.0
            frame = self._plan_frame(base, yaws, steps)
            entry = H.plan(phase, side, frame.win.steps_left)
        else:
            entry = H._entries.get((phase, side)) or H.command(phase, side)
        # 2. the friction under it
        if floor is not None:
            base[12:] = floor.assumed(
                entry.ctx.layout, base[6:8], base[8:10], base[12:], phase == 0
            )
        # 3. the rows
        if frame is not None:
            o = rows.of_plan(entry, frame.win.yaws, frame.rel, self._half, self._world)
            memo = None
        else:
            d = step_turn(wz, g)
            memo = rows.of_command(entry, yaws[0], yaws[1], d, self._half, self._world)
            o = memo.orientation
        t, new_rows = rows.turned(entry, o, rows.FOLD_AFTER if frame is not None else 1)
        # 4. the QP
        if memo is not None and memory is None and floor is None and t.S is not None:
            # a steady turn: the compact map of its folded rows, as walking straight
            R, turn = self._rotation(o.frame)
            c = memo.compact
            if c is None or c.rows is not t:
                c = memo.compact = problem.Compact(entry.oriented(), t, o.heading_end)
            qp = c.of(base, turn)
            sol, trouble = self.solver.first(entry, qp, new_rows)  # 5.
            if trouble is None:  # 6. the plan, in the world
                u = problem.to_world(cast(np.ndarray, sol.x), R)
                return Plan(
                    u, base, entry.ctx, sol.status, self.backend.name, sol.solve_time,
                    sol.iterations, (), qp, sol, o, wz,
                )  # fmt: skip
            # not verified: softened as the general path would, on this same QP (it would
            # only assemble it again and solve it a second time first)
            self.solver.check(trouble, entry, qp, sol)
            out = self.solver.softened(qp, sol, lambda: unconstrained(qp.H, qp.g))
            return Plan(
                problem.to_world(out.x, R), base, entry.ctx, out.status, self.backend.name,
                out.time, out.iterations, out.violations, qp, out.solution, o, wz,
            )  # fmt: skip
        if memo is not None and memory is not None and t.S is not None:
            # a steady stride command: its reference folded in (the windows' starts)
            plan = self._steady_stride(entry, memo, t, base, memory, new_rows, o, wz, floor)
            if plan is not None:
                return plan
        if frame is not None:
            tq = problem.plan(entry, o, t, base, frame, phase, memory, g.sample_time)
        else:
            assert memo is not None
            R, turn = self._rotation(o.frame)
            tq = problem.command(entry, memo, t, base, R, turn, memory, g.sample_time)
        # 5. the solve and its verification
        oqp = entry.oriented()
        fixed = oqp.fixed

        def world(x: np.ndarray) -> np.ndarray:
            return tq.to_world(x if fixed is None else fixed.expand(x, tq.theta, oqp.n))

        last_resort = lambda: unconstrained(tq.qp.H, tq.qp.g)  # noqa: E731
        if floor is None:
            out = self.solver.verified(entry, tq.qp, new_rows, last_resort)
        else:
            idx = entry.ctx.foot_index
            out, used, actual = self.solver.on_floor(
                entry, tq, floor, base[12:].copy(), new_rows, last_resort,
                lambda x: world(x)[idx],
            )  # fmt: skip
        # 6. the plan
        plan = Plan(
            world(out.x), base, entry.ctx, out.status, self.backend.name, out.time,
            out.iterations, out.violations, tq.qp, out.solution, o, wz,
        )  # fmt: skip
        if floor is not None:
            plan = floor.settle(plan, used, actual)
        if memory is not None:
            memory.executed(tq.displacement, tq.heading_velocity)
        return plan

    def _steady_stride(
        self, entry: Entry, memo: rows.TurnMemo, t, base: np.ndarray, memory: StrideMemory,
        new_rows: bool, o, wz: float, floor: Floor | None,
    ) -> Plan | None:  # fmt: skip
        """A stride command tick whose reference is steady and whose rows are folded, on
        [`problem.StrideCompact`][slipwalk.mpc.problem.StrideCompact]; None when it is not
        such a tick, or not verified, or its feet stand on less friction than it assumed
        (the general path plans it)."""
        N = len(o.heading_end)
        v = (float(base[10]), float(base[11]))
        ramp, steady = memory.ramp(v, memo.d, N)
        if not (steady and memo.step is not None and memo.v == v and N <= memory.stride):
            return None
        c = memo.compact
        if c is None or c.rows is not t or c.step is not memo.step:
            c = memo.compact = problem.StrideCompact(entry.oriented(), t, memo.step)
        R, turn = self._rotation(o.frame)
        qp = c.of(base, turn, R, memory.window_starts(base[[0, 3]], N))
        sol, trouble = self.solver.first(entry, qp, new_rows)
        if trouble is not None:
            return None
        u = problem.to_world(cast(np.ndarray, sol.x), R)
        plan = Plan(
            u, base, entry.ctx, sol.status, self.backend.name, sol.solve_time, sol.iterations,
            (), qp, sol, o, wz,
        )  # fmt: skip
        if floor is not None:  # verified only if its feet stand on what it assumed
            used = base[12:].copy()
            actual = floor.actual(plan.footsteps)
            if not consistent(used, actual):
                return None
            plan = floor.settle(plan, used, actual)
        memory.executed(c.displacement(o.frame, R), ramp[:, 0])
        return plan

    def _rotation(self, frame: float) -> tuple[np.ndarray | None, np.ndarray | None]:
        """world -> the stance frame at yaw ``frame``, and on the compact state
        ([`problem.turner`][slipwalk.mpc.problem.turner]); kept: every tick of a step has
        them."""
        last = self._R
        if frame == last[0]:
            return last[1], last[2]
        R = problem.rotation(frame)
        turn = None if R is None else problem.turner(R)
        self._R = (frame, R, turn)
        return R, turn

    def _plan_frame(self, base: np.ndarray, yaws: tuple[float, float], steps: np.ndarray):
        """The plan's window seen from the stance foot (the same every tick of a step: kept
        while the plan and the feet are)."""
        key = (steps.tobytes(), base[6:10].tobytes(), yaws)  # the content, not the identity
        last = self._frame
        if last is not None and last.key == key:
            return last
        g = self.params.gait
        win = footplan.window(
            (base[8], base[9], yaws[0]), (base[6], base[7], yaws[1]), steps,
            g.footsteps + 2 + EXTRA_YAWS,
        )  # fmt: skip
        R = problem.rotation(float(win.yaws[1]))
        self._frame = frame = problem.PlanFrame(key, win, R, g)
        return frame

    def _straight(
        self, base: np.ndarray, phase: int, side: int, floor: Floor | None = None
    ) -> Plan:
        """[`tick`][slipwalk.mpc.controller.WalkingMPC.tick] of feet with zero yaws and a
        per-sample reference, on its compact parameters ``base`` (12 + N,), which the plan
        keeps (not copied): the key's own rows, nothing turned, the parameters as they are."""
        H = self.horizon_keys
        entry = H._entries.get((phase, side)) or H.command(phase, side)  # 1. the layout
        zero = entry.zero
        if floor is not None:  # 2. the friction under it
            base[12:] = floor.assumed(
                entry.ctx.layout, base[6:8], base[8:10], base[12:], phase == 0
            )
        new_rows = entry.last is not zero and rows.zero(entry)  # 3. the rows: the key's own
        assert zero is not None  # a command key's
        qp = zero.qp(base)  # 4. the QP
        solver = self.solver  # 5. the solve and its verification
        if floor is None:
            sol, trouble = solver.first(entry, qp, new_rows)
            if trouble is None:
                return Plan(
                    cast(np.ndarray, sol.x), base, entry.ctx, sol.status, self.backend.name,
                    sol.solve_time, sol.iterations, (), qp, sol,
                )  # fmt: skip
            solver.check(trouble, entry, qp, sol)
            out = solver.softened(qp, sol, lambda: stop_in_place(entry.ctx, base))
        else:
            idx = entry.ctx.foot_index
            tq = problem.zero(entry, base)
            out, used, actual = solver.on_floor(
                entry, tq, floor, base[12:].copy(), new_rows,
                lambda: stop_in_place(entry.ctx, base), lambda x: x[idx],
            )  # fmt: skip
            qp = tq.qp
        plan = Plan(  # 6. the plan
            out.x, base, entry.ctx, out.status, self.backend.name, out.time, out.iterations,
            out.violations, qp, out.solution,
        )  # fmt: skip
        return plan if floor is None else floor.settle(plan, used, actual)

    def solve(self, theta: np.ndarray, phase: int, side: int) -> Plan:
        """[`plan`][slipwalk.mpc.controller.WalkingMPC.plan] of feet with zero yaws on an already
        validated ``theta`` (12 + N,), which the plan keeps a copy of; ``side`` a
        [`Side`][slipwalk.mpc.gait.Side] or its value (+1 left, -1 right)."""
        return self._straight(theta.copy(), phase, int(side))

    def timed(self, timing: tuple[int, int, int, int], side: int) -> Entry:
        """The key of an adapted step ``timing = (left, remaining, next_double,
        next_single)`` [samples] (see [`Context`][slipwalk.mpc.terms.Context]), stance
        ``side``: a layout of the fixed timing is its phase's (same QP, same workspace and
        warm start); any other one is built on first use and kept."""
        return self.horizon_keys.timed(timing, int(side))

    def solve_timed(
        self,
        theta: np.ndarray,
        side: int,
        timings: Iterable[tuple[int, int, int, int]],
        more: Callable[[float | None], bool] | None = None,
        fits: Callable[[Timing, np.ndarray, np.ndarray], bool] | None = None,
    ) -> Plan:
        """[`solve`][slipwalk.mpc.controller.WalkingMPC.solve] for the adapted steps ``timings``
        (the planned one first; any iterable, taken lazily:
        [`StepClock.candidates`][slipwalk.mpc.timing.StepClock.candidates]): the verified plan of
        least cost ``J`` (the QP's objective plus
        [`CostConstant`][slipwalk.mpc.timing.CostConstant]), its timing in
        [`Plan.timing`][slipwalk.mpc.plan.Plan.timing] and ``J`` in `Plan.cost`. ``more(J)`` (J
        of the first, None if it has no optimum) says whether the others are solved too (None:
        always). ``fits(timing, previous, footstep)`` (the swing's start and the next
        footstep, (2,) [m]: [`StepClock.fits`][slipwalk.mpc.timing.StepClock.fits]) keeps a
        plan the robot's leg cannot swing only when every one it can costs more than
        ``RISE`` times the least ``J`` of the optimal ones (plus ``FLOOR``). If no
        candidate has a verified optimum, the first one is softened as
        [`solve`][slipwalk.mpc.controller.WalkingMPC.solve] does. ``theta`` is kept by the plan
        (not copied)."""
        H = self.horizon_keys
        side = int(side)

        timing_of: dict[int, Timing] = {}  # id(entry) -> the timing it is solved for

        def candidates():
            for timing in timings:
                entry = H._entries.get((*timing, side)) or H.timed(timing, side)
                timing_of[id(entry)] = timing
                rows.zero(entry)
                yield entry, entry.zero.qp(theta)

        def walkable(entry: Entry, x: np.ndarray) -> bool:
            assert fits is not None
            return fits(timing_of[id(entry)], theta[8:10], x[entry.ctx.foot_index[0]])

        try:
            out, entry, qp = self.solver.timed(
                candidates(), theta, more, lambda e: stop_in_place(e.ctx, theta),
                None if fits is None else walkable,
            )  # fmt: skip
        except ValueError:
            raise ParameterError(
                "timings", timings, "at least one step timing (timing.StepClock)"
            ) from None
        return Plan(
            out.x, theta, entry.ctx, out.status, self.backend.name, out.time, out.iterations,
            out.violations, qp, out.solution, cost=out.cost,
        )  # fmt: skip
