"""The capture bound (mpc.capture) against a brute-force search and Koolen et al. 2012."""

import itertools
import math

import numpy as np
import pytest

from slipwalk.errors import ParameterError
from slipwalk.mpc.capture import PushState, intervals, largest_push
from slipwalk.params import GaitParams, RobotParams

GAIT, ROBOT = GaitParams(), RobotParams()


def _brute_force(state: PushState, gait: GaitParams, robot: RobotParams, steps: int) -> float:
    """[m/s] the largest push some strategy on a coarse grid survives.

    Grid: ZMP on the back edge, centre or front edge of the support over each interval
    (the hull of both feet in double support), each footstep at the near end, middle or
    far end of its reach box. The CoM (position, velocity) is integrated in closed form
    per interval, not the capture point; "captured" means the capture point lies in the
    support at some interval boundary. Bisection on the push.
    """
    T, ds, S = gait.sample_time, gait.ds_samples, gait.step_samples
    a, r, w = state.axis, float(robot.half_foot[state.axis]), robot.omega
    if a == 0:
        boxes = [(-gait.max_step_length, gait.max_step_length)] * steps
    else:
        side, boxes = state.side, []
        for _ in range(steps):
            side = -side
            lo, hi = gait.min_step_width, gait.max_step_width
            boxes.append((lo, hi) if side > 0 else (-hi, -lo))
    foot_choices = [np.linspace(lo, hi, 3) for lo, hi in boxes]
    durations = []  # (duration, which feet: ("hull", j) or ("foot", j)) j = foot index
    if state.phase < ds:
        durations.append(((ds - state.phase) * T, "hull", 0))
    durations.append(((S - max(state.phase, ds)) * T, "foot", 0))
    for j in range(1, steps + 1):
        if ds:
            durations.append((ds * T, "hull", j))
        if j < steps:
            durations.append((gait.ss_samples * T, "foot", j))
    strategies = []  # (ZMP per interval, support boxes per interval and the last foot)
    for deltas in itertools.product(*foot_choices):
        feet = [state.previous, state.stance]
        for d in deltas:
            feet.append(feet[-1] + d)
        boxes = []
        for _, kind, j in durations:
            f0, f1 = feet[j], feet[j + 1]
            boxes.append((min(f0, f1) - r, max(f0, f1) + r) if kind == "hull" else (f1 - r, f1 + r))
        boxes.append((feet[-1] - r, feet[-1] + r))
        for zmp in itertools.product((-1.0, 0.0, 1.0), repeat=len(durations)):
            p = [(lo + hi) / 2 + z * (hi - lo) / 2 for (lo, hi), z in zip(boxes, zmp)]
            strategies.append((p, boxes))
    zmps = np.array([s[0] for s in strategies])  # (strategies, intervals)
    box = np.array([s[1] for s in strategies])  # (strategies, intervals + 1, 2)
    taus = np.array([d[0] for d in durations])

    def inside(xi: np.ndarray, k: int) -> np.ndarray:
        return (box[:, k, 0] - 1e-12 <= xi) & (xi <= box[:, k, 1] + 1e-12)

    def survives(dv: float) -> bool:
        """Some strategy has the capture point in its support at an interval boundary
        (the robot can stop there: ZMP on the capture point)."""
        x = np.full(len(strategies), state.com)
        v = np.full(len(strategies), state.velocity + state.sign * dv)
        caught = inside(x + v / w, 0)
        for k, tau in enumerate(taus):
            p = zmps[:, k]
            c, s = math.cosh(w * tau), math.sinh(w * tau)
            x, v = p + (x - p) * c + v / w * s, (x - p) * w * s + v * c
            caught |= inside(x + v / w, k) | inside(x + v / w, k + 1)
        return bool(caught.any())

    lo, hi = 0.0, 10.0
    if not survives(lo):
        return 0.0
    for _ in range(50):
        mid = (lo + hi) / 2
        lo, hi = (mid, hi) if survives(mid) else (lo, mid)
    return lo


STATES = [
    PushState(0, 1, 0.05, 0.4, 0.0, -0.3, 0, -1),  # sagittal forward, double support
    PushState(0, -1, 0.10, 0.5, 0.1, -0.2, 3, 1),  # sagittal backward, single support
    PushState(1, 1, -0.06, 0.1, -0.1, 0.1, 2, -1),  # lateral left on the right foot
    PushState(1, -1, -0.06, 0.1, -0.1, 0.1, 4, -1),  # lateral right on the right foot
    PushState(1, 1, 0.04, -0.2, 0.1, -0.1, 0, 1),  # lateral left on the left foot
]


@pytest.mark.parametrize("state", STATES)
def test_bound_matches_brute_force_on_a_coarse_grid(state):
    bound = largest_push(state, GAIT, ROBOT, steps=2)
    brute = _brute_force(state, GAIT, ROBOT, steps=2)
    assert bound > 0
    assert brute == pytest.approx(bound, abs=1e-9)


def test_more_steps_never_lower_the_bound_and_it_converges():
    for state in STATES:
        b = [largest_push(state, GAIT, ROBOT, steps=n) for n in range(1, 14)]
        assert all(y >= x - 1e-12 for x, y in zip(b, b[1:]))
        assert b[-1] - b[-2] < 1e-9


def test_koolen_infinite_step_capture_region():
    """Koolen et al. 2012 (part 1, N-step capture regions of the LIPM with a finite foot):
    d_N = r + (d_{N-1} + l - r) exp(-omega dt), limit d_inf = r + l b / (1 - b)."""
    gait = GaitParams(double_support=0.0, footsteps=3)
    r, l, w = ROBOT.half_foot[0], gait.max_step_length, ROBOT.omega
    b = math.exp(-w * gait.step_duration)
    for n in (0, 1, 2, 5):
        d = r
        for _ in range(n):
            d = r + (d + l - r) * b
        # at rest on the stance foot (x = 0): xi = dv / omega
        dv = largest_push(PushState(0, 1, 0.0, 0.0, 0.0, -0.3, 0, 1), gait, ROBOT, steps=n)
        assert dv / w == pytest.approx(d, rel=1e-12)
    dv = largest_push(PushState(0, 1, 0.0, 0.0, 0.0, -0.3, 0, 1), gait, ROBOT, steps=40)
    assert dv / w == pytest.approx(r + l * b / (1 - b), rel=1e-12)


def test_not_capturable_is_zero_and_bad_input_is_named():
    moving = PushState(0, 1, 0.0, 20.0, 0.0, -0.3, 2, 1)
    assert largest_push(moving, GAIT, ROBOT) == 0.0
    with pytest.raises(ParameterError, match="sign"):
        PushState(0, 2, 0.0, 0.0, 0.0, 0.0, 0, 1)
    with pytest.raises(ParameterError, match="phase"):
        intervals(PushState(0, 1, 0.0, 0.0, 0.0, 0.0, 6, 1), GAIT, ROBOT)
