"""The torque-level whole-body controller (issue 17, item 2): the corner cones bound the
twist, no torque beyond the URDF's limit, the QP is MuJoCo's own dynamics, standing
holds, a short walk on ice does not slip, contact switching ramps.

Skipped without ``slipwalk[humanoid]``. The controller's own tests simulate at most 2 s;
the walks below are issue 17's headline (12 s, twice) and pushes (4 s walks).
"""

import dataclasses

import numpy as np
import pytest

pytest.importorskip("mujoco")
pytest.importorskip("cmeel")

import mujoco  # noqa: E402

from slipwalk.errors import ParameterError  # noqa: E402
from slipwalk.physics.humanoid import TALOS, build_model, walk  # noqa: E402
from slipwalk.physics.humanoid.model import FEET, standing  # noqa: E402
from slipwalk.physics.humanoid.wbc import (  # noqa: E402
    SoleReference,
    TickReference,
    TorqueController,
    TorqueParams,
)
from slipwalk.physics.humanoid.wbc.contact import ContactSwitch, corners  # noqa: E402
from slipwalk.scenario import load, simulate  # noqa: E402
from slipwalk.scenario.schedule import FrictionSchedule  # noqa: E402


def standing_robot(mu: float, params: TorqueParams | None = None):
    """Talos standing on a floor of friction ``mu``, motors, the controller and the
    references that hold it where it stands."""
    model = build_model(TALOS, mu, actuators="torque")
    data = mujoco.MjData(model)
    data.qpos[:] = standing(model, TALOS)
    mujoco.mj_forward(model, data)
    ctl = TorqueController(model, TALOS, params)
    ref = TickReference()
    ref.com[:] = data.subtree_com[0]
    ref.zmp[:] = ref.com[:2]
    for s in FEET:
        sole = ref.soles[s]
        sole.position[:] = data.site_xpos[model.site(f"{s}_sole").id]
        sole.mu = mu
    for _ in range(50):  # let the contacts settle under the controller
        tick(model, data, ctl, ref)
    return model, data, ctl, ref


def tick(model, data, ctl, ref):
    mujoco.mj_step1(model, data)
    data.ctrl[:] = ctl.step(data, ref)
    mujoco.mj_step2(model, data)


def sole_twist(ctl, side):
    """The QP's moment about the vertical through the sole centre [N m], the inscribed
    polygons' bound on it, ``sum_k mu' (f_zk - f_min) |r_k|``, and the least that they
    allow along their facets' normals, ``cos(pi / facets)`` of it [N m]."""
    j = ctl.qp.contacts.index(side)
    f = ctl.x[12 * j : 12 * j + 12].reshape(4, 3)
    r = ctl.qp.offsets[4 * j : 4 * j + 4]
    mz = float(np.sum(r[:, 0] * f[:, 1] - r[:, 1] * f[:, 0]))
    radius = np.hypot(r[:, 0], r[:, 1])
    f_min = ctl.params.min_force * ctl.weight / 4
    bound = float(np.sum(ctl.mu_cone[side] * (f[:, 2] - f_min) * radius))
    return mz, bound, bound * np.cos(np.pi / ctl.params.cone_facets)


def test_corner_cones_bound_the_twist():
    # the upper body is asked to turn 0.3 rad on a floor of friction 0.05 (the yaw
    # momentum left free): the torque for it goes into the floor as a twist of the soles,
    # which only the corners' friction carries. The QP's twist stays within the inscribed
    # corner polygons' bound (sum mu' (f_z - f_min) r) and reaches at least 90 % of what they
    # allow along their facets: the floor's friction is what limits it; and the soles do
    # not turn on the floor.
    model, data, ctl, ref = standing_robot(0.05, TorqueParams(momentum=(1.0, 1.0, 0.0)))
    ref.heading = 0.3
    site = {s: model.site(f"{s}_sole").id for s in FEET}
    yaw0 = {s: sole_yaw(data, site[s]) for s in FEET}
    reached = 0.0
    for _ in range(300):
        tick(model, data, ctl, ref)
        for s in FEET:
            mz, bound, facet = sole_twist(ctl, s)
            assert abs(mz) <= bound * (1 + 1e-6) + 1e-6
            reached = max(reached, abs(mz) / facet)
    assert reached > 0.9
    pelvis = data.xmat[model.body(TALOS.pelvis).id]
    assert np.arctan2(pelvis[3], pelvis[0]) > 0.2  # [rad] the upper body did turn
    for s in FEET:
        assert abs(sole_yaw(data, site[s]) - yaw0[s]) < 1e-3  # [rad]


def test_no_torque_beyond_its_limit_is_commanded():
    # the CoM asked 10 cm up at 1000 m/s²: the legs cannot, the torques saturate at the
    # URDF's effort limits (MuJoCo's control range) and never beyond
    model, data, ctl, ref = standing_robot(0.56, TorqueParams(height_kp=1e4, height_kd=200.0))
    ref.com[2] += 0.1
    usage = []
    for _ in range(100):
        tick(model, data, ctl, ref)
        usage.append(np.max(np.abs(ctl.tau) / ctl.tau_limit))
        assert np.all(np.abs(data.ctrl) <= model.actuator_ctrlrange[:, 1] * (1 + 1e-9))
    assert max(usage) <= 1 + 1e-9
    assert sum(u > 0.999 for u in usage) > 50  # the demand was beyond the limits
    # each QP is solved without its torque rows first: the ticks at a limit were solved
    # again with them (a standing robot's never are)
    assert ctl.torque_solves >= sum(u > 0.999 for u in usage)
    model, data, ctl, ref = standing_robot(0.56)
    for _ in range(20):
        tick(model, data, ctl, ref)
    assert ctl.torque_solves == 0
    limits = np.asarray([TALOS_EFFORT[n] for n in ("leg_left_4_joint", "leg_right_4_joint")])
    knees = [model.actuator(n).id for n in ("leg_left_4_joint", "leg_right_4_joint")]
    assert np.allclose(model.actuator_ctrlrange[knees, 1], limits)


def test_the_qp_is_mujocos_dynamics():
    # in the air (no contact) and without the URDF's joint friction (a constraint the QP
    # does not model), the accelerations MuJoCo computes from the QP's torques are the
    # QP's own: one model, no mismatch
    model = build_model(TALOS, 0.56, actuators="torque")
    model.dof_frictionloss[:] = 0.0
    data = mujoco.MjData(model)
    data.qpos[:] = standing(model, TALOS)
    data.qpos[2] += 1.0
    for g in ("gripper_left_joint", "gripper_right_joint"):  # off their limit (0)
        data.qpos[model.jnt_qposadr[model.joint(g).id]] = -0.2
    mujoco.mj_forward(model, data)
    ctl = TorqueController(model, TALOS)
    ctl.set_posture(data.qpos)
    ref = TickReference()
    for s in FEET:
        sole = ref.soles[s]
        sole.swing, sole.swing_progress = True, 0.1
        sole.position[:] = data.site_xpos[model.site(f"{s}_sole").id] + (0.05, 0.0, 0.05)
    for _ in range(5):
        tick(model, data, ctl, ref)
        assert ctl.qp.contacts == () and data.nefc == 0
        qdd = ctl.x[ctl.qp.nf :]
        assert np.linalg.norm(data.qacc - qdd) <= 1e-9 * np.linalg.norm(qdd)


def test_standing_still_holds():
    model, data, ctl, ref = standing_robot(0.56)
    com0 = data.subtree_com[0].copy()
    feet0 = {s: data.site_xpos[model.site(f"{s}_sole").id].copy() for s in FEET}
    for _ in range(1000):
        tick(model, data, ctl, ref)
    assert np.linalg.norm(data.subtree_com[0] - com0) < 2e-3
    for s in FEET:
        assert np.linalg.norm(data.site_xpos[model.site(f"{s}_sole").id] - feet0[s]) < 5e-5


@pytest.mark.parametrize("planned", ["beforehand", "in the loop"])
def test_a_short_walk_on_ice_does_not_slip(planned):
    # talos-s2's gait and delta on a floor of 0.07 from the start, 2 s: the first step
    # and a half on ice, the pattern replayed or planned in the loop from the measurements
    s = load("talos-s2")
    s = dataclasses.replace(s, duration=2.0, friction=FrictionSchedule.constant(0.07))
    rep = walk(simulate(s) if planned == "beforehand" else s, controller="torque", progress=False)
    summary = rep.summary()
    assert rep.controller == "torque"
    assert not summary["fell"]
    assert summary["walked"] == pytest.approx(2.0)
    assert summary["total_slip"] < 1e-3  # [m]
    assert rep.steps["index"].max() >= 1  # a step was taken
    assert rep.fallbacks == 0
    assert rep.in_loop == (planned == "in the loop")


def test_friction_margin_is_a_share_of_the_told_friction():
    # the polygons are inscribed in margin x mu told: any share up to 1 keeps them inside
    with pytest.raises(ParameterError, match="torque.friction_margin"):
        TorqueParams(friction_margin=1.01)
    TorqueParams(cone_facets=4, friction_margin=1.0)
    with pytest.raises(ParameterError, match="model.actuators"):
        TorqueController(build_model(TALOS, 0.56), TALOS)  # position servos, not motors


def test_contact_switch_ramps_the_load():
    # a lifting sole's cap falls linearly to zero over lift_ramp before the planned
    # lift-off; a landing sole's rises from land_floor over land_ramp; a sole that lands
    # early (second half of its swing) stays down
    dt, full = 1e-3, 100.0
    sw = ContactSwitch(dt, full, 0.05, 0.02, 0.1, 10.0, 0.05)
    soles = {s: SoleReference() for s in FEET}
    soles["right"].liftoff_in = 0.025
    sw.update(soles, {"right": 500.0, "left": 500.0})
    assert sw.cap["right"] == pytest.approx(full / 2) and sw.cap["left"] == full
    soles["right"].swing, soles["right"].swing_progress = True, 0.0
    sw.update(soles, {"right": 0.0, "left": 900.0})
    assert not sw.on["right"] and sw.cap["right"] == 0.0
    soles["right"].swing_progress = 0.3
    sw.update(soles, {"right": 50.0, "left": 900.0})  # a bump in the first half: no landing
    assert not sw.on["right"]
    soles["right"].swing_progress = 0.9
    sw.update(soles, {"right": 50.0, "left": 900.0})
    assert sw.on["right"] and sw.cap["right"] == pytest.approx(0.1 * full)
    for _ in range(10):
        sw.update(soles, {"right": 200.0, "left": 700.0})
    assert sw.on["right"] and sw.cap["right"] == pytest.approx(full * (0.1 + 0.9 * 10 / 20))
    soles["right"].swing = False
    soles["right"].liftoff_in = np.inf
    for _ in range(20):
        sw.update(soles, {"right": 400.0, "left": 500.0})
    assert sw.cap["right"] == full


def test_corners_are_the_soles():
    c = corners(*TALOS.sole_size)
    assert np.allclose(np.abs(c[:, :2]), np.array(TALOS.sole_size) / 2)


def sole_yaw(data, site):
    R = data.site_xmat[site]
    return float(np.arctan2(R[3], R[0]))


TALOS_EFFORT = {"leg_left_4_joint": 300.0, "leg_right_4_joint": 300.0}  # the URDF's knees [N m]


# --- the walk: the MPC in the loop, the torque controller by default (issue 17) -----------


def test_headline_talos_s2_does_not_slip_and_the_blind_one_does():
    """Issue 17, item 6: talos-s2 (0.56, then 0.07 from 4.8 s), the whole 12 s, the MPC
    re-planning in the loop from the measured state, the default (torque) controller:
    the friction-aware walk neither falls nor slips 2 mm in all; the friction-blind one
    (delta 0, no friction rows, its cones at 0.56 everywhere) slips at least ten times
    more, or falls. Measured (docs/guide/humanoid.md): 0.12 mm against about 600 mm."""
    from slipwalk.physics.validation import friction_blind

    s = load("talos-s2")
    aware = walk(s, progress=False)
    assert aware.controller == "torque" and aware.in_loop
    a = aware.summary()
    assert not a["fell"], a["fall_reason"]
    assert a["walked"] == pytest.approx(12.0)
    assert a["total_slip"] < 2e-3  # [m]
    blind = walk(friction_blind(s), progress=False).summary()
    assert blind["fell"] or blind["total_slip"] >= 10 * a["total_slip"]


@pytest.mark.parametrize("impulse", [(0.0, 15.0), (0.0, -15.0), (20.0, 0.0)])
def test_a_push_moves_the_next_footsteps_and_is_survived(impulse):
    """Issue 17, items 3 and 6: on a grippy floor a push on the pelvis (15 N s sideways,
    20 N s forward, over 10 ms in single support), felt through the measurements only
    (the MPC is not told), is survived; the forward one moves the footsteps the MPC plans
    next forward. (The sideways one moves them by less than 5 mm: its DCM offset,
    0.17 m/s / omega = 5 cm, stays within the sole's half width, so the ankles and the
    upper body take it before the MPC's next sample.)"""
    from slipwalk.scenario.definition import Push

    s = dataclasses.replace(
        load("talos-s2"), duration=4.0, friction=FrictionSchedule.constant(0.56)
    )
    calm = walk(s, progress=False)
    mass = calm.mass
    pushed_s = dataclasses.replace(s, pushes=(Push(2.3, (impulse[0] / mass, impulse[1] / mass)),))
    pushed = walk(pushed_s, progress=False)
    summary = pushed.summary()
    assert not summary["fell"], summary["fall_reason"]
    # the impulse reached the robot: the force applied on the pelvis, tick by tick
    got = np.sum(pushed.push, axis=0) * (pushed.t[1] - pushed.t[0])  # [N s]
    assert got == pytest.approx(impulse, abs=0.5)
    k = int(np.argmax(np.abs(impulse)))
    axis = "xy"[k]

    def next_two(rep):
        fs = rep.run.footsteps
        return np.asarray(fs[axis])[np.asarray(fs["t_land"]) > 2.3][:2]

    moved = next_two(pushed) - next_two(calm)
    if k == 0:
        assert np.max(moved) > 0.02  # [m] the next footsteps moved forward
    # the CoM felt it: its velocity along the push rose by most of impulse / mass
    i = int(np.searchsorted(pushed.t, 2.32))
    dv = pushed.dcom[i, k] - calm.dcom[i, k]
    assert np.sign(impulse[k]) * dv > 0.5 * abs(impulse[k]) / mass


def test_force_shares_put_the_cop_at_the_zmp():
    # the corner forces the QP's regularisation is centred on (issue 24): their sum is the
    # total, their CoP the ZMP while it is within the corners' reach; a sole whose cap is
    # 0 (lifted) carries nothing, and a ZMP beyond the sole gives the nearest the corners can
    from slipwalk.physics.humanoid.wbc.tasks import force_shares

    sole = corners(0.21, 0.13)
    points = np.vstack([sole + (0.0, -0.1, 0.0), sole + (0.05, 0.1, 0.0)])
    out = np.zeros(8)
    for caps, zmp in (
        (np.full(8, 900.0), (0.02, 0.03)),  # double support, between the soles
        (np.r_[np.full(4, 900.0), np.full(4, 50.0)], (0.01, -0.06)),  # one sole unloading
        (np.r_[np.full(4, 900.0), np.zeros(4)], (0.02, -0.09)),  # the left lifted
    ):
        f = force_shares(points, caps, np.array(zmp), 880.0, 8.8, out)
        assert f.sum() == pytest.approx(880.0)
        assert (f @ points[:, :2]) / f.sum() == pytest.approx(zmp, abs=1e-9)
        assert np.all(f <= caps + 1e-9)
    assert np.all(f[4:] == 0.0)
    f = force_shares(
        points[:4], np.full(4, 900.0), np.array((0.0, -0.1 + 0.065)), 880.0, 8.8, out[:4]
    )
    assert np.all(f >= 8.8 - 1e-9)  # on the inner edge: the outer corners at their least
    assert (f @ points[:4, 1]) / f.sum() == pytest.approx(
        -0.1 + 0.065 * (1 - 4 * 8.8 / 880), abs=1e-4
    )
