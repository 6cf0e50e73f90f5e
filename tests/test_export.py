"""The C export (issue 21): the tables are the controller's own QPs, the command line
writes and refuses like every other, and where ``cc`` exists the exported library builds
with ``-std=c99 -Wall -Werror``, its receding-horizon loop (examples/c) gives Python's
``plan()`` loop to 1e-9 m over every paper scenario, both double-support modes and the
terminal constraint, it rejects bad input with a negative code, and its per-tick function
allocates nothing and makes no system call."""

import ctypes
import dataclasses
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from slipwalk import MPCParams, Side, SupportState, WalkingMPC, cli, load, transition
from slipwalk.errors import ExportError, ParameterError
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
from slipwalk.export.tables import Sparse, Tables
from slipwalk.mpc.fallback import stop_in_place
from slipwalk.mpc.soften import penalty_for, soften
from slipwalk.paper.claims import SCENARIOS

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "examples" / "c" / "receding_horizon.c"
NO_ALLOC = Path(__file__).parent / "c" / "no_alloc.c"
TOL = 1e-9  # [m] the agreement

needs_cc = pytest.mark.skipif(compiler() is None, reason="no C compiler (cc and make)")


def _params(name, **changes):
    sc = load(name)
    gait = changes.pop("gait", {})
    params = dataclasses.replace(
        sc.params, gait=dataclasses.replace(sc.params.gait, **gait), **changes
    )
    return dataclasses.replace(sc, params=params)


def test_tables_are_the_controllers_prepared_qps():
    """Every number the C holds is read from WalkingMPC's own QPs: the softened QP is
    soften()'s, the last resort stop_in_place()'s, on a real tick of paper-s2."""
    sc = _params("paper-s2", terminal_constraint=True)
    tables = Tables.of(sc.params)
    mpc = WalkingMPC(sc.params)
    rng = np.random.default_rng(3)
    for phase in (0, 3):
        for s, kt in enumerate(tables.keys[phase]):
            pqp = mpc.parametric(phase, kt.side)
            assert np.array_equal(kt.qp.S, pqp.S) and np.array_equal(kt.qp.A, pqp.A)
            assert np.array_equal(Sparse.of(pqp.A).dense(), pqp.A)
            theta = np.concatenate([rng.normal(size=12) * 0.1, np.full(12, 0.4)])
            qp = pqp.qp(theta)
            r = np.concatenate([qp.g, qp.lb, qp.ub])
            for attempt, penalty in enumerate((1, 0.1)):
                soft = soften(qp, penalty * penalty_for(sc.params.weights))
                src, val = kt.soft.source, kt.soft.value[attempt]
                gathered = np.where(src >= 0, r[np.maximum(src, 0)], val)
                assert np.array_equal(gathered, np.concatenate([soft.g, soft.lb, soft.ub]))
                assert np.array_equal(kt.soft.A, soft.A) and np.array_equal(kt.soft.H, soft.H)
            want = stop_in_place(mpc.context(phase, kt.side), theta)
            np.testing.assert_allclose(kt.F @ theta + kt.f0, want, rtol=0, atol=1e-12)
            assert s == (0 if kt.side.value < 0 else 1)


def test_only_the_fixed_axis_aligned_mpc_is_exported(tmp_path):
    stride = dataclasses.replace(MPCParams(), velocity_tracking="stride")
    with pytest.raises(ParameterError, match="mpc.velocity_tracking"):
        export_c(stride, tmp_path / "x")
    assert not (tmp_path / "x").exists()


def test_export_c_refuses_adaptive_step_timing(tmp_path, capsys):
    """Issue 20: the C core is the fixed-timing MPC; a scenario that adapts its step
    timing is refused with one line naming the key, nothing written."""
    out = tmp_path / "pt"
    assert cli.main(["export-c", "push-timing", "--out", str(out)]) != 0
    err = capsys.readouterr().err
    assert "mpc.step_timing" in err and "'fixed'" in err and "Traceback" not in err
    assert len(err.strip().splitlines()) == 1
    assert not out.exists()


def test_export_c_writes_and_never_overwrites(tmp_path, capsys):
    out = tmp_path / "s2"
    assert cli.main(["export-c", "paper-s2", "--out", str(out)]) == 0
    said = capsys.readouterr().out
    assert "SW_N = 12" in said and f"make -C {out}" in said
    names = {p.relative_to(out).as_posix() for p in out.rglob("*") if p.is_file()}
    assert {"slipwalk_mpc.h", "slipwalk_mpc.c", "sw_data.c", "sw_data.h", "Makefile",
            "README.md", "daqp/LICENSE", "daqp/src/daqp.c", "daqp/include/api.h"} <= names  # fmt: skip
    assert "MIT License" in (out / "daqp" / "LICENSE").read_text()
    makefile = (out / "Makefile").read_text()
    assert "CFLAGS = -std=c99 -Wall -Werror -O2" in makefile
    assert "#define SW_N 12" in (out / "slipwalk_mpc.h").read_text()
    mine = out / "notes.txt"
    mine.write_text("mine")
    assert cli.main(["export-c", "paper-s2", "--out", str(out)]) == 5
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "not empty" in err and "--force" in err
    assert cli.main(["export-c", "paper-s1-beta", "--out", str(out), "--force"]) == 0
    assert mine.read_text() == "mine" and "paper-s1-beta" in (out / "README.md").read_text()
    assert cli.main(["export-c", "circle-grippy", "--out", str(tmp_path / "c")]) == 3
    assert "mpc.velocity_tracking" in capsys.readouterr().err


# --- with a C compiler ---------------------------------------------------------------


@pytest.fixture(scope="module")
def cache(tmp_path_factory):
    """DAQP's objects, compiled once for every build of this module."""
    return tmp_path_factory.mktemp("daqp-objects")


def _built(scenario, folder, cache, flags=()):
    e = export_c(scenario, folder / "export")
    build(e.directory, cache=cache, flags=flags)
    return e, program(EXAMPLE, e.directory, folder / "walk")


def _agree(c: Walk, py: Walk):
    d = c.difference(py)
    assert d["status_mismatches"] == 0, d
    assert d["com"] <= TOL and d["footsteps"] <= TOL, d
    return d


MIDPOINT = {"gait": {"double_support_zmp": "midpoint"}}
CASES = [pytest.param(name, {}, id=name) for name in SCENARIOS] + [
    pytest.param("paper-s2", MIDPOINT, id="paper-s2-midpoint"),
    pytest.param("paper-s1-delta-100", MIDPOINT, id="paper-s1-delta-100-midpoint"),
    pytest.param("paper-s2", {"terminal_constraint": True}, id="paper-s2-terminal"),
    pytest.param("paper-s1-gamma", {"terminal_constraint": True}, id="paper-s1-gamma-terminal"),
    pytest.param("paper-s1-beta", {"terminal_constraint": True, **MIDPOINT},
                 id="paper-s1-beta-midpoint-terminal"),
]  # fmt: skip


@needs_cc
@pytest.mark.parametrize("name, changes", CASES)
def test_the_c_loop_gives_pythons_plan_loop(tmp_path, cache, name, changes):
    """Issue 21 item 3: examples/c/receding_horizon.c on the export gives the CoM and the
    footsteps of Python's plan() loop to 1e-9 m, tick by tick, with the same statuses."""
    scenario = _params(name, **changes)
    ticks = Ticks.of(scenario)
    e, walk = _built(scenario, tmp_path, cache)
    c = Walk.parse(run(walk, ticks.text()), e.footsteps)
    assert len(c.status) == ticks.n == scenario.samples
    _agree(c, reference_walk(scenario.params, ticks))


def _hard_ticks(scenario):
    """The scenario's ticks with a lateral push and a friction drop to 0.02 told only when
    it comes: most later plans are degraded (the softened QP, from a cold start)."""
    t = Ticks.of(scenario)
    mu, pushes = t.mu.copy(), t.pushes.copy()
    mu[60:] = 0.02
    pushes[30] = (0.0, 0.6)
    return dataclasses.replace(t, mu=mu, pushes=pushes)


@needs_cc
def test_degraded_ticks_agree(tmp_path, cache):
    scenario = _params("paper-s2", terminal_constraint=True)
    ticks = _hard_ticks(scenario)
    e, walk = _built(scenario, tmp_path, cache)
    c = Walk.parse(run(walk, ticks.text()), e.footsteps)
    py = reference_walk(scenario.params, ticks)
    assert np.sum(py.status == STATUS["degraded"]) > 20  # the softened path is exercised
    _agree(c, py)


@needs_cc
def test_the_last_resort_agrees(tmp_path, cache, monkeypatch):
    """A solver that always fails (C: built with SW_TEST_FAILING_SOLVER; Python: the
    failing backend of tests/test_fallback.py) leaves both with the same fallback plans."""
    from slipwalk import solvers
    from test_fallback import AlwaysFails

    real = solvers.get
    monkeypatch.setattr(
        solvers, "get", lambda n=solvers.DEFAULT: AlwaysFails() if n == "x" else real(n)
    )
    scenario = dataclasses.replace(load("paper-s2"), duration=3.0)
    ticks = Ticks.of(scenario)
    e, walk = _built(scenario, tmp_path, cache, flags=("-DSW_TEST_FAILING_SOLVER",))
    c = Walk.parse(run(walk, ticks.text()), e.footsteps)
    py = reference_walk(scenario.params, ticks, solver="x")
    assert set(py.status) == {STATUS["fallback"]}
    _agree(c, py)


class Support(ctypes.Structure):
    _fields_ = [("stance", ctypes.c_double * 3), ("previous", ctypes.c_double * 3),
                ("side", ctypes.c_int), ("phase", ctypes.c_int)]  # fmt: skip


def _plan_type(m):
    class Plan(ctypes.Structure):
        _fields_ = [("jerk", ctypes.c_double * 2), ("footsteps", (ctypes.c_double * 3) * m),
                    ("status", ctypes.c_int), ("solve_time", ctypes.c_double)]  # fmt: skip

    return Plan


@needs_cc
def test_bad_input_gets_a_negative_code(tmp_path, cache):
    """Issue 21: sw_mpc_plan rejects non-finite inputs (and the other bad ones) with a
    negative return; the controller still plans the next good tick as Python does."""
    e = export_c("paper-s2", tmp_path / "export")
    lib = ctypes.CDLL(str(build(e.directory, "shared", cache=cache)))
    lib.sw_mpc_new.restype = ctypes.c_void_p
    lib.sw_mpc_plan.argtypes = [ctypes.c_void_p] + [ctypes.c_void_p] * 5
    lib.sw_mpc_free.argtypes = [ctypes.c_void_p]
    lib.sw_status_string.restype = ctypes.c_char_p
    mpc = lib.sw_mpc_new()
    Plan = _plan_type(e.footsteps)

    def tick(com=None, support=None, command=(0.5, 0.0, 0.0), mu=0.5):
        c = (ctypes.c_double * 6)(*(np.zeros(6) if com is None else com))
        s = Support(
            (ctypes.c_double * 3)(0.0, -0.1, 0.0), (ctypes.c_double * 3)(0.0, 0.1, 0.0), 0, 0
        )
        for k, v in (support or {}).items():
            if isinstance(v, tuple):
                getattr(s, k)[:] = v
            else:
                setattr(s, k, v)
        v = (ctypes.c_double * 3)(*command)
        m = (ctypes.c_double * e.horizon)(*np.broadcast_to(mu, (e.horizon,)))
        out = Plan()
        code = lib.sw_mpc_plan(
            mpc,
            ctypes.byref(c),
            ctypes.byref(s),
            ctypes.byref(v),
            ctypes.byref(m),
            ctypes.byref(out),
        )
        assert out.status == code
        return code, out

    nan, inf = float("nan"), float("inf")
    cases = {
        "com NaN": (dict(com=[0, nan, 0, 0, 0, 0]), -2),
        "com inf": (dict(com=[inf, 0, 0, 0, 0, 0]), -2),
        "stance NaN": (dict(support={"stance": (nan, -0.1, 0.0)}), -2),
        "command inf": (dict(command=(inf, 0.0, 0.0)), -2),
        "mu NaN": (dict(mu=np.r_[0.5, nan, np.full(10, 0.5)]), -2),
        "mu inf": (dict(mu=inf), -2),
        "mu 0": (dict(mu=0.0), -3),
        "mu negative": (dict(mu=-0.5), -3),
        "phase": (dict(support={"phase": 6}), -4),
        "phase negative": (dict(support={"phase": -1}), -4),
        "side": (dict(support={"side": 2}), -5),
        "yaw": (dict(support={"stance": (0.0, -0.1, 0.1)}), -6),
        "wz": (dict(command=(0.5, 0.0, 0.2)), -6),
    }
    for what, (kwargs, want) in cases.items():
        assert tick(**kwargs)[0] == want, what
        assert lib.sw_status_string(want).decode() != "unknown status"
    null = Plan()
    assert lib.sw_mpc_plan(mpc, None, None, None, None, ctypes.byref(null)) == -1 == null.status
    code, out = tick()
    assert code == 0 and np.isnan(out.solve_time)  # no clock in the default build
    support = SupportState((0.0, -0.1), (0.0, 0.1), Side.RIGHT, 0)
    py = WalkingMPC(load("paper-s2").params).plan(np.zeros((2, 3)), support, (0.5, 0.0), 0.5)
    assert np.abs(np.array(out.jerk) - py.jerk).max() <= 1e-9
    assert np.abs(np.array(out.footsteps)[:, :2] - py.footsteps).max() <= TOL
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
def test_no_allocation_and_no_system_call_per_tick(tmp_path, cache):
    """Issue 21 item 1, checked: the allocator is wrapped (ld --wrap) around the whole
    walk after sw_mpc_new, degraded ticks included; strace sees no system call between
    the loop's two markers."""
    scenario = _params("paper-s2", terminal_constraint=True)
    e = export_c(scenario, tmp_path / "export")
    build(e.directory, cache=cache)
    wrap = "-Wl,--wrap=malloc,--wrap=calloc,--wrap=realloc,--wrap=free"
    try:
        exe = program(NO_ALLOC, e.directory, tmp_path / "no_alloc", (wrap,))
    except ExportError as exc:  # a linker without --wrap
        pytest.skip(f"cannot wrap the allocator: {exc}")
    ticks = _hard_ticks(scenario)
    said = run(exe, ticks.text()).split()
    counts = dict(zip(said[0:6:2], map(int, said[1:6:2])))
    statuses = list(map(int, said[7:11]))
    assert counts == {"allocations": 0, "frees": 0, "ticks": ticks.n}
    assert statuses[STATUS["optimal"]] > 20 and statuses[STATUS["degraded"]] > 20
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
def test_a_cpp_program_links_the_header(tmp_path, cache):
    e = export_c("paper-s1-beta", tmp_path / "export")
    build(e.directory, cache=cache)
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
