"""Walk a scenario on a simulated humanoid: MPC -> references -> whole-body control.

Every control tick (a multiple of 1/T): measure
([`.measure`][slipwalk.physics.humanoid.measure]); hand the soles' readings to the friction
estimator when the walk estimates the floor; at the start of each MPC sample, re-plan from the
measured CoM and the soles where they landed
([`slipwalk.physics.loop.PlanningLoop`][slipwalk.physics.loop.PlanningLoop]: CoM, ZMP, both soles
with their yaw, as control-rate references); give each sole the friction of the floor under it
(the scenario's schedule and patches, or the given floor) and the pushes' force on the pelvis;
``mj_step1``; the whole-body controller
([`.controllers`][slipwalk.physics.humanoid.controllers]: ``"torque"``, an inverse-dynamics QP,
or ``"position"``, IK and servos) writes the actuators' commands; ``mj_step2`` and the remaining
physics steps of the tick. The run starts from the first references, soles flat on the floor,
held ``settle`` seconds; it stops at a fall.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ... import progress as _progress
from ...errors import ParameterError, SolveError
from ...params import CONTROLLERS, check_nonnegative, check_positive
from ...scenario.closed_loop import Run
from ...scenario.files import Scenario
from ...scenario.schedule import FrictionSchedule
from ..control import SwingParams, per_sample
from ..loop import Pattern
from ..replay import floor_of
from .balance import BalanceParams
from .controllers import CONTROL
from .ik import IKParams
from .measure import HumanoidReplay, Recorder
from .model import FEET, FLOOR, Simulation, build_model, model_mass, mujoco_module, step_time
from .robots import robot
from .wbc import TorqueParams

Frame = Callable[[Any, Any, float], None]  # (model, data, t) after each control tick
STEP_SAMPLE = 500  # [ticks] a bare mj_step timing every this many (about 0.4 % of the CPU)


@dataclass(frozen=True)
class HumanoidParams:
    """The humanoid replay: control rate, physics, controller, measurement rules.

    The controller's parts and their gains are explained in ``docs/guide/humanoid.md``.
    """

    rate: float = 500.0  # [Hz] the position controller's rate, a multiple of 1/T
    torque: TorqueParams = field(default_factory=TorqueParams)  # its rate: torque.rate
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
    push_duration: float = 0.01  # [s] a push's impulse is a constant force on the pelvis
    replan_blend: float = 0.03  # [s] a re-planning jump of the CoM reference fades this fast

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
        check_positive("humanoid.push_duration", self.push_duration)
        if not isinstance(self.tilt_compensation, bool):
            raise ParameterError(
                "humanoid.tilt_compensation", self.tilt_compensation, "true or false"
            )
        for key, rate in (("humanoid.rate", self.rate), ("humanoid.torque.rate", self.torque.rate)):
            sub = round(1.0 / (rate * self.simulation.timestep))
            if sub < 1 or abs(sub * rate * self.simulation.timestep - 1.0) > 1e-9:
                raise ParameterError(
                    "humanoid.simulation.timestep",
                    self.simulation.timestep,
                    f"1/{key} = {1 / rate:g} s divided by an integer",
                )

    def rate_of(self, controller: str) -> float:
        """[Hz] the control rate of ``controller`` (``"torque"`` or ``"position"``)."""
        return self.torque.rate if controller == "torque" else self.rate


def walk(
    source: Scenario | Run,
    model_name: str | None = None,
    ground_mu: float | FrictionSchedule | None = None,
    params: HumanoidParams | None = None,
    frame: Frame | None = None,
    progress: bool | None = None,
    solver: str = "daqp",
    controller: str | None = None,
) -> HumanoidReplay:
    """Walk ``source`` with the humanoid ``model_name`` (default: the scenario's
    ``robot.model``) on a floor of friction ``ground_mu`` (a number, a schedule, or None
    for the scenario's own floor, patches included), and measure it.

    A [`Scenario`][slipwalk.scenario.definition.Scenario] is planned in the loop: the MPC
    (``solver``) re-plans every sample from the measured CoM and the soles where they landed
    ([`PlanningLoop`][slipwalk.physics.loop.PlanningLoop]); a
    [`Run`][slipwalk.scenario.closed_loop.Run] planned beforehand is walked as it is.
    ``controller``: ``"torque"`` or ``"position"`` (default: the scenario's ``[robot]
    controller``). ``frame(model, data, t)`` is called after every control tick (a video
    recorder). A torque QP that no fallback solves ends the walk as a fall (``fall_reason``
    says so). Raises [`ParameterError`][slipwalk.errors.ParameterError] for an unknown robot
    or controller, or a bad rate.
    """
    mj = mujoco_module()
    params = params if params is not None else HumanoidParams()
    scenario = source.scenario if isinstance(source, Run) else source
    name = model_name or scenario.params.robot.model
    if not name:
        raise ParameterError("robot.model", "", "a robot model for the humanoid walk, e.g. 'talos'")
    kind = controller if controller is not None else scenario.params.robot.controller
    if kind not in CONTROLLERS:
        raise ParameterError("controller", kind, f"one of {CONTROLLERS}")
    desc = robot(name)
    rate = params.rate_of(kind)
    per_sample(rate, scenario.params.gait.sample_time)
    ground, terrain = floor_of(scenario, ground_mu)
    model = build_model(desc, 1.0, params.simulation, actuators=CONTROL[kind].actuators)
    pattern = Pattern.of(
        source, rate, params.swing, model_mass(model), params.push_duration, solver
    )
    if pattern.replans(0):  # the first sample, from the start at rest
        pattern.plan(np.array([scenario.start.x, scenario.start.y]), np.zeros(2), None)
    ref = pattern.ref
    n = ref.n
    mu = ground.sampled(ref.t)
    data = mj.MjData(model)
    control = CONTROL[kind](model, desc, scenario, params, pattern)
    params = control.params  # as walked (the torque cones' margin is the scenario's)
    rec = Recorder(model, data, desc, scenario, params, ref, mu)
    control.start(data, rec)
    mj.mj_forward(model, data)
    substeps = round(1.0 / (rate * params.simulation.timestep))
    sole_geom = {s: model.geom(f"{s}_sole").id for s in FEET}
    floor = model.geom(FLOOR).id
    half = np.array([desc.sole_size[0] / 2, desc.sole_size[1] / 2])
    pelvis = model.body(desc.pelvis).id
    control_time, solve_time = np.zeros(n), np.zeros(n)

    def tick(i: int, settling: bool) -> None:
        model.geom_friction[floor, 0] = mu[i]
        for s in FEET:  # the friction under each sole for the coming tick
            m = terrain.foot(data.site_xpos[rec.site[s]][:2], half, mu[i]) if terrain else mu[i]
            model.geom_friction[sole_geom[s], 0] = m
            if not settling and i + 1 < n:
                rec.mu_feet[s][i + 1] = m  # what the forces measured at i + 1 met
        data.xfrc_applied[pelvis, :2] = 0.0 if settling else pattern.push[i]
        mj.mj_step1(model, data)
        start = time.perf_counter()
        control.step(i, data)
        if not settling:
            control_time[i] = time.perf_counter() - start
            solve_time[i] = control.solve_time
            rec.command(i, control.com, control.zmp)
            rec.push[i] = data.xfrc_applied[pelvis, :2]
        mj.mj_step2(model, data)
        for _ in range(substeps - 1):
            mj.mj_step(model, data)

    dt = 1.0 / rate
    pattern.tell(0)
    for _ in range(round(params.settle / dt)):
        tick(0, True)
    control.begin()
    bare, sampling = [], 0.0  # bare mj_step times along the walk (cpu_over_physics)
    estimating = pattern.estimate is not None
    wall, cpu = time.perf_counter(), time.process_time()
    label = f"{scenario.name} on {desc.name} ({kind} control)"
    with _progress.bar(n, label, "tick", progress) as bar:
        for i in range(n):
            rec.measure(i)
            if estimating:
                pattern.observe(i, {
                    s: rec.reading(i, s, bool(not pattern.swing[i, k] and rec.force[s][i, 2] > 0))
                    for k, s in enumerate(FEET)
                })  # fmt: skip
            if i > 0 and pattern.replans(i):
                c, v = rec.com_state()
                pattern.plan(c[:2], v[:2], rec.sole_poses())
            pattern.tell(i)  # after the estimate's update and the plan of this tick
            if frame is not None:
                frame(model, data, float(ref.t[i]))
            if rec.fell or i == n - 1:
                final = getattr(frame, "final", None)  # a recorder's: the fall (or end) in view
                if final is not None:
                    final(model, data, float(ref.t[i]))
                break
            if i % STEP_SAMPLE == 0:
                t = time.process_time()
                bare.append(step_time(model, data))
                sampling += time.process_time() - t
            try:
                tick(i, False)
            except SolveError as exc:
                rec.fell, rec.fall_time, rec.last = True, float(ref.t[i]), i
                rec.reason = f"the whole-body QP failed ({exc.status})"
                break
            if (i + 1) % 100 == 0:
                bar.update(100)
    wall, cpu = time.perf_counter() - wall, time.process_time() - cpu - sampling
    return rec.result(
        pattern, controller=kind, control_time=control_time, solve_time=solve_time,
        fallbacks=control.fallbacks,
        wall_time=wall, cpu_time=cpu, step_time=float(np.mean(bare)) if bare else 0.0,
        substeps=substeps,
    )  # fmt: skip


__all__ = ["HumanoidParams", "walk"]
