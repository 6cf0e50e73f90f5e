"""A robot description as a MuJoCo model on a floor.

From the URDF: mesh paths made absolute (``package://example-robot-data/...``), a
``<mujoco><compiler/>`` block so that MuJoCo keeps the visual meshes, and, before
compiling, a free joint on the base (without it ``fusestatic`` welds the base to the
world). Then: a site at the centre of each sole (the bottom face of the ankle link's
box), an actuator on every hinge (``actuators = "position"``: a position servo with the
description's gains, the URDF's effort limits kept as joint force limits;
``"torque"``: a motor, torque = control, its control range the URDF's effort limit), a
floor of the requested friction, and contact bits
so that nothing of the robot collides with itself and only the floor touches it (a
contact of the floor with anything but a sole is a fall, see
[`.measure`][slipwalk.physics.humanoid.measure]), and a touch sensor on each sole
(``{side}_touch``: the floor's normal force on it).

Only this package imports ``mujoco`` and ``mink``, on first use.
"""

from __future__ import annotations

import copy
import functools
import math
import re
import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from ...errors import ParameterError, SlipwalkError
from ...params import GRAVITY, check_positive
from .robots import RobotDescription, robot_data_root

FEET = ("right", "left")
FLOOR = "floor"
ROBOT_BITS = (2, 1)  # (contype, conaffinity) of robot geoms: they touch the floor only
FLOOR_BITS = (1, 2)
ACTUATORS = ("position", "torque")
CONTACT_IMPEDANCE_MAX = 0.95  # [-] the floor contacts' solimp dmax


class HumanoidMissingError(SlipwalkError, ImportError):
    """An optional package of the humanoid replay is missing."""


def mujoco_module() -> Any:
    """``import mujoco``, or a clear error naming the extra to install."""
    try:
        import mujoco
    except ImportError as exc:
        raise HumanoidMissingError(
            "the humanoid replay needs 'mujoco': pip install 'slipwalk[humanoid]'"
        ) from exc
    return mujoco


@dataclass(frozen=True)
class Simulation:
    """Physics settings of the humanoid's world."""

    timestep: float = 1e-3  # [s] physics step
    contact_timeconst: float = 0.002  # [s] MuJoCo solref time constant of the floor
    noslip_iterations: int = 10  # [-] keeps a sole loaded below mu from creeping
    joint_damping: float = 1.0  # [N m s/rad] passive damping of every joint
    # [-] MuJoCo's solimp dmin of the floor's contacts, at zero depth (dmax 0.95 is reached
    # at contact_width): MuJoCo's 0.9 leaves a corner at zero depth 30 to 40 N, with which
    # it can pop out and in tick to tick; 0.7 over 10 um stops that, but is not the default
    # (humanoid guide, "A corner at zero depth")
    contact_impedance: float = 0.9
    contact_width: float = 1e-3  # [m] the depth at which a contact is MuJoCo's stiffest

    def __post_init__(self) -> None:
        check_positive("simulation.timestep", self.timestep)
        check_positive("simulation.joint_damping", self.joint_damping)
        check_positive("simulation.contact_width", self.contact_width)
        if self.contact_timeconst < 2 * self.timestep:
            raise ParameterError(
                "simulation.contact_timeconst",
                self.contact_timeconst,
                f"at least 2 timesteps = {2 * self.timestep:g} s (MuJoCo's stability rule)",
            )
        if not 0.0 < self.contact_impedance <= CONTACT_IMPEDANCE_MAX:
            raise ParameterError(
                "simulation.contact_impedance",
                self.contact_impedance,
                f"in (0, {CONTACT_IMPEDANCE_MAX}] (MuJoCo's solimp dmin, at most its dmax)",
            )
        if not isinstance(self.noslip_iterations, int) or self.noslip_iterations < 0:
            raise ParameterError(
                "simulation.noslip_iterations", self.noslip_iterations, "an integer >= 0"
            )


def urdf_text(robot: RobotDescription) -> str:
    """The robot's URDF with absolute mesh paths and a MuJoCo compiler block."""
    path = robot.urdf_path()
    share = robot_data_root().as_posix()
    text = path.read_text(encoding="utf-8")
    # package://example-robot-data/robots/... (some files write three slashes)
    text = re.sub(r"package:/+example-robot-data/", share + "/", text)
    block = (
        '<mujoco><compiler discardvisual="false" strippath="false" '
        'balanceinertia="true" fusestatic="true"/></mujoco>'
    )
    text, n = re.subn(r"(<robot\b[^>]*>)", r"\1" + block, text, count=1)
    if n != 1:
        raise HumanoidMissingError(f"{path}: no <robot> element")
    return text


def _sole_box(spec: Any, mj: Any, link: str, box: tuple[float, ...] | None) -> Any:
    """The box collision geom of ``link`` that is its sole; with ``box`` = (x, y, z, length,
    width) in the link's frame (z: the sole's bottom), it replaces the link's collision
    geoms (a robot whose feet touch through points, like the G1's four spheres)."""
    body = spec.body(link)
    if body is None:
        raise HumanoidMissingError(f"the URDF has no link {link!r}")
    if box is not None:
        for g in list(body.geoms):
            if g.contype or g.conaffinity:
                spec.delete(g)
        x, y, z, length, width = box
        return body.add_geom(
            type=mj.mjtGeom.mjGEOM_BOX, pos=[x, y, z + 0.005],
            size=[length / 2, width / 2, 0.005], contype=1, conaffinity=1, mass=0.0,
        )  # fmt: skip
    boxes = [g for g in body.geoms if g.type == mj.mjtGeom.mjGEOM_BOX and g.contype]
    if len(boxes) != 1:
        raise HumanoidMissingError(f"link {link!r}: expected one box collision sole, {len(boxes)}")
    return boxes[0]


@functools.lru_cache(maxsize=4)
def _compiled(robot: RobotDescription, sim: Simulation, actuators: str) -> Any:
    mj = mujoco_module()
    spec = mj.MjSpec.from_string(urdf_text(robot))
    spec.modelname = robot.name
    o = spec.option
    o.timestep = sim.timestep
    o.integrator = mj.mjtIntegrator.mjINT_IMPLICITFAST
    o.cone = mj.mjtCone.mjCONE_ELLIPTIC
    o.noslip_iterations = sim.noslip_iterations
    o.gravity = [0.0, 0.0, -GRAVITY]
    base = spec.body(robot.base)
    if base is None:
        raise HumanoidMissingError(f"the URDF has no base link {robot.base!r}")
    base.add_freejoint(name="root")
    soles = {side: _sole_box(spec, mj, link, robot.sole_box) for side, link in robot.ankles.items()}
    solimp = [sim.contact_impedance, CONTACT_IMPEDANCE_MAX, sim.contact_width, 0.5, 2.0]
    for g in spec.geoms:
        if g.contype or g.conaffinity:
            g.contype, g.conaffinity = ROBOT_BITS
            g.condim = 3
            g.group = 3  # collision shapes are not drawn (the visual meshes are)
    for side, g in soles.items():
        g.name = f"{side}_sole"
        g.rgba = [0.2, 0.3, 0.8, 1.0]
        g.group = 2  # drawn: the blue soles
        g.priority = 2  # a sole's own friction is the floor's under it (set every tick)
        g.solref = [sim.contact_timeconst, 1.0]  # the contact's, as the floor's
        g.solimp = solimp
        ankle = spec.body(robot.ankles[side])
        ankle.add_site(
            name=f"{side}_sole",
            pos=[g.pos[0], g.pos[1], g.pos[2] - g.size[2]],
            size=[0.01, 0.01, 0.01],
        )
        # a touch sensor: the floor's normal force on the sole, as the last physics step
        # solved it (sensordata stays valid across mj_step1)
        ankle.add_site(
            name=f"{side}_touch", type=mj.mjtGeom.mjGEOM_BOX, pos=list(g.pos),
            size=[g.size[0] + 0.01, g.size[1] + 0.01, g.size[2] + 0.01], group=5,
        )  # fmt: skip
        spec.add_sensor(
            name=f"{side}_touch", type=mj.mjtSensor.mjSENS_TOUCH,
            objtype=mj.mjtObj.mjOBJ_SITE, objname=f"{side}_touch",
        )  # fmt: skip
    for j in spec.joints:
        if j.type != mj.mjtJoint.mjJNT_HINGE:
            continue
        gains = robot.joint_gains(j.name)
        j.armature = robot.armature
        j.damping = [sim.joint_damping, 0.0, 0.0] if np.ndim(j.damping) else sim.joint_damping
        a = spec.add_actuator(name=j.name, target=j.name, trntype=mj.mjtTrn.mjTRN_JOINT)
        if actuators == "position":
            a.set_to_position(kp=gains.kp, kv=gains.kd)
        else:  # a motor within the URDF's effort limit (the joint's force range)
            a.set_to_motor()
            a.ctrllimited = 1
            a.ctrlrange = j.actfrcrange
    world = spec.worldbody
    spec.add_texture(
        name="grid", type=mj.mjtTexture.mjTEXTURE_2D, builtin=mj.mjtBuiltin.mjBUILTIN_CHECKER,
        rgb1=[0.82, 0.84, 0.86], rgb2=[0.70, 0.72, 0.75], width=256, height=256,
    )  # fmt: skip
    spec.add_material(name="grid", texrepeat=[1, 1], reflectance=0.0).textures[
        mj.mjtTextureRole.mjTEXROLE_RGB
    ] = "grid"
    floor = world.add_geom(
        name=FLOOR, type=mj.mjtGeom.mjGEOM_PLANE, size=[0, 0, 0.05], material="grid",
        friction=[1.0, 0.005, 0.0001], priority=1, condim=3,
        solref=[sim.contact_timeconst, 1.0], solimp=solimp,
    )  # fmt: skip
    floor.contype, floor.conaffinity = FLOOR_BITS
    world.add_light(name="sun", pos=[0, 0, 5], dir=[0, 0.2, -1], diffuse=[0.8, 0.8, 0.8])
    return spec.compile()


def build_model(
    robot: RobotDescription,
    mu: float = 1.0,
    sim: Simulation | None = None,
    actuators: str = "position",
) -> Any:
    """A fresh ``mujoco.MjModel`` of ``robot`` on a floor of friction ``mu``, its hinges
    driven by position servos or by motors (``actuators``, one of `ACTUATORS`).

    Contact friction is that of the geom with the higher priority: each sole's own
    (priority 2, so that a friction patch under one sole reaches it), else the floor's
    (priority 1)."""
    if actuators not in ACTUATORS:
        raise ParameterError("actuators", actuators, f"one of {list(ACTUATORS)}")
    model = copy.copy(_compiled(robot, sim if sim is not None else Simulation(), actuators))
    mu = check_positive("ground_mu", mu)
    for name in (FLOOR, *(f"{s}_sole" for s in FEET)):
        model.geom_friction[model.geom(name).id, 0] = mu
    return model


def standing(model: Any, robot: RobotDescription) -> np.ndarray:
    """(nq,) the robot's standing posture, base upright above the origin, the lower sole
    on the floor (z = 0)."""
    mj = mujoco_module()
    q = model.qpos0.copy()
    q[3:7] = (1.0, 0.0, 0.0, 0.0)
    for joint, angle in robot.posture.items():
        q[model.jnt_qposadr[model.joint(joint).id]] = angle
    data = mj.MjData(model)
    data.qpos[:] = q
    mj.mj_kinematics(model, data)
    q[2] -= min(data.site_xpos[model.site(f"{s}_sole").id][2] for s in FEET)
    return q


MOVE_STEP = 10.0  # [m] moved_under moves by whole multiples of this


def moved_under(model: Any, q: np.ndarray, com: np.ndarray) -> np.ndarray:
    """(nq,) the configuration ``q`` moved horizontally, by whole multiples of
    `MOVE_STEP`, to within 5 m of having its CoM above ``com`` (2 or 3,) [m]: where a start
    far from the origin begins its IK (the IK converges from 50 m away, not from 55). A
    start within 5 m of ``q``'s CoM is not moved: its IK, and so its walk, is as before."""
    mj = mujoco_module()
    data = mj.MjData(model)
    data.qpos[:] = q
    mj.mj_kinematics(model, data)
    mj.mj_comPos(model, data)
    out = np.array(q, dtype=float)
    offset = np.asarray(com, dtype=float)[:2] - data.subtree_com[0][:2]
    out[:2] += np.round(offset / MOVE_STEP) * MOVE_STEP
    return out


def turned(model: Any, q: np.ndarray, yaw: float) -> np.ndarray:
    """(nq,) the configuration ``q`` turned by ``yaw`` [rad] about the vertical through its
    CoM (the floating base's position and orientation; the joints as they are): where a
    start facing ``yaw`` begins its IK, so that its posture pull does not turn it back."""
    mj = mujoco_module()
    data = mj.MjData(model)
    data.qpos[:] = q
    mj.mj_kinematics(model, data)
    mj.mj_comPos(model, data)
    c, s = math.cos(yaw), math.sin(yaw)
    out = np.array(q, dtype=float)
    d = out[:2] - data.subtree_com[0][:2]
    out[:2] += ((c - 1) * d[0] - s * d[1], s * d[0] + (c - 1) * d[1])  # yaw 0: q as it is
    mj.mju_mulQuat(out[3:7], np.array([math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)]), q[3:7])
    return out


def com_height(model: Any, robot: RobotDescription) -> float:
    """[m] the standing CoM's height above the soles (the LIPM's ``h``), from the
    model's own kinematics in the standing posture."""
    mj = mujoco_module()
    data = mj.MjData(model)
    data.qpos[:] = standing(model, robot)
    mj.mj_kinematics(model, data)
    mj.mj_comPos(model, data)
    return float(data.subtree_com[0][2])


def model_mass(model: Any) -> float:
    """[kg] the sum of every body's mass."""
    return float(np.sum(model.body_mass))


def step_time(model: Any, data: Any, steps: int = 20) -> float:
    """[s] the CPU time of one bare ``mj_step`` of ``model`` from the state ``data`` (its
    controls held), the mean over ``steps`` steps from a copy; ``data`` is left as it was.

    A walk samples it along the way (its states, the machine's load of the moment): the
    walk's CPU time over these times its physics steps is what the walk costs beyond
    MuJoCo's own stepping, a ratio that the machine's load moves little.
    """
    mj = mujoco_module()
    work = mj.MjData(model)
    mj.mj_copyData(work, model, data)
    start = time.process_time()
    for _ in range(steps):
        mj.mj_step(model, work)
    return (time.process_time() - start) / steps


__all__ = [
    "ACTUATORS",
    "FEET",
    "FLOOR",
    "HumanoidMissingError",
    "Simulation",
    "build_model",
    "com_height",
    "model_mass",
    "moved_under",
    "turned",
    "standing",
    "step_time",
]
