"""Benchmarks: the fast MPC iteration against a plain one, and horizon scaling.

Timings are measured, never asserted: this module prints and returns distributions.
The plain path assembles H, g, A and the bounds from the terms every tick
(:func:`qp.build`) and calls ``daqp.solve`` without a workspace.
"""

from __future__ import annotations

import dataclasses
import platform
import time
from dataclasses import dataclass, field
from typing import Any, cast

import numpy as np

from ..mpc.controller import WalkingMPC
from ..mpc.gait import Side
from ..mpc.qp import build
from ..mpc.terms import Inputs
from ..scenario import metrics
from ..scenario.closed_loop import Run, simulate
from ..scenario.files import Scenario, load
from ..solvers.daqp_backend import solve_once

DEFAULT_SCENARIOS = ("paper-s1-beta", "paper-s1-gamma", "paper-s1-delta-100", "paper-s2")


@dataclass
class CaseResult:
    """Timings of one scenario with one solver, pooled over the repeats; all in [us]."""

    scenario: str
    solver: str
    iterations: int  # MPC iterations timed
    iteration_us: dict[str, float]
    build_us: dict[str, float]
    solve_us: dict[str, float]
    plain_iteration_us: dict[str, float]
    setup_ms: float  # [ms] precomputing every phase's QP and workspace
    max_plain_difference: float  # [-] max |u_fast - u_plain| over the ticks

    @property
    def speedup_vs_plain(self) -> float:
        return self.plain_iteration_us["median"] / self.iteration_us["median"]

    def to_dict(self) -> dict[str, Any]:
        d = dataclasses.asdict(self)
        d["speedup_vs_plain"] = self.speedup_vs_plain
        d["iterations_per_second"] = 1e6 / self.iteration_us["median"]
        return d


@dataclass
class ScalingRow:
    horizon: int  # N [samples]
    sample_time: float  # [s]
    footsteps: int
    variables: int
    constraints: int
    iteration_us: float  # median
    solve_us: float  # median
    plain_iteration_us: float  # median


@dataclass
class BenchResult:
    cases: list[CaseResult]
    scaling: list[ScalingRow] = field(default_factory=list)
    machine: dict[str, Any] = field(default_factory=dict)
    reproduce_s: list[float] = field(default_factory=list)  # [s] reproduce's simulations
    reproduce_iterations: int = 0

    def growth_exponent(self, key: str = "iteration_us") -> float:
        """Least-squares slope of log(time) against log(N) over the rows with T = 0.1 s."""
        rows = [r for r in self.scaling if abs(r.sample_time - 0.1) < 1e-12]
        if len(rows) < 2:
            return float("nan")
        x = np.log([r.horizon for r in rows])
        y = np.log([getattr(r, key) for r in rows])
        return float(np.polyfit(x, y, 1)[0])

    def _per_scenario(self) -> dict[str, Any]:
        """scenario -> the first solver's figures, plus ``solvers``: solver -> figures."""
        out: dict[str, Any] = {}
        for c in self.cases:
            entry = out.setdefault(c.scenario, {**c.to_dict(), "solvers": {}})
            entry["solvers"][c.solver] = c.to_dict()
        return out

    def to_dict(self) -> dict[str, Any]:
        return {
            "machine": self.machine,
            "scenarios": self._per_scenario(),
            "scaling": [dataclasses.asdict(r) for r in self.scaling],
            "reproduce_simulations_s": metrics.distribution(np.array(self.reproduce_s)),
            "reproduce_iterations": self.reproduce_iterations,
            "growth_exponent": {
                "iteration_us": self.growth_exponent("iteration_us"),
                "plain_iteration_us": self.growth_exponent("plain_iteration_us"),
            },
        }

    def table(self) -> str:
        lines = [
            "MPC iteration (closed loop: build, solve, check, bookkeeping) [us]",
            f"{'scenario':22s} {'solver':9s} {'plain/fast':>10s} {'it/s':>8s} "
            f"{'median':>7s} {'p90':>7s} {'p99':>7s} {'max':>7s} {'build':>6s} {'solve':>6s} {'plain':>7s}",
        ]
        for c in self.cases:
            i = c.iteration_us
            lines.append(
                f"{c.scenario:22s} {c.solver:9s} {_ratio(c.speedup_vs_plain)} {1e6 / i['median']:8.0f} "
                f"{i['median']:7.1f} {i['p90']:7.1f} {i['p99']:7.1f} {i['max']:7.1f} "
                f"{c.build_us['median']:6.1f} {c.solve_us['median']:6.1f} {c.plain_iteration_us['median']:7.1f}"
            )
        if self.reproduce_s:
            lines += [
                "",
                f"slipwalk reproduce's simulations ({self.reproduce_iterations} MPC iterations, "
                f"loading and setup included, no plotting): median {np.median(self.reproduce_s):.3f} s, "
                f"max {max(self.reproduce_s):.3f} s over {len(self.reproduce_s)} repeats",
            ]
        if self.scaling:
            lines += [
                "",
                "Horizon scaling (paper-s2 gait, medians) [us]",
                f"{'N':>4s} {'T [s]':>6s} {'m':>3s} {'vars':>5s} {'rows':>5s} {'iteration':>10s} "
                f"{'solve':>8s} {'plain':>9s} {'plain/fast':>10s}",
            ]
            for r in self.scaling:
                lines.append(
                    f"{r.horizon:4d} {r.sample_time:6.2f} {r.footsteps:3d} {r.variables:5d} {r.constraints:5d} "
                    f"{r.iteration_us:10.1f} {r.solve_us:8.1f} {r.plain_iteration_us:9.1f} "
                    f"{r.plain_iteration_us / r.iteration_us:9.1f}x"
                )
            lines.append(
                f"growth with N (T = 0.1 s): iteration ~ N^{self.growth_exponent('iteration_us'):.2f}, "
                f"plain ~ N^{self.growth_exponent('plain_iteration_us'):.2f}"
            )
        return "\n".join(lines)


def _ratio(r: float) -> str:
    """A plain/fast ratio for the table; '-' where no plain path was timed (not DAQP)."""
    return f"{r:9.1f}x" if np.isfinite(r) else f"{'-':>10s}"


def _plain(mpc: WalkingMPC, runs: list[Run]) -> tuple[np.ndarray, float]:
    """Per-tick time of the plain path on the ticks of ``runs``, and its max difference."""
    times, diff = [], 0.0
    for run in runs:
        for plan in run.plans:
            ctx = mpc.context(plan.ctx.phase, plan.ctx.side)
            start = time.perf_counter()
            qp = build(ctx, Inputs.from_theta(plan.theta))
            sol = solve_once(qp.H, qp.g, qp.A, qp.lb, qp.ub)
            x = cast(np.ndarray, sol.x)
            x[[ctx.idx.jerk(0).start, ctx.idx.jerk(1).start]]  # what a controller would read
            times.append((time.perf_counter() - start) * 1e6)
            diff = max(diff, float(np.abs(x - plan.u).max()))
    return np.array(times), diff


def _build_times(mpc: WalkingMPC, runs: list[Run]) -> np.ndarray:
    out = []
    clock = time.perf_counter
    for run in runs:
        for plan in run.plans:
            pqp = mpc.parametric(plan.ctx.phase, plan.ctx.side)
            start = clock()
            pqp.data(plan.theta)
            out.append((clock() - start) * 1e6)
    return np.array(out)


def bench_case(scenario: Scenario, solver: str = "daqp", repeat: int = 5) -> CaseResult:
    """Time ``repeat`` closed-loop runs of ``scenario`` after one warm-up run."""
    start = time.perf_counter()
    mpc = WalkingMPC(scenario.params, solver).prepare()
    setup_ms = (time.perf_counter() - start) * 1e3
    simulate(scenario, mpc=mpc)  # warm-up: caches, allocator, warm starts
    runs = [simulate(scenario, mpc=mpc, keep_plans=True) for _ in range(repeat)]
    # keep_plans adds a list append per tick; time the loop without it as well
    bare = [simulate(scenario, mpc=mpc) for _ in range(repeat)]
    plain, diff = _plain(mpc, runs[:1]) if solver == "daqp" else (np.array([np.nan]), float("nan"))
    return CaseResult(
        scenario=scenario.name,
        solver=solver,
        iterations=sum(r.n for r in bare),
        iteration_us=metrics.distribution(np.concatenate([r.iteration_us for r in bare])),
        build_us=metrics.distribution(_build_times(mpc, runs)),
        solve_us=metrics.distribution(np.concatenate([r["solve_us"] for r in bare])),
        plain_iteration_us=metrics.distribution(plain),
        setup_ms=setup_ms,
        max_plain_difference=diff,
    )


def scaling_scenarios(base: str = "paper-s2") -> list[Scenario]:
    """The paper gait with N in {12, 24, 48, 96} at T = 0.1 s, and T = 0.05, 0.02 s."""
    sc = load(base)
    out = []
    configs = [(n, 0.1) for n in (12, 24, 48, 96)] + [(24, 0.05), (60, 0.02)]
    for N, T in configs:
        g0 = sc.params.gait
        S = round(g0.step_duration / T)
        gait = dataclasses.replace(g0, sample_time=T, horizon=N, footsteps=(S + N - 2) // S)
        params = dataclasses.replace(sc.params, gait=gait)
        out.append(dataclasses.replace(sc, name=f"{base}-N{N}-T{T:g}", params=params))
    return out


def scaling_row(scenario: Scenario, repeat: int = 3) -> ScalingRow:
    mpc = WalkingMPC(scenario.params).prepare()
    simulate(scenario, mpc=mpc)
    runs = [simulate(scenario, mpc=mpc, keep_plans=True) for _ in range(repeat)]
    plain, _ = _plain(mpc, runs[:1])
    g = scenario.params.gait
    pqp = mpc.parametric(0, Side.RIGHT)
    return ScalingRow(
        horizon=g.horizon,
        sample_time=g.sample_time,
        footsteps=g.footsteps,
        variables=pqp.n,
        constraints=pqp.A.shape[0],
        iteration_us=float(np.median(np.concatenate([r.iteration_us for r in runs]))),
        solve_us=float(np.median(np.concatenate([r["solve_us"] for r in runs]))),
        plain_iteration_us=float(np.median(plain)),
    )


def machine() -> dict[str, Any]:
    import os
    from importlib.metadata import version

    return {
        "python": platform.python_version(),
        "machine": platform.machine(),
        "processor": platform.processor() or "unknown",
        "cpus": os.cpu_count(),
        "numpy": np.__version__,
        "daqp": version("daqp"),
    }


def reproduce_simulations(repeat: int = 5) -> tuple[list[float], int]:
    """Wall time [s] of every simulation ``slipwalk reproduce`` runs, from loading the
    scenario files to the finished runs (fresh controllers each time), and the ticks."""
    from ..paper.claims import SCENARIOS

    times, ticks = [], 0
    for _ in range(repeat):
        start = time.perf_counter()
        ticks = sum(simulate(load(name)).n for name in SCENARIOS)
        times.append(time.perf_counter() - start)
    return times, ticks


def run(
    scenarios, solvers=("daqp",), repeat: int = 5, scaling: bool = True, progress=None
) -> BenchResult:
    cases = []
    for sc in scenarios:
        for solver in solvers:
            if progress:
                progress(f"bench {sc.name} / {solver}")
            cases.append(bench_case(sc, solver, repeat if solver == "daqp" else 1))
    rows = []
    if scaling:
        for sc in scaling_scenarios():
            if progress:
                progress(f"scaling {sc.name}")
            rows.append(scaling_row(sc))
    if progress:
        progress("reproduce's simulations")
    times, ticks = reproduce_simulations(repeat)
    return BenchResult(cases, rows, machine(), times, ticks)
