"""A second, deliberately separate implementation of the same conventions.

Written from formulation.md without using slipwalk's terms, layout or QP code: the
prediction matrices come from simulating unit inputs, the support of each sample from
an explicit loop, the QP is stacked by hand and solved by quadprog. The closed loops
must agree where the QP is strictly convex (gamma > 0), as the issue-2 checks demand.
"""

import numpy as np
import pytest

from slipwalk.scenario import load
from slipwalk.scenario.closed_loop import simulate

qpsolvers = pytest.importorskip("qpsolvers")
if "quadprog" not in qpsolvers.available_solvers:
    pytest.skip("quadprog not installed", allow_module_level=True)

G = 9.81


def matrices(N, T, h):
    A = np.array([[1, T, T * T / 2], [0, 1, T], [0, 0, 1]])
    B = np.array([T**3 / 6, T * T / 2, T])
    Ps, Pu = np.zeros((N, 3, 3)), np.zeros((N, 3, N))
    for col in range(3):  # free response to each initial state component
        s = np.eye(3)[col]
        for i in range(N):
            s = A @ s
            Ps[i, :, col] = s
    for j in range(N):  # response to a unit jerk in sample j
        s = np.zeros(3)
        for i in range(N):
            s = A @ s + (B if i == j else 0)
            Pu[i, :, j] = s
    z = np.array([1, 0, -h / G])
    return Ps, Pu, z


def reference_run(sc):
    p = sc.params
    g, r, w = p.gait, p.robot, p.weights
    T, N, m = g.sample_time, g.horizon, g.footsteps
    S, ds = g.step_samples, g.ds_samples
    Ps, Pu, zrow = matrices(N, T, r.com_height)
    Pv_s, Pv_u = Ps[:, 1, :], Pu[:, 1, :]
    Pa_s, Pa_u = Ps[:, 2, :], Pu[:, 2, :]
    Pz_s, Pz_u = np.einsum("c,ncd->nd", zrow, Ps), np.einsum("c,ncj->nj", zrow, Pu)
    mu_ap = np.sqrt(2) / 2
    com = np.zeros((2, 3))
    stance, prev = np.array([0.0, -g.min_step_width / 2]), np.array([0.0, g.min_step_width / 2])
    side, phase = -1, 0
    out, feet = [], [stance.copy()]
    for k in range(sc.samples):
        vref = sc.command.at(k * T)
        mu = np.array([sc.friction.at((k + 1 + i) * T) for i in range(N)])
        # which foot each sample's ZMP box is on: -1 previous, 0 stance, 1..m planned
        foot = []
        for i in range(N):
            q = phase + i
            step, within = q // S, q % S
            foot.append(step - 1 if within < ds else step)
        nv = N + m
        Hs, gs, Gs, hs = [], [], [], []
        for a in range(2):
            s = com[a]
            known = np.array([prev[a] if f == -1 else stance[a] if f == 0 else 0.0 for f in foot])
            U = np.zeros((N, m))
            for i, f in enumerate(foot):
                if f >= 1:
                    U[i, f - 1] = 1.0
            Mz = np.hstack([Pz_u, -U])  # ZMP minus support centre, over [J, F]
            ez = Pz_s @ s - known
            Mv, ev = np.hstack([Pv_u, np.zeros((N, m))]), Pv_s @ s - vref[a]
            Ma, ea = np.hstack([Pa_u, np.zeros((N, m))]), Pa_s @ s
            k_h = r.com_height / G
            H = w.beta * Mv.T @ Mv + w.gamma * Mz.T @ Mz + w.delta * k_h**2 * Ma.T @ Ma
            H += np.diag([w.alpha] * N + [w.footstep] * m)
            gv = w.beta * Mv.T @ ev + w.gamma * Mz.T @ ez + w.delta * k_h**2 * Ma.T @ ea
            gv[N:] -= w.footstep * stance[a]
            half = (r.foot_length if a == 0 else r.foot_width) / 2
            D = np.zeros((m, nv))
            for j in range(m):
                D[j, N + j] = 1
                if j:
                    D[j, N + j - 1] = -1
            e0 = np.zeros(m)
            e0[0] = -stance[a]
            if a == 0:
                lo, hi = -np.full(m, g.max_step_length), np.full(m, g.max_step_length)
            else:
                sides = side * (-1.0) ** np.arange(1, m + 1)
                lo = np.where(sides > 0, g.min_step_width, -g.max_step_width)
                hi = np.where(sides > 0, g.max_step_width, -g.min_step_width)
            Gs.append(np.vstack([Mz, -Mz, Ma, -Ma, D, -D]))
            hs.append(
                np.concatenate(
                    [
                        half - ez,
                        half + ez,
                        mu_ap * mu * G - ea,
                        mu_ap * mu * G + ea,
                        hi - e0,
                        -(lo - e0),
                    ]
                )
            )
            Hs.append(H)
            gs.append(gv)
        Hf = np.block([[Hs[0], np.zeros((nv, nv))], [np.zeros((nv, nv)), Hs[1]]])
        Gf = np.block([[Gs[0], np.zeros_like(Gs[0])], [np.zeros_like(Gs[1]), Gs[1]]])
        u = qpsolvers.solve_qp(Hf, np.concatenate(gs), Gf, np.concatenate(hs), solver="quadprog")
        A = np.array([[1, T, T * T / 2], [0, 1, T], [0, 0, 1]])
        B = np.array([T**3 / 6, T * T / 2, T])
        for a in range(2):
            com[a] = A @ com[a] + B * u[a * nv]
        out.append(com.copy())
        phase += 1
        if phase == S:
            prev, stance = stance, np.array([u[N], u[nv + N]])
            side, phase = -side, 0
            feet.append(stance.copy())
    return np.array(out), np.array(feet)


@pytest.mark.filterwarnings("ignore:command:slipwalk.errors.SlipwalkWarning")  # cut to 6 s
@pytest.mark.parametrize("name", ["paper-s2", "paper-s1-delta-10"])
def test_closed_loop_matches_independent_implementation(name):
    sc = load(name)
    sc = type(sc)(**{**sc.__dict__, "duration": 6.0})
    coms, feet = reference_run(sc)
    run = simulate(sc)
    np.testing.assert_allclose(run["com_x"], coms[:, 0, 0], atol=1e-6)
    np.testing.assert_allclose(run["com_y"], coms[:, 1, 0], atol=1e-6)
    np.testing.assert_allclose(run["com_ax"], coms[:, 0, 2], atol=1e-5)
    np.testing.assert_allclose(
        np.column_stack([run.footsteps["x"], run.footsteps["y"]]), feet, atol=1e-6
    )
