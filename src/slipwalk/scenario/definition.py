"""A closed-loop run as data: parameters, schedules, terrain, pushes, duration."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from functools import cached_property
from typing import Any

import numpy as np

from ..errors import ParameterError, ScenarioError
from ..estimation import Estimation, EstimatorParams
from ..mpc.footplan import check_plan
from ..mpc.friction import Patch, Terrain
from ..params import MPCParams, check_nonnegative, check_positive, check_real, samples_of
from .schedule import CommandSchedule, FrictionSchedule
from .weights import WeightTable


@dataclass(frozen=True)
class Push:
    """A velocity change of the CoM applied at the start of the sample at ``t``.

    Attributes:
        t: [s] when, on the sample grid.
        dv: [m/s] (dvx, dvy), the CoM velocity change (an impulse [N s] over the mass).
    """

    t: float  # [s]
    dv: tuple[float, float]  # [m/s]

    def __post_init__(self) -> None:
        object.__setattr__(self, "t", check_nonnegative("push.t", self.t))
        dv = self.dv
        if isinstance(dv, (str, bytes)) or not hasattr(dv, "__len__") or len(dv) != 2:
            raise ParameterError("push.dv", dv, "a (dvx, dvy) pair [m/s]")
        dv = (check_real("push.dvx", dv[0]), check_real("push.dvy", dv[1]))
        object.__setattr__(self, "dv", dv)


@dataclass(frozen=True)
class Start:
    """Where the robot stands at t = 0, at rest: CoM at ``(x, y)``, feet at
    ``+-min_step_width/2`` across the heading ``yaw``, both facing it."""

    x: float = 0.0  # [m]
    y: float = 0.0  # [m]
    yaw: float = 0.0  # [rad] counter-clockwise from the world x axis

    def __post_init__(self) -> None:
        for name in ("x", "y", "yaw"):
            object.__setattr__(self, name, check_real(f"start.{name}", getattr(self, name)))

    def feet(self, half_width: float) -> tuple[tuple[float, float], tuple[float, float]]:
        """(right, left) foot centres [m] for feet ``half_width`` [m] off the CoM."""
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        right = (self.x + s * half_width, self.y - c * half_width)
        left = (self.x - s * half_width, self.y + c * half_width)
        return right, left


@dataclass(frozen=True)
class Footstep:
    """One footstep of a plan, in the world frame."""

    x: float  # [m] sole centre
    y: float  # [m]
    yaw: float  # [rad]

    def __post_init__(self) -> None:
        for name in ("x", "y", "yaw"):
            object.__setattr__(self, name, check_real(f"footstep.{name}", getattr(self, name)))


@dataclass(frozen=True)
class Scenario:
    """A closed-loop run: parameters, schedules, duration.

    Every time is on the sample grid of ``params.gait.sample_time``.

    Attributes:
        name: shown in outputs and figures.
        duration: [s] length of the run.
        params: the MPC's parameters (robot, gait, weights, cone, options).
        friction: ``mu_av`` over time, what the MPC is told.
        command: the commanded velocity over time.
        ground: the real floor over time, when it differs from ``friction`` (an unknown
            friction drop); None: the floor is what the MPC is told.
        terrain: friction patches on the floor (empty: friction by time only).
        pushes: disturbances, at most one per sample, inside the run.
        description: one line, shown by ``slipwalk scenarios``.
        start: where the robot stands at t = 0 (CoM, heading).
        footsteps: a footstep plan, the steps after the initial stance (right) foot,
            sides alternating from the left; with a plan the command is not used (the
            plan sets the velocity reference) and must be zero.
        ground_patches: friction patches of the real floor the MPC is not told about
            (``[[friction.ground_patch]]``, the floor-fixed version of ``ground``); they
            may not overlap each other or ``terrain``'s.
        estimation: whether the friction is estimated on line from the contacts
            (``[friction] estimate``, ``adapt_delta``, ``[estimator]``).
        weight_table: friction -> weights (``[weights] table``): each sample is planned with
            the weights of the lowest friction told under its horizon
            ([`slipwalk.scenario.weights`][slipwalk.scenario.weights]); ``params.weights``
            are those of the first sample. None: ``params.weights`` throughout.
    """

    name: str
    duration: float  # [s]
    params: MPCParams = field(default_factory=MPCParams)
    friction: FrictionSchedule = field(default_factory=FrictionSchedule)
    command: CommandSchedule = field(default_factory=CommandSchedule)
    ground: FrictionSchedule | None = None
    terrain: Terrain = field(default_factory=Terrain)
    pushes: tuple[Push, ...] = ()
    description: str = ""
    start: Start = field(default_factory=Start)
    footsteps: tuple[Footstep, ...] = ()
    ground_patches: tuple[Patch, ...] = ()
    estimation: Estimation = field(default_factory=Estimation)
    weight_table: WeightTable | None = None

    def __post_init__(self) -> None:
        for name, cls in (
            ("params", MPCParams),
            ("friction", FrictionSchedule),
            ("command", CommandSchedule),
        ):
            if not isinstance(getattr(self, name), cls):
                raise ScenarioError(name, getattr(self, name), f"a {cls.__name__}")
        if self.ground is not None and not isinstance(self.ground, FrictionSchedule):
            raise ScenarioError("friction.ground", self.ground, "a FrictionSchedule or None")
        if not isinstance(self.pushes, tuple) or not all(isinstance(p, Push) for p in self.pushes):
            raise ScenarioError("push", self.pushes, "a tuple of Push")
        T = self.params.gait.sample_time
        check_positive("duration", self.duration)
        samples_of("duration", self.duration, T, minimum=1)
        # Every time is on the sample grid: a change between samples would silently act
        # at the next one.
        for where, times in (
            ("friction.schedule", self.friction.times),
            ("friction.ground", self.ground.times if self.ground is not None else ()),
            ("command", self.command.times),
        ):
            for i, t in enumerate(times):
                samples_of(f"{where}[{i}].t", t, T)
        seen: dict[int, int] = {}
        for i, p in enumerate(self.pushes):
            k = samples_of(f"push[{i}].t", p.t, T)
            if p.t >= self.duration - 1e-9:
                raise ScenarioError(
                    f"push[{i}].t", p.t, f"a time in [0, duration = {self.duration:g}) [s]"
                )
            if k in seen:
                raise ScenarioError(
                    f"push[{i}].t", p.t, f"a time not already taken by push[{seen[k]}]"
                )
            seen[k] = i
        if not isinstance(self.start, Start):
            raise ScenarioError("start", self.start, "a Start")
        if not isinstance(self.footsteps, tuple) or not all(
            isinstance(f, Footstep) for f in self.footsteps
        ):
            raise ScenarioError("footstep", self.footsteps, "a tuple of Footstep")
        if self.footsteps:
            c = self.command
            for i, v in enumerate(zip(c.vx, c.vy, c.wz, strict=True)):  # type: ignore[arg-type]
                for key, value in zip(("vx", "vy", "wz"), v, strict=True):
                    if value != 0.0:
                        raise ScenarioError(
                            f"command[{i}].{key}", value, "0 with a footstep plan",
                            "a footstep plan sets the speed: remove [[command]]",
                        )  # fmt: skip
            right, _ = self.start.feet(self.params.gait.min_step_width / 2)
            try:
                check_plan(
                    np.array([(f.x, f.y, f.yaw) for f in self.footsteps]),
                    (*right, self.start.yaw), -1, self.params.gait, "footstep",
                )  # fmt: skip
            except ParameterError as exc:
                raise ScenarioError(exc.field, exc.value, exc.allowed, exc.hint) from exc
        self._check_floor()

    def _check_floor(self) -> None:
        """The ground patches and the estimation settings."""
        if not isinstance(self.ground_patches, tuple) or not all(
            isinstance(p, Patch) for p in self.ground_patches
        ):
            raise ScenarioError("friction.ground_patch", self.ground_patches, "a tuple of Patch")
        told = self.terrain.patches
        for i, a in enumerate(self.ground_patches):
            lo, hi = np.array([a.x[0], a.y[0]]), np.array([a.x[1], a.y[1]])
            others = [(f"friction.patch[{j}]", b) for j, b in enumerate(told)]
            others += [
                (f"friction.ground_patch[{j}]", b) for j, b in enumerate(self.ground_patches[:i])
            ]
            for other, b in others:
                if b.overlaps(lo, hi):
                    raise ScenarioError(
                        f"friction.ground_patch[{i}]", {"x": list(a.x), "y": list(a.y)},
                        f"a rectangle that does not overlap {other}",
                    )  # fmt: skip
        e = self.estimation
        if not isinstance(e, Estimation):
            raise ScenarioError("friction.estimate", e, "an Estimation")
        half = self.params.robot.half_foot
        if not e.params.corner < half.min():
            # as large, a corner takes in whole edges (and at both halves every reading:
            # the estimator reads nothing, and an unknown floor goes unseen)
            raise ScenarioError(
                "estimator.corner", e.params.corner,
                f"below half the sole ({half.min():g} m): a corner that large takes in whole "
                "edges, and the estimator misses what slides there",
            )  # fmt: skip
        delta = self.params.weights.delta
        if self.weight_table is not None:
            if not isinstance(self.weight_table, WeightTable):
                raise ScenarioError("weights.table", self.weight_table, "a WeightTable or None")
            if e.adapt_delta:
                raise ScenarioError(
                    "friction.adapt_delta", e.adapt_delta,
                    "0 (off) with a [weights] table (the table sets delta per friction)",
                )  # fmt: skip
        if e.adapt_delta and e.adapt_delta < delta:
            raise ScenarioError(
                "friction.adapt_delta", e.adapt_delta,
                f"0 (off) or at least weights.delta = {delta:g}",
            )  # fmt: skip

    @property
    def turning(self) -> bool:
        """Whether the run needs the oriented MPC (a yaw, a yaw rate, a plan or stride
        tracking); otherwise it is the paper's axis-aligned one."""
        return bool(
            self.start.yaw != 0.0
            or self.command.turns
            or self.footsteps
            or self.params.velocity_tracking != "sample"
        )

    @property
    def samples(self) -> int:
        """Samples in the run, ``duration / T``."""
        return samples_of("duration", self.duration, self.params.gait.sample_time)

    def told(self, centre: np.ndarray, half: np.ndarray, t: float) -> float:
        """[-] the friction the MPC is told under a sole of half size ``half`` (2,) [m] at
        ``centre`` (2,) [m] at ``t`` [s]: the schedule's, the patches over it."""
        mu = float(self.friction.at(t))
        return self.terrain.foot(centre, half, mu) if self.terrain else mu

    @cached_property  # read every sample by the slip model; the fields are frozen
    def real_terrain(self) -> Terrain:
        """The patches of the floor the robot walks on: ``terrain`` and the ground
        patches the MPC is not told about."""
        if not self.ground_patches:
            return self.terrain
        return Terrain(self.terrain.patches + self.ground_patches)

    @property
    def real_ground(self) -> FrictionSchedule:
        """The floor the robot walks on: ``ground``, else what the MPC is told."""
        return self.ground if self.ground is not None else self.friction

    def late_changes(self) -> list[str]:
        """One message per command or friction change at or after the end of the run, and
        one for the steps of a footstep plan that land after it.

        Such a change never acts on the robot (a friction change is at most previewed by
        the MPC in the last samples), and a step that lands after the end is never walked,
        so it is most likely a mistake in ``duration`` or in the time;
        [`simulate`][slipwalk.scenario.simulate] warns about each, and about each told
        friction outside the range of the scenario's weight table (``[weights] table``).
        """
        end = self.duration - 1e-9
        out = []
        for where, times, effect in (
            ("command", self.command.times, "the command never takes effect"),
            (
                "friction.schedule",
                self.friction.times,
                "the robot never walks on it (the MPC at most previews it)",
            ),
            (
                "friction.ground",
                self.ground.times if self.ground is not None else (),
                "the robot never walks on it",
            ),
        ):
            for i, t in enumerate(times):
                if t >= end:
                    out.append(
                        f"{where}[{i}].t = {t:g} s is at or after the end of the run "
                        f"(duration = {self.duration:g} s): {effect}"
                    )
        n = len(self.footsteps)
        walked = min(self.samples // self.params.gait.step_samples, n)  # each lands as a step ends
        if walked < n:
            step = self.params.gait.step_duration
            first = f"footstep[{walked}]" + (f" to footstep[{n - 1}]" if n - walked > 1 else "")
            out.append(
                f"{first} ({n - walked} of the plan's {n} steps) "
                f"{'is' if n - walked == 1 else 'are'} not walked: the run ends "
                f"at {self.duration:g} s (duration), before they land; duration = "
                f"{n * step:g} s lands the last one"
            )
        return out + self._outside_table()

    def _outside_table(self) -> list[str]:
        """One message per told friction outside the weight table's range: planned with
        its nearest bin's weights, which were tuned on other floors."""
        t = self.weight_table
        if t is None:
            return []
        lo, hi = t.bins[0].lo, t.bins[-1].hi
        told = [(f"friction.schedule[{i}].mu", m) for i, m in enumerate(self.friction.mu)]
        told += [(f"friction.patch[{i}].mu", q.mu) for i, q in enumerate(self.terrain.patches)]
        return [
            f"{where} = {mu:g} is outside the weight table's friction range {lo:g} to {hi:g} "
            f"(weights.table {t.source or 'given'}): planned with its "
            f"{'first' if mu < lo else 'last'} bin's weights, tuned on other floors"
            for where, mu in told
            if not lo - 1e-9 <= mu <= hi + 1e-9
        ]

    def to_dict(self) -> dict[str, Any]:
        """The scenario as resolved, every default filled in (same layout as the file)."""
        p = self.params
        out: dict[str, Any] = {"name": self.name, "duration": self.duration}
        if self.description:
            out["description"] = self.description
        robot = asdict(p.robot)
        model = robot.pop("model")
        # the abstract biped is written without the key; a model comes first
        out["robot"] = {"model": model, **robot} if model else robot
        out["gait"] = asdict(p.gait)
        out["weights"] = asdict(p.weights)
        if self.weight_table is not None:  # the table sets beta, gamma and delta
            out["weights"] = {
                "table": self.weight_table.source,
                "alpha": p.weights.alpha,
                "footstep": p.weights.footstep,
            }
        out["friction"] = {
            "cone": p.cone.kind,
            "facets": p.cone.facets,
            "orientation": p.cone.orientation,
            "schedule": [
                {"t": t, "mu": m}
                for t, m in zip(self.friction.times, self.friction.mu, strict=True)
            ],
        }
        if self.terrain:
            out["friction"]["patch"] = [
                {"x": list(p.x), "y": list(p.y), "mu": p.mu} for p in self.terrain.patches
            ]
        if self.ground is not None:
            out["friction"]["ground"] = [
                {"t": t, "mu": m} for t, m in zip(self.ground.times, self.ground.mu, strict=True)
            ]
        if self.ground_patches:
            out["friction"]["ground_patch"] = [
                {"x": list(p.x), "y": list(p.y), "mu": p.mu} for p in self.ground_patches
            ]
        e = self.estimation
        out["friction"]["estimate"] = e.mode
        if e.online:
            out["friction"]["adapt_delta"] = e.adapt_delta
        out["mpc"] = {
            "terminal_constraint": p.terminal_constraint,
            "friction_constraints": p.friction_constraints,
            "velocity_tracking": p.velocity_tracking,
            "step_timing": p.step_timing,
        }
        out["start"] = asdict(self.start)
        if self.footsteps:
            out["footstep_plan"] = asdict(p.footstep_plan)
        c = self.command
        out["command"] = [
            {"t": t, "vx": x, "vy": y, "wz": w}
            for t, x, y, w in zip(c.times, c.vx, c.vy, c.wz, strict=True)  # type: ignore[arg-type]
        ]
        if self.pushes:
            out["push"] = [{"t": q.t, "dvx": q.dv[0], "dvy": q.dv[1]} for q in self.pushes]
        if self.footsteps:
            out["footstep"] = [asdict(f) for f in self.footsteps]
        if e.online or e.params != EstimatorParams():
            out["estimator"] = asdict(e.params)
        return out
