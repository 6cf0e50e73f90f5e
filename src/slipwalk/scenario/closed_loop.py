"""The closed loop: the MPC planned one sample at a time
([`Walker`][slipwalk.scenario.closed_loop.Walker]), and
[`simulate`][slipwalk.scenario.closed_loop.simulate], the loop on the LIPM with exact integration.

Each sample: plan from the current state, apply the plan's first jerk for one sample,
advance the state exactly, log the state at the END of the sample; when a step ends,
the swing foot lands where the last plan of that step put it (with the yaw the plan
gave it), and sides switch. Start (issue 2): at rest, CoM at ``[start] x, y`` (the
origin), feet ``+-min_step_width/2`` across the heading ``[start] yaw``, the right foot
just became stance, so sample 0 is its double-support sample. With a footstep plan the
robot comes to rest once the plan's last footstep has landed: no foot lifts again.
On a simulated robot ([`slipwalk.physics`][slipwalk.physics]) the state each sample starts from is
the measured one, and the swing foot lands where it was measured to land.
"""

from __future__ import annotations

import math
import os
import time
import warnings
from dataclasses import dataclass, field, replace

import numpy as np

from ..errors import ParameterError, SlipwalkError, SlipwalkWarning, SolveError
from ..mpc.controller import WalkingMPC, as_com
from ..mpc.friction import Floor, FloorBelief, horizon_friction
from ..mpc.gait import Side, SupportState, initial_support, layout
from ..mpc.lipm import transition, zmp
from ..mpc.orientation import nearest_yaw
from ..mpc.plan import Plan, Violation
from ..mpc.terms import Indexing
from ..mpc.timing import StepClock
from ..mpc.tracking import StrideMemory
from ..params import GRAVITY
from . import estimated
from .files import Scenario

# trajectory.csv, in this order; one row per executed sample, state at its end.
COLUMNS = (
    "t", "com_x", "com_y", "com_vx", "com_vy", "com_ax", "com_ay", "zmp_x", "zmp_y",
    "rcof_x", "rcof_y", "mu_av", "mu_ground", "support_x", "support_y", "support_yaw",
    "phase", "side", "heading", "vx_ref", "vy_ref", "wz_ref", "jerk_x", "jerk_y", "target_x",
    "target_y",
    "target_yaw", "t_land", "qp_status", "solve_us", "iterations", "degraded", "violation",
    "ground_exceeded",
)  # fmt: skip
FOOTSTEP_COLUMNS = ("index", "side", "x", "y", "yaw", "t_land")
# [B] per sample, a run and its files (trajectory.csv is written from memory), less what
# grows with the horizon: the peaks measured with tracemalloc at N = 12, m = 2 were 1.4 kB
# (the paper's straight path) and 3.1 kB (turned feet, stride tracking) per sample.
RUN_BYTES = {False: 800, True: 2500}  # straight, turning
SAY_ABOVE = 1 << 30  # [B] a run that needs more says so before it starts


def memory_needed(scenario: Scenario) -> int:
    """[B] about what [`simulate`][slipwalk.scenario.closed_loop.simulate] and the run's files
    need in memory: `RUN_BYTES` per sample, plus the parameter vector and the plan it logs
    per tick (16 B per horizon sample and footstep)."""
    g = scenario.params.gait
    per_sample = RUN_BYTES[scenario.turning] + 16 * (3 * g.horizon + 4 * g.footsteps)
    return scenario.samples * per_sample


def _available_memory() -> int | None:
    """[B] the memory the system can give now (Linux: MemAvailable), None if unknown."""
    try:
        with open("/proc/meminfo", encoding="ascii") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        return os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (AttributeError, ValueError, OSError):
        return None


def check_memory(scenario: Scenario) -> None:
    """Say what a long run will need before it starts (a
    [`SlipwalkWarning`][slipwalk.errors.SlipwalkWarning] above `SAY_ABOVE`), and refuse one
    that needs more memory than the system has free (a ParameterError naming ``duration``).
    """
    need = memory_needed(scenario)
    if need <= SAY_ABOVE:
        return
    K, T = scenario.samples, scenario.params.gait.sample_time
    what = (
        f"duration = {scenario.duration:g} s is {K:,} samples of {T:g} s: the run and its "
        f"files need about {need / 2**30:.1f} GB of memory"
    )
    free = _available_memory()
    if free is not None and need > free:
        raise ParameterError(
            "duration", scenario.duration, f"a run that fits in memory ({what}; "
            f"{free / 2**30:.1f} GB free)", "shorten it, or split the run",
        )  # fmt: skip
    warnings.warn(what, SlipwalkWarning, stacklevel=4)


@dataclass
class Run:
    """A finished closed-loop run.

    samples: column name -> (K,) array, K executed samples (see ``COLUMNS``; the
    commands ``vx_ref, vy_ref`` are in the frame of the robot's ``heading`` [rad],
    ``support_yaw`` is the yaw of the sample's ZMP box and friction polygon, ``target_*``
    the next footstep planned, ``t_land`` [s] when that sample's plan lands it).
    footsteps: column name -> (F,) array; index 0 is the initial stance foot.
    initial_previous: (2,) [m] the foot that was the previous stance foot at t = 0;
    initial_previous_yaw [rad] its yaw.
    degraded: (t [s] at the start of the sample, violations) of every degraded plan.
    """

    scenario: Scenario
    solver: str
    samples: dict[str, np.ndarray]
    footsteps: dict[str, np.ndarray]
    initial_previous: np.ndarray
    wall_time: float = 0.0  # [s] the closed loop alone
    iteration_us: np.ndarray | None = None  # (K,) [us] each whole iteration of the loop
    degraded: list[tuple[float, tuple[Violation, ...]]] = field(default_factory=list)
    plans: list[Plan] = field(default_factory=list, repr=False)  # kept only if asked
    initial_previous_yaw: float = 0.0  # [rad]
    # (K,) the weight table's bin each sample was planned with (None: no table)
    weight_bins: np.ndarray | None = None

    def __getitem__(self, column: str) -> np.ndarray:
        return self.samples[column]

    @property
    def n(self) -> int:
        return len(self.samples["t"])

    @property
    def reach(self) -> float:
        """[m] how far from the support the planned footsteps can take a ZMP box: the
        gait's m steps at their longest and widest, and half the ZMP box's diagonal."""
        p = self.scenario.params
        g = p.gait
        return g.footsteps * math.hypot(g.max_step_length, g.max_step_width) + math.hypot(
            *p.robot.zmp_box
        )

    @property
    def lost(self) -> tuple[float, float] | None:
        """``(t [s], distance [m])`` at the first sample whose DCM (``c + c'/omega``) is
        farther from the sample's ZMP box than the planned footsteps reach
        ([`reach`][slipwalk.scenario.closed_loop.Run.reach]): no plan can bring the
        ZMP under it again, whatever each plan's status says (an MPC without ZMP
        centring or terminal constraint can plan such a walk optimally, sample after
        sample). None: the walk kept its CoM over its feet."""
        w = self.scenario.params.robot.omega
        d = np.hypot(
            self["com_x"] + self["com_vx"] / w - self["support_x"],
            self["com_y"] + self["com_vy"] / w - self["support_y"],
        )
        out = np.flatnonzero(~(d <= self.reach))  # a NaN state is lost too
        return None if not len(out) else (float(self["t"][out[0]]), float(d[out[0]]))

    def to_pandas(self):
        """The samples as a pandas DataFrame: one row per executed sample, the columns of
        ``samples`` (see ``COLUMNS``). Needs pandas (``pip install 'slipwalk[pandas]'``)."""
        try:
            import pandas as pd
        except ImportError as exc:
            raise SlipwalkError(
                "Run.to_pandas needs pandas: pip install 'slipwalk[pandas]'"
            ) from exc
        return pd.DataFrame(self.samples)


COM_FORMS = (
    "a finite CoM state: (2, 3), rows x, y of (position, velocity, acceleration), or (6,) "
    "[x, x', x'', y, y', y''] [m, m/s, m/s^2]"
)


def com_state(com: object) -> np.ndarray:
    """(6,) ``[x, x', x'', y, y', y'']`` of a (2, 3) or (6,) CoM state, or a
    [`ParameterError`][slipwalk.errors.ParameterError] naming ``com``."""
    if type(com) is np.ndarray and com.dtype == np.float64 and com.size == 6:
        c = com  # the usual case, checked below in one pass
    else:
        try:
            c = np.asarray(com)
            if c.dtype.kind not in "biuf":
                raise TypeError(c.dtype)
            c = c.astype(float)
        except (TypeError, ValueError, OverflowError):
            raise ParameterError("com", com, COM_FORMS) from None
    if c.shape not in ((6,), (2, 3)) or not math.isfinite(float(c.reshape(-1) @ c.reshape(-1))):
        raise ParameterError("com", com, COM_FORMS)
    return c.reshape(6)


def fixed_timing_reasons(
    scenario: Scenario, support: SupportState | None = None, estimated: object = None
) -> list[str]:
    """Why ``scenario`` keeps the fixed step timing, in words (empty: it may adapt it):
    the five things adaptive timing does not plan (issue 27, item 5)."""
    out = []
    if scenario.start.yaw != 0.0 or scenario.command.turns or (support and support.turned):
        out.append("turns (a start yaw or a yaw rate wz)")
    if scenario.footsteps:
        out.append("follows a footstep plan ([[footstep]])")
    if scenario.params.velocity_tracking != "sample":
        out.append("tracks its velocity per stride ([mpc] velocity_tracking)")
    if scenario.terrain:
        out.append("has friction patches ([[friction.patch]])")
    if estimated is not None or scenario.estimation.online:
        out.append('estimates the floor on line ([friction] estimate = "online")')
    return out


class Walker:
    """The MPC side of a closed loop, one sample at a time.

    [`plan`][slipwalk.scenario.closed_loop.Walker.plan] plans the next sample from the CoM state at
    its start (measured, on a robot); [`end`][slipwalk.scenario.closed_loop.Walker.end] logs the
    state at its end and, when the step ends, lands the swing foot (on the plan's footstep, or where
    it was measured to land); [`run`][slipwalk.scenario.closed_loop.Walker.run] is the
    [`Run`][slipwalk.scenario.closed_loop.Run] of the samples executed so far.
    [`simulate`][slipwalk.scenario.closed_loop.simulate] drives it on the LIPM;
    [`slipwalk.physics`][slipwalk.physics] drives it from MuJoCo's measurements.

    Args:
        scenario: what to walk.
        mpc: a controller built with the scenario's params (None: a new one).
        keep_plans: keep every [`Plan`][slipwalk.mpc.plan.Plan] in `Run.plans`.
        support: where the feet start (None: the scenario's start).
        solver: the backend of a new controller.
        oriented: log every tick's yaws and turned frames (None: only when the scenario
            turns, follows a footstep plan or tracks per stride, or a foot has a yaw); every
            tick is planned by the one per-tick path of
            [`WalkingMPC.tick`][slipwalk.mpc.controller.WalkingMPC.tick] either way.
        friction: what the loop believes of the floor (a friction estimator): each
            tick's horizon friction is what it says under the feet, the scenario's
            schedule and patches its prior (None: the scenario's, as told). With
            ``[friction] adapt_delta`` a sample is planned with that delta while the
            belief is uncertain (``adapted`` (K,) bool says which were). With a
            weight table (``[weights] table``) each sample is planned with the weights of
            the bin of the lowest friction told under its horizon (on a terrain or with a
            belief, also of the friction the last plan assumed): one controller per bin,
            built when first needed; ``bins`` (K,) says which.
    """

    def __init__(
        self,
        scenario: Scenario,
        mpc: WalkingMPC | None = None,
        keep_plans: bool = False,
        support: SupportState | None = None,
        solver: str = "daqp",
        oriented: bool | None = None,
        friction: FloorBelief | None = None,
    ) -> None:
        if not isinstance(scenario, Scenario):
            raise ParameterError("scenario", scenario, "a Scenario (slipwalk.load(name or path))")
        params = scenario.params
        gait = params.gait
        check_memory(scenario)  # before anything of the run's size is allocated
        for message in scenario.late_changes():
            warnings.warn(message, SlipwalkWarning, stacklevel=3)
        mpc = mpc if mpc is not None else WalkingMPC(params, solver)
        if not isinstance(mpc, WalkingMPC) or mpc.params != params:
            raise ParameterError(
                "mpc", mpc, "None or a WalkingMPC built with the scenario's params"
            )
        start = scenario.start
        support = (
            support if support is not None else initial_support(gait, start.x, start.y, start.yaw)
        )
        if not isinstance(support, SupportState):
            raise ParameterError("initial", support, "a SupportState or None")
        support.check_phase(gait)
        self.scenario, self.mpc, self.keep_plans = scenario, mpc, keep_plans
        self.friction = friction
        # adapt_delta: a second controller, planned with while the estimate is uncertain
        self.cautious = (
            estimated.adapted_mpc(scenario, mpc.backend.name, mpc.on_infeasible)
            if friction is not None
            else None
        )
        self.adapted = np.zeros(scenario.samples, dtype=bool)
        self.table = scenario.weight_table
        self.bins = np.full(scenario.samples, -1, dtype=int)
        self._bank: dict[int, WalkingMPC] = {}
        self.first = support
        T, N, K, m = gait.sample_time, gait.horizon, scenario.samples, gait.footsteps
        self.T, self.N, self.K, self.S, self.m = T, N, K, gait.step_samples, m
        self.oriented = bool(scenario.turning or support.turned) if oriented is None else oriented
        self.adaptive = params.step_timing == "adaptive"
        if self.adaptive and (self.oriented or scenario.terrain or friction is not None):
            raise ParameterError(
                "mpc.step_timing",
                params.step_timing,
                f"'fixed' for this run: it {' and '.join(fixed_timing_reasons(scenario, support, friction))} "
                "(adaptive step timing plans the axis-aligned MPC on a known floor only: "
                "no turning, footstep plan, stride tracking, friction patches or online "
                "estimation)",
            )
        self.mu_plan = scenario.friction.sampled(np.arange(K + N + 1) * T)
        self.stance, self.previous = np.array(support.stance), np.array(support.previous)
        self.yaws = (support.previous_yaw, support.stance_yaw)
        self.side, self.phase = int(support.side), support.phase
        # adaptive: the step's timing as the plans choose it; the phase then counts the
        # step's samples so far (beyond S if it is longer)
        self.step_clock = (
            StepClock(gait, self.phase, params.robot.swing_acceleration) if self.adaptive else None
        )
        self.timings = np.empty((K, 4), dtype=int)
        self.k = 0  # samples executed
        self.idx = Indexing(N, m)
        n = self.idx.n
        self.thetas = np.empty((K, 12 + N))  # what each tick planned from
        self.us, self.coms = np.empty((K, n)), np.empty((K, 2, 3))
        self.phases, self.sides = np.empty(K, dtype=int), np.empty(K, dtype=int)
        self.solve_us, self.iterations = np.empty(K), np.empty(K)
        self.status = np.empty(K, dtype=object)
        self.tick_us = np.empty(K)
        self.degraded: list = []
        self.plans: list[Plan] = []
        self.ticks: list = []  # oriented: each tick's (orientation, layout, yaw rate)
        self.feet = [(0, Side(self.side).label, *self.stance, self.yaws[1], 0.0)]
        self.floor = None  # the friction under the horizon read on a floor of patches
        if scenario.terrain or friction is not None:
            half = params.robot.half_foot
            self.floor = Floor(scenario.terrain, half, friction)  # guesses: the stance foot
        self._plan: Plan | None = None
        if self.oriented:
            self.plan_steps = (
                np.array([(f.x, f.y, f.yaw) for f in scenario.footsteps])
                if scenario.footsteps
                else None
            )
            self.landed = 0  # footsteps of the plan that have landed
            self.memory = StrideMemory(gait) if params.velocity_tracking == "stride" else None
            self.commands = [scenario.command.full(k * T) for k in range(K)]
            commands = np.array([c[:2] for c in self.commands]).reshape(K, 2)
        else:
            commands = np.array([scenario.command.at(k * T) for k in range(K)]).reshape(K, 2)
        self.thetas[:, 10:12] = commands  # each tick's parameters, filled as it plans
        for i in range(N):
            self.thetas[:, 12 + i] = self.mu_plan[1 + i : 1 + i + K]
        A, B = transition(T)
        # one sample of both axes as one product: [s_x; s_y] <- step @ [s_x; s_y; u]
        self.step_matrix = step = np.zeros((6, 6 + n))
        step[:3, :3] = step[3:, 3:6] = A
        step[:3, 6 + self.idx.jerk(0).start], step[3:, 6 + self.idx.jerk(1).start] = B, B
        self._clock = time.perf_counter
        self._started = self._last = self._clock()

    @property
    def done(self) -> bool:
        """Whether every sample of the scenario has been executed."""
        return self.k >= self.K

    @property
    def single_support(self) -> bool:
        """Whether the sample planned last (about to be planned, before it is) is a
        single-support one."""
        if self.step_clock is not None:
            return self.step_clock.single
        return self.phase >= self.scenario.params.gait.ds_samples

    @property
    def lands(self) -> bool:
        """Whether the swing foot lands at the end of the sample planned last."""
        if self.step_clock is not None:
            return self.step_clock.lands
        return self.phase + 1 == self.S and not self.at_rest

    @property
    def at_rest(self) -> bool:
        """Whether the footstep plan has run out (no foot lifts any more)."""
        return self.oriented and self.plan_steps is not None and self.landed >= len(self.plan_steps)

    @property
    def current(self) -> Plan:
        """The last plan."""
        if self._plan is None:
            raise SlipwalkError("the walker has not planned yet: call plan() first")
        return self._plan

    def target(self) -> np.ndarray:
        """(3,) [m, m, rad] where the last plan puts the swing foot (x, y, yaw)."""
        u = self.current.u
        fx, fy = self.idx.foot(0).start, self.idx.foot(1).start
        o = self.current.orientation
        yaw = float(o.yaws[2]) if o is not None else 0.0
        return np.array([u[fx], u[fy], yaw])

    def plan(self, com: np.ndarray) -> Plan:
        """Plan sample `k` from the CoM state ``com`` at its start: (2, 3), rows x, y of
        (position, velocity, acceleration), as [`WalkingMPC.plan`][slipwalk.mpc.controller.WalkingMPC.plan]
        takes it, or (6,) ``[x, x', x'', y, y', y'']``. Raises
        [`ParameterError`][slipwalk.errors.ParameterError] naming ``com`` for any other shape or
        a non-finite value, [`SolveError`][slipwalk.errors.SolveError], with the time, only for a
        controller built with ``on_infeasible="raise"``."""
        com = com_state(com)
        k, mpc = self.k, self.mpc
        if self.table is not None:
            mpc = self._weighted(k)
        if self.cautious is not None and self.friction is not None:
            if self.friction.uncertain():
                mpc, self.adapted[k] = self.cautious, True
        try:
            if self.oriented:
                plan = self._plan_oriented(mpc, k, com)
            else:
                theta = self.thetas[k]
                theta[:6] = com
                theta[6:8] = self.stance
                theta[8:10] = self.previous
                if self.step_clock is not None:
                    c = self.step_clock
                    plan = mpc.solve_timed(theta.copy(), self.side, c.candidates(), c.more, c.fits)
                    self.timings[k] = timing = plan.timing
                    c.chose(timing, plan.cost, plan.footsteps[0])
                else:  # the tick of zero yaws, on the parameters kept in thetas[k]
                    plan = mpc.tick(theta, (0.0, 0.0), self.phase, self.side, floor=self.floor)
        except SolveError as exc:
            raise SolveError(
                f"at t = {k * self.T:.3f} s: {exc}", exc.status, exc.problem, exc.solution,
                exc.violations,
            ) from exc  # fmt: skip
        self.us[k], self.phases[k], self.sides[k] = plan.u, self.phase, self.side
        self.status[k], self.solve_us[k] = plan.status, plan.solve_time * 1e6
        self.iterations[k] = -1 if plan.iterations is None else plan.iterations
        if plan.violations:
            self.degraded.append((k * self.T, plan.violations))
        if self.keep_plans:
            self.plans.append(plan)
        self._plan = plan
        return plan

    def _weighted(self, k: int) -> WalkingMPC:
        """The controller of sample ``k``'s weight bin (see the class's docstring)."""
        assert self.table is not None
        mu = float(self.mu_plan[k + 1 : k + 1 + self.N].min())
        if k > 0 and (self.scenario.terrain or self.friction is not None):
            mu = min(mu, float(self.thetas[k - 1, 12:].min()))  # what the last plan assumed
        b = self.bins[k] = self.table.index(mu)
        mpc = self._bank.get(b)
        if mpc is None:
            p = self.mpc.params
            w = self.table.weights(mu, p.weights)
            same = w == p.weights
            mpc = (
                self.mpc
                if same
                else WalkingMPC(
                    replace(p, weights=w), self.mpc.backend.name, self.mpc.on_infeasible
                )
            )
            self._bank[b] = mpc
        return mpc

    def _plan_oriented(self, mpc: WalkingMPC, k: int, com: np.ndarray) -> Plan:
        steps = None if self.plan_steps is None else self.plan_steps[self.landed :]
        theta = self.thetas[k]
        theta[:6] = com
        theta[6:8] = self.stance
        theta[8:10] = self.previous
        plan = mpc.tick(
            theta, self.yaws, self.phase, self.side, self.commands[k][2], steps, self.memory,
            self.floor,
        )  # fmt: skip
        self.ticks.append((plan.orientation, plan.ctx.layout, plan.yaw_rate))
        return plan

    def predict(self, com: np.ndarray) -> np.ndarray:
        """(6,) the LIPM's state at the end of the sample from ``com`` (6,) at its start,
        under the last plan's jerk."""
        return self.step_matrix @ np.concatenate([com, self.current.u])

    def end(self, com: np.ndarray, landed: np.ndarray | None = None) -> None:
        """The sample planned last ends with the CoM state ``com`` (6,); when the step
        ends the swing foot lands at ``landed`` (x, y[, yaw]) [m, m, rad] (a measured
        landing; None: on the plan's footstep)."""
        k = self.k
        self.coms[k] = com.reshape(2, 3)
        self.phase += 1
        ends = self.phase == self.S if self.step_clock is None else self.step_clock.advance()
        if ends:  # the step ends: the swing foot lands
            self.phase = 0
            if not self.at_rest:
                planned = self.target()
                target = planned if landed is None else np.asarray(landed, dtype=float)
                self.previous, self.stance = self.stance, target[:2].copy()
                if self.oriented:
                    # a measured yaw is known modulo 2 pi; the plan's yaws are unwrapped
                    yaw = nearest_yaw(float(target[2]), planned[2]) if len(target) > 2 else 0.0
                    self.yaws = (self.yaws[1], yaw)
                    self.landed += 1
                self.side = -self.side
                self.feet.append(
                    (len(self.feet), Side(self.side).label, *self.stance, self.yaws[1],
                     (k + 1) * self.T)
                )  # fmt: skip
            # else: at rest on the plan's last two feet, no foot lifts
        self.k += 1
        now = self._clock()
        self.tick_us[k] = (now - self._last) * 1e6
        self._last = now

    def run(self) -> Run:
        """The [`Run`][slipwalk.scenario.closed_loop.Run] of the samples executed so far."""
        K, scenario = self.k, self.scenario
        wall = self._last - self._started
        thetas, us, coms = self.thetas[:K], self.us[:K], self.coms[:K]
        if self.oriented:
            samples = _columns(
                scenario, thetas, us, coms, self.phases[:K], self.sides[:K], self.idx,
                [t[1] for t in self.ticks[:K]],
            )  # fmt: skip
            o = [t[0] for t in self.ticks[:K]]  # None: zero yaws
            samples["support_yaw"] = np.array([q.phi[0] + q.frame if q else 0.0 for q in o])
            samples["target_yaw"] = np.array([q.yaws[2] if q else 0.0 for q in o])
            samples["wz_ref"] = np.array([t[2] for t in self.ticks[:K]])
            samples["heading"] = np.array([q.heading_end[0] + q.frame if q else 0.0 for q in o])
            samples["t_land"] = (np.arange(K) + self.S - self.phases[:K]) * self.T
        else:
            gait = scenario.params.gait
            if self.adaptive:
                ts = self.timings[:K]
                remaining = ts[:, 1]
                layouts = [
                    layout(gait, gait.ds_samples - int(a), int(b), int(c), int(d))
                    for a, b, c, d in ts
                ]
            else:
                remaining, layouts = self.S - self.phases[:K], None
            samples = _columns(
                scenario, thetas, us, coms, self.phases[:K], self.sides[:K], self.idx, layouts
            )
            samples["t_land"] = (np.arange(K) + remaining) * self.T
            zeros = np.zeros(K)
            for c in ("support_yaw", "wz_ref", "target_yaw", "heading"):
                samples[c] = zeros
        out = _finish(
            scenario, self.mpc, samples, self.status[:K], self.solve_us[:K], self.iterations[:K],
            self.degraded, self.plans, self.feet, np.array(self.first.previous),
            self.first.previous_yaw, wall, self.tick_us[:K],
        )  # fmt: skip
        if self.table is not None:
            out.weight_bins = self.bins[:K].copy()
        return out


def simulate(
    scenario: Scenario,
    solver: str = "daqp",
    mpc: WalkingMPC | None = None,
    keep_plans: bool = False,
    initial: SupportState | None = None,
    com0: np.ndarray | None = None,
) -> Run:
    """Run ``scenario`` in closed loop on the LIPM (a
    [`Walker`][slipwalk.scenario.closed_loop.Walker] whose state is advanced exactly; the scenario's
    pushes jump the CoM velocity).

    Args:
        scenario: what to walk: robot, gait, weights, friction, commands or a footstep
            plan, pushes, duration ([`slipwalk.scenario.load`][slipwalk.scenario.load] reads
            one from a file). With ``[friction] estimate = "online"`` the MPC plans with the
            friction estimator, which reads the soles of the LIPM's slip model
            ([`estimated`][slipwalk.scenario.estimated]).
        solver: QP solver name (any case).
        mpc: reuse a controller (its precomputation) instead of building one; it must
            have been built with the scenario's params.
        keep_plans: keep every tick's [`Plan`][slipwalk.mpc.plan.Plan] in ``Run.plans``.
        initial: start from another support state than the scenario's start (tests use
            this for mirrored runs).
        com0: start from another (2, 3) CoM state than the scenario's rest.

    Returns:
        The [`Run`][slipwalk.scenario.closed_loop.Run]: one row per executed sample (K =
        duration / T, the state at the END of each sample; columns ``COLUMNS``), the
        landed footsteps, the degraded plans. Warns
        ([`SlipwalkWarning`][slipwalk.errors.SlipwalkWarning]) about a change after the end of
        the run or plan steps it does not reach.

    Raises:
        ParameterError: ``scenario``, ``mpc`` or ``initial`` is not what it should be.
        SolveError: with the time, only for a controller built with
            ``on_infeasible="raise"``.
    """
    if not isinstance(scenario, Scenario):
        raise ParameterError("scenario", scenario, "a Scenario (slipwalk.load(...))")
    estimator = estimated.estimator_of(scenario)
    walker = Walker(scenario, mpc, keep_plans, initial, solver, friction=estimator)
    start = scenario.start
    com = np.zeros(6)  # [x, x', x'', y, y', y'']
    com[0], com[3] = start.x, start.y
    com = com if com0 is None else as_com(com0).ravel()
    T = scenario.params.gait.sample_time
    pushes = {round(p.t / T): np.array(p.dv) for p in scenario.pushes}
    if estimator is not None:
        readings = estimated.repeat(scenario.estimation.params)
    seen = None  # the slip model's readings at the end of the last sample
    while not walker.done:
        if walker.k in pushes:
            com[[1, 4]] += pushes[walker.k]
        walker.plan(com)
        if estimator is not None and seen is not None:
            # a sole that starts to slide at a sample's end is detected readings later,
            # after the plan made at that instant: a robot's loop plans it without knowing
            for _ in range(readings):
                estimator.observe(*seen)
        com = walker.predict(com)
        if estimator is not None:  # the slip model's readings of the sample's soles
            feet = {"stance": walker.stance.copy()}
            if not walker.single_support:
                feet["previous"] = walker.previous.copy()
            t = (walker.k + 1) * T
            seen = (t, estimated.lipm_readings(scenario, feet, com[[2, 5]], t))
        walker.end(com)
    return walker.run()


def _finish(
    scenario, mpc, samples, status, solve_us, iterations, degraded, plans, feet,
    first_previous, first_previous_yaw, wall, tick_us,
) -> Run:  # fmt: skip
    """The [`Run`][slipwalk.scenario.closed_loop.Run] from what a loop logged."""
    T, K = scenario.params.gait.sample_time, len(status)
    samples["qp_status"], samples["solve_us"], samples["iterations"] = status, solve_us, iterations
    # a fallback plan (even the softened QP failed) counts as degraded, violations or not
    samples["degraded"] = np.array([s in ("degraded", "fallback") for s in status], dtype=int)
    worst = {round(t / T): max(v, key=lambda v: v.amount) for t, v in degraded}
    samples["violation"] = np.array(
        [
            f"{w.constraint}[{w.sample}]={w.amount:.3g}" if (w := worst.get(k)) else ""
            for k in range(K)
        ],
        dtype=object,
    )
    cols = list(zip(*feet))
    footsteps = {
        "index": np.array(cols[0], dtype=int),
        "side": np.array(cols[1], dtype=object),
        "x": np.array(cols[2], dtype=float),
        "y": np.array(cols[3], dtype=float),
        "yaw": np.array(cols[4], dtype=float),
        "t_land": np.array(cols[5], dtype=float),
    }
    run = Run(
        scenario, mpc.backend.name, {}, footsteps, first_previous, wall, tick_us, degraded, plans,
        float(first_previous_yaw),
    )  # fmt: skip
    run.samples = {c: samples[c] for c in COLUMNS}
    return run


def _columns(scenario, thetas, us, coms, phases, sides, idx, layouts=None) -> dict[str, np.ndarray]:
    """The per-sample columns that follow from what each tick planned and did; layouts:
    each tick's support layout (default: that of its phase)."""
    params = scenario.params
    K, T = len(thetas), params.gait.sample_time
    t = (np.arange(K) + 1) * T
    out = {"t": t}
    if layouts is None:
        layouts = [layout(params.gait, int(p)) for p in phases]
    # centre of the box of each executed sample: row 0 of that tick's layout
    w0 = np.array([lay.weights[0] for lay in layouts])
    for a, ax in enumerate("xy"):
        out[f"com_{ax}"], out[f"com_v{ax}"], out[f"com_a{ax}"] = coms[:, a].T
        out[f"zmp_{ax}"] = zmp(coms[:, a], params.robot.pendulum_height)
        out[f"rcof_{ax}"] = coms[:, a, 2] / GRAVITY
        out[f"v{ax}_ref"] = thetas[:, 10 + a]
        out[f"jerk_{ax}"] = us[:, idx.jerk(a).start]
        out[f"target_{ax}"] = us[:, idx.foot(a).start]
        feet = np.column_stack([thetas[:, 8 + a], thetas[:, 6 + a], us[:, idx.foot(a)]])
        out[f"support_{ax}"] = np.einsum("kj,kj->k", w0, feet)
    out["mu_av"] = thetas[:, 12]
    out["mu_ground"] = scenario.real_ground.sampled(t)
    terrain = scenario.real_terrain
    if terrain:  # the floor under the feet each executed sample stood on
        half, N = params.robot.half_foot, params.gait.horizon
        for k in range(K):  # row 0 of the horizon rule: the executed sample's own feet
            planned = np.column_stack([us[k, idx.foot(0)], us[k, idx.foot(1)]])
            feet = np.vstack([thetas[k, 8:10], thetas[k, 6:8], planned])
            ground = np.full(N, out["mu_ground"][k])
            out["mu_ground"][k] = horizon_friction(terrain, layouts[k], feet, half, ground)[0]
    ds = np.array([lay.double_support[0] for lay in layouts], dtype=bool)
    out["phase"] = np.where(ds, "DS", "SS").astype(object)
    out["side"] = np.array([Side(int(s)).label for s in sides], dtype=object)
    need = np.hypot(out["rcof_x"], out["rcof_y"])
    out["ground_exceeded"] = (need > out["mu_ground"] + 1e-9).astype(int)
    return out


__all__ = ["COLUMNS", "FOOTSTEP_COLUMNS", "Run", "Walker", "simulate"]
