"""One tick's inverse-dynamics QP, assembled from the dynamics, the contacts and the
tasks (solving is the controller's, in one place).

Decision vector ``x = [f; qdd]``: ``f`` (12 per sole in contact: a force (3,) per corner,
world axes), ``qdd`` (nv,) the generalised accelerations. The torques are eliminated
through the actuated rows of the dynamics, ``tau = M_a qdd + h_a - (J_c^T W f)_a``.

    min_x  sum_k w_k || A_k x - b_k ||²  +  eps_f ||f||² + eps_a ||qdd||²
    s.t.   M_u qdd + h_u = (J_c^T W f)_u                     floating base (6 rows, =)
           J_s qdd + Jdot_s qd = -k_c v_s   per sole in contact        (6 rows, =)
           tau_min <= M_a qdd + h_a - (J_c^T W f)_a <= tau_max         (nu rows)
           n_j . f_tk <= mu' f_zk  for each corner k, side j           (facets rows)
           f_min <= f_zk <= cap                                        (simple bounds)

The sole-contact rows are 6 per sole (the site's acceleration), not 3 per corner: the
corners of one rigid sole would give 12 dependent equalities. With ``hard_contacts`` off
they are a task of weight ``contact`` instead.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..model import FEET
from .contact import cone_rows, wrench_map
from .tasks import com_rows, frame_rows, momentum_rows, posture_rows

INF = 1e30  # DAQP's infinity
EQUALITY = 5  # DAQP's sense of an equality row


@dataclass(eq=False)
class QP:
    """One tick's QP over ``x = [f (nf,); qdd (nv,)]``, n = nf + nv.

    Attributes:
        H: (n, n), g: (n,) the cost ``1/2 x'Hx + g'x``.
        A: (m, n) the rows; lb, ub: (nf + m,) bounds, the first nf on ``f`` itself.
        sense: (nf + m,) int32 DAQP's constraint types (5: equality).
        nf: force variables; contacts: the soles in contact, in the order of ``f``.
        points: (nf / 3, 3) [m] the corners in contact (world).
        offsets: (nf / 3, 3) [m] each corner from its sole site.
        JW: side -> (nv, 12) ``J^T W`` of each sole in contact.
        torque_rows: slice of ``A``'s torque rows; eq_rows: slice of its equalities.
    """

    H: np.ndarray
    g: np.ndarray
    A: np.ndarray
    lb: np.ndarray
    ub: np.ndarray
    sense: np.ndarray
    nf: int
    contacts: tuple[str, ...]
    points: np.ndarray
    offsets: np.ndarray
    JW: dict[str, np.ndarray]
    torque_rows: slice
    eq_rows: slice

    def torques(self, x: np.ndarray, dyn: Any) -> np.ndarray:
        """(nu,) [N m] the joint torques of a solution ``x``, in dof order."""
        qdd = x[self.nf :]
        tau = dyn.M[6:] @ qdd + dyn.h[6:]
        for j, s in enumerate(self.contacts):
            tau -= self.JW[s][6:] @ x[12 * j : 12 * j + 12]
        return tau


class QPBuilder:
    """Buffers for each contact set (both soles, one, none), reused tick after tick.

    Args:
        nv: generalised velocities; sole: (4, 3) [m] the corners in the sole's frame;
        facets: sides of each corner's friction polygon (normals ``normals`` (facets, 2));
        tau_limit: (nu,) [N m] in dof order.
    """

    def __init__(
        self, nv: int, sole: np.ndarray, normals: np.ndarray, tau_limit: np.ndarray
    ) -> None:
        self.nv, self.nu = nv, nv - 6
        self.sole, self.normals, self.tau_limit = sole, normals, tau_limit
        self._buffers: dict[tuple[str, ...], dict[str, Any]] = {}

    def _buffer(self, contacts: tuple[str, ...], hard: bool) -> dict[str, Any]:
        key = (*contacts, "hard" if hard else "soft")
        buf = self._buffers.get(key)
        if buf is not None:
            return buf
        nc, nv, nu = len(contacts), self.nv, self.nu
        nf = 12 * nc
        n = nf + nv
        swing = [s for s in FEET if s not in contacts]
        rows = (6 if nc else 0) + 6 * len(swing) + 6 + nu + (0 if hard else 6 * nc)
        nfac = len(self.normals)
        m_eq = 6 + (6 * nc if hard else 0)
        m = m_eq + nu + nfac * 4 * nc
        buf = {
            "T": np.zeros((rows, n)), "tb": np.zeros(rows), "w": np.zeros(rows),
            "A": np.zeros((m, n)), "lb": np.zeros(nf + m), "ub": np.zeros(nf + m),
            "sense": np.zeros(nf + m, dtype=np.int32),
            "points": np.zeros((4 * nc, 3)), "offsets": np.zeros((4 * nc, 3)),
            "W": {s: np.zeros((6, 12)) for s in contacts},
            "JW": {s: np.zeros((nv, 12)) for s in contacts},
            "swing": swing, "nf": nf, "m_eq": m_eq, "hard": hard,
        }  # fmt: skip
        buf["sense"][nf : nf + m_eq] = EQUALITY
        self._buffers[key] = buf
        return buf

    def build(
        self,
        dyn: Any,
        contacts: tuple[str, ...],
        cap: dict[str, float],
        f_min: float,
        mu: dict[str, float],
        targets: Any,
        weights: Any,
        hard: bool,
    ) -> QP:
        """The QP of this tick.

        dyn: the :class:`~.dynamics.Dynamics` (current); contacts: soles held on the
        floor; cap: side -> [N] largest normal force per corner; f_min: [N] the least;
        mu: side -> the cones' friction (margin included); targets: the desired
        accelerations (``com`` (3,), ``momentum_rate`` (3,), ``sole`` side -> (6,),
        ``pelvis``, ``torso`` (3,), ``posture`` (nu,), ``contact`` side -> (6,));
        weights: the :class:`~.controller.TorqueParams` (task weights).
        """
        buf = self._buffer(contacts, hard)
        nv, nu, nf = self.nv, self.nu, buf["nf"]
        T, tb, w = buf["T"], buf["tb"], buf["w"]
        points, offsets = buf["points"], buf["offsets"]
        for j, s in enumerate(contacts):
            R, p = dyn.sole_rot[s], dyn.sole_pos[s]
            off = offsets[4 * j : 4 * j + 4]
            np.dot(self.sole, R.T, out=off)
            np.add(off, p, out=points[4 * j : 4 * j + 4])
            wrench_map(off, buf["W"][s])
            np.dot(dyn.J[s].T, buf["W"][s], out=buf["JW"][s])
        r = 0
        if contacts:
            com_rows(T[0:3], tb[0:3], nf, dyn.mass, targets.com)
            w[0:3] = weights.com
            momentum_rows(T[3:6], tb[3:6], points, dyn.com, dyn.mass, targets.momentum_rate)
            w[3:6] = weights.momentum
            r = 6
        for s in buf["swing"]:
            frame_rows(T[r : r + 6], tb[r : r + 6], nf, dyn.J[s], dyn.Jdot_qd[s], targets.sole[s])
            w[r : r + 3] = weights.sole_position
            w[r + 3 : r + 6] = weights.sole_orientation
            r += 6
        for b in ("pelvis", "torso"):
            frame_rows(
                T[r : r + 3], tb[r : r + 3], nf, dyn.Jr[b], dyn.Jrdot_qd[b], getattr(targets, b)
            )
            w[r : r + 3] = getattr(weights, b)
            r += 3
        posture_rows(T[r : r + nu], tb[r : r + nu], nf, targets.posture)
        w[r : r + nu] = weights.posture
        r += nu
        if not hard:
            for s in contacts:
                frame_rows(
                    T[r : r + 6], tb[r : r + 6], nf, dyn.J[s], dyn.Jdot_qd[s], targets.contact[s]
                )
                w[r : r + 6] = weights.contact
                r += 6
        WT = T * w[:, None]
        H = T.T @ WT
        g = -(WT.T @ tb)
        d = np.einsum("ii->i", H)
        d[:nf] += weights.force_regularisation
        d[nf:] += weights.acceleration_regularisation

        A, lb, ub = buf["A"], buf["lb"], buf["ub"]
        A[:] = 0.0
        # simple bounds: fx, fy free, fz in [f_min, cap]
        for j, s in enumerate(contacts):
            for k in range(4):
                c = 12 * j + 3 * k
                lb[c : c + 2], ub[c : c + 2] = -INF, INF
                lb[c + 2], ub[c + 2] = min(f_min, cap[s]), cap[s]
        o = nf  # where A's bounds start in lb/ub
        A[0:6, nf:] = dyn.M[:6]
        for j, s in enumerate(contacts):
            A[0:6, 12 * j : 12 * j + 12] = -buf["JW"][s][:6]
        lb[o : o + 6] = ub[o : o + 6] = -dyn.h[:6]
        row = 6
        if hard:
            for s in contacts:
                A[row : row + 6, nf:] = dyn.J[s]
                lb[o + row : o + row + 6] = targets.contact[s] - dyn.Jdot_qd[s]
                ub[o + row : o + row + 6] = lb[o + row : o + row + 6]
                row += 6
        tr = slice(row, row + nu)
        A[tr, nf:] = dyn.M[6:]
        for j, s in enumerate(contacts):
            A[tr, 12 * j : 12 * j + 12] = -buf["JW"][s][6:]
        lb[o + row : o + row + nu] = -self.tau_limit - dyn.h[6:]
        ub[o + row : o + row + nu] = self.tau_limit - dyn.h[6:]
        row += nu
        nfac = len(self.normals)
        for j, s in enumerate(contacts):
            yaw = float(np.arctan2(dyn.sole_rot[s][1, 0], dyn.sole_rot[s][0, 0]))
            for k in range(4):
                c = 12 * j + 3 * k
                cone_rows(self.normals, yaw, mu[s], A[row : row + nfac, c : c + 3])
                lb[o + row : o + row + nfac] = -INF
                ub[o + row : o + row + nfac] = 0.0
                row += nfac
        return QP(
            H=H, g=g, A=A, lb=lb, ub=ub, sense=buf["sense"], nf=nf, contacts=contacts,
            points=points, offsets=offsets, JW=buf["JW"], torque_rows=tr,
            eq_rows=slice(0, buf["m_eq"]),
        )  # fmt: skip


__all__ = ["EQUALITY", "INF", "QP", "QPBuilder"]
