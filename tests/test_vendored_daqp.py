"""The vendored DAQP (src/slipwalk/export/vendor/daqp, what every C export compiles) and the
installed Python daqp (what the Python MPC solves with) give the same answers (issue 26).

The C export's agreement with Python's ``plan()`` rests on the two being one solver. Here
the same QP sequences go through both, driven the same way (slipwalk's backend:
``daqp.Model`` set up once, then gradient and bounds updated and each solve warm-started
from the last; new rows with the active set kept): random QPs, infeasible ones, and the
MPC's own (a straight walk with softened ticks, a turning walk whose rows change, a
footstep plan). Status, iterations, the solution and the multipliers must agree; the
messages name both versions when they do not.
"""

from __future__ import annotations

import dataclasses
import warnings
from importlib.metadata import version
from pathlib import Path

import numpy as np
import pytest

from slipwalk import load
from slipwalk.errors import SlipwalkWarning
from slipwalk.export import compiler
from slipwalk.export.generate import CFLAGS, DAQP_CFLAGS, DAQP_VERSION, daqp_file, daqp_sources
from slipwalk.export.loop import Ticks, reference_walk
from slipwalk.scenario import simulate
from slipwalk.solvers import daqp_backend
from slipwalk.solvers.daqp_backend import DaqpWorkspace

REPLAY = Path(__file__).parent / "c" / "daqp_replay.c"
INSTALLED = version("daqp")
VERSIONS = f"installed Python daqp {INSTALLED}, vendored C {DAQP_VERSION}"

needs_cc = pytest.mark.skipif(compiler() is None, reason="no C compiler (cc and make)")


def test_the_installed_daqp_is_the_vendored_release():
    """pyproject pins daqp to the vendored release (``daqp>=0.11,<0.12``): the C export's
    agreement with Python is measured against that one solver."""
    assert INSTALLED == DAQP_VERSION, (
        f"{VERSIONS} differ: vendor the installed release (export/vendor/README.md) or "
        "install the vendored one"
    )
    pins = [
        line.strip() for line in (Path(__file__).parents[1] / "pyproject.toml").read_text().splitlines()
        if line.strip().startswith('"daqp')
    ]  # fmt: skip
    major, minor = DAQP_VERSION.split(".")[:2]
    assert pins == [f'"daqp>={major}.{minor},<{major}.{int(minor) + 1}",'], pins


@dataclasses.dataclass
class Sequence:
    """One workspace's solves: H (n, n), A (m, n) at set-up, then per solve (A or None,
    g, lb, ub)."""

    H: np.ndarray
    A: np.ndarray
    solves: list[tuple[np.ndarray | None, np.ndarray, np.ndarray, np.ndarray]]


class _Recording:
    """A DAQP backend that records every workspace's solves (and solves them)."""

    name = "daqp"

    def __init__(self) -> None:
        self.sequences: list[Sequence] = []

    def workspace(self, H, A):
        seq = Sequence(np.array(H, dtype=float), np.array(A, dtype=float), [])
        self.sequences.append(seq)
        ws = DaqpWorkspace(H, A)

        class Recorded:
            def solve(self, g, lb, ub, A=None):
                rows = None if A is None else np.array(A, dtype=float)
                seq.solves.append((rows, np.array(g), np.array(lb), np.array(ub)))
                return ws.solve(g, lb, ub, A)

        return Recorded()


def _mpc_sequences(monkeypatch) -> list[Sequence]:
    """The QPs of three short walks: paper-s2 with a push and a friction drop told late
    (softened re-solves from cold starts), circle-grippy into its turn (rows refreshed
    with the active set kept) and plan-turn-in-place (a fixed plan's reduced QP)."""
    from slipwalk import solvers

    rec = _Recording()
    real = solvers.get
    monkeypatch.setattr(solvers, "get", lambda n=solvers.DEFAULT: rec if n == "rec" else real(n))
    s2 = dataclasses.replace(load("paper-s2"), duration=6.0)
    ticks = Ticks.of(s2)
    mu = ticks.mu.copy()
    mu[30:] = 0.02
    pushes = ticks.pushes.copy()
    pushes[20] = (0.0, 0.6)
    reference_walk(s2.params, dataclasses.replace(ticks, mu=mu, pushes=pushes), solver="rec")
    simulate(dataclasses.replace(load("circle-grippy"), duration=6.5), solver="rec")
    with warnings.catch_warnings():  # the plan's later steps are not walked in 3 s
        warnings.simplefilter("ignore", SlipwalkWarning)
        simulate(dataclasses.replace(load("plan-turn-in-place"), duration=3.0), solver="rec")
    refreshed = sum(A is not None for s in rec.sequences for A, *_ in s.solves[1:])
    softened = sum(s.H.shape[0] > 40 for s in rec.sequences)  # [u; slack]
    assert refreshed >= 10 and softened >= 10, (refreshed, softened)
    return rec.sequences


def _random_sequences(rng) -> list[Sequence]:
    """Strictly convex QPs with 5 warm-started solves each, some of them infeasible (a
    row whose lower bound is above its upper one, or two rows that contradict)."""
    out = []
    for case in range(12):
        n, m = int(rng.integers(3, 12)), int(rng.integers(2, 30))
        L = rng.normal(size=(n, n))
        H = L @ L.T + 0.1 * np.eye(n)
        A = rng.normal(size=(m, n))
        solves = []
        for _ in range(5):
            g = rng.normal(size=n) * 3
            x0 = rng.normal(size=n)
            width = rng.uniform(0.05, 1.0, size=m)
            lb, ub = A @ x0 - width, A @ x0 + width
            if case % 4 == 3:  # infeasible: the first two rows contradict
                A2 = A.copy()
                A2[1] = A2[0]
                lb[1], ub[1] = ub[0] + 1.0, ub[0] + 2.0
                solves.append((None, g, lb, ub))
                A = A2
            else:
                solves.append((None, g, lb, ub))
        out.append(Sequence(H, A, solves))
    return out


def _text(sequences: list[Sequence]) -> str:
    def row(a: np.ndarray) -> str:
        return " ".join(repr(float(v)) for v in np.ravel(a))

    lines = [str(len(sequences))]
    for s in sequences:
        n, m = s.H.shape[0], s.A.shape[0]
        lines += [f"{n} {m} {len(s.solves)}", row(s.H), row(s.A)]
        for A, g, lb, ub in s.solves:
            lines.append("1 " + row(A) if A is not None else "0")
            lines += [row(g), row(lb), row(ub)]
    return "\n".join(lines) + "\n"


def _python(sequences: list[Sequence]) -> list[tuple[int, int, np.ndarray, np.ndarray] | int]:
    """Each solve through slipwalk's backend on the installed daqp: (exitflag, iterations,
    x, lam), or the set-up's code when it failed."""
    out: list = []
    for s in sequences:
        ws = DaqpWorkspace(s.H.copy(), s.A.copy())
        for A, g, lb, ub in s.solves:
            sol = ws.solve(g, lb, ub, A)
            if sol.raw is None:
                out.append(int(sol.code))
                continue
            out.append((int(sol.code), int(sol.iterations), sol.x, sol.raw["lam"]))
    return out


@pytest.fixture(scope="module")
def replay(tmp_path_factory):
    """tests/c/daqp_replay.c linked against the vendored sources, with the export's flags."""
    import subprocess

    folder = tmp_path_factory.mktemp("daqp-replay")
    include = daqp_file("include")
    objects = []
    for name in daqp_sources():
        obj = folder / f"{name}.o"
        subprocess.run(["cc", *CFLAGS, *DAQP_CFLAGS, f"-I{include}", "-c",
                        str(daqp_file("src", f"{name}.c")), "-o", str(obj)], check=True)  # fmt: skip
        objects.append(str(obj))
    exe = folder / "replay"
    subprocess.run(["cc", *CFLAGS, f"-I{include}", str(REPLAY), *objects, "-lm", "-o", str(exe)],
                   check=True)  # fmt: skip
    return exe


def _c(exe: Path, sequences: list[Sequence]) -> list:
    from slipwalk.export import run

    out: list = []
    n_of = [s.H.shape[0] for s in sequences for _ in s.solves]
    for line, n in zip(run(exe, _text(sequences)).splitlines(), n_of, strict=True):
        if line.startswith("setup"):
            out.append(int(line.split()[1]))
            continue
        v = line.split()
        x = np.array([float(a) for a in v[2 : 2 + n]])
        out.append((int(v[0]), int(v[1]), x, np.array([float(a) for a in v[2 + n :]])))
    return out


def _compare(py: list, c: list, what: str) -> int:
    """Assert that every solve agrees; the number of solves compared."""
    assert len(py) == len(c)
    for i, (p, q) in enumerate(zip(py, c, strict=True)):
        where = f"{what}, solve {i} ({VERSIONS})"
        if isinstance(p, int) or isinstance(q, int):
            assert p == q, f"{where}: set-up codes {p} and {q}"
            continue
        assert p[0] == q[0], f"{where}: exit flags {p[0]} (Python) and {q[0]} (C)"
        assert p[1] == q[1], f"{where}: iterations {p[1]} (Python) and {q[1]} (C)"
        if p[0] > 0:
            scale = 1.0 + np.abs(p[2]).max()
            assert np.abs(p[2] - q[2]).max() <= 1e-9 * scale, f"{where}: solutions differ"
            lscale = 1.0 + np.abs(p[3]).max()
            assert np.abs(p[3] - q[3]).max() <= 1e-9 * lscale, f"{where}: multipliers differ"
    return len(py)


@needs_cc
def test_random_qps_agree(replay, rng):
    sequences = _random_sequences(rng)
    py = _python(sequences)
    assert {p[0] for p in py if not isinstance(p, int)} >= {1, -1}  # optimal and infeasible
    assert _compare(py, _c(replay, sequences), "random QPs") == 60


@needs_cc
def test_the_mpcs_qps_agree(replay, monkeypatch):
    sequences = _mpc_sequences(monkeypatch)
    py = _python(sequences)
    flags = {p[0] for p in py if not isinstance(p, int)}
    assert 1 in flags
    assert _compare(py, _c(replay, sequences), "the MPC's QPs") > 150


def test_the_backend_is_what_the_replay_mirrors():
    """The replay sets the primal tolerance the backend does."""
    assert daqp_backend.PRIMAL_TOL == 1e-9
    assert "#define PRIMAL_TOL 1e-9 " in REPLAY.read_text()
