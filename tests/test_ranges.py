"""A humanoid's gait or command beyond what its campaign tests is said before walking
(issue 24, item 3: "where the cause is the user's choice (a gait the robot cannot walk ...),
validate says so before walking, in one line naming the key"), and a scenario written for a
humanoid gets the robot's own reach unless it gives one."""

import dataclasses
import warnings

import pytest

from slipwalk import SlipwalkWarning, load
from slipwalk.campaign import RobotCampaign
from slipwalk.params import ROBOT_MODELS
from slipwalk.physics.validation import say_before_walking, with_robot
from slipwalk.scenario import parse
from slipwalk.scenario.files import bundled
from slipwalk.scenario.limits import before_walking
from slipwalk.scenario.ranges import RANGES, STEP_LIMITS, TIMING, untested


def _talos(gait=None, command=None, footsteps=None):
    spec = {
        "duration": 2.0,
        "robot": {"model": "talos"},
        "gait": {"single_support": 0.6, "double_support": 0.2, "horizon": 16, **(gait or {})},
        "command": [{"t": 0.0, "vx": 0.3, **(command or {})}],
    }
    return parse(spec)


def test_every_bundled_humanoid_scenario_and_campaign_episode_is_within_its_tested_ranges():
    humanoid = [load(p) for p in bundled().values()]
    humanoid = [s for s in humanoid if s.params.robot.model]
    assert len(humanoid) >= 6
    assert [s.name for s in humanoid if untested(s)] == []
    for robot in RANGES:
        c = RobotCampaign(robot=robot, episodes=60, seed=20270101)
        assert [i for i in range(60) if untested(c.episode(i).scenario())] == []


def test_a_gait_or_command_beyond_the_tested_ranges_names_each_key_and_its_range():
    assert untested(_talos()) == ""
    line = untested(_talos({"single_support": 0.4, "footsteps": 3}, {"vx": 0.7}))
    assert line.startswith(
        "gait.single_support = 0.4 s (tested: 0.5 to 0.8 s); "
        "command[0].vx = 0.7 m/s (tested: -0.2 to 0.4 m/s)"
    )
    assert "beyond what talos is tested to walk" in line and line.count("\n") == 0
    assert "gait.double_support = 0.4 s (tested: 0.1 to 0.3 s)" in untested(
        _talos({"double_support": 0.4})
    )
    # the step limits allow steps, the plan asks them: not said
    assert untested(_talos({"max_step_length": 0.5, "max_step_width": 0.4})) == ""
    assert "gait.horizon = 8 samples" in untested(_talos({"horizon": 8}))
    assert "command[0].vx = -0.3 m/s (tested: -0.2 to 0.4 m/s)" in untested(
        _talos(command={"vx": -0.3})
    )
    assert "command[0].wz = -0.8 rad/s" in untested(_talos(command={"wz": -0.8}))
    # a command from after the walk's end is never walked: not said
    late = parse({**_talos().to_dict(), "command": [{"t": 0.0, "vx": 0.3}, {"t": 3.0, "vx": 2.0}]})
    assert untested(late) == ""
    # the slower side asks less of the robot: not said
    assert untested(_talos({"horizon": 24, "footsteps": 3}, {"vx": 0.02})) == ""
    # the abstract biped has no tested ranges
    assert untested(parse({"duration": 2.0, "command": [{"t": 0.0, "vx": 2.0}]})) == ""


def test_run_says_a_humanoid_gait_beyond_its_tested_ranges(tmp_path, capsys):
    """A fresh user's G1 gait of 0.8 + 0.1 s went unsaid by ``slipwalk run`` (the LIPM plans
    it optimally); ``validate`` said it before walking. ``run`` says it too, once."""
    from slipwalk.cli import main

    path = tmp_path / "g1.toml"
    path.write_text(
        'name = "g1-slow"\nduration = 1.5\n[robot]\nmodel = "g1"\n'
        "[gait]\nsingle_support = 0.8\ndouble_support = 0.1\nhorizon = 18\n"
    )
    assert main(["run", str(path), "--out", str(tmp_path / "o"), "--no-figure"]) == 0
    err = capsys.readouterr().err.splitlines()
    assert [line for line in err if "tested to walk" in line] == [
        "slipwalk: warning: beyond what g1 is tested to walk: gait.single_support = 0.8 s "
        "(tested: 0.4 to 0.7 s); gait.double_support = 0.1 s (tested: 0.2 to 0.3 s): the "
        "LIPM plans it; on the robot ('slipwalk validate') it may fall"
    ]
    assert main(["run", "g1-walk", "--out", str(tmp_path / "w"), "--no-figure"]) == 0
    assert "tested to walk" not in capsys.readouterr().err  # a tested gait: nothing said


def test_a_humanoid_scenario_gets_its_robots_reach_unless_it_gives_one():
    for robot, reach in STEP_LIMITS.items():
        s = parse({"duration": 2.0, "robot": {"model": robot}})
        assert {k: getattr(s.params.gait, k) for k in reach} == reach
        assert parse(s.to_dict()) == s  # written out in full, read back the same
    own = parse({"duration": 2.0, "robot": {"model": "g1"}, "gait": {"max_step_length": 0.2}})
    assert own.params.gait.max_step_length == 0.2
    assert own.params.gait.max_step_width == STEP_LIMITS["g1"]["max_step_width"]
    assert parse({"duration": 2.0}).params.gait.max_step_length == 0.6  # the paper's biped


def test_a_humanoid_scenario_without_timing_gets_a_tested_one():
    """A fresh user's G1 file without [gait] was said untested for a double support of
    0.1 s it never wrote (GaitParams' default): it gets G1's 0.2 s, a tested timing."""
    for robot in RANGES:
        s = parse({"duration": 2.0, "robot": {"model": robot}, "command": [{"t": 0.0, "vx": 0.1}]})
        assert untested(s) == ""
        assert {k: getattr(s.params.gait, k) for k in TIMING[robot]} == TIMING[robot]
        assert parse(s.to_dict()) == s
    assert TIMING["g1"] == {"double_support": 0.2}
    own = parse({"duration": 2.0, "robot": {"model": "g1"}, "gait": {"double_support": 0.1}})
    assert own.params.gait.double_support == 0.1  # the user's, and said
    assert untested(own).startswith("gait.double_support = 0.1 s (tested: 0.2 to 0.3 s)")
    assert parse({"duration": 2.0}).params.gait.double_support == 0.1  # the paper's biped


def test_a_scenario_moved_onto_a_robot_takes_its_legs_and_says_what_it_asks_beyond_them():
    """``validate --robot talos paper-s2``: the robot's numbers and step limits change, the
    point mass's timing and 1 m/s stay, and that speed is said in one line before walking."""
    point_mass = load("paper-s2")
    with pytest.warns(SlipwalkWarning) as said:
        talos = with_robot(point_mass, "talos")
    assert [str(w.message) for w in said] == [
        "gait.max_step_length 0.6 -> 0.35 m, gait.min_step_width 0.2 -> 0.17 m, "
        "gait.max_step_width 0.4 -> 0.3 m: the scenario's step limits replaced by those of "
        'talos (to keep its own, write [robot] model = "talos" in it)'
    ]
    g = talos.params.gait
    assert {k: getattr(g, k) for k in STEP_LIMITS["talos"]} == STEP_LIMITS["talos"]
    assert (g.single_support, g.double_support) == (
        point_mass.params.gait.single_support,
        point_mass.params.gait.double_support,
    )
    # 1 m/s on 0.35 m steps: the plan holds (slower: speed is a cost), the speed is said
    assert before_walking(talos) == [untested(talos)]
    assert untested(talos).startswith("command[0].vx = 1 m/s (tested: -0.2 to 0.4 m/s)")
    fast = _talos(command={"vx": 0.42})  # beyond the tested 0.4 m/s, the plan holds
    (line,) = before_walking(fast)
    assert line == untested(fast) and line.startswith("command[0].vx = 0.42 m/s")
    with pytest.warns(SlipwalkWarning, match=r"before walking: command\[0\].vx = 0.42 m/s"):
        say_before_walking([line])
    slow = dataclasses.replace(talos, command=dataclasses.replace(talos.command, vx=(0.3,)))
    assert untested(slow) == ""


def test_a_robot_replacing_step_limits_names_only_those_it_changes():
    """A fresh user's ``--robot`` replaced the scenario's step limits without a word: each
    one it changes is said, old and new; none changed, nothing said."""
    with pytest.warns(SlipwalkWarning, match="step limits replaced") as said:
        with_robot(load("g1-walk"), "talos")  # max_step_width 0.3 on both
    (line,) = [str(w.message) for w in said]
    assert line.startswith("gait.max_step_length 0.25 -> 0.35 m, gait.min_step_width 0.16 -> ")
    assert "max_step_width" not in line
    same = parse({"duration": 2.0, "gait": STEP_LIMITS["talos"]})
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert with_robot(same, "talos").params.gait == same.params.gait
        assert with_robot(load("talos-s2"), "talos") == load("talos-s2")


def test_each_robot_model_has_its_ranges_and_the_reach_of_its_bundled_scenarios():
    assert set(RANGES) == set(STEP_LIMITS) == set(TIMING) == set(ROBOT_MODELS)
    for name, robot in (("talos-s2", "talos"), ("g1-walk", "g1")):
        g = load(name).params.gait
        assert {k: getattr(g, k) for k in STEP_LIMITS[robot]} == STEP_LIMITS[robot]


def test_an_unknown_floor_the_plan_cannot_walk_even_told_is_said_before_walking():
    """G1 campaign episode 53 (seed 20270303: a fixed footstep plan, the floor down to 0.176
    unannounced) fell: the estimator read a creep at 0.174, the MPC was told 0.166, and
    every plan degraded. Its LIPM alone, told only the schedule, held (no slip to read), so
    the episode counted as walkable; told the real floor it degrades too: the floor cannot
    carry the plan, the user's choice, said before walking (here: the point mass's 0.3 m/s
    on a drop to 0.075, which the LIPM's own estimator never reads)."""
    from slipwalk.scenario.limits import _lipm, checks, floor_told

    def unknown(mu):
        return parse({
            "duration": 4.0, "command": [{"t": 0.0, "vx": 0.3}],
            "friction": {"schedule": [{"t": 0.0, "mu": 0.5}], "estimate": "online",
                         "ground": [{"t": 0.0, "mu": 0.5}, {"t": 2.0, "mu": mu}]},
        })  # fmt: skip

    sc = unknown(0.075)
    assert not _lipm(sc).degraded  # told the schedule: walkable
    told = floor_told(sc)
    assert told.ground is None and told.friction == sc.ground and not told.estimation.online
    line = checks(sc).degraded
    assert line.startswith("the MPC's plan degrades on the LIPM alone even told the floor it walks")
    assert "friction.ground (mu 0.075" in line
    assert checks(unknown(0.2)).degraded == ""  # a floor it can walk: nothing said
