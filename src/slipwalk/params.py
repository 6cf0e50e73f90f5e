"""Parameters of the robot, the gait, the cost and the friction cone.

Frozen dataclasses, validated on construction; every field has its unit. Defaults are
the paper's Table I (Khadiv et al. 2017) with the conventions of
``docs/spec/formulation.md``.
"""

from __future__ import annotations

import difflib
import math
import re
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any, Literal

import numpy as np

from .errors import ParameterError

GRAVITY = 9.81  # [m/s^2]

DoubleSupportMode = Literal["previous-foot", "midpoint", "transfer"]
DOUBLE_SUPPORT_MODES: tuple[str, ...] = ("previous-foot", "midpoint", "transfer")
CONE_KINDS: tuple[str, ...] = ("pyramid", "polygon")
CONE_ORIENTATIONS: tuple[str, ...] = ("stance", "world")
VELOCITY_TRACKING: tuple[str, ...] = ("sample", "stride")
PLAN_MODES: tuple[str, ...] = ("fixed", "track")
STEP_TIMINGS: tuple[str, ...] = ("fixed", "adaptive")


@dataclass(frozen=True)
class Range:
    """The values a numeric key may take: ``lo <= x <= hi`` (``lo < x`` if ``lo_open``,
    ``x < hi`` if ``hi_open``).

    Every range excludes what would overflow in the MPC's arithmetic or round to nothing
    on its grid; within it, a value is checked further where it is used (a time on the
    sample grid, ``min_step_width <= max_step_width``, ...)."""

    lo: float
    hi: float
    unit: str = ""
    lo_open: bool = False
    integer: bool = False
    hi_open: bool = False
    shown: str = ""  # what the error says, when the numbers alone say it badly

    def holds(self, value: float | int) -> bool:
        """Whether ``value`` is inside (exact for integers of any size)."""
        above = value > self.lo if self.lo_open else value >= self.lo
        below = value < self.hi if self.hi_open else value <= self.hi
        return bool(above and below)

    def text(self) -> str:
        """What the error says is allowed, e.g. ``a number > 0, at most 1e+07 [s]``."""
        if self.shown:
            return self.shown
        unit = f" [{self.unit}]" if self.unit else ""
        what = "an integer" if self.integer else "a number"
        most = f"{'below' if self.hi_open else 'at most'} {self.hi:g}"
        if self.integer:
            return f"an integer >= {self.lo:g}, {most}{unit}"
        if self.lo > 0:
            return f"{what} > 0: {self.lo:g} to {self.hi:g}{unit}"
        if self.lo == 0:
            return f"{what} {'>' if self.lo_open else '>='} 0, {most}{unit}"
        return f"{what} from {self.lo:g} to {self.hi:g}{unit}"


_TIME = Range(0.0, 1e7, "s")
_PLACE = Range(-1e6, 1e6, "m")
_YAW = Range(-1e3, 1e3, "rad")
_MU = Range(1e-3, 10.0)
_WEIGHT = Range(0.0, 1e6)
_REGULARISER = Range(1e-12, 1e6)
# Every numeric key of a scenario file, by its dotted name (an array entry's index left
# out: ``command[2].vx`` is ``command.vx``). docs/guide/scenarios.md lists them (tested).
RANGES: dict[str, Range] = {
    "duration": Range(0.0, 1e7, "s", lo_open=True),
    "robot.com_height": Range(0.01, 100.0, "m"),
    "robot.momentum_length": Range(0.0, 100.0, "m"),
    "robot.foot_length": Range(1e-3, 10.0, "m"),
    "robot.foot_width": Range(1e-3, 10.0, "m"),
    "robot.zmp_margin": Range(
        0.0, 1.0, "m", shown="a number >= 0 [m], below half the sole's width and length"
    ),
    "robot.toe_margin": Range(
        0.0, 1.0, "m", shown="a number >= 0 [m], below half the sole's length less zmp_margin"
    ),
    "robot.mass": Range(1e-3, 1e6, "kg"),
    "robot.friction_margin": Range(
        0.0,
        1.0,
        lo_open=True,
        shown="a share in (0, 1] (a humanoid's plan and its torque controller's cones use "
        "the mu told times this)",
    ),
    "gait.sample_time": Range(1e-3, 10.0, "s"),
    # a step's phases: at most 10 s (longer is standing, not walking; the prepared QPs
    # and adaptive timing's candidates grow with them: 1000 s cost minutes a tick)
    "gait.single_support": Range(0.0, 10.0, "s", lo_open=True),
    "gait.double_support": Range(0.0, 10.0, "s"),
    "gait.min_single_support": Range(0.0, 10.0, "s", lo_open=True),
    "gait.max_single_support": Range(0.0, 10.0, "s", lo_open=True),
    "gait.min_double_support": Range(0.0, 10.0, "s"),
    "gait.horizon": Range(1, 1000, "samples", integer=True),
    "gait.footsteps": Range(1, 100, integer=True),
    "gait.max_step_length": Range(0.0, 100.0, "m", lo_open=True),
    "gait.min_step_width": Range(0.0, 100.0, "m"),
    "gait.max_step_width": Range(0.0, 100.0, "m", lo_open=True),
    "gait.max_step_yaw": Range(
        0.0, math.pi / 2, "rad", hi_open=True, shown="a yaw >= 0, below pi/2 [rad]"
    ),
    "weights.beta": _WEIGHT,
    "weights.gamma": _WEIGHT,
    "weights.delta": _WEIGHT,
    "weights.alpha": _REGULARISER,
    "weights.footstep": _REGULARISER,
    # 64 facets keep cos(pi/64) = 0.9988 of mu; more add rows, not friction (360 cost a
    # minute per degraded tick)
    "friction.facets": Range(4, 64, integer=True),
    "friction.schedule.t": _TIME,
    "friction.schedule.mu": _MU,
    "friction.ground.t": _TIME,
    "friction.ground.mu": _MU,
    "friction.patch.x": _PLACE,
    "friction.patch.y": _PLACE,
    "friction.patch.mu": _MU,
    "friction.ground_patch.x": _PLACE,
    "friction.ground_patch.y": _PLACE,
    "friction.ground_patch.mu": _MU,
    "friction.adapt_delta": _WEIGHT,
    "estimator.cell": Range(1e-3, 100.0, "m"),
    "estimator.min_load": Range(0.0, 1.0, hi_open=True, shown="a fraction in [0, 1)"),
    "estimator.slip_speed": Range(0.0, 100.0, "m/s", lo_open=True),
    # readings in a row: at most 1 s at 1 kHz (the LIPM's slip model hands this many
    # readings per sample, so the work grows with it)
    "estimator.slip_ticks": Range(1, 1000, integer=True),
    "estimator.stick_speed": Range(0.0, 100.0, "m/s", lo_open=True),
    "estimator.hold_ticks": Range(1, 1000, integer=True),
    "estimator.creep_distance": Range(0.0, 100.0, "m", lo_open=True),
    "estimator.corner": Range(
        0.0, 1.0, "m", shown="a number >= 0 [m], below half the sole's width and length"
    ),
    "estimator.margin": Range(0.0, 1.0, hi_open=True, shown="a fraction in [0, 1)"),
    "estimator.tolerance": Range(0.0, 10.0),
    "estimator.recovery": Range(0.0, 1e3, "1/s"),
    "estimator.unsure": Range(0.0, 1e7, "s"),
    "start.x": _PLACE,
    "start.y": _PLACE,
    "start.yaw": _YAW,
    "footstep_plan.weight": Range(1e-6, 1e9),
    "footstep.x": _PLACE,
    "footstep.y": _PLACE,
    "footstep.yaw": _YAW,
    "command.t": _TIME,
    "command.vx": Range(-10.0, 10.0, "m/s"),
    "command.vy": Range(-10.0, 10.0, "m/s"),
    "command.wz": Range(-10.0, 10.0, "rad/s"),
    "push.t": _TIME,
    "push.impulse_x": Range(-1e5, 1e5, "N s"),
    "push.impulse_y": Range(-1e5, 1e5, "N s"),
    "push.dvx": Range(-100.0, 100.0, "m/s"),
    "push.dvy": Range(-100.0, 100.0, "m/s"),
}
_INDEX = re.compile(r"\[\d+\]")


def range_of(name: str) -> Range | None:
    """The range of the key ``name`` (``command[2].vx``: that of ``command.vx``), if any."""
    return RANGES.get(_INDEX.sub("", name))


def check_range(name: str, value: float | int) -> None:
    """Raise the ParameterError naming ``name`` if ``value`` is outside its key's range
    (`RANGES`); a name without a range passes."""
    r = range_of(name)
    if r is not None and not r.holds(value):
        raise ParameterError(name, value, r.text())


def check_real(name: str, value: object) -> float:
    """Return ``value`` as a finite float inside its key's range (`RANGES`), or raise
    naming ``name``."""
    v = _finite(name, value)
    check_range(name, v)
    return v


def _finite(name: str, value: object) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        hint = "a number, not a boolean" if isinstance(value, bool) else ""
        raise ParameterError(name, value, "a real number", hint)
    if isinstance(value, int) and not -1e308 < value < 1e308:  # beyond float range
        r = range_of(name)
        raise ParameterError(name, value, r.text() if r else "a number within float range")
    if not math.isfinite(value):
        raise ParameterError(name, value, "a finite number")
    return float(value)


def check_positive(name: str, value: object) -> float:
    v = _finite(name, value)
    if v <= 0.0:
        raise ParameterError(name, value, "a number > 0")
    check_range(name, v)
    return v


def check_nonnegative(name: str, value: object) -> float:
    v = _finite(name, value)
    if v < 0.0:
        raise ParameterError(name, value, "a number >= 0")
    check_range(name, v)
    return v


def check_int(name: str, value: object, minimum: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        raise ParameterError(name, value, f"an integer >= {minimum}")
    if value < minimum:
        raise ParameterError(name, value, f"an integer >= {minimum}")
    check_range(name, value)
    return value


def samples_of(name: str, duration: float, sample_time: float, minimum: int = 0) -> int:
    """Number of samples in ``duration``; raise unless it is a whole multiple, of at least
    ``minimum`` samples, and not a positive duration that rounds to none."""
    duration = check_real(name, duration)
    n = round(duration / sample_time)
    if abs(n * sample_time - duration) > 1e-9 * max(1.0, duration):
        lo = max(math.floor(duration / sample_time), 1) * sample_time
        hi = math.ceil(duration / sample_time) * sample_time
        nearest = lo if abs(lo - duration) <= abs(hi - duration) else hi
        raise ParameterError(
            name,
            duration,
            f"a whole multiple of the sample time {sample_time:g} s",
            f"nearest valid value: {nearest:.6g}",
        )
    if n < minimum or (n == 0 and duration > 0):
        least = max(minimum, 1)
        raise ParameterError(
            name,
            duration,
            f"{'0 or ' if minimum == 0 else ''}at least {least} sample time"
            f"{'s' if least > 1 else ''} of {sample_time:g} s",
        )
    return n


# LIPM numbers of the robot models that ``[robot] model = NAME`` selects (the physics
# model is ``slipwalk.physics.humanoid.robots``; tests/test_humanoid.py checks these
# against it): mass [kg], com_height [m] the standing CoM height above the soles in the
# robot's standing posture (knees bent), foot_length, foot_width [m] the sole box,
# momentum_length [m] the centroidal angular momentum that goes with the CoM's velocity
# under the torque controller (pelvis and torso upright, soles flat), ``|L| = m l |c'|``:
# measured on double support (tests/test_robot_mends.py), G1 0.091 across, 0.110 along
# (g1-walk), Talos 0.085 and 0.122 (talos-s2); the mean of the two axes. toe_margin [m]:
# the front of the sole the stance ankle cannot carry the weight on, at TOE_EFFORT of its
# pitch effort (tests/test_humanoid.py derives it from the URDF): G1's 35 N m carry its
# 327 N 0.096 m ahead of the ankle, whose sole reaches 0.125 m; Talos's 160 N m carry its
# 886 N 0.163 m ahead, beyond its toe (0.105 m).
ROBOT_MODELS: dict[str, dict[str, float]] = {
    "talos": {
        "mass": 90.272, "com_height": 0.88, "foot_length": 0.21, "foot_width": 0.13,
        "momentum_length": 0.1, "toe_margin": 0.0,
    },
    "g1": {
        "mass": 33.341, "com_height": 0.666, "foot_length": 0.18, "foot_width": 0.07,
        "momentum_length": 0.1, "toe_margin": 0.029,
    },
}  # fmt: skip
# [-] the share of the ankle pitch effort a toe_margin leaves for the ankle's own dynamics
TOE_EFFORT = 0.9

# [m/s] the fastest mean swing a robot's leg was measured to reach in MuJoCo (torque
# control; the sole's horizontal travel from lift-off to touch-down over its time in the
# air), rounded up: its capture bound lets no swing go faster (slipwalk.mpc.capture).
# Talos: 2.24 m/s, 0.48 m in 0.215 s, the recovery step of campaign episode 64 (seed
# 20261231, 69 N s), which held (cruise: 0.52 m/s on talos-s2). G1: 1.36 m/s, 0.40 m in
# 0.29 s, a recovery swing of episode 22 (it landed; the walk fell 1.8 s later); its
# walks that held reached 0.61 m/s (g1-walk's cruise), their pushes needing no more.
SWING_SPEEDS: dict[str, float] = {"talos": 2.25, "g1": 1.4}

# [m/s²] the peak acceleration of the swing a robot's leg lands at rest from: a rest-to-rest
# quintic over the travel ``d`` in the single support ``T`` peaks at ``QUINTIC_PEAK d / T²``
# (slipwalk.mpc.timing). Adaptive step timing plans no faster swing while a slower one has a
# verified plan of no much higher cost (StepClock.fits). G1: 0.24 m in 0.30 s (15 m/s²)
# landed moving 0.17 m/s and its walk slid 1.46 mm; in 0.25 s (22 m/s²) 2.83 mm, in 0.20 s
# (35 m/s²) 2.92 mm (seed 20270202's episode 26 with min_single_support 0.3, 0.25, 0.2 s).
# Talos: 60 m/s², the fastest recovery swing measured to hold (0.48 m in 0.215 s above).
SWING_ACCELERATIONS: dict[str, float] = {"talos": 60.0, "g1": 20.0}


def _model_hint(model: Any) -> str:
    """The nearest robot model to an unknown ``model`` (``"Talos"``, ``"g-1"``), as a key's
    hint says it; "" if none is near."""
    close = difflib.get_close_matches(str(model).lower(), list(ROBOT_MODELS), n=1, cutoff=0.75)
    return f"did you mean '{close[0]}'?" if close else ""


# A humanoid's whole-body controllers (slipwalk.physics.humanoid.controllers): inverse
# dynamics with the contact forces in their friction cones, or IK on position servos.
CONTROLLERS = ("torque", "position")


@dataclass(frozen=True)
class RobotParams:
    """The LIPM abstraction of the robot; ``model`` names the simulated robot that walks
    it ("" for the abstract biped, else a key of `ROBOT_MODELS`).

    A robot's limbs carry angular momentum about its CoM that grows with the CoM's
    velocity, ``L = m l c'`` (``l`` = ``momentum_length``): moment balance about the CoP
    then gives ``c'' = g (c - p) / (h + l)``, the LIPM of a pendulum ``h + l`` long
    (`pendulum_height`), which the MPC plans on; the CoM itself stays at ``h``.
    """

    com_height: float = 0.8  # [m] constant CoM height h
    foot_length: float = 0.20  # [m] sole size along x
    foot_width: float = 0.10  # [m] sole size along y
    mass: float = 60.0  # [kg] used only to turn impulses into velocity changes
    model: str = ""  # the robot model, "" (none) or a key of ROBOT_MODELS
    controller: str = "torque"  # a humanoid's whole-body control: "torque" or "position"
    friction_margin: float = (
        0.9  # [-] a humanoid plans, and its torque cones hold, within this share of mu told
    )
    momentum_length: float = 0.0  # [m] l: centroidal angular momentum m l c' (point mass: 0)
    zmp_margin: float = 0.0  # [m] the plan's ZMP stays this far inside the sole (0: all of it)
    toe_margin: float = 0.0  # [m] and this much farther from its front edge (the toe)

    def __post_init__(self) -> None:
        for name in ("com_height", "foot_length", "foot_width", "mass"):
            check_positive(f"robot.{name}", getattr(self, name))
        check_nonnegative("robot.momentum_length", self.momentum_length)
        margin = check_nonnegative("robot.zmp_margin", self.zmp_margin)
        half = min(self.foot_length, self.foot_width) / 2
        if not margin < half:
            raise ParameterError("robot.zmp_margin", margin, f"below half the sole ({half:g} m)")
        toe = check_nonnegative("robot.toe_margin", self.toe_margin)
        front = self.foot_length / 2 - margin
        if not toe < front:  # the box's front stays ahead of the foot centre
            raise ParameterError(
                "robot.toe_margin", toe,
                f"below half the sole's length less zmp_margin ({front:g} m)",
            )  # fmt: skip
        if not isinstance(self.model, str) or (self.model != "" and self.model not in ROBOT_MODELS):
            raise ParameterError(
                "robot.model",
                self.model,
                f"one of {sorted(ROBOT_MODELS)} (or no model)",
                _model_hint(self.model),
            )
        if self.controller not in CONTROLLERS:
            raise ParameterError("robot.controller", self.controller, f"one of {CONTROLLERS}")
        margin = check_positive("robot.friction_margin", self.friction_margin)
        if not RANGES["robot.friction_margin"].holds(margin):
            raise ParameterError(
                "robot.friction_margin", margin, RANGES["robot.friction_margin"].text()
            )

    @classmethod
    def of_model(cls, model: str, **given: Any) -> RobotParams:
        """The robot ``model``'s numbers, with those in ``given`` kept instead."""
        if model not in ROBOT_MODELS:
            raise ParameterError(
                "robot.model", model, f"one of {sorted(ROBOT_MODELS)}", _model_hint(model)
            )
        try:
            return cls(**{**ROBOT_MODELS[model], **given}, model=model)
        except ParameterError as exc:
            key = exc.field.removeprefix("robot.")
            if key not in ROBOT_MODELS[model] or key in given:
                raise
            # a key the user never wrote: say where its value came from
            hint = f"robot.model = '{model}' fills it: give robot.{key} too"
            raise ParameterError(exc.field, exc.value, exc.allowed, hint) from None

    @property
    def half_foot(self) -> np.ndarray:
        """(2,) [m] half the sole's length and width."""
        return np.array([self.foot_length / 2, self.foot_width / 2])

    @property
    def zmp_box(self) -> np.ndarray:
        """(2,) [m] the half sizes of the box the MPC plans the ZMP in around a foot centre:
        the sole, ``zmp_margin`` inside its edges (a robot's balance feedback moves its CoP
        about the plan's ZMP: a plan on the edge leaves it no room)."""
        return self.half_foot - self.zmp_margin

    @property
    def box_halves(self) -> np.ndarray:
        """(3,) [m] the ZMP box's half length and width (`zmp_box`), then its front's
        length from the foot centre (``toe_margin`` shorter), for a turned box's scale."""
        lo, hi = self.zmp_bounds
        return np.array([-lo[0], hi[1], hi[0]])

    @property
    def zmp_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """(lo (2,), hi (2,)) [m] the box the MPC plans the ZMP in, in a foot's frame
        around its centre: `zmp_box`, its front ``toe_margin`` shorter (the part of the
        sole the stance ankle's torque cannot carry the weight on)."""
        half = self.zmp_box
        return -half, half - np.array([self.toe_margin, 0.0])

    @property
    def swing_speed(self) -> float | None:
        """[m/s] the mean speed the robot's swing foot reaches at most (`SWING_SPEEDS`);
        None for the abstract biped, a point mass whose feet land anywhere in reach."""
        return SWING_SPEEDS.get(self.model) if self.model else None

    @property
    def swing_acceleration(self) -> float | None:
        """[m/s²] the swing's peak acceleration the robot's leg lands at rest from
        (`SWING_ACCELERATIONS`); None for the abstract biped."""
        return SWING_ACCELERATIONS.get(self.model) if self.model else None

    @property
    def pendulum_height(self) -> float:
        """[m] the LIPM's pendulum, ``com_height + momentum_length``: ``z = c - (h + l) c'' / g``."""
        return self.com_height + self.momentum_length

    @property
    def omega(self) -> float:
        """LIPM natural frequency sqrt(g / (h + l)) [1/s]."""
        return math.sqrt(GRAVITY / self.pendulum_height)


@dataclass(frozen=True)
class GaitParams:
    """Sampling, timing and footstep reach.

    A step is ``ds_samples`` double-support samples followed by ``ss_samples``
    single-support samples; the horizon holds ``horizon`` samples and ``footsteps``
    future foot positions are decision variables. ``double_support_zmp``: the ZMP box of a
    double-support sample (a row bounds the ZMP at the sample's end): the previous foot's
    (``"previous-foot"``, the paper's), the feet's midpoint (``"midpoint"``), or the
    previous foot's but the last, at the lift-off instant, in the foot that stays
    (``"transfer"``: the weight moves while both feet are down).
    """

    sample_time: float = 0.1  # [s] T
    single_support: float = 0.5  # [s]
    double_support: float = 0.1  # [s]
    horizon: int = 12  # [samples] N
    footsteps: int = 2  # [-] m, planned future footsteps
    max_step_length: float = 0.6  # [m] |x_next - x_stance| bound
    min_step_width: float = 0.2  # [m] lateral distance between feet centres, lower bound
    max_step_width: float = 0.4  # [m] lateral distance between feet centres, upper bound
    double_support_zmp: DoubleSupportMode = "previous-foot"
    max_step_yaw: float = 0.35  # [rad] |yaw of a foot - yaw of the foot it is placed from|
    min_single_support: float = 0.2  # [s] shortest single support, step_timing = "adaptive"
    max_single_support: float = 0.8  # [s] longest single support, step_timing = "adaptive"
    min_double_support: float = 0.0  # [s] shortest double support, step_timing = "adaptive"

    def __post_init__(self) -> None:
        T = check_positive("gait.sample_time", self.sample_time)
        check_positive("gait.single_support", self.single_support)
        check_nonnegative("gait.double_support", self.double_support)
        samples_of("gait.single_support", self.single_support, T, minimum=1)
        samples_of("gait.double_support", self.double_support, T)
        # whole multiples of T are checked with step_timing = "adaptive" only (MPCParams):
        # a fixed-timing gait of any sample time never uses them
        check_positive("gait.min_single_support", self.min_single_support)
        check_positive("gait.max_single_support", self.max_single_support)
        check_nonnegative("gait.min_double_support", self.min_double_support)
        if self.min_double_support > self.double_support:
            raise ParameterError(
                "gait.min_double_support",
                self.min_double_support,
                f"a value <= gait.double_support = {self.double_support}",
            )
        if self.max_single_support < self.min_single_support:
            raise ParameterError(
                "gait.max_single_support",
                self.max_single_support,
                f"a value >= gait.min_single_support = {self.min_single_support}",
            )
        check_int("gait.horizon", self.horizon, 1)
        check_int("gait.footsteps", self.footsteps, 1)
        check_positive("gait.max_step_length", self.max_step_length)
        check_nonnegative("gait.min_step_width", self.min_step_width)
        check_positive("gait.max_step_width", self.max_step_width)
        if self.min_step_width > self.max_step_width:
            raise ParameterError(
                "gait.min_step_width",
                self.min_step_width,
                f"a value <= gait.max_step_width = {self.max_step_width}",
            )
        check_nonnegative("gait.max_step_yaw", self.max_step_yaw)
        if self.max_step_yaw >= math.pi / 2:
            # the reach box and the double-support box assume feet that face the same way
            raise ParameterError(
                "gait.max_step_yaw", self.max_step_yaw, RANGES["gait.max_step_yaw"].text()
            )
        if self.double_support_zmp not in DOUBLE_SUPPORT_MODES:
            raise ParameterError(
                "gait.double_support_zmp", self.double_support_zmp, f"one of {DOUBLE_SUPPORT_MODES}"
            )
        if self.double_support_zmp == "transfer" and self.ds_samples < 2:
            # with one sample the weight never shifts onto the previous foot first: from
            # rest the ZMP goes straight to the stance and pushes the CoM away from it
            raise ParameterError(
                "gait.double_support_zmp", "transfer",
                "a double support of at least 2 samples (gait.double_support "
                f"{self.double_support:g} s is {self.ds_samples} of {self.sample_time:g} s): "
                "its last moves the weight, the others shift it",
            )  # fmt: skip
        if self.horizon < self.step_samples:
            raise ParameterError(
                "gait.horizon",
                self.horizon,
                f"at least one step, {self.step_samples} samples",
            )
        needed = self.footsteps_needed
        if self.footsteps < needed:
            raise ParameterError(
                "gait.footsteps",
                self.footsteps,
                f"at least {needed}: a horizon of {self.horizon} samples reaches "
                f"{needed} steps ahead",
            )

    # Derived counts are read on every tick (SupportState.advanced, phase checks): cached
    # on the instance; the fields they derive from are frozen.
    @cached_property
    def ss_samples(self) -> int:
        """[samples] single support per step."""
        return samples_of("gait.single_support", self.single_support, self.sample_time)

    @cached_property
    def ds_samples(self) -> int:
        """[samples] double support per step."""
        return samples_of("gait.double_support", self.double_support, self.sample_time)

    @cached_property
    def step_samples(self) -> int:
        """[samples] per step (double + single support)."""
        return self.ss_samples + self.ds_samples

    @cached_property
    def min_ss_samples(self) -> int:
        """[samples] shortest single support an adapted step may have."""
        return samples_of("gait.min_single_support", self.min_single_support, self.sample_time)

    @cached_property
    def max_ss_samples(self) -> int:
        """[samples] longest single support an adapted step may have."""
        return samples_of("gait.max_single_support", self.max_single_support, self.sample_time)

    @cached_property
    def min_ds_samples(self) -> int:
        """[samples] shortest double support an adapted step may have."""
        return samples_of("gait.min_double_support", self.min_double_support, self.sample_time)

    @property
    def step_duration(self) -> float:
        """[s]"""
        return self.step_samples * self.sample_time

    @property
    def footsteps_needed(self) -> int:
        """Future steps the horizon reaches from the worst phase (its last sample)."""
        return (self.step_samples - 1 + self.horizon - 1) // self.step_samples


@dataclass(frozen=True)
class Weights:
    """Cost weights, per axis (the paper's J_f plus two tiny regularisers).

    ``beta/2 ||C' - C'_ref||² + gamma/2 ||Z - Z_ref||² + delta/2 ||C - Z||²
    + alpha/2 ||J||² + footstep/2 ||F - f_stance||²``
    """

    beta: float = 1.0  # velocity tracking [1/(m/s)^2]
    gamma: float = 0.0  # ZMP centring [1/m^2]
    delta: float = 0.0  # required friction, on the paper's scale ||C - Z||^2 [1/m^2]
    alpha: float = 1e-6  # jerk regulariser [1/(m/s^3)^2]
    footstep: float = 1e-6  # footstep regulariser, pulls towards the stance foot [1/m^2]

    def __post_init__(self) -> None:
        for name in ("beta", "gamma", "delta"):
            check_nonnegative(f"weights.{name}", getattr(self, name))
        # The two regularisers keep the Hessian positive definite (formulation.md).
        check_positive("weights.alpha", self.alpha)
        check_positive("weights.footstep", self.footstep)


@dataclass(frozen=True)
class FrictionCone:
    """Inscribed polyhedral approximation of the friction cone ``|mu_req| <= mu_av``.

    ``facets`` normals at angles ``2 pi k / facets``; each facet reads
    ``cos(th_k) mu_x + sin(th_k) mu_y <= mu_av cos(pi / facets)``. The paper's square
    pyramid is ``facets = 4``: ``|mu_x|, |mu_y| <= mu_av sqrt(2)/2``. The angles are
    measured in the frame of the foot a sample stands on (``orientation = "stance"``,
    so a rotated scenario gives a rotated walk) or in the world (``"world"``); both
    are the same while the feet do not turn.
    """

    kind: str = "pyramid"
    facets: int = 4  # [-] even, >= 4; must be 4 for the pyramid
    orientation: str = "stance"  # "stance": facets turn with the support foot; "world"

    def __post_init__(self) -> None:
        if self.kind not in CONE_KINDS:
            raise ParameterError("friction.cone", self.kind, f"one of {CONE_KINDS}")
        check_int("friction.facets", self.facets, 4)
        if self.facets % 2:
            raise ParameterError("friction.facets", self.facets, "an even integer >= 4")
        if self.kind == "pyramid" and self.facets != 4:
            raise ParameterError(
                "friction.facets", self.facets, "4 with cone = 'pyramid' (use cone = 'polygon')"
            )
        if self.orientation not in CONE_ORIENTATIONS:
            raise ParameterError(
                "friction.orientation", self.orientation, f"one of {CONE_ORIENTATIONS}"
            )

    @property
    def inner_factor(self) -> float:
        """``mu_ap / mu_av`` along each facet normal: cos(pi / facets)."""
        return math.cos(math.pi / self.facets)

    @property
    def normals(self) -> tuple[tuple[float, float], ...]:
        """Half of the facet normals; each stands for the facet pair ``+-n``."""
        return tuple(
            (math.cos(2 * math.pi * k / self.facets), math.sin(2 * math.pi * k / self.facets))
            for k in range(self.facets // 2)
        )


@dataclass(frozen=True)
class FootstepPlanParams:
    """How the MPC treats a footstep plan, when it is given one (docs/guide/turning.md).

    ``"fixed"``: the plan's footsteps are the landed ones, exactly; the MPC plans the CoM
    and the ZMP only. ``"track"``: the footsteps stay decision variables, pulled toward
    the plan by ``weight/2 ||F - F_plan||²`` while reach and friction still hold.
    """

    mode: str = "fixed"
    weight: float = 1000.0  # [1/m^2] "track" only: pull of each planned footstep

    def __post_init__(self) -> None:
        if self.mode not in PLAN_MODES:
            raise ParameterError("footstep_plan.mode", self.mode, f"one of {PLAN_MODES}")
        check_positive("footstep_plan.weight", self.weight)


@dataclass(frozen=True)
class MPCParams:
    """Everything the walking MPC needs that does not change between ticks.

    ``velocity_tracking``: ``"sample"`` is the paper's cost on the CoM velocity at every
    sample; ``"stride"`` a cost on the CoM's mean velocity over the stride (two steps)
    that ends at each sample, which leaves the sway of walking free (turning.md).
    ``step_timing``: ``"fixed"`` (the paper: every single support lasts
    ``gait.single_support``) or ``"adaptive"`` (each tick also chooses when the swing foot
    lands, within ``gait.min_single_support`` and ``gait.max_single_support``; the
    axis-aligned MPC only, see docs/guide/step-timing.md).
    """

    robot: RobotParams = field(default_factory=RobotParams)
    gait: GaitParams = field(default_factory=GaitParams)
    weights: Weights = field(default_factory=Weights)
    cone: FrictionCone = field(default_factory=FrictionCone)
    terminal_constraint: bool = False  # DCM at the horizon end inside the last planned foot
    friction_constraints: bool = True  # False: no friction rows at all (Herdt 2010 with delta = 0)
    velocity_tracking: str = "sample"  # "sample" (the paper) or "stride"
    footstep_plan: FootstepPlanParams = field(default_factory=FootstepPlanParams)
    step_timing: str = "fixed"  # "fixed" (the paper) or "adaptive"

    @property
    def planned_friction(self) -> float:
        """[-] the share of the told ``mu`` the friction rows plan with:
        ``robot.friction_margin`` for a humanoid (``robot.model`` set; its whole-body
        controller's cones use the same share, so the plan never asks more of a sole than
        its cone gives), 1 for the point-mass biped (the paper's)."""
        return self.robot.friction_margin if self.robot.model else 1.0

    def __post_init__(self) -> None:
        for name, cls in (
            ("robot", RobotParams),
            ("gait", GaitParams),
            ("weights", Weights),
            ("cone", FrictionCone),
            ("footstep_plan", FootstepPlanParams),
        ):
            if not isinstance(getattr(self, name), cls):
                raise ParameterError(name, getattr(self, name), f"a {cls.__name__}")
        for name in ("terminal_constraint", "friction_constraints"):
            if not isinstance(getattr(self, name), bool):
                raise ParameterError(name, getattr(self, name), "true or false")
        if self.velocity_tracking not in VELOCITY_TRACKING:
            raise ParameterError(
                "mpc.velocity_tracking", self.velocity_tracking, f"one of {VELOCITY_TRACKING}"
            )
        if self.step_timing not in STEP_TIMINGS:
            raise ParameterError("mpc.step_timing", self.step_timing, f"one of {STEP_TIMINGS}")
        if self.step_timing == "adaptive":
            g = self.gait
            g.min_ss_samples, g.max_ss_samples, g.min_ds_samples  # noqa: B018 - multiples of T
            if not g.min_single_support <= g.single_support <= g.max_single_support:
                raise ParameterError(
                    "gait.single_support",
                    g.single_support,
                    f"a value in [min_single_support, max_single_support] = "
                    f"[{g.min_single_support:g}, {g.max_single_support:g}] s with "
                    "step_timing = 'adaptive'",
                )
            if self.velocity_tracking != "sample":
                raise ParameterError(
                    "mpc.step_timing",
                    self.step_timing,
                    "'fixed' with velocity_tracking = 'stride' (stride tracking assumes "
                    "the fixed step duration)",
                )
