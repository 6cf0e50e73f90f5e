"""The robot campaign: seeded randomised humanoid walks, written as users write them.

Each episode draws, within the ranges of
[`RANGES`][slipwalk.scenario.ranges] for its
robot (the stress guide's table), a gait (sample time, single and double support, horizon,
step limits, double-support mode), the weights (delta from 0.5 to 100), step timing, a
floor (known: even, a drop, a patch, a drop and back; or unknown, estimated on line: a
drop, a strip, a drop and back), a command (forward, backward, sideways, turning, a turn
whose heading passes +-pi, a footstep plan; a start yaw anywhere) and maybe one push on
the pelvis (not on a fixed footstep plan, whose feet cannot move to catch it), a fraction (0 to ``max_push``) of the robot's own capture bound for the state
the push meets ([`slipwalk.scenario.limits`][slipwalk.scenario.limits]: on the LIPM of the
same episode walked up to the push, in the heading frame, its swing foot no faster than
its leg, ``robot.swing_speed``).

[`walk_episode`][slipwalk.campaign.robot.walk_episode] walks it: the LIPM-only closed loop
(``lipm_feasible``: no degraded sample), the robot in MuJoCo with the MPC in the loop and
its whole-body controller, and, on an unknown floor, the same walk without the estimator.
Every exception is recorded, never raised. An episode is a scenario
([`RobotEpisode.scenario`][slipwalk.campaign.robot.RobotEpisode.scenario]) that
``slipwalk validate`` walks to the same figures.
"""

from __future__ import annotations

import copy
import math
import shlex
import time
import warnings
import zlib
from collections import Counter
from dataclasses import asdict, dataclass, field, replace
from typing import Any

import numpy as np

from ..errors import ParameterError, SlipwalkWarning
from ..params import CONTROLLERS, ROBOT_MODELS, check_int
from ..scenario import parse
from ..scenario.closed_loop import Run, simulate
from ..scenario.files import Scenario
from ..scenario.limits import checks, heading_at, push_bound, walked_until
from ..scenario.ranges import RANGES, Ranges
from .runner import recorded

KNOWN_FLOORS = ("even", "drop", "patch", "regrip")
UNKNOWN_FLOORS = ("drop", "strip", "regrip")
COMMANDS = ("forward", "backward", "sideways", "turn", "past-pi", "plan")
PUSH_LIMIT = 0.6  # [-] of the capture bound: the campaign's "no fall" target holds below
SLIP_LIMIT = 2e-3  # [m] total slip of a known-floor episode the target holds below
SATURATED = 0.2  # [-] share of the second before a fall with a joint at its torque limit
MAX_EPISODES = 100_000


@dataclass(frozen=True)
class RobotCampaign:
    """A robot campaign; every episode follows from ``seed``, ``robot`` and its index.

    Attributes:
        robot: ``"talos"`` or ``"g1"``.
        controller: the whole-body controller, ``"torque"`` or ``"position"``.
        seed: the campaign's seed.
        episodes: how many.
        duration: [s] every episode's (None: drawn from the robot's range, 6 to 8 s).
        max_push: [-] the largest push drawn, as a fraction of its capture bound.
    """

    robot: str = "talos"
    controller: str = "torque"
    seed: int = 2024
    episodes: int = 400
    duration: float | None = None
    max_push: float = 1.0

    def __post_init__(self) -> None:
        if self.robot not in RANGES:
            raise ParameterError("stress.robot", self.robot, f"one of {sorted(RANGES)}")
        if self.controller not in CONTROLLERS:
            raise ParameterError("stress.controller", self.controller, f"one of {CONTROLLERS}")
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0:
            raise ParameterError("stress.seed", self.seed, "an integer >= 0")
        check_int("stress.episodes", self.episodes, 1)
        if self.episodes > MAX_EPISODES:
            raise ParameterError("stress.episodes", self.episodes, f"at most {MAX_EPISODES}")
        if self.duration is not None:
            d = self.duration
            if not (isinstance(d, (int, float)) and not isinstance(d, bool) and 4.0 <= d <= 60):
                raise ParameterError(
                    "stress.duration", d, "from 4 to 60 s (a push from 1.5 s, 2 s after it)"
                )
        m = self.max_push
        if not (isinstance(m, (int, float)) and not isinstance(m, bool) and 0.0 <= m <= 2.0):
            raise ParameterError("stress.max_push", m, "a fraction of the capture bound, 0 to 2")

    @property
    def ranges(self) -> Ranges:
        return RANGES[self.robot]

    def seeds(self) -> np.ndarray:
        """(episodes,) each episode's seed, drawn from the campaign's seed and the robot's
        name (two robots' campaigns of one seed draw independently)."""
        entropy = [self.seed, zlib.crc32(self.robot.encode())]
        rng = np.random.default_rng(np.random.SeedSequence(entropy))
        return rng.integers(0, 2**32, size=self.episodes)

    def episode(self, index: int) -> RobotEpisode:
        """Episode ``index`` (0 to ``episodes - 1``)."""
        check_int("index", index, 0)
        if index >= self.episodes:
            raise ParameterError("index", index, f"an episode in [0, {self.episodes - 1}]")
        seed = int(self.seeds()[index])
        return draw(np.random.default_rng(seed), self, index, seed)

    def options(self) -> list[str]:
        """The ``slipwalk stress`` options that rebuild this campaign."""
        words = ["--robot", self.robot, "--seed", str(self.seed), "--episodes", str(self.episodes)]
        if self.controller != RobotCampaign.controller:
            words += ["--controller", self.controller]
        if self.duration is not None:
            words += ["--duration", f"{self.duration:g}"]
        if self.max_push != RobotCampaign.max_push:
            words += ["--max-push", f"{self.max_push:g}"]
        return words

    def command(self, action: str) -> str:
        """The command line that rebuilds this campaign, plus ``action``."""
        return shlex.join(["slipwalk", "stress", *self.options()]) + (
            f" {action}" if action else ""
        )


@dataclass(frozen=True)
class RobotEpisode:
    """One drawn episode.

    Attributes:
        index, seed: where it is in its campaign.
        robot, controller: who walks it, and how.
        floor: ``"even"``, ``"drop"``, ``"patch"``, ``"regrip"`` (known) or ``"drop"``,
            ``"strip"``, ``"regrip"`` (unknown).
        known: whether the MPC is told the floor (else ``estimate = "online"``).
        command: one of `COMMANDS`.
        spec: the scenario as plain data, without the push
            ([`slipwalk.scenario.parse`][slipwalk.scenario.parse]'s input).
        push_t: [s] when the push comes (None: no push).
        push_axis: 0 sagittal, 1 lateral, in the heading frame at the push.
        push_sign: +1 or -1 along that axis.
        push_fraction: [-] the push over the capture bound of the state it meets.
        push_bound: [N s] that bound (NaN until [`sized`][slipwalk.campaign.robot.RobotEpisode.sized]).
        impulse: [N s] (x, y) world frame (None until sized, or no push).
    """

    index: int
    seed: int
    robot: str
    controller: str
    floor: str
    known: bool
    command: str
    timing: str
    spec: dict[str, Any] = field(compare=False, hash=False)
    push_t: float | None = None
    push_axis: int = 0
    push_sign: int = 1
    push_fraction: float = 0.0
    push_bound: float = math.nan
    impulse: tuple[float, float] | None = None

    @property
    def category(self) -> str:
        """``known even``, ``unknown strip``, ...: the floor's kind."""
        return f"{'known' if self.known else 'unknown'} {self.floor}"

    def scenario_spec(self, estimate: bool = True) -> dict[str, Any]:
        """The scenario as plain data, with the push once sized; ``estimate`` False: an
        unknown floor walked without the estimator (the MPC trusts its prior)."""
        d = copy.deepcopy(self.spec)
        if self.impulse is not None:
            mass = ROBOT_MODELS[self.robot]["mass"]
            d["push"] = [
                {"t": self.push_t, "dvx": self.impulse[0] / mass, "dvy": self.impulse[1] / mass}
            ]
        if not estimate and not self.known:
            d["friction"]["estimate"] = "off"
        return d

    def scenario(self, estimate: bool = True) -> Scenario:
        """The episode as a scenario (see [`scenario_spec`][slipwalk.campaign.robot.RobotEpisode.scenario_spec])."""
        return parse(self.scenario_spec(estimate))

    def sized(self) -> RobotEpisode:
        """The episode with its push's ``impulse``: ``push_fraction`` times the capture
        bound of the state the LIPM closed loop of this episode meets at ``push_t``."""
        if self.push_t is None or self.impulse is not None:
            return self
        sc = self.scenario()
        k = round(self.push_t / sc.params.gait.sample_time)
        run = walked_until(sc, k + 1)  # sample k's plan: is the swing's landing committed?
        bound, _ = push_bound(run, k, self.push_axis, self.push_sign)
        size = self.push_fraction * bound * ROBOT_MODELS[self.robot]["mass"]
        heading = heading_at(run, k)
        u = np.array([math.cos(heading), math.sin(heading)])
        if self.push_axis == 1:
            u = np.array([-u[1], u[0]])
        imp = self.push_sign * size * u
        return replace(
            self, impulse=(float(imp[0]), float(imp[1])),
            push_bound=bound * ROBOT_MODELS[self.robot]["mass"],
        )  # fmt: skip


def _grid(rng: np.random.Generator, lo: float, hi: float, step: float) -> float:
    """A uniform draw in [lo, hi] rounded onto multiples of ``step``."""
    return round(round(float(rng.uniform(lo, hi)) / step) * step, 10)


def _log_uniform(rng: np.random.Generator, lo: float, hi: float) -> float:
    return float(10 ** rng.uniform(math.log10(lo), math.log10(hi)))


def draw(rng: np.random.Generator, c: RobotCampaign, index: int, seed: int) -> RobotEpisode:
    """One episode of campaign ``c`` from ``rng`` (see the module's docstring)."""
    r = c.ranges
    T = float(rng.choice(r.sample_times))
    ss = max(_grid(rng, *r.single_support, T), r.single_support[0])
    ds = max(_grid(rng, *r.double_support, T), T)
    step = ss + ds
    S = round(step / T)
    horizon = max(math.ceil(float(rng.uniform(*r.horizon_steps)) * S), S)
    footsteps = (S - 1 + horizon - 1) // S
    duration = c.duration if c.duration is not None else _grid(rng, *r.duration, T)
    gait: dict[str, Any] = {
        "sample_time": T, "single_support": ss, "double_support": ds, "horizon": horizon,
        "footsteps": footsteps,
        "max_step_length": round(float(rng.uniform(*r.max_step_length)), 3),
        "min_step_width": round(float(rng.uniform(*r.min_step_width)), 3),
        "max_step_width": round(float(rng.uniform(*r.max_step_width)), 3),
        "double_support_zmp": str(rng.choice(["midpoint", "previous-foot"])),
    }  # fmt: skip
    weights = {
        "beta": 1.0,
        "gamma": round(_log_uniform(rng, *r.gamma), 3),
        "delta": round(_log_uniform(rng, *r.delta), 3),
    }
    command = str(rng.choice(COMMANDS))
    known = bool(rng.random() < 0.65)
    floor = str(rng.choice(KNOWN_FLOORS if known else UNKNOWN_FLOORS))
    start_yaw = 0.0 if rng.random() < 0.3 else float(rng.uniform(-math.pi, math.pi))
    spec: dict[str, Any] = {
        "name": f"stress-{c.robot}-{index}",
        "description": f"robot campaign {c.command('')}, episode {index} (seed {seed})",
        "duration": duration,
        "robot": {"model": c.robot, "controller": c.controller},
        "gait": gait,
        "weights": weights,
        "mpc": {},
        "friction": {"cone": "pyramid", "orientation": str(rng.choice(["world", "stance"]))},
    }
    start: dict[str, float] = {"x": 0.0, "y": 0.0, "yaw": start_yaw}
    v = 0.0  # [m/s] the speed along the heading, roughly: where patches go
    if command == "plan":
        spec["footstep"], spec["footstep_plan"] = _plan(rng, gait, start_yaw, duration / step)
        v = 0.5 * gait["max_step_length"] / step
    else:
        vx = vy = wz = 0.0
        if command == "forward":
            vx = float(rng.uniform(*r.forward))
        elif command == "backward":
            vx = -float(rng.uniform(*r.backward))
        elif command == "sideways":
            vy = float(rng.choice([-1.0, 1.0]) * rng.uniform(*r.sideways))
        else:  # a turn; past-pi: from near +-pi, towards it
            vx = float(rng.uniform(0.0, r.forward[1]))
            wz = float(rng.choice([-1.0, 1.0]) * rng.uniform(*r.yaw_rate))
            if command == "past-pi":
                wz = abs(wz) * (1.0 if rng.random() < 0.5 else -1.0)
                start_yaw = math.copysign(float(rng.uniform(2.6, 3.1)), wz)
                start["yaw"] = start_yaw
        v = abs(vx)
        spec["command"] = [{"t": 0.0, "vx": round(vx, 4), "vy": round(vy, 4), "wz": round(wz, 4)}]
        if command in ("sideways", "turn", "past-pi") or rng.random() < 0.3:
            spec["mpc"]["velocity_tracking"] = "stride" if rng.random() < 0.7 else "sample"
    spec["start"] = start
    # step timing: adaptive only where the tool plans it (axis-aligned, no patch, no estimate)
    axis_aligned = command in ("forward", "backward", "sideways") and start_yaw == 0.0
    axis_aligned = axis_aligned and spec["mpc"].get("velocity_tracking", "sample") == "sample"
    adaptive = axis_aligned and known and floor != "patch" and rng.random() < 0.5
    timing = "adaptive" if adaptive else "fixed"
    if adaptive:
        spec["mpc"]["step_timing"] = "adaptive"
    _floor(rng, spec, r, floor, known, duration, T, start, v)
    push_t = None
    fraction, axis, sign = 0.0, 0, 1
    fixed_plan = spec.get("footstep_plan", {}).get("mode") == "fixed"
    if rng.random() < 0.75 and not fixed_plan:  # a fixed plan's feet cannot catch a push
        push_t = _grid(rng, 1.5, duration - 2.0, T)
        axis = int(rng.integers(2))
        sign = 1 if rng.random() < 0.5 else -1
        fraction = round(float(rng.uniform(0.0, c.max_push)), 4)
    return RobotEpisode(
        index=index, seed=seed, robot=c.robot, controller=c.controller, floor=floor,
        known=known, command=command, timing=timing, spec=spec, push_t=push_t,
        push_axis=axis, push_sign=sign, push_fraction=fraction,
    )  # fmt: skip


def _plan(
    rng: np.random.Generator, gait: dict[str, Any], yaw: float, steps: float
) -> tuple[list[dict[str, float]], dict[str, Any]]:
    """A footstep plan from the start stance (right foot) on a gentle arc, each step in the
    reach box of the one before it."""
    w0 = gait["min_step_width"]
    x, y = w0 / 2 * math.sin(yaw), -w0 / 2 * math.cos(yaw)  # the right (stance) foot
    turn = float(rng.uniform(-0.25, 0.25))  # [rad] per step, under max_step_yaw 0.35
    length = float(rng.uniform(0.3, 0.8)) * gait["max_step_length"]
    out = []
    side = 1.0  # the first planned step is the left foot
    for _ in range(math.ceil(steps) + 2):
        w = float(rng.uniform(gait["min_step_width"], gait["max_step_width"]))
        c, s = math.cos(yaw), math.sin(yaw)
        x, y = x + c * length - s * side * w, y + s * length + c * side * w
        yaw += turn
        out.append({"x": round(x, 6), "y": round(y, 6), "yaw": round(yaw, 6)})
        side = -side
    mode = {"mode": str(rng.choice(["fixed", "track"]))}
    return out, mode


def _floor(
    rng: np.random.Generator, spec: dict[str, Any], r: Ranges, floor: str, known: bool,
    duration: float, T: float, start: dict[str, float], v: float,
) -> None:  # fmt: skip
    """The floor of an episode into ``spec["friction"]``: what the MPC is told, and the real
    floor when it is not told."""
    f = spec["friction"]
    mu0 = round(float(rng.uniform(*r.mu if floor == "even" else (0.35, r.mu[1]))), 4)
    low = round(float(rng.uniform(*r.low_mu)), 4)
    low = min(low, round(mu0 / 2, 4))
    t1 = _grid(rng, 1.5, duration - 2.0, T)
    if floor == "even":
        real = [{"t": 0.0, "mu": mu0}]
    elif floor in ("drop", "regrip"):
        real = [{"t": 0.0, "mu": mu0}, {"t": t1, "mu": low}]
        if floor == "regrip":
            t2 = min(_grid(rng, t1 + 1.0, t1 + 2.5, T), duration - T)
            if t2 > t1:
                real.append({"t": t2, "mu": round(float(rng.uniform(0.4, r.mu[1])), 4)})
    else:  # a patch (known) or a strip (unknown) across the path, a square of the floor
        d = max(0.4, v * t1)
        side = float(rng.uniform(0.6, 1.5))
        cx = start["x"] + d * math.cos(start["yaw"])
        cy = start["y"] + d * math.sin(start["yaw"])
        patch = {
            "x": [round(cx - side / 2, 4), round(cx + side / 2, 4)],
            "y": [round(cy - side / 2, 4), round(cy + side / 2, 4)],
            "mu": low,
        }
        real = [{"t": 0.0, "mu": mu0}]
        f["patch" if known else "ground_patch"] = [patch]
    if known:
        f["schedule"] = real
    else:
        f["schedule"] = [{"t": 0.0, "mu": mu0}]  # the prior, what the MPC is told
        if floor != "strip":
            f["ground"] = real
        f["estimate"] = "online"


@dataclass
class RobotRecord:
    """What one episode did (one row of the campaign's results).

    Attributes:
        index: the episode's index in its campaign; seed: its own seed.
        robot: who walked it; controller: how (``"torque"`` or ``"position"``).
        category: the floor (``"known even"`` ... ``"unknown regrip"``); known_floor:
            whether the MPC was told it; estimate: ``"online"`` on an unknown floor.
        command: one of `COMMANDS`; timing: ``"fixed"`` or ``"adaptive"``.
        push_fraction: [-] its push over its capture bound (0: no push); push_t: [s] when.
        impulse: [N s] the push's size; push_bound: [N s] the bound.
        lipm_feasible: the same episode's LIPM-only closed loop had no degraded sample, and
            on an unknown floor neither had it told the floor the robot walks
            ([`floor_told`][slipwalk.scenario.limits.floor_told]).
        lipm_degraded: the first one's degraded samples.
        lipm_cause: why, naming the keys
            ([`degraded_plans`][slipwalk.scenario.limits.degraded_plans]).
        fell: the robot fell; fall_time: [s] when; fall_reason: what the walk saw.
        fall_cause: the fall's named cause
            ([`fall_cause`][slipwalk.campaign.robot.fall_cause]).
        walked: [s] until the end or the fall; duration: [s] the episode's.
        total_slip: [m] of the walk; max_step_slip: [m] the most of one contact.
        max_usage: [-] the measured force ratio over the floor's mu, loaded ticks outside
            touch-down and lift-off.
        max_cone_usage: [-] the same over the cone the controller was given (margin x
            told mu); max_liftoff_cone_usage: on the loaded ticks of the lift-off windows
            alone; max_touchdown_cone_usage: on every loaded tick.
        max_dcm_error: [m] the measured DCM's largest distance from the plan's.
        plan_status: the robot walk's MPC samples by status.
        detections: slips the estimator detected (unknown floors, else 0).
        without_slip: [m] the same unknown-floor walk without the estimator;
            without_fell: whether it fell.
        cpu_time: [s] the episode's CPU time (every walk of it); walk_cpu_time: the robot
            walk's.
        warnings: what slipwalk warned of while walking it (each once).
        error: an exception (empty when none); error_kind: ``"solve"`` (a SolveError) or
            ``"unhandled"`` (any other).
    """

    index: int
    seed: int
    robot: str
    controller: str
    category: str
    known_floor: bool
    estimate: str
    command: str
    timing: str
    push_fraction: float
    push_t: float | None
    impulse: float = 0.0
    push_bound: float = math.nan
    lipm_feasible: bool = False
    lipm_degraded: int = 0
    lipm_cause: str = ""
    fell: bool = False
    fall_time: float = math.nan
    fall_reason: str = ""
    fall_cause: str = ""
    walked: float = 0.0
    duration: float = 0.0
    total_slip: float = math.nan
    max_step_slip: float = math.nan
    max_usage: float = math.nan
    max_cone_usage: float = math.nan
    max_liftoff_cone_usage: float = math.nan
    max_touchdown_cone_usage: float = math.nan
    max_dcm_error: float = math.nan
    plan_status: dict[str, int] = field(default_factory=dict)
    detections: int = 0
    without_slip: float = math.nan
    without_fell: bool | None = None
    cpu_time: float = 0.0
    walk_cpu_time: float = 0.0
    warnings: list[str] = field(default_factory=list)
    error: str = ""
    error_kind: str = ""

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


def fall_cause(rep: Any, ep: RobotEpisode, lipm_cause: str) -> str:
    """The named cause of a fall, from what the walk measured (the first that applies):
    the whole-body QP failed; the plan was infeasible already on the LIPM, or its own steps
    take the whole width (``lipm_cause``: what `validate` says before walking, the user's
    choice); a push beyond ``PUSH_LIMIT`` of its bound came before the fall; a
    sole slid (2 mm or more in the second before); a joint that carries the robot (a leg's,
    the torso's) at its torque limit; the limbs' (arms, head) at theirs, the QP spending
    them on the moment the stance sole's CoP could not give (the desired ZMP beyond the
    sole: a symptom, named apart from a leg's limit); the robot's own plans degraded; else
    the balance was lost without any of those (the DCM error's size says how)."""
    t = rep.fall_time
    if "whole-body QP" in rep.fall_reason:
        return "controller: the whole-body QP failed"
    if lipm_cause:
        return f"plan: {lipm_cause}"
    if ep.push_t is not None and ep.push_t <= t and ep.push_fraction > PUSH_LIMIT:
        return f"push: {ep.push_fraction:.2f} of its capture bound (beyond {PUSH_LIMIT})"
    before = (rep.t >= t - 1.0) & (rep.t <= t)
    slid = 0.0
    for s in ("right", "left"):
        loaded = (rep.force[s][:, 2] > rep.params.min_load * rep.weight) & before
        slid = max(slid, float(np.sum(rep.slid(s)[loaded[1:] & loaded[:-1]])))
    if slid >= SLIP_LIMIT:
        return f"slip: a loaded sole slid {slid * 1e3:.1f} mm in the last second"
    support, limbs = _saturated(rep, before)
    if support:
        share, joint = support
        return f"torque: {joint} at its limit on {share:.0%} of the last second's ticks"
    if limbs:
        share, joint = limbs
        beyond = _zmp_beyond_sole(rep, before)
        return (
            f"upper body: {joint} and the other limbs at their torque limits on {share:.0%} "
            "of the last second's ticks, spent on the moment the stance sole's CoP could not "
            f"give (the desired ZMP beyond the sole on {beyond:.0%} of its single-support "
            "ticks); no leg or torso joint at its limit"
        )
    degraded = int(rep.run["degraded"].sum())
    if degraded:
        return f"plan: {degraded} of the robot's MPC samples degraded"
    return f"balance: DCM error {float(np.max(rep.dcm_error)) * 1e3:.0f} mm, no slip or limit"


def _saturated(rep: Any, before: np.ndarray) -> tuple[tuple[float, str] | None, ...]:
    """(share, joint) of the ticks ``before`` with a joint at its torque limit, for the
    joints that carry the robot (legs, torso) and for the limbs' (arms, head), each None
    below `SATURATED`; the joint named is the one at its limit the longest."""
    if not before.any():
        return None, None
    at = rep.joint_usage[before] >= 0.999
    out: list[tuple[float, str] | None] = []
    for mask in (rep.support_joints, ~rep.support_joints):
        held = at[:, mask]
        share = float(np.mean(held.any(axis=1))) if mask.any() else 0.0
        if share <= SATURATED:
            out.append(None)
            continue
        longest = np.flatnonzero(mask)[int(np.argmax(held.sum(axis=0)))]
        out.append((share, rep.joint_names[longest]))
    return tuple(out)


def _zmp_beyond_sole(rep: Any, before: np.ndarray) -> float:
    """[-] the share of the single-support ticks ``before`` whose desired ZMP (the DCM
    law's) lies outside the stance sole."""
    from ..physics.replay import in_sole

    half = rep.run.scenario.params.robot.half_foot
    loaded = {s: rep.force[s][:, 2] > rep.params.min_load * rep.weight for s in ("right", "left")}
    outside, ticks = 0, 0
    for s, o in (("right", "left"), ("left", "right")):
        stance = before & loaded[s] & ~loaded[o]
        if not stance.any():
            continue
        local = in_sole(rep.zmp_des[stance] - rep.feet[s][stance, :2], rep.yaw[s][stance])
        outside += int(np.sum((np.abs(local) > half + 1e-9).any(axis=1)))
        ticks += int(stance.sum())
    return outside / ticks if ticks else 0.0


def _status_counts(run: Run) -> dict[str, int]:
    return {k: int(v) for k, v in sorted(Counter(run["qp_status"].tolist()).items())}


def walk_episode(item: tuple[RobotCampaign, int]) -> dict[str, Any]:
    """Walk episode ``index`` of ``campaign`` (``item = (campaign, index)``) and return its
    [`RobotRecord`][slipwalk.campaign.robot.RobotRecord] as plain data; never raises."""
    campaign, index = item
    cpu = time.process_time()
    rec = RobotRecord(
        index=index, seed=int(campaign.seeds()[index]), robot=campaign.robot,
        controller=campaign.controller, category="", known_floor=True, estimate="off",
        command="", timing="", push_fraction=0.0, push_t=None,
    )  # fmt: skip
    with warnings.catch_warnings(record=True) as said:
        warnings.simplefilter("always", SlipwalkWarning)
        _walk(campaign, index, rec)
    rec.warnings = list(dict.fromkeys(str(w.message) for w in said))
    rec.cpu_time = time.process_time() - cpu
    return rec.to_dict()


def _walk(campaign: RobotCampaign, index: int, rec: RobotRecord) -> None:
    """Fill ``rec`` with episode ``index`` walked; exceptions recorded, never raised. The
    walk warns as ``slipwalk validate`` of the exported episode does (before walking, the
    command's shortfall, a steady force ratio at mu), its checks on the same LIPM closed
    loop the record keeps; the walk without the estimator is silent."""
    from ..physics.humanoid import walk
    from ..physics.validation import after_walking, say_before_walking

    try:
        ep = campaign.episode(index)
        rec.category, rec.known_floor, rec.command, rec.timing = (
            ep.category,
            ep.known,
            ep.command,
            ep.timing,
        )
        rec.estimate = "off" if ep.known else "online"
        rec.push_fraction = ep.push_fraction if ep.push_t is not None else 0.0
        rec.push_t = ep.push_t
        ep = ep.sized()
        rec.impulse = math.hypot(*ep.impulse) if ep.impulse is not None else 0.0
        rec.push_bound = ep.push_bound
        sc = ep.scenario()
        rec.duration = sc.duration
        lipm = simulate(sc)
        rec.lipm_degraded = int(lipm["degraded"].sum())
        said = checks(sc, lipm)
        # an unknown floor: also walkable on the LIPM told the real floor (said.degraded)
        rec.lipm_feasible = rec.lipm_degraded == 0 and not said.degraded
        rec.lipm_cause = said.degraded
        say_before_walking(said.lines)
        rep = walk(sc, progress=False)
        for line in after_walking(rep):
            warnings.warn(line, SlipwalkWarning, stacklevel=1)
        s = rep.summary()
        rec.fell, rec.fall_time, rec.fall_reason = rep.fell, rep.fall_time, rep.fall_reason
        rec.walked = float(rep.t[-1])
        rec.total_slip, rec.max_step_slip = s["total_slip"], s["max_step_slip"]
        rec.max_usage = s["max_usage"]
        rec.max_cone_usage = s["max_cone_usage"]
        rec.max_liftoff_cone_usage = s["max_liftoff_cone_usage"]
        rec.max_touchdown_cone_usage = s["max_touchdown_cone_usage"]
        rec.max_dcm_error = s["max_dcm_error"]
        rec.plan_status = _status_counts(rep.run)
        rec.walk_cpu_time = rep.cpu_time
        if rep.estimate is not None:
            rec.detections = len(rep.estimate.estimator.slips)
        if rep.fell:
            rec.fall_cause = fall_cause(rep, ep, said.degraded or said.width)
        if not ep.known:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", SlipwalkWarning)
                without = walk(ep.scenario(estimate=False), progress=False)
            rec.without_slip = without.summary()["total_slip"]
            rec.without_fell = without.fell
    except Exception as exc:  # noqa: BLE001 - counted and reported, never hidden
        rec.error, rec.error_kind = recorded(exc)


__all__ = [
    "COMMANDS", "KNOWN_FLOORS", "PUSH_LIMIT", "SLIP_LIMIT", "UNKNOWN_FLOORS",
    "RobotCampaign", "RobotEpisode", "RobotRecord", "draw", "fall_cause", "walk_episode",
]  # fmt: skip
