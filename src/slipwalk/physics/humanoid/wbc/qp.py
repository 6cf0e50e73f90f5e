"""One tick's inverse-dynamics QP, assembled from the dynamics, the contacts and the
tasks (solving is the controller's, in one place).

Decision vector ``x = [f; qdd]``: ``f`` (12 per sole in contact: a force (3,) per corner,
world axes), ``qdd`` (nv,) the generalised accelerations. The torques are eliminated
through the actuated rows of the dynamics, ``tau = M_a qdd + h_a - (J_c^T W f)_a``.

    min_x  sum_k w_k || A_k x - b_k ||²  +  eps_f ||f - f_z||² + eps_a ||qdd||²
    s.t.   f_min <= f_zk <= cap                                        (simple bounds)
           qdd_min <= qdd_a <= qdd_max      the joint limits            (simple bounds)
           M_u qdd + h_u = (J_c^T W f)_u                     floating base (6 rows, =)
           J_s qdd + Jdot_s qd = -k_c v_s   per sole in contact        (6 rows, =)
           n_j . f_tk <= mu' cos(pi/facets) (f_zk - f_min)  corner k, j (facets rows)
           tau_min <= M_a qdd + h_a - (J_c^T W f)_a <= tau_max         (nu rows)

``f_z`` (along the desired total force) are the shares that put the CoP at the desired ZMP
([`force_shares`][slipwalk.physics.humanoid.wbc.tasks.force_shares]; with
``force_target`` off, none: equal shares, the soles' centres).

The sole-contact rows are 6 per sole (the site's acceleration), not 3 per corner: the
corners of one rigid sole would give 12 dependent equalities. With ``hard`` off they
are a task of weight ``contact`` instead. The joint limits bound ``qdd`` itself, so they
are DAQP's simple bounds (every variable has one: the tangential forces and the floating
base's accelerations are unbounded, +-`INF`); the floating base's rows and the torques'
are the dynamics' nv rows ``[M | -J_c^T W]``, the torques' last: they seldom bind, and a
solve may leave them out (`QP.torque_rows`) and check its torques after. Every contact
set (both soles, one, none) has its own buffers, allocated on first use, with views of the
blocks a tick writes (each corner's cone rows, the 3 x 3 blocks of the forces' Hessian); a
tick writes only the entries that change, mostly in one numpy call per block.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ....params import GRAVITY
from ..model import FEET
from .contact import cone_rows
from .tasks import (
    SKEW,
    add_force_alignment,
    add_posture,
    add_rows,
    com_block,
    force_shares,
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
        A: (m, n) the rows; lb, ub: (n + m,) bounds, the first n on ``x`` itself.
        sense: (n + m,) int32 DAQP's constraint types (5: equality).
        nf: force variables; contacts: the soles in contact, in the order of ``f``.
        points: (nf / 3, 3) [m] the corners in contact (world).
        offsets: (nf / 3, 3) [m] each corner from its sole site.
        torque_rows: the last nu rows of ``A``, ``[M_a | -(J_c^T W)_a]`` (``tau_a = A_a x +
            h_a``); the rows before them, and the bounds' first ``n + torque_rows.start``,
            are the QP without its torque limits.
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
    torque_rows: slice

    def release_limits(self) -> None:
        """The hinges' range bounds on ``qdd`` left out (until the next build writes them)."""
        n = len(self.g)
        self.lb[self.nf + 6 : n], self.ub[self.nf + 6 : n] = -INF, INF

    def torques(self, x: np.ndarray, dyn: Any, out: np.ndarray) -> np.ndarray:
        """(nu,) [N m] into ``out``: the joint torques of a solution ``x``, in dof order."""
        np.dot(self.A[self.torque_rows], x, out=out)
        out += dyn.h[6:]
        return out


def _blocks(
    a: np.ndarray, k: int, rows: int, cols: int, row_step: int, col_step: int
) -> np.ndarray:
    """A (k, rows, cols) view of ``a`` (2-D): block j at (j row_step, j col_step)."""
    s0, s1 = a.strides
    return np.lib.stride_tricks.as_strided(
        a, shape=(k, rows, cols), strides=(row_step * s0 + col_step * s1, s0, s1)
    )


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
        # the dynamics rows' bounds: the floating base's = -h_u, the torques' +-tau - h_a
        self._upper = np.concatenate([np.zeros(6), tau_limit])
        self._lower = -self._upper
        self._JW = np.zeros((nv, 24))  # the contacts' -J^T W, both soles at most
        self._block = np.zeros((3, 3))  # the force alignment's, this tick
        self._cone = np.empty((len(normals), 3))  # one corner's cone rows, this tick
        self._buffers: dict[tuple, dict[str, Any]] = {}

    def buffer(self, contacts: tuple[str, ...], hard: bool) -> dict[str, Any]:
        """The buffers of one contact set (allocated and their constant parts written on
        first use)."""
        key = (contacts, hard)
        buf = self._buffers.get(key)
        if buf is not None:
            return buf
        nc, nv = len(contacts), self.nv
        nf = 12 * nc
        n = nf + nv
        nfac = len(self.normals)
        n_hard = 6 * nc if hard else 0
        ncone = nfac * 4 * nc
        m = nv + n_hard + ncone  # rows: floating base (6), held soles, cones, torques (nu)
        H = np.zeros((n, n))
        lb, ub = np.full(n + m, -INF), np.full(n + m, INF)
        sense = np.zeros(n + m, dtype=np.int32)
        sense[n : n + 6] = EQUALITY
        sense[n + 6 : n + 6 + n_hard] = EQUALITY
        c0 = n + 6 + n_hard  # where the cone rows' bounds start
        ub[c0 : c0 + ncone] = 0.0
        t0 = m - self.nu  # the first torque row
        A = np.zeros((m, n))
        r0 = 6 + n_hard  # the first cone row; sole j's corner k: rows of its nfac facets
        points = np.zeros((4 * nc, 3))
        W = {s: np.zeros((6, 12)) for s in contacts}  # -W: the wrench map, negated
        for s in contacts:
            W[s][:3] = -np.tile(np.eye(3), 4)
        # task rows (of Dynamics.rows) weighted on qdd: the swinging soles' (and the held
        # ones' with soft contacts), the pelvis', the torso's
        frames = [FEET.index(s) for s in FEET if s not in contacts or not hard]
        tasks = np.array(
            [6 * k + i for k in frames for i in range(6)] + list(range(12, 18)), dtype=np.intp
        )
        buf = {
            "n": n, "nf": nf, "hard": hard, "contacts": contacts,
            "H": H, "Hf": H[:nf, :nf], "Hq": H[nf:, nf:], "g": np.zeros(n),
            "A": A, "lb": lb, "ub": ub, "sense": sense,
            "Aq": (A[:6, nf:], A[t0:, nf:]), "Af": (A[:6, :nf], A[t0:, :nf]),
            "cone": [_blocks(A[r0 + 4 * nfac * j :, 12 * j :], 4, nfac, 3, nfac, 3) for j in range(nc)],
            "cone_ub": [ub[c0 + 4 * nfac * j : c0 + 4 * nfac * (j + 1)] for j in range(nc)],
            "Hblocks": _blocks(H, 4 * nc, 3, 3, 3, 3),
            "lbz": lb[2:nf:3], "ubz": ub[2:nf:3],
            "com": com_block(nf), "com_scaled": None, "L": np.zeros((3, nf)),
            "lever": np.zeros((4 * nc, 3)), "skew": np.zeros((4 * nc, 9)),
            "points": points, "offsets": np.zeros((4 * nc, 3)), "W": W,
            "shares": np.zeros(4 * nc),
            "tasks": tasks, "T": np.zeros((len(tasks), nv)), "WT": np.zeros((len(tasks), nv)),
            "b": np.zeros(len(tasks)), "b_all": np.zeros(18), "weights": None,
            "diag": np.einsum("ii->i", H)[nf:],
        }  # fmt: skip
        buf["qp"] = QP(
            H=H, g=buf["g"], A=A, lb=lb, ub=ub, sense=sense, nf=nf, contacts=contacts,
            points=points, offsets=buf["offsets"], torque_rows=slice(t0, m),
        )  # fmt: skip
        self._buffers[key] = buf
        return buf

    def place(self, dyn: Any, contacts: tuple[str, ...], hard: bool) -> dict[str, Any]:
        """The buffers of this tick's contacts with the corners placed where the soles
        are (``points``, ``offsets``, the rows ``-J^T W`` of their forces in the dynamics)."""
        buf = self.buffer(contacts, hard)
        points, offsets, skew = buf["points"], buf["offsets"], buf["skew"]
        JW = self._JW[:, : buf["nf"]]  # -J^T W of every contact, then split into A's rows
        for j, s in enumerate(contacts):
            off = offsets[4 * j : 4 * j + 4]
            np.dot(self.sole, dyn.sole_rot[s].T, out=off)
            np.add(off, dyn.sole_pos[s], out=points[4 * j : 4 * j + 4])
            # the moment rows of -W: -[r_k]x for each corner k, one product
            W = buf["W"][s]
            np.dot(off, SKEW, out=skew[4 * j : 4 * j + 4])
            np.negative(
                skew[4 * j : 4 * j + 4].reshape(4, 3, 3).transpose(1, 0, 2),
                out=W[3:].reshape(3, 4, 3),
            )
            np.matmul(dyn.J[s].T, W, out=JW[:, 12 * j : 12 * j + 12])
        base, torques = buf["Af"]
        base[...], torques[...] = JW[:6], JW[6:]
        return buf

    def build(
        self,
        buf: dict[str, Any],
        dyn: Any,
        contacts: tuple[str, ...],
        cap: dict[str, float],
        f_min: dict[str, float],
        mu: dict[str, float],
        targets: Any,
        weights: Any,
    ) -> QP:
        """The QP of this tick, in ``buf`` (from `place`).

        dyn: the [`Dynamics`][slipwalk.physics.humanoid.wbc.dynamics.Dynamics] (current); contacts: soles held on the
        floor; cap: side -> [N] largest normal force per corner; f_min: side -> [N] the least;
        mu: side -> the cones' friction (margin included); targets: the desired
        accelerations (``com`` (3,), ``zmp`` (2,) the desired ZMP, ``momentum_rate`` (3,), ``frames`` (18,) the rows of
        ``Dynamics.rows`` (``sole`` side -> (6,), ``pelvis``, ``torso`` (3,) its views),
        ``posture`` (nu,), ``contact`` side -> (6,), the hinges' acceleration bounds
        ``qdd_min``, ``qdd_max`` (nu,), and their weights ``w_frames`` (18,),
        ``w_contact``, ``w_momentum`` (arrays)); weights: the [`TorqueParams`][slipwalk.physics.humanoid.wbc.controller.TorqueParams] (scalar weights).
        """
        nf, hard, nv = buf["nf"], buf["hard"], self.nv
        g, Hf, Hq = buf["g"], buf["Hf"], buf["Hq"]
        gf, gq = g[:nf], g[nf:]
        # the corners' normal force bounds: their caps are also the force shares' weights
        lbz, ubz = buf["lbz"], buf["ubz"]
        for j, s in enumerate(contacts):
            lbz[4 * j : 4 * j + 4], ubz[4 * j : 4 * j + 4] = min(f_min[s], cap[s]), cap[s]
        if contacts:
            m2 = dyn.mass**2
            scaled = buf["com_scaled"]
            if scaled is None or scaled[0] != (weights.com, dyn.mass):
                scaled = buf["com_scaled"] = (
                    (weights.com, dyn.mass),
                    (weights.com / m2) * buf["com"],
                )
            Hf[...] = scaled[1]
            k = weights.com / dyn.mass
            a = targets.com
            g3 = gf.reshape(-1, 3)  # one row per corner
            g3[:, 0], g3[:, 1], g3[:, 2] = -k * a[0], -k * a[1], -k * (a[2] + GRAVITY)
            lever = np.subtract(buf["points"], dyn.com, out=buf["lever"])
            L = momentum_rows(lever, dyn.mass, buf["L"])
            add_rows(Hf, gf, L, targets.momentum_rate / dyn.mass, targets.w_momentum)
            force = (a[0], a[1], a[2] + GRAVITY)
            along = weights.force_regularisation / m2
            add_force_alignment(
                buf["Hblocks"], force, along, weights.force_alignment / m2, self._block
            )
            if weights.force_target:
                # the forces' regularisation centred on shares that put the CoP at the
                # desired ZMP, not on equal shares: those pull the CoP to the soles'
                # centre, and the moment it then lacks came from the arms (issue 24)
                shares = buf["shares"]
                norm = float(np.sqrt(force[0] ** 2 + force[1] ** 2 + force[2] ** 2))
                force_shares(buf["points"], ubz, targets.zmp, dyn.mass * norm, lbz, shares)
                shares *= along / norm
                g3 -= shares[:, None] * force  # their outer product
        # the frames' tasks, J qdd + Jdot qd = a_des, all in one product
        tasks, T, WT, b = buf["tasks"], buf["T"], buf["WT"], buf["b"]
        w = buf["weights"]
        if w is None or w[0] is not targets:
            wt = targets.w_frames.copy()
            if not hard:
                for s in contacts:
                    k0 = 6 * FEET.index(s)
                    wt[k0 : k0 + 6] = targets.w_contact
            w = buf["weights"] = (targets, wt[tasks][:, None])
        b_all = np.subtract(targets.frames, dyn.rows_drift, out=buf["b_all"])
        if not hard:
            for s in contacts:
                k0 = 6 * FEET.index(s)
                np.subtract(targets.contact[s], dyn.Jdot_qd[s], out=b_all[k0 : k0 + 6])
        np.take(dyn.rows, tasks, axis=0, out=T)
        np.take(b_all, tasks, out=b)
        np.multiply(T, w[1], out=WT)
        np.matmul(T.T, WT, out=Hq)
        np.dot(b, WT, out=gq)
        np.negative(gq, out=gq)
        add_posture(Hq, gq, targets.posture, weights.posture, buf["diag"])
        buf["diag"] += weights.acceleration_regularisation

        A, lb, ub = buf["A"], buf["lb"], buf["ub"]
        n = nf + nv
        lb[nf + 6 : n], ub[nf + 6 : n] = targets.qdd_min, targets.qdd_max
        t0 = n + buf["qp"].torque_rows.start
        base, torques = buf["Aq"]
        base[...], torques[...] = dyn.M[:6], dyn.M[6:]
        h = dyn.h
        np.subtract(self._lower[:6], h[:6], out=lb[n : n + 6])
        np.subtract(self._upper[:6], h[:6], out=ub[n : n + 6])
        np.subtract(self._lower[6:], h[6:], out=lb[t0:])
        np.subtract(self._upper[6:], h[6:], out=ub[t0:])
        if hard:
            row = 6
            for s in contacts:
                A[row : row + 6, nf:] = dyn.J[s]
                np.subtract(targets.contact[s], dyn.Jdot_qd[s], out=lb[n + row : n + row + 6])
                ub[n + row : n + row + 6] = lb[n + row : n + row + 6]
                row += 6
        for j, s in enumerate(contacts):
            G = cone_rows(self.normals, yaw_of(dyn.sole_rot[s]), mu[s], self._cone)
            buf["cone"][j][...] = G
            # the apex at the corner's least normal force: a corner barely pressed holds
            # no friction (G[:, 2] < 0, so the bound is <= 0 and f_t = 0 at it)
            buf["cone_ub"][j][...] = G[0, 2] * min(f_min[s], cap[s])
        return buf["qp"]


__all__ = ["EQUALITY", "INF", "QP", "QPBuilder"]
