"""What each humanoid is tested to walk: the ranges its robot campaign draws from
(`slipwalk stress --robot`, the stress guide's table), the step limits and timing a
scenario written for it gets unless it gives its own (`STEP_LIMITS`, `TIMING`), and the one line
[`untested`][slipwalk.scenario.ranges.untested] says before a robot walks a gait or a
command beyond them.
"""

from __future__ import annotations

from dataclasses import dataclass

from .definition import Scenario


@dataclass(frozen=True)
class Ranges:
    """What a robot campaign draws for one robot: every range a user may write for it
    (``(low, high)``, drawn uniformly unless said)."""

    sample_times: tuple[float, ...]  # [s] T, one of
    single_support: tuple[float, float]  # [s] on the sample grid
    double_support: tuple[float, float]  # [s] on the sample grid, at least one sample
    horizon_steps: tuple[float, float]  # [steps] the preview, in step durations
    max_step_length: tuple[float, float]  # [m]
    min_step_width: tuple[float, float]  # [m]
    max_step_width: tuple[float, float]  # [m]
    forward: tuple[float, float]  # [m/s] vx of a forward walk
    backward: tuple[float, float]  # [m/s] -vx of a backward walk
    sideways: tuple[float, float]  # [m/s] |vy| of a sideways walk
    yaw_rate: tuple[float, float]  # [rad/s] |wz| of a turn
    delta: tuple[float, float] = (0.5, 100.0)  # [1/m^2] log-uniform
    gamma: tuple[float, float] = (10.0, 100.0)  # [1/m^2] log-uniform
    mu: tuple[float, float] = (0.08, 0.9)  # [-] mu_av of a known floor
    low_mu: tuple[float, float] = (0.08, 0.3)  # [-] a drop's, a patch's or a strip's
    duration: tuple[float, float] = (6.0, 8.0)  # [s]


RANGES: dict[str, Ranges] = {
    "talos": Ranges(
        sample_times=(0.1, 0.05),
        single_support=(0.5, 0.8),
        double_support=(0.1, 0.3),
        horizon_steps=(1.5, 2.5),
        max_step_length=(0.25, 0.4),
        min_step_width=(0.17, 0.2),
        max_step_width=(0.28, 0.35),
        forward=(0.05, 0.4),
        backward=(0.05, 0.2),
        sideways=(0.03, 0.12),
        yaw_rate=(0.1, 0.5),
    ),
    "g1": Ranges(
        sample_times=(0.1, 0.05),
        single_support=(0.4, 0.7),
        double_support=(0.2, 0.3),  # midpoint mode shifts the weight on its narrow sole in 0.2 s
        horizon_steps=(1.5, 2.5),
        max_step_length=(0.15, 0.3),
        min_step_width=(0.14, 0.18),
        max_step_width=(0.24, 0.3),
        forward=(0.05, 0.3),
        backward=(0.05, 0.15),
        sideways=(0.03, 0.1),
        yaw_rate=(0.1, 0.5),
    ),
}

# [m] the reach a scenario whose [robot] model is a humanoid gets unless its [gait] gives
# it: that of the robot's bundled scenarios (talos-s2, g1-walk). GaitParams' own defaults
# are the paper's point-mass biped's (0.6 m steps, feet 0.4 m apart), beyond both legs.
STEP_LIMITS: dict[str, dict[str, float]] = {
    "talos": {"max_step_length": 0.35, "min_step_width": 0.17, "max_step_width": 0.3},
    "g1": {"max_step_length": 0.25, "min_step_width": 0.16, "max_step_width": 0.3},
}

# [s] the timing a scenario whose [robot] model is a humanoid gets unless its [gait] gives
# it, where GaitParams' default is beyond the robot's RANGES (G1's double support of 0.1 s:
# a G1 file without timing was said untested). Only those keys: the other defaults are
# tested, and walks that leave them out keep them.
TIMING: dict[str, dict[str, float]] = {
    "talos": {},
    "g1": {"double_support": 0.2},  # g1-walk's
}

_EPS = 1e-9


def untested(scenario: Scenario) -> str:
    """One line if a humanoid ``scenario`` asks more than its robot is tested to walk
    (`RANGES`), naming each key and its tested range; "" if not, or without a robot (or a
    robot without ranges); the keys: `beyond_ranges`."""
    over = beyond_ranges(scenario)
    if not over:
        return ""
    model = scenario.params.robot.model
    return (
        f"{'; '.join(over)}: {_beyond(model)} (the ranges 'slipwalk stress --robot {model}' "
        "draws from); it may fall"
    )


def untested_keys(scenario: Scenario) -> str:
    """The same keys as a clause to end another line with (``"beyond what g1 is tested to
    walk: gait.double_support = 0.1 s (tested: 0.2 to 0.3 s)"``); "" if none."""
    over = beyond_ranges(scenario)
    return f"{_beyond(scenario.params.robot.model)}: {'; '.join(over)}" if over else ""


def _beyond(model: str) -> str:
    return f"beyond what {model} is tested to walk"


def beyond_ranges(scenario: Scenario) -> list[str]:
    """Each key of a humanoid ``scenario`` that asks more than its robot is tested to walk,
    with its value and tested range (``"gait.double_support = 0.1 s (tested: 0.2 to 0.3
    s)"``); none without a robot (or a robot without ranges).

    Said where what the scenario asks leaves its range on the side that asks more of the
    robot: a sample time not drawn, single or double support outside their ranges, a
    preview shorter than tested, a faster command (forward, backward, sideways, turning; a
    footstep plan sets its own). Slower walks and longer previews are not said, nor the
    step limits: they allow steps, the plan asks them (G1 episode 260 of seed 20261225
    fell at max_step_width 0.3 m, its first step using all of it, and walks at 0.34)."""
    r = RANGES.get(scenario.params.robot.model)
    if r is None:
        return []
    g, c = scenario.params.gait, scenario.command
    over: list[str] = []

    def out(key: str, value: float, unit: str, lo: float | None, hi: float | None) -> None:
        if (lo is not None and value < lo - _EPS) or (hi is not None and value > hi + _EPS):
            tested = (
                f"{lo:g} to {hi:g}" if lo is not None and hi is not None
                else f"at least {lo:g}" if lo is not None else f"at most {hi:g}"
            )  # fmt: skip
            over.append(f"{key} = {value:g}{unit} (tested: {tested}{unit})")

    if not any(abs(g.sample_time - T) < _EPS for T in r.sample_times):
        over.append(
            f"gait.sample_time = {g.sample_time:g} s "
            f"(tested: {' or '.join(f'{T:g}' for T in r.sample_times)} s)"
        )
    out("gait.single_support", g.single_support, " s", *r.single_support)
    out("gait.double_support", g.double_support, " s", *r.double_support)
    steps = g.horizon * g.sample_time / g.step_duration
    if steps < r.horizon_steps[0] - _EPS:
        over.append(
            f"gait.horizon = {g.horizon} samples ({steps:.3g} steps; "
            f"tested: at least {r.horizon_steps[0]:g} steps)"
        )
    if not scenario.footsteps:  # a plan sets its own speed
        asked = [i for i, t in enumerate(c.times) if t < scenario.duration]
        wz = c.wz or (0.0,) * len(c.times)  # filled by CommandSchedule; None only in its type
        for i in asked:
            key = f"command[{i}]"
            out(f"{key}.vx", c.vx[i], " m/s", -r.backward[1], r.forward[1])
            out(f"{key}.vy", c.vy[i], " m/s", -r.sideways[1], r.sideways[1])
            out(f"{key}.wz", wz[i], " rad/s", -r.yaw_rate[1], r.yaw_rate[1])
    return over


__all__ = [
    "RANGES",
    "STEP_LIMITS",
    "TIMING",
    "Ranges",
    "beyond_ranges",
    "untested",
    "untested_keys",
]
