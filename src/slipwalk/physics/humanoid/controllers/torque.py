"""The torque-level controller of a walk: one inverse-dynamics QP per control tick
([`..wbc`][slipwalk.physics.humanoid.wbc]), joint torques to MuJoCo's motors.

The cones use the friction the MPC is told under each planned sole
([`Pattern.tell`][slipwalk.physics.loop.Pattern.tell]: the schedule and the patches; the
estimate when the walk estimates the floor) times the scenario's ``[robot]
friction_margin``; a friction-blind scenario (``friction_constraints = false``) is blind in
both layers: its cones use the schedule's first value everywhere.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

from ....scenario.files import Scenario
from ...loop import Pattern
from ..measure import Recorder
from ..model import FEET, moved_under, mujoco_module, standing, turned
from ..robots import RobotDescription
from ..wbc import PatternReferences, TorqueController
from ..wbc.reference import mean_angle
from ..wbc.tasks import rotation_error, yaw_matrix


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
    q_stand = moved_under(model, standing(model, desc), com)  # a start far away converges
    q_stand = turned(model, q_stand, mean_angle(yaws["left"], yaws["right"]))  # and facing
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


class TorqueControl:
    """The torque-level controller ([`TorqueController`][slipwalk.physics.humanoid.wbc.TorqueController]) fed from the
    walk's pattern ([`WholeBodyController`][slipwalk.physics.humanoid.controllers.base.WholeBodyController]).

    Args:
        model: the robot's ``MjModel`` with motors.
        robot: its description.
        scenario: the walk's scenario (what the MPC is told, the margin, the gait).
        params: the ``HumanoidParams`` (its ``torque`` part).
        pattern: the control-rate references (and the friction estimate, if any).
    """

    actuators = "torque"

    def __init__(
        self, model: Any, robot: RobotDescription, scenario: Scenario, params: Any,
        pattern: Pattern,
    ) -> None:  # fmt: skip
        lipm, gait = scenario.params.robot, scenario.params.gait
        tp = dataclasses.replace(params.torque, friction_margin=lipm.friction_margin)
        self.model, self.robot, self.scenario, self.pattern = model, robot, scenario, pattern
        self.params = dataclasses.replace(params, torque=tp)  # as walked
        self.ctl = TorqueController(model, robot, tp, omega=lipm.omega)
        ref = pattern.ref
        adaptive = scenario.params.step_timing == "adaptive"  # each swing its own duration
        # a lift-off waits at most one sample: by its end the plan's ZMP is in the stance
        # sole (the MPC bounds it there), and the next sample's rows are not planned yet
        self.refs = PatternReferences(
            ref, pattern.swing, pattern.since, pattern.share, gait.single_support,
            gait.double_support, pattern.told, pattern.swing_duration if adaptive else None,
            min(tp.liftoff_wait, gait.sample_time), lipm.half_foot, tp.swing_speed,
        )  # fmt: skip
        self.com = ref.com[0].copy()
        self.zmp = self.ctl.zmp_des
        self.solve_time = 0.0

    @property
    def fallbacks(self) -> int:
        return self.ctl.fallbacks

    def start(self, data: Any, rec: Recorder) -> None:
        ref = self.pattern.ref
        data.qpos[:] = start_pose(
            self.model, self.robot, ref.com[0], {s: ref.feet[s][0][0] for s in FEET},
            {s: float(ref.yaw[s][0]) for s in FEET},
        )  # fmt: skip
        mujoco_module().mj_forward(self.model, data)
        self.ctl.set_posture(data.qpos)

    def begin(self) -> None:
        self.ctl.switch.reset()
        self.ctl.fallbacks = 0

    def step(self, i: int, data: Any) -> None:
        data.ctrl[:] = self.ctl.step(data, self.refs.at(i))
        self.com = self.pattern.ref.com[i]
        self.solve_time = self.ctl.solve_time


__all__ = ["TorqueControl", "start_pose"]
