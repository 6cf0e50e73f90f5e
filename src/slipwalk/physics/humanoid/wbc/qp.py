"""One tick's inverse-dynamics QP, assembled from the dynamics, the contacts and the
tasks (solving is the controller's, in one place).

Decision vector ``x = [f; qdd]``: ``f`` (12 per sole in contact: a force (3,) per corner,
world axes), ``qdd`` (nv,) the generalised accelerations. The torques are eliminated
through the actuated rows of the dynamics, ``tau = M_a qdd + h_a - (J_c^T W f)_a``.

    min_x  sum_k w_k || A_k x - b_k ||²  +  eps_f ||f||² + eps_a ||qdd||²
    s.t.   M_u qdd + h_u = (J_c^T W f)_u                     floating base (6 rows, =)
           J_s qdd + Jdot_s qd = -k_c v_s   per sole in contact        (6 rows, =)
           tau_min <= M_a qdd + h_a - (J_c^T W f)_a <= tau_max         (nu rows)
           n_j . f_tk <= mu' cos(pi/facets) (f_zk - f_min)  corner k, j (facets rows)
           qdd_min <= qdd_a <= qdd_max      the joint limits            (nu rows)
           f_min <= f_zk <= cap                                        (simple bounds)

The sole-contact rows are 6 per sole (the site's acceleration), not 3 per corner: the
corners of one rigid sole would give 12 dependent equalities. With ``hard`` off they
are a task of weight ``contact`` instead. Every contact set (both soles, one, none) has
its own buffers, allocated on first use; a tick writes only the entries that change.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ....params import GRAVITY
from ..model import FEET
from .contact import cone_rows, wrench_map
from .tasks import (
    add_com,
    add_force_alignment,
    add_frame,
    add_posture,
    add_rows,
    com_block,
    momentum_rows,
    yaw_of,
)

INF = 1e30  # DAQP's infinity
EQUALITY = 5  # DAQP's sense of an equality row


@dataclass(eq=False)
class QP:
    """One tick's QP over ``x = [f (nf,); qdd (nv,)]``, n = nf + nv (the builder's
    buffers: valid until the next tick with the same contacts).

    Attributes:
        H: (n, n), g: (n,) the cost ``1/2 x'Hx + g'x``.
        A: (m, n) the rows; lb, ub: (nf + m,) bounds, the first nf on ``f`` itself.
        sense: (nf + m,) int32 DAQP's constraint types (5: equality).
        nf: force variables; contacts: the soles in contact, in the order of ``f``.
        points: (nf / 3, 3) [m] the corners in contact (world).
        offsets: (nf / 3, 3) [m] each corner from its sole site.
        JW: side -> (nv, 12) ``J^T W`` of each sole in contact.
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

    def torques(self, x: np.ndarray, dyn: Any, out: np.ndarray) -> np.ndarray:
        """(nu,) [N m] into ``out``: the joint torques of a solution ``x``, in dof order."""
        np.dot(dyn.M[6:], x[self.nf :], out=out)
        out += dyn.h[6:]
        for j, s in enumerate(self.contacts):
            out -= self.JW[s][6:] @ x[12 * j : 12 * j + 12]
        return out


class QPBuilder:
    """The QP's buffers for each contact set, reused tick after tick.

    Args:
        nv: generalised velocities; sole: (4, 3) [m] the corners in the sole's frame;
        normals: (facets, 2) the cone sides' normals in the sole's frame;
        tau_limit: (nu,) [N m] in dof order.
    """

    def __init__(
        self, nv: int, sole: np.ndarray, normals: np.ndarray, tau_limit: np.ndarray
    ) -> None:
        self.nv, self.nu = nv, nv - 6
        self.sole, self.normals, self.tau_limit = sole, normals, tau_limit
        self._cone = np.empty((len(normals), 3))  # one corner's cone rows, this tick
        self._buffers: dict[tuple, dict[str, Any]] = {}

    def buffer(self, contacts: tuple[str, ...], hard: bool) -> dict[str, Any]:
        """The buffers of one contact set (allocated and their constant parts written on
        first use)."""
        key = (contacts, hard)
        buf = self._buffers.get(key)
        if buf is not None:
            return buf
        nc, nv, nu = len(contacts), self.nv, self.nu
        nf = 12 * nc
        n = nf + nv
        nfac = len(self.normals)
        m_eq = 6 + (6 * nc if hard else 0)
        ncone = nfac * 4 * nc
        m = m_eq + nu + ncone + nu
        H = np.zeros((n, n))
        lb, ub = np.zeros(nf + m), np.zeros(nf + m)
        sense = np.zeros(nf + m, dtype=np.int32)
        sense[nf : nf + m_eq] = EQUALITY
        fz = np.arange(2, nf, 3)
        ft = np.setdiff1d(np.arange(nf), fz)
        lb[ft], ub[ft] = -INF, INF
        c0 = nf + m_eq + nu  # where the cone rows' bounds start
        lb[c0 : c0 + ncone], ub[c0 : c0 + ncone] = -INF, 0.0
        # cone entries: row r of corner k has (nx, ny, -mu) in the columns of f_k
        rows = m_eq + nu + np.arange(ncone)
        corner = np.repeat(np.arange(4 * nc), nfac)
        A = np.zeros((m, n))
        lim = m_eq + nu + ncone  # the joint-limit rows: qdd of each hinge
        A[lim + np.arange(nu), nf + 6 + np.arange(nu)] = 1.0
        buf = {
            "n": n, "nf": nf, "m_eq": m_eq, "hard": hard,
            "H": H, "Hf": H[:nf, :nf], "Hq": H[nf:, nf:], "g": np.zeros(n),
            "A": A, "lb": lb, "ub": ub, "sense": sense, "fz": fz,
            "cone": (rows, 3 * corner, 3 * corner + 1, 3 * corner + 2),
            "cone_bounds": c0,
            "com": com_block(nf), "L": np.zeros((3, nf)),
            "points": np.zeros((4 * nc, 3)), "offsets": np.zeros((4 * nc, 3)),
            "W": {s: wrench_map(np.zeros((4, 3)), np.zeros((6, 12)), True) for s in contacts},
            "JW": {s: np.zeros((nv, 12)) for s in contacts},
            "swing": [s for s in FEET if s not in contacts],
            "torque": slice(m_eq, m_eq + nu),
            "limits": slice(lim, m),
        }  # fmt: skip
        self._buffers[key] = buf
        return buf

    def place(self, dyn: Any, contacts: tuple[str, ...], hard: bool) -> dict[str, Any]:
        """The buffers of this tick's contacts with the corners placed where the soles
        are (``points``, ``offsets``, ``W``, ``JW``)."""
        buf = self.buffer(contacts, hard)
        points, offsets = buf["points"], buf["offsets"]
        for j, s in enumerate(contacts):
            off = offsets[4 * j : 4 * j + 4]
            np.dot(self.sole, dyn.sole_rot[s].T, out=off)
            np.add(off, dyn.sole_pos[s], out=points[4 * j : 4 * j + 4])
            np.dot(dyn.J[s].T, wrench_map(off, buf["W"][s]), out=buf["JW"][s])
        return buf

    def build(
        self,
        buf: dict[str, Any],
        dyn: Any,
        contacts: tuple[str, ...],
        cap: dict[str, float],
        f_min: float,
        mu: dict[str, float],
        targets: Any,
        weights: Any,
    ) -> QP:
        """The QP of this tick, in ``buf`` (from `place`).

        dyn: the [`Dynamics`][slipwalk.physics.humanoid.wbc.dynamics.Dynamics] (current); contacts: soles held on the
        floor; cap: side -> [N] largest normal force per corner; f_min: [N] the least;
        mu: side -> the cones' friction (margin included); targets: the desired
        accelerations (``com`` (3,), ``momentum_rate`` (3,), ``sole`` side -> (6,),
        ``pelvis``, ``torso`` (3,), ``posture`` (nu,), ``contact`` side -> (6,), the
        hinges' acceleration bounds ``qdd_min``, ``qdd_max`` (nu,), and
        their weights ``w_sole``, ``w_pelvis``, ``w_torso``, ``w_contact``, ``w_momentum``
        (arrays)); weights: the [`TorqueParams`][slipwalk.physics.humanoid.wbc.controller.TorqueParams] (scalar weights).
        """
        nf, hard = buf["nf"], buf["hard"]
        H, g, Hf, Hq = buf["H"], buf["g"], buf["Hf"], buf["Hq"]
        gf, gq = g[:nf], g[nf:]
        H.fill(0.0)
        g.fill(0.0)
        if contacts:
            add_com(Hf, gf, buf["com"], dyn.mass, targets.com, weights.com)
            lever = buf["points"] - dyn.com
            L = momentum_rows(lever, dyn.mass, buf["L"])
            add_rows(Hf, gf, L, targets.momentum_rate / dyn.mass, targets.w_momentum)
            force = targets.com.copy()
            force[2] += GRAVITY
            m2 = dyn.mass**2
            add_force_alignment(
                Hf, force, weights.force_regularisation / m2, weights.force_alignment / m2
            )
        for s in buf["swing"]:
            add_frame(Hq, gq, dyn.J[s], dyn.Jdot_qd[s], targets.sole[s], targets.w_sole)
        add_frame(
            Hq, gq, dyn.Jr["pelvis"], dyn.Jrdot_qd["pelvis"], targets.pelvis, targets.w_pelvis
        )
        add_frame(Hq, gq, dyn.Jr["torso"], dyn.Jrdot_qd["torso"], targets.torso, targets.w_torso)
        add_posture(Hq, gq, targets.posture, weights.posture)
        if not hard:
            for s in contacts:
                add_frame(Hq, gq, dyn.J[s], dyn.Jdot_qd[s], targets.contact[s], targets.w_contact)
        d = np.einsum("ii->i", H)
        d[nf:] += weights.acceleration_regularisation

        A, lb, ub = buf["A"], buf["lb"], buf["ub"]
        fz = buf["fz"]
        for j, s in enumerate(contacts):
            k = fz[4 * j : 4 * j + 4]
            lb[k], ub[k] = min(f_min, cap[s]), cap[s]
        o = nf  # where A's bounds start in lb/ub
        A[0:6, nf:] = dyn.M[:6]
        for j, s in enumerate(contacts):
            A[0:6, 12 * j : 12 * j + 12] = buf["JW"][s][:6]
            A[0:6, 12 * j : 12 * j + 12] *= -1.0
        np.negative(dyn.h[:6], out=lb[o : o + 6])
        ub[o : o + 6] = lb[o : o + 6]
        row = 6
        if hard:
            for s in contacts:
                A[row : row + 6, nf:] = dyn.J[s]
                np.subtract(targets.contact[s], dyn.Jdot_qd[s], out=lb[o + row : o + row + 6])
                ub[o + row : o + row + 6] = lb[o + row : o + row + 6]
                row += 6
        tr = buf["torque"]
        A[tr, nf:] = dyn.M[6:]
        for j, s in enumerate(contacts):
            np.negative(buf["JW"][s][6:], out=A[tr, 12 * j : 12 * j + 12])
        np.subtract(-self.tau_limit, dyn.h[6:], out=lb[o + tr.start : o + tr.stop])
        np.subtract(self.tau_limit, dyn.h[6:], out=ub[o + tr.start : o + tr.stop])
        lim = buf["limits"]
        lb[o + lim.start : o + lim.stop] = targets.qdd_min
        ub[o + lim.start : o + lim.stop] = targets.qdd_max
        if contacts:
            rows, cx, cy, cz = buf["cone"]
            per = 4 * len(self.normals)  # rows per sole: its corners' cones, corner by corner
            c0 = buf["cone_bounds"]
            for j, s in enumerate(contacts):
                G = cone_rows(self.normals, yaw_of(dyn.sole_rot[s]), mu[s], self._cone)
                sl = slice(per * j, per * (j + 1))
                for col, axis in ((cx, 0), (cy, 1), (cz, 2)):
                    A[rows[sl], col[sl]] = np.tile(G[:, axis], 4)
                # the apex at the corner's least normal force: a corner barely pressed
                # holds no friction (G[:, 2] < 0, so the bound is <= 0 and f_t = 0 at it)
                ub[c0 + per * j : c0 + per * (j + 1)] = G[0, 2] * min(f_min, cap[s])
        return QP(
            H=H, g=g, A=A, lb=lb, ub=ub, sense=buf["sense"], nf=nf, contacts=contacts,
            points=buf["points"], offsets=buf["offsets"], JW=buf["JW"],
        )  # fmt: skip


__all__ = ["EQUALITY", "INF", "QP", "QPBuilder"]
