"""Reproduce the paper: run every bundled paper scenario once, redraw its figures, check
its claims, write a report.

Layout of the output folder::

    DIR/<scenario>/trajectory.csv, footsteps.csv, summary.json   one folder per run
    DIR/fig3.png, fig3.svg, ... fig7.png, fig7.svg                the paper's figures
    DIR/turn-circle.png, turn-circle.svg, ...                     beyond the paper (turning)
    DIR/validation.csv, validation.png, unknown-floor.csv/.png    MuJoCo experiments (mujoco)
    DIR/claims.json                                               the claims table, as data
    DIR/report.md, DIR/report.html                                the report (HTML embeds the PNGs)
"""

from __future__ import annotations

import contextlib
import importlib.util
import os
import shutil
import sys
import time
from collections.abc import Iterator
from pathlib import Path

from tqdm import tqdm

from ..output import staged_dir, write_json, write_text
from ..progress import bar, enabled
from ..scenario import Run, load, simulate
from ..scenario.export import write_run
from . import beyond, claims, report
from .claims import RunData
from .figures import FIGURES, FORMATS, Figure, caption, default_jobs, draw_all
from .humanoid import SCENARIOS as HUMANOID_SCENARIOS
from .reproduction import Reproduction, Timing

README_FIGURE = "fig7"  # the figure the README shows
VALIDATION_FIGURE = "validation"  # the MuJoCo experiment's figure
README_VALIDATION_FIGURE = "validation-s2.png"  # its copy under docs/
UNKNOWN_FIGURE = "unknown-floor"  # the unknown-floor experiment's figure (docs/figures/)
README_FIGURES = "figures"  # every figure's PNG is copied to docs/figures/ (the figures page)
README_START = "<!-- reproduce:claims:start -->"
README_END = "<!-- reproduce:claims:end -->"
# the quick start's sentence on the time reproduce takes (optional in a README); the docs
# include it as the snippet section "times" (pymdownx.snippets)
TIMES_START = "<!-- reproduce:times:start --8<-- [start:times] -->"
TIMES_END = "<!-- reproduce:times:end --8<-- [end:times] -->"


def reproduce(
    out: str | Path,
    solver: str = "daqp",
    force: bool = False,
    progress: bool | None = None,
    jobs: int | None = None,
    mujoco: bool = True,
    humanoid: bool = True,
) -> Reproduction:
    """Run every paper scenario once, write runs, figures, claims and the report into ``out``.

    Refuses a non-empty ``out`` unless ``force`` (which overwrites only slipwalk's files);
    everything is written beside ``out`` first and moved there at the end, so an
    interrupted call leaves no partial folder ([`staged_dir`][slipwalk.output.staged_dir]).
    A claim outside its band is not an error, it is reported
    ([`Reproduction.failed`][slipwalk.paper.reproduction.Reproduction.failed]).

    Args:
        out: the output folder.
        solver: QP solver name (any case).
        force: write into a non-empty ``out``, replacing only slipwalk's files.
        progress: a progress bar on stderr; ``None``: only on a terminal
            ([`slipwalk.progress`][slipwalk.progress]).
        jobs: processes drawing the figures (default: one per available core, at most
            one per figure).
        mujoco: also replay scenario 2 in MuJoCo, friction-aware against friction-blind
            ([`slippery_floor_experiment`][slipwalk.paper.experiment.slippery_floor_experiment]),
            and walk the unknown floor three ways
            ([`unknown_floor_experiment`][slipwalk.paper.unknown.unknown_floor_experiment]:
            known in advance, unknown, estimated on line), when the ``mujoco`` extra is
            installed.
        humanoid: with ``mujoco``, also walk Talos through ``talos-s2``, friction-aware
            against friction-blind ([`talos_experiment`][slipwalk.paper.humanoid.talos_experiment]),
            when ``slipwalk[humanoid]`` is installed.

    Returns:
        What was done: the runs, the claims, the files written, the time it took.

    Raises:
        OutputError: ``out`` is not empty and ``force`` is not set, or cannot be written.
        SolveError: a run failed.
    """
    started = time.perf_counter()
    final = Path(out)
    walk = humanoid and mujoco and humanoid_installed()
    if walk:
        from ..physics.humanoid import use_offscreen_gl

        use_offscreen_gl()  # before the first import of mujoco (the replay's)
    replay = mujoco and importlib.util.find_spec("mujoco") is not None
    jobs = default_jobs() if jobs is None else jobs
    steps = (
        len(claims.SCENARIOS)
        + len(beyond.scenarios())
        + len(FIGURES)
        + len(beyond.EXTRAS)
        + (2 if replay else 0)
        + 1
    )  # fmt: skip  (+ the report)
    steps += len(humanoid_pairs()) if walk else 0
    lines = progress is None and not enabled(None)  # a pipe or a log: a line per stage
    with staged_dir(final, force) as work, bar(steps, "reproduce", "step", progress) as tick:
        stages = Stages(tick, lines)
        rep = _reproduce(work, solver, tick, jobs, replay, walk, stages)
        if walk:
            n = len(humanoid_pairs())
            with stages(
                f"Talos and G1 walk {len(HUMANOID_SCENARIOS)} scenarios friction-aware and "
                f"friction-blind with both controllers ({2 * n} walks, {jobs} processes)",
                True,
            ):
                _humanoid(rep, work, solver, jobs, tick)
        with stages("writing the report"):
            rep.elapsed = time.perf_counter() - started
            rep.timings = stages.done
            rep.report_md = write_text(work / "report.md", report.markdown(rep, FIGURES))
            rep.report_html = write_text(work / "report.html", report.html(rep, FIGURES))
            tick.update()
        rep.timings = stages.done
    # the files were written into ``work`` and have moved to ``final``
    rep.out = final
    rep.figures = {k: [final / p.relative_to(work) for p in v] for k, v in rep.figures.items()}
    rep.report_md, rep.report_html = final / "report.md", final / "report.html"
    return rep


def cpu_time() -> float:
    """[s] the CPU time of this process and of its children that have ended (the workers
    of [`fork_map`][slipwalk.paper.workers.fork_map] once their pool is shut down)."""
    t = os.times()
    return t.user + t.system + t.children_user + t.children_system


class Stages:
    """``with stages(label, humanoid):`` times a stage of ``reproduce`` (CPU and wall) into
    ``done``; the bar shows the label; with ``lines`` (no bar: a pipe, a log) a line on
    stderr says it as it starts. ``humanoid``: a stage that ``--no-humanoid`` skips."""

    def __init__(self, tick: tqdm, lines: bool) -> None:
        self.tick, self.lines = tick, lines
        self.done: list[Timing] = []

    @contextlib.contextmanager
    def __call__(self, label: str, humanoid: bool = False) -> Iterator[None]:
        self.tick.set_postfix_str(label)
        if self.lines:
            print(f"slipwalk reproduce: {label} ...", file=sys.stderr, flush=True)
        cpu, wall = cpu_time(), time.perf_counter()
        yield
        self.done.append(Timing(label, cpu_time() - cpu, time.perf_counter() - wall, humanoid))


def _reproduce(
    out: Path,
    solver: str,
    tick: tqdm,
    jobs: int | None,
    replay: bool,
    humanoid: bool = False,
    stages: Stages | None = None,
) -> Reproduction:
    stages = stages if stages is not None else Stages(tick, False)
    jobs = default_jobs() if jobs is None else jobs
    extra = beyond.scenarios()
    with stages(
        f"running the {len(claims.SCENARIOS)} paper scenarios and {len(extra)} beyond the paper"
    ):
        runs = _runs(claims.SCENARIOS, out, solver, tick)
        extras = _runs(extra, out, solver, tick)  # turning, timing, their twins
    results = claims.evaluate({n: RunData.from_run(r) for n, r in runs.items()})
    rep = Reproduction(out, next(iter(runs.values())).solver, runs, results, beyond=extras)
    rep.captions = {f.name: caption(f, runs) for f in FIGURES}
    rep.captions.update({e.name: beyond.caption(e) for e in beyond.EXTRAS})
    rep.notes = {e.name: beyond.measured(e, extras) for e in beyond.EXTRAS}
    write_json(out / "claims.json", [r.row() for r in results])
    figures: list[Figure | beyond.Extra] = [*FIGURES, *beyond.EXTRAS]
    with stages(f"drawing {len(figures)} figures ({jobs} processes)"):
        rep.figures = draw_all(
            figures, {**runs, **extras}, out, jobs, lambda _: tick.update()
        )  # fmt: skip
    if replay:
        from .experiment import slippery_floor_experiment
        from .unknown import ROBOTS, unknown_floor_experiment

        with stages("replaying scenario 2 in MuJoCo, friction-aware and friction-blind"):
            exp = slippery_floor_experiment(solver=solver)
            rep.experiment = _experiment(exp, out, "validation.csv", VALIDATION_FIGURE, rep)
            tick.update()
        with stages("the point-mass biped walks the unknown floor three ways"):
            unknown = unknown_floor_experiment(("point-mass",), solver, jobs)
        if humanoid:
            with stages(f"Talos walks the unknown floor three ways ({jobs} processes)", True):
                talos = unknown_floor_experiment(("talos",), solver, jobs)
            unknown.walks.update(talos.walks)
            unknown.robots.update(talos.robots)
        with stages("drawing the unknown floor's figure"):
            rep.unknown_floor = _experiment(unknown, out, "unknown-floor.csv", UNKNOWN_FIGURE, rep)
            tick.update()
        assert set(unknown.robots) <= set(ROBOTS)
    return rep


def _experiment(exp, out: Path, csv: str, figure: str, rep: Reproduction):
    """A MuJoCo experiment's table into ``out/csv`` and its figure into ``rep.figures``."""
    from .. import plotting
    from .experiment import experiment_rows_csv

    experiment_rows_csv(exp, out / csv)
    rep.figures[figure] = plotting.save(exp.figure(), out / figure, FORMATS)
    return exp


def _runs(names, out: Path, solver: str, tick: tqdm) -> dict[str, Run]:
    """Run each scenario of ``names`` (names or scenarios) and write its files into
    ``out/<name>/``."""
    runs = {}
    for entry in names:
        scenario = load(entry) if isinstance(entry, str) else entry
        name = scenario.name
        tick.set_postfix_str(f"running {name}")
        run = simulate(scenario, solver=solver)
        folder = out / name
        folder.mkdir(exist_ok=True)
        write_run(run, folder)
        runs[name] = run
        tick.update()
    return runs


HUMANOID_FIGURE = "humanoid"  # the Talos experiment's figure
HUMANOID_FRAMES = "humanoid-frames"  # its frame strip


def humanoid_installed() -> bool:
    """Whether ``slipwalk[humanoid]`` (mujoco, mink, example-robot-data) is installed."""
    return all(importlib.util.find_spec(m) is not None for m in ("mujoco", "mink", "cmeel"))


def humanoid_pairs() -> list[tuple[str, str]]:
    """(scenario, controller) of every humanoid experiment ``reproduce`` walks."""
    from ..params import CONTROLLERS

    return [(n, c) for n in HUMANOID_SCENARIOS for c in CONTROLLERS]


def _humanoid(rep: Reproduction, out: Path, solver: str, jobs: int, tick: tqdm) -> None:
    """The Talos experiment and every humanoid scenario with both controllers into ``rep``,
    walked in ``jobs`` processes, and their files into ``out``."""
    from .. import plotting
    from .humanoid import experiment_rows_csv, humanoid_experiments

    exp, rep.controllers = humanoid_experiments(
        solver=solver, progress=False, jobs=jobs, headline=True, walked=lambda _: tick.update()
    )
    assert exp is not None
    rep.humanoid = exp
    experiment_rows_csv(exp, out / "humanoid.csv")
    experiment_rows_csv(rep.controllers, out / "controllers.csv")
    rep.figures[HUMANOID_FIGURE] = plotting.save(exp.figure(), out / HUMANOID_FIGURE, FORMATS)
    strip = exp.strip()
    if strip is not None:
        rep.figures[HUMANOID_FRAMES] = plotting.save(strip, out / HUMANOID_FRAMES, ("png",))


def readme_markers(readme: str | Path) -> tuple[str, int, int]:
    """The README's text and the positions of its two markers; raises if either is missing."""
    from ..errors import OutputError

    path = Path(readme)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise OutputError(f"--readme {path}: cannot read it ({exc.strerror})") from exc
    a, b = text.find(README_START), text.find(README_END)
    if a < 0 or b < a:
        raise OutputError(
            f"--readme {path}: no '{README_START}' ... '{README_END}' block; add both marker "
            "lines where the generated figure and claims table should go"
        )
    return text, a, b


def update_readme(readme: str | Path, rep: Reproduction, command: str) -> Path:
    """Rewrite the text between the README's reproduce markers; copy the figures to docs/.

    Only the block between ``README_START`` and ``README_END`` changes, and the sentence
    between ``TIMES_START`` and ``TIMES_END`` (the time this ``reproduce`` took) where the
    README has those; it must hold the first two (an error says where to put them
    otherwise). Fig. 7 and the
    MuJoCo figure go to ``docs/`` (the README shows them), every figure's PNG to
    ``docs/figures/`` (the documentation's figures page).
    """
    path = Path(readme)
    text, a, b = readme_markers(path)
    docs = path.parent / "docs"
    (docs / README_FIGURES).mkdir(parents=True, exist_ok=True)
    for name, paths in rep.figures.items():
        png = next(p for p in paths if p.suffix == ".png")
        shutil.copyfile(png, docs / README_FIGURES / f"{name}.png")
    png = next(p for p in rep.figures[README_FIGURE] if p.suffix == ".png")
    target = docs / png.name
    shutil.copyfile(png, target)
    figure = next(f for f in FIGURES if f.name == README_FIGURE)
    validation = None
    if VALIDATION_FIGURE in rep.figures:
        png = next(p for p in rep.figures[VALIDATION_FIGURE] if p.suffix == ".png")
        shutil.copyfile(png, docs / README_VALIDATION_FIGURE)
        validation = f"docs/{README_VALIDATION_FIGURE}"
    block = report.readme_block(
        rep, figure, target.relative_to(path.parent).as_posix(), command, validation
    )
    new = text[: a + len(README_START)] + "\n" + block + "\n" + text[b:]
    a, b = new.find(TIMES_START), new.find(TIMES_END)
    if 0 <= a < b and rep.timings:
        sentence = report.times_sentence(rep)
        new = new[: a + len(TIMES_START)] + "\n" + sentence + "\n" + new[b:]
    return write_text(path, new)
