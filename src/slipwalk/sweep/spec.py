"""Sweep files (TOML): a base scenario, values set on every point, a grid, random draws.

A point's scenario is made the way a user would edit a file: the base scenario as a
document ([`Scenario.to_dict`][slipwalk.scenario.definition.Scenario.to_dict], every default filled
in), values written into it at dotted paths, and the result validated by
[`slipwalk.scenario.parse`][slipwalk.scenario.parse]. So any key that parse accepts can be swept,
including keys added after this module was written.

In what order a point's values are written (later wins):

1. ``base``;
2. ``[set]``: the shorthands ``mu`` then ``vx``, then the dotted paths in file order;
3. the point's ``[grid]`` and ``[random]`` values, in the same order;
4. ``ground_factor`` (from ``[set]`` or the point), which scales the final schedule.
"""

from __future__ import annotations

import copy
import difflib
import json
import math
import re
import tomllib
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import ScenarioError, SlipwalkError
from ..progress import bar
from ..scenario import Scenario, parse
from ..scenario import bundled as bundled_scenarios
from ..scenario import load as load_scenario

# top-level key -> (expected type, what it is)
TOP_KEYS: dict[str, tuple[type, str]] = {
    "base": (str, "a bundled scenario name or a scenario file (relative to the sweep file)"),
    "description": (str, "a string"),
    "solver": (str, "a QP solver name"),
    "steady_from": (float, "the start [s] of the window of the steady_* columns"),
    "set": (dict, "a table of values set on every point"),
    "grid": (dict, "a table of value lists, every combination a point"),
    "random": (dict, "a table: n, seed and the ranges to draw from (none: from the grid)"),
    "plot": (list, "an array of tables [[plot]] (x, y, hue or color, file, title)"),
}
SHORTHANDS: dict[str, str] = {
    "mu": "a constant friction mu_av from t = 0: friction.schedule = [{ t = 0, mu }], "
    "friction.ground removed (the floor is the same)",
    "vx": "a constant forward command from t = 0: command = [{ t = 0, vx, vy = 0 }]",
    "ground_factor": "the real floor is k times the planned friction: friction.ground = "
    "friction.schedule with every mu scaled by k (the MPC plans on the schedule)",
}
# the paths each shorthand writes: an error of parse under one of them is blamed on it
SHORTHAND_PATHS = {
    "mu": ("friction.schedule", "friction.ground"),
    "vx": ("command",),
    "ground_factor": ("friction.ground",),
}
RANDOM_KEYS = ("n", "seed")
PLOT_KEYS = ("x", "y", "hue", "color", "file", "title")
MAX_POINTS = 10_000_000  # a sweep's size, at most (keeps a typo from meaning forever)
_SEGMENT = re.compile(r"^([^\[\]]+)((?:\[\d+\])*)$")


class SweepError(ScenarioError):
    """A sweep file is malformed, or one of its points is not a valid scenario.

    Attributes:
        field: the sweep key at fault (``[grid] gait.single_support``).
        point: the point's id when one point is invalid, else None.
        values: that point's swept values (key -> value), else None.
    """

    def __init__(
        self,
        source: str,
        key: str,
        message: str,
        point: int | None = None,
        values: dict[str, Any] | None = None,
    ) -> None:
        self.field, self.value, self.allowed, self.hint = key, values, message, ""
        self.point, self.values = point, values
        where = f"sweep {source}: {key}"
        if point is not None:
            shown = ", ".join(f"{k} = {_text(v)}" for k, v in (values or {}).items())
            where += f" at point {point} ({shown})"
        Exception.__init__(self, f"{where}: {message}")


def _text(v: Any) -> str:
    return json.dumps(v) if isinstance(v, (str, list, dict)) else repr(v)


@dataclass(frozen=True)
class Distribution:
    """How ``[random]`` draws one key: uniform on ``[low, high]`` (integers if the key is
    an integer, a lattice ``low + k step`` if ``step`` is set), or one of ``choices``."""

    low: float | None = None
    high: float | None = None
    step: float | None = None
    choices: tuple[Any, ...] = ()
    integer: bool = False

    def draw(self, rng: np.random.Generator) -> Any:
        """One value: a Python float, int or one of the choices."""
        if self.choices:
            return self.choices[int(rng.integers(len(self.choices)))]
        assert self.low is not None and self.high is not None
        if self.step is not None:
            k = int(rng.integers(int(math.floor((self.high - self.low) / self.step + 1e-9)) + 1))
            v = self.low + k * self.step
            return int(round(v)) if self.integer else round(v, 12)
        if self.integer:
            return int(rng.integers(int(self.low), int(self.high) + 1))
        return float(rng.uniform(self.low, self.high))

    def to_dict(self) -> dict[str, Any]:
        if self.choices:
            return {"choices": list(self.choices)}
        out = {"low": self.low, "high": self.high}
        return out if self.step is None else {**out, "step": self.step}


@dataclass(frozen=True)
class Plot:
    """A figure drawn from the results: a line plot of ``y`` against ``x`` (one line per
    ``hue`` value), or with ``color`` a heatmap of ``color`` over ``x`` and ``y``."""

    x: str
    y: str
    hue: str | None = None
    color: str | None = None
    file: str = ""  # [-] file name in the output folder; "" -> derived from the columns
    title: str = ""

    @property
    def name(self) -> str:
        """The figure's file name (PNG)."""
        if self.file:
            return self.file if self.file.endswith(".png") else self.file + ".png"
        name = f"{self.color}-over-{self.x}-{self.y}" if self.color else f"{self.y}-vs-{self.x}"
        if self.hue:
            name += f"-by-{self.hue}"
        return re.sub(r"[^A-Za-z0-9_.-]+", "_", name) + ".png"


@dataclass(frozen=True)
class SweepSpec:
    """A parsed, checked sweep file; its points are made on demand (see the module).

    Attributes:
        source: the sweep file (or ``<sweep>``).
        base: ``base`` as written; base_document: that scenario as a document with
            ``[set]`` applied.
        set: path or shorthand -> value, as written.
        grid: key -> its values (numbers of a float key as floats).
        random: key -> [`Distribution`][slipwalk.sweep.spec.Distribution]; n: random points per grid
            combination (0: none); seed: the draws' seed.
        solver, steady_from, plots, description: as in the file (steady_from None:
            half of each point's duration).
    """

    source: str
    base: str
    base_document: dict[str, Any]
    set: dict[str, Any] = field(default_factory=dict)
    grid: dict[str, tuple[Any, ...]] = field(default_factory=dict)
    random: dict[str, Distribution] = field(default_factory=dict)
    n: int = 0
    seed: int = 0
    solver: str = "daqp"
    steady_from: float | None = None
    plots: tuple[Plot, ...] = ()
    description: str = ""

    @property
    def axes(self) -> tuple[str, ...]:
        """The swept keys, one results column each: grid keys, then random keys."""
        return (*self.grid, *self.random)

    @property
    def grid_size(self) -> int:
        return math.prod(len(v) for v in self.grid.values())

    @property
    def samples_grid(self) -> bool:
        """``[random] n > 0`` without ranges: the points are ``n`` draws from the grid."""
        return self.n > 0 and not self.random

    def __len__(self) -> int:
        return self.n if self.samples_grid else self.grid_size * max(self.n, 1)

    def values(self, point: int) -> dict[str, Any]:
        """The swept values of ``point`` (0 <= point < len): key -> value.

        Points run through the grid like ``itertools.product`` (the last key fastest);
        with ``[random] n > 0`` and ranges, each grid combination has ``n`` points, draw
        ``r`` of them made by a generator seeded with ``(seed, r)``: every combination
        gets the same draws, so comparisons across the grid are paired. With ``n > 0`` and
        no ranges, point ``i`` is one combination of the grid drawn uniformly (each key's
        value independently) by a generator seeded with ``(seed, i)``.
        """
        if not 0 <= point < len(self):
            raise SweepError(self.source, "point", f"{point} is not in 0..{len(self) - 1}")
        if self.samples_grid:
            rng = np.random.default_rng([self.seed, point])
            return {k: v[int(rng.integers(len(v)))] for k, v in self.grid.items()}
        g, r = divmod(point, max(self.n, 1))
        out: dict[str, Any] = {}
        for key, vals in reversed(self.grid.items()):
            g, i = divmod(g, len(vals))
            out[key] = vals[i]
        out = dict(reversed(out.items()))
        if self.n:
            rng = np.random.default_rng([self.seed, r])
            out.update({key: d.draw(rng) for key, d in self.random.items()})
        return out

    def document(self, point: int) -> dict[str, Any]:
        """``point``'s scenario document (what [`slipwalk.scenario.parse`][slipwalk.scenario.parse]
        reads)."""
        values = self.values(point)
        doc = copy.deepcopy(self.base_document)
        _apply(doc, values)
        factor = values.get("ground_factor", self.set.get("ground_factor"))
        if factor is not None:
            _ground_factor(doc, factor)
        return doc

    def scenario(self, point: int) -> Scenario:
        """``point``'s validated scenario; [`SweepError`][slipwalk.sweep.spec.SweepError] names the
        key and point."""
        values = self.values(point)
        try:
            return parse(self.document(point), self.source)
        except KeyError as exc:  # a path into an array entry the point does not have
            raise SweepError(self.source, "a path", str(exc.args[0]), point, values) from exc
        except SlipwalkError as exc:
            raise SweepError(self.source, self._blame(exc), _reason(exc), point, values) from exc

    def check(self, progress: bool | None = None) -> None:
        """Validate every point's scenario before anything runs (raises SweepError)."""
        with bar(len(self), "checking points", unit="point", progress=progress) as b:
            for point in range(len(self)):
                self.scenario(point)
                b.update()

    def _blame(self, exc: SlipwalkError) -> str:
        """The swept key an error of parse points at (its field under the key's path)."""
        wrong = getattr(exc, "field", "")
        for key in self.axes:
            paths = (key, *SHORTHAND_PATHS.get(key, ()))
            if any(_under(wrong, p) for p in paths):
                return f"[{'grid' if key in self.grid else 'random'}] {key}"
        return "the combination of its values"

    def to_dict(self) -> dict[str, Any]:
        """The resolved spec (for sweep.json): the base as a full scenario document."""
        return {
            "source": self.source,
            "description": self.description,
            "base": self.base,
            "document": self.base_document,
            "set": self.set,
            "grid": {k: list(v) for k, v in self.grid.items()},
            "random": {
                "n": self.n,
                "seed": self.seed,
                **{k: d.to_dict() for k, d in self.random.items()},
            },
            "solver": self.solver,
            "steady_from": self.steady_from,
            "points": len(self),
        }


def _under(field_: str, path: str) -> bool:
    return field_ == path or field_.startswith((path + ".", path + "["))


def _reason(exc: SlipwalkError) -> str:
    return " ".join(str(exc).split())


# --- writing values into a scenario document --------------------------------------------


def split_path(path: str) -> list[str | int]:
    """``"friction.schedule[1].mu"`` -> ``["friction", "schedule", 1, "mu"]``."""
    out: list[str | int] = []
    for part in path.split("."):
        m = _SEGMENT.match(part)
        if not m:
            raise ValueError(part)
        out.append(m.group(1))
        out += [int(i) for i in re.findall(r"\[(\d+)\]", m.group(2))]
    return out


def set_path(doc: dict[str, Any], path: str, value: Any) -> None:
    """Write ``value`` at the dotted ``path`` of ``doc``, making missing tables; an
    index into an array must exist (``command[1].vx`` needs two commands)."""
    parts = split_path(path)
    node: Any = doc
    for i, part in enumerate(parts):
        last = i == len(parts) - 1
        here = _joined(parts[: i + 1])
        if isinstance(part, int):
            if not isinstance(node, list) or part >= len(node):
                size = len(node) if isinstance(node, list) else 0
                raise KeyError(f"{here}: the scenario has {size} entries there")
            if last:
                node[part] = value
            else:
                node = node[part]
            continue
        if not isinstance(node, dict):
            raise KeyError(f"{here}: the scenario has no table there")
        if last:
            node[part] = value
        else:
            nxt = parts[i + 1]
            node = node.setdefault(part, [] if isinstance(nxt, int) else {})


def _joined(parts: list[str | int]) -> str:
    """The inverse of [`split_path`][slipwalk.sweep.spec.split_path]."""
    return "".join(f"[{p}]" if isinstance(p, int) else f".{p}" for p in parts).lstrip(".")


def _apply(doc: dict[str, Any], values: dict[str, Any]) -> None:
    """One layer of values: the shorthands mu and vx first, then the dotted paths."""
    if "mu" in values:
        friction = doc.setdefault("friction", {})
        friction["schedule"] = [{"t": 0.0, "mu": values["mu"]}]
        friction.pop("ground", None)
    if "vx" in values:
        doc["command"] = [{"t": 0.0, "vx": values["vx"], "vy": 0.0}]
    for key, value in values.items():
        if key not in SHORTHANDS:
            set_path(doc, key, copy.deepcopy(value))


def _ground_factor(doc: dict[str, Any], k: Any) -> None:
    if isinstance(k, bool) or not isinstance(k, (int, float)):
        raise ScenarioError("ground_factor", k, "a number k > 0 (floor mu / planned mu)")
    schedule = doc["friction"]["schedule"]  # to_dict always writes it
    doc["friction"]["ground"] = [
        {**e, "mu": e["mu"] * k} if isinstance(e.get("mu"), (int, float)) else dict(e)
        for e in schedule
    ]


def _lookup(doc: dict[str, Any], path: str) -> Any:
    """The value at ``path`` in ``doc``, or None if there is none."""
    node: Any = doc
    try:
        for part in split_path(path):
            node = node[part]
    except (KeyError, IndexError, TypeError, ValueError):
        return None
    return node


# --- reading a sweep file ---------------------------------------------------------------


def bundled() -> dict[str, Path]:
    """Name -> path of every sweep file shipped with the package."""
    root = resources.files("slipwalk") / "data" / "sweeps"
    return {
        Path(str(p)).stem: Path(str(p))
        for p in sorted(root.iterdir(), key=str)
        if str(p).endswith(".toml")
    }


def load(spec: str | Path) -> SweepSpec:
    """Load and check a sweep file from a path, or a bundled sweep by name."""
    path = Path(spec)
    if not path.exists():
        shipped = bundled()
        if str(spec) not in shipped:
            raise ScenarioError(
                "sweep",
                str(spec),
                f"an existing .toml file or a bundled sweep: {', '.join(shipped)}",
            )
        path = shipped[str(spec)]
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError("sweep file", str(path), f"valid TOML ({exc})") from exc
    except (OSError, UnicodeDecodeError) as exc:
        raise ScenarioError("sweep file", str(path), f"a readable UTF-8 file ({exc})") from exc
    return parse_sweep(data, str(path))


def parse_sweep(data: dict[str, Any], source: str = "<sweep>") -> SweepSpec:
    """A checked [`SweepSpec`][slipwalk.sweep.spec.SweepSpec] from a parsed TOML document (its
    points are checked by [`SweepSpec.check`][slipwalk.sweep.spec.SweepSpec.check]). Relative
    ``base`` paths are taken from ``source``'s folder first, then the current folder, then the
    bundled scenarios."""
    for key, value in data.items():
        if key not in TOP_KEYS:
            close = difflib.get_close_matches(key, list(TOP_KEYS), n=1)
            hint = f"; did you mean '{close[0]}'?" if close else ""
            raise SweepError(source, key, f"unknown key: expected one of {list(TOP_KEYS)}{hint}")
        want, what = TOP_KEYS[key]
        ok = (
            isinstance(value, (int, float)) and not isinstance(value, bool)
            if want is float
            else isinstance(value, want)
        )
        if not ok:
            raise SweepError(source, key, f"{_text(value)} is not {what}")
    if "base" not in data:
        raise SweepError(source, "base", f"missing: {TOP_KEYS['base'][1]}")
    base_scenario = _base(source, data["base"])
    set_values = _flat(source, "set", data.get("set", {}))
    grid = _flat(source, "grid", data.get("grid", {}))
    random_table = dict(data.get("random", {}))
    n = random_table.pop("n", 0)
    seed = random_table.pop("seed", 0)
    for name, v in (("n", n), ("seed", seed)):
        if isinstance(v, bool) or not isinstance(v, int) or v < 0:
            raise SweepError(source, f"[random] {name}", f"{_text(v)} is not an integer >= 0")
    ranges = _flat(source, "random", random_table, leaf=_is_distribution)
    for key in ranges:
        for where, other in (("set", set_values), ("grid", grid)):
            if key in other:
                raise SweepError(source, f"[random] {key}", f"also in [{where}]: give it once")
    for key in grid:
        if key in set_values:
            raise SweepError(source, f"[grid] {key}", "also in [set]: give it once")
    _check_conflicts(source, set_values)
    _check_conflicts(source, {**grid, **ranges})
    if "ground_factor" in set_values or "ground_factor" in grid or "ground_factor" in ranges:
        for where, table in (("set", set_values), ("grid", grid), ("random", ranges)):
            if any(_under(k, "friction.ground") for k in table):
                raise SweepError(
                    source, f"[{where}] friction.ground", "conflicts with ground_factor: give one"
                )
    base_doc = base_scenario.to_dict()
    for key in (*set_values, *grid, *ranges):
        _check_path(source, key, base_doc)
    doc = copy.deepcopy(base_doc)
    try:
        _apply(doc, set_values)
        parse(doc, source)  # [set] alone: its errors name no point
    except KeyError as exc:
        raise SweepError(source, "[set]", str(exc.args[0])) from exc
    except SlipwalkError as exc:
        raise SweepError(source, "[set]", _reason(exc)) from exc
    grid_values = {k: _column(source, k, v, base_doc) for k, v in grid.items()}
    distributions = {k: _distribution(source, k, v, base_doc) for k, v in ranges.items()}
    for key, vals in grid_values.items():
        if key not in SHORTHANDS and _lookup(base_doc, key) is None:
            _check_new_key(source, f"[grid] {key}", key, doc, vals[0])
    if not grid_values and n == 0:
        raise SweepError(source, "[grid]", "nothing to sweep: give [grid] values or [random] n > 0")
    if n and not distributions and not grid_values:
        raise SweepError(source, "[random]", f"n = {n} but no range and no [grid] to draw from")
    if distributions and not n:
        raise SweepError(source, "[random] n", "0 with keys to draw: set n > 0")
    spec = SweepSpec(
        source=source,
        base=data["base"],
        base_document=doc,
        set=set_values,
        grid=grid_values,
        random=distributions,
        n=n,
        seed=seed,
        solver=data.get("solver", "daqp"),
        steady_from=float(data["steady_from"]) if "steady_from" in data else None,
        plots=tuple(_plot(source, i, p) for i, p in enumerate(data.get("plot", []))),
        description=data.get("description", ""),
    )
    _check_plots(source, spec)
    if len(spec) > MAX_POINTS:
        raise SweepError(source, "[grid]", f"{len(spec)} points: at most {MAX_POINTS}")
    if spec.steady_from is not None and spec.steady_from < 0:
        raise SweepError(source, "steady_from", f"{spec.steady_from} is not a time >= 0 [s]")
    return spec


def _base(source: str, base: str) -> Scenario:
    here = Path(source).parent if source != "<sweep>" else Path.cwd()
    for candidate in (here / base, Path(base)):
        if candidate.is_file():
            return load_scenario(candidate)
    if base in bundled_scenarios():
        return load_scenario(base)
    raise SweepError(
        source,
        "base",
        f"{_text(base)} is neither a scenario file (looked in {here} and the current folder) "
        f"nor a bundled scenario: {', '.join(bundled_scenarios())}",
    )


def _is_distribution(v: Any) -> bool:
    return isinstance(v, list) or (
        isinstance(v, dict) and bool(set(v) & {"low", "high", "choices", "step"})
    )


def _flat(
    source: str, table: str, data: dict[str, Any], leaf=lambda v: not isinstance(v, dict)
) -> dict[str, Any]:
    """``data`` with nested tables as dotted keys (``gait.horizon = ...`` written without
    quotes is a table in TOML); a key given twice is an error."""
    out: dict[str, Any] = {}

    def walk(prefix: str, node: dict[str, Any]) -> None:
        for key, value in node.items():
            path = f"{prefix}.{key}" if prefix else key
            if isinstance(value, dict) and not leaf(value):
                walk(path, value)
                continue
            if path in out:
                raise SweepError(source, f"[{table}] {path}", "given twice")
            try:
                split_path(path)
            except ValueError:
                raise SweepError(
                    source,
                    f"[{table}] {path}",
                    "not a dotted path (e.g. gait.horizon, command[0].vx)",
                ) from None
            out[path] = value

    walk("", data)
    return out


def _check_conflicts(source: str, values: dict[str, Any]) -> None:
    """mu or vx with a path that undoes it, in the same layer: which one was meant? (A
    path that adds to it is fine: mu with friction.ground, vx with command[0].vy.)"""
    for short, path, allowed in (
        ("mu", "friction.schedule", ()),
        ("vx", "command", ("command[0].vy",)),
    ):
        if short in values:
            for key in values:
                if _under(key, path) and key not in allowed:
                    raise SweepError(
                        source, key, f"conflicts with the shorthand {short} ({SHORTHANDS[short]})"
                    )


def _check_path(source: str, key: str, base_doc: dict[str, Any]) -> None:
    """A path must lead into the scenario: through tables the base has (or that parse
    accepts), and only into arrays at indices that exist."""
    if key in SHORTHANDS:
        return
    try:
        set_path(copy.deepcopy(base_doc), key, 0)
    except KeyError as exc:
        raise SweepError(source, key, f"not a path into the base scenario: {exc.args[0]}") from None


def _check_new_key(source: str, where: str, key: str, doc: dict[str, Any], value: Any) -> None:
    """A path the base does not have (an optional key): one that parse refuses as a key,
    whatever its value, is an error of the sweep file, not of a point."""
    trial = copy.deepcopy(doc)
    set_path(trial, key, copy.deepcopy(value))
    try:
        parse(trial, source)
    except SlipwalkError as exc:
        wrong = getattr(exc, "field", "")
        if "one of the keys" in getattr(exc, "allowed", "") and key.startswith(wrong):
            raise SweepError(source, where, _reason(exc)) from exc


def _column(source: str, key: str, values: Any, base_doc: dict[str, Any]) -> tuple[Any, ...]:
    """A grid key's values, numbers of a float key as floats (one type per column)."""
    if not isinstance(values, list):
        raise SweepError(source, f"[grid] {key}", f"{_text(values)} is not an array of values")
    if not values:
        raise SweepError(source, f"[grid] {key}", "an empty array: give at least one value")
    if _is_float_key(key, base_doc):
        values = [float(v) if isinstance(v, int) and not isinstance(v, bool) else v for v in values]
    seen: set[str] = set()
    for v in values:
        text = json.dumps(v, sort_keys=True, default=str)
        if text in seen:
            raise SweepError(source, f"[grid] {key}", f"the value {_text(v)} is given twice")
        seen.add(text)
    return tuple(values)


def _is_float_key(key: str, base_doc: dict[str, Any]) -> bool:
    return key in SHORTHANDS or isinstance(_lookup(base_doc, key), float)


def _distribution(source: str, key: str, v: Any, base_doc: dict[str, Any]) -> Distribution:
    where = f"[random] {key}"
    if isinstance(v, list):
        v = dict(zip(("low", "high"), v)) if len(v) == 2 else {"bad": v}
    unknown = set(v) - {"low", "high", "step", "choices"}
    if unknown:
        raise SweepError(
            source, where, "expected [low, high], { low, high, step } or { choices = [...] }"
        )
    if "choices" in v:
        if set(v) != {"choices"} or not isinstance(v["choices"], list) or not v["choices"]:
            raise SweepError(source, where, "choices: a non-empty array, alone")
        return Distribution(choices=tuple(v["choices"]))
    base_value = _lookup(base_doc, key)
    integer = isinstance(base_value, int) and not isinstance(base_value, bool)
    nums = {}
    for name in ("low", "high", "step"):
        if name in v:
            x = v[name]
            if isinstance(x, bool) or not isinstance(x, (int, float)) or not math.isfinite(x):
                raise SweepError(source, f"{where}.{name}", f"{_text(x)} is not a finite number")
            nums[name] = x
    if "low" not in nums or "high" not in nums:
        raise SweepError(source, where, "needs low and high")
    if not nums["low"] < nums["high"]:
        raise SweepError(source, where, f"low = {nums['low']} is not below high = {nums['high']}")
    if "step" in nums and nums["step"] <= 0:
        raise SweepError(source, f"{where}.step", f"{nums['step']} is not > 0")
    return Distribution(low=nums["low"], high=nums["high"], step=nums.get("step"), integer=integer)


def _check_plots(source: str, spec: SweepSpec) -> None:
    """Every ``[[plot]]`` names columns the table will have, and no two write one file:
    checked before anything runs."""
    from .columns import describe

    known = [c.name for c in describe()] + list(spec.grid) + list(spec.random)
    files: dict[str, int] = {}
    for i, p in enumerate(spec.plots):
        for key in ("x", "y", "hue", "color"):
            column = getattr(p, key)
            if column is not None and column not in known:
                close = difflib.get_close_matches(column, known, n=1)
                hint = f" (did you mean {close[0]!r}?)" if close else ""
                raise SweepError(
                    source, f"[[plot]] {i}.{key}",
                    f"{column!r} is not a column of the results{hint}: swept keys "
                    f"{list(spec.grid) + list(spec.random)} or a metric (docs/guide/sweeps.md)",
                )  # fmt: skip
        if p.name in files:
            raise SweepError(
                source, f"[[plot]] {i}", f"writes {p.name} as [[plot]] {files[p.name]} does: "
                "give it its own file",
            )  # fmt: skip
        files[p.name] = i


def _plot(source: str, i: int, p: Any) -> Plot:
    where = f"[[plot]] {i}"
    if not isinstance(p, dict):
        raise SweepError(source, where, "a table with x, y (hue or color, file, title)")
    for key, value in p.items():
        if key not in PLOT_KEYS:
            raise SweepError(source, f"{where}.{key}", f"unknown key: expected one of {PLOT_KEYS}")
        if not isinstance(value, str):
            raise SweepError(source, f"{where}.{key}", f"{_text(value)} is not a string")
    for key in ("x", "y"):
        if key not in p:
            raise SweepError(source, f"{where}.{key}", "missing: a column name")
    if "hue" in p and "color" in p:
        raise SweepError(source, where, "hue (line plot) or color (heatmap), not both")
    return Plot(**p)


__all__ = [
    "Distribution",
    "Plot",
    "SHORTHANDS",
    "SweepError",
    "SweepSpec",
    "bundled",
    "load",
    "parse_sweep",
    "set_path",
    "split_path",
]
