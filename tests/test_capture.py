"""The capture bound (mpc.capture) against a brute-force search and Koolen et al. 2012."""

import itertools
import math

import numpy as np
import pytest

from slipwalk.errors import ParameterError
from slipwalk.mpc.capture import STEPS, PushState, best_push, intervals, largest_push, timings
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


# Talos campaign episode 358 (seed 20261231): its gait, and the state a forward push met at
# 2.8 s, the left foot 0.5 s into its 0.7 s swing, at x = 0, the robot at rest over it
TALOS_GAIT = GaitParams(
    sample_time=0.05, single_support=0.7, double_support=0.3, horizon=47, footsteps=3,
    max_step_length=0.394, min_step_width=0.182, max_step_width=0.338,
    min_single_support=0.2, max_single_support=0.8, min_double_support=0.0,
)  # fmt: skip
TALOS = RobotParams.of_model("talos")
EP358 = PushState(0, 1, 0.0, 0.0, 0.0, 0.0, 16, -1, swing=0.0)


@pytest.mark.parametrize("state", STATES)
def test_an_unlimited_leg_is_todays_bound_to_the_bit(state):
    swinging = PushState(**{**state.__dict__, "swing": state.previous})
    for s in (state, swinging):
        for ss in (None, GAIT.min_ss_samples, 8):
            old = largest_push(s, GAIT, ROBOT, single_support=ss)
            assert largest_push(s, GAIT, ROBOT, single_support=ss, swing_speed=1e12) == old
    assert best_push(state, GAIT, ROBOT) == largest_push(
        state, GAIT, ROBOT, single_support=GAIT.min_ss_samples
    )


@pytest.mark.parametrize("state", [*STATES, EP358])
def test_a_slower_leg_never_raises_the_bound(state):
    gait = TALOS_GAIT if state is EP358 else GAIT
    swinging = PushState(**{**state.__dict__, "swing": state.previous})
    b = [largest_push(swinging, gait, ROBOT, swing_speed=v) for v in (0.25, 0.5, 1.0, 2.0, 1e12)]
    assert all(y >= x for x, y in zip(b, b[1:]))
    if state.axis == 0:  # forward a quarter of a metre per second bounds every gait here
        assert b[0] < b[-1]  # (sideways towards the stance foot the swing foot need not move)


def test_the_swing_foot_flies_from_where_it_is():
    # in single support the current landing is at most swing + v (time left); in double
    # support the swing foot lifts from the previous foot and flies the whole single support
    v, T = 1.0, TALOS_GAIT.sample_time
    edges, _ = intervals(EP358, TALOS_GAIT, TALOS, steps=2, swing_speed=v)
    r = TALOS.zmp_box[0]
    left = TALOS_GAIT.step_samples - EP358.phase
    assert edges[2] == pytest.approx(min(0.394, v * left * T) + r)  # its double support
    ds = PushState(0, 1, 0.0, 0.0, 0.0, -0.1, 2, -1)
    edges, _ = intervals(ds, TALOS_GAIT, TALOS, steps=1, swing_speed=v)
    assert edges[2] == pytest.approx(max(0.0, min(0.394, -0.1 + v * 0.7)) + r)
    # a committed landing is where the plan put it, whatever the leg (the later ones fly)
    committed = PushState(**{**EP358.__dict__, "landing": 0.05})
    edges, _ = intervals(committed, TALOS_GAIT, TALOS, steps=2, swing_speed=v)
    assert edges[2] == 0.05 + r


def test_talos_episode_358_against_a_leg_of_one_metre_per_second():
    # the point mass's adaptive bound (feet anywhere in reach at the next sample, the
    # shortest steps) is 150.9 N s; the pushed robot's leg went 0.35 m short. At 1 m/s the
    # best timing lands the current swing after 0.1 s, skips double support, and steps
    # every 0.2 s: 74.4 N s (65.2 with the double support kept)
    m = TALOS.mass
    assert best_push(EP358, TALOS_GAIT, TALOS) * m == pytest.approx(150.9, abs=0.05)
    assert best_push(EP358, TALOS_GAIT, TALOS, 1.0) * m == pytest.approx(74.36, abs=0.01)
    kept = [t for t in timings(EP358, TALOS_GAIT) if t[2] == TALOS_GAIT.ds_samples]
    best = max(
        largest_push(EP358, TALOS_GAIT, TALOS, STEPS, n, 1.0, f, d, h) for f, n, d, h in kept
    )
    assert best * m == pytest.approx(65.20, abs=0.01)


@pytest.mark.parametrize("state", [EP358, PushState(0, 1, 0.05, 0.3, 0.0, -0.2, 3, 1)])
def test_adaptive_timing_takes_the_best_of_its_window(state):
    cands = timings(state, TALOS_GAIT)
    g = TALOS_GAIT
    assert {n for _, n, _, _ in cands} == set(range(g.min_ss_samples, g.max_ss_samples + 1))
    assert {d for _, _, d, _ in cands} == set(range(g.min_ds_samples, g.ds_samples + 1))
    for v in (0.5, 1.0, 2.0):
        each = [largest_push(state, g, TALOS, STEPS, n, v, f, d, h) for f, n, d, h in cands]
        assert best_push(state, g, TALOS, v) == max(each)
        shortest = largest_push(state, g, TALOS, swing_speed=v, single_support=g.min_ss_samples)
        assert best_push(state, g, TALOS, v) >= shortest


def test_a_short_toe_lowers_a_forward_pushs_bound_alone():
    """G1 campaign episodes 54 and 208 (seed 20270303): the bound took the ZMP to a toe the
    ankle cannot carry. Every support's front edge along a forward push is its foot's
    plus the box's front (``toe_margin`` shorter); a backward push's, the back."""
    gait, whole = GaitParams(), RobotParams(foot_length=0.18, foot_width=0.07)
    toe = RobotParams(foot_length=0.18, foot_width=0.07, toe_margin=0.029)
    ahead = PushState(0, 1, 0.05, 0.4, 0.0, -0.3, 0, -1)
    behind = PushState(0, -1, 0.10, 0.5, 0.1, -0.2, 3, 1)
    e0, t0 = intervals(ahead, gait, whole)
    e1, t1 = intervals(ahead, gait, toe)
    assert np.allclose(e1, e0 - 0.029, atol=1e-12) and np.array_equal(t0, t1)
    assert np.array_equal(intervals(behind, gait, whole)[0], intervals(behind, gait, toe)[0])
    assert best_push(ahead, gait, toe) < best_push(ahead, gait, whole)
    assert best_push(behind, gait, toe) == best_push(behind, gait, whole)


def test_a_g1_plan_keeps_its_zmp_off_the_toe_its_ankle_cannot_carry():
    """The plan's ZMP stays ``toe_margin`` behind the toe on every sample (G1's 35 N m of
    ankle pitch carry its weight 0.096 m ahead of the ankle, 0.029 m short of the toe);
    without it the same walk's plan uses the toe."""
    from slipwalk.scenario import parse, simulate

    def front(toe):
        robot = {"model": "g1"} if toe is None else {"model": "g1", "toe_margin": toe}
        sc = parse({
            "duration": 3.0, "robot": robot, "command": [{"t": 0.0, "vx": 0.2}],
            "push": [{"t": 1.5, "impulse_x": 4.0}],
        })  # fmt: skip
        r = simulate(sc)
        a = r["support_yaw"]
        ahead = np.cos(a) * (r["zmp_x"] - r["support_x"]) + np.sin(a) * (
            r["zmp_y"] - r["support_y"]
        )
        assert not r.degraded
        return float(ahead.max())

    assert front(None) == pytest.approx(0.09 - 0.029, abs=1e-6)  # G1's default, binding
    assert front(0.0) == pytest.approx(0.09, abs=1e-6)  # the whole sole: its toe
