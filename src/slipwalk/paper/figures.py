"""The paper's figures 3 to 7: which runs each is drawn from, its caption, drawing them."""

from __future__ import annotations

import multiprocessing
import os
import sys
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path

from ..scenario import Run
from . import beyond, claims
from .claims import AFTER, BEFORE, DELTAS, STEADY

FORMATS = ("png", "svg")
Progress = Callable[[str], None]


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


def _draw(fig: Figure | beyond.Extra, runs: dict[str, Run], out: Path) -> list[Path]:
    """Draw ``fig`` from ``runs`` and write it in every format of ``FORMATS``."""
    from .. import plotting  # the only matplotlib user; imported when figures are drawn

    if isinstance(fig, beyond.Extra):
        return beyond.draw(fig, runs, out, FORMATS)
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


def draw_all(
    figures: Sequence[Figure | beyond.Extra],
    runs: dict[str, Run],
    out: Path,
    jobs: int,
    say: Progress,
) -> dict[str, list[Path]]:
    """Draw every figure; with ``jobs`` > 1, in that many forked processes (matplotlib
    spends about a second per figure here, the runs together about one)."""
    if jobs <= 1 or sys.platform != "linux":
        drawn = {}
        for fig in figures:
            say(f"drawing {fig.name} ...")
            drawn[fig.name] = _draw(fig, runs, out)
        return drawn
    from .. import plotting  # noqa: F401  imported once here, inherited by the workers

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
            len(FIGURES) + len(beyond.EXTRAS),
            len(os.sched_getaffinity(0))
            if hasattr(os, "sched_getaffinity")
            else os.cpu_count() or 1,
        ),
    )
