"""Reproduce the paper: run every bundled paper scenario once, redraw its figures, check
its claims, write a report.

Layout of the output folder::

    DIR/<scenario>/trajectory.csv, footsteps.csv, summary.json   one folder per run
    DIR/fig3.png, fig3.svg, ... fig7.png, fig7.svg                the paper's figures
    DIR/claims.json                                               the claims table, as data
    DIR/report.md, DIR/report.html                                the report (HTML embeds the PNGs)
"""

from __future__ import annotations

import importlib.util
import multiprocessing
import os
import shutil
import sys
import time
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

from . import __version__, claims, report
from .claims import AFTER, BEFORE, DELTAS, STEADY, ClaimResult, RunData
from .export import write_run
from .output import prepare_dir, write_json, write_text
from .scenario import load
from .simulation import Run, simulate

if TYPE_CHECKING:  # pragma: no cover
    from .validation import SlipperyFloorExperiment

FORMATS = ("png", "svg")


@dataclass(frozen=True)
class Figure:
    """One of the paper's figures: its file stem, number and the runs it is drawn from."""

    name: str  # file stem, "fig3"
    number: int
    scenarios: tuple[str, ...]


FIGURES: tuple[Figure, ...] = (
    Figure("fig3", 3, (claims.BETA,)),
    Figure("fig4", 4, (claims.GAMMA,)),
    Figure("fig5", 5, tuple(n for _, n in DELTAS)),
    Figure("fig6", 6, ("paper-s1-delta-100",)),
    Figure("fig7", 7, (claims.S2,)),
)


def _weights(run: Run, skip: str = "") -> str:
    w = run.scenario.params.weights
    return ", ".join(f"{k} = {getattr(w, k):g}" for k in ("beta", "gamma", "delta") if k != skip)


def caption(fig: Figure, runs: dict[str, Run]) -> str:
    """The figure's caption, every number read from its runs' scenarios."""
    first = runs[fig.scenarios[0]]
    s = first.scenario
    mu = ", ".join(f"{m:g}" for m in s.friction.mu)
    if fig.name == "fig5":
        deltas = [runs[n].scenario.params.weights.delta for n in fig.scenarios]
        return (
            f"Fig. 5: scenario 1, {_weights(first, 'delta')}, delta from {min(deltas):g} to "
            f"{max(deltas):g} (mu_av = {mu})"
        )
    if fig.name == "fig6":
        return f"Fig. 6: foot locations, CoM and ZMP for {_weights(first)}"
    if fig.name == "fig7":
        f, g = s.params.cone.inner_factor, s.params.gait
        (t, a, b), *_ = [
            (t, s.friction.mu[i - 1], s.friction.mu[i]) for i, t in enumerate(s.friction.times) if i
        ]
        return (
            f"Fig. 7: scenario 2, {_weights(first)}; mu_av {a:g} -> {b:g} (mu_ap {a * f:.2f} -> "
            f"{b * f:.2f}) after {t / g.step_duration:g} steps (t = {t:g} s), known in advance"
        )
    return f"Fig. {fig.number}: scenario 1, {_weights(first)} (mu_av = {mu})"


README_FIGURE = "fig7"  # the figure the README shows
VALIDATION_FIGURE = "validation"  # the MuJoCo experiment's figure
README_VALIDATION_FIGURE = "validation-s2.png"  # its copy under docs/
README_START = "<!-- reproduce:claims:start -->"
README_END = "<!-- reproduce:claims:end -->"


@dataclass
class Reproduction:
    """What ``reproduce`` did: the runs, the claims, the files, how long it took."""

    out: Path
    solver: str
    runs: dict[str, Run]
    results: list[ClaimResult]
    figures: dict[str, list[Path]] = field(default_factory=dict)  # name -> [png, svg]
    captions: dict[str, str] = field(default_factory=dict)  # name -> caption
    experiment: SlipperyFloorExperiment | None = None  # MuJoCo replay, if installed
    report_md: Path | None = None
    report_html: Path | None = None
    elapsed: float = 0.0  # [s] the whole call
    version: str = __version__

    @property
    def failed(self) -> list[str]:
        return claims.failed(self.results)

    @property
    def passed(self) -> bool:
        return not self.failed


Progress = Callable[[str], None]


def _draw(fig: Figure, runs: dict[str, Run], out: Path) -> list[Path]:
    """Draw ``fig`` from ``runs`` and write it in every format of ``FORMATS``."""
    from . import plotting  # the only matplotlib user; imported when figures are drawn

    steady = [(STEADY, "steady window (C1-C3)")]
    title = f"{caption(fig, runs)} (redrawn from slipwalk's run)"
    if fig.name in ("fig3", "fig4", "fig7"):
        windows = steady if fig.name != "fig7" else [(BEFORE, "before (C4)"), (AFTER, "after (C4)")]
        drawn = plotting.three_panels(runs[fig.scenarios[0]], title, windows)
    elif fig.name == "fig5":
        drawn = plotting.delta_sweep([(d, runs[n]) for d, n in DELTAS], title, steady)
    else:
        drawn = plotting.feet_com_zmp(runs[fig.scenarios[0]], title)
    return plotting.save(drawn, out / fig.name, FORMATS)


def _draw_all(
    figures: Sequence[Figure], runs: dict[str, Run], out: Path, jobs: int, say: Progress
) -> dict[str, list[Path]]:
    """Draw every figure; with ``jobs`` > 1, in that many forked processes (matplotlib
    spends about a second per figure here, the runs together about one)."""
    if jobs <= 1 or sys.platform != "linux":
        drawn = {}
        for fig in figures:
            say(f"drawing {fig.name} ...")
            drawn[fig.name] = _draw(fig, runs, out)
        return drawn
    from . import plotting  # noqa: F401  imported once here, inherited by the workers

    say(f"drawing {', '.join(f.name for f in figures)} in {jobs} processes ...")
    ctx = multiprocessing.get_context("fork")
    with ProcessPoolExecutor(max_workers=jobs, mp_context=ctx) as pool:
        futures = {
            f.name: pool.submit(_draw, f, {n: runs[n] for n in f.scenarios}, out) for f in figures
        }
        return {name: fut.result() for name, fut in futures.items()}


def default_jobs() -> int:
    return max(
        1,
        min(
            len(FIGURES),
            len(os.sched_getaffinity(0))
            if hasattr(os, "sched_getaffinity")
            else os.cpu_count() or 1,
        ),
    )


def reproduce(
    out: str | Path,
    solver: str = "daqp",
    force: bool = False,
    progress: Progress | None = None,
    jobs: int | None = None,
    mujoco: bool = True,
) -> Reproduction:
    """Run every paper scenario once, write runs, figures, claims and the report into ``out``.

    Refuses a non-empty ``out`` unless ``force`` (which overwrites only slipwalk's files).
    Raises :class:`~slipwalk.errors.SolveError` if a run fails; a claim outside its band
    is not an error, it is reported (:attr:`Reproduction.failed`). ``jobs``: processes
    drawing the figures (default: one per available core, at most one per figure).
    ``mujoco``: also replay scenario 2 in MuJoCo, friction-aware against friction-blind
    (:func:`validation.slippery_floor_experiment`), when the ``mujoco`` extra is installed.
    """
    say = progress or (lambda _msg: None)
    started = time.perf_counter()
    out = prepare_dir(out, force)
    runs: dict[str, Run] = {}
    total = len(claims.SCENARIOS)
    for i, name in enumerate(claims.SCENARIOS, 1):
        run = simulate(load(name), solver=solver)
        folder = out / name
        folder.mkdir(exist_ok=True)
        write_run(run, folder, figure=False)
        runs[name] = run
        say(
            f"[{i}/{total}] {name}: {run.n} samples, {len(run.footsteps['x']) - 1} steps, "
            f"{run.wall_time:.2f} s ({total - i} left)"
        )
    results = claims.evaluate({n: RunData.from_run(r) for n, r in runs.items()})
    rep = Reproduction(out, next(iter(runs.values())).solver, runs, results)
    rep.captions = {f.name: caption(f, runs) for f in FIGURES}
    write_json(out / "claims.json", [r.row() for r in results])
    rep.figures = _draw_all(FIGURES, runs, out, default_jobs() if jobs is None else jobs, say)
    if mujoco and importlib.util.find_spec("mujoco") is not None:
        from . import plotting
        from .validation import experiment_rows_csv, slippery_floor_experiment

        say("[MuJoCo] replaying scenario 2: friction-aware and friction-blind patterns ...")
        rep.experiment = slippery_floor_experiment(solver=solver)
        experiment_rows_csv(rep.experiment, out / "validation.csv")
        rep.figures[VALIDATION_FIGURE] = plotting.save(
            rep.experiment.figure(), out / VALIDATION_FIGURE, FORMATS
        )
    elif mujoco:
        say("[MuJoCo] not installed (pip install 'slipwalk[mujoco]'): replay skipped")
    rep.elapsed = time.perf_counter() - started
    rep.report_md = write_text(out / "report.md", report.markdown(rep, FIGURES))
    rep.report_html = write_text(out / "report.html", report.html(rep, FIGURES))
    rep.elapsed = time.perf_counter() - started
    return rep


def readme_markers(readme: str | Path) -> tuple[str, int, int]:
    """The README's text and the positions of its two markers; raises if either is missing."""
    from .errors import OutputError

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
    """Rewrite the text between the README's reproduce markers; copy the figure to docs/.

    Only the block between ``README_START`` and ``README_END`` changes; the README must
    already hold both markers (an error says where to put them otherwise).
    """
    path = Path(readme)
    text, a, b = readme_markers(path)
    docs = path.parent / "docs"
    docs.mkdir(exist_ok=True)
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
    return write_text(path, new)
