"""Adaptive step timing (issue 20): the MPC also chooses when the swing foot lifts and
lands. Fixed timing is the paper's to the bit; adapted steps stay in their bounds and keep
every row of the fixed-timing QP, friction included; the bundled push is lost with fixed
timing and survived with adaptive timing."""

import dataclasses

import numpy as np
import pytest

from slipwalk import load, simulate
from slipwalk.errors import ParameterError
from slipwalk.mpc import WalkingMPC
from slipwalk.mpc.costs import terms
from slipwalk.mpc.gait import layout
from slipwalk.mpc.terms import Context, Inputs
from slipwalk.mpc.timing import CostConstant, StepClock, window
from slipwalk.paper.claims import SCENARIOS
from slipwalk.params import GaitParams, MPCParams, Weights
from slipwalk.scenario.closed_loop import COLUMNS
from slipwalk.scenario.files import Push

GRIPPY, ICE = "push-timing", "push-timing-ice"


def _timed(scenario, timing, **gait):
    params = dataclasses.replace(
        scenario.params,
        step_timing=timing,
        gait=dataclasses.replace(scenario.params.gait, **gait),
    )
    return dataclasses.replace(scenario, params=params)


def _same(a, b):
    return [c for c in COLUMNS if c != "solve_us" and not np.array_equal(a[c], b[c])]


@pytest.mark.parametrize("name", SCENARIOS)
def test_fixed_reproduces_every_paper_scenario_bit_for_bit(name):
    """The paper's scenarios (figures 4 to 7): ``step_timing = "fixed"`` is the default's
    run to the bit, and so is adaptive timing whose window holds the gait's timing alone
    (one candidate per tick: the same prepared QPs and workspaces, the same per-tick path)."""
    sc = load(name)
    assert sc.params.step_timing == "fixed"
    default = simulate(sc)
    assert _same(simulate(_timed(sc, "fixed")), default) == []
    g = sc.params.gait
    pinned = _timed(
        sc, "adaptive", min_single_support=g.single_support,
        max_single_support=g.single_support, min_double_support=g.double_support,
    )  # fmt: skip
    again = simulate(pinned)
    assert _same(again, default) == []
    for c in default.footsteps:
        assert np.array_equal(again.footsteps[c], default.footsteps[c]), c


def test_the_bundled_push_is_lost_with_fixed_timing_and_survived_with_adaptive():
    """Bundled push-timing (issue 20's figure): 36 N s to the right at 2.3 s, walking at
    0.5 m/s on mu_av 0.7."""
    sc = load(GRIPPY)
    k = round(sc.pushes[0].t / sc.params.gait.sample_time)
    fixed, adaptive = simulate(_timed(sc, "fixed")), simulate(sc)
    assert fixed["degraded"][k:].sum() > 10  # lost: the plans violate the ZMP box
    assert adaptive["degraded"].sum() == 0 and adaptive["ground_exceeded"].sum() == 0
    steps = np.diff(adaptive.footsteps["t_land"])
    assert not np.allclose(steps, sc.params.gait.step_duration)  # the timing did adapt


def test_on_ice_timing_helps_less():
    """push-timing-ice: the same push on mu_av 0.2 is lost with either timing; the
    adapted steps never ask for more friction than the floor has."""
    sc = load(ICE)
    k = round(sc.pushes[0].t / sc.params.gait.sample_time)
    for run in (simulate(_timed(sc, "fixed")), simulate(sc)):
        assert run["degraded"][k:].sum() > 0
        assert run["ground_exceeded"].sum() == 0


def _adapted_runs():
    """Adapted runs: the bundled pair and pushes of every direction at several phases."""
    out = [simulate(load(GRIPPY)), simulate(load(ICE))]
    base = load(GRIPPY)
    for mu in (0.7, 0.25):
        for t, dv in (
            (2.0, (0.0, 0.45)),
            (2.1, (0.5, 0.0)),
            (2.4, (0.0, -0.3)),
            (2.6, (-0.4, 0.2)),
        ):
            sc = dataclasses.replace(
                base, pushes=(Push(t, dv),),
                friction=dataclasses.replace(base.friction, mu=(mu,)),
            )  # fmt: skip
            out.append(simulate(sc, keep_plans=True))
    return out


@pytest.fixture(scope="module")
def adapted():
    return _adapted_runs()


def test_adapted_landing_times_stay_within_their_bounds(adapted):
    g = load(GRIPPY).params.gait
    T = g.sample_time
    changed = 0
    for run in adapted:
        lands = np.round(run.footsteps["t_land"] / T).astype(int)
        single = run["phase"] == "SS"
        for a, b in zip(lands[:-1], lands[1:]):
            ss, ds = int(single[a:b].sum()), int((~single[a:b]).sum())
            assert g.min_ss_samples <= ss <= g.max_ss_samples, (a, b)
            assert g.min_ds_samples <= ds <= g.ds_samples, (a, b)
            assert not single[a:b][:ds].any()  # the double support first, then single
            changed += (ss, ds) != (g.ss_samples, g.ds_samples)
        # each sample's planned landing is ahead of it, and the next landing is the plan's
        k = np.arange(run.n)
        ahead = np.round(run["t_land"] / T).astype(int) - k
        assert (ahead >= 1).all()
        for land in lands[1:]:
            if land <= run.n:
                assert round(run["t_land"][land - 1] / T) == land
    assert changed >= 5  # the timing adapted in these runs


def test_the_friction_rows_hold_at_every_sample_of_adapted_runs(adapted):
    """On every executed sample the required friction is inside the floor's pyramid; on
    every sample of every verified plan's horizon, inside the pyramid it was told."""
    inner = MPCParams().cone.inner_factor
    for run in adapted:
        mu = run["mu_ground"]
        for ax in "xy":
            assert np.all(np.abs(run[f"rcof_{ax}"]) <= inner * mu + 1e-9), ax
        for plan in run.plans:
            if plan.status != "optimal":
                continue
            assert np.all(np.abs(plan.rcof) <= inner * plan.mu[:, None] + 1e-6)


def test_each_tick_keeps_the_cheapest_candidate():
    sc = load(GRIPPY)
    mpc = WalkingMPC(sc.params)
    run = simulate(sc, mpc=mpc, keep_plans=True)
    k = round(sc.pushes[0].t / sc.params.gait.sample_time)
    plan = run.plans[k]
    clock = StepClock(sc.params.gait, 0)
    clock.timing, clock.walked = (0, 1, 1, 5), 4  # the push's tick: the step ends with it
    costs = {}
    for timing in clock.candidates():
        alone = mpc.solve_timed(plan.theta.copy(), int(plan.ctx.side), (timing,))
        if alone.status == "optimal":
            costs[timing] = alone.cost
    assert len(costs) >= 2 and plan.timing == min(costs, key=costs.get)
    assert plan.cost == pytest.approx(min(costs.values()), rel=1e-12)


def test_a_tick_keeps_a_walkable_candidate_unless_it_costs_much_more():
    """The tick after the push's of `test_each_tick_keeps_the_cheapest_candidate` (a new
    step, 27 of 28 timings optimal) with a leg that can walk one timing alone: that one is
    kept while its cost is within RISE times the least (plus FLOOR), the cheapest
    otherwise; with a leg that can walk none, the cheapest."""
    from slipwalk.mpc.timing import FLOOR, RISE

    sc = load(GRIPPY)
    mpc = WalkingMPC(sc.params)
    run = simulate(sc, mpc=mpc, keep_plans=True)
    k = round(sc.pushes[0].t / sc.params.gait.sample_time) + 1
    plan = run.plans[k]
    clock = StepClock(sc.params.gait, 0)
    clock.timing, clock.walked = (0, 5, 1, 5), 0
    costs = {}
    for timing in clock.candidates():
        alone = mpc.solve_timed(plan.theta.copy(), int(plan.ctx.side), (timing,))
        if alone.status == "optimal":
            costs[timing] = alone.cost
    cheapest = min(costs, key=costs.get)
    affordable = [t for t in costs if costs[t] <= RISE * costs[cheapest] + FLOOR]
    dear = [t for t in costs if t not in affordable]
    assert len(affordable) >= 2 and dear  # both branches are tried below
    assert (0, 4, 1, 5) in affordable  # the fixed timing's own layout (phase 2) among them
    for only in costs:
        got = mpc.solve_timed(
            plan.theta.copy(), int(plan.ctx.side), clock.candidates(), None,
            lambda timing, previous, footstep, only=only: timing == only,
        )  # fmt: skip
        assert got.timing == (only if only in affordable else cheapest), only
    none = mpc.solve_timed(
        plan.theta.copy(), int(plan.ctx.side), clock.candidates(), None, lambda *a: False
    )
    assert none.timing == cheapest


def test_the_clock_fits_a_swing_to_the_legs_peak_acceleration():
    """A rest-to-rest quintic over ``d`` in ``T`` peaks at ``QUINTIC_PEAK d / T²``: G1's
    0.24 m in 0.2 s (35 m/s²) does not fit its 20 m/s², in 0.3 s (15 m/s²) it does; a
    swing in the air re-aimed from the last plan's footstep fits while the move's own
    quintic over the time left does."""
    from slipwalk.mpc.timing import QUINTIC_PEAK
    from slipwalk.params import SWING_ACCELERATIONS

    g = GaitParams(sample_time=0.05, single_support=0.45, double_support=0.3, horizon=16,
                   min_single_support=0.2)  # fmt: skip
    a = SWING_ACCELERATIONS["g1"]
    clock = StepClock(g, 0, a)
    start, far = np.zeros(2), np.array([-0.24, 0.0])
    assert QUINTIC_PEAK * 0.24 / 0.2**2 > a > QUINTIC_PEAK * 0.24 / 0.3**2
    assert not clock.fits((0, 4, 6, 9), start, far)  # lifts now, lands in 4 samples
    assert clock.fits((0, 6, 6, 9), start, far)
    assert clock.fits((6, 12, 6, 9), start, far)  # 6 of double support, then 6 of single
    assert StepClock(g).fits((0, 4, 6, 9), start, far)  # no leg: any swing
    clock.timing, clock.walked = (0, 2, 6, 9), 4  # in the air, 0.1 s left
    clock.chose(clock.timing, 1.0, far)
    most = a * 0.1**2 / QUINTIC_PEAK  # [m] 35 mm
    assert clock.fits((0, 2, 6, 9), start, far + [0.0, 0.9 * most])
    assert not clock.fits((0, 2, 6, 9), start, far + [0.0, 1.1 * most])
    assert clock.fits((0, 4, 6, 9), start, far + [0.0, 1.1 * most])  # landing later
    clock.chose((0, 1, 6, 9), 1.0, far)
    assert clock.advance() and clock.aim is None  # a new step: nothing aimed at yet


@pytest.mark.parametrize("weights", [Weights(), Weights(beta=1.0, gamma=100.0, delta=1.0)])
def test_the_cost_is_the_sum_of_its_terms_for_every_layout(weights):
    """J = QP objective + CostConstant equals the terms evaluated directly, so the costs
    of different timings compare."""
    params = MPCParams(weights=weights, step_timing="adaptive")
    rng = np.random.default_rng(3)
    for timing in ((1, 6, 1, 5), (0, 3, 0, 2), (1, 2, 1, 8), (0, 1, 0, 5)):
        ctx = Context.create(params, 1 - timing[0], 1, timing)
        c = CostConstant.probe(ctx)
        from slipwalk.mpc.qp import ParametricQP

        pqp = ParametricQP.probe(ctx)
        for _ in range(3):
            theta = np.concatenate([rng.normal(size=12), np.full(12, 0.5)])
            u = rng.normal(size=pqp.n)
            g = pqp.data(theta)[0]
            J = 0.5 * u @ pqp.H @ u + g @ u + c.value(theta)
            direct = sum(
                w / 2 * np.sum((t.M @ u + t.e) ** 2)
                for w, t in terms(ctx, Inputs.from_theta(theta))
            )
            assert J == pytest.approx(direct, rel=1e-9)


def test_layouts_of_adapted_steps():
    g = GaitParams()
    for phase in range(g.step_samples):  # the fixed timing's, as a remaining count
        a, b = layout(g, phase), layout(g, phase, g.step_samples - phase, 1, 5)
        assert np.array_equal(a.weights, b.weights) and np.array_equal(a.step, b.step)
    lay = layout(g, 1, 2, 0, 2)  # land in 2, no double support after, then 2 single samples
    # (the third step would need a third footstep: the second stays the support)
    assert list(lay.step) == [0, 0, 1, 1, 2, 2, 2, 2, 2, 2, 2, 2]
    assert list(lay.double_support) == [0, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0]
    lay = layout(g, 0, 9, 1, 5)  # a long step: double support, then 8 single samples
    assert list(lay.step) == [0] * 9 + [1] * 3
    assert list(lay.double_support) == [1] + [0] * 8 + [1, 0, 0]


def test_the_clock_keeps_its_window_and_compares_only_when_disturbed():
    g = GaitParams()
    clock = StepClock(g)
    assert clock.timing == (1, 6, 1, 5)
    for timing in clock.candidates():
        left, r, nd, ns = timing
        assert left in (0, 1) and nd in (0, 1) and ns in (2, 5)
        lo, hi = window(g, left, 0)
        assert lo <= r <= hi
    assert next(clock.candidates()) == (1, 6, 1, 5)
    assert not clock.more(0.1)  # the first tick: nothing to compare with
    assert clock.more(None)  # no optimum: compare
    clock.chose((1, 6, 1, 5), 0.1)
    assert not clock.more(0.12) and clock.more(1.0)
    assert not clock.advance() and clock.timing == (0, 5, 1, 5) and clock.single
    clock.chose((0, 1, 0, 2), None)  # softened: the next tick compares
    assert clock.more(0.01)
    assert clock.lands and clock.advance() and clock.timing == (0, 2, 1, 5)


def test_bad_settings_are_named():
    with pytest.raises(ParameterError, match="mpc.step_timing"):
        MPCParams(step_timing="sometimes")
    with pytest.raises(ParameterError, match="gait.max_single_support"):
        GaitParams(min_single_support=0.5, max_single_support=0.4)
    with pytest.raises(ParameterError, match="gait.single_support"):
        MPCParams(gait=GaitParams(min_single_support=0.6), step_timing="adaptive")
    with pytest.raises(ParameterError, match="gait.min_single_support"):
        MPCParams(gait=GaitParams(min_single_support=0.25), step_timing="adaptive")
    with pytest.raises(ParameterError, match="gait.min_double_support"):
        GaitParams(min_double_support=0.2)
    with pytest.raises(ParameterError, match="mpc.step_timing"):
        MPCParams(velocity_tracking="stride", step_timing="adaptive")
    # a fixed-timing gait whose T does not divide the adaptive bounds: not checked
    GaitParams(sample_time=0.15, single_support=0.45, double_support=0.15, horizon=8)
    sc = load(GRIPPY)
    turned = dataclasses.replace(sc, start=dataclasses.replace(sc.start, yaw=0.3))
    with pytest.raises(ParameterError, match="mpc.step_timing"):
        simulate(turned)  # the oriented MPC plans a turned walk: fixed timing only
    # plan() is one tick without a step clock: it refuses adaptive timing (Walker plans it)
    from slipwalk.mpc import initial_support

    mpc = WalkingMPC(sc.params)
    with pytest.raises(ParameterError, match="mpc.step_timing.*Walker"):
        mpc.plan(np.zeros((2, 3)), initial_support(sc.params.gait), (0.5, 0.0), 0.7)


def _lipm_loop(scenario, rate=1000.0):
    """A PlanningLoop fed the exact LIPM state (pushes as simulate applies them); the
    feet land where their references end."""
    from slipwalk.physics.control import FEET
    from slipwalk.physics.loop import PlanningLoop

    loop = PlanningLoop(scenario, rate)
    T = scenario.params.gait.sample_time
    pushes = {round(p.t / T): np.array(p.dv) for p in scenario.pushes}
    com = np.zeros(6)
    while not loop.done:
        k = loop.k + 1
        if k in pushes:
            com[[1, 4]] += pushes[k]
        i = k * loop.r
        feet = {s: np.array([*loop.ref.feet[s][0][i, :2], loop.ref.yaw[s][i]]) for s in FEET}
        loop.sample(com[[0, 3]], com[[1, 4]], feet)
        com = loop.walker.predict(com)
    return loop, loop.finish()


def test_the_physics_loop_carries_the_adapted_timing():
    """PlanningLoop on the LIPM is simulate's adapted run, and its online references are
    the offline ones of that run: the swing aims at each plan's landing time, the lift
    stretches to the new duration and is back on the floor at every touch-down."""
    from slipwalk.physics.control import FEET, control_trajectory, swing_durations, weight_shares

    # a forward push of 30 N s in single support: the swing is cut short while in the air
    sc = dataclasses.replace(load(GRIPPY), pushes=(Push(2.1, (0.5, 0.0)),))
    run = simulate(sc)
    assert run["degraded"].sum() == 0
    loop, walked = _lipm_loop(sc)
    for c in ("com_x", "com_y", "target_x", "target_y", "t_land"):
        np.testing.assert_allclose(walked[c], run[c], atol=1e-9, err_msg=c)
    np.testing.assert_allclose(walked.footsteps["t_land"], run.footsteps["t_land"], atol=1e-12)
    ref = control_trajectory(run, 1000.0)
    for s in FEET:
        for q in range(3):
            np.testing.assert_allclose(loop.ref.feet[s][q], ref.feet[s][q], atol=1e-8)
    share, swing, since = weight_shares(ref, run)
    assert np.array_equal(loop.swing, swing)
    np.testing.assert_allclose(loop.since, since, atol=1e-12)
    np.testing.assert_allclose(loop.share, share, atol=1e-12)
    np.testing.assert_allclose(loop.swing_duration, swing_durations(ref, run), atol=1e-12)
    # every touch-down: the swinging sole is on the floor, at rest, where it lands
    T, r = sc.params.gait.sample_time, loop.r
    for j, t in enumerate(run.footsteps["t_land"][1:], start=1):
        i = round(t / T) * r
        side = str(run.footsteps["side"][j])
        p, v, a = ref.feet[side]
        assert abs(p[i, 2]) < 1e-12 and np.abs(v[i]).max() < 1e-9
        assert p[i, :2] == pytest.approx([run.footsteps["x"][j], run.footsteps["y"][j]])
        assert np.all(p[i - r : i, 2] >= -1e-12)  # (lifted before it)
    # the swing durations the plans gave differ from the gait's, and the lift follows them
    durations = loop.swing_duration[loop.swing]
    assert set(np.round(durations, 6)) > {sc.params.gait.single_support}
    d, sw = loop.swing_duration, loop.swing
    assert np.any((np.diff(d, axis=0) != 0) & sw[1:] & sw[:-1])  # changed in the air
    z = np.concatenate([ref.feet[s][0][:, 2] for s in FEET])
    assert z.max() <= 1.2 * 0.05 and np.all(z >= -1e-9)


def test_the_point_mass_biped_walks_adapted_timing():
    """The MuJoCo replay planned in the loop: the bundled 36 N s push is lost with fixed
    timing and survived with adaptive timing, without a fall, planned as the LIPM plans it
    (the push ends at its time: measured at the sample the LIPM's loop applies it; it was
    measured a sample late, and the test pushed 54 N s)."""
    pytest.importorskip("mujoco")
    from slipwalk.physics.replay import replay

    sc = load(GRIPPY)
    fixed, adaptive = replay(_timed(sc, "fixed")), replay(sc)
    assert not fixed.fell and not adaptive.fell
    assert fixed.run["degraded"].sum() > 10 and adaptive.run["degraded"].sum() == 0
    lipm = simulate(_timed(sc, "fixed"))
    assert np.array_equal(fixed.run["degraded"], lipm["degraded"])
    steps = np.diff(adaptive.run.footsteps["t_land"])
    assert not np.allclose(steps, sc.params.gait.step_duration)  # the timing did adapt
    assert np.nanmax(adaptive.com_error) < 0.05


def test_the_torque_controller_reads_each_swing_its_own_duration():
    """The torque controller's references (issue 17's wbc) measure a swing's progress
    against that swing's planned duration: with adaptive timing (push-timing-ice: a 0.7 s
    then a 0.3 s step) a swing is half done halfway through it, not at the gait's single
    support."""
    pytest.importorskip("mujoco")
    from slipwalk.physics.humanoid.wbc.reference import PatternReferences
    from slipwalk.physics.loop import Pattern

    sc = load(ICE)
    pattern = Pattern.of(simulate(sc), 1000.0, None, 60.0, 0.01)  # the run, replayed
    durations, g = pattern.swing_duration, sc.params.gait
    mu = {s: np.zeros(pattern.ref.n) for s in ("right", "left")}
    refs = PatternReferences(
        pattern.ref, pattern.swing, pattern.since, pattern.share, g.single_support,
        g.double_support, mu, durations,
    )  # fmt: skip
    adapted = pattern.swing & (np.abs(durations - g.single_support) > 1e-9)
    assert {d < g.single_support for d in durations[adapted]} == {True, False}
    for i, k in np.argwhere(adapted)[::25]:
        side = ("right", "left")[k]
        want = min(pattern.since[i, k] / durations[i, k], 1.0)
        assert refs.at(int(i)).soles[side].swing_progress == pytest.approx(want)


def test_adapted_contact_windows_end_at_the_lift_off_as_walked(adapted):
    """A contact of adaptive timing ends when its foot lifts in the run (the next step's
    first single support, its double support shorter or none), not at the fixed timing's
    end: those windows held the next swing and the landing after it (stress-talos-1: the
    right sole's contact from 3.2 s ran to 4.25 s over a swing from 4.0 to 4.2 s, the
    landing's ratio its worst and the landing's slip counted twice)."""
    from slipwalk.physics.replay import contacts

    shortened = 0
    for run in adapted:
        T, K = run.scenario.params.gait.sample_time, run.n
        single = np.asarray(run["phase"]) == "SS"
        stance = np.asarray(run["side"]).astype(str)
        fixed = contacts(dataclasses.replace(run, scenario=_timed(run.scenario, "fixed")))
        for (index, side, t_on, t_off), (*_, t_fixed) in zip(contacts(run), fixed, strict=True):
            k_on, k_off = round(t_on / T), round(t_off / T)
            # on the floor throughout: never the swing foot of a single support
            assert not np.any(single[k_on:k_off] & (stance[k_on:k_off] != side)), index
            if k_off < K:  # and it lifts there
                assert single[k_off] and stance[k_off] != side, index
            shortened += t_off < t_fixed - 1e-9
    assert shortened > 0  # the pushed steps' windows end earlier than the fixed timing's
