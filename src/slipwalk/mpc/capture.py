"""The largest push any controller could survive: N-step capturability on the LIPM.

Koolen et al. 2012 ("Capturability-based analysis and control of legged locomotion,
part 1") bound what any controller of the linear inverted pendulum can do with given
step timing and reach. Their argument, for the gait of slipwalk (per axis, fixed step
times, a ZMP box around each foot, a box of reach between consecutive feet):

* The divergent component (capture point) ``xi = c + c'/omega`` obeys
  ``xi' = omega (xi - p)`` for the ZMP ``p``: with ``p`` constant over ``tau``,
  ``xi(tau) = p + (xi(0) - p) exp(omega tau)``. The convergent part needs no control.
* The state is *captured* (the robot can stop) once ``xi`` lies in the current support:
  put the ZMP on ``xi`` and it stays.
* Work in coordinates along the push (``z = sign * y`` for a push of sign ``sign``).
  ``xi`` at any later time is increasing in ``xi(0)`` and decreasing in every ZMP and
  foot position, so the best any controller can do against a push is: the ZMP on the
  support's front edge ``E`` at every instant, every foot as far along the push as its
  reach allows. Only which edge is available when is left, and the gait fixes that.
* Backward recursion over the intervals ``j`` (edge ``E_j``, duration ``tau_j``) of the
  remaining step and the next ``N`` steps: the largest capturable ``xi`` at the start of
  interval ``j`` is ``X_j = E_j + max(0, X_{j+1} - E_j) exp(-omega tau_j)`` with
  ``X = E`` on the last foot (standing). For one point-foot-free step pattern with no
  double support this is Koolen's ``d_N = r + (d_{N-1} + l - r) exp(-omega dt)``, whose
  limit is ``d_inf = r + l b / (1 - b)``, ``b = exp(-omega dt)``.
* The push changes the velocity by ``dv`` and so ``xi`` by ``dv / omega``: the largest
  survivable push is ``dv_max = omega (X_1 - xi_0)`` (0 if the state was not capturable).

Step timing: the bound is that of one timing, the gait's (``single_support``) by default;
``single_support = gait.min_ss_samples`` gives the bound for the shortest step adaptive
timing allows (the current step landing as soon as its single support may, every later
one as short), which is larger for feet that land anywhere in reach: a foot that lands
sooner moves the support's edge sooner.

Swing speed: the argument above lets the swing foot land anywhere in reach at the next
sample, the paper's point mass. A leg whose swing foot moves at most ``swing_speed`` ``v``
[m/s] on average (per axis: no slower than along the push) lands the current swing at
most ``v`` times the time left from where it is (``PushState.swing``; in double support
from the foot it lifts, ``previous``), and every later foot at most ``v`` times its single
support from the foot it lifts, always also within reach. Feet farther along the push are
still better, so the recursion is unchanged, on these feet: an upper bound of what any
controller with that leg speed does. A speed-limited foot goes farther in a longer step,
so for adaptive timing [`best_push`][slipwalk.mpc.capture.best_push] takes the best of
every timing in the gait's window ([`timings`][slipwalk.mpc.capture.timings]): the current
step's single support, and the later steps' single and double supports.

Double support: the ZMP may be anywhere in the hull of both feet (a superset of both of
slipwalk's double-support modes), so the bound holds for either. Friction is ignored
and the ZMP is bounded at every instant (the MPC bounds it at the samples only): both
make it an upper bound of what the friction-aware MPC can reach, never a lower one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError
from ..params import GaitParams, RobotParams

STEPS = 12  # [-] steps ahead: the bound converges by exp(-omega * step) per step (< 1e-10)


@dataclass(frozen=True)
class PushState:
    """Where the push finds the robot, on one axis.

    ``axis`` 0 (x, sagittal) or 1 (y, lateral); ``sign`` +1 or -1, the push's direction
    on that axis; ``phase`` the sample of the step the push hits (0 = the first
    double-support sample of ``stance``); ``side`` +1 if ``stance`` is the left foot;
    ``landing`` the swing foot's landing on the axis when it is committed (a robot that
    re-plans at the samples sees a push in the step's last sample only once that foot
    has landed where the plan put it), None: wherever its reach allows; ``swing`` the
    swing foot's position on the axis at the push while it is in the air (single support),
    None: on the floor (double support: it lifts from ``previous``) or unknown (its landing
    then limited by reach alone).
    """

    axis: int
    sign: int
    com: float  # [m] CoM position on the axis, before the push
    velocity: float  # [m/s] CoM velocity on the axis, before the push
    stance: float  # [m] stance foot centre on the axis
    previous: float  # [m] previous stance foot centre on the axis
    phase: int  # [samples]
    side: int  # +1 left, -1 right
    landing: float | None = None  # [m] the swing foot's committed landing on the axis
    swing: float | None = None  # [m] the swing foot's position on the axis, in the air

    def __post_init__(self) -> None:
        if self.axis not in (0, 1):
            raise ParameterError("axis", self.axis, "0 (x) or 1 (y)")
        if self.sign not in (1, -1):
            raise ParameterError("sign", self.sign, "+1 or -1")
        if self.side not in (1, -1):
            raise ParameterError("side", self.side, "+1 (left) or -1 (right)")


def intervals(
    state: PushState,
    gait: GaitParams,
    robot: RobotParams,
    steps: int = STEPS,
    single_support: int | None = None,
    swing_speed: float | None = None,
    first: int | None = None,
    double_support: int | None = None,
    first_double: int | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """The support intervals from the push on, as the best controller uses them.

    Args:
        state: where the push finds the robot.
        gait: step timing and reach. robot: the foot's size.
        steps: how many steps after the current one.
        single_support: [samples] the single support of every step (the current one
            lands once it has lasted that long, or after the current sample if it has
            already); None: the gait's, and ``state.phase`` must be a sample of its step.
        swing_speed: [m/s] the swing foot's mean speed at most (see the module); None:
            no limit, every foot anywhere in reach.
        first: [samples] the current step's single support instead (None: as the others).
        double_support: [samples] every later step's double support (None: the gait's).
        first_double: [samples] the current step's double support (None: the gait's): a
            push in it ends it then, or now if it has lasted that long (the foot lifts).

    Returns:
        ``(E, tau)``: the front edge (K,) [m, along the push] of the support in each
        interval and its duration (K,) [s]; the last entry is the last foot, tau = inf.

    Raises:
        ParameterError: ``state.phase`` is not a sample of the step.
    """
    T, ds, S = gait.sample_time, gait.ds_samples, gait.step_samples
    if single_support is None:
        if not 0 <= state.phase < S:
            raise ParameterError("phase", state.phase, f"an integer in [0, {S})")
        ss = gait.ss_samples
    else:
        if state.phase < 0:
            raise ParameterError("phase", state.phase, "an integer >= 0 [samples]")
        ss = single_support
    now = ss if first is None else first
    later = ds if double_support is None else double_support
    s, v = state.sign, swing_speed
    lo, hi = robot.zmp_bounds  # the box's edge along the push (a G1's toe is short)
    r = float(hi[state.axis] if s > 0 else -lo[state.axis])
    prev, foot = s * state.previous, s * state.stance
    edges, taus = [], []
    held = ds if first_double is None else first_double
    if state.phase < held:
        edges.append(max(prev, foot) + r)
        taus.append((held - state.phase) * T)
    edges.append(foot + r)
    left = max(now - max(state.phase - ds, 0), 1)  # [samples] until the current landing
    taus.append(left * T)
    side = state.side
    for n in range(steps):
        side = -side  # the swing foot lands
        if n == 0 and state.landing is not None:
            new = s * state.landing
        else:
            new = foot + _reach(gait, state.axis, s, side)
            if v is not None and (n or state.phase < ds):  # lifts from prev, flies its ss
                new = min(new, prev + v * (now if n == 0 else ss) * T)
            elif v is not None and state.swing is not None:  # in the air: the time left
                new = min(new, s * state.swing + v * left * T)
        prev, foot = foot, new
        if later:
            edges.append(max(prev, foot) + r)
            taus.append(later * T)
        edges.append(foot + r)
        taus.append(ss * T)
    taus[-1] = math.inf
    return np.array(edges), np.array(taus)


def _reach(gait: GaitParams, axis: int, sign: int, side: int) -> float:
    """[m] the farthest a foot of ``side`` can land along the push from the stance foot."""
    if axis == 0:
        return gait.max_step_length
    lo, hi = (gait.min_step_width, gait.max_step_width) if side > 0 else (
        -gait.max_step_width, -gait.min_step_width)  # fmt: skip
    return hi if sign > 0 else -lo


def capturable(edges: np.ndarray, taus: np.ndarray, omega: float) -> float:
    """The largest capture point from which the robot can still stop.

    Args:
        edges: (K,) [m] the support edges of [`intervals`][slipwalk.mpc.capture.intervals].
        taus: (K,) [s] their durations, from [`intervals`][slipwalk.mpc.capture.intervals].
        omega: the LIPM's frequency [1/s].

    Returns:
        [m, along the push] ``X_1`` of the backward recursion.
    """
    X = float(edges[-1])
    for E, tau in zip(edges[-2::-1], taus[-2::-1]):
        X = E + max(0.0, X - E) * math.exp(-omega * tau)
    return X


def largest_push(
    state: PushState,
    gait: GaitParams,
    robot: RobotParams,
    steps: int = STEPS,
    single_support: int | None = None,
    swing_speed: float | None = None,
    first: int | None = None,
    double_support: int | None = None,
    first_double: int | None = None,
) -> float:
    """The largest push some controller with this step timing, reach and leg survives.

    The timing (``single_support``, ``first``, ``double_support``, ``first_double``
    [samples]) and the swing foot's mean speed (``swing_speed`` [m/s], None: no limit)
    are those of [`intervals`][slipwalk.mpc.capture.intervals].

    Args:
        state: where the push finds the robot. gait, robot: the gait and the foot.
        steps: N of N-step capturability (the default has converged).

    Returns:
        [m/s] the largest velocity change along the push after which the state is
        N-step capturable; 0 if it is not capturable even without a push.
    """
    omega = robot.omega
    xi0 = state.sign * (state.com + state.velocity / omega)
    support = intervals(
        state, gait, robot, steps, single_support, swing_speed, first, double_support, first_double
    )
    return max(0.0, omega * (capturable(*support, omega) - xi0))


def timings(state: PushState, gait: GaitParams) -> list[tuple[int, int, int, int]]:
    """The step timings adaptive timing allows from ``state``, as ``(first, single, double,
    first_double)`` [samples] of [`intervals`][slipwalk.mpc.capture.intervals]: the
    current step's single and double support and every later step's, each within the
    gait's window (supports the current step has outlasted end now, once)."""
    lo, hi, ds = gait.min_ss_samples, gait.max_ss_samples, gait.ds_samples
    doubles = range(gait.min_ds_samples, ds + 1)
    done = max(state.phase - ds, 0)  # [samples] of single support walked
    firsts = sorted({max(n, done + 1) for n in range(lo, hi + 1)})
    held = sorted({max(d, state.phase) for d in doubles}) if state.phase < ds else [ds]
    return [(f, n, d, h) for f in firsts for n in range(lo, hi + 1) for d in doubles for h in held]


def best_push(
    state: PushState,
    gait: GaitParams,
    robot: RobotParams,
    swing_speed: float | None = None,
    steps: int = STEPS,
) -> float:
    """[m/s] the largest push some controller with adaptive step timing survives: without
    a leg's limit (``swing_speed`` None) that of the shortest steps
    (``single_support = gait.min_ss_samples``, the double support the gait's), else the
    best over [`timings`][slipwalk.mpc.capture.timings]."""
    if swing_speed is None:
        return largest_push(state, gait, robot, steps, gait.min_ss_samples)
    return max(
        largest_push(state, gait, robot, steps, n, swing_speed, f, d, h)
        for f, n, d, h in timings(state, gait)
    )


__all__ = [
    "STEPS", "PushState", "best_push", "capturable", "intervals", "largest_push", "timings",
]  # fmt: skip
