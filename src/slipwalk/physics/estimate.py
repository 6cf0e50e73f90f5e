"""The friction estimator in a simulated robot's loop (``[friction] estimate = "online"``).

One [`OnlineEstimate`][slipwalk.physics.estimate.OnlineEstimate] per walk, kept by the
[`Pattern`][slipwalk.physics.loop.Pattern]: the robot's loop hands it every control tick the
soles' readings ([`OnlineEstimate.observe`][slipwalk.physics.estimate.OnlineEstimate.observe]:
measured force, velocity and position, whether the sole is meant to stand), the MPC reads the
estimator through its [`Walker`][slipwalk.scenario.closed_loop.Walker] (the horizon friction
under the planned footsteps), and the controller's friction cones read
[`OnlineEstimate.cone`][slipwalk.physics.estimate.OnlineEstimate.cone]. It logs what it
believed at every tick, for ``replay.csv``
([`OnlineEstimate.columns`][slipwalk.physics.estimate.OnlineEstimate.columns]) and
``validation.json`` ([`summary`][slipwalk.physics.estimate.summary]).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from ..estimation import FrictionEstimator, Slip, SoleReading
from ..scenario.closed_loop import Run
from ..scenario.files import Scenario

FEET = ("right", "left")
# the simulator's truth of a slip, for the reports: a loaded sole moving faster than this
# [m/s] over a stretch longer than this [m] (a touch-down settles by about 0.04 mm)
TRUE_SLIP_SPEED = 1e-3
TRUE_SLIP_DISTANCE = 1e-4


class OnlineEstimate:
    """The estimator of one walk and its per-tick log.

    Args:
        scenario: what is walked (its ``estimation`` settings, its prior: the friction
            schedule and the patches the MPC is told).
        n: control ticks of the walk.
        mass: [kg] the simulated robot's mass.

    Attributes:
        estimator: the [`FrictionEstimator`][slipwalk.estimation.estimator.FrictionEstimator].
        lower, upper: side -> (n,) [-] the bounds under that sole at each tick (NaN
            before its first reading).
        value: side -> (n,) [-] what the cones assumed under that sole at each tick.
    """

    def __init__(self, scenario: Scenario, n: int, mass: float) -> None:
        robot = scenario.params.robot
        self.scenario = scenario
        self.half = robot.half_foot
        self.estimator = FrictionEstimator(scenario.estimation.params, self.half, mass)
        self.lower = {s: np.full(n, np.nan) for s in FEET}
        self.upper = {s: np.full(n, np.nan) for s in FEET}
        self.value = {s: np.full(n, np.nan) for s in FEET}

    def prior(self, centre: np.ndarray, t: float) -> float:
        """[-] what the MPC was told of the floor under a sole at ``centre`` at ``t``."""
        return self.scenario.told(centre, self.half, t)

    def cone(self, centre: np.ndarray, t: float) -> float:
        """[-] the friction the controller's cone assumes for a sole at ``centre`` (2,)
        [m] at ``t`` [s]: the estimator's value over the prior there."""
        return self.estimator.value(centre, self.prior(centre, t), t)

    def observe(self, i: int, t: float, soles: Mapping[str, SoleReading]) -> list[Slip]:
        """Tick ``i`` at ``t`` [s]: every sole's reading (keys ``"right"``, ``"left"``);
        the slips detected now."""
        slips = self.estimator.observe(t, soles)
        for side, s in soles.items():
            self.lower[side][i], self.upper[side][i] = self.estimator.bounds(s.position)
            self.value[side][i] = self.cone(s.position, t)
        return slips

    def columns(self, run: Run, t: np.ndarray, side: np.ndarray) -> dict[str, np.ndarray]:
        """``replay.csv``'s estimate columns at the ticks ``t`` (n,) [s], ``side`` (n,) the
        stance side of each tick: ``mu_estimate`` the friction the MPC used for the
        current sample (its first horizon sample, the stance foot's), ``mu_lower`` and
        ``mu_upper`` the estimator's bounds under the stance sole (upper inf: nothing
        slid there), ``slip_detected`` 1 at the ticks a slip was detected."""
        T = run.scenario.params.gait.sample_time
        k = np.minimum(np.floor(t / T + 1e-9).astype(int), run.n - 1)
        n = len(t)
        right = side == "right"
        out = {
            "mu_estimate": np.asarray(run["mu_av"], dtype=float)[k],
            "mu_lower": np.where(right, self.lower["right"][:n], self.lower["left"][:n]),
            "mu_upper": np.where(right, self.upper["right"][:n], self.upper["left"][:n]),
        }
        detected = np.zeros(n, dtype=int)
        for slip in self.estimator.slips:
            j = int(np.searchsorted(t, slip.t - 1e-9))
            if j < n:
                detected[j] = 1
        out["slip_detected"] = detected
        return out


def _strides(t: np.ndarray, slid: dict[str, np.ndarray], windows):
    """Per contact window ``(index, side, t_on, t_off)``: its side, the ticks inside it
    (k,) and the distance [m] the sole slid into each tick after the first (k - 1,), of
    ``slid``: side -> (n - 1,) [m] into each tick (a replay's ``slid``)."""
    eps = 1e-9
    for _, side, t_on, t_off in windows:
        inside = np.flatnonzero((t >= t_on - eps) & (t <= t_off + eps))
        if len(inside) >= 2:
            yield side, inside, slid[side][inside[1:] - 1]


def tick_slip(t: np.ndarray, slid: dict[str, np.ndarray], windows) -> np.ndarray:
    """(n,) [m] how far the stance soles slid during each tick (``slid``, side -> (n - 1,)
    [m], inside their contact windows ``(index, side, t_on, t_off)``, as ``steps.csv``
    counts slip), tick ``i`` covering ``(t[i-1], t[i]]``."""
    out = np.zeros(len(t))
    for _, inside, d in _strides(t, slid, windows):
        out[inside[1:]] += d
    return out


def first_true_slip(
    t: np.ndarray, slid: dict[str, np.ndarray], force: dict[str, np.ndarray], windows,
    min_force: float,
) -> float:  # fmt: skip
    """[s] when the first slip began, as the simulator knows it (the estimator does not):
    the start of the first stretch of ticks in which a sole inside its contact window,
    loaded with at least ``min_force`` [N], moves faster than `TRUE_SLIP_SPEED`
    and travels more than `TRUE_SLIP_DISTANCE` in all (a touch-down settles by
    less); NaN if none."""
    first = math.inf
    for side, inside, d in _strides(t, slid, windows):
        moving = (d / np.diff(t[inside]) > TRUE_SLIP_SPEED) & (
            force[side][inside[1:], 2] >= min_force
        )
        start, travel = -1, 0.0
        for j in range(len(d)):
            if not moving[j]:
                start, travel = -1, 0.0
                continue
            if start < 0:
                start = j
            travel += d[j]
            if travel > TRUE_SLIP_DISTANCE:
                first = min(first, float(t[inside[start + 1]]))
                break
    return first if math.isfinite(first) else math.nan


def regions(estimate: OnlineEstimate) -> list[dict[str, Any]]:
    """The final estimate per region of the real floor: each patch of it (told or not),
    and each piece of the ground's schedule elsewhere (a cell counts for the piece in
    force at its last reading). Per region: its ``mu``, the cells walked, how many slid,
    ``lower`` (the largest ratio that held: mu is at least this), ``upper`` (the least
    that slid: mu is at most this; None if none slid) and ``estimate`` (the median of its
    cells' estimates, each cell's least ratio that counts; None if none slid). A hold
    counts for a piece of the schedule only in a cell first read within it (older ones are
    of the floor before), a ratio that slid only at or above ``lower``: a region is one
    floor, whose ``mu`` is at least what held on it (a sole's force stays inside its cone),
    so a ratio that slid below that was not read at its friction. It slid under a sole that
    stood across the region's border (the map writes it into every cell that may be the
    icier one), or it is a touch-down's impact reading: the sole still moving as its
    normal force spikes, the tangential force behind."""
    s = estimate.scenario
    table = estimate.estimator.map.table()
    ground = s.real_ground
    patches = [("friction.patch", i, p) for i, p in enumerate(s.terrain.patches)]
    patches += [("friction.ground_patch", i, p) for i, p in enumerate(s.ground_patches)]
    owner = np.full(len(table), -1)
    names: list[tuple[str, float, float]] = []  # (region, mu, since [s])
    for key, i, p in patches:
        inside = (
            (table.x >= p.x[0]) & (table.x <= p.x[1]) & (table.y >= p.y[0]) & (table.y <= p.y[1])
        )
        owner[inside & (owner < 0)] = len(names)
        names.append((f"{key}[{i}]", p.mu, -math.inf))
    times = np.asarray(ground.times, dtype=float)
    piece = np.searchsorted(times, table.t_last + 1e-9, side="right") - 1
    for j, (t0, mu) in enumerate(zip(ground.times, ground.mu, strict=True)):
        owner[(owner < 0) & (piece == j)] = len(names)
        end = ground.times[j + 1] if j + 1 < len(ground.times) else None
        span = f"from {t0:g} s" + (f" to {end:g} s" if end is not None else "")
        names.append((f"ground {span}", mu, t0))
    out = []
    for r, (name, mu, since) in enumerate(names):
        m = owner == r
        if not m.any():
            continue
        fresh = m & (table.t_first >= since - 1e-9)  # a hold from before the floor changed
        lower = float(np.max(table.lower[fresh])) if fresh.any() else 0.0
        # one floor, mu >= lower: a ratio that slid below it was not read at mu (a sole
        # across the region's border, or a touch-down's impact tick): it bounds nothing
        least = np.array([next((x for x in row if x >= lower), math.inf) for row in table.slips])
        slid = m & np.isfinite(least)
        out.append(
            {
                "region": name,
                "mu": float(mu),
                "cells": int(m.sum()),
                "slid_cells": int(slid.sum()),
                "lower": lower,
                "upper": float(np.min(least[slid])) if slid.any() else None,
                "estimate": float(np.median(least[slid])) if slid.any() else None,
            }
        )
    return out


def summary(estimate: OnlineEstimate, rep: Any, windows) -> dict[str, Any]:
    """``validation.json``'s ``estimation``: when the first slip happened and when it was
    detected [s], the delay, the slip before and after the detection [m], the slips
    detected (and how many crept below the speed of a slide), the last ``mu_estimate``
    and the final estimate per floor region
    ([`regions`][slipwalk.physics.estimate.regions]). The slip before and after add up to
    the walk's total slip (``rep.slip_per_tick()``, counted as its steps count it)."""
    slips = estimate.estimator.slips
    t = rep.t
    slid = {s: rep.slid(s) for s in rep.feet}
    first = first_true_slip(t, slid, rep.force, windows, estimate.estimator.min_force)
    detected = slips[0].t if slips else math.nan
    per_tick = rep.slip_per_tick()  # as the walk's total slip counts it: they add up
    before = float(per_tick[t <= detected + 1e-9].sum()) if slips else float(per_tick.sum())
    cols = rep.sample_columns()
    return {
        "first_slip": first,
        "detected": detected,
        "detection_delay": detected - first,
        "slip_before_detection": before,
        "slip_after_detection": float(per_tick.sum()) - before,
        "slips_detected": len(slips),
        "creeps_detected": sum(s.kind == "creep" for s in slips),
        "final_mu_estimate": float(cols["mu_estimate"][-1]),
        "regions": regions(estimate),
    }


__all__ = ["OnlineEstimate", "first_true_slip", "regions", "summary", "tick_slip"]
