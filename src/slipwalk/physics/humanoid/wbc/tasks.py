"""The controller's tasks, each a weighted least-squares term ``|| A x - b ||²_W`` over
the decision vector ``x = [f (3 per corner in contact); qdd (nv)]``, added as its
``(H, g)`` pair, ``H += A^T W A``, ``g -= A^T W b``, into the block of ``x`` it acts on:
the centroidal tasks act on the forces alone, the others on the accelerations alone,
so the QP's Hessian is block-diagonal and each block is summed in place.

The centroidal tasks are exact under the floating-base equality:
``m c'' = sum f + m g`` and ``L' = sum (p_k - c) x f_k`` (about the CoM), so neither
needs the CoM Jacobian's drift. The others are task-space accelerations,
``J qdd + Jdot qd = a_des``, with ``a_des`` a PD towards the reference plus its
feed-forward.
"""

from __future__ import annotations

import math

import numpy as np

_sum = np.add.reduce  # np.sum's reduction, without its wrapper (per tick, on a few corners)

# [r]x[a, b] = sum_c r_c SKEW[c, 3 a + b]: the cross product r x (.) as a matrix
SKEW = np.zeros((3, 9))
for _a, _b, _c, _sign in ((0, 1, 2, -1.0), (0, 2, 1, 1.0), (1, 0, 2, 1.0), (1, 2, 0, -1.0), (2, 0, 1, -1.0), (2, 1, 0, 1.0)):  # fmt: skip
    SKEW[_c, 3 * _a + _b] = _sign


def com_block(nf: int) -> np.ndarray:
    """(nf, nf) ``A^T A`` of the CoM rows ``A = [I I ... I]`` (constant per contact set)."""
    k = nf // 3
    return np.kron(np.ones((k, k)), np.eye(3))


def momentum_rows(lever: np.ndarray, mass: float, out: np.ndarray) -> np.ndarray:
    """(3, 3k) into ``out``: ``sum (p_k - c) x f_k / m`` as rows over the corner forces,
    ``lever`` (k, 3) [m] the corners from the CoM."""
    k = len(lever)
    skew = (lever / mass) @ SKEW  # (k, 9): each corner's [r_k / m]x, row by row
    out.reshape(3, k, 3)[...] = skew.reshape(k, 3, 3).transpose(1, 0, 2)
    return out


def add_rows(
    H: np.ndarray, g: np.ndarray, A: np.ndarray, b: np.ndarray, weight: np.ndarray
) -> None:
    """A general term: rows ``A`` (k, n) of target ``b`` (k,), weights (k,)."""
    WA = A * weight[:, None]
    H += A.T @ WA
    g -= WA.T @ b


def add_force_alignment(
    blocks: np.ndarray, direction: tuple[float, float, float], along: float, across: float,
    block: np.ndarray,
) -> None:  # fmt: skip
    """Every corner force towards the direction (3,) of the desired total force:
    ``sum_k f_k' (along d d' + across (I - d d')) f_k``, added to ``blocks`` (k, 3, 3), the
    3 x 3 diagonal blocks of the forces' Hessian (a strided view). With ``across`` above
    ``along`` the corners share the total force's ratio ``|f_t| / f_z`` instead of
    sharing its tangential part equally (which would load a lightly pressed corner to
    its cone first). ``block``: (3, 3) scratch, the caller's."""
    x, y, z = direction
    norm = math.sqrt(x * x + y * y + z * z)
    x, y, z = x / norm, y / norm, z / norm
    c = along - across
    # filled entry by entry: numpy would convert nested tuples slowly
    block[0, 0], block[0, 1], block[0, 2] = across + c * (x * x), c * (x * y), c * (x * z)
    block[1, 0], block[1, 1], block[1, 2] = c * (y * x), across + c * (y * y), c * (y * z)
    block[2, 0], block[2, 1], block[2, 2] = c * (z * x), c * (z * y), across + c * (z * z)
    blocks += block


def force_shares(
    points: np.ndarray,
    caps: np.ndarray,
    zmp: np.ndarray,
    total: float,
    low: float | np.ndarray,
    out: np.ndarray,
) -> np.ndarray:
    """(k,) [N] into ``out``: corner forces that put the CoP at ``zmp`` (2,) [m]: the
    least ``sum f_k² / cap_k`` with ``sum f_k = total`` [N] and ``sum f_k p_k = total zmp``,
    ``points`` (k, 3) [m] the corners, ``caps`` (k,) [N] their largest forces (a corner's
    share scales with its cap: a lifting sole's falls with it), each then clipped into
    ``[low, cap_k]`` (a ZMP beyond the corners: the nearest the corners give)."""
    # f_k = cap_k (l0 + l1 x_k + l2 y_k), x, y about the ZMP: the normal equations of the
    # two constraints, M l = (total, 0, 0), M symmetric, solved by its cofactors (floats);
    # ufuncs into the temporaries: this runs at every control tick
    x, y = points[:, 0] - zmp[0], points[:, 1] - zmp[1]
    c = caps
    cx, cy = c * x, c * y
    a00, a01, a02 = float(_sum(c)), float(_sum(cx)), float(_sum(cy))
    a11, a12, a22 = float(cx @ x), float(cx @ y), float(cy @ y)
    c0, c1, c2 = a11 * a22 - a12 * a12, a02 * a12 - a01 * a22, a01 * a12 - a11 * a02
    det = a00 * c0 + a01 * c1 + a02 * c2
    if det > 1e-12 * a00 * max(a11 * a22, 1e-300):  # det <= a00 a11 a22 (Hadamard)
        k = total / det
        np.multiply(cx, k * c1, out=out)
        out += np.multiply(cy, k * c2, out=cy)
        out += np.multiply(c, k * c0, out=cx)
    else:  # the corners in a line (or none with a cap): equal shares
        np.multiply(c, total / max(a00, 1e-12), out=out)
    # np.clip's own min(max(f, low), cap), without its dispatch
    np.maximum(out, np.minimum(low, c, out=x), out=out)
    np.minimum(out, c, out=out)
    return out


def add_posture(
    Hq: np.ndarray, gq: np.ndarray, acceleration: np.ndarray, weight: float,
    diagonal: np.ndarray | None = None,
) -> None:  # fmt: skip
    """Every hinge's acceleration ``qdd_j = a_j`` (nu,) [rad/s²] (the last nu of qdd);
    ``diagonal``: Hq's diagonal as a view, if the caller keeps one."""
    nu = len(acceleration)
    d = np.einsum("ii->i", Hq) if diagonal is None else diagonal
    d[-nu:] += weight
    gq[-nu:] -= weight * acceleration


def rotation_error(R_des: np.ndarray, R: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
    """(3,) [rad] the rotation vector taking ``R`` (3, 3) to ``R_des`` (world axes)."""
    E = R_des @ R.T
    x, y, z = 0.5 * (E[2, 1] - E[1, 2]), 0.5 * (E[0, 2] - E[2, 0]), 0.5 * (E[1, 0] - E[0, 1])
    s = math.sqrt(x * x + y * y + z * z)  # sin of the angle
    c = 0.5 * (E[0, 0] + E[1, 1] + E[2, 2] - 1.0)  # its cos
    out = np.empty(3) if out is None else out
    if c < 0.0:
        # beyond 90 degrees the skew part (sin) vanishes towards 180: the axis n comes from
        # the symmetric part, (E + E') / 2 - c I = (1 - c) n n', its sign from the skew part
        B = 0.5 * (E + E.T) - c * np.eye(3)
        j = int(np.argmax(np.diag(B)))
        n = B[j] / math.sqrt(B[j, j])
        n /= math.sqrt(float(n @ n))
        if n[0] * x + n[1] * y + n[2] * z < 0.0:
            n = -n
        np.multiply(n, math.atan2(s, c), out=out)
        return out
    k = math.atan2(s, c) / s if s > 1e-9 else 1.0
    out[0], out[1], out[2] = k * x, k * y, k * z
    return out


def yaw_error(yaw: float, R: np.ndarray, out: np.ndarray) -> np.ndarray:
    """(3,) [rad] into ``out``: ``rotation_error(yaw_matrix(yaw), R)``, the rotation vector
    taking ``R`` (3, 3) to the heading ``yaw`` [rad] (upright), in floats: one tick asks
    for several."""
    c, s = math.cos(yaw), math.sin(yaw)
    (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = R.tolist()
    # E = Rz(yaw) R': E[0] = c R[:, 0] - s R[:, 1], E[1] = s R[:, 0] + c R[:, 1], E[2] = R[:, 2]
    x = 0.5 * (r12 - (s * r20 + c * r21))
    y = 0.5 * ((c * r20 - s * r21) - r02)
    z = 0.5 * ((s * r00 + c * r01) - (c * r10 - s * r11))
    cos = 0.5 * ((c * r00 - s * r01) + (s * r10 + c * r11) + r22 - 1.0)
    if cos < 0.0:  # beyond 90 degrees: the general case
        return rotation_error(yaw_matrix(yaw), R, out)
    sin = math.sqrt(x * x + y * y + z * z)
    k = math.atan2(sin, cos) / sin if sin > 1e-9 else 1.0
    out[0], out[1], out[2] = k * x, k * y, k * z
    return out


def yaw_of(R: np.ndarray) -> float:
    """[rad] the heading of the rotation ``R`` (3, 3): where it turns the x axis."""
    return math.atan2(R[1, 0], R[0, 0])


def yaw_matrix(yaw: float, out: np.ndarray | None = None) -> np.ndarray:
    """(3, 3) the rotation by ``yaw`` [rad] about the vertical."""
    c, s = math.cos(yaw), math.sin(yaw)
    out = np.zeros((3, 3)) if out is None else out
    out[0, 0], out[0, 1], out[1, 0], out[1, 1], out[2, 2] = c, -s, s, c, 1.0
    return out


__all__ = [
    "yaw_of",
    "add_force_alignment",
    "force_shares",
    "add_posture",
    "add_rows",
    "com_block",
    "momentum_rows",
    "rotation_error",
    "yaw_error",
    "yaw_matrix",
    "SKEW",
]
