"""The cone holds in the physics (issue 24, item 4): the friction the torque controller
is given (``friction_margin`` times the told mu, per sole) bounds the force ratio that
MuJoCo measures, outside touch-down transients.

Skipped without ``slipwalk[humanoid]``. The QP's own bounds are checked standing (0.1 s);
the physics on two short walks (3 s) of the kind that broke it.
"""

import dataclasses

import numpy as np
import pytest

pytest.importorskip("mujoco")
pytest.importorskip("cmeel")

import mujoco  # noqa: E402

from slipwalk.params import GRAVITY  # noqa: E402
from slipwalk.physics.humanoid import TALOS, build_model, walk  # noqa: E402
from slipwalk.physics.humanoid.model import FEET, standing  # noqa: E402
from slipwalk.physics.humanoid.wbc import TickReference, TorqueController  # noqa: E402
from slipwalk.scenario import parse  # noqa: E402


def pushed_forward(mu: float, ticks: int = 100):
    """Talos standing on a floor of friction ``mu``, its CoM asked forward at 0.2 g (beyond
    the cone: the QP rides it, the CoP at the heels); yields the controller each tick."""
    model = build_model(TALOS, mu, actuators="torque")
    data = mujoco.MjData(model)
    data.qpos[:] = standing(model, TALOS)
    mujoco.mj_forward(model, data)
    ctl = TorqueController(model, TALOS)
    ref = TickReference()
    for s in FEET:
        ref.soles[s].position[:] = data.site_xpos[model.site(f"{s}_sole").id]
        ref.soles[s].mu = mu
    for _ in range(ticks):
        mujoco.mj_step1(model, data)
        ref.com[:] = data.subtree_com[0]
        ref.zmp[:] = ref.com[:2] - np.array([0.2 * GRAVITY / ctl.omega**2, 0.0])
        data.ctrl[:] = ctl.step(data, ref)
        mujoco.mj_step2(model, data)
        yield ctl


def test_inscribed_polygons_keep_each_soles_total_within_the_margin_cone():
    # forward is a vertex direction of the octagons: circumscribed about the margin's
    # circle, they let each sole's total ratio reach mu' / cos(pi / 8) = 1.08 mu' (the
    # issue's held-out walk asked 1.073 of the cone on ice). Inscribed, it stays within
    # mu', and reaches what the corners' apexes at f_min leave of it, mu' (1 - 4 f_min / F_z)
    reached = 0.0
    for ctl in pushed_forward(0.13):
        f_min = ctl.params.min_force * ctl.weight / 4
        for s in FEET:
            f = ctl.forces(s).sum(axis=0)
            ratio = np.hypot(f[0], f[1]) / f[2]
            assert ratio <= ctl.mu_cone[s] * (1 + 1e-9)
            reached = max(reached, ratio / (ctl.mu_cone[s] * (1 - 4 * f_min / f[2])))
    assert reached > 0.98


def test_a_barely_pressed_corner_holds_no_friction():
    # the CoP at the heels: the toes at their least normal force f_min carry no tangential
    # force (each corner's cone has its apex at f_min), and every corner stays within
    # mu' (f_z - f_min); the heels carry the friction
    toes = 0
    for ctl in pushed_forward(0.13):
        f_min = ctl.params.min_force * ctl.weight / 4
        for s in FEET:
            f = ctl.forces(s)
            ft = np.hypot(f[:, 0], f[:, 1])
            assert np.all(ft <= ctl.mu_cone[s] * (f[:, 2] - f_min) + 1e-6)
            front = ctl.sole[:, 0] > 0  # corners in the sole's frame
            at_min = front & (f[:, 2] < f_min + 1e-6)
            toes += int(np.sum(at_min))
            assert np.all(ft[at_min] < 1e-6)
    assert toes > 100  # the toes were at f_min for most of the ticks


def ice_walk(robot: str) -> dict:
    """delta 1 (the plan rides the told cone), the default double-support ZMP (it stays
    on the previous foot: the new sole carries a few percent of the weight), known ice
    from the start, 3 s."""
    if robot == "talos":
        gait = {"single_support": 0.6, "horizon": 16, "max_step_length": 0.35,
                "min_step_width": 0.17}  # fmt: skip
        mu, vx = 0.13, 0.4
    else:
        gait = {"single_support": 0.5, "horizon": 14, "max_step_length": 0.25,
                "min_step_width": 0.16}  # fmt: skip
        mu, vx = 0.1, 0.3
    return {
        "name": f"{robot}-ice-delta-1",
        "duration": 3.0,
        "robot": {"model": robot},
        "gait": {
            "sample_time": 0.1,
            "double_support": 0.2,
            "footsteps": 2,
            "max_step_width": 0.30,
            **gait,
        },  # fmt: skip
        "weights": {"beta": 1.0, "gamma": 100.0, "delta": 1.0},
        "friction": {"cone": "pyramid", "schedule": [{"t": 0.0, "mu": mu}]},
        "command": [{"t": 0.0, "vx": vx}],
    }


def cone_usage(rep) -> float:
    """max over loaded ticks outside the touch-down windows of the measured ratio over
    the cone the controller was given, friction_margin x told mu (a known floor: the
    floor's mu under each sole, as the forces met it)."""
    margin = rep.run.scenario.params.robot.friction_margin
    told = np.column_stack([rep.mu_feet[s] for s in FEET])
    return float(np.nanmax(rep.steady_ratio() / (margin * told)))


@pytest.mark.parametrize("robot", ["talos", "g1"])
def test_a_light_sole_in_double_support_stays_within_its_cone(robot):
    # the new sole in double support carried 8-10 % of the weight on one corner with the
    # total's ratio (0.9 mu'); MuJoCo's soft contact lifted the others off, it pivoted
    # about that corner and slid at mu: measured 1.11 of the cone (mu itself) at every
    # double support's end. The cones' apex at f_min leaves a light sole the margin
    # mu' 4 f_min / F_z against those few newtons.
    rep = walk(parse(ice_walk(robot)), progress=False, controller="torque")
    assert not rep.fell, rep.fall_reason
    assert cone_usage(rep) <= 1.0
    assert rep.summary()["total_slip"] < 0.35e-3  # [m] 0.4 to 0.7 mm when it slid
    # the campaign's metric: each force against the cone its commands were given, outside
    # the windows of the measured touch-downs (of either sole), one at every landing
    assert rep.summary()["max_cone_usage"] <= 1.0
    td = rep.touchdowns()
    for t in rep.run.footsteps["t_land"][1:]:
        if t < rep.t[-1] - 0.1:
            assert td[np.abs(rep.t - t) < 0.05].any(), t


def test_a_lifting_sole_is_unloaded_from_a_corners_share_of_the_weight():
    # the lift ramp capped each corner from max_force (the whole weight per corner): it
    # bound only in its last ticks, and a sole still carrying 9 % of the weight when its
    # lift-off waited for the plan's ZMP dropped it in two, the stance sole's ratio 1.1 of
    # its cone on g1-walk's ice (from 5.19 s, at every lift-off)
    from slipwalk.physics.humanoid.wbc.contact import ContactSwitch
    from slipwalk.physics.humanoid.wbc.reference import SoleReference
    from slipwalk.scenario import load

    sw = ContactSwitch(1e-3, 1000.0, 0.05, 0.03, 0.05, 10.0, 0.05, lift_from=80.0)
    soles = {s: SoleReference() for s in FEET}
    soles["right"].liftoff_in = 0.025
    sw.update(soles, {"right": 100.0, "left": 100.0})
    assert sw.cap["right"] == pytest.approx(40.0) and sw.cap["left"] == 1000.0
    sc = dataclasses.replace(load("g1-walk"), duration=6.0)
    rep = walk(sc, progress=False)
    assert not rep.fell
    assert rep.summary()["max_cone_usage"] <= 1.0


def weak_turn() -> dict:
    """A fresh user's Talos walk (gamma 0.3, delta 0.5, 0.4 m/s turning 0.35 rad/s on
    0.6), its first second and a little: the first stance sole's lift-off at 1.0 s."""
    return {
        "name": "e-weak2",
        "duration": 1.2,
        "robot": {"model": "talos"},
        "gait": {
            "sample_time": 0.1,
            "single_support": 0.6,
            "double_support": 0.2,
            "horizon": 16,
            "max_step_length": 0.35,
            "min_step_width": 0.17,
            "max_step_width": 0.30,
            "double_support_zmp": "midpoint",
        },  # fmt: skip
        "weights": {"gamma": 0.3, "delta": 0.5},
        "friction": {"schedule": [{"t": 0.0, "mu": 0.6}]},
        "command": [{"t": 0.0, "vx": 0.4, "wz": 0.35}],
    }


def test_a_lifting_soles_last_newtons_are_a_lift_off_transient():
    # the first stance sole's lift ramp ends at 1.0 s: 4 ms before it the QP asks 88.6 N
    # at ratio 0.28 (its corners at most 0.32 of 0.54); MuJoCo's corners, a few
    # micrometres deep, pop in and out of contact (the CoP from heel to toe edge in one
    # tick) and give 49.8 N (5.6 % of the weight, min_load 5 %) at 0.600, the floor's mu.
    # It was the walk's worst force ratio ("100 %: contact 0 ... at 1.00 s") and its
    # max_cone_usage (1.11); the steady worst is 0.19 of mu. That was with the CoM task
    # weighted 1000, kept here: at 1e4 (the default now) this lift-off stays at 0.56 of the
    # cone, and the test is of how a lift-off's pop is counted, not of the controller. So is
    # the single support's least corner force (0.04 then; at 0.01 the pop carried 88 N).
    from slipwalk.physics.humanoid import HumanoidParams
    from slipwalk.physics.humanoid.wbc.controller import TorqueParams
    from slipwalk.physics.validation import reached_mu, worst_contact

    old = HumanoidParams(torque=TorqueParams(com=1000.0, single_min_force=0.04))
    rep = walk(parse(weak_turn()), progress=False, params=old)
    assert not rep.fell
    right = rep.ratio("right") / rep.mu_feet["right"]
    at = np.flatnonzero((rep.t > 0.9) & (rep.t < 1.0) & (right > 0.99))
    assert len(at) and rep.liftoffs()[at].all() and not rep.touchdowns()[at].any()
    assert np.all(rep.force["right"][at, 2] < 0.07 * rep.weight)
    s = rep.summary()
    assert s["max_cone_usage"] <= 1.0 and s["max_usage"] < 0.5
    assert s["max_touchdown_cone_usage"] > 1.1  # every loaded tick still counts there
    # what a user reads: the steady worst, then the transient at mu, said apart (not
    # warned of: a touch-down skids at mu on every walk, the bundled ones too)
    w, tr = worst_contact(rep), rep.worst_transient()
    assert w["usage"] == pytest.approx(s["max_usage"]) and not rep.transients()[rep.t == w["t"]]
    assert tr["usage"] >= 0.99 and tr["usage"] == pytest.approx(s["max_transient_usage"])
    assert reached_mu(w) == ""
    assert "reached the floor's friction" in reached_mu({**w, "usage": 1.0})


def rear_sole_walk() -> dict:
    """A fresh user's G1 walk (0.25 m/s on 0.56, the double-support ZMP at the midpoint,
    single support 0.5 s, double 0.2 s), its first second: the left sole lands at 0.7 s
    and the rear (right) one unloads until its lift-off at 0.9 s."""
    return {
        "name": "g1-ds",
        "duration": 1.0,
        "robot": {"model": "g1"},
        "gait": {"single_support": 0.5, "double_support": 0.2, "double_support_zmp": "midpoint"},
        "mpc": {"step_timing": "fixed"},
        "friction": {"schedule": [{"t": 0.0, "mu": 0.56}]},
        "command": [{"t": 0.0, "vx": 0.25}],
    }


def test_a_corner_at_zero_depth_carries_little_force():
    # MuJoCo's contact reference acceleration leaves out the velocity product Jdot qd of
    # the contact point: G1's rear sole late in double support, its leg turning over it
    # (Jdot qd 4.2 m/s² up at 0.748 s), was held at zero depth by about Jdot qd (1 - dt /
    # (0.95 tc)) / R, R = (1 - dmin) / dmin x the foot's inverse mass: 33 N per corner at
    # MuJoCo's dmin 0.9. Its corners, asked 30 to 40 N by a smooth QP, left the contact
    # with it and came back the next tick (the sole's normal force 172, 180, 168, 157,
    # 169 N, the QP's 178 to 164; up to 121 N from one tick to the next); two corners left
    # alone slid at mu, 1.11 of the cone at 0.775 s, 125 ms before the lift-off. The
    # ankle (9 of 35 N m) and the QP (its corners smooth, the CoP inside) were not the cause.
    # Opt-in, not the default: at 0.7 over 10 um talos-s2's last landing on ice slides
    # 0.036 mm (test_robot_mends, 0.020) and a grippy Talos walk's ratio reaches 0.331
    # (test_humanoid, 0.3)
    from slipwalk.physics.humanoid import HumanoidParams, Simulation

    soft = HumanoidParams(simulation=Simulation(contact_impedance=0.7, contact_width=1e-5))
    rep = walk(parse(rear_sole_walk()), progress=False, controller="torque", params=soft)
    assert not rep.fell, rep.fall_reason
    assert np.nanmax(rep.cone_usage()[:, 0]) <= 1.0  # outside the touch-downs, lift-offs
    assert rep.summary()["max_cone_usage"] <= 1.0
    fz = rep.force["right"][:, 2]
    double = (rep.t > 0.72) & (rep.t < 0.87)  # after the landing, before the lift ramp
    assert np.max(np.abs(np.diff(fz[double]))) < 0.05 * rep.weight  # [N] 5.7 N, 1.7 %


def test_the_contact_impedance_is_mujocos_dmin():
    from slipwalk.errors import ParameterError
    from slipwalk.physics.humanoid import Simulation

    sim = Simulation(contact_impedance=0.6, contact_width=2e-5)
    model = build_model(TALOS, 0.5, sim, actuators="torque")
    for name in ("floor", "right_sole", "left_sole"):
        assert model.geom_solimp[model.geom(name).id][:3] == pytest.approx([0.6, 0.95, 2e-5])
    for bad in (0.0, 0.96):
        with pytest.raises(ParameterError, match="contact_impedance"):
            Simulation(contact_impedance=bad)
