"""The C export (issues 21 and 26): the tables are the controller's own QPs, the command
line writes and refuses like every other, and where ``cc`` exists the exported library
builds with ``-std=c99 -Wall -Werror``, its receding-horizon loop (examples/c) gives
Python's ``plan()`` loop to 1e-9 m / 1e-9 rad over every bundled scenario (turning, stride
tracking, footstep plans, adaptive step timing) through a whole walk with a friction drop,
on degraded ticks and with a solver that always fails, it rejects bad input with a
negative code, and its per-tick function allocates nothing and makes no system call."""

import ctypes
import dataclasses
import math
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from slipwalk import MPCParams, Side, SupportState, WalkingMPC, cli, load, transition
from slipwalk.export import (
    STATUS,
    Ticks,
    Walk,
    build,
    compiler,
    export_c,
    program,
    reference_walk,
    run,
)
from slipwalk.export.tables import Clock, Sparse, Tables
from slipwalk.mpc.fallback import stop_in_place
from slipwalk.mpc.soften import SOFT_BLOCKS
from slipwalk.mpc.timing import StepClock
from slipwalk.scenario import bundled

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "examples" / "c" / "receding_horizon.c"
NO_ALLOC = Path(__file__).parent / "c" / "no_alloc.c"
TOL = 1e-9  # [m], [rad] the agreement

needs_cc = pytest.mark.skipif(compiler() is None, reason="no C compiler (cc and make)")


def _params(name, **changes):
    sc = load(name)
    gait, robot = changes.pop("gait", {}), changes.pop("robot", {})
    params = dataclasses.replace(
        sc.params,
        gait=dataclasses.replace(sc.params.gait, **gait),
        robot=dataclasses.replace(sc.params.robot, **robot),
        **changes,
    )
    return dataclasses.replace(sc, params=params)


def _oriented_theta(theta, N, m):
    """The oriented parameter vector of a straight tick: the command as every sample's
    reference, no plan."""
    out = np.zeros(10 + 3 * N + 2 * m)
    out[:10] = theta[:10]
    out[10 : 10 + 2 * N] = np.repeat(theta[10:12], N)
    out[10 + 2 * N : 10 + 3 * N] = theta[12:]
    return out


def test_tables_are_the_controllers_prepared_qps():
    """Every number the C holds is read from WalkingMPC's own QPs: a key is its oriented QP
    (with zero yaws, the straight path's QP of the same tick), its softened rows soften()'s
    blocks, its last resort stop_in_place()'s, on real ticks of paper-s2."""
    sc = _params("paper-s2", terminal_constraint=True)
    tables = Tables.of(sc.params)
    mpc = WalkingMPC(sc.params)
    g = sc.params.gait
    N, m = g.horizon, g.footsteps
    rng = np.random.default_rng(3)
    for phase in (0, 3):
        for s, side in enumerate((Side.RIGHT, Side.LEFT)):
            key = tables.keys[tables.command[phase, s]]
            oqp = mpc.horizon_keys.command(phase, int(side)).oriented()
            assert np.array_equal(key.S, oqp.S) and np.array_equal(key.P, oqp.P)
            assert np.array_equal(key.H, oqp.H) and np.array_equal(key.Q, oqp.Q)
            assert np.array_equal(Sparse.of(key.P).dense(), key.P)
            pqp = mpc.parametric(phase, side)
            assert np.array_equal(key.P, pqp.A) and np.array_equal(key.H, pqp.H)
            theta = np.concatenate([rng.normal(size=12) * 0.1, np.full(N, 0.4)])
            qp = pqp.qp(theta)
            r = key.S @ _oriented_theta(theta, N, m) + key.s0
            n, k = key.n, key.k
            np.testing.assert_allclose(r[:n], qp.g, rtol=0, atol=1e-11)
            np.testing.assert_allclose(r[n + 2 * k : n + 3 * k] - r[n : n + k], qp.lb, atol=1e-11)
            soft = np.zeros(k, dtype=bool)
            for b in qp.blocks:
                soft[b.start : b.stop] = b.name.startswith(SOFT_BLOCKS)
            assert np.array_equal(key.soft, soft)
            want = stop_in_place(mpc.context(phase, side), theta)
            np.testing.assert_allclose(key.F @ theta + key.f0, want, rtol=0, atol=1e-12)
            np.testing.assert_allclose(key.Hinv @ key.H, np.eye(n), atol=1e-6)


def test_the_step_clocks_decisions_are_the_clocks():
    """Adaptive timing's candidates, their order and the clock's next state are
    StepClock's own, in every state it reaches."""
    params = load("push-timing").params
    clock = Clock.of(params)
    g = params.gait
    for state in range(len(clock.first) - 1):
        cands = clock.candidate[clock.first[state] : clock.first[state + 1]]
        assert len(cands) >= 1
    for phase in range(g.step_samples):  # every start: the first candidate is the planned timing
        first = clock.first[clock.start[phase]]
        assert clock.timings[clock.candidate[first]] == next(StepClock(g, phase).candidates())
    tables = Tables.of(params)
    assert tables.timed is not None and len(tables.keys) > 2 * g.step_samples


def test_every_mode_is_exported(tmp_path):
    """Stride tracking, adaptive step timing, world-frame polygons: each export says so in
    its header; a scenario with a footstep plan exports the plan's keys."""
    base = MPCParams()
    for change, flag in (
        (dict(velocity_tracking="stride"), "SW_STRIDE 1"),
        (dict(step_timing="adaptive"), "SW_ADAPTIVE 1"),
        (dict(cone=dataclasses.replace(base.cone, orientation="world")), "SW_WORLD 1"),
    ):
        e = export_c(dataclasses.replace(base, **change), tmp_path / flag.split()[0])
        assert f"#define {flag} " in (e.directory / "sw_data.h").read_text()
    e = export_c("plan-turn-in-place", tmp_path / "plan")
    assert e.plans and "#define SW_PLANS 1 " in (e.directory / "sw_data.h").read_text()


def test_export_c_says_what_the_caller_gives(tmp_path, capsys):
    """A scenario whose estimator runs on line exports its MPC and says in one line that
    the estimate is the caller's mu input; a turning or stride scenario exports without a
    word on stderr (issue 26: no warning followed by an error)."""
    assert cli.main(["export-c", "unknown-ice", "--out", str(tmp_path / "ice")]) == 0
    out, err = capsys.readouterr()
    notes = [line for line in out.splitlines() if line.startswith("note:")]
    assert len(notes) == 1 and "the estimate is the caller's mu input" in notes[0], out
    assert err == ""
    for name in ("talos-turn", "circle-grippy", "push-timing", "plan-turn-in-place"):
        assert cli.main(["export-c", name, "--out", str(tmp_path / name)]) == 0, name
        out, err = capsys.readouterr()
        assert err == "" and "note:" not in out, (name, err)
    assert cli.main(["export-c", "slippery-patch", "--out", str(tmp_path / "patch")]) == 0
    out, err = capsys.readouterr()
    assert err == "" and sum(line.startswith("note:") for line in out.splitlines()) == 1
    assert (
        "mu input" in out and "Left to the caller" in (tmp_path / "patch" / "README.md").read_text()
    )


def test_export_c_writes_and_never_overwrites(tmp_path, capsys):
    out = tmp_path / "s2"
    assert cli.main(["export-c", "paper-s2", "--out", str(out)]) == 0
    said = capsys.readouterr().out
    assert "SW_N = 12" in said and f"make -C {out}" in said
    names = {p.relative_to(out).as_posix() for p in out.rglob("*") if p.is_file()}
    assert {"slipwalk_mpc.h", "slipwalk_mpc.c", "sw_data.c", "sw_data.h", "Makefile",
            "README.md", "daqp/LICENSE", "daqp/VERSION", "daqp/src/daqp.c",
            "daqp/include/api.h"} <= names  # fmt: skip
    assert "MIT License" in (out / "daqp" / "LICENSE").read_text()
    makefile = (out / "Makefile").read_text()
    assert "CFLAGS = -std=c99 -Wall -Werror -O3" in makefile
    assert "#define SW_N 12" in (out / "slipwalk_mpc.h").read_text()
    mine = out / "notes.txt"
    mine.write_text("mine")
    assert cli.main(["export-c", "paper-s2", "--out", str(out)]) == 5
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "not empty" in err and "--force" in err
    assert cli.main(["export-c", "paper-s1-beta", "--out", str(out), "--force"]) == 0
    assert mine.read_text() == "mine" and "paper-s1-beta" in (out / "README.md").read_text()


# --- with a C compiler ---------------------------------------------------------------


class _Exports:
    """Every export the tests build, built once per session (with DAQP's objects cached)."""

    def __init__(self, root: Path) -> None:
        self.root, self.done = root, {}

    def get(self, scenario, flags=(), target="all"):
        key = (repr(scenario), flags, target)
        if key not in self.done:
            folder = self.root / f"e{len(self.done)}"
            e = export_c(scenario, folder / "export")
            lib = build(e.directory, target, cache=self.root / "daqp-objects", flags=flags)
            exe = program(EXAMPLE, e.directory, folder / "walk") if target == "all" else lib
            self.done[key] = (e, exe)
        return self.done[key]


@pytest.fixture(scope="session")
def exports(tmp_path_factory):
    return _Exports(tmp_path_factory.mktemp("exports"))


def _agree(c: Walk, py: Walk):
    d = c.difference(py)
    assert d["status_mismatches"] == 0 and d["remaining_mismatches"] == 0, d
    assert d["com"] <= TOL and d["footsteps"] <= TOL and d["yaw"] <= TOL, d
    return d


def _walk(exports, scenario, ticks, flags=(), solver="daqp"):
    e, exe = exports.get(scenario, flags)
    c = Walk.parse(run(exe, ticks.text()), e.footsteps)
    assert len(c.status) == ticks.n
    return c, reference_walk(scenario.params, ticks, solver)


MIDPOINT = {"gait": {"double_support_zmp": "midpoint"}}
CASES = [pytest.param(name, {}, id=name) for name in sorted(bundled())] + [
    pytest.param("paper-s2", MIDPOINT, id="paper-s2-midpoint"),
    pytest.param("talos-turn", {"gait": {"double_support_zmp": "transfer", "double_support": 0.3}},
                 id="talos-turn-transfer"),
    pytest.param("paper-s1-delta-100", MIDPOINT, id="paper-s1-delta-100-midpoint"),
    pytest.param("paper-s2", {"terminal_constraint": True}, id="paper-s2-terminal"),
    pytest.param("paper-s1-gamma", {"terminal_constraint": True}, id="paper-s1-gamma-terminal"),
    pytest.param("paper-s1-beta", {"terminal_constraint": True, **MIDPOINT},
                 id="paper-s1-beta-midpoint-terminal"),
    pytest.param("circle-grippy", {"velocity_tracking": "sample"}, id="circle-grippy-sample"),
    # a toe the ankle cannot carry: the ZMP box's front shorter than its back, binding
    pytest.param("paper-s1-beta", {"robot": {"toe_margin": 0.03}}, id="paper-s1-beta-short-toe"),
    pytest.param("circle-slippery", {"robot": {"toe_margin": 0.03}}, id="circle-slippery-short-toe"),
]  # fmt: skip


@needs_cc
@pytest.mark.parametrize("name, changes", CASES)
def test_the_c_loop_gives_pythons_plan_loop(exports, name, changes):
    """Issue 26 item 3: examples/c/receding_horizon.c on the export gives the CoM and the
    footsteps (x, y, yaw) of Python's plan() loop to 1e-9 m / 1e-9 rad, tick by tick, with
    the same statuses and landing times, through the whole walk with the friction told
    halved from its middle on (every bundled scenario: none needs the physics to plan)."""
    scenario = _params(name, **changes)
    ticks = Ticks.of(scenario).with_drop(scenario.samples // 2, 0.5)
    _agree(*_walk(exports, scenario, ticks))


def _hard_ticks(scenario, at=60):
    """The scenario's ticks with a lateral push and a friction drop to 0.02 told only when
    it comes: most later plans are degraded (the softened QP, from a cold start)."""
    t = Ticks.of(scenario)
    mu, pushes = t.mu.copy(), t.pushes.copy()
    mu[at:] = 0.02
    pushes[at // 2] = (0.0, 0.6)
    return dataclasses.replace(t, mu=mu, pushes=pushes)


@needs_cc
@pytest.mark.parametrize("name, changes", [("paper-s2", {"terminal_constraint": True}),
                                           ("circle-slippery", {}), ("plan-turn-in-place", {}),
                                           ("push-timing", {})])  # fmt: skip
def test_degraded_ticks_agree(exports, name, changes):
    scenario = _params(name, **changes)
    ticks = _hard_ticks(scenario, at=min(60, scenario.samples // 2))
    c, py = _walk(exports, scenario, ticks)
    assert np.sum(py.status == STATUS["degraded"]) > 10  # the softened path is exercised
    _agree(c, py)


@needs_cc
@pytest.mark.parametrize("name", ["paper-s2", "circle-grippy", "plan-turn-in-place"])
def test_the_last_resort_agrees(exports, monkeypatch, name):
    """A solver that always fails (C: built with SW_TEST_FAILING_SOLVER; Python: the
    failing backend of tests/test_fallback.py) leaves both with the same fallback plans:
    stop in place on the straight path, the unconstrained minimiser where it turns or
    follows a plan."""
    from slipwalk import solvers
    from test_fallback import AlwaysFails

    real = solvers.get
    monkeypatch.setattr(
        solvers, "get", lambda n=solvers.DEFAULT: AlwaysFails() if n == "x" else real(n)
    )
    scenario = dataclasses.replace(load(name), duration=3.0)
    ticks = Ticks.of(scenario)
    c, py = _walk(exports, scenario, ticks, ("-DSW_TEST_FAILING_SOLVER",), solver="x")
    assert set(py.status) == {STATUS["fallback"]}
    _agree(c, py)


class Support(ctypes.Structure):
    _fields_ = [("stance", ctypes.c_double * 3), ("previous", ctypes.c_double * 3),
                ("side", ctypes.c_int), ("phase", ctypes.c_int)]  # fmt: skip


def _plan_type(m):
    class Plan(ctypes.Structure):
        _fields_ = [("jerk", ctypes.c_double * 2), ("footsteps", (ctypes.c_double * 3) * m),
                    ("remaining", ctypes.c_int), ("status", ctypes.c_int),
                    ("solve_time", ctypes.c_double)]  # fmt: skip

    return Plan


class _Library:
    """An export's shared library through ctypes."""

    def __init__(self, exports, scenario):
        e, path = exports.get(scenario, target="shared")
        self.e, self.lib = e, ctypes.CDLL(str(path))
        lib = self.lib
        lib.sw_mpc_new.restype = ctypes.c_void_p
        lib.sw_mpc_plan.argtypes = [ctypes.c_void_p] + [ctypes.c_void_p] * 5
        lib.sw_mpc_follow.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_int]
        lib.sw_support_advance.argtypes = [ctypes.c_void_p] * 3
        lib.sw_lipm_step.argtypes = [ctypes.c_void_p] * 3
        lib.sw_mpc_free.argtypes = [ctypes.c_void_p]
        lib.sw_status_string.restype = ctypes.c_char_p
        self.Plan = _plan_type(e.footsteps)

    def plan(self, mpc, com, s, command, mu):
        c = (ctypes.c_double * 6)(*np.ravel(com))
        v = (ctypes.c_double * 3)(*command)
        m = (ctypes.c_double * self.e.horizon)(*np.broadcast_to(mu, (self.e.horizon,)))
        out = self.Plan()
        code = self.lib.sw_mpc_plan(mpc, ctypes.byref(c), ctypes.byref(s), ctypes.byref(v),
                                    ctypes.byref(m), ctypes.byref(out))  # fmt: skip
        assert out.status == code
        return code, out


def _support(stance=(0.0, -0.1, 0.0), previous=(0.0, 0.1, 0.0), side=0, phase=0):
    return Support((ctypes.c_double * 3)(*stance), (ctypes.c_double * 3)(*previous), side, phase)


@needs_cc
def test_bad_input_gets_a_negative_code(exports):
    """sw_mpc_plan rejects non-finite inputs (and the other bad ones) with a negative
    return; the controller still plans the next good tick as Python does."""
    L = _Library(exports, load("paper-s2"))
    lib, mpc = L.lib, L.lib.sw_mpc_new()

    def tick(com=None, support=None, command=(0.5, 0.0, 0.0), mu=0.5):
        s = _support()
        for k, v in (support or {}).items():
            if isinstance(v, tuple):
                getattr(s, k)[:] = v
            else:
                setattr(s, k, v)
        return L.plan(mpc, np.zeros(6) if com is None else com, s, command, mu)

    nan, inf = float("nan"), float("inf")
    cases = {
        "com NaN": (dict(com=[0, nan, 0, 0, 0, 0]), -2),
        "com inf": (dict(com=[inf, 0, 0, 0, 0, 0]), -2),
        "stance NaN": (dict(support={"stance": (nan, -0.1, 0.0)}), -2),
        "yaw NaN": (dict(support={"previous": (0.0, 0.1, nan)}), -2),
        "command inf": (dict(command=(inf, 0.0, 0.0)), -2),
        "wz NaN": (dict(command=(0.5, 0.0, nan)), -2),
        "mu NaN": (dict(mu=np.r_[0.5, nan, np.full(10, 0.5)]), -2),
        "mu inf": (dict(mu=inf), -2),
        "mu 0": (dict(mu=0.0), -3),
        "mu negative": (dict(mu=-0.5), -3),
        "phase": (dict(support={"phase": 6}), -4),
        "phase negative": (dict(support={"phase": -1}), -4),
        "side": (dict(support={"side": 2}), -5),
    }
    for what, (kwargs, want) in cases.items():
        assert tick(**kwargs)[0] == want, what
        assert lib.sw_status_string(want).decode() != "unknown status"
    null = L.Plan()
    assert lib.sw_mpc_plan(mpc, None, None, None, None, ctypes.byref(null)) == -1 == null.status
    steps = (ctypes.c_double * 3)(0.1, 0.1, 0.0)
    assert lib.sw_mpc_follow(mpc, steps, 1) == -8  # SW_E_NOPLAN: no plan keys exported
    code, out = tick()
    assert code == 0 and np.isnan(out.solve_time) and out.remaining == 6
    support = SupportState((0.0, -0.1), (0.0, 0.1), Side.RIGHT, 0)
    py = WalkingMPC(load("paper-s2").params).plan(np.zeros((2, 3)), support, (0.5, 0.0), 0.5)
    assert np.abs(np.array(out.jerk) - py.jerk).max() <= 1e-9
    assert np.abs(np.array(out.footsteps)[:, :2] - py.footsteps).max() <= TOL
    # a turned tick of a straight scenario's export: the oriented plan of Python
    code, out = tick(support={"stance": (0.0, -0.1, 0.3), "previous": (0.0, 0.1, 0.2)},
                     command=(0.5, 0.1, 0.4))  # fmt: skip
    turned = SupportState((0.0, -0.1), (0.0, 0.1), Side.RIGHT, 0, 0.3, 0.2)
    py = WalkingMPC(load("paper-s2").params).plan(np.zeros((2, 3)), turned, (0.5, 0.1, 0.4), 0.5)
    assert code == 0 and np.abs(np.array(out.footsteps)[:, :2] - py.footsteps).max() <= TOL
    assert np.abs(np.array(out.footsteps)[:, 2] - py.footstep_yaws).max() <= TOL
    # the model: sw_transition is transition(T); sw_lipm_step the README loop's step
    A, B = (ctypes.c_double * 9)(), (ctypes.c_double * 3)()
    lib.sw_transition(ctypes.c_void_p(mpc), ctypes.byref(A), ctypes.byref(B))
    want_A, want_B = transition(0.1)
    assert np.array_equal(np.reshape(A, (3, 3)), want_A) and np.array_equal(list(B), want_B)
    state = np.array([[0.1, 0.5, -0.2], [0.0, -0.1, 0.3]])
    c = (ctypes.c_double * 6)(*state.ravel())
    lib.sw_lipm_step(ctypes.c_void_p(mpc), ctypes.byref(c), ctypes.byref(out.jerk))
    want = state @ want_A.T + np.array(out.jerk)[:, None] * want_B
    np.testing.assert_allclose(np.reshape(c, (2, 3)), want, rtol=0, atol=1e-15)
    lib.sw_mpc_free(mpc)


@needs_cc
def test_plans_and_timing_refuse_what_python_refuses(exports):
    """A footstep the reach rules forbid (SW_E_PLAN, as check_plan's ParameterError); a
    foot yaw with adaptive step timing (SW_E_TURNING: the axis-aligned MPC only)."""
    L = _Library(exports, load("plan-turn-in-place"))
    mpc = L.lib.sw_mpc_new()
    far = (ctypes.c_double * 6)(0.0, 0.1, 0.0, 2.0, -0.1, 0.0)  # the second step 2 m on
    assert L.lib.sw_mpc_follow(mpc, far, 2) == 0
    assert L.plan(mpc, np.zeros(6), _support(), (0.0, 0.0, 0.0), 0.5)[0] == -7
    turned = (ctypes.c_double * 3)(0.0, 0.1, 1.0)  # turns by 1 rad
    assert L.lib.sw_mpc_follow(mpc, turned, 1) == 0
    assert L.plan(mpc, np.zeros(6), _support(), (0.0, 0.0, 0.0), 0.5)[0] == -7
    assert L.lib.sw_mpc_follow(mpc, None, 0) == 0  # the command again
    assert L.plan(mpc, np.zeros(6), _support(), (0.3, 0.0, 0.2), 0.5)[0] == 0
    L.lib.sw_mpc_free(mpc)
    T = _Library(exports, load("push-timing"))
    mpc = T.lib.sw_mpc_new()
    assert T.plan(mpc, np.zeros(6), _support(stance=(0.0, -0.1, 0.1)), (0.5, 0, 0), 0.7)[0] == -6
    assert T.plan(mpc, np.zeros(6), _support(), (0.5, 0.0, 0.1), 0.7)[0] == -6
    code, out = T.plan(mpc, np.zeros(6), _support(), (0.5, 0.0, 0.0), 0.7)
    assert code == 0 and out.remaining == 6
    T.lib.sw_mpc_free(mpc)


@needs_cc
def test_headings_past_pi_and_measured_landing_yaws(exports):
    """circle-grippy turns through 8 rad; a caller who lands each foot at its measured yaw
    (an atan2, within [-pi, pi]) walks the plan of one who lands it at the plan's unwrapped
    yaw: sw_support_advance brings it onto the plan's (Walker.end's nearest_yaw)."""
    scenario = load("circle-grippy")
    L = _Library(exports, scenario)
    ticks = Ticks.of(scenario)
    A, B = transition(scenario.params.gait.sample_time)
    walks = []
    for wrapped in (False, True):
        mpc = L.lib.sw_mpc_new()
        s = _support()
        com = np.zeros((2, 3))
        yaws, path = [], []
        for k in range(ticks.n):
            code, out = L.plan(mpc, com, s, ticks.commands[k], ticks.mu[k])
            assert code == 0
            com = com @ A.T + np.array(out.jerk)[:, None] * B
            land = list(out.footsteps[0])
            if wrapped:
                land[2] = math.atan2(math.sin(land[2]), math.cos(land[2]))
            L.lib.sw_support_advance(ctypes.c_void_p(mpc), ctypes.byref(s),
                                     ctypes.byref((ctypes.c_double * 3)(*land)))  # fmt: skip
            yaws.append(s.stance[2])
            path.append(com[:, 0].copy())
        L.lib.sw_mpc_free(mpc)
        walks.append((np.array(yaws), np.array(path)))
    (yaw, path), (yaw_w, path_w) = walks
    assert yaw.max() > 2 * math.pi  # more than a lap
    assert np.abs(yaw - yaw_w).max() <= 1e-12 and np.abs(path - path_w).max() <= 1e-12


@needs_cc
@pytest.mark.parametrize("name, changes", [("paper-s2", {"terminal_constraint": True}),
                                           ("circle-slippery", {}), ("plan-turn-in-place", {}),
                                           ("push-timing", {})])  # fmt: skip
def test_no_allocation_and_no_system_call_per_tick(exports, tmp_path, name, changes):
    """Issue 21 item 1, checked for every kind of tick: the allocator is wrapped (ld
    --wrap) around the whole walk after sw_mpc_new, degraded ticks included; strace sees no
    system call between the loop's two markers."""
    scenario = _params(name, **changes)
    e, _ = exports.get(scenario)
    wrap = "-Wl,--wrap=malloc,--wrap=calloc,--wrap=realloc,--wrap=free"
    try:
        exe = program(NO_ALLOC, e.directory, tmp_path / "no_alloc", (wrap,))
    except Exception as exc:  # a linker without --wrap
        pytest.skip(f"cannot wrap the allocator: {exc}")
    ticks = _hard_ticks(scenario, at=min(60, scenario.samples // 2))
    said = run(exe, ticks.text()).split()
    counts = dict(zip(said[0:6:2], map(int, said[1:6:2])))
    statuses = list(map(int, said[7:11]))
    assert counts == {"allocations": 0, "frees": 0, "ticks": ticks.n}
    assert statuses[STATUS["optimal"]] > 10 and statuses[STATUS["degraded"]] > 10
    if shutil.which("strace") is None:
        return
    log = tmp_path / "strace.log"
    done = subprocess.run(["strace", "-o", str(log), str(exe)], input=ticks.text(),
                          capture_output=True, text=True, check=False)  # fmt: skip
    if done.returncode != 0 or not log.exists():
        pytest.skip(f"strace cannot trace here: {done.stderr.strip()[:200]}")
    lines = log.read_text().splitlines()
    begin = next(i for i, line in enumerate(lines) if "loop-begin" in line)
    end = next(i for i, line in enumerate(lines) if "loop-end" in line)
    assert end == begin + 1, lines[begin : end + 1]


@needs_cc
@pytest.mark.skipif(shutil.which("c++") is None, reason="no C++ compiler")
def test_a_cpp_program_links_the_header(exports, tmp_path):
    e, _ = exports.get(load("paper-s1-beta"))
    source = tmp_path / "use.cpp"
    source.write_text(
        '#include "slipwalk_mpc.h"\n#include <cstdio>\n'
        "int main() {\n  sw_mpc *m = sw_mpc_new();\n  sw_support s;\n  sw_plan p;\n"
        "  double com[2][3] = {{0, 0, 0}, {0, 0, 0}}, v[3] = {0.5, 0, 0}, mu[SW_N];\n"
        "  for (int i = 0; i < SW_N; i++) mu[i] = 0.5;\n  sw_support_initial(&s, 0, 0);\n"
        "  int code = sw_mpc_plan(m, com, &s, v, mu, &p);\n"
        '  std::printf("%d %s\\n", code, sw_status_string(code));\n  sw_mpc_free(m);\n'
        "  return code;\n}\n"
    )
    exe = tmp_path / "use"
    subprocess.run(["c++", "-std=c++11", "-Wall", "-Werror", f"-I{e.directory}", str(source),
                    str(e.directory / "libslipwalk_mpc.a"), "-lm", "-o", str(exe)], check=True)  # fmt: skip
    assert run(exe, "").split() == ["0", "optimal"]
