"""Piecewise-constant schedules over time: the friction of the ground and the command."""

from __future__ import annotations

import bisect
from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError
from ..params import check_positive, check_real

_TIE = 1e-9  # [s] a time this close to a change point is on it


def _sequence(name: str, value: object, what: str) -> tuple:
    if isinstance(value, (str, bytes)) or not hasattr(value, "__iter__"):
        raise ParameterError(name, value, f"a sequence of {what}")
    return tuple(value)


def _check_times(name: str, times: tuple) -> tuple[float, ...]:
    """``times`` as floats, or a ParameterError on the first bad one."""
    times = _sequence(name, times, "times [s]")
    if not times:
        raise ParameterError(name, list(times), "at least one entry")
    times = tuple(check_real(f"{name}[{i}].t", t) for i, t in enumerate(times))
    if abs(times[0]) > _TIE:
        raise ParameterError(f"{name}[0].t", times[0], "0.0: a schedule starts at t = 0")
    for i in range(1, len(times)):
        if times[i] <= times[i - 1]:
            raise ParameterError(
                f"{name}[{i}].t", times[i], f"a time > {times[i - 1]} (times must increase)"
            )
    return times


@dataclass(frozen=True)
class FrictionSchedule:
    """Available friction ``mu_av`` [-], constant from each ``times[i]`` [s] to the next.

    At a change point the lower of the two values holds (paper-claims.md, scenario 2).

    Attributes:
        times: [s] change points, increasing, the first 0.
        mu: [-] ``mu_av`` from each time on, one per time, > 0.
    """

    times: tuple[float, ...] = (0.0,)
    mu: tuple[float, ...] = (0.7,)

    def __post_init__(self) -> None:
        name = "friction.schedule"
        object.__setattr__(self, "times", _check_times(name, self.times))
        mu = _sequence(f"{name}.mu", self.mu, "frictions mu_av")
        if len(mu) != len(self.times):
            raise ParameterError(f"{name}.mu", mu, f"one mu per time ({len(self.times)})")
        mu = tuple(check_positive(f"{name}[{i}].mu", m) for i, m in enumerate(mu))
        object.__setattr__(self, "mu", mu)

    @classmethod
    def constant(cls, mu: float) -> FrictionSchedule:
        """``mu`` [-] from t = 0 on."""
        return cls((0.0,), (mu,))

    def at(self, t: float) -> float:
        """``mu_av`` at time ``t`` [s]."""
        i = bisect.bisect_right(self.times, t + _TIE) - 1
        i = max(i, 0)
        if i > 0 and abs(t - self.times[i]) <= _TIE:
            return min(self.mu[i - 1], self.mu[i])
        return self.mu[i]

    def sampled(self, times: np.ndarray) -> np.ndarray:
        """``mu_av`` at each of ``times`` [s], same shape."""
        return np.array([self.at(float(t)) for t in np.ravel(times)]).reshape(np.shape(times))


@dataclass(frozen=True)
class CommandSchedule:
    """Commanded velocity from each ``times[i]`` [s] on, in the robot's heading frame
    (as a joystick or ROS ``cmd_vel``).

    Attributes:
        times: [s] change points, increasing, the first 0.
        vx: [m/s] forward velocity from each time on.
        vy: [m/s] velocity to the left from each time on.
        wz: [rad/s] yaw rate (counter-clockwise) from each time on; None: zero throughout.
    """

    times: tuple[float, ...] = (0.0,)
    vx: tuple[float, ...] = (0.0,)
    vy: tuple[float, ...] = (0.0,)
    wz: tuple[float, ...] | None = None  # [rad/s]; None: zero at every time

    def __post_init__(self) -> None:
        object.__setattr__(self, "times", _check_times("command", self.times))
        if self.wz is None:
            object.__setattr__(self, "wz", (0.0,) * len(self.times))
        for name in ("vx", "vy", "wz"):
            what = "yaw rates [rad/s]" if name == "wz" else "velocities [m/s]"
            values = _sequence(f"command.{name}", getattr(self, name), what)
            if len(values) != len(self.times):
                raise ParameterError(
                    f"command.{name}", values, f"one value per command time ({len(self.times)})"
                )
            values = tuple(check_real(f"command[{i}].{name}", v) for i, v in enumerate(values))
            object.__setattr__(self, name, values)

    def at(self, t: float) -> tuple[float, float]:
        """``(vx, vy)`` [m/s] at time ``t`` [s] (the new value holds from its time on)."""
        i = max(bisect.bisect_right(self.times, t + _TIE) - 1, 0)
        return self.vx[i], self.vy[i]

    def full(self, t: float) -> tuple[float, float, float]:
        """``(vx, vy, wz)`` [m/s, m/s, rad/s] at time ``t`` [s]."""
        i = max(bisect.bisect_right(self.times, t + _TIE) - 1, 0)
        return self.vx[i], self.vy[i], self.wz[i]  # type: ignore[index]

    @property
    def turns(self) -> bool:
        """Whether some command has a non-zero yaw rate."""
        return any(w != 0.0 for w in self.wz)  # type: ignore[union-attr]
