"""The fast path (parametric QP, kept workspaces, warm starts) changes no solution (issue 4)."""

import numpy as np
import pytest

from slipwalk.mpc.qp import build
from slipwalk.mpc.terms import Inputs
from slipwalk.scenario import load
from slipwalk.scenario.closed_loop import simulate
from slipwalk.solvers.daqp_backend import solve_once
from slipwalk.tools.bench import BenchResult, bench_case


@pytest.mark.parametrize(
    "name", ["paper-s1-beta", "paper-s1-gamma", "paper-s1-delta-200", "paper-s2"]
)
def test_fast_path_agrees_with_plain_assembly(name):
    run = simulate(load(name), keep_plans=True)
    for plan in run.plans:
        plain = build(plan.ctx, Inputs.from_theta(plan.theta))
        for fast, ref in [(plan.qp.g, plain.g), (plan.qp.lb, plain.lb), (plan.qp.ub, plain.ub)]:
            np.testing.assert_allclose(fast, ref, atol=1e-9, rtol=0)
        np.testing.assert_allclose(plan.qp.H, plain.H, atol=1e-9, rtol=0)
        np.testing.assert_allclose(plan.qp.A, plain.A, atol=1e-9, rtol=0)
        sol = solve_once(plain.H, plain.g, plain.A, plain.lb, plain.ub)
        assert sol.optimal
        # footsteps [m] absolutely; jerks [m/s^3, ~10] relative to their size
        np.testing.assert_allclose(sol.x[plan.ctx.idx.foot(0)], plan.footsteps[:, 0], atol=1e-9)
        np.testing.assert_allclose(sol.x[plan.ctx.idx.foot(1)], plan.footsteps[:, 1], atol=1e-9)
        np.testing.assert_allclose(sol.x, plan.u, atol=1e-9 * max(1.0, np.abs(plan.u).max()))


def test_bench_reports_the_stable_keys():
    r = BenchResult([bench_case(load("paper-s2"), repeat=1)])
    d = r.to_dict()["scenarios"]["paper-s2"]
    assert d["solvers"]["daqp"]["iteration_us"] == d["iteration_us"]
    for key in ("iteration_us", "solve_us", "build_us", "plain_iteration_us"):
        assert d[key]["median"] > 0 and d[key]["p99"] >= d[key]["median"]
    assert d["speedup_vs_plain"] > 0 and d["iterations"] == 120
    assert d["max_plain_difference"] < 1e-8
