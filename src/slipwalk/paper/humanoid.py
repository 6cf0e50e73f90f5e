"""The headline humanoid experiment: Talos walks the Talos version of scenario 2 with
the friction-aware pattern and with the friction-blind one (delta = 0, no friction
rows), on the scenario's own floor, in MuJoCo (``slipwalk[humanoid]``)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..output import write_csv
from ..physics.validation import friction_blind, worst_contact
from ..scenario import Scenario, load, simulate
from .experiment import PatternPair

SCENARIO = "talos-s2"
EXPECTED_SLIP = 2e-3  # [m] issue 11: the friction-aware walk slips less than this in total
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
                    "min_cop_margin_mm": _mm(s["min_cop_margin"]),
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
            ("min_cop_margin_mm", "min CoP margin [mm]"),
            ("max_dcm_error_mm", "max DCM error [mm]"),
            ("fell", "fell"),
            ("fall_time", "when [s]"),
            ("fall_reason", "cause"),
        )

    @property
    def verdict(self) -> tuple[bool, str]:
        """Issue 11's expectation: (a) the friction-aware walk ends without a fall and
        slips less than 2 mm in all; (b) the friction-blind one slips at least ten times
        more, or falls."""
        a, b = self.aware.summary(), self.blind.summary()
        ok_a = not a["fell"] and a["total_slip"] < EXPECTED_SLIP
        ok_b = b["fell"] or b["total_slip"] >= EXPECTED_FACTOR * a["total_slip"]
        fa = f"fell at {a['fall_time']:.2f} s" if a["fell"] else "walked to the end"
        fb = f"fell at {b['fall_time']:.2f} s" if b["fell"] else "walked to the end"
        return ok_a and ok_b, (
            f"friction-aware: {fa}, total slip {_mm(a['total_slip']):g} mm (expected: no fall, "
            f"below {_mm(EXPECTED_SLIP):g} mm); friction-blind: {fb}, total slip "
            f"{_mm(b['total_slip']):g} mm (expected: {EXPECTED_FACTOR:g} times more, or a fall)"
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


def talos_experiment(
    scenario: Scenario | str = SCENARIO,
    solver: str = "daqp",
    params: Any = None,
    frames: bool = True,
    progress: bool | None = None,
) -> TalosExperiment:
    """Both patterns of ``scenario`` walked by its robot on its own floor; with
    ``frames``, two frames a second of each (skipped, with a note, without OpenGL)."""
    from ..physics.humanoid import RenderingError, VideoRecorder, walk
    from ..physics.replay import floor_of

    s = load(scenario) if isinstance(scenario, (str, Path)) else scenario
    reps, shots, note = [], {}, ""
    for name, x in (("friction-aware", s), ("friction-blind (delta=0)", friction_blind(s))):
        rec = None
        if frames and not note:  # the floor tinted by its friction; the strip says the time
            rec = VideoRecorder(2.0, 320, 240, floor=floor_of(s, None), overlay=False)
        run = simulate(x, solver=solver)
        try:
            reps.append(walk(run, None, None, params, rec, progress))
        except RenderingError as exc:
            note = str(exc)
            rec = None
            reps.append(walk(run, None, None, params, None, progress))
        if rec is not None:
            shots[name] = (rec.frames, rec.times)
            rec.close()
    return TalosExperiment(reps[0], reps[1], float(min(s.real_ground.mu)), shots, note)


def experiment_rows_csv(exp: TalosExperiment, path: str | Path) -> Path:
    rows = exp.table_rows()
    return write_csv(path, {k: [r[k] for r in rows] for k in rows[0]})


__all__ = ["SCENARIO", "TalosExperiment", "experiment_rows_csv", "talos_experiment"]
