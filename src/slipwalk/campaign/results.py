"""A robot campaign's records, summed by category, against the campaign's targets.

[`Summary`][slipwalk.campaign.results.Summary] takes the
[`RobotRecord`][slipwalk.campaign.robot.RobotRecord] dicts one at a time, in episode order
(memory flat); its table and its plain data depend only on the records, never on how many
workers made them or how long they took (the CPU time is reported apart).
"""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .robot import COMMANDS, KNOWN_FLOORS, PUSH_LIMIT, SLIP_LIMIT, UNKNOWN_FLOORS, RobotCampaign

UNKNOWN_SLIP = 30e-3  # [m] the most an unknown-floor episode may slip with the estimator
UNKNOWN_SHARE = 0.1  # [-] and at most this share of the same walk without it


def _eligible(r: dict[str, Any]) -> bool:
    """In the campaign's "no fall" target: a plan feasible on the LIPM alone and a push
    within PUSH_LIMIT of its bound."""
    return bool(r["lipm_feasible"]) and r["push_fraction"] <= PUSH_LIMIT


def _number(x: Any) -> float:
    """A record's usage, 0 where it has none (NaN, None, a journal from before the key)."""
    return 0.0 if x is None or math.isnan(x) else float(x)


def _ok(r: dict[str, Any]) -> bool:
    return not r["error"]


@dataclass
class _Group:
    """The sums of one row of the table."""

    episodes: int = 0
    falls: int = 0
    eligible: int = 0
    eligible_falls: int = 0
    slips: list[float] = field(default_factory=list)  # [m] total slip per episode
    over_slip: int = 0  # total slip >= SLIP_LIMIT
    cone: float = 0.0  # the largest cone usage outside touch-down (lift-offs counted)
    cone_over: int = 0  # episodes with max_cone_usage > 1, or in a lift-off window
    liftoff_over: int = 0  # of those, the ones above 1 in lift-off windows alone
    errors: int = 0

    def add(self, r: dict[str, Any]) -> None:
        self.episodes += 1
        if not _ok(r):
            self.errors += 1
            return
        self.falls += bool(r["fell"])
        if _eligible(r):
            self.eligible += 1
            self.eligible_falls += bool(r["fell"])
        slip = float(r["total_slip"])
        self.slips.append(slip)
        self.over_slip += slip >= SLIP_LIMIT
        cone, lift = (_number(r.get(k)) for k in ("max_cone_usage", "max_liftoff_cone_usage"))
        self.cone = max(self.cone, cone, lift)
        # the target leaves out touch-down, not lift-off: counted, said apart
        self.cone_over += cone > 1.0 or lift > 1.0
        self.liftoff_over += cone <= 1.0 < lift

    def row(self) -> dict[str, Any]:
        s = np.array(self.slips) if self.slips else np.zeros(1)
        return {
            "episodes": self.episodes,
            "falls": self.falls,
            "eligible": self.eligible,
            "eligible_falls": self.eligible_falls,
            "slip_median_mm": float(np.median(s)) * 1e3,
            "slip_p99_mm": float(np.percentile(s, 99)) * 1e3,
            "slip_max_mm": float(np.max(s)) * 1e3,
            "slip_over_2mm": self.over_slip,
            "max_cone_usage": self.cone,
            "cone_over_1": self.cone_over,
            "cone_over_1_liftoff": self.liftoff_over,
            "errors": self.errors,
        }


class Summary:
    """A campaign's counts by category, built one record at a time.

    Rows: every floor (``known even`` ... ``unknown regrip``), every command, the pushes
    (none, within ``PUSH_LIMIT``, beyond), the step timings, and all episodes.
    """

    def __init__(self, campaign: RobotCampaign) -> None:
        self.campaign = campaign
        keys = [f"known {f}" for f in KNOWN_FLOORS] + [f"unknown {f}" for f in UNKNOWN_FLOORS]
        keys += [f"command {c}" for c in COMMANDS]
        keys += ["push none", f"push <= {PUSH_LIMIT:g}", f"push > {PUSH_LIMIT:g}"]
        keys += ["timing fixed", "timing adaptive", "all"]
        self.groups = {k: _Group() for k in keys}
        self.falls: list[dict[str, Any]] = []  # every fall, with its cause
        self.errors: list[dict[str, Any]] = []
        self.unknown: list[dict[str, Any]] = []  # unknown floors: with / without estimator
        self.causes: Counter[str] = Counter()
        self.cpu_time = 0.0  # [s] the episodes' CPU time

    def add(self, r: dict[str, Any]) -> None:
        push = r["push_fraction"] if r["push_t"] is not None else None
        where = "push none" if push is None else (
            f"push <= {PUSH_LIMIT:g}" if push <= PUSH_LIMIT else f"push > {PUSH_LIMIT:g}"
        )  # fmt: skip
        for k in (r["category"], f"command {r['command']}", where, f"timing {r['timing']}", "all"):
            self.groups[k].add(r)
        self.cpu_time += float(r["cpu_time"])
        replay = self.campaign.command(f"--replay {r['index']}")
        if r["error"]:
            self.errors.append({"index": r["index"], "error": r["error"], "replay": replay})
            return
        if r["fell"]:
            cause = r["fall_cause"] or "unnamed"
            self.causes[cause.split(":")[0]] += 1
            self.falls.append(
                {
                    "index": r["index"], "category": r["category"], "command": r["command"],
                    "push_fraction": r["push_fraction"], "eligible": _eligible(r),
                    "fall_time": r["fall_time"], "fall_reason": r["fall_reason"],
                    "fall_cause": cause, "replay": replay,
                }
            )  # fmt: skip
        if not r["known_floor"]:
            without = r["without_slip"]
            self.unknown.append(
                {
                    "index": r["index"], "slip": r["total_slip"], "fell": r["fell"],
                    "without_slip": without, "without_fell": r["without_fell"],
                    "detections": r["detections"],
                }
            )  # fmt: skip

    def targets(self) -> dict[str, dict[str, Any]]:
        """Each target of the campaign: what it asks, what was measured, whether it held."""
        a = self.groups["all"]
        eligible_falls = a.eligible_falls
        known = [g for k, g in self.groups.items() if k.startswith("known ")]
        n_known = sum(len(g.slips) for g in known)
        under = sum(sum(s < SLIP_LIMIT for s in g.slips) for g in known)
        share = under / n_known if n_known else math.nan
        cone_over = sum(g.cone_over for g in known)
        liftoff_over = sum(g.liftoff_over for g in known)
        u = self.unknown
        fell = [x for x in u if x["fell"]]
        over = [x for x in u if not x["fell"] and x["slip"] > UNKNOWN_SLIP]
        above = [
            x for x in u
            if not x["fell"] and x["slip"] <= UNKNOWN_SLIP and x["without_slip"] is not None
            and x["slip"] > UNKNOWN_SHARE * x["without_slip"]
        ]  # fmt: skip
        # where the walk without the estimator slips less than a known floor may, a tenth
        # of it is below what a touch-down settles: said apart, still a miss
        held = sum(1 for x in above if x["without_slip"] < SLIP_LIMIT)
        bad = fell + over + above
        named = sum(1 for f in self.falls if not f["fall_cause"].startswith("unnamed"))
        return {
            "no fall when feasible": {
                "asks": f"0 falls among episodes with lipm_feasible and push <= {PUSH_LIMIT:g}",
                "measured": f"{eligible_falls} of {a.eligible}",
                "holds": eligible_falls == 0,
            },
            "known floors slip": {
                "asks": f"total slip under {SLIP_LIMIT * 1e3:g} mm in 99 % of known-floor episodes",
                "measured": f"{under} of {n_known} ({share:.1%})" if n_known else "none",
                "holds": bool(n_known) and share >= 0.99,
            },
            "cone holds": {
                "asks": "cone usage <= 1 outside touch-down in every known-floor episode",
                "measured": f"{cone_over} above 1 (largest {max(g.cone for g in known):.3f}; "
                f"{liftoff_over} of them only in a lift-off window)",
                "holds": cone_over == 0,
            },
            "unknown floors": {
                "asks": f"no fall, slip <= {UNKNOWN_SLIP * 1e3:g} mm and <= "
                f"{UNKNOWN_SHARE:g} x without the estimator",
                "measured": f"{len(bad)} of {len(u)} miss ({len(fell)} fell, {len(over)} "
                f"over {UNKNOWN_SLIP * 1e3:g} mm, {len(above)} above the share, {held} of "
                f"them where the walk without slips under {SLIP_LIMIT * 1e3:g} mm)",
                "holds": not bad,
            },
            "no exception": {
                "asks": "0 unhandled exceptions, 0 solve errors",
                "measured": f"{len(self.errors)}",
                "holds": not self.errors,
            },
            "falls named": {
                "asks": "every fall has a named cause",
                "measured": f"{named} of {len(self.falls)}",
                "holds": named == len(self.falls),
            },
        }

    def to_dict(self) -> dict[str, Any]:
        """Plain data: the rows, the targets, every fall and error (no timing: the same
        whatever the workers)."""
        return {
            "rows": {k: g.row() for k, g in self.groups.items() if g.episodes},
            "targets": self.targets(),
            "fall_causes": dict(sorted(self.causes.items())),
            "falls": self.falls,
            "errors": self.errors,
            "unknown": self.unknown,
        }

    def table(self) -> str:
        """The console table: one row per category, the targets, the falls."""
        c = self.campaign
        head = (
            f"slipwalk stress --robot {c.robot}: seed {c.seed}, {c.episodes} episodes, "
            f"{c.controller} control"
        )
        cols = ("episodes", "falls", "eligible falls", "slip p50 / p99 / max [mm]",
                "slip >= 2 mm", "max cone usage", "errors")  # fmt: skip
        rows = []
        for k, g in self.groups.items():
            if not g.episodes:
                continue
            d = g.row()
            rows.append((
                k, str(d["episodes"]), str(d["falls"]),
                f"{d['eligible_falls']} of {d['eligible']}",
                f"{d['slip_median_mm']:.2f} / {d['slip_p99_mm']:.2f} / {d['slip_max_mm']:.2f}",
                str(d["slip_over_2mm"]), f"{d['max_cone_usage']:.3f}", str(d["errors"]),
            ))  # fmt: skip
        w = [max(len(x) for x in col) for col in zip(("", *cols), *rows, strict=True)]
        fmt = lambda r: "  ".join(  # noqa: E731
            f"{x:<{w[0]}}" if i == 0 else f"{x:>{w[i]}}" for i, x in enumerate(r)
        )
        lines = [head, fmt(("", *cols))] + [fmt(r) for r in rows]
        lines.append("targets:")
        for name, t in self.targets().items():
            lines.append(
                f"  {'holds' if t['holds'] else 'MISSED'}  {name}: {t['asks']}: {t['measured']}"
            )
        if self.falls:
            lines.append("falls (cause; replay):")
            for f in self.falls:
                lines.append(
                    f"  episode {f['index']} ({f['category']}, {f['command']}, push "
                    f"{f['push_fraction']:.2f}) at {f['fall_time']:.2f} s: {f['fall_cause']}; "
                    f"{f['replay']}"
                )
        for e in self.errors:
            lines.append(f"  error in episode {e['index']}: {e['error']}; {e['replay']}")
        lines.append(
            f"eligible: lipm_feasible and push <= {PUSH_LIMIT:g} of its capture bound; slip: "
            "total over the walk; cone usage: "
            "the measured force ratio\n  over the controller's cone (margin x told mu), "
            "loaded ticks outside touch-down"
        )
        return "\n".join(lines)


__all__ = ["UNKNOWN_SHARE", "UNKNOWN_SLIP", "Summary"]
