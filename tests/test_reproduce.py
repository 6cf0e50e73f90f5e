"""`slipwalk reproduce`: the files it writes, the report, claims read back from the CSVs."""

import base64
import importlib.util
import json
import re
from dataclasses import replace

import pytest

from slipwalk.cli import main
from slipwalk.errors import OutputError
from slipwalk.paper import beyond, claims, reproduce

FIGURES = ("fig3", "fig4", "fig5", "fig6", "fig7")
HAVE_MUJOCO = importlib.util.find_spec("mujoco") is not None


STDERR: dict[str, str] = {}  # what the fixture's reproduce printed on stderr


@pytest.fixture(scope="module")
def reproduced(tmp_path_factory):
    """One `slipwalk reproduce` through the command line, with a README to update, its
    stderr a pipe (kept in STDERR)."""
    import contextlib
    import io

    root = tmp_path_factory.mktemp("repro")
    readme = root / "README.md"
    readme.write_text(
        f"# title\n\nintro\n\n{reproduce.TIMES_START}\nold times\n{reproduce.TIMES_END}\n\n"
        f"{reproduce.README_START}\nold table\n{reproduce.README_END}\n\nrest\n"
    )
    out = root / "results"
    err = io.StringIO()
    # the Talos walks are tested in test_humanoid.py
    with contextlib.redirect_stderr(err):
        code = main(["reproduce", "--out", str(out), "--readme", str(readme), "--no-humanoid"])
    STDERR["text"] = err.getvalue()
    return code, out, readme


def test_exit_status_zero_when_every_claim_passes(reproduced):
    code, out, _ = reproduced
    rows = json.loads((out / "claims.json").read_text())
    assert code == (0 if all(r["passed"] for r in rows) else 1)


def test_writes_every_run_and_figure(reproduced):
    _, out, _ = reproduced
    for name in claims.SCENARIOS:
        for f in ("trajectory.csv", "footsteps.csv", "summary.json"):
            assert (out / name / f).stat().st_size > 0, (name, f)
    for fig in FIGURES:
        assert (out / f"{fig}.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert b"<svg" in (out / f"{fig}.svg").read_bytes()[:2000]


def test_report_shows_the_walks_beyond_the_paper(reproduced):
    """Issue 10, item 7: each bundled turning scenario's run, figure and measured line."""
    _, out, _ = reproduced
    md = (out / "report.md").read_text()
    section = md.partition("\n## Beyond the paper")[2].split("\n## ")[0]
    for extra in beyond.EXTRAS:
        assert f"({extra.name}.png)" in section
        assert (out / f"{extra.name}.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        for name in extra.scenarios:
            assert (out / name / "trajectory.csv").stat().st_size > 0
    assert "slower" in section and "radius" in section


def test_report_lists_every_claim_and_figure(reproduced):
    _, out, _ = reproduced
    md = (out / "report.md").read_text()
    rows = {r["id"]: r for r in json.loads((out / "claims.json").read_text())}
    for claim in claims.CLAIMS:
        line = next(x for x in md.splitlines() if x.startswith(f"| {claim.id} |"))
        assert rows[claim.id]["measured"].replace("|", "\\|") in line
        assert line.rstrip().endswith("pass |" if rows[claim.id]["passed"] else "FAIL |")
    for fig in FIGURES:
        assert f"({fig}.png)" in md
    assert "## Parameters" in md and "0.1 s" in md  # Table I, read from the runs


def test_html_is_self_contained(reproduced):
    _, out, _ = reproduced
    html = (out / "report.html").read_text()
    images = re.findall(r'<img [^>]*src="([^"]+)"', html)
    # with mujoco: the slippery-floor and the unknown-floor experiments' figures
    assert len(images) == len(FIGURES) + len(beyond.EXTRAS) + 2 * HAVE_MUJOCO
    assert all(src.startswith("data:image/png;base64,") for src in images)
    first = base64.b64decode(images[0].split(",", 1)[1])
    assert first == (out / "fig3.png").read_bytes()
    for claim in claims.CLAIMS:
        assert f"<td>{claim.id}</td>" in html


def test_claims_from_the_csv_files_equal_the_in_memory_ones(reproduced, paper_runs):
    """The claims evaluated from the files in DIR (as an independent check would) agree
    with the claims of the in-memory runs."""
    _, out, _ = reproduced
    from_files = claims.evaluate(claims.from_dir(out))
    in_memory = claims.evaluate(paper_runs)
    for a, b in zip(from_files, in_memory, strict=True):
        assert a.id == b.id and a.passed == b.passed
        assert a.values.keys() == b.values.keys()
        for k in a.values:
            assert a.values[k] == pytest.approx(b.values[k], rel=1e-6, abs=1e-9), (a.id, k)


def test_readme_block_rewritten_between_markers_only(reproduced):
    _, out, readme = reproduced
    text = readme.read_text()
    assert text.startswith("# title\n\nintro\n\n") and text.endswith("\n\nrest\n")
    block = text.split(reproduce.README_START)[1].split(reproduce.README_END)[0]
    assert "old table" not in block
    assert "(docs/fig7.png)" in block
    assert (readme.parent / "docs" / "fig7.png").read_bytes() == (out / "fig7.png").read_bytes()
    for name in FIGURES:  # the documentation's figures page shows every one
        copy = readme.parent / "docs" / "figures" / f"{name}.png"
        assert copy.read_bytes() == (out / f"{name}.png").read_bytes()
    for claim in claims.CLAIMS:
        assert f"| {claim.id} |" in block


def test_refuses_a_non_empty_dir(tmp_path, capsys):
    (tmp_path / "mine.txt").write_text("keep me")
    assert main(["reproduce", "--out", str(tmp_path)]) == 5
    err = capsys.readouterr().err
    assert "--force" in err and len(err.strip().splitlines()) == 1


def test_readme_without_markers_is_an_error(reproduced, tmp_path):
    _, out, _ = reproduced
    readme = tmp_path / "README.md"
    readme.write_text("# no markers\n")
    rep = reproduce.Reproduction(out, "daqp", {}, [])
    rep.figures = {"fig7": [out / "fig7.png"]}
    with pytest.raises(Exception, match="reproduce:claims:start"):
        reproduce.update_readme(readme, rep, "cmd")
    assert readme.read_text() == "# no markers\n"


def test_readme_checked_before_any_work(tmp_path, capsys):
    (tmp_path / "README.md").write_text("# no markers\n")
    out = tmp_path / "o"
    assert main(["reproduce", "--out", str(out), "--readme", str(tmp_path / "README.md")]) == 5
    assert "reproduce:claims:start" in capsys.readouterr().err and not out.exists()


def test_failed_claims_give_exit_status_one_and_are_named(monkeypatch, tmp_path, capsys):
    """Exit status 1 names the failing claims (the run itself is replaced by a stub)."""
    result = claims.ClaimResult("C4b", "fig. 7 (a)", "x", "q", "ratio 0.9", "<= 0.85", False)
    ok = replace(result, id="C1a", passed=True)
    fake = reproduce.Reproduction(tmp_path, "daqp", {}, [ok, result])
    fake.report_md, fake.report_html = tmp_path / "report.md", tmp_path / "report.html"
    monkeypatch.setattr(reproduce, "reproduce", lambda *a, **k: fake)
    assert main(["reproduce", "--out", str(tmp_path / "o")]) == 1
    captured = capsys.readouterr()
    assert "C4b" in captured.err and "C1a" not in captured.err
    assert "report.md" in captured.out


@pytest.mark.skipif(not HAVE_MUJOCO, reason="the mujoco extra is not installed")
def test_report_holds_the_mujoco_experiment(reproduced):
    """Issue 6: the slippery-floor experiment is part of reproduce's report."""
    _, out, _ = reproduced
    md = (out / "report.md").read_text()
    assert "## Does it slip? Scenario 2 replayed in MuJoCo" in md
    assert "| friction-aware |" in md and "| friction-blind (delta=0) |" in md
    assert "(validation.png)" in md and (out / "validation.png").stat().st_size > 10_000
    rows = (out / "validation.csv").read_text().splitlines()
    assert rows[0].startswith("pattern,total_slip_mm") and len(rows) == 3


def test_interrupted_reproduce_leaves_no_partial_folder(tmp_path, monkeypatch):
    """Issue 9 item 4: Ctrl-C in the middle writes nothing at --out, not even a stub."""
    import slipwalk.paper.reproduce as rp

    def interrupt(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(rp, "draw_all", interrupt)  # after the runs were written
    out = tmp_path / "results"
    with pytest.raises(KeyboardInterrupt):
        rp.reproduce(out, mujoco=False)
    assert not out.exists()
    assert list(tmp_path.iterdir()) == []  # the temporary folder is gone too


def test_reproduce_force_keeps_foreign_files(tmp_path):
    out = tmp_path / "results"
    out.mkdir()
    (out / "notes.txt").write_text("mine")
    (out / "report.md").write_text("old")
    with pytest.raises(OutputError):
        reproduce.reproduce(out, mujoco=False)
    rep = reproduce.reproduce(out, force=True, mujoco=False, jobs=1)
    assert (out / "notes.txt").read_text() == "mine"
    assert (out / "report.md").read_text() != "old"
    assert rep.report_md == out / "report.md" and all(
        p.exists() for paths in rep.figures.values() for p in paths
    )
    assert [p.name for p in tmp_path.iterdir()] == ["results"]


@pytest.mark.skipif(not HAVE_MUJOCO, reason="the mujoco extra is not installed")
def test_report_holds_the_unknown_floor_experiment(reproduced):
    """Issue 18, item 4: the unknown floor walked three ways, in the report and the README."""
    _, out, readme = reproduced
    md = (out / "report.md").read_text()
    section = md.partition("\n## Unknown floor")[2].split("\n## ")[0]
    for case in ("| oracle |", "| unknown |", "| estimated |"):
        assert case in section
    assert "(unknown-floor.png)" in section and (out / "unknown-floor.png").stat().st_size > 10_000
    rows = (out / "unknown-floor.csv").read_text().splitlines()
    assert rows[0].startswith("robot,walk,total_slip_mm") and len(rows) == 4
    assert "**Unknown floor?**" in readme.read_text()
    assert (readme.parent / "docs" / "figures" / "unknown-floor.png").exists()


def test_in_a_pipe_each_stage_says_itself(reproduced):
    """Issue 27, item 8: in a pipe (no progress bar) reproduce prints a line as each
    stage starts, instead of minutes of silence."""
    lines = [x for x in STDERR["text"].splitlines() if x.startswith("slipwalk reproduce: ")]
    assert lines[0].startswith("slipwalk reproduce: running the 8 paper scenarios")
    assert any("drawing" in x and "figures" in x for x in lines)
    assert lines[-1] == "slipwalk reproduce: writing the report ..."
    assert len(lines) >= 3 + 3 * HAVE_MUJOCO


def test_report_gives_cpu_and_wall_time_of_each_stage(reproduced):
    """Issue 27, items 1 and 4: the report says what each stage cost in CPU and in wall
    time; its intro gives the runs' own times, not the whole reproduce's as theirs."""
    _, out, readme = reproduced
    md = (out / "report.md").read_text()
    loops = [
        json.loads((out / n / "summary.json").read_text())["metrics"]["wall_time_s"]
        for n in claims.SCENARIOS
    ]
    assert f"8 paper runs (their closed loops {min(loops):.2f} to {max(loops):.2f} s each)" in md
    assert "s in all" not in md.split("## Parameters")[0]
    time = md.split("\n## Time\n")[1].split("\n## ")[0]
    rows = [r for r in time.splitlines() if r.startswith("| ") and "---" not in r][1:]
    assert rows[0].startswith("| running the 8 paper scenarios and ")
    assert rows[-1].startswith("| in all |") and len(rows) >= 3
    cpu = [float(r.split("|")[2]) for r in rows[:-1]]
    assert float(rows[-1].split("|")[2]) == pytest.approx(sum(cpu), abs=0.1 * len(cpu))
    text = readme.read_text()
    times = text.split(reproduce.TIMES_START)[1].split(reproduce.TIMES_END)[0]
    assert "old times" not in times and "s of CPU time without the Talos and G1 walks" in times
    assert "more on a loaded machine" in times
