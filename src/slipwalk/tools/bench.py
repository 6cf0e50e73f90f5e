"""Benchmarks: what a user pays per MPC tick, side by side in one run, and how it scales.

Timings are measured, never asserted: this module prints and returns distributions.
Per scenario, on the same ticks and interleaved repeat by repeat (so that a noisy
machine slows every path alike):

* ``plan``: the public :meth:`WalkingMPC.plan` call (validation, solve, check, Plan);
* ``loop``: the README's receding-horizon loop around it (``plan()``, the state step,
  ``plan.footsteps``, :meth:`SupportState.advanced`), what a controller pays;
* ``iteration``: one iteration of :func:`simulate`'s internal closed loop;
* ``solve``: the backend call (DAQP's update and solve, with our wrapper);
* ``solver``: the backend's own solve time as it reports it (DAQP ``info["solve_time"]``);
* ``plain``: a deliberately plain path (H, g, A and the bounds assembled from the terms
  every tick, ``daqp.solve`` without a workspace).

Further sections (horizon scaling, reproduce's simulations, and those other modules
add) are :class:`Section` tables: a title, a header, text rows and their data for JSON.
"""

from __future__ import annotations

import dataclasses
import platform
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, cast

import numpy as np

from ..mpc import Side, WalkingMPC, initial_support, transition
from ..mpc.qp import build
from ..mpc.terms import Inputs
from ..progress import bar
from ..scenario import Run, Scenario, load, metrics, simulate
from ..solvers.daqp_backend import solve_once

DEFAULT_SCENARIOS = ("paper-s1-beta", "paper-s1-gamma", "paper-s1-delta-100", "paper-s2")
PATHS = ("plan", "loop", "iteration", "solve", "solver", "plain")  # see the module docstring
PLAIN_TICKS = 60  # ticks of the plain path timed per case (it is slow at long horizons)


def receding_horizon(
    scenario: Scenario, mpc: WalkingMPC, clock: Callable[[], float] = time.perf_counter
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The README's loop over ``scenario`` (its commands, friction preview and pushes).

    Returns (plan_us (K,), loop_us (K,), the final (2, 3) CoM state): the time of each
    ``plan()`` call and of each whole iteration [us]. Terrain patches are not read (the
    README loop has no footstep-dependent friction): use a scenario without them.
    """
    g = mpc.params.gait
    T, N, K = g.sample_time, g.horizon, scenario.samples
    A, B = transition(T)
    times = np.arange(K + N + 1) * T
    mu_all = scenario.friction.sampled(times)
    mus = [mu_all[k + 1 : k + 1 + N] for k in range(K)]  # the preview, as a controller has it
    commands = [scenario.command.at(k * T) for k in range(K)]
    pushes = {round(p.t / T): np.array(p.dv) for p in scenario.pushes}
    com, support = np.zeros((2, 3)), initial_support(g)
    plan_us, loop_us = np.empty(K), np.empty(K)
    for k in range(K):
        if k in pushes:
            com[:, 1] += pushes[k]
        t0 = clock()
        plan = mpc.plan(com, support, commands[k], mus[k])
        t1 = clock()
        com = com @ A.T + plan.jerk[:, None] * B
        support = support.advanced(g, tuple(plan.footsteps[0]))
        t2 = clock()
        plan_us[k], loop_us[k] = (t1 - t0) * 1e6, (t2 - t0) * 1e6
    return plan_us, loop_us, com


@dataclass
class CaseResult:
    """Timings of one scenario with one solver, pooled over the repeats; all in [us].

    Each ``*_us`` field is a distribution (``median, p90, p99, max, mean``) over every
    tick timed; ``plan_us`` and ``loop_us`` are None where the public path was not timed
    (a scenario with terrain patches).
    """

    scenario: str
    solver: str
    iterations: int  # MPC iterations of the internal loop timed
    iteration_us: dict[str, float]
    plan_us: dict[str, float] | None
    loop_us: dict[str, float] | None
    build_us: dict[str, float]
    solve_us: dict[str, float]
    solver_us: dict[str, float]
    plain_iteration_us: dict[str, float]
    setup_ms: float  # [ms] precomputing every phase's QP and workspace
    max_plain_difference: float  # [-] max |u_fast - u_plain| over the ticks timed

    @property
    def speedup_vs_plain(self) -> float:
        return self.plain_iteration_us["median"] / self.iteration_us["median"]

    def ratios(self) -> dict[str, float]:
        """Ratios of medians: the public path against the internal loop, and the
        overhead above the solver."""
        med = {k: v["median"] for k, v in self._paths().items() if v is not None}
        nan = float("nan")
        it = med["iteration"]
        return {
            "plan_vs_iteration": med.get("plan", nan) / it,
            "loop_vs_iteration": med.get("loop", nan) / it,
            "iteration_vs_solve": it / med["solve"],
            "plan_vs_solver": med.get("plan", nan) / med["solver"],
            "plain_vs_iteration": med["plain"] / it,
        }

    def _paths(self) -> dict[str, dict[str, float] | None]:
        return {
            "plan": self.plan_us,
            "loop": self.loop_us,
            "iteration": self.iteration_us,
            "solve": self.solve_us,
            "solver": self.solver_us,
            "plain": self.plain_iteration_us,
        }

    def to_dict(self) -> dict[str, Any]:
        d = dataclasses.asdict(self)
        d["speedup_vs_plain"] = self.speedup_vs_plain
        d["iterations_per_second"] = 1e6 / self.iteration_us["median"]
        d["ratios"] = self.ratios()
        return d


@dataclass
class Section:
    """A table of the benchmark: printed as aligned text, kept as data for ``--json``."""

    name: str  # key in the JSON file
    title: str
    header: list[str]
    rows: list[list[str]]
    data: Any = None
    notes: list[str] = field(default_factory=list)

    def table(self) -> str:
        width = [max(len(r[i]) for r in [self.header, *self.rows]) for i in range(len(self.header))]
        line = lambda r: "  ".join(  # noqa: E731
            c.ljust(w) if i == 0 else c.rjust(w) for i, (c, w) in enumerate(zip(r, width))
        )
        return "\n".join([self.title, line(self.header), *map(line, self.rows), *self.notes])


@dataclass
class BenchResult:
    cases: list[CaseResult]
    sections: list[Section] = field(default_factory=list)
    machine: dict[str, Any] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        """Stable keys: ``scenarios.<name>.<path>_us.median`` (and ``.p90 .p99 .max``),
        ``scenarios.<name>.ratios``, ``scenarios.<name>.solvers.<solver>``, one key per
        section."""
        per: dict[str, Any] = {}
        for c in self.cases:
            entry = per.setdefault(c.scenario, {**c.to_dict(), "solvers": {}})
            entry["solvers"][c.solver] = c.to_dict()
        out = {"machine": self.machine, "scenarios": per}
        out.update({s.name: s.data for s in self.sections})
        return out

    def table(self) -> str:
        fmt = lambda d: "-" if d is None else f"{d['median']:.1f}"  # noqa: E731
        rows = []
        for c in self.cases:
            r = c.ratios()
            rows.append(
                [c.scenario, c.solver]
                + [fmt(d) for d in c._paths().values()]
                + [_x(r["plan_vs_iteration"]), _x(r["loop_vs_iteration"]),
                   _x(r["plan_vs_solver"]), _x(r["plain_vs_iteration"])]
            )  # fmt: skip
        main = Section(
            "scenarios",
            "Per MPC tick, medians [us], same ticks, measured in this run",
            ["scenario", "solver", *PATHS, "plan/it", "loop/it", "plan/solver", "plain/it"],
            rows,
            notes=[
                "plan: WalkingMPC.plan(); loop: the README loop (plan, state step, footsteps, "
                "advanced); it: simulate's iteration;",
                "solve: the backend call; solver: the backend's own solve time; plain: terms "
                "assembled every tick + daqp.solve without a workspace",
            ],
        )
        return "\n\n".join(s.table() for s in [main, *self.sections])


def _x(r: float) -> str:
    return f"{r:.2f}x" if np.isfinite(r) else "-"


def _plain(mpc: WalkingMPC, run: Run) -> tuple[np.ndarray, float]:
    """Per-tick time of the plain path on ``PLAIN_TICKS`` ticks of ``run`` spread over
    it, and its largest difference to the fast path's decision vector."""
    times, diff = [], 0.0
    plans = run.plans[:: max(1, len(run.plans) // PLAIN_TICKS)]
    for plan in plans:
        ctx = mpc.context(plan.ctx.phase, plan.ctx.side)
        start = time.perf_counter()
        qp = build(ctx, Inputs.from_theta(plan.theta))
        sol = solve_once(qp.H, qp.g, qp.A, qp.lb, qp.ub)
        x = cast(np.ndarray, sol.x)
        x[ctx.jerk_index]  # what a controller would read
        times.append((time.perf_counter() - start) * 1e6)
        diff = max(diff, float(np.abs(x - plan.u).max()))
    return np.array(times), diff


def _build_times(mpc: WalkingMPC, run: Run) -> np.ndarray:
    out = []
    clock = time.perf_counter
    for plan in run.plans:
        pqp = mpc.parametric(plan.ctx.phase, plan.ctx.side)
        start = clock()
        pqp.data(plan.theta)
        out.append((clock() - start) * 1e6)
    return np.array(out)


def _iterations(run: Run) -> np.ndarray:
    """[us] the time of each iteration of ``run``'s closed loop."""
    assert run.iteration_us is not None  # simulate always times its loop
    return run.iteration_us


def _solver_own(run: Run) -> np.ndarray:
    """[us] the backend's own solve time of each tick, where it reports one."""
    own = [
        p.solution.raw.get("solve_time") if p.solution is not None and isinstance(p.solution.raw, dict) else None
        for p in run.plans
    ]  # fmt: skip
    vals = [v for v in own if v is not None]
    return np.array(vals) * 1e6 if vals else np.array([np.nan])


def bench_case(scenario: Scenario, solver: str = "daqp", repeat: int = 5) -> CaseResult:
    """Time every path of :data:`PATHS` on ``scenario``: ``repeat`` interleaved rounds
    after one warm-up round (caches, allocator, warm starts)."""
    start = time.perf_counter()
    mpc = WalkingMPC(scenario.params, solver).prepare()
    setup_ms = (time.perf_counter() - start) * 1e3
    public = not scenario.terrain
    simulate(scenario, mpc=mpc)
    if public:
        receding_horizon(scenario, mpc)
    internal, plan_us, loop_us = [], [], []
    for _ in range(repeat):
        internal.append(_iterations(simulate(scenario, mpc=mpc)))
        if public:
            p, loop, _ = receding_horizon(scenario, mpc)
            plan_us.append(p)
            loop_us.append(loop)
    kept = simulate(scenario, mpc=mpc, keep_plans=True)  # one more, for the parts
    plain, diff = _plain(mpc, kept) if solver == "daqp" else (np.array([np.nan]), float("nan"))
    dist = metrics.distribution
    return CaseResult(
        scenario=scenario.name,
        solver=solver,
        iterations=sum(len(t) for t in internal),
        iteration_us=dist(np.concatenate(internal)),
        plan_us=dist(np.concatenate(plan_us)) if public else None,
        loop_us=dist(np.concatenate(loop_us)) if public else None,
        build_us=dist(_build_times(mpc, kept)),
        solve_us=dist(kept["solve_us"]),
        solver_us=dist(_solver_own(kept)),
        plain_iteration_us=dist(plain),
        setup_ms=setup_ms,
        max_plain_difference=diff,
    )


SCALING = [(n, 0.1) for n in (12, 24, 48, 96)] + [(24, 0.05), (60, 0.02), (120, 0.01), (160, 0.01)]


def scaling_scenarios(base: str = "paper-s2", duration: float = 6.0) -> list[Scenario]:
    """The paper gait (0.6 s steps) with N in {12, 24, 48, 96} at T = 0.1 s, and finer
    sample times up to N = 160 at T = 0.01 s; ``duration`` [s] of walking each."""
    sc = load(base)
    out = []
    for N, T in SCALING:
        g0 = sc.params.gait
        S = round(g0.step_duration / T)
        gait = dataclasses.replace(g0, sample_time=T, horizon=N, footsteps=(S + N - 2) // S)
        params = dataclasses.replace(sc.params, gait=gait)
        name = f"{base}-N{N}-T{T:g}"
        out.append(dataclasses.replace(sc, name=name, params=params, duration=duration))
    return out


def _check_times(mpc: WalkingMPC, run: Run) -> np.ndarray:
    out = []
    clock = time.perf_counter
    for plan in run.plans:
        assert plan.qp is not None
        start = clock()
        np.maximum.reduce(plan.qp.excess(plan.u))
        out.append((clock() - start) * 1e6)
    return np.array(out)


def scaling_section(repeat: int = 3, progress: bool | None = None) -> Section:
    """Horizon scaling: where an iteration's time goes as N grows (medians [us])."""
    rows, data = [], []
    scenarios = scaling_scenarios()
    with bar(len(scenarios), "bench: horizon scaling", "case", progress) as b:
        for sc in scenarios:
            mpc = WalkingMPC(sc.params).prepare()
            simulate(sc, mpc=mpc)
            runs = [simulate(sc, mpc=mpc, keep_plans=True) for _ in range(repeat)]
            plain, _ = _plain(mpc, runs[0])
            g = sc.params.gait
            pqp = mpc.parametric(0, Side.RIGHT)
            med = lambda a: float(np.median(a))  # noqa: E731
            row = {
                "horizon": g.horizon,
                "sample_time": g.sample_time,
                "footsteps": g.footsteps,
                "variables": pqp.n,
                "constraints": pqp.A.shape[0],
                "workspaces": 2 * g.step_samples,
                "iteration_us": med(np.concatenate([_iterations(r) for r in runs])),
                "solve_us": med(np.concatenate([r["solve_us"] for r in runs])),
                "solver_us": med(_solver_own(runs[0])),
                "build_us": med(_build_times(mpc, runs[0])),
                "check_us": med(_check_times(mpc, runs[0])),
                "plain_iteration_us": med(plain),
            }
            data.append(row)
            rows.append(
                [f"{row['horizon']}", f"{row['sample_time']:.2f}", f"{row['footsteps']}",
                 f"{row['variables']}", f"{row['constraints']}", f"{row['workspaces']}"]
                + [f"{row[k]:.1f}" for k in ("iteration_us", "solve_us", "solver_us",
                                             "build_us", "check_us", "plain_iteration_us")]
                + [_x(row["plain_iteration_us"] / row["iteration_us"])]
            )  # fmt: skip
            b.update()
    t01 = [r for r in data if abs(r["sample_time"] - 0.1) < 1e-12]
    slope = float(
        np.polyfit(
            np.log([r["horizon"] for r in t01]), np.log([r["iteration_us"] for r in t01]), 1
        )[0]
    )
    return Section(
        "scaling",
        "Horizon scaling (paper-s2 gait, 0.6 s steps, 6 s walks; medians [us])",
        ["N", "T [s]", "m", "vars", "rows", "models", "iteration", "solve", "solver", "build",
         "check", "plain", "plain/it"],
        rows,
        {"rows": data, "growth_exponent_T0.1": slope},
        [
            f"growth with N at T = 0.1 s: iteration ~ N^{slope:.2f}; models: one solver "
            "workspace per (phase, side); build: g and the bounds; check: every row's residual"
        ],
    )  # fmt: skip


def reproduce_section(repeat: int = 5) -> Section:
    """Wall time [s] of every simulation ``slipwalk reproduce`` runs, from loading the
    scenario files to the finished runs (fresh controllers each time)."""
    from ..paper.claims import SCENARIOS

    times, ticks = [], 0
    for _ in range(repeat):
        start = time.perf_counter()
        ticks = sum(simulate(load(name)).n for name in SCENARIOS)
        times.append(time.perf_counter() - start)
    d = metrics.distribution(np.array(times))
    return Section(
        "reproduce_simulations",
        "slipwalk reproduce's simulations (loading and setup included, no plotting) [s]",
        ["runs", "MPC iterations", "median", "max", "repeats"],
        [[str(len(SCENARIOS)), str(ticks), f"{d['median']:.3f}", f"{d['max']:.3f}", str(repeat)]],
        {"seconds": d, "iterations": ticks},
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


def run(
    scenarios,
    solvers=("daqp",),
    repeat: int = 5,
    scaling: bool = True,
    progress: bool | None = None,
) -> BenchResult:
    """Every case of ``scenarios`` x ``solvers``, then the scaling and reproduce sections."""
    cases = []
    with bar(len(scenarios) * len(solvers), "bench: scenarios", "case", progress) as b:
        for sc in scenarios:
            for solver in solvers:
                b.set_postfix_str(f"{sc.name} / {solver}")
                cases.append(bench_case(sc, solver, repeat if solver == "daqp" else 1))
                b.update()
    sections = [scaling_section(progress=progress)] if scaling else []
    sections.append(reproduce_section(repeat))
    return BenchResult(cases, sections, machine())
