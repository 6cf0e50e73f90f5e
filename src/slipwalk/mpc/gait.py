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
    """

    stance: tuple[float, float]
    previous: tuple[float, float]
    side: Side
    phase: int = 0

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

    @classmethod
    def _trusted(
        cls, stance: tuple[float, float], previous: tuple[float, float], side: Side, phase: int
    ) -> SupportState:
        """A SupportState from values already known to be valid (no checks: hot path)."""
        s = object.__new__(cls)
        s.__dict__.update(stance=stance, previous=previous, side=side, phase=phase)
        return s

    def check_phase(self, gait: GaitParams) -> None:
        """Raise unless ``phase`` lies inside a step of ``gait``."""
        if self.phase >= gait.step_samples:
            raise ParameterError(
                "support.phase", self.phase, f"an integer in [0, {gait.step_samples - 1}]"
            )

    def is_double_support(self, gait: GaitParams) -> bool:
        """Whether the current sample is a double-support one."""
        return self.phase < gait.ds_samples

    def advanced(self, gait: GaitParams, landing: tuple[float, float]) -> SupportState:
        """Support one sample later; ``landing`` (x, y) [m], where the swing foot lands,
        is used (and checked) only when the step ends."""
        if self.phase + 1 < gait.step_samples:
            return SupportState._trusted(self.stance, self.previous, self.side, self.phase + 1)
        return SupportState._trusted(_landing(landing), self.stance, self.side.other, 0)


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


@lru_cache(maxsize=256)
def layout(gait: GaitParams, phase: int) -> Layout:
    """The support layout of the horizon that starts ``phase`` samples into a step."""
    N, m, S, ds = gait.horizon, gait.footsteps, gait.step_samples, gait.ds_samples
    q = phase + np.arange(N)
    step = q // S
    is_ds = (q % S) < ds
    W = np.zeros((N, m + 2))
    col = step + 1  # column of the foot of that step: step 0 -> stance (column 1)
    rows = np.arange(N)
    if gait.double_support_zmp == "previous-foot":
        W[rows, np.where(is_ds, col - 1, col)] = 1.0
    else:
        W[rows, col] = np.where(is_ds, 0.5, 1.0)
        W[rows[is_ds], col[is_ds] - 1] += 0.5
    for a in (W, is_ds, step):
        a.setflags(write=False)
    return Layout(W, is_ds, step)


def initial_support(gait: GaitParams) -> SupportState:
    """The start of every run: right foot just became stance, left is the previous one."""
    half = gait.min_step_width / 2
    return SupportState(stance=(0.0, -half), previous=(0.0, half), side=Side.RIGHT, phase=0)
