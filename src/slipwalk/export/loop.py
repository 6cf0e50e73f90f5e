"""The README's receding-horizon loop, tick by tick: its inputs as text for a C program,
Python's answers, and a C program's answers read back, to compare an export.

Text the C example (``examples/c/receding_horizon.c``) reads on stdin::

    K N
    x0 y0                                     start of the CoM and the feet [m]
    vx vy dvx dvy mu_1 ... mu_N               one line per tick (K lines)

(``dvx dvy`` [m/s]: a push added to the CoM velocity before the tick plans.) It prints
one line per tick: ``status``, the CoM state after the tick's sample (``x x' x'' y y'
y''``), the jerk applied (x, y) and the planned footsteps (x, y each).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError
from ..mpc import WalkingMPC, initial_support, transition
from ..params import MPCParams
from ..scenario import Scenario

STATUS = {"optimal": 0, "recovered": 1, "degraded": 2, "fallback": 3}  # sw_mpc_plan's codes


@dataclass(frozen=True)
class Ticks:
    """The inputs of a walk of K ticks.

    start: (2,) [m] where the CoM and the feet start. commands: (K, 2) [m/s] (vx, vy).
    pushes: (K, 2) [m/s] added to the CoM velocity before tick k plans. mu: (K, N) the
    friction preview each tick is told (``mu_av`` at the end of each horizon sample).
    """

    start: np.ndarray
    commands: np.ndarray
    pushes: np.ndarray
    mu: np.ndarray

    @classmethod
    def of(cls, scenario: Scenario) -> Ticks:
        """A scenario's commands, pushes and friction preview, as the README loop (and
        ``slipwalk bench``) feeds them to ``plan()``.

        Raises:
            ParameterError: the scenario turns, starts at a yaw, follows a footstep plan
                or has terrain patches (not the axis-aligned loop the export runs).
        """
        if scenario.turning or scenario.start.yaw != 0.0 or scenario.footsteps:
            raise ParameterError(
                "scenario", scenario.name, "a straight walk (no yaw rate, start yaw or plan)"
            )
        if scenario.terrain:
            raise ParameterError(
                "friction.patch", scenario.name, "no terrain patches (the loop has no floor map)"
            )
        g = scenario.params.gait
        T, N, K = g.sample_time, g.horizon, scenario.samples
        mu_all = scenario.friction.sampled(np.arange(K + N + 1) * T)
        pushes = np.zeros((K, 2))
        for p in scenario.pushes:
            k = round(p.t / T)
            if k < K:
                pushes[k] += p.dv
        return cls(
            np.array([scenario.start.x, scenario.start.y], dtype=float),
            np.array([scenario.command.at(k * T) for k in range(K)], dtype=float).reshape(K, 2),
            pushes,
            np.array([mu_all[k + 1 : k + 1 + N] for k in range(K)]),
        )

    @property
    def n(self) -> int:
        return len(self.commands)

    def text(self) -> str:
        """The ticks in the C example's input format (every number round-trips)."""
        K, N = self.mu.shape
        lines = [f"{K} {N}", " ".join(map(repr, map(float, self.start)))]
        for c, p, m in zip(self.commands, self.pushes, self.mu, strict=True):
            lines.append(" ".join(repr(float(v)) for v in (*c, *p, *m)))
        return "\n".join(lines) + "\n"


@dataclass(frozen=True)
class Walk:
    """The answers of a walk of K ticks: status (K,) (`STATUS` codes); com (K, 2, 3)
    the state after each tick's sample; jerk (K, 2) [m/s^3]; footsteps (K, m, 2) [m] each
    tick's planned footsteps."""

    status: np.ndarray
    com: np.ndarray
    jerk: np.ndarray
    footsteps: np.ndarray

    @classmethod
    def parse(cls, text: str, footsteps: int) -> Walk:
        """A C program's output (the format of the module docstring)."""
        rows = np.array([[float(v) for v in line.split()] for line in text.splitlines() if line])
        rows = rows.reshape(-1, 9 + 2 * footsteps)
        return cls(
            rows[:, 0].astype(int), rows[:, 1:7].reshape(-1, 2, 3), rows[:, 7:9],
            rows[:, 9:].reshape(-1, footsteps, 2),
        )  # fmt: skip

    def difference(self, other: Walk) -> dict[str, float]:
        """Largest differences to ``other``: CoM position and footsteps [m], the whole CoM
        state, jerk [m/s^3]; and how many ticks' statuses differ."""
        return {
            "com": float(np.abs(self.com[:, :, 0] - other.com[:, :, 0]).max()),
            "footsteps": float(np.abs(self.footsteps - other.footsteps).max()),
            "state": float(np.abs(self.com - other.com).max()),
            "jerk": float(np.abs(self.jerk - other.jerk).max()),
            "status_mismatches": int(np.sum(self.status != other.status)),
        }


def reference_walk(params: MPCParams, ticks: Ticks, solver: str = "daqp") -> Walk:
    """Python's ``plan()`` loop (the README's) over ``ticks``, with a fresh controller."""
    mpc = WalkingMPC(params, solver)
    g = params.gait
    A, B = transition(g.sample_time)
    com = np.zeros((2, 3))
    com[:, 0] = ticks.start
    support = initial_support(g, float(ticks.start[0]), float(ticks.start[1]))
    K, m = ticks.n, g.footsteps
    status, coms = np.empty(K, dtype=int), np.empty((K, 2, 3))
    jerks, feet = np.empty((K, 2)), np.empty((K, m, 2))
    for k in range(K):
        com[:, 1] += ticks.pushes[k]
        command = (float(ticks.commands[k, 0]), float(ticks.commands[k, 1]))
        plan = mpc.plan(com, support, command, ticks.mu[k])
        com = com @ A.T + plan.jerk[:, None] * B
        support = support.advanced(g, plan.landing)
        status[k], coms[k], jerks[k], feet[k] = STATUS[plan.status], com, plan.jerk, plan.footsteps
    return Walk(status, coms, jerks, feet)
