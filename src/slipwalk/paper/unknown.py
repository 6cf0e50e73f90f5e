"""Unknown floors (issue 18): one scenario walked three ways in MuJoCo, the friction known
in advance (the oracle), unknown, and unknown but estimated on line from the contacts.

One row per robot (`ROBOTS`): its scenario and the function that walks it. The
point-mass biped walks [`slipwalk.physics.replay.replay`][slipwalk.physics.replay.replay],
Talos [`slipwalk.physics.humanoid.walk`][slipwalk.physics.humanoid.walk] (the torque
controller; its loop hands the estimator the soles' measured forces and velocities, and its
cones use the estimate).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..estimation import Estimation
from ..physics.estimate import summary as estimate_summary
from ..physics.replay import contacts, replay, stance_sides
from ..scenario import Scenario, load
from .tables import Table

CASES = ("oracle", "unknown", "estimated")


def _point_mass(s: Scenario, solver: str) -> Any:
    return replay(s, None, None, solver)


def _humanoid(s: Scenario, solver: str) -> Any:
    from ..physics.humanoid import walk  # slipwalk[humanoid]

    return walk(s, solver=solver, progress=False)


@dataclass(frozen=True)
class Robot:
    """A row of the experiment: who walks, which scenario, the target.

    Attributes:
        name: shown in the table and the figure.
        scenario: the bundled scenario (its ``ground`` and ``ground_patch`` the real floor,
            its ``schedule`` the prior).
        walk: ``walk(scenario, solver)`` -> a replay with ``summary()``, ``steps`` ...
        max_slip: [m] the target: total slip with estimation at most this, no fall.
    """

    name: str
    scenario: str
    walk: Callable[[Scenario, str], Any]
    max_slip: float  # [m]


ROBOTS: dict[str, Robot] = {
    "point-mass": Robot("point-mass biped", "unknown-ice", _point_mass, 0.020),
    "talos": Robot("Talos", "talos-unknown-ice", _humanoid, 0.030),
}
EXPECTED_FACTOR = 10.0  # [-] estimated slips at most a tenth of unknown (or unknown falls)


def oracle(s: Scenario) -> Scenario:
    """``s`` with the real floor told to the MPC in advance (no estimation)."""
    return dataclasses.replace(
        s, name=f"{s.name}-oracle", friction=s.real_ground, ground=None,
        terrain=s.real_terrain, ground_patches=(), estimation=Estimation(),
    )  # fmt: skip


def unknown(s: Scenario) -> Scenario:
    """``s`` as it is, its friction not estimated: the MPC trusts what it is told."""
    return dataclasses.replace(
        s, name=f"{s.name}-unknown", estimation=dataclasses.replace(s.estimation, mode="off")
    )


def estimated(s: Scenario) -> Scenario:
    """``s`` with the friction estimated on line."""
    return dataclasses.replace(
        s, name=f"{s.name}-estimated", estimation=dataclasses.replace(s.estimation, mode="online")
    )


def _mm(x: float) -> float:
    return round(1e3 * x, 3) + 0.0


@dataclass
class UnknownFloorExperiment:
    """The walks of every robot: robot name -> case (``oracle``, ``unknown``,
    ``estimated``) -> its replay."""

    walks: dict[str, dict[str, Any]] = field(default_factory=dict)
    robots: dict[str, Robot] = field(default_factory=dict)

    def table_rows(self) -> list[dict[str, Any]]:
        """One row per robot and case; lengths in mm."""
        out = []
        for key, cases in self.walks.items():
            for case in CASES:
                rep = cases[case]
                s = rep.summary()
                row = {
                    "robot": self.robots[key].name,
                    "walk": case,
                    "total_slip_mm": _mm(s["total_slip"]),
                    "fell": s["fell"],
                    "max_com_error_mm": _mm(s["max_com_error"]),
                    "mean_speed_last_3s": round(_speed(rep, 3.0), 3),
                    "detection_delay_ms": "",
                    "slip_before_detection_mm": "",
                    "slip_after_detection_mm": "",
                    "final_mu_estimate": "",
                    "final_mu": round(_final_mu(rep), 4),
                }
                if getattr(rep, "estimate", None) is not None:
                    e = estimate_summary(rep.estimate, rep, contacts(rep.run))
                    delay = e["detection_delay"]
                    row["detection_delay_ms"] = "" if math.isnan(delay) else round(1e3 * delay, 1)
                    row["slip_before_detection_mm"] = _mm(e["slip_before_detection"])
                    row["slip_after_detection_mm"] = _mm(e["slip_after_detection"])
                    row["final_mu_estimate"] = round(e["final_mu_estimate"], 4)
                out.append(row)
        return out

    COLUMNS = (
        ("robot", "robot"),
        ("walk", "friction"),
        ("total_slip_mm", "total slip [mm]"),
        ("fell", "fell"),
        ("slip_before_detection_mm", "slip before detection [mm]"),
        ("slip_after_detection_mm", "after [mm]"),
        ("detection_delay_ms", "first slip to detection [ms]"),
        ("final_mu_estimate", "last mu_estimate"),
        ("final_mu", "real mu there"),
        ("mean_speed_last_3s", "speed, last 3 s [m/s]"),
        ("max_com_error_mm", "max CoM error [mm]"),
    )

    def table(self) -> Table:
        rows = [[_fmt(r[k]) for k, _ in self.COLUMNS] for r in self.table_rows()]
        return [h for _, h in self.COLUMNS], rows

    @property
    def verdict(self) -> tuple[bool, str]:
        """Issue 18's target per robot: with estimation no fall and a total slip of at most
        its ``max_slip``, and at most a tenth of the unknown walk's (or that one falls)."""
        ok, parts = True, []
        for key, cases in self.walks.items():
            robot = self.robots[key]
            a, b = cases["estimated"].summary(), cases["unknown"].summary()
            good = (
                not a["fell"]
                and a["total_slip"] <= robot.max_slip
                and (b["fell"] or a["total_slip"] <= b["total_slip"] / EXPECTED_FACTOR)
            )
            ok = ok and good
            fb = f"fell at {b['fall_time']:.2f} s" if b["fell"] else "walked to the end"
            fa = f"fell at {a['fall_time']:.2f} s" if a["fell"] else "no fall"
            parts.append(
                f"{robot.name}: estimated {fa}, total slip {_mm(a['total_slip']):g} mm "
                f"(expected: no fall, at most {_mm(robot.max_slip):g} mm and a tenth of "
                f"unknown's); unknown {fb}, {_mm(b['total_slip']):g} mm"
            )
        return ok, "; ".join(parts)

    def figure(self):
        """The experiment's figure
        ([`slipwalk.plotting.unknown_floor`][slipwalk.plotting.unknown_floor])."""
        from .. import plotting

        rows = [(self.robots[k].name, cases) for k, cases in self.walks.items()]
        names = ", ".join(self.robots[k].scenario for k in self.walks)
        return plotting.unknown_floor(
            rows, f"Unknown floor ({names}): friction known in advance, unknown, and "
            "estimated on line from the contacts",
        )  # fmt: skip


def _fmt(v: Any) -> str:
    if isinstance(v, float):
        return f"{v:.3g}" if abs(v) < 1000 else f"{v:.0f}"
    return str(v)


def _speed(rep: Any, window: float) -> float:
    """[m/s] the measured forward CoM speed, mean over the last ``window`` [s]."""
    t = rep.t
    return float(np.mean(rep.dcom[t >= t[-1] - window, 0]))


def _final_mu(rep: Any) -> float:
    """The real floor's friction under the stance sole at the last tick."""
    side = stance_sides(rep.run, rep.t[-1:])[0]
    return float(rep.mu_feet[side][-1])


def unknown_floor_experiment(
    robots: tuple[str, ...] = tuple(ROBOTS), solver: str = "daqp", jobs: int = 1
) -> UnknownFloorExperiment:
    """Each robot of ``robots`` (keys of `ROBOTS`) walks its scenario three ways, the walks
    in ``jobs`` processes ([`fork_map`][slipwalk.paper.workers.fork_map]: the same walks as
    one process walks)."""
    from .workers import fork_map

    exp = UnknownFloorExperiment(robots={k: ROBOTS[k] for k in robots})
    specs = [
        (key, make(load(ROBOTS[key].scenario)), solver)
        for key in robots
        for make in (oracle, unknown, estimated)
    ]
    # the slowest (a humanoid's) first, so that the last walk to start is a short one
    order = sorted(range(len(specs)), key=lambda i: ROBOTS[specs[i][0]].walk is _point_mass)
    walked = fork_map(_walk, [specs[i] for i in order], jobs)
    replays = dict(zip(order, walked, strict=True))
    for i, (key, _, _) in enumerate(specs):
        exp.walks.setdefault(key, {})[CASES[i % len(CASES)]] = replays[i]
    return exp


def _walk(spec: tuple[str, Scenario, str]) -> Any:
    key, scenario, solver = spec
    return ROBOTS[key].walk(scenario, solver)


__all__ = [
    "CASES",
    "ROBOTS",
    "Robot",
    "UnknownFloorExperiment",
    "estimated",
    "oracle",
    "unknown",
    "unknown_floor_experiment",
]
