"""Bad inputs at every boundary: each gets a slipwalk error naming the field, the value and
what is allowed, on one line; the command line exits with the branch's own status.

(Rows already in test_scenario.py are not repeated here.)
"""

import math
import subprocess
import sys
import textwrap

import numpy as np
import pytest

from slipwalk import cli
from slipwalk.errors import ParameterError, ScenarioError, SlipwalkError, SolveError
from slipwalk.mpc import WalkingMPC
from slipwalk.mpc.gait import Side, SupportState, initial_support
from slipwalk.params import FrictionCone, GaitParams, MPCParams, RobotParams, Weights
from slipwalk.scenario import Push, Scenario, load, parse
from slipwalk.scenario.closed_loop import simulate
from slipwalk.scenario.schedule import CommandSchedule, FrictionSchedule
from slipwalk.tools import stress

NAN, INF = math.nan, math.inf
HEAD = 'name = "bad"\nduration = 1.2\n'


def assert_names(exc: SlipwalkError, field: str, words: str) -> None:
    text = str(exc)
    assert isinstance(exc, ParameterError)
    assert exc.field == field, text
    if words == "missing":  # a key not given has no value to show ("= None" misled)
        assert text.startswith(f"{field} is missing: expected "), text
    else:
        assert text.startswith(f"{field} = ") and "is invalid: expected" in text, text
    assert words in text, text
    assert "\n" not in text


# (TOML after HEAD, field, words): scenario files
FILES = [
    ("", None, None),  # the head alone is valid
    ('name = "x"\nduration = nan\n', "duration", "finite"),
    ('name = "x"\nduration = 0.0\n', "duration", "> 0"),
    ('name = "x"\nduration = -1.2\n', "duration", "> 0"),
    ("[robot]\ncom_height = inf\n", "robot.com_height", "finite"),
    ("[robot]\nfoot_width = 0.0\n", "robot.foot_width", "> 0"),
    ("[robot]\nfoot_length = -0.2\n", "robot.foot_length", "> 0"),
    ("[robot]\nmass = -60.0\n", "robot.mass", "> 0"),
    ("[robot]\ntoe_margin = -0.01\n", "robot.toe_margin", ">= 0"),
    ("[robot]\ntoe_margin = 0.1\n", "robot.toe_margin", "below half the sole's length less"),
    ('[robot]\ntoe_margin = "toe"\n', "robot.toe_margin", "a number"),
    ("[gait]\nsample_time = 0.0\n", "gait.sample_time", "> 0"),
    ("[gait]\nsample_time = -0.1\n", "gait.sample_time", "> 0"),
    ("[gait]\ndouble_support = 0.12\n", "gait.double_support", "nearest valid value: 0.1"),
    ("[gait]\nsingle_support = 0.0\n", "gait.single_support", "> 0"),
    ("[gait]\nmax_step_length = -0.6\n", "gait.max_step_length", "> 0"),
    ("[gait]\nmax_step_width = 0.0\n", "gait.max_step_width", "> 0"),
    ("[gait]\nfootsteps = 1\n", "gait.footsteps", "at least 2"),
    ("[gait]\nhorizon = 12.5\n", "gait.horizon", "an integer"),
    ("[gait]\nhorizon = 0\n", "gait.horizon", "an integer >= 1"),
    ("[weights]\nbeta = -1.0\n", "weights.beta", ">= 0"),
    ("[weights]\ndelta = nan\n", "weights.delta", "finite"),
    ("[weights]\nalpha = 0.0\n", "weights.alpha", "> 0"),
    ("[friction]\nschedule = [ { t = 0.0, mu = 0.0 } ]\n", "friction.schedule[0].mu", "> 0"),
    ("[friction]\nschedule = [ { t = 0.0, mu = inf } ]\n", "friction.schedule[0].mu", "finite"),
    ("[friction]\nschedule = [ { t = 0.1, mu = 0.5 } ]\n", "friction.schedule[0].t", "t = 0"),
    ("[friction]\nschedule = [ { t = 0.0 } ]\n", "friction.schedule[0].mu", "missing"),
    ("[friction]\nschedule = [ { mu = 0.5 } ]\n", "friction.schedule[0].t", "missing"),
    (
        "[friction]\nschedule = [ { t = 0.0, mu = 0.5 }, { t = 1.0, mu = 0.4 }, "
        "{ t = 0.5, mu = 0.3 } ]\n",
        "friction.schedule[2].t",
        "increase",
    ),
    (
        "[friction]\nschedule = [ { t = 0.0, mu = 0.5 }, { t = 0.74, mu = 0.3 } ]\n",
        "friction.schedule[1].t",
        "nearest valid value: 0.7",
    ),
    (
        "[friction]\nground = [ { t = 0.0, mu = 0.5 }, { t = 0.0, mu = 0.2 } ]\n",
        "friction.ground[1].t",
        "increase",
    ),
    ("[friction]\nground = [ { t = 0.0, mu = -0.1 } ]\n", "friction.ground[0].mu", "> 0"),
    ("[friction]\nschedule = 0.5\n", "friction.schedule", "an array"),
    ("[friction]\ncone = 'pyramid'\nfacets = 6\n", "friction.facets", "polygon"),
    ("[mpc]\nterminal_constraint = 1\n", "mpc.terminal_constraint", "true or false"),
    ("[mpc]\nterminal = true\n", "mpc.terminal", "did you mean 'terminal_constraint'"),
    ("[[command]]\nt = 0.0\nvx = nan\n", "command[0].vx", "finite"),
    ("[[command]]\nt = 0.0\n[[command]]\nt = 0.0\nvx = 1.0\n", "command[1].t", "increase"),
    ("[[command]]\nt = 0.0\n[[command]]\nt = 0.33\nvx = 1.0\n", "command[1].t", "0.3"),
    ("[[command]]\nvx = 1.0\n", "command[0].t", "missing"),
    ("[[push]]\nt = 0.5\n", "push[0]", "impulse_x"),
    ("[[push]]\nt = -0.5\ndvx = 0.1\n", "push[0].t", ">= 0"),
    ("[[push]]\nt = 5.0\ndvx = 0.1\n", "push[0].t", "[0, duration = 1.2)"),
    ("[[push]]\nt = 1.2\ndvx = 0.1\n", "push[0].t", "[0, duration = 1.2)"),
    ("[[push]]\nt = 0.55\ndvx = 0.1\n", "push[0].t", "nearest valid value: 0.5"),
    ("[[push]]\nt = 0.5\nimpulse_x = inf\n", "push[0].impulse_x", "finite"),
    ("[[push]]\nt = 0.5\nimpulse_x = 'big'\n", "push[0].impulse_x", "a number"),
    ("[[push]]\nt = 0.5\ndvx = 0.1\n[[push]]\nt = 0.5\ndvy = 0.1\n", "push[1].t", "push[0]"),
    ("[[push]]\nt = 0.5\nforce = 3.0\n", "push[0].force", "one of the keys"),
    ("[extra]\nx = 1\n", "extra", "unknown key"),
    ("[robot]\nmodel = 'Talos'\n", "robot.model", "did you mean 'talos'?"),
]


@pytest.mark.parametrize("text,field,words", FILES, ids=[f[1] or "valid" for f in FILES])
def test_bad_scenario_files(tmp_path, text, field, words):
    path = tmp_path / "s.toml"
    path.write_text(text if text.startswith("name") else HEAD + text)
    if field is None:
        assert load(path).duration == 1.2
        return
    with pytest.raises(ScenarioError) as err:
        load(path)
    assert_names(err.value, field, words)


def test_unreadable_scenario_files(tmp_path):
    binary = tmp_path / "bin.toml"
    binary.write_bytes(b"\xff\xfe\x00garbage")
    with pytest.raises(ScenarioError, match="UTF-8") as err:
        load(binary)
    assert str(binary) in str(err.value)
    broken = tmp_path / "broken.toml"
    broken.write_text("duration = = 1\n")
    with pytest.raises(ScenarioError, match="valid TOML"):
        load(broken)
    with pytest.raises(ScenarioError, match="readable file"):
        load(tmp_path)  # a directory


def test_the_scenario_a_walk_wrote_loads_back_to_walk_again(tmp_path):
    # a user re-walking what validation.json said it walked got "expected valid TOML"
    import json

    assert cli.main(["run", "paper-s2", "--out", str(tmp_path / "r"), "--no-figure"]) == 0
    written = tmp_path / "r" / "summary.json"
    assert load(written).to_dict() == load("paper-s2").to_dict()
    (tmp_path / "s.json").write_text(json.dumps(load("paper-s2").to_dict()))
    assert load(tmp_path / "s.json").to_dict() == load("paper-s2").to_dict()
    (tmp_path / "c.json").write_text(json.dumps({"campaign": {"seed": 5}, "episodes": []}))
    with pytest.raises(ScenarioError, match="--export N"):
        load(tmp_path / "c.json")
    (tmp_path / "list.json").write_text("[1, 2]")
    with pytest.raises(ScenarioError, match="a JSON object"):
        load(tmp_path / "list.json")
    (tmp_path / "bad.json").write_text("{")
    with pytest.raises(ScenarioError, match="valid JSON"):
        load(tmp_path / "bad.json")


SUPPORT = SupportState((0.0, -0.1), (0.0, 0.1), Side.RIGHT, 0)

# (callable, field, words): the API's constructors
CONSTRUCTORS = [
    (lambda: RobotParams(com_height=0), "robot.com_height", "> 0"),
    (lambda: RobotParams(foot_length=NAN), "robot.foot_length", "finite"),
    (lambda: RobotParams(mass="60"), "robot.mass", "a real number"),
    (lambda: RobotParams(toe_margin=0.095, zmp_margin=0.01), "robot.toe_margin", "(0.09 m)"),
    (lambda: RobotParams(toe_margin=NAN), "robot.toe_margin", "finite"),
    (
        lambda: GaitParams(double_support_zmp="transfer"),
        "gait.double_support_zmp",
        "at least 2 samples (gait.double_support 0.1 s is 1 of 0.1 s)",
    ),
    (lambda: GaitParams(sample_time=-0.1), "gait.sample_time", "> 0"),
    (lambda: GaitParams(sample_time=INF), "gait.sample_time", "finite"),
    (lambda: GaitParams(single_support=0.55), "gait.single_support", "nearest valid value: 0.5"),
    (lambda: GaitParams(double_support=-0.1), "gait.double_support", ">= 0"),
    (lambda: GaitParams(horizon=4), "gait.horizon", "at least one step, 6 samples"),
    (lambda: GaitParams(horizon=12.0), "gait.horizon", "an integer"),
    (lambda: GaitParams(min_step_width=0.5), "gait.min_step_width", "max_step_width = 0.4"),
    (lambda: GaitParams(max_step_length=0.0), "gait.max_step_length", "> 0"),
    (lambda: GaitParams(double_support_zmp="left"), "gait.double_support_zmp", "midpoint"),
    (lambda: Weights(beta=-1), "weights.beta", ">= 0"),
    (lambda: Weights(gamma=INF), "weights.gamma", "finite"),
    (lambda: Weights(footstep=0.0), "weights.footstep", "> 0"),
    (lambda: FrictionCone("polygon", 5), "friction.facets", "even"),
    (lambda: MPCParams(robot="tall"), "robot", "RobotParams"),
    (lambda: MPCParams(terminal_constraint="yes"), "terminal_constraint", "true or false"),
    (lambda: FrictionSchedule((0.0, 1.0), (0.5, 0.0)), "friction.schedule[1].mu", "> 0"),
    (lambda: FrictionSchedule((0.0, 1.0), (0.5, -0.2)), "friction.schedule[1].mu", "> 0"),
    (lambda: FrictionSchedule((0.0, 0.0), (0.5, 0.4)), "friction.schedule[1].t", "increase"),
    (lambda: FrictionSchedule((0.0, NAN), (0.5, 0.4)), "friction.schedule[1].t", "finite"),
    (lambda: FrictionSchedule(("a",), (0.5,)), "friction.schedule[0].t", "a real number"),
    (lambda: FrictionSchedule((0.0,), 0.5), "friction.schedule.mu", "a sequence"),
    (lambda: FrictionSchedule((0.0, 1.0), (0.5,)), "friction.schedule.mu", "one mu per time"),
    (lambda: FrictionSchedule((), ()), "friction.schedule", "at least one entry"),
    (lambda: CommandSchedule((0.0, 2.0, 1.0), (0,) * 3, (0,) * 3), "command[2].t", "increase"),
    (lambda: CommandSchedule((0.0,), (0.0, 1.0), (0.0,)), "command.vx", "one value per"),
    (lambda: CommandSchedule((0.0,), (INF,), (0.0,)), "command[0].vx", "finite"),
    (lambda: CommandSchedule((0.0,), (0.0,), None), "command.vy", "a sequence"),
    (lambda: SupportState((0.0, NAN), (0, 0), Side.LEFT), "support.stance.y", "finite"),
    (lambda: SupportState(1.0, (0, 0), Side.LEFT), "support.stance", "(x, y) pair"),
    (lambda: SupportState((0, 0), (0, 0, 0), Side.LEFT), "support.previous", "(x, y) pair"),
    (lambda: SupportState((0, 0), (0, 0), 0), "support.side", "Side.LEFT"),
    (lambda: SupportState((0, 0), (0, 0), Side.LEFT, -1), "support.phase", ">= 0"),
    (lambda: SupportState((0, 0), (0, 0), Side.LEFT, 1.5), "support.phase", "integer"),
    (lambda: Scenario("x", 1.25), "duration", "nearest valid value: 1.2"),
    (lambda: Scenario("x", NAN), "duration", "finite"),
    (lambda: Scenario("x", 1.2, friction=0.5), "friction", "FrictionSchedule"),
    (
        lambda: Scenario("x", 1.2, command=CommandSchedule((0.0, 0.45), (0, 1), (0, 0))),
        "command[1].t",
        "nearest valid value: 0.4",
    ),
    (lambda: Scenario("x", 1.2, pushes=(Push(1.5, (0, 1)),)), "push[0].t", "duration"),
    (lambda: Push(NAN, (0.0, 0.0)), "push.t", "finite"),
    (lambda: Push(1.0, (1.0,)), "push.dv", "(dvx, dvy) pair"),
    (lambda: Push(1.0, (1.0, INF)), "push.dvy", "finite"),
    (lambda: WalkingMPC(on_infeasible="ignore"), "on_infeasible", "'soften' or 'raise'"),
    (lambda: WalkingMPC(params={"gait": 1}), "params", "MPCParams"),
    (lambda: stress.Campaign(episodes=0), "stress.episodes", ">= 1"),
    (lambda: stress.Campaign(duration=6.05), "stress.duration", "nearest valid value"),
    (lambda: simulate(parse({"duration": 1.2}), com0=[NAN] * 6), "com", "shape (2, 3)"),
    (lambda: simulate(parse({"duration": 1.2}), com0=np.full((2, 3), NAN)), "com", "finite"),
    (lambda: simulate(parse({"duration": 1.2}), initial=(0, 0)), "initial", "SupportState"),
    (
        lambda: simulate(
            parse({"duration": 1.2}), mpc=WalkingMPC(MPCParams(terminal_constraint=True))
        ),
        "mpc",
        "scenario's params",
    ),
    (lambda: simulate("paper-s2"), "scenario", "a Scenario"),
]


def _id(row):
    return row[1]


@pytest.mark.parametrize("make,field,words", CONSTRUCTORS, ids=[_id(r) for r in CONSTRUCTORS])
def test_bad_api_arguments(make, field, words):
    with pytest.raises(ParameterError) as err:
        make()
    assert_names(err.value, field, words)


def _plan(com=None, support=SUPPORT, command=(0.5, 0.0), mu=0.5):
    com = np.zeros((2, 3)) if com is None else com
    return WalkingMPC().plan(com, support, command, mu)


# (kwargs of the per-tick call, field, words)
TICKS = [
    ({"com": np.full((2, 3), NAN)}, "com", "finite"),
    ({"com": np.array([[0, 0, 0], [0, INF, 0]])}, "com", "finite"),
    ({"com": np.zeros(6)}, "com", "shape (2, 3)"),
    ({"com": np.zeros((3, 2))}, "com", "shape (2, 3)"),
    # the value shown, its shape the hint (the shape was shown as if it were the value)
    ({"com": np.zeros((3, 2))}, "com", "= [[0.0, 0.0], [0.0, 0.0], [0.0, 0.0]] is invalid"),
    ({"com": np.zeros((3, 2))}, "com", "(it has shape (3, 2))"),
    ({"com": "standing"}, "com", "shape (2, 3)"),
    ({"com": [[0, 0], [0, 0, 0]]}, "com", "shape (2, 3)"),
    ({"command": (1.0,)}, "command", "(vx, vy) [m/s] or (vx, vy, wz)"),
    ({"command": (NAN, 0.0)}, "command", "finite"),
    ({"command": "fast"}, "command", "(vx, vy) [m/s] or (vx, vy, wz)"),
    ({"mu": 0.0}, "mu", "friction > 0"),
    ({"mu": -0.5}, "mu", "friction > 0"),
    ({"mu": NAN}, "mu", "finite"),
    ({"mu": None}, "mu", "finite"),
    ({"mu": "icy"}, "mu", "friction > 0"),
    ({"mu": [0.5] * 5}, "mu", "12 of them"),
    ({"mu": [0.5] * 5}, "mu", "(shape (5,))"),  # a fresh user was told "12 of them" alone
    ({"mu": np.array([0.5] * 12, dtype=object)}, "mu", "(numbers, not dtype object)"),
    ({"mu": [0.5] * 11 + [0.0]}, "mu", "friction > 0"),
    ({"mu": True}, "mu", "(numbers, not booleans)"),  # planned as 1.0 before; files refuse it
    ({"com": np.zeros((2, 3), dtype=bool)}, "com", "(numbers, not booleans)"),
    ({"mu": np.bool_(True)}, "mu", "(numbers, not booleans)"),
    ({"command": (True, False)}, "command", "(numbers, not booleans)"),  # planned as 1 m/s before
    ({"mu": 56}, "mu", "not a percentage"),  # a fresh user's 0.56
    ({"mu": [0.5] * 11 + [56.0]}, "mu", "at most 10"),
    ({"support": SupportState((0, -0.1), (0, 0.1), Side.RIGHT, 6)}, "support.phase", "[0, 5]"),
    ({"support": ((0, -0.1), (0, 0.1))}, "support", "a SupportState"),
]


@pytest.mark.parametrize(
    "kwargs,field,words", TICKS, ids=[f"{r[1]}-{i}" for i, r in enumerate(TICKS)]
)
def test_bad_per_tick_calls(kwargs, field, words):
    with pytest.raises(ParameterError) as err:
        _plan(**kwargs)
    assert_names(err.value, field, words)


def test_a_key_the_model_filled_in_is_said_to_be_the_models():
    # a G1 given a 2 cm sole: the toe margin it fails on is G1's, never written by the user
    with pytest.raises(ParameterError) as err:
        parse({"duration": 1.0, "robot": {"model": "g1", "foot_length": 0.02}})
    assert err.value.field == "robot.toe_margin"
    assert "(robot.model = 'g1' fills it: give robot.toe_margin too)" in str(err.value)
    with pytest.raises(ParameterError) as err:  # the user's own value: no such hint
        parse({"duration": 1.0, "robot": {"model": "g1", "foot_length": 0.02, "toe_margin": 0.5}})
    assert "fills it" not in str(err.value)


def test_initial_support_names_its_own_arguments():
    # a Python caller wrote x=, not the file's start.x
    with pytest.raises(ParameterError) as err:
        initial_support(MPCParams().gait, x=True)
    assert err.value.field == "x" and str(err.value).startswith("x = true is invalid")


def test_a_friction_just_past_the_limit_is_not_taken_for_a_percentage():
    with pytest.raises(ParameterError) as err:
        _plan(mu=10.0000001)
    assert "at most 10" in str(err.value) and "percentage" not in str(err.value)


def test_long_values_are_shown_on_one_bounded_line():
    with pytest.raises(ParameterError) as err:
        _plan(mu=np.linspace(-1, 1, 500))
    text = str(err.value)
    assert "\n" not in text and len(text) < 400 and text.startswith("mu = [-1.0,")


def test_a_good_tick_still_plans():
    plan = _plan()
    assert plan.status == "optimal" and plan.jerk.shape == (2,)


# ---- the command line: one line on stderr, no traceback, one exit status per branch


def test_exit_codes_are_distinct_and_non_zero():
    codes = list(cli.EXIT_CODES.values())
    assert len(set(codes)) == len(codes) and 0 not in codes and 1 not in codes


def _one_line(err: str) -> str:
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("slipwalk: error: ") and "Traceback" not in err
    return lines[0]


@pytest.mark.parametrize(
    "text,field",
    [(t, f) for t, f, _ in FILES if f is not None][::3],  # a sample; the loader is shared
)
def test_cli_reports_bad_files_in_one_line(tmp_path, capsys, text, field):
    path = tmp_path / "s.toml"
    path.write_text(text if text.startswith("name") else HEAD + text)
    assert cli.main(["run", str(path), "--out", str(tmp_path / "o"), "--no-figure"]) == 3
    line = _one_line(capsys.readouterr().err)
    assert field in line
    assert not (tmp_path / "o").exists()  # nothing was written


def test_cli_solve_error_is_one_line_exit_4(tmp_path, capsys, monkeypatch):
    import slipwalk.scenario

    def fail(*args, **kwargs):
        raise SolveError("at t = 0.300 s: daqp returned status 'infeasible'\n(detail)", "x")

    monkeypatch.setattr(slipwalk.scenario, "simulate", fail)
    assert cli.main(["run", "paper-s2", "--out", str(tmp_path / "o"), "--no-figure"]) == 4
    assert "infeasible" in _one_line(capsys.readouterr().err)


@pytest.mark.parametrize(
    "args,code,words",
    [
        (["stress", "--episodes", "0"], 2, "--episodes"),
        (["stress", "--seed", "-1"], 2, "--seed"),
        # a bad option value is a usage error on every subcommand (cli/common.py)
        (["stress", "--duration", "6.05"], 2, "argument --duration: stress.duration"),
        (["stress", "--duration", "nan"], 2, "argument --duration"),
        (["run"], 2, "scenario"),
        (["nonsense"], 2, "invalid choice"),
    ],
)
def test_cli_argument_errors_are_one_line(capsys, args, code, words):
    try:  # argparse's usage errors exit from inside parse_args
        status = cli.main(args)
    except SystemExit as stop:
        status = stop.code
    assert status == code
    assert words in _one_line(capsys.readouterr().err)


def test_cli_in_a_real_process_has_no_traceback(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text(textwrap.dedent(HEAD + "[gait]\nsingle_support = 0.55\n"))
    proc = subprocess.run(
        [sys.executable, "-m", "slipwalk", "run", str(bad), "--out", str(tmp_path / "o")],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert proc.returncode == 3
    line = _one_line(proc.stderr)
    assert "gait.single_support = 0.55" in line and "nearest valid value: 0.5" in line
    assert proc.stdout == ""
