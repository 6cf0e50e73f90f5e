"""The headline humanoid experiment: Talos walks the Talos version of scenario 2 with
the friction-aware pattern and with the friction-blind one (delta = 0, no friction
rows), on the scenario's own floor, in MuJoCo (``slipwalk[humanoid]``), the MPC in the
loop; and the same for every Talos scenario of `SCENARIOS` with both whole-body
controllers side by side ([`ControllerComparison`][slipwalk.paper.humanoid.ControllerComparison])."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..output import write_csv
from ..params import CONTROLLERS
from ..physics.validation import friction_blind, worst_contact
from ..scenario import Scenario, load
from .experiment import PatternPair, said

SCENARIO = "talos-s2"
SCENARIOS = ("talos-s2", "talos-slippery-patch", "talos-turn", "talos-turn-ice", "g1-walk")
EXPECTED_SLIP = 2e-3  # [m] issues 11, 17: the friction-aware walk slips less than this
EXPECTED_FACTOR = 10.0  # [-] and the friction-blind one at least this many times more


def _mm(x: float) -> float:
    return round(1e3 * x, 3) + 0.0  # no "-0"


def _rounded(x: float, digits: int) -> float | str:
    return round(x, digits) if math.isfinite(x) else ""  # "": not reached


@dataclass
class TalosExperiment(PatternPair):
    """Both Talos walks ([`HumanoidReplay`][slipwalk.physics.humanoid.HumanoidReplay] each) and,
    where an OpenGL backend exists, a few frames of each.

    Attributes:
        frames: pattern -> (frames (h, w, 3) uint8, times [s]); empty without OpenGL.
        note: why there are no frames, if there are none.
    """

    frames: dict[str, tuple[list[np.ndarray], list[float]]] = field(default_factory=dict)
    note: str = ""

    def plan_on_slippery(self, rep: Any) -> tuple[float, float]:
        """The plan's (the LIPM's) largest force ratio ``|c''| / g`` on the slippery floor
        and its mean forward speed there [m/s], for the walk ``rep``; NaN if the run ends
        before it reaches that floor."""
        run = rep.run
        ice = run["mu_ground"] <= self.slippery_mu + 1e-9
        if not ice.any():
            return math.nan, math.nan
        ratio = float(np.hypot(run["rcof_x"], run["rcof_y"])[ice].max())
        return ratio, float(np.mean(run["com_vx"][ice]))

    def table_rows(self) -> list[dict[str, Any]]:
        """One row per pattern; lengths in mm. Every column is the robot's, measured in
        MuJoCo, except ``plan_ratio``: the plan's (LIPM) largest force ratio on the slippery
        floor."""
        rows = []
        for name, rep in self.replays:
            s = rep.summary()
            w = worst_contact(rep)
            slippery = rep.steps["mu"] <= self.slippery_mu + 1e-9
            rows.append(
                {
                    "pattern": name,
                    "plan_ratio": _rounded(self.plan_on_slippery(rep)[0], 3),
                    "total_slip_mm": _mm(s["total_slip"]),
                    "slip_on_slippery_mm": _mm(float(np.sum(rep.steps["slip"][slippery]))),
                    "impact_slip_mm": _mm(s["impact_slip"]),
                    "worst_ratio": round(w["ratio"], 3),
                    "worst_ratio_mu": w["mu"],
                    "worst_usage": round(w["usage"], 3),
                    "min_cop_margin_mm": _mm(s["min_cop_margin_walking"]),
                    "start_cop_margin_mm": _mm(rep.min_cop_margin(first=True)),
                    "max_dcm_error_mm": _mm(s["max_dcm_error"]),
                    "fell": s["fell"],
                    "fall_time": round(s["fall_time"], 2) if s["fell"] else "",
                    "fall_reason": s["fall_reason"],
                    "walked_s": round(s["walked"], 2),
                }
            )
        return rows

    def columns(self) -> tuple[tuple[str, str], ...]:
        return (
            ("pattern", "pattern"),
            ("total_slip_mm", "total slip [mm]"),
            ("slip_on_slippery_mm", f"slip on mu {self.slippery_mu:g} [mm]"),
            ("impact_slip_mm", "of which touch-down [mm]"),
            ("plan_ratio", f"plan's force ratio on mu {self.slippery_mu:g} (LIPM)"),
            ("worst_ratio", "robot's worst force ratio (measured)"),
            ("worst_ratio_mu", "floor mu there"),
            ("min_cop_margin_mm", "min CoP margin after the first step [mm]"),
            ("start_cop_margin_mm", "first step's [mm]"),
            ("max_dcm_error_mm", "max DCM error [mm]"),
            ("fell", "fell"),
            ("fall_time", "when [s]"),
            ("fall_reason", "cause"),
        )

    @property
    def blind_asks(self) -> tuple[float, float]:
        """(the friction-blind plan's largest force ratio over the floor's friction under the
        robot, that ratio) over its walk: at most 1, the floor gives everything the blind
        plan asks, and nothing makes it slip more than the friction-aware one."""
        b = self.blind
        over = b.plan_ratio / b.mu
        k = int(np.argmax(over))
        return float(over[k]), float(b.plan_ratio[k])

    @property
    def floor_limits(self) -> bool:
        """Whether the floor limits the friction-blind plan anywhere (it asks more than the
        floor's friction somewhere): only then can it be expected to slip or fall."""
        return self.blind_asks[0] > 1.0

    @property
    def met(self) -> tuple[bool, bool | None]:
        """(a) the friction-aware walk ends without a fall and slips less than 2 mm in
        all; (b) the friction-blind one slips at least ten times more, or falls; None where
        the floor never limits the blind plan (no expectation:
        [`floor_limits`][slipwalk.paper.humanoid.TalosExperiment.floor_limits])."""
        a, b = self.aware.summary(), self.blind.summary()
        ok_a = not a["fell"] and a["total_slip"] < EXPECTED_SLIP
        ok_b = b["fell"] or b["total_slip"] >= EXPECTED_FACTOR * a["total_slip"]
        return ok_a, (ok_b if self.floor_limits else None)

    @property
    def blind_asks_text(self) -> str:
        """``asks at most 0.14, 25 % of the floor's mu``."""
        share, ratio = self.blind_asks
        return f"asks at most {ratio:.2f}, {100 * share:.0f} % of the floor's mu"

    @property
    def blind_note(self) -> str:
        """What the blind column shows where nothing is expected of it."""
        return f"n/a: {self.blind_asks_text}"

    @property
    def verdict(self) -> tuple[bool, str]:
        """Issue 11's expectation, [`met`][slipwalk.paper.humanoid.TalosExperiment.met], and
        what was measured."""
        a, b = self.aware.summary(), self.blind.summary()
        ok_a, ok_b = self.met
        fa = f"fell at {a['fall_time']:.2f} s" if a["fell"] else "walked to the end"
        fb = f"fell at {b['fall_time']:.2f} s" if b["fell"] else "walked to the end"
        expected = (
            f"expected: {EXPECTED_FACTOR:g} times more, or a fall"
            if ok_b is not None
            else f"nothing expected: its plan {self.blind_asks_text}"
        )
        return ok_a and ok_b is not False, (
            f"friction-aware: {fa}, total slip {_mm(a['total_slip']):g} mm (expected: no fall, "
            f"below {_mm(EXPECTED_SLIP):g} mm); friction-blind: {fb}, total slip "
            f"{_mm(b['total_slip']):g} mm ({expected})"
        )

    def figure(self):
        from .. import plotting

        return plotting.humanoid_runs(
            self.replays, f"Talos in MuJoCo, {SCENARIO}: floor mu 0.56, then {self.slippery_mu:g}"
        )

    def strip(self):
        """The frame strip figure, or None without frames."""
        if not self.frames:
            return None
        from .. import plotting

        rows = []
        for n, rep in self.replays:  # the last frame is the fall's, when it fell
            label = f"{n}\nfell at {rep.fall_time:.2f} s" if rep.fell else n
            rows.append((label, *self.frames[n]))
        return plotting.frame_strip(rows)


def strip_camera(s: Scenario) -> tuple[tuple[float, float], float]:
    """A fixed camera for the frame strip: the middle of the walk the command asks for,
    from far enough to see all of it, so that a slide shows as the robot's place in the
    picture (a camera that follows the robot hides it)."""
    c = s.command
    stops = [*c.times[1:], s.duration]
    length = sum(vx * (b - a) for a, b, vx in zip(c.times, stops, c.vx, strict=True))
    return (s.start.x + length / 2, s.start.y), max(3.2, 1.3 * abs(length) + 1.5)


def talos_experiment(
    scenario: Scenario | str = SCENARIO,
    solver: str = "daqp",
    params: Any = None,
    frames: bool = True,
    progress: bool | None = None,
    controller: str | None = None,
) -> TalosExperiment:
    """Both patterns of ``scenario`` walked by its robot on its own floor, the MPC in the
    loop, with ``controller`` (default: the scenario's ``[robot] controller``); with
    ``frames``, two frames a second of each (skipped, with a note, without OpenGL)."""
    from ..physics.humanoid import RenderingError, VideoRecorder, walk
    from ..physics.replay import floor_of

    s = load(scenario) if isinstance(scenario, (str, Path)) else scenario
    reps, shots, note = [], {}, ""
    lookat, distance = strip_camera(s)
    for name, x in (("friction-aware", s), ("friction-blind (delta=0)", friction_blind(s))):
        rec = None
        if frames and not note:  # the floor tinted by its friction; the strip says the time
            rec = VideoRecorder(
                2.0, 320, 240, floor=floor_of(s, None), overlay=False, lookat=lookat,
                distance=distance,
            )  # fmt: skip
        try:
            reps.append(walk(x, None, None, params, rec, progress, solver, controller))
        except RenderingError as exc:
            note = str(exc)
            rec = None
            reps.append(walk(x, None, None, params, None, progress, solver, controller))
        if rec is not None:
            shots[name] = (rec.frames, rec.times)
            rec.close()
    return TalosExperiment(reps[0], reps[1], float(min(s.real_ground.mu)), shots, note)


@dataclass
class ControllerComparison:
    """Every humanoid scenario (Talos' and G1's) walked friction-aware and friction-blind
    by each whole-body controller (issue 17, items 6 and 7).

    Attributes:
        pairs: (scenario, controller) -> its [`TalosExperiment`][slipwalk.paper.humanoid.TalosExperiment].
    """

    pairs: dict[tuple[str, str], TalosExperiment]

    def table_rows(self) -> list[dict[str, Any]]:
        """One row per scenario and controller; lengths in mm."""
        rows = []
        for (name, controller), exp in self.pairs.items():
            a, b = exp.aware.summary(), exp.blind.summary()
            ok_a, ok_b = exp.met
            rows.append({
                "scenario": name,
                "controller": controller,
                "aware_slip_mm": _mm(a["total_slip"]),
                "aware_fell": a["fell"],
                "blind_slip_mm": _mm(b["total_slip"]),
                "blind_fell": round(b["fall_time"], 2) if b["fell"] else False,
                "aware_met": ok_a,
                "blind_met": ok_b if ok_b is not None else exp.blind_note,
                "cpu_over_physics": _rounded(a["cpu_over_physics"], 1),
            })  # fmt: skip
        return rows

    def table(self) -> Any:
        """(header, rows) as text."""
        cols = (
            ("scenario", "scenario"), ("controller", "controller"),
            ("aware_slip_mm", "aware: total slip [mm]"), ("aware_fell", "fell"),
            ("blind_slip_mm", "blind: total slip [mm]"), ("blind_fell", "fell at [s]"),
            ("aware_met", "aware < 2 mm, no fall"), ("blind_met", "blind 10x or falls"),
            ("cpu_over_physics", "aware: CPU over bare physics"),
        )  # fmt: skip
        rows = [[_text(r[k]) for k, _ in cols] for r in self.table_rows()]
        return [h for _, h in cols], rows

    @property
    def verdict(self) -> tuple[bool, str]:
        """Whether the torque controller met both expectations on every scenario, and
        which rows did not."""
        missed = [
            f"{n} ({c}: {' and '.join(w for w, ok in zip(('aware', 'blind'), exp.met) if ok is False)})"
            for (n, c), exp in self.pairs.items()
            if c == "torque" and False in exp.met
        ]
        free = sorted({n for (n, c), exp in self.pairs.items() if exp.met[1] is None})
        where = (
            f" (of the blind walk nothing is expected on {', '.join(free)}: the floor gives "
            "all its plan asks)"
            if free
            else ""
        )
        return not missed, (
            f"torque control met every expectation on every scenario{where}" if not missed
            else "missed on " + ", ".join(missed) + where
        )  # fmt: skip

    @property
    def verdict_line(self) -> str:
        """The verdict as every output says it ([`said`][slipwalk.paper.experiment.said])."""
        return said(self.verdict)


def _text(v: Any) -> str:
    return "yes" if v is True else "no" if v is False else str(v)


def compare_controllers(
    scenarios: tuple[str, ...] = SCENARIOS,
    controllers: tuple[str, ...] = CONTROLLERS,
    solver: str = "daqp",
    progress: bool | None = None,
    done: dict[tuple[str, str], TalosExperiment] | None = None,
    jobs: int = 1,
) -> ControllerComparison:
    """[`ControllerComparison`][slipwalk.paper.humanoid.ControllerComparison] of ``scenarios``
    x ``controllers`` (walks already in ``done`` are not walked again), in ``jobs`` processes
    ([`fork_map`][slipwalk.paper.workers.fork_map]: the same walks as one process walks)."""
    return humanoid_experiments(scenarios, controllers, solver, progress, done, jobs)[1]


def humanoid_experiments(
    scenarios: tuple[str | Scenario, ...] = SCENARIOS,
    controllers: tuple[str, ...] = CONTROLLERS,
    solver: str = "daqp",
    progress: bool | None = None,
    done: dict[tuple[str, str], TalosExperiment] | None = None,
    jobs: int = 1,
    headline: bool = False,
    walked: Callable[[int], Any] | None = None,
) -> tuple[TalosExperiment | None, ControllerComparison]:
    """With ``headline``, the headline experiment (`SCENARIO` with its frames,
    [`talos_experiment`][slipwalk.paper.humanoid.talos_experiment]), and every pair of
    ``scenarios`` x ``controllers`` walked friction-aware and friction-blind, in ``jobs``
    forked processes; ``walked(i)`` is called as each experiment is done.

    The headline walk is also the comparison's (`SCENARIO`, its controller); a process that
    has rendered before walks it itself (a forked one could not render).
    """
    from ..physics.humanoid.render import rendered_here
    from .workers import fork_map

    named = {(s if isinstance(s, str) else s.name): s for s in scenarios}
    pairs = dict(done or {})
    todo = [(n, c) for n in named for c in controllers if (n, c) not in pairs]
    frames_here = headline and jobs > 1 and rendered_here()
    if headline:
        default = load(SCENARIO).params.robot.controller
        todo = [pair for pair in todo if pair != (SCENARIO, default)]
    specs: list[tuple[str | Scenario, str, bool, bool | None, str | None]] = [
        (named[n], solver, False, progress, c) for n, c in todo
    ]
    if headline and not frames_here:
        specs.insert(0, (SCENARIO, solver, True, progress, None))
    results = fork_map(_experiment, specs, jobs, walked)
    if frames_here:
        results.insert(0, _experiment((SCENARIO, solver, True, progress, None)))
    head = results.pop(0) if headline else None
    if head is not None:
        pairs[(SCENARIO, head.aware.controller)] = head
    pairs.update(zip(todo, results, strict=True))
    comparison = ControllerComparison({(n, c): pairs[(n, c)] for n in named for c in controllers})
    return head, comparison


def _experiment(
    spec: tuple[str | Scenario, str, bool, bool | None, str | None],
) -> TalosExperiment:
    """``talos_experiment(scenario, solver, frames=, progress=, controller=)`` of ``spec``."""
    name, solver, frames, progress, controller = spec
    return talos_experiment(name, solver, None, frames, progress, controller=controller)


def experiment_rows_csv(exp: TalosExperiment, path: str | Path) -> Path:
    rows = exp.table_rows()
    return write_csv(path, {k: [r[k] for r in rows] for k in rows[0]})


__all__ = [
    "SCENARIO",
    "SCENARIOS",
    "ControllerComparison",
    "TalosExperiment",
    "compare_controllers",
    "experiment_rows_csv",
    "humanoid_experiments",
    "talos_experiment",
]
