"""Whole-body inverse kinematics with mink, on the robot's own MuJoCo model.

Each control tick solves one differential-IK QP (mink, DAQP backend) for the joint
velocity ``v`` that best moves the IK's configuration ``q`` towards every target within
one tick ``dt``, then integrates ``q <- q + v dt``:

    min_v  sum_k  w_k || J_k v - g_k e_k(q) / dt ||²  +  damping ||v||²
    s.t.   q + v dt  inside the joint limits

Tasks ``k``: the CoM position (3), each sole's pose (position and yaw: the sole site's
full frame, flat on the floor), the pelvis and torso orientation (upright, facing the
feet's mean yaw), a posture task towards the standing posture (it fixes the null
space: arms, head, the knee bend) and the angular momentum about the vertical (the upper
body counters the swinging leg instead of the stance sole twisting on the floor). ``q`` is the IK's own model of the robot (floating base
included), not the measured state: it is the reference the position servos track, the
usual arrangement for a position-controlled humanoid.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ...params import check_nonnegative, check_positive
from .model import FEET, HumanoidMissingError
from .robots import RobotDescription


def mink_module() -> Any:
    try:
        import mink
    except ImportError as exc:
        raise HumanoidMissingError(
            "the whole-body IK needs 'mink': pip install 'slipwalk[humanoid]'"
        ) from exc
    return mink


@dataclass(frozen=True)
class IKParams:
    """Task weights of the whole-body IK (squared errors in m and rad)."""

    com: float = 10.0  # [1/m²] CoM position
    sole_position: float = 10.0  # [1/m²] each sole's position
    sole_orientation: float = 5.0  # [1/rad²] each sole's orientation (flat, with its yaw)
    pelvis: float = 1.0  # [1/rad²] pelvis orientation
    torso: float = 1.0  # [1/rad²] torso orientation
    posture: float = 0.05  # [1/rad²] every joint towards the standing posture
    yaw_momentum: float = 1.0  # [1/(kg m²/s)²] the angular momentum about the vertical
    damping: float = 1e-6  # [-] velocity regulariser (Levenberg-Marquardt)

    def __post_init__(self) -> None:
        for name in ("com", "sole_position", "sole_orientation", "damping"):
            check_positive(f"ik.{name}", getattr(self, name))
        for name in ("pelvis", "torso", "posture", "yaw_momentum"):
            check_nonnegative(f"ik.{name}", getattr(self, name))


def _yaw_momentum_task(mink: Any, model: Any, cost: float) -> Any:
    """A mink task that keeps the robot's angular momentum about the vertical near zero:
    residual ``L_z = A_z(q) v`` (the z row of MuJoCo's subtree angular momentum matrix
    about the CoM), so that the swinging legs are countered by the upper body instead of
    twisting the stance sole on the floor."""
    import mujoco

    class YawMomentumTask(mink.Task):
        k = 1

        def __init__(self) -> None:
            super().__init__(cost=np.full(1, cost), gain=1.0)
            self._mat = np.zeros((3, model.nv))

        def compute_error(self, configuration: Any) -> np.ndarray:
            return np.zeros(1)

        def compute_jacobian(self, configuration: Any) -> np.ndarray:
            mujoco.mj_angmomMat(configuration.model, configuration.data, self._mat, 1)
            return self._mat[2:3].copy()

    return YawMomentumTask()


def yaw_rotation(yaw: float) -> np.ndarray:
    """(3, 3) rotation about z by ``yaw`` [rad]."""
    c, s = np.cos(yaw), np.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


class WholeBodyIK:
    """The IK of one robot: ``step(com, soles, yaws, dt)`` -> the joint targets.

    Args:
        model: the robot's ``MjModel`` (from
            [`.model.build_model`][slipwalk.physics.humanoid.model.build_model]).
        robot: its description (names of the soles, pelvis, torso; the posture).
        q0: (nq,) the starting configuration.
        params: task weights.
    """

    def __init__(
        self, model: Any, robot: RobotDescription, q0: np.ndarray, params: IKParams | None = None
    ) -> None:
        mink = mink_module()
        self._mink = mink
        self.params = p = params if params is not None else IKParams()
        self.configuration = mink.Configuration(model, q0.copy())
        self.com_task = mink.ComTask(cost=p.com * np.ones(3))
        self.sole_tasks = {
            s: mink.FrameTask(f"{s}_sole", "site", p.sole_position, p.sole_orientation)
            for s in FEET
        }
        self.pelvis_task = mink.FrameTask(robot.pelvis, "body", 0.0, p.pelvis)
        self.torso_task = mink.FrameTask(robot.torso, "body", 0.0, p.torso)
        self.posture_task = mink.PostureTask(model, cost=p.posture)
        self.posture_task.set_target(q0.copy())
        self.tasks = [
            self.com_task, *self.sole_tasks.values(), self.pelvis_task, self.torso_task,
            self.posture_task,
        ]  # fmt: skip
        if p.yaw_momentum > 0:
            self.tasks.append(_yaw_momentum_task(mink, model, p.yaw_momentum))
        self.limits = [mink.ConfigurationLimit(model)]
        # the hinge joints in actuator order: what the position servos take
        self.actuated = np.asarray(model.jnt_qposadr[model.actuator_trnid[:, 0]])

    def set_posture(self, q: np.ndarray) -> None:
        """(nq,) the posture task's target."""
        self.posture_task.set_target(q.copy())

    @property
    def q(self) -> np.ndarray:
        """(nq,) the IK's configuration."""
        return self.configuration.q

    def joint_targets(self) -> np.ndarray:
        """(nu,) [rad] the actuated joints of [`q`][slipwalk.physics.humanoid.ik.WholeBodyIK.q], in
        actuator order."""
        return self.configuration.q[self.actuated]

    def body_rotation(self, body: int) -> np.ndarray:
        """(3, 3) a body's orientation in the IK's configuration."""
        return self.configuration.data.xmat[body].reshape(3, 3).copy()

    def com(self) -> np.ndarray:
        """(3,) [m] the CoM of the IK's configuration."""
        return self.configuration.data.subtree_com[0].copy()

    def step(
        self,
        com: np.ndarray,
        soles: dict[str, np.ndarray],
        yaws: dict[str, float],
        dt: float,
        tilt: dict[str, np.ndarray] | None = None,
    ) -> np.ndarray:
        """One IK tick towards the CoM (3,) [m], the sole centres side -> (3,) [m] with
        their yaws [rad] (flat, or pre-rotated by ``tilt[side]`` (3, 3)); returns the joint
        targets (nu,) [rad]."""
        mink = self._mink
        self.com_task.set_target(com)
        for s in FEET:
            R = yaw_rotation(yaws[s])
            if tilt is not None and s in tilt:
                R = tilt[s] @ R
            self.sole_tasks[s].set_target(
                mink.SE3.from_rotation_and_translation(mink.SO3.from_matrix(R), soles[s])
            )
        heading = mink.SO3.from_matrix(yaw_rotation(_mean_angle(yaws["right"], yaws["left"])))
        upright = mink.SE3.from_rotation_and_translation(heading, np.zeros(3))
        self.pelvis_task.set_target(upright)
        self.torso_task.set_target(upright)
        v = mink.solve_ik(
            self.configuration, self.tasks, dt, "daqp", self.params.damping, limits=self.limits
        )
        self.configuration.integrate_inplace(v, dt)
        return self.joint_targets()


def _mean_angle(a: float, b: float) -> float:
    return float(np.arctan2(np.sin(a) + np.sin(b), np.cos(a) + np.cos(b)))


__all__ = ["IKParams", "WholeBodyIK", "yaw_rotation"]
