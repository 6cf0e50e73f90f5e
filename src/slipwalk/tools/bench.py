"""Benchmarks: what a user pays per MPC tick, side by side in one run, and how it scales.

Timings are measured, never asserted: this module prints and returns distributions.
Per scenario, on the same ticks and interleaved repeat by repeat (so that a noisy
machine slows every path alike):

* ``plan``: the public [`WalkingMPC.plan`][slipwalk.mpc.controller.WalkingMPC.plan] call
(validation, solve, check, Plan);
* ``loop``: the README's receding-horizon loop around it (``plan()``, the state step,
  ``plan.footsteps``, [`SupportState.advanced`][slipwalk.mpc.gait.SupportState.advanced]), what a
  controller pays;
* ``iteration``: one iteration of [`simulate`][slipwalk.scenario.closed_loop.simulate]'s internal
closed loop;
* ``solve``: the backend call (DAQP's update and solve, with our wrapper);
* ``solver``: the backend's own solve time as it reports it (DAQP ``info["solve_time"]``);
* ``plain``: a deliberately plain path (H, g, A and the bounds assembled from the terms
  every tick, ``daqp.solve`` without a workspace);
* ``c``: the exported C core's ``sw_mpc_plan`` (``slipwalk export-c``, built with ``cc``),
  timed call by call in a C harness on the README loop's ticks, one harness run per round
  (what a C caller pays; skipped without a C compiler; with friction patches the C core
  is told the schedule, the caller's ``mu``).

Further sections (horizon scaling, reproduce's simulations, and those other modules
add) are [`Section`][slipwalk.tools.bench.Section] tables: a title, a header, text rows and their
data for JSON.
"""

from __future__ import annotations

import dataclasses
import platform
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, cast

import numpy as np

from ..mpc import Side, WalkingMPC, initial_support, transition
from ..mpc.qp import build
from ..mpc.terms import Inputs
from ..progress import bar
from ..scenario import Run, Scenario, Walker, load, metrics, simulate
from ..solvers.daqp_backend import solve_once

DEFAULT_SCENARIOS = ("paper-s1-beta", "paper-s1-gamma", "paper-s1-delta-100", "paper-s2")
PATHS = ("plan", "loop", "iteration", "solve", "solver", "plain", "c")  # see the module docstring
PLAIN_TICKS = 60  # ticks of the plain path timed per case (it is slow at long horizons)


def receding_horizon(
    scenario: Scenario, mpc: WalkingMPC, clock: Callable[[], float] = time.perf_counter
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The README's loop over ``scenario`` (its commands, friction preview and pushes).

    Returns (plan_us (K,), loop_us (K,), the final (2, 3) CoM state): the time of each
    ``plan()`` call and of each whole iteration [us]. Terrain patches are not read (the
    README loop has no footstep-dependent friction): use a scenario without them. A
    scenario that turns, starts at a heading or follows a plan takes the yaw rate, the
    landing yaw ([`Plan.landing`][slipwalk.mpc.plan.Plan.landing]) and the plan's footsteps too.
    """
    g = mpc.params.gait
    T, N, K = g.sample_time, g.horizon, scenario.samples
    A, B = transition(T)
    times = np.arange(K + N + 1) * T
    mu_all = scenario.friction.sampled(times)
    mus = [mu_all[k + 1 : k + 1 + N] for k in range(K)]  # the preview, as a controller has it
    pushes = {round(p.t / T): np.array(p.dv) for p in scenario.pushes}
    start = scenario.start
    com, support = np.zeros((2, 3)), initial_support(g, start.x, start.y, start.yaw)
    com[:, 0] = start.x, start.y
    if scenario.turning:
        return _oriented_horizon(scenario, mpc, clock, mus, pushes, com, support)
    plan_us, loop_us = np.empty(K), np.empty(K)
    commands = [scenario.command.at(k * T) for k in range(K)]
    for k in range(K):
        if k in pushes:
            com[:, 1] += pushes[k]
        t0 = clock()
        plan = mpc.plan(com, support, commands[k], mus[k])
        t1 = clock()
        com = com @ A.T + plan.jerk[:, None] * B
        support = support.advanced(g, plan.landing)
        t2 = clock()
        plan_us[k], loop_us[k] = (t1 - t0) * 1e6, (t2 - t0) * 1e6
    return plan_us, loop_us, com


def _oriented_horizon(scenario, mpc, clock, mus, pushes, com, support):
    """[`receding_horizon`][slipwalk.tools.bench.receding_horizon] of a walk that turns or follows a
    plan."""
    g = mpc.params.gait
    T, K, S = g.sample_time, scenario.samples, g.step_samples
    A, B = transition(T)
    commands = [scenario.command.full(k * T) for k in range(K)]
    plan_steps = np.array([(f.x, f.y, f.yaw) for f in scenario.footsteps])
    landed = 0
    mpc.new_walk()
    plan_us, loop_us = np.empty(K), np.empty(K)
    for k in range(K):
        if k in pushes:
            com[:, 1] += pushes[k]
        t0 = clock()
        steps = plan_steps[landed:] if scenario.footsteps else None
        plan = mpc.plan(com, support, commands[k], mus[k], footsteps=steps)
        t1 = clock()
        com = com @ A.T + plan.jerk[:, None] * B
        if support.phase < S - 1 or not scenario.footsteps or landed < len(plan_steps):
            landed += support.phase == S - 1
            support = support.advanced(g, plan.landing)
        else:  # the plan is done: at rest, no foot lifts
            support = dataclasses.replace(support, phase=0)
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
    c_us: dict[str, float] | None = None  # the C core's sw_mpc_plan; None: not timed
    c_note: str = ""  # why the C core was not timed
    c_difference: float = float("nan")  # [m] |final CoM, C - Python| of the README loop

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
            "c_vs_solver": med.get("c", nan) / med["solver"],
            "plan_vs_c": med.get("plan", nan) / med.get("c", nan),
        }

    def _paths(self) -> dict[str, dict[str, float] | None]:
        return {
            "plan": self.plan_us,
            "loop": self.loop_us,
            "iteration": self.iteration_us,
            "solve": self.solve_us,
            "solver": self.solver_us,
            "plain": self.plain_iteration_us,
            "c": self.c_us,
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
        fmt = lambda d: "-" if d is None or not np.isfinite(d["median"]) else f"{d['median']:.1f}"  # noqa: E731
        rows = []
        for c in self.cases:
            r = c.ratios()
            rows.append(
                [c.scenario, c.solver]
                + [fmt(d) for d in c._paths().values()]
                + [_x(r["plan_vs_iteration"]), _x(r["loop_vs_iteration"]),
                   _x(r["plan_vs_solver"]), _x(r["plain_vs_iteration"]), _x(r["c_vs_solver"])]
            )  # fmt: skip
        main = Section(
            "scenarios",
            "Per MPC tick, medians [us], same ticks, measured in this run",
            ["scenario", "solver", *PATHS, "plan/it", "loop/it", "plan/solver", "plain/it",
             "c/solver"],
            rows,
            notes=[
                "plan: WalkingMPC.plan(); loop: the README loop (plan, state step, footsteps, "
                "advanced); it: simulate's iteration;",
                "solve: the backend call; solver: the backend's own solve time; plain: terms "
                "assembled every tick + daqp.solve without a workspace;",
                "c: the exported C core's sw_mpc_plan (slipwalk export-c, cc -O2), timed in a C "
                "harness on the README loop's ticks, in the same rounds",
                *(f"c not timed for {c.scenario}: {c.c_note}" for c in self.cases if c.c_note),
                *(f"c against Python, final CoM of the README loop: at most {d:.1e} m"
                  for d in [max((c.c_difference for c in self.cases if c.c_us), default=None)]
                  if d is not None),
            ],
        )  # fmt: skip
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


class CHarness:
    """The exported C core of a scenario, built with its timing harness
    (``export/templates/sw_bench.c``), in a temporary folder; `round` runs the
    README loop's ticks once after a warm-up run and returns each ``sw_mpc_plan`` call's
    time [us] and the final CoM position."""

    def __init__(self, scenario: Scenario, folder: Path, cache: Path) -> None:
        from ..export import Ticks, build, export_c, program
        from ..export.generate import package_file

        self.ticks = Ticks.of(scenario).text()
        e = export_c(scenario, folder / "export")
        build(e.directory, cache=cache)
        source = folder / "sw_bench.c"
        source.write_text(package_file("templates", "sw_bench.c").read_text(encoding="utf-8"))
        self.exe = program(source, e.directory, folder / "sw_bench")

    def round(self) -> tuple[np.ndarray, np.ndarray]:
        from ..export import run as run_program

        lines = run_program(self.exe, self.ticks, "1").splitlines()
        final = next(line for line in lines if line.startswith("final")).split()[1:]
        ns = [float(line) for line in lines if line[:1].isdigit()]
        return np.array(ns) / 1e3, np.array([float(v) for v in final])


def c_harness(scenario: Scenario, solver: str, folder: Path) -> tuple[CHarness | None, str]:
    """The scenario's [`CHarness`][slipwalk.tools.bench.CHarness], or None and why it is not
    timed."""
    from ..errors import ExportError
    from ..export import compiler

    if solver != "daqp":
        return None, "the C core runs DAQP"
    if compiler() is None:
        return None, "no C compiler (cc and make)"
    try:
        return CHarness(scenario, folder, Path(folder).parent / "daqp-objects"), ""
    except ExportError as exc:
        return None, str(exc)


def bench_case(
    scenario: Scenario, solver: str = "daqp", repeat: int = 5, c_folder: Path | None = None
) -> CaseResult:
    """Time every path of `PATHS` on ``scenario``: ``repeat`` interleaved rounds
    after one warm-up round (caches, allocator, warm starts). ``c_folder``: where to
    build the C core (None: not timed)."""
    start = time.perf_counter()
    mpc = WalkingMPC(scenario.params, solver).prepare()
    setup_ms = (time.perf_counter() - start) * 1e3
    public = (
        not scenario.terrain and scenario.params.step_timing == "fixed"
    )  # plan() refuses adaptive
    harness, c_note = (None, "--no-c") if c_folder is None else (None, "")
    if c_folder is not None:  # with patches, the C core is told the schedule (the caller's mu)
        harness, c_note = c_harness(scenario, solver, c_folder)
    simulate(scenario, mpc=mpc)
    if public:
        receding_horizon(scenario, mpc)
    internal, plan_us, loop_us, c_us = [], [], [], []
    c_difference = float("nan")
    for _ in range(repeat):
        internal.append(_iterations(simulate(scenario, mpc=mpc)))
        if public:
            p, loop, final = receding_horizon(scenario, mpc)
            plan_us.append(p)
            loop_us.append(loop)
        if harness is not None:
            ticks_us, c_final = harness.round()
            c_us.append(ticks_us)
            if public:
                c_difference = float(np.abs(c_final - final[:, 0]).max())
    kept = simulate(scenario, mpc=mpc, keep_plans=True)  # one more, for the parts
    nan = (np.array([np.nan]), float("nan"))
    # the plain path and the build are the axis-aligned ones: not timed for a turning walk
    straight = not scenario.turning
    plain, diff = _plain(mpc, kept) if solver == "daqp" and straight else nan
    dist = metrics.distribution
    return CaseResult(
        scenario=scenario.name,
        solver=solver,
        iterations=sum(len(t) for t in internal),
        iteration_us=dist(np.concatenate(internal)),
        plan_us=dist(np.concatenate(plan_us)) if public else None,
        loop_us=dist(np.concatenate(loop_us)) if public else None,
        build_us=dist(_build_times(mpc, kept) if straight else nan[0]),
        solve_us=dist(kept["solve_us"]),
        solver_us=dist(_solver_own(kept)),
        plain_iteration_us=dist(plain),
        setup_ms=setup_ms,
        max_plain_difference=diff,
        c_us=dist(np.concatenate(c_us)) if c_us else None,
        c_note=c_note if harness is None else "",
        c_difference=c_difference,
    )


SCALING = [(n, 0.1) for n in (12, 24, 48, 96)] + [(24, 0.05), (60, 0.02), (120, 0.01), (160, 0.01)]


def scaling_scenarios(base: str = "paper-s2", duration: float = 12.0) -> list[Scenario]:
    """The paper gait (0.6 s steps) with N in {12, 24, 48, 96} at T = 0.1 s, and finer
    sample times up to N = 160 at T = 0.01 s; ``duration`` [s] of walking each (the
    whole of scenario 2: its second half is steady walking, where warm starts match)."""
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
            row: dict[str, Any] = {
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
        "Horizon scaling (paper-s2 gait, 0.6 s steps, 12 s walks; medians [us])",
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


TURNING_CASES = (
    ("circle-grippy", "sample"),  # the paper's per-sample tracking on a circle
    ("circle-grippy", "stride"),
    ("s-curve-oil", "sample"),  # terrain: friction read under the planned feet
    ("plan-turn-in-place", "sample"),  # a fixed footstep plan (the jerks alone)
)


def straight_twin(scenario: Scenario) -> Scenario:
    """``scenario`` walked straight the paper's way: no yaw rate, no start yaw, no plan,
    per-sample tracking (a plan becomes a 0.4 m/s walk); weights, floor, terrain kept."""
    c = scenario.command
    command = c if not scenario.footsteps else dataclasses.replace(c, vx=(0.4,) * len(c.times))
    return dataclasses.replace(
        scenario,
        name=f"{scenario.name}-straight",
        params=dataclasses.replace(scenario.params, velocity_tracking="sample"),
        command=dataclasses.replace(command, wz=(0.0,) * len(c.times)),
        start=dataclasses.replace(scenario.start, yaw=0.0),
        footsteps=(),
    )


def turning_section(repeat: int = 5, progress: bool | None = None) -> Section:
    """Turning against walking straight (issue 10): each case's median iteration of the
    internal loop and that of its straight twin
    ([`straight_twin`][slipwalk.tools.bench.straight_twin], the axis-aligned fast path), interleaved
    round by round in this run."""
    rows, data = [], []
    with bar(len(TURNING_CASES), "bench: turning", "case", progress) as b:
        for name, tracking in TURNING_CASES:
            sc = load(name)
            sc = dataclasses.replace(
                sc, params=dataclasses.replace(sc.params, velocity_tracking=tracking)
            )
            twin = straight_twin(sc)
            pairs = [
                (sc, WalkingMPC(sc.params).prepare()),
                (twin, WalkingMPC(twin.params).prepare()),
            ]
            for scenario, mpc in pairs:  # warm-up
                simulate(scenario, mpc=mpc)
            times: list[list[np.ndarray]] = [[], []]
            for _ in range(repeat):
                for i, (scenario, mpc) in enumerate(pairs):
                    times[i].append(_iterations(simulate(scenario, mpc=mpc)))
            turn, straight = (float(np.median(np.concatenate(t))) for t in times)
            row = {"scenario": name, "velocity_tracking": tracking, "iteration_us": turn,
                   "straight_iteration_us": straight, "ratio": turn / straight}  # fmt: skip
            data.append(row)
            rows.append([name, tracking, f"{turn:.1f}", f"{straight:.1f}", _x(turn / straight)])
            b.update()
    return Section(
        "turning",
        "Turning against walking straight, internal loop medians [us], same run",
        ["scenario", "tracking", "turning", "straight", "turning/straight"],
        rows,
        {"cases": data},
        [
            "straight: the same scenario without yaw rate, start yaw or plan, per-sample "
            "tracking (the paper's axis-aligned path; a plan's twin walks at 0.4 m/s)"
        ],
    )


def walker_plan_us(scenario: Scenario, mpc: WalkingMPC) -> np.ndarray:
    """(K,) [us] each public [`Walker.plan`][slipwalk.scenario.closed_loop.Walker.plan] call of ``scenario``'s LIPM walk (the loop
    of [`simulate`][slipwalk.scenario.closed_loop.simulate]: its pushes, the state stepped exactly), the controller reset."""
    walker = Walker(scenario, mpc.reset())
    T = scenario.params.gait.sample_time
    pushes = {round(p.t / T): np.array(p.dv) for p in scenario.pushes}
    com = np.zeros(6)
    com[0], com[3] = scenario.start.x, scenario.start.y
    out, clock = np.empty(scenario.samples), time.perf_counter
    while not walker.done:
        if walker.k in pushes:
            com[[1, 4]] += pushes[walker.k]
        t0 = clock()
        walker.plan(com)
        out[walker.k] = (clock() - t0) * 1e6
        com = walker.predict(com)
        walker.end(com)
    return out


class _Counted:
    """`WalkingMPC.solve_timed` of ``mpc``, counting the QPs each tick solves."""

    def __init__(self, mpc: WalkingMPC) -> None:
        self.solve = mpc.solve_timed
        self.solved: list[int] = []

    def __call__(self, theta, side, timings, more=None, fits=None):
        self.solved.append(0)
        return self.solve(theta, side, self._each(timings), more, fits)

    def _each(self, timings):
        for timing in timings:
            self.solved[-1] += 1
            yield timing


TIMING_CASES = (("paper-s2", 0.1), ("push-timing", 0.1), ("paper-s2", 0.05), ("push-timing", 0.05))


def finer(scenario: Scenario, T: float) -> Scenario:
    """``scenario`` at sample time ``T`` [s]: the same timings, horizon (in seconds) and
    step bounds, more samples."""
    g = scenario.params.gait
    if T == g.sample_time:
        return scenario
    S, N = round(g.step_duration / T), round(g.horizon * g.sample_time / T)
    gait = dataclasses.replace(g, sample_time=T, horizon=N, footsteps=(S + N - 2) // S)
    params = dataclasses.replace(scenario.params, gait=gait)
    return dataclasses.replace(scenario, name=f"{scenario.name}-T{T:g}", params=params)


def timing_section(repeat: int = 5, progress: bool | None = None) -> Section:
    """Adaptive step timing against the fixed timing (issue 20): each case's median,
    mean and p99 public per-tick call ([`walker_plan_us`][slipwalk.tools.bench.walker_plan_us]) with ``step_timing =
    "adaptive"``, and with ``"fixed"`` on the same walk without its pushes, interleaved
    round by round in this run; and how many QPs an adaptive tick solved (one while
    undisturbed; every candidate timing after a push)."""
    rows, data = [], []
    with bar(len(TIMING_CASES), "bench: step timing", "case", progress) as b:
        for name, T in TIMING_CASES:
            base = finer(load(name), T)
            pairs = []
            for timing, pushes in (("fixed", ()), ("adaptive", base.pushes)):
                # the fixed reference walks without the pushes: its ticks are never the
                # softened re-solves of a push it loses (push-timing's fixed twin does)
                sc = dataclasses.replace(
                    base, pushes=pushes,
                    params=dataclasses.replace(base.params, step_timing=timing),
                )  # fmt: skip
                pairs.append((sc, WalkingMPC(sc.params).prepare()))
            adaptive = pairs[1][1]
            for scenario, mpc in pairs:  # warm-up (and every QP an escalation uses)
                walker_plan_us(scenario, mpc)
            times: list[list[np.ndarray]] = [[], []]
            for _ in range(repeat):
                for i, (scenario, mpc) in enumerate(pairs):
                    times[i].append(walker_plan_us(scenario, mpc))
            counter = _Counted(adaptive)
            adaptive.solve_timed = counter  # type: ignore[method-assign]
            simulate(pairs[1][0], mpc=adaptive)
            del adaptive.solve_timed
            solved = counter.solved
            fixed, adapt = (np.concatenate(t) for t in times)
            med = lambda a: float(np.median(a))  # noqa: E731
            row: dict[str, Any] = {
                "scenario": name, "sample_time": T, "fixed_us": med(fixed),
                "adaptive_us": med(adapt), "ratio": med(adapt) / med(fixed),
                "mean_ratio": float(adapt.mean() / fixed.mean()),
                "p99_ratio": float(np.percentile(adapt, 99) / np.percentile(fixed, 99)),
                "qps_per_tick": float(np.mean(solved)), "max_qps": int(max(solved)),
                "compared": float(np.mean(np.array(solved) > 1)),
            }  # fmt: skip
            data.append(row)
            rows.append(
                [name, f"{T:g}", f"{row['fixed_us']:.1f}", f"{row['adaptive_us']:.1f}",
                 _x(row["ratio"]), _x(row["mean_ratio"]), _x(row["p99_ratio"]),
                 f"{row['qps_per_tick']:.2f}", str(row["max_qps"]),
                 f"{100 * row['compared']:.0f}%"]
            )  # fmt: skip
            b.update()
    return Section(
        "step_timing",
        "Adaptive step timing against fixed, public Walker.plan() per tick [us], same run",
        ["scenario", "T [s]", "fixed", "adaptive", "median", "mean", "p99", "QPs/tick",
         "max QPs", "compared"],
        rows,
        {"cases": data},
        [
            "median, mean, p99: adaptive / fixed per tick (fixed: the same walk without its "
            "pushes); QPs/tick: QPs an adaptive tick solved, on average and at most; "
            "compared: ticks that solved every candidate timing (a cost rise: the push)"
        ],
    )  # fmt: skip


class _StepRecorder:
    """A walk's ``frame``: the physics state before each control tick and the inputs the
    tick applied (``mj_getState``), to step MuJoCo alone over the same ticks afterwards;
    its own CPU time is kept apart (``cpu``), to be taken off the walk's."""

    def __init__(self, mj: Any) -> None:
        self.mj, self.model, self.cpu = mj, None, 0.0
        self.full = mj.mjtState.mjSTATE_INTEGRATION
        self.inputs = mj.mjtState.mjSTATE_CTRL | mj.mjtState.mjSTATE_XFRC_APPLIED
        self.states: list[np.ndarray] = []
        self.applied: list[np.ndarray] = []

    def __call__(self, model: Any, data: Any, t: float) -> None:
        start = time.process_time()
        mj = self.mj
        if self.model is None:
            self.model = model
            self._nfull = mj.mj_stateSize(model, self.full)
            self._ninputs = mj.mj_stateSize(model, self.inputs)
        state, applied = np.empty(self._nfull), np.empty(self._ninputs)
        mj.mj_getState(model, data, state, self.full)
        mj.mj_getState(model, data, applied, self.inputs)
        self.states.append(state)
        self.applied.append(applied)  # what the previous tick applied
        self.cpu += time.process_time() - start

    def step_alone(self, substeps: int) -> float:
        """[s] CPU time of ``mj_step`` alone (``substeps`` per tick) from each recorded
        state with the inputs its tick applied: the physics of the walk, nothing else."""
        mj, model = self.mj, self.model
        data = mj.MjData(model)
        total = 0.0
        for state, applied in zip(self.states[:-1], self.applied[1:]):
            mj.mj_setState(model, data, state, self.full)
            mj.mj_setState(model, data, applied, self.inputs)
            start = time.process_time()
            for _ in range(substeps):
                mj.mj_step(model, data)
            total += time.process_time() - start
        return total


def humanoid_section(
    scenarios: tuple[str, ...] = ("talos-s2", "g1-walk"), ground: float = 0.56
) -> Section | None:
    """CPU time of humanoid walks without video, as a user pays them (``walk`` of the
    scenario: the MPC in the loop, the whole-body controller, physics, measurements),
    beside MuJoCo's own ``mj_step`` over the same ticks (same model and settings, from each
    tick's recorded state): each of ``scenarios`` (12 s) under torque control, the first
    also under position control, on a floor of ``ground`` everywhere (so that it walks to
    the end). Per control tick: the controller's median, its QP (or IK) solve's, the
    controller outside it, the whole walk's; the walk over ``mj_step``; the real-time
    factor over wall and over CPU time. None without ``slipwalk[humanoid]``."""
    import importlib.util

    if any(importlib.util.find_spec(m) is None for m in ("mujoco", "mink", "cmeel")):
        return None
    from ..physics.humanoid import HumanoidParams, walk
    from ..physics.humanoid.model import mujoco_module
    from ..scenario.schedule import FrictionSchedule

    mj = mujoco_module()
    params = HumanoidParams()
    rows, data = [], {}
    runs = [(name, "torque") for name in scenarios] + [(scenarios[0], "position")]
    for name, controller in runs:
        s = dataclasses.replace(load(name), ground=FrictionSchedule.constant(ground))
        short = dataclasses.replace(s, duration=0.2, friction=FrictionSchedule.constant(ground))
        walk(short, params=params, progress=False, controller=controller)  # model compiled
        recorder = _StepRecorder(mj)
        start, cpu = time.perf_counter(), time.process_time()
        rep = walk(s, params=params, progress=False, controller=controller, frame=recorder)
        wall, cpu = time.perf_counter() - start, time.process_time() - cpu
        loop_cpu = rep.cpu_time - recorder.cpu  # the walk loop, less the recording
        ticks = len(rep.t)
        substeps = round(1.0 / (params.rate_of(controller) * params.simulation.timestep))
        physics = recorder.step_alone(substeps)  # over ticks - 1 ticks
        physics_tick = physics / max(ticks - 1, 1)
        walk_tick = loop_cpu / ticks
        simulated = float(rep.t[-1])
        tick = float(np.median(rep.control_time[:-1]))
        solve = float(np.median(rep.solve_time[:-1]))
        outside = float(np.median(rep.control_time[:-1] - rep.solve_time[:-1]))
        rows.append([
            f"{name} ({controller})", rep.robot, str(ticks),
            f"{1e6 * physics_tick:.0f}", f"{1e6 * solve:.0f}", f"{1e6 * outside:.0f}",
            f"{1e6 * tick:.0f}", f"{1e6 * walk_tick:.0f}", f"{walk_tick / physics_tick:.1f}",
            f"{simulated / wall:.2f}", f"{simulated / cpu:.2f}", str(rep.fell),
        ])  # fmt: skip
        data[f"{name}/{controller}"] = {
            "robot": rep.robot, "controller": controller, "simulated_s": simulated,
            "walk_s": wall, "cpu_s": cpu, "loop_cpu_s": loop_cpu,
            "realtime_factor": simulated / wall, "cpu_realtime_factor": simulated / cpu,
            "ticks": ticks, "rate_hz": params.rate_of(controller),
            "mj_step_tick_s": physics_tick, "walk_tick_s": walk_tick,
            "walk_over_mj_step": walk_tick / physics_tick,
            "controller_tick_s": tick, "solver_s": solve, "outside_solver_s": outside,
            "fell": rep.fell,
        }  # fmt: skip
    data["torque"] = data[f"{scenarios[0]}/torque"]  # the keys of before: Talos
    data["position"] = data[f"{scenarios[0]}/position"]
    return Section(
        "humanoid",
        f"humanoid walks on mu {ground:g} (no video), the MPC in the loop; per control tick [us], "
        "CPU time for mj_step and the walk, medians of the controller's own clock",
        ["walk", "robot", "ticks", "mj_step", "QP or IK", "controller outside it",
         "controller", "whole walk", "walk / mj_step", "real-time factor", "(CPU time)",
         "fell"],
        rows,
        data,
        notes=[
            "whole walk: the walk loop's CPU time per tick (slipwalk.physics.humanoid.walk: "
            "the MPC re-planning every sample from the measured state, the whole-body "
            "controller every tick (torque: one inverse-dynamics QP, DAQP; position: DCM "
            "feedback and mink IK), the MuJoCo steps, contact forces and fall checks); "
            "mj_step: MuJoCo alone, the same model and settings, stepped from each tick's "
            "recorded state with the inputs that tick applied, CPU time, the same run; "
            "controller, QP or IK, and the controller outside it: medians over the walk of "
            "the controller's clock (wall time per tick, robust to a busy machine); the "
            "real-time factors over the whole call, start pose and settling included; the "
            "model is compiled once per process (a 0.2 s walk first, not timed); physics "
            f"step {1e3 * params.simulation.timestep:g} ms"
        ],
    )  # fmt: skip


BENCH_SWEEP = """
base = "paper-s2"
[set]
duration = 12.0
"gait.footsteps" = 3
[grid]
"gait.single_support" = [0.3, 0.4, 0.5, 0.7]
vx = [1.0, 1.5, 2.0]
mu = [0.1, 0.125, 0.15, 0.175, 0.2, 0.225, 0.25, 0.275, 0.3, 0.35, 0.4, 0.5, 0.6, 0.7]
"""  # 168 points of 120 samples: the envelope's grid at three commands


def sweep_section(workers: int = 2, progress: bool | None = None) -> Section:
    """Points per second of a sweep (`BENCH_SWEEP`) run by
    [`slipwalk.sweep.run`][slipwalk.sweep.run] in this process and on a local Dask cluster of
    ``workers`` processes (already up; its start-up is timed apart), their ratio, and a point's
    overhead against its closed loop (on every fourth point: ``run_point`` beside ``simulate`` with
    a reused controller)."""
    import os
    import tempfile
    import tomllib
    from pathlib import Path

    import pyarrow.parquet  # noqa: F401  (imported once per process, not a cost per point)

    from .. import sweep
    from ..sweep.executor import _distributed, _local_cluster

    spec = sweep.parse_sweep(tomllib.loads(BENCH_SWEEP), "<bench>")
    with tempfile.TemporaryDirectory() as tmp:
        serial = sweep.run(spec, Path(tmp) / "serial", workers=1, progress=progress)
        in_points = float(sweep.read(serial.results)["point_time_s"].sum())
        start = time.perf_counter()
        cluster = _local_cluster(_distributed(), workers)
        startup = time.perf_counter() - start
        try:
            address = cluster.scheduler_address
            parallel = sweep.run(spec, Path(tmp) / "dask", scheduler=address, progress=progress)
            on_workers = float(sweep.read(parallel.results)["point_time_s"].median())
        finally:
            cluster.close()
        on_here = float(sweep.read(serial.results)["point_time_s"].median())
    # a point against its closed loop, interleaved on the same points (a noisy machine
    # slows both alike): run_point (scenario, controller reset, run, metrics) vs simulate
    from ..sweep.runner import run_point

    mpcs: dict[Any, WalkingMPC] = {}
    runs, points = [], []
    for p in range(0, len(spec), 4):
        scenario = spec.scenario(p)
        mpc = mpcs.setdefault(scenario.params, WalkingMPC(scenario.params)).reset()
        begin = time.perf_counter()
        simulate(scenario, mpc=mpc)
        middle = time.perf_counter()
        run_point(spec, p)
        points.append(time.perf_counter() - middle)
        runs.append(middle - begin)
    run_ms = float(np.median(runs)) * 1e3
    extra_ms = float(np.median(np.subtract(points, runs))) * 1e3
    per_point_ms = 1e3 / serial.rate
    driver_ms = (serial.elapsed_s - in_points) / serial.points * 1e3  # same run
    ratio = parallel.rate / serial.rate
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    data = {
        "points": serial.points,
        "serial_points_per_s": serial.rate,
        "dask_points_per_s": parallel.rate,
        "workers": workers,
        "ratio": ratio,
        "cluster_startup_s": startup,
        "run_ms": run_ms,
        "point_extra_ms": extra_ms,
        "driver_ms_per_point": driver_ms,
        "serial_ms_per_point": per_point_ms,
        "load_average": load,
        "point_ms_here": on_here * 1e3,
        "point_ms_on_workers": on_workers * 1e3,
    }
    return Section(  # fmt: skip
        "sweep",
        f"Sweep of {serial.points} points (12 s walks) by slipwalk.sweep.run, checks and "
        "files included",
        [
            "where",
            "points/s",
            "ratio",
            "ms/point",
            "run [ms]",
            "point extra [ms]",
            "driver [ms/point]",
        ],
        [
            [
                "this process",
                f"{serial.rate:.1f}",
                "1.00x",
                f"{per_point_ms:.1f}",
                f"{run_ms:.1f}",
                f"{extra_ms:.2f} ({extra_ms / run_ms:.0%})",
                f"{driver_ms:.2f}",
            ],
            [
                f"Dask, {workers} local workers",
                f"{parallel.rate:.1f}",
                _x(ratio),
                f"{1e3 / parallel.rate:.1f}",
                "",
                "",
                "",
            ],
        ],
        data,
        notes=[
            f"Dask: the cluster already up (its start-up, {startup:.1f} s, is paid once per "
            "--workers call); run: the closed loop (simulate, reused controller); point "
            "extra: the rest of a point (scenario, metrics), timed beside it; driver: the "
            "rest of the serial sweep per point (checks, files)",
            f"load average during the bench: {load:.1f} on {os.cpu_count()} cores; a point "
            f"took {on_here * 1e3:.1f} ms here, {on_workers * 1e3:.1f} ms on a worker (other "
            "work on the machine slows the workers and lowers the ratio)",
        ],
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
    sweeps: bool = True,
    humanoid: bool = True,
    c: bool = True,
) -> BenchResult:
    """Every case of ``scenarios`` x ``solvers`` (``c``: with the exported C core, where
    a C compiler is found), then the scaling, reproduce and sweep sections (the sweep one
    only with ``dask.distributed`` installed) and the humanoid's (only with
    ``slipwalk[humanoid]``)."""
    import tempfile

    cases = []
    with (
        tempfile.TemporaryDirectory(prefix="slipwalk-bench-c-") as tmp,
        bar(len(scenarios) * len(solvers), "bench: scenarios", "case", progress) as b,
    ):
        for i, sc in enumerate(scenarios):
            for solver in solvers:
                b.set_postfix_str(f"{sc.name} / {solver}")
                folder = Path(tmp) / f"{i}-{solver}" if c else None
                cases.append(bench_case(sc, solver, repeat if solver == "daqp" else 1, folder))
                b.update()
    sections = [scaling_section(progress=progress)] if scaling else []
    sections.append(turning_section(repeat, progress))
    sections.append(timing_section(repeat, progress))
    sections.append(reproduce_section(repeat))
    if sweeps and _has_dask():
        sections.append(sweep_section(progress=progress))
    walked = humanoid_section() if humanoid else None
    if walked is not None:
        sections.append(walked)
    return BenchResult(cases, sections, machine())


def _has_dask() -> bool:
    import importlib.util

    return importlib.util.find_spec("distributed") is not None
