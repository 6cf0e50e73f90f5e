"""Friction estimation in the loop (issue 18): the scenario keys, the LIPM's slip model,
the MuJoCo point-mass biped walking unknown floors, the outputs and the command line."""

import dataclasses
import importlib.util
import json

import numpy as np
import pytest

from slipwalk.cli import main
from slipwalk.errors import ScenarioError
from slipwalk.estimation import Estimation
from slipwalk.scenario import load, parse, simulate
from slipwalk.scenario.writer import dumps

ICE = "unknown-ice"
needs_mujoco = pytest.mark.skipif(
    importlib.util.find_spec("mujoco") is None, reason="the mujoco extra is not installed"
)


def _data(**friction):
    return {
        "duration": 2.4,
        "weights": {"beta": 1.0, "gamma": 100.0, "delta": 1.0},
        "friction": {"schedule": [{"t": 0.0, "mu": 0.56}], **friction},
        "command": [{"t": 0.0, "vx": 1.0}],
    }


@pytest.mark.parametrize(
    ("friction", "field"),
    [
        ({"estimate": "yes"}, "friction.estimate"),
        ({"adapt_delta": -1.0}, "friction.adapt_delta"),
        ({"adapt_delta": 0.5}, "friction.adapt_delta"),  # below weights.delta
        ({"ground_patch": [{"x": [3.0, 2.0], "mu": 0.2}]}, r"friction.ground_patch\[0\].x"),
        ({"ground_patch": [{"x": [3.0, 4.0]}]}, r"friction.ground_patch\[0\].mu"),
        (
            {"ground_patch": [{"x": [3.0, 5.0], "mu": 0.2}, {"x": [4.0, 6.0], "mu": 0.3}]},
            r"friction.ground_patch\[1\]",
        ),
        (
            {
                "patch": [{"x": [3.0, 5.0], "mu": 0.2}],
                "ground_patch": [{"x": [4.0, 6.0], "mu": 0.3}],
            },
            r"friction.ground_patch\[0\].*friction.patch\[0\]",
        ),
    ],
)
def test_bad_estimation_keys_are_named(friction, field):
    with pytest.raises(ScenarioError, match=field):
        parse(_data(**friction))


def test_estimator_table_is_checked_and_round_trips():
    with pytest.raises(ScenarioError, match="did you mean 'slip_ticks'"):
        parse({**_data(estimate="online"), "estimator": {"slip_tick": 2}})
    with pytest.raises(ScenarioError, match="estimator.margin"):
        parse({**_data(estimate="online"), "estimator": {"margin": 1.5}})
    s = parse(
        {
            **_data(
                estimate="online", adapt_delta=10.0, ground_patch=[{"x": [1.0, 2.0], "mu": 0.2}]
            ),
            "estimator": {"cell": 0.05, "recovery": 0.2},
        }
    )
    assert s.estimation.online and s.estimation.params.cell == 0.05
    assert s.real_terrain.patches == s.ground_patches and not s.terrain
    import tomllib

    assert parse(tomllib.loads(dumps(s))) == s


def test_ground_patches_are_the_real_floor_not_the_plan():
    """The MPC plans on what it is told; the log's mu_ground is the floor with the patch."""
    s = parse(_data(ground_patch=[{"x": [0.5, 1.5], "mu": 0.2}]))
    run = simulate(s)
    assert np.all(run["mu_av"] == 0.56)
    on = (run["support_x"] > 0.6) & (run["support_x"] < 1.4)
    assert on.any() and np.all(run["mu_ground"][on] == 0.2)


@pytest.mark.parametrize(
    "name", ["paper-s2", "slippery-patch", "circle-slippery", "plan-turn-in-place"]
)
def test_an_estimator_that_never_sees_a_slip_plans_as_the_mpc_does_without(name):
    """On a floor that is what the MPC was told the estimate is the prior: the same walk,
    to the bit (the LIPM's slip model: no sole asked beyond the floor slides)."""
    s = load(name)
    off = simulate(s)
    on = simulate(dataclasses.replace(s, estimation=Estimation("online")))
    for column in off.samples:
        if column != "solve_us":
            assert np.array_equal(off[column], on[column]), column


def test_the_lipm_slip_model_adapts_after_the_first_exceeding_sample():
    """Unknown ice on the LIPM: without the estimator the plan exceeds the real floor at
    every step on the ice; with it, only in the sample that reveals it and the next, planned
    at the instant the sole began to slide (before a robot's estimator could detect it)."""
    s = load(ICE)
    without = simulate(dataclasses.replace(s, estimation=Estimation()))
    with_ = simulate(s)
    assert without["ground_exceeded"].sum() > 10
    exceeded = with_["t"][with_["ground_exceeded"] == 1]
    assert exceeded == pytest.approx([4.3, 4.4])
    ice = with_["t"] > 4.5
    assert np.all(with_["mu_av"][ice] <= 0.23)
    assert with_["mu_av"][-1] == pytest.approx(0.23, rel=0.2)
    assert not with_.degraded


def test_the_lipm_estimate_reaches_the_plan_after_the_drop_not_at_it():
    """A robot's estimator detects a slide milliseconds after it begins, after the plan made
    at that instant: G1 turning onto unannounced ice at 3.5 s (detected at 3.506 s in
    MuJoCo, fell at 6.4 s) plans 3.5 s on the prior. The LIPM's slip model knew the ice at
    3.5 s, planned every sample optimally and the check before walking said nothing."""
    from slipwalk.scenario.limits import before_walking

    s = parse(
        {
            "duration": 5.0,
            "robot": {"model": "g1"},
            "gait": {
                "sample_time": 0.1, "single_support": 0.5, "double_support": 0.2,
                "horizon": 14, "max_step_length": 0.25, "min_step_width": 0.16,
                "max_step_width": 0.3, "double_support_zmp": "midpoint",
            },
            "weights": {"gamma": 60.0, "delta": 10.0},
            "friction": {
                "schedule": [{"t": 0.0, "mu": 0.5}],
                "ground": [{"t": 0.0, "mu": 0.5}, {"t": 3.5, "mu": 0.05}],
                "estimate": "online",
            },
            "mpc": {"velocity_tracking": "stride"},
            "start": {"yaw": 3.0},
            "command": [{"t": 0.0, "vx": 0.15, "wz": 0.35}],
        }
    )  # fmt: skip
    run = simulate(s)
    assert run["mu_av"][35] == 0.5 and run["mu_av"][36] < 0.05  # the plans at 3.5 and 3.6 s
    (line,) = before_walking(s)
    assert "degrades on the LIPM alone" in line and "from 3.6 s" in line
    assert "friction.ground" in line


def test_adapt_delta_plans_with_more_delta_while_the_estimate_is_uncertain():
    """For ``unsure`` (2 s) after the slip the MPC plans with delta = 50: slower, the CoM
    nearer the ZMP (the paper's fig. 5 and 6); afterwards as before."""
    s = load(ICE)
    plain = simulate(s)
    adapted = simulate(
        dataclasses.replace(s, estimation=dataclasses.replace(s.estimation, adapt_delta=50.0))
    )
    t = plain["t"]
    unsure, later = (t > 4.3) & (t <= 6.3), t > 8.0
    assert np.array_equal(plain["com_x"][t <= 4.3], adapted["com_x"][t <= 4.3])
    assert adapted["com_vx"][unsure].mean() < plain["com_vx"][unsure].mean() - 0.02
    gap = lambda r: np.abs(r["com_x"] - r["zmp_x"])[unsure].mean()  # noqa: E731
    assert gap(adapted) < gap(plain)
    assert adapted["com_vx"][later].mean() == pytest.approx(plain["com_vx"][later].mean(), abs=0.01)


def test_run_says_the_lipm_has_no_measured_contacts(tmp_path, capsys):
    main(["run", ICE, "--out", str(tmp_path / "r"), "--no-figure", "--allow-degraded"])
    out = capsys.readouterr().out.splitlines()
    assert out[0].startswith('estimate = "online": the LIPM has no measured contacts')
    assert "slipwalk validate" in out[0]


def test_stress_counts_unknown_drops_with_and_without_the_estimator():
    from slipwalk.tools import stress

    res = stress.run(stress.Campaign(episodes=12, estimate="online"), progress=False)
    for terminal in (False, True):
        e = res.counts(terminal)["estimated"]
        assert e["episodes"] == sum(
            r.episode.friction_event == "unknown" for r in res.of(terminal) if not r.error
        )
        assert e["with"]["samples_exceeded"] <= e["without"]["samples_exceeded"]
        assert e["with"]["episodes_exceeded_after_first"] == 0
    assert "with the estimator" in res.table()
    assert "--estimate online" in res.campaign.command("")
    assert "estimated" not in stress.run(stress.Campaign(episodes=3), progress=False).counts(False)


def replay(s):
    from slipwalk.physics.replay import replay

    return replay(s)


def report(rep):
    from slipwalk.physics.validation import report

    return report(rep)


@pytest.fixture(scope="module")
def ice():
    from slipwalk.paper.unknown import estimated, oracle, unknown

    s = load(ICE)
    return {
        case: replay(f(s))
        for case, f in (("oracle", oracle), ("unknown", unknown), ("estimated", estimated))
    }


@needs_mujoco
def test_the_oracle_walk_is_scenario_2s_walk_bit_for_bit(ice):
    """Estimation off and the floor told in advance: the walk of paper-s2 as it was."""
    today = replay(load("paper-s2"))
    a = ice["oracle"]
    assert a.estimate is None
    assert np.array_equal(a.com, today.com) and np.array_equal(
        a.force["right"], today.force["right"]
    )
    assert a.sample_columns().keys() == today.sample_columns().keys()
    assert "mu_estimate" not in a.sample_columns()


@needs_mujoco
def test_estimation_meets_the_target_on_unknown_ice(ice):
    """Issue 18's target for the point mass: no fall, total slip at most 20 mm and a tenth
    of the unknown walk's (measured: about 0.8 mm against 750 mm)."""
    a, b = ice["estimated"].summary(), ice["unknown"].summary()
    assert not a["fell"]
    assert a["total_slip"] <= 0.020
    assert b["fell"] or a["total_slip"] <= b["total_slip"] / 10


@needs_mujoco
def test_the_estimate_ends_near_the_ice_and_below_it(ice):
    cols = ice["estimated"].sample_columns()
    last = cols["mu_estimate"][-1]
    assert last == pytest.approx(0.23, rel=0.2) and last <= 0.23
    assert np.all(cols["mu_lower"][np.isfinite(cols["mu_lower"])] <= 0.56 + 1e-9)
    assert cols["slip_detected"].sum() == len(ice["estimated"].estimate.estimator.slips) >= 1


@needs_mujoco
def test_validation_json_reports_the_estimate(ice):
    e = report(ice["estimated"])["estimation"]
    assert e["first_slip"] >= 4.2 and 0 <= e["detection_delay"] < 0.05
    assert e["slip_before_detection"] + e["slip_after_detection"] == pytest.approx(
        ice["estimated"].summary()["total_slip"]
    )
    regions = {r["region"]: r for r in e["regions"]}
    ice_region = regions["ground from 4.2 s"]
    assert ice_region["mu"] == 0.23 and ice_region["estimate"] == pytest.approx(0.23, rel=0.2)
    assert ice_region["upper"] <= 0.23 + 1e-9  # a ratio that slid: never above mu
    assert regions["ground from 0 s to 4.2 s"]["lower"] <= 0.56
    assert "estimation" not in report(ice["unknown"])


def test_region_summaries_keep_slides_across_a_border_and_holds_before_a_drop_out():
    """A fresh user's G1 over an unannounced 0.06 strip read "ground, mu 0.5: lower 0.0999,
    upper 0.06": the ratio that slid under a sole across the strip's border was written
    into the cells beside it, and counted for the ground. Nor does a hold from before a
    drop in time bound the floor after it."""
    from types import SimpleNamespace

    from slipwalk.estimation import EstimatorParams, FrictionMap
    from slipwalk.physics.estimate import regions

    sc = parse(
        {
            "duration": 8.0,
            "friction": {
                "schedule": [{"t": 0.0, "mu": 0.5}], "estimate": "online",
                "ground": [{"t": 0.0, "mu": 0.5}, {"t": 5.0, "mu": 0.05}],
                "ground_patch": [{"x": [0.5, 1.1], "mu": 0.06}],
            },
        }
    )  # fmt: skip
    m = FrictionMap(0.1, EstimatorParams().tolerance)
    half = np.array([0.1, 0.05])
    m.held(np.array([0.1, 0.0]), half, 0.1, 1.0)  # the ground, before the strip
    m.slid(np.array([0.52, 0.0]), half, 0.06, 2.0)  # a sole across the strip's border
    m.slid(np.array([0.8, 0.0]), half, 0.06, 2.5)  # on the strip
    m.held(np.array([2.0, 0.0]), half, 0.3, 3.0)  # before the drop, read again after it
    m.held(np.array([2.0, 0.0]), half, 0.04, 6.0)
    m.slid(np.array([2.5, 0.0]), half, 0.05, 6.5)  # after the drop
    got = {r["region"]: r for r in regions(SimpleNamespace(
        scenario=sc, estimator=SimpleNamespace(map=m, params=EstimatorParams())
    ))}  # fmt: skip
    ground = got["ground from 0 s to 5 s"]
    assert ground["lower"] == 0.1 and ground["upper"] is None and ground["slid_cells"] == 0
    assert got["friction.ground_patch[0]"]["upper"] == got["friction.ground_patch[0]"]["estimate"]
    after = got["ground from 5 s"]
    assert after["lower"] == 0.0 and after["upper"] == after["estimate"] == 0.05
    for r in got.values():
        assert r["upper"] is None or r["lower"] <= r["upper"]


def test_region_summary_drops_a_touchdown_impact_slide_below_what_its_patch_held():
    """A fresh user's Talos over an unannounced 0.06 strip (x 0.5 to 1 m) read "strip:
    lower 0.0506, upper 0.0424", no sole across a border: both touch-downs' slides were
    read at their impact tick (the normal force spiking, the tangential one behind), the
    right sole's at 0.0506 (it then held 0.0521, kept at 0.0506 by the cells' own slide),
    the left's, wholly on the strip beside it, at 0.0424. The strip held 0.0506: a ratio
    that slid below it bounds nothing (a cell's other, higher slides still count)."""
    from types import SimpleNamespace

    from slipwalk.estimation import EstimatorParams, FrictionMap
    from slipwalk.physics.estimate import regions

    sc = parse(
        {
            "duration": 8.0,
            "friction": {
                "schedule": [{"t": 0.0, "mu": 0.6}], "estimate": "online",
                "ground_patch": [{"x": [0.5, 1.0], "mu": 0.06}],
            },
        }
    )  # fmt: skip
    m = FrictionMap(0.1, EstimatorParams().tolerance)
    half = np.array([0.105, 0.065])  # Talos's sole; the walk's readings
    m.held(np.array([0.3205, -0.0818]), half, 0.0746, 2.4)  # contact 2, on the ground
    m.slid(np.array([0.4901, 0.0882]), half, 0.0598, 2.417)  # contact 3, across x = 0.5
    m.held(np.array([0.4901, 0.0882]), half, 0.0494, 3.202)
    m.slid(np.array([0.6489, -0.0818]), half, 0.0506, 3.216)  # contact 4, on the strip
    m.held(np.array([0.6489, -0.0818]), half, 0.0521, 3.401)
    m.slid(np.array([0.7960, 0.0882]), half, 0.0424, 4.024)  # contact 5, on the strip
    m.held(np.array([0.7960, 0.0882]), half, 0.0372, 4.82)
    m.slid(np.array([0.9654 + 0.105, 0.0882]), half, 0.0544, 5.618)  # contact 7, x = 1
    got = {r["region"]: r for r in regions(SimpleNamespace(
        scenario=sc, estimator=SimpleNamespace(map=m, params=EstimatorParams())
    ))}  # fmt: skip
    strip = got["friction.ground_patch[0]"]
    assert strip["lower"] == 0.0506 and strip["upper"] == 0.0506
    # the 0.0424 cells do not count but where 0.0544 slid over them too: 2 + 6 + 2
    assert strip["cells"] == 16 and strip["slid_cells"] == 10
    assert strip["lower"] <= strip["estimate"] <= strip["mu"]
    for r in got.values():
        assert r["upper"] is None or r["lower"] <= r["upper"]


@needs_mujoco
def test_a_floor_of_known_friction_is_recovered_within_20_percent_after_three_contacts():
    """Told 0.56, the floor is 0.3 from the start: after three contacts the friction the
    MPC uses is within 20 % of 0.3 (and not above it)."""
    from slipwalk.physics.replay import contacts

    s = parse({**_data(ground=[{"t": 0.0, "mu": 0.3}], estimate="online"), "duration": 3.6})
    rep = replay(s)
    third = contacts(rep.run)[3][3]  # the end of the third contact after the start's
    cols = rep.sample_columns()
    after = rep.t > third
    assert np.all(np.abs(cols["mu_estimate"][after] - 0.3) <= 0.2 * 0.3)
    assert np.all(cols["mu_estimate"][after] <= 0.3)


@needs_mujoco
def test_a_hidden_ground_patch_is_found():
    """An ice strip nobody told the MPC about: it slips, the estimator finds the strip."""
    patch = [{"x": [2.0, 3.5], "mu": 0.2}]
    data = {**_data(ground_patch=patch), "duration": 6.0}
    blind = replay(parse(data)).summary()
    rep = replay(parse({**data, "friction": {**data["friction"], "estimate": "online"}}))
    assert blind["total_slip"] > 0.05
    assert not rep.summary()["fell"] and rep.summary()["total_slip"] <= 0.02
    regions = {r["region"]: r for r in report(rep)["estimation"]["regions"]}
    strip = regions["friction.ground_patch[0]"]
    assert strip["mu"] == 0.2 and strip["estimate"] == pytest.approx(0.2, rel=0.2)


@needs_mujoco
def test_validate_writes_the_estimate(tmp_path, capsys):
    out = tmp_path / "v"
    assert main(["validate", ICE, "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "estimate: first slip at" in printed and "last mu_estimate" in printed
    assert (out / "estimate.png").stat().st_size > 10_000
    header = (out / "replay.csv").read_text().splitlines()[0].split(",")
    assert header[-4:] == ["mu_estimate", "mu_lower", "mu_upper", "slip_detected"]
    data = json.loads((out / "validation.json").read_text())
    assert data["scenario"]["friction"]["estimate"] == "online"
    assert data["estimation"]["slips_detected"] >= 1
