"""Scenario files written back: a [`Scenario`][slipwalk.scenario.definition.Scenario] as commented
TOML that loads to the same scenario, value for value (floats are written with ``repr``, which
round-trips).

Used by ``slipwalk init`` (a bundled scenario with every default spelled out) and by the
stress campaign's ``--export`` (an episode as a file that ``slipwalk run`` replays bit for
bit). The layout follows [`Scenario.to_dict`][slipwalk.scenario.definition.Scenario.to_dict]; a key
without an entry in `COMMENTS` is written without a comment.
"""

from __future__ import annotations

import json
import math
from typing import Any

from .definition import Scenario

# dotted key -> comment (unit first, in brackets, as in the bundled files)
COMMENTS: dict[str, str] = {
    "duration": "[s] a multiple of the sample time",
    "robot.model": 'the robot that walks it ("talos", "g1"); fills the keys it is not given',
    "robot.com_height": "[m] constant CoM height h of the LIPM",
    "robot.foot_length": "[m] sole length (x): the ZMP box",
    "robot.foot_width": "[m] sole width (y)",
    "robot.mass": "[kg] turns push impulses into velocity changes",
    "robot.controller": 'a humanoid\'s whole-body control: "torque" or "position" (IK)',
    "robot.friction_margin": "[-] torque control: contact cones at the mu told times this",
    "robot.momentum_length": "[m] limbs' angular momentum m l c': the LIPM is com_height + l long",
    "robot.zmp_margin": "[m] the plan's ZMP stays this far inside the sole's edges",
    "robot.toe_margin": "[m] and this much farther from the toe (what the ankle cannot carry)",
    "gait.sample_time": "[s] T",
    "gait.single_support": "[s] a multiple of T",
    "gait.double_support": "[s] a multiple of T",
    "gait.horizon": "[samples] N",
    "gait.footsteps": "[-] m, planned footsteps",
    "gait.max_step_length": "[m] |x - x_stance|",
    "gait.min_step_width": "[m] lateral distance between feet centres, lower bound",
    "gait.max_step_width": "[m] upper bound",
    "gait.double_support_zmp": '"previous-foot" (the paper), "midpoint" or "transfer"',
    "gait.max_step_yaw": "[rad] |yaw of a foot - yaw of the foot it is placed from|",
    "gait.min_single_support": '[s] step_timing = "adaptive": shortest single support',
    "gait.max_single_support": '[s] step_timing = "adaptive": longest single support',
    "gait.min_double_support": '[s] step_timing = "adaptive": shortest double support',
    "weights.beta": "velocity tracking",
    "weights.gamma": "ZMP centring",
    "weights.delta": "required friction, delta/2 ||C - Z||^2 (the paper's scale)",
    "weights.alpha": "jerk regulariser",
    "weights.footstep": "footstep regulariser (towards the stance foot)",
    "weights.table": 'friction -> beta, gamma, delta: a file or "biped", "talos", "g1"',
    "friction.cone": '"pyramid" (the paper: mu_ap = mu_av sqrt(2)/2) or "polygon"',
    "friction.facets": "polygon: even >= 4",
    "friction.orientation": '"stance" (facets turn with the support foot) or "world"',
    "friction.schedule": "mu_av the MPC is told, piecewise constant from each t [s]",
    "friction.ground": "the real floor (default: the schedule)",
    "friction.patch.x": "[m] min, max",
    "friction.patch.y": "[m] min, max",
    "friction.patch.mu": "mu_av on the patch",
    "friction.ground_patch.x": "[m] min, max",
    "friction.ground_patch.y": "[m] min, max",
    "friction.ground_patch.mu": "mu_av of the real floor there (the MPC is not told)",
    "friction.estimate": '"off" (the paper) or "online": estimate mu from the contacts',
    "friction.adapt_delta": "[1/m^2] delta while the estimate is uncertain (0: off)",
    "estimator.cell": "[m] side of a friction map cell",
    "estimator.min_load": "[-] of the weight: a lighter sole proves nothing",
    "estimator.slip_speed": "[m/s] a loaded sole's contact faster than this slides",
    "estimator.slip_ticks": "[-] readings in a row that detect a slip",
    "estimator.stick_speed": "[m/s] a loaded sole slower than this holds",
    "estimator.hold_ticks": "[-] readings in a row that prove a hold",
    "estimator.creep_distance": "[m] a contact creeping this far (slower than a slide) slipped",
    "estimator.corner": "[m] a sole whose CoP is this near a corner stands on it: not read",
    "estimator.margin": "[-] the MPC gets (1 - margin) x the friction a slip read",
    "estimator.tolerance": "[-] contradicting evidence replaces a bound beyond this",
    "estimator.recovery": "[1/s] after a slip, unwalked cells' value rises back this fast",
    "estimator.unsure": "[s] after a slip the estimate is uncertain (adapt_delta)",
    "mpc.terminal_constraint": "DCM at the horizon end inside the last planned foot",
    "mpc.friction_constraints": "false: no friction rows (with delta = 0: Herdt 2010)",
    "mpc.velocity_tracking": '"sample" (the paper) or "stride" (mean over two steps)',
    "mpc.step_timing": '"fixed" (the paper) or "adaptive" (when the swing foot lands)',
    "start.x": "[m] CoM at rest at t = 0",
    "start.y": "[m]",
    "start.yaw": "[rad] heading; feet at +-min_step_width/2 across it",
    "footstep_plan.mode": '"fixed" (land exactly on the plan) or "track"',
    "footstep_plan.weight": "[1/m^2] track: pull toward the planned footsteps",
    "footstep.x": "[m] world frame; sides alternate from the left",
    "footstep.y": "[m]",
    "footstep.yaw": "[rad]",
    "command.t": "[s] from this time on",
    "command.vx": "[m/s] forward, in the heading frame",
    "command.vy": "[m/s] to the left",
    "command.wz": "[rad/s] yaw rate, counter-clockwise",
    "push.t": "[s] on the sample grid",
    "push.dvx": "[m/s] CoM velocity change",
    "push.dvy": "[m/s]",
}
INLINE = {"friction.schedule", "friction.ground"}  # arrays of tables written on one line
COLUMN = 37  # comments start about here, as in the bundled files


def value(v: Any) -> str:
    """One TOML value (str, bool, int, float, list of those, inline table)."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v, ensure_ascii=False)
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{k} = {value(x)}" for k, x in v.items()) + " }"
    if isinstance(v, (list, tuple)):
        return "[ " + ", ".join(value(x) for x in v) + " ]" if v else "[]"
    raise TypeError(f"no TOML form for {type(v).__name__}")


def _line(key: str, v: Any, path: str, comments: bool) -> str:
    text = f"{key} = {value(v)}"
    note = COMMENTS.get(path) if comments else None
    return f"{text:<{COLUMN - 2}s}  # {note}" if note else text


def _is_tables(v: Any) -> bool:
    return isinstance(v, list) and bool(v) and all(isinstance(x, dict) for x in v)


def _body(table: dict[str, Any], prefix: str, comments: bool) -> tuple[list[str], list[str]]:
    """(key lines of ``table``, the sections that must follow it: [[prefix.key]] arrays)."""
    lines, after = [], []
    for key, v in table.items():
        path = f"{prefix}.{key}" if prefix else key
        if isinstance(v, dict):
            continue  # sub-tables are written by the caller
        if _is_tables(v) and path not in INLINE:
            for entry in v:
                inner, more = _body(entry, path, comments)
                after += ["", f"[[{path}]]", *inner, *more]
        else:
            lines.append(_line(key, v, path, comments))
    return lines, after


def dumps(
    scenario: Scenario, header: str = "", comments: bool = True, omit: tuple[str, ...] = ()
) -> str:
    """``scenario`` as a TOML document that [`slipwalk.scenario.load`][slipwalk.scenario.load] reads
    back to an equal [`Scenario`][slipwalk.scenario.definition.Scenario]. ``header``: comment lines
    put first (without ``#``); ``omit``: top-level keys left out (``name``: the file's own
    name is the scenario's)."""
    data = {k: v for k, v in scenario.to_dict().items() if k not in omit}
    out = [f"# {h}".rstrip() for h in header.splitlines()]
    top, tail = _body(data, "", comments)
    out += top
    for key, v in data.items():
        if isinstance(v, dict):
            lines, after = _body(v, key, comments)
            out += ["", f"[{key}]", *lines, *after]
    out += tail
    return "\n".join(out).lstrip("\n") + "\n"


__all__ = ["COMMENTS", "dumps", "value"]
