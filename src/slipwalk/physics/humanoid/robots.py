"""Robot descriptions: what slipwalk needs to know about a humanoid to walk it.

A robot is a URDF shipped inside the ``example-robot-data`` wheel (no download at run
time), the links that carry its soles, its standing posture, its joint gains and the
bounds beyond which it has fallen. Adding a robot is adding one
[`RobotDescription`][slipwalk.physics.humanoid.robots.RobotDescription] to `ROBOTS` (and its LIPM
numbers to `slipwalk.params.ROBOT_MODELS`, which a test checks against the model).
"""

from __future__ import annotations

import importlib.util
import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType

from ...errors import ParameterError, SlipwalkError
from ...params import check_positive


class RobotDataMissingError(SlipwalkError, ImportError):
    """``example-robot-data`` is not installed (``pip install 'slipwalk[humanoid]'``)."""


def robot_data_root() -> Path:
    """The installed ``cmeel.prefix/share/example-robot-data`` folder."""
    spec = importlib.util.find_spec("cmeel")
    root = None
    if spec is not None and spec.origin is not None:
        root = Path(spec.origin).parent.parent / "cmeel.prefix" / "share" / "example-robot-data"
    if root is None or not (root / "robots").is_dir():
        raise RobotDataMissingError(
            "the humanoid replay needs the 'example-robot-data' package (it ships the robot "
            "models): pip install 'slipwalk[humanoid]'"
        )
    return root


@dataclass(frozen=True)
class Gains:
    """Position-servo gains of one group of joints: ``tau = kp (q_ref - q) - kd q'``."""

    kp: float  # [N m/rad]
    kd: float  # [N m s/rad]

    def __post_init__(self) -> None:
        check_positive("gains.kp", self.kp)
        check_positive("gains.kd", self.kd)


@dataclass(frozen=True)
class RobotDescription:
    """A humanoid as slipwalk walks it.

    Attributes:
        name: the ``[robot] model`` value that selects it.
        urdf: the URDF, relative to the ``example-robot-data`` share folder.
        base: the floating-base link (a free joint is added to it).
        pelvis: the body whose height and tilt decide a fall (usually ``base``).
        torso: the body whose orientation the IK keeps upright.
        ankles: side -> the link holding that foot's box sole (its only floor contact).
        sole_size: (length, width) [m] of the sole boxes, along the ankle link's x, y.
        posture: joint -> angle [rad], the standing posture (others 0).
        gains: joint-name regular expression -> gains, first match wins.
        fall_height: [m] pelvis height above the floor below which the robot has fallen.
        fall_tilt: [rad] pelvis tilt from upright beyond which it has fallen.
        armature: [kg m²] reflected rotor inertia added to every actuated joint.
        sole_box: None: the ankle link's box collision geom is the sole; else
            (x, y, z, length, width) [m] in the ankle link's frame (z: the bottom face),
            a box that replaces the link's collision geoms.
        knees: side -> the knee hinge of that leg (straight at 0): the torque controller
            keeps it ``TorqueParams.knee_margin`` off straight (empty: no knee known).
    """

    name: str
    urdf: str
    base: str
    pelvis: str
    torso: str
    ankles: Mapping[str, str]
    sole_size: tuple[float, float]
    posture: Mapping[str, float]
    gains: Mapping[str, Gains]
    fall_height: float
    fall_tilt: float
    armature: float = 0.1
    sole_box: tuple[float, float, float, float, float] | None = None
    knees: Mapping[str, str] = field(default_factory=dict)
    notes: str = field(default="", compare=False)

    def __post_init__(self) -> None:
        if set(self.ankles) != {"right", "left"}:
            raise ParameterError("robot.ankles", dict(self.ankles), "links for 'right' and 'left'")
        for k, v in zip(("length", "width"), self.sole_size, strict=True):
            check_positive(f"robot.sole_{k}", v)
        check_positive("robot.fall_height", self.fall_height)
        check_positive("robot.fall_tilt", self.fall_tilt)
        check_positive("robot.armature", self.armature)
        object.__setattr__(self, "ankles", MappingProxyType(dict(self.ankles)))
        object.__setattr__(self, "posture", MappingProxyType(dict(self.posture)))
        object.__setattr__(self, "gains", MappingProxyType(dict(self.gains)))
        if self.knees and set(self.knees) != {"right", "left"}:
            raise ParameterError("robot.knees", dict(self.knees), "hinges for 'right' and 'left'")
        object.__setattr__(self, "knees", MappingProxyType(dict(self.knees)))

    def __hash__(self) -> int:  # the mappings are read-only views; name and file identify it
        return hash((self.name, self.urdf))

    def urdf_path(self) -> Path:
        """The URDF file of the installed ``example-robot-data``."""
        path = robot_data_root() / self.urdf
        if not path.is_file():
            raise RobotDataMissingError(
                f"robot {self.name!r}: {path} is missing from the installed example-robot-data"
            )
        return path

    def joint_gains(self, joint: str) -> Gains:
        """The gains of ``joint`` (the first pattern of `gains` that matches)."""
        for pattern, g in self.gains.items():
            if re.fullmatch(pattern, joint):
                return g
        raise ParameterError("robot.gains", joint, f"a joint matched by one of {list(self.gains)}")


# Talos (PAL Robotics): the standing posture is ``half_sitting`` of talos_data/srdf/talos.srdf
# (knees bent: hip -0.41, knee 0.86, ankle -0.45 rad). Legs stand under position control
# from kp = 2000; 5000 keeps the sole orientation within a few mrad under the full weight.
TALOS = RobotDescription(
    name="talos",
    urdf="robots/talos_data/robots/talos_reduced_box.urdf",
    base="base_link",
    pelvis="base_link",
    torso="torso_2_link",
    ankles={"right": "leg_right_6_link", "left": "leg_left_6_link"},
    knees={"right": "leg_right_4_joint", "left": "leg_left_4_joint"},
    sole_size=(0.21, 0.13),
    posture={
        **{
            f"arm_{s}_{j}_joint": sign * v
            for s, sign in (("left", 1), ("right", -1))
            for j, v in ((1, 0.25847), (2, 0.173046), (3, -0.0002))
        },
        **{f"arm_{s}_4_joint": -0.525366 for s in ("left", "right")},
        **{f"arm_{s}_7_joint": 0.1 for s in ("left", "right")},
        **{
            f"leg_{s}_{j}_joint": v
            for s in ("left", "right")
            for j, v in ((3, -0.411354), (4, 0.859395), (5, -0.448041), (6, -0.001708))
        },
        "torso_2_joint": 0.006761,
    },  # fmt: skip
    gains={
        r"leg_.*": Gains(kp=20000.0, kd=200.0),
        r"torso_.*": Gains(kp=3000.0, kd=30.0),
        r"arm_.*_[1-4]_joint": Gains(kp=500.0, kd=5.0),
        r".*": Gains(kp=100.0, kd=1.0),  # wrists, grippers, head
    },
    fall_height=0.6,
    fall_tilt=0.5,
    notes="PAL Robotics Talos, talos_reduced_box.urdf: box soles, 32 joints, 90.3 kg",
)

# Unitree G1 (29 joints): its feet touch through four 5 mm spheres per ankle link, at
# x = -0.05 and 0.12 m, y = +-0.025 to 0.03 m, 0.03 m below the link; the sole is the box
# around them, 0.18 x 0.07 m, its bottom 0.035 m below the ankle roll joint.
G1 = RobotDescription(
    name="g1",
    urdf="robots/g1_description/urdf/g1_29dof_rev_1_0.urdf",
    base="pelvis",
    pelvis="pelvis",
    torso="torso_link",
    ankles={"right": "right_ankle_roll_link", "left": "left_ankle_roll_link"},
    knees={"right": "right_knee_joint", "left": "left_knee_joint"},
    sole_size=(0.18, 0.07),
    sole_box=(0.035, 0.0, -0.035, 0.18, 0.07),
    posture={
        **{
            f"{s}_{j}_joint": v
            for s in ("left", "right")
            for j, v in (
                ("hip_pitch", -0.35),
                ("knee", 0.7),
                ("ankle_pitch", -0.35),
                ("elbow", 0.9),
            )
        },
        "left_shoulder_roll_joint": 0.2,
        "right_shoulder_roll_joint": -0.2,
    },  # fmt: skip
    gains={
        r".*_(hip|knee|ankle)_.*": Gains(kp=8000.0, kd=80.0),
        r"waist_.*": Gains(kp=2000.0, kd=20.0),
        r".*_(shoulder|elbow)_.*": Gains(kp=200.0, kd=2.0),
        r".*": Gains(kp=50.0, kd=0.5),  # wrists
    },
    fall_height=0.45,
    fall_tilt=0.5,
    armature=0.05,
    notes="Unitree G1, g1_29dof_rev_1_0.urdf: 29 joints, point-contact feet as a box sole",
)

ROBOTS: dict[str, RobotDescription] = {r.name: r for r in (TALOS, G1)}


def robot(name: str) -> RobotDescription:
    """The description of a robot by its ``[robot] model`` name."""
    try:
        return ROBOTS[name]
    except (KeyError, TypeError):
        raise ParameterError("robot", name, f"one of {sorted(ROBOTS)}") from None


__all__ = ["G1", "ROBOTS", "TALOS", "Gains", "RobotDataMissingError", "RobotDescription", "robot"]
