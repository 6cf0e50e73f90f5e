"""The MPC in the physics loop: plans from the measured state, references made online.

A robot runs its MPC at the sample rate from what it measures. This is that loop's MPC
side for the simulated robots ([`.replay`][slipwalk.physics.replay],
[`.humanoid`][slipwalk.physics.humanoid]): at the start of every MPC sample the measured CoM
position and velocity (the acceleration is the last plan's: the jerk MPC's own state) and the soles'
measured poses go to a [`Walker`][slipwalk.scenario.closed_loop.Walker]; when a step ends, the swing
foot is taken to have landed where it is measured to be. The plan's first sample becomes the
control-rate references of that sample: the CoM's exact cubic (integrated back from the plan's
predicted end state, as [`.control.com_states`][slipwalk.physics.control.com_states] does for a
finished run), the swing foot's quintic from where its reference is towards the plan's target (as
[`.control.control_trajectory`][slipwalk.physics.control.control_trajectory]; with a swing reach,
a target moved beyond it is cut to it: [`.control.reach`][slipwalk.physics.control.reach]), the stance feet held
where they landed. The arrays of a [`ControlTrajectory`][slipwalk.physics.control.ControlTrajectory]
of the whole run are allocated once and filled one sample at a time.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from ..errors import ParameterError
from ..estimation import Slip, SoleReading
from ..mpc.controller import Plan, WalkingMPC
from ..mpc.gait import Side
from ..mpc.lipm import integrate, zmp
from ..mpc.orientation import nearest_yaw
from ..params import check_positive
from ..scenario.closed_loop import Run, Walker
from ..scenario.files import Scenario
from .control import (
    FEET,
    ControlTrajectory,
    SwingLift,
    SwingParams,
    control_trajectory,
    lifts_again,
    per_sample,
    poly,
    quintic,
    reach,
    swing_durations,
    swing_time,
    weight_shares,
)
from .estimate import OnlineEstimate


class PlanningLoop:
    """The MPC of a simulated walk, planned from measurements one sample at a time.

    Call [`sample`][slipwalk.physics.loop.PlanningLoop.sample] at every control tick ``k r`` (``r =
    rate T``) until [`done`][slipwalk.physics.loop.PlanningLoop.done], read the references of the
    coming ticks from `ref` (and `swing`, `since`, `share`, `swing_duration`), and
    [`finish`][slipwalk.physics.loop.PlanningLoop.finish] for the
    [`Run`][slipwalk.scenario.closed_loop.Run] that was walked. With adaptive step
    timing each sample's plan says when the swing foot lands: the swing foot's quintic aims at
    that time, its lift profile stretches to the new duration (a quintic blend takes the jump
    away by touch-down), and the double support may be skipped.

    Args:
        scenario: what to walk.
        rate: [Hz] the control rate, a whole multiple of 1/T.
        swing: the swing-foot shape.
        mpc: a controller built with the scenario's params (None: a new one).
        solver: the backend of a new controller.
        estimate: the friction estimator the MPC plans with (None: the friction as told).

    Attributes:
        ref: the references, rows ``0 .. k r`` filled (n = K r + 1 rows).
        swing: (n, 2) bool, the foot (right, left) is in swing.
        since: (n, 2) [s] time since its lift-off (0 when not in swing).
        share: (n, 2) [-] its planned share of the weight.
        swing_duration: (n, 2) [s] the swing's duration as planned at that tick, lift-off
            to touch-down (0 when not in swing): ``gait.single_support`` with fixed
            timing, the adapted one's otherwise.
        adapted: (K,) bool, the sample was planned with ``adapt_delta`` (the estimate
            was uncertain).
    """

    def __init__(
        self,
        scenario: Scenario,
        rate: float,
        swing: SwingParams | None = None,
        mpc: WalkingMPC | None = None,
        solver: str = "daqp",
        estimate: OnlineEstimate | None = None,
    ) -> None:
        gait, robot = scenario.params.gait, scenario.params.robot
        belief = estimate.estimator if estimate is not None else None
        self.walker = w = Walker(scenario, mpc, solver=solver, friction=belief)
        self.estimate = estimate
        self.adapted = w.adapted  # (K,) planned with adapt_delta (the walker chooses)
        sp = swing if swing is not None else SwingParams()
        self.apex, self.reach, self.relift = sp.apex, sp.reach, sp.relift
        self.relift_acceleration = sp.relift_acceleration
        self.T = gait.sample_time
        self.r = r = per_sample(rate, self.T)
        self.ds, self.S, self.gait = gait.ds_samples, gait.step_samples, gait
        self.h, self.pendulum = robot.com_height, robot.pendulum_height
        n = scenario.samples * r + 1

        def planar() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
            return np.zeros((n, 3)), np.zeros((n, 3)), np.zeros((n, 3))

        com = np.zeros((n, 3))
        com[:, 2] = self.h
        self.ref = ControlTrajectory(
            t=np.arange(n) * (self.T / r),
            com=com,
            dcom=np.zeros((n, 3)),
            ddcom=np.zeros((n, 3)),
            cop=np.zeros((n, 2)),
            feet={s: planar() for s in FEET},
            phase=np.full(n, "DS", dtype=object),
            side=np.full(n, Side(w.side).label, dtype=object),
            rate=float(rate),
            yaw={s: np.zeros(n) for s in FEET},
            yaw_rate={s: np.zeros(n) for s in FEET},
            yaw_acceleration={s: np.zeros(n) for s in FEET},
            target=np.full((n, 2), np.nan),
        )
        self.swing = np.zeros((n, 2), dtype=bool)
        self.since = np.zeros((n, 2))
        self.share = np.full((n, 2), 0.5)
        self.swing_duration = np.zeros((n, 2))
        stance, other = Side(w.side).label, Side(-w.side).label
        self.pose = {  # (x, y, yaw) where each foot's reference rests on the floor
            stance: np.array([*w.stance, w.yaws[1]]),
            other: np.array([*w.previous, w.yaws[0]]),
        }
        self._swing_state: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None
        self._aim: np.ndarray | None = None  # (3,) the target the swing aimed at last
        self._lift: SwingLift | None = None  # the swing's height, from its lift-off
        self._lift_k = 0  # the sample the swing foot lifted at
        self._start: np.ndarray | None = None  # (6,) the current sample's start state
        self._end = np.zeros(6)  # the LIPM's state at its end, under its plan
        self._j = np.arange(r + 1)
        self._ticks = self._j * (self.T / r)  # [s] each tick's time into the sample
        self._tau = self._ticks - self.T  # [s] and from its end

    @property
    def done(self) -> bool:
        """Whether every sample has been planned."""
        return self.walker.done or (self._start is not None and self.walker.k + 1 >= self.walker.K)

    @property
    def k(self) -> int:
        """The sample planned last (-1 before the first)."""
        return self.walker.k if self._start is not None else -1

    def sample(
        self,
        position: np.ndarray,
        velocity: np.ndarray,
        feet: dict[str, np.ndarray] | None,
    ) -> Plan:
        """Plan the next sample from the measured CoM ``position`` (2,) [m] and
        ``velocity`` (2,) [m/s] and each sole's measured pose ``feet[side]`` (x, y, yaw)
        [m, m, rad] (the landing of a step that just ended; None: it landed on the
        plan); fill its references."""
        w = self.walker
        if self._start is not None:
            end = self._end
            lands = w.lands
            side = Side(-w.side).label  # the swing foot of the step that ends
            landed = None
            if feet is not None and lands:
                landed = np.array(feet[side], dtype=float)
                landed[2] = nearest_yaw(landed[2], w.target()[2])  # onto the plan's yaws
            if lands:
                self.pose[side] = w.target() if landed is None else landed.copy()
                self._swing_state = self._lift = self._aim = None
            w.end(end, landed)
            acceleration = end[[2, 5]]
        else:
            acceleration = np.zeros(2)
        com = np.array(
            [position[0], velocity[0], acceleration[0], position[1], velocity[1], acceleration[1]]
        )
        plan = w.plan(com)
        self._start = com
        self._fill(plan, com)
        return plan

    def finish(self) -> Run:
        """The [`Run`][slipwalk.scenario.closed_loop.Run] walked: every sample planned, the last one
        ended as planned."""
        w = self.walker
        if self._start is not None and w.k < w.K:
            w.end(self._end)
            self._start = None
        return w.run()

    def _fill(self, plan: Plan, start: np.ndarray) -> None:
        """References of the ticks of the sample just planned from ``start`` (6,) (rows
        k r .. (k + 1) r)."""
        w, r, T, ref = self.walker, self.r, self.T, self.ref
        k, phase = w.k, w.phase
        rows = slice(k * r, (k + 1) * r + 1)
        self._end = w.predict(start)
        end = self._end.reshape(2, 3)
        s = integrate(end[None], plan.jerk[None], self._tau[:, None])  # (r + 1, 2, 3)
        ref.com[rows, :2] = s[..., 0]
        ref.dcom[rows, :2] = s[..., 1]
        ref.ddcom[rows, :2] = s[..., 2]
        ref.cop[rows] = zmp(s, self.pendulum)  # the CoP the plan asks (ZMP of its LIPM)
        single = w.single_support and not w.at_rest
        stance, swing = Side(w.side).label, Side(-w.side).label
        ref.phase[rows] = "SS" if single else "DS"
        ref.side[rows] = stance
        into = phase * r + self._j  # control samples into the step
        lead: float | np.ndarray = 0.5  # at rest
        if not w.at_rest:  # (in single support, 1: also when the double support was skipped)
            lead = 1.0 if single else np.clip(into / max(self.ds * r, 1), 0.0, 1.0)
        a, b = FEET.index(stance), FEET.index(swing)
        self.share[rows, a], self.share[rows, b] = lead, 1.0 - lead
        self.swing[rows, a], self.swing[rows, b] = False, single
        ref.target[rows] = np.nan if w.at_rest else w.target()[:2]
        self.since[rows, a] = self.swing_duration[rows, a] = 0.0
        if single and self._lift is None:  # lift-off
            self._lift, self._lift_k = SwingLift(self.apex, r, T, self.relift_acceleration), k
        lifted = k - self._lift_k  # samples in swing so far
        self.since[rows, b] = (lifted * r + self._j) * (T / r) if single else 0.0
        remaining = plan.remaining  # samples to touch-down, this one included
        self.swing_duration[rows, b] = swing_time(self.gait, lifted + remaining) if single else 0.0
        for side in FEET:
            if side == swing and single:
                self._swing(side, rows, self._ticks, remaining, lifted, w.target())
            else:
                self._hold(side, rows)

    def _hold(self, side: str, rows: slice) -> None:
        p, v, a = self.ref.feet[side]
        pose = self.pose[side]
        p[rows, :2], p[rows, 2] = pose[:2], 0.0
        v[rows], a[rows] = 0.0, 0.0
        self.ref.yaw[side][rows] = pose[2]
        self.ref.yaw_rate[side][rows] = 0.0
        self.ref.yaw_acceleration[side][rows] = 0.0

    def _swing(
        self, side: str, rows: slice, tau: np.ndarray, remaining: int, lifted: int,
        target: np.ndarray,
    ) -> None:  # fmt: skip
        """The swing foot's quintic towards ``target`` (x, y, yaw), at rest on landing
        ``remaining`` samples from now; ``lifted`` samples since its lift-off. A target
        moved further from the last one aimed at than the swing can reach
        ([`reach`][slipwalk.physics.control.reach]) is cut to what it can."""
        if self._swing_state is None:  # lift-off: from rest where the foot stands
            self._swing_state = (self.pose[side].copy(), np.zeros(3), np.zeros(3))
        p0, v0, a0 = self._swing_state
        D = remaining * self.T
        # a re-aim the swing cannot reach is cut to what it can: the landing is committed
        aim, target = self._aim, reach(self._aim, target, D, self.reach)
        self._aim = target
        assert self._lift is not None  # set at lift-off
        if lifts_again(aim, target, lifted, lifted + remaining, self.relift):
            # on its way down, the sole would meet the floor short of the moved target
            self._lift.again(lifted, lifted + remaining)
        pp, vv, aa = poly(quintic(p0, v0, a0, target, D), tau)
        self._swing_state = (pp[-1].copy(), vv[-1].copy(), aa[-1].copy())
        z, dz, ddz = self._lift.tick(lifted, lifted + remaining)
        p, v, a = self.ref.feet[side]
        p[rows, :2], v[rows, :2], a[rows, :2] = pp[:, :2], vv[:, :2], aa[:, :2]
        p[rows, 2], v[rows, 2], a[rows, 2] = z, dz, ddz
        self.ref.yaw[side][rows] = pp[:, 2]
        self.ref.yaw_rate[side][rows] = vv[:, 2]
        self.ref.yaw_acceleration[side][rows] = aa[:, 2]


@dataclass
class Pattern:
    """What a simulated robot walks: control-rate references planned in the loop from a
    scenario ([`PlanningLoop`][slipwalk.physics.loop.PlanningLoop]), or those of a run planned
    beforehand, replayed as they are; and the scenario's pushes as forces on the robot.

    Attributes:
        scenario: what is walked.
        ref: the references (filled as the loop plans, when it does).
        swing, since, share, swing_duration: (n, 2) per foot (right, left): in swing, [s]
            since its lift-off, [-] planned share of the weight, [s] the swing's planned
            duration (0 when not in swing).
        push: (n, 2) [N] the horizontal force of the scenario's pushes at each tick:
            ``mass dv / push_duration`` over the ``push_duration`` that ends at each
            push's time (from 0 for a push at 0).
        loop: the planning loop, None when a finished run is replayed.
        estimate: the friction estimator of the walk (``[friction] estimate =
            "online"``, planned in the loop), else None.
        told: side -> (n,) [-] the friction the MPC plans with under each sole's
            reference at each tick (filled by [`tell`][slipwalk.physics.loop.Pattern.tell]):
            what a whole-body controller's cones are given.
    """

    scenario: Scenario
    ref: ControlTrajectory
    swing: np.ndarray
    since: np.ndarray
    share: np.ndarray
    push: np.ndarray
    loop: PlanningLoop | None
    swing_duration: np.ndarray  # (n, 2) [s], see above
    planned: Run | None = None
    estimate: OnlineEstimate | None = None
    told: dict[str, np.ndarray] = field(default_factory=dict)

    def __post_init__(self) -> None:
        self.told = {s: np.zeros(self.ref.n) for s in FEET}

    @classmethod
    def of(
        cls,
        source: Scenario | Run,
        rate: float,
        swing: SwingParams | None,
        mass: float,
        push_duration: float,
        solver: str = "daqp",
    ) -> Pattern:
        """The pattern of a scenario (planned in the loop) or of a run (replayed)."""
        planned: Run | None = None
        estimate: OnlineEstimate | None = None
        if isinstance(source, Run):
            scenario, loop, planned = source.scenario, None, source
            ref = control_trajectory(source, rate, swing)
            share, swinging, since = weight_shares(ref, source)
            durations = swing_durations(ref, source)
        elif isinstance(source, Scenario):
            scenario = source
            if scenario.estimation.online:
                r = per_sample(rate, scenario.params.gait.sample_time)
                estimate = OnlineEstimate(scenario, scenario.samples * r + 1, mass)
            loop = PlanningLoop(source, rate, swing, solver=solver, estimate=estimate)
            ref, share, swinging, since = loop.ref, loop.share, loop.swing, loop.since
            durations = loop.swing_duration
        else:
            raise ParameterError("source", source, "a Scenario (planned in the loop) or a Run")
        dt = 1.0 / rate
        push = np.zeros((ref.n, 2))
        ticks = max(round(check_positive("push_duration", push_duration) / dt), 1)
        for p in scenario.pushes:
            # the impulse ends at its time: the state measured there holds it, as the LIPM's
            # closed loop plans that sample from the pushed state (one started at it reached
            # the plan a sample late, after a touch-down or a lift-off the LIPM had moved)
            i = max(round(p.t / dt) - ticks, 0)
            push[i : i + ticks] += mass * np.asarray(p.dv) / (ticks * dt)
        return cls(scenario, ref, swinging, since, share, push, loop, durations, planned, estimate)

    def replans(self, i: int) -> bool:
        """Whether tick ``i`` starts an MPC sample to be planned from the measurements."""
        return self.loop is not None and i % self.loop.r == 0 and not self.loop.done

    def plan(
        self, position: np.ndarray, velocity: np.ndarray, feet: dict[str, np.ndarray] | None
    ) -> None:
        """Plan the sample that starts now
        ([`PlanningLoop.sample`][slipwalk.physics.loop.PlanningLoop.sample])."""
        assert self.loop is not None
        self.loop.sample(position, velocity, feet)

    def observe(self, i: int, soles: Mapping[str, SoleReading]) -> list[Slip]:
        """Tick ``i``'s readings of the soles (``"right"``, ``"left"``: the measured
        force, horizontal velocity and position, whether the sole is meant to stand) to
        the friction estimator; the slips it detected now (none when not estimating)."""
        if self.estimate is None:
            return []
        return self.estimate.observe(i, float(self.ref.t[i]), soles)

    def cone(self, centre: np.ndarray, i: int) -> float:
        """[-] the friction a controller's cone assumes for a sole at ``centre`` (2,) [m]
        at tick ``i``: the estimate there (inf when not estimating: the controller keeps
        its own cone)."""
        if self.estimate is None:
            return float("inf")
        return self.estimate.cone(centre, float(self.ref.t[i]))

    def tell(self, i: int) -> None:
        """``told[side][i]``: the friction the MPC plans with under each sole's reference
        at tick ``i``: the estimate there when estimating, else the schedule and the
        patches; a friction-blind scenario's schedule's first value everywhere."""
        sc = self.scenario
        t = float(self.ref.t[i])
        for s in FEET:
            centre = self.ref.feet[s][0][i, :2]
            if not sc.params.friction_constraints:
                self.told[s][i] = float(sc.friction.mu[0])
            elif self.estimate is not None:
                self.told[s][i] = self.cone(centre, i)
            else:
                self.told[s][i] = sc.told(centre, sc.params.robot.half_foot, t)

    def run(self) -> Run:
        """The run walked (the loop's, or the one replayed)."""
        if self.loop is not None:
            return self.loop.finish()
        assert self.planned is not None
        return self.planned


__all__ = ["Pattern", "PlanningLoop"]
