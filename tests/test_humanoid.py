"""Talos in MuJoCo (issue 11): the model, standing, whole-body IK, a short walk, the
headline experiment's finding, validate's files, a video.

Skipped as a whole without ``slipwalk[humanoid]`` (mujoco, mink, example-robot-data).
Walks are short (a few seconds); the full 12 s experiment runs in ``slipwalk reproduce``.
"""

import dataclasses
import json
import os
import subprocess
import sys
import warnings
import xml.etree.ElementTree as ET

import numpy as np
import pytest

pytestmark = pytest.mark.filterwarnings("ignore:friction.schedule.*end of the run")

pytest.importorskip("mujoco")
pytest.importorskip("mink")
pytest.importorskip("cmeel")

import tomllib  # noqa: E402

import mujoco  # noqa: E402

from slipwalk.errors import ParameterError, ScenarioError, SlipwalkWarning  # noqa: E402
from slipwalk.params import ROBOT_MODELS, RobotParams  # noqa: E402
from slipwalk.physics.humanoid import (  # noqa: E402
    TALOS,
    HumanoidParams,
    IKParams,
    Simulation,
    build_model,
    robot,
    walk,
)
from slipwalk.physics.humanoid.ik import WholeBodyIK  # noqa: E402
from slipwalk.physics.humanoid.model import com_height, model_mass, standing  # noqa: E402
from slipwalk.physics.validation import with_robot  # noqa: E402
from slipwalk.scenario import load, parse, simulate  # noqa: E402
from slipwalk.scenario.schedule import FrictionSchedule  # noqa: E402
from slipwalk.scenario.writer import dumps  # noqa: E402


@pytest.fixture(scope="module")
def model():
    return build_model(TALOS, 0.56)


def test_model_mass_and_soles_are_the_urdfs(model):
    # the URDF's own numbers, read without MuJoCo: the sum of every link's inertial mass
    # and the ankle links' box collision geometry
    root = ET.parse(TALOS.urdf_path()).getroot()
    mass = sum(float(m.get("value")) for m in root.iter("mass"))
    assert model_mass(model) == pytest.approx(mass, rel=1e-9)  # no link welded to the world
    assert mass == pytest.approx(90.27, abs=0.01)
    for link in root.iter("link"):
        if link.get("name") in TALOS.ankles.values():
            box = link.find("collision/geometry/box").get("size").split()
            assert tuple(map(float, box[:2])) == TALOS.sole_size
    t = ROBOT_MODELS["talos"]
    assert t["mass"] == pytest.approx(mass, abs=1e-3)
    assert (t["foot_length"], t["foot_width"]) == TALOS.sole_size


def test_g1_model_mass_com_height_and_point_contact_soles():
    """The second robot (a small addition: one description): the Unitree G1's mass is its
    URDF's, its CoM height its own kinematics', its box sole spans the four contact
    spheres of each ankle link."""
    from slipwalk.physics.humanoid import G1

    root = ET.parse(G1.urdf_path()).getroot()
    m = build_model(G1, 0.56)
    mass = sum(float(x.get("value")) for x in root.iter("mass"))
    assert model_mass(m) == pytest.approx(mass, rel=1e-9)
    assert ROBOT_MODELS["g1"]["mass"] == pytest.approx(mass, abs=1e-3)
    assert com_height(m, G1) == pytest.approx(ROBOT_MODELS["g1"]["com_height"], abs=2e-3)
    link = next(x for x in root.iter("link") if x.get("name") == G1.ankles["left"])
    pts = np.array(
        [list(map(float, c.find("origin").get("xyz").split())) for c in link.iter("collision")]
    )
    r = 0.005  # the spheres' radius
    x, y, z, length, width = G1.sole_box
    assert (x - length / 2, x + length / 2) == pytest.approx(
        (pts[:, 0].min() - r, pts[:, 0].max() + r), abs=1e-3
    )
    assert width >= np.ptp(pts[:, 1]) and z == pytest.approx(pts[:, 2].min() - r)
    assert G1.sole_size == (length, width) == (
        ROBOT_MODELS["g1"]["foot_length"], ROBOT_MODELS["g1"]["foot_width"],
    )  # fmt: skip
    assert m.nu == 29


@pytest.mark.parametrize(
    "robot,pitch", [(TALOS, "leg_left_5_joint"), ("g1", "left_ankle_pitch_joint")]
)
def test_toe_margin_is_what_the_ankles_effort_cannot_carry(robot, pitch):
    """G1 campaign episodes 54 and 208 (seed 20270303) fell with the stance ankle pitch at
    its 35 N m while the plan held the ZMP at the toe: the toe_margin of each robot is the
    front of its sole farther from the ankle's pitch axis than TOE_EFFORT of its effort
    carries the robot's weight (rounded up to the mm)."""
    from slipwalk.params import TOE_EFFORT
    from slipwalk.physics.humanoid import G1

    robot = G1 if robot == "g1" else robot
    m = build_model(robot, actuators="torque")
    d = mujoco.MjData(m)
    d.qpos[:] = standing(m, robot)
    mujoco.mj_kinematics(m, d)
    sole = m.geom("left_sole")
    ahead = d.geom_xmat[sole.id].reshape(3, 3)[:, 0]  # the sole's forward axis
    toe = d.geom_xpos[sole.id] + m.geom_size[sole.id][0] * ahead
    j = m.joint(pitch)
    reach = float((toe - d.xanchor[j.id]) @ ahead)  # [m] the toe ahead of the pitch axis
    effort = float(m.jnt_actfrcrange[j.id][1])
    carried = TOE_EFFORT * effort / (model_mass(m) * 9.81)
    want = max(0.0, np.ceil((reach - carried) * 1e3) / 1e3)
    assert ROBOT_MODELS[robot.name]["toe_margin"] == pytest.approx(want, abs=1e-9)
    assert RobotParams.of_model(robot.name).toe_margin == ROBOT_MODELS[robot.name]["toe_margin"]


def test_com_height_is_the_robots_own_kinematics(model):
    # the standing posture (knees bent, talos.srdf half_sitting) through MuJoCo's
    # forward kinematics: the CoM above the sole boxes' bottom faces
    h = com_height(model, TALOS)
    assert h == pytest.approx(ROBOT_MODELS["talos"]["com_height"], abs=2e-3)
    # both soles on the floor, flat, 0.17 m apart (the hips' width)
    data = mujoco.MjData(model)
    data.qpos[:] = standing(model, TALOS)
    mujoco.mj_kinematics(model, data)
    soles = [data.site_xpos[model.site(f"{s}_sole").id] for s in ("right", "left")]
    assert max(abs(p[2]) for p in soles) < 1e-9
    assert soles[1][1] - soles[0][1] == pytest.approx(0.17, abs=1e-3)


def test_only_soles_touch_the_floor_and_every_hinge_has_a_servo(model):
    hinges = [j for j in range(model.njnt) if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE]
    assert model.nu == len(hinges) == 32
    assert model.jnt_type[0] == mujoco.mjtJoint.mjJNT_FREE
    floor = model.geom("floor").id
    for g in range(model.ngeom):
        if g == floor or not (model.geom_contype[g] or model.geom_conaffinity[g]):
            continue
        # every robot geom collides with the floor (a fall is seen) but with no other geom
        assert model.geom_contype[g] & model.geom_conaffinity[floor]
        assert not model.geom_contype[g] & model.geom_conaffinity[g]
    assert model.geom_priority[model.geom("right_sole").id] > model.geom_priority[floor]


def test_robot_model_in_a_scenario_fills_its_numbers_and_round_trips():
    # a body number of its own is kept, and said: the MPC plans another body than the one
    # simulated (a fresh user's com_height 0.6 and foot_length 0.3 for Talos went unsaid)
    with pytest.warns(SlipwalkWarning) as said:
        s = parse({"duration": 1.6, "robot": {"model": "talos", "com_height": 0.85}})
    assert [str(w.message) for w in said] == [
        "robot.com_height = 0.85 m: not Talos' own (0.88 m); the MPC plans for that body, "
        "the humanoid walk simulates Talos' own"
    ]
    r = s.params.robot
    assert (r.model, r.com_height, r.mass) == ("talos", 0.85, ROBOT_MODELS["talos"]["mass"])
    assert (r.foot_length, r.foot_width) == (0.21, 0.13)
    with pytest.warns(SlipwalkWarning, match="robot.com_height = 0.85 m"):
        again = parse(tomllib.loads(dumps(s)))
    assert again == s and again.to_dict() == s.to_dict()
    with warnings.catch_warnings():  # rounded to 3 digits: Talos' own, nothing said
        warnings.simplefilter("error")
        parse({"duration": 1.6, "robot": {"model": "talos", "mass": 90.27}})
    with pytest.warns(SlipwalkWarning) as said:  # the MPC never sees the mass: no other plan
        parse({"duration": 1.6, "robot": {"model": "talos", "mass": 80.0}})
    assert str(said[0].message).endswith(
        "; push impulses are divided by that mass, the humanoid walk simulates Talos' own"
    )
    assert "model" not in parse({"duration": 1.2}).to_dict()["robot"]  # abstract biped
    with pytest.raises(ScenarioError, match="robot.model"):
        parse({"duration": 1.2, "robot": {"model": "asimo"}})
    with pytest.raises(ParameterError, match="one of"):
        robot("asimo")
    # --robot on a scenario written for the abstract biped plans for Talos instead (its
    # step limits too; its timing and speed stay, said before walking: tests/test_ranges.py)
    talos = with_robot(load("paper-s2"), "talos")
    assert talos.params.robot == RobotParams.of_model("talos")


def test_dcm_feedback_law():
    """c_cmd - c_ref = -K (xi - xi_ref), bounded; the desired ZMP
    z_ref + (1 + K/omega)(xi - xi_ref) clamped to the support less the margin."""
    from slipwalk.physics.humanoid import BalanceParams
    from slipwalk.physics.humanoid.balance import DCMFeedback

    w = 3.34
    fb = DCMFeedback(BalanceParams(dcm_gain=1.0, zmp_margin=0.02, max_offset=0.08), w)
    support = (np.array([-0.1, -0.2]), np.array([0.1, 0.2]))
    c, v = np.array([0.01, -0.02]), np.array([0.0334, 0.0])
    dc = fb.step(c, v, np.zeros(2), np.zeros(2), np.zeros(2), support)
    err = c + v / w  # xi - xi_ref
    assert dc == pytest.approx(-err)
    assert fb.zmp == pytest.approx((1 + 1 / w) * err)
    far = fb.step(np.array([0.5, 0.0]), np.zeros(2), np.zeros(2), np.zeros(2), np.zeros(2), support)
    assert far == pytest.approx([-0.08, 0.0])  # bounded
    assert fb.zmp[0] == pytest.approx(0.08)  # clamped to the support less 2 cm
    off = DCMFeedback(BalanceParams(enabled=False), w)
    assert off.step(c, v, np.zeros(2), np.zeros(2), np.zeros(2), support) == pytest.approx(0)


@pytest.mark.parametrize("name, height", [("talos", 1.02), ("g1", 0.75)])
def test_stands_five_seconds_under_the_controller(name, height):
    # the controller holds the first references of a run for `settle` = 5 s: the robot
    # must still be up, its CoM where the plan says, before the walk starts
    gait = {"single_support": 0.6, "double_support": 0.2, "horizon": 16}
    s = parse({"duration": 0.1, "robot": {"model": name}, "gait": gait})
    rep = walk(simulate(s), params=HumanoidParams(settle=5.0), progress=False)
    assert not rep.fell
    assert rep.com_error[0] < 5e-3  # [m] after 5 s of standing
    assert rep.pelvis_tilt[0] < 0.02  # [rad]
    assert rep.pelvis_height[0] == pytest.approx(height, abs=0.05)  # [m] standing


def test_ik_tracks_a_com_shift_over_one_foot():
    # 2 s smooth shift of the CoM onto the right sole's centre (8.5 cm sideways), held 1 s;
    # IK at 1 kHz on the servos: the IK's own CoM within 0.1 mm, the robot's within 5 mm
    m = build_model(TALOS, 0.8)
    d = mujoco.MjData(m)
    d.qpos[:] = standing(m, TALOS)
    mujoco.mj_forward(m, d)
    ik = WholeBodyIK(m, TALOS, d.qpos.copy(), IKParams())
    soles = {s: d.site_xpos[m.site(f"{s}_sole").id].copy() for s in ("right", "left")}
    c0 = d.subtree_com[0].copy()
    d.ctrl[:] = ik.joint_targets()
    ik_err, err = 0.0, 0.0
    for i in range(3000):
        u = min(i / 2000, 1.0)
        u = 10 * u**3 - 15 * u**4 + 6 * u**5
        target = c0.copy()
        target[:2] += u * (soles["right"][:2] - c0[:2])
        d.ctrl[:] = ik.step(target, soles, {"right": 0.0, "left": 0.0}, m.opt.timestep)
        mujoco.mj_step(m, d)
        ik_err = max(ik_err, float(np.linalg.norm(ik.com() - target)))
        err = max(err, float(np.hypot(*(d.subtree_com[0][:2] - target[:2]))))
    assert ik_err < 1e-4
    assert err < 5e-3
    assert np.hypot(*(d.subtree_com[0][:2] - soles["right"][:2])) < 5e-3  # over the foot


def _short(name: str, duration: float, ground: float | None = None):
    s = dataclasses.replace(load(name), duration=duration)
    if ground is not None:
        s = dataclasses.replace(s, ground=FrictionSchedule.constant(ground))
    return s


def _grippy(duration):
    """talos-s2 with the paper's delta = 1 on 0.56 everywhere (the MPC told so too)."""
    s = load("talos-s2")
    weights = dataclasses.replace(s.params.weights, delta=1.0)
    return dataclasses.replace(
        s,
        duration=duration,
        friction=FrictionSchedule.constant(0.56),
        params=dataclasses.replace(s.params, weights=weights),
    )


def test_short_walk_on_a_grippy_floor_holds_its_soles():
    """Four steps at 0.3 m/s on mu 0.56: no fall, and the stance soles stay put.

    Measured (docs/guide/humanoid.md): 0.4 to 0.6 mm of slip per contact while loaded,
    at most 0.2 mm between the first and the last loaded tick, force ratio at most 0.17.
    Before the early touch-down fix a landing sole chattered between its swing target and
    its hold: it bounced, slid 10 to 20 mm while lightly loaded, ratio peaks at 0.56.

    On the floor of 5 ms contact time constant it was measured on: on today's default of
    2 ms (the torque controller's, issue 17) the position servos' touch-downs are stiffer
    and their force ratio peaks reach 0.56 for a few ticks (no slip: 0.0 mm per contact),
    a finding of docs/guide/humanoid.md."""
    soft = HumanoidParams(simulation=Simulation(contact_timeconst=0.005))
    rep = walk(simulate(_grippy(3.2)), controller="position", params=soft)
    s = rep.summary()
    assert not s["fell"], s["fall_reason"]
    assert s["walked"] == pytest.approx(3.2)
    assert s["max_com_error"] < 0.02  # [m]
    assert s["max_dcm_error"] < 0.05  # [m]
    st = rep.steps
    assert st["index"][-1] >= 3
    assert np.all(st["slip"] < 1e-3)  # [m] per contact while loaded
    assert np.all(st["displacement"] < 1e-3)  # [m] no landing slides away
    assert np.nanmax(st["max_ratio"]) < 0.3  # well inside mu = 0.56
    # the robot moved on: its CoM followed the plan forward
    assert rep.com[-1, 0] == pytest.approx(rep.com_ref[-1, 0], abs=0.02)
    assert rep.com[-1, 0] > 0.5


def test_headline_the_mended_position_controller_on_the_ice():
    """Issue 17, item 1: talos-s2 (0.56, then 0.07 from 4.8 s), the whole 12 s, the
    position controller (IK on servos) with each stance sole held at its pose of
    touch-down (yaw included) and the lifting sole's yaw blended back to the plan; the
    MPC re-plans in the loop from the measured state.

    Measured (docs/guide/humanoid.md): aware 13 mm of slip (109 mm before the mend),
    friction-blind 42 mm, neither falls: the 2 mm target of the issue is the torque
    controller's; this test guards the mend.
    """
    s = load("talos-s2")
    aware = walk(s, controller="position")
    assert aware.in_loop
    assert not aware.fell, aware.fall_reason
    assert aware.summary()["walked"] == pytest.approx(12.0)
    assert aware.summary()["total_slip"] < 0.03  # [m]
    st = aware.steps
    grippy = st["t_off"] <= 4.8
    assert np.all(st["slip"][grippy] < 1e-3)  # [m] per contact on 0.56


@pytest.mark.parametrize("controller", ["torque", "position"])
def test_talos_turns_a_curve(controller):
    """talos-turn: 2 s straight, then a left curve (wz 0.3 rad/s); 4 s of it. The soles'
    yaw references (ControlTrajectory.yaw) reach the whole-body controller (the torque
    QP's swing task, or the IK with the position controller's yaw blend at lift-off): the
    soles turn with the plan."""
    rep = walk(simulate(_short("talos-turn", 4.0)), controller=controller)
    s = rep.summary()
    assert not s["fell"], s["fall_reason"]
    ref = rep.run  # the plan's last footstep yaws
    fs = ref.footsteps
    for side in ("right", "left"):
        planned = float(fs["yaw"][np.flatnonzero(fs["side"] == side)[-1]])
        if fs["t_land"][np.flatnonzero(fs["side"] == side)[-1]] <= 4.0:
            assert rep.yaw[side][-1] == pytest.approx(planned, abs=0.02)
    assert max(rep.yaw["left"][-1], rep.yaw["right"][-1]) > 0.4  # [rad] it turned
    assert np.all(rep.steps["slip"] < 2e-3)  # [m] per contact (measured: at most 1.4 mm)


def _cli(*args, env=None, cwd=None):
    return subprocess.run(
        [sys.executable, "-m", "slipwalk", *args],
        capture_output=True,
        text=True,
        env=env,
        cwd=cwd,
        timeout=600,
    )


def _short_file(tmp_path, duration=1.6):
    s = dataclasses.replace(load("talos-s2"), name="talos-short", duration=duration)
    path = tmp_path / "talos-short.toml"
    path.write_text(dumps(s), encoding="utf-8")
    return path


def test_validate_writes_the_humanoid_measurements(tmp_path):
    # model = "talos" in the file, no --robot flag: the humanoid walks it
    path = _short_file(tmp_path)
    out = tmp_path / "v"
    r = _cli("validate", str(path), "--out", str(out), "--no-figure")
    assert r.returncode == 0, r.stderr
    assert "by talos" in r.stdout and "against mu 0.56 under that sole" in r.stdout
    v = json.loads((out / "validation.json").read_text())
    s = v["summary"]
    assert isinstance(s["total_slip"], float) and s["total_slip"] >= 0
    assert s["fell"] is False and s["robot"] == "talos"
    assert s["controller"] == "torque" and "(torque control)" in r.stdout  # the default
    for key in ("max_dcm_error", "max_torso_tilt", "min_cop_margin", "impact_slip"):
        assert key in s
    assert v["worst_contact"]["side"] in ("left", "right")
    header = (out / "replay.csv").read_text().splitlines()[0].split(",")
    assert {"dcm_x", "dcm_ref_x", "torso_tilt", "pelvis_height", "rcop_x"} <= set(header)
    assert {"com_vx", "com_vy", "push_x", "plan_ratio", "rtwist", "rtwist_capacity",
            "torque_usage", "control_time"} <= set(header)  # fmt: skip
    # each measurement once (the soles' yaws were also ryaw, lyaw)
    assert {"rfoot_yaw", "lfoot_yaw"} <= set(header) and not {"ryaw", "lyaw"} & set(header)
    rows = np.loadtxt(out / "replay.csv", delimiter=",", skiprows=1, usecols=range(3, len(header)))
    same = [(a, b) for i, a in enumerate(header[3:]) for j, b in enumerate(header[3:])
            if i < j and np.ptp(rows[:, i]) > 0 and np.array_equal(rows[:, i], rows[:, j])]  # fmt: skip
    assert not same, same
    steps = (out / "steps.csv").read_text().splitlines()
    assert steps[0].startswith("index,side,t_on,t_off,mu,slip,impact_slip")
    assert len(steps) >= 4


def test_validate_robot_flag_and_bad_values(tmp_path):
    r = _cli("validate", "paper-s1-beta", "--robot", "asimo", "--out", str(tmp_path / "x"))
    assert r.returncode in (2, 3) and "--robot" in r.stderr and "talos" in r.stderr
    assert "Traceback" not in r.stderr
    r = _cli("validate", "paper-s1-beta", "--video", "w.mp4", "--out", str(tmp_path / "y"))
    assert r.returncode == 3 and "--robot talos" in r.stderr
    r = _cli("validate", "paper-s1-beta", "--controller", "torque", "--out", str(tmp_path / "z"))
    assert r.returncode == 3 and "--controller" in r.stderr and "--robot talos" in r.stderr
    full = tmp_path / "full"
    full.mkdir()
    (full / "mine.txt").write_text("a user's file")
    r = _cli("validate", "paper-s1-beta", "--robot", "TALOS", "--out", str(full))
    assert r.returncode == 5 and "--robot" not in r.stderr  # any case, as --solver
    r = _cli("validate", "talos-s2", "--controller", "servo", "--out", str(tmp_path / "w"))
    assert r.returncode == 2 and "position" in r.stderr and "Traceback" not in r.stderr


def test_validate_with_the_position_controller(tmp_path):
    path = _short_file(tmp_path, duration=0.8)
    out = tmp_path / "p"
    r = _cli("validate", str(path), "--controller", "position", "--out", str(out), "--no-figure")
    assert r.returncode == 0, r.stderr
    assert "(position control)" in r.stdout
    assert json.loads((out / "validation.json").read_text())["summary"]["controller"] == "position"


def test_video_of_a_short_run(tmp_path):
    """A short walk rendered with MuJoCo's offscreen renderer (EGL on a CPU); skipped,
    with the reason, where no OpenGL backend works."""
    path = _short_file(tmp_path, duration=0.4)
    video = tmp_path / "walk.mp4"
    env = {k: v for k, v in os.environ.items() if k != "MUJOCO_GL"}
    r = _cli(
        "validate", str(path), "--out", str(tmp_path / "v"), "--no-figure", "--video",
        str(video), env=env,
    )  # fmt: skip
    if r.returncode == 5 and "no OpenGL backend" in r.stderr:
        pytest.skip(r.stderr.strip())
    assert r.returncode == 0, r.stderr
    import imageio.v2 as imageio

    frames = [f for f in imageio.get_reader(video)]
    assert len(frames) >= 10  # 30 frames a second of 0.4 s (plus the first)
    assert frames[0].shape == (480, 640, 3)
    assert np.std(frames[-1]) > 5  # a picture, not a blank frame


def test_experiment_table_report_and_figure(tmp_path):
    """The headline experiment's pieces on a short walk (the full one runs in reproduce)."""
    from slipwalk import plotting
    from slipwalk.paper import report
    from slipwalk.paper.humanoid import talos_experiment
    from slipwalk.paper.reproduction import Reproduction

    exp = talos_experiment(_short("talos-s2", 1.6), frames=False, progress=False)
    header, rows = exp.table()
    assert [r[0] for r in rows] == ["friction-aware", "friction-blind (delta=0)"]
    assert "total slip [mm]" in header and "fell" in header and "when [s]" in header
    total = float(rows[0][header.index("total slip [mm]")])
    assert total == pytest.approx(1e3 * exp.aware.summary()["total_slip"], abs=5e-4)  # µm
    ok, text = exp.verdict
    # 1.6 s on 0.56: the floor gives the blind plan all it asks, nothing is expected of it
    assert exp.met[1] is None and ok is exp.met[0] and "nothing expected" in text
    rep = Reproduction(tmp_path, "daqp", {}, [])
    rep.humanoid = exp
    rep.figures["humanoid"] = plotting.save(exp.figure(), tmp_path / "humanoid")
    md = "\n".join(report.humanoid_markdown(rep))
    assert "Talos" in md and "| friction-aware |" in md and "(humanoid.png)" in md


def test_point_mass_validate_names_the_worst_contact(tmp_path, capsys):
    """Issue 9, item 2: the summary line gives the worst force ratio against the floor
    under that same contact, and which contact (the point-mass replay too)."""
    from slipwalk.cli import main

    s = dataclasses.replace(load("slippery-patch"), duration=4.8)
    path = tmp_path / "patch.toml"
    path.write_text(dumps(s), encoding="utf-8")
    assert main(["validate", str(path), "--out", str(tmp_path / "v"), "--no-figure"]) == 0
    line = capsys.readouterr().out.splitlines()[0]
    v = json.loads((tmp_path / "v" / "validation.json").read_text())
    w = v["worst_contact"]
    assert f"worst force ratio {w['ratio']:.3f} against mu {w['mu']:g} under that sole" in line
    assert f"contact {w['index']}, {w['side']} foot from {w['t_on']:.3f} s" in line
    steps = v["summary"]["contacts"]
    assert steps >= 8 and 0 < w["usage"] <= 1.0 + 1e-6


def test_sole_yaw_references_reach_the_ik():
    """The IK turns a sole to its yaw (the IK alone, the left sole lifted 3 cm and turned
    by 0.2 rad); test_talos_turns_a_curve walks it."""
    m = build_model(TALOS)
    q0 = standing(m, TALOS)
    ik = WholeBodyIK(m, TALOS, q0)
    d = mujoco.MjData(m)
    d.qpos[:] = q0
    mujoco.mj_kinematics(m, d)
    mujoco.mj_comPos(m, d)
    soles = {s: d.site_xpos[m.site(f"{s}_sole").id].copy() for s in ("right", "left")}
    soles["left"][2] = 0.03
    com = d.subtree_com[0].copy()
    com[:2] = soles["right"][:2]
    for _ in range(1000):  # 2 s of control ticks at 500 Hz towards fixed targets
        ik.step(com, soles, {"right": 0.0, "left": 0.2}, 0.002)
    R = ik.configuration.data.site_xmat[m.site("left_sole").id].reshape(3, 3)
    assert np.arctan2(R[1, 0], R[0, 0]) == pytest.approx(0.2, abs=1e-3)
    assert ik.configuration.data.site_xpos[m.site("left_sole").id] == pytest.approx(
        soles["left"], abs=1e-3
    )
    assert ik.com() == pytest.approx(com, abs=1e-3)
