"""What a scenario asks beyond what its gait allows, said before a robot walks it
([`before_walking`][slipwalk.scenario.limits.before_walking]): pushes beyond the capture
bound of the state they meet, plans the MPC cannot keep feasible even on the LIPM, a
humanoid's plan whose steps leave no lateral margin, and a humanoid's gait or command
beyond what it is tested to walk ([`slipwalk.scenario.ranges`][slipwalk.scenario.ranges]).

A push's bound is the largest velocity change any controller with the scenario's gait
(its fixed step timing and reach) survives on the LIPM from the state the push finds
([`slipwalk.mpc.capture`][slipwalk.mpc.capture]), taken in the robot's heading frame at the
push: sagittal and lateral are independent on the LIPM, so a push is survivable only if
both its components are. The state is that of the scenario's own LIPM closed loop walked
up to the push (earlier pushes applied; the friction as told, no estimator). A plan's
feasibility is that of the same closed loop over the whole run
([`degraded_plans`][slipwalk.scenario.limits.degraded_plans]): a sample degraded there is
degraded on any robot.
"""

from __future__ import annotations

import bisect
import dataclasses
import math
import warnings
from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError, SlipwalkWarning
from ..mpc import capture
from .closed_loop import Run, Walker, simulate
from .definition import Push, Scenario
from .ranges import untested, untested_keys


def _lipm(scenario: Scenario) -> Run:
    """The LIPM closed loop of ``scenario`` (or a variant), its warnings (a schedule past
    the end, the memory) left to the walk these checks precede: said once, by that walk."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SlipwalkWarning)
        return simulate(scenario)


def heading_at(run: Run, k: int) -> float:
    """[rad] the robot's heading at the start of sample ``k`` of ``run``."""
    return float(run.scenario.start.yaw) if k == 0 else float(run["heading"][k - 1])


def push_bound(run: Run, k: int, axis: int, sign: int, leg: bool = True) -> tuple[float, bool]:
    """[m/s] the largest velocity change along ``axis`` (0 sagittal, 1 lateral, in the
    heading frame) and ``sign`` (+1, -1) that any controller with the gait's step timing
    (fixed; with ``step_timing = "adaptive"`` any the gait's window allows) and reach, and
    the robot's leg (``robot.swing_speed``; ``leg`` False: feet that land anywhere in
    reach) survives from the state of ``run`` at the start of sample ``k``
    ([`capture.largest_push`][slipwalk.mpc.capture.largest_push], positions in that frame),
    and whether the swing foot's landing was committed then: when sample ``k``'s plan lands
    it at the sample's end (``run`` holds sample ``k``), the swing foot, that close to the
    floor, cannot reach where a new plan moves it (G1 covered 110 of 180 mm): it is taken
    to land where the plan put it. The swing foot in the air is where its reference puts
    it (`swing_at`)."""
    params = run.scenario.params
    g, T = params.gait, params.gait.sample_time
    h = heading_at(run, k)
    c, s = math.cos(h), math.sin(h)

    def along(x: float, y: float) -> float:
        return c * x + s * y if axis == 0 else -s * x + c * y

    if k == 0:
        com, vel = along(run.scenario.start.x, run.scenario.start.y), 0.0
    else:
        com = along(run["com_x"][k - 1], run["com_y"][k - 1])
        vel = along(run["com_vx"][k - 1], run["com_vy"][k - 1])
    feet = run.footsteps
    j = int(np.searchsorted(feet["t_land"], k * T + 1e-9, side="right")) - 1  # the stance
    stance = along(feet["x"][j], feet["y"][j])
    prev = run.initial_previous if j == 0 else (feet["x"][j - 1], feet["y"][j - 1])
    phase = k - round(float(feet["t_land"][j]) / T)  # samples into the step
    committed = k < run.n and j + 1 < len(feet["t_land"]) and round(run["t_land"][k] / T) == k + 1
    landing = along(feet["x"][j + 1], feet["y"][j + 1]) if committed else None
    v = params.robot.swing_speed if leg else None
    at = swing_at(run, k) if v is not None else None
    state = capture.PushState(
        axis, sign, float(com), float(vel), float(stance), along(float(prev[0]), float(prev[1])),
        phase, 1 if feet["side"][j] == "left" else -1, landing,
        None if at is None else along(*at),
    )  # fmt: skip
    if params.step_timing == "adaptive":  # its steps may be as short, or long, as allowed
        return capture.best_push(state, g, params.robot, v), committed
    ss = None if phase < g.step_samples else g.ss_samples
    return capture.largest_push(state, g, params.robot, single_support=ss, swing_speed=v), committed


def swing_at(run: Run, k: int) -> tuple[float, float] | None:
    """(x, y) [m] the swing foot's reference at the start of sample ``k`` of ``run`` (None:
    both feet on the floor until then): from its lift-off foothold towards
    the landing sample ``k - 1`` planned, along the rest-to-rest quintic ``10 u³ - 15 u⁴ + 6 u⁵`` of the
    swing's time ``u`` (slipwalk.physics.control's swing, while its target holds; a target
    re-planned moves the real reference from where it is)."""
    T = run.scenario.params.gait.sample_time
    feet = run.footsteps
    j = int(np.searchsorted(feet["t_land"], k * T + 1e-9, side="right")) - 1
    k0 = round(float(feet["t_land"][j]) / T)
    single = np.flatnonzero(np.asarray(run["phase"][k0 : k + 1]) == "SS")
    if k >= run.n or not single.size:
        return None  # double support
    lift = k0 + int(single[0])  # the swing's first sample
    i = max(k - 1, lift)  # the last plan before the push (at lift-off: u = 0 anyway)
    land = round(float(run["t_land"][i]) / T)
    u = (k - lift) / max(land - lift, 1)
    q = u**3 * (10 - 15 * u + 6 * u * u)
    x0, y0 = run.initial_previous if j == 0 else (feet["x"][j - 1], feet["y"][j - 1])
    x1, y1 = float(run["target_x"][i]), float(run["target_y"][i])
    return float(x0 + q * (x1 - x0)), float(y0 + q * (y1 - y0))


def walked_until(scenario: Scenario, k: int) -> Run:
    """The scenario's LIPM closed loop over its first ``k`` samples (its pushes before
    sample ``k`` applied, the friction as told); its warnings, as ``_lipm``'s, are left
    to the walk."""
    T = scenario.params.gait.sample_time
    pushes = {round(p.t / T): np.array(p.dv) for p in scenario.pushes}
    com = np.zeros(6)
    com[0], com[3] = scenario.start.x, scenario.start.y
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SlipwalkWarning)
        walker = Walker(scenario)
        while walker.k < k and not walker.done:
            if walker.k in pushes:
                com[[1, 4]] += pushes[walker.k]
            walker.plan(com)
            com = walker.predict(com)
            walker.end(com)
        return walker.run()


@dataclass(frozen=True)
class PushSize:
    """One push against its bound.

    Attributes:
        index: the push's index in the scenario (``push[index]``).
        push: the scenario's push.
        sagittal, lateral: [m/s] its components in the heading frame at the push.
        bounds: [m/s] (sagittal, lateral) the capture bounds along its components' signs.
        committed: the swing foot's landing was committed when it came (see
            [`push_bound`][slipwalk.scenario.limits.push_bound]).
        free: [m/s] (sagittal, lateral) the bounds for feet that land anywhere in reach
            (the point mass's; ``bounds`` itself when the robot's leg has no limit).
        fraction: [-] the larger of component over bound (above 1: the LIPM with this
            gait and leg cannot recover from it).
    """

    index: int
    push: Push
    sagittal: float
    lateral: float
    bounds: tuple[float, float]
    committed: bool = False
    free: tuple[float, float] | None = None

    def leg_bound(self, axis: int) -> bool:
        """Whether the leg's swing speed, not reach, lowers the bound on ``axis``."""
        return self.free is not None and self.bounds[axis] < self.free[axis] - 1e-12

    @property
    def parts(self) -> tuple[float, float]:
        """[-] (sagittal, lateral): each component over its bound."""
        return tuple(  # type: ignore[return-value]
            abs(v) / b if b > 0 else (math.inf if v else 0.0)
            for v, b in zip((self.sagittal, self.lateral), self.bounds, strict=True)
        )

    @property
    def fraction(self) -> float:
        return float(max(self.parts))


def push_sizes(scenario: Scenario) -> list[PushSize]:
    """Every push of ``scenario``, in time order, against the capture bound of the state
    it meets (the walk with the pushes before it)."""
    T = scenario.params.gait.sample_time
    order = sorted(range(len(scenario.pushes)), key=lambda i: scenario.pushes[i].t)
    out = []
    for i in order:
        p = scenario.pushes[i]
        k = round(p.t / T)
        before = tuple(q for q in scenario.pushes if q.t < p.t - T / 2)
        run = walked_until(dataclasses.replace(scenario, pushes=before), k + 1)
        h = heading_at(run, k)
        c, s = math.cos(h), math.sin(h)
        v = (c * p.dv[0] + s * p.dv[1], -s * p.dv[0] + c * p.dv[1])
        bounds = [push_bound(run, k, axis, 1 if v[axis] >= 0 else -1) for axis in (0, 1)]
        committed = any(c for (_, c), x in zip(bounds, v, strict=True) if x)
        free = None
        if scenario.params.robot.swing_speed is not None:
            sides = [1 if v[axis] >= 0 else -1 for axis in (0, 1)]
            f0, f1 = (push_bound(run, k, axis, sides[axis], leg=False)[0] for axis in (0, 1))
            free = (f0, f1)
        out.append(PushSize(i, p, v[0], v[1], (bounds[0][0], bounds[1][0]), committed, free))
    return out


def beyond_bound(scenario: Scenario) -> list[str]:
    """One line for every push of ``scenario`` beyond the capture bound of the state it
    meets (the LIPM with its gait cannot recover from it), naming the push; empty if none."""
    return list(_beyond(scenario).values())


def _beyond(scenario: Scenario) -> dict[int, str]:
    """`beyond_bound`'s lines by push index."""
    out = {}
    m = scenario.params.robot.mass
    who = scenario.params.robot.model or "the robot"
    fixed = scenario.footsteps and scenario.params.footstep_plan.mode == "fixed"
    for size in push_sizes(scenario):
        if size.fraction <= 1.0:
            continue
        axis = 0 if size.parts[0] >= size.parts[1] else 1
        part = (size.sagittal, size.lateral)[axis]
        why = " (its swing foot lands where planned at the sample's end)" if size.committed else ""
        if size.leg_bound(axis) and size.free is not None:
            why += (
                f" with its swing feet at most {scenario.params.robot.swing_speed:g} m/s "
                f"({size.free[axis] * m:.4g} N s for feet that land anywhere in reach)"
            )
        free = " (a bound for free footsteps: this plan's are fixed, so it is lower still)"
        leg = " and leg speed" if size.leg_bound(axis) else ""
        timing = (
            "any step timing its window allows (min/max_single_support) and its reach"
            if scenario.params.step_timing == "adaptive"
            else "this gait's step timing and reach"
        )
        out[size.index] = (
            f"push[{size.index}] at t = {size.push.t:g} s is beyond {who}'s capture bound from "
            f"the state it meets: {abs(part) * m:.4g} N s {('sagittal', 'lateral')[axis]} (in "
            f"its heading frame) against {size.bounds[axis] * m:.4g} N s{why}"
            f"{free if fixed else ''}: the LIPM with {timing}{leg} cannot recover from it, "
            f"a robot only by what the LIPM leaves out ({abs(part):.3g} against "
            f"{size.bounds[axis]:.3g} m/s of CoM velocity at robot.mass {m:g} kg)"
        )
    return out


WIDTH_TOLERANCE = 2e-3  # [m] a step this close to max_step_width uses all of it


def no_width_margin(scenario: Scenario, run: Run | None = None) -> str:
    """A humanoid's: one line if the plan's own steps use the whole ``gait.max_step_width``,
    leaving no room for the robot's tracking errors (a few mm of DCM at every step: G1 fell
    on every such gait of issue 24's grid, and on no other the LIPM walks); "" if not, or
    without a robot. The plan's own steps are those of the LIPM closed loop without the
    pushes: ``run``, the scenario's, when it has none (else walked here)."""
    if not scenario.params.robot.model:
        return ""
    if run is None or scenario.pushes:
        run = _lipm(dataclasses.replace(scenario, pushes=()))
    g, fs = scenario.params.gait, run.footsteps
    for j in range(1, len(fs["x"])):
        yaw = float(fs["yaw"][j - 1])
        dx, dy = fs["x"][j] - fs["x"][j - 1], fs["y"][j] - fs["y"][j - 1]
        across = abs(-math.sin(yaw) * dx + math.cos(yaw) * dy)
        if across >= g.max_step_width - WIDTH_TOLERANCE:
            return (
                f"gait.max_step_width = {g.max_step_width:g} m: the plan's own step "
                f"{fs['index'][j]} (landing at {fs['t_land'][j]:g} s) is {across:.3f} m wide, "
                "no margin left for the robot's tracking errors; a larger max_step_width or a "
                "longer double_support leaves some"
            )
    return ""


@dataclass(frozen=True)
class Checks:
    """What a robot walking a scenario cannot be given, each line naming the key ("": none).

    Attributes:
        beyond: one line per push beyond its capture bound (`beyond_bound`).
        degraded: the plan degrades on the LIPM alone (`degraded_plans`).
        width: a humanoid's plan without lateral margin (`no_width_margin`; "" when the plan
            degrades: that is said first).
        untested: a humanoid's gait or command beyond what it is tested to walk
            ([`untested`][slipwalk.scenario.ranges.untested]; "" when the plan degrades and
            ``degraded`` says so: it then ends with those keys and their tested ranges).
    """

    beyond: tuple[str, ...]
    degraded: str
    width: str
    untested: str

    @property
    def lines(self) -> list[str]:
        return [line for line in (self.untested, *self.beyond, self.degraded, self.width) if line]


def checks(scenario: Scenario, run: Run | None = None) -> Checks:
    """The [`Checks`][slipwalk.scenario.limits.Checks] of ``scenario``, ``run`` its LIPM
    closed loop (None: simulated here)."""
    run = _lipm(scenario) if run is None else run
    beyond = _beyond(scenario)
    # a plan that first degrades after a push beyond its bound would name that push again
    degraded = "" if _told(scenario, run, beyond) else degraded_plans(scenario, run)
    if not run.degraded and _unknown_floor(scenario):
        # a floor the MPC is not told: could it walk the plan if it were?
        known = floor_told(scenario)
        degraded = degraded_plans(known, _lipm(known), floor=_ground_keys(scenario))
    # an estimated floor too: the width is the gait's, whatever the floor
    width = "" if run.degraded else no_width_margin(scenario, run)
    if not degraded:  # walkable, or its push said instead: the untested keys in their line
        return Checks(tuple(beyond.values()), degraded, width, untested(scenario))
    # a plan that degrades is said with its keys, ended with those beyond the robot's
    # tested ranges and their values (the line of what to change): "it may fall" would
    # say it twice
    keys = untested_keys(scenario)
    return Checks(tuple(beyond.values()), f"{degraded}; {keys}" if keys else degraded, width, "")


def _told(scenario: Scenario, run: Run, beyond: dict[int, str]) -> list[int]:
    """The pushes beyond their bound (``beyond``: `_beyond`) that came before ``run``'s
    first degraded sample."""
    if not run.degraded:
        return []
    return sorted(set(_pushes_before(scenario, run.degraded[0][0])) & beyond.keys())


def degraded_why(scenario: Scenario, run: Run) -> str:
    """Why ``run`` (``scenario``'s LIPM closed loop, with degraded plans) degrades, in one
    line: a push beyond its bound before the first degraded sample
    ([`beyond_bound`][slipwalk.scenario.limits.beyond_bound]'s line), else
    [`degraded_cause`][slipwalk.scenario.limits.degraded_cause]."""
    beyond = _beyond(scenario)
    told = _told(scenario, run, beyond)
    return beyond[told[0]] if told else degraded_cause(scenario, run)


def _unknown_floor(scenario: Scenario) -> bool:
    return scenario.ground is not None or bool(scenario.ground_patches)


def _ground_keys(scenario: Scenario) -> str:
    """The keys an unknown floor is written with in ``scenario``'s file."""
    keys = ["friction.ground"] * (scenario.ground is not None)
    keys += ["friction.ground_patch"] * bool(scenario.ground_patches)
    return " and ".join(keys) or "friction.ground"


def floor_told(scenario: Scenario) -> Scenario:
    """``scenario`` with the MPC told the floor the robot walks (``friction.ground`` and the
    ground patches), nothing to estimate: the best an estimator can tell it."""
    return dataclasses.replace(
        scenario, friction=scenario.real_ground, ground=None, terrain=scenario.real_terrain,
        ground_patches=(), estimation=dataclasses.replace(scenario.estimation, mode="off"),
    )  # fmt: skip


def before_walking(scenario: Scenario) -> list[str]:
    """What a robot walking ``scenario`` cannot be given, one line each naming the key
    (empty: nothing to say): a humanoid's gait or command beyond what it is tested to walk,
    pushes beyond their bound, a plan that degrades on the LIPM alone, a humanoid's plan
    without lateral margin."""
    return checks(scenario).lines


# which keys decide each block of the MPC's constraint rows (what a degraded plan violates)
KEYS = {
    "zmp": "gait.single_support, gait.double_support{drive} (the ZMP leaves the sole)",
    "friction": "friction.schedule (the floor) against the command and weights.delta",
    "step": "gait.max_step_length, gait.min_step_width, gait.max_step_width (the reach)",
    "terminal": "mpc.terminal_constraint",
}


def _drive(scenario: Scenario) -> str:
    """What, beside the gait, asks the plan to move: " and the footstep plan", " and the
    command", or "" for a robot commanded to stand."""
    if scenario.footsteps:
        return " and the footstep plan"
    c = scenario.command
    moves = any(v != 0.0 for v in (*c.vx, *c.vy, *c.wz))  # type: ignore[misc]
    return " and the command" if moves else ""


def _holds(run: Run) -> bool:
    """A variant's LIPM walk holds: no degraded plan and its CoM kept over its feet (a walk
    without friction rows can plan every sample optimally and run away: `Run.lost`)."""
    return not run.degraded and run.lost is None


def _pushes_before(scenario: Scenario, t: float) -> list[int]:
    """The indices of the pushes whose recovery step ``t`` [s] falls in (a push at most one
    step before it)."""
    step = scenario.params.gait.step_duration
    return [i for i, q in enumerate(scenario.pushes) if q.t - 1e-9 <= t <= q.t + step]


def _worst(run: Run) -> dict[str, float]:
    """The largest violation per block of rows ("zmp", "friction", ...) over ``run``'s
    degraded plans."""
    worst: dict[str, float] = {}
    for _, violations in run.degraded:
        for v in violations:
            block = v.constraint.split("_")[0]
            worst[block] = max(worst.get(block, 0.0), v.amount)
    return worst


def degraded_plans(scenario: Scenario, run: Run | None = None, floor: str = "") -> str:
    """One line if the scenario's LIPM closed loop (``run``, None: simulated here) has
    degraded samples (the MPC's hard rows cannot all hold even without a robot: no robot
    walks it as planned), naming the rows that bind and the keys that decide them; ""
    if none. ``floor``: the key of the real floor ``scenario`` was told
    ([`floor_told`][slipwalk.scenario.limits.floor_told]; "": its own schedule)."""
    run = _lipm(scenario) if run is None else run
    if not run.degraded:
        return ""
    worst = _worst(run)
    rows = sorted(worst, key=lambda b: -worst[b])
    first = run.degraded[0][0]
    after = _pushes_before(scenario, first)
    pushed = f", after push[{after[0]}] at {scenario.pushes[after[0]].t:g} s" if after else ""
    head = (
        f"the MPC's plan degrades on the LIPM alone{' even told the floor it walks' if floor else ''} "
        f"({len(run.degraded)} of {run.n} samples "
        f"from {first:g} s{pushed}: the {', '.join(rows)} rows cannot all hold)"
    )
    return f"{head}: {degraded_cause(scenario, run, floor)}"


def degraded_cause(scenario: Scenario, run: Run, floor: str = "") -> str:
    """Why the degraded plans of ``run`` (``scenario``'s LIPM closed loop) cannot hold: the
    keys that decide their rows, found by the variant that holds (the end of
    [`degraded_plans`][slipwalk.scenario.limits.degraded_plans]' line)."""
    worst = _worst(run)
    rows = sorted(worst, key=lambda b: -worst[b])
    first = run.degraded[0][0]
    T = scenario.params.gait.sample_time
    after = _pushes_before(scenario, first)
    p = scenario.params
    g = p.gait
    if "zmp" in worst and p.robot.zmp_margin > 0:
        whole = dataclasses.replace(p.robot, zmp_margin=0.0)
        if _holds(_lipm(dataclasses.replace(scenario, params=dataclasses.replace(p, robot=whole)))):
            lo, hi = p.robot.zmp_bounds
            box = " x ".join(f"{b - a:.3g}" for a, b in zip(lo, hi, strict=True))
            return (
                f"robot.zmp_margin = {p.robot.zmp_margin:g} m leaves the ZMP a box of "
                f"{box} m of the sole: with zmp_margin 0 the plan holds"
            )
    if "zmp" in worst and g.double_support_zmp == "midpoint":
        # the midpoint box can be too far from both feet to shift the weight in a short
        # double support (a narrow sole): the previous foot's box can
        other = dataclasses.replace(g, double_support_zmp="previous-foot")
        if _holds(_lipm(dataclasses.replace(scenario, params=dataclasses.replace(p, gait=other)))):
            return (
                f'gait.double_support_zmp = "midpoint" cannot shift the weight in a '
                f"double support of {g.double_support:g} s ({g.ds_samples} samples) on this sole: "
                '"previous-foot" or a longer gait.double_support holds'
            )
    # the softened re-solve spreads a friction shortfall over every row: without the
    # friction rows the plan holds if the floor is what it cannot walk on
    blind = dataclasses.replace(scenario, params=dataclasses.replace(p, friction_constraints=False))
    if p.friction_constraints and _holds(_lipm(blind)):
        # the least friction under the first degraded plan's horizon (a drop it previews);
        # row k ends at t = (k + 1) T and holds what that sample was told at its end
        k = min(max(round(first / T) - 1, 0), run.n - 1)
        ahead = np.asarray(run["mu_av"][k : k + g.horizon], dtype=float)
        j = int(np.argmin(ahead))
        mu, end = float(ahead[j]), (k + j + 1) * T
        told = scenario.friction.at(end)
        # said from where the schedule (as the file writes it) has that friction
        times = scenario.friction.times
        when = (
            f"from {times[bisect.bisect_right(times, end + 1e-9) - 1]:g} s"
            if math.isclose(mu, told)
            else f"at {end:g} s"
        )
        key = (
            f"{floor or 'friction.schedule'} ("
            if math.isclose(mu, told)
            else f"the real floor ({_ground_keys(scenario)}, as the estimator read it: "
        )
        drive = _drive(scenario)
        what = (
            "the push's recovery needs" if after
            else f"this gait's sway{drive} need" if drive else "this gait's sway alone needs"
        )  # fmt: skip
        planned = (
            f", planned at robot.friction_margin {p.planned_friction:g} of it"
            if p.planned_friction < 1
            else ""
        )
        return (
            f"without the friction rows it holds: {key}mu {mu:.3g} {when}{planned}) is "
            f"below what {what}"
        )
    fixed = bool(scenario.footsteps) and p.footstep_plan.mode == "fixed"
    if fixed:
        # every step lands where the plan says: a recovery cannot move one
        track = dataclasses.replace(p.footstep_plan, mode="track")
        tracked = dataclasses.replace(p, footstep_plan=track)
        if _holds(_lipm(dataclasses.replace(scenario, params=tracked))):
            who = "the push's recovery" if after else "the plan"
            return (
                f'footstep_plan.mode = "fixed" lands every step where the plan says, '
                f'which {who} cannot keep to: "track" holds'
            )
    if after:  # the gait holds without the push: the push is what it cannot recover from
        i = after[0]
        calm = tuple(q for j, q in enumerate(scenario.pushes) if j != i)
        if _holds(_lipm(dataclasses.replace(scenario, pushes=calm))):
            size = next(s for s in push_sizes(scenario) if s.index == i)
            return (
                f"without push[{i}] it holds: push[{i}] is {size.fraction:.2f} of "
                "the capture bound from the state it meets, more than this gait's plan "
                "recovers from (its ZMP moves by jerk within the sole, where the bound lets "
                f"it jump): a smaller push[{i}]{'' if fixed else ', or a gait with more reach'}"
            )
    if p.velocity_tracking == "sample" and any(v != 0.0 for v in scenario.command.vy):
        # every sample's lateral velocity asked against the sway between the feet
        stride = dataclasses.replace(p, velocity_tracking="stride")
        if _holds(_lipm(dataclasses.replace(scenario, params=stride))):
            return (
                'mpc.velocity_tracking = "sample" asks the sideways command of every sample, '
                'against the sway from foot to foot: "stride" (its mean over two steps) holds'
            )
    if not fixed:  # the reach: could longer or wider steps take the feet where needed?
        for key in ("max_step_length", "max_step_width"):
            value = getattr(g, key)
            try:
                longer = dataclasses.replace(g, **{key: 2 * value})
            except ParameterError:
                continue
            if _holds(
                _lipm(dataclasses.replace(scenario, params=dataclasses.replace(p, gait=longer)))
            ):
                who = "the push's recovery" if after else f"the gait{_drive(scenario)}"
                need = "need" if " and " in who else "needs"
                return (
                    f"gait.{key} = {value:g} m cannot take the feet where {who} {need} them: "
                    f"with {2 * value:g} m the plan holds (a slower command, or steps the "
                    "robot's legs can take)"
                )
    keys = (KEYS.get(b, b).format(drive=_drive(scenario)) for b in rows)
    return "; ".join(keys) + " ask more than they allow"


__all__ = [
    "KEYS", "WIDTH_TOLERANCE", "Checks", "PushSize",
    "before_walking", "checks", "beyond_bound", "degraded_cause", "degraded_plans", "degraded_why",
    "floor_told", "heading_at", "no_width_margin", "push_bound", "push_sizes", "swing_at",
    "walked_until",
]  # fmt: skip
