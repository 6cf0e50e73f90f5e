"""Slip detection that neither misses creep nor cries wolf (issue 24, item 5).

The rule judges the sole's contact, not its centre: a sole turning about the corner it
stands on does not slide, one twisting on its edge slides at the floor's friction (which it
carries mostly as a moment, its force ratio far below), and a contact that creeps below the
speed of a slide has slipped once it has crept ``creep_distance``. Unit tests on synthetic
Coulomb soles, then short humanoid walks named after the causes the campaign found.
"""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from slipwalk.errors import ParameterError, ScenarioError
from slipwalk.estimation import EstimatorParams, FrictionEstimator, SoleReading, contact_motion
from slipwalk.params import GRAVITY
from slipwalk.scenario import parse

HALF = np.array([0.1, 0.05])  # [m]
MASS = 60.0  # [kg]
W = MASS * GRAVITY
SIGNS = np.array([[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]])


def corners(centre: np.ndarray, yaw: float) -> np.ndarray:
    """(4, 2) [m] the sole's corners, in the order of `SIGNS`."""
    c, s = math.cos(yaw), math.sin(yaw)
    local = SIGNS * HALF
    return centre + local @ np.array([[c, s], [-s, c]])


def coulomb_sole(mu, loads, velocity, spin, centre=(0.0, 0.0), yaw=0.0) -> SoleReading:
    """A rigid sole resting on its corners with ``loads`` (4,) [N], moving at ``velocity``
    (2,) [m/s] (its centre) and ``spin`` [rad/s]: each moving corner carries ``mu`` times
    its load against its motion; the reading a force-torque sensor and the kinematics give."""
    centre, velocity = np.asarray(centre, float), np.asarray(velocity, float)
    loads = np.asarray(loads, float)
    pts = corners(centre, yaw)
    cop = loads @ pts / loads.sum()
    force, moment = np.array([0.0, 0.0, loads.sum()]), 0.0
    for p, fn in zip(pts, loads, strict=True):
        d = p - centre
        v = velocity + spin * np.array([-d[1], d[0]])
        if fn > 0 and np.hypot(*v) > 0:
            f = -mu * fn * v / np.hypot(*v)
            force[:2] += f
            moment += (p - cop)[0] * f[1] - (p - cop)[1] * f[0]
    return SoleReading(force, velocity, centre, spin=spin, cop=cop, moment=moment, yaw=yaw)


def test_a_sole_turning_about_the_corner_it_stands_on_does_not_slide():
    # the whole load on the front-left corner, the sole turning about it at 0.3 rad/s: its
    # centre moves at 34 mm/s (the old rule, on the centre's speed, read a slide), the
    # corner that carries the load stands still
    corner = corners(np.zeros(2), 0.0)[2]
    spin = 0.3
    v_centre = spin * np.array([corner[1], -corner[0]])  # spin z x (centre - corner)
    reading = SoleReading(
        np.array([0.05 * W, 0.0, W]), v_centre, np.zeros(2), spin=spin, cop=corner
    )
    assert reading.speed > 0.03
    speed, _ = contact_motion(reading, HALF)
    assert speed == pytest.approx(0.0, abs=1e-12)
    est = FrictionEstimator(EstimatorParams(corner=0.0), HALF, MASS)
    for i in range(30):
        assert est.observe(i * 1e-3, {"r": reading}) == []
    assert est.bounds(np.zeros(2)) == (pytest.approx(0.05), math.inf)  # it held 0.05
    # by default a sole standing on a corner is not read at all (estimator.corner)
    est = FrictionEstimator(EstimatorParams(), HALF, MASS)
    for i in range(30):
        assert est.observe(i * 1e-3, {"r": reading}) == []
    assert est.bounds(np.zeros(2)) == (0.0, math.inf)


def test_a_sole_standing_on_a_corner_proves_nothing():
    # campaign episode talos-44 (seed 20261224) on a 0.60 floor: the whole load (532 N) on
    # the sole's back-right corner, that corner moving at 10.9 mm/s at a force ratio of
    # 0.124 (MuJoCo's soft contact loaded on one point creeps at a fraction of mu; the
    # sole pivots about it); read, it was a slide at 0.124 and the MPC planned on 0.118
    # of a 0.60 floor. A corner's reading is not used; a point 2 mm inside still is.
    corner = corners(np.zeros(2), 0.3)[0]
    for cop, slides in ((corner, False), (corner * (1 - 0.002 / np.hypot(*HALF)), True)):
        reading = SoleReading(
            np.array([0.1 * 532, 0.07 * 532, 532.0]),
            np.array([0.0, 0.0109]),
            np.zeros(2),
            cop=cop,
            yaw=0.3,
        )
        est = FrictionEstimator(EstimatorParams(), HALF, MASS)
        slips = [s for i in range(5) for s in est.observe(i * 1e-3, {"r": reading})]
        assert bool(slips) == slides
        assert est.bounds(np.zeros(2))[1] == (pytest.approx(reading.ratio) if slides else math.inf)


def test_a_sole_pivoting_on_its_inner_edge_reads_the_floors_mu_not_its_force_ratio():
    # the G1 on 0.08 (issue 24, measured in MuJoCo): rolled onto its inner edge, the sole
    # turns about the heel corner of that edge (3/4 of the load, still) while the toe
    # corner (1/4) slides at mu; the centre moved at 12 mm/s and the force ratio, a quarter
    # of mu, was taken for the floor's friction
    mu = 0.08
    loads = np.array([0.75, 0.25, 0.0, 0.0]) * W  # heel and toe of the edge y = -HALF[1]
    heel = corners(np.zeros(2), 0.0)[0]
    spin = -0.12  # [rad/s]
    v_centre = spin * np.array([heel[1], -heel[0]])  # spin z x (centre - heel)
    reading = coulomb_sole(mu, loads, v_centre, spin)
    assert reading.ratio == pytest.approx(0.25 * mu)
    assert reading.speed > 0.01  # the old rule's slide
    speed, friction = contact_motion(reading, HALF)
    assert friction == pytest.approx(mu, rel=1e-9)
    toe_speed = abs(spin) * 2 * HALF[0]
    assert speed == pytest.approx(0.25 * toe_speed)  # the load that slides, how fast
    p = EstimatorParams()
    est = FrictionEstimator(p, HALF, MASS)
    slips = [s for i in range(12) for s in est.observe(i * 1e-3, {"r": reading})]
    assert [s.kind for s in slips] == ["creep"]  # 6 mm/s, below a slide: 0.05 mm in 9 ms
    assert slips[0].ratio == pytest.approx(mu, rel=1e-9)
    assert est.value(np.zeros(2), 0.56) == pytest.approx((1 - p.margin) * mu)


@settings(max_examples=200, deadline=None)
@given(
    mu=st.floats(0.05, 1.0),
    loads=st.lists(st.floats(0.0, 1.0), min_size=4, max_size=4).filter(lambda x: sum(x) > 0.1),
    vx=st.floats(-0.2, 0.2),
    vy=st.floats(-0.2, 0.2),
    spin=st.floats(-2.0, 2.0).filter(lambda s: abs(s) > 1e-3),
    yaw=st.floats(-math.pi, math.pi),
)
def test_the_friction_read_lies_between_the_force_ratio_and_the_dissipation_bound(
    mu, loads, vx, vy, spin, yaw
):
    # whatever the pressure under a sliding Coulomb sole: r <= mu <= D / (f_z |v_cop|),
    # and the corner model reads a value in that bracket, never above mu (it reads with
    # the corners' share of the CoP that moves fastest)
    reading = coulomb_sole(mu, np.array(loads) * W, [vx, vy], spin, (0.3, -0.2), yaw)
    v_cop = reading.velocity_at(reading.cop)
    if np.hypot(*v_cop) < 1e-6:
        return
    f = reading.force
    dissipated = -(f[0] * v_cop[0] + f[1] * v_cop[1] + reading.moment * spin)
    upper = dissipated / (f[2] * np.hypot(*v_cop))
    _, friction = contact_motion(reading, HALF)
    assert reading.ratio <= mu * (1 + 1e-9)
    assert mu <= upper * (1 + 1e-9)
    assert reading.ratio - 1e-12 <= friction <= upper * (1 + 1e-9)
    assert friction <= mu * (1 + 1e-9)


@settings(max_examples=200, deadline=None)
@given(
    mu=st.floats(0.05, 1.0),
    u=st.tuples(st.floats(0.0, 1.0), st.floats(0.0, 1.0)),
    vx=st.floats(-0.2, 0.2),
    vy=st.floats(-0.2, 0.2),
    spin=st.floats(-2.0, 2.0).filter(lambda s: abs(s) > 1e-3),
    yaw=st.floats(-math.pi, math.pi),
)
def test_the_friction_read_is_exact_when_the_corners_carry_the_fastest_share(
    mu, u, vx, vy, spin, yaw
):
    # four corners carry a CoP in a one-parameter family of shares (the bilinear weights
    # plus t (1, -1, 1, -1)); the load spread as the one whose corners move fastest (what
    # the model reads with): the friction read is the floor's mu, in translation, twist,
    # or both. G1 on 0.08 stood on three corners (issue 24), which the bilinear shares
    # took for four: it read 0.0844.
    a, b = u
    bilinear = np.array([(1 - a) * (1 - b), a * (1 - b), a * b, (1 - a) * b])
    c, s = np.cos(yaw), np.sin(yaw)
    speeds = [
        np.hypot(
            vx - spin * (s * sx * HALF[0] + c * sy * HALF[1]),
            vy + spin * (c * sx * HALF[0] - s * sy * HALF[1]),
        )
        for sx, sy in SIGNS
    ]
    n = np.array([1.0, -1.0, 1.0, -1.0])
    t = min(bilinear[1], bilinear[3]) if n @ speeds > 0 else -min(bilinear[0], bilinear[2])
    loads = (bilinear + t * n) * W
    reading = coulomb_sole(mu, loads, [vx, vy], spin, (0.3, -0.2), yaw)
    speed, friction = contact_motion(reading, HALF)
    if speed < 1e-6:
        return
    assert friction == pytest.approx(mu, rel=1e-6)


def _creeping(v=0.005, ratio=0.089, contact=True):
    return SoleReading(
        np.array([ratio * W, 0.0, W]), np.array([-v, 0.0]), np.zeros(2), contact=contact
    )


def test_a_creep_below_the_speed_rule_is_detected_once_it_has_crept_creep_distance():
    # Talos on an unannounced 0.1 floor creeps at 2-5 mm/s, below slip_speed (issue 24:
    # nothing was detected for 3.7 s); 0.1 mm at 5 mm/s is 20 readings after the first
    p = EstimatorParams(creep_distance=1e-4)
    est = FrictionEstimator(p, HALF, MASS)
    found = [est.observe(i * 1e-3, {"r": _creeping()}) for i in range(22)]
    assert [i for i, f in enumerate(found) if f] == [20]
    (slip,) = found[20]
    assert slip.kind == "creep" and slip.t_start == pytest.approx(1e-3)
    assert slip.ratio == pytest.approx(0.089)
    assert est.bounds(np.zeros(2))[1] == pytest.approx(0.089)
    assert est.value(np.zeros(2), 0.56) == pytest.approx((1 - p.margin) * 0.089)


def test_the_creep_path_adds_up_over_a_contact_and_restarts_with_the_next():
    p = EstimatorParams(creep_distance=1e-4)
    est = FrictionEstimator(p, HALF, MASS)
    t = 0.0
    for reading, n in ((_creeping(), 15), (_creeping(v=0.0), 50), (_creeping(), 5)):
        for _ in range(n):
            t += 1e-3
            assert est.observe(t, {"r": reading}) == []
    (slip,) = est.observe(t + 1e-3, {"r": _creeping()})  # 20 creeping readings in all
    assert slip.kind == "creep"
    est = FrictionEstimator(p, HALF, MASS)
    for reading, n in ((_creeping(), 15), (_creeping(contact=False), 1), (_creeping(), 15)):
        for _ in range(n):
            t += 1e-3
            assert est.observe(t, {"r": reading}) == []


def test_fast_blips_and_still_readings_add_nothing_to_the_creep_path():
    # a touch-down's tick or two above slip_speed is neither a slide nor a creep
    est = FrictionEstimator(EstimatorParams(creep_distance=1e-4), HALF, MASS)
    t = 0.0
    for _ in range(40):
        for reading in (_creeping(v=0.08), _creeping(v=0.08), _creeping(v=0.001)):
            t += 1e-3
            assert est.observe(t, {"r": reading}) == []


def test_a_slide_restarts_the_creep_path():
    p = EstimatorParams(creep_distance=1e-4)
    est = FrictionEstimator(p, HALF, MASS)
    t, slips = 0.0, []
    for reading, n in ((_creeping(), 15), (_creeping(v=0.02), p.slip_ticks), (_creeping(), 15)):
        for _ in range(n):
            t += 1e-3
            slips += est.observe(t, {"r": reading})
    assert [s.kind for s in slips] == ["slide"]


def test_creep_distance_is_validated_and_read_from_a_scenario():
    with pytest.raises(ParameterError, match="estimator.creep_distance"):
        EstimatorParams(creep_distance=0.0)
    data = {
        "duration": 1.0,
        "friction": {"schedule": [{"t": 0.0, "mu": 0.56}], "estimate": "online"},
        "command": [{"t": 0.0, "vx": 0.5}],
    }
    with pytest.raises(ScenarioError, match="estimator.creep_distance"):
        parse({**data, "estimator": {"creep_distance": -1.0}})
    s = parse({**data, "estimator": {"creep_distance": 3e-4}})
    assert s.estimation.params.creep_distance == 3e-4


# --- short walks (slipwalk[humanoid]) -------------------------------------------------

GAITS = {
    "g1": {
        "sample_time": 0.1, "single_support": 0.5, "double_support": 0.2, "horizon": 14,
        "footsteps": 2, "max_step_length": 0.25, "min_step_width": 0.16,
        "max_step_width": 0.30, "double_support_zmp": "midpoint",
    },
    "talos": {
        "sample_time": 0.1, "single_support": 0.6, "double_support": 0.2, "horizon": 16,
        "footsteps": 2, "max_step_length": 0.35, "min_step_width": 0.17,
        "max_step_width": 0.30, "double_support_zmp": "midpoint",
    },
}  # fmt: skip


def unannounced_drop(robot: str, duration: float, t_drop: float, mu: float, vx: float):
    """g1-walk's or talos-unknown-ice's walk, told 0.56, the floor dropping to ``mu`` at
    ``t_drop`` [s] unannounced, its friction estimated on line."""
    return parse(
        {
            "name": f"{robot}-drop",
            "duration": duration,
            "robot": {"model": robot},
            "gait": dict(GAITS[robot]),
            "weights": {"beta": 1.0, "gamma": 100.0, "delta": 50.0},
            "friction": {
                "cone": "pyramid",
                "schedule": [{"t": 0.0, "mu": 0.56}],
                "ground": [{"t": 0.0, "mu": 0.56}, {"t": t_drop, "mu": mu}],
                "estimate": "online",
            },
            "command": [{"t": 0.0, "vx": vx}],
        }
    )


@pytest.fixture(scope="module")
def humanoid():
    pytest.importorskip("mujoco")
    pytest.importorskip("cmeel")
    from slipwalk.physics.humanoid import walk

    return walk


def test_g1_pivoting_on_its_inner_edge_on_unannounced_ice_is_read_at_the_floors_friction(humanoid):
    # issue 24: the G1's sole, pivoting on the heel of its inner edge, was read as a slide at its
    # force ratio (0.02 on a 0.08 floor): the plans degraded and it fell (3.4 s here)
    rep = humanoid(unannounced_drop("g1", 3.5, 2.0, 0.08, 0.25), progress=False)
    assert not rep.fell, rep.fall_reason
    slips = rep.estimate.estimator.slips
    assert slips
    for slip in slips:
        assert 0.9 * 0.08 <= slip.ratio <= 1.05 * 0.08, slip
    assert rep.summary()["total_slip"] < 0.5e-3


def test_talos_creeping_below_the_speed_rule_on_an_unannounced_drop_is_detected(humanoid):
    # issue 24: on 0.1 each contact crept at a few mm/s, under the 10 mm/s rule, and
    # nothing was detected until the next drop. Since the corner cones hold (apex at the
    # least normal force) and the corner forces spread about the desired ZMP
    # (force_target), Talos asks at most 0.057 there and creeps neither on 0.1 nor on 0.07;
    # on 0.065 it does, below the simulator's own slip rule (1 mm/s over 0.1 mm): the creep
    # rule finds it within 0.55 s of the drop and reads the floor from below, within 10 %
    rep = humanoid(unannounced_drop("talos", 3.6, 2.2, 0.065, 0.3), progress=False)
    assert not rep.fell, rep.fall_reason
    slips = rep.estimate.estimator.slips
    assert slips and slips[0].kind == "creep"
    assert 2.2 < slips[0].t < 2.75
    assert 0.9 * 0.065 <= slips[0].ratio <= 0.065
    assert rep.summary()["total_slip"] < 0.2e-3


def test_a_turning_walk_on_the_floor_it_was_told_detects_no_slip(humanoid):
    # the other side of the creep rule: a turning Talos creeps 0.01-0.015 mm per contact on
    # a floor it was told (talos-turn), a third of creep_distance, and never slides
    import dataclasses

    from slipwalk import load
    from slipwalk.estimation import Estimation

    s = load("talos-turn")
    s = dataclasses.replace(s, duration=4.4, estimation=Estimation(mode="online"))
    rep = humanoid(s, progress=False)
    assert not rep.fell, rep.fall_reason
    assert rep.estimate.estimator.slips == []


def test_a_corner_is_smaller_than_half_the_sole():
    # a user's G1 (sole 0.18 x 0.07 m) with estimator.corner = 1.0, within its range: every
    # CoP was "on a corner", no reading was used, an unannounced strip went unseen (239 mm
    # of slip, a fall at 3.7 s)
    base = {"name": "c", "duration": 1.0, "robot": {"model": "g1"},
            "friction": {"schedule": [{"t": 0.0, "mu": 0.5}], "estimate": "online"}}  # fmt: skip
    with pytest.raises(
        ScenarioError, match=r"estimator.corner = 0.035 .*below half the sole \(0.035 m\)"
    ):
        parse({**base, "estimator": {"corner": 0.035}})
    assert parse({**base, "estimator": {"corner": 0.01}}).estimation.params.corner == 0.01


def test_a_slip_detected_before_the_simulators_rule_saw_one_is_said_so(monkeypatch):
    """A fresh user's Talos on an unannounced strip: a sole landing half on it slid less
    than the simulator's rule counts (0.1 mm) and was caught at 2.417 s; the line read
    "first slip at 4.020 s ..., detected at 2.417 s" (a delay of -1.6 s)."""
    from types import SimpleNamespace

    import slipwalk.physics.estimate as estimate
    import slipwalk.physics.replay as replay
    from slipwalk.cli.validate import _estimate_line

    e = {
        "first_slip": 4.02, "detected": 2.417, "slip_before_detection": 1e-5,
        "slip_after_detection": 4.4e-4, "slips_detected": 2, "creeps_detected": 1,
        "final_mu_estimate": 0.057,
    }  # fmt: skip
    monkeypatch.setattr(estimate, "summary", lambda *a: e)
    monkeypatch.setattr(replay, "contacts", lambda run: [])
    rep = SimpleNamespace(estimate=None, run=None, summary=lambda: {"total_slip": 4.5e-4})
    line = _estimate_line(rep)
    assert "a slip detected at 2.417 s, before the simulator's first" in line
    assert "at 4.020 s: a shorter slide, caught" in line
    e["detected"] = 4.03
    assert "first slip at 4.020 s" in _estimate_line(rep)
