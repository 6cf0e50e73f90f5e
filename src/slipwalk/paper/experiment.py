"""The MuJoCo slippery-floor experiment: scenario 2 walked by the friction-aware and the
friction-blind pattern on the scenario's own floor."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..output import write_csv
from ..physics.replay import ReplayParams, replay
from ..physics.validation import friction_blind
from ..scenario import Scenario, load
from .tables import Table


def _mm(x: float) -> float:
    return round(1e3 * x, 4)


def said(verdict: tuple[bool, str]) -> str:
    """A verdict ``(ok, text)`` as every output says it: ``As expected: ...`` or
    ``NOT as expected: ...`` (the console, the report and the README alike)."""
    ok, text = verdict
    return ("As expected: " if ok else "NOT as expected: ") + text


@dataclass
class PatternPair:
    """One scenario walked by two patterns: the friction-aware one and the friction-blind
    one (delta = 0, no friction rows); a subclass says what its table shows.

    Attributes:
        aware: the walk of the friction-aware pattern.
        blind: the walk of the friction-blind one.
        slippery_mu: [-] the lowest floor friction of the run.
    """

    aware: Any
    blind: Any
    slippery_mu: float

    @property
    def replays(self) -> list[tuple[str, Any]]:
        """(label, walk) of both patterns, friction-aware first."""
        return [("friction-aware", self.aware), ("friction-blind (delta=0)", self.blind)]

    def table_rows(self) -> list[dict[str, Any]]:
        """One row per pattern, keyed as
        [`columns`][slipwalk.paper.experiment.PatternPair.columns]."""
        raise NotImplementedError

    def columns(self) -> tuple[tuple[str, str], ...]:
        """(row key, header) of each column of
        [`table`][slipwalk.paper.experiment.PatternPair.table]."""
        raise NotImplementedError

    @property
    def verdict(self) -> tuple[bool, str]:
        """(whether the walks came out as expected, what was expected and measured)."""
        raise NotImplementedError

    @property
    def verdict_line(self) -> str:
        """The verdict as every output says it ([`said`][slipwalk.paper.experiment.said])."""
        return said(self.verdict)

    def table(self) -> Table:
        """(header, rows) as text, the form [`slipwalk.paper.tables`][slipwalk.paper.tables]
        renders."""
        cols = self.columns()
        rows = [[_fmt(r[k]) for k, _ in cols] for r in self.table_rows()]
        return [h for _, h in cols], rows


@dataclass
class SlipperyFloorExperiment(PatternPair):
    """Scenario 2 walked by the friction-aware and the friction-blind pattern on the
    floor of the scenario (mu 0.56, then 0.23 from 4.2 s), replayed on the point-mass
    biped in MuJoCo ([`Replay`][slipwalk.physics.replay.Replay] each)."""

    def table_rows(self) -> list[dict[str, Any]]:
        """One row per pattern; lengths in mm."""
        rows = []
        for name, rep in self.replays:
            s = rep.summary()
            slippery = rep.steps["mu"] <= self.slippery_mu + 1e-9
            rows.append(
                {
                    "pattern": name,
                    "total_slip_mm": _mm(s["total_slip"]),
                    "slip_on_slippery_mm": _mm(float(np.sum(rep.steps["slip"][slippery]))),
                    "max_step_slip_mm": _mm(s["max_step_slip"]),
                    "max_ratio": round(s["max_ratio"], 4),
                    "max_ratio_on_slippery": round(
                        float(np.nanmax(rep.steady_ratio()[rep.mu <= self.slippery_mu + 1e-9])),
                        4,
                    ),
                    "floor_mu": self.slippery_mu,
                    "max_usage": round(s["max_usage"], 4),
                    "max_com_error_mm": _mm(s["max_com_error"]),
                    "fell": s["fell"],
                }
            )
        return rows

    def columns(self) -> tuple[tuple[str, str], ...]:
        return (
            ("pattern", "pattern"),
            ("total_slip_mm", "total slip [mm]"),
            ("slip_on_slippery_mm", f"slip on mu {self.slippery_mu:g} [mm]"),
            ("max_step_slip_mm", "max slip per contact [mm]"),
            ("max_ratio_on_slippery", f"max force ratio on mu {self.slippery_mu:g}"),
            ("max_usage", "max ratio / mu"),
            ("max_com_error_mm", "max CoM error [mm]"),
            ("fell", "fell"),
        )

    @property
    def verdict(self) -> tuple[bool, str]:
        """Issue 6's expectation: aware slips < 1 mm in total, blind at least 10 times more."""
        a, b = (rep.summary()["total_slip"] for _, rep in self.replays)
        ok = a < 1e-3 and b >= 10 * a
        return ok, (
            f"friction-aware total slip {_mm(a):g} mm (expected below 1 mm), friction-blind "
            f"{_mm(b):g} mm ({b / a:.0f} times more; expected at least 10)"
        )

    def figure(self):
        """The figure of both replays
        ([`slipwalk.plotting.validation`][slipwalk.plotting.validation])."""
        from .. import plotting

        return plotting.validation(
            self.replays, f"Scenario 2 in MuJoCo: floor mu 0.56, then {self.slippery_mu:g}"
        )


def _fmt(v: Any) -> str:
    if isinstance(v, float):
        return f"{v:.3g}" if abs(v) < 1000 else f"{v:.0f}"
    return str(v)


def slippery_floor_experiment(
    scenario: Scenario | str = "paper-s2",
    solver: str = "daqp",
    params: ReplayParams | None = None,
) -> SlipperyFloorExperiment:
    """Both MPCs of ``scenario`` walking the point-mass biped on its own floor (for
    scenario 2: 0.56, then 0.23 from 4.2 s), each planning in the loop from the
    measurements; the friction-blind one is
    [`friction_blind`][slipwalk.physics.validation.friction_blind]."""
    s = load(scenario) if isinstance(scenario, (str, Path)) else scenario
    reps = [replay(x, None, params, solver) for x in (s, friction_blind(s))]
    lowest = min(s.real_ground.mu)
    return SlipperyFloorExperiment(reps[0], reps[1], float(lowest))


def experiment_rows_csv(exp: Any, path: str | Path) -> Path:
    """An experiment's ``table_rows()`` as CSV (``validation.csv``: one row per pattern,
    lengths in mm); the path written."""
    rows = exp.table_rows()
    return write_csv(path, {k: [r[k] for r in rows] for k in rows[0]})


__all__ = [
    "PatternPair",
    "SlipperyFloorExperiment",
    "experiment_rows_csv",
    "slippery_floor_experiment",
    "said",
]
