"""Weight tables: friction -> cost weights, as ``slipwalk tune`` writes them, used on line.

A table is a list of friction bins ``[lo, hi)`` that follow each other, each with its
weights ``beta, gamma, delta``. A scenario names one (``[weights] table = "FILE"``, or a
bundled robot's name: ``"biped"``, ``"talos"``, ``"g1"``) and the closed loop plans each
sample with the weights of the bin of the lowest friction it is told under the horizon
([`Walker`][slipwalk.scenario.closed_loop.Walker]): the bin is picked, not interpolated, so
the MPC keeps one precomputed QP per bin (interpolated weights would rebuild the QP's
Hessian at every change) and the weights change only between samples. Below the first bin
the first bin's weights apply, above the last the last's.

The file (TOML)::

    [provenance]            # who made it: robot, commands, trials, seed, slipwalk, command
    robot = "biped"
    ...
    [[bin]]
    mu = [0.15, 0.24]       # [-] lo, hi of the told friction
    beta = 1.0
    gamma = 12.5
    delta = 3.1
    tracked = 0.93          # [-] what the tune measured (for the reader; optional)
"""

from __future__ import annotations

import difflib
import json
import math
import os
import tomllib
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

from ..errors import MISSING, ParameterError, ScenarioError
from ..params import Weights

BIN_KEYS = {"mu", "beta", "gamma", "delta", "tracked", "slip", "feasible", "trials"}
TABLE_KEYS = {"provenance", "bin"}


@dataclass(frozen=True)
class WeightBin:
    """One friction bin of a table.

    Attributes:
        lo, hi: [-] the told friction ``mu_av`` the bin covers, ``[lo, hi)``.
        beta, gamma, delta: the weights planned with on it (as ``[weights]``).
        tracked: [-] the share of the command the tune measured with them (NaN: unknown).
        slip: [m] the worst total slip the tune measured (NaN: unknown).
        feasible: whether the tune found them within its constraints.
    """

    lo: float
    hi: float
    beta: float
    gamma: float
    delta: float
    tracked: float = math.nan
    slip: float = math.nan
    feasible: bool = True

    def __post_init__(self) -> None:
        for name in ("lo", "hi"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not 0 <= v < math.inf:
                raise ParameterError(f"bin.mu ({name})", v, "a finite friction >= 0")
        if not self.hi > self.lo:
            raise ParameterError("bin.mu", [self.lo, self.hi], "[lo, hi] with hi > lo")
        Weights(beta=self.beta, gamma=self.gamma, delta=self.delta)  # checks them

    @property
    def weights(self) -> dict[str, float]:
        return {"beta": self.beta, "gamma": self.gamma, "delta": self.delta}


@dataclass(frozen=True)
class WeightTable:
    """Friction -> weights (see the module's docstring).

    Attributes:
        bins: ascending, each starting where the one before ends.
        provenance: ``(key, value)`` pairs: robot, commands, trials, seed, slipwalk, ...
        source: what the scenario named it by (a bundled name or a path), written back.
    """

    bins: tuple[WeightBin, ...]
    provenance: tuple[tuple[str, Any], ...] = ()
    source: str = ""

    def __post_init__(self) -> None:
        if not isinstance(self.bins, tuple) or not self.bins:
            raise ParameterError("bin", self.bins, "at least one [[bin]]")
        for i, (a, b) in enumerate(zip(self.bins[:-1], self.bins[1:])):
            if not math.isclose(a.hi, b.lo, rel_tol=0, abs_tol=1e-9):
                raise ParameterError(
                    f"bin[{i + 1}].mu",
                    [b.lo, b.hi],
                    f"a bin starting where bin[{i}] ends ({a.hi:g})",
                )

    @property
    def info(self) -> dict[str, Any]:
        return dict(self.provenance)

    def index(self, mu: float) -> int:
        """The bin of the friction ``mu`` (the first below it, the last above it)."""
        for i, b in enumerate(self.bins[:-1]):
            if mu < b.hi - 1e-12:
                return i
        return len(self.bins) - 1

    def weights(self, mu: float, base: Weights | None = None) -> Weights:
        """The weights planned with at the friction ``mu``; ``base``'s regularisers."""
        base = base if base is not None else Weights()
        w = self.bins[self.index(mu)]
        return Weights(w.beta, w.gamma, w.delta, base.alpha, base.footstep)


def bundled_tables() -> dict[str, Path]:
    """Name -> path of every weight table shipped with the package."""
    root = resources.files("slipwalk") / "data" / "weights"
    if not root.is_dir():
        return {}
    return {
        Path(str(p)).stem: Path(str(p))
        for p in sorted(root.iterdir(), key=str)
        if str(p).endswith(".toml")
    }


def _resolve(spec: str, base: Path | None) -> Path:
    """The file ``spec`` names: a path (relative to ``base``, the scenario's folder, or
    the working directory), else a bundled table's name."""
    for p in ([base / spec] if base is not None else []) + [Path(spec)]:
        try:
            if p.is_file():
                return p
        except OSError:
            continue
    shipped = bundled_tables()
    if spec in shipped:
        return shipped[spec]
    close = difflib.get_close_matches(spec, list(shipped), n=1)
    raise ScenarioError(
        "weights.table", spec, f"a weight table file or a bundled name: {', '.join(shipped)}",
        f"did you mean '{close[0]}'?" if close else "",
    )  # fmt: skip


def parse_table(data: dict[str, Any], source: str = "") -> WeightTable:
    """A validated table from a parsed TOML document (errors name ``bin[i].key``, after
    ``weights.table SOURCE:`` when the source is given)."""
    try:
        return _parse_table(data, source)
    except ScenarioError as exc:
        if not source:
            raise
        raise ScenarioError(f"weights.table {source}: {exc.field}", exc.value, exc.allowed) from exc


def _parse_table(data: dict[str, Any], source: str) -> WeightTable:
    for key in data:
        if key not in TABLE_KEYS:
            raise ScenarioError(key, data[key], f"one of {sorted(TABLE_KEYS)}")
    prov = data.get("provenance", {})
    if not isinstance(prov, dict):
        raise ScenarioError("provenance", prov, "a table")
    entries = data.get("bin", [])
    if not isinstance(entries, list) or not all(isinstance(e, dict) for e in entries):
        raise ScenarioError("bin", entries, "an array of tables [[bin]]")
    bins = []
    for i, e in enumerate(entries):
        for key in e:
            if key not in BIN_KEYS:
                raise ScenarioError(
                    f"bin[{i}].{key}", e[key], f"one of the keys {sorted(BIN_KEYS)}"
                )
        for key in ("mu", "beta", "gamma", "delta"):
            if key not in e:
                raise ScenarioError(f"bin[{i}].{key}", MISSING, "a value")
        mu = e["mu"]
        if not (isinstance(mu, list) and len(mu) == 2):
            raise ScenarioError(f"bin[{i}].mu", mu, "[lo, hi], the bin's friction")
        try:
            bins.append(
                WeightBin(
                    lo=mu[0], hi=mu[1], beta=e["beta"], gamma=e["gamma"], delta=e["delta"],
                    tracked=float(e.get("tracked", math.nan)), slip=float(e.get("slip", math.nan)),
                    feasible=bool(e.get("feasible", True)),
                )
            )  # fmt: skip
        except ParameterError as exc:
            where = exc.field.replace("weights.", f"bin[{i}].").replace("bin.", f"bin[{i}].")
            raise ScenarioError(where, exc.value, exc.allowed) from exc
    items = tuple((k, tuple(v) if isinstance(v, list) else v) for k, v in prov.items())
    try:
        return WeightTable(tuple(bins), items, source)
    except ParameterError as exc:
        raise ScenarioError(exc.field, exc.value, exc.allowed) from exc


def load_table(
    spec: str | os.PathLike, base: Path | None = None, robot: str | None = None
) -> WeightTable:
    """The table a scenario names: a path (relative to ``base``), or a bundled name; with
    ``robot`` (the scenario's ``[robot] model``, "" the point-mass biped) only that robot's
    bundled table.

    Raises:
        ScenarioError: no such file or name, another robot's bundled table, not TOML, or a
            bad bin.
    """
    if not isinstance(spec, (str, os.PathLike)) or not str(spec):
        raise ScenarioError("weights.table", spec, "a weight table file or a bundled name")
    path = _resolve(str(spec), base)
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise ScenarioError("weights.table", str(path), f"a TOML weight table ({exc})") from exc
    except OSError as exc:
        raise ScenarioError(
            "weights.table", str(path), f"a readable file ({exc.strerror})"
        ) from exc
    bundled = path == bundled_tables().get(str(spec))
    own = robot or "biped"  # bundled tables are named by their robot
    if bundled and robot is not None and str(spec) != own:
        mine = f'"{own}" (its robot\'s bundled table) or ' if own in bundled_tables() else ""
        raise ScenarioError(
            "weights.table", str(spec), f"{mine}a weight table file",
            f'the bundled "{spec}" table is tuned on {spec} walks; this scenario is for '
            f'{robot or "the point-mass biped"} (robot.model)',
        )  # fmt: skip
    return parse_table(data, str(spec) if bundled else str(path))


def _value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return repr(v)  # TOML reads nan and inf as Python writes them
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    if isinstance(v, int):
        return str(v)
    return json.dumps(str(v))


def dumps_table(table: WeightTable, header: str = "") -> str:
    """The table as TOML that [`parse_table`][slipwalk.scenario.weights.parse_table] reads back
    value for value (floats with ``repr``)."""
    lines = [f"# {h}" if h else "#" for h in header.splitlines()] if header else []
    lines += ["[provenance]"]
    lines += [f"{k} = {_value(v)}" for k, v in table.provenance]
    for b in table.bins:
        lines += [
            "",
            "[[bin]]",
            f"mu = [{b.lo!r}, {b.hi!r}]  # [-] told friction, [lo, hi)",
            f"beta = {b.beta!r}",
            f"gamma = {b.gamma!r}",
            f"delta = {b.delta!r}",
            f"tracked = {_value(b.tracked)}  # [-] share of the command the tune measured",
            f"slip = {_value(b.slip)}  # [m] the worst total slip it measured",
            f"feasible = {_value(b.feasible)}",
        ]
    return "\n".join(lines) + "\n"


__all__ = [
    "WeightBin", "WeightTable", "bundled_tables", "dumps_table", "load_table", "parse_table",
]  # fmt: skip
