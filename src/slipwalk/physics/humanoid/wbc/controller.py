"""The torque-level whole-body controller: one inverse-dynamics QP per control tick.

Each tick: read the dynamics from MuJoCo ([`.dynamics`][slipwalk.physics.humanoid.wbc.dynamics]), decide which soles are
held on the floor and how much they may carry ([`ContactSwitch`][slipwalk.physics.humanoid.wbc.contact.ContactSwitch]),
turn the references into desired accelerations (DCM feedback on the CoM, PD plus
feed-forward on the swing soles, the pelvis, the torso and the posture, damping of the
centroidal angular momentum), assemble the QP ([`.qp`][slipwalk.physics.humanoid.wbc.qp]), solve it (DAQP) and return
the joint torques. The formulation and its measurements: ``docs/guide/humanoid.md``.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Any

import numpy as np

from ....errors import ParameterError, SolveError
from ....params import GRAVITY, check_nonnegative, check_positive
from ....solvers.base import QPSolution
from ....solvers.daqp_backend import solve_once
from ..model import FEET, com_height, standing
from ..robots import RobotDescription
from .contact import ContactSwitch, cone_normals, corners
from .dynamics import Dynamics
from .qp import INF, QP, QPBuilder
from .reference import TickReference
from .tasks import yaw_error, yaw_of


@dataclass(frozen=True)
class TorqueParams:
    """Gains, weights and contact rules of the torque controller.

    Task weights multiply squared residuals in [m/s²]² (CoM, soles' positions), in
    [rad/s²]² (orientations, posture), [(N m)/kg]² (the momentum rate) and [N/kg]² (the
    corner forces' regularisation: forces over the robot's mass, so that one set of
    weights suits robots of any size).
    """

    rate: float = 1000.0  # [Hz] control rate
    friction_margin: float = 0.9  # [-] the cones use mu_told * margin
    cone_facets: int = 8  # [-] sides of each corner's friction polygon
    min_force: float = (
        0.04  # [-] of the weight over 4: a corner's least normal force, its cone's apex
    )
    # [-] the same, down to which the one sole on the floor's corners yield where the
    # desired ZMP lies beyond the CoP min_force leaves (humanoid guide, "The corners' least
    # force"); min_force stays elsewhere: it is also the cones' apex
    single_min_force: float = 0.01
    max_force: float = 1.0  # [-] of the weight: the most on one corner
    lift_ramp: float = 0.05  # [s] a lifting sole is unloaded over this long before lift-off
    land_ramp: float = 0.03  # [s] a landing sole's cap rises over this long
    land_floor: float = 0.05  # [-] share of the full cap at touch-down
    touchdown_force: float = 0.05  # [-] of the weight: measured force that means touch-down
    late_landing: float = 0.05  # [s] after the planned landing, a sole is on the floor anyway
    land_speed: float = 0.02  # [m/s] a sole still up after its planned landing comes down this fast
    liftoff_wait: float = 0.1  # [s] at most (and one sample): a lift-off waits for the ZMP
    swing_speed: float = 1.0  # [m/s] ... while the swing still covers its travel at this speed
    hard_contacts: bool = True  # soles in contact: equality (True) or a task of weight contact
    contact_damping: float = 20.0  # [1/s] a sole in contact: a_des = -k v (drift damped)
    contact_flat: float = 100.0  # [1/s²] a sole in contact turned back flat (roll, pitch)
    dcm_feedback: bool = True  # the DCM law moves the desired ZMP (off: the plan's ZMP)
    dcm_gain: float = 3.0  # [1/s] k of the DCM law: xi' error decays at k
    cop_margin: float = 0.0  # [m] the QP's corner points this far inside the sole's edges
    zmp_margin: float = 0.0  # [m] desired ZMP kept this far inside the support box
    zmp_clamp: bool = False  # clamp the desired ZMP to that box (else the upper body helps)
    height_kp: float = 100.0  # [1/s²] CoM height
    height_kd: float = 20.0  # [1/s]
    momentum_kd: tuple[float, float, float] = (5.0, 5.0, 10.0)  # [1/s] L' = -k L per axis
    sole_kp: float = 400.0  # [1/s²] swing sole position and orientation
    sole_kd: float = 40.0  # [1/s]
    body_kp: float = 200.0  # [1/s²] pelvis and torso orientation
    body_kd: float = 28.0  # [1/s]
    posture_kp: float = 50.0  # [1/s²] every hinge towards the standing posture
    posture_kd: float = 14.0  # [1/s]
    limit_horizon: float = 0.05  # [s] a hinge brakes so as to stay in its range this far ahead
    limit_acceleration: float = 200.0  # [rad/s²] the most a bound asks to come back in range
    # [rad] the QP's range bound keeps a swinging leg's knee (RobotDescription.knees) this
    # far bent: a straight knee is the leg's singularity, where no joint acceleration
    # shortens it, and a swing leg stretched there behind the hip could not lift its sole
    # (Talos episode 175: the knee 0.44 -> 0 rad in 0.12 s after lift-off, the sole 12 mm
    # up at most, its toe on the floor 0.42 m short of the target); 0: the joint's range
    knee_margin: float = 0.1
    # weight: CoM acceleration. At 1000 the QP gave up 0.2 to 0.5 m/s² of it whenever the
    # CoP sat on a sole edge (the plan's ZMP there, or the DCM law's beyond it): the moment
    # the upper body would have to make cost more in posture, torso, pelvis, swing sole and
    # the forces' regularisation (docs/guide/humanoid.md, "The CoM task's weight")
    com: float = 1e4
    momentum: tuple[float, float, float] = (1.0, 1.0, 10.0)  # weight: L' about x, y, z
    sole_position: float = 100.0  # weight: swing sole position
    sole_orientation: float = 50.0  # weight: swing sole orientation
    pelvis: float = 10.0  # weight: pelvis orientation
    torso: float = 10.0  # weight: torso orientation
    posture: float = 0.01  # weight: posture
    contact: float = 1e4  # weight: sole acceleration when hard_contacts is off
    force_regularisation: float = 2.5  # [1/(N/kg)²] spreads the forces over the corners
    force_alignment: float = 25.0  # [1/(N/kg)²] each corner force across the total's direction
    force_target: bool = True  # the corner forces spread about the desired ZMP (else equally)
    acceleration_regularisation: float = 1e-6

    def __post_init__(self) -> None:
        for f in fields(self):
            v = getattr(self, f.name)
            if f.name in ("hard_contacts", "zmp_clamp", "dcm_feedback", "force_target"):
                if not isinstance(v, bool):
                    raise ParameterError(f"torque.{f.name}", v, "true or false")
            elif f.name == "cone_facets":
                if isinstance(v, bool) or not isinstance(v, int) or v < 3:
                    raise ParameterError("torque.cone_facets", v, "an integer >= 3")
            elif isinstance(v, tuple):
                if len(v) != 3:
                    raise ParameterError(f"torque.{f.name}", v, "three numbers (x, y, z)")
                for x in v:
                    check_nonnegative(f"torque.{f.name}", x)
            elif f.name in (
                "rate", "lift_ramp", "land_ramp", "friction_margin", "limit_horizon",
                "limit_acceleration", "swing_speed",
            ):  # fmt: skip
                check_positive(f"torque.{f.name}", v)
            else:
                check_nonnegative(f"torque.{f.name}", v)
        if self.friction_margin > 1.0:  # its polygons are inscribed in margin x mu told
            raise ParameterError(
                "torque.friction_margin", self.friction_margin, "a share in (0, 1] of mu told"
            )
        for key in ("min_force", "single_min_force"):
            if getattr(self, key) >= self.max_force:
                raise ParameterError(
                    f"torque.{key}", getattr(self, key), f"below max_force = {self.max_force}"
                )


class _Targets:
    """The desired accelerations of one tick (filled in place) and their weights."""

    def __init__(self, nu: int, p: TorqueParams) -> None:
        self.com = np.zeros(3)
        self.zmp = np.zeros(2)  # [m] the desired ZMP (the CoM's task), where the forces centre
        self.momentum_rate = np.zeros(3)
        # the frames' rows in Dynamics.rows order: right and left sole (6 each), pelvis,
        # torso (3 each); sole, pelvis and torso are views
        self.frames = np.zeros(18)
        self.sole = {s: self.frames[6 * k : 6 * k + 6] for k, s in enumerate(FEET)}
        self.pelvis, self.torso = self.frames[12:15], self.frames[15:18]
        self.contact = {s: np.zeros(6) for s in FEET}
        self.posture = np.zeros(nu)
        self.qdd_min = np.zeros(nu)
        self.qdd_max = np.zeros(nu)
        self.w_momentum = np.asarray(p.momentum, dtype=float)
        self.w_sole = np.array([p.sole_position] * 3 + [p.sole_orientation] * 3)
        self.w_pelvis = np.full(3, p.pelvis)
        self.w_torso = np.full(3, p.torso)
        self.w_frames = np.concatenate([self.w_sole, self.w_sole, self.w_pelvis, self.w_torso])
        self.w_contact = np.full(6, p.contact)


class TorqueController:
    """Joint torques from one inverse-dynamics QP per tick.

    Args:
        model: the robot's ``MjModel`` with motors (``build_model(..., actuators="torque")``).
        robot: its description (soles, pelvis, torso, posture).
        params: gains, weights, contact rules.
        omega: [1/s] the LIPM's ``sqrt(g / h)`` of the plan (the DCM's time constant);
            None: from the robot's standing CoM height.

    ``step(data, ref)`` reads ``data`` with its position and velocity stages current
    (after ``mj_step1``, or ``mj_forward``) and returns the torques (nu,) [N m] in
    actuator order (``data.ctrl``). The last QP, its solution and the contact state stay
    readable (``qp``, ``x``, ``switch``, ``forces``, ``mu_cone``) for measurements and
    tests. When the torque limits make the held soles infeasible, that tick is solved
    again with the soles' accelerations as a task of weight ``contact``, and if the hinges'
    range bounds cannot hold either (a joint braking faster than its torque allows),
    without them (``fallbacks`` counts both); a QP is solved first without its torque
    limits and again with them only when its torques pass one (``torque_solves``); a QP
    that still fails raises
    [`SolveError`][slipwalk.errors.SolveError].
    """

    def __init__(
        self, model: Any, robot: RobotDescription, params: TorqueParams | None = None,
        omega: float | None = None,
    ) -> None:  # fmt: skip
        self.params = p = params if params is not None else TorqueParams()
        self.model, self.robot = model, robot
        if not np.all(model.actuator_biastype == 0) or not np.all(
            model.actuator_gainprm[:, 0] == 1
        ):
            raise ParameterError(
                "model.actuators", "position", "motors: build_model(..., actuators='torque')"
            )
        self.dyn = Dynamics(model, robot)
        nu = self.dyn.nu
        ctrl = np.asarray(model.actuator_ctrlrange)
        limit = np.zeros(nu)
        limit[self.dyn.act_dof] = np.minimum(-ctrl[:, 0], ctrl[:, 1])
        self.tau_limit = limit  # [N m] dof order
        self.ctrl_range = ctrl
        self.weight = self.dyn.mass * GRAVITY
        self.dt = 1.0 / p.rate
        length, width = robot.sole_size
        if min(length, width) <= 2 * p.cop_margin:
            raise ParameterError(
                "torque.cop_margin", p.cop_margin, f"below half the sole's size {robot.sole_size}"
            )
        # the corner points, cop_margin inside the sole's edges: the CoP never reaches an
        # edge, where the sole would start to roll and leave two corners in the air
        self.sole = corners(length - 2 * p.cop_margin, width - 2 * p.cop_margin)
        self.builder = QPBuilder(model.nv, self.sole, cone_normals(p.cone_facets), limit)
        self.switch = ContactSwitch(
            self.dt, p.max_force * self.weight, p.lift_ramp, p.land_ramp, p.land_floor,
            p.touchdown_force * self.weight, p.late_landing, self.weight / 4,
        )  # fmt: skip
        self.posture = standing(model, robot)[7:].copy()  # hinge angles, dof order
        jnt = model.dof_jntid[6:]
        limited = np.asarray(model.jnt_limited[jnt], dtype=bool)
        rng = np.asarray(model.jnt_range[jnt], dtype=float)
        self.q_min = np.where(limited, rng[:, 0], -np.inf)  # [rad] dof order
        self.q_max = np.where(limited, rng[:, 1], np.inf)
        # the range bounds by the soles held on the floor: a swinging leg's knee is kept
        # knee_margin bent, on its bending side (a leg on the floor may stretch)
        self._ranges: dict[tuple[str, ...], tuple[np.ndarray, np.ndarray]] = {}
        for held in ((), ("right",), ("left",), FEET):
            q_min, q_max = self.q_min.copy(), self.q_max.copy()
            for side, name in robot.knees.items():
                if side in held or p.knee_margin == 0.0:
                    continue
                d = int(model.jnt_dofadr[model.joint(name).id]) - 6
                if q_max[d] >= -q_min[d]:  # bends towards positive angles
                    q_min[d] = max(q_min[d], min(p.knee_margin, q_max[d]))
                else:
                    q_max[d] = min(q_max[d], max(-p.knee_margin, q_min[d]))
            self._ranges[held] = (q_min, q_max)
        self.omega = float(
            check_positive("omega", omega) if omega is not None
            else np.sqrt(GRAVITY / com_height(model, robot))
        )  # fmt: skip
        self.targets = _Targets(nu, p)
        self.qp: QP | None = None
        self.x: np.ndarray | None = None
        self.tau = np.zeros(nu)  # dof order
        self.ctrl = np.zeros(model.nu)
        self.zmp_des = self.targets.zmp  # [m] the DCM law's desired ZMP, this tick
        self.solve_time = 0.0  # [s] the last QP solve
        self._e = np.zeros(3)
        self._ahead = np.zeros(nu)
        self._momentum_gain = -np.asarray(p.momentum_kd, dtype=float)
        self.mu_cone: dict[str, float] = dict.fromkeys(FEET, 1.0)  # the cones' friction
        self.fallbacks = 0  # ticks solved with weighted contacts (hard ones infeasible)
        # QPs solved again with their torque rows: a torque past a limit, or no optimum
        self.torque_solves = 0
        self._torque_rows = np.zeros(nu)
        self.f_min: dict[str, float] = {}  # [N] each sole in contact's least corner force

    def set_posture(self, q: np.ndarray) -> None:
        """(nq,) the configuration whose hinge angles the posture task holds."""
        self.posture[:] = q[7:]

    def forces(self, side: str) -> np.ndarray:
        """(4, 3) [N] the QP's corner forces on a sole (zeros in swing), world axes."""
        if self.qp is None or self.x is None or side not in self.qp.contacts:
            return np.zeros((4, 3))
        j = self.qp.contacts.index(side)
        return self.x[12 * j : 12 * j + 12].reshape(4, 3)

    def _least_share(self, points: np.ndarray, zmp: np.ndarray) -> float:
        """[-] of the weight over 4: the least force of the one sole on the floor's corners
        ``points`` (4, 2) [m] (`corners` order, world), ``min_force`` but where the desired
        ``zmp`` (2,) [m] lies beyond the CoP that leaves (``1 - min_force`` of the half sole
        from the centre along either axis): there ``1 - u``, ``u`` the ZMP's share of the
        half sole, down to ``single_min_force``."""
        p = self.params
        c = points.tolist()
        # in floats (a tick's few numbers): the corners' mean, as numpy's sum then divide
        dx = float(zmp[0]) - (((c[0][0] + c[1][0]) + c[2][0]) + c[3][0]) / 4
        dy = float(zmp[1]) - (((c[0][1] + c[1][1]) + c[2][1]) + c[3][1]) / 4
        u = 0.0
        for a, b in ((0, 3), (0, 1)):  # along, across: an edge's two corners
            ex, ey = c[a][0] - c[b][0], c[a][1] - c[b][1]
            u = max(u, 2.0 * abs(dx * ex + dy * ey) / (ex * ex + ey * ey))
        return min(p.min_force, max(p.single_min_force, 1.0 - u))

    def step(self, data: Any, ref: TickReference) -> np.ndarray:
        """The torques (nu,) [N m] in actuator order for this tick."""
        p, dyn, tg = self.params, self.dyn, self.targets
        dyn.update(data)
        sw = self.switch
        sw.update(ref.soles, dyn.normal)
        contacts = tuple(sw.contacts)
        for s in FEET:
            self.mu_cone[s] = ref.soles[s].mu * p.friction_margin
        buf = self.builder.place(dyn, contacts, p.hard_contacts)
        self._centroidal(ref, buf["points"])
        self._frames(ref, contacts)
        # the one sole on the floor's corners yield to a desired ZMP beyond their reach;
        # both soles' at min_force in double support
        least = p.min_force
        if len(contacts) == 1:
            least = self._least_share(buf["points"][:4, :2], tg.zmp)
        f_min = self.f_min
        f_min.clear()
        f_min.update(dict.fromkeys(contacts, least * self.weight / 4))
        args = (dyn, contacts, sw.cap, f_min, self.mu_cone, tg, p)
        qp = self.builder.build(buf, *args)
        self.solve_time = 0.0
        sol = self._solve(qp)
        if not sol.optimal and p.hard_contacts:
            # the torque limits and the held soles cannot both hold: this tick the soles'
            # accelerations become a heavy task instead
            qp = self.builder.build(self.builder.place(dyn, contacts, False), *args)
            sol = self._solve(qp)
            self.fallbacks += 1
        if not sol.optimal:
            # a hinge braking for the end of its range faster than its torque allows: its
            # range gives way this tick (the joint's own stop, in the physics, holds it)
            qp.release_limits()
            sol = self._solve(qp)
            self.fallbacks += 1
        if not sol.optimal or sol.x is None:
            raise SolveError(
                f"the whole-body QP at t = {ref.t:.3f} s failed: {sol.status} "
                f"(contacts {list(contacts)})",
                sol.status, qp, sol,
            )  # fmt: skip
        self.qp, self.x = qp, sol.x
        qp.torques(sol.x, dyn, self.tau)
        np.clip(self.tau[dyn.act_dof], self.ctrl_range[:, 0], self.ctrl_range[:, 1], out=self.ctrl)
        return self.ctrl

    def _solve(self, qp: QP) -> QPSolution:
        """DAQP on ``qp`` without its torque rows (they seldom bind, and DAQP's set-up time
        grows with its rows), then with them when the torques it gives pass a limit; the
        solve times add to ``solve_time``."""
        n, k = len(qp.g), qp.torque_rows.start
        sol = solve_once(qp.H, qp.g, qp.A[:k], qp.lb[: n + k], qp.ub[: n + k], qp.sense[: n + k])
        self.solve_time += sol.solve_time
        if sol.status == "infeasible":  # so is the QP with more rows
            return sol
        if sol.optimal and sol.x is not None:
            rows = np.dot(qp.A[k:], sol.x, out=self._torque_rows)
            if np.all(rows >= qp.lb[n + k :]) and np.all(rows <= qp.ub[n + k :]):
                return sol
        sol = solve_once(qp.H, qp.g, qp.A, qp.lb, qp.ub, qp.sense)
        self.solve_time += sol.solve_time
        self.torque_solves += 1
        return sol

    def _centroidal(self, ref: TickReference, points: np.ndarray) -> None:
        """The CoM acceleration (DCM law) and the angular momentum's rate."""
        p, dyn, tg = self.params, self.dyn, self.targets
        w = self.omega
        (cx, cy, cz), (vx, vy, vz) = dyn.com.tolist(), dyn.com_vel.tolist()
        rc, rv = ref.com.tolist(), ref.com_velocity.tolist()
        zx, zy = ref.zmp.tolist()
        if p.dcm_feedback:
            gain = 1.0 + p.dcm_gain / w
            zx += gain * ((cx + vx / w) - (rc[0] + rv[0] / w))
            zy += gain * ((cy + vy / w) - (rc[1] + rv[1] / w))
        z = tg.zmp
        z[0], z[1] = zx, zy
        if p.zmp_clamp and len(points):  # the box around the corners in contact, less the margin
            lo = points[:, :2].min(axis=0) + p.zmp_margin
            hi = points[:, :2].max(axis=0) - p.zmp_margin
            np.clip(z, np.minimum(lo, hi), np.maximum(lo, hi), out=z)
            zx, zy = z.tolist()
        tg.com[0], tg.com[1] = w * w * (cx - zx), w * w * (cy - zy)
        tg.com[2] = (
            float(ref.com_acceleration[2]) + p.height_kp * (rc[2] - cz) + p.height_kd * (rv[2] - vz)
        )
        np.multiply(self._momentum_gain, dyn.L, out=tg.momentum_rate)

    def _frames(self, ref: TickReference, contacts: tuple[str, ...]) -> None:
        """The soles', pelvis', torso's and hinges' desired accelerations."""
        p, dyn, tg = self.params, self.dyn, self.targets
        e = self._e
        for s in FEET:
            if s in contacts:
                # held: no acceleration but a damping of its drift and, about the
                # horizontal axes, a pull back to flat (a sole left rolling on an edge
                # carries on two corners and twists)
                c = tg.contact[s]
                np.multiply(dyn.sole_vel[s], -p.contact_damping, out=c)
                Rs = dyn.sole_rot[s]
                ex, ey, _ = yaw_error(yaw_of(Rs), Rs, e).tolist()
                c[3] += p.contact_flat * ex
                c[4] += p.contact_flat * ey
                continue
            r = ref.soles[s]
            a, vel = tg.sole[s], dyn.sole_vel[s]
            # a = a_ref + kp (p_ref - p) + kd (v_ref - v), the angular part likewise
            a[:3] = r.acceleration + p.sole_kp * (r.position - dyn.sole_pos[s])
            a[:3] += p.sole_kd * (r.velocity - vel[:3])
            if not r.swing:
                # planned on the floor, still in the air: the swing reference ends at rest
                # on the floor's height, so a sole a few hundredths of a millimetre behind
                # it hovered (on an edge) until late_landing loaded it in the air; its
                # height reference now goes on down at land_speed
                late = self.switch.late[s]
                a[2] -= p.land_speed * (p.sole_kp * late + p.sole_kd)
            yaw_error(r.yaw, dyn.sole_rot[s], e)
            a[3:] = p.sole_kp * e - p.sole_kd * vel[3:]
            a[5] += p.sole_kd * r.yaw_rate + r.yaw_acceleration
        for b, out in (("pelvis", tg.pelvis), ("torso", tg.torso)):
            np.multiply(yaw_error(ref.heading, dyn.body_rot[b], e), p.body_kp, out=out)
            out -= p.body_kd * dyn.body_omega[b]
        np.subtract(self.posture, dyn.q, out=tg.posture)
        tg.posture *= p.posture_kp
        tg.posture -= p.posture_kd * dyn.qd
        # q + h qd + h²/2 qdd within the range, h the braking horizon; a hinge past its
        # range is asked back by at most limit_acceleration
        h, cap = p.limit_horizon, p.limit_acceleration
        ahead = self._ahead
        np.multiply(dyn.qd, h, out=ahead)
        ahead += dyn.q
        lo, hi = tg.qdd_min, tg.qdd_max
        q_min, q_max = self._ranges[contacts]
        np.subtract(q_min, ahead, out=lo)
        lo *= 2.0 / h**2
        np.minimum(lo, cap, out=lo)
        np.subtract(q_max, ahead, out=hi)
        hi *= 2.0 / h**2
        np.maximum(hi, -cap, out=hi)
        np.maximum(hi, lo, out=hi)
        np.maximum(lo, -INF, out=lo)
        np.minimum(hi, INF, out=hi)


__all__ = ["TorqueController", "TorqueParams"]
