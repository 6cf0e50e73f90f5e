"""The README's receding-horizon loop, tick by tick: its inputs as text for a C program,
Python's answers, and a C program's answers read back, to compare an export.

Text the C example (``examples/c/receding_horizon.c``) reads on stdin::

    K N P                                     ticks, horizon, footsteps of a plan (-1: none)
    x0 y0 yaw0                                where the robot starts [m, m, rad]
    x y yaw                                   P lines: the footstep plan (world frame)
    vx vy wz dvx dvy mu_1 ... mu_N            one line per tick (K lines)

(``dvx dvy`` [m/s]: a push added to the CoM velocity before the tick plans.) It prints
one line per tick: ``status``, the CoM state after the tick's sample (``x x' x'' y y'
y''``), the jerk applied (x, y), the planned footsteps (x, y, yaw each) and the samples
until the swing foot lands.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from ..mpc import SupportState, WalkingMPC, initial_support, transition
from ..mpc.timing import StepClock
from ..params import MPCParams
from ..scenario import Scenario

STATUS = {"optimal": 0, "recovered": 1, "degraded": 2, "fallback": 3}  # sw_mpc_plan's codes


@dataclass(frozen=True)
class Ticks:
    """The inputs of a walk of K ticks.

    start: (3,) [m, m, rad] where the CoM and the feet start, and their heading.
    commands: (K, 3) [m/s, m/s, rad/s] (vx, vy, wz) in the heading frame. pushes: (K, 2)
    [m/s] added to the CoM velocity before tick k plans. mu: (K, N) the friction each tick
    is told (``mu_av`` at the end of each horizon sample). plan: (P, 3) a footstep plan
    (x, y, yaw) [m, m, rad] (None: the commands are walked).
    """

    start: np.ndarray
    commands: np.ndarray
    pushes: np.ndarray
    mu: np.ndarray
    plan: np.ndarray | None = None

    @classmethod
    def of(cls, scenario: Scenario) -> Ticks:
        """A scenario's commands, pushes, footstep plan and friction preview (the
        schedule's: a floor map's patches or an estimator's correction are the caller's
        ``mu``, as for ``plan()``), as the README loop (and ``slipwalk bench``) feeds them."""
        g = scenario.params.gait
        T, N, K = g.sample_time, g.horizon, scenario.samples
        mu_all = scenario.friction.sampled(np.arange(K + N + 1) * T)
        pushes = np.zeros((K, 2))
        for p in scenario.pushes:
            k = round(p.t / T)
            if k < K:
                pushes[k] += p.dv
        s = scenario.start
        plan = None
        if scenario.footsteps:
            plan = np.array([(f.x, f.y, f.yaw) for f in scenario.footsteps], dtype=float)
        return cls(
            np.array([s.x, s.y, s.yaw], dtype=float),
            np.array([scenario.command.full(k * T) for k in range(K)], dtype=float).reshape(K, 3),
            pushes,
            np.array([mu_all[k + 1 : k + 1 + N] for k in range(K)]),
            plan,
        )

    @property
    def n(self) -> int:
        return len(self.commands)

    def text(self) -> str:
        """The ticks in the C example's input format (every number round-trips)."""
        K, N = self.mu.shape
        P = -1 if self.plan is None else len(self.plan)
        row = lambda v: " ".join(repr(float(x)) for x in v)  # noqa: E731
        lines = [f"{K} {N} {P}", row(self.start)]
        lines += [row(step) for step in (self.plan if self.plan is not None else [])]
        for c, p, m in zip(self.commands, self.pushes, self.mu, strict=True):
            lines.append(row((*c, *p, *m)))
        return "\n".join(lines) + "\n"

    def with_drop(self, at: int, factor: float) -> Ticks:
        """The same walk told, from tick ``at`` on, ``factor`` times the friction at every
        sample of the horizon (a drop that comes unannounced)."""
        mu = self.mu.copy()
        mu[at:] *= factor
        return dataclasses.replace(self, mu=mu)


@dataclass(frozen=True)
class Walk:
    """The answers of a walk of K ticks: status (K,) (`STATUS` codes); com (K, 2, 3)
    the state after each tick's sample; jerk (K, 2) [m/s^3]; footsteps (K, m, 3) [m, m,
    rad] each tick's planned footsteps; remaining (K,) [samples] until the swing foot
    lands."""

    status: np.ndarray
    com: np.ndarray
    jerk: np.ndarray
    footsteps: np.ndarray
    remaining: np.ndarray

    @classmethod
    def parse(cls, text: str, footsteps: int) -> Walk:
        """A C program's output (the format of the module docstring)."""
        rows = np.array([[float(v) for v in line.split()] for line in text.splitlines() if line])
        rows = rows.reshape(-1, 10 + 3 * footsteps)
        return cls(
            rows[:, 0].astype(int), rows[:, 1:7].reshape(-1, 2, 3), rows[:, 7:9],
            rows[:, 9:-1].reshape(-1, footsteps, 3), rows[:, -1].astype(int),
        )  # fmt: skip

    def difference(self, other: Walk) -> dict[str, float]:
        """Largest differences to ``other``: CoM position and footsteps [m], footstep yaws
        [rad], the whole CoM state, jerk [m/s^3]; and how many ticks' statuses and
        landing times differ."""
        return {
            "com": float(np.abs(self.com[:, :, 0] - other.com[:, :, 0]).max()),
            "footsteps": float(np.abs(self.footsteps[:, :, :2] - other.footsteps[:, :, :2]).max()),
            "yaw": float(np.abs(self.footsteps[:, :, 2] - other.footsteps[:, :, 2]).max()),
            "state": float(np.abs(self.com - other.com).max()),
            "jerk": float(np.abs(self.jerk - other.jerk).max()),
            "status_mismatches": int(np.sum(self.status != other.status)),
            "remaining_mismatches": int(np.sum(self.remaining != other.remaining)),
        }


def reference_walk(params: MPCParams, ticks: Ticks, solver: str = "daqp") -> Walk:
    """Python's ``plan()`` loop (the README's) over ``ticks``, with a fresh controller: the
    commands, or the footstep plan (``footsteps=`` the steps still to land; at rest once it
    has run out); with adaptive step timing the closed loop's ``solve_timed`` and its
    [`StepClock`][slipwalk.mpc.timing.StepClock] (``plan()`` does not adapt the timing)."""
    mpc = WalkingMPC(params, solver)
    g = params.gait
    A, B = transition(g.sample_time)
    com = np.zeros((2, 3))
    com[:, 0] = ticks.start[:2]
    x0, y0, yaw0 = (float(v) for v in ticks.start)
    support = initial_support(g, x0, y0, yaw0)
    K, m, S = ticks.n, g.footsteps, g.step_samples
    clock = StepClock(g, support.phase) if params.step_timing == "adaptive" else None
    status, coms = np.empty(K, dtype=int), np.empty((K, 2, 3))
    jerks, feet, remaining = np.empty((K, 2)), np.empty((K, m, 3)), np.empty(K, dtype=int)
    landed = 0
    for k in range(K):
        com[:, 1] += ticks.pushes[k]
        c = ticks.commands[k]
        if clock is not None:
            theta = np.concatenate(
                [com.ravel(), support.stance, support.previous, c[:2], ticks.mu[k]]
            )
            plan = mpc.solve_timed(theta, int(support.side), clock.candidates(), clock.more)
            clock.chose(plan.timing, plan.cost)
        elif ticks.plan is not None:
            plan = mpc.plan(com, support, tuple(c), ticks.mu[k], footsteps=ticks.plan[landed:])
        else:
            plan = mpc.plan(com, support, tuple(c), ticks.mu[k])
        com = com @ A.T + plan.jerk[:, None] * B
        status[k], coms[k], jerks[k] = STATUS[plan.status], com, plan.jerk
        feet[k, :, :2], feet[k, :, 2], remaining[k] = (
            plan.footsteps,
            plan.footstep_yaws,
            plan.remaining,
        )
        if clock is not None:
            if clock.advance():
                x, y, yaw = plan.landing
                support = SupportState((x, y), support.stance, support.side.other, 0, yaw,
                                       support.stance_yaw)  # fmt: skip
            else:
                support = dataclasses.replace(support, phase=support.phase + 1)
        elif ticks.plan is not None and support.phase == S - 1 and landed >= len(ticks.plan):
            support = dataclasses.replace(support, phase=0)  # at rest: no foot lifts
        else:
            landed += ticks.plan is not None and support.phase == S - 1
            support = support.advanced(g, plan.landing)
    return Walk(status, coms, jerks, feet, remaining)
