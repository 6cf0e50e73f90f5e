"""Issue 27 ("Third week with slipwalk"): what the docs say is what a user measures, and no
input reaches a traceback. One section per item of the issue."""

import dataclasses
import importlib.util
import math
from pathlib import Path

import numpy as np
import pytest

from slipwalk.scenario import load

# the short walks end before their scenarios' later friction changes, and say so
pytestmark = pytest.mark.filterwarnings(
    "ignore:.*at or after the end of the run:slipwalk.errors.SlipwalkWarning"
)
ROOT = Path(__file__).resolve().parents[1]
HAVE_HUMANOID = all(importlib.util.find_spec(m) for m in ("mujoco", "mink", "cmeel"))
humanoid = pytest.mark.skipif(not HAVE_HUMANOID, reason="needs slipwalk[humanoid]")


# -- item 1: times and sizes ---------------------------------------------------------------


def _short(name, duration):
    return dataclasses.replace(load(name), name=f"{name}-short", duration=duration)


@humanoid
def test_humanoid_walks_in_processes_are_the_serial_walks():
    """`reproduce --jobs` walks the humanoid experiments in forked processes: every
    measured array is the one process's, bit for bit."""
    from slipwalk.paper.humanoid import humanoid_experiments

    scenarios = (_short("talos-s2", 0.6), _short("g1-walk", 0.6))
    _, serial = humanoid_experiments(scenarios, ("torque",), jobs=1, progress=False)
    _, forked = humanoid_experiments(scenarios, ("torque",), jobs=2, progress=False)
    assert (
        list(serial.pairs)
        == list(forked.pairs)
        == [
            ("talos-s2-short", "torque"),
            ("g1-walk-short", "torque"),
        ]
    )
    for key, a in serial.pairs.items():
        b = forked.pairs[key]
        for (_, x), (_, y) in zip(a.replays, b.replays, strict=True):
            assert x.robot == y.robot and len(x.t) == len(y.t) > 100
            for field in ("com", "dcom", "dcm", "torque_usage"):
                np.testing.assert_array_equal(getattr(x, field), getattr(y, field))
            for side in ("right", "left"):
                np.testing.assert_array_equal(x.force[side], y.force[side])
                np.testing.assert_array_equal(x.feet[side], y.feet[side])
            assert x.summary()["total_slip"] == y.summary()["total_slip"]


@pytest.fixture(scope="module")
def talos_short():
    """talos-s2's first 0.6 s walked both ways (the torque controller)."""
    if not HAVE_HUMANOID:
        pytest.skip("needs slipwalk[humanoid]")
    from slipwalk.paper.humanoid import talos_experiment

    return talos_experiment(_short("talos-s2", 0.6), frames=False, progress=False)


def test_cpu_over_physics_is_the_walk_over_bare_mujoco_stepping(talos_short):
    """The controllers table's speed figure: the walk's CPU time over MuJoCo's own
    stepping of it, measured in the same walk; the walk does more than step."""
    for _, rep in talos_short.replays:
        s = rep.summary()
        assert rep.step_time > 0 and rep.substeps == 1
        expected = rep.cpu_time / (len(rep.t) * rep.step_time)
        assert s["cpu_over_physics"] == pytest.approx(expected)
        assert math.isfinite(s["cpu_over_physics"]) and s["cpu_over_physics"] > 1.0


# -- item 3: said, not silent -------------------------------------------------------------


def _walk_stub(plan_ratio, mu, slip, fell=False):
    from types import SimpleNamespace

    summary = {"fell": fell, "fall_time": 1.0, "total_slip": slip, "cpu_over_physics": 20.0}
    return SimpleNamespace(
        plan_ratio=np.asarray(plan_ratio), mu=np.asarray(mu), summary=lambda: summary
    )


def test_no_expectation_of_a_blind_walk_the_floor_never_limits():
    """Issue 27, item 3: on a floor that gives all the blind plan asks (talos-turn on 0.56)
    'blind 10x or falls' cannot hold; the row says n/a and what the plan asked, and the
    verdict does not count it as missed. Where the floor limits it, it is expected."""
    from slipwalk.paper.humanoid import ControllerComparison, TalosExperiment

    aware = _walk_stub([0.1, 0.12], [0.56, 0.56], 0.7e-3)
    grippy = TalosExperiment(aware, _walk_stub([0.1, 0.14], [0.56, 0.56], 0.6e-3), 0.56)
    assert not grippy.floor_limits and grippy.met == (True, None)
    assert grippy.blind_note == "n/a: asks at most 0.14, 25 % of the floor's mu"
    ok, text = grippy.verdict
    assert ok and "nothing expected" in text
    ice = TalosExperiment(aware, _walk_stub([0.1, 0.105], [0.56, 0.07], 0.6e-3), 0.07)
    assert ice.floor_limits and ice.met == (True, False)
    cmp = ControllerComparison({("talos-turn", "torque"): grippy, ("talos-s2", "torque"): ice})
    ok, text = cmp.verdict
    assert not ok and "missed on talos-s2 (torque: blind)" in text
    assert "talos-turn (" not in text and "nothing is expected on talos-turn" in text
    rows = {r["scenario"]: r for r in cmp.table_rows()}
    assert rows["talos-turn"]["blind_met"] == grippy.blind_note
    assert rows["talos-s2"]["blind_met"] is False


def _g1_sideways(tmp_path=None, **weights):
    from slipwalk.scenario import parse

    d = load("g1-walk").to_dict()
    d["duration"] = 6.0
    d["weights"] = dict(d["weights"], **weights)
    d["mpc"] = dict(d.get("mpc", {}), velocity_tracking="stride")
    d["command"] = [{"t": 0.0, "vx": 0.0, "vy": 0.1, "wz": 0.0}]
    d["friction"] = dict(d["friction"], schedule=[{"t": 0.0, "mu": 0.56}])
    return parse(d)


def test_a_walk_short_of_its_command_names_the_weight_that_prices_it():
    """Issue 27 item 3 and issue 28 item 3 (one check for both): G1 sideways with
    g1-walk's delta 50 barely moves; the warning names delta and what delta = 0 reaches."""
    from slipwalk.scenario import simulate
    from slipwalk.scenario.shortfall import TRACKED, shortfalls, warning

    run = simulate(_g1_sideways())
    (short,) = shortfalls(run)
    assert short.axis == "vy" and short.asked == 0.1 and short.reached < 0.02
    # delta prices nearly all of it (0.089 without it); gamma's ZMP pull the last 1 %
    assert short.causes[0] == "delta" and short.without >= TRACKED * 0.1
    assert short.alone > 0.8 * 0.1 if len(short.causes) > 1 else short.causes == ("delta",)
    text = warning(run)
    assert "sideways (vy) reaches" in text and "[weights] delta = 50" in text
    assert f"the same walk reaches {short.without:.3g} m/s" in text
    assert shortfalls(simulate(_g1_sideways(delta=0.0, gamma=0.0))) == []  # tracks: no word


def test_a_weight_that_prices_most_of_a_shortfall_is_named_though_reach_limits_the_rest():
    """A user's G1 sideways 0.1 m/s on mu 0.15 (delta 50, gamma 0, per-sample tracking)
    reached 0: "the steps' reach and the ZMP's support hold it back, not a weight", though
    delta = 0 reaches 0.044 m/s; the reach limits only what delta does not price."""
    from slipwalk.scenario import parse, simulate
    from slipwalk.scenario.shortfall import GAIN, shortfalls, warning

    gait = {"single_support": 0.5, "double_support": 0.2, "horizon": 14, "max_step_length": 0.25,
            "min_step_width": 0.16, "max_step_width": 0.3, "double_support_zmp": "midpoint"}  # fmt: skip
    side = {"duration": 6.0, "robot": {"model": "g1"}, "gait": gait,
            "weights": {"gamma": 0.0, "delta": 50.0},
            "friction": {"schedule": [{"t": 0.0, "mu": 0.15}]},
            "command": [{"t": 0.0, "vy": 0.1}]}  # fmt: skip
    run = simulate(parse(side))
    (short,) = shortfalls(run)
    assert short.reached < 0.01 and short.causes == ("delta",) and short.limited
    assert short.without - short.reached > GAIN * 0.1
    text = warning(run)
    assert "[weights] delta = 50 prices it, and the steps' reach" in text
    assert "not a weight" not in text
    free = simulate(parse({**side, "weights": {"gamma": 0.0, "delta": 0.0}}))
    (rest,) = shortfalls(free)  # without a weight: the reach alone
    assert rest.causes == () and "not a weight" in warning(free)


def test_a_shortfall_whose_every_variant_runs_away_says_so():
    """A fresh user's sideways 0.5 m/s on mu 0.08: every variant without the weights and
    the friction rows lost its balance, and the warning quoted the walk's own 0.002 m/s
    as what it reached "without delta, gamma and the friction rows"."""
    from slipwalk.scenario import parse, simulate
    from slipwalk.scenario.shortfall import warning

    ice = {"duration": 6.0, "friction": {"schedule": [{"t": 0.0, "mu": 0.08}]},
           "command": [{"t": 0.0, "vy": 0.5}]}  # fmt: skip
    text = warning(simulate(parse(ice)))
    assert text.endswith("(without delta, gamma and the friction rows: it loses its balance)")


def test_a_shortfall_of_a_walk_pushed_after_its_last_window_is_still_said():
    """The shortfall's variants stop at the last window's end: a push after it raised
    "push[0].t = 5.0 is invalid: expected a time in [0, duration = 4)" (5 of 79 episodes of
    a G1 campaign, whose records now keep validate's warnings)."""
    from slipwalk.scenario import Push, simulate
    from slipwalk.scenario.shortfall import shortfalls

    s = _g1_sideways()
    pushed = dataclasses.replace(s, pushes=(Push(t=s.duration - 0.2, dv=(0.02, 0.0)),))
    (short,) = shortfalls(simulate(pushed))
    assert short.axis == "vy" and short.stop < pushed.pushes[0].t
    assert short.causes[0] == "delta"


def test_a_shortfall_that_either_weight_alone_prices_says_both():
    # a fresh user: g1-walk's warning named gamma = 100 alone, though delta = 0 alone
    # (the weight its description points to) reaches 91 % of the command too
    from slipwalk.scenario import simulate
    from slipwalk.scenario.shortfall import shortfalls, warning

    run = simulate(load("g1-walk"))
    (short,) = shortfalls(run)
    assert short.causes == ("gamma",) and [c for c, _ in short.others] == [("delta",)]
    v = short.others[0][1]
    assert v >= 0.9 * short.asked
    assert f"with delta = 0 instead, {v:.3g} m/s" in warning(run)


def test_run_prints_the_shortfall_once_and_a_tracked_walk_nothing(tmp_path, capsys):
    from slipwalk.cli import main
    from slipwalk.scenario.writer import dumps

    path = tmp_path / "g1-side.toml"
    path.write_text(dumps(_g1_sideways()), encoding="utf-8")
    assert main(["run", str(path), "--out", str(tmp_path / "a"), "--no-figure"]) == 0
    err = capsys.readouterr().err.splitlines()
    assert [line for line in err if "does not reach its command" in line] == [
        next(line for line in err if line.startswith("slipwalk: warning: g1-walk does not"))
    ]
    assert main(["run", "paper-s1-beta", "--out", str(tmp_path / "b"), "--no-figure"]) == 0
    assert "does not reach" not in capsys.readouterr().err


# -- item 4: numbers that add up ----------------------------------------------------------


def test_slip_per_tick_adds_up_to_the_total_slip_of_a_humanoid(talos_short):
    """Issue 27, item 4: validate's "slip before/after the detection" is split from the
    per-tick slip; a humanoid's counts only loaded soles, as its total slip does."""
    for _, rep in talos_short.replays:
        per_tick = rep.slip_per_tick()
        assert per_tick.shape == rep.t.shape and per_tick.sum() > 0
        assert per_tick.sum() == pytest.approx(rep.summary()["total_slip"], rel=1e-12)


def test_validate_estimate_line_adds_up(tmp_path, capsys):
    """The point-mass biped on unannounced ice, estimated on line: the line's before and
    after sum to the total slip it names, which is validation.json's."""
    import json
    import re

    from slipwalk.cli import main
    from slipwalk.scenario.writer import dumps

    pytest.importorskip("mujoco")
    path = tmp_path / "ice.toml"
    path.write_text(dumps(dataclasses.replace(load("unknown-ice"), duration=6.0)), "utf-8")
    out = tmp_path / "v"
    assert main(["validate", str(path), "--out", str(out), "--no-figure"]) == 0
    line = next(x for x in capsys.readouterr().out.splitlines() if "estimate:" in x)
    total, before, after = map(
        float,
        re.search(
            r"total slip ([\d.]+) mm, ([\d.]+) mm before .* ([\d.]+) mm after", line
        ).groups(),
    )
    assert before + after == pytest.approx(total, abs=2e-3)  # rounded to 1 µm each
    v = json.loads((out / "validation.json").read_text())
    assert total == pytest.approx(1e3 * v["summary"]["total_slip"], abs=1e-3)
    assert "detected at" in line and "no slip measured" not in line


# -- item 5: the docs say what the tool does ---------------------------------------------


def _subcommands():
    import argparse

    from slipwalk.cli import parser

    sub = next(a for a in parser()._actions if isinstance(a, argparse._SubParsersAction))
    return sub.choices


def test_every_subcommand_has_a_description():
    missing = [name for name, p in _subcommands().items() if not p.description]
    assert not missing


@pytest.mark.parametrize(
    "command,guide",
    [("bench", "bench"), ("export-c", "export"), ("reproduce", "reproduce"), ("stress", "stress")],
)
def test_a_guides_synopsis_lists_every_option(command, guide):
    """Issue 27, item 5: the synopsis at the top of a guide names every option of its
    subcommand (``bench``'s lacked --no-humanoid and --no-sweep)."""
    import re

    text = (ROOT / "docs" / "guide" / f"{guide}.md").read_text()
    synopsis = re.search(r"```bash\n(.*?)```", text, re.S).group(1)
    assert synopsis.startswith(f"slipwalk {command}")
    shown = set(re.findall(r"--[a-z][a-z-]*", synopsis))
    p = _subcommands()[command]
    options = {o for a in p._actions for o in a.option_strings if o.startswith("--")}
    assert options - {"--help"} <= shown, sorted(options - {"--help"} - shown)


def test_export_c_help_names_what_is_exported_and_what_is_the_callers(capsys):
    """Issue 26, item 2 (was issue 27, item 5): --help says the modes the C core plans and
    that the friction under the horizon (patches, an online estimate) is the caller's mu."""
    from slipwalk.cli import main

    with pytest.raises(SystemExit):
        main(["export-c", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    for what in ("turning", "footstep plans", "stride tracking", "adaptive step timing",
                 "friction patches", "online estimate", "caller's mu"):  # fmt: skip
        assert what in text, what


def test_adaptive_timing_refusal_names_which_of_the_five(tmp_path):
    """The refusal says which of the five things that keep the fixed timing the file has."""
    from slipwalk.errors import ParameterError
    from slipwalk.scenario import simulate

    s = load("unknown-ice")
    s = dataclasses.replace(s, params=dataclasses.replace(s.params, step_timing="adaptive"))
    with pytest.raises(ParameterError, match="mpc.step_timing") as e:
        simulate(s)
    assert "it estimates the floor on line" in str(e.value)
    assert "turns" not in str(e.value).split("(adaptive")[0]
    guide = (ROOT / "docs" / "guide" / "step-timing.md").read_text()
    assert "online estimation" in guide and "which of the five" in guide


def test_export_of_estimation_or_patches_says_mu_is_the_callers(tmp_path, recwarn):
    """Issue 26, item 2 (was issue 27, item 3): export-c of a scenario that estimates or has
    patches succeeds and says, in one note each, that the estimate and the patches' friction
    are the caller's mu input; an export of a stride-tracking turn (refused before issue 26)
    succeeds with no note and no warning."""
    from slipwalk.errors import SlipwalkWarning
    from slipwalk.export import export_c

    (estimate,) = export_c("unknown-ice", tmp_path / "a").notes
    assert "estimat" in estimate and "caller's mu" in estimate
    (patches,) = export_c("slippery-patch", tmp_path / "b").notes
    assert "patch" in patches and "caller's floor map" in patches and "mu input" in patches
    assert export_c("circle-grippy", tmp_path / "c").notes == ()
    assert not [w for w in recwarn if issubclass(w.category, SlipwalkWarning)]


def test_the_docs_index_links_every_guide():
    """Issue 27, item 5: the docs' home page links every guide of the site's nav."""
    import re

    nav = re.findall(r"(guide/[a-z-]+\.md)", (ROOT / "mkdocs.yml").read_text())
    index = (ROOT / "docs" / "index.md").read_text()
    guides = sorted(
        p.relative_to(ROOT / "docs").as_posix() for p in (ROOT / "docs/guide").glob("*.md")
    )
    assert sorted(nav) == guides
    missing = [g for g in guides if f"]({g})" not in index]
    assert not missing


# -- item 6: an interrupted command leaves no folder it made --------------------------------


def test_interrupted_run_leaves_no_folder_it_made(tmp_path, monkeypatch):
    """Issue 27, item 6: `--out o22/deep` interrupted (Ctrl-C, SIGTERM) leaves no `o22/`;
    a folder that was there stays."""
    import slipwalk.scenario as sc
    from slipwalk.cli import main

    def interrupt(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(sc, "simulate", interrupt)
    (tmp_path / "kept").mkdir()
    assert main(["run", "paper-s2", "--out", str(tmp_path / "o22" / "deep")]) == 130
    assert main(["run", "paper-s2", "--out", str(tmp_path / "kept" / "a" / "b")]) == 130
    assert sorted(p.name for p in tmp_path.iterdir()) == ["kept"]
    assert list((tmp_path / "kept").iterdir()) == []


def test_a_file_option_makes_its_folder_only_when_it_writes(tmp_path):
    """`--video vids/w.mp4` (any file option checked by prepare_file) makes `vids/` when the
    file is written, not before the work; a folder that cannot be made is refused first."""
    from slipwalk.errors import OutputError
    from slipwalk.output import prepare_file, write_text

    target = tmp_path / "vids" / "deep" / "w.mp4"
    assert prepare_file(target, False, "--video") == target
    assert not (tmp_path / "vids").exists()
    write_text(target, "x")
    assert target.read_text() == "x"
    (tmp_path / "file").write_text("")
    with pytest.raises(OutputError, match="--video .*not a directory"):
        prepare_file(tmp_path / "file" / "w.mp4", False, "--video")


# -- item 8: small ones ---------------------------------------------------------------------

CODE_WIDTH = 84  # [characters] of a code block on the site in a 1280 px wide window


def test_the_step_timing_pages_code_fits_the_page():
    """Issue 27, item 8: no line of the step-timing guide's code blocks is wider than the
    site shows without scrolling (688 px of code at 1280 px, measured in Chromium)."""
    import re

    text = (ROOT / "docs" / "guide" / "step-timing.md").read_text()
    blocks = re.findall(r"```[a-z]*\n(.*?)```", text, re.S)
    wide = [line for b in blocks for line in b.splitlines() if len(line) > CODE_WIDTH]
    assert blocks and not wide, wide


def test_init_dash_writes_the_scenario_to_standard_output(tmp_path, capsys, monkeypatch):
    import tomllib

    from slipwalk.cli import main
    from slipwalk.scenario import parse

    monkeypatch.chdir(tmp_path)
    assert main(["init", "paper-s2", "-"]) == 0
    out = capsys.readouterr().out
    assert list(tmp_path.iterdir()) == []  # no file named "-"
    # the copy without its name: redirected into a file, it is named after the file
    assert "name" not in tomllib.loads(out)
    (tmp_path / "mine.toml").write_text(out)
    assert load(str(tmp_path / "mine.toml")) == dataclasses.replace(load("paper-s2"), name="mine")
    assert parse(tomllib.loads(out)).params == load("paper-s2").params


def test_a_duplicated_toml_key_is_named(tmp_path, capsys):
    from slipwalk.cli import main

    path = tmp_path / "dup.toml"
    path.write_text('name = "a"\nduration = 1.2\n[gait]\nhorizon = 16\nhorizon = 12\n')
    assert main(["run", str(path), "--out", str(tmp_path / "o")]) == 3
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1
    assert "the key horizon is given twice (line 5: horizon = 12)" in err


# -- item 9: no input reaches a traceback -------------------------------------------------


@humanoid
@pytest.mark.parametrize("x", [60.0, 1e6])
def test_a_humanoid_starts_far_from_the_origin(x):
    """`[start] x = 60` (or 1e6) failed its first whole-body QP: the start pose's IK began
    at the origin; it begins under the first CoM now, and the walk is the origin's."""
    from slipwalk.physics.humanoid import walk

    d = load("talos-s2").to_dict()
    d["duration"] = 0.3
    d["start"] = dict(d.get("start", {}), x=x)
    from slipwalk.scenario import parse

    rep = walk(parse(d), progress=False)
    assert not rep.fell and abs(rep.com[-1, 0] - x) < 0.05
    assert rep.summary()["total_slip"] < 1e-5


@pytest.mark.skipif(
    __import__("shutil").which("cc") is None or __import__("shutil").which("make") is None,
    reason="no C compiler (cc and make)",
)
@pytest.mark.parametrize("wz", ["0", "0.8"], ids=["straight", "turning"])
def test_the_c_core_under_address_and_undefined_behaviour_sanitizers(tmp_path, wz):
    """Issue 27, item 9: the exported C core, built with -fsanitize=address,undefined,
    walks random ticks (pushes, commands, frictions; turning: yaw rates up to 0.8 rad/s,
    which switch the keys' turned row sets, issue 26) and refuses every bad input with
    its code: no sanitizer finding (any ends the program), no bad input accepted."""
    import subprocess

    from slipwalk.errors import ExportError
    from slipwalk.export import build, export_c, program

    flags = ("-fsanitize=address,undefined", "-fno-sanitize-recover=all", "-fno-omit-frame-pointer")
    e = export_c("paper-s2", tmp_path / "export")
    try:
        build(e.directory, flags=flags)
        exe = program(ROOT / "tests" / "c" / "sanitized.c", e.directory, tmp_path / "san", flags)
    except ExportError as exc:  # a compiler without the sanitizers' runtime
        pytest.skip(f"no sanitizer build here: {exc}")
    done = subprocess.run(
        [str(exe), "20000", wz], capture_output=True, text=True, timeout=600,
        env={"ASAN_OPTIONS": "detect_leaks=1", "UBSAN_OPTIONS": "print_stacktrace=1"},
    )  # fmt: skip
    assert done.returncode == 0, done.stdout + done.stderr[-2000:]
    said = done.stdout.split()
    assert said[:2] == ["ticks", "20000"] and said[-2:] == ["refused", "15"]  # 15 bad inputs
    statuses = list(map(int, said[3:7]))
    assert sum(statuses) == 20000 and statuses[0] > 1000 and statuses[2] > 0  # pushed
    assert "runtime error" not in done.stderr and "Sanitizer" not in done.stderr


LONG = "a" * 300  # a path component over the file system's 255 bytes


@pytest.mark.parametrize(
    "argv,code,named",
    [
        (["validate", "paper-s2", "--ground-mu", "1e308", "--out", "{tmp}/v"], 2, "--ground-mu"),
        (["run", "paper-s2", "--rate", "1e12", "--out", "{tmp}/r"], 2, "--rate"),
        (["run", "paper-s2", "--rate", "1000", "--swing-apex", "1e308", "--out", "{tmp}/r"],
         2, "--swing-apex"),
        (["run", "paper-s2", "--out", "{tmp}/" + LONG], 2, "--out"),
        (["init", "paper-s2", "{tmp}/" + LONG + ".toml"], 2, "FILE"),
        (["validate", "talos-s2", "--out", "{tmp}/v", "--video", "{tmp}/" + LONG + ".mp4"],
         2, "--video"),
        (["run", LONG, "--out", "{tmp}/r"], 3, "file"),
        (["tune", "--trials", "1", "--bins", "1", "--out", "{tmp}/" + LONG], 2, "--out"),
        (["stress", "--episodes", "1", "--out", "{tmp}/" + LONG + ".json"], 2, "--out"),
        (["stress", "--episodes", "1", "--export", "0", "{tmp}/" + LONG + ".toml"],
         2, "--export"),
        (["stress", "--robot", "g1", "--episodes", "1", "--export", "0",
          "{tmp}/" + LONG + ".toml"], 2, "--export"),
        (["sweep", "--out", "{tmp}/" + LONG], 2, "--out"),
    ],
)  # fmt: skip
def test_bad_options_are_one_line_naming_the_option(tmp_path, capsys, argv, code, named):
    """Issue 27, item 9: each gets one line naming the option (exit 2) or the scenario
    (exit 3), never an internal error (7); nothing is written."""
    from slipwalk.cli import main

    try:
        got = main([a.replace("{tmp}", str(tmp_path)) for a in argv])
    except SystemExit as exc:  # argparse's usage errors
        got = exc.code
    assert got == code
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "internal error" not in err
    assert named in err
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(
    "key,value,field",
    [
        ("[estimator]\nslip_ticks", "100000", "estimator.slip_ticks"),
        ("[estimator]\nhold_ticks", "100000", "estimator.hold_ticks"),
        ("[gait]\nmax_single_support", "500.0", "gait.max_single_support"),
        ("[friction]\ncone = 'polygon'\nfacets", "360", "friction.facets"),
    ],
)
def test_keys_whose_work_grew_with_them_have_a_walkable_range(tmp_path, capsys, key, value, field):
    """Values that ran for minutes (the LIPM's slip model reads slip_ticks readings a
    sample; adaptive timing's candidates grow with max_single_support; the polygon's rows
    with its facets) are refused, naming the key and its range (exit 3)."""
    from slipwalk.cli import main

    path = tmp_path / "s.toml"
    path.write_text(f'name = "s"\nduration = 1.2\n{key} = {value}\n')
    assert main(["run", str(path), "--out", str(tmp_path / "o")]) == 3
    err = capsys.readouterr().err
    assert f"{field} = {value}" in err and "at most" in err


def test_estimator_recovery_near_its_bound_does_not_overflow():
    """`[estimator] recovery` near 1000 1/s overflowed math.exp (exit 7)."""
    from slipwalk.estimation import EstimatorParams, FrictionEstimator

    est = FrictionEstimator(EstimatorParams(recovery=999.0), np.array([0.1, 0.05]), 60.0)
    from slipwalk.estimation.estimator import Slip

    est.slips.append(Slip("right", 0.0, 0.01, (0.0, 0.0), 0.2))
    assert est.unknown(0.5, t=10.0) == 0.5  # risen all the way back to the prior
    assert est.unknown(0.5, t=0.01) == pytest.approx(0.95 * 0.2)


def _api_probes():
    from slipwalk import MPCParams, Side, SupportState, WalkingMPC, initial_support, transition
    from slipwalk.params import RobotParams
    from slipwalk.scenario import Walker

    mpc = WalkingMPC(MPCParams())
    com = np.zeros((2, 3))
    support = SupportState(stance=(0.0, -0.1), previous=(0.0, 0.1), side=Side.RIGHT, phase=0)
    walker = Walker(load("paper-s2"))
    return [
        ("T", lambda: transition(0)),
        ("T", lambda: transition(float("nan"))),
        ("T", lambda: transition(-1)),
        ("spec", lambda: load(None)),
        ("spec", lambda: load(123)),
        ("spec", lambda: load(b"paper-s2")),
        ("scenario", lambda: Walker("x")),
        ("gait", lambda: initial_support("x")),
        ("robot.model", lambda: RobotParams(model=["talos"])),
        ("mu", lambda: mpc.plan(com, support, (1.0, 0.0), 10**400)),
        ("mu", lambda: mpc.plan(com, support, (1.0, 0.0), "0.5")),
        ("command", lambda: mpc.plan(com, support, (10**400, 0.0), 0.5)),
        ("com", lambda: walker.plan(np.full(6, np.nan))),
        ("com", lambda: walker.plan(np.full((2, 3), np.inf))),
        ("com", lambda: walker.plan(None)),
        ("com", lambda: walker.plan(np.zeros(5))),
    ]


def test_every_public_call_refuses_a_bad_argument_the_same_way():
    """Issue 27, item 9: one rule for every public call: the project's own error
    (ParameterError) naming the argument, where a bare TypeError, AttributeError or
    OverflowError came, or a silent answer (transition(0), a NaN CoM to Walker.plan)."""
    from slipwalk.errors import ParameterError

    for name, call in _api_probes():
        with pytest.raises(ParameterError) as e:
            call()
        assert e.value.field == name, (name, str(e.value))


def test_walker_plan_takes_the_com_as_walking_mpc_does():
    """Walker.plan takes the (2, 3) CoM state of WalkingMPC.plan (and its own (6,))."""
    from slipwalk.scenario import Walker

    a, b = Walker(load("paper-s2")), Walker(load("paper-s2"))
    state = np.array([[0.0, 0.1, 0.0], [0.0, 0.0, 0.2]])
    np.testing.assert_array_equal(a.plan(state).u, b.plan(state.reshape(6)).u)


# -- item 7: figures ----------------------------------------------------------------------


def _overlaps(a, b) -> bool:
    return a.x0 < b.x1 and b.x0 < a.x1 and a.y0 < b.y1 and b.y0 < a.y1


def test_figure_legends_hide_no_tick_label_and_zero_bars_say_so(talos_short):
    """Issue 27, item 7: in unknown-floor.png no legend covers a tick label (the (a)
    panels hid 0.7 and 0.8); bars at the log floor carry validation.png's note; the
    per-step speed does not drop at the end (the running mean's zero padding)."""
    from slipwalk.plotting.estimation import _speed, unknown_floor

    rep = talos_short.aware
    from slipwalk.physics.replay import replay

    s = dataclasses.replace(load("unknown-ice"), duration=4.8)
    from slipwalk.paper.unknown import estimated, oracle, unknown

    walks = {c: replay(f(s)) for c, f in (("oracle", oracle), ("unknown", unknown),
                                            ("estimated", estimated))}  # fmt: skip
    fig = unknown_floor([("point-mass biped", walks)], "test")
    fig.canvas.draw()
    r = fig.canvas.get_renderer()
    for ax in fig.axes:
        legend = ax.get_legend()
        if legend is None:
            continue
        box = legend.get_window_extent(r)
        labels = [t for t in ax.get_yticklabels() + ax.get_xticklabels() if t.get_text()]
        hidden = [t.get_text() for t in labels if _overlaps(box, t.get_window_extent(r))]
        assert not hidden, (ax.get_title(), hidden)
    notes = [t.get_text() for ax in fig.axes for t in ax.texts]
    assert any("no slip measured" in n for n in notes)
    from types import SimpleNamespace

    steady = SimpleNamespace(t=rep.t, dcom=np.full((len(rep.t), 3), 0.18))
    np.testing.assert_allclose(_speed(steady, 0.8), 0.18, rtol=1e-12)  # to its last tick


def test_overview_draws_an_unannounced_ground_patch():
    from slipwalk import plotting
    from slipwalk.scenario import simulate

    s = load("unknown-ice")
    names = [p for p in ("talos-unknown-ice", "unknown-ice") if load(p).ground_patches]
    if not names:
        from slipwalk.scenario import parse

        d = s.to_dict()
        d["duration"] = 2.4
        d["friction"]["ground_patch"] = [{"x": [1.0, 2.0], "y": [-1.0, 1.0], "mu": 0.1}]
        s = parse(d)
    else:
        s = dataclasses.replace(load(names[0]), duration=2.4)
    fig = plotting.overview(simulate(s))
    labels = [h.get_label() or "" for ax in fig.axes for h in ax.patches]
    assert any("unannounced patch" in lab for lab in labels)


def test_the_cop_margin_column_leaves_the_start_apart(talos_short):
    """The README's "min CoP margin 0 mm" came from the t = 0 contact alone (the weight
    shift from standing): the column is the walk's after it, the first step's beside."""
    header, rows = talos_short.table()
    col = header.index("min CoP margin after the first step [mm]")
    first = header.index("first step's [mm]")
    for (_, rep), row in zip(talos_short.replays, rows, strict=True):
        st = rep.steps
        after = st["cop_margin"][st["index"] > 0]
        want = np.nanmin(after) if np.isfinite(after).any() else float("nan")
        assert row[col] == (f"{1e3 * want:.3g}" if np.isfinite(want) else "nan")
        assert row[first] != ""


@humanoid
def test_the_frame_strip_camera_is_fixed_on_the_walk():
    """humanoid-frames.png: the camera looks at the middle of the walk asked, not at the
    robot, so that a slide shows as the robot's place in the picture."""
    from slipwalk.paper.humanoid import strip_camera

    (x, y), distance = strip_camera(load("talos-s2"))
    s = load("talos-s2")
    assert x == pytest.approx(s.start.x + 0.3 * 12.0 / 2) and y == s.start.y
    assert distance > 0.3 * 12.0  # the whole walk in view


def test_humanoid_figures_log_axes_label_decades_only(talos_short):
    """humanoid.png panel (e) (and (d)): no minor labels (6 x 10^0, 4 x 10^0 ...)."""
    from slipwalk import plotting

    fig = plotting.humanoid_runs(talos_short.replays, "test")
    fig.canvas.draw()
    for ax in fig.axes[3:5]:
        minor = [t.get_text() for t in ax.yaxis.get_minorticklabels() if t.get_text()]
        major = [t.get_text() for t in ax.yaxis.get_majorticklabels() if t.get_text()]
        assert not minor and major and all("times" not in m and "^" not in m for m in major)
