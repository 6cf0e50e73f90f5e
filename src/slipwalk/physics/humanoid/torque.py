"""Walk a planned run on a torque-controlled humanoid: references -> inverse-dynamics QP
(:mod:`.wbc`) -> motors, one QP per control tick.

Every tick: ``mj_step1`` (positions, velocities, Jacobians current), the controller's
torques into ``data.ctrl``, the floor's friction under each sole, ``mj_step2`` (contact
solve, integration), further physics steps at the same torques when the physics step is
shorter than the control period; then measure (:class:`.measure.Recorder`, as the
position-controlled walk) and, at the start of every MPC sample when the scenario is
planned in the loop, re-plan from the measured CoM and soles
(:class:`~slipwalk.physics.loop.Pattern`). The cones use the friction the MPC is told
under each planned sole (the schedule and the patches) times the scenario's
``[robot] friction_margin``; a friction-blind scenario (``friction_constraints = false``)
is blind in both layers: its cones use the schedule's first value everywhere. A push is a
force on the pelvis (``mass * dv`` over ``push_duration``), felt through the physics only.
The run starts from a kinematic solve of the first references, soles flat on the floor,
held ``settle`` seconds.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ... import progress as _progress
from ...errors import ParameterError, SolveError
from ...params import check_nonnegative, check_positive
from ...scenario.closed_loop import Run
from ...scenario.files import Scenario
from ...scenario.schedule import FrictionSchedule
from ..control import SwingParams, per_sample
from ..loop import Pattern
from ..replay import floor_of
from .measure import HumanoidReplay, Recorder
from .model import FEET, FLOOR, Simulation, build_model, model_mass, mujoco_module, standing
from .robots import RobotDescription, robot
from .wbc import PatternReferences, TorqueController, TorqueParams
from .wbc.tasks import rotation_error, yaw_matrix

Frame = Callable[[Any, Any, float], None]  # (model, data, t) after each control tick


@dataclass(frozen=True)
class TorqueWalkParams:
    """The torque-controlled walk: controller, physics, measurement rules."""

    torque: TorqueParams = field(default_factory=TorqueParams)
    simulation: Simulation = field(default_factory=Simulation)
    swing: SwingParams = field(default_factory=SwingParams)
    settle: float = 0.5  # [s] held at the first references before the run starts
    push_duration: float = 0.01  # [s] a push's impulse is a constant force this long
    impact_window: float = 0.03  # [s] after each touch-down: reported apart
    min_load: float = 0.05  # [-] fraction of the weight below which a sole is not loaded

    def __post_init__(self) -> None:
        check_nonnegative("humanoid.settle", self.settle)
        check_positive("humanoid.push_duration", self.push_duration)
        check_positive("humanoid.impact_window", self.impact_window)
        check_positive("humanoid.min_load", self.min_load)
        sub = round(1.0 / (self.rate * self.simulation.timestep))
        if sub < 1 or abs(sub * self.rate * self.simulation.timestep - 1.0) > 1e-9:
            raise ParameterError(
                "humanoid.simulation.timestep",
                self.simulation.timestep,
                f"1/rate = {1 / self.rate:g} s divided by an integer",
            )

    @property
    def rate(self) -> float:
        """[Hz] the control rate (the controller's)."""
        return self.torque.rate

    @property
    def substeps(self) -> int:
        """Physics steps per control tick."""
        return round(1.0 / (self.rate * self.simulation.timestep))


@dataclass
class TorqueWalk:
    """A torque-controlled walk: the measurements and what the controller did.

    Attributes:
        replay: the measurements (as the position-controlled walk's).
        solve_time: (n,) [s] the QP solve of each tick (DAQP's own call).
        tick_time: (n,) [s] the controller's whole tick (read, assemble, solve).
        twist, twist_capacity: (n, 2) [N m] per (right, left): the QP's moment about the
            vertical through the sole centre, and ``sum mu' f_z |r|`` over its corners
            (NaN in swing).
        torque_usage: (n,) [-] the largest ``|tau| / tau_max`` over the joints.
        fallbacks: ticks whose QP with hard contacts was infeasible and were solved with
            weighted contacts instead.
        wall_time: [s] the loop's wall time (physics, control, measurement).
        cpu_time: [s] the process's CPU time over the loop (the same work, less the
            time other programs took from this one on a shared machine).
    """

    replay: HumanoidReplay
    solve_time: np.ndarray
    tick_time: np.ndarray
    twist: np.ndarray
    twist_capacity: np.ndarray
    torque_usage: np.ndarray
    fallbacks: int
    wall_time: float
    cpu_time: float

    @property
    def real_time_factor(self) -> float:
        """[-] wall time over simulated time (below 1: faster than real time)."""
        return self.wall_time / max(float(self.replay.t[-1]), 1e-9)

    @property
    def cpu_real_time_factor(self) -> float:
        """[-] CPU time over simulated time: the real-time factor on an idle core."""
        return self.cpu_time / max(float(self.replay.t[-1]), 1e-9)


def told(scenario: Scenario, t: float, centre: np.ndarray, half: np.ndarray) -> float:
    """The friction the MPC is told under a sole at ``centre`` (2,) [m] at ``t`` [s]: the
    schedule and the patches; a friction-blind scenario's schedule's first value."""
    if not scenario.params.friction_constraints:
        return float(scenario.friction.mu[0])
    mu = float(scenario.friction.at(t))
    return scenario.terrain.foot(centre, half, mu) if scenario.terrain else mu


def cone_facets(margin: float) -> int:
    """The fewest sides (at least 8) of a corner's friction polygon whose vertices stay
    inside the told cone at ``friction_margin`` = margin."""
    for n in range(8, 33):
        if margin <= np.cos(np.pi / n) + 1e-12:
            return n
    raise ParameterError(
        "robot.friction_margin", margin,
        f"at most cos(pi / 32) = {np.cos(np.pi / 32):.4f} for torque control (its cones are "
        "polygons inside the told cone)",
    )  # fmt: skip


def start_pose(
    model: Any,
    desc: RobotDescription,
    com: np.ndarray,
    feet: dict[str, np.ndarray],
    yaws: dict[str, float],
    iterations: int = 200,
) -> np.ndarray:
    """(nq,) a configuration with the CoM at ``com`` (3,) [m] and each sole flat at
    ``feet[side]`` (3,) [m] with its yaw [rad], near the standing posture (damped least
    squares on MuJoCo's Jacobians)."""
    mj = mujoco_module()
    data = mj.MjData(model)
    q_stand = standing(model, desc)
    data.qpos[:] = q_stand
    nv = model.nv
    sites = {s: model.site(f"{s}_sole").id for s in FEET}
    J = np.zeros((15, nv))
    e = np.zeros(15)
    dq = np.zeros(nv)
    for _ in range(iterations):
        mj.mj_forward(model, data)
        for k, s in enumerate(FEET):
            r = slice(6 * k, 6 * k + 6)
            mj.mj_jacSite(model, data, J[r][:3], J[r][3:], sites[s])
            e[6 * k : 6 * k + 3] = feet[s] - data.site_xpos[sites[s]]
            R = data.site_xmat[sites[s]].reshape(3, 3)
            e[6 * k + 3 : 6 * k + 6] = rotation_error(yaw_matrix(yaws[s]), R)
        mj.mj_jacSubtreeCom(model, data, J[12:15], 0)
        e[12:15] = com - data.subtree_com[0]
        if np.max(np.abs(e)) < 1e-7:
            break
        mj.mj_differentiatePos(model, dq, 1.0, data.qpos, q_stand)  # posture pull
        lam = 1e-3
        dq = np.linalg.solve(J.T @ J + lam * np.eye(nv), J.T @ e + lam * 1e-2 * dq)
        mj.mj_integratePos(model, data.qpos, dq, 1.0)
    mj.mj_forward(model, data)
    q = data.qpos.copy()
    q[2] -= min(data.site_xpos[sites[s]][2] for s in FEET)
    return q


def walk_torque(
    source: Scenario | Run,
    model_name: str | None = None,
    ground_mu: float | FrictionSchedule | None = None,
    params: TorqueWalkParams | None = None,
    frame: Frame | None = None,
    progress: bool | None = None,
    solver: str = "daqp",
) -> TorqueWalk:
    """Walk ``source`` with the torque-controlled humanoid ``model_name`` (default: the
    scenario's ``robot.model``) on a floor of friction ``ground_mu`` (a number, a
    schedule, or None for the scenario's own floor, patches included), and measure it.

    A :class:`Scenario` is planned in the loop (the MPC re-plans every sample from the
    measured CoM and the landed soles, :class:`~slipwalk.physics.loop.PlanningLoop`); a
    :class:`Run` planned beforehand is replayed. The cones use the scenario's
    ``[robot] friction_margin``. ``frame(model, data, t)`` is called after every control
    tick (a video recorder). A QP that no fallback solves ends the walk as a fall
    (``fall_reason`` says so).
    """
    mj = mujoco_module()
    params = params if params is not None else TorqueWalkParams()
    scenario = source.scenario if isinstance(source, Run) else source
    name = model_name or scenario.params.robot.model
    if not name:
        raise ParameterError("robot.model", "", "a robot model for the humanoid walk, e.g. 'talos'")
    desc = robot(name)
    gait, lipm = scenario.params.gait, scenario.params.robot
    rate = params.rate
    per_sample(rate, gait.sample_time)
    margin = lipm.friction_margin
    tp = dataclasses.replace(params.torque, friction_margin=margin, cone_facets=max(
        params.torque.cone_facets, cone_facets(margin)))  # fmt: skip
    ground, terrain = floor_of(scenario, ground_mu)
    model = build_model(desc, 1.0, params.simulation, actuators="torque")
    mass = model_mass(model)
    pattern = Pattern.of(source, rate, params.swing, mass, params.push_duration, solver)
    if pattern.replans(0):  # the first sample, from the start at rest
        pattern.plan(np.array([scenario.start.x, scenario.start.y]), np.zeros(2), None)
    ref = pattern.ref
    mu = ground.sampled(ref.t)
    data = mj.MjData(model)
    data.qpos[:] = start_pose(
        model, desc, ref.com[0], {s: ref.feet[s][0][0] for s in FEET},
        {s: float(ref.yaw[s][0]) for s in FEET},
    )  # fmt: skip
    mj.mj_forward(model, data)
    n = ref.n
    mu_told = {s: np.zeros(n) for s in FEET}
    refs = PatternReferences(
        ref, pattern.swing, pattern.since, pattern.share, gait.single_support,
        gait.double_support, mu_told,
    )  # fmt: skip
    ctl = TorqueController(model, desc, tp, omega=lipm.omega)
    ctl.set_posture(data.qpos)
    rec = Recorder(model, data, desc, scenario, params, ref, mu)
    sole_geom = {s: model.geom(f"{s}_sole").id for s in FEET}
    floor = model.geom(FLOOR).id
    half = np.array([desc.sole_size[0] / 2, desc.sole_size[1] / 2])
    half_plan = np.array([lipm.foot_length / 2, lipm.foot_width / 2])
    pelvis = model.body(desc.pelvis).id
    dt = 1.0 / rate
    solve_time, tick_time = np.zeros(n), np.zeros(n)
    twist, capacity = np.full((n, 2), np.nan), np.full((n, 2), np.nan)
    usage = np.zeros(n)

    def tick(i: int, settling: bool) -> None:
        for s in FEET:  # what the MPC was told under each planned sole
            mu_told[s][i] = told(scenario, float(ref.t[i]), ref.feet[s][0][i, :2], half_plan)
        r = refs.at(i)
        mj.mj_step1(model, data)
        start = time.perf_counter()
        data.ctrl[:] = ctl.step(data, r)
        if not settling:
            tick_time[i] = time.perf_counter() - start
            solve_time[i] = ctl.solve_time
            usage[i] = np.max(np.abs(ctl.tau) / ctl.tau_limit)
            rec.command(i, ref.com[i], ctl.zmp_des)
            for k, s in enumerate(FEET):
                twist[i, k], capacity[i, k] = ctl.twist(s)
        model.geom_friction[floor, 0] = mu[i]
        for s in FEET:  # the friction under each sole for the coming tick
            m = terrain.foot(data.site_xpos[rec.site[s]][:2], half, mu[i]) if terrain else mu[i]
            model.geom_friction[sole_geom[s], 0] = m
            if not settling and i + 1 < n:
                rec.mu_feet[s][i + 1] = m
        data.xfrc_applied[pelvis, :2] = 0.0 if settling else pattern.push[i]
        mj.mj_step2(model, data)
        for _ in range(params.substeps - 1):
            mj.mj_step(model, data)

    for _ in range(round(params.settle / dt)):
        tick(0, True)
    ctl.switch.reset()
    ctl.fallbacks = 0
    wall, cpu = time.perf_counter(), time.process_time()
    label = f"{scenario.name} on {desc.name} (torque)"
    with _progress.bar(n, label, "tick", progress) as bar:
        for i in range(n):
            rec.measure(i)
            if i > 0 and pattern.replans(i):
                c, v = rec.com_state()
                pattern.plan(c[:2], v[:2], rec.sole_poses())
            if frame is not None:
                frame(model, data, float(ref.t[i]))
            if rec.fell or i == n - 1:
                break
            try:
                tick(i, False)
            except SolveError as exc:
                rec.fell, rec.fall_time, rec.last = True, float(ref.t[i]), i
                rec.reason = f"the whole-body QP failed ({exc.status})"
                break
            if (i + 1) % 100 == 0:
                bar.update(100)
    wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    out = rec.result(pattern.run(), pattern.push, pattern.loop is not None)
    keep = slice(0, len(out.t))
    return TorqueWalk(
        replay=out, solve_time=solve_time[keep], tick_time=tick_time[keep], twist=twist[keep],
        twist_capacity=capacity[keep], torque_usage=usage[keep], fallbacks=ctl.fallbacks,
        wall_time=wall, cpu_time=cpu,
    )  # fmt: skip


__all__ = ["TorqueWalk", "TorqueWalkParams", "cone_facets", "start_pose", "told", "walk_torque"]
