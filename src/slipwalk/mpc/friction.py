"""Stage 2 of a tick: the friction under the horizon.

What each horizon sample's ``mu`` is: the time schedule's (what the MPC is told), or, on a
floor of rectangular patches, the lowest friction under the feet the sample stands on, read
at footstep guesses (the previous plan's) and re-read under the plan's own footsteps until
they stand on at least what was assumed ([`Floor`][slipwalk.mpc.friction.Floor]); a
friction estimator's belief corrects what a sole was told.

Friction over the ground: rectangular patches on top of the time schedule.

A point's friction is that of the patch containing it, else the schedule's value at
that time. A foot's friction is the lowest under its sole: the minimum over the patches
its sole overlaps, and the schedule's value unless the sole lies inside one patch.
Patches may not overlap (so this is exact, with no order to remember).

Spatial friction makes each sample's ``mu`` depend on where the footsteps are, which are
decision variables. [`horizon_friction`][slipwalk.mpc.friction.horizon_friction] keeps the QP
linear by evaluating it at footstep guesses (the previous plan's);
[`consistent`][slipwalk.mpc.friction.consistent] tells whether a plan's own footsteps stand on
at least the friction it assumed, so the caller can re-solve.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

from ..errors import ParameterError
from ..params import check_positive, check_real
from .gait import Layout
from .plan import Plan, Violation


@dataclass(frozen=True)
class Patch:
    """An axis-aligned rectangle of ground with friction ``mu``.

    Attributes:
        x: [m] (min, max) extent along x.
        y: [m] (min, max) extent along y.
        mu: [-] available friction ``mu_av`` on it, > 0.
    """

    x: tuple[float, float]  # [m] (min, max)
    y: tuple[float, float]  # [m] (min, max)
    mu: float  # [-] available friction mu_av

    def __post_init__(self) -> None:
        for name in ("x", "y"):
            v = getattr(self, name)
            if len(v) != 2:
                raise ParameterError(f"friction.patch.{name}", list(v), "a [min, max] pair [m]")
            lo, hi = (check_real(f"friction.patch.{name}", c) for c in v)
            if not lo < hi:
                raise ParameterError(
                    f"friction.patch.{name}",
                    list(v),
                    "a [min, max] pair [m] with min < max",
                    f"did you mean [{hi:g}, {lo:g}]?" if hi < lo else "",
                )
            object.__setattr__(self, name, (lo, hi))
        check_positive("friction.patch.mu", self.mu)

    def overlaps(self, lo: np.ndarray, hi: np.ndarray) -> bool:
        """Does the open box ``lo < p < hi`` meet this patch with positive area?"""
        return lo[0] < self.x[1] and hi[0] > self.x[0] and lo[1] < self.y[1] and hi[1] > self.y[0]

    def contains(self, lo: np.ndarray, hi: np.ndarray) -> bool:
        """Does this patch hold the whole box ``lo <= p <= hi`` [m]?"""
        return (
            self.x[0] <= lo[0] and hi[0] <= self.x[1] and self.y[0] <= lo[1] and hi[1] <= self.y[1]
        )


@dataclass(frozen=True)
class Terrain:
    """Friction patches; with none, friction is the time schedule alone."""

    patches: tuple[Patch, ...] = ()

    def __post_init__(self) -> None:
        for i, a in enumerate(self.patches):
            for j in range(i):
                b = self.patches[j]
                if a.overlaps(np.array([b.x[0], b.y[0]]), np.array([b.x[1], b.y[1]])):
                    raise ParameterError(
                        f"friction.patch[{i}]", {"x": list(a.x), "y": list(a.y)},
                        f"a rectangle that does not overlap friction.patch[{j}]",
                    )  # fmt: skip

    def __bool__(self) -> bool:
        return bool(self.patches)

    def under(self, centre: np.ndarray, half: np.ndarray) -> tuple[float, bool]:
        """For a sole of half-size ``half`` (2,) at ``centre`` (2,): the lowest patch
        friction it overlaps (inf if none), and whether one patch contains it whole."""
        lo, hi = centre - half, centre + half
        mu, inside = np.inf, False
        for p in self.patches:
            if p.overlaps(lo, hi):
                mu = min(mu, p.mu)
                inside = inside or p.contains(lo, hi)
        return mu, inside

    def foot(self, centre: np.ndarray, half: np.ndarray, default: float) -> float:
        """Lowest friction under the sole; ``default`` is the schedule's value."""
        return _sole(self.under(centre, half), default)


def _sole(under: tuple[float, bool], default: float) -> float:
    """A sole's friction from [`Terrain.under`][slipwalk.mpc.friction.Terrain.under]: the
    schedule's counts unless one patch holds the whole sole."""
    patch, inside = under
    return patch if inside else min(patch, default)


class FloorBelief(Protocol):
    """What a closed loop believes of the floor beyond what it was told (an estimator,
    [`slipwalk.estimation.FrictionEstimator`][slipwalk.estimation.estimator.FrictionEstimator]): the
    friction to assume for a sole."""

    def value(self, centre: np.ndarray, prior: float) -> float:
        """[-] the friction to assume for a sole at ``centre`` (2,) [m], now, where the
        MPC was told ``prior``."""
        ...

    def uncertain(self) -> bool:
        """Whether the belief is still unsure (``adapt_delta`` plans with its delta)."""
        ...


def horizon_friction(
    terrain: Terrain,
    layout: Layout,
    feet: np.ndarray,
    half: np.ndarray,
    schedule: np.ndarray,
    belief: FloorBelief | None = None,
) -> np.ndarray:
    """(N,) friction for each horizon sample from the feet it stands on.

    feet: (m + 2, 2) [previous, stance, F_1..F_m] positions (guesses for the planned
    ones). schedule: (N,) the time schedule's friction at each sample. A sample of step
    s stands on foot s in single support and on feet s - 1 and s in double support,
    whichever ZMP mode is used (columns s + 1 and s of ``feet``). belief: each foot's
    friction is what it says for the foot's prior (patches and schedule, as told).
    """
    under = [terrain.under(f, half) for f in feet]
    seen: dict[tuple[int, float], float] = {}  # the belief asked once per foot and prior

    def friction(col: int, default: float) -> float:
        prior = _sole(under[col], default)
        if belief is None:
            return prior
        v = seen.get((col, prior))
        if v is None:
            v = seen[(col, prior)] = belief.value(feet[col], prior)
        return v

    out = np.empty(len(schedule))
    for i, (s, ds, default) in enumerate(zip(layout.step, layout.double_support, schedule)):
        out[i] = min(friction(col, default) for col in ((s, s + 1) if ds else (s + 1,)))
    return out


def consistent(used: np.ndarray, actual: np.ndarray, tol: float = 1e-12) -> bool:
    """Is the friction under the plan's own footsteps at least what it assumed?"""
    return bool(np.all(actual >= used - tol))


TERRAIN_ITERATIONS = 5  # re-solves (plus two per patch) until the feet stand on the mu assumed


class Floor:
    """The friction under a walk's horizons on a floor of patches (or with a belief): what a
    tick assumes, and whether its plan's footsteps stand on it.

    terrain: the patches; half: (2,) [m] the half sole; belief: a friction estimator (None:
    the patches and the schedule, as told). Keeps the footstep guesses of the next tick (the
    last plan's footsteps, one fewer after a landing).
    """

    def __init__(self, terrain: Terrain, half: np.ndarray, belief: FloorBelief | None = None,
                 guesses: np.ndarray | None = None) -> None:  # fmt: skip
        self.terrain, self.half, self.belief = terrain, half, belief
        self.guesses = guesses
        self.iterations = TERRAIN_ITERATIONS + 2 * len(terrain.patches)

    def assumed(
        self, layout: Layout, stance: np.ndarray, previous: np.ndarray, schedule: np.ndarray,
        new_step: bool,
    ) -> np.ndarray:  # fmt: skip
        """(N,) the friction a tick assumes: under its known feet and the guesses
        (``new_step``: the first sample of a step, whose guesses move one footstep on)."""
        g = self.guesses
        if g is None:
            g = self.guesses = np.tile(stance, (layout.weights.shape[1] - 2, 1))
        elif new_step:
            g = self.guesses = np.vstack([g[1:], g[-1:]])
        self._known = np.vstack([previous, stance])
        self._layout, self._schedule = layout, schedule
        return horizon_friction(
            self.terrain, layout, np.vstack([self._known, g]), self.half, schedule, self.belief
        )

    def actual(self, footsteps: np.ndarray) -> np.ndarray:
        """(N,) the friction under the planned ``footsteps`` (m, 2) [m] of the tick last
        [`assumed`][slipwalk.mpc.friction.Floor.assumed]."""
        feet = np.vstack([self._known, footsteps])
        return horizon_friction(
            self.terrain, self._layout, feet, self.half, self._schedule, self.belief
        )

    def settle(self, plan: Plan, used: np.ndarray, actual: np.ndarray) -> Plan:
        """The tick's plan once the re-solves are done: its footsteps are the next
        guesses; a plan still on less friction than it assumed is flagged degraded
        (``terrain_friction``)."""
        self.guesses = plan.footsteps.copy()
        if consistent(used, actual):
            return plan
        over = used - actual  # what the last plan assumed above what its feet stand on
        plan.violations += tuple(
            Violation("terrain_friction", int(i), float(e)) for i, e in enumerate(over) if e > 0
        )
        if plan.status != "fallback":
            plan.status = "degraded"
        return plan
