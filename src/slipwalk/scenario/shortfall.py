"""Said plainly when a walk does not reach its command, and what holds it back.

For each constant stretch of the command, the run's mean velocity over its whole strides
(the first stride after the change left out: the walk gets there) against the command,
per component (forward and lateral in the heading frame, the yaw rate). A component that
reaches less than `TRACKED` of what was asked is a [`Shortfall`][slipwalk.scenario.shortfall.Shortfall],
and the cost's own optimum is asked what holds it back: the same scenario is planned
again on the LIPM with one weight at zero (delta; gamma), and without the friction rows
(delta at zero too); the one that gains the most names the cause, if it gains more than a
tenth of the command (else the steps' reach and the ZMP's support hold it back).

The same check serves ``slipwalk run`` (the LIPM run is the cost's optimum under its
constraints) and ``slipwalk validate`` (the pattern the robot walked, planned in the loop).
"""

from __future__ import annotations

import dataclasses
import math
import warnings
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import SlipwalkWarning
from ..params import Weights
from .closed_loop import Run, simulate
from .definition import Scenario
from .metrics import heading_velocity

TRACKED = 0.9  # [-] a walk that reaches less than this share of its command is said so
GAIN = 0.1  # [-] of the command: a variant that gains less names no cause
AXES = (("vx", "m/s", "forward"), ("vy", "m/s", "sideways"), ("wz", "rad/s", "turning"))
CAUSES = ("delta", "gamma", "friction")  # what a variant takes away (see `_variant`)


@dataclass(frozen=True)
class Shortfall:
    """A component of the command the walk reaches less than `TRACKED` of.

    Attributes:
        axis: ``"vx"``, ``"vy"`` or ``"wz"``.
        asked: the command [m/s or rad/s].
        reached: the walk's mean over whole strides (negative: the other way).
        start, stop: [s] the window it is measured in.
        causes: what holds it back, the fewest of `CAUSES` without which the walk
            reaches the command: ``"delta"``, ``"gamma"`` (weights of the cost),
            ``"friction"`` (the friction rows: the floor), the one that alone gains the
            most first; empty if even without all three it does not (the steps' reach
            and the ZMP's support).
        without: what the walk reaches without ``causes`` (without all three if empty).
        alone: what it reaches without the first cause alone (NaN for one cause or none).
        limited: even without ``causes`` the walk falls short (they gain more than a tenth
            of the command, the steps' reach and the ZMP's support hold back the rest).
        weights: the weights in force over most of the window (a `[weights] table` bin's),
            and what names them; None: the scenario's ``[weights]``.
        others: the other sets of as few causes that reach the command too, with what
            each reaches without it (``g1-walk``: gamma = 0 or delta = 0 alone).
    """

    axis: str
    asked: float
    reached: float
    start: float  # [s]
    stop: float  # [s]
    causes: tuple[str, ...]
    without: float
    alone: float = math.nan
    weights: tuple[Weights, str] | None = None
    limited: bool = False
    others: tuple[tuple[tuple[str, ...], float], ...] = ()

    def message(self, scenario: Scenario) -> str:
        """One sentence naming the speed reached and what holds it back."""
        unit, what = next((u, w) for a, u, w in AXES if a == self.axis)
        w, where = self.weights or (scenario.params.weights, "[weights]")
        head = (
            f"{what} ({self.axis}) reaches {self.reached:.3g} {unit} of the {self.asked:g} "
            f"asked ({max(0.0, 100 * self.reached / self.asked):.0f} %) from {self.start:g} "
            f"to {self.stop:g} s"
        )
        if not self.causes:
            without = (
                f"{self.without:.3g} {unit}" if math.isfinite(self.without)
                else "it loses its balance"  # the variant ran away from its feet
            )  # fmt: skip
            return (
                f"{head}: the steps' reach and the ZMP's support hold it back, not a weight "
                f"(without delta, gamma and the friction rows: {without})"
            )
        weights = [c for c in self.causes if c != "friction"]  # the strongest first
        named = [", ".join(f"{c} = {getattr(w, c):g}" for c in weights)] if weights else []
        named[:1] = [f"{where} {named[0]}"] if named else []
        gone = [", ".join(f"{c} = 0" for c in weights)] if weights else []
        if "friction" in self.causes:
            named.append("the floor's friction (the friction rows)")
            gone.append("no friction rows")
        verb = "prices it" if self.causes in (("delta",), ("gamma",)) else (
            "holds it back" if len(self.causes) == 1 else "hold it back"
        )  # fmt: skip
        if self.limited:
            verb += ", and the steps' reach and the ZMP's support the rest"
        first = self.causes[0]
        alone = f"; with {_gone((first,))} alone {self.alone:.3g} {unit}" if self.causes[1:] else ""
        also = "".join(f"; with {_gone(c)} instead, {v:.3g} {unit}" for c, v in self.others)
        return (
            f"{head}: {' and '.join(named)} {verb} (with {' and '.join(gone)} the same walk "
            f"reaches {self.without:.3g} {unit}{alone}{also})"
        )


def _gone(causes: tuple[str, ...]) -> str:
    """How a message says ``causes`` taken away (``"delta = 0"``, ``"no friction rows"``)."""
    return " and ".join("no friction rows" if c == "friction" else f"{c} = 0" for c in causes)


def _segments(run: Run) -> list[tuple[float, float, tuple[float, float, float]]]:
    """(start, stop, command) of each constant stretch of the command, in whole strides
    after its first one; stretches without a whole stride left are left out."""
    s = run.scenario
    g = s.params.gait
    stride = 2 * g.step_samples
    T = g.sample_time
    times = [*s.command.times, s.duration]
    out = []
    for a, b in zip(times[:-1], times[1:]):
        k0 = round(a / T) + stride
        k1 = min(round(b / T), run.n)
        k1 = k0 + (k1 - k0) // stride * stride
        if k1 > k0:
            out.append((k0 * T, k1 * T, s.command.full(a)))
    return out


def reached(run: Run, start: float, stop: float) -> tuple[float, float, float]:
    """(forward, lateral [m/s], yaw rate [rad/s]): ``run``'s means from ``start`` to
    ``stop`` [s] (whole strides: the gait's own sway averages out)."""
    T = run.scenario.params.gait.sample_time
    k0, k1 = round(start / T), round(stop / T)
    v = heading_velocity(run)[k0:k1].mean(axis=0)
    heading = run["heading"]
    before = heading[k0 - 1] if k0 > 0 else 0.0
    rate = (heading[k1 - 1] - before) / ((k1 - k0) * T)
    return float(v[0]), float(v[1]), float(rate)


def _short(run: Run) -> list[tuple[str, float, float, float, float]]:
    """(axis, asked, reached, start, stop) of every component reached below `TRACKED`."""
    out = []
    for start, stop, command in _segments(run):
        got = reached(run, start, stop)
        for (axis, _, _), asked, v in zip(AXES, command, got):
            if asked != 0 and v / asked < TRACKED:
                out.append((axis, asked, v, start, stop))
    return out


def _variant(s: Scenario, causes: tuple[str, ...]) -> Scenario:
    """``s`` without ``causes``: those weights at zero (in every bin of a weight table),
    no friction rows for "friction"."""
    p = s.params
    zero: dict[str, Any] = {c: 0.0 for c in causes if c != "friction"}
    weights = dataclasses.replace(p.weights, **zero)
    rows = p.friction_constraints and "friction" not in causes
    params = dataclasses.replace(p, weights=weights, friction_constraints=rows)
    table = s.weight_table
    if table is not None:
        table = dataclasses.replace(
            table, bins=tuple(dataclasses.replace(b, **zero) for b in table.bins)
        )
    return dataclasses.replace(s, params=params, weight_table=table)


def _removable(s: Scenario) -> list[tuple[str, ...]]:
    """Every non-empty set of `CAUSES` that ``s`` has (a weight: in any bin of its
    table), the smaller sets first."""
    p = s.params
    sets = [p.weights] + list(s.weight_table.bins if s.weight_table else ())
    have = [
        c
        for c in CAUSES
        if (p.friction_constraints if c == "friction" else any(getattr(w, c) > 0 for w in sets))
    ]
    return [
        tuple(c for i, c in enumerate(have) if mask >> i & 1)
        for mask in sorted(range(1, 2 ** len(have)), key=lambda m: (bin(m).count("1"), m))
    ]


def _in_force(run: Run, start: float, stop: float) -> tuple[Weights, str] | None:
    """The weight table's bin ``run`` planned most of ``start``..``stop`` [s] with, and its
    name; None without a table."""
    table = run.scenario.weight_table
    if table is None or run.weight_bins is None:
        return None
    T = run.scenario.params.gait.sample_time
    used = run.weight_bins[round(start / T) : round(stop / T)]
    i = int(np.bincount(used).argmax())
    b = table.bins[i]
    where = f"[weights] table {table.source} (bin mu {b.lo:g}-{b.hi:g}, most of the window):"
    return table.weights(b.lo, run.scenario.params.weights), where


def shortfalls(
    run: Run, solver: str = "daqp", plan: Callable[[Scenario], Run] | None = None
) -> list[Shortfall]:
    """Every component of ``run``'s command it reaches less than `TRACKED` of, each with
    what holds it back (see the module). A footstep plan is followed, not a command: none.
    ``plan(scenario)``: the LIPM run of a variant (default: ``simulate`` with ``solver``),
    each only as long as the last window needs."""
    s = run.scenario
    if s.footsteps:
        return []
    short = _short(run)
    if not short:
        return []
    plan = plan or (lambda x: simulate(x, solver=solver))
    end = max(stop for *_, stop in short)
    # the variants stop at the last window's end; a push from then on acts on none of them
    # (and a scenario's pushes must fall inside it)
    pushes = tuple(p for p in s.pushes if p.t < end - 1e-9)
    walks: dict[tuple[str, ...], Run] = {}
    for causes in _removable(s):
        with warnings.catch_warnings():  # said of the scenario itself already
            warnings.simplefilter("ignore", SlipwalkWarning)
            variant = dataclasses.replace(_variant(s, causes), duration=end, pushes=pushes)
            walks[causes] = plan(variant)
    out = []
    for axis, asked, got, start, stop in short:
        k = [a for a, _, _ in AXES].index(axis)
        weights = _in_force(run, start, stop)
        # a variant that runs away from its feet reaches any speed: it proves nothing
        gains = {c: reached(w, start, stop)[k] for c, w in walks.items() if w.lost is None}
        enough = [c for c in gains if gains[c] / asked >= TRACKED]  # smaller sets first
        fewest = [c for c in enough if len(c) == len(enough[0])] if enough else []
        if fewest:
            causes = max(fewest, key=lambda c: gains[c] / asked)
            causes = tuple(sorted(causes, key=lambda c: -gains.get((c,), 0.0) / asked))
            alone = gains.get(causes[:1], math.nan) if len(causes) > 1 else math.nan
            key = tuple(c for c in CAUSES if c in causes)
            found = gains[key]
            others = tuple((c, gains[c]) for c in fewest if c != key)
            out.append(
                Shortfall(
                    axis, asked, got, start, stop, causes, found, alone, weights, others=others
                )
            )
        else:  # no variant reaches it: the fewest causes within a tenth of the best gain
            best = max(gains.values(), key=lambda v: v / asked, default=got)
            near = [c for c in gains if (gains[c] - best) / asked >= -GAIN]
            if near and (gains[near[0]] - got) / asked > GAIN:
                causes = tuple(sorted(near[0], key=lambda c: -gains.get((c,), 0.0) / asked))
                alone = gains.get(causes[:1], math.nan) if len(causes) > 1 else math.nan
                found = gains[tuple(c for c in CAUSES if c in causes)]
                out.append(
                    Shortfall(axis, asked, got, start, stop, causes, found, alone, weights, True)
                )
                continue
            every = max(gains, key=len, default=())
            out.append(
                Shortfall(
                    axis, asked, got, start, stop, (), gains.get(every, math.nan), math.nan, weights
                )
            )
    return out


def warning(run: Run, solver: str = "daqp") -> str | None:
    """The one warning ``run`` and ``validate`` print for ``run``'s shortfalls, or None."""
    found = shortfalls(run, solver)
    if not found:
        return None
    return f"{run.scenario.name} does not reach its command: " + "; ".join(
        f.message(run.scenario) for f in found
    )


__all__ = ["GAIN", "TRACKED", "Shortfall", "reached", "shortfalls", "warning"]
