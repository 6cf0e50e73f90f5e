"""A humanoid's slip is counted at its sole's contact points: a sole rolling over an edge
does not slide, one spinning about its CoP does at its corners (issue 24: "a rolling sole
read as a slide"; campaign episode talos-78 counted 2.90 mm of its sole centre's path, of
which 1.19 mm slid)."""

import math

import numpy as np

from slipwalk.physics.humanoid.measure import contact_slip

HALF = np.array([0.1, 0.05])  # [m] half a sole
CORNERS = np.array([[sx * HALF[0], sy * HALF[1], 0.0] for sx in (1, -1) for sy in (1, -1)])


def _rot(axis: int, angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    i, j = [k for k in range(3) if k != axis]
    R = np.eye(3)
    R[i, i], R[i, j], R[j, i], R[j, j] = c, -s, s, c
    return R


def test_a_translating_sole_slides_by_its_move():
    p0, p = np.zeros(3), np.array([3e-4, -4e-4, 0.0])
    assert math.isclose(contact_slip(CORNERS + p, np.ones(4), p0, np.eye(3), p, np.eye(3)), 5e-4)


def test_a_sole_rolling_over_its_heel_edge_does_not_slide():
    # the heel edge (x = -0.1) on the floor carries the load; the sole pitches about it
    heel = CORNERS[CORNERS[:, 0] < 0]
    edge = np.array([-HALF[0], 0.0, 0.0])
    R = _rot(1, -0.02)  # toe up by 20 mrad
    p = edge + R @ -edge  # the centre rises and moves back about the edge
    assert np.hypot(*p[:2]) > 1e-6  # its centre's path would have been counted
    assert contact_slip(heel, np.ones(2), np.zeros(3), np.eye(3), p, R) < 1e-12


def test_a_sole_spinning_about_its_centre_slides_at_its_corners():
    # yaw by 1 mrad about the centre: the centre stands still, each corner moves r * angle
    R = _rot(2, 1e-3)
    slid = contact_slip(CORNERS @ R.T, np.ones(4), np.zeros(3), np.eye(3), np.zeros(3), R)
    assert math.isclose(slid, np.hypot(*HALF) * 2 * math.sin(5e-4), rel_tol=1e-9)


def test_the_points_count_by_their_load_and_an_unloaded_sole_slides_by_nothing():
    # the sole yaws 2 mrad about its right heel corner, which carries 3 of the 6 units
    pivot = np.array([-HALF[0], -HALF[1], 0.0])
    R = _rot(2, 2e-3)
    p = pivot + R @ -pivot
    points = pivot + (CORNERS - pivot) @ R.T
    load = np.array([1.0, 1.0, 1.0, 3.0])  # (+,+), (+,-), (-,+), (-,-): the pivot last
    moved = [2 * math.sin(1e-3) * np.hypot(*(c - pivot)[:2]) for c in CORNERS]
    expected = float(np.dot(load, moved) / load.sum())
    got = contact_slip(points, load, np.zeros(3), np.eye(3), p, R)
    assert math.isclose(got, expected, rel_tol=1e-9) and moved[3] == 0.0
    assert contact_slip(points, np.zeros(4), np.zeros(3), np.eye(3), p, R) == 0.0
