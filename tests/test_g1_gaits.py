"""G1 on gaits no one tuned (issue 24): each fall the robot campaign found, mended at its
cause, as one short walk named after it.

Skipped without ``slipwalk[humanoid]``. Each walk is at most a few seconds.
"""

import dataclasses

import numpy as np
import pytest

pytest.importorskip("mujoco")
pytest.importorskip("cmeel")

from slipwalk.physics.humanoid import HumanoidParams, walk  # noqa: E402
from slipwalk.physics.humanoid.wbc import TorqueParams  # noqa: E402
from slipwalk.scenario import parse, simulate  # noqa: E402


def g1(duration: float, **gait) -> dict:
    """A G1 walk as a user writes it: 0.25 m/s, delta 10, a grippy floor (0.8), midpoint
    double support, steps up to 0.3 m long and 0.18 to 0.3 m apart."""
    g = {
        "sample_time": 0.1, "single_support": 0.6, "double_support": 0.2, "horizon": 16,
        "footsteps": 2, "max_step_length": 0.3, "min_step_width": 0.18,
        "max_step_width": 0.30, "double_support_zmp": "midpoint",
    }  # fmt: skip
    g.update(gait)
    return {
        "name": "g1-gait",
        "duration": duration,
        "robot": {"model": "g1"},
        "gait": g,
        "weights": {"beta": 1.0, "gamma": 100.0, "delta": 10.0},
        "friction": {"cone": "pyramid", "schedule": [{"t": 0.0, "mu": 0.8}]},
        "command": [{"t": 0.0, "vx": 0.25, "vy": 0.0}],
    }


def test_lift_off_waits_for_the_plans_zmp_to_enter_the_stance_sole():
    # the jerk MPC's ZMP is continuous and bounded at the samples only: over the first
    # single-support sample it sweeps 9 cm from between the feet into the stance sole. A
    # sole lifted on time left the CoP at the sole's edge, 16 mm of DCM error by the end of
    # that sample, and this gait's lateral margin is smaller: every plan from 0.3 s on was
    # degraded, the QP made the lateral force with the upper body's momentum, the torso
    # rolled over exponentially (1 -> 800 mrad) and G1 fell at 3.2 s (issue 24)
    sc = parse(g1(3.5))
    rep = walk(sc, progress=False)
    assert not rep.fell, rep.fall_reason
    assert len(rep.run.degraded) == 0
    s = rep.summary()
    assert s["max_torso_tilt"] < 0.02  # [rad]
    assert s["max_dcm_error"] < 0.02  # [m]
    assert s["total_slip"] < 0.3e-3
    # the cause itself: the DCM at the end of the first single-support sample is where the
    # plan predicted (the CoP could follow the plan's ZMP: both soles were still down)
    i = int(np.searchsorted(rep.t, 0.3 - 1e-6)) - 1
    assert abs(rep.dcm[i, 1] - rep.dcm_ref[i, 1]) < 3e-3
    # the swing is compressed, not late: the left sole lands when planned
    steps = rep.steps
    assert steps["t_on"][2] == pytest.approx(0.8, abs=0.02)
    # without the wait the same walk's DCM leaves the plan there: the test could fail (17 mm
    # with the CoM task at 1000, and G1 fell; 3.6 mm at 1e4, 27 plans degraded, the torso
    # rolled 0.26 rad, against 0.3 mm with the wait)
    on_time = HumanoidParams(torque=TorqueParams(liftoff_wait=0.0))
    before = walk(parse(g1(1.0)), progress=False, params=on_time)
    j = int(np.searchsorted(before.t, 0.3 - 1e-6)) - 1
    late = abs(before.dcm[j, 1] - before.dcm_ref[j, 1])
    assert late > 2e-3 and late > 5 * abs(rep.dcm[i, 1] - rep.dcm_ref[i, 1])


def test_a_long_steps_lift_off_does_not_wait_its_swing_has_no_time_to_give():
    # 0.4 s + 0.2 s steps at 0.45 m/s: 0.26 m steps, a 0.5 m swing in 0.4 s, the swing leg
    # at its torque limits already. Waiting up to 0.1 s for the plan's ZMP as well (an
    # unbounded swing_speed) left it short: G1 fell at 2.3 s. The wait is bounded by the
    # time the swing can give at swing_speed (1 m/s: none here)
    d = g1(3.0, single_support=0.4, horizon=12, max_step_length=0.4, min_step_width=0.16)
    d["command"] = [{"t": 0.0, "vx": 0.45, "vy": 0.0}]
    rep = walk(parse(d), progress=False)
    assert not rep.fell, rep.fall_reason
    assert len(rep.run.degraded) == 0
    assert rep.summary()["total_slip"] < 0.5e-3
    always = HumanoidParams(torque=TorqueParams(swing_speed=1e3))
    assert walk(parse(d), progress=False, params=always).fell  # the test could fail


def g1_push(t: float, impulse_y: float, duration: float = 6.0) -> dict:
    """g1-walk's gait (0.5 + 0.2 s steps, 0.16 to 0.3 m apart, delta 50) at 0.3 m/s on a
    0.56 floor, with one lateral push on the pelvis."""
    d = g1(duration, single_support=0.5, horizon=14, max_step_length=0.25, min_step_width=0.16)
    d["weights"]["delta"] = 50.0
    d["friction"]["schedule"] = [{"t": 0.0, "mu": 0.56}]
    d["command"] = [{"t": 0.0, "vx": 0.3, "vy": 0.0}]
    d["push"] = [{"t": t, "impulse_x": 0.0, "impulse_y": impulse_y}]
    return d


def test_a_push_in_a_swings_last_sample_meets_a_committed_landing():
    # issue 24: 10 N s lateral on G1 at 0.3 m/s. In the swing's last sample, towards the
    # swing foot, largest_push allows 21.0 N s: the foot can land wider. That close to the
    # floor it cannot go where the re-plan moves it: landing where planned, from the state
    # the push meets G1's bound is 9.36 N s (10.0 on the LIPM without the limbs' momentum),
    # and the robot fell at 4.98 s
    from slipwalk.mpc import capture
    from slipwalk.scenario.limits import before_walking as checks
    from slipwalk.scenario.limits import push_bound

    sc = parse(g1_push(3.4, 10.0))
    run = simulate(dataclasses.replace(sc, pushes=()))
    k = 34
    assert round(run["t_land"][k] / 0.1) == k + 1  # the swing foot lands at the sample's end
    bound, committed = push_bound(run, k, 1, 1)
    assert committed
    mass = sc.params.robot.mass
    assert 9.3 < bound * mass < 9.4
    free = dataclasses.replace(_state(run, k), landing=None)
    assert capture.largest_push(free, sc.params.gait, sc.params.robot) * mass > 21.0
    line = checks(sc)[0]
    assert line.startswith("push[0] at t = 3.4 s is beyond g1's capture bound")
    assert "10 N s lateral (in its heading frame) against 9.358 N s (its swing foot" in line
    assert not any("push[0]" in x for x in checks(parse(g1_push(3.4, 8.0))))  # within
    # at the start of a single support towards the swing side the bound is 5.6 N s
    assert "5.601 N s" in checks(parse(g1_push(3.0, 10.0)))[0]


def _state(run, k):
    """The capture state of a push along +y at sample ``k`` of ``run`` (committed landing
    as `push_bound` has it)."""
    from slipwalk.mpc import capture

    feet, T = run.footsteps, 0.1
    j = int(np.searchsorted(feet["t_land"], k * T + 1e-9, side="right")) - 1
    return capture.PushState(
        1, 1, float(run["com_y"][k - 1]), float(run["com_vy"][k - 1]), float(feet["y"][j]),
        float(feet["y"][j - 1]), k - round(float(feet["t_land"][j]) / T),
        1 if feet["side"][j] == "left" else -1, float(feet["y"][j + 1]),
    )  # fmt: skip


def test_a_gait_whose_plan_cannot_keep_it_is_named_before_walking():
    # G1's 0.07 m soles in midpoint double support: with 0.1 s of double support and 0.6 s
    # of single support the plan alone is degraded from its first sample (the robot fell
    # at 1.8 s); at 0.7 + 0.2 s and 0.18 m it is degraded from 0.5 s on the pendulum the
    # limbs' momentum makes (on the LIPM of com_height its first step was 0.30 m, the
    # whole max_step_width; G1 fell at 2.4 s, now at 2.8 s); with max_step_width 0.26 m the
    # first step takes all of it (G1 fell at 2.7 s on the LIPM of com_height)
    from slipwalk.scenario.limits import before_walking as checks

    (line,) = checks(parse(g1(3.0, double_support=0.1, horizon=14)))
    assert line.startswith("the MPC's plan degrades on the LIPM alone")
    assert 'gait.double_support_zmp = "midpoint" cannot shift the weight' in line
    # and the value beyond G1's tested range, in the same line (a fresh user's G1 gait of
    # 0.8 + 0.1 s was told only that the plan degrades, not which value is untested)
    assert line.endswith(
        "; beyond what g1 is tested to walk: gait.double_support = 0.1 s (tested: 0.2 to 0.3 s)"
    )
    (line,) = checks(parse(g1(3.0, single_support=0.7, horizon=18)))
    assert line.startswith("the MPC's plan degrades on the LIPM alone (25 of 30 samples from 0.5")
    assert "cannot shift the weight in a double support of 0.2 s" in line
    (line,) = checks(parse(g1(3.0, max_step_width=0.26)))
    assert line.startswith("gait.max_step_width = 0.26 m: the plan's own step 1")
    assert checks(parse(g1(3.0))) == []  # issue 24's gait: walkable, nothing to say


# episode 40 of `slipwalk stress --robot g1 --seed 20261224 --episodes 400`: a footstep
# plan on a gentle arc, followed (fixed), widths drawn from 0.143 to 0.272 m
EP40_STEPS = (
    (0.106679, 0.107059, -0.071613), (0.198547, -0.103232, -0.143225),
    (0.333289, 0.083713, -0.214838), (0.391827, -0.148415, -0.286451),
    (0.539408, -0.024937, -0.358064), (0.569504, -0.248903, -0.429676),
)  # fmt: skip


def g1_plan(duration: float) -> dict:
    """Episode 40's scenario as its export writes it (its first six footsteps)."""
    return {
        "name": "g1-plan", "duration": duration, "robot": {"model": "g1"},
        "gait": {
            "sample_time": 0.1, "single_support": 0.5, "double_support": 0.3, "horizon": 18,
            "footsteps": 3, "max_step_length": 0.274, "min_step_width": 0.143,
            "max_step_width": 0.272, "double_support_zmp": "previous-foot",
        },
        "weights": {"beta": 1.0, "gamma": 25.171, "delta": 97.968},
        "friction": {
            "cone": "pyramid", "orientation": "stance", "schedule": [{"t": 0.0, "mu": 0.688}],
        },
        "footstep": [{"x": x, "y": y, "yaw": yaw} for x, y, yaw in EP40_STEPS],
        "footstep_plan": {"mode": "fixed"},
    }  # fmt: skip


@pytest.mark.filterwarnings("ignore:footstep")  # the plan is longer than these walks
def test_a_followed_plan_whose_zmp_rides_the_soles_edge_is_walked():
    """Issue 24, G1 episode 40 of seed 20261224 (and 43, 131): a followed plan that the
    LIPM walks without one degraded sample; its weights (delta 98 against gamma 25) hold
    the plan's ZMP on the stance sole's inner edge through whole single supports. G1 fell
    at 3.15 s: the torque QP's corner forces, regularised towards equal shares, held the
    CoP inside the ZMP asked, the DCM drifted 2 to 3 mm a sample towards the next foot,
    which fixed steps cannot catch; the plans were degraded from 1.5 s, the DCM error
    reached 309 mm (``validate`` warned of such plans before walking, and the campaign left
    them out of its "no fall" target). With the forces centred on the desired ZMP
    (``TorqueParams.force_target``) the CoP follows it to the corners' reach: it walks."""
    from slipwalk.scenario.limits import before_walking
    from slipwalk.scenario.metrics import zmp_margins

    sc = parse(g1_plan(2.6))
    assert zmp_margins(simulate(sc)).min() < 1e-3  # the plan's ZMP on the sole's edge
    assert before_walking(sc) == []
    rep = walk(sc, progress=False)
    assert not rep.fell, rep.fall_reason
    assert not rep.run.degraded  # degraded from 1.5 s with equal shares
    assert rep.summary()["max_dcm_error"] < 0.01  # [m]: 309 mm as it fell


def test_validate_says_so_before_walking(tmp_path, capsys):
    from slipwalk.cli import main
    from slipwalk.scenario.writer import dumps

    path = tmp_path / "push.toml"
    path.write_text(dumps(parse(g1_push(0.2, 6.0, duration=1.0))))
    assert main(["validate", str(path), "--out", str(tmp_path / "o"), "--no-figure"]) == 0
    said = capsys.readouterr()
    err = [line for line in said.err.splitlines() if "before walking" in line]
    (line,) = err  # the plan it degrades after is not said again
    assert line.startswith("slipwalk: warning: before walking: push[0] at t = 0.2 s is beyond")
    assert said.out.splitlines()[0].startswith("g1-gait by g1 (torque control)")


def test_the_checks_before_walking_leave_the_walks_own_warnings_to_it(tmp_path):
    """A user's short talos-s2 copy was told twice that its friction change at 4.8 s comes
    after the end of a 0.5 s walk: once by the LIPM walk of the checks, once by the robot's."""
    import warnings

    from slipwalk.scenario import load
    from slipwalk.scenario.closed_loop import Walker
    from slipwalk.scenario.limits import before_walking

    short = dataclasses.replace(load("talos-s2"), duration=0.5)
    with warnings.catch_warnings(record=True) as said:
        warnings.simplefilter("always")
        before_walking(short)
        assert not [w for w in said if "after the end" in str(w.message)]
        Walker(short)
    assert len([w for w in said if "after the end" in str(w.message)]) == 1
