"""MuJoCo replay: floor calibration, the two-pattern experiment of issue 6, the CLI."""

import json
import sys

import numpy as np
import pytest

pytest.importorskip("mujoco")

from slipwalk.errors import ParameterError, SlipwalkError  # noqa: E402
from slipwalk.paper.experiment import slippery_floor_experiment  # noqa: E402
from slipwalk.paper.tables import table_md  # noqa: E402
from slipwalk.physics.replay import ReplayParams, calibrate_friction, replay  # noqa: E402

CREEP = 1e-4  # [m] over 1 s: a box foot loaded below mu W may creep at most this much


@pytest.mark.parametrize("mu", [0.23, 0.56])
def test_box_foot_calibration(mu):
    """Horizontal load ratio * mu * W for 1 s: below 1 it sticks, above it slides."""
    slide = calibrate_friction(mu, load_ratios=(0.5, 0.95, 1.05, 1.2))
    assert slide[0.5] < CREEP and slide[0.95] < CREEP
    # Above the threshold the box accelerates at (ratio - 1) mu g: 0.5 t^2 of it over 1 s.
    for r in (1.05, 1.2):
        expected = 0.5 * (r - 1) * mu * 9.81
        assert slide[r] == pytest.approx(expected, rel=0.1)


@pytest.fixture(scope="module")
def experiment():
    return slippery_floor_experiment("paper-s2")


def test_friction_aware_pattern_does_not_slip(experiment):
    aware, blind = experiment.aware.summary(), experiment.blind.summary()
    assert aware["total_slip"] < 1e-3  # issue 6: below 1 mm on scenario 2's floor
    assert blind["total_slip"] >= 10 * aware["total_slip"]
    assert not aware["fell"]
    # the measured force ratio stays inside the floor's friction only for the aware pattern
    assert aware["max_usage"] < 0.95 and blind["max_usage"] > 0.99
    rows = {r["pattern"]: r for r in experiment.table_rows()}
    assert rows["friction-aware"]["max_ratio_on_slippery"] <= 0.23 * 0.95
    assert "| friction-aware |" in table_md(experiment.table())


def test_measured_ratio_follows_the_plan(experiment):
    """Single support on mu 0.56: the stance foot's |f_t|/f_n is the planned |c''|/g."""
    rep = experiment.aware
    run = rep.run
    from slipwalk.physics.control import control_trajectory

    ref = control_trajectory(run, rep.params.rate)
    plan = np.hypot(*ref.ddcom[:, :2].T) / 9.81
    steady = rep.steady_ratio()
    ss = (ref.phase == "SS") & (rep.t > 1.0) & (rep.t < 4.0)
    side = np.where(ref.side == "left", 1, 0)
    measured = steady[np.arange(rep.t.size), side]
    ok = ss & ~np.isnan(measured)
    assert ok.sum() > 1000
    assert np.median(np.abs(measured[ok] - plan[ok])) < 0.02
    assert rep.summary()["max_com_error"] < 5e-3


def test_plan_for_high_friction_slips_on_a_lower_floor(experiment):
    """The aware pattern planned for 0.56 then 0.23, on a floor of 0.2 everywhere."""
    rep = replay(experiment.aware.run, 0.2)
    s = rep.summary()
    assert s["total_slip"] > 0.01 and s["max_usage"] > 0.99
    assert np.all(rep.mu == 0.2)


@pytest.mark.parametrize(
    "kwargs", [{"timestep": 3e-4}, {"leg_mass": -1.0}, {"rate": 0.0}, {"noslip_iterations": -1}]
)
def test_replay_params_are_validated(kwargs):
    with pytest.raises(ParameterError):
        ReplayParams(**kwargs)


def test_ground_mu_is_validated(experiment):
    for bad in (0.0, -0.3, float("nan"), float("inf")):
        with pytest.raises(ParameterError, match="ground_mu"):
            replay(experiment.aware.run, bad)


def test_missing_mujoco_is_a_slipwalk_error(monkeypatch, experiment):
    monkeypatch.setitem(sys.modules, "mujoco", None)
    with pytest.raises(SlipwalkError, match="pip install"):
        replay(experiment.aware.run, 0.5)


def test_cli_validate(tmp_path, capsys):
    from slipwalk.cli import main
    from slipwalk.output import read_csv

    out = tmp_path / "v"
    assert main(["validate", "paper-s1-beta", "--ground-mu", "0.7", "--out", str(out)]) == 0
    summary = json.loads((out / "validation.json").read_text())["summary"]
    steps = read_csv(out / "steps.csv")
    assert summary["total_slip"] == pytest.approx(steps["slip"].sum(), rel=1e-6)
    assert summary["total_slip"] < 1e-3 and not summary["fell"]
    assert (out / "validation.png").stat().st_size > 10_000
    assert "replay.csv" in {p.name for p in out.iterdir()}
    with pytest.raises(SystemExit) as usage:  # a bad option value: exit 2, while parsing
        main(["validate", "paper-s2", "--ground-mu", "0", "--out", str(tmp_path / "w")])
    assert usage.value.code == 2
    err = capsys.readouterr().err
    assert "--ground-mu" in err and len(err.strip().splitlines()) == 1


def test_a_push_is_a_force_on_the_body_felt_through_the_measurements():
    """A push is an impulse on the body (``mass dv`` over the ``push_duration`` that ends
    at its time, so that the sample planned there sees it, as in the LIPM), recorded in
    ``replay.csv``'s ``push_x``, ``push_y``; with the MPC in the loop it acts on the plan
    only through the measured state: the footsteps planned after it move with it."""
    from slipwalk.scenario import load, parse

    d = load("paper-s2").to_dict()
    d["duration"] = 3.0
    d["friction"]["schedule"] = [{"t": 0.0, "mu": 0.7}]
    d["command"] = [{"t": 0.0, "vx": 0.5, "vy": 0.0}]
    calm = replay(parse(d))
    d["push"] = [{"t": 1.5, "dvx": 0.2, "dvy": 0.1}]
    rep = replay(parse(d))
    assert rep.in_loop
    s = rep.summary()
    assert s["total_slip"] < 1e-3 and not s["fell"]
    dt = 1e-3
    assert rep.push.sum(axis=0) * dt == pytest.approx(60.0 * np.array([0.2, 0.1]))
    cols = rep.sample_columns()
    assert np.sum(cols["push_x"]) * dt == pytest.approx(12.0)
    i = round(1.5 / dt)
    jump = rep.dcom[i, :2] - rep.dcom[i - 10, :2]  # [m/s] over the 10 ms ending at the push
    assert jump == pytest.approx([0.2, 0.1], rel=0.25)
    # the plan never saw the push itself: the next footsteps move with the measured state
    ahead = rep.run.footsteps["x"][3:6] - calm.run.footsteps["x"][3:6]
    assert np.all(ahead > 1e-3)
    assert np.all(calm.run.footsteps["x"][:3] == rep.run.footsteps["x"][:3])  # before it


def test_friction_patches_reach_the_physics():
    """The floor under each sole is the scenario's patch map: on `slippery-patch` the
    feet on the strip stand on 0.23 (the rest on 0.56); the friction-aware pattern does
    not slip there, the friction-blind one does."""
    from slipwalk.physics.validation import friction_blind
    from slipwalk.scenario import load
    from slipwalk.scenario.closed_loop import simulate

    sc = load("slippery-patch")
    aware = replay(simulate(sc))
    steps = aware.steps
    on_strip = steps["mu"] < 0.3
    assert on_strip.sum() >= 5 and (~on_strip).sum() >= 5
    assert set(np.round(steps["mu"], 2)) == {0.23, 0.56}
    assert aware.summary()["total_slip"] < 1e-3
    blind = replay(simulate(friction_blind(sc)))
    slip_on_strip = blind.steps["slip"][blind.steps["mu"] < 0.3].sum()
    assert slip_on_strip > 10 * aware.summary()["total_slip"]
