"""Stress campaign: seeded, bounded, randomised closed-loop episodes that count failures.

An episode is one short run (default 6 s) with a random command, a random floor, maybe
a friction drop (known to the MPC in advance, or only under the feet), one push whose
size grows with the episode's rank among those at the same speed, a random cost set and
a random double-support mode. Every episode runs twice, without and with the terminal
DCM constraint, so the two infeasibility counts are on matched episodes.

What is counted, per terminal setting:

* infeasible QPs: ticks whose hard QP the solver did not return as a verified optimum,
  so the softened re-solve ran (plan status ``degraded`` or ``recovered``);
  ``degraded``: the softened plan violates a hard row by more than the tolerance
  (the hard QP really was infeasible); ``recovered``: it does not (the solver failed
  on a feasible QP);
* ground exceeded: samples whose required friction ``|c''|/g`` is above the real
  ground's ``mu`` (an unknown drop, or a degraded friction row);
* solve errors: even the softened QP failed (``SolveError``, the documented last
  resort); unhandled: any other exception, which is a bug and must be 0.

A push is survived when, from the sample it hits to the end of the episode, no plan is
degraded (ZMP in the foot and required friction inside the cone the MPC was told, on
every executed sample) and the required friction never exceeds the real ground's.
Episodes with an unknown friction drop are left out of the push table: their ground
exceedance is the drop's, not the push's.
"""

from __future__ import annotations

import math
import time
import traceback
from collections import Counter
from dataclasses import asdict, dataclass, field
from typing import Any, cast

import numpy as np

from ..errors import ParameterError, SolveError
from ..output import json_safe
from ..params import (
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
from ..scenario.closed_loop import simulate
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
MAX_EPISODES = 10_000  # keeps a campaign bounded


@dataclass(frozen=True)
class Campaign:
    """What a stress campaign draws from; every episode follows from ``seed``."""

    seed: int = 2017
    episodes: int = 150  # [-] each run without and with the terminal constraint
    duration: float = 6.0  # [s] per episode
    speeds: tuple[float, ...] = (0.0, 0.5, 1.0)  # [m/s] forward commands, in turn
    max_impulse: float = 60.0  # [N s] push of the last episode at each speed
    mu_range: tuple[float, float] = (0.35, 0.9)  # [-] mu_av of the floor at the start
    min_mu: float = 0.15  # [-] lowest mu_av after a drop
    max_vy: float = 0.15  # [m/s] bound of the random lateral command
    mass: float = 60.0  # [kg] robot mass, turns impulses into velocity changes

    def __post_init__(self) -> None:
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
        check_positive("stress.max_impulse", self.max_impulse)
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

    def seeds(self) -> np.ndarray:
        """(episodes,) the seed of each episode, drawn from ``default_rng(seed)``."""
        return np.random.default_rng(self.seed).integers(0, 2**32, size=self.episodes)

    def episode(self, index: int, seed: int | None = None) -> Episode:
        """Episode ``index`` of the campaign (its seed from :meth:`seeds` unless given)."""
        seed = int(self.seeds()[index]) if seed is None else int(seed)
        rng = np.random.default_rng(seed)
        T = GaitParams().sample_time
        grid = lambda lo, hi: round(float(rng.uniform(lo, hi)) / T) * T  # noqa: E731
        speed = self.speeds[index % len(self.speeds)]
        rank = index // len(self.speeds)
        impulse = self.max_impulse * (rank + 1) / self.per_speed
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
            impulse=(sign * impulse, 0.0) if direction == "sagittal" else (0.0, sign * impulse),
            mass=self.mass,
        )


@dataclass(frozen=True)
class Episode:
    """One randomised episode; :meth:`scenario` turns it into a run."""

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
    impulse: tuple[float, float]  # [N s]
    mass: float  # [kg]

    @property
    def impulse_size(self) -> float:
        """[N s]"""
        return math.hypot(*self.impulse)

    @property
    def push_direction(self) -> str:
        return "sagittal" if self.impulse[1] == 0.0 else "lateral"

    def scenario(self, terminal: bool) -> Scenario:
        params = MPCParams(
            robot=RobotParams(mass=self.mass),
            gait=GaitParams(double_support_zmp=cast(DoubleSupportMode, self.double_support_zmp)),
            weights=WEIGHTS[self.weights],
            terminal_constraint=terminal,
        )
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
        dv = (self.impulse[0] / self.mass, self.impulse[1] / self.mass)
        return Scenario(
            name=f"stress-{self.index}-{'terminal' if terminal else 'plain'}",
            duration=self.duration,
            params=params,
            friction=told,
            command=command,
            ground=ground if self.friction_event == "unknown" else None,
            pushes=(Push(self.push_t, dv),),
            description=f"stress episode {self.index}, seed {self.seed}",
        )


@dataclass
class EpisodeResult:
    """What one episode did under one terminal setting."""

    episode: Episode
    terminal: bool
    ticks: int = 0  # hard QPs solved
    infeasible: int = 0  # ticks whose hard QP failed (degraded + recovered)
    degraded: int = 0
    recovered: int = 0
    causes: dict[str, int] = field(default_factory=dict)  # infeasible ticks by cause
    ground_exceeded: int = 0  # samples with |rcof| > mu of the real ground
    worst_violation: float = 0.0  # [m] or [m/s^2]
    survived: bool | None = None  # the push; None when the episode failed
    final_speed_error: float = float("nan")  # [m/s] mean |v - v_ref| over the last step
    error: str = ""  # "Type: message" of an exception, if any
    error_kind: str = ""  # "solve" (SolveError) or "unhandled"
    wall_time: float = 0.0  # [s]

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["episode"] = asdict(self.episode)
        return d


def _cause(t_start: float, ep: Episode, step: float, preview: float) -> str:
    """Most recent event the MPC could react to before a tick that starts at ``t_start``."""
    events = [(ep.push_t, "push")]
    if ep.friction_event == "known" and ep.drop_t is not None:  # seen a horizon ahead
        events.append((ep.drop_t - preview, "known friction drop"))
    past = [(t, name) for t, name in events if t <= t_start + 1e-9]
    if past:
        return max(past)[1]
    return "start-up" if t_start < step - 1e-9 else "other"


def run_episode(ep: Episode, terminal: bool, mpcs: dict | None = None) -> EpisodeResult:
    """Run one episode; exceptions are caught, classified and recorded, never raised."""
    from ..mpc.controller import WalkingMPC

    res = EpisodeResult(ep, terminal)
    started = time.perf_counter()
    try:
        sc = ep.scenario(terminal)
        mpc = None
        if mpcs is not None:
            mpc = mpcs.get(sc.params)
            if mpc is None:
                mpc = mpcs[sc.params] = WalkingMPC(sc.params)
            mpc.reset()  # episodes independent of each other, to the bit
        run = simulate(sc, mpc=mpc)
        g = sc.params.gait
        status = run["qp_status"]
        res.ticks = run.n
        res.degraded = int(np.sum(status == "degraded"))
        res.recovered = int(np.sum(status == "recovered"))
        res.infeasible = res.degraded + res.recovered
        t_start = run["t"] - g.sample_time
        causes = Counter(
            _cause(t, ep, g.step_duration, g.horizon * g.sample_time)
            for t, s in zip(t_start, status, strict=True)
            if s != "optimal"
        )
        res.causes = {c: causes.get(c, 0) for c in CAUSES}
        exceeded = run["ground_exceeded"].astype(bool)
        res.ground_exceeded = int(exceeded.sum())
        res.worst_violation = max((v.amount for _, vs in run.degraded for v in vs), default=0.0)
        after = t_start >= ep.push_t - 1e-9
        res.survived = not (run["degraded"][after].any() or exceeded[after].any())
        last = slice(-g.step_samples, None)
        res.final_speed_error = float(
            np.mean(np.hypot(run["com_vx"][last] - ep.vx, run["com_vy"][last] - ep.vy))
        )
    except SolveError as exc:
        res.error, res.error_kind = f"SolveError: {' '.join(str(exc).split())}", "solve"
    except Exception as exc:  # noqa: BLE001 - counted and reported, never hidden
        tb = traceback.extract_tb(exc.__traceback__)[-1]
        where = f" at {tb.filename.rsplit('/', 1)[-1]}:{tb.lineno}" if tb else ""
        res.error = f"{type(exc).__name__}: {' '.join(str(exc).split())}{where}"
        res.error_kind = "unhandled"
    res.wall_time = time.perf_counter() - started
    return res


@dataclass
class StressResult:
    """Every episode's result under both terminal settings, and the table of counts."""

    campaign: Campaign
    results: list[EpisodeResult]
    wall_time: float = 0.0  # [s]

    def of(self, terminal: bool) -> list[EpisodeResult]:
        return [r for r in self.results if r.terminal == terminal]

    def counts(self, terminal: bool) -> dict[str, Any]:
        rs = self.of(terminal)
        ok = [r for r in rs if not r.error]
        causes: Counter[str] = Counter()
        for r in ok:
            causes.update(r.causes)
        return {
            "episodes": len(rs),
            "qps_solved": sum(r.ticks for r in ok),
            "infeasible_qps": sum(r.infeasible for r in ok),
            "infeasible_by_cause": {c: causes.get(c, 0) for c in CAUSES},
            "infeasible_by_mode": {
                mode: sum(r.infeasible for r in ok if r.episode.double_support_zmp == mode)
                for mode in ("previous-foot", "midpoint")
            },
            "degraded_samples": sum(r.degraded for r in ok),
            "recovered_samples": sum(r.recovered for r in ok),
            "episodes_degraded": sum(r.degraded > 0 for r in ok),
            "episodes_ground_exceeded": sum(r.ground_exceeded > 0 for r in ok),
            "episodes_ground_exceeded_unknown_drop": sum(
                r.ground_exceeded > 0 and r.episode.friction_event == "unknown" for r in ok
            ),
            "worst_violation": max((r.worst_violation for r in ok), default=0.0),
            "solve_errors": sum(r.error_kind == "solve" for r in rs),
            "unhandled_exceptions": sum(r.error_kind == "unhandled" for r in rs),
            "pushes": self.pushes(terminal),
        }

    def pushes(self, terminal: bool) -> dict[str, dict[str, Any]]:
        """Per speed and direction: largest impulse survived, smallest not [N s]."""
        out = {}
        for v in self.campaign.speeds:
            for d in PUSH_DIRECTIONS:
                rs = [
                    r
                    for r in self.of(terminal)
                    if r.episode.vx == v
                    and r.episode.push_direction == d
                    and r.episode.friction_event != "unknown"
                    and not r.error
                ]
                won = [r.episode.impulse_size for r in rs if r.survived]
                lost = [r.episode.impulse_size for r in rs if not r.survived]
                out[f"{v:g} {d}"] = {
                    "speed": v,
                    "direction": d,
                    "episodes": len(rs),
                    "survived": len(won),
                    "largest_survived": max(won, default=float("nan")),
                    "smallest_failed": min(lost, default=float("nan")),
                }
        return out

    @property
    def unhandled(self) -> list[EpisodeResult]:
        return [r for r in self.results if r.error_kind == "unhandled"]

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
        row("episodes with a degraded sample", "episodes_degraded")
        row("episodes with RCoF > real ground mu", "episodes_ground_exceeded")
        row("  of which with an unknown drop", "episodes_ground_exceeded_unknown_drop")
        rows.append(
            ("largest violation [m or m/s^2]", f"{off['worst_violation']:.3g}",
             f"{on['worst_violation']:.3g}")
        )  # fmt: skip
        row("solve errors (softened QP failed)", "solve_errors")
        row("unhandled exceptions", "unhandled_exceptions")
        for key, p_off in off["pushes"].items():
            v, d = key.split()
            label = f"push at {v} m/s, {d} [N s]"
            rows.append((label, _push(p_off), _push(on["pushes"][key])))
        w = max(len(r[0]) for r in rows)
        head = (
            f"slipwalk stress: seed {c.seed}, {c.episodes} episodes of {c.duration:g} s, "
            f"each without and with the terminal constraint ({self.wall_time:.1f} s)"
        )
        lines = [head, f"{'':{w}}  {'terminal off':>16}  {'terminal on':>16}"]
        lines += [f"{a:{w}}  {b:>16}  {d:>16}" for a, b, d in rows]
        lines.append(
            "push: largest impulse survived / smallest not survived, episodes without an "
            "unknown drop ('none': no push survived, '-': none failed);\n"
            "  survived = no degraded sample and RCoF <= ground mu from the push on"
        )
        return "\n".join(lines)

    def to_dict(self) -> dict[str, Any]:
        """Plain data for JSON; NaN (nothing survived, nothing failed) becomes None."""
        return json_safe(
            {
                "campaign": asdict(self.campaign),
                "wall_time_s": self.wall_time,
                "summary": {"terminal_off": self.counts(False), "terminal_on": self.counts(True)},
                "unhandled": [
                    {
                        "episode": r.episode.index,
                        "seed": r.episode.seed,
                        "terminal": r.terminal,
                        "error": r.error,
                    }
                    for r in self.unhandled
                ],  # fmt: skip
                "episodes": [r.to_dict() for r in self.results],
            }
        )


def _push(p: dict[str, Any]) -> str:
    if not p["episodes"]:
        return "no episode"
    won, lost = p["largest_survived"], p["smallest_failed"]
    a = "none" if math.isnan(won) else f"{won:.0f}"
    b = "-" if math.isnan(lost) else f"{lost:.0f}"
    return f"{a} / {b}"


def run(campaign: Campaign | None = None) -> StressResult:
    """Run every episode of ``campaign`` without and with the terminal constraint."""
    campaign = campaign if campaign is not None else Campaign()
    if not isinstance(campaign, Campaign):
        raise ParameterError("campaign", campaign, "a stress.Campaign")
    started = time.perf_counter()
    mpcs: dict = {}  # one controller (and its precomputation) per parameter set
    results = []
    for i, seed in enumerate(campaign.seeds()):
        ep = campaign.episode(i, int(seed))
        for terminal in (False, True):
            results.append(run_episode(ep, terminal, mpcs))
    return StressResult(campaign, results, time.perf_counter() - started)


__all__ = ["Campaign", "Episode", "EpisodeResult", "StressResult", "run", "run_episode"]
