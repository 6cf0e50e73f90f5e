"""A careful user's second week (issue 19): outputs that never mix, results said plainly,
messages that name what to do."""

import subprocess
import sys

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from slipwalk.cli import main
from slipwalk.output import MANIFEST

SHORT = "duration = 1.2\n[[command]]\nt = 0.0\nvx = 0.5\n"  # 12 samples: quick to run


def _short(tmp_path):
    path = tmp_path / "short.toml"
    path.write_text(SHORT)
    return str(path)


# -- item 2: outputs that mix or stay half-written -------------------------------------


def test_run_force_removes_the_previous_runs_outputs_and_keeps_a_users_file(tmp_path):
    out = tmp_path / "out"
    short = _short(tmp_path)
    assert main(["run", short, "--out", str(out), "--rate", "1000"]) == 0
    first = {p.name for p in out.iterdir()}
    assert {"control.csv", "control.npz", "overview.png", "trajectory.csv"} <= first
    (out / "notes.txt").write_text("mine")
    (out / "mine").mkdir()
    (out / "mine" / "overview.png").write_text("also mine")
    assert main(["run", short, "--out", str(out), "--force", "--no-figure"]) == 0
    assert {p.name for p in out.iterdir()} == {
        "trajectory.csv", "footsteps.csv", "summary.json", MANIFEST, "notes.txt", "mine",
    }  # fmt: skip
    assert (out / "notes.txt").read_text() == "mine"
    assert (out / "mine" / "overview.png").read_text() == "also mine"


def test_force_removes_nothing_outside_the_folder(tmp_path):
    """A manifest naming a path outside the folder (edited by hand) removes nothing there."""
    out, outside = tmp_path / "out", tmp_path / "keep.txt"
    short = _short(tmp_path)
    outside.write_text("keep")
    assert main(["run", short, "--out", str(out), "--no-figure"]) == 0
    with open(out / MANIFEST, "a", encoding="utf-8") as f:
        f.write(f"../keep.txt\n{outside}\n")
    assert main(["run", short, "--out", str(out), "--force", "--no-figure"]) == 0
    assert outside.read_text() == "keep"


def test_reproduce_force_removes_the_files_a_run_did_not_write_again(tmp_path):
    from slipwalk.paper import reproduce

    out = tmp_path / "results"
    reproduce.reproduce(out, mujoco=False, jobs=1, progress=False)
    # as an earlier reproduce with the humanoid would have left them
    (out / "humanoid.csv").write_text("old")
    (out / "talos-s2").mkdir()
    (out / "talos-s2" / "trajectory.csv").write_text("old")
    with open(out / MANIFEST, "a", encoding="utf-8") as f:
        f.write("humanoid.csv\ntalos-s2/trajectory.csv\n")
    (out / "notes.txt").write_text("mine")
    reproduce.reproduce(out, force=True, mujoco=False, jobs=1, progress=False)
    assert not (out / "humanoid.csv").exists() and not (out / "talos-s2").exists()
    assert (out / "notes.txt").read_text() == "mine"
    assert (out / "report.md").is_file()


_WITHOUT_SWEEP_EXTRA = (
    "import sys\n"
    "for m in ('pyarrow', 'pandas', 'dask', 'distributed'):\n"
    "    sys.modules[m] = None\n"
    "from slipwalk.cli import main\n"
    "sys.exit(main(sys.argv[1:]))\n"
)


@pytest.mark.parametrize("command", ["sweep", "envelope"])
def test_a_sweep_refused_for_its_missing_extra_leaves_nothing(tmp_path, command):
    pytest.importorskip("pyarrow")
    grid = tmp_path / "grid.toml"
    grid.write_text(
        f'base = "{_short(tmp_path)}"\n[grid]\nmu = [0.3]\n"gait.single_support" = [0.5]\n'
    )
    out = tmp_path / "swept"
    args = [command, str(grid), "--out", str(out), "--workers", "1"]
    if command == "envelope":
        args = [command, "--spec", str(grid), "--out", str(out), "--workers", "1"]
    done = subprocess.run(
        [sys.executable, "-c", _WITHOUT_SWEEP_EXTRA, *args], capture_output=True, text=True
    )
    assert done.returncode == 7, done.stderr
    assert "slipwalk[sweep]" in done.stderr and len(done.stderr.strip().splitlines()) == 1
    assert not out.exists()
    assert main(args) == 0  # the retry, the extra installed, is not refused


# -- item 4: report.html renders its Markdown, each title once ----------------------------


class _Text(__import__("html.parser").parser.HTMLParser):
    """The visible text of a page (no tags, no style) and the images' alt texts."""

    def __init__(self):
        super().__init__()
        self.text, self.alts, self._skip = [], [], False

    def handle_starttag(self, tag, attrs):
        self._skip = tag == "style"
        if tag == "img":
            self.alts.append(dict(attrs)["alt"])

    def handle_endtag(self, tag):
        self._skip = False

    def handle_data(self, data):
        if not self._skip:
            self.text.append(data)


def test_report_html_shows_no_raw_markdown_and_each_title_once(tmp_path):
    from slipwalk.paper import reproduce

    rep = reproduce.reproduce(tmp_path / "r", mujoco=False, jobs=1, progress=False)
    page = _Text()
    page.feed(rep.report_html.read_text(encoding="utf-8"))
    text = "\n".join(page.text)
    for raw in ("*", "`", "![", "](", "|---", "#"):
        assert raw not in text, raw
    assert "Pattern Generation for Walking on Slippery Terrains" in text
    assert "<em>Pattern Generation" in rep.report_html.read_text(encoding="utf-8")
    # a figure's title is drawn in its image; the page does not print it again
    assert set(rep.captions.values()) <= set(page.alts)
    for caption in rep.captions.values():
        assert caption not in text, caption


# -- item 5: silent surprises ----------------------------------------------------------


def test_a_footstep_plan_longer_than_the_run_says_which_steps_are_not_walked():
    import dataclasses

    from slipwalk import SlipwalkWarning, load, simulate

    plan = load("plan-turn-in-place")
    n, step = len(plan.footsteps), plan.params.gait.step_duration
    with pytest.warns(SlipwalkWarning, match=r"footstep\[7\] to footstep\[14\] \(8 of") as got:
        run = simulate(dataclasses.replace(plan, duration=7 * step))
    assert len(run.footsteps["x"]) - 1 == 7  # the warning's count is what was walked
    assert f"duration = {n * step:g} s" in str(got[0].message)
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error", SlipwalkWarning)
        simulate(dataclasses.replace(plan, duration=n * step))  # every step walked: silent


def test_the_envelope_table_marks_its_degraded_points(tmp_path, capsys):
    pytest.importorskip("pyarrow")
    spec = tmp_path / "env.toml"
    spec.write_text(
        'base = "paper-s2"\nsteady_from = 6.0\n[set]\nduration = 12.0\nvx = 2.0\n'
        '"gait.footsteps" = 3\n"gait.double_support" = 0.1\n'
        '[grid]\n"gait.single_support" = [0.3, 0.5]\nmu = [0.1, 0.3]\n'
    )
    out = tmp_path / "env"
    assert main(["envelope", "--spec", str(spec), "--out", str(out), "--workers", "1"]) == 0
    from slipwalk import sweep

    df = sweep.read(out)
    degraded = df[df["degraded_samples"] > 0]
    assert len(degraded)  # the case the mark is for
    lines = capsys.readouterr().out.splitlines()
    rows = {line.split()[0]: line for line in lines if line.startswith("    0.")}
    for _, point in df.iterrows():
        mu, timing = point["mu"], point["gait.single_support"]
        cell = rows[f"{mu:g}"].split()[1 + sorted(df["gait.single_support"].unique()).index(timing)]
        assert cell.endswith("*") == (point["degraded_samples"] > 0), (mu, timing, cell)
    assert any(
        line.startswith(f"* {len(degraded)} of 4 points had degraded plans") for line in lines
    )


# -- item 7: messages that name what to do ----------------------------------------------


def _error(capsys, args, status):
    assert main(args) == status
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1, err
    return err


def test_video_that_exists_is_named_as_video(tmp_path, capsys):
    video = tmp_path / "walk.mp4"
    video.write_bytes(b"mine")
    args = ["validate", "talos-s2", "--out", str(tmp_path / "v"), "--video", str(video)]
    err = _error(capsys, args, 5)
    assert f"--video {video}: file exists" in err and "--out" not in err
    assert video.read_bytes() == b"mine" and not (tmp_path / "v").exists()


def test_init_names_the_file_and_says_when_it_made_its_folder(tmp_path, capsys):
    path = tmp_path / "my.toml"
    assert main(["init", "paper-s2", str(path)]) == 0
    assert "new folder" not in capsys.readouterr().out
    err = _error(capsys, ["init", "paper-s2", str(path)], 5)
    assert err.startswith(f"slipwalk: error: {path}: file exists") and "FILE" not in err
    deep = tmp_path / "new" / "my.toml"
    assert main(["init", "paper-s2", str(deep)]) == 0
    assert f"in the new folder {deep.parent}" in capsys.readouterr().out


def test_a_plan_with_a_command_names_the_command_and_the_fix(tmp_path, capsys):
    path = tmp_path / "plan.toml"
    path.write_text(
        "duration = 2.4\n[[footstep]]\nx = 0.1\ny = 0.1\n"
        "[[command]]\nt = 0.0\nvx = 0.0\n[[command]]\nt = 1.0\nvx = 0.0\nvy = 0.2\n"
    )
    err = _error(capsys, ["run", str(path), "--out", str(tmp_path / "o")], 3)
    assert "command[1].vy = 0.2" in err
    assert "a footstep plan sets the speed: remove [[command]]" in err
    assert "non-zero" not in err


def test_a_bool_is_echoed_as_the_file_spells_it(tmp_path, capsys):
    path = tmp_path / "b.toml"
    path.write_text("duration = 1.2\n[weights]\nbeta = true\n")
    err = _error(capsys, ["run", str(path), "--out", str(tmp_path / "o")], 3)
    assert "weights.beta = true is invalid" in err and "True" not in err


@pytest.mark.parametrize("command", [(1.0, 2.0, 3.0, 4.0), "fast", (0.3, float("nan"))])
def test_the_api_command_error_gives_both_forms(command):
    import numpy as np

    from slipwalk import MPCParams, ParameterError, WalkingMPC
    from slipwalk.mpc.gait import initial_support

    mpc = WalkingMPC(MPCParams())
    with pytest.raises(ParameterError, match=r"\(vx, vy\) \[m/s\] or \(vx, vy, wz\)") as got:
        mpc.plan(np.zeros((2, 3)), initial_support(mpc.params.gait), command, 0.7)
    assert got.value.field == "command"


def test_plot_on_a_missing_input_is_exit_3_and_a_typo_gets_a_guess(tmp_path, capsys):
    pytest.importorskip("pyarrow")
    err = _error(capsys, ["plot", str(tmp_path / "nowhere"), "--x", "mu", "--y", "vx_mean"], 3)
    assert "nowhere" in err and "results.parquet" in err
    from slipwalk import sweep

    grid = tmp_path / "grid.toml"
    grid.write_text(f'base = "{_short(tmp_path)}"\n[grid]\nmu = [0.3, 0.5]\n')
    sweep.run(sweep.load(grid), tmp_path / "sw", workers=1, progress=False)
    err = _error(capsys, ["plot", str(tmp_path / "sw"), "--x", "mu", "--y", "vxmean"], 2)
    assert "did you mean 'vx_mean'?" in err


def test_readme_lists_the_interrupted_exit_status():
    from pathlib import Path

    readme = (Path(__file__).resolve().parents[1] / "README.md").read_text(encoding="utf-8")
    from slipwalk.cli import EXIT_CODES

    for code in {0, 1, 2, 130, *EXIT_CODES.values()}:
        assert f"{code} " in readme, code
    assert "130 interrupted" in readme


# -- item 9: docstrings that say what is returned ----------------------------------------


@pytest.mark.parametrize("command", [(0.3, 0.0), (0.3, 0.05, 0.4)])
def test_plan_command_is_the_whole_command_it_tracked(command):
    import numpy as np

    from slipwalk import MPCParams, WalkingMPC
    from slipwalk.mpc.gait import initial_support

    mpc = WalkingMPC(MPCParams())
    plan = mpc.plan(np.zeros((2, 3)), initial_support(mpc.params.gait), command, 0.7)
    np.testing.assert_array_equal(plan.command, [*command, 0.0][:3])
    assert plan.status in ("optimal", "degraded", "recovered", "fallback")
    for status in ("optimal", "degraded", "recovered", "fallback"):
        assert f'``"{status}"``' in type(plan).__doc__  # every status documented


# -- item 10: extreme values name their key ----------------------------------------------


def _numeric_keys():
    """Every numeric key of a scenario file (dotted, no index) and how to set it."""
    from slipwalk.scenario.files import _SCHEMA

    keys = []
    for table, entries in _SCHEMA.items():
        for key, kind in entries.items():
            dotted = f"{table}.{key}" if table else key
            if kind in (float, int) or dotted in ("friction.patch.x", "friction.patch.y"):
                keys.append(dotted)
    keys += ["friction.ground.t", "friction.ground.mu"]  # the ground is a schedule too
    keys += [f"friction.ground_patch.{k}" for k in ("x", "y", "mu")]  # and has patches
    return sorted(keys)


def _scenario_with(key, value):
    """A short valid scenario (1.2 s) with ``key`` set to ``value``."""
    d = {"duration": 1.2, "command": [{"t": 0.0, "vx": 0.3}]}
    table, _, name = key.rpartition(".")
    if key == "duration":
        d["duration"] = value
    elif table in ("robot", "gait", "weights", "start"):
        d[table] = {name: value}
    elif table == "estimator":
        d["friction"] = {"estimate": "online"}
        d[table] = {name: value}
    elif key == "friction.adapt_delta":
        d["friction"] = {"estimate": "online", "adapt_delta": value}
    elif key == "friction.facets":
        d["friction"] = {"cone": "polygon", "facets": value}
    elif table in ("friction.schedule", "friction.ground"):
        entry = {"t": 0.6, "mu": 0.4, name: value}
        d["friction"] = {table.split(".")[1]: [{"t": 0.0, "mu": 0.5}, entry]}
    elif table in ("friction.patch", "friction.ground_patch"):
        patch = {"x": [1.0, 2.0], "mu": 0.3}
        if name == "mu":
            patch[name] = value
        else:  # the value as the extent's min, or as its max when it is the larger
            patch[name] = [value, 1e6] if value != value or value < 1e6 else [-1e6, value]
        d["friction"] = {table.split(".")[1]: [patch]}
    elif table == "command":
        d["command"] = [{"t": 0.0, "vx": 0.3}, {"t": 0.6, name: value}]
        if name == "t":
            d["command"][1]["vx"] = 0.2
    elif table == "push":
        d["push"] = [{"t": 0.6, "dvx": 0.1} if name != "dvx" else {"t": 0.6}]
        if name.startswith("impulse"):
            d["push"][0] = {"t": 0.6}
        d["push"][0][name] = value
    elif table in ("footstep", "footstep_plan"):
        d.pop("command")
        d["footstep"] = [{"x": 0.1, "y": 0.1}]
        if table == "footstep":
            d["footstep"][0][name] = value
        else:
            d["footstep_plan"] = {"mode": "track", "weight": value}
    else:
        raise AssertionError(key)
    return d


_EXTREMES = [0, 0.0, 1e-300, -1e-300, 5e-324, 1e308, -1e308, 1.7976931348623157e308,
             float("inf"), float("-inf"), float("nan"), 10**30, -(10**30), 2**63, 10**400,
             -(10**400)]  # fmt: skip


def test_every_numeric_key_has_a_range():
    from slipwalk.params import RANGES

    assert set(_numeric_keys()) == set(RANGES)


@settings(max_examples=400, deadline=None, derandomize=True)
@given(
    key=st.sampled_from(_numeric_keys()),
    value=st.one_of(
        st.sampled_from(_EXTREMES),
        st.floats(allow_nan=True, allow_infinity=True),
        st.integers(-(10**400), 10**400),
    ),
)
def test_extreme_values_are_refused_naming_their_key(key, value):
    """Issue 19, item 10: a value outside its key's range (tiny, huge, infinite, NaN,
    an integer beyond float range) is a ParameterError naming the key; one inside is a
    valid scenario or a ParameterError, and a short run of it never an internal error."""
    import math
    import re

    from slipwalk.errors import ParameterError, SlipwalkError
    from slipwalk.params import RANGES
    from slipwalk.scenario import parse, simulate

    r = RANGES[key]
    number = value if isinstance(value, int) else (value if math.isfinite(value) else None)
    inside = number is not None and r.holds(number) and (not r.integer or isinstance(value, int))
    try:
        scenario = parse(_scenario_with(key, value))
    except ParameterError as exc:
        named = re.sub(r"\[\d+\]", "", exc.field)
        assert inside or named == key, (key, value, exc.field, str(exc))
        assert len(str(exc).splitlines()) == 1
        return
    assert inside, (key, value, "accepted")
    if scenario.samples <= 200:  # a longer one (a duration up to 1e7 s) is only checked
        import warnings

        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            try:
                simulate(scenario)
            except SlipwalkError:
                pass


def test_a_huge_run_says_what_it_needs_and_refuses_beyond_free_memory(
    tmp_path, monkeypatch, capsys
):
    import slipwalk.scenario.closed_loop as loop
    from slipwalk import SlipwalkWarning
    from slipwalk.errors import ParameterError
    from slipwalk.scenario import parse

    huge = parse({"duration": 1e6, "command": [{"t": 0.0, "vx": 0.5}]})
    need = loop.memory_needed(huge)
    assert need > 5 * 2**30  # 10^7 samples: several GB
    monkeypatch.setattr(loop, "_available_memory", lambda: 4 * need)
    with pytest.warns(SlipwalkWarning, match=r"10,000,000 samples .* about \d+\.\d GB"):
        loop.check_memory(huge)
    monkeypatch.setattr(loop, "_available_memory", lambda: need // 2)
    with pytest.raises(ParameterError) as err:
        loop.check_memory(huge)
    assert err.value.field == "duration" and "GB free" in str(err.value)
    path = tmp_path / "huge.toml"
    path.write_text("duration = 1e6\n[[command]]\nt = 0.0\nvx = 0.5\n")
    out = tmp_path / "out"
    err = _error(capsys, ["run", str(path), "--out", str(out)], 3)
    assert "duration" in err and "GB of memory" in err and not out.exists()


# -- item 1: the humanoid headline said plainly ------------------------------------------


def test_generated_blocks_record_the_versions_they_were_made_with(tmp_path):
    from importlib import metadata

    from slipwalk.paper import report
    from slipwalk.paper.figures import FIGURES
    from slipwalk.paper.reproduction import Reproduction

    rep = Reproduction(tmp_path, "daqp", {}, [])
    rep.captions = {"fig7": "Fig. 7"}
    for name in ("numpy", "daqp"):
        assert metadata.version(name) in rep.made_with
    assert f"DAQP {metadata.version('daqp')}" in rep.made_with and "Python 3." in rep.made_with
    mujoco = rep.versions["MuJoCo"]
    assert mujoco == "not installed" or mujoco == metadata.version("mujoco")
    fig7 = next(f for f in FIGURES if f.name == "fig7")
    block = report.readme_block(rep, fig7, "docs/fig7.png", "slipwalk reproduce")
    assert rep.made_with in block.splitlines()[-1]
    assert f"MuJoCo {mujoco}" in block


def test_the_console_says_the_reports_verdict_and_plan_and_robot_apart(
    tmp_path, monkeypatch, capsys
):
    pytest.importorskip("mujoco")
    pytest.importorskip("mink")
    pytest.importorskip("cmeel")
    import dataclasses

    import numpy as np

    from slipwalk import load
    from slipwalk.paper import report, reproduce
    from slipwalk.paper.humanoid import talos_experiment
    from slipwalk.scenario.schedule import FrictionSchedule

    # talos-s2 with its drop to 0.07 at 1.6 s, 3.2 s long: quick, and the ice is reached
    s = load("talos-s2")
    s = dataclasses.replace(s, duration=3.2, friction=FrictionSchedule((0.0, 1.6), (0.56, 0.07)))
    exp = talos_experiment(s, frames=False, progress=False)
    fake = reproduce.Reproduction(tmp_path, "daqp", {}, [])
    fake.report_md, fake.report_html = tmp_path / "report.md", tmp_path / "report.html"
    fake.humanoid = exp
    from slipwalk import plotting

    fake.figures["humanoid"] = plotting.save(exp.figure(), tmp_path / "humanoid")
    monkeypatch.setattr(reproduce, "reproduce", lambda *a, **k: fake)
    main(["reproduce", "--out", str(tmp_path / "o")])
    out = capsys.readouterr().out
    talos = next(line for line in out.splitlines() if line.startswith("Talos: "))
    section = "\n".join(report.humanoid_markdown(fake))
    verdict = talos.removeprefix("Talos: ")
    assert verdict.startswith(("As expected: ", "NOT as expected: "))
    assert f"{verdict}." in section  # the same words in the report
    assert "made with" in out and "MuJoCo" in out
    # the plan's figure (LIPM) and the robot's (measured) are told apart, and the plan's is
    # the LIPM run's own
    header, rows = exp.table()
    assert any("(LIPM)" in h for h in header) and any("(measured)" in h for h in header)
    run = exp.aware.run
    ice = run["mu_ground"] <= 0.07 + 1e-9
    plan = float(np.hypot(run["rcof_x"], run["rcof_y"])[ice].max())
    assert f"largest force ratio on mu 0.07 is {plan:.3f}" in section
    column = next(i for i, h in enumerate(header) if "(LIPM)" in h)
    assert float(rows[0][column]) == pytest.approx(plan, abs=1e-3)


# -- item 8: the video and the frames say the time and the friction --------------------

# MuJoCo picks its OpenGL backend when it is first imported: the rendering runs in a fresh
# process with MUJOCO_GL=egl (this one may have imported it already), and reports back.
_RENDER = r"""
import dataclasses, json, sys
import numpy as np
from slipwalk.physics.humanoid.render import use_offscreen_gl
use_offscreen_gl()
from slipwalk import load
from slipwalk.paper.humanoid import talos_experiment
from slipwalk.physics.humanoid import RenderingError, VideoRecorder, walk
from slipwalk.physics.humanoid.render import friction_colour
from slipwalk.physics.replay import floor_of
from slipwalk.scenario import simulate
from slipwalk.scenario.definition import Push
from slipwalk.scenario.schedule import FrictionSchedule

s = load("talos-s2")  # its drop to 0.07 at 1.6 s instead of 4.8 s, 3.2 s long
s = dataclasses.replace(s, duration=3.2, friction=FrictionSchedule((0.0, 1.6), (0.56, 0.07)))
# a push of 0.6 m/s to the left at 1.4 s: both walks fall, on the ice (measured: 1.98 s
# blind, 2.04 s aware; at 1.1 s the aware walk, its CoM task weighted 1e4, fell at 1.51 s,
# before the ice)
exp = talos_experiment(dataclasses.replace(s, pushes=(Push(1.4, (0.0, 0.6)),)), progress=False)
if not exp.frames:
    print(json.dumps({"skip": exp.note}))
    sys.exit()
floor = lambda f: f[-40:].reshape(-1, 3).astype(float).mean(axis=0).tolist()
out = {"walks": []}
for name, rep in exp.replays:
    frames, times = exp.frames[name]
    out["walks"].append({
        "fell": bool(rep.fell), "end": float(rep.fall_time if rep.fell else rep.t[-1]),
        "last": times[-1], "floor_before": floor(frames[0]), "floor_after": floor(frames[-1]),
    })
run = simulate(dataclasses.replace(s, duration=2.4))
plain, told = VideoRecorder(fps=2.0), VideoRecorder(fps=2.0, floor=floor_of(s, None))
walk(run, frame=plain, progress=False)
walk(run, frame=told, progress=False)
top = slice(0, 30)
ice = (255 * friction_colour(0.07)[:3]).astype(int)
out.update(
    same_times=told.times == plain.times,
    text=[int(np.abs(a[top].astype(int) - b[top].astype(int)).max())
          for a, b in zip(plain.frames, told.frames)],
    ice_key=int((np.abs(told.frames[-1][top].reshape(-1, 3).astype(int) - ice).max(axis=1) <= 2).sum()),
)
print(json.dumps(out))
"""


@pytest.fixture(scope="module")
def rendered():
    pytest.importorskip("mujoco")
    pytest.importorskip("mink")
    pytest.importorskip("cmeel")
    import json
    import os

    env = {**os.environ, "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl")}
    done = subprocess.run(
        [sys.executable, "-c", _RENDER], capture_output=True, text=True, env=env, timeout=600
    )
    assert done.returncode == 0, done.stderr[-2000:]
    out = json.loads(done.stdout.strip().splitlines()[-1])
    if "skip" in out:
        pytest.skip(out["skip"])
    return out


def test_the_frame_strip_ends_at_the_fall_and_the_floor_shows_its_friction(rendered):
    walks = rendered["walks"]
    assert any(w["fell"] for w in walks)  # the case the last frame is for
    for w in walks:
        assert w["last"] == pytest.approx(w["end"], abs=2e-3)  # the fall (or the end), in view
        # the floor's tint (the bottom rows: floor): icy blue once the friction dropped
        before, after = w["floor_before"], w["floor_after"]
        assert w["end"] > 1.6 and after[2] - after[0] > before[2] - before[0] + 20


def test_the_video_says_the_time_and_the_friction(rendered):
    assert rendered["same_times"]
    assert min(rendered["text"]) > 100  # every frame has its line of text
    assert rendered["ice_key"] > 50  # and, on the ice, the ice's colour as its key
