"""Turning, walking in any direction and following footstep plans, in closed loop (issue 10).

Constraints are checked by ``footframes.check``, written from the definitions on the
logged columns alone; the paper's axis-aligned path is compared against the oriented one
at zero yaw.
"""

import dataclasses
import math
from functools import cache

import numpy as np
import pytest

from footframes import check
from slipwalk.estimation import Estimation
from slipwalk.mpc.controller import WalkingMPC
from slipwalk.mpc.gait import Side, SupportState, initial_support
from slipwalk.mpc.lipm import transition
from slipwalk.scenario import bundled, load, metrics, parse
from slipwalk.scenario.closed_loop import Walker, simulate

TURNING = (
    "circle-grippy",
    "circle-slippery",
    "s-curve-oil",
    "sideways-stride",
    "plan-turn-in-place",
)


@cache
def run_of(name):
    return simulate(load(name))


def turn(wz=0.4, vx=0.5, duration=9.0, **extra):
    d = {
        "duration": duration,
        "weights": {"gamma": 10.0},
        "command": [{"t": 0.0, "vx": vx, "wz": wz}],
    }
    return {**d, **extra}


def test_every_turning_scenario_is_bundled():
    assert set(TURNING) <= set(bundled())


@pytest.mark.parametrize("name", TURNING)
def test_bundled_turning_runs_hold_every_constraint_in_the_feet_frames(name):
    run = run_of(name)
    assert set(run["qp_status"]) == {"optimal"}, name
    assert check(run) == []


@pytest.mark.parametrize(
    "variant",
    [
        {"gait": {"double_support_zmp": "midpoint"}},
        {"friction": {"cone": "polygon", "facets": 6}},
        {"friction": {"orientation": "world"}},
        {"mpc": {"terminal_constraint": True}},
        {
            "mpc": {"velocity_tracking": "stride"},
            "command": [{"t": 0.0, "vx": 0.3, "vy": -0.1, "wz": -0.3}],
        },
    ],
)
def test_turning_variants_hold_every_constraint(variant):
    run = simulate(parse({**turn(), **variant}))
    assert run["degraded"].sum() == 0
    assert check(run) == []


def _rotated(xy, yaw, shift):
    c, s = math.cos(yaw), math.sin(yaw)
    return xy @ np.array([[c, s], [-s, c]]) + shift


@pytest.mark.parametrize("tracking", ["sample", "stride"])
def test_a_scenario_rotated_by_its_start_yaw_gives_the_rotated_walk(tracking):
    """With ``orientation = "stance"`` the whole closed loop turns with the start pose."""
    base = turn(mpc={"velocity_tracking": tracking}, duration=7.2)
    a = simulate(parse({**base, "start": {"x": 0.0, "y": 0.0, "yaw": 0.0}}))
    for yaw, shift in ((0.9, (1.5, -2.0)), (-2.6, (-0.3, 4.0))):
        b = simulate(parse({**base, "start": {"x": shift[0], "y": shift[1], "yaw": yaw}}))
        for cols in (("com_x", "com_y"), ("zmp_x", "zmp_y")):
            want = _rotated(np.column_stack([a[cols[0]], a[cols[1]]]), yaw, shift)
            np.testing.assert_allclose(np.column_stack([b[cols[0]], b[cols[1]]]), want, atol=1e-9)
        fa, fb = a.footsteps, b.footsteps
        want = _rotated(np.column_stack([fa["x"], fa["y"]]), yaw, shift)
        np.testing.assert_allclose(np.column_stack([fb["x"], fb["y"]]), want, atol=1e-9)
        np.testing.assert_allclose(fb["yaw"], fa["yaw"] + yaw, atol=1e-12)
        np.testing.assert_allclose(b["support_yaw"], a["support_yaw"] + yaw, atol=1e-12)
        v = metrics.heading_velocity(a) - metrics.heading_velocity(b)
        assert np.abs(v).max() < 1e-9


def test_left_and_right_turns_are_mirror_images():
    left = simulate(parse(turn(wz=0.45)))
    sc = parse(turn(wz=-0.45))
    g = sc.params.gait
    half = g.min_step_width / 2
    mirrored = SupportState((0.0, half), (0.0, -half), Side.LEFT, 0)
    right = simulate(sc, initial=mirrored)
    for c in ("com_x", "zmp_x", "rcof_x"):
        np.testing.assert_allclose(right[c], left[c], atol=1e-9)
    for c in ("com_y", "zmp_y", "rcof_y", "support_yaw", "heading"):
        np.testing.assert_allclose(right[c], -left[c], atol=1e-9)
    np.testing.assert_allclose(right.footsteps["x"], left.footsteps["x"], atol=1e-9)
    np.testing.assert_allclose(right.footsteps["y"], -left.footsteps["y"], atol=1e-9)
    np.testing.assert_allclose(right.footsteps["yaw"], -left.footsteps["yaw"], atol=1e-12)


def _circle_radius(x, y):
    """Least-squares (algebraic) circle through the points."""
    A = np.column_stack([x, y, np.ones_like(x)])
    c = np.linalg.lstsq(A, x**2 + y**2, rcond=None)[0]
    return math.sqrt(c[2] + (c[0] / 2) ** 2 + (c[1] / 2) ** 2)


def test_steady_circle_has_radius_vx_over_wz():
    run = run_of("circle-grippy")
    steady = run["t"] >= 9.0  # the turn starts at 5 s
    vx, _, wz = run.scenario.command.full(10.0)
    radius = _circle_radius(run["com_x"][steady], run["com_y"][steady])
    assert radius == pytest.approx(vx / wz, rel=0.05)
    # the default per-sample tracking too, on a circle of its own
    run = simulate(parse(turn(vx=0.5, wz=0.4, duration=20.0)))
    steady = run["t"] >= 6.0
    assert _circle_radius(run["com_x"][steady], run["com_y"][steady]) == pytest.approx(
        0.5 / 0.4, rel=0.05
    )


def _stride_means(run, start, stop):
    """Mean heading-frame velocity and yaw rate over the whole strides in [start, stop)."""
    T = run.scenario.params.gait.sample_time
    w = 2 * run.scenario.params.gait.step_samples
    k0, k1 = round(start / T), round(stop / T)
    k1 = k0 + (k1 - k0) // w * w
    v = metrics.heading_velocity(run)[k0:k1].mean(axis=0)
    rate = (run["heading"][k1 - 1] - run["heading"][k0 - 1]) / ((k1 - k0) * T)
    return v, rate


@pytest.mark.parametrize(
    "window,command",
    [
        ((2.4, 6.0), (0.0, 0.1, 0.0)),
        ((8.4, 12.0), (0.0, 0.2, 0.0)),
        ((14.4, 19.2), (0.3, 0.1, 0.3)),
    ],
)
def test_stride_tracking_holds_the_command_in_the_heading_frame(window, command):
    """Item 4: lateral within 10 % of 0.1 to 0.2 m/s, forward and yaw rate within 5 %."""
    run = run_of("sideways-stride")
    (forward, lateral), rate = _stride_means(run, *window)
    vx, vy, wz = command
    assert lateral == pytest.approx(vy, rel=0.10)
    assert forward == pytest.approx(vx, rel=0.05, abs=0.005)
    assert rate == pytest.approx(wz, rel=0.05, abs=1e-3)


def test_stride_tracking_fixes_the_lateral_command_the_sample_cost_loses():
    """The paper's per-sample cost walks about 0.04 m/s of 0.1 sideways (the issue's
    finding); per stride it is within 10 %."""
    base = {"duration": 9.6, "command": [{"t": 0.0, "vy": 0.1}]}
    sample = simulate(parse(base))
    stride = simulate(parse({**base, "mpc": {"velocity_tracking": "stride"}}))
    assert _stride_means(sample, 4.8, 9.6)[0][1] < 0.06
    assert _stride_means(stride, 4.8, 9.6)[0][1] == pytest.approx(0.1, rel=0.1)


def test_stride_tracking_saturates_at_what_the_steps_reach():
    """0.25 m/s sideways with the paper's widths (they reach 0.167 m/s; a stride command
    is held within 90 % of that sideways, 95 % forward), and 1.2 m/s forward (they reach 1 m/s): the walk stays
    inside every constraint at that limit instead of losing feasibility."""
    run = simulate(
        parse(
            {
                "duration": 9.6,
                "mpc": {"velocity_tracking": "stride"},
                "command": [{"t": 0.0, "vy": 0.25}],
            }
        )
    )
    assert run["degraded"].sum() == 0 and check(run) == []
    lateral = _stride_means(run, 4.8, 9.6)[0][1]
    assert lateral == pytest.approx(0.9 * (0.4 - 0.2) / 1.2, rel=0.03)
    fast = {
        "duration": 9.6,
        "mpc": {"velocity_tracking": "stride"},
        "command": [{"t": 0.0, "vx": 1.2}],
    }
    run = simulate(parse(fast))
    assert run["degraded"].sum() == 0 and check(run) == []
    assert _stride_means(run, 4.8, 9.6)[0][0] == pytest.approx(0.95 * 0.6 / 0.6, rel=0.03)


def test_slippery_floor_slows_the_turn_and_the_grippy_one_does_not():
    """Item 2: the centripetal acceleration adds to the friction a turn needs."""

    def drop(run):
        v = metrics.heading_velocity(run)[:, 0]
        straight = metrics.in_window(run["t"], 2.4, 5.0)
        turning = metrics.in_window(run["t"], 9.0, 20.0)
        return 1 - v[turning].mean() / v[straight].mean()

    grippy, slippery = run_of("circle-grippy"), run_of("circle-slippery")
    assert drop(grippy) < 0.02
    assert drop(slippery) > 0.05
    # and it is the friction polygon that holds it back: the slippery turn rides its bound
    usage = np.abs(metrics.rcof_in_support(slippery)).max(axis=1) / metrics.mu_ap(slippery)
    assert usage[metrics.in_window(slippery["t"], 9.0, 20.0)].max() > 1 - 1e-6


def test_fixed_plan_lands_exactly_and_comes_to_rest_between_its_last_feet():
    run = run_of("plan-turn-in-place")
    plan = np.array([(f.x, f.y, f.yaw) for f in run.scenario.footsteps])
    fs = run.footsteps
    landed = np.column_stack([fs["x"][1:], fs["y"][1:], fs["yaw"][1:]])
    np.testing.assert_allclose(landed, plan, atol=1e-12)
    assert len(landed) == len(plan), "no foot lands once the plan has run out"
    last = run["t"] >= run.scenario.duration - 1.0
    middle = (plan[-1, :2] + plan[-2, :2]) / 2
    com = np.column_stack([run["com_x"], run["com_y"]])[last]
    assert np.abs(com - middle).max() < 0.005
    assert np.abs(np.column_stack([run["com_vx"], run["com_vy"]])[last]).max() < 0.01
    assert set(run["phase"][last]) == {"DS"}


def test_tracked_plan_gives_way_on_ice_where_a_fixed_one_degrades():
    steps = [
        {"x": 0.45 * (j + 1), "y": 0.1 * (1 if j % 2 == 0 else -1), "yaw": 0.0} for j in range(10)
    ]
    base = {"duration": 7.2, "weights": {"gamma": 100.0, "delta": 1.0}, "footstep": steps}
    ice = {"friction": {"schedule": [{"t": 0.0, "mu": 0.16}]}}
    fixed = simulate(parse({**base, **ice}))
    track = simulate(parse({**base, **ice, "footstep_plan": {"mode": "track", "weight": 100.0}}))
    assert fixed["degraded"].sum() > 0, "the plan asks for more friction than the ice has"
    assert track["degraded"].sum() == 0 and check(track) == []
    assert np.diff(track.footsteps["x"]).min() < 0.45 - 0.02, "a step is shortened"
    grippy = simulate(parse({**base, "footstep_plan": {"mode": "track"}}))
    planned = np.array([(s["x"], s["y"]) for s in steps])
    landed = np.column_stack([grippy.footsteps["x"][1:], grippy.footsteps["y"][1:]])
    assert np.abs(landed - planned[: len(landed)]).max() < 0.05


def test_the_oriented_path_at_zero_yaw_is_the_paper_path():
    """Every paper scenario's closed loop through the oriented machinery (turned rows,
    stance frame, per-sample references) equals the axis-aligned one to 1e-9 m."""
    for name in sorted(bundled()):
        sc = load(name)
        if sc.turning or sc.params.step_timing != "fixed":  # the oriented MPC: fixed timing
            continue
        # this hand-written loop has no friction estimator (the LIPM's slip model of
        # simulate): both walks without it
        sc = dataclasses.replace(sc, estimation=Estimation())
        a = simulate(sc)
        T = sc.params.gait.sample_time
        pushes = {round(p.t / T): np.array(p.dv) for p in sc.pushes}
        walker, com = Walker(sc, WalkingMPC(sc.params), oriented=True), np.zeros(6)
        assert walker.oriented
        while not walker.done:
            if walker.k in pushes:
                com[[1, 4]] += pushes[walker.k]
            walker.plan(com)
            com = walker.predict(com)
            walker.end(com)
        b = walker.run()
        for c in ("com_x", "com_y", "zmp_x", "zmp_y", "com_vx", "com_vy"):
            np.testing.assert_allclose(b[c], a[c], atol=1e-9, err_msg=f"{name} {c}")
        for c in ("x", "y"):
            np.testing.assert_allclose(b.footsteps[c], a.footsteps[c], atol=1e-9, err_msg=name)


@pytest.mark.filterwarnings("ignore:footstep.*not walked")  # the plan cut to 6 s on purpose
def test_the_api_loop_is_the_closed_loop():
    """The README's receding-horizon loop with (vx, vy, wz), turned feet and a plan per
    tick gives the closed loop of ``simulate`` (stride memory included)."""
    stride = parse(
        {
            "duration": 6.0,
            "mpc": {"velocity_tracking": "stride"},
            "command": [{"t": 0.0, "vy": 0.1}, {"t": 3.0, "vx": 0.3, "vy": 0.1, "wz": 0.3}],
        }
    )
    plan = dataclasses.replace(load("plan-turn-in-place"), duration=6.0)
    for sc, kwargs in ((stride, {}), (plan, {"plan": True})):
        ref = simulate(sc)
        mpc = WalkingMPC(sc.params)
        g = sc.params.gait
        A, B = transition(g.sample_time)
        com = np.zeros((2, 3))
        support = initial_support(g)
        steps = np.array([(f.x, f.y, f.yaw) for f in sc.footsteps]) if kwargs else None
        landed = 0
        for k in range(sc.samples):
            plan = mpc.plan(
                com, support, sc.command.full(k * g.sample_time), 0.7,
                footsteps=None if steps is None else steps[landed:],
            )  # fmt: skip
            for a in (0, 1):
                com[a] = A @ com[a] + B * plan.jerk[a]
            assert com[0, 0] == pytest.approx(ref["com_x"][k], abs=1e-9)
            assert com[1, 0] == pytest.approx(ref["com_y"][k], abs=1e-9)
            if support.phase == g.step_samples - 1:
                landed += 1
            support = support.advanced(g, plan.landing)


def test_plan_api_checks_its_inputs():
    mpc = WalkingMPC()
    com, support = np.zeros((2, 3)), initial_support(mpc.params.gait)
    bad = [
        ({"command": (0.1, 0.2, 0.3, 0.4)}, "command"),
        ({"command": (0.1, 0.0, float("nan"))}, "command"),
        ({"footsteps": [[0.0, 0.1]]}, "footsteps"),
        ({"footsteps": [[0.0, 0.1, float("inf")]]}, "footsteps"),
        ({"footsteps": [[0.0, 0.9, 0.0]]}, "footsteps[0]"),  # too wide a step
        ({"footsteps": [[0.0, 0.1, 0.0], [0.0, -0.1, 0.5]]}, "footsteps[1]"),  # turns too much
        ({"footsteps": [[0.9, 0.1, 0.0]]}, "footsteps[0]"),  # too long
    ]
    from slipwalk.errors import ParameterError

    for kwargs, field in bad:
        args = {"command": (0.1, 0.0), "footsteps": None, **kwargs}
        with pytest.raises(ParameterError) as err:
            mpc.plan(com, support, args["command"], 0.7, footsteps=args["footsteps"])
        assert err.value.field == field, (kwargs, err.value)
    with pytest.raises(ParameterError, match="support.stance_yaw"):
        SupportState((0.0, 0.0), (0.0, 0.2), Side.RIGHT, 0, stance_yaw=float("nan"))
    last = dataclasses.replace(support, phase=mpc.params.gait.step_samples - 1)
    with pytest.raises(ParameterError, match="support.stance_yaw"):
        last.advanced(mpc.params.gait, (0.0, 0.1, "north"))  # the step ends: it lands
    landed = last.advanced(mpc.params.gait, (0.0, 0.1, 0.3))
    assert landed.stance_yaw == 0.3 and landed.previous_yaw == 0.0 and landed.phase == 0
    # three numbers with wz = 0 are the two-number command
    a = mpc.plan(com, support, (0.3, 0.0, 0.0), 0.7)
    b = WalkingMPC().plan(com, support, (0.3, 0.0), 0.7)
    np.testing.assert_array_equal(a.u, b.u)


@pytest.mark.parametrize(
    "extra,field,words",
    [
        ("[gait]\nmax_step_yaw = -0.1\n", "gait.max_step_yaw", ">= 0"),
        ("[gait]\nmax_step_yaw = 2.0\n", "gait.max_step_yaw", "pi/2"),
        ("[friction]\norientation = 'foot'\n", "friction.orientation", "stance"),
        ("[mpc]\nvelocity_tracking = 'step'\n", "mpc.velocity_tracking", "stride"),
        ("[start]\nyaw = 'north'\n", "start.yaw", "a number"),
        ("[start]\nheading = 1.0\n", "start.heading", "unknown key"),
        ("[[command]]\nt = 0.0\nwz = inf\n", "command[0].wz", "finite"),
        ("[[command]]\nt = 0.0\nwz = 'left'\n", "command[0].wz", "a number"),
        ("[footstep_plan]\nmode = 'fixed'\n", "footstep_plan", "[[footstep]]"),
        (
            "[footstep_plan]\nmode = 'loose'\n[[footstep]]\nx = 0.0\ny = 0.1\n",
            "footstep_plan.mode",
            "track",
        ),
        (
            "[footstep_plan]\nweight = 0.0\n[[footstep]]\nx = 0.0\ny = 0.1\n",
            "footstep_plan.weight",
            "> 0",
        ),
        ("[[footstep]]\ny = 0.1\n", "footstep[0].x", "missing"),
        ("[[footstep]]\nx = 0.0\ny = 0.1\nyaw = 'left'\n", "footstep[0].yaw", "a number"),
        ("[[footstep]]\nx = 0.0\ny = 0.1\nz = 0.0\n", "footstep[0].z", "unknown key"),
        (
            "[[footstep]]\nx = 0.0\ny = 0.1\n[[footstep]]\nx = 0.8\ny = -0.1\n",
            "footstep[1]",
            "max_step_length",
        ),
        (
            "[[footstep]]\nx = 0.0\ny = 0.1\n[[footstep]]\nx = 0.0\ny = 0.0\n",
            "footstep[1]",
            "0.2 to 0.4 m",
        ),
        ("[[footstep]]\nx = 0.0\ny = 0.1\nyaw = 0.5\n", "footstep[0]", "max_step_yaw"),
        (
            "[[command]]\nt = 0.0\nvx = 0.3\n[[footstep]]\nx = 0.0\ny = 0.1\n",
            "command[0].vx",
            "a footstep plan sets the speed: remove [[command]]",
        ),
    ],
)
def test_bad_turning_keys_name_the_key(tmp_path, extra, field, words):
    from slipwalk.errors import ScenarioError

    path = tmp_path / "s.toml"
    path.write_text('name = "t"\nduration = 1.2\n' + extra)
    with pytest.raises(ScenarioError) as err:
        load(path)
    assert err.value.field == field, err.value
    assert field in str(err.value) and words in str(err.value)


def test_every_new_key_round_trips_with_non_default_values():
    import tomllib

    from slipwalk.scenario.writer import COMMENTS, dumps

    text = """
    name = "all"
    duration = 2.4
    [gait]
    max_step_yaw = 0.3
    double_support_zmp = "midpoint"
    [friction]
    orientation = "world"
    [mpc]
    velocity_tracking = "stride"
    [start]
    x = 1.25
    y = -0.5
    yaw = 0.7
    [footstep_plan]
    mode = "track"
    weight = 55.5
    [[footstep]]
    x = 1.3063
    y = -0.2564
    yaw = 0.9
    """
    sc = parse(tomllib.loads("\n".join(line.strip() for line in text.splitlines())))
    assert sc.start.yaw == 0.7 and sc.params.footstep_plan.weight == 55.5
    # the first footstep's frame: placed from the right foot at the start pose
    back = parse(tomllib.loads(dumps(sc)))
    assert back == sc
    assert parse(tomllib.loads(dumps(sc, comments=False))) == sc
    d = sc.to_dict()
    for key in (
        "gait.max_step_yaw", "friction.orientation", "mpc.velocity_tracking", "start.x",
        "start.y", "start.yaw", "footstep_plan.mode", "footstep_plan.weight", "footstep.x",
        "footstep.y", "footstep.yaw", "command.wz",
    ):  # fmt: skip
        assert key in COMMENTS, key
        table, name = key.split(".")
        entry = d[table][0] if isinstance(d[table], list) else d[table]
        assert name in entry, key
    turning = parse({"duration": 1.2, "command": [{"t": 0.0, "vx": 0.2, "wz": -0.3}]})
    assert parse(tomllib.loads(dumps(turning))) == turning


def test_run_files_carry_the_yaw_columns(tmp_path):
    from slipwalk.output import read_csv
    from slipwalk.scenario.export import write_run

    run = run_of("circle-grippy")
    write_run(run, tmp_path)
    traj = read_csv(tmp_path / "trajectory.csv")
    feet = read_csv(tmp_path / "footsteps.csv")
    for c in ("support_yaw", "wz_ref", "heading", "target_yaw"):
        np.testing.assert_allclose(np.asarray(traj[c], float), run[c], atol=1e-12)
    np.testing.assert_allclose(np.asarray(feet["yaw"], float), run.footsteps["yaw"], atol=1e-12)
    wz = np.asarray(traj["wz_ref"], float)
    assert wz[0] == 0.0 and wz[-1] == 0.55
    # each landed foot turned by the command's per-step yaw, 0.55 rad/s x 0.6 s
    yaw = run.footsteps["yaw"]
    turning = run.footsteps["t_land"] > 6.0
    np.testing.assert_allclose(np.diff(yaw)[turning[1:]], 0.33, atol=1e-12)


@pytest.mark.parametrize("tracking", ["sample", "stride"])
def test_random_commands_keep_every_constraint(tracking):
    """Seeded commands in every direction, some past what the steps reach, from random
    headings: no plan is degraded (stride commands are brought within the steps' reach,
    turning included) and the feet-frame checks hold."""
    rng = np.random.default_rng(20171213)
    for _ in range(8):
        vx, vy, wz = rng.uniform(-0.3, 1.1), rng.uniform(-0.25, 0.25), rng.uniform(-0.7, 0.7)
        d = {
            "duration": 6.0,
            "weights": {"gamma": float(rng.choice([0.0, 10.0, 100.0]))},
            "start": {"yaw": float(rng.uniform(-3.0, 3.0))},
            "mpc": {"velocity_tracking": tracking},
            "command": [{"t": 0.0, "vx": vx, "vy": vy, "wz": wz}],
        }
        run = simulate(parse(d))
        assert run["degraded"].sum() == 0, (vx, vy, wz)
        assert check(run) == [], (vx, vy, wz)


def _velocity_cost_of_a_deficit(tracking, N, dv, beta):
    """The rise of the cost at u = 0 when a walk that meets its reference exactly (no
    acceleration) is ``dv`` slower on both axes at every planned sample."""
    from slipwalk.mpc import oriented

    base = load("paper-s2").params
    gait = dataclasses.replace(base.gait, horizon=N, footsteps=N // 6)
    weights = dataclasses.replace(base.weights, beta=beta, gamma=0.0, delta=0.0)
    params = dataclasses.replace(base, gait=gait, weights=weights, velocity_tracking=tracking)
    octx = oriented.OrientedContext.create(params, 2, 1, None, False)
    p = octx.ctx.pred
    com = np.array([[0.3, 0.1, 0.0], [-0.2, 0.05, 0.0]])
    # per sample the walk's velocity; per stride its positions, the walked part of each
    # window included
    reference = np.array([(p.vs if tracking == "sample" else p.ps) @ c for c in com])
    if tracking == "stride":
        D = 2 * gait.step_samples
        reference[:, D:] -= reference[:, : N - D]
    slow = com.copy()
    slow[:, 1] -= dv
    total = []
    for c in (com, slow):
        x = oriented.TickInputs(
            c, np.zeros(2), np.array([0.0, 0.2]), reference, np.full(N, 0.7), np.zeros((2, N // 6))
        )
        total.append(sum(w / 2 * float(a.e @ a.e) for w, a in oriented.cost_terms(octx, x)))
    return total[1] - total[0]


@pytest.mark.parametrize("N", [12, 24])
def test_stride_cost_prices_a_velocity_deficit_as_beta_does_per_sample(N):
    """Issue 19, item 6: a deficit dv on every planned sample costs beta/2 N dv² per axis
    on both paths. The part of a stride window already walked is fixed, so unscaled the
    stride cost priced it at beta/2 sum_i (min(i, 2 S) / 2 S)² dv² (4.5 instead of 12 at
    N = 12)."""
    dv, beta = 0.03, 2.0
    sample = _velocity_cost_of_a_deficit("sample", N, dv, beta)
    assert sample == pytest.approx(2 * beta / 2 * N * dv**2, rel=1e-9)
    assert _velocity_cost_of_a_deficit("stride", N, dv, beta) == pytest.approx(sample, rel=1e-9)


def _lateral(gamma, delta, N=12):
    """Mean sideways velocity over whole strides of a 0.1 m/s command, stride tracking,
    the paper's gait on a grippy floor (mu_av 0.7)."""
    run = simulate(
        parse(
            {
                "duration": 9.6,
                "gait": {"horizon": N, "footsteps": N // 6},
                "weights": {"gamma": gamma, "delta": delta},
                "mpc": {"velocity_tracking": "stride"},
                "command": [{"t": 0.0, "vy": 0.1}],
            }
        )
    )
    assert run["degraded"].sum() == 0 and check(run) == []
    return _stride_means(run, 4.8, 9.6)[0][1]


def test_lateral_stride_tracking_with_the_papers_weights():
    """Issue 19, item 6. With gamma = 100 a 0.1 m/s sideways command is walked within
    10 %. With the paper's delta = 1 as well the cost itself trades lateral speed for
    required friction (its optimum, with a horizon of 48 samples that sees whole strides
    ahead, is 0.08 m/s; docs/guide/turning.md); the paper's 12 samples walk within 10 % of
    that (they walked 0.052 against 0.077 when the stride cost was priced a third of the
    per-sample one)."""
    assert _lateral(100.0, 0.0) == pytest.approx(0.1, rel=0.1)
    short, long = _lateral(100.0, 1.0), _lateral(100.0, 1.0, N=48)
    assert long < 0.09  # the paper's cost does not allow within 10 % (0.081 measured)
    assert short == pytest.approx(long, rel=0.1)
