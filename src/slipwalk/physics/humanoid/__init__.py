"""A real humanoid walks slipwalk's patterns: Talos in MuJoCo, whole-body IK (mink),
DCM balance feedback, slip, falls and videos (``pip install 'slipwalk[humanoid]'``).

``robots`` (descriptions: URDF, soles, posture, gains, fall bounds), ``model`` (the
MuJoCo model on a floor), ``ik`` (mink), ``balance`` (DCM feedback), ``controller`` (one
control tick: contacts, sole targets, foot damping, balance, IK), ``simulate`` (the loop:
controller, friction, physics, measurements), ``measure`` (what is measured), ``render``
(videos). Only this package
and [`slipwalk.physics.replay`][slipwalk.physics.replay] import ``mujoco``; each on first use.
"""

from .balance import BalanceParams
from .ik import IKParams
from .measure import HumanoidReplay
from .model import HumanoidMissingError, Simulation, build_model
from .render import RenderingError, VideoRecorder, use_offscreen_gl
from .robots import G1, ROBOTS, TALOS, Gains, RobotDataMissingError, RobotDescription, robot
from .simulate import HumanoidParams, walk

__all__ = [
    "G1",
    "ROBOTS",
    "TALOS",
    "BalanceParams",
    "Gains",
    "HumanoidMissingError",
    "HumanoidParams",
    "HumanoidReplay",
    "IKParams",
    "RenderingError",
    "RobotDataMissingError",
    "RobotDescription",
    "Simulation",
    "VideoRecorder",
    "build_model",
    "robot",
    "use_offscreen_gl",
    "walk",
]
