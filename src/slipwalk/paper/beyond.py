"""Beyond the paper: the bundled turning, sideways and footstep-plan walks (issue 10), and
the same push with fixed and adaptive step timing on a grippy floor and on ice (issue 20).

``reproduce`` runs them after the paper's scenarios and puts each figure in its report
with a line of numbers measured from the runs (nothing typed in here but the windows).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..scenario import Run, Scenario, load, metrics

TURN_STRAIGHT = (2.4, 5.0)  # [s] the circles' straight walk, after the start
TURN_STEADY = (9.0, 20.0)  # [s] their steady turn (it starts at 5 s)
SIDEWAYS = ((2.4, 6.0), (8.4, 12.0), (14.4, 19.2))  # [s] whole strides of each command


@dataclass(frozen=True)
class Extra:
    """One figure beyond the paper: its file stem, the scenarios it is drawn from, its
    title; ``twins``: also from each one's fixed-timing twin (``name + FIXED``)."""

    name: str
    scenarios: tuple[str, ...]
    title: str
    twins: bool = False

    @property
    def runs(self) -> tuple[str, ...]:
        """The names of every run it is drawn from."""
        return self.scenarios + tuple(n + FIXED for n in self.scenarios if self.twins)


EXTRAS: tuple[Extra, ...] = (
    Extra(
        "turn-circle", ("circle-slippery", "circle-grippy"),
        "a circle on a slippery floor (mu_av 0.16), against the same walk on a grippy one "
        "(grey): the slippery one slows in the turn by itself",
    ),
    Extra("turn-s-curve", ("s-curve-oil",), "an S-curve through an oily strip"),
    Extra("turn-sideways", ("sideways-stride",), "sideways and omnidirectional walking, stride tracking"),
    Extra("turn-plan", ("plan-turn-in-place",), "a fixed footstep plan: turn in place, walk, stop"),
    Extra(
        "push-timing", ("push-timing", "push-timing-ice"),
        "the same 36 N s lateral push at 2.3 s with fixed step timing and with adaptive "
        "timing, on a grippy floor (mu_av 0.7) and on ice (mu_av 0.2)", twins=True,
    ),
)  # fmt: skip
FIXED = "-fixed"  # a bundled adaptive scenario's fixed-timing twin: its name + this
SCENARIOS: tuple[str, ...] = tuple(dict.fromkeys(n for e in EXTRAS for n in e.scenarios))
TIMING_SPAN = (1.2, 6.0)  # [s] the top view of the push-timing figure


def scenarios() -> list[Scenario]:
    """Every scenario the figures are drawn from: the bundled ones, and the fixed-timing
    twin (``name + FIXED``) of each that adapts its step timing."""
    out = []
    for name in SCENARIOS:
        sc = load(name)
        out.append(sc)
        if sc.params.step_timing == "adaptive":
            params = dataclasses.replace(sc.params, step_timing="fixed")
            out.append(dataclasses.replace(sc, name=name + FIXED, params=params))
    return out


def _lost(run: Run) -> tuple[int, float]:
    """(degraded samples from the push on, [-] largest required friction / the floor's)."""
    k = round(run.scenario.pushes[0].t / run.scenario.params.gait.sample_time)
    need = np.hypot(run["rcof_x"], run["rcof_y"]) / run["mu_ground"]
    return int(run["degraded"][k:].sum()), float(need.max())


def _steps(run: Run, after: float) -> str:
    """The durations [s] of the first steps that land after ``after`` [s]."""
    t = run.footsteps["t_land"]
    d = np.diff(t)[t[1:] > after][:3]
    return ", ".join(f"{x:.1f}" for x in d)


def _forward(run: Run, span: tuple[float, float]) -> float:
    v = metrics.heading_velocity(run)[:, 0]
    return float(v[metrics.in_window(run["t"], *span)].mean())


def circle_radius(run: Run, span: tuple[float, float] = TURN_STEADY) -> float:
    """[m] radius of the least-squares circle through the CoM positions in ``span``."""
    m = metrics.in_window(run["t"], *span)
    x, y = run["com_x"][m], run["com_y"][m]
    c = np.linalg.lstsq(np.column_stack([x, y, np.ones_like(x)]), x**2 + y**2, rcond=None)[0]
    return math.sqrt(c[2] + (c[0] / 2) ** 2 + (c[1] / 2) ** 2)


def slow_down(run: Run) -> float:
    """[-] how much slower (forward, heading frame) the steady turn is than the straight."""
    return 1 - _forward(run, TURN_STEADY) / _forward(run, TURN_STRAIGHT)


def stride_velocity(run: Run, span: tuple[float, float]) -> tuple[float, float, float]:
    """(forward, lateral [m/s], yaw rate [rad/s]) over the whole strides in ``span``."""
    g = run.scenario.params.gait
    w, T = 2 * g.step_samples, g.sample_time
    k0 = round(span[0] / T)
    k1 = k0 + (round(span[1] / T) - k0) // w * w
    v = metrics.heading_velocity(run)[k0:k1].mean(axis=0)
    rate = (run["heading"][k1 - 1] - run["heading"][k0 - 1]) / ((k1 - k0) * T)
    return float(v[0]), float(v[1]), float(rate)


def measured(extra: Extra, runs: dict[str, Run]) -> str:
    """The numbers of ``extra``'s figure, measured from its runs."""
    first = runs[extra.scenarios[0]]
    if extra.name == "turn-circle":
        grippy = runs["circle-grippy"]
        vx, _, wz = grippy.scenario.command.full(TURN_STEADY[0])
        r = circle_radius(grippy)
        return (
            f"Grippy: circle of radius {r:.3f} m for vx / wz = {vx / wz:.3f} m "
            f"({100 * (r * wz / vx - 1):+.1f} %), forward speed {_forward(grippy, TURN_STRAIGHT):.3f} "
            f"m/s straight and {_forward(grippy, TURN_STEADY):.3f} in the turn "
            f"({100 * slow_down(grippy):.1f} % slower). Slippery: {_forward(first, TURN_STRAIGHT):.3f} "
            f"m/s straight, {_forward(first, TURN_STEADY):.3f} in the turn "
            f"({100 * slow_down(first):.1f} % slower), its friction pyramid (turned with the "
            "stance foot) at its bound."
        )
    if extra.name == "turn-s-curve":
        mu = first["mu_av"]
        oil = mu < mu.max()
        v = metrics.heading_velocity(first)[:, 0]
        return (
            f"Forward speed {v[~oil & (first['t'] > 1.2)].mean():.3f} m/s off the oil, "
            f"{v[oil].mean():.3f} m/s while a planned foot is on it (mu_av {mu.min():g}); "
            f"{int(first['ground_exceeded'].sum())} samples above the floor's friction."
        )
    if extra.name == "turn-sideways":
        parts = []
        for span in SIDEWAYS:
            f, lat, rate = stride_velocity(first, span)
            cx, cy, cw = first.scenario.command.full(span[0])
            parts.append(
                f"command ({cx:g}, {cy:g}, {cw:g}): walked ({f:.3f}, {lat:.3f}, {rate:.3f})"
            )
        return (
            "Mean over whole strides, (vx [m/s], vy [m/s], wz [rad/s]): " + "; ".join(parts) + "."
        )
    if extra.name == "push-timing":
        parts = []
        for name in extra.scenarios:
            adaptive, fixed = runs[name], runs[name + FIXED]
            t = adaptive.scenario.pushes[0].t
            (lost_f, _), (lost_a, needed) = _lost(fixed), _lost(adaptive)
            floor = adaptive.scenario.friction.mu[0]
            parts.append(
                f"mu_av {floor:g}: {lost_f} degraded samples after the push with fixed timing, "
                f"{lost_a} with adaptive timing (steps of {_steps(adaptive, t)} s after the "
                f"push), required friction at most {needed:.2f} of the floor's"
            )
        return "; ".join(parts) + "."
    plan = np.array([(s.x, s.y, s.yaw) for s in first.scenario.footsteps])
    fs = first.footsteps
    landed = np.column_stack([fs["x"][1:], fs["y"][1:], fs["yaw"][1:]])
    middle = (plan[-1, :2] + plan[-2, :2]) / 2
    end = np.array([first["com_x"][-1], first["com_y"][-1]])
    return (
        f"{len(landed)} footsteps landed, at most {np.abs(landed - plan).max():.1e} from the "
        f"plan; at the end the CoM is {1000 * np.hypot(*(end - middle)):.1f} mm from the "
        "middle of the last two feet, at rest."
    )


def caption(extra: Extra) -> str:
    """The figure's caption."""
    return f"Beyond the paper: {extra.title} ({', '.join(extra.scenarios)})"


def draw(extra: Extra, runs: dict[str, Run], out: Path, formats: Sequence[str]) -> list[Path]:
    """Draw ``extra`` from ``runs`` and write it in every format."""
    from .. import plotting

    run = runs[extra.scenarios[0]]
    if extra.name == "push-timing":
        cases = [
            (f"{'ice' if i else 'grippy floor'}, mu_av {runs[n].scenario.friction.mu[0]:g}",
             {"fixed": runs[n + FIXED], "adaptive": runs[n]})
            for i, n in enumerate(extra.scenarios)
        ]  # fmt: skip
        fig = plotting.step_timing(cases, caption(extra), TIMING_SPAN)
        return plotting.save(fig, out / extra.name, formats)
    compare = None
    if len(extra.scenarios) > 1:
        compare = ("grippy floor", runs[extra.scenarios[1]])
    fig = plotting.turning_panels(run, caption(extra), compare)
    return plotting.save(fig, out / extra.name, formats)


__all__ = ["EXTRAS", "FIXED", "SCENARIOS", "Extra", "caption", "draw", "measured", "scenarios"]
