"""What a new user meets first on the command line (issue 9): closed pipes, interrupted
commands, ``init`` and ``scenarios --show``, the run summary, one rule for bad option
values, solver names, a change after the end of the run."""

import argparse
import dataclasses
import os
import re
import signal
import subprocess
import sys
import time
import warnings
from pathlib import Path

import numpy as np
import pytest

from slipwalk import SlipwalkWarning, load, simulate, solvers
from slipwalk.cli import main, parser
from slipwalk.errors import SolverNotFoundError
from slipwalk.scenario import bundled, parse
from slipwalk.scenario.metrics import describe, friction_usage, mu_ap, summary

SHORT = "duration = 1.2\n[[command]]\nt = 0.0\nvx = 0.5\n"  # 12 samples: quick to run


def _cli(*args: str) -> list[str]:
    return [sys.executable, "-m", "slipwalk", *args]


def _subcommands() -> set[str]:
    sub = next(a for a in parser()._actions if isinstance(a, argparse._SubParsersAction))
    return set(sub.choices)


def test_every_subcommand_into_a_closed_pipe_ends_quietly(tmp_path):
    """Issue 9 item 1: `slipwalk X | head -1` must not end in a BrokenPipeError traceback.

    The reader closes the pipe before the command writes anything, so every write of
    every subcommand meets a closed pipe (a stricter case than `head`, which reads first).
    """
    pytest.importorskip("mujoco")
    short = tmp_path / "short.toml"
    short.write_text(SHORT)
    grid = tmp_path / "grid.toml"
    grid.write_text(f'base = "{short}"\n[grid]\nmu = [0.3, 0.5]\n"gait.single_support" = [0.5]\n')
    from slipwalk import sweep

    sweep.run(sweep.load(grid), tmp_path / "swept", workers=1, progress=False)
    commands = {
        "scenarios": ["scenarios"],
        "scenarios --show": ["scenarios", "--show", "paper-s2"],
        "init": ["init", "paper-s2", str(tmp_path / "copy.toml")],
        "run": ["run", str(short), "--out", str(tmp_path / "run")],
        "bench": ["bench", str(short), "--repeat", "1", "--no-scaling", "--no-sweep",
                  "--no-humanoid"],  # fmt: skip
        "reproduce": ["reproduce", "--out", str(tmp_path / "rep"), "--no-mujoco", "--jobs", "1"],
        "validate": ["validate", str(short), "--out", str(tmp_path / "val"), "--no-figure"],
        "stress": ["stress", "--episodes", "1", "--duration", "4", "--out", str(tmp_path / "s.json")],
        "sweep": ["sweep", str(grid), "--out", str(tmp_path / "sw"), "--workers", "1"],
        "envelope": ["envelope", "--out", str(tmp_path / "env"), "--spec", str(grid), "--workers", "1"],
        "plot": ["plot", str(tmp_path / "swept"), "--x", "mu", "--y", "vx_mean"],
        "export-c": ["export-c", "paper-s2", "--out", str(tmp_path / "c")],
        "tune": ["tune", "--bins", "1", "--trials", "1", "--floors", "1", "--commands", "forward",
                 "--duration", "4", "--workers", "1", "--out", str(tmp_path / "tune")],  # fmt: skip
        "--help": ["--help"],
        "run --help": ["run", "--help"],
    }  # fmt: skip
    assert {c.split()[0] for c in commands if not c.startswith("-")} == _subcommands()
    env = {**os.environ, "SLIPWALK_PROGRESS": "0"}
    procs = {}
    for name, args in commands.items():  # all at once: most of the time is start-up
        p = subprocess.Popen(
            _cli(*args), stdout=subprocess.PIPE, stderr=subprocess.PIPE, cwd=tmp_path, env=env
        )
        p.stdout.close()
        procs[name] = p
    for name, p in procs.items():
        err = p.stderr.read().decode()
        assert p.wait(timeout=300) == 0, (name, err)
        assert "Traceback" not in err and "Error" not in err, (name, err)
    assert (tmp_path / "run" / "trajectory.csv").exists()  # the work was done, not cut short
    assert (tmp_path / "rep" / "report.md").exists() and (tmp_path / "copy.toml").exists()


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=["ctrl-c", "sigterm"])
def test_interrupted_run_leaves_no_partial_folder(tmp_path, sig):
    """Issue 9 item 4: `run` interrupted while it writes leaves neither --out nor its
    temporary folder behind, and says so with exit status 130."""
    long = tmp_path / "long.toml"
    long.write_text(SHORT.replace("1.2", "30.0"))
    out = tmp_path / "out"
    p = subprocess.Popen(
        _cli("run", str(long), "--out", str(out), "--rate", "1000"),
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, cwd=tmp_path,
    )  # fmt: skip
    deadline = time.monotonic() + 60
    while not list(tmp_path.glob(".out.partial-*")) and p.poll() is None:
        assert time.monotonic() < deadline
        time.sleep(0.005)
    p.send_signal(sig)
    _, err = p.communicate(timeout=60)
    assert p.returncode == 130, err.decode()
    assert "interrupted" in err.decode() and "Traceback" not in err.decode()
    assert sorted(q.name for q in tmp_path.iterdir()) == ["long.toml"]


@pytest.mark.parametrize("name", ["paper-s2", "slippery-patch"])
def test_init_writes_a_file_that_runs_like_the_bundled_scenario(tmp_path, capsys, name):
    """Issue 9 item 3: the copy, every default spelled out, loads and runs to the same
    result as the scenario it was copied from."""
    path = tmp_path / "mine.toml"
    assert main(["init", name, str(path)]) == 0
    out = capsys.readouterr().out
    assert str(path) in out
    text = path.read_text()
    for key in ("sample_time", "horizon", "alpha", "footstep", "cone", "facets", "mass"):
        assert re.search(rf"^{key} = .+# ", text, re.M), key  # spelled out, commented
    copy, original = load(path), load(name)
    # named after its file (a fresh user's edited copy wrote its outputs as the bundled one)
    assert copy == dataclasses.replace(original, name="mine")
    assert f"(scenario mine, a copy of {name})" in out
    a, b = simulate(copy), simulate(original)
    for column in ("com_x", "com_vx", "zmp_y", "rcof_x", "jerk_x", "mu_ground"):
        np.testing.assert_array_equal(a[column], b[column])
    np.testing.assert_array_equal(a.footsteps["x"], b.footsteps["x"])


@pytest.mark.parametrize("name, command", [("paper-s2", "run"), ("talos-s2", "validate")])
def test_init_says_in_the_file_what_walks_it(tmp_path, capsys, name, command):
    """A user's talos-s2 copy said 'slipwalk run' in its header and 'slipwalk validate' on
    stdout: both name the command that walks it (validate for a humanoid)."""
    path = tmp_path / "mine.toml"
    assert main(["init", name, str(path)]) == 0
    assert f"run it: slipwalk {command} {path}" in capsys.readouterr().out
    assert f"#     slipwalk {command} {path} --out DIR" in path.read_text()
    # no name, to stdout either: a copy redirected into a file is named after it
    assert main(["init", name, "-"]) == 0
    assert not re.search(r"^name = ", capsys.readouterr().out, re.M)


def test_init_never_overwrites_without_force(tmp_path, capsys):
    path = tmp_path / "mine.toml"
    path.write_text("# my own notes\n")
    assert main(["init", "paper-s2", str(path)]) == 5
    err = capsys.readouterr().err
    assert "--force" in err and len(err.strip().splitlines()) == 1
    assert path.read_text() == "# my own notes\n"
    assert main(["init", "paper-s2", str(path), "--force"]) == 0
    assert load(path) == dataclasses.replace(load("paper-s2"), name="mine")


def test_scenarios_show_prints_the_shipped_file(capsys):
    assert main(["scenarios", "--show", "slippery-patch"]) == 0
    assert capsys.readouterr().out == bundled()["slippery-patch"].read_text()
    assert main(["scenarios", "--show", "paper-s3"]) == 3
    assert "did you mean 'paper-s2'" in capsys.readouterr().err


def test_run_says_the_result(tmp_path, capsys):
    """Issue 9 item 2: speed against command, RCoF against its limit, degraded samples,
    steps and solve time, with the numbers of the run's own metrics."""
    assert main(["run", "paper-s2", "--out", str(tmp_path / "o"), "--no-figure"]) == 0
    out = capsys.readouterr().out
    run = simulate(load("paper-s2"))
    m = summary(run)
    forward = m["speed"]["mean_forward"]  # the heading frame, as the command is
    assert forward == pytest.approx(m["speed"]["mean_vx"], abs=1e-12)  # it walks straight
    assert f"mean forward {forward:.3f} m/s against a mean command of 1.000 m/s" in out
    assert f"RCoF      max {m['rcof']['max']:.3f}" in out
    assert f"{100 * friction_usage(run).max():.0f} % of the limit" in out
    assert "mu_ap 0.163 (mu_av 0.23)" in out  # the binding limit is the slippery part's
    assert "degraded  none of 120 samples" in out
    assert f"steps     {m['steps']['count']}," in out and "us per QP" in out


def test_run_says_the_share_of_mu_a_humanoid_plans_with():
    """A user read 'at most 93 % of the limit' on a Talos walk whose rows plan within 0.9 of
    mu (robot.friction_margin): the summary names the planned limit beside mu_ap."""
    run = simulate(load("talos-s2"))
    row = next(line for line in describe(run) if line.lstrip().startswith("RCoF"))
    k = int(np.argmax(friction_usage(run)))
    planned = run.scenario.params.planned_friction * mu_ap(run)[k]
    assert run.scenario.params.planned_friction == 0.9
    assert f"planned within robot.friction_margin 0.9 of it ({planned:.3f})" in row
    assert "planned within" not in " ".join(describe(simulate(load("paper-s2"))))


def test_run_says_the_time_of_the_largest_rcof_to_the_sample():
    """A user's walk sampled every 0.08 s read its largest RCoF "at t = 4.6 s", a time
    between two samples: the summary gives the sample's time, 4.64 s."""
    d = load("paper-s2").to_dict()
    d["duration"] = 6.0
    d["gait"].update(sample_time=0.08, single_support=0.48, double_support=0.08, horizon=14)
    d["friction"]["schedule"][1]["t"] = 4.16
    run = simulate(parse(d))
    t = run["t"][int(np.argmax(friction_usage(run)))]
    assert t == pytest.approx(4.64)
    row = next(line for line in describe(run) if line.lstrip().startswith("RCoF"))
    assert row.endswith("at t = 4.64 s")


def test_run_says_a_turning_result_in_the_heading_frame(tmp_path, capsys):
    """On a circle the world-frame mean velocity is near zero; the summary compares the
    heading-frame speed and the yaw rate with the command, which is in that frame."""
    assert main(["run", "circle-grippy", "--out", str(tmp_path / "o"), "--no-figure"]) == 0
    out = capsys.readouterr().out
    m = summary(simulate(load("circle-grippy")))["speed"]
    assert abs(m["mean_vx"]) < 0.5 * m["mean_forward"]
    assert f"mean forward {m['mean_forward']:.3f}" in out and "(heading frame)" in out
    assert f"yaw rate {m['mean_yaw_rate']:.3f} rad/s" in out


def test_friction_usage_is_the_constraint_row_share():
    """The usage the summary reports is the friction row's value over its bound: at most
    1 (the constraint holds) and 1 where it is active, for the pyramid and a polygon."""
    run = simulate(load("paper-s2"))
    usage = friction_usage(run)
    per_axis = np.maximum(abs(run["rcof_x"]), abs(run["rcof_y"])) / (run["mu_av"] * np.sqrt(0.5))
    np.testing.assert_allclose(usage, per_axis, rtol=1e-12)
    assert usage.max() == pytest.approx(1.0, abs=1e-6)


@pytest.mark.parametrize(
    "args,option",
    [
        (["stress", "--episodes", "0"], "--episodes"),
        (["stress", "--duration", "-1"], "--duration"),
        (["stress", "--duration", "3"], "--duration"),  # the library's bound: at least 4 s
        (["stress", "--duration", "6.05"], "--duration"),  # off the sample grid
        (["stress", "--seed", "-2"], "--seed"),
        (["run", "paper-s2", "--out", "o", "--rate", "0"], "--rate"),
        (["run", "paper-s2", "--out", "o", "--rate", "1001"], "--rate"),  # not k / T
        (["run", "paper-s2", "--out", "o", "--rate", "1000", "--swing-apex", "-0.1"], "--swing-apex"),
        (["run", "paper-s2", "--out", "o", "--rate", "nan"], "--rate"),
        (["validate", "paper-s2", "--out", "o", "--ground-mu", "-0.3"], "--ground-mu"),
        (["validate", "paper-s2", "--out", "o", "--ground-mu", "inf"], "--ground-mu"),
        (["bench", "--repeat", "0"], "--repeat"),
        (["reproduce", "--out", "o", "--jobs", "0"], "--jobs"),
        (["reproduce", "--out", "o", "--jobs", "two"], "--jobs"),
    ],
)  # fmt: skip
def test_a_bad_option_value_is_a_usage_error_on_every_subcommand(
    tmp_path, capsys, monkeypatch, args, option
):
    """Issue 9 item 5: the same kind of bad value, the same exit status (2), one line
    naming the option, before any work (nothing is written)."""
    monkeypatch.chdir(tmp_path)
    assert _status(args) == 2
    err = capsys.readouterr().err
    assert f"argument {option}" in err and len(err.strip().splitlines()) == 1
    assert list(tmp_path.iterdir()) == []


def _status(args: list[str]) -> int:
    """The exit status of the command line, as a shell would see it (argparse exits)."""
    try:
        return main(args)
    except SystemExit as exc:
        return int(exc.code or 0)


def test_solver_names_in_any_case(tmp_path, capsys):
    assert solvers.get("DAQP").name == "daqp" and solvers.get(" Daqp ").name == "daqp"
    for name in solvers.available()[1:]:
        assert solvers.get(name.upper()).name == name
    assert (
        main(["run", "paper-s2", "--out", str(tmp_path / "o"), "--no-figure", "--solver", "DAQP"])
        == 0
    )
    assert "solver daqp" in capsys.readouterr().out


def test_install_hint_only_when_solvers_are_missing(monkeypatch):
    import slipwalk.solvers as s

    monkeypatch.setattr(s, "installed", lambda: sorted(s.EXTRA))
    with pytest.raises(SolverNotFoundError) as everything:
        s.get("nope")
    assert "pip install" not in str(everything.value)
    monkeypatch.setattr(s, "installed", lambda: ["osqp"])
    with pytest.raises(SolverNotFoundError) as some:
        s.get("quadprog")
    assert "not installed" in str(some.value)
    assert "clarabel, proxqp, quadprog: pip install 'slipwalk[solvers]'" in str(some.value)


def test_a_change_after_the_end_of_the_run_is_warned_naming_the_key(tmp_path, capsys):
    path = tmp_path / "late.toml"
    path.write_text(
        "duration = 1.2\n[friction]\nschedule = [ { t = 0.0, mu = 0.7 }, { t = 1.2, mu = 0.3 } ]\n"
        "[[command]]\nt = 0.0\nvx = 0.5\n[[command]]\nt = 2.0\nvx = 1.0\n"
    )
    with pytest.warns(SlipwalkWarning) as caught:
        simulate(load(path))
    messages = [str(w.message) for w in caught]
    assert any(m.startswith("command[1].t = 2 s is at or after the end") for m in messages)
    assert any(m.startswith("friction.schedule[1].t = 1.2 s") for m in messages)
    assert main(["run", str(path), "--out", str(tmp_path / "o"), "--no-figure"]) == 0
    err = capsys.readouterr().err
    assert "slipwalk: warning: command[1].t = 2 s" in err and "Traceback" not in err
    assert len(err.strip().splitlines()) == 2  # one line each
    with warnings.catch_warnings():
        warnings.simplefilter("error", SlipwalkWarning)
        simulate(load("paper-s2"))  # a bundled scenario has no such change


@pytest.mark.skipif(not Path("/proc").is_dir(), reason="needs a folder no one may write")
@pytest.mark.parametrize(
    "args",
    [["init", "paper-s2", "/proc/x.toml"], ["bench", "--no-scaling", "--json", "/proc/b.json"]],
    ids=["init", "bench"],
)
def test_a_folder_that_cannot_be_written_is_an_output_error(args, capsys):
    """Writing where the folder exists but refuses files: one line, exit 5 (before work)."""
    assert main(args) == 5
    err = capsys.readouterr().err
    assert "cannot write" in err and len(err.strip().splitlines()) == 1
