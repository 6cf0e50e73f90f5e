"""Closed-form condensed matrices against repeated application of A, B (formulation.md)."""

import numpy as np
import pytest

from slipwalk.mpc.lipm import prediction, transition, zmp
from slipwalk.params import GRAVITY


@pytest.mark.parametrize("N,T,h", [(12, 0.1, 0.8), (7, 0.05, 1.0), (30, 0.02, 0.6)])
def test_condensed_matches_repeated_integration(N, T, h, rng):
    A, B = transition(T)
    P = prediction(N, T, h)
    for _ in range(5):
        s0 = rng.normal(size=3)
        J = rng.normal(size=N)
        s = s0.copy()
        rows = []
        for j in J:
            s = A @ s + B * j
            rows.append(s.copy())
        S = np.array(rows)
        np.testing.assert_allclose(P.ps @ s0 + P.pu @ J, S[:, 0], atol=1e-12)
        np.testing.assert_allclose(P.vs @ s0 + P.vu @ J, S[:, 1], atol=1e-12)
        np.testing.assert_allclose(P.as_ @ s0 + P.au @ J, S[:, 2], atol=1e-12)
        np.testing.assert_allclose(P.zs @ s0 + P.zu @ J, zmp(S, h), atol=1e-12)


def test_rcof_rows_are_acceleration_rows():
    # formulation.md: Ppu - Pzu = (h/g) Pau and Pps - Pzs = (h/g)[0,0,1]
    P = prediction(12, 0.1, 0.8)
    np.testing.assert_allclose(P.pu - P.zu, 0.8 / GRAVITY * P.au, atol=1e-15)
    np.testing.assert_allclose(P.ps - P.zs, 0.8 / GRAVITY * P.as_, atol=1e-15)


def test_transition_is_exact_for_constant_jerk():
    T, j = 0.3, 2.0
    A, B = transition(T)
    s = A @ np.array([1.0, 0.5, -0.2]) + B * j
    expected = [
        1 + 0.5 * T - 0.2 * T**2 / 2 + j * T**3 / 6,
        0.5 - 0.2 * T + j * T**2 / 2,
        -0.2 + j * T,
    ]
    np.testing.assert_allclose(s, expected, atol=1e-15)
