"""What a tune is: the robot, its commands, the friction bins, the trials, the seed, the bounds."""

from __future__ import annotations

import math
import shlex
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from ..errors import ParameterError
from ..params import check_int, check_positive

ROBOTS = ("biped", "talos", "g1")
COMMAND_NAMES = ("forward", "sideways", "turning")
# [m/s, m/s, rad/s] each command, per robot: fast enough that low friction limits it
COMMANDS: dict[str, dict[str, tuple[float, float, float]]] = {
    "biped": {"forward": (1.0, 0.0, 0.0), "sideways": (0.0, 0.15, 0.0), "turning": (0.5, 0.0, 0.5)},
    "talos": {"forward": (0.3, 0.0, 0.0), "sideways": (0.0, 0.1, 0.0), "turning": (0.2, 0.0, 0.3)},
    "g1": {"forward": (0.25, 0.0, 0.0), "sideways": (0.0, 0.08, 0.0), "turning": (0.15, 0.0, 0.3)},
}  # fmt: skip
# the bundled scenario each robot's walks start from (gait, robot, cone, tracking)
BASE = {"biped": "paper-s2", "talos": "talos-s2", "g1": "g1-walk"}
PAPER = (1.0, 100.0, 1.0)  # beta, gamma, delta of the paper's scenario 2
# the bundled scenario whose own weights a tuned table is measured against
BUNDLED = {"biped": "paper-s1-delta-200", "talos": "talos-s2", "g1": "g1-walk"}
MAX_TRIALS = 10_000
MAX_BINS = 50
TRACKING = ("sample", "stride")  # mpc.velocity_tracking, the default first


def _pair(name: str, value: object, lo: float, hi: float) -> tuple[float, float]:
    """``value`` as ``(low, high)`` with ``lo <= low <= high <= hi``, or the error naming it."""
    allowed = f"(low, high) with {lo:g} <= low <= high <= {hi:g}"
    try:
        a, b = (float(v) for v in value)  # type: ignore[attr-defined]
    except (TypeError, ValueError):
        raise ParameterError(name, value, allowed) from None
    if not (math.isfinite(a) and math.isfinite(b) and lo <= a <= b <= hi):
        raise ParameterError(name, value, allowed)
    return a, b


@dataclass(frozen=True)
class TuneParams:
    """A tune of the weights against friction (``slipwalk tune``).

    Attributes:
        robot: ``"biped"`` (the point mass on the LIPM), ``"talos"`` or ``"g1"`` (MuJoCo).
        commands: which of ``forward``, ``sideways``, ``turning`` (`COMMANDS`) each trial walks.
        friction: [-] (low, high) told friction ``mu_av`` the table covers.
        bins: [-] friction bins of equal width, one optuna study each.
        trials: [-] trials per bin (each walks every floor with every command).
        seed: [-] the floors, pushes and the sampler follow from it.
        floors: [-] floors drawn per bin (friction in the bin, maybe an unknown drop below
            what the MPC is told, maybe a push).
        duration: [s] each walk's.
        slip_bound: [m] a trial is feasible only if no walk's total slip exceeds it.
        beta, gamma, delta: (low, high) searched on a log scale; ``low == high`` holds it
            (the cost is scale-free but for its tiny regularisers: beta = 1 fixes the scale).
        misestimate: [-] (low, high) of an unknown drop: the floor is ``(1 - e)`` times
            what the MPC is told, e drawn in it.
        max_push: [m/s] the largest push (a CoM velocity change), drawn up to it.
        velocity_tracking: every walk's ``mpc.velocity_tracking``, ``"sample"`` (the paper's
            and the base scenarios') or ``"stride"`` (the mean over two steps: a sideways
            command is walked, not swayed away).
    """

    robot: str = "biped"
    commands: tuple[str, ...] = COMMAND_NAMES
    friction: tuple[float, float] = (0.15, 0.6)
    bins: int = 5
    trials: int = 40
    seed: int = 2028
    floors: int = 2
    duration: float = 6.0
    slip_bound: float = 2e-3
    beta: tuple[float, float] = (1.0, 1.0)
    gamma: tuple[float, float] = (1.0, 300.0)
    delta: tuple[float, float] = (0.5, 100.0)
    misestimate: tuple[float, float] = (0.05, 0.25)
    max_push: float = 0.15
    velocity_tracking: str = "sample"

    def __post_init__(self) -> None:
        if self.robot not in ROBOTS:
            raise ParameterError("tune.robot", self.robot, f"one of {list(ROBOTS)}")
        c = self.commands
        if (
            not isinstance(c, tuple)
            or not c
            or len(set(c)) != len(c)
            or not all(x in COMMAND_NAMES for x in c)
        ):
            raise ParameterError(
                "tune.commands", c, f"a tuple of distinct names from {list(COMMAND_NAMES)}"
            )
        try:
            f = _pair("tune.friction", self.friction, 0.0, 2.0)
        except ParameterError:
            f = (0.0, 0.0)  # one message for every way the pair is wrong
        if not 0 < f[0] < f[1]:
            allowed = "(low, high) with 0 < low < high <= 2"
            raise ParameterError("tune.friction", self.friction, allowed)
        object.__setattr__(self, "friction", f)
        check_int("tune.bins", self.bins, 1)
        if self.bins > MAX_BINS:
            raise ParameterError("tune.bins", self.bins, f"an integer in [1, {MAX_BINS}]")
        check_int("tune.trials", self.trials, 1)
        if self.trials > MAX_TRIALS:
            raise ParameterError("tune.trials", self.trials, f"an integer in [1, {MAX_TRIALS}]")
        check_int("tune.seed", self.seed, 0)
        check_int("tune.floors", self.floors, 1)
        check_positive("tune.duration", self.duration)
        if not 4.0 <= self.duration <= 60.0:
            raise ParameterError("tune.duration", self.duration, "from 4 to 60 s")
        check_positive("tune.slip_bound", self.slip_bound)
        for name in ("beta", "gamma", "delta"):
            lo, hi = _pair(f"tune.{name}", getattr(self, name), 0.0, 1e6)
            if not lo > 0:
                raise ParameterError(
                    f"tune.{name}", getattr(self, name), "(low, high), low > 0 (a log scale)"
                )
            object.__setattr__(self, name, (lo, hi))
        object.__setattr__(
            self, "misestimate", _pair("tune.misestimate", self.misestimate, 0.0, 0.9)
        )
        m = self.max_push
        if isinstance(m, bool) or not isinstance(m, (int, float)) or not 0 <= m <= 2:
            raise ParameterError("tune.max_push", m, "a CoM velocity change from 0 to 2 m/s")
        if self.velocity_tracking not in TRACKING:
            raise ParameterError(
                "tune.velocity_tracking", self.velocity_tracking, f"one of {list(TRACKING)}"
            )

    @property
    def humanoid(self) -> bool:
        return self.robot != "biped"

    def edges(self) -> np.ndarray:
        """(bins + 1,) [-] the bins' edges."""
        return np.linspace(self.friction[0], self.friction[1], self.bins + 1)

    def head(self) -> dict[str, Any]:
        """What a tune's studies must share to be resumed (all but ``trials``)."""
        d = asdict(self)
        d.pop("trials")
        if self.velocity_tracking == TRACKING[0]:  # the heads of tunes made before it
            d.pop("velocity_tracking")
        return {k: list(v) if isinstance(v, tuple) else v for k, v in d.items()}

    def options(self) -> list[str]:
        """The ``slipwalk tune`` options that rebuild this tune (its defaults left out)."""
        w = ["--robot", self.robot, "--commands", *self.commands]
        w += ["--friction", f"{self.friction[0]:g}", f"{self.friction[1]:g}"]
        w += ["--bins", str(self.bins), "--trials", str(self.trials), "--seed", str(self.seed)]
        d = TuneParams()
        if self.floors != d.floors:
            w += ["--floors", str(self.floors)]
        if self.duration != d.duration:
            w += ["--duration", f"{self.duration:g}"]
        if self.slip_bound != d.slip_bound:
            w += ["--slip-bound", f"{self.slip_bound:g}"]
        if self.velocity_tracking != d.velocity_tracking:
            w += ["--velocity-tracking", self.velocity_tracking]
        return w

    def command(self, tail: str = "") -> str:
        """The command line of this tune, plus ``tail`` (``--out DIR``)."""
        return shlex.join(["slipwalk", "tune", *self.options()]) + (f" {tail}" if tail else "")


__all__ = [
    "BASE",
    "BUNDLED",
    "COMMANDS",
    "COMMAND_NAMES",
    "PAPER",
    "ROBOTS",
    "TRACKING",
    "TuneParams",
]
