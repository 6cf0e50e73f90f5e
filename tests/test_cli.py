"""The command line: files written, their columns, refusal to overwrite, one-line errors."""

import json

import pytest

from slipwalk.cli import main
from slipwalk.output import read_csv
from slipwalk.scenario.closed_loop import COLUMNS

REQUIRED = (
    "t com_x com_y com_vx com_vy com_ax com_ay zmp_x zmp_y rcof_x rcof_y mu_av support_x "
    "support_y phase side vx_ref vy_ref qp_status solve_us"
).split()


def test_run_writes_the_files(tmp_path, capsys):
    out = tmp_path / "o"
    assert main(["run", "paper-s2", "--out", str(out)]) == 0
    traj = read_csv(out / "trajectory.csv")
    assert set(REQUIRED) <= set(traj) and list(traj) == list(COLUMNS)
    assert len(traj["t"]) == 120
    feet = read_csv(out / "footsteps.csv")
    # issue 10 added yaw [rad]
    assert list(feet) == ["index", "side", "x", "y", "yaw", "t_land"] and feet["index"][0] == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["scenario"]["gait"]["horizon"] == 12
    assert summary["solver"] == "daqp" and "slipwalk_version" in summary
    assert summary["metrics"]["rcof"]["max_usage"] <= 1 + 1e-6
    assert (out / "overview.png").stat().st_size > 10_000


def test_run_refuses_non_empty_dir(tmp_path, capsys):
    (tmp_path / "mine.txt").write_text("keep me")
    assert main(["run", "paper-s2", "--out", str(tmp_path), "--no-figure"]) == 5
    err = capsys.readouterr().err
    assert "not empty" in err and "--force" in err and len(err.strip().splitlines()) == 1
    assert main(["run", "paper-s2", "--out", str(tmp_path), "--no-figure", "--force"]) == 0
    assert (tmp_path / "mine.txt").read_text() == "keep me"


@pytest.mark.parametrize(
    "args,code,words",
    [
        (["run", "no-such-scenario", "--out", "x"], 3, "bundled name"),
        (["run", "paper-s2", "--out", "x", "--solver", "nope"], 6, "installed"),
    ],
)
def test_errors_are_one_line(tmp_path, capsys, args, code, words, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(args) == code
    err = capsys.readouterr().err
    assert words in err and len(err.strip().splitlines()) == 1 and "Traceback" not in err


def test_scenarios_lists_bundled(capsys):
    assert main(["scenarios"]) == 0
    assert "paper-s2" in capsys.readouterr().out


def test_written_files_get_the_usual_permissions(tmp_path):
    import os

    from slipwalk.output import write_text

    umask = os.umask(0o022)
    try:
        p = write_text(tmp_path / "a.txt", "x")
        assert p.stat().st_mode & 0o777 == 0o644
    finally:
        os.umask(umask)


def test_degraded_run_is_said_and_fails_unless_allowed(tmp_path, capsys):
    """Issue 5: a run whose plans violate constraints is never reported as a plain success."""
    sc = tmp_path / "ice.toml"
    sc.write_text(
        "duration = 1.2\n[friction]\nschedule = [ { t = 0.0, mu = 0.01 } ]\n"
        "[[command]]\nt = 0.0\nvx = 0.5\n"
    )
    assert main(["run", str(sc), "--out", str(tmp_path / "a"), "--no-figure"]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 2 and "degraded" in err[0] and "worst" in err[0]
    # and why, in validate's words: a fresh user was told the rows, never the floor
    assert err[1].startswith("slipwalk: without the friction rows it holds: friction.schedule")
    assert "mu 0.01 from 0 s" in err[1]
    args = ["run", str(sc), "--out", str(tmp_path / "b"), "--no-figure", "--allow-degraded"]
    assert main(args) == 0
    assert "degraded" in capsys.readouterr().err


def test_a_previewed_drop_is_said_from_where_the_schedule_has_it():
    # a fresh user's drop at 2.0 s was said "at 1.9 s" (the row before the one told it)
    from slipwalk.scenario import parse, simulate
    from slipwalk.scenario.limits import degraded_cause

    drop = [{"t": 0.0, "mu": 0.56}, {"t": 2.0, "mu": 0.02}]
    sc = parse({"duration": 4.0, "friction": {"schedule": drop}, "command": [{"t": 0, "vx": 0.3}]})
    run = simulate(sc)
    assert run.degraded and run.degraded[0][0] < 2.0  # the plan previews the drop
    assert "friction.schedule (mu 0.02 from 2 s)" in degraded_cause(sc, run)


@pytest.mark.parametrize(
    "scenario, why",
    [
        # a fresh user's sideways 0.5 m/s: told the ZMP keys, which did not help
        ({"duration": 6.0, "command": [{"t": 0.0, "vy": 0.5}]},
         'mpc.velocity_tracking = "sample" asks the sideways command of every sample'),
        # a fresh user's G1 at 0.5 m/s: its steps of at most 0.25 m are what hold it
        ({"duration": 2.0, "robot": {"model": "g1"}, "command": [{"t": 0.0, "vx": 0.5}]},
         "gait.max_step_length = 0.25 m cannot take the feet where the gait and the command"),
        # a push beyond its bound: said as validate says it, with its size (was its fraction)
        ({"duration": 3.0, "command": [{"t": 0.0, "vx": 0.5}],
          "push": [{"t": 2.0, "impulse_y": 120.0}]},
         "push[0] at t = 2 s is beyond the robot's capture bound from the state it meets: 120 N s"),
    ],
)  # fmt: skip
def test_a_degraded_run_names_the_key_that_holds_it(tmp_path, capsys, scenario, why):
    from slipwalk.scenario import parse
    from slipwalk.scenario.writer import dumps

    sc = tmp_path / "s.toml"
    sc.write_text(dumps(parse(scenario)))
    assert main(["run", str(sc), "--out", str(tmp_path / "o"), "--no-figure"]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert err[-1].startswith(f"slipwalk: {why}"), err[-1]


def test_summary_is_strict_json_even_with_undefined_metrics(tmp_path):
    """A 0.5 s run has no step: its step metrics are undefined, written as null."""
    sc = tmp_path / "short.toml"
    sc.write_text("duration = 0.5\n")
    assert main(["run", str(sc), "--out", str(tmp_path / "o"), "--no-figure"]) == 0
    text = (tmp_path / "o" / "summary.json").read_text()
    data = json.loads(text, parse_constant=lambda c: pytest.fail(f"not JSON: {c}"))
    assert data["metrics"]["steps"]["length_mean"] is None
