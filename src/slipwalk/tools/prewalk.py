"""What ``slipwalk validate`` says before walking: a scenario asking its robot for what no
controller can give it, one line per finding, each naming the key.

[`checks`][slipwalk.tools.prewalk.checks] plans the scenario on the LIPM alone (the closed loop
of [`simulate`][slipwalk.scenario.closed_loop.simulate], a fraction of a second) and reports:

* every push beyond the robot's capture bound from the state it meets
  ([`push_bound`][slipwalk.tools.prewalk.push_bound]): the bound of
  [`capture.largest_push`][slipwalk.tools.capture.largest_push] with the swing foot's
  landing committed when the push comes in the sample it lands at the end of (the walk
  re-plans at the samples: it sees the push only once that foot is down);
* a plan degraded on the LIPM alone: the robot cannot walk what its own plan cannot;
* on a humanoid, a plan whose own steps use the whole ``gait.max_step_width``: the
  robot's tracking errors (a few mm of DCM at every step) then have no room left (G1
  fell on every such gait of issue 24's grid, and on no other the LIPM walks).
"""

from __future__ import annotations

import dataclasses
import math
import warnings

import numpy as np

from ..errors import SlipwalkWarning
from ..scenario.closed_loop import Run, simulate
from ..scenario.files import Scenario
from . import capture

WIDTH_TOLERANCE = 2e-3  # [m] a step this close to max_step_width uses all of it


def push_bound(run: Run, k: int, axis: int, sign: int) -> tuple[float, bool]:
    """The largest velocity change [m/s] along ``sign`` on ``axis`` that the robot can
    recover from at the start of sample ``k`` of ``run`` (the walk without that push, fixed
    step timing), and whether the swing foot's landing was committed then (the sample's
    plan lands it at the sample's end: the walk re-plans only once it is down)."""
    params = run.scenario.params
    g, T = params.gait, params.gait.sample_time
    c = "xy"[axis]
    com, vel = (0.0, 0.0) if k == 0 else (run[f"com_{c}"][k - 1], run[f"com_v{c}"][k - 1])
    feet = run.footsteps
    j = int(np.searchsorted(feet["t_land"], k * T + 1e-9, side="right")) - 1  # the stance
    previous = float(feet[c][j - 1]) if j > 0 else float(run.initial_previous[axis])
    committed = j + 1 < len(feet["t_land"]) and round(run["t_land"][k] / T) == k + 1
    state = capture.PushState(
        axis, sign, float(com), float(vel), float(feet[c][j]), previous,
        k - round(float(feet["t_land"][j]) / T), 1 if feet["side"][j] == "left" else -1,
        float(feet[c][j + 1]) if committed else None,
    )  # fmt: skip
    return capture.largest_push(state, g, params.robot), committed


def _pushes(scenario: Scenario) -> list[str]:
    """A line for every push beyond the capture bound of the state it meets."""
    out: list[str] = []
    T = scenario.params.gait.sample_time
    mass = scenario.params.robot.mass
    who = scenario.params.robot.model or "the robot"
    if scenario.params.step_timing != "fixed":
        return out  # adapted steps may be shorter and skip the double support: no bound here
    for n, p in enumerate(scenario.pushes):
        k = round(p.t / T)
        if k >= scenario.samples:
            continue
        run = _run(dataclasses.replace(scenario, pushes=scenario.pushes[:n]))
        worst = None
        for axis in (0, 1):
            dv = float(p.dv[axis])
            if dv == 0.0:
                continue
            bound, committed = push_bound(run, k, axis, 1 if dv > 0 else -1)
            share = abs(dv) / bound if bound > 0 else math.inf
            if worst is None or share > worst[0]:
                worst = (share, axis, dv, bound, committed)
        if worst is None or worst[0] <= 1.0:
            continue
        share, axis, dv, bound, committed = worst
        c = "xy"[axis]
        why = " (its swing foot lands where planned at the sample's end)" if committed else ""
        out.append(
            f"push[{n}].impulse_{c} = {dv * mass:.4g} N s at t = {p.t:g} s is beyond {who}'s "
            f"capture bound from the state it meets, {bound * mass:.4g} N s along "
            f"{'+' if dv > 0 else '-'}{c}{why}: no controller with this gait's step timing "
            "and reach recovers from it"
        )
    return out


def _run(scenario: Scenario) -> Run:
    """The LIPM closed loop of ``scenario``, its late-change warnings silenced (the
    scenario's own loading has said them)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SlipwalkWarning)
        return simulate(scenario)


def _plan(scenario: Scenario, humanoid: bool) -> list[str]:
    """Humanoid, known floor: a line if the plan alone is degraded, or if its own steps,
    pushes aside, use the whole step width."""
    if not humanoid or scenario.estimation.mode != "off":
        return []  # the point-mass replay walks its plan as it is; an estimate is no plan
    run = _run(scenario)
    g = scenario.params.gait
    if run.degraded:
        t, violations = run.degraded[0]
        v = max(violations, key=lambda v: v.amount)
        amount = (
            f"{v.amount:.3g} m/s²"
            if v.constraint.startswith("friction")
            else f"{1e3 * v.amount:.3g} mm"
        )
        pushed = [n for n, p in enumerate(scenario.pushes) if p.t <= t + 1e-9]
        after = f", after push[{pushed[-1]}]" if pushed else ""
        return [
            f"the plan alone (the MPC on the LIPM, no robot) is degraded at "
            f"{len(run.degraded)} of {run.n} samples from t = {t:.1f} s{after} ({v.constraint} "
            f"by {amount}): the robot cannot walk what its plan cannot (gait single_support "
            f"{g.single_support:g} s, double_support {g.double_support:g} s, step width "
            f"{g.min_step_width:g} to {g.max_step_width:g} m)"
        ]
    fs = (_run(dataclasses.replace(scenario, pushes=())) if scenario.pushes else run).footsteps
    for j in range(1, len(fs["x"])):
        yaw = float(fs["yaw"][j - 1])
        dx, dy = fs["x"][j] - fs["x"][j - 1], fs["y"][j] - fs["y"][j - 1]
        across = abs(-math.sin(yaw) * dx + math.cos(yaw) * dy)
        if across >= g.max_step_width - WIDTH_TOLERANCE:
            return [
                f"gait.max_step_width = {g.max_step_width:g} m: the plan's own step "
                f"{fs['index'][j]} (landing at {fs['t_land'][j]:.1f} s) is {across:.3f} m wide, "
                "no margin left for the robot's tracking errors; a larger max_step_width or a "
                "longer double_support leaves some"
            ]
    return []


def checks(scenario: Scenario) -> list[str]:
    """One line per thing ``scenario`` asks of its robot that no controller can give it
    (empty: nothing to say); the plan's own robot numbers (``[robot]``) are used."""
    return _pushes(scenario) + _plan(scenario, bool(scenario.params.robot.model))


__all__ = ["WIDTH_TOLERANCE", "checks", "push_bound"]
