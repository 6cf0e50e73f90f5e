"""The Linear Inverted Pendulum with piecewise-constant jerk, per horizontal axis.

State ``s = (c, c', c'')`` [m, m/s, m/s^2], input the jerk ``j`` [m/s^3] held over a
sample of length ``T``; ZMP ``z = c - (h/g) c''``; required friction ``c''/g``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..params import GRAVITY, check_positive


def transition(T: float) -> tuple[np.ndarray, np.ndarray]:
    """Exact discrete step ``s+ = A s + B j`` of one axis over a sample of ``T`` [s].

    ``s = (c, c', c'')`` is the CoM's state on that axis at the start of the sample [m,
    m/s, m/s^2], ``j`` the jerk [m/s^3] held over it, ``s+`` the state at its end.

    Returns:
        ``(A, B)``: A (3, 3), B (3,).

    Raises:
        ParameterError: ``T`` is not a finite number > 0.
    """
    T = check_positive("T", T)
    A = np.array([[1.0, T, T * T / 2], [0.0, 1.0, T], [0.0, 0.0, 1.0]])
    B = np.array([T**3 / 6, T * T / 2, T])
    return A, B


def integrate(s: np.ndarray, jerk, dt) -> np.ndarray:
    """State after holding ``jerk`` for ``dt`` [s] from ``s`` (..., 3); ``jerk`` and ``dt``
    broadcast against ``s[..., 0]`` (a negative ``dt`` integrates back)."""
    c, v, a = s[..., 0], s[..., 1], s[..., 2]
    return np.stack(
        [
            c + v * dt + a * dt**2 / 2 + jerk * dt**3 / 6,
            v + a * dt + jerk * dt**2 / 2,
            a + jerk * dt,
        ],
        axis=-1,
    )


def zmp(s: np.ndarray, h: float) -> np.ndarray:
    """ZMP ``c - (h/g) c''`` of states s (..., 3) [m]."""
    return s[..., 0] - (h / GRAVITY) * s[..., 2]


@dataclass(frozen=True)
class Prediction:
    """Condensed prediction over N samples; row i is the state at the END of sample i.

    ``C = ps @ s + pu @ J`` and likewise for velocity (v), acceleration (a), ZMP (z).
    ``*s`` arrays are (N, 3), ``*u`` arrays are (N, N), lower triangular.
    """

    ps: np.ndarray
    pu: np.ndarray
    vs: np.ndarray
    vu: np.ndarray
    as_: np.ndarray
    au: np.ndarray
    zs: np.ndarray
    zu: np.ndarray


def prediction(N: int, T: float, h: float) -> Prediction:
    """Closed-form condensed matrices (formulation.md); tests check them against A, B."""
    i = np.arange(1, N + 1, dtype=float)
    d = i[:, None] - i[None, :]  # d = i - j
    lower = d >= 0
    ps = np.column_stack([np.ones(N), i * T, (i * T) ** 2 / 2])
    pu = np.where(lower, (1 + 3 * d + 3 * d * d) * T**3 / 6, 0.0)
    vs = np.column_stack([np.zeros(N), np.ones(N), i * T])
    vu = np.where(lower, (1 + 2 * d) * T * T / 2, 0.0)
    as_ = np.column_stack([np.zeros(N), np.zeros(N), np.ones(N)])
    au = np.where(lower, T, 0.0)
    k = h / GRAVITY
    zs = ps - k * as_
    zu = pu - k * au
    arrays = (ps, pu, vs, vu, as_, au, zs, zu)
    for a in arrays:
        a.setflags(write=False)
    return Prediction(*arrays)
