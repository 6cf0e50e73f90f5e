"""Walk a planned run on a simulated humanoid: references -> balance -> IK -> servos.

Every control tick (``rate``, a multiple of 1/T): read the control-rate references
(:func:`slipwalk.physics.control.control_trajectory`: CoM, ZMP, both soles with their
yaw), correct the CoM reference with the DCM feedback (:mod:`.balance`), solve the
whole-body IK (:mod:`.ik`) and send its joint angles to the position servos; then step
the physics to the next tick and measure (:mod:`.measure`). Each sole gets the friction
of the floor under it (the scenario's schedule and patches, or the given floor). The run
starts from the IK's solution of the first references, soles flat on the floor, held
``settle`` seconds; it stops at a fall.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ... import progress as _progress
from ...errors import ParameterError
from ...params import check_nonnegative, check_positive
from ...scenario.closed_loop import Run
from ...scenario.schedule import FrictionSchedule
from ..control import ControlTrajectory, SwingParams, control_trajectory, per_sample
from ..replay import _shares, floor_of
from .balance import BalanceParams, DCMFeedback
from .ik import IKParams, WholeBodyIK, yaw_rotation
from .measure import HumanoidReplay, Recorder
from .model import FEET, FLOOR, Simulation, build_model, mujoco_module, standing
from .robots import robot

Frame = Callable[[Any, Any, float], None]  # (model, data, t) after each control tick


@dataclass(frozen=True)
class HumanoidParams:
    """The humanoid replay: control rate, physics, controller, measurement rules.

    The controller's parts and their gains are explained in ``docs/guide/humanoid.md``.
    """

    rate: float = 500.0  # [Hz] control and measurement rate, a multiple of 1/T
    simulation: Simulation = field(default_factory=Simulation)
    ik: IKParams = field(default_factory=IKParams)
    balance: BalanceParams = field(default_factory=BalanceParams)
    swing: SwingParams = field(default_factory=SwingParams)
    settle: float = 0.5  # [s] held at the first references before the run starts
    impact_window: float = 0.03  # [s] after each touch-down: reported apart
    min_load: float = 0.05  # [-] fraction of the weight below which a sole is not loaded
    admittance: float = 2e-3  # [m/(N s)] double support: a sole yields to its internal force
    max_yield: float = 0.02  # [m] bound on that yield
    tilt_compensation: bool = True  # swing soles land flat on a robot tilted off the IK's
    foot_damping: float = 0.002  # [rad/(N m s)] sole rotation per CoP error moment
    foot_leak: float = 0.2  # [s] time constant of the return to flat
    cop_margin: float = 0.02  # [m] desired CoP kept this far inside the sole
    liftoff_delay: float = 0.05  # [s] at most: a still loaded sole waits this long to lift

    def __post_init__(self) -> None:
        check_positive("humanoid.rate", self.rate)
        check_nonnegative("humanoid.settle", self.settle)
        check_positive("humanoid.impact_window", self.impact_window)
        check_positive("humanoid.min_load", self.min_load)
        check_nonnegative("humanoid.admittance", self.admittance)
        check_positive("humanoid.max_yield", self.max_yield)
        check_nonnegative("humanoid.foot_damping", self.foot_damping)
        check_positive("humanoid.foot_leak", self.foot_leak)
        check_nonnegative("humanoid.cop_margin", self.cop_margin)
        check_nonnegative("humanoid.liftoff_delay", self.liftoff_delay)
        if not isinstance(self.tilt_compensation, bool):
            raise ParameterError(
                "humanoid.tilt_compensation", self.tilt_compensation, "true or false"
            )
        sub = round(1.0 / (self.rate * self.simulation.timestep))
        if sub < 1 or abs(sub * self.rate * self.simulation.timestep - 1.0) > 1e-9:
            raise ParameterError(
                "humanoid.simulation.timestep",
                self.simulation.timestep,
                f"1/rate = {1 / self.rate:g} s divided by an integer",
            )

    @property
    def substeps(self) -> int:
        """Physics steps per control tick."""
        return round(1.0 / (self.rate * self.simulation.timestep))


def foot_yaws(ref: ControlTrajectory) -> dict[str, np.ndarray]:
    """side -> (n,) [rad] each sole's yaw reference: the trajectory's when it has them
    (``ref.yaw``, once the MPC plans turning), else 0."""
    yaw = getattr(ref, "yaw", None)
    if isinstance(yaw, dict) and all(s in yaw for s in FEET):
        return {s: np.asarray(yaw[s], dtype=float) for s in FEET}
    return {s: np.zeros(ref.n) for s in FEET}


def _rotation_xy(angles: np.ndarray) -> np.ndarray:
    """(3, 3) rotation by angles[0] about x, then angles[1] about y [rad]."""
    cx, sx = np.cos(angles[0]), np.sin(angles[0])
    cy, sy = np.cos(angles[1]), np.sin(angles[1])
    Rx = np.array([[1.0, 0.0, 0.0], [0.0, cx, -sx], [0.0, sx, cx]])
    Ry = np.array([[cy, 0.0, sy], [0.0, 1.0, 0.0], [-sy, 0.0, cy]])
    return Rx @ Ry


def _support(feet: dict[str, np.ndarray], yaw: dict[str, float], on: list[str], half):
    """Lower and upper corners (2,) of the box around the corners of the soles ``on``."""
    corners = []
    for s in on:
        c, w = np.cos(yaw[s]), np.sin(yaw[s])
        R = np.array([[c, -w], [w, c]])
        for sx in (-1, 1):
            for sy in (-1, 1):
                corners.append(feet[s][:2] + R @ (half * (sx, sy)))
    pts = np.array(corners)
    return pts.min(axis=0), pts.max(axis=0)


def walk(
    run: Run,
    model_name: str | None = None,
    ground_mu: float | FrictionSchedule | None = None,
    params: HumanoidParams | None = None,
    frame: Frame | None = None,
    progress: bool | None = None,
) -> HumanoidReplay:
    """Walk ``run`` with the humanoid ``model_name`` (default: the scenario's
    ``robot.model``) on a floor of friction ``ground_mu`` (a number, a schedule, or None
    for the scenario's own floor, patches included), and measure it.

    ``frame(model, data, t)`` is called after every control tick (a video recorder).
    Raises :class:`~slipwalk.errors.ParameterError` for an unknown robot or a bad rate.
    """
    mj = mujoco_module()
    params = params if params is not None else HumanoidParams()
    name = model_name or run.scenario.params.robot.model
    if not name:
        raise ParameterError(
            "robot.model", "", "a robot model for the humanoid replay, e.g. 'talos'"
        )
    desc = robot(name)
    gait = run.scenario.params.gait
    lipm = run.scenario.params.robot
    per_sample(params.rate, gait.sample_time)
    ground, terrain = floor_of(run, ground_mu)

    ref = control_trajectory(run, params.rate, params.swing)
    yaws = foot_yaws(ref)
    _, swing, swing_time = _shares(ref, run)
    mu = ground.sampled(ref.t)
    model = build_model(desc, float(mu[0]), params.simulation)
    data = mj.MjData(model)
    dt = 1.0 / params.rate
    sole_geom = {s: model.geom(f"{s}_sole").id for s in FEET}
    floor = model.geom(FLOOR).id
    half = np.array([desc.sole_size[0] / 2, desc.sole_size[1] / 2])
    omega = lipm.omega

    ik = WholeBodyIK(model, desc, standing(model, desc), params.ik)
    target = {s: ref.feet[s][0][0].copy() for s in FEET}
    yaw0 = {s: float(yaws[s][0]) for s in FEET}
    for _ in range(round(0.5 / dt)):  # the first references, half a second of IK ticks
        ik.step(ref.com[0], target, yaw0, dt)
    data.qpos[:] = ik.q
    mj.mj_forward(model, data)
    data.qpos[2] -= min(data.site_xpos[model.site(f"{s}_sole").id][2] for s in FEET)
    ik.configuration.update(data.qpos.copy())
    ik.set_posture(data.qpos.copy())
    data.ctrl[:] = ik.joint_targets()
    mj.mj_forward(model, data)

    balance = DCMFeedback(params.balance, omega)
    rec = Recorder(model, data, desc, run, params, ref, mu)
    T = gait.sample_time
    r = round(params.rate * T)
    pushes = {round(q.t / T) * r: np.array(q.dv) for q in run.scenario.pushes}

    offset = {s: np.zeros(3) for s in FEET}  # where a lifting sole is off its plan [m]
    held = {s: target[s].copy() for s in FEET}
    held_yaw = dict(yaw0)
    give = {s: np.zeros(3) for s in FEET}  # double-support yield of each sole [m]
    ankle = {s: np.zeros(2) for s in FEET}  # foot-damping roll, pitch of each sole [rad]
    contact = {s: True for s in FEET}  # the sole is held on the floor
    T_swing = gait.single_support
    pelvis = model.body(desc.pelvis).id

    def tick(i: int, settling: bool) -> None:
        feet, yaw = {}, {}
        for k, s in enumerate(FEET):
            # Contact as it is, not only as planned: a sole that should lift keeps its hold
            # while still loaded (up to ``liftoff_delay``); a swinging sole that touches the
            # floor in the second half of its swing is on the floor from then on.
            if not swing[i, k]:
                contact[s] = True
            elif contact[s] and swing_time[i, k] > 0:
                if not rec.loaded(s) or swing_time[i, k] >= params.liftoff_delay:
                    contact[s] = False
            elif not contact[s] and swing_time[i, k] > T_swing / 2 and rec.loaded(s):
                contact[s] = True
        on = [s for s in FEET if contact[s]]
        load = {s: max(rec.load(s), 0.0) for s in on}
        total = sum(load.values())
        for k, s in enumerate(FEET):
            if contact[s]:
                # A sole on the floor is held where it is: two feet on the floor never
                # fight over their distance, and a sliding sole is not dragged back.
                p = data.site_xpos[rec.site[s]]
                held[s] = np.array([p[0], p[1], 0.0])
                held_yaw[s] = rec.sole_yaw(s)
                if len(on) == 2 and total > 0:
                    # ... and yields to the tangential force it carries beyond its share
                    # of the pair's (by load): the internal force of the closed chain.
                    f = rec.tangential(s) - load[s] / total * sum(rec.tangential(x) for x in on)
                    give[s][:2] += params.admittance * f * dt
                    np.clip(give[s], -params.max_yield, params.max_yield, out=give[s])
                offset[s] = held[s] - ref.feet[s][0][i]
                offset[s][2] = 0.0
                feet[s], yaw[s] = held[s] + give[s], held_yaw[s]
            else:
                # A sole that lifted off away from its plan rejoins it by touch-down:
                # offset times 1 - smoothstep, at rest at both ends.
                give[s][:] = 0.0
                u = min(swing_time[i, k] / T_swing, 1.0)
                w = 1.0 - (10 * u**3 - 15 * u**4 + 6 * u**5)
                feet[s] = ref.feet[s][0][i] + w * offset[s]
                yaw[s] = float(yaws[s][i])
        tilt: dict[str, np.ndarray] = {}
        for s in FEET:
            if s in on and rec.loaded(s) and params.foot_damping > 0:
                # Foot damping (Caron et al. 2019): a loaded sole turns so that its CoP moves
                # to the desired one (the desired ZMP in single support, its centre in
                # double support); it leaks back to flat.
                c, w = np.cos(yaw[s]), np.sin(yaw[s])
                R2 = np.array([[c, w], [-w, c]])  # world -> sole
                d = R2 @ (rec.cop_now(s) - feet[s][:2])
                want = R2 @ (balance.zmp - feet[s][:2]) if len(on) == 1 else np.zeros(2)
                want = np.clip(want, -half + params.cop_margin, half - params.cop_margin)
                fz = rec.load(s)
                rate = params.foot_damping * fz * np.array([d[1] - want[1], -(d[0] - want[0])])
                ankle[s] += (rate - ankle[s] / params.foot_leak) * dt
                np.clip(ankle[s], -0.1, 0.1, out=ankle[s])
            elif s not in on:
                ankle[s][:] = 0.0
            if np.any(ankle[s]):
                Ry = yaw_rotation(yaw[s])
                tilt[s] = Ry @ _rotation_xy(ankle[s]) @ Ry.T
        if params.tilt_compensation and len(on) == 1:
            # The real robot leans off the IK's model (servo compliance): the swing sole's
            # target is turned back about the stance sole so that it lands flat, on time.
            d = data.xmat[pelvis].reshape(3, 3) @ ik.body_rotation(pelvis).T
            a = feet[on[0]]
            for s in FEET:
                if s not in on:
                    feet[s] = a + d.T @ (feet[s] - a)
                    tilt[s] = d.T
        c, v = rec.com_state()
        dc = balance.step(
            c[:2], v[:2], ref.com[i, :2], ref.dcom[i, :2], ref.cop[i], _support(feet, yaw, on, half)
        )
        com = ref.com[i].copy()
        com[:2] += dc
        data.ctrl[:] = ik.step(com, feet, yaw, dt, tilt or None)
        if not settling:
            rec.command(i, com, balance.zmp)
        model.geom_friction[floor, 0] = mu[i]
        for s in FEET:  # the friction under each sole for the coming tick
            m = terrain.foot(data.site_xpos[rec.site[s]][:2], half, mu[i]) if terrain else mu[i]
            model.geom_friction[sole_geom[s], 0] = m
            if not settling and i + 1 < ref.n:
                rec.mu_feet[s][i + 1] = m  # what the forces measured at i + 1 met
        for _ in range(params.substeps):
            mj.mj_step(model, data)

    for _ in range(round(params.settle / dt)):
        tick(0, True)
    n = ref.n
    with _progress.bar(n, f"{run.scenario.name} on {desc.name}", "tick", progress) as bar:
        for i in range(n):
            if i in pushes:
                # the scenario's push: the whole robot's velocity jumps by dv
                data.qvel[0:2] += pushes[i]
            rec.measure(i)
            if frame is not None:
                frame(model, data, float(ref.t[i]))
            if rec.fell or i == n - 1:
                break
            tick(i, False)
            if (i + 1) % 100 == 0:
                bar.update(100)
    return rec.result()


__all__ = ["HumanoidParams", "foot_yaws", "walk"]
