"""Step timeline: which support each horizon sample has.

Feet are numbered relative to the current step: ``-1`` the previous stance foot,
``0`` the current stance foot (both known), ``1..m`` the planned footsteps (decision
variables). A step is ``ds`` double-support samples then ``ss`` single-support
samples; sample ``q`` of the timeline (0 = the current step's first) belongs to step
``q // S``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import IntEnum
from functools import lru_cache

import numpy as np

from ..errors import ParameterError
from ..params import GaitParams, check_real


class Side(IntEnum):
    """Side of a foot; the value is the sign of its lateral offset."""

    LEFT = 1
    RIGHT = -1

    @property
    def other(self) -> Side:
        """The opposite side."""
        return _OTHER[self]

    @property
    def label(self) -> str:
        """``"left"`` or ``"right"``."""
        return self.name.lower()


_OTHER = {Side.LEFT: Side.RIGHT, Side.RIGHT: Side.LEFT}


@dataclass(frozen=True)
class SupportState:
    """Where the feet are and how far into the current step the robot is.

    stance, previous: (2,) [m] centres of the current and the previous stance foot.
    side: side of the current stance foot. phase: [samples] into the current step,
    ``0 <= phase < step_samples``; ``phase < ds_samples`` is double support.
    stance_yaw, previous_yaw: [rad] the feet's yaws (counter-clockwise from the world x
    axis, not wrapped); both 0 for the paper's axis-aligned feet.
    """

    stance: tuple[float, float]
    previous: tuple[float, float]
    side: Side
    phase: int = 0
    stance_yaw: float = 0.0
    previous_yaw: float = 0.0

    def __post_init__(self) -> None:
        for name in ("stance", "previous"):
            v = getattr(self, name)
            if isinstance(v, (str, bytes)) or not hasattr(v, "__len__") or len(v) != 2:
                raise ParameterError(f"support.{name}", v, "an (x, y) pair [m]")
            for k, c in zip("xy", v):
                check_real(f"support.{name}.{k}", c)
            object.__setattr__(self, name, (float(v[0]), float(v[1])))
        if not isinstance(self.side, Side):
            if self.side in (1, -1):
                object.__setattr__(self, "side", Side(self.side))
            else:
                raise ParameterError("support.side", self.side, "Side.LEFT or Side.RIGHT")
        if isinstance(self.phase, bool) or not isinstance(self.phase, int) or self.phase < 0:
            raise ParameterError("support.phase", self.phase, "an integer >= 0 [samples]")
        for name in ("stance_yaw", "previous_yaw"):
            object.__setattr__(self, name, check_real(f"support.{name}", getattr(self, name)))

    @classmethod
    def _trusted(
        cls,
        stance: tuple[float, float],
        previous: tuple[float, float],
        side: Side,
        phase: int,
        stance_yaw: float = 0.0,
        previous_yaw: float = 0.0,
    ) -> SupportState:
        """A SupportState from values already known to be valid (no checks: hot path)."""
        s = object.__new__(cls)
        s.__dict__.update(
            stance=stance, previous=previous, side=side, phase=phase,
            stance_yaw=stance_yaw, previous_yaw=previous_yaw,
        )  # fmt: skip
        return s

    @property
    def turned(self) -> bool:
        """Whether a foot has a yaw (the oriented MPC then plans the tick)."""
        return self.stance_yaw != 0.0 or self.previous_yaw != 0.0

    def check_phase(self, gait: GaitParams) -> None:
        """Raise unless ``phase`` lies inside a step of ``gait``."""
        if self.phase >= gait.step_samples:
            raise ParameterError(
                "support.phase", self.phase, f"an integer in [0, {gait.step_samples - 1}]"
            )

    def is_double_support(self, gait: GaitParams) -> bool:
        """Whether the current sample is a double-support one."""
        return self.phase < gait.ds_samples

    def advanced(self, gait: GaitParams, landing: tuple[float, ...]) -> SupportState:
        """Support one sample later; ``landing`` (x, y) [m] or (x, y, yaw) [m, m, rad]
        ([`Plan.landing`][slipwalk.mpc.plan.Plan.landing]), where the swing foot lands, is used (and
        checked) only when the step ends; without a yaw the foot lands with yaw 0."""
        if self.phase + 1 < gait.step_samples:
            return SupportState._trusted(
                self.stance, self.previous, self.side, self.phase + 1,
                self.stance_yaw, self.previous_yaw,
            )  # fmt: skip
        if type(landing) is tuple and len(landing) == 3:
            yaw = landing[2]
            if type(yaw) not in _FLOATS or not math.isfinite(yaw):
                yaw = check_real("support.stance_yaw", yaw)
            return SupportState._trusted(
                _landing(landing[:2]), self.stance, self.side.other, 0, float(yaw), self.stance_yaw
            )
        return SupportState._trusted(
            _landing(landing), self.stance, self.side.other, 0, 0.0, self.stance_yaw
        )


_FLOATS = (float, np.float64)


def _landing(v: object) -> tuple[float, float]:
    """``v`` as a validated (x, y) pair [m]; errors as the constructor's (``support.stance``)."""
    if type(v) is tuple and len(v) == 2:
        x, y = v
        if type(x) in _FLOATS and type(y) in _FLOATS and math.isfinite(x) and math.isfinite(y):
            return (float(x), float(y))
    return SupportState(v, (0.0, 0.0), Side.LEFT).stance  # type: ignore[arg-type]


@dataclass(frozen=True)
class Layout:
    """Support of each of the N horizon samples, for one phase.

    weights: (N, m + 2) support centre of each sample as a combination of the feet
      ``[previous, stance, F_1 .. F_m]``; rows sum to 1.
    double_support: (N,) bool. step: (N,) step index of each sample (0 = current).
    """

    weights: np.ndarray
    double_support: np.ndarray
    step: np.ndarray

    @property
    def known(self) -> np.ndarray:
        """(N, 2) weights on the previous and the stance foot."""
        return self.weights[:, :2]

    @property
    def planned(self) -> np.ndarray:
        """(N, m) weights on the planned footsteps (Herdt's U)."""
        return self.weights[:, 2:]


@lru_cache(maxsize=1024)
def layout(
    gait: GaitParams,
    phase: int,
    remaining: int | None = None,
    next_double: int | None = None,
    next_single: int | None = None,
) -> Layout:
    """The support layout of the horizon that starts ``phase`` samples into a step.

    ``remaining`` [samples]: how many horizon samples (the first included) the current
    step still has; None: ``S - phase``, the fixed timing. An adapted step (step timing,
    [`timing`][slipwalk.mpc.timing]) ends earlier or later; its own samples are double support while
    ``phase + i < ds``. ``next_double``, ``next_single`` [samples]: the double and single
    support of the step after it (None: the gait's); every later step is nominal.
    """
    N, m, S, ds = gait.horizon, gait.footsteps, gait.step_samples, gait.ds_samples
    # one sample past the horizon: whether each double-support sample is its support's last
    if remaining is None:
        q = phase + np.arange(N + 1)
        step = q // S
        is_ds = (q % S) < ds
    else:  # samples counted from the end of the current step, then of the next one
        i = np.arange(N + 1)
        after = i - remaining
        nds = ds if next_double is None else next_double
        nxt = nds + (gait.ss_samples if next_single is None else next_single)
        later = np.maximum(after - nxt, 0)
        step = np.where(after < 0, 0, np.where(after < nxt, 1, 2 + later // S))
        is_ds = np.where(
            after < 0, phase + i < ds, np.where(after < nxt, after < nds, later % S < ds)
        )
        # shortened steps may reach beyond the m planned footsteps: the last one then
        # stays the support to the horizon's end (its step lasts longer)
        is_ds &= step <= m
        step = np.minimum(step, m)
    last = is_ds[:N] & ~is_ds[1:]
    step, is_ds = step[:N], is_ds[:N]
    W = np.zeros((N, m + 2))
    col = step + 1  # column of the foot of that step: step 0 -> stance (column 1)
    rows = np.arange(N)
    if gait.double_support_zmp == "previous-foot":
        W[rows, np.where(is_ds, col - 1, col)] = 1.0
    elif gait.double_support_zmp == "transfer":
        # the last double-support row bounds the ZMP at the lift-off instant: in the foot
        # that stays, so that the weight moves while both feet are down
        W[rows, np.where(is_ds & ~last, col - 1, col)] = 1.0
    else:
        W[rows, col] = np.where(is_ds, 0.5, 1.0)
        W[rows[is_ds], col[is_ds] - 1] += 0.5
    for a in (W, is_ds, step):
        a.setflags(write=False)
    return Layout(W, is_ds, step)


def initial_support(
    gait: GaitParams, x: float = 0.0, y: float = 0.0, yaw: float = 0.0
) -> SupportState:
    """The start of every run: right foot just became stance, left is the previous one,
    ``min_step_width`` apart across the heading ``yaw`` [rad] around ``(x, y)`` [m]."""
    if not isinstance(gait, GaitParams):
        raise ParameterError("gait", gait, "a GaitParams (scenario.params.gait)")
    x, y, yaw = check_real("x", x), check_real("y", y), check_real("yaw", yaw)
    half = gait.min_step_width / 2
    if yaw == 0.0:
        return SupportState((x, y - half), (x, y + half), Side.RIGHT, 0)
    c, s = math.cos(yaw), math.sin(yaw)
    return SupportState(
        (x + s * half, y - c * half), (x - s * half, y + c * half), Side.RIGHT, 0, yaw, yaw
    )
