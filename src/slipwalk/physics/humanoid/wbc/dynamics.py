"""The robot's dynamics as MuJoCo computes them, read into preallocated arrays.

``M(q) qdd + h(q, qd) = S^T tau + J_c^T f``: ``M`` the joint-space inertia (armature
included, `mujoco.mj_fullM`), ``h = qfrc_bias - qfrc_passive`` (Coriolis,
centrifugal, gravity, less the joints' passive damping), the sole sites' 6-row
Jacobians ``J = [J_p; J_r]`` (world axes, at the site) and their drift ``Jdot qd``
(`mujoco.mj_jacDot`), the pelvis' and torso's rotation Jacobians, the CoM and the
centroidal angular momentum ``L = A(q) qd`` (`mujoco.mj_angmomMat`, about the
CoM). Everything is read from one ``MjData`` whose position and velocity stages are
current (after ``mj_step1`` or ``mj_forward``): one model, no second copy of the robot.
Positions, orientations, the CoM, ``q`` and ``qd`` are views of that ``MjData``'s own
arrays (read, never written), the rest is computed into preallocated arrays.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ....errors import ParameterError
from ..model import FEET, mujoco_module
from ..robots import RobotDescription


class Dynamics:
    """The arrays one QP tick reads; `update` refreshes them from ``data``.

    Attributes:
        M: (nv, nv) [kg, kg m, kg m²] joint-space inertia.
        h: (nv,) [N, N m] bias forces less passive forces.
        J, Jdot_qd: side -> (6, nv) sole-site Jacobian, (6,) its drift [m/s², rad/s²].
        sole_pos: side -> (3,) [m]; sole_rot: side -> (3, 3); sole_vel: side -> (6,)
            [m/s, rad/s] linear then angular, world axes.
        Jr, Jrdot_qd: body -> (3, nv), (3,) for the pelvis and the torso.
        body_rot: body -> (3, 3); body_omega: body -> (3,) [rad/s].
        com, com_vel: (3,) [m], [m/s] the whole robot's; L: (3,) [kg m²/s] about it.
        q, qd: the hinge joints' angles (nu,) [rad] and rates (nu,) [rad/s], in dof order.
        normal: side -> [N] the floor's normal force on the sole, measured (its touch
            sensor, as the last physics step solved it).
        rows, rows_drift, rows_vel: (18, nv), (18,), (18,) every frame's rows together
            (right sole 0:6, left sole 6:12, pelvis 12:15, torso 15:18): ``J``, ``Jr``,
            their drifts and velocities are views of them.
    """

    def __init__(self, model: Any, robot: RobotDescription) -> None:
        mj = mujoco_module()
        self._mj, self.model = mj, model
        nv = model.nv
        if model.nq != nv + 1 or model.jnt_type[0] != mj.mjtJoint.mjJNT_FREE:
            raise ParameterError("model", model.nq, "a free base joint first, then hinges")
        self.nv, self.nu = nv, nv - 6
        # hinge dofs 6.. in order; actuator a drives dof act_dof[a]
        act_dof = model.jnt_dofadr[model.actuator_trnid[:, 0]] - 6
        if model.nu != self.nu or sorted(act_dof.tolist()) != list(range(self.nu)):
            raise ParameterError("model.actuators", model.nu, f"one actuator per hinge ({self.nu})")
        self.act_dof = np.asarray(act_dof)
        self.mass = float(np.sum(model.body_mass))
        self.site = {s: model.site(f"{s}_sole").id for s in FEET}
        self.site_body = {s: int(model.site_bodyid[self.site[s]]) for s in FEET}
        self.bodies = {"pelvis": model.body(robot.pelvis).id, "torso": model.body(robot.torso).id}
        self.M = np.zeros((nv, nv))
        self.h = np.zeros(nv)
        # every frame's Jacobian rows in one array (ROWS: both soles' 6, then the pelvis'
        # and the torso's 3 rotation rows), so that one product gives all their velocities
        # and drifts; J, Jr, sole_vel, ... are views of it
        self.rows = np.zeros((18, nv))
        self._rows_dot = np.zeros((18, nv))
        self.rows_drift = np.zeros(18)  # [m/s², rad/s²] Jdot qd of every row
        self.rows_vel = np.zeros(18)  # [m/s, rad/s] J qd of every row
        at = {
            "right": slice(0, 6),
            "left": slice(6, 12),
            "pelvis": slice(12, 15),
            "torso": slice(15, 18),
        }
        self.J = {s: self.rows[at[s]] for s in FEET}
        self._Jdot = {s: self._rows_dot[at[s]] for s in FEET}
        self.Jdot_qd = {s: self.rows_drift[at[s]] for s in FEET}
        self.sole_vel = {s: self.rows_vel[at[s]] for s in FEET}
        self.Jr = {b: self.rows[at[b]] for b in self.bodies}
        self._Jrdot = {b: self._rows_dot[at[b]] for b in self.bodies}
        self.Jrdot_qd = {b: self.rows_drift[at[b]] for b in self.bodies}
        self.body_omega = {b: self.rows_vel[at[b]] for b in self.bodies}
        self._A = np.zeros((3, nv))
        self.L = np.zeros(3)
        self.normal = dict.fromkeys(FEET, 0.0)
        self._touch = {s: int(model.sensor_adr[model.sensor(f"{s}_touch").id]) for s in FEET}
        self._data: Any = None
        self._bind(mj.MjData(model))

    def _bind(self, data: Any) -> None:
        """The arrays read as they are from ``data`` (views of its buffers, current after
        each ``mj_step1``): positions, orientations, the CoM, q and qd."""
        self._data = data
        self.sole_pos = {s: data.site_xpos[self.site[s]] for s in FEET}
        self.sole_rot = {s: data.site_xmat[self.site[s]].reshape(3, 3) for s in FEET}
        self.body_rot = {b: data.xmat[body].reshape(3, 3) for b, body in self.bodies.items()}
        self._body_pos = {b: data.xpos[body] for b, body in self.bodies.items()}
        self.com = data.subtree_com[0]
        self.com_vel = data.subtree_linvel[0]
        self.q = data.qpos[7:]
        self.qd = data.qvel[6:]

    def update(self, data: Any) -> None:
        """Read everything from ``data`` (position and velocity stages current)."""
        mj, m = self._mj, self.model
        if data is not self._data:
            self._bind(data)
        mj.mj_fullM(m, data, self.M)
        np.subtract(data.qfrc_bias, data.qfrc_passive, out=self.h)
        for s in FEET:
            site, body = self.site[s], self.site_body[s]
            J, Jd = self.J[s], self._Jdot[s]
            mj.mj_jacSite(m, data, J[:3], J[3:], site)
            mj.mj_jacDot(m, data, Jd[:3], Jd[3:], self.sole_pos[s], body)
        for b, body in self.bodies.items():
            mj.mj_jacBody(m, data, None, self.Jr[b], body)
            mj.mj_jacDot(m, data, None, self._Jrdot[b], self._body_pos[b], body)
        qd = data.qvel
        np.dot(self._rows_dot, qd, out=self.rows_drift)
        np.dot(self.rows, qd, out=self.rows_vel)
        mj.mj_subtreeVel(m, data)
        mj.mj_angmomMat(m, data, self._A, 0)
        np.dot(self._A, qd, out=self.L)
        sensors = data.sensordata
        for s in FEET:  # the touch sensors: as the last physics step solved the contacts
            self.normal[s] = float(sensors[self._touch[s]])


__all__ = ["Dynamics"]
