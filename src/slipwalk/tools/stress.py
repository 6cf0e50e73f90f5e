"""Stress campaign: seeded, bounded, randomised closed-loop episodes that count failures.

An episode is one short run (default 6 s) with a random command, a random floor, maybe
a friction drop (known to the MPC in advance, or only under the feet), one push, a random
cost set and a random double-support mode. The push is sized against the physical limit
of the state it meets: a fraction, growing with the episode's rank among those at the same
speed up to ``max_push`` (1.2), of the capture bound for the gait's fixed timing
([`slipwalk.mpc.capture`][slipwalk.mpc.capture]), computed from the run's own state at the push (the run
up to the push does not depend on it). Every episode runs twice, without and with the
terminal DCM constraint, so the two infeasibility counts are on matched episodes; the
MPC's step timing (``"fixed"`` or ``"adaptive"``) is the campaign's.

What is counted, per terminal setting:

* infeasible QPs: ticks whose hard QP the solver did not return as a verified optimum,
  so the softened re-solve ran (plan status ``degraded``, ``recovered`` or
  ``fallback``); ``degraded``: the softened plan violates a hard row by more than the
  tolerance (the hard QP really was infeasible); ``recovered``: it does not (the solver
  failed on a feasible QP); ``fallback``: the softened QP failed too and the controller
  returned its last resort
  ([`slipwalk.mpc.fallback.stop_in_place`][slipwalk.mpc.fallback.stop_in_place]);
* ground exceeded: samples whose required friction ``|c''|/g`` is above the real
  ground's ``mu`` (an unknown drop, or a degraded friction row);
* solve errors: an episode left without a plan (``SolveError``); unhandled: any other
  exception, which is a bug. Both must be 0.

With ``estimate = "online"`` every episode with an unknown drop also runs with the
friction estimator (``[friction] estimate = "online"``) on the LIPM's slip model
([`slipwalk.scenario.estimated`][slipwalk.scenario.estimated]: the soles read what a Coulomb
floor gives, the CoM follows the plan), and the table counts, with and without it, the episodes
and samples whose required friction exceeds the real ground's, and those still exceeding after
the first such sample (the slip model detects a slip at the end of that sample).

Each push is set against the capture bound
([`slipwalk.mpc.capture`][slipwalk.mpc.capture]): the largest push that any controller with
the gait's fixed step timing and reach survives on the LIPM from the state the push met, and
the same for the shortest step the adaptive timing allows. Per speed and direction the table
reports the push, as a fraction of the fixed-timing bound, at which half of the episodes
survive ([`half_survival`][slipwalk.tools.stress.half_survival]).

Episodes are independent to the bit (each starts from a reset controller), so they run
in blocks on any number of workers ([`run_block`][slipwalk.tools.stress.run_block], through
[`campaign.runner.ordered`][slipwalk.campaign.runner.ordered]) and the counts, gathered one result at a time in episode order
([`Tally`][slipwalk.tools.stress.Tally]), do not depend on how many.

A push is survived when, from the sample it hits to the end of the episode, no plan is
degraded (ZMP in the foot and required friction inside the cone the MPC was told, on
every executed sample) and the required friction never exceeds the real ground's.
Episodes with an unknown friction drop are left out of the push table: their ground
exceedance is the drop's, not the push's.
"""

from __future__ import annotations

import dataclasses
import math
import shlex
import time
from collections import Counter
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from functools import lru_cache
from typing import Any, cast

import numpy as np

from ..campaign.runner import ordered, recorded
from ..errors import ParameterError
from ..estimation import ESTIMATE_MODES, Estimation
from ..mpc import capture
from ..output import json_safe
from ..params import (
    STEP_TIMINGS,
    DoubleSupportMode,
    GaitParams,
    MPCParams,
    RobotParams,
    Weights,
    check_int,
    check_nonnegative,
    check_positive,
    check_real,
    samples_of,
)
from ..progress import bar
from ..scenario.closed_loop import Run, Walker, simulate
from ..scenario.files import Push, Scenario
from ..scenario.schedule import CommandSchedule, FrictionSchedule

# Cost sets of the paper's scenarios (bundled paper-s1-*, paper-s2).
WEIGHTS: dict[str, Weights] = {
    "beta": Weights(beta=1.0, gamma=0.0, delta=0.0),
    "gamma": Weights(beta=1.0, gamma=100.0, delta=0.0),
    "delta-1": Weights(beta=1.0, gamma=100.0, delta=1.0),
    "delta-200": Weights(beta=1.0, gamma=100.0, delta=200.0),
}
FRICTION_EVENTS = ("none", "known", "unknown")
# An unknown drop is no cause: the MPC does not see it, and the closed loop on the LIPM
# does not depend on the real ground's friction (it is only logged).
CAUSES = ("start-up", "push", "known friction drop", "other")
PUSH_DIRECTIONS = ("sagittal", "lateral")  # alternate with the rank at each speed
MAX_EPISODES = 1_000_000  # keeps a campaign bounded (10^5 take about 20 min on 2 cores)


@dataclass(frozen=True)
class Campaign:
    """What a stress campaign draws from; every episode follows from ``seed``."""

    seed: int = 2017
    episodes: int = 150  # [-] each run without and with the terminal constraint
    duration: float = 6.0  # [s] per episode
    speeds: tuple[float, ...] = (0.0, 0.5, 1.0)  # [m/s] forward commands, in turn
    max_push: float = 1.2  # [-] push of the last episode at each speed / its capture bound
    mu_range: tuple[float, float] = (0.35, 0.9)  # [-] mu_av of the floor at the start
    min_mu: float = 0.15  # [-] lowest mu_av after a drop
    max_vy: float = 0.15  # [m/s] bound of the random lateral command
    mass: float = 60.0  # [kg] robot mass, turns impulses into velocity changes
    step_timing: str = "fixed"  # the MPC's: "fixed" (the paper) or "adaptive"
    estimate: str = "off"  # "online": unknown drops also walked with the estimator

    def __post_init__(self) -> None:
        if self.estimate not in ESTIMATE_MODES:
            raise ParameterError("stress.estimate", self.estimate, f"one of {list(ESTIMATE_MODES)}")
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0:
            raise ParameterError("stress.seed", self.seed, "an integer >= 0")
        check_int("stress.episodes", self.episodes, 1)
        if self.episodes > MAX_EPISODES:
            raise ParameterError(
                "stress.episodes", self.episodes, f"an integer <= {MAX_EPISODES} (bounded)"
            )
        T = GaitParams().sample_time
        check_positive("stress.duration", self.duration)
        samples_of("stress.duration", self.duration, T)
        if self.duration < 4.0:
            raise ParameterError(
                "stress.duration", self.duration, "at least 4.0 s (push at 2 s, then 2 s)"
            )
        if not self.speeds:
            raise ParameterError("stress.speeds", self.speeds, "at least one speed [m/s]")
        for i, v in enumerate(self.speeds):
            check_real(f"stress.speeds[{i}]", v)
        check_positive("stress.max_push", self.max_push)
        if self.step_timing not in STEP_TIMINGS:
            raise ParameterError("stress.step_timing", self.step_timing, f"one of {STEP_TIMINGS}")
        lo, hi = self.mu_range
        check_positive("stress.mu_range[0]", lo)
        if hi < lo:
            raise ParameterError("stress.mu_range[1]", hi, f"a value >= mu_range[0] = {lo}")
        check_positive("stress.min_mu", self.min_mu)
        if self.min_mu >= lo:
            raise ParameterError("stress.min_mu", self.min_mu, f"a value < mu_range[0] = {lo}")
        check_nonnegative("stress.max_vy", self.max_vy)
        check_positive("stress.mass", self.mass)

    @property
    def per_speed(self) -> int:
        return math.ceil(self.episodes / len(self.speeds))

    def command(self, action: str) -> str:
        """The ``slipwalk stress`` command line that rebuilds this campaign, plus ``action``
        (e.g. ``--replay 12``). Speeds and ranges other than the defaults have no option."""
        words = ["slipwalk", "stress", "--seed", str(self.seed), "--episodes", str(self.episodes)]
        if self.duration != Campaign.duration:
            words += ["--duration", f"{self.duration:g}"]
        if self.step_timing != Campaign.step_timing:
            words += ["--step-timing", self.step_timing]
        if self.estimate != Campaign.estimate:
            words += ["--estimate", self.estimate]
        return shlex.join(words) + " " + action

    def seeds(self) -> np.ndarray:
        """(episodes,) the seed of each episode, drawn from ``default_rng(seed)``."""
        return np.random.default_rng(self.seed).integers(0, 2**32, size=self.episodes)

    def episode(self, index: int, seed: int | None = None) -> Episode:
        """Episode ``index`` of the campaign (its seed from
        [`seeds`][slipwalk.tools.stress.Campaign.seeds] unless given)."""
        seed = int(self.seeds()[index]) if seed is None else int(seed)
        rng = np.random.default_rng(seed)
        T = GaitParams().sample_time
        grid = lambda lo, hi: round(float(rng.uniform(lo, hi)) / T) * T  # noqa: E731
        speed = self.speeds[index % len(self.speeds)]
        rank = index // len(self.speeds)
        fraction = self.max_push * (rank + 1) / self.per_speed
        sign = 1.0 if rng.random() < 0.5 else -1.0
        direction = PUSH_DIRECTIONS[rank % 2]
        mu0 = float(rng.uniform(*self.mu_range))
        event = FRICTION_EVENTS[int(rng.integers(len(FRICTION_EVENTS)))]
        drop_t = grid(1.2, self.duration - 1.2)
        mu1 = float(rng.uniform(self.min_mu, mu0 - 0.5 * (mu0 - self.min_mu)))
        return Episode(
            index=index,
            seed=seed,
            duration=self.duration,
            vx=float(speed),
            vy=float(rng.uniform(-self.max_vy, self.max_vy)) if rng.random() < 0.5 else 0.0,
            command_t=float(rng.choice([0.0, 0.6, 1.2])),
            weights=str(rng.choice(list(WEIGHTS))),
            double_support_zmp=str(rng.choice(["previous-foot", "midpoint"])),
            mu0=mu0,
            friction_event=event,
            drop_t=drop_t if event != "none" else None,
            mu1=mu1 if event != "none" else None,
            push_t=grid(2.0, self.duration - 2.0),
            push_direction=direction,
            push_sign=sign,
            push_fraction=fraction,
            mass=self.mass,
            step_timing=self.step_timing,
        )


@dataclass(frozen=True)
class Episode:
    """One randomised episode; [`scenario`][slipwalk.tools.stress.Episode.scenario] turns it
    into a run.

    The push is drawn as a direction and a fraction of the fixed-timing capture bound of
    the state it will meet; [`sized`][slipwalk.tools.stress.Episode.sized] runs the episode
    up to the push and returns it with its ``impulse`` [N s] (None until then).
    """

    index: int
    seed: int
    duration: float  # [s]
    vx: float  # [m/s] forward command from command_t on (0 before)
    vy: float  # [m/s] lateral command from command_t on
    command_t: float  # [s]
    weights: str  # key of WEIGHTS
    double_support_zmp: str
    mu0: float  # [-] mu_av from t = 0
    friction_event: str  # none, known (the MPC sees the drop), unknown (only the ground)
    drop_t: float | None  # [s]
    mu1: float | None  # [-] mu_av after the drop
    push_t: float  # [s]
    push_direction: str  # "sagittal" (x) or "lateral" (y)
    push_sign: float  # +1 or -1 along that axis
    push_fraction: float  # [-] the push / the fixed-timing capture bound of its state
    mass: float  # [kg]
    step_timing: str = "fixed"  # the MPC's
    impulse: tuple[float, float] | None = None  # [N s] once sized (see sized())

    @property
    def impulse_size(self) -> float:
        """[N s] (NaN before [`sized`][slipwalk.tools.stress.Episode.sized])."""
        return math.hypot(*self.impulse) if self.impulse is not None else math.nan

    @property
    def axis(self) -> int:
        """0 (x) for a sagittal push, 1 (y) for a lateral one."""
        return 0 if self.push_direction == "sagittal" else 1

    def params(self, terminal: bool) -> MPCParams:
        """The MPC's parameters in this episode."""
        return MPCParams(
            robot=RobotParams(mass=self.mass),
            gait=GaitParams(double_support_zmp=cast(DoubleSupportMode, self.double_support_zmp)),
            weights=WEIGHTS[self.weights],
            terminal_constraint=terminal,
            step_timing=self.step_timing,
        )

    def scenario(self, terminal: bool, estimate: bool = False) -> Scenario:
        """The episode as a scenario; its push is ``impulse`` (none before [`sized`][slipwalk.tools.stress.Episode.sized]);
        ``estimate``: with the friction estimator on."""
        params = self.params(terminal)
        if self.command_t > 0:
            command = CommandSchedule((0.0, self.command_t), (0.0, self.vx), (0.0, self.vy))
        else:
            command = CommandSchedule((0.0,), (self.vx,), (self.vy,))
        told = ground = FrictionSchedule.constant(self.mu0)
        if self.friction_event != "none":
            assert self.drop_t is not None and self.mu1 is not None  # set with the event
            dropped = FrictionSchedule((0.0, self.drop_t), (self.mu0, self.mu1))
            ground = dropped
            if self.friction_event == "known":
                told = dropped
        pushes: tuple[Push, ...] = ()
        if self.impulse is not None:
            dv = (self.impulse[0] / self.mass, self.impulse[1] / self.mass)
            pushes = (Push(self.push_t, dv),)
        return Scenario(
            name=f"stress-{self.index}-{'terminal' if terminal else 'plain'}",
            duration=self.duration,
            params=params,
            friction=told,
            command=command,
            ground=ground if self.friction_event == "unknown" else None,
            pushes=pushes,
            description=f"stress episode {self.index}, seed {self.seed}",
            estimation=Estimation("online") if estimate else Estimation(),
        )

    def sized(self, terminal: bool, mpc: Any = None) -> Episode:
        """The episode with its ``impulse``: ``push_fraction`` times the fixed-timing
        capture bound of the state the run (under ``terminal``) meets at ``push_t``.

        The run is walked up to the push (a reset controller, so it is the same as the
        whole run's first part); ``mpc``: a controller to reuse (None: a new one).
        """
        if self.impulse is not None:
            return self
        walker = Walker(self.scenario(terminal), mpc.reset() if mpc is not None else None)
        k = round(self.push_t / walker.T)
        com = np.zeros(6)
        while walker.k < k:  # the LIPM loop of simulate(), without a push yet
            walker.plan(com)
            com = walker.predict(com)
            walker.end(com)
        bound = push_bounds(walker.run(), self)[0]
        size = self.push_fraction * bound
        impulse = (self.push_sign * size, 0.0) if self.axis == 0 else (0.0, self.push_sign * size)
        return dataclasses.replace(self, impulse=impulse)


@dataclass
class EpisodeResult:
    """What one episode did under one terminal setting."""

    episode: Episode
    terminal: bool
    ticks: int = 0  # hard QPs solved
    infeasible: int = 0  # ticks whose hard QP failed (degraded + recovered + fallback)
    degraded: int = 0
    recovered: int = 0
    fallback: int = 0  # ticks where even the softened QP failed: the last-resort plan
    causes: dict[str, int] = field(default_factory=dict)  # infeasible ticks by cause
    ground_exceeded: int = 0  # samples with |rcof| > mu of the real ground
    ground_exceeded_verified: int = 0  # of those, on a plan that is not degraded
    # campaign.estimate = "online", unknown drops: the same episode walked with the
    # estimator on the LIPM's slip model; -1 when not run
    estimated_exceeded: int = -1  # samples with |rcof| > mu of the real ground
    estimated_exceeded_after: int = -1  # of which after the estimator could know
    worst_violation: float = 0.0  # [m] or [m/s^2]
    survived: bool | None = None  # the push; None when the episode failed
    push_bound: float = float("nan")  # [N s] the largest push any fixed-timing controller survives
    push_bound_shortest: float = float("nan")  # [N s] the same with the shortest steps allowed
    final_speed_error: float = float("nan")  # [m/s] mean |v - v_ref| over the last step
    error: str = ""  # "Type: message" of an exception, if any
    error_kind: str = ""  # "solve" (SolveError) or "unhandled"
    wall_time: float = 0.0  # [s]

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["episode"] = asdict(self.episode)
        return d

    @property
    def notable(self) -> bool:
        """Failed, degraded or on the last resort somewhere: worth replaying."""
        return bool(self.error or self.degraded or self.fallback)


def _mu_at_push(ep: Episode) -> float:
    """[-] the friction the MPC is told at the push."""
    if ep.friction_event == "known" and ep.drop_t is not None and ep.drop_t <= ep.push_t:
        return float(ep.mu1)  # type: ignore[arg-type]
    return ep.mu0


def _cause(t_start: float, ep: Episode, step: float, preview: float) -> str:
    """Most recent event the MPC could react to before a tick that starts at ``t_start``."""
    events = [(ep.push_t, "push")]
    if ep.friction_event == "known" and ep.drop_t is not None:  # seen a horizon ahead
        events.append((ep.drop_t - preview, "known friction drop"))
    past = [(t, name) for t, name in events if t <= t_start + 1e-9]
    if past:
        return max(past)[1]
    return "start-up" if t_start < step - 1e-9 else "other"


def push_bounds(run: Run, ep: Episode) -> tuple[float, float]:
    """The largest capturable impulses [N s]: the mass times
    [`capture.largest_push`][slipwalk.mpc.capture.largest_push] for the state the push meets in
    ``run``, for the gait's fixed timing and for the shortest single support adaptive timing
    allows."""
    params = run.scenario.params
    g, T = params.gait, params.gait.sample_time
    k = round(ep.push_t / T)
    axis = ep.axis
    c = "xy"[axis]
    com, vel = (0.0, 0.0) if k == 0 else (run[f"com_{c}"][k - 1], run[f"com_v{c}"][k - 1])
    feet = run.footsteps
    j = int(np.searchsorted(feet["t_land"], k * T + 1e-9, side="right")) - 1  # stance index
    stance = float(feet["xy"[axis]][j])
    previous = float(feet["xy"[axis]][j - 1]) if j > 0 else float(run.initial_previous[axis])
    phase = k - round(float(feet["t_land"][j]) / T)  # samples into the step (adapted: >= S)
    state = capture.PushState(
        axis, 1 if ep.push_sign > 0 else -1, float(com), float(vel), stance, previous, phase,
        1 if feet["side"][j] == "left" else -1,
    )  # fmt: skip
    fixed = capture.largest_push(
        state, g, params.robot, single_support=None if phase < g.step_samples else g.ss_samples
    )
    shortest = capture.largest_push(state, g, params.robot, single_support=g.min_ss_samples)
    return ep.mass * fixed, ep.mass * shortest


_MPCS: dict = {}  # per worker process: one controller (and its precomputation) per params


def run_episode(
    ep: Episode, terminal: bool, mpcs: dict | None = None, estimate: bool = False
) -> EpisodeResult:
    """Run one episode; exceptions are caught, classified and recorded, never raised.
    ``estimate``: an episode with an unknown drop is also walked with the estimator."""
    from ..mpc.controller import WalkingMPC

    res = EpisodeResult(ep, terminal)
    started = time.perf_counter()
    try:
        params = ep.params(terminal)
        mpc = None
        if mpcs is not None:
            mpc = mpcs.get(params)
            if mpc is None:
                mpc = mpcs[params] = WalkingMPC(params)
        ep = res.episode = ep.sized(terminal, mpc)
        if mpc is not None:
            mpc.reset()  # episodes independent of each other, to the bit
        sc = ep.scenario(terminal)
        run = simulate(sc, mpc=mpc)
        g = sc.params.gait
        status = run["qp_status"]
        res.ticks = run.n
        res.degraded = int(np.sum(status == "degraded"))
        res.recovered = int(np.sum(status == "recovered"))
        res.fallback = int(np.sum(status == "fallback"))
        res.infeasible = res.degraded + res.recovered + res.fallback
        t_start = run["t"] - g.sample_time
        causes = Counter(
            _cause(t, ep, g.step_duration, g.horizon * g.sample_time)
            for t, s in zip(t_start, status, strict=True)
            if s != "optimal"
        )
        res.causes = {c: causes.get(c, 0) for c in CAUSES}
        exceeded = run["ground_exceeded"].astype(bool)
        res.ground_exceeded = int(exceeded.sum())
        res.ground_exceeded_verified = int((exceeded & (run["degraded"] == 0)).sum())
        res.worst_violation = max((v.amount for _, vs in run.degraded for v in vs), default=0.0)
        after = t_start >= ep.push_t - 1e-9
        res.survived = not (run["degraded"][after].any() or exceeded[after].any())
        res.push_bound, res.push_bound_shortest = push_bounds(run, ep)
        last = slice(-g.step_samples, None)
        res.final_speed_error = float(
            np.mean(np.hypot(run["com_vx"][last] - ep.vx, run["com_vy"][last] - ep.vy))
        )
        if estimate and ep.friction_event == "unknown":
            if mpc is not None:
                mpc.reset()
            walked = simulate(ep.scenario(terminal, estimate=True), mpc=mpc)
            res.estimated_exceeded, res.estimated_exceeded_after = _exceeded(walked)
    except Exception as exc:  # noqa: BLE001 - counted and reported, never hidden
        res.error, res.error_kind = recorded(exc)
    res.wall_time = time.perf_counter() - started
    return res


def _exceeded(run: Run) -> tuple[int, int]:
    """Samples whose required friction exceeds the real ground's, and of those the ones
    planned after the estimator could know: after the first and the next (planned at the
    instant the first ended, before the slide it began could be detected)."""
    k = np.flatnonzero(run["ground_exceeded"])
    return len(k), int(np.sum(k > k[0] + 1)) if len(k) else 0


def run_block(campaign: Campaign, start: int, stop: int) -> list[EpisodeResult]:
    """Episodes ``start..stop-1``, each without then with the terminal constraint.

    The unit of work of [`run`][slipwalk.tools.stress.run]: a top-level function of picklable
    arguments, so any executor can ship it to another process; controllers are kept per process.
    """
    seeds = _seeds(campaign)
    out = []
    for i in range(start, stop):
        ep = campaign.episode(i, int(seeds[i]))
        online = campaign.estimate == "online"
        out += [run_episode(ep, terminal, _MPCS, online) for terminal in (False, True)]
    return out


@lru_cache(maxsize=2)
def _seeds(campaign: Campaign) -> np.ndarray:
    return campaign.seeds()


SLIPPERY = 0.2  # [-] mu_av at the push at or below which an episode also counts as "on ice"


def half_survival(fraction: np.ndarray, survived: np.ndarray) -> tuple[float, str]:
    """The push, as a fraction of its bound, at which half of the episodes survive.

    The survival rate is fitted as a non-increasing function of the fraction (isotonic
    regression, pool-adjacent-violators: no shape assumed beyond "a larger push is not
    easier"); the answer is midway between the largest fraction whose fitted rate is at
    least 1/2 and the next fraction drawn. Returns ``(value, qualifier)``: ``""``, or
    ``">="`` when even the largest push drawn is survived at a rate of 1/2 or more (then
    the value is that push), ``"<"`` when none is (the value is the smallest push drawn);
    ``(nan, "")`` without episodes.
    """
    order = np.argsort(fraction, kind="stable")
    f, y = np.asarray(fraction, float)[order], np.asarray(survived, float)[order]
    if f.size == 0:
        return math.nan, ""
    blocks: list[list[float]] = []  # [sum, count, index of the block's last element]
    for i, v in enumerate(y):
        blocks.append([v, 1.0, i])
        while len(blocks) > 1 and blocks[-2][0] / blocks[-2][1] < blocks[-1][0] / blocks[-1][1]:
            top = blocks.pop()
            blocks[-1][0] += top[0]
            blocks[-1][1] += top[1]
            blocks[-1][2] = top[2]
    rates = [b[0] / b[1] for b in blocks]
    if rates[0] < 0.5:
        return float(f[0]), "<"
    last = max(i for i, r in enumerate(rates) if r >= 0.5)
    if last == len(blocks) - 1:
        return float(f[-1]), ">="
    i = int(blocks[last][2])
    return float((f[i] + f[i + 1]) / 2), ""


@dataclass
class _Push:
    """The pushes of one row (speed and direction, or the floor's class): per episode,
    the push as a fraction of its fixed-timing bound, survived or not, both bounds."""

    fraction: list[float] = field(default_factory=list)
    survived: list[bool] = field(default_factory=list)
    bound: list[float] = field(default_factory=list)  # [N s] fixed timing
    shortest: list[float] = field(default_factory=list)  # [N s] shortest steps allowed
    size: list[float] = field(default_factory=list)  # [N s]

    def add(self, r: EpisodeResult) -> None:
        self.fraction.append(r.episode.push_fraction)
        self.survived.append(bool(r.survived))
        self.bound.append(r.push_bound)
        self.shortest.append(r.push_bound_shortest)
        self.size.append(r.episode.impulse_size)

    def summary(self) -> dict[str, Any]:
        won = np.array(self.survived, dtype=bool)
        size, shortest = np.array(self.size), np.array(self.shortest)
        half, qualifier = half_survival(np.array(self.fraction), won)
        median = lambda a: float(np.median(a)) if len(a) else math.nan  # noqa: E731
        return {
            "episodes": len(won),
            "survived": int(won.sum()),
            "half_survival": half,  # [-] of the fixed-timing bound
            "half_survival_qualifier": qualifier,
            "bound_median": median(self.bound),  # [N s]
            "bound_shortest_median": median(self.shortest),  # [N s]
            "largest_survived": float(size[won].max()) if won.any() else math.nan,  # [N s]
            "smallest_failed": float(size[~won].min()) if (~won).any() else math.nan,  # [N s]
            # survived pushes above the shortest-step bound: beyond any controller's reach
            # (the inter-sample ZMP, see the stress guide); must stay rare
            "above_shortest_bound": int(np.sum(won & (size > shortest * (1 + 1e-9)))),
        }


class Tally:
    """The campaign's counts, built one episode result at a time (memory flat)."""

    def __init__(self, campaign: Campaign) -> None:
        self.campaign = campaign
        self._sums = {t: Counter() for t in (False, True)}  # type: dict[bool, Counter[str]]
        self._worst = {False: 0.0, True: 0.0}
        self._pushes = {
            t: {
                **{(v, d): _Push() for v in campaign.speeds for d in PUSH_DIRECTIONS},
                **{("ice", d): _Push() for d in PUSH_DIRECTIONS},
            }
            for t in (False, True)
        }
        self.notable: list[dict[str, Any]] = []  # failed or degraded runs, in episode order

    def add(self, r: EpisodeResult) -> None:
        c, t, ep = self._sums[r.terminal], r.terminal, r.episode
        c["episodes"] += 1
        c["solve_errors"] += r.error_kind == "solve"
        c["unhandled_exceptions"] += r.error_kind == "unhandled"
        if r.notable:
            self.notable.append(self._entry(r))
        if r.error:
            return
        c["qps_solved"] += r.ticks
        c["infeasible_qps"] += r.infeasible
        for cause, n in r.causes.items():
            c[f"cause:{cause}"] += n
        c[f"mode:{ep.double_support_zmp}"] += r.infeasible
        c["degraded_samples"] += r.degraded
        c["recovered_samples"] += r.recovered
        c["fallback_samples"] += r.fallback
        c["episodes_degraded"] += r.degraded > 0 or r.fallback > 0
        c["episodes_fallback"] += r.fallback > 0
        c["episodes_ground_exceeded"] += r.ground_exceeded > 0
        c["episodes_ground_exceeded_unknown_drop"] += (
            r.ground_exceeded > 0 and ep.friction_event == "unknown"
        )
        if ep.friction_event != "unknown":
            c["ground_exceeded_verified"] += r.ground_exceeded_verified
        if r.estimated_exceeded >= 0:
            c["unknown_drops_estimated"] += 1
            c["episodes_exceeded_unknown_drop"] += r.ground_exceeded > 0
            c["samples_exceeded_unknown_drop"] += r.ground_exceeded
            c["episodes_exceeded_after_first"] += _exceeded_after_first(r)
            c["estimated_episodes_exceeded"] += r.estimated_exceeded > 0
            c["estimated_samples_exceeded"] += r.estimated_exceeded
            c["estimated_episodes_exceeded_after_first"] += r.estimated_exceeded_after > 0
        self._worst[t] = max(self._worst[t], r.worst_violation)
        if ep.friction_event != "unknown":
            self._pushes[t][(ep.vx, ep.push_direction)].add(r)
            if _mu_at_push(ep) <= SLIPPERY:
                self._pushes[t][("ice", ep.push_direction)].add(r)

    def _entry(self, r: EpisodeResult) -> dict[str, Any]:
        ep, c = r.episode, self.campaign
        mode = "on" if r.terminal else "off"
        return {
            "episode": ep.index,
            "seed": ep.seed,
            "terminal": r.terminal,
            "degraded": r.degraded,
            "fallback": r.fallback,
            "error": r.error,
            "error_kind": r.error_kind,
            "replay": c.command(f"--replay {ep.index}"),
            "export": c.command(
                f"--export {ep.index} stress-{ep.index}-{mode}.toml --terminal {mode}"
            ),
        }

    def counts(self, terminal: bool) -> dict[str, Any]:
        c = self._sums[terminal]
        out = {
            "episodes": c["episodes"],
            "qps_solved": c["qps_solved"],
            "infeasible_qps": c["infeasible_qps"],
            "infeasible_by_cause": {k: c[f"cause:{k}"] for k in CAUSES},
            "infeasible_by_mode": {m: c[f"mode:{m}"] for m in ("previous-foot", "midpoint")},
            "degraded_samples": c["degraded_samples"],
            "recovered_samples": c["recovered_samples"],
            "fallback_samples": c["fallback_samples"],
            "episodes_degraded": c["episodes_degraded"],
            "episodes_fallback": c["episodes_fallback"],
            "episodes_ground_exceeded": c["episodes_ground_exceeded"],
            "episodes_ground_exceeded_unknown_drop": c["episodes_ground_exceeded_unknown_drop"],
            "ground_exceeded_verified": c["ground_exceeded_verified"],
            "worst_violation": self._worst[terminal],
            "solve_errors": c["solve_errors"],
            "unhandled_exceptions": c["unhandled_exceptions"],
            "pushes": self.pushes(terminal),
        }
        if self.campaign.estimate == "online":  # the unknown drops, both ways
            out["estimated"] = {
                "episodes": c["unknown_drops_estimated"],
                "without": {
                    "episodes_exceeded": c["episodes_exceeded_unknown_drop"],
                    "samples_exceeded": c["samples_exceeded_unknown_drop"],
                    "episodes_exceeded_after_first": c["episodes_exceeded_after_first"],
                },
                "with": {
                    "episodes_exceeded": c["estimated_episodes_exceeded"],
                    "samples_exceeded": c["estimated_samples_exceeded"],
                    "episodes_exceeded_after_first": c["estimated_episodes_exceeded_after_first"],
                },
            }
        return out

    def pushes(self, terminal: bool) -> dict[str, dict[str, Any]]:
        """Per speed and direction (and on ice, ``mu_av <= SLIPPERY`` at the push, all
        speeds): the push at which half survive as a fraction of the fixed-timing bound,
        the median bounds [N s] (fixed timing, shortest steps), the largest push survived
        and the smallest lost [N s]."""
        out = {}
        for (v, d), p in self._pushes[terminal].items():
            key = f"ice {d}" if v == "ice" else f"{v:g} {d}"
            out[key] = {"speed": None if v == "ice" else v, "direction": d, **p.summary()}
        return out


@dataclass
class StressResult:
    """The counts of a campaign under both terminal settings, and its notable runs.

    Per-episode results are kept in ``results`` only for campaigns of up to
    ``KEEP_EPISODES`` episodes (or as [`run`][slipwalk.tools.stress.run] is told), so that 10^5
    episodes stay in flat memory; [`run`][slipwalk.tools.stress.run] passes each to its ``sink`` as
    it comes.
    """

    campaign: Campaign
    tally: Tally
    wall_time: float = 0.0  # [s]
    workers: int | None = 1  # as asked (None: the executor's default)
    scheduler: str | None = None  # Dask scheduler address, if one was used
    results: list[EpisodeResult] = field(default_factory=list)  # only if kept, see run()

    def of(self, terminal: bool) -> list[EpisodeResult]:
        """The kept results under one terminal setting, in episode order."""
        return [r for r in self.results if r.terminal == terminal]

    def counts(self, terminal: bool) -> dict[str, Any]:
        return self.tally.counts(terminal)

    def pushes(self, terminal: bool) -> dict[str, dict[str, Any]]:
        return self.tally.pushes(terminal)

    @property
    def notable(self) -> list[dict[str, Any]]:
        """Every failed or degraded run, with the commands that replay and export it."""
        return self.tally.notable

    @property
    def unhandled(self) -> list[dict[str, Any]]:
        """The runs that raised anything but a [`SolveError`][slipwalk.errors.SolveError] (a
        bug)."""
        return [n for n in self.notable if n["error_kind"] == "unhandled"]

    @property
    def solve_errors(self) -> list[dict[str, Any]]:
        """The runs left without a plan ([`SolveError`][slipwalk.errors.SolveError])."""
        return [n for n in self.notable if n["error_kind"] == "solve"]

    def table(self) -> str:
        c = self.campaign
        off, on = self.counts(False), self.counts(True)
        rows: list[tuple[str, str, str]] = []

        def row(label: str, key: str, sub: str | None = None) -> None:
            a, b = (off[key], on[key]) if sub is None else (off[key][sub], on[key][sub])
            rows.append((label, str(a), str(b)))

        row("episodes", "episodes")
        row("QPs solved (one per tick)", "qps_solved")
        row("infeasible QPs (softened re-solve)", "infeasible_qps")
        for cause in CAUSES:
            row(f"  after {cause}" if cause != "other" else "  other", "infeasible_by_cause", cause)
        for mode in ("previous-foot", "midpoint"):
            row(f"  in {mode} mode", "infeasible_by_mode", mode)
        row("degraded samples (violation > 1e-6)", "degraded_samples")
        row("recovered (solver failed, no violation)", "recovered_samples")
        row("fallback plans (softened QP failed)", "fallback_samples")
        row("episodes with a degraded sample", "episodes_degraded")
        row("episodes with RCoF > real ground mu", "episodes_ground_exceeded")
        row("  of which with an unknown drop", "episodes_ground_exceeded_unknown_drop")
        if c.estimate == "online":
            for way in ("without", "with"):
                e_off, e_on = off["estimated"][way], on["estimated"][way]
                rows.append(
                    (f"{off['estimated']['episodes']} unknown drops, {way} the estimator: "
                     "episodes / samples above",
                     f"{e_off['episodes_exceeded']} / {e_off['samples_exceeded']}",
                     f"{e_on['episodes_exceeded']} / {e_on['samples_exceeded']}")
                )  # fmt: skip
                rows.append(
                    ("  episodes still above after the first sample (with: and the next)",
                     str(e_off["episodes_exceeded_after_first"]),
                     str(e_on["episodes_exceeded_after_first"]))
                )  # fmt: skip
        rows.append(
            ("largest violation [m or m/s^2]", f"{off['worst_violation']:.3g}",
             f"{on['worst_violation']:.3g}")
        )  # fmt: skip
        row("solve errors (no plan)", "solve_errors")
        row("unhandled exceptions", "unhandled_exceptions")
        row("RCoF > ground mu on a verified plan, known floors", "ground_exceeded_verified")
        for key, p_off in off["pushes"].items():
            v, d = key.split()
            p_on = on["pushes"][key]
            where = f"on mu_av <= {SLIPPERY:g}" if v == "ice" else f"at {v} m/s"
            rows.append((f"push {where}, {d}: half survive up to", _half(p_off), _half(p_on)))
            rows.append(("  capture bound [N s] fixed / shortest", _bound(p_off), _bound(p_on)))
            rows.append(("  survived / failed [N s]", _push(p_off), _push(p_on)))
        w = max(len(r[0]) for r in rows)
        head = (
            f"slipwalk stress: seed {c.seed}, {c.episodes} episodes of {c.duration:g} s, "
            f"{c.step_timing} step timing, each without and with the terminal constraint "
            f"({self.wall_time:.1f} s)"
        )
        lines = [head, f"{'':{w}}  {'terminal off':>16}  {'terminal on':>16}"]
        lines += [f"{a:{w}}  {b:>16}  {d:>16}" for a, b, d in rows]
        overlap = any(_overlaps(p[key]) for p in (off["pushes"], on["pushes"]) for key in p)
        lines.append(
            "push rows: episodes without an unknown drop; each push is a fraction (up to "
            f"{c.max_push:g}) of the capture bound\n"
            "  for the fixed timing of the state it meets; 'half survive up to': that fraction "
            "where half of the episodes\n  survive (isotonic fit; n episodes); survived / failed "
            "= the largest impulse survived / the smallest\n  not survived ('none': no push "
            "survived, '-': none failed)"
            + (
                ";\n  * a larger push was survived than the smallest that failed: the impulse "
                "alone does not decide (its time\n  and sign, the floor, the weights and the "
                "command differ between episodes)"
                if overlap
                else ""
            )
            + ";\n"
            "  survived = no degraded sample and RCoF <= ground mu from the push on;\n"
            "  capture bound: the largest push any controller with the gait's fixed timing, "
            "or with the shortest single\n  support allowed, and the same reach survives on "
            "the LIPM (N-step capturability, Koolen et al. 2012),\n  median over the row"
        )
        return "\n".join(lines)

    def to_dict(self) -> dict[str, Any]:
        """Plain data for JSON (without the per-episode results); NaN becomes None."""
        return json_safe(
            {
                "campaign": asdict(self.campaign),
                "wall_time_s": self.wall_time,
                "workers": self.workers,
                "scheduler": self.scheduler,
                "summary": {"terminal_off": self.counts(False), "terminal_on": self.counts(True)},
                "unhandled": self.unhandled,
                "failed_or_degraded": self.notable,
            }
        )


def _exceeded_after_first(r: EpisodeResult) -> int:
    """1 if the episode (without the estimator) exceeded the ground after its first
    exceeding sample."""
    return int(r.ground_exceeded > 1)


def _push(p: dict[str, Any]) -> str:
    if not p["episodes"]:
        return "no episode"
    won, lost = p["largest_survived"], p["smallest_failed"]
    a = "none" if math.isnan(won) else f"{won:.0f}"
    b = "-" if math.isnan(lost) else f"{lost:.0f}"
    return f"{a} / {b}" + (" *" if _overlaps(p) else "")


def _overlaps(p: dict[str, Any]) -> bool:
    """Whether a larger push was survived than the smallest that failed."""
    won, lost = p["largest_survived"], p["smallest_failed"]
    return bool(p["episodes"]) and won > lost  # NaN compares False


def _half(p: dict[str, Any]) -> str:
    if not p["episodes"]:
        return "no episode"
    q = p["half_survival_qualifier"]
    return f"{q}{p['half_survival']:.2f} (n {p['episodes']})"


def _bound(p: dict[str, Any]) -> str:
    if not p["episodes"]:
        return "-"
    return f"{p['bound_median']:.0f} / {p['bound_shortest_median']:.0f}"


BLOCK = 25  # [episodes] per task: amortises shipping work to a process, keeps order local
KEEP_EPISODES = 10_000  # campaigns up to this size keep every result in memory by default


def run(
    campaign: Campaign | None = None,
    *,
    workers: int | None = 1,
    scheduler: str | None = None,
    progress: bool | None = None,
    sink: Callable[[EpisodeResult], None] | None = None,
    keep: bool | None = None,
) -> StressResult:
    """Run every episode of ``campaign`` without and with the terminal constraint.

    Args:
        campaign: what to run (default: ``Campaign()``).
        workers: worker processes; 1 runs in this process, None takes the executor's
            default (every core).
        scheduler: a Dask scheduler address (the sweep executor's cluster mode).
        progress: a progress bar (None: on a terminal only).
        sink: called with every [`EpisodeResult`][slipwalk.tools.stress.EpisodeResult], in episode
            order, as they come.
        keep: keep every result in ``StressResult.results`` (None: up to
            ``KEEP_EPISODES`` episodes).

    Returns:
        The counts, the same whatever ``workers`` and ``scheduler``.

    Raises:
        ParameterError: a bad campaign, worker count or scheduler.
    """
    campaign = campaign if campaign is not None else Campaign()
    if not isinstance(campaign, Campaign):
        raise ParameterError("campaign", campaign, "a stress.Campaign")
    if workers is not None:
        check_int("workers", workers, 1)
    started = time.perf_counter()
    tally = Tally(campaign)
    blocks = [(s, min(s + BLOCK, campaign.episodes)) for s in range(0, campaign.episodes, BLOCK)]
    kept: list[EpisodeResult] = []
    if keep or (keep is None and campaign.episodes <= KEEP_EPISODES):
        sink = _tee(kept.append, sink)
    items = [(campaign, a, b) for a, b in blocks]
    with bar(campaign.episodes, "stress", unit="episode", progress=progress) as b:
        for i, results in ordered(_block, items, workers=workers, scheduler=scheduler):
            b.update(blocks[i][1] - blocks[i][0])
            for r in results:  # in episode order, whatever order the workers finish
                tally.add(r)
                if sink is not None:
                    sink(r)
    return StressResult(campaign, tally, time.perf_counter() - started, workers, scheduler, kept)


def _tee(first: Callable, then: Callable | None) -> Callable[[EpisodeResult], None]:
    def both(r: EpisodeResult) -> None:
        first(r)
        if then is not None:
            then(r)

    return both


def _block(args: tuple[Campaign, int, int]) -> list[EpisodeResult]:
    """The results of one block (never raises: run_episode records every exception)."""
    return run_block(*args)


def replay(campaign: Campaign, index: int) -> tuple[Run, Run]:
    """Episode ``index`` run again (fresh controllers), without and with the terminal
    constraint; a failed softened QP shows as ``fallback`` ticks, never an exception."""
    check_int("index", index, 0)
    if index >= campaign.episodes:
        raise ParameterError("index", index, f"an episode in [0, {campaign.episodes - 1}]")
    ep = campaign.episode(index)
    return tuple(simulate(ep.sized(t).scenario(t)) for t in (False, True))  # type: ignore[return-value]


def replay_table(campaign: Campaign, index: int) -> str:
    """Every tick's QP status of [`replay`][slipwalk.tools.stress.replay], both terminal settings
    side by side."""
    ep = campaign.episode(index)
    off, on = replay(campaign, index)
    head = (
        f"episode {index} of seed {campaign.seed} (episode seed {ep.seed}): {ep.weights} "
        f"weights, {ep.double_support_zmp}, vx {ep.vx:g} m/s, vy {ep.vy:.3g} m/s from "
        f"{ep.command_t:g} s, mu {ep.mu0:.3f}"
        + (f", {ep.friction_event} drop to {ep.mu1:.3f} at {ep.drop_t:g} s" if ep.drop_t else "")
        + f", {ep.push_direction} push of {ep.push_fraction:.3f} of its fixed-timing bound "
        f"({ep.sized(False).impulse_size:.1f} N s without the terminal constraint, "
        f"{ep.sized(True).impulse_size:.1f} N s with it) at {ep.push_t:g} s, "
        f"{ep.step_timing} step timing"
    )
    lines = [head, f"{'t [s]':>6}  {'phase':5}  {'terminal off':<13} {'':24}  terminal on"]
    for k in range(off.n):
        t0 = k * campaign.duration / off.n
        lines.append(
            f"{t0:6.1f}  {off['phase'][k]:5}  {off['qp_status'][k]:<13} "
            f"{off['violation'][k]:24}  {on['qp_status'][k]:<13} {on['violation'][k]}".rstrip()
        )
    for name, r in (("terminal off", off), ("terminal on", on)):
        counts = Counter(r["qp_status"].tolist())
        lines.append(f"{name}: " + ", ".join(f"{s} {n}" for s, n in sorted(counts.items())))
    return "\n".join(lines)


__all__ = [
    "Campaign", "Episode", "EpisodeResult", "StressResult", "Tally", "half_survival", "push_bounds", "replay",
    "replay_table", "run", "run_block", "run_episode",
]  # fmt: skip
