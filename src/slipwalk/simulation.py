"""Closed loop on the LIPM with exact integration.

Each sample: plan from the current state, apply the plan's first jerk for one sample,
advance the state exactly, log the state at the END of the sample; when a step ends,
the swing foot lands where the last plan of that step put it, and sides switch.
Start (issue 2): at rest, CoM at the origin, feet at ``(0, +-min_step_width/2)``, the
right foot just became stance, so sample 0 is its double-support sample.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from .errors import SolveError
from .gait import Side, SupportState, initial_support
from .lipm import transition
from .mpc import WalkingMPC
from .params import GRAVITY
from .scenario import Scenario

# trajectory.csv, in this order; one row per executed sample, state at its end.
COLUMNS = (
    "t", "com_x", "com_y", "com_vx", "com_vy", "com_ax", "com_ay", "zmp_x", "zmp_y",
    "rcof_x", "rcof_y", "mu_av", "mu_ground", "support_x", "support_y", "phase", "side",
    "vx_ref", "vy_ref", "jerk_x", "jerk_y", "target_x", "target_y", "qp_status", "solve_us",
    "iterations",
)  # fmt: skip
FOOTSTEP_COLUMNS = ("index", "side", "x", "y", "t_land")


@dataclass
class Run:
    """A finished closed-loop run.

    samples: column name -> (K,) array, K executed samples (see ``COLUMNS``).
    footsteps: column name -> (F,) array; index 0 is the initial stance foot.
    initial_previous: (2,) [m] the foot that was the previous stance foot at t = 0.
    """

    scenario: Scenario
    solver: str
    samples: dict[str, np.ndarray]
    footsteps: dict[str, np.ndarray]
    initial_previous: np.ndarray
    wall_time: float = 0.0  # [s] the whole loop
    plans: list = field(default_factory=list, repr=False)  # kept only if asked

    def __getitem__(self, column: str) -> np.ndarray:
        return self.samples[column]

    @property
    def n(self) -> int:
        return len(self.samples["t"])


def simulate(
    scenario: Scenario,
    solver: str = "daqp",
    mpc: WalkingMPC | None = None,
    keep_plans: bool = False,
    initial: SupportState | None = None,
    com0: np.ndarray | None = None,
) -> Run:
    """Run ``scenario`` in closed loop; raises :class:`SolveError` with the time on failure.

    initial, com0: start from another support state or (2, 3) CoM state than the
    default start (tests use this for mirrored runs).
    """
    params = scenario.params
    gait, robot = params.gait, params.robot
    mpc = mpc if mpc is not None else WalkingMPC(params, solver)
    T, N, K = gait.sample_time, gait.horizon, scenario.samples
    A, B = transition(T)
    k_h = robot.com_height / GRAVITY

    times = np.arange(K + N + 1) * T
    mu_plan = scenario.friction.sampled(times)
    mu_ground = scenario.real_ground.sampled(times)
    pushes = {round(p.t / T): np.array(p.dv) for p in scenario.pushes}

    com = np.zeros((2, 3)) if com0 is None else np.array(com0, dtype=float).reshape(2, 3)
    support: SupportState = initial if initial is not None else initial_support(gait)
    start_previous = np.array(support.previous)
    log = {c: np.empty(K) for c in COLUMNS if c not in ("phase", "side", "qp_status")}
    phase_col = np.empty(K, dtype=object)
    side_col = np.empty(K, dtype=object)
    status_col = np.empty(K, dtype=object)
    feet = [(0, support.side.label, *support.stance, 0.0)]
    plans = []
    theta = np.empty(12 + N)
    started = time.perf_counter()
    for k in range(K):
        if k in pushes:
            com[:, 1] += pushes[k]
        vref = scenario.command.at(k * T)
        theta[:6] = com.ravel()
        theta[6:8] = support.stance
        theta[8:10] = support.previous
        theta[10:12] = vref
        theta[12:] = mu_plan[k + 1 : k + 1 + N]
        try:
            plan = mpc.solve(theta, support.phase, support.side)
        except SolveError as exc:
            raise SolveError(
                f"at t = {k * T:.3f} s: {exc}",
                exc.status,
                exc.problem,
                exc.solution,
                exc.violations,
            ) from exc
        if keep_plans:
            plans.append(plan)
        com = com @ A.T + plan.jerk[:, None] * B
        ds = support.is_double_support(gait)
        centre = plan.ctx.layout.weights[0] @ np.vstack(
            [support.previous, support.stance, plan.footsteps]
        )
        log["t"][k] = (k + 1) * T
        log["com_x"][k], log["com_y"][k] = com[:, 0]
        log["com_vx"][k], log["com_vy"][k] = com[:, 1]
        log["com_ax"][k], log["com_ay"][k] = com[:, 2]
        log["zmp_x"][k], log["zmp_y"][k] = com[:, 0] - k_h * com[:, 2]
        log["rcof_x"][k], log["rcof_y"][k] = com[:, 2] / GRAVITY
        log["mu_av"][k] = mu_plan[k + 1]
        log["mu_ground"][k] = mu_ground[k + 1]
        log["support_x"][k], log["support_y"][k] = centre
        log["vx_ref"][k], log["vy_ref"][k] = vref
        log["jerk_x"][k], log["jerk_y"][k] = plan.jerk
        log["target_x"][k], log["target_y"][k] = plan.footsteps[0]
        log["solve_us"][k] = plan.solve_time * 1e6
        log["iterations"][k] = -1 if plan.iterations is None else plan.iterations
        phase_col[k] = "DS" if ds else "SS"
        side_col[k] = support.side.label
        status_col[k] = plan.status
        landing = (float(plan.footsteps[0, 0]), float(plan.footsteps[0, 1]))
        nxt = support.advanced(gait, landing)
        if nxt.phase == 0:
            feet.append((len(feet), nxt.side.label, *landing, (k + 1) * T))
        support = nxt
    wall = time.perf_counter() - started
    log["phase"], log["side"], log["qp_status"] = phase_col, side_col, status_col
    cols = list(zip(*feet))
    footsteps = {
        "index": np.array(cols[0], dtype=int),
        "side": np.array(cols[1], dtype=object),
        "x": np.array(cols[2], dtype=float),
        "y": np.array(cols[3], dtype=float),
        "t_land": np.array(cols[4], dtype=float),
    }
    return Run(
        scenario, mpc.backend.name, {c: log[c] for c in COLUMNS}, footsteps,
        start_previous, wall, plans,
    )  # fmt: skip


__all__ = ["COLUMNS", "FOOTSTEP_COLUMNS", "Run", "Side", "simulate"]
