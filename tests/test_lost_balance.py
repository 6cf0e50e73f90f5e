"""A walk whose CoM leaves its feet is said so, though every plan says it holds.

Without ZMP centring (gamma = 0), friction rows or terminal constraint, stride tracking
of a sideways command plans every sample optimally while the CoM runs away (found by a
user's walk: 196 km off its feet after 6 s, `slipwalk run` exit 0)."""

import dataclasses
import subprocess
import sys

from slipwalk.scenario import load, simulate
from slipwalk.scenario.files import parse
from slipwalk.scenario.writer import dumps

RUNAWAY = {
    "name": "runaway",
    "duration": 4.0,
    "mpc": {"friction_constraints": False, "velocity_tracking": "stride"},
    "command": [{"t": 0.0, "vy": -0.15}],
}


def test_a_runaway_walk_is_lost_though_its_plans_hold():
    sc = parse(RUNAWAY)
    run = simulate(sc)
    assert not run.degraded  # every plan says it holds
    t, d = run.lost
    assert d > run.reach and 0 < t < 4.0
    p = dataclasses.replace(sc.params, weights=dataclasses.replace(sc.params.weights, gamma=10.0))
    assert simulate(dataclasses.replace(sc, params=p)).lost is None  # ZMP centring keeps it


def test_the_paper_walks_keep_their_com_over_their_feet():
    for name in ("paper-s2", "paper-s1-beta", "sideways-stride", "circle-grippy"):
        assert simulate(load(name)).lost is None, name


def test_run_says_a_lost_walk_and_exits_1(tmp_path):
    (tmp_path / "r.toml").write_text(dumps(parse(RUNAWAY)))
    done = subprocess.run(
        [sys.executable, "-m", "slipwalk", "run", "r.toml", "--out", "o", "--no-figure"],
        cwd=tmp_path, capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert done.returncode == 1, done.stderr
    (line,) = [x for x in done.stderr.splitlines() if "loses its balance" in x]
    assert line.startswith("slipwalk: runaway loses its balance at t = ") and "gamma" in line
    assert "Traceback" not in done.stderr
