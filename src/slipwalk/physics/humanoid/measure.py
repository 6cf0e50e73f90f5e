"""What the humanoid replay measures, per control tick and per stance contact.

Per tick: the whole robot's CoM and DCM (``c + c'/omega``) against the plan's, each
sole's centre, yaw, contact force (floor on sole, world frame) and centre of pressure,
the torso's and the pelvis' tilt from upright, the pelvis height. Per planned stance
contact (``steps``, the columns of `STEP_COLUMNS`): slip = the distance the sole
centre travels while it carries at least ``min_load`` of the weight; the force ratio
``|f_t| / f_n`` and its share of the floor's friction under that sole; the CoP margin =
the distance from the CoP to the nearest sole edge (in the sole's frame) kept during 99 %
of the single support (the sole carries the robot alone); 0: it rests on an edge, tips; the first ``impact_window`` after each touch-down reported
apart (``impact_slip``, part of ``slip``; ``impact_load`` in weights; ``impact_ratio``).

A fall ends the run: the pelvis below ``fall_height`` or tilted beyond ``fall_tilt``
(the robot description's bounds), or the floor touching any body but a sole.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any

import numpy as np

from ...estimation import SoleReading
from ...mpc.orientation import onto_reference
from ...params import GRAVITY
from ...scenario.files import Scenario
from ..control import ControlTrajectory
from ..loop import Pattern
from ..replay import Replay, contacts, floor_contact_arrays, in_sole, step_columns
from .model import FEET, FLOOR, mujoco_module
from .robots import RobotDescription

EPS = 1e-9


@dataclass
class HumanoidReplay(Replay):
    """A run walked by a humanoid; n control ticks at ``t``. As
    [`Replay`][slipwalk.physics.replay.Replay] (``com``, ``com_ref``, ``feet`` = sole centres,
    ``force``, ``cop``, ``mu``, ``mu_feet``, ``steps``, the fall), plus:

    Attributes:
        robot: the robot model's name.
        mass: [kg] the simulated robot's mass.
        dcm, dcm_ref: (n, 2) [m] measured and planned DCM ``c + c'/omega``.
        com_cmd: (n, 3) [m] the CoM sent to the IK (plan + balance correction).
        zmp_des: (n, 2) [m] the desired ZMP of the DCM feedback.
        yaw: side -> (n,) [rad] each sole's yaw, measured, on the plan's unwrapped yaws
            (within pi of the reference; a turn past +-pi does not jump by 2 pi).
        torso_tilt, pelvis_tilt: (n,) [rad] angle of the body's z axis from vertical.
        pelvis_height: (n,) [m] above the floor.
        sole_slip: side -> (n,) [m] how far the sole slid on the floor into each tick: the
            horizontal moves of its material points at MuJoCo's contact points since the
            tick before, weighted by their normal forces (0 at the first tick and without
            contact). A sole rolling over an edge slides by nothing (its points on the
            edge stand still) while its centre moves; a sole spinning about its CoP slides
            at its corners. Slip is counted on it.
        twist: side -> (n,) [N m] the floor's moment on the sole about the vertical
            through its CoP; twist_capacity: side -> (n,) [N m] the most the floor can
            give there, ``mu sum(f_n |p - CoP|)`` over MuJoCo's contact points.
        torque_usage: (n,) [-] the largest joint torque MuJoCo applied (``qfrc_actuator``)
            over its URDF limit.
        joint_usage: (n, nu) [-] each actuated joint's, in actuator order
            (``torque_usage`` is its largest).
        joint_names: (nu,) the actuated joints' names.
        support_joints: (nu,) bool: the joints that carry the robot, those on the chains
            from the floating base to the soles and to the torso (legs, torso); the others
            are the limbs' (arms, head, grippers), whose torques move the centroidal
            momentum but hold no weight.
        plan_ratio: (n,) [-] the force ratio the plan asks, ``|c''| / g`` (the LIPM's).
        mu_cone: side -> (n,) [-] the cone the whole-body controller was given under the
            sole for the forces measured at each tick (those of the tick before's
            commands): ``[robot] friction_margin`` times the friction the MPC was told
            there (the torque controller's corner cones; the position controller has none,
            its figure is the same number for comparison).
        controller: the whole-body controller, ``"torque"`` or ``"position"``.
        control_time: (n,) [s] the whole-body controller's time per tick (wall).
        solve_time: (n,) [s] its solver's share of it: the torque QP's DAQP solve, or the
            position controller's IK step (mink's QP and its model update).
        fallbacks: ticks its fallback solved (the torque QP with weighted contacts).
        wall_time, cpu_time: [s] the walk loop's wall and process CPU time.
        step_time: [s] the CPU time of one bare ``mj_step`` of this robot on its floor,
            the mean of samples taken along the walk (its states, the load of the moment;
            [`step_time`][slipwalk.physics.humanoid.model.step_time]), their cost not in
            ``cpu_time``.
        substeps: physics steps per control tick.
    """

    robot: str = ""
    mass: float = 0.0  # [kg] the simulated robot's (the scenario's may differ)
    dcm: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    dcm_ref: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    com_cmd: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    zmp_des: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    yaw: dict[str, np.ndarray] = field(default_factory=dict)
    torso_tilt: np.ndarray = field(default_factory=lambda: np.zeros(0))
    pelvis_tilt: np.ndarray = field(default_factory=lambda: np.zeros(0))
    pelvis_height: np.ndarray = field(default_factory=lambda: np.zeros(0))
    sole_slip: dict[str, np.ndarray] = field(default_factory=dict)
    twist: dict[str, np.ndarray] = field(default_factory=dict)
    twist_capacity: dict[str, np.ndarray] = field(default_factory=dict)
    torque_usage: np.ndarray = field(default_factory=lambda: np.zeros(0))
    joint_usage: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    joint_names: tuple[str, ...] = ()
    support_joints: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=bool))
    plan_ratio: np.ndarray = field(default_factory=lambda: np.zeros(0))
    mu_cone: dict[str, np.ndarray] = field(default_factory=dict)
    controller: str = ""
    control_time: np.ndarray = field(default_factory=lambda: np.zeros(0))
    solve_time: np.ndarray = field(default_factory=lambda: np.zeros(0))
    fallbacks: int = 0
    wall_time: float = 0.0  # [s]
    cpu_time: float = 0.0  # [s]
    step_time: float = 0.0  # [s]
    substeps: int = 1

    @property
    def real_time_factor(self) -> float:
        """[-] the simulated time over the loop's wall time (above 1: faster than real
        time; on a shared machine, see `cpu_real_time_factor`)."""
        return float(self.t[-1]) / max(self.wall_time, 1e-9)

    @property
    def cpu_real_time_factor(self) -> float:
        """[-] the simulated time over the loop's CPU time: the factor on an idle core."""
        return float(self.t[-1]) / max(self.cpu_time, 1e-9)

    @property
    def cpu_over_physics(self) -> float:
        """[-] the walk loop's CPU time over MuJoCo's own stepping of it (its physics steps
        times `step_time`): what the walk costs per unit of bare physics, a figure that
        does not move with the machine's load as the CPU time does (NaN if not measured)."""
        physics = len(self.t) * self.substeps * self.step_time
        return self.cpu_time / physics if physics > 0 else float("nan")

    @property
    def weight(self) -> float:
        """[N] the simulated robot's weight (what "loaded" is a share of)."""
        return self.mass * GRAVITY if self.mass > 0 else super().weight

    @cached_property
    def _windows(self) -> dict[str, np.ndarray]:
        """The touch-down and lift-off windows (read-only), found once per replay."""
        t, w = self.t, self.params.impact_window
        end = self.run.n * self.run.scenario.params.gait.sample_time
        on = [float(x) for x in self.run.footsteps["t_land"][1:]]
        off = [t_off for *_, t_off in contacts(self.run) if t_off < end - 1e-9]
        for s in FEET:
            loaded = self.force[s][:, 2] > self.params.min_load * self.weight
            on += t[np.flatnonzero(loaded[1:] & ~loaded[:-1]) + 1].tolist()
            off += t[np.flatnonzero(loaded[:-1] & ~loaded[1:]) + 1].tolist()
        down, up = np.zeros(len(t), dtype=bool), np.zeros(len(t), dtype=bool)
        for t0 in on:
            down[(t >= t0 - 1e-9) & (t < t0 + w)] = True
        for t1 in off:
            up[(t > t1 - w - 1e-9) & (t <= t1 + 1e-9)] = True
        out = {"touch-down": down, "lift-off": up, "both": down | up}
        for mask in out.values():
            mask.flags.writeable = False
        return out

    def touchdowns(self) -> np.ndarray:
        """(n,) bool: the ticks within ``impact_window`` after a touch-down of either sole,
        planned (a landing of the plan) or measured (its load rising through ``min_load``
        of the weight): the impact shares the load between both soles anew."""
        return self._windows["touch-down"]

    def liftoffs(self) -> np.ndarray:
        """(n,) bool: the ticks within ``impact_window`` before a lift-off of either sole,
        planned (the end of a contact window) or measured (its load falling through
        ``min_load`` of the weight): the last newtons of a sole leaving the floor, its
        corners in and out of MuJoCo's contact a few micrometres deep."""
        return self._windows["lift-off"]

    def transients(self) -> np.ndarray:
        """(n,) bool: the touch-down and lift-off windows
        ([`touchdowns`][slipwalk.physics.humanoid.measure.HumanoidReplay.touchdowns],
        [`liftoffs`][slipwalk.physics.humanoid.measure.HumanoidReplay.liftoffs])."""
        return self._windows["both"]

    def cone_usage(self, steady: bool = True) -> np.ndarray:
        """(n, 2) [-] the measured force ratio of (right, left) over the cone the
        controller was given (`mu_cone`), on its loaded ticks (``steady``: outside the
        touch-down and lift-off windows, [`transients`][slipwalk.physics.humanoid.measure.HumanoidReplay.transients]);
        NaN elsewhere."""
        ratio = np.column_stack([self.ratio(s) for s in FEET])
        if steady:
            ratio[self.transients()] = np.nan
        return ratio / np.column_stack([self.mu_cone[s] for s in FEET])

    def transient_usage(self) -> np.ndarray:
        """(n, 2) [-] the measured force ratio of (right, left) over the floor's friction
        under that sole, on its loaded ticks in the touch-down and lift-off windows; NaN
        elsewhere (what ``max_usage`` leaves out)."""
        ratio = np.column_stack([self.ratio(s) for s in FEET])
        ratio[~self.transients()] = np.nan
        return ratio / np.column_stack([self.mu_feet[s] for s in FEET])

    def worst_transient(self) -> dict[str, Any] | None:
        """The loaded tick in a touch-down or lift-off window (what
        [`worst_contact`][slipwalk.physics.validation.worst_contact] leaves out) whose force
        ratio came closest to the floor's friction under its sole: kind ("touch-down" or
        "lift-off"), side, t [s], ratio, mu, usage = ratio / mu, load [weights],
        cone_usage (over the cone the controller was given); None without one."""
        u = self.transient_usage()
        if np.all(np.isnan(u)):
            return None
        i, k = np.unravel_index(int(np.nanargmax(u)), u.shape)
        side = FEET[k]
        return {
            "kind": "touch-down" if self.touchdowns()[i] else "lift-off",
            "side": side,
            "t": float(self.t[i]),
            "ratio": float(self.ratio(side)[i]),
            "mu": float(self.mu_feet[side][i]),
            "usage": float(u[i, k]),
            "load": float(self.force[side][i, 2] / self.weight),
            "cone_usage": float(self.cone_usage(steady=False)[i, k]),
        }

    def slid(self, side: str) -> np.ndarray:
        """(n - 1,) [m] how far the sole of ``side`` slid into each tick after the first
        (``sole_slip``, at its contact points)."""
        return self.sole_slip[side][1:]

    def slip_per_tick(self) -> np.ndarray:
        """(n,) [m] how far the loaded soles slid into each tick, counted as `steps` counts
        slip (a sole's move between two ticks of its contact window on which it carries
        at least ``min_load`` of the weight): sums to ``total_slip``."""
        out = np.zeros(len(self.t))
        for _, side, t_on, t_off in contacts(self.run):
            _, _, moved, counted = _slip_moves(self, side, t_on, t_off)
            out[1:] += np.where(counted, moved, 0.0)
        return out

    def min_cop_margin(self, first: bool = False) -> float:
        """[m] the least CoP margin (`steps`' ``cop_margin``) of the stance contacts after
        the first (the walk's own), or of the first alone (``first``: the weight shift from
        standing); NaN if none has one."""
        index = np.asarray(self.steps["index"])
        m = np.asarray(self.steps["cop_margin"], dtype=float)[index == 0 if first else index > 0]
        return float(np.nanmin(m)) if np.isfinite(m).any() else float("nan")

    @property
    def dcm_error(self) -> np.ndarray:
        """(n,) [m] horizontal distance between measured and planned DCM."""
        return np.hypot(*(self.dcm - self.dcm_ref).T)

    def summary(self) -> dict[str, Any]:
        """The point-mass replay's summary (NaN where no contact had a value) plus the
        humanoid's: robot, balance, max_dcm_error [m], max_torso_tilt [rad], walked [s],
        duration [s], steady_slip [m] (slip outside the touch-down windows),
        min_cop_margin_walking [m] (as min_cop_margin, the first stance contact, the weight
        shift from standing, left out)."""
        with warnings.catch_warnings():
            warnings.filterwarnings("ignore", "All-NaN", RuntimeWarning)
            out = super().summary()
        s = self.steps
        out.update(
            robot=self.robot,
            balance=_balance(self.params, self.controller),
            max_dcm_error=float(np.max(self.dcm_error)),  # [m]
            max_torso_tilt=float(np.max(self.torso_tilt)),  # [rad]
            walked=float(self.t[-1]),  # [s] until the end or the fall
            duration=float(self.run.n * self.run.scenario.params.gait.sample_time),  # [s]
            steady_slip=float(np.sum(s["slip"]) - np.sum(s["impact_slip"])),  # [m]
            controller=self.controller,
            max_torque_usage=float(np.nanmax(self.torque_usage, initial=0.0)),  # [-]
            max_cone_usage=_nanmax(self.cone_usage()),  # [-] outside touch-down, lift-off
            max_touchdown_cone_usage=_nanmax(self.cone_usage(steady=False)),  # [-] all loaded
            max_transient_usage=_nanmax(self.transient_usage()),  # [-] of the floor's mu
            max_liftoff_cone_usage=_nanmax(  # [-] the lift-off windows' alone
                self.cone_usage(steady=False)[self.liftoffs() & ~self.touchdowns()]
            ),
            fallbacks=self.fallbacks,
            real_time_factor=self.real_time_factor,
            cpu_real_time_factor=self.cpu_real_time_factor,
            cpu_over_physics=self.cpu_over_physics,
            min_cop_margin_walking=self.min_cop_margin(),
        )
        return out

    def sample_columns(self) -> dict[str, np.ndarray]:
        cols = super().sample_columns()
        for k, a in enumerate("xy"):
            cols[f"dcm_{a}"] = self.dcm[:, k]
            cols[f"dcm_ref_{a}"] = self.dcm_ref[:, k]
            cols[f"zmp_des_{a}"] = self.zmp_des[:, k]
        for k, a in enumerate("xyz"):
            cols[f"com_cmd_{a}"] = self.com_cmd[:, k]
        cols["torso_tilt"] = self.torso_tilt
        cols["pelvis_tilt"] = self.pelvis_tilt
        cols["pelvis_height"] = self.pelvis_height
        cols["plan_ratio"] = self.plan_ratio
        for side in FEET:
            cols[f"{side[0]}mu_cone"] = self.mu_cone[side]
        for side in FEET:
            cols[f"{side[0]}sole_slip"] = self.sole_slip[side]
            cols[f"{side[0]}twist"] = self.twist[side]
            cols[f"{side[0]}twist_capacity"] = self.twist_capacity[side]
        cols["torque_usage"] = self.torque_usage
        cols["control_time"] = self.control_time
        cols["solve_time"] = self.solve_time
        return cols


def _nanmax(a: np.ndarray) -> float:
    """The largest value that is not NaN (NaN if none)."""
    return float(np.nanmax(a)) if np.any(~np.isnan(a)) else float("nan")


def _balance(params: Any, controller: str) -> bool:
    """Whether the walk's DCM feedback was on (the torque or the position controller's)."""
    if controller == "torque":
        return bool(getattr(getattr(params, "torque", None), "dcm_feedback", False))
    return bool(getattr(getattr(params, "balance", None), "enabled", False))


def support_joints(model: Any, robot: RobotDescription) -> np.ndarray:
    """(nu,) bool: the actuators whose joint is on a chain from the floating base to a
    sole or to the torso (the legs and the torso: what carries the robot), in actuator
    order; the others are the limbs' (arms, head, grippers)."""
    bodies: set[int] = set()
    for link in (*robot.ankles.values(), robot.torso):
        b = model.body(link).id
        while b > 0:
            bodies.add(b)
            b = int(model.body_parentid[b])
    joint_body = model.jnt_bodyid[model.actuator_trnid[:, 0]]
    return np.array([int(b) in bodies for b in joint_body], dtype=bool)


def _tilt(xmat: np.ndarray) -> float:
    """[rad] angle of a body's z axis from the vertical (xmat row-major (9,))."""
    return math.acos(min(max(float(xmat[8]), -1.0), 1.0))


class Recorder:
    """Measures the humanoid's state every control tick into preallocated arrays."""

    def __init__(
        self,
        model: Any,
        data: Any,
        robot: RobotDescription,
        scenario: Scenario,
        params: Any,
        ref: ControlTrajectory,
        mu: np.ndarray,
    ) -> None:
        self._mj = mujoco_module()
        self.model, self.data, self.robot, self.scenario, self.params, self.ref = (
            model, data, robot, scenario, params, ref,
        )  # fmt: skip
        n = ref.n
        self.site = {s: model.site(f"{s}_sole").id for s in FEET}
        self._elliptic = bool(model.opt.cone == self._mj.mjtCone.mjCONE_ELLIPTIC)
        self._geom_sole = np.full(model.ngeom, 2, dtype=np.intp)  # geom -> its sole (2: none)
        for k, s in enumerate(FEET):
            self._geom_sole[model.geom(f"{s}_sole").id] = k
        self.floor = model.geom(FLOOR).id
        self.pelvis = model.body(robot.pelvis).id
        self.torso = model.body(robot.torso).id
        self.omega = scenario.params.robot.omega
        self.mu_feet = {s: np.asarray(mu, dtype=float).copy() for s in FEET}
        self.com = np.full((n, 3), np.nan)
        self.dcom = np.full((n, 3), np.nan)
        self.dcm = np.full((n, 2), np.nan)
        self.sole_slip = {s: np.zeros(n) for s in FEET}
        self._rotation = {s: np.eye(3) for s in FEET}  # each sole's, at the tick before
        self.twist = {s: np.zeros(n) for s in FEET}
        self.twist_capacity = {s: np.zeros(n) for s in FEET}
        limit = np.abs(model.jnt_actfrcrange[model.actuator_trnid[:, 0]]).max(axis=1)
        self.torque_limit = np.where(limit > 0, limit, np.inf)  # (nu,) [N m]
        self.torque_usage = np.full(n, np.nan)
        self.joint_usage = np.full((n, model.nu), np.nan)
        self.joint_names = tuple(model.actuator(k).name for k in range(model.nu))
        self.support_joints = support_joints(model, robot)
        self._act_dof = model.jnt_dofadr[model.actuator_trnid[:, 0]]  # (nu,) each hinge's dof
        self.push = np.zeros((n, 2))  # [N] the force applied on the pelvis over each tick
        self.com_cmd = ref.com.copy()
        self.zmp_des = ref.cop.copy()
        self.feet = {s: np.full((n, 3), np.nan) for s in FEET}
        self.yaw = {s: np.full(n, np.nan) for s in FEET}
        self.force = {s: np.zeros((n, 3)) for s in FEET}
        self.cop = {s: np.full((n, 2), np.nan) for s in FEET}
        self.torso_tilt = np.full(n, np.nan)
        self.pelvis_tilt = np.full(n, np.nan)
        self.pelvis_height = np.full(n, np.nan)
        self.fell, self.fall_time, self.reason = False, float("nan"), ""
        self.last = n - 1
        self._f6 = np.zeros(6)
        self._v6 = np.zeros(6)
        self.weight = float(np.sum(model.body_mass)) * GRAVITY
        self._load = {s: self.weight / 2 for s in FEET}  # standing, before the first tick
        self._tangential = {s: np.zeros(2) for s in FEET}
        self._cop = {s: np.zeros(2) for s in FEET}
        self._cop3 = np.zeros((3, 2))  # [m] this tick's CoP per sole, 0 for other bodies

    def com_state(self) -> tuple[np.ndarray, np.ndarray]:
        """The whole robot's CoM (3,) [m] and its velocity (3,) [m/s]."""
        self._mj.mj_subtreeVel(self.model, self.data)
        return self.data.subtree_com[0].copy(), self.data.subtree_linvel[0].copy()

    def loaded(self, side: str) -> bool:
        """Whether the sole carries at least ``min_load`` of the weight (last measured)."""
        return bool(self._load[side] > self.params.min_load * self.weight)

    def load(self, side: str) -> float:
        """[N] the sole's normal force, last measured."""
        return float(self._load[side])

    def cop_now(self, side: str) -> np.ndarray:
        """(2,) [m] the sole's CoP, last measured (the sole centre without contact)."""
        return self._cop[side]

    def tangential(self, side: str) -> np.ndarray:
        """(2,) [N] the floor's tangential force on the sole, last measured."""
        return self._tangential[side]

    def sole_position(self, side: str) -> np.ndarray:
        """(3,) [m] the sole's centre now."""
        return self.data.site_xpos[self.site[side]]

    def body_rotation(self, body: int) -> np.ndarray:
        """(3, 3) a body's orientation now."""
        return self.data.xmat[body].reshape(3, 3)

    def sole_yaw(self, side: str) -> float:
        """[rad] the sole's yaw now."""
        R = self.data.site_xmat[self.site[side]]
        return math.atan2(R[3], R[0])

    def sole_velocity(self, side: str) -> tuple[np.ndarray, float]:
        """The sole centre's horizontal velocity (2,) [m/s] and the sole's yaw rate
        [rad/s] now (kinematics; the centre of its bottom face)."""
        self._mj.mj_objectVelocity(
            self.model, self.data, self._mj.mjtObj.mjOBJ_SITE, self.site[side], self._v6, 0
        )
        return self._v6[3:5].copy(), float(self._v6[2])

    def _sole_rotation(self, side: str) -> np.ndarray:
        """(3, 3) the sole's orientation now."""
        return self.data.site_xmat[self.site[side]].reshape(3, 3)

    def reading(self, i: int, side: str, contact: bool) -> SoleReading:
        """What the estimator reads of a sole at tick ``i`` (after `measure`): the
        floor's force and moment about the vertical through the CoP (a force-torque
        sensor), the sole's velocity, yaw rate and heading (kinematics)."""
        v, spin = self.sole_velocity(side)
        return SoleReading(
            self.force[side][i].copy(), v, self.feet[side][i, :2].copy(), contact,
            spin=spin, cop=self._cop[side].copy(), moment=float(self.twist[side][i]),
            yaw=float(self.yaw[side][i]),
        )  # fmt: skip

    def sole_poses(self) -> dict[str, np.ndarray]:
        """side -> (x, y, yaw) [m, m, rad] of each sole now (where a swing foot landed)."""
        return {s: np.array([*self.sole_position(s)[:2], self.sole_yaw(s)]) for s in FEET}

    def command(self, i: int, com: np.ndarray, zmp: np.ndarray) -> None:
        self.com_cmd[i] = com
        self.zmp_des[i] = zmp

    def measure(self, i: int) -> None:
        """Record tick ``i``; flag a fall."""
        mj, model, data = self._mj, self.model, self.data
        mj.mj_subtreeVel(model, data)
        c, v = self.com[i], self.dcom[i]
        c[:], v[:] = data.subtree_com[0], data.subtree_linvel[0]
        self.dcm[i] = c[:2] + v[:2] / self.omega
        for s in FEET:
            self.feet[s][i] = data.site_xpos[self.site[s]]
            # on the plan's unwrapped yaws, as the plan's logs are
            self.yaw[s][i] = onto_reference(self.sole_yaw(s), float(self.ref.yaw[s][i]))
        geom, pos, fw = floor_contact_arrays(mj, model, data, self.floor, self._elliptic)
        # per contact: its sole (0 right, 1 left) or 2 (another body); sums per sole in
        # the contacts' order (np.bincount adds in sequence)
        sole = self._geom_sole[geom]
        fx, fy, fz = fw[:, 0], fw[:, 1], fw[:, 2]
        Fx, Fy, Fz, Mx, My = (
            np.bincount(sole, w, 3).tolist() for w in (fx, fy, fz, fz * pos[:, 0], fz * pos[:, 1])
        )
        cop = self._cop3  # the other bodies' row stays 0
        for k, s in enumerate(FEET):
            self.force[s][i] = Fx[k], Fy[k], Fz[k]
            self._load[s] = Fz[k]
            self._tangential[s] = self.force[s][i, :2]
            if Fz[k] > 0:
                c_s = self.cop[s][i]
                c_s[0], c_s[1] = Mx[k] / Fz[k], My[k] / Fz[k]
            else:
                c_s = self.feet[s][i, :2]
            self._cop[s] = cop[k] = c_s
        if len(sole):
            # the moment about the vertical through the CoP, and the most the floor can
            # give at these contact points: mu sum(f_n |p - CoP|) (Coulomb, per point)
            p = pos[:, :2] - cop[sole]
            px, py = p[:, 0], p[:, 1]
            twist = np.bincount(sole, px * fy - py * fx, 3).tolist()
            capacity = np.bincount(sole, np.maximum(fz, 0.0) * np.hypot(px, py), 3).tolist()
            for k, s in enumerate(FEET):
                self.twist[s][i] = twist[k]
                self.twist_capacity[s][i] = self.mu_feet[s][i] * capacity[k]
                if i and k in sole:  # the pose before: feet[i - 1] and the kept rotation
                    on = sole == k
                    self.sole_slip[s][i] = contact_slip(
                        pos[on], fz[on], self.feet[s][i - 1], self._rotation[s],
                        self.feet[s][i], self._sole_rotation(s),
                    )  # fmt: skip
        for s in FEET:
            self._rotation[s][:] = self._sole_rotation(s)
        other = ""
        if (sole == 2).any():
            other = model.body(int(model.geom_bodyid[geom[np.argmax(sole == 2)]])).name
        # what MuJoCo applied (a servo's request beyond the joint's force limit is cut)
        applied = data.qfrc_actuator[self._act_dof]
        usage = self.joint_usage[i]
        np.divide(np.abs(applied), self.torque_limit, out=usage)
        self.torque_usage[i] = usage.max()
        self.torso_tilt[i] = _tilt(data.xmat[self.torso])
        self.pelvis_tilt[i] = _tilt(data.xmat[self.pelvis])
        self.pelvis_height[i] = data.xpos[self.pelvis][2]
        r = self.robot
        if other:
            self.reason = f"{other} touched the floor"
        elif self.pelvis_height[i] < r.fall_height:
            self.reason = f"pelvis below {r.fall_height:g} m"
        elif self.pelvis_tilt[i] > r.fall_tilt:
            self.reason = f"pelvis tilted beyond {r.fall_tilt:g} rad"
        if self.reason:
            self.fell, self.fall_time, self.last = True, float(self.ref.t[i]), i

    def _cone(self, told: np.ndarray) -> np.ndarray:
        """(n,) the cone the forces measured at each tick met: the force read at tick i is
        the physics' answer to the commands of tick i - 1, under that tick's cone."""
        out = np.empty_like(told)
        out[0], out[1:] = told[0], told[:-1]
        return self.scenario.params.robot.friction_margin * out

    def result(self, pattern: Pattern, **extra: Any) -> HumanoidReplay:
        """What was measured, up to the end or the fall, of the walked ``pattern``;
        ``extra``: the controller's fields of [`HumanoidReplay`][slipwalk.physics.humanoid.measure.HumanoidReplay] (``controller``,
        ``control_time`` (n,) cut to the walk here, ``fallbacks``, ``wall_time``,
        ``cpu_time``)."""
        keep = slice(0, self.last + 1)
        for key in ("control_time", "solve_time"):
            if key in extra:
                extra[key] = extra[key][keep]
        ref, omega = self.ref, self.omega
        out = HumanoidReplay(
            run=pattern.run(),
            params=self.params,
            t=ref.t[keep],
            com=self.com[keep],
            com_ref=ref.com[keep],
            feet={s: self.feet[s][keep] for s in FEET},
            force={s: self.force[s][keep] for s in FEET},
            cop={s: self.cop[s][keep] for s in FEET},
            mu=np.minimum(self.mu_feet["right"], self.mu_feet["left"])[keep],
            steps={},
            fell=self.fell,
            fall_time=self.fall_time,
            fall_reason=self.reason,
            mu_feet={s: self.mu_feet[s][keep] for s in FEET},
            robot=self.robot.name,
            mass=self.weight / GRAVITY,
            dcm=self.dcm[keep],
            dcm_ref=(ref.com[:, :2] + ref.dcom[:, :2] / omega)[keep],
            com_cmd=self.com_cmd[keep],
            zmp_des=self.zmp_des[keep],
            yaw={s: self.yaw[s][keep] for s in FEET},
            torso_tilt=self.torso_tilt[keep],
            pelvis_tilt=self.pelvis_tilt[keep],
            pelvis_height=self.pelvis_height[keep],
            dcom=self.dcom[keep],
            push=self.push[keep],
            in_loop=pattern.loop is not None,
            estimate=pattern.estimate,
            sole_slip={s: self.sole_slip[s][keep] for s in FEET},
            twist={s: self.twist[s][keep] for s in FEET},
            twist_capacity={s: self.twist_capacity[s][keep] for s in FEET},
            torque_usage=self.torque_usage[keep],
            joint_usage=self.joint_usage[keep],
            joint_names=self.joint_names,
            support_joints=self.support_joints,
            plan_ratio=np.hypot(*ref.ddcom[keep, :2].T) / GRAVITY,
            mu_cone={s: self._cone(pattern.told[s])[keep] for s in FEET},
            **extra,
        )
        out.steps = step_table(out, self.robot)
        return out


def contact_slip(
    points: np.ndarray, normal: np.ndarray, p0: np.ndarray, R0: np.ndarray, p: np.ndarray,
    R: np.ndarray,
) -> float:  # fmt: skip
    """[m] how far a sole slid on the floor over one tick: the horizontal moves of its
    material points at the contact ``points`` (k, 3) [m] from its pose before (``p0``
    (3,) [m], ``R0`` (3, 3)) to its pose now (``p``, ``R``), weighted by the points'
    ``normal`` forces (k,) [N]; 0 without a load. Displacements, as its centre's path
    was counted (a velocity's would add the contacts' jitter within the tick)."""
    f = np.maximum(normal, 0.0)
    total = float(np.add.reduce(f))
    if total <= 0:
        return 0.0
    before = p0 + ((points - p) @ R) @ R0.T  # where the points were, fixed in the sole
    d = points[:, :2] - before[:, :2]
    return float(np.dot(f, np.hypot(d[:, 0], d[:, 1])) / total)


def _path(p: np.ndarray) -> float:
    """[m] length of the horizontal path through the rows of p (k, 2)."""
    return float(np.sum(np.hypot(*np.diff(p, axis=0).T))) if len(p) > 1 else 0.0


def _slip_moves(
    rep: HumanoidReplay, side: str, t_on: float, t_off: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The slip rule of one contact window of ``side`` from ``t_on`` to ``t_off`` [s]:
    ``inside`` (n,) its ticks, ``loaded`` (n,) those on which the sole carries at least
    ``min_load`` of the weight, ``moved`` (n - 1,) [m] how far the sole slid into each
    tick (`HumanoidReplay.slid`) and ``counted`` (n - 1,) the moves that are slip (between
    two loaded ticks)."""
    t = rep.t
    inside = (t >= t_on - EPS) & (t <= t_off + EPS)
    loaded = inside & (rep.force[side][:, 2] > rep.params.min_load * rep.weight)
    return inside, loaded, rep.slid(side), loaded[1:] & loaded[:-1]


def step_table(rep: HumanoidReplay, robot: RobotDescription) -> dict[str, np.ndarray]:
    """One row per planned stance contact reached (columns `STEP_COLUMNS`)."""
    half = np.array([robot.sole_size[0] / 2, robot.sole_size[1] / 2])
    t, w = rep.t, rep.weight
    transient = rep.transients()
    rows: list[tuple] = []
    for index, side, t_on, t_off in contacts(rep.run):
        if t_on > t[-1] + EPS:
            break
        f = rep.force[side]
        # slip: the sole's path over runs of consecutive loaded ticks
        inside, loaded, moved, both = _slip_moves(rep, side, t_on, t_off)
        impact = inside & (t < t_on + rep.params.impact_window) if index > 0 else inside & False
        steady = loaded & ~impact
        p = rep.feet[side][:, :2]
        slip = float(np.sum(moved[both]))
        impact_slip = float(np.sum(moved[both & impact[1:]]))
        idx = np.flatnonzero(loaded)
        disp = float(np.hypot(*(p[idx[-1]] - p[idx[0]]))) if len(idx) else 0.0
        ratio = rep.ratio(side)
        ok = steady & ~np.isnan(ratio)
        held = ok & ~transient  # max_ratio's ticks: those of max_cone_usage
        margin = np.min(half - np.abs(in_sole(rep.cop[side] - p, rep.yaw[side])), axis=1)
        # the CoP margin kept 99 % of the time this sole carries the robot alone (single
        # support): at touch-down and lift-off a sole rolls over its edge by design, and
        # a few ticks on an edge as the other sole leaves are not a tip
        other = FEET[1 - FEET.index(side)]
        alone = ok & (rep.force[other][:, 2] < rep.params.min_load * w)
        hit = impact & ~np.isnan(ratio)
        rows.append(
            (
                index,
                side,
                t_on,
                t_off,
                float(np.min(rep.mu_feet[side][inside])) if inside.any() else float("nan"),
                slip,
                impact_slip,
                disp,
                float(np.max(ratio[held])) if held.any() else float("nan"),
                float(np.max(ratio[held] / rep.mu_feet[side][held]))
                if held.any()
                else float("nan"),
                float(np.percentile(margin[alone], 1)) if alone.any() else float("nan"),
                float(np.max(f[impact, 2]) / w) if impact.any() else float("nan"),
                float(np.max(ratio[hit])) if hit.any() else float("nan"),
            )
        )
    return step_columns(rows)


__all__ = ["HumanoidReplay", "Recorder", "contact_slip", "step_table", "support_joints"]
