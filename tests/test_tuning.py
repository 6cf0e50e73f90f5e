"""slipwalk tune (issue 28): seeded and resumable studies, the weight table and its use on
line, the errors. A few trials of the point mass on the LIPM (each walk a few tens of ms)."""

import dataclasses
import math
import tomllib

import numpy as np
import pytest

pytest.importorskip("optuna")

from slipwalk.errors import OutputError, ParameterError, ScenarioError  # noqa: E402
from slipwalk.scenario import files, load, simulate  # noqa: E402
from slipwalk.scenario.weights import (  # noqa: E402
    WeightBin,
    WeightTable,
    bundled_tables,
    dumps_table,
    load_table,
    parse_table,
)
from slipwalk.scenario.writer import dumps  # noqa: E402
from slipwalk.tuning import TuneParams, run, table  # noqa: E402
from slipwalk.tuning import study as tune_study  # noqa: E402

SMALL = TuneParams(commands=("forward", "sideways"), bins=2, trials=3, floors=1, duration=4.0)


def _toml(p, out) -> str:
    return dumps_table(table(p, run(p, out)))


@pytest.fixture(scope="module")
def tuned(tmp_path_factory):
    out = tmp_path_factory.mktemp("tune")
    return out, _toml(SMALL, out)


def test_same_seed_same_table(tuned, tmp_path):
    _, text = tuned
    assert _toml(SMALL, tmp_path / "again") == text
    other = TuneParams(**{**SMALL.__dict__, "seed": SMALL.seed + 1})
    assert _toml(other, tmp_path / "other") != text  # the seed decides the trials


def test_table_has_the_tune_provenance(tuned):
    _, text = tuned
    t = parse_table(tomllib.loads(text))
    info = t.info
    assert info["robot"] == "biped" and info["seed"] == SMALL.seed and info["trials"] == 3
    assert info["commands"] == ("forward", "sideways") and "slipwalk" in info
    assert [(b.lo, b.hi) for b in t.bins] == [(0.15, 0.375), (0.375, 0.6)]
    for b in t.bins:  # within the searched ranges, beta held
        assert b.beta == 1.0 and 1.0 <= b.gamma <= 300.0 and 0.5 <= b.delta <= 100.0


def test_resume_gives_the_uninterrupted_table(tuned, tmp_path, monkeypatch):
    _, text = tuned
    out = tmp_path / "cut"
    calls = {"n": 0}
    evaluate = tune_study.evaluate

    def interrupted(p, floors, weights, stop_at_fall=True):
        calls["n"] += 1
        if calls["n"] == 3:  # in the middle of bin 0's third trial
            raise KeyboardInterrupt
        return evaluate(p, floors, weights, stop_at_fall)

    monkeypatch.setattr(tune_study, "evaluate", interrupted)
    with pytest.raises(KeyboardInterrupt):
        run(SMALL, out)
    monkeypatch.setattr(tune_study, "evaluate", evaluate)
    with pytest.raises(Exception, match="--resume"):
        run(SMALL, out)  # a study is there: not silently started again
    assert dumps_table(table(SMALL, run(SMALL, out, resume=True))) == text
    # a user resumed with another option: the refusal names it (it only said "differ")
    other = dataclasses.replace(SMALL, velocity_tracking="stride")
    with pytest.raises(OutputError, match="velocity_tracking = the default there, 'stride' here"):
        run(other, out, resume=True)


def test_table_round_trips_through_toml():
    t = WeightTable(
        (WeightBin(0.1, 0.3, 1.0, 50.0, 20.0, tracked=0.8, slip=0.0),
         WeightBin(0.3, 0.7, 1.0, 5.0, 0.5, feasible=False)),
        (("robot", "biped"), ("seed", 3), ("commands", ("forward",))),
    )  # fmt: skip
    back = parse_table(tomllib.loads(dumps_table(t)))
    assert back.bins[0] == t.bins[0] and back.provenance == t.provenance
    assert math.isnan(back.bins[1].tracked) and back.bins[1].feasible is False
    assert [t.index(m) for m in (0.05, 0.1, 0.29, 0.3, 0.69, 2.0)] == [0, 0, 0, 1, 1, 1]


def _scenario_with_table(tmp_path, table_text: str) -> str:
    """paper-s2 naming a table beside it (a path relative to the scenario's folder)."""
    (tmp_path / "tab.toml").write_text(table_text)
    text = files.bundled()["paper-s2"].read_text()
    text = text.replace("beta = 1.0\ngamma = 100.0\ndelta = 1.0", 'table = "tab.toml"')
    path = tmp_path / "s.toml"
    path.write_text(text)
    return str(path)


TWO_BINS = """
[provenance]
robot = "biped"
[[bin]]
mu = [0.1, 0.3]
beta = 1.0
gamma = 100.0
delta = 50.0
[[bin]]
mu = [0.3, 0.7]
beta = 1.0
gamma = 10.0
delta = 0.5
"""


def test_scenario_names_a_table_and_its_weights_change_with_friction(tmp_path):
    path = _scenario_with_table(tmp_path, TWO_BINS)
    sc = load(path)  # paper-s2: 0.56, then 0.23 from 4.2 s (told a horizon ahead)
    assert sc.weight_table is not None and sc.params.weights.delta == 0.5
    r = simulate(sc)
    bins = r.weight_bins
    T, N = sc.params.gait.sample_time, sc.params.gait.horizon
    switch = round(4.2 / T) - N  # the first sample whose horizon reaches the drop
    assert (bins[:switch] == 1).all() and (bins[switch:] == 0).all()
    # the plan does not jump: the CoM acceleration's change over the switching samples is
    # no larger than the same walk's with the scenario's own weights throughout (measured:
    # 0.23 against 1.27 m/s^2 at the switch; the walk's largest, at a step change, 5.5)
    fixed = simulate(load("paper-s2"))

    def change(run):
        a = np.column_stack([run["com_ax"], run["com_ay"]])
        return np.abs(np.diff(a, axis=0)).max(axis=1)[switch - 1 : switch + 2]

    assert (change(r) <= change(fixed)).all()
    assert r["degraded"].sum() == 0
    # after the drop the low bin's delta (50) plans a lower RCoF than paper-s2's (1)
    k = round(4.2 / T)
    assert np.abs(r["rcof_x"][k:]).max() < 0.9 * np.abs(fixed["rcof_x"][k:]).max()


def test_scenario_with_a_table_writes_back_and_loads_the_same(tmp_path):
    sc = load(_scenario_with_table(tmp_path, TWO_BINS))
    back = files.parse(tomllib.loads(dumps(sc)))
    assert back == sc


def test_export_c_says_a_weight_table_is_not_exported(tmp_path):
    """The C core has no weight table: export-c says it bakes the first sample's bin."""
    from slipwalk.export import notes

    sc = load(_scenario_with_table(tmp_path, TWO_BINS))
    (note,) = notes(sc)
    assert "weight table" in note and "not exported" in note
    assert f"delta {sc.params.weights.delta:g}" in note
    assert notes(load("paper-s2")) == ()


def test_a_shortfall_names_the_bin_in_force_not_the_first(tmp_path):
    """A user's walk (found by a fresh pair of eyes): 0.8 m/s asked, 0.56 then 0.2 from
    5 s, a table whose ice bin prices speed (gamma 200, delta 80): the warning named the
    first sample's grippy bin (gamma 1) though the shortfall is the ice bin's."""
    from slipwalk.scenario.shortfall import shortfalls

    (tmp_path / "tab.toml").write_text(
        "[[bin]]\nmu = [0.05, 0.3]\nbeta = 1.0\ngamma = 200.0\ndelta = 80.0\n"
        "[[bin]]\nmu = [0.3, 1.0]\nbeta = 1.0\ngamma = 1.0\ndelta = 0.5\n"
    )
    (tmp_path / "s.toml").write_text(
        'name = "ice-table"\nduration = 10.0\n[weights]\ntable = "tab.toml"\n[friction]\n'
        "schedule = [{ t = 0.0, mu = 0.56 }, { t = 5.0, mu = 0.2 }]\n"
        "[[command]]\nt = 0.0\nvx = 0.8\n"
    )
    run = simulate(load(tmp_path / "s.toml"))
    assert run.scenario.params.weights.gamma == 1.0  # the first sample's bin
    (f,) = shortfalls(run)
    assert f.axis == "vx" and f.causes and f.weights is not None
    w, where = f.weights
    assert (w.gamma, w.delta) == (200.0, 80.0) and "bin mu 0.05-0.3" in where
    text = f.message(run.scenario)
    assert "gamma = 200" in text and "gamma = 1," not in text
    assert f.without >= 0.9 * 0.8  # the table's bins without those weights reach it


def test_bundled_tables_are_named_by_the_robot():
    t = load_table("biped")
    assert t.info["robot"] == "biped" and len(t.bins) >= 3
    assert t.bins[0].lo == pytest.approx(0.15) and t.bins[-1].hi == pytest.approx(0.6)
    assert load_table("talos").info["robot"] == "talos"
    assert load_table("g1").info["robot"] == "g1"
    d = load("talos-s2").to_dict()
    d["weights"] = {"table": "talos"}
    sc = files.parse(d)  # the first horizon is told 0.56: the top bin's weights
    assert sc.params.weights.delta == load_table("talos").bins[-1].delta


def test_another_robots_bundled_table_is_refused(tmp_path):
    """A fresh user's Talos scenario with ``table = "g1"`` was planned with G1's weights
    without a word: a bundled table is its robot's; another's is named, with what is
    allowed. A file is the user's choice, whoever made it."""
    d = load("talos-s2").to_dict()
    for key in ("beta", "gamma", "delta"):
        d["weights"].pop(key)
    for other in ("g1", "biped"):
        d["weights"]["table"] = other
        with pytest.raises(ScenarioError) as e:
            files.parse(d)
        assert (e.value.field, e.value.value) == ("weights.table", other)
        assert e.value.allowed == '"talos" (its robot\'s bundled table) or a weight table file'
        assert f'the bundled "{other}" table is tuned on {other} walks' in str(e.value)
    point_mass = load("paper-s2").to_dict()
    for key in ("beta", "gamma", "delta"):
        point_mass["weights"].pop(key)
    point_mass["weights"]["table"] = "talos"
    with pytest.raises(ScenarioError, match='"biped" .*for the point-mass biped'):
        files.parse(point_mass)
    (tmp_path / "g1.toml").write_text(bundled_tables()["g1"].read_text())
    d["weights"]["table"] = str(tmp_path / "g1.toml")
    assert files.parse(d).weight_table.info["robot"] == "g1"
    assert load_table("g1").info["robot"] == "g1"  # without a scenario: any


@pytest.mark.parametrize(
    "change, field",
    [
        ({"robot": "atlas"}, "tune.robot"),
        ({"commands": ("forward", "jump")}, "tune.commands"),
        ({"commands": ()}, "tune.commands"),
        ({"friction": (0.6, 0.2)}, "tune.friction"),
        ({"friction": (0.0, 0.5)}, "tune.friction"),
        ({"bins": 0}, "tune.bins"),
        ({"trials": 0}, "tune.trials"),
        ({"trials": 2.5}, "tune.trials"),
        ({"seed": -1}, "tune.seed"),
        ({"slip_bound": 0.0}, "tune.slip_bound"),
        ({"delta": (0.0, 100.0)}, "tune.delta"),
        ({"duration": 2.0}, "tune.duration"),
        ({"velocity_tracking": "strides"}, "tune.velocity_tracking"),
    ],
)
def test_bad_tune_params_name_the_field(change, field):
    with pytest.raises(ParameterError) as e:
        TuneParams(**change)
    assert e.value.field == field


def test_bad_tables_name_the_key(tmp_path):
    with pytest.raises(ScenarioError, match=r"bin\[1\]\.mu"):
        parse_table(tomllib.loads(TWO_BINS.replace("mu = [0.3, 0.7]", "mu = [0.35, 0.7]")))
    with pytest.raises(ScenarioError, match=r"bin\[0\]\.delta"):
        parse_table(tomllib.loads(TWO_BINS.replace("delta = 50.0", "delta = -1.0")))
    with pytest.raises(ScenarioError, match=r"bin\[0\]\.alpha"):
        parse_table(tomllib.loads(TWO_BINS.replace("delta = 50.0", "delta = 5.0\nalpha = 1.0")))
    with pytest.raises(ScenarioError, match="weights.table"):
        load_table("bipd")
    d = load("paper-s2").to_dict()
    d["weights"] = {"table": "biped", "delta": 3.0}
    with pytest.raises(ScenarioError, match="weights.delta"):
        files.parse(d)


def test_cli_refuses_bad_input_and_an_existing_tune(tmp_path, capsys):
    from slipwalk.cli import main

    out = str(tmp_path / "t")
    assert main(["tune", "--friction", "0.6", "0.2", "--out", out]) == 2
    err = capsys.readouterr().err
    assert "--friction" in err and "Traceback" not in err
    args = ["tune", "--bins", "1", "--trials", "1", "--commands", "forward", "--duration", "4",
            "--floors", "1", "--workers", "1", "--out", out]  # fmt: skip
    assert main(args) in (0, 1)
    assert (tmp_path / "t" / "weights.toml").exists() and (
        tmp_path / "t" / "trials.parquet"
    ).exists()
    assert main(args) != 0  # not overwritten without --force
    assert "--resume" in capsys.readouterr().err
    assert main([*args, "--resume"]) in (0, 1)
    assert main([*args, "--force"]) in (0, 1)
    import pandas as pd

    df = pd.read_parquet(tmp_path / "t" / "trials.parquet")
    assert {"beta", "gamma", "delta", "mu", "command", "tracked", "fell", "slip"} <= set(df.columns)
    assert set(df["kind"]) == {"trial", "paper", "bundled"}


@pytest.mark.parametrize("friction", [(0.5, 0.3), (0.2, 3.0), (0.0, 0.5), (0.3, 0.3)])
def test_a_bad_friction_range_gets_one_message(friction):
    """A user was told '0 <= low <= high <= 2' for (0.5, 0.3) and '0 < low < high' for
    (0.0, 0.5): each contradicts the other. One rule now, said the same way."""
    with pytest.raises(ParameterError) as e:
        TuneParams(friction=friction)
    assert e.value.field == "tune.friction"
    assert e.value.allowed == "(low, high) with 0 < low < high <= 2"


def test_a_bad_table_file_is_named_in_its_error(tmp_path):
    path = tmp_path / "mine.toml"
    path.write_text(TWO_BINS.replace("mu = [0.3, 0.7]", "mu = [0.35, 0.7]"))
    with pytest.raises(ScenarioError, match=r"weights.table .*mine.toml: bin\[1\]\.mu"):
        load_table(path)


def test_a_told_friction_outside_the_table_is_said():
    """A user's floor of 0.8 under the biped table (0.15 to 0.6) was planned with the last
    bin's weights without a word."""
    d = load("paper-s2").to_dict()
    for key in ("beta", "gamma", "delta"):
        d["weights"].pop(key)
    d["weights"]["table"] = "biped"
    d["friction"]["schedule"] = [{"t": 0.0, "mu": 0.8}, {"t": 4.0, "mu": 0.3}]
    (line,) = files.parse(d).late_changes()
    assert line.startswith("friction.schedule[0].mu = 0.8 is outside the weight table's")
    assert "0.15 to 0.6" in line and "last bin's weights" in line
    d["friction"]["schedule"] = [{"t": 0.0, "mu": 0.56}, {"t": 4.0, "mu": 0.23}]
    assert files.parse(d).late_changes() == []


def test_a_stride_tune_walks_every_trial_with_stride_tracking():
    """The sideways command is what per-sample tracking sways away (docs/guide/tuning.md,
    the Talos table): a tune can walk its trials, its references and its held-out walks
    with stride tracking, said in its command and provenance; the default keeps the head
    of the tunes made before the option (they resume)."""
    from slipwalk.tuning.trials import scenario_spec, tuning_floors

    p = TuneParams(bins=1, trials=2, velocity_tracking="stride")
    floor = tuning_floors(p, 0)[0]
    sc = files.parse(scenario_spec(p, floor, "sideways", (1.0, 10.0, 1.0)))
    assert sc.params.velocity_tracking == "stride"
    assert "--velocity-tracking stride" in p.command()
    assert ("velocity_tracking", "stride") in table(p, [_a_bin(p)]).provenance
    d = TuneParams(bins=1, trials=2)
    assert "velocity_tracking" not in d.head() and "--velocity-tracking" not in d.command()
    assert (
        files.parse(scenario_spec(d, floor, "sideways", (1.0, 10.0, 1.0))).params.velocity_tracking
        == "sample"
    )


def _a_bin(p):
    walk = {"slip": 0.0}
    best = {"weights": (1.0, 10.0, 1.0), "value": 0.5, "feasible": True, "walks": [walk]}
    return {"lo": p.friction[0], "hi": p.friction[1], "best": best}
