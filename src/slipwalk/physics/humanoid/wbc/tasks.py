"""The controller's tasks, each a least-squares term ``|| A x - b ||²`` over the decision
vector ``x = [f (3 per corner in contact); qdd (nv)]``, written in place into a block of
rows of ``A`` and ``b``; the assembler weights and sums them, ``H = A^T diag(w) A``,
``g = -A^T diag(w) b``.

The centroidal tasks act on the contact forces alone, which is exact under the
floating-base equality: ``m c'' = sum f + m g`` and ``L' = sum (p_k - c) x f_k``
(about the CoM), so neither needs the CoM Jacobian's drift. The others are task-space
accelerations, ``J qdd + Jdot qd = a_des``, with ``a_des`` a PD towards the reference
plus its feed-forward.
"""

from __future__ import annotations

import numpy as np

from ....params import GRAVITY


def com_rows(
    A: np.ndarray, b: np.ndarray, nf: int, mass: float, acceleration: np.ndarray
) -> None:
    """(3, n) rows: the CoM acceleration ``sum f / m - g = c''_des`` (3,) [m/s²]."""
    A[:] = 0.0
    for c in range(0, nf, 3):
        A[0, c] = A[1, c + 1] = A[2, c + 2] = 1.0 / mass
    b[:] = acceleration
    b[2] += GRAVITY


def momentum_rows(
    A: np.ndarray, b: np.ndarray, points: np.ndarray, com: np.ndarray, mass: float,
    rate: np.ndarray,
) -> None:  # fmt: skip
    """(3, n) rows: the rate of the angular momentum about the CoM,
    ``sum (p_k - c) x f_k / m = L'_des / m``; points (k, 3) [m] the corners in contact,
    rate (3,) [N m] the desired ``L'``."""
    A[:] = 0.0
    for k, p in enumerate(points):
        r = (p - com) / mass
        A[:, 3 * k : 3 * k + 3] = ((0.0, -r[2], r[1]), (r[2], 0.0, -r[0]), (-r[1], r[0], 0.0))
    b[:] = rate / mass


def rotation_error(R_des: np.ndarray, R: np.ndarray) -> np.ndarray:
    """(3,) [rad] the rotation vector taking ``R`` (3, 3) to ``R_des`` (world axes)."""
    E = R_des @ R.T
    v = 0.5 * np.array([E[2, 1] - E[1, 2], E[0, 2] - E[2, 0], E[1, 0] - E[0, 1]])
    s = np.linalg.norm(v)
    if s < 1e-9:
        return v
    angle = np.arctan2(s, 0.5 * (E[0, 0] + E[1, 1] + E[2, 2] - 1.0))
    return v * (angle / s)


def yaw_matrix(yaw: float) -> np.ndarray:
    """(3, 3) the rotation by ``yaw`` [rad] about the vertical."""
    c, s = np.cos(yaw), np.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def frame_rows(
    A: np.ndarray, b: np.ndarray, nf: int, J: np.ndarray, Jdot_qd: np.ndarray,
    acceleration: np.ndarray,
) -> None:  # fmt: skip
    """(k, n) rows: a frame's acceleration ``J qdd + Jdot qd = a_des``; J (k, nv),
    Jdot_qd and acceleration (k,)."""
    A[:, :nf] = 0.0
    A[:, nf:] = J
    np.subtract(acceleration, Jdot_qd, out=b)


def posture_rows(A: np.ndarray, b: np.ndarray, nf: int, acceleration: np.ndarray) -> None:
    """(nu, n) rows: every hinge's acceleration ``qdd_j = a_j`` (nu,) [rad/s²]."""
    A[:] = 0.0
    nu = len(acceleration)
    A[:, nf + 6 :][np.arange(nu), np.arange(nu)] = 1.0
    b[:] = acceleration


def pd(
    kp: float, kd: float, error: np.ndarray, velocity_error: np.ndarray, feedforward: np.ndarray
) -> np.ndarray:
    """``a = a_ff + kp e + kd e'``."""
    return feedforward + kp * error + kd * velocity_error


__all__ = [
    "com_rows",
    "frame_rows",
    "momentum_rows",
    "pd",
    "posture_rows",
    "rotation_error",
    "yaw_matrix",
]
