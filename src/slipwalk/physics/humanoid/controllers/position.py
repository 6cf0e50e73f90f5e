"""The position-level whole-body controller of a walk, one control tick at a time.

From the control-rate references and the last measurements: which soles are on the floor
(as measured, not only as planned), where each sole goes (held at its pose of touch-down,
yaw included, yielding to the double-support internal force; rejoining its plan in swing,
position and yaw alike, so that no target jumps at lift-off), how each loaded sole turns
(foot damping), how a swinging sole is turned back for the robot's lean, the DCM feedback
on the CoM, and the whole-body IK that turns all of it into joint targets for the
position servos. Equations and gains: ``docs/guide/humanoid.md``.
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from ....mpc.orientation import nearest_yaw
from ...loop import Pattern
from ..balance import DCMFeedback
from ..ik import WholeBodyIK, yaw_rotation
from ..measure import Recorder
from ..model import FEET, moved_under, mujoco_module, standing
from ..robots import RobotDescription


def _rotation_xy(angles: np.ndarray) -> np.ndarray:
    """(3, 3) rotation by angles[0] about x, then angles[1] about y [rad]."""
    cx, sx = np.cos(angles[0]), np.sin(angles[0])
    cy, sy = np.cos(angles[1]), np.sin(angles[1])
    Rx = np.array([[1.0, 0.0, 0.0], [0.0, cx, -sx], [0.0, sx, cx]])
    Ry = np.array([[cy, 0.0, sy], [0.0, 1.0, 0.0], [-sy, 0.0, cy]])
    return Rx @ Ry


def support_box(
    feet: dict[str, np.ndarray], yaw: dict[str, float], on: list[str], half: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Lower and upper corners (2,) [m] of the box around the corners of the soles ``on``
    (centres ``feet`` (3,), yaws [rad], half sizes ``half`` (2,))."""
    corners = []
    for s in on:
        c, w = np.cos(yaw[s]), np.sin(yaw[s])
        R = np.array([[c, -w], [w, c]])
        for sx in (-1, 1):
            for sy in (-1, 1):
                corners.append(feet[s][:2] + R @ (half * (sx, sy)))
    pts = np.array(corners)
    return pts.min(axis=0), pts.max(axis=0)


class _Tick:
    """One walk's position-controller state (contacts, sole offsets, yields, foot rotations).

    Args:
        params: the ``HumanoidParams``.
        pattern: the control-rate references (the soles' yaws in ``ref.yaw``), the
            planned swing flags and times since lift-off per (right, left).
        single_support: [s] the gait's swing duration (a tick in swing reads its own
            planned one, ``pattern.swing_duration``: adaptive step timing).
        rec: the measurements.
        ik: the whole-body IK.
        balance: the DCM feedback.
        half: (2,) [m] half the sole's length and width.
    """

    def __init__(
        self,
        params: Any,
        pattern: Pattern,
        single_support: float,
        rec: Recorder,
        ik: WholeBodyIK,
        balance: DCMFeedback,
        half: np.ndarray,
    ) -> None:
        self.params, self.ref = params, pattern.ref
        # ticks per MPC sample when the MPC re-plans in the loop (0: a replayed pattern)
        self.r = pattern.loop.r if pattern.loop is not None else 0
        self.swing, self.swing_time, self.T_swing = pattern.swing, pattern.since, single_support
        self.durations = pattern.swing_duration  # (n, 2) [s], 0 when not in swing
        self.rec, self.ik, self.balance, self.half = rec, ik, balance, half
        self.dt = 1.0 / params.rate
        self.contact = {s: True for s in FEET}  # the sole is held on the floor
        self.anchor: dict[str, np.ndarray | None] = dict.fromkeys(FEET)  # (x, y, yaw) held
        self.offset = {s: np.zeros(3) for s in FEET}  # [m, m, rad] a lifting sole off its plan
        self.give = {s: np.zeros(3) for s in FEET}  # [m] double-support yield
        self.ankle = {s: np.zeros(2) for s in FEET}  # [rad] foot-damping roll, pitch
        self.blend = np.zeros(3)  # [m] the CoM command's share of a re-planning jump
        self._last_cmd: np.ndarray | None = None
        self._last_i = -2
        self.ik_time = 0.0  # [s] the last tick's IK step

    def step(self, i: int) -> tuple[np.ndarray, np.ndarray]:
        """Tick ``i``: the joint targets (nu,) [rad] and the CoM sent to the IK (3,) [m]."""
        on = self._contacts(i)
        feet, yaw = self._soles(i, on)
        tilt = self._foot_damping(feet, yaw, on)
        if self.params.tilt_compensation and len(on) == 1:
            self._lean(feet, on, tilt)
        ref, rec = self.ref, self.rec
        c, v = rec.com_state()
        dc = self.balance.step(
            c[:2], v[:2], ref.com[i, :2], ref.dcom[i, :2], ref.cop[i],
            support_box(feet, yaw, on, self.half),
        )  # fmt: skip
        com = ref.com[i].copy()
        com[:2] += dc
        if self.params.replan_blend > 0 and self.r:
            # Bumpless re-planning: when the MPC re-plans from the measured state its
            # reference jumps by the last sample's tracking error; the CoM sent to the IK
            # does not (a step in it is a step in every leg joint's target): the jump is
            # carried by an offset that fades with the time constant replan_blend.
            if self._last_cmd is not None and i == self._last_i + 1 and i % self.r == 0:
                # continuous: the last command moved on at the reference's velocity
                self.blend[:2] = self._last_cmd[:2] + ref.dcom[i - 1, :2] * self.dt - com[:2]
            else:
                self.blend *= np.exp(-self.dt / self.params.replan_blend)
            com += self.blend
            self._last_cmd, self._last_i = com.copy(), i
        start = time.perf_counter()
        q = self.ik.step(com, feet, yaw, self.dt, tilt or None)
        self.ik_time = time.perf_counter() - start  # [s]
        return q, com

    def _contacts(self, i: int) -> list[str]:
        """The soles on the floor at tick ``i``. Contact as it is, not only as planned: a
        sole that should lift keeps its hold while still loaded (up to
        ``liftoff_delay``); a swinging sole loaded in the second half of its swing is on
        the floor from then on (early touch-down)."""
        rec, p = self.rec, self.params
        for k, s in enumerate(FEET):
            since = self.swing_time[i, k]
            T_swing = self.durations[i, k] or self.T_swing
            if not self.swing[i, k]:
                self.contact[s] = True
            elif self.contact[s] and 0 < since < T_swing / 2:
                # the lift-off hold, of the first half of the swing only: past it, this
                # rule would release an early touch-down the tick after it landed
                if not rec.loaded(s) or since >= p.liftoff_delay:
                    self.contact[s] = False
            elif not self.contact[s] and since > T_swing / 2 and rec.loaded(s):
                self.contact[s] = True
            if not self.contact[s]:
                self.anchor[s] = None
            elif self.anchor[s] is None:  # touch-down: the sole is held at this pose
                yaw = nearest_yaw(rec.sole_yaw(s), float(self.ref.yaw[s][i]))  # unwrapped
                self.anchor[s] = np.array([*rec.sole_position(s)[:2], yaw])
        return [s for s in FEET if self.contact[s]]

    def _soles(self, i: int, on: list[str]) -> tuple[dict[str, np.ndarray], dict[str, float]]:
        """Each sole's target centre (3,) [m] and yaw [rad]."""
        rec, p, ref = self.rec, self.params, self.ref
        load = {s: max(rec.load(s), 0.0) for s in on}
        total = sum(load.values())
        feet: dict[str, np.ndarray] = {}
        yaw: dict[str, float] = {}
        for k, s in enumerate(FEET):
            give = self.give[s]
            anchor = self.anchor[s]
            if anchor is not None:
                # A sole on the floor is held at its pose of touch-down: its target does
                # not follow a twist or a slide (that would leave the contact no restoring
                # stiffness), and two feet on the floor never fight over their distance ...
                if len(on) == 2 and total > 0:
                    # ... as it yields to the tangential force it carries beyond its share
                    # of the pair's (by load): the internal force of the closed chain.
                    f = rec.tangential(s) - load[s] / total * sum(rec.tangential(x) for x in on)
                    give[:2] += p.admittance * f * self.dt
                    np.clip(give, -p.max_yield, p.max_yield, out=give)
                held = np.array([anchor[0], anchor[1], 0.0]) + give
                self.offset[s] = np.array(
                    [held[0] - ref.feet[s][0][i][0], held[1] - ref.feet[s][0][i][1],
                     anchor[2] - ref.yaw[s][i]]
                )  # fmt: skip
                feet[s], yaw[s] = held, float(anchor[2])
            else:
                # A sole that lifted off away from its plan rejoins it by touch-down, in
                # position and yaw: offset times 1 - smoothstep, at rest at both ends.
                give[:] = 0.0
                u = min(self.swing_time[i, k] / (self.durations[i, k] or self.T_swing), 1.0)
                w = 1.0 - (10 * u**3 - 15 * u**4 + 6 * u**5)
                o = self.offset[s]
                feet[s] = ref.feet[s][0][i] + w * np.array([o[0], o[1], 0.0])
                yaw[s] = float(ref.yaw[s][i] + w * o[2])
        return feet, yaw

    def _foot_damping(
        self, feet: dict[str, np.ndarray], yaw: dict[str, float], on: list[str]
    ) -> dict[str, np.ndarray]:
        """side -> (3, 3) the rotation of a loaded sole's target (Caron et al. 2019): it
        turns so that its CoP moves to the desired one (the desired ZMP in single
        support, its centre in double support), leaking back to flat."""
        rec, p, half = self.rec, self.params, self.half
        tilt: dict[str, np.ndarray] = {}
        for s in FEET:
            ankle = self.ankle[s]
            if s in on and rec.loaded(s) and p.foot_damping > 0:
                c, w = np.cos(yaw[s]), np.sin(yaw[s])
                R2 = np.array([[c, w], [-w, c]])  # world -> sole
                d = R2 @ (rec.cop_now(s) - feet[s][:2])
                want = R2 @ (self.balance.zmp - feet[s][:2]) if len(on) == 1 else np.zeros(2)
                want = np.clip(want, -half + p.cop_margin, half - p.cop_margin)
                rate = p.foot_damping * rec.load(s) * np.array([d[1] - want[1], -(d[0] - want[0])])
                ankle += (rate - ankle / p.foot_leak) * self.dt
                np.clip(ankle, -0.1, 0.1, out=ankle)
            elif s not in on:
                ankle[:] = 0.0
            if np.any(ankle):
                Ry = yaw_rotation(yaw[s])
                tilt[s] = Ry @ _rotation_xy(ankle) @ Ry.T
        return tilt

    def _lean(
        self, feet: dict[str, np.ndarray], on: list[str], tilt: dict[str, np.ndarray]
    ) -> None:
        """The real robot leans off the IK's model (servo compliance): the swing sole's
        target is turned back about the stance sole so that it lands flat, on time."""
        pelvis = self.rec.pelvis
        d = self.rec.body_rotation(pelvis) @ self.ik.body_rotation(pelvis).T
        a = feet[on[0]]
        for s in FEET:
            if s not in on:
                feet[s] = a + d.T @ (feet[s] - a)
                tilt[s] = d.T


class PositionControl:
    """The position-level controller: DCM feedback, whole-body IK (mink), position servos
    ([`WholeBodyController`][slipwalk.physics.humanoid.controllers.base.WholeBodyController]).

    Args:
        model: the robot's ``MjModel`` with position servos.
        robot: its description.
        scenario: the walk's scenario (the LIPM's omega, the gait).
        params: the ``HumanoidParams``.
        pattern: the control-rate references.
    """

    actuators = "position"

    def __init__(
        self, model: Any, robot: RobotDescription, scenario: Any, params: Any, pattern: Pattern
    ) -> None:
        self.model, self.robot, self.params, self.pattern = model, robot, params, pattern
        self.T = scenario.params.gait.single_support
        self.balance = DCMFeedback(params.balance, scenario.params.robot.omega)
        self.ik = WholeBodyIK(model, robot, standing(model, robot), params.ik)
        self.half = np.array([robot.sole_size[0] / 2, robot.sole_size[1] / 2])
        self.com = pattern.ref.com[0].copy()
        self.zmp = self.balance.zmp
        self.solve_time = 0.0
        self.fallbacks = 0
        self._tick: _Tick | None = None

    def start(self, data: Any, rec: Recorder) -> None:
        mj, model, ik, ref = mujoco_module(), self.model, self.ik, self.pattern.ref
        dt = 1.0 / self.params.rate
        target = {s: ref.feet[s][0][0] for s in FEET}
        yaw0 = {s: float(ref.yaw[s][0]) for s in FEET}
        # from the standing posture moved under the first CoM: a start far from the
        # origin is not a 60 m reach for half a second of IK ticks
        near = moved_under(model, ik.q, ref.com[0])
        if not np.array_equal(near, ik.q):  # (a start near the origin: as it always was)
            ik.configuration.update(near)
        for _ in range(round(0.5 / dt)):  # the first references, half a second of IK ticks
            ik.step(ref.com[0], target, yaw0, dt)
        data.qpos[:] = ik.q
        mj.mj_forward(model, data)
        data.qpos[2] -= min(data.site_xpos[model.site(f"{s}_sole").id][2] for s in FEET)
        ik.configuration.update(data.qpos.copy())
        ik.set_posture(data.qpos.copy())
        data.ctrl[:] = ik.joint_targets()
        self._tick = _Tick(self.params, self.pattern, self.T, rec, ik, self.balance, self.half)

    def begin(self) -> None:
        self.fallbacks = 0

    def step(self, i: int, data: Any) -> None:
        assert self._tick is not None, "start() first"
        data.ctrl[:], self.com = self._tick.step(i)
        self.zmp = self.balance.zmp
        self.solve_time = self._tick.ik_time


__all__ = ["PositionControl", "support_box"]
