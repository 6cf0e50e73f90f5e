"""Every script in examples/ runs headless, as a reader would run it (issue 9, item 7)."""

import importlib.util
import runpy
import sys
from pathlib import Path

import numpy as np
import pytest

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
SCRIPTS = sorted(p.name for p in EXAMPLES.glob("*.py"))


def _run(monkeypatch, tmp_path, capsys, name: str, *args: str) -> str:
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(sys, "argv", [name, *args])
    runpy.run_path(str(EXAMPLES / name), run_name="__main__")
    return capsys.readouterr().out


def test_every_example_is_tested():
    tested = {n.removeprefix("test_") + ".py" for n in globals() if n.startswith("test_")}
    assert set(SCRIPTS) <= tested, set(SCRIPTS) - tested


def test_controller_loop(monkeypatch, tmp_path, capsys):
    out = _run(monkeypatch, tmp_path, capsys, "controller_loop.py")
    assert "foot lands" in out and "(optimal)" in out


def test_friction_map(monkeypatch, tmp_path, capsys):
    out = _run(monkeypatch, tmp_path, capsys, "friction_map.py")
    assert "mu under the sole 0.23" in out and "above the floor's: 0 samples" in out
    cells = tmp_path / "map.csv"
    cells.write_text("0,1,2,3,4,5,6,7,8\n-0.5,0.5\n0.56,0.56,0.56,0.3,0.3,0.56,0.56,0.56\n")
    out = _run(monkeypatch, tmp_path, capsys, "friction_map.py", str(cells))
    assert "mu under the sole 0.30" in out and "mu under the sole 0.23" not in out


def test_whole_body_references(monkeypatch, tmp_path, capsys):
    out = _run(monkeypatch, tmp_path, capsys, "whole_body_references.py", "ref.npz")
    assert "12001 instants at 1000 Hz" in out
    ref = np.load(tmp_path / "ref.npz")
    assert ref["com"].shape == (3, 12001) and ref["cop"].shape == (2, 12001)


def test_mujoco_replay(monkeypatch, tmp_path, capsys):
    if importlib.util.find_spec("mujoco") is None:
        pytest.skip("mujoco extra not installed")
    out = _run(monkeypatch, tmp_path, capsys, "mujoco_replay.py")
    aware, blind = (float(line.split("total slip")[1].split()[0]) for line in out.splitlines())
    assert blind > 10 * aware  # [mm] the friction-blind pattern slides on mu 0.3


def test_compare_weights(monkeypatch, tmp_path, capsys):
    out = _run(monkeypatch, tmp_path, capsys, "compare_weights.py", "cmp.png")
    rows = [line.split() for line in out.splitlines() if line.startswith(("gamma", "delta"))]
    (v_gamma, r_gamma), (v_delta, r_delta) = ((float(r[-4]), float(r[-3])) for r in rows)
    assert v_delta < v_gamma and r_delta < r_gamma  # the paper's trade-off (section IV)
    assert (tmp_path / "cmp.png").stat().st_size > 10_000
