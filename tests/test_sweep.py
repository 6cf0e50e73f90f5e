"""Sweeps (issue 12): the file contract, rows equal to `slipwalk run`, the same table
serial or on a Dask cluster, resume, failures recorded, bad specs refused, the envelope.

Runs are short (2 to 3 s of walking) and grids tiny; one LocalCluster (2 worker processes)
serves every test that needs one.
"""

import dataclasses
import itertools
import json
import tomllib

import numpy as np
import pandas as pd
import pytest

from slipwalk import sweep
from slipwalk.cli import main
from slipwalk.errors import SolveError
from slipwalk.scenario import load, parse
from slipwalk.sweep import TIMING_COLUMNS, columns, driver, runner
from slipwalk.sweep.executor import ItemFailed, map_unordered
from slipwalk.sweep.store import PARTS, ResultStore


def write(tmp_path, text, name="s.toml"):
    path = tmp_path / name
    path.write_text(text)
    return path


def spec_of(tmp_path, text):
    return sweep.load(write(tmp_path, text))


SMALL = """
base = "paper-s2"
[set]
duration = 2.4
[grid]
"weights.delta" = [0.0, 10.0]
mu = [0.2, 0.5]
vx = [0.5, 1.0]
"""


def untimed(df):
    """The table without its measured times (which differ between any two runs)."""
    return df.drop(columns=[c for c in df.columns if c in TIMING_COLUMNS])


@pytest.fixture(scope="module")
def cluster():
    distributed = pytest.importorskip("distributed")
    import logging

    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0",
        silence_logs=logging.CRITICAL,
    ) as c:  # fmt: skip
        yield c.scheduler_address


@pytest.fixture(scope="module")
def small_serial(tmp_path_factory):
    """SMALL run in this process (workers=1)."""
    tmp = tmp_path_factory.mktemp("serial")
    spec = spec_of(tmp, SMALL)
    result = sweep.run(spec, tmp / "out", workers=1, progress=False)
    return spec, result, sweep.read(result.results)


# --- the file contract --------------------------------------------------------------


def test_grid_expands_to_exactly_the_product(tmp_path):
    spec = spec_of(tmp_path, SMALL.replace("vx = [0.5, 1.0]", "vx = [0.5, 1.0, 1.5]"))
    assert len(spec) == 2 * 2 * 3 and spec.axes == ("weights.delta", "mu", "vx")
    points = [tuple(spec.values(p).values()) for p in range(len(spec))]
    assert points == list(itertools.product([0.0, 10.0], [0.2, 0.5], [0.5, 1.0, 1.5]))
    with pytest.raises(sweep.SweepError, match="point"):
        spec.values(len(spec))


def test_random_points_are_seeded_per_draw_and_paired_across_the_grid(tmp_path):
    text = """
base = "paper-s2"
[set]
duration = 2.4
[grid]
"weights.delta" = [0.0, 1.0]
[random]
n = 5
seed = 7
mu = [0.2, 0.6]
"gait.horizon" = [12, 14]
"weights.gamma" = { choices = [10.0, 100.0] }
"""
    spec = spec_of(tmp_path, text)
    assert len(spec) == 10
    draws = [spec.values(p) for p in range(10)]
    first, second = draws[:5], draws[5:]
    assert [d["weights.delta"] for d in draws] == [0.0] * 5 + [1.0] * 5
    strip = [{k: v for k, v in d.items() if k != "weights.delta"} for d in first]
    assert strip == [{k: v for k, v in d.items() if k != "weights.delta"} for d in second]
    assert all(0.2 <= d["mu"] <= 0.6 and isinstance(d["mu"], float) for d in draws)
    assert all(
        d["gait.horizon"] in (12, 13, 14) and isinstance(d["gait.horizon"], int) for d in draws
    )
    assert all(d["weights.gamma"] in (10.0, 100.0) for d in draws)
    assert len({d["mu"] for d in first}) == 5  # five different draws
    again = spec_of(tmp_path, text)
    assert [again.values(p) for p in range(10)] == draws
    other = spec_of(tmp_path, text.replace("seed = 7", "seed = 8"))
    assert [other.values(p)["mu"] for p in range(5)] != [d["mu"] for d in first]


def test_random_without_ranges_samples_the_grid(tmp_path):
    text = SMALL + "[random]\nn = 40\nseed = 3\n"
    spec = spec_of(tmp_path, text)
    assert len(spec) == 40 and spec.axes == ("weights.delta", "mu", "vx")
    draws = [spec.values(p) for p in range(40)]
    assert all(
        d["weights.delta"] in (0.0, 10.0) and d["mu"] in (0.2, 0.5) and d["vx"] in (0.5, 1.0)
        for d in draws
    )
    assert len({tuple(d.values()) for d in draws}) == 8  # 40 draws reach all 8 combinations
    assert [spec_of(tmp_path, text).values(p) for p in range(40)] == draws


HAND = """
name = "paper-s2"
description = "{description}"
duration = 3.0
[robot]
com_height = 0.9
foot_length = 0.20
foot_width = 0.10
[gait]
sample_time = 0.1
single_support = 0.5
double_support = 0.1
horizon = 12
footsteps = 2
max_step_length = 0.5
min_step_width = 0.2
max_step_width = 0.4
double_support_zmp = "previous-foot"
[weights]
beta = 1.0
gamma = 50.0
delta = 5.0
alpha = 1e-6
[friction]
cone = "pyramid"
schedule = [ {{ t = 0.0, mu = 0.3 }} ]
ground = [ {{ t = 0.0, mu = 0.25 }} ]
[mpc]
terminal_constraint = true
[[command]]
t = 0.0
vx = 0.5
vy = 0.1
"""


def test_paths_and_shorthands_set_what_they_say(tmp_path):
    """A point's scenario equals the hand-written file with the same values."""
    spec = spec_of(
        tmp_path,
        """
base = "paper-s2"
[set]
duration = 3.0
"gait.max_step_length" = 0.5
weights.delta = 5                      # unquoted: a nested table, an int for a float key
[grid]
"weights.gamma" = [50, 100]
"robot.com_height" = [0.9]
"mpc.terminal_constraint" = [true]
mu = [0.3]
vx = [0.5]
"command[0].vy" = [0.1]
"friction.ground" = [ [ { t = 0.0, mu = 0.25 } ] ]
""",
    )
    hand = parse(tomllib.loads(HAND.format(description=load("paper-s2").description)))
    assert spec.scenario(0) == hand
    assert spec.values(0)["weights.gamma"] == 50.0 and isinstance(
        spec.values(0)["weights.gamma"], float
    )
    assert spec.scenario(1).params.weights.gamma == 100.0


def test_mu_without_ground_is_the_floor_too_and_ground_factor_scales_it(tmp_path):
    spec = spec_of(
        tmp_path,
        'base = "paper-s2"\n[set]\nduration = 2.4\n[grid]\nmu = [0.4]\nground_factor = [0.5, 1.0]\n',
    )
    plain = spec_of(tmp_path, 'base = "paper-s2"\n[set]\nduration = 2.4\n[grid]\nmu = [0.4]\n')
    s = plain.scenario(0)
    assert s.friction.mu == (0.4,) and s.ground is None and s.real_ground.mu == (0.4,)
    half = spec.scenario(0)
    assert half.friction.mu == (0.4,) and half.ground.mu == (0.2,) and half.ground.times == (0.0,)
    assert spec.scenario(1).ground.mu == (0.4,)


# --- bad specs are refused, naming the path, before anything runs ---------------------


@pytest.mark.parametrize(
    "body,words",
    [
        ('[grid]\n"gait.horizonn" = [12]\n', ["gait.horizonn", "did you mean 'horizon'"]),
        ('[grid]\n"gaits.horizon" = [12]\n', ["gaits"]),
        (
            '[grid]\n"gait.horizon" = [12, 12.5]\n',
            ["[grid] gait.horizon", "point 1", "12.5", "an integer"],
        ),
        ("[grid]\nmu = []\n", ["[grid] mu", "empty"]),
        (
            '[grid]\n"gait.single_support" = [0.5, 0.55]\n',
            ["[grid] gait.single_support", "point 1", "multiple"],
        ),
        ("[grid]\nmu = [0.3, -0.1]\n", ["[grid] mu", "point 1", "mu = -0.1"]),
        ('[grid]\n"command[3].vx" = [1.0]\n', ["command[3]", "1 entries"]),
        ('[set]\n"weights.beta" = -1.0\n[grid]\nmu = [0.3]\n', ["[set]", "weights.beta"]),
        (
            '[grid]\nmu = [0.3]\n"friction.schedule" = [[{ t = 0.0, mu = 0.2 }]]\n',
            ["friction.schedule", "shorthand mu"],
        ),
        (
            '[set]\nground_factor = 0.5\n[grid]\n"friction.ground" = [[{ t = 0.0, mu = 0.2 }]]\n',
            ["friction.ground", "ground_factor"],
        ),
        (
            '[grid]\n"weights.delta" = [1.0]\n[set]\n"weights.delta" = 2.0\n',
            ["weights.delta", "[set]"],
        ),
        ("[gird]\nmu = [0.3]\n", ["gird", "did you mean 'grid'"]),
        ("[set]\nduration = 2.4\n", ["nothing to sweep"]),
        ("[random]\nn = 3\nmu = [0.5, 0.2]\n", ["[random] mu", "low"]),
        (
            '[grid]\nmu = [0.3]\n[[plot]]\nx = "mu"\ny = "vx_meen"\n',
            ["[[plot]] 0.y", "vx_meen", "did you mean 'vx_mean'"],
        ),
        (
            '[grid]\nmu = [0.3]\n[[plot]]\nx = "mu"\ny = "vx_mean"\n'
            '[[plot]]\nx = "mu"\ny = "vx_mean"\n',
            ["[[plot]] 1", "writes vx_mean-vs-mu.png"],
        ),
    ],
)
def test_bad_specs_are_refused_naming_the_path(tmp_path, capsys, body, words):
    path = write(tmp_path, 'base = "paper-s2"\n' + body)
    out = tmp_path / "out"
    assert main(["sweep", str(path), "--out", str(out)]) == 3
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
    for w in words:
        assert w in err, (w, err)
    assert not out.exists()  # refused before anything ran


def test_plots_of_one_pair_of_columns_get_their_own_files():
    a = sweep.spec.Plot(x="mu", y="vx_mean")
    b = sweep.spec.Plot(x="mu", y="vx_mean", hue="vx")
    c = sweep.spec.Plot(x="mu", y="vx", color="vx_mean")
    assert len({a.name, b.name, c.name}) == 3 and "vx" in b.name


def test_plot_refuses_a_column_that_is_not_a_number(small_serial, tmp_path, capsys):
    _, result, _ = small_serial
    args = ["plot", str(result.results), "--x", "mu", "--y", "status"]
    code = main([*args, "--out", str(tmp_path / "p.png")])
    assert code == 2 and "a numeric column" in capsys.readouterr().err
    assert not (tmp_path / "p.png").exists()


def test_a_missing_base_is_named(tmp_path, capsys):
    path = write(tmp_path, 'base = "nowhere.toml"\n[grid]\nmu = [0.3]\n')
    assert main(["sweep", str(path), "--dry-run"]) == 3
    err = capsys.readouterr().err
    assert "base" in err and "nowhere.toml" in err and "paper-s2" in err


def test_base_is_found_beside_the_sweep_file(tmp_path, monkeypatch):
    (tmp_path / "mine.toml").write_text("duration = 2.4\n[gait]\nhorizon = 14\nfootsteps = 3\n")
    monkeypatch.chdir("/")
    spec = spec_of(tmp_path, 'base = "mine.toml"\n[grid]\nmu = [0.3]\n')
    assert spec.scenario(0).params.gait.horizon == 14


# --- rows ----------------------------------------------------------------------------


def test_rows_have_the_documented_columns(small_serial):
    spec, result, df = small_serial
    assert result.complete and result.ran == 8 and result.failed == 0
    assert list(df["point"]) == list(range(8))
    documented = [c.name for c in columns.describe()]
    assert list(df.columns) == ["point", *spec.axes, *documented[1:]]
    assert set(df["status"]) <= {"ok", "degraded"} and (df["error"] == "").all()
    for p in range(8):
        assert tuple(df.loc[p, list(spec.axes)]) == tuple(spec.values(p).values())


def test_a_row_equals_slipwalk_run_on_the_same_point(small_serial, tmp_path, capsys):
    spec, result, df = small_serial
    point = 5  # delta 10, mu 0.2, vx 1.0
    assert main(["sweep", spec.source, "--show-point", str(point)]) == 0
    scenario_file = write(tmp_path, capsys.readouterr().out, "point.toml")
    assert load(scenario_file) == spec.scenario(point)
    assert main(["run", str(scenario_file), "--out", str(tmp_path / "r"), "--no-figure"]) in (0, 1)
    summary = json.loads((tmp_path / "r" / "summary.json").read_text())
    expected = columns.flatten(summary["metrics"])
    row = df.loc[point]
    compared = [c.name for c in columns.METRICS if c.name not in TIMING_COLUMNS]
    assert len(compared) >= 20
    for name in compared:
        assert row[name] == expected[name] or (pd.isna(row[name]) and expected[name] is None), name
    assert row["status"] == ("degraded" if summary["degraded"] else "ok")


def test_steady_columns_follow_the_run(tmp_path):
    """Recomputed by hand from the run's samples: mean vx over whole steps in the window."""
    spec = spec_of(tmp_path, SMALL.replace("[set]", "steady_from = 1.0\n[set]"))
    row = runner.run_point(spec, 3)
    run = load_run(spec, 3)
    lands = run.footsteps["t_land"][1:]
    lands = lands[lands >= 1.0]
    t = run["t"]
    whole = (t > lands[0] + 1e-9) & (t <= lands[-1] + 1e-9)
    assert row["steady_vx_mean"] == pytest.approx(run["com_vx"][whole].mean(), abs=1e-12)
    window = t >= 1.0 - 1e-9
    need = np.hypot(run["rcof_x"], run["rcof_y"])
    assert row["steady_rcof_margin"] == pytest.approx((run["mu_ground"] - need)[window].min())
    assert row["steady_from_s"] == 1.0


def load_run(spec, point):
    from slipwalk.scenario import simulate

    return simulate(spec.scenario(point))


# --- where it runs --------------------------------------------------------------------


def test_serial_and_a_dask_cluster_give_the_same_table(small_serial, cluster, tmp_path):
    spec, _, serial = small_serial
    result = sweep.run(spec, tmp_path / "c", scheduler=cluster, progress=False)
    assert result.where == cluster and result.complete
    on_cluster = sweep.read(result.results)
    pd.testing.assert_frame_equal(untimed(serial), untimed(on_cluster), check_exact=True)


def test_workers_2_on_the_command_line_give_the_same_table(small_serial, tmp_path, capsys):
    spec, _, serial = small_serial
    assert main(["sweep", spec.source, "--out", str(tmp_path / "w"), "--workers", "2"]) == 0
    assert "2 local workers" in capsys.readouterr().out
    pd.testing.assert_frame_equal(
        untimed(serial), untimed(sweep.read(tmp_path / "w")), check_exact=True
    )


def square_or_fail(x):
    if x == 3:
        raise ValueError("three")
    return x * x


def test_executor_on_a_cluster_yields_each_item_once_and_failures_as_said(cluster):
    out = dict(map_unordered(square_or_fail, range(40), scheduler=cluster, on_error="yield"))
    assert sorted(out) == list(range(40))
    assert out[3] == ItemFailed("ValueError: three")
    assert all(out[i] == i * i for i in range(40) if i != 3)
    with pytest.raises(ValueError, match="three"):
        list(map_unordered(square_or_fail, range(40), scheduler=cluster))


# --- resume and failures ------------------------------------------------------------


class Interrupt:
    """run_point that is interrupted (Ctrl-C) on the n-th point it is given."""

    def __init__(self, n):
        self.n, self.calls = n, 0

    def __call__(self, spec, point):
        self.calls += 1
        if self.calls == self.n:
            raise KeyboardInterrupt
        return runner.run_point(spec, point)


def test_resume_after_an_interruption_gives_the_same_table(small_serial, tmp_path, monkeypatch):
    spec, _, full = small_serial
    out = tmp_path / "r"
    monkeypatch.setattr(driver, "run_point", Interrupt(4))
    with pytest.raises(KeyboardInterrupt):
        sweep.run(spec, out, workers=1, chunk=2, progress=False)
    state = json.loads((out / "sweep.json").read_text())
    assert state["state"] == "interrupted" and state["written"] == 3
    assert list(sweep.read(out)["point"]) == [0, 1, 2]  # nothing written is lost
    monkeypatch.undo()
    with pytest.raises(Exception, match="--resume"):
        sweep.run(spec, out, workers=1, progress=False)  # not over it without asking
    result = sweep.run(spec, out, workers=1, resume=True, progress=False)
    assert result.ran == 5 and result.complete
    assert json.loads((out / "sweep.json").read_text())["state"] == "complete"
    pd.testing.assert_frame_equal(untimed(full), untimed(sweep.read(out)), check_exact=True)


class Killed(BaseException):
    """The process dies: nothing after it runs."""


def test_a_killed_sweep_resumes_from_its_part_files(small_serial, tmp_path, monkeypatch):
    """Killed hard (no final merge): the chunks already flushed are kept."""
    spec, _, full = small_serial
    out = tmp_path / "k"

    def killed(self):
        raise Killed

    monkeypatch.setattr(driver, "run_point", Interrupt(6))
    monkeypatch.setattr(ResultStore, "finish", killed)
    with pytest.raises(Killed):
        sweep.run(spec, out, workers=1, chunk=2, progress=False, plots=False)
    assert len(list((out / PARTS).glob("*.parquet"))) == 2  # 4 points in two chunks
    monkeypatch.undo()
    result = sweep.run(spec, out, workers=1, resume=True, progress=False)
    assert result.ran == 4 and not (out / PARTS).exists()
    pd.testing.assert_frame_equal(untimed(full), untimed(sweep.read(out)), check_exact=True)


def test_resume_refuses_another_spec(small_serial, tmp_path):
    spec, _, _ = small_serial
    out = tmp_path / "o"
    sweep.run(spec, out, workers=1, progress=False)
    other = spec_of(tmp_path, SMALL.replace("duration = 2.4", "duration = 3.0"))
    with pytest.raises(Exception, match="another spec.*document"):
        sweep.run(other, out, workers=1, resume=True, progress=False)


def test_a_failing_point_is_recorded_and_the_rest_complete(tmp_path, monkeypatch, capsys):
    real = runner.simulate

    def simulate(scenario, **kw):
        if scenario.friction.mu == (0.5,) and scenario.params.weights.delta == 10.0:
            raise SolveError("at t = 0.300 s: the softened QP failed", "infeasible")
        return real(scenario, **kw)

    monkeypatch.setattr(runner, "simulate", simulate)
    path = write(tmp_path, SMALL)
    assert main(["sweep", str(path), "--out", str(tmp_path / "f"), "--workers", "1"]) == 1
    err = capsys.readouterr().err
    assert "2 of 8 points failed" in err and "softened QP failed" in err
    df = sweep.read(tmp_path / "f")
    failed = df[df["status"] == "failed"]
    assert list(failed["point"]) == [6, 7]
    assert (failed["error"] == "SolveError: at t = 0.300 s: the softened QP failed").all()
    assert failed["vx_mean"].isna().all() and failed["steps"].isna().all()
    rest = df[df["status"] != "failed"]
    assert len(rest) == 6 and rest["vx_mean"].notna().all() and (rest["error"] == "").all()
    args = ["sweep", str(path), "--out", str(tmp_path / "g"), "--workers", "1", "--allow-failed"]
    assert main(args) == 0


# --- the command line and the bundled sweeps ------------------------------------------


def test_dry_run_and_show_point(tmp_path, capsys):
    path = write(tmp_path, SMALL)
    assert main(["sweep", str(path), "--dry-run"]) == 0
    assert "8 points" in capsys.readouterr().out
    assert main(["sweep", "--list"]) == 0
    listed = capsys.readouterr().out
    assert all(name in listed for name in ("envelope", "delta-speed", "misestimate"))


def test_plot_draws_lines_and_heatmaps(small_serial, tmp_path, capsys):
    _, result, _ = small_serial
    line = tmp_path / "line.png"
    args = ["plot", str(result.results), "--x", "mu", "--y", "vx_mean", "--hue", "weights.delta"]
    assert main([*args, "--out", str(line)]) == 0
    assert line.stat().st_size > 10_000
    heat = tmp_path / "heat.png"
    args = ["plot", str(result.out), "--x", "mu", "--y", "vx", "--color", "rcof_max"]
    assert main([*args, "--where", "weights.delta=10", "--out", str(heat)]) == 0
    assert heat.stat().st_size > 10_000 and "(2 rows)" not in capsys.readouterr().out
    assert main(["plot", str(result.out), "--x", "mu", "--y", "nope", "--out", str(heat)]) == 2
    assert "--y" in capsys.readouterr().err


def test_bundled_sweeps_are_valid():
    for name in sweep.bundled():
        spec = sweep.load(name)
        spec.check(progress=False)
        assert spec.plots or name == "envelope"


def test_the_envelope_speed_rises_with_friction(tmp_path, capsys):
    """The bundled envelope: on every step timing the steady speed grows with mu until the
    step-length bound caps it at max_step_length / step duration."""
    out = tmp_path / "env"
    assert main(["envelope", "--out", str(out), "--workers", "1"]) == 0
    printed = capsys.readouterr().out
    assert "speed at mu 0.2" in printed and (out / "envelope.png").stat().st_size > 30_000
    df = sweep.read(out)
    assert (df["status"] != "failed").all()
    spec = sweep.load("envelope")
    for timing, part in df.groupby("gait.single_support"):
        part = part.sort_values("mu")
        speed = part["steady_vx_mean"].to_numpy()
        # on the reach-limited plateau the speeds differ by the QP's tolerance (~1e-9 m/s)
        assert np.all(np.diff(speed) >= -1e-6), (timing, speed)
        low = part[part["mu"] <= 0.2]["steady_vx_mean"].to_numpy()
        assert np.all(np.diff(low) > 0.01), (timing, low)  # friction-limited: strictly up
        gait = spec.scenario(int(part["point"].iloc[-1])).params.gait
        assert speed[-1] == pytest.approx(gait.max_step_length / gait.step_duration, rel=1e-3)
    fast, slow = (df[df["gait.single_support"] == t]["steady_vx_mean"].mean() for t in (0.3, 0.7))
    assert fast > slow  # shorter steps walk faster


def test_the_guide_documents_every_key_and_column():
    from pathlib import Path

    from slipwalk.sweep.spec import RANDOM_KEYS, SHORTHANDS, TOP_KEYS

    guide = (Path(__file__).resolve().parents[1] / "docs" / "guide" / "sweeps.md").read_text()
    for name in [c.name for c in columns.describe()] + list(TOP_KEYS) + list(SHORTHANDS):
        assert f"`{name}`" in guide or f"`[{name}]`" in guide or f"`[[{name}]]`" in guide, name
    for name in RANDOM_KEYS:
        assert f"`{name}`" in guide, name


def test_run_to_pandas(paper_runs):
    pd_ = pytest.importorskip("pandas")
    run = paper_runs["paper-s2"]
    df = run.to_pandas()
    assert isinstance(df, pd_.DataFrame) and len(df) == run.n
    assert list(df.columns) == list(run.samples) and np.array_equal(df["com_vx"], run["com_vx"])


def test_sweep_result_rate(small_serial):
    _, result, _ = small_serial
    assert result.rate > 0 and dataclasses.is_dataclass(result)
