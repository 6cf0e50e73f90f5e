"""Scenario files (TOML): load, validate strictly, resolve every default.

The keys of the issue-2 contract are fixed (added keys are fine, renames are not);
an unknown key is an error naming it, so a typo is never silently ignored. Bundled
scenarios live in ``slipwalk/data/scenarios`` and can be named without a path.
"""

from __future__ import annotations

import difflib
import json
import math
import os
import re
import tomllib
import warnings
from collections.abc import Callable
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import MISSING, ParameterError, ScenarioError, SlipwalkError, SlipwalkWarning
from ..estimation import Estimation, EstimatorParams
from ..mpc.friction import Patch, Terrain
from ..params import (
    ROBOT_MODELS,
    FootstepPlanParams,
    FrictionCone,
    GaitParams,
    MPCParams,
    RobotParams,
    Weights,
    check_range,
    range_of,
)
from .definition import Footstep, Push, Scenario, Start
from .ranges import STEP_LIMITS, TIMING
from .schedule import CommandSchedule, FrictionSchedule
from .weights import WeightTable, load_table

# table -> key -> expected type; float keys accept integers.
_SCHEMA: dict[str, dict[str, type]] = {
    "": {"name": str, "duration": float, "description": str},
    "robot": {
        "model": str,
        "com_height": float,
        "foot_length": float,
        "foot_width": float,
        "mass": float,
        "controller": str,
        "friction_margin": float,
        "momentum_length": float,
        "zmp_margin": float,
        "toe_margin": float,
    },
    "gait": {
        "sample_time": float,
        "single_support": float,
        "double_support": float,
        "horizon": int,
        "footsteps": int,
        "max_step_length": float,
        "min_step_width": float,
        "max_step_width": float,
        "double_support_zmp": str,
        "max_step_yaw": float,
        "min_single_support": float,
        "max_single_support": float,
        "min_double_support": float,
    },
    "weights": {
        "beta": float,
        "gamma": float,
        "delta": float,
        "alpha": float,
        "footstep": float,
        "table": str,
    },
    "friction": {
        "cone": str,
        "facets": int,
        "orientation": str,
        "schedule": list,
        "ground": list,
        "patch": list,
        "ground_patch": list,
        "estimate": str,
        "adapt_delta": float,
    },
    "friction.patch": {"x": list, "y": list, "mu": float},
    "estimator": {
        "cell": float,
        "min_load": float,
        "slip_speed": float,
        "slip_ticks": int,
        "stick_speed": float,
        "hold_ticks": int,
        "creep_distance": float,
        "corner": float,
        "margin": float,
        "tolerance": float,
        "recovery": float,
        "unsure": float,
    },
    "mpc": {
        "terminal_constraint": bool,
        "friction_constraints": bool,
        "velocity_tracking": str,
        "step_timing": str,
    },
    "start": {"x": float, "y": float, "yaw": float},
    "footstep_plan": {"mode": str, "weight": float},
    "footstep": {"x": float, "y": float, "yaw": float},
    "command": {"t": float, "vx": float, "vy": float, "wz": float},
    "friction.schedule": {"t": float, "mu": float},
    "push": {"t": float, "impulse_x": float, "impulse_y": float, "dvx": float, "dvy": float},
}
WHOLE_WIDTH = 1e6  # [m] a patch without y spans the floor's whole width
_TABLES = ("robot", "gait", "weights", "friction", "mpc", "start", "footstep_plan", "estimator")
_ARRAYS = ("command", "push", "footstep")
# the keys whose value is an array of tables (TOML's [[key]])
_TABLE_ARRAYS = (
    *_ARRAYS,
    *(f"friction.{k}" for k in ("schedule", "ground", "patch", "ground_patch")),
)


def _type_name(t: type) -> str:
    return {
        float: "a number",
        int: "an integer",
        str: "a string",
        bool: "true or false",
        list: "an array",
        dict: "a table",
    }[t]


def _check_keys(where: str, table: dict[str, Any], allowed: dict[str, type]) -> None:
    for key, value in table.items():
        name = f"{where}.{key}" if where else key
        if key not in allowed:
            close = (
                difflib.get_close_matches(key, list(allowed), n=1)
                or [k for k in allowed if k.startswith(key) or key.startswith(k)][:1]
            )
            hint = f"did you mean '{close[0]}'?" if close else ""
            raise ScenarioError(
                name, value, f"one of the keys {sorted(allowed)}", hint or "unknown key"
            )
        want = allowed[key]
        ok = (
            isinstance(value, (int, float)) and not isinstance(value, bool)
            if want is float
            else isinstance(value, want) and not (want is int and isinstance(value, bool))
        )
        if not ok:
            # an array of tables written as one table: TOML's [[key]] makes the array
            hint = (
                f"in TOML, [[{name}]] for each entry"
                if name in _TABLE_ARRAYS and isinstance(value, dict)
                else ""
            )
            # a patch's extent: the array's form, not only its type
            form = "an array [min, max] [m]" if key in ("x", "y") and want is list else ""
            raise ScenarioError(name, value, form or _type_name(want), hint)
        if want in (float, int):
            _in_range(name, value)


def _in_range(name: str, value: int | float) -> None:
    """``value`` finite and inside the range of the key ``name`` (`RANGES`), exactly:
    an integer beyond float range is refused before anything converts it."""
    if isinstance(value, float) and not math.isfinite(value):
        raise ScenarioError(name, value, "a finite number")
    if range_of(name) is None and not -1e308 < value < 1e308:
        raise ScenarioError(name, value, "a number within float range")
    try:
        check_range(name, value)
    except ParameterError as exc:
        raise ScenarioError(exc.field, exc.value, exc.allowed) from exc


def _array_of_tables(
    where: str,
    value: Any,
    keys: dict[str, type],
    required: dict[str, str] | None = None,
    form: str = "an array of tables, e.g. [{ t = 0.0, ... }]",
) -> list[dict[str, Any]]:
    """``value`` checked as an array of tables with ``keys``; ``required``: key -> what
    it is, for the message when an entry lacks it (default: the time ``t``)."""
    if not isinstance(value, list) or not all(isinstance(v, dict) for v in value):
        raise ScenarioError(where, value, form)
    required = {"t": "a time [s]"} if required is None else required
    for i, entry in enumerate(value):
        _check_keys(f"{where}[{i}]", entry, keys)
        for key, what in required.items():
            if key not in entry:
                raise ScenarioError(f"{where}[{i}].{key}", MISSING, what)
    return value


def _schedule(where: str, value: Any) -> FrictionSchedule:
    required = {"t": "a time [s]", "mu": "the available friction mu_av"}
    entries = _array_of_tables(where, value, _SCHEMA["friction.schedule"], required)
    return _build(
        FrictionSchedule,
        where,
        {"times": tuple(e["t"] for e in entries), "mu": tuple(e["mu"] for e in entries)},
        rename=("friction.schedule", where),  # the ground is a schedule too
    )


def _patches(value: Any, key: str = "patch") -> tuple[Patch, ...]:
    """``[[friction.<key>]]``: the rectangles, each checked (errors name the entry)."""
    name = f"friction.{key}"
    required = {
        "x": "[min, max] [m], the patch's extent along x",
        "mu": "the patch's friction mu_av"
        + (" (the MPC is not told)" if key == "ground_patch" else ""),
    }
    form = f"an array of tables [[{name}]]"
    entries = _array_of_tables(name, value, _SCHEMA["friction.patch"], required, form)
    patches = []
    for i, p in enumerate(entries):
        where = f"{name}[{i}]"
        y = p.get("y", [-WHOLE_WIDTH, WHOLE_WIDTH])
        table = {"x": tuple(p["x"]), "y": tuple(y), "mu": p["mu"]}
        patches.append(_build(Patch, where, table, rename=("friction.patch", where)))
    return tuple(patches)


def _terrain(value: Any) -> Terrain:
    return _build(Terrain, "friction.patch", {"patches": _patches(value)})


def _build(
    cls: Callable[..., Any],
    where: str,
    table: dict[str, Any],
    rename: tuple[str, str] | None = None,
) -> Any:
    """``cls(**table)``; a parameter error comes back as a ScenarioError, same text.

    rename: ``(old, new)`` prefix of the field name, for a class that names its fields
    differently from where the file puts them (``push.t`` -> ``push[2].t``).
    """
    try:
        return cls(**table)
    except ScenarioError:
        raise
    except SlipwalkError as exc:
        field_ = getattr(exc, "field", where)
        if rename is not None and field_.startswith(rename[0]):
            field_ = rename[1] + field_.removeprefix(rename[0])
        raise ScenarioError(
            field_,
            getattr(exc, "value", None),
            getattr(exc, "allowed", str(exc)),
            getattr(exc, "hint", ""),
        ) from exc


def _robot(table: dict[str, Any]) -> RobotParams:
    """``[robot]``: a ``model`` fills the keys the table does not give."""
    if "model" not in table:
        return _build(RobotParams, "robot", table)
    given = {k: v for k, v in table.items() if k != "model"}
    robot = _build(RobotParams.of_model, "robot", {"model": table["model"], **given})
    # the body's own numbers changed: the plan is another robot's than the one simulated
    # (a number rounded to 3 digits, 90.27 for 90.272 kg, is the robot's own: within 0.5 %,
    # which also passes a change that small, 90.7 kg, unsaid)
    own = ROBOT_MODELS[robot.model]
    units = {"mass": "kg"}
    changed = [
        (k, v, own[k]) for k, v in sorted(given.items())
        if k in ("mass", "com_height", "foot_length", "foot_width")
        and not math.isclose(v, own[k], rel_tol=5e-3)
    ]  # fmt: skip
    if changed:
        whose = _whose(robot.model)
        # the MPC never sees the mass: it turns push impulses into velocities
        keys = {k for k, _, _ in changed}
        uses = ["the MPC plans for that body"] if keys - {"mass"} else []
        uses += ["push impulses are divided by that mass"] if "mass" in keys else []
        warnings.warn(
            ", ".join(f"robot.{k} = {v:g} {units.get(k, 'm')}" for k, v, _ in changed)
            + f": not {whose} own ("
            + ", ".join(f"{o:g} {units.get(k, 'm')}" for k, _, o in changed)
            + f"); {', '.join(uses)}, the humanoid walk simulates {whose} own",
            SlipwalkWarning,
            stacklevel=4,
        )
    return robot


def parse(data: dict[str, Any], source: str = "<scenario>") -> Scenario:
    """A validated [`Scenario`][slipwalk.scenario.definition.Scenario] from a parsed TOML
    document."""
    # top-level keys, tables and arrays of tables together, so that a misspelt table
    # name gets the nearest table suggested
    top = {**_SCHEMA[""], **dict.fromkeys(_TABLES, dict), **dict.fromkeys(_ARRAYS, list)}
    _check_keys("", data, top)
    for t in _TABLES:
        _check_keys(t, data.get(t, {}), _SCHEMA[t])
    if "duration" not in data:
        raise ScenarioError("duration", MISSING, "the run's duration [s]")
    friction = dict(data.get("friction", {}))
    schedule = (
        _schedule("friction.schedule", friction.pop("schedule"))
        if "schedule" in friction
        else FrictionSchedule()
    )
    ground = _schedule("friction.ground", friction.pop("ground")) if "ground" in friction else None
    terrain = _terrain(friction.pop("patch", []))
    ground_patches = _patches(friction.pop("ground_patch", []), "ground_patch")
    estimation = _build(
        Estimation,
        "friction",
        {
            "mode": friction.pop("estimate", "off"),
            "adapt_delta": friction.pop("adapt_delta", 0.0),
            "params": _build(EstimatorParams, "estimator", data.get("estimator", {})),
        },
    )
    kind = friction.pop("cone", "pyramid")
    if kind == "polygon":
        friction.setdefault("facets", 8)
    cone = _build(FrictionCone, "friction", {"kind": kind, **friction})
    mpc = data.get("mpc", {})
    weights = dict(data.get("weights", {}))
    robot = _robot(data.get("robot", {}))
    # a humanoid's own unless the file gives them
    own = {**STEP_LIMITS.get(robot.model, {}), **TIMING.get(robot.model, {})}
    _widths(data.get("gait", {}), own, robot.model)
    gait = _defaults_named(GaitParams, "gait", own, data.get("gait", {}), robot.model)
    table = _table(weights, schedule, gait, source, robot.model)
    steps = _footsteps(data.get("footstep", []), data.get("start", {}).get("yaw", 0.0))
    if "footstep_plan" in data and not steps:
        raise ScenarioError(
            "footstep_plan", data["footstep_plan"], "[[footstep]] entries (the plan it is about)"
        )
    params = _build(
        MPCParams,
        "mpc",
        {
            "robot": robot,
            "gait": gait,
            "weights": _build(Weights, "weights", weights),
            "cone": cone,
            "terminal_constraint": mpc.get("terminal_constraint", False),
            "friction_constraints": mpc.get("friction_constraints", True),
            "velocity_tracking": mpc.get("velocity_tracking", "sample"),
            "step_timing": mpc.get("step_timing", "fixed"),
            "footstep_plan": _build(
                FootstepPlanParams, "footstep_plan", data.get("footstep_plan", {})
            ),
        },
    )
    commands = _array_of_tables("command", data.get("command", [{"t": 0.0}]), _SCHEMA["command"])
    command = _build(
        CommandSchedule,
        "command",
        {
            "times": tuple(c["t"] for c in commands),
            "vx": tuple(c.get("vx", 0.0) for c in commands),
            "vy": tuple(c.get("vy", 0.0) for c in commands),
            "wz": tuple(c.get("wz", 0.0) for c in commands),
        },
    )
    pushes = []
    for i, p in enumerate(_array_of_tables("push", data.get("push", []), _SCHEMA["push"])):
        impulse, velocity = ("impulse_x" in p or "impulse_y" in p), ("dvx" in p or "dvy" in p)
        if impulse and velocity:
            raise ScenarioError(
                f"push[{i}]", p, "either impulse_x/impulse_y [N s] or dvx/dvy [m/s], not both"
            )
        if not (impulse or velocity):
            raise ScenarioError(
                f"push[{i}]", p, "an impulse_x/impulse_y [N s] or a dvx/dvy [m/s] (missing key)"
            )
        mass = params.robot.mass  # [kg], from [robot]
        dv = (
            p.get("dvx", p.get("impulse_x", 0.0) / mass),
            p.get("dvy", p.get("impulse_y", 0.0) / mass),
        )
        push = {"t": float(p["t"]), "dv": dv}
        pushes.append(_build(Push, f"push[{i}]", push, rename=("push", f"push[{i}]")))
    scenario = _build(
        Scenario,
        "",
        {
            "name": data.get("name", Path(source).stem),
            "duration": float(data["duration"]),
            "params": params,
            "friction": schedule,
            "command": command,
            "ground": ground,
            "terrain": terrain,
            "pushes": tuple(pushes),
            "description": data.get("description", ""),
            "start": _build(Start, "start", data.get("start", {})),
            "footsteps": steps,
            "ground_patches": ground_patches,
            "estimation": estimation,
            "weight_table": table,
        },
    )
    # keys set to their defaults say nothing (a dump of an online scenario writes them all)
    default = EstimatorParams()
    unread = [
        f"estimator.{k}" for k, v in sorted(data.get("estimator", {}).items())
        if v != getattr(default, k)
    ]  # fmt: skip
    unread += ["friction.adapt_delta"] if data.get("friction", {}).get("adapt_delta") else []
    timing = [
        f"gait.{k}" for k in ("min_single_support", "max_single_support", "min_double_support")
        if data.get("gait", {}).get(k, getattr(GaitParams, k)) != getattr(GaitParams, k)
    ]  # fmt: skip
    if timing and params.step_timing == "fixed":
        warnings.warn(
            f'{", ".join(timing)}: read only with mpc.step_timing = "adaptive"; with "fixed" '
            "every step takes gait.single_support and gait.double_support",
            SlipwalkWarning,
            stacklevel=3,
        )
    if unread and not estimation.online:
        # a warning, not an error: a walk compares with and without the estimator by one key
        warnings.warn(
            f'{", ".join(unread)}: read only with friction.estimate = "online"; with '
            f'"{estimation.mode}" the MPC trusts friction.schedule and these keys do nothing',
            SlipwalkWarning,
            stacklevel=3,
        )
    return scenario


def _defaults_named(
    cls: Callable[..., Any], where: str, own: dict[str, Any], given: dict[str, Any], model: str
) -> Any:
    """`_build` of ``cls`` from the robot's defaults ``own`` and the file's ``given``; an
    error on a key the file does not set says it is the default and whose (a shorter sample
    time made the default horizon too short: the user never wrote it)."""
    try:
        return _build(cls, where, {**own, **given})
    except ScenarioError as exc:
        key = exc.field.removeprefix(f"{where}.")
        if exc.field == key or key in given:
            raise
        whose = f"{_whose(model)} default" if key in own else "the default"
        note = f"{whose}: the file does not set {exc.field}"
        hint = f"{exc.hint}; {note}" if exc.hint else note
        raise ScenarioError(exc.field, exc.value, exc.allowed, hint) from exc


def _whose(model: str) -> str:
    """A robot's possessive: talos -> Talos', g1 -> G1's."""
    name = model.capitalize()
    return f"{name}'" if name.endswith("s") else f"{name}'s"


def _widths(given: dict[str, Any], own: dict[str, float], model: str) -> None:
    """A step width the file gives beyond the other one it leaves to its default: an error
    naming that default and whose it is (the robot's, in ``own``, or `GaitParams`'), so
    that the key to set is plain."""
    whose = _whose(model) if model else "the"
    low = own.get("min_step_width", GaitParams.min_step_width)
    high = own.get("max_step_width", GaitParams.max_step_width)
    if "max_step_width" not in given and given.get("min_step_width", low) > high:
        raise ScenarioError(
            "gait.min_step_width",
            given["min_step_width"],
            f"a value <= gait.max_step_width ({whose} default {high:g} m)",
            "or a larger gait.max_step_width",
        )
    if "min_step_width" not in given and given.get("max_step_width", high) < low:
        raise ScenarioError(
            "gait.max_step_width",
            given["max_step_width"],
            f"a value >= gait.min_step_width ({whose} default {low:g} m)",
            "or a smaller gait.min_step_width",
        )


def _table(
    weights: dict[str, Any], schedule: FrictionSchedule, g: GaitParams, source: str, model: str
) -> WeightTable | None:
    """``[weights] table``: the table it names, its first sample's weights put in
    ``weights`` (the lowest friction told over the first horizon picks the bin)."""
    if "table" not in weights:
        return None
    given = [k for k in ("beta", "gamma", "delta") if k in weights]
    if given:
        raise ScenarioError(
            f"weights.{given[0]}", weights[given[0]],
            "no value with weights.table (the table sets beta, gamma and delta per friction)",
        )  # fmt: skip
    spec = weights.pop("table")
    base = Path(source).parent if source and not source.startswith("<") else None
    table = load_table(spec, base, model)
    mu = float(schedule.sampled(np.arange(1, g.horizon + 1) * g.sample_time).min())
    weights.update(table.bins[table.index(mu)].weights)
    return table


def _footsteps(value: Any, start_yaw: Any) -> tuple[Footstep, ...]:
    """The ``[[footstep]]`` plan; ``yaw`` defaults to the start's."""
    required = {"x": "a position [m]", "y": "a position [m]"}
    form = "an array of tables [[footstep]] with x, y, yaw"
    out = []
    for i, f in enumerate(_array_of_tables("footstep", value, _SCHEMA["footstep"], required, form)):
        where = f"footstep[{i}]"
        step = {"x": f["x"], "y": f["y"], "yaw": f.get("yaw", start_yaw)}
        out.append(_build(Footstep, where, step, rename=("footstep", where)))
    return tuple(out)


def bundled() -> dict[str, Path]:
    """Name -> path of every scenario shipped with the package."""
    root = resources.files("slipwalk") / "data" / "scenarios"
    return {
        Path(str(p)).stem: Path(str(p))
        for p in sorted(root.iterdir(), key=str)
        if str(p).endswith(".toml")
    }


def bundled_path(name: str, allowed: str = "a bundled name") -> Path:
    """The file of the bundled scenario ``name``.

    Raises:
        ScenarioError: no bundled scenario has that name; the message lists them after
            ``allowed`` and suggests the nearest.
    """
    shipped = bundled()
    if name in shipped:
        return shipped[name]
    close = difflib.get_close_matches(name, list(shipped), n=1)
    raise ScenarioError(
        "scenario",
        name,
        f"{allowed}: {', '.join(shipped)}",
        f"did you mean '{close[0]}'?" if close else "",
    )


def _path(spec: str | Path) -> Path:
    """The file ``spec`` names: a path, else a bundled scenario's name."""
    path = Path(spec)
    try:
        if path.exists():
            return path
    except OSError as exc:  # a name longer than the file system takes, ...
        raise ScenarioError(
            "file", str(spec), f"a path the file system can open ({exc.strerror})"
        ) from exc
    return bundled_path(str(spec), "an existing .toml file or a bundled name")


def leading_comments(spec: str | Path) -> list[str]:
    """The comment lines at the top of a scenario file, without their ``#``."""
    lines = []
    for line in _path(spec).read_text(encoding="utf-8").splitlines():
        if not line.startswith("#"):
            break
        lines.append(line[1:].removeprefix(" "))
    return lines


_AT = re.compile(r"\(at line (\d+), column (\d+)\)")


def toml_error(text: str, exc: Exception) -> str:
    """What is wrong in the TOML ``text``, on one line: the parser's message, the line's
    text and, for a key given twice, the key."""
    if isinstance(exc, RecursionError):
        return "tables or arrays nested too deeply for a scenario"
    message = " ".join(str(exc).split())
    if isinstance(exc, ValueError) and not isinstance(exc, tomllib.TOMLDecodeError):
        return f"a number too long to read: {message}"  # int() of more than 4300 digits
    m = _AT.search(message)
    lines = text.splitlines()
    if not m or not 1 <= int(m.group(1)) <= len(lines):
        return message
    line = lines[int(m.group(1)) - 1].strip()
    shown = line if len(line) <= 80 else line[:76] + " ..."
    if message.startswith("Cannot overwrite a value") and "=" in line:
        key = line.split("=", 1)[0].strip()
        return f"the key {key} is given twice (line {m.group(1)}: {shown}): {message}"
    return f"{message}: {shown}"


def load(spec: str | Path) -> Scenario:
    """Load a scenario from a file path, or a bundled one by name.

    Args:
        spec: a path to a ``.toml`` file, or to a ``.json`` file: a scenario as JSON, or
            the ``validation.json`` or ``summary.json`` a walk wrote (its ``scenario``, to
            walk again), or a bundled scenario's name (``"paper-s2"``).

    Returns:
        The validated scenario, every default filled in.

    Raises:
        ScenarioError: the file is missing, not TOML, or has a bad key or value.
    """
    if isinstance(spec, bytes) or not isinstance(spec, (str, os.PathLike)):
        raise ScenarioError(
            "spec", spec, "a bundled scenario's name or a path to a .toml file (a str or a Path)"
        )
    path = _path(spec)
    json_file = path.suffix.lower() == ".json"
    try:
        text = path.read_text(encoding="utf-8")
        data = json.loads(text) if json_file else tomllib.loads(text)
    except (tomllib.TOMLDecodeError, ValueError, RecursionError) as exc:
        if isinstance(exc, UnicodeDecodeError):
            raise ScenarioError(str(path), "<file>", f"a UTF-8 text file ({exc.reason})") from exc
        if json_file:
            raise ScenarioError("file", str(path), f"valid JSON ({exc})") from exc
        raise ScenarioError("file", str(path), f"valid TOML ({toml_error(text, exc)})") from exc
    except OSError as exc:
        raise ScenarioError("file", str(path), f"a readable file ({exc.strerror})") from exc
    except UnicodeDecodeError as exc:
        raise ScenarioError(str(path), "<file>", f"a UTF-8 text file ({exc.reason})") from exc
    if json_file and isinstance(data, dict) and isinstance(data.get("scenario"), dict):
        data = data["scenario"]  # what a walk wrote: the scenario it walked
    elif json_file and isinstance(data, dict) and {"campaign", "episodes"} <= data.keys():
        raise ScenarioError(
            "file",
            str(path),
            "a scenario, not a stress campaign's results (slipwalk stress "
            "... --export N FILE.toml writes its episode N as one)",
        )
    if not isinstance(data, dict):
        raise ScenarioError("file", str(path), "a JSON object (a scenario's tables)")
    return parse(data, str(path))
