"""The paper's figures 3 to 7: which runs each is drawn from, its caption, drawing them."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

from ..scenario import Run
from . import beyond, claims
from .claims import AFTER, BEFORE, DELTAS, STEADY
from .workers import available_cores, fork_map

FORMATS = ("png", "svg")
Done = Callable[[str], None]  # called with each figure's name once it is written


@dataclass(frozen=True)
class Figure:
    """One of the paper's figures: its file stem, number and the runs it is drawn from.

    Attributes:
        name: file stem, ``"fig3"``.
        number: the paper's figure number.
        scenarios: the bundled scenarios it is drawn from.
    """

    name: str  # file stem, "fig3"
    number: int
    scenarios: tuple[str, ...]

    @property
    def runs(self) -> tuple[str, ...]:
        """The names of every run it is drawn from (its scenarios)."""
        return self.scenarios


FIGURES: tuple[Figure, ...] = (
    Figure("fig3", 3, (claims.BETA,)),
    Figure("fig4", 4, (claims.GAMMA,)),
    Figure("fig5", 5, tuple(n for _, n in DELTAS)),
    Figure("fig6", 6, ("paper-s1-delta-100",)),
    Figure("fig7", 7, (claims.S2,)),
)


# The windows [s] the claims are measured in, shaded and named for a reader who has not
# read the claims.
WINDOWS: dict[str, list[tuple[tuple[float, float], str]]] = {
    "scenario 1": [(STEADY, "steady walking: compared with the paper")],
    "scenario 2": [(BEFORE, "before the drop"), (AFTER, "after the drop, steady")],
}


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
    title = f"{caption(fig, runs)} (redrawn by slipwalk)"
    if fig.name in ("fig3", "fig4", "fig7"):
        windows = WINDOWS["scenario 1"] if fig.name != "fig7" else WINDOWS["scenario 2"]
        drawn = plotting.three_panels(runs[fig.scenarios[0]], title, windows)
    elif fig.name == "fig5":
        drawn = plotting.delta_sweep(
            [(d, runs[n]) for d, n in DELTAS], title, WINDOWS["scenario 1"]
        )
    else:
        drawn = plotting.feet_com_zmp(runs[fig.scenarios[0]], title)
    return plotting.save(drawn, out / fig.name, FORMATS)


def draw_all(
    figures: Sequence[Figure | beyond.Extra],
    runs: dict[str, Run],
    out: Path,
    jobs: int,
    done: Done | None = None,
) -> dict[str, list[Path]]:
    """Draw every figure into ``out``, in every format of ``FORMATS``.

    Args:
        figures: the figures to draw (the paper's, and those beyond it).
        runs: scenario name -> run, holding at least every figure's scenarios.
        out: the folder the files go to.
        jobs: with more than 1, draw in that many forked processes (matplotlib spends
            about a second per figure here, the runs together about one).
        done: called with each figure's name once its files are written.

    Returns:
        Figure name -> the files written, in the order of ``figures``.
    """
    if jobs > 1:
        from .. import plotting  # noqa: F401  imported once here, inherited by the workers
    paths = fork_map(
        _draw_item, [(f, {n: runs[n] for n in f.runs}, out) for f in figures], jobs,
        lambda i: done(figures[i].name) if done else None,
    )  # fmt: skip
    return {f.name: p for f, p in zip(figures, paths)}


def _draw_item(item: tuple[Figure | beyond.Extra, dict[str, Run], Path]) -> list[Path]:
    return _draw(*item)


def default_jobs() -> int:
    """Processes for [`draw_all`][slipwalk.paper.figures.draw_all]: one per available core, at most
    one per figure."""
    return max(1, min(len(FIGURES) + len(beyond.EXTRAS), available_cores()))
