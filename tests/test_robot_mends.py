"""Falls and slips the robot campaign found (issue 24), each mended at its cause: one short
walk per cause, named after it.

Skipped without ``slipwalk[humanoid]``. Each walk is at most a few seconds.
"""

import dataclasses
import math

import numpy as np
import pytest

pytest.importorskip("mujoco")
pytest.importorskip("cmeel")

from slipwalk.physics.humanoid import walk  # noqa: E402
from slipwalk.physics.humanoid.wbc.tasks import rotation_error, yaw_matrix  # noqa: E402
from slipwalk.scenario import parse  # noqa: E402

TALOS_GAIT = {
    "sample_time": 0.1, "single_support": 0.6, "double_support": 0.2, "horizon": 16,
    "footsteps": 2, "max_step_length": 0.35, "min_step_width": 0.17, "max_step_width": 0.30,
    "double_support_zmp": "midpoint",
}  # fmt: skip


def talos(duration: float, command: dict, **more) -> dict:
    """A Talos scenario as a user writes it: talos-s2's gait, delta 50, a 0.56 floor."""
    return {
        "name": "mend",
        "duration": duration,
        "robot": {"model": "talos"},
        "gait": dict(TALOS_GAIT),
        "weights": {"beta": 1.0, "gamma": 100.0, "delta": 50.0},
        "friction": {"cone": "pyramid", "schedule": [{"t": 0.0, "mu": 0.56}]},
        "command": [{"t": 0.0, **command}],
        **more,
    }


@pytest.mark.parametrize("controller", ["torque", "position"])
def test_measured_yaw_past_pi_is_brought_onto_the_plans_unwrapped_yaw(controller):
    # a left turn whose heading passes +pi at about 0.6 s: the soles' measured yaws (atan2,
    # in [-pi, pi]) were handed to the plan as where they landed, so the next swing went the
    # long way round (2.9 -> -3.1 rad) and the robot fell (issue 24: 11.0 s on a 12 s walk);
    # the position controller held a landed sole at its wrapped yaw the same way
    d = talos(2.6, {"vx": 0.2, "wz": 0.4}, start={"yaw": 2.9})
    d["mpc"] = {"velocity_tracking": "stride"}
    d["friction"]["orientation"] = "stance"
    rep = walk(parse(d), progress=False, controller=controller)
    assert not rep.fell, rep.fall_reason
    assert rep.summary()["total_slip"] < (0.5e-3 if controller == "torque" else 3e-3)
    yaws = rep.run.footsteps["yaw"]
    assert yaws.max() > math.pi  # the walk did turn past pi, with unwrapped yaws
    assert np.all(np.abs(np.diff(yaws[1:])) < 0.35 + 1e-9)  # max_step_yaw: no 2 pi jump
    # the soles turn the short way: no tick turns a sole by more than 5 mrad; their
    # measured yaws, as recorded, are on the plan's unwrapped ones (a fresh user's
    # replay.csv jumped 3.1408 -> -3.1415 where the plan's logs went on past pi)
    for side in ("left", "right"):
        assert np.max(np.abs(np.diff(rep.yaw[side]))) < 5e-3
        assert rep.yaw[side].max() > math.pi


def test_a_half_turn_has_a_rotation_error_of_pi():
    # rotation_error read a 180 degree rotation as none (its sine vanishes), so a robot
    # asked to start facing -x was never turned there: the first QP was infeasible
    e = rotation_error(yaw_matrix(math.pi), np.eye(3))
    np.testing.assert_allclose(np.abs(e), [0.0, 0.0, math.pi], atol=1e-12)
    for angle in (math.pi - 1e-9, math.pi - 1e-3, 2.0, -2.5):
        e = rotation_error(yaw_matrix(angle), np.eye(3))
        np.testing.assert_allclose(e, [0.0, 0.0, angle], atol=1e-9)
    R = yaw_matrix(0.3) @ np.array([[1, 0, 0], [0, -1, 0], [0, 0, -1.0]])  # pi about x, turned
    e = rotation_error(R, yaw_matrix(0.3))
    np.testing.assert_allclose(np.linalg.norm(e), math.pi, atol=1e-12)


def test_talos_starts_facing_minus_x():
    rep = walk(parse(talos(1.2, {"vx": 0.2}, start={"yaw": math.pi})), progress=False)
    assert not rep.fell, rep.fall_reason
    assert rep.summary()["total_slip"] < 0.2e-3
    assert rep.com[-1, 0] < rep.com[0, 0] - 0.05  # it walks towards -x


def g1_sideways(duration: float) -> dict:
    """Issue 24's g1-303-9 (seed 303, episode 9): G1 asked 0.1 m/s to the left on a 0.82
    floor, steps at their least width; its plan holds the ZMP on the stance sole's outer
    edge through every single support."""
    return {
        "name": "mend",
        "duration": duration,
        "robot": {"model": "g1"},
        "gait": {
            "sample_time": 0.1, "single_support": 0.5, "double_support": 0.3, "horizon": 13,
            "footsteps": 2, "max_step_length": 0.216, "min_step_width": 0.174,
            "max_step_width": 0.278, "double_support_zmp": "previous-foot",
        },
        "weights": {"beta": 1.0, "gamma": 15.924, "delta": 83.849},
        "friction": {"cone": "pyramid", "schedule": [{"t": 0.0, "mu": 0.8213}]},
        "mpc": {"velocity_tracking": "stride"},
        "command": [{"t": 0.0, "vy": 0.0996}],
    }  # fmt: skip


def test_g1_plans_on_the_pendulum_its_limbs_momentum_makes():
    # G1's limbs carry angular momentum about its CoM that follows the CoM's velocity
    # (L = m l c', l = 0.09 to 0.11 m: the legs tilt under an upright pelvis), so the CoP
    # the robot needs for the plan's acceleration is (l / g) c'' beyond the plan's ZMP
    # when the LIPM is com_height long: 10 mm at 1 m/s². On a plan whose ZMP rides the
    # sole's edge the CoP could not follow, the DCM drifted 4 to 5 mm a sample, every plan
    # from 0.7 s was degraded and the robot fell at 2.78 s, its arms flailing (2 to 14
    # rad/s) for the momentum the sole could not give. The MPC now plans on a pendulum
    # com_height + momentum_length long.
    import mujoco

    taken: list[tuple[float, float, float]] = []

    def frame(model, data, t):
        if t < 0.28:  # the first double support: both soles flat
            mujoco.mj_subtreeVel(model, data)
            taken.append((t, float(data.subtree_linvel[0][1]), float(data.subtree_angmom[0][0])))

    scenario = parse(g1_sideways(3.0))
    rep = walk(scenario, progress=False, frame=frame)
    robot = scenario.params.robot
    assert robot.pendulum_height == pytest.approx(0.766)
    assert not rep.fell, rep.fall_reason
    s = rep.summary()
    assert s["max_dcm_error"] < 0.02  # 219 mm as it fell
    assert s["total_slip"] < 0.5e-3
    assert len(rep.run.degraded) <= 1  # 21 of 28 samples degraded as it fell
    # the momentum it plans with is the robot's: L_x = -m l v_y on double support
    _, vy, lx = np.array(taken).T
    slope = float(np.polyfit(vy, lx, 1)[0])
    assert -slope / robot.mass == pytest.approx(robot.momentum_length, rel=0.15)


@pytest.mark.parametrize("yaw", [2.2, math.pi, -3.1])
def test_the_torque_start_pose_faces_its_start_yaw(yaw):
    """A user's walk: Talos under torque control started at yaw pi with its right sole
    turned 0.34 rad off and 11 mm inwards (0.20 rad at 2.5, 0.14 at 2.2): the start pose's
    IK began facing +x and its posture pull held it there. It begins turned now."""
    rep = walk(parse(talos(0.1, {"vx": 0.0}, start={"yaw": yaw})), progress=False)
    for side, y in (("left", 0.085), ("right", -0.085)):
        assert abs(math.remainder(rep.yaw[side][0] - yaw, 2 * math.pi)) < 1e-3, side
        assert abs(rep.feet[side][0][1] - math.cos(yaw) * y) < 1e-3, side


EP124_GAIT = {
    "sample_time": 0.05, "single_support": 0.75, "double_support": 0.2, "horizon": 40,
    "footsteps": 3, "max_step_length": 0.299, "min_step_width": 0.19, "max_step_width": 0.331,
    "double_support_zmp": "previous-foot",
}  # fmt: skip


def test_talos_plans_its_zmp_inside_a_margin_of_the_sole():
    """Campaign episode talos-124 (seed 20261224: a turn at 0.36 m/s with gamma 13.9): the
    plan held the ZMP on the sole's lateral edge (0 mm) in 10 of its first 39 samples; the
    robot's balance feedback then asked for a CoP beyond the sole, its right shoulder swung
    out 1.2 rad at its torque limit (331 ticks of the first single support), the DCM error
    reached 60 mm at 1.25 s and Talos fell at 3.7 s. With robot.zmp_margin = 5 mm the MPC
    plans the ZMP inside the sole: the first single supports hold (the robots' default is 0:
    on the campaign no net gain was measured, docs/guide/humanoid.md)."""
    from slipwalk.scenario import simulate
    from slipwalk.scenario.metrics import zmp_margins

    d = talos(2.0, {"vx": 0.36, "wz": -0.39})
    d["gait"] = dict(EP124_GAIT)
    d["weights"] = {"beta": 1.0, "gamma": 13.864, "delta": 46.39}
    d["mpc"] = {"velocity_tracking": "stride"}
    d["friction"]["schedule"] = [{"t": 0.0, "mu": 0.72}]
    d["robot"]["zmp_margin"] = 0.005
    sc = parse(d)
    assert zmp_margins(simulate(sc)).min() >= 0.005 - 1e-6  # the sole's edge kept at 5 mm
    rep = walk(sc, progress=False)
    assert not rep.fell, rep.fall_reason
    # DCM error and torso tilt: without the margin (robot.zmp_margin = 0) 60 mm and 0.23
    # rad; with 5 mm 26 mm and 0.10 rad (with 10 mm 3.6 mm and 4 mrad, but 10 mm cost an
    # icy episode its friction: talos-14 fell)
    assert np.hypot(*(rep.dcm - rep.dcm_ref).T).max() < 0.04
    assert rep.torso_tilt.max() < 0.15


def test_corner_forces_spread_about_the_desired_zmp_not_the_soles_centre():
    """Campaign episodes talos-124, -170 and -53 (seed 20261224; no push, the LIPM plan
    optimal at every sample) fell with a joint at its torque limit: the QP's corner forces
    were regularised towards equal shares, which pull the CoP to the sole's centre (the
    momentum task, weight 1, could not hold it), so through each single support the QP
    put the CoP 16 mm (up to 27) inside the desired ZMP and made the moment it lacked with
    the arms: episode 124's right shoulder ran at its 22.3 N m limit and swung out 1.2 rad
    in the first single support. The regularisation is now centred on shares that put the
    CoP at the desired ZMP (``TorqueParams.force_target``): the CoP follows it to the
    corners' reach, the arms stay well inside their limits, all three walk."""
    d = talos(1.0, {"vx": 0.36, "wz": -0.39})
    d["gait"] = dict(EP124_GAIT)
    d["weights"] = {"beta": 1.0, "gamma": 13.864, "delta": 46.39}  # the ZMP on the edge
    d["mpc"] = {"velocity_tracking": "stride"}
    d["friction"]["schedule"] = [{"t": 0.0, "mu": 0.72}]
    shoulder: list[tuple[float, float, float]] = []

    def frame(model, data, t):
        j = model.joint("arm_right_2_joint")
        a = next(k for k in range(model.nu) if model.actuator_trnid[k, 0] == j.id)
        torque = abs(float(data.actuator_force[a])) / float(model.actuator_ctrlrange[a, 1])
        shoulder.append((t, float(data.qpos[j.qposadr[0]]), torque))

    rep = walk(parse(d), progress=False, frame=frame)
    assert not rep.fell, rep.fall_reason
    t, q, usage = np.array(shoulder).T
    ss = (t > 0.25) & (t < 0.9)  # the first single support (0.2 to 0.95 s)
    # equal shares: the shoulder at its limit on 46 % of these ticks and 1.04 rad out
    # (0.29 of its limit and 0.09 rad now)
    assert usage[ss].max() < 0.9
    assert np.ptp(q[ss]) < 0.5
    assert np.hypot(*(rep.dcm - rep.dcm_ref).T).max() < 0.01


def test_a_sole_still_in_the_air_after_its_planned_landing_descends_onto_the_floor():
    """talos-s2 on the ice (0.07 from 4.8 s), corner forces centred on the desired ZMP: the
    swing reference ends at rest on the floor's height, and each landing sole stopped
    0.04 mm above it (resting on its inner edge, rolled 0.3 mrad, a 30 N tap now and
    then) until ``late_landing`` declared it on the floor 51 ms after its planned landing,
    still in the air; its cap ramped up there and it came down on its inner edge at
    11.5 mm/s with the ratio at mu (0.070): 0.035 mm of slide per contact on the ice
    (0.004 with equal shares, which landed 12-17 ms early). A sole planned on the floor
    but still in the air now keeps descending (``TorqueParams.land_speed``): it lands
    9-12 ms after its planned landing and slides 0.006 to 0.027 mm per contact."""
    from slipwalk.scenario import load

    sc = load("talos-s2")
    rep = walk(dataclasses.replace(sc, duration=6.6), progress=False)
    assert not rep.fell, rep.fall_reason
    weight = rep.force["left"][0, 2] + rep.force["right"][0, 2]
    right = rep.force["right"][:, 2]
    after = rep.t >= 6.3  # the right sole lifted at 5.6 s, is planned down at 6.4 s
    landed = rep.t[after][np.flatnonzero(right[after] > 0.05 * weight)[0]]
    assert landed - 6.4 < 0.025  # 0.051 s before
    sole = rep.feet["right"][rep.t >= landed, :2]
    assert np.hypot(*np.diff(sole, axis=0).T).sum() < 2e-5  # [m] to 6.6 s: 0.032 mm before


def stress_episode(model: str, duration: float, gait: dict, weights: dict, mu: float,
                   yaw: float, vx: float, push: dict, **more) -> dict:  # fmt: skip
    """A campaign episode's scenario (``stress --export``), the keys it sets."""
    return {
        "name": "mend",
        "duration": duration,
        "robot": {"model": model},
        "gait": gait,
        "weights": {"alpha": 1e-6, "footstep": 1e-6, **weights},
        "friction": {"cone": "pyramid", "schedule": [{"t": 0.0, "mu": mu}], **more},
        "start": {"yaw": yaw},
        "command": [{"t": 0.0, "vx": vx}],
        "push": [push],
    }


def test_a_push_in_the_swings_last_sample_is_measured_before_its_touch_down():
    """Campaign episode g1-88 (seed 20261225; even 0.52 floor, forward, LIPM optimal at
    every sample) fell at 4.45 s, its arms at their torque limits: a push of 0.39 m/s
    backwards (0.52 of its capture bound) at 1.55 s, the swing's last sample. The LIPM's
    closed loop plans that sample from the pushed state and lands the right foot 197 mm
    back (0.281 m, at its DCM); the robot's push began at 1.55 s, after that sample's
    plan, so its plan first saw the push at 1.60 s, with the right sole already down
    where planned (0.484 m): the DCM (0.31 to 0.36 m) stayed behind the new stance sole's
    heel (0.392 m), 47 of 89 plans degraded. A push now ends at its time, as the LIPM's
    closed loop has it: the plan of 1.55 s sees it and the robot walks."""
    gait = {
        "sample_time": 0.05, "single_support": 0.55, "double_support": 0.25, "horizon": 34,
        "footsteps": 3, "max_step_length": 0.29, "min_step_width": 0.141,
        "max_step_width": 0.253, "double_support_zmp": "midpoint",
    }  # fmt: skip
    d = stress_episode(
        "g1", 2.5, gait, {"beta": 1.0, "gamma": 69.696, "delta": 7.502}, 0.5226,
        2.2485469869645147, 0.274, {"t": 1.55, "dvx": 0.24447540524184946,
                                    "dvy": -0.3037158251540802},
    )  # fmt: skip
    d["mpc"] = {"velocity_tracking": "stride"}
    rep = walk(parse(d), progress=False)
    assert not rep.fell, rep.fall_reason
    assert len(rep.run.degraded) == 0  # 11 to 2.5 s before
    c, s = math.cos(d["start"]["yaw"]), math.sin(d["start"]["yaw"])
    i = round(1.55 / 1e-3)
    assert c * rep.dcom[i, 0] + s * rep.dcom[i, 1] < -0.05  # [m/s] pushed when it plans
    # the plan of 1.55 s moves the landing to 0.301 m; the swing covers 110 mm of it
    landed = rep.feet["right"][round(1.7 / 1e-3), :2]
    assert c * landed[0] + s * landed[1] < 0.4  # [m] forward: 0.368 (0.484 before)
    assert rep.summary()["max_dcm_error"] < 0.1


def test_a_push_in_the_last_double_support_sample_is_measured_before_the_lift_off():
    """Campaign episode talos-221 (seed 20261225; even 0.64 floor, forward, LIPM optimal
    at every sample) fell at 6.90 s, a joint at its torque limit: a push of 0.116 m/s to
    the left (under 0.6 of its capture bound) at 4.2 s, the last sample of a double
    support. The LIPM's closed loop planned that sample's ZMP from the pushed state, on
    the left sole's outer edge, and the DCM was back over the right sole at the left's
    lift-off; the robot's plan first saw the push at the lift-off (4.25 s), its DCM 22 mm
    outside the right sole's inner edge, and every plan from 4.30 s on was degraded (53
    of 138). The same push one step earlier (2.2 s): 11 degraded plans to 2.8 s before,
    none now that a push ends at its time."""
    gait = {
        "sample_time": 0.05, "single_support": 0.75, "double_support": 0.25, "horizon": 36,
        "footsteps": 2, "max_step_length": 0.384, "min_step_width": 0.177,
        "max_step_width": 0.314, "double_support_zmp": "previous-foot",
    }  # fmt: skip
    d = stress_episode(
        "talos", 2.8, gait, {"beta": 1.0, "gamma": 22.152, "delta": 54.779}, 0.6422,
        -1.4834955045620113, 0.187, {"t": 2.2, "dvx": 0.11641633065809745,
                                     "dvy": 0.01018913983363988}, orientation="world",
    )  # fmt: skip
    rep = walk(parse(d), progress=False)
    assert not rep.fell, rep.fall_reason
    assert len(rep.run.degraded) == 0  # from 2.25 s on before
    assert rep.summary()["total_slip"] < 0.5e-3


def test_a_first_step_at_the_whole_max_step_width_is_named_before_walking_an_estimated_floor():
    """Campaign episode g1-260 (seed 20261225; an unknown 0.23 strip under the start,
    estimated, a turn whose heading passes -pi at 0.9 s; the LIPM optimal at every
    sample) fell at 2.52 s. Its plan's first step, from rest, is 0.300 m wide: the whole
    max_step_width. On the robot the DCM ran out towards the swing foot (its CoP at 33.6
    of the sole's 35 mm), the landing went to the box's corner (0.248 m ahead, 0.300 m
    wide) with the DCM 115 mm behind its centre, the next step 0.246 m back and every plan
    from 0.9 s degraded. It falls as much with a start yaw that never passes pi and
    without the strip; with max_step_width 0.34 it walks. The check that says so before
    walking was skipped on an estimated floor."""
    from slipwalk.scenario.limits import before_walking

    def g1_strip(max_step_width: float) -> dict:
        return {
            "name": "mend",
            "duration": 3.0,
            "robot": {"model": "g1"},
            "gait": {
                "sample_time": 0.1, "single_support": 0.7, "double_support": 0.2,
                "horizon": 19, "footsteps": 2, "max_step_length": 0.249,
                "min_step_width": 0.175, "max_step_width": max_step_width,
                "double_support_zmp": "midpoint", "max_step_yaw": 0.35,
            },
            "weights": {"beta": 1.0, "gamma": 69.855, "delta": 22.173},
            "friction": {
                "cone": "pyramid", "orientation": "stance", "estimate": "online",
                "schedule": [{"t": 0.0, "mu": 0.5251}],
                "ground_patch": [
                    {"x": [-0.9997, 0.1659], "y": [-0.7512, 0.4144], "mu": 0.2302},
                ],
            },
            "mpc": {"velocity_tracking": "stride"},
            "start": {"yaw": -2.7577582945560115},
            "command": [{"t": 0.0, "vx": 0.1873, "wz": -0.4267}],
        }  # fmt: skip

    (line,) = before_walking(parse(g1_strip(0.3)))
    assert line.startswith("gait.max_step_width = 0.3 m: the plan's own step 1 (landing at 0.9")
    wide = parse(g1_strip(0.34))
    assert before_walking(wide) == []
    rep = walk(wide, progress=False)
    assert not rep.fell, rep.fall_reason
    assert len(rep.run.degraded) == 0  # 17 of 25 as it fell at 0.3 m
    s = rep.summary()
    assert s["total_slip"] < 1e-3
    assert s["max_dcm_error"] < 0.02  # 110 mm as it fell


def test_a_first_step_at_the_whole_max_step_width_is_named_and_its_fall_is_the_gaits():
    """Campaign episode g1-27 (seed 20261227; an unknown drop 0.46 -> 0.14 at 2.8 s,
    estimated, a left turn at 0.285 rad/s, a push of 0.42 of its bound at 3.9 s; the LIPM
    optimal at every sample) fell at 2.32 s, before its drop and its push, recorded as
    "torque: a joint at its limit". Its plan's first step, from rest, is 0.243 m wide: the
    whole max_step_width. In the first single support the right sole's CoP sat on its inner
    edge (34 of 35 mm) while the DCM ran 52 -> 158 mm inside it; the whole-body QP, its CoM
    task weighted 1000, gave up the CoM's acceleration there rather than pay the upper
    body's moment: every plan from 0.5 s degraded, a joint at its limit from 1.13 s.
    `validate` names the width before walking (g1-260's mend), and the campaign gives that
    line as such a fall's cause. With the CoM task weighted 1e4 (the edge's mend) the same
    walk holds through its drop and its push: 0 degraded plans, the DCM within 30 mm."""
    from types import SimpleNamespace

    from slipwalk.campaign.robot import fall_cause
    from slipwalk.scenario.limits import before_walking, no_width_margin

    g1_27 = {
        "name": "mend", "duration": 6.0,
        "robot": {"model": "g1", "zmp_margin": 0.0, "momentum_length": 0.1},
        "gait": {
            "sample_time": 0.05, "single_support": 0.7, "double_support": 0.2,
            "horizon": 32, "footsteps": 2, "max_step_length": 0.16,
            "min_step_width": 0.168, "max_step_width": 0.243,
            "double_support_zmp": "midpoint", "max_step_yaw": 0.35,
        },
        "weights": {"beta": 1.0, "gamma": 35.711, "delta": 6.4, "alpha": 1e-6,
                    "footstep": 1e-6},
        "friction": {
            "cone": "pyramid", "orientation": "world", "estimate": "online",
            "schedule": [{"t": 0.0, "mu": 0.4587}],
            "ground": [{"t": 0.0, "mu": 0.4587}, {"t": 2.8, "mu": 0.1403}],
        },
        "mpc": {"velocity_tracking": "stride"},
        "start": {"yaw": 0.7598946969090612},
        "command": [{"t": 0.0, "vx": 0.0401, "wz": 0.2854}],
        "push": [{"t": 3.9, "dvx": 0.07638959321349774, "dvy": 0.013406184814219109}],
    }  # fmt: skip
    sc = parse(g1_27)
    (line,) = before_walking(sc)
    assert line.startswith("gait.max_step_width = 0.243 m: the plan's own step 1 (landing at 0.9")
    fell = SimpleNamespace(fall_time=2.32, fall_reason="pelvis tilted beyond 0.5 rad")
    ep = SimpleNamespace(push_t=3.9, push_fraction=0.42)
    assert fall_cause(fell, ep, no_width_margin(sc)) == f"plan: {line}"
    rep = walk(sc, progress=False)
    assert not rep.fell, rep.fall_reason
    assert len(rep.run.degraded) == 0  # 37 to 2.32 s with the CoM task at 1000
    assert rep.summary()["max_dcm_error"] < 0.03  # 98 mm as it fell


def test_the_joints_that_carry_talos_are_its_legs_and_torso():
    """A fall's torque cause counts the joints on the chains from the base to the soles and
    the torso; the arms', head's and grippers' (limits 1 to 45 N m) are the limbs'."""
    from slipwalk.physics.humanoid.measure import support_joints
    from slipwalk.physics.humanoid.model import build_model
    from slipwalk.physics.humanoid.robots import TALOS

    model = build_model(TALOS, actuators="torque")
    names = [model.actuator(k).name for k in range(model.nu)]
    carried = {n for n, s in zip(names, support_joints(model, TALOS), strict=True) if s}
    legs = {f"leg_{s}_{j}_joint" for s in ("left", "right") for j in range(1, 7)}
    assert carried == legs | {"torso_1_joint", "torso_2_joint"}


def test_a_fall_with_only_the_arms_at_their_torque_limit_is_not_named_a_joints_limit():
    """Campaign episode talos-36 (seed 20261231, 400 episodes: a tracked footstep plan,
    single support 0.7 s, double 0.1 s, gamma 33.2; a push of 0.50 of its bound at 2.5 s;
    the LIPM optimal at every sample) fell at 5.35 s, recorded as "torque: a joint at its
    limit on 100% of the last second's ticks". No leg or torso joint was: leg_right_3 for
    16 ticks at 4.9 s, every other below 0.75 of its limit. The joints at theirs were the
    arms' (shoulder roll 22 N m, elbow 18), the head's and the grippers' (1 N m), from 2.6 s:
    the push's recovery plans the ZMP on the toe (the LIPM for 5 samples, the robot, re-
    planning from its state, for 27), where the QP can put the CoP only 4 mm short of the
    edge (the heel corners keep their least force) and the DCM law asks beyond it; the QP
    spends the arms on the moment the CoP cannot give. Without the push, with a push of 0.40
    of its bound, with double_support 0.2 or gamma 100 it walks; without its drop to 0.27,
    with its widest steps narrowed to 0.22 m, or a zmp_margin of 5 or 10 mm it falls. That
    was with the CoM task weighted 1000 (the QP priced the upper body's moment above the
    CoM's acceleration on a sole edge); weighted 1e4, the default now, it walks. The fall
    named here is walked with the single support's corners at the least force they had
    (``single_min_force`` 0.04)."""
    from types import SimpleNamespace

    from slipwalk.campaign.robot import fall_cause
    from slipwalk.physics.humanoid import HumanoidParams
    from slipwalk.physics.humanoid.wbc.controller import TorqueParams

    footsteps = [
        (0.246889, 0.059107, -0.288602), (0.377902, -0.302331, -0.361017),
        (0.705819, -0.080615, -0.433431), (0.812473, -0.394129, -0.505846),
        (1.131218, -0.290189, -0.578261), (1.183792, -0.627635, -0.650675),
        (1.501857, -0.587002, -0.72309), (1.489207, -0.9466, -0.795505),
    ]  # fmt: skip
    sc = parse({
        "name": "talos-36", "duration": 6.5,
        "robot": {"model": "talos", "controller": "torque"},
        "gait": {
            "sample_time": 0.1, "single_support": 0.7, "double_support": 0.1, "horizon": 13,
            "footsteps": 2, "max_step_length": 0.364, "min_step_width": 0.181,
            "max_step_width": 0.331, "double_support_zmp": "previous-foot",
        },
        "weights": {"beta": 1.0, "gamma": 33.199, "delta": 0.566},
        "friction": {"cone": "pyramid", "orientation": "stance", "schedule": [
            {"t": 0.0, "mu": 0.627}, {"t": 4.1, "mu": 0.2708}, {"t": 5.1, "mu": 0.8896}]},
        "start": {"yaw": -0.21618751021667082},
        "footstep_plan": {"mode": "track"},
        "footstep": [{"x": x, "y": y, "yaw": w} for x, y, w in footsteps],
        "push": [{"t": 2.5, "dvx": 0.2379471671916058, "dvy": -0.10236740237765554}],
    })  # fmt: skip
    torque = TorqueParams(com=1000.0, single_min_force=0.04)
    rep = walk(sc, progress=False, params=HumanoidParams(torque=torque))
    assert rep.fell and 5.2 < rep.fall_time < 5.5
    assert rep.torque_usage.max() >= 0.999
    legs = rep.joint_usage[:, rep.support_joints]
    # one burst under 0.1 s, 0.4 s or more before the fall: 16 ticks at 4.90 s (leg_right_3);
    # with the lift-off's wait bounded by the turned swing's real travel, 58 at 4.42 s
    burst = rep.t[legs.max(axis=1) >= 0.999]
    assert np.ptp(burst) < 0.1 and burst.max() <= rep.fall_time - 0.4, burst
    ep = SimpleNamespace(push_t=2.5, push_fraction=0.5031)
    cause = fall_cause(rep, ep, "")
    assert cause.startswith("upper body: arm_"), cause
    assert "no leg or torso joint at its limit" in cause
    held = walk(sc, progress=False)  # the CoM task at 1e4
    assert not held.fell, held.fall_reason
    assert held.summary()["total_slip"] < 1e-3


TALOS_175 = """
name = "talos-175"
duration = 5.0
[robot]
model = "talos"
com_height = 0.88
foot_length = 0.21
foot_width = 0.13
mass = 90.272
controller = "torque"
friction_margin = 0.9
momentum_length = 0.1
zmp_margin = 0.0
[gait]
sample_time = 0.1
single_support = 0.6
double_support = 0.1
horizon = 12
footsteps = 2
max_step_length = 0.363
min_step_width = 0.187
max_step_width = 0.301
double_support_zmp = "midpoint"
max_step_yaw = 0.35
min_single_support = 0.2
max_single_support = 0.8
min_double_support = 0.0
[weights]
beta = 1.0
gamma = 60.823
delta = 6.328
alpha = 1e-06
footstep = 1e-06
[friction]
cone = "pyramid"
facets = 4
orientation = "world"
schedule = [ { t = 0.0, mu = 0.837 } ]
estimate = "off"
[[friction.patch]]
x = [ -0.0208, 1.1617 ]
y = [ -0.5912, 0.5912 ]
mu = 0.1128
[mpc]
terminal_constraint = false
friction_constraints = true
velocity_tracking = "sample"
step_timing = "fixed"
[start]
x = 0.0
y = 0.0
yaw = 0.0
[footstep_plan]
mode = "track"
weight = 1000.0
[[command]]
t = 0.0
vx = 0.0
vy = 0.0
wz = 0.0
[[push]]
t = 3.6
dvx = 0.2907473255211473
dvy = -0.017912356147910317
"""
TALOS_175_STEPS = [  # (x, y, yaw) of the episode's footstep plan, from the left
    (0.26274, 0.109576, -0.013253), (0.522105, -0.146832, -0.026505),
    (0.792382, 0.133935, -0.039758), (1.046563, -0.086439, -0.053011),
    (1.321708, 0.140377, -0.066263), (1.565542, -0.153234, -0.079516),
    (1.849563, 0.103373, -0.092769), (2.093074, -0.115505, -0.106022),
    (2.384046, 0.135833, -0.119274),
]  # fmt: skip


# the walk is cut at 5 s, before the plan's last two steps: the horizon still sees them
@pytest.mark.filterwarnings("ignore:footstep\\[7\\] to footstep\\[8\\]")
def test_a_trailing_swing_knee_is_kept_off_straight_and_its_sole_lifts():
    """Campaign episode talos-175 (seed 20261231; a 0.113 patch, a footstep plan tracked,
    pushed 26.3 N s forward at 3.6 s, 0.59 of its capture bound): after the push the hip
    ran 0.25 m ahead of the trailing left sole at its lift-off (4.3 s), the swing leg
    stretched to its full length (the knee 0.44 -> 0 rad by 4.40 s, onto its stop) and
    there, at the leg's singularity, no joint acceleration shortens it: the QP gave the
    sole -0.8 to -2.7 m/s² upwards against the +6 to +30 it was asked, the straight leg
    swung about the hip as a pendulum, the sole rose 12 mm at most (the reference 50) and
    its toe hit the floor at 4.57 s; in the swing's second half that read as a touch-down,
    0.42 m short of the target (1.571 for 1.995 m). The QP's range bound now keeps a
    swinging leg's knee ``knee_margin`` (0.1 rad) bent: the knee stops at 0.14 rad, bends
    to 1.04 rad in mid-swing, the sole rises 44 mm and lands 7 mm from its target."""
    import tomllib

    from slipwalk.scenario import parse

    d = tomllib.loads(TALOS_175)
    d["footstep"] = [{"x": x, "y": y, "yaw": yaw} for x, y, yaw in TALOS_175_STEPS]
    rep = walk(parse(d), progress=False)
    fs = rep.run.footsteps
    j = int(np.flatnonzero(np.isclose(fs["t_land"], 4.9))[0])  # step 7, the left foot
    assert fs["side"][j] == "left"
    k = round(4.8 / 0.1)  # the swing's last sample: the target it landed on
    target = np.array([rep.run.samples["target_x"][k], rep.run.samples["target_y"][k]])
    assert np.hypot(fs["x"][j] - target[0], fs["y"][j] - target[1]) < 0.03  # 0.42 m before
    swing = (rep.t > 4.3) & (rep.t < 4.9)
    assert rep.feet["left"][swing, 2].max() > 0.03  # [m] 12 mm before


def g1_17() -> dict:
    """G1 campaign episode 17 of seed 20261231, its first 4.3 s."""
    gait = {
        "sample_time": 0.1, "single_support": 0.5, "double_support": 0.3, "horizon": 13,
        "footsteps": 2, "max_step_length": 0.251, "min_step_width": 0.149,
        "max_step_width": 0.274, "double_support_zmp": "midpoint",
    }  # fmt: skip
    push = {"t": 2.3, "dvx": -0.12040096998618134, "dvy": -0.07637963259204272}
    drop = [{"t": 0.0, "mu": 0.3659}, {"t": 3.1, "mu": 0.183}]
    d = stress_episode(
        "g1", 4.3, gait, {"beta": 1.0, "gamma": 43.699, "delta": 1.517}, 0.3659,
        2.9657167375646845, 0.2803, push, orientation="stance", schedule=drop,
    )  # fmt: skip
    d["command"][0]["wz"] = 0.3901
    d["mpc"] = {"velocity_tracking": "stride"}
    return d


def test_a_g1_swing_from_its_full_reach_keeps_its_knee_bent_and_walks():
    """G1 campaign episode 17 (seed 20261231; turning past pi, a known drop to 0.183 at
    3.1 s, pushed 4.75 N s at 2.3 s, 0.23 of its bound): the push's recovery step took the
    whole reach, the next swing started at the leg's full length (0.641 m hip to ankle), its
    knee sat on its stop (-0.090 rad) from 2.825 to 2.875 s, the sole rose 10 of its 50 mm,
    dragged and was taken as landed 0.2 m short, 0.086 m behind the other sole; the plans
    degraded from 3.2 s, the ankle pitch saturated and G1 fell at 4.00 s. With the swing
    knee kept ``knee_margin`` bent it walks (1.0 mm of slip to 4.3 s)."""
    from slipwalk.scenario import parse

    rep = walk(parse(g1_17()), progress=False)
    assert not rep.fell, rep.fall_reason
    assert int(np.sum(rep.run["degraded"])) == 0


def test_a_swinging_legs_knee_is_bounded_its_margin_off_straight_and_a_held_legs_is_not():
    from slipwalk.physics.humanoid import G1, TALOS, build_model
    from slipwalk.physics.humanoid.wbc import TorqueController, TorqueParams

    for desc in (TALOS, G1):
        model = build_model(desc, 1.0, actuators="torque")
        for margin in (0.1, 0.0):
            ctl = TorqueController(model, desc, TorqueParams(knee_margin=margin))
            for side, name in desc.knees.items():
                j = model.joint(name).id
                d = int(model.jnt_dofadr[j]) - 6
                low, high = model.jnt_range[j]  # straight at 0, bending positive
                for held, q_min in (
                    (("right", "left"), low), ((side,), low),
                    ((), max(margin, low) if margin else low),
                ):  # fmt: skip
                    assert ctl._ranges[held][0][d] == q_min
                    assert ctl._ranges[held][1][d] == high


T2_FOOTSTEPS = [
    (-0.246861, -0.080016, 2.929898), (-0.427102, 0.221491, 2.799302),
    (-0.720716, 0.111217, 2.668705), (-0.808751, 0.465133, 2.538108),
    (-1.149066, 0.393532, 2.407512), (-1.183968, 0.712465, 2.276915),
    (-1.518008, 0.742449, 2.146318), (-1.43283, 1.083283, 2.015722),
]  # fmt: skip


def test_the_corners_least_force_leaves_the_plans_edge_zmp_within_the_qps_reach():
    """Campaign episode talos-2 (seed 20261231, 40 episodes: a tracked footstep plan, no
    push, its floor's drop at 4.8 s not reached here) fell at 3.90 s with the CoM task
    weighted 1e4, "upper body", and walked at 1000. Through every single support the plan's
    ZMP rides the sole's inner edge (62 to 65 mm off its centre); each corner's least force
    (then 0.04 of the weight over 4, in single support too) kept the QP's CoP 2.6 mm short
    of the edge, 2.3 N m of moment the CoM task, at 1e4, asked of the arms all single
    support long (1000 gave up 0.03 m/s² of CoM acceleration instead): the arms wound out
    0.9 then 1.6 rad from their posture, reached their stops at 3.0 and 3.6 s, ran at their
    torque limits and threw the torso over. Where the desired ZMP lies beyond that reach
    the one sole on the floor's corners now yield, down to ``single_min_force`` (0.01: the
    CoP reaches 0.65 mm from the edge): the arms stay near their posture (2.46 rad at 0.04
    without the floor estimate, which then stands to 4.2 s) and it walks."""
    sc = parse({
        "name": "talos-2", "duration": 4.2,
        "robot": {"model": "talos", "controller": "torque"},
        "gait": {
            "sample_time": 0.1, "single_support": 0.6, "double_support": 0.2, "horizon": 18,
            "footsteps": 3, "max_step_length": 0.338, "min_step_width": 0.183,
            "max_step_width": 0.281, "double_support_zmp": "midpoint",
        },
        "weights": {"beta": 1.0, "gamma": 18.615, "delta": 67.054},
        "friction": {
            "cone": "pyramid", "schedule": [{"t": 0.0, "mu": 0.5302}],
            "ground": [{"t": 0.0, "mu": 0.5302}, {"t": 4.8, "mu": 0.1721}],
            "estimate": "online",
        },
        "start": {"yaw": 3.06049512749504},
        "footstep_plan": {"mode": "track"},
        "footstep": [{"x": x, "y": y, "yaw": w} for x, y, w in T2_FOOTSTEPS],
    })  # fmt: skip
    arms: list[float] = []

    def frame(model, data, t):
        if not arms:
            frame.adr = [
                model.joint(k).qposadr[0] for k in range(model.njnt)
                if model.joint(k).name.startswith("arm_")
            ]  # fmt: skip
            frame.q0 = data.qpos[frame.adr].copy()  # the start: the posture task's
        arms.append(float(np.abs(data.qpos[frame.adr] - frame.q0).max()))

    rep = walk(sc, progress=False, frame=frame)
    assert not rep.fell, rep.fall_reason
    assert max(arms) < 1.0, max(arms)


# its export, less the keys at their defaults (the same Scenario)
TALOS_23 = """
name = "talos-23"
duration = 4.9
[robot]
model = "talos"
[gait]
sample_time = 0.1
single_support = 0.5
double_support = 0.1
horizon = 10
footsteps = 2
max_step_length = 0.39
min_step_width = 0.19
max_step_width = 0.313
double_support_zmp = "previous-foot"
[weights]
beta = 1.0
gamma = 12.765
delta = 4.465
[friction]
cone = "pyramid"
facets = 4
orientation = "stance"
schedule = [ { t = 0.0, mu = 0.3627 } ]
estimate = "online"
[[friction.ground_patch]]
x = [ -1.4086, -0.3542 ]
y = [ -0.4026, 0.6518 ]
mu = 0.1807
[mpc]
velocity_tracking = "stride"
[start]
yaw = 3.001171648735309
[[command]]
t = 0.0
vx = 0.1935
vy = 0.0
wz = 0.1829
[[push]]
t = 3.7
dvx = -0.08756218766414371
dvy = 0.16760198563317555
"""


def test_a_slide_under_a_push_is_read_at_the_most_friction_its_streak_read():
    """Talos campaign episode 23 (seed 20270101; an unknown 0.1807 strip, estimated on line,
    turning past pi, pushed 17.1 N s at 3.69 s in double support, 0.48 of its capture
    bound) fell at 4.83 s, its arms at their torque limits. The push slid both soles; their
    contacts chattered (the right sole's load 165 to 677 N tick to tick, its CoP jumping
    onto its edges), and the friction each reading of the slide gave lay between 0.134 and
    0.180, never above the floor's 0.1807 (contact_motion's bound). The estimator kept the
    least of each streak: the MPC was told 0.142 from 3.7 s and 0.128 from 3.8 s, below
    what the push's recovery needs (the same walk told 0.128 in advance falls at 4.69 s;
    told 0.1807 it walks, force ratio 0.126 at most), every plan from 3.8 s degraded (11),
    the desired ZMP left the stance sole from 4.0 s and the arms saturated making up the
    moment. A slide is now read at the most of its streak: the MPC is told 0.171 (0.95 of
    0.1799) and the walk goes on."""
    import tomllib

    from slipwalk.scenario import parse

    rep = walk(parse(tomllib.loads(TALOS_23)), progress=False)
    assert not rep.fell, rep.fall_reason
    assert int(np.sum(rep.run["degraded"])) == 0  # 11 of 49 before
    slips = rep.estimate.estimator.slips
    assert slips and all(s.ratio <= 0.1807 + 1e-3 for s in slips)  # never above the floor's
    k = round(3.8 / 0.1)
    told = np.asarray(rep.run["mu_av"], dtype=float)[k]
    assert 0.9 * 0.1807 < told <= 0.1807  # 0.1277 before


# campaign seed 20270101's Talos episode 136, less the keys at their defaults, to 5.6 s
TALOS_136 = """
name = "talos-136"
duration = 5.6
[robot]
model = "talos"
[gait]
sample_time = 0.1
single_support = 0.6
double_support = 0.2
horizon = 17
footsteps = 2
max_step_length = 0.306
min_step_width = 0.185
max_step_width = 0.33
[weights]
gamma = 11.528
delta = 2.664
[friction]
orientation = "world"
schedule = [ { t = 0.0, mu = 0.5068 } ]
[[friction.patch]]
x = [ -0.4898, 0.9683 ]
y = [ -0.1335, 1.3247 ]
mu = 0.2083
[start]
yaw = 1.188827544912904
[[command]]
t = 0.0
vx = -0.1646
[[push]]
t = 3.8
dvx = 0.17009231997159827
dvy = 0.4234339751658166
"""


def test_a_swing_re_aimed_late_by_a_push_is_lifted_again_and_lands_nearer_its_target():
    """Talos campaign episode 136 (seed 20270101; walking backwards, pushed 41 N s at 3.8 s,
    0.46 of its capture bound, 0.4 s into a 0.6 s swing) fell at 5.13 s: the push re-aimed
    the swing 0.32 m with 0.2 s left, the sole on its way down scuffed the floor 4 to 7 mm
    up, was taken as landed 0.197 m from the plan's target, and no plan held after. The
    swing is now lifted again (`SwingParams.relift`, a 17 mm sextic over the 0.2 s left at
    `SwingParams.relift_acceleration`): it lands 0.119 m from the target and the walk goes on."""
    import tomllib

    rep = walk(parse(tomllib.loads(TALOS_136)), progress=False)
    assert not rep.fell, rep.fall_reason  # fell at 5.126 s before
    run, fs = rep.run, rep.run.footsteps
    j = int(np.argmin(np.abs(np.asarray(fs["t_land"]) - 4.0)))  # the pushed swing's landing
    k = round(4.0 / 0.1) - 1  # the last plan before it
    off = math.hypot(fs["x"][j] - run["target_x"][k], fs["y"][j] - run["target_y"][k])
    assert off < 0.15, off  # 0.197 m before


# campaign seed 20270202's G1 episode 26, less the keys at their defaults, to 4.2 s
G1_26 = """
name = "g1-26"
duration = 4.2
[robot]
model = "g1"
[gait]
sample_time = 0.05
single_support = 0.45
double_support = 0.3
horizon = 35
footsteps = 3
max_step_length = 0.292
min_step_width = 0.146
max_step_width = 0.252
min_single_support = 0.2
max_single_support = 0.8
min_double_support = 0.0
[weights]
gamma = 20.841
delta = 15.948
[friction]
schedule = [ { t = 0.0, mu = 0.576 }, { t = 3.15, mu = 0.0932 } ]
[mpc]
step_timing = "adaptive"
[[command]]
t = 0.0
vx = -0.0864
[[push]]
t = 3.2
dvx = -0.3187891733156507
"""


def test_adaptive_timing_plans_no_swing_faster_than_the_leg_lands_at_rest():
    """G1 campaign episode 26 (seed 20270202; walking backwards, the floor down to 0.093 at
    3.15 s, pushed 0.32 m/s backwards at 3.2 s) slid 2.9 mm: the recovery step's plan ended
    the double support at once and swung the sole 0.24 m in the shortest single support,
    0.2 s (a quintic peaking at 35 m/s²); it met the floor 9 mm short of its target,
    moving 0.3 m/s, and slid at mu. A timing whose swing peaks above the leg's 20 m/s²
    (`SWING_ACCELERATIONS`) is now left for one the leg can swing (`StepClock.fits`)."""
    import tomllib

    from slipwalk.mpc.timing import QUINTIC_PEAK
    from slipwalk.params import SWING_ACCELERATIONS
    from slipwalk.physics.replay import contacts

    rep = walk(parse(tomllib.loads(G1_26)), progress=False)
    assert not rep.fell, rep.fall_reason
    fs = rep.run.footsteps
    t, x, y = (np.asarray(fs[c], dtype=float) for c in ("t_land", "x", "y"))
    j = int(np.flatnonzero(t > 3.2)[1])  # the second step after the push: the recovery
    d = math.hypot(x[j] - x[j - 2], y[j] - y[j - 2])  # the swing's travel [m]
    lift = next(t_off for i, _, _, t_off in contacts(rep.run) if i == j - 2)
    single = t[j] - lift  # [s] its single support: 0.2 s before
    assert QUINTIC_PEAK * d / single**2 <= SWING_ACCELERATIONS["g1"], (d, single)
    assert rep.summary()["total_slip"] < 2e-3  # 2.90 mm before


# campaign seed 20270303's G1 episode 188, less the keys at their defaults and its push, to
# 4.6 s: a footstep plan turning 0.24 rad a step, tracked, across a known 0.0985 patch
G1_188 = {
    "name": "g1-188", "duration": 4.6, "robot": {"model": "g1"},
    "gait": {"sample_time": 0.05, "single_support": 0.5, "double_support": 0.3, "horizon": 26,
             "max_step_length": 0.279, "min_step_width": 0.177, "max_step_width": 0.266},
    "weights": {"gamma": 87.523, "delta": 61.751},
    "friction": {"schedule": [{"t": 0.0, "mu": 0.3886}], "orientation": "world",
                 "patch": [{"x": [0.0925, 0.9538], "y": [-0.4306, 0.4306], "mu": 0.0985}]},
    "footstep_plan": {"mode": "track"},
    "footstep": [
        {"x": x, "y": y, "yaw": yaw} for x, y, yaw in (
            (0.207019, 0.109171, 0.238625), (0.461086, -0.059422, 0.47725),
            (0.535145, 0.248054, 0.715876), (0.81844, 0.237795, 0.954501),
            (0.772788, 0.523823, 1.193126), (1.068587, 0.629189, 1.431751),
            (0.906039, 0.860973, 1.670377), (1.085621, 1.086965, 1.909002),
            (0.841245, 1.220463, 2.147627), (0.9444, 1.534562, 2.386252),
            (0.617338, 1.489203, 2.624877), (0.535885, 1.764896, 2.863503),
        )
    ],
}  # fmt: skip


def test_a_turned_plans_lift_off_waits_for_its_zmp_as_long_as_its_real_swing_allows():
    """G1 campaign episode 188 (seed 20270303) fell at 5.43 s: the outer foot's lift-off
    may wait for the plan's ZMP to enter the stance sole (15 to 36 cm outside it at the
    planned lift-off on this turned plan) only while the swing still covers its travel at
    `swing_speed`; that travel was taken as twice the feet's distance along the stance
    sole, 0.49 m where the swing's was 0.45 m, so the waits were 0.011, 0.011 and 0 s where
    the ZMP needed 0.05 s. The robot's CoP sat on the sole's corner, its state left the
    plan's and its re-plans degraded on the 0.0985 patch (18 of 92 samples to 4.6 s). The
    travel is now the swing's own, from where the sole rests to the plan's target. The walk
    keeps the whole sole, the case the mend was measured on: with G1's default
    `toe_margin` (a shorter front, later) 4 of 92 plans degrade and it walks, 0.48 mm."""
    whole = {**G1_188, "robot": {**G1_188["robot"], "toe_margin": 0.0}}
    rep = walk(parse(whole), progress=False)
    assert not rep.fell, rep.fall_reason
    degraded = int(np.count_nonzero(np.asarray(rep.run["degraded"], dtype=bool)))
    assert degraded <= 2, degraded  # 18 of 92 before (1 now)
    assert rep.summary()["total_slip"] < 0.8e-3  # 1.05 mm before (0.49 now)
