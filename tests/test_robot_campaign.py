"""The robot campaign (issue 24, items 1 and 2): what it draws, its records, the same table
on one worker, after an interruption and on a Dask cluster, and any episode as a scenario
file that ``slipwalk validate`` walks to the same figures.

The draws are checked on 300 episodes without walking; the walks are a few episodes of
4 s (the full campaign is a benchmark: docs/guide/stress.md).
"""

import dataclasses
import json
import math
import subprocess
import sys

import numpy as np
import pytest

from slipwalk.campaign import RANGES, RobotCampaign, journal_of, run
from slipwalk.campaign.robot import COMMANDS, KNOWN_FLOORS, UNKNOWN_FLOORS
from slipwalk.errors import OutputError, ParameterError
from slipwalk.scenario.definition import Push


@pytest.mark.parametrize("robot", sorted(RANGES))
def test_every_draw_is_a_scenario_within_the_robots_ranges(robot):
    c = RobotCampaign(robot=robot, seed=11, episodes=300)
    r = RANGES[robot]
    seen = {"floor": set(), "command": set(), "timing": set(), "yaw": []}
    for i in range(c.episodes):
        ep = c.episode(i)
        sc = ep.scenario()  # parses: every key in its range
        g = sc.params.gait
        assert g.sample_time in r.sample_times
        assert r.single_support[0] - 1e-9 <= g.single_support <= r.single_support[1] + 1e-9
        assert g.double_support <= r.double_support[1] + 1e-9
        assert r.max_step_length[0] <= g.max_step_length <= r.max_step_length[1]
        assert r.min_step_width[0] <= g.min_step_width <= r.min_step_width[1]
        assert r.max_step_width[0] <= g.max_step_width <= r.max_step_width[1]
        assert r.delta[0] <= sc.params.weights.delta <= r.delta[1]
        assert r.duration[0] <= sc.duration <= r.duration[1]
        assert sc.params.robot.model == robot
        assert sc.estimation.online == (not ep.known)
        if ep.push_t is not None:
            assert 0.0 <= ep.push_fraction <= c.max_push
            assert 1.5 - 1e-9 <= ep.push_t <= sc.duration - 2.0 + 1e-9
        if ep.timing == "adaptive":  # only where the tool plans it
            assert ep.known and ep.floor != "patch" and sc.start.yaw == 0.0
        seen["floor"].add(ep.category)
        seen["command"].add(ep.command)
        seen["timing"].add(ep.timing)
        seen["yaw"].append(sc.start.yaw)
    assert seen["floor"] == {f"known {f}" for f in KNOWN_FLOORS} | {
        f"unknown {f}" for f in UNKNOWN_FLOORS
    }
    assert seen["command"] == set(COMMANDS)
    assert seen["timing"] == {"fixed", "adaptive"}
    yaws = np.array(seen["yaw"])
    assert yaws.min() < -2.5 and yaws.max() > 2.5  # start yaws anywhere in [-pi, pi]


def test_the_cone_target_counts_lift_offs_and_says_them_apart():
    """The issue's cone target leaves out touch-down only: an episode above its cone in a
    lift-off window alone (MuJoCo's corners popping in and out under an unloading sole,
    e-weak2) still misses it, counted apart; one without the key (an older journal) reads 0."""
    from slipwalk.campaign.results import _Group

    g = _Group()
    base = {"error": "", "fell": False, "lipm_feasible": True, "push_fraction": 0.0}
    for cone, lift in ((0.5, 1.11), (1.05, 0.2), (0.9, math.nan)):
        g.add({**base, "total_slip": 1e-4, "max_cone_usage": cone, "max_liftoff_cone_usage": lift})
    g.add({**base, "total_slip": 1e-4, "max_cone_usage": 0.3})
    row = g.row()
    assert (row["cone_over_1"], row["cone_over_1_liftoff"], row["max_cone_usage"]) == (2, 1, 1.11)


def test_the_unknown_floor_target_says_why_each_episode_misses():
    """A fresh user's unknown-floor episode, 0.062 mm with the estimator and without, was
    counted a miss with no word why: a tenth of a walk that hardly slips is below what a
    touch-down settles. Still a miss (the target as written), but said apart."""
    from slipwalk.campaign.results import Summary

    s = Summary(RobotCampaign(robot="talos", seed=11, episodes=4))
    s.unknown = [
        {"fell": True, "slip": 1e-3, "without_slip": 0.1},
        {"fell": False, "slip": 40e-3, "without_slip": 0.5},
        {"fell": False, "slip": 0.062e-3, "without_slip": 0.062e-3},
        {"fell": False, "slip": 1e-3, "without_slip": 0.1},  # a tenth: holds
    ]
    got = s.targets()["unknown floors"]
    assert not got["holds"]
    assert got["measured"].startswith("3 of 4 miss (1 fell, 1 over 30 mm, 1 above the share, ")
    assert "1 of them where the walk without slips under 2 mm" in got["measured"]


def test_a_past_pi_episode_turns_across_pi():
    c = RobotCampaign(robot="talos", seed=11, episodes=300)
    ep = next(c.episode(i) for i in range(300) if c.episode(i).command == "past-pi")
    sc = ep.scenario()
    wz = sc.command.wz[0]
    # starts within 0.55 rad of +-pi, turning towards it: crosses it within the walk
    assert abs(sc.start.yaw) > 2.5 and np.sign(wz) == np.sign(sc.start.yaw)
    assert abs(wz) * sc.duration > math.pi - abs(sc.start.yaw)


def test_pushes_are_sized_against_the_capture_bound_of_their_state():
    c = RobotCampaign(robot="g1", seed=3, episodes=40)
    ep = next(c.episode(i) for i in range(40) if c.episode(i).push_t is not None)
    sized = ep.sized()
    assert sized.push_bound > 0
    size = math.hypot(*sized.impulse)
    assert size == pytest.approx(ep.push_fraction * sized.push_bound, rel=1e-12)
    assert sized.sized() is sized


def test_bad_campaigns_name_the_field():
    for kw, field in (
        ({"robot": "atlas"}, "stress.robot"),
        ({"controller": "servo"}, "stress.controller"),
        ({"episodes": 0}, "stress.episodes"),
        ({"duration": 2.0}, "stress.duration"),
        ({"max_push": -1.0}, "stress.max_push"),
        ({"seed": -3}, "stress.seed"),
    ):
        with pytest.raises(ParameterError) as e:
            RobotCampaign(**kw)
        assert e.value.field == field
    with pytest.raises(ParameterError, match="index"):
        RobotCampaign(episodes=3).episode(3)


def test_a_push_beyond_its_capture_bound_is_named():
    from slipwalk.scenario import parse
    from slipwalk.scenario.limits import beyond_bound, push_sizes

    d = {"duration": 4.0, "command": [{"t": 0.0, "vx": 0.5}]}
    within = parse({**d, "push": [{"t": 2.0, "impulse_y": 5.0}]})
    beyond = parse({**d, "push": [{"t": 2.0, "impulse_y": 5.0}, {"t": 1.0, "impulse_x": 300.0}]})
    assert push_sizes(within)[0].fraction < 1.0 and beyond_bound(within) == []
    (line,) = beyond_bound(beyond)
    assert line.startswith("push[1] at t = 1 s is beyond the robot's capture bound")
    assert "sagittal" in line
    sizes = push_sizes(beyond)  # in time order
    # in the push's m/s too (a file may give dvx): 300 N s over the point mass's 60 kg
    bound = sizes[0].bounds[0]
    assert line.endswith(f"(5 against {bound:.3g} m/s of CoM velocity at robot.mass 60 kg)")
    assert [s.push.t for s in sizes] == [1.0, 2.0] and sizes[0].fraction > 1.0


def test_a_push_beyond_its_bound_is_named_once_before_walking():
    from slipwalk.scenario import parse
    from slipwalk.scenario.limits import before_walking, beyond_bound, degraded_plans

    d = {"duration": 4.0, "command": [{"t": 0.0, "vx": 0.5}]}
    sc = parse({**d, "push": [{"t": 1.0, "impulse_x": 300.0}]})
    # the plan degrades after it too: that line would name push[0] a second time
    assert "after push[0] at 1 s" in degraded_plans(sc)
    assert before_walking(sc) == beyond_bound(sc)
    # adaptive timing's bound is the best of every timing its window allows: it says so
    adaptive = parse(
        {**d, "mpc": {"step_timing": "adaptive"}, "push": [{"t": 1.0, "impulse_x": 300.0}]}
    )
    (line,) = beyond_bound(adaptive)
    assert "the LIPM with any step timing its window allows" in line


G1_GAIT = {
    "sample_time": 0.1, "single_support": 0.6, "double_support": 0.2, "horizon": 15,
    "footsteps": 2, "max_step_length": 0.26, "min_step_width": 0.17, "max_step_width": 0.29,
    "double_support_zmp": "midpoint",
}  # fmt: skip


def g1(**gait) -> dict:
    return {
        "duration": 4.0, "robot": {"model": "g1"}, "gait": {**G1_GAIT, **gait},
        "friction": {"schedule": [{"t": 0.0, "mu": 0.7}]}, "command": [{"t": 0.0, "vx": 0.1}],
    }  # fmt: skip


def test_a_plan_that_degrades_on_the_lipm_names_the_keys_that_decide_it():
    from slipwalk.scenario import parse
    from slipwalk.scenario.limits import degraded_plans

    assert degraded_plans(parse(g1())) == ""
    # G1's sole is narrower than half its step width: the midpoint box of a one-sample
    # double support lies off both soles, and the weight cannot shift from rest
    line = degraded_plans(parse(g1(double_support=0.1)))
    assert 'gait.double_support_zmp = "midpoint"' in line and "0.1 s (1 samples)" in line
    assert degraded_plans(parse(g1(double_support=0.1, double_support_zmp="previous-foot"))) == ""
    icy = g1()
    icy["friction"]["schedule"] = [{"t": 0.0, "mu": 0.05}]
    line = degraded_plans(parse(icy))
    assert "without the friction rows it holds" in line and "mu 0.05 from 0 s" in line


def test_a_plan_degraded_by_its_own_zmp_margin_or_by_an_untold_floor_names_them():
    # a user's Talos with robot.zmp_margin = 0.064 m (a ZMP box 2 mm wide): the line named
    # the gait and the command, never the margin; G1 on a floor told 0.5 that drops to 0.05
    # unannounced: it named friction.schedule (0.5), not the floor the estimator read
    from slipwalk.scenario import parse
    from slipwalk.scenario.limits import degraded_plans

    narrow = {"name": "narrow", "duration": 2.0, "robot": {"model": "talos", "zmp_margin": 0.064},
              "command": [{"t": 0.0, "vx": 0.1}]}  # fmt: skip
    line = degraded_plans(parse(narrow))
    assert "robot.zmp_margin = 0.064 m leaves the ZMP a box of 0.082 x 0.002 m" in line
    assert degraded_plans(parse({**narrow, "robot": {"model": "talos"}})) == ""
    icy = {
        "name": "icy", "duration": 4.5, "robot": {"model": "g1"},
        "gait": {"sample_time": 0.1, "single_support": 0.5, "double_support": 0.2, "horizon": 14,
                 "max_step_length": 0.25, "min_step_width": 0.16, "max_step_width": 0.3},
        "weights": {"gamma": 60.0, "delta": 10.0}, "mpc": {"velocity_tracking": "stride"},
        "friction": {"schedule": [{"t": 0.0, "mu": 0.5}], "estimate": "online",
                     "ground": [{"t": 0.0, "mu": 0.5}, {"t": 3.5, "mu": 0.05}]},
        "command": [{"t": 0.0, "vx": 0.15}],
    }  # fmt: skip
    line = degraded_plans(parse(icy))
    assert "the real floor (friction.ground, as the estimator read it" in line
    assert "friction.schedule" not in line


def test_a_floor_too_low_to_stand_on_names_the_gait_not_a_command_of_zero():
    # a fresh user's floor of 0.02 at vx = 0: the line named "the gait's sway and the
    # command", though the robot was asked to stand
    from slipwalk.scenario import parse
    from slipwalk.scenario.limits import degraded_plans

    ice = {"duration": 3.0, "friction": {"schedule": [{"t": 0.0, "mu": 0.02}]}}
    stand = degraded_plans(parse({**ice, "command": [{"t": 0.0, "vx": 0.0}]}))
    assert stand.endswith("below what this gait's sway alone needs")
    walk = degraded_plans(parse({**ice, "command": [{"t": 0.0, "vx": 0.3}]}))
    assert walk.endswith("below what this gait's sway and the command need")


def test_a_plan_degraded_by_a_push_names_the_push_not_the_gait():
    # a user's G1 on mu 0.3, pushed sideways 8 N s (0.92 of its capture bound): the one
    # degraded sample, after the push, named "gait.single_support, gait.double_support and
    # the command"; the same gait without the push holds
    from slipwalk.scenario import parse
    from slipwalk.scenario.limits import degraded_plans

    gait = {"single_support": 0.5, "double_support": 0.2, "horizon": 14, "max_step_length": 0.25,
            "min_step_width": 0.16, "max_step_width": 0.3, "double_support_zmp": "midpoint",
            "min_single_support": 0.3, "max_single_support": 0.8, "min_double_support": 0.1}  # fmt: skip
    pushed = {"duration": 4.0, "robot": {"model": "g1"}, "gait": gait,
              "weights": {"gamma": 100.0, "delta": 50.0}, "mpc": {"step_timing": "adaptive"},
              "friction": {"schedule": [{"t": 0.0, "mu": 0.3}]},
              "command": [{"t": 0.0, "vx": 0.2}], "push": [{"t": 2.3, "impulse_y": 8.0}]}  # fmt: skip
    line = degraded_plans(parse(pushed))
    assert "after push[0] at 2.3 s" in line and "without push[0] it holds" in line
    assert "gait.single_support" not in line and "of the capture bound" in line
    assert degraded_plans(parse({**pushed, "push": []})) == ""


def test_a_fixed_footstep_plan_a_push_degrades_names_the_mode_not_the_push():
    # a fresh user's Talos on a fixed four-step plan, pushed -20 N s (0.36 of its bound)
    # in its last swing: 26 of 60 plans degraded and the line asked for "a smaller push[0],
    # or a gait with more reach"; the same plan tracked holds, not a word said
    from slipwalk.scenario import parse
    from slipwalk.scenario.limits import degraded_plans

    plan = {"duration": 6.0, "robot": {"model": "talos"},
            "gait": {"single_support": 0.7, "double_support": 0.2, "horizon": 18,
                     "max_step_length": 0.3, "min_step_width": 0.17, "max_step_width": 0.32,
                     "double_support_zmp": "midpoint"},
            "weights": {"gamma": 100.0, "delta": 10.0},
            "friction": {"schedule": [{"t": 0.0, "mu": 0.5}]},
            "footstep_plan": {"mode": "fixed"},
            "footstep": [{"x": 0.2, "y": 0.085}, {"x": 0.4, "y": -0.085},
                         {"x": 0.6, "y": 0.085}, {"x": 0.6, "y": -0.085}],
            "push": [{"t": 3.4, "impulse_y": -20.0}]}  # fmt: skip
    line = degraded_plans(parse(plan))
    assert 'footstep_plan.mode = "fixed"' in line and '"track" holds' in line
    assert "a smaller push" not in line
    assert degraded_plans(parse({**plan, "footstep_plan": {"mode": "track"}})) == ""


pytest.importorskip("mujoco")
pytest.importorskip("cmeel")

SHORT = RobotCampaign(robot="g1", seed=5, episodes=2, duration=4.0)


class HaltError(Exception):
    pass


@pytest.fixture(scope="module")
def resumed(tmp_path_factory):
    """SHORT interrupted after its first episode, then resumed."""
    out = tmp_path_factory.mktemp("resumed") / "r.json"

    def stop_after_first(r):
        raise HaltError

    with pytest.raises(HaltError):
        run(SHORT, out, each=stop_after_first)
    kept = journal_of(out).read_text().splitlines()
    assert len(kept) == 2 and not out.exists()  # the campaign's line and one episode
    summary = run(SHORT, out, resume=True)
    assert not journal_of(out).exists()
    return out, summary


def test_an_interrupted_campaign_resumes_and_keeps_every_record(resumed):
    out, summary = resumed
    data = json.loads(out.read_text())
    assert [e["index"] for e in data["episodes"]] == [0, 1]
    for e in data["episodes"]:
        assert not e["error"], e["error"]
        assert e["robot"] == "g1" and e["controller"] == "torque"
        assert e["walked"] > 0 and e["cpu_time"] > 0
        assert e["max_cone_usage"] > 0 and e["max_usage"] > 0
        assert sum(e["plan_status"].values()) > 0
        if e["fell"]:
            assert e["fall_cause"]
    assert data["summary"] == json.loads(json.dumps(summary.to_dict()))
    assert summary.groups["all"].episodes == 2


def test_a_campaign_on_a_dask_cluster_gives_the_same_table(resumed, tmp_path):
    distributed = pytest.importorskip("distributed")
    import logging

    _, serial = resumed
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0",
        silence_logs=logging.CRITICAL,
    ) as cluster:  # fmt: skip
        summary = run(SHORT, tmp_path / "d.json", scheduler=cluster.scheduler_address)
    assert summary.to_dict() == serial.to_dict()
    assert summary.table() == serial.table()


def test_a_journal_is_not_overwritten_nor_resumed_as_another_campaign(tmp_path):
    out = tmp_path / "r.json"
    journal_of(out).write_text('{"campaign": "another"}\n')
    with pytest.raises(OutputError, match="--resume"):
        run(SHORT, out)
    with pytest.raises(OutputError, match="another campaign"):
        run(SHORT, out, resume=True)
    assert journal_of(out).read_text() == '{"campaign": "another"}\n'


def test_a_refused_force_out_keeps_the_interrupted_campaigns_journal(tmp_path):
    from slipwalk.cli import main

    out = tmp_path / "r.json"
    out.mkdir()  # not a file: --out is refused
    journal_of(out).write_text('{"campaign": "interrupted"}\n')
    assert main(["stress", "--robot", "g1", "--episodes", "1", "--out", str(out), "--force"]) == 5
    assert journal_of(out).read_text() == '{"campaign": "interrupted"}\n'


def slipwalk(*args, cwd):
    return subprocess.run(
        [sys.executable, "-m", "slipwalk", *args], capture_output=True, text=True, cwd=cwd
    )


def test_an_exported_episode_is_walked_by_validate_to_the_campaigns_figures(resumed, tmp_path):
    out, _ = resumed
    opts = ["stress", "--robot", "g1", "--seed", "5", "--episodes", "2", "--duration", "4"]
    for i, record in enumerate(json.loads(out.read_text())["episodes"]):
        p = slipwalk(*opts, "--export", str(i), f"ep{i}.toml", cwd=tmp_path)
        assert p.returncode == 0, p.stderr
        p = slipwalk("validate", f"ep{i}.toml", "--out", f"v{i}", "--no-figure", cwd=tmp_path)
        assert p.returncode == 0, p.stderr
        walked = json.loads((tmp_path / f"v{i}" / "validation.json").read_text())["summary"]
        for key in ("total_slip", "max_usage", "max_cone_usage", "fell", "max_dcm_error"):
            assert walked[key] == record[key], key  # bit for bit
        # the record keeps what validate warns of (episode 0: its width and its shortfall;
        # it kept none, walked without validate's checks and warnings)
        said = [line.removeprefix("slipwalk: warning: ") for line in p.stderr.splitlines()]
        assert said == record["warnings"]


def test_validate_says_a_push_is_beyond_its_bound_before_walking(tmp_path):
    (tmp_path / "p.toml").write_text(
        "duration = 3.0\n[[command]]\nt = 0.0\nvx = 0.5\n"
        "[[push]]\nt = 1.0\nimpulse_x = 300.0\nimpulse_y = 0.0\n"
    )
    p = slipwalk("validate", "p.toml", "--out", "v", "--no-figure", cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    lines = p.stderr.splitlines()
    (warning,) = [line for line in lines if "beyond the robot's capture bound" in line]
    assert warning.startswith("slipwalk: warning: before walking: push[0] at t = 1 s is beyond")
    # the plan it degrades is not said again: that line named the same push
    assert [line for line in lines if "push[0]" in line] == [warning]


def test_the_checks_before_walking_leave_the_walks_warnings_to_the_walk():
    """Campaign episode g1-0 (a footstep plan longer than the walk, a push) was told twice
    that its last steps are not walked: the push's what-if walk said it too."""
    import warnings

    from slipwalk.errors import SlipwalkWarning
    from slipwalk.scenario import load
    from slipwalk.scenario.limits import before_walking

    s = load("plan-turn-in-place")
    s = dataclasses.replace(s, duration=2.0, pushes=(Push(t=1.0, dv=(0.0, 0.05)),))
    assert any("not walked" in m for m in s.late_changes())
    with warnings.catch_warnings(record=True) as got:
        warnings.simplefilter("always")
        before_walking(s)
    assert [w for w in got if issubclass(w.category, SlipwalkWarning)] == []


def test_robot_options_are_checked_before_any_walk(tmp_path):
    for args, option in (
        (["--robot", "talos", "--step-timing", "adaptive"], "--step-timing"),
        (["--robot", "g1", "--terminal", "on"], "--terminal"),
        (["--controller", "torque"], "--controller"),
        (["--resume"], "--resume"),
        (["--robot", "g1", "--resume"], "--resume"),
        (["--robot", "g1", "--duration", "2"], "--duration"),
    ):
        p = slipwalk("stress", *args, cwd=tmp_path)
        assert p.returncode == 2, (args, p.stderr)
        assert option in p.stderr and "Traceback" not in p.stderr
        assert len(p.stderr.strip().splitlines()) == 1
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("walked", [0, 1])
def test_an_interrupted_campaign_says_once_what_it_kept(tmp_path, capsys, monkeypatch, walked):
    """A user's Ctrl-C before the first episode ended was told the episodes were 'kept in
    r.json.partial ... --resume finishes the campaign' with no journal there, and
    'slipwalk: interrupted' a second time."""
    import slipwalk.campaign
    from slipwalk.cli import main

    out = tmp_path / "r.json"

    def interrupted(campaign, path, **kw):
        if walked:
            journal_of(path).write_text('{"campaign": "head"}\n{"index": 0}\n')
        raise KeyboardInterrupt

    monkeypatch.setattr(slipwalk.campaign, "run", interrupted)
    assert main(["stress", "--robot", "g1", "--episodes", "2", "--out", str(out)]) == 130
    err = capsys.readouterr().err
    assert err.count("slipwalk: interrupted") == 1 and len(err.splitlines()) == 1, err
    assert ("--resume" in err) == bool(walked), err
