"""Friction estimation on synthetic contact data (issue 18): the estimator's bounds, its
slip detection rule, the friction map, and what the MPC is given."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from slipwalk.errors import ParameterError
from slipwalk.estimation import (
    EstimatorParams,
    FrictionEstimator,
    FrictionMap,
    SoleReading,
    coulomb,
)
from slipwalk.params import GRAVITY

HALF = np.array([0.1, 0.05])  # [m] the paper's sole
MASS = 60.0  # [kg]
W = MASS * GRAVITY


def _still(force, position):
    return SoleReading(np.asarray(force, float), np.zeros(2), np.asarray(position, float))


def test_a_sole_that_held_proves_mu_at_least_its_ratio():
    est = FrictionEstimator(EstimatorParams(), HALF, MASS)
    for i in range(5):  # hold_ticks readings in a row, still
        est.observe(i * 1e-3, {"r": _still([0.3 * W, 0.0, W], [0.0, 0.0])})
    lower, upper = est.bounds(np.array([0.0, 0.0]))
    assert lower == pytest.approx(0.3) and upper == math.inf
    assert not est.slips


def test_fewer_still_readings_than_hold_ticks_prove_nothing():
    est = FrictionEstimator(EstimatorParams(hold_ticks=5), HALF, MASS)
    for i in range(4):
        est.observe(i * 1e-3, {"r": _still([0.3 * W, 0.0, W], [0.0, 0.0])})
    assert est.bounds(np.array([0.0, 0.0])) == (0.0, math.inf)


def test_a_slip_is_detected_after_slip_ticks_fast_readings_and_bounds_mu():
    p = EstimatorParams(slip_speed=0.01, slip_ticks=3)
    est = FrictionEstimator(p, HALF, MASS)
    sliding = SoleReading(np.array([0.25 * W, 0.0, W]), np.array([-0.02, 0.0]), np.zeros(2))
    assert est.observe(0.000, {"r": sliding}) == []
    assert est.observe(0.001, {"r": sliding}) == []
    (slip,) = est.observe(0.002, {"r": sliding})
    assert slip.t_start == 0.0 and slip.t == 0.002 and slip.ratio == pytest.approx(0.25)
    assert est.bounds(np.zeros(2))[1] == pytest.approx(0.25)
    # the MPC is given (1 - margin) of it, here and (just after the slip) on cells nobody
    # walked on whose prior is higher
    assert est.value(np.zeros(2), 0.6) == pytest.approx((1 - p.margin) * 0.25)
    assert est.value(np.array([5.0, 0.0]), 0.6) == pytest.approx((1 - p.margin) * 0.25)
    assert est.value(np.array([5.0, 0.0]), 0.2) == 0.2  # never above the prior there


def test_a_chattering_slide_is_read_at_the_most_of_its_streak_and_raised_while_it_goes_on():
    # every reading of a sliding sole is at most the floor's mu (contact_motion); a push
    # makes the contact chatter (Talos campaign episode 23 of seed 20270101 read 0.134 to
    # 0.180 tick by tick on a 0.1807 floor), and the least of the streak told the MPC
    # 0.128, below what the push's recovery needed: the slide is read at the most
    p = EstimatorParams(slip_speed=0.01, slip_ticks=3, margin=0.05)
    est = FrictionEstimator(p, HALF, MASS)

    def sliding(ratio):
        return SoleReading(np.array([ratio * W, 0.0, W]), np.array([-0.02, 0.0]), np.zeros(2))

    assert est.observe(0.000, {"r": sliding(0.16)}) == []
    assert est.observe(0.001, {"r": sliding(0.18)}) == []
    (slip,) = est.observe(0.002, {"r": sliding(0.15)})
    assert slip.ratio == pytest.approx(0.18)
    assert est.bounds(np.zeros(2))[1] == pytest.approx(0.18)
    est.observe(0.003, {"r": sliding(0.13)})  # a weaker reading proves less: no change
    assert est.bounds(np.zeros(2))[1] == pytest.approx(0.18)
    est.observe(0.004, {"r": sliding(0.19)})  # a stronger one raises the slide
    assert est.last_slip.ratio == pytest.approx(0.19)
    assert est.bounds(np.zeros(2))[1] == pytest.approx(0.19)
    assert est.value(np.zeros(2), 0.36) == pytest.approx(0.95 * 0.19)
    assert est.value(np.array([5.0, 0.0]), 0.36) == pytest.approx(0.95 * 0.19)
    # a new slide after the sole stopped is read on its own: the cell keeps the least
    for i in range(5):
        est.observe(0.005 + i * 1e-3, {"r": _still([0.05 * W, 0.0, W], [0.0, 0.0])})
    for i in range(3):
        est.observe(0.010 + i * 1e-3, {"r": sliding(0.17)})
    assert est.last_slip.ratio == pytest.approx(0.17)
    assert est.bounds(np.zeros(2))[1] == pytest.approx(0.17)


def test_a_slide_onto_other_cells_carries_nothing_it_read_before_onto_them():
    # a sole sliding from a grippy floor onto ice reads less as its load moves there: the
    # most of its streak is the grippy floor's, and must not be written onto the ice
    p = EstimatorParams(slip_speed=0.01, slip_ticks=3, margin=0.05)
    est = FrictionEstimator(p, HALF, MASS)

    def sliding(ratio, x):
        return SoleReading(
            np.array([ratio * W, 0.0, W]), np.array([-0.02, 0.0]), np.array([x, 0.0])
        )

    for i in range(4):
        est.observe(i * 1e-3, {"r": sliding(0.5, 0.0)})
    assert est.bounds(np.zeros(2))[1] == pytest.approx(0.5)
    far = 10 * p.cell  # other cells, the same slide
    for i in range(3):
        est.observe(0.004 + i * 1e-3, {"r": sliding(0.07, far)})
    assert est.bounds(np.array([far, 0.0]))[1] == pytest.approx(0.07)
    assert est.bounds(np.zeros(2))[1] == pytest.approx(0.5)  # what it read there stays


def test_a_light_or_swinging_sole_proves_nothing():
    est = FrictionEstimator(EstimatorParams(min_load=0.05), HALF, MASS)
    light = SoleReading(np.array([0.04 * W, 0, 0.04 * W]), np.array([1.0, 0.0]), np.zeros(2))
    swing = SoleReading(np.array([0.5 * W, 0, W]), np.array([1.0, 0.0]), np.zeros(2), False)
    for i in range(10):
        assert est.observe(i * 1e-3, {"r": light, "l": swing}) == []
    assert not est.map.cells


def test_readings_between_stick_and_slip_speed_prove_nothing_before_creep_distance():
    # 8 readings after the first at 5 mm/s: 0.04 mm, below creep_distance (0.05 mm); what
    # a longer creep proves is tests/test_slip_detection.py's
    est = FrictionEstimator(EstimatorParams(stick_speed=0.002, slip_speed=0.01), HALF, MASS)
    creeping = SoleReading(np.array([0.3 * W, 0, W]), np.array([0.005, 0.0]), np.zeros(2))
    for i in range(9):
        assert est.observe(i * 1e-3, {"r": creeping}) == []
    assert not est.map.cells


def test_map_cells_under_a_sole():
    m = FrictionMap(0.1)
    # a 0.2 x 0.1 sole centred on a cell corner covers 2 x 1 cells... plus the cells it
    # only touches with positive area
    assert sorted(m.keys(np.array([0.0, 0.05]), HALF)) == [(-1, 0), (0, 0)]
    assert len(m.keys(np.array([0.03, 0.02]), HALF)) == 3 * 2


def test_a_slide_spares_cells_proven_grippier():
    m = FrictionMap(0.1, tolerance=0.02)
    half = np.array([0.05, 0.05])
    m.held(np.array([0.05, 0.05]), half, 0.5, 0.0)  # cell (0, 0) proven >= 0.5
    m.slid(np.array([0.1, 0.05]), half, 0.2, 1.0)  # over cells (0, 0) and (1, 0)
    assert m.cells[(0, 0)].lower == 0.5 and m.cells[(0, 0)].upper == math.inf
    assert m.cells[(1, 0)].upper == 0.2
    assert m.bounds(np.array([0.1, 0.05]), half)[1] == 0.2  # the sole's bound holds


def test_newest_evidence_wins_when_the_floor_changes():
    m = FrictionMap(0.1, tolerance=0.02)
    half = np.array([0.04, 0.04])
    c = np.array([0.05, 0.05])
    m.held(c, half, 0.5, 0.0)
    m.slid(c, half, 0.2, 1.0)  # the floor got slippery: the old lower bound goes
    assert (m.cells[(0, 0)].lower, m.cells[(0, 0)].upper) == (0.0, 0.2)
    m.held(c, half, 0.4, 2.0)  # and grippy again: the old slip goes
    assert (m.cells[(0, 0)].lower, m.cells[(0, 0)].upper) == (0.4, math.inf)
    m.held(c, half, 0.21, 3.0)  # within tolerance of nothing: no change of kind
    assert m.cells[(0, 0)].lower == 0.4


@st.composite
def floors(draw):
    """A floor of 6 x 3 cells of 0.1 m, each of its own friction, and contacts on it:
    (position, demanded force ratio, direction)."""
    mu = np.array(draw(st.lists(st.floats(0.1, 0.9), min_size=18, max_size=18))).reshape(6, 3)
    n = draw(st.integers(1, 15))
    contacts = [
        (
            (draw(st.floats(0.1, 0.5)), draw(st.floats(0.05, 0.25))),
            draw(st.floats(0.0, 1.0)),
            draw(st.floats(0.0, 2 * math.pi)),
        )
        for _ in range(n)
    ]
    return mu, contacts


def _true_mu(mu, centre, half, cell=0.1):
    """The lowest friction under a sole (the floor's rule: the minimum under it)."""
    m = FrictionMap(cell)
    return min(mu[i, j] for i, j in m.keys(np.asarray(centre), half))


@settings(max_examples=40, deadline=None, derandomize=True)
@given(floors())
def test_bounds_are_consistent_on_a_coulomb_floor(floor):
    """Never above a ratio that slid, never below one that held, and the lower bound never
    above the real friction (a static Coulomb floor: no contradicting evidence)."""
    mu, contacts = floor
    p = EstimatorParams(tolerance=0.0)
    est = FrictionEstimator(p, HALF / 2, MASS)
    half = HALF / 2
    held, slid = [], []
    t = 0.0
    for i, (centre, ratio, angle) in enumerate(contacts):
        c = np.array(centre)
        demand = W * np.array([ratio * math.cos(angle), ratio * math.sin(angle), 1.0])
        truth = _true_mu(mu, c, half)
        reading = coulomb(demand, truth, c, 2 * p.slip_speed)
        for _ in range(max(p.slip_ticks, p.hold_ticks)):
            t += 1e-3
            est.observe(t, {f"sole{i % 2}": reading})
        est.observe(t, {f"sole{i % 2}": SoleReading(demand, np.zeros(2), c, False)})  # lifts
        (slid if ratio > truth else held).append((c, reading.ratio))
    for c, r in held:
        assert est.bounds(c)[0] >= r - 1e-12
    for c, r in slid:
        assert est.bounds(c)[1] <= r + 1e-12
    for (i, j), cell in est.map.cells.items():
        assert cell.lower <= mu[i, j] + 1e-12
        assert cell.lower <= cell.upper


def test_a_floor_of_known_friction_is_recovered_within_20_percent_after_three_contacts():
    """A robot told mu = 0.6 walks onto a floor of 0.3: three contacts, each loading its
    sole up to a ratio of 0.35 and down, with 2 % force noise (seeded)."""
    rng = np.random.default_rng(18)
    p = EstimatorParams()
    est = FrictionEstimator(p, HALF, MASS)
    real, prior = 0.3, 0.6
    for contact in range(3):
        c = np.array([0.4 * contact, 0.1 * (-1) ** contact])
        for ratio in np.concatenate([np.linspace(0.0, 0.35, 300), np.linspace(0.35, 0.0, 200)]):
            demand = W * np.array([ratio, 0.0, 1.0]) * (1 + 0.02 * rng.standard_normal(3))
            est.observe(est.t + 1e-3, {"sole": coulomb(demand, real, c, 0.05)})
        est.observe(est.t + 1e-3, {"sole": SoleReading(np.zeros(3), np.zeros(2), c, False)})
    upper = est.bounds(np.array([0.8, 0.1]))[1]
    assert upper == pytest.approx(real, rel=0.2)
    # what the MPC is given, on the last foothold and on the floor ahead
    assert est.value(np.array([0.8, 0.1]), prior) == pytest.approx(real, rel=0.2)
    assert est.value(np.array([1.2, -0.1]), prior) == pytest.approx(real, rel=0.2)
    assert est.value(np.array([1.2, -0.1]), prior) <= real


def test_recovery_raises_unknown_cells_back_to_the_prior():
    est = FrictionEstimator(EstimatorParams(recovery=0.5, margin=0.0), HALF, MASS)
    sliding = SoleReading(np.array([0.2 * W, 0.0, W]), np.array([-0.05, 0.0]), np.zeros(2))
    for i in range(3):
        est.observe(i * 1e-3, {"r": sliding})
    t0 = est.last_slip.t
    far = np.array([3.0, 0.0])
    assert est.value(far, 0.6, t0) == pytest.approx(0.2)
    assert est.value(far, 0.6, t0 + 1.0) == pytest.approx(0.2 * math.exp(0.5))
    assert est.value(far, 0.6, t0 + 10.0) == 0.6
    assert est.value(np.zeros(2), 0.6, t0 + 10.0) == pytest.approx(0.2)  # it slid there


def test_uncertain_for_unsure_seconds_after_a_slip():
    est = FrictionEstimator(EstimatorParams(unsure=1.0), HALF, MASS)
    assert not est.uncertain(0.0)
    sliding = SoleReading(np.array([0.2 * W, 0.0, W]), np.array([-0.05, 0.0]), np.zeros(2))
    for i in range(3):
        est.observe(i * 1e-3, {"r": sliding})
    assert est.uncertain(0.5) and not est.uncertain(1.5)


@pytest.mark.parametrize(
    ("key", "value"),
    [
        ("cell", 0.0),
        ("slip_speed", -1.0),
        ("slip_ticks", 0),
        ("hold_ticks", 1.5),
        ("margin", 1.0),
        ("min_load", -0.1),
        ("stick_speed", 0.02),  # not below slip_speed
        ("recovery", float("inf")),
    ],
)
def test_estimator_params_are_validated(key, value):
    with pytest.raises(ParameterError, match=f"estimator.{key}"):
        EstimatorParams(**{key: value})
