"""The walks a trial is made of: the floors drawn for a friction bin, one walk of a floor
with a command and a set of weights (or a weight table), and what is kept of it.

A floor is what the stress campaigns draw, within the bin: the friction the MPC is told,
maybe an unknown drop below it (the floor is ``1 - e`` times what it is told from a
time on, the MPC not told) and maybe a push on the CoM. The point mass walks on the LIPM
closed loop ([`simulate`][slipwalk.scenario.closed_loop.simulate]); it falls when a plan
degrades (ZMP or required friction outside what it was told), and its slip is the sliding
a sole would do where the required friction exceeds the real floor's: ``g (|c''|/g - mu)
T^2 / 2`` per sample, summed. A humanoid walks in MuJoCo under its whole-body controller
([`slipwalk.physics.humanoid.walk`][slipwalk.physics.humanoid.simulate.walk]): its falls,
total slip and cone usage are measured.
"""

from __future__ import annotations

import copy
import math
import time
import warnings
import zlib
from dataclasses import asdict, dataclass
from functools import cache
from typing import Any

import numpy as np

from ..errors import SlipwalkWarning
from ..params import GRAVITY
from ..scenario import load, parse
from ..scenario.closed_loop import Run, simulate
from ..scenario.shortfall import reached
from ..sweep.runner import controller
from .params import BASE, COMMANDS, TuneParams

TUNING, HELD_OUT = 0, 1  # the two streams of floors: a held-out floor is never tuned on


@dataclass(frozen=True)
class Floor:
    """One drawn floor.

    Attributes:
        mu: [-] the friction the MPC is told from t = 0.
        mu_later: [-] told from ``change_t`` on (a known change; equal to ``mu``: none).
        change_t: [s] when the known change comes.
        misestimate: [-] e of an unknown drop (0: the floor is what the MPC is told).
        drop_t: [s] when the unknown drop comes.
        push_t: [s] a push's time (None: no push); push: [m/s] its CoM velocity change.
    """

    mu: float
    mu_later: float
    change_t: float
    misestimate: float
    drop_t: float
    push_t: float | None
    push: tuple[float, float]


def _rng(p: TuneParams, stream: int, index: int) -> np.random.Generator:
    entropy = [p.seed, zlib.crc32(p.robot.encode()), stream, index]
    return np.random.default_rng(np.random.SeedSequence(entropy))


def _grid(rng: np.random.Generator, lo: float, hi: float, T: float) -> float:
    return round(round(float(rng.uniform(lo, hi)) / T) * T, 10)


@cache
def _base(robot: str) -> tuple[dict[str, Any], float]:
    """The robot's base scenario as data, and its sample time [s]."""
    sc = load(BASE[robot])
    return sc.to_dict(), sc.params.gait.sample_time


def sample_time(p: TuneParams) -> float:
    return _base(p.robot)[1]


def draw_floor(
    p: TuneParams, rng: np.random.Generator, lo: float, hi: float, change: bool,
    drop: float | None = None, push: float | None = None,
) -> Floor:  # fmt: skip
    """A floor told ``mu`` in ``[lo, hi]`` (``change``: maybe a known change to a lower
    friction of the range, the table switching on line). ``drop``, ``push``: the unknown
    drop's ``e`` and the push's size [m/s] (0: none; None: drawn, each half the time)."""
    T = sample_time(p)
    mu = round(float(rng.uniform(lo, hi)), 4)
    later, change_t = mu, 0.0
    if change and rng.random() < 1 / 3:
        later = round(float(rng.uniform(p.friction[0], mu)), 4)
        change_t = _grid(rng, 1.5, p.duration - 2.0, T)
    if drop is None:
        drop = float(rng.uniform(*p.misestimate)) if rng.random() < 0.5 else 0.0
    e, drop_t = round(drop, 4), 0.0
    if e:
        drop_t = _grid(rng, 1.2, p.duration - 1.2, T)
    if push is None:
        push = float(rng.uniform(0, p.max_push)) if rng.random() < 0.5 else 0.0
    push_t, dv = None, (0.0, 0.0)
    if push > 0:
        push_t = _grid(rng, 2.0, p.duration - 2.0, T)
        a = float(rng.uniform(-math.pi, math.pi))
        dv = (round(push * math.cos(a), 4), round(push * math.sin(a), 4))
    return Floor(mu, later, change_t, e, drop_t, push_t, dv)


def tuning_floors(p: TuneParams, b: int) -> list[Floor]:
    """The floors every trial of bin ``b`` walks (the same for all: trials compare on
    them). As the stress campaign grows its pushes with the episode's rank, every bin
    covers the ranges: floor i has a push if i is odd, an unknown drop if i // 2 is odd,
    their sizes growing with their rank among the bin's up to ``max_push`` and the top
    of ``misestimate`` (with 4 floors or more, a bin has the largest of both)."""
    e = p.edges()
    rng = _rng(p, TUNING, b)
    pushes = [i for i in range(p.floors) if i % 2 == 1]
    drops = [i for i in range(p.floors) if (i // 2) % 2 == 1]
    lo, hi = p.misestimate
    out = []
    for i in range(p.floors):
        push = p.max_push * (pushes.index(i) + 1) / len(pushes) if i in pushes else 0.0
        drop = lo + (hi - lo) * (drops.index(i) + 1) / len(drops) if i in drops else 0.0
        out.append(draw_floor(p, rng, float(e[b]), float(e[b + 1]), False, drop, push))
    return out


def held_out_floors(p: TuneParams, n: int, seed: int) -> list[Floor]:
    """``n`` floors over the whole range, from a stream the tune never draws from, with
    known friction changes (the table switches bins on line)."""
    q = TuneParams(**{**asdict(p), "seed": seed})
    rng = _rng(q, HELD_OUT, 0)
    return [draw_floor(q, rng, *p.friction, change=True) for _ in range(n)]


def scenario_spec(
    p: TuneParams, floor: Floor, command: str, weights: tuple[float, float, float] | str
) -> dict[str, Any]:
    """The walk as scenario data: the robot's base scenario, this floor and command, and
    ``weights`` (beta, gamma, delta) or a weight table (a path or a bundled name)."""
    d = copy.deepcopy(_base(p.robot)[0])
    d["name"] = f"tune-{p.robot}-{command}"
    d["description"] = ""
    d["duration"] = p.duration
    vx, vy, wz = COMMANDS[p.robot][command]
    d["command"] = [{"t": 0.0, "vx": vx, "vy": vy, "wz": wz}]
    f = d["friction"]
    for key in ("patch", "ground", "ground_patch"):
        f.pop(key, None)
    told = [{"t": 0.0, "mu": floor.mu}]
    if floor.mu_later != floor.mu:
        told.append({"t": floor.change_t, "mu": floor.mu_later})
    f["schedule"] = told
    if floor.misestimate:
        real = []
        for t in sorted({0.0, floor.drop_t, *(e["t"] for e in told)}):
            mu = [e["mu"] for e in told if e["t"] <= t][-1]
            real.append(
                {"t": t, "mu": round(mu * (1 - floor.misestimate), 6) if t >= floor.drop_t else mu}
            )
        f["ground"] = real
    f["estimate"] = "off"
    d["mpc"]["velocity_tracking"] = p.velocity_tracking
    f.pop("adapt_delta", None)
    d.pop("push", None)
    if floor.push_t is not None:
        d["push"] = [{"t": floor.push_t, "dvx": floor.push[0], "dvy": floor.push[1]}]
    w = d["weights"]
    for key in ("beta", "gamma", "delta", "table"):
        w.pop(key, None)
    if isinstance(weights, str):
        w["table"] = weights
    else:
        w.update(zip(("beta", "gamma", "delta"), (float(x) for x in weights)))
    return d


def tracked(
    run: Run, asked: tuple[float, float, float]
) -> tuple[float, tuple[float, float, float]]:
    """The share of ``asked`` (vx, vy, wz) the walk reached: per asked component ``1 - |1 -
    reached / asked|`` (at least 0), their mean, over the whole strides after the first;
    and what was reached. 0 without a whole stride."""
    g = run.scenario.params.gait
    T, stride = g.sample_time, 2 * g.step_samples
    k1 = stride + (run.n - stride) // stride * stride
    if k1 <= stride:
        return 0.0, (math.nan, math.nan, math.nan)
    got = reached(run, stride * T, k1 * T)
    shares = [max(0.0, 1.0 - abs(1.0 - v / a)) for a, v in zip(asked, got) if a != 0]
    return float(np.mean(shares)), got


def lipm_slip(run: Run) -> float:
    """[m] the point mass's slip: ``g max(0, |c''|/g - mu_ground) T^2 / 2`` summed."""
    T = run.scenario.params.gait.sample_time
    need = np.hypot(run["rcof_x"], run["rcof_y"])
    return float(np.sum(np.maximum(0.0, need - run["mu_ground"])) * GRAVITY * T * T / 2)


def walk(
    p: TuneParams, floor: Floor, command: str, weights: tuple[float, float, float] | str
) -> dict[str, Any]:
    """One walk and what is kept of it: tracked share, reached (vx, vy, wz), fell, slip
    [m], max cone usage (NaN on the point mass), CPU time [s], the weight bins used."""
    cpu = time.process_time()
    sc = parse(scenario_spec(p, floor, command, weights), "<tune>")
    asked = COMMANDS[p.robot][command]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SlipwalkWarning)
        if p.humanoid:
            from ..physics.humanoid import walk as walk_humanoid

            rep = walk_humanoid(sc, progress=False)
            run, s = rep.run, rep.summary()
            fell, slip, cone = bool(rep.fell), float(s["total_slip"]), float(s["max_cone_usage"])
        else:
            mpc = None if sc.weight_table is not None else controller(sc.params)
            run = simulate(sc, mpc=mpc)
            fell = bool(run["degraded"].sum() > 0) or run.lost is not None
            slip, cone = lipm_slip(run), math.nan
    share, got = tracked(run, asked)
    bins = run.weight_bins
    return {
        "command": command,
        "vx": asked[0], "vy": asked[1], "wz": asked[2],
        "reached_vx": got[0], "reached_vy": got[1], "reached_wz": got[2],
        "tracked": share,
        "fell": fell, "slip": slip, "max_cone_usage": cone,
        "bins_used": "" if bins is None else " ".join(str(b) for b in sorted(set(bins.tolist()))),
        "cpu_s": time.process_time() - cpu,
    }  # fmt: skip


__all__ = [
    "HELD_OUT", "TUNING", "Floor", "draw_floor", "held_out_floors", "lipm_slip",
    "scenario_spec", "tracked", "tuning_floors", "walk",
]  # fmt: skip
