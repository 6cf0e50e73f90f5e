"""The friction map: what the contacts proved about each cell of the floor.

The floor is cut into square cells of side ``cell`` (a grid from the world origin). A
sole covers the cells its axis-aligned box overlaps with positive area (the rule of
:mod:`slipwalk.scenario.terrain`, where a sole meets the lowest friction under it). A
sole that held a force ratio ``r`` proves ``mu >= r`` in every cell under it; a sole that
slid at ``r`` proves that the lowest ``mu`` under it is at most ``r``, which the map
writes into every cell under it (the conservative reading). Each cell keeps the bounds
``lower <= mu <= upper``; evidence that contradicts a bound by more than ``tolerance``
replaces it (the floor changed since: the newest evidence wins), so ``lower <= upper``
always holds.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..params import check_positive


class Cell:
    """What is known of one cell: ``lower <= mu <= upper`` (``upper`` inf: nothing slid
    there), how many readings held and slid, and when the last one came [s]."""

    __slots__ = ("lower", "upper", "held", "slid", "t_first", "t_last")

    def __init__(self, t: float) -> None:
        self.lower = 0.0
        self.upper = math.inf
        self.held = 0
        self.slid = 0
        self.t_first = self.t_last = t

    @property
    def estimate(self) -> float:
        """The cell's point estimate: the ratio that slid (Coulomb: sliding friction is
        the ratio measured), else NaN (only ``mu >= lower`` is known)."""
        return self.upper if self.slid else math.nan


@dataclass(frozen=True)
class MapTable:
    """Every cell that was walked on, one row each (C rows).

    Attributes:
        x, y: (C,) [m] the cell's centre.
        lower, upper: (C,) [-] the bounds on its friction (upper inf: nothing slid).
        estimate: (C,) [-] the point estimate (the ratio that slid), NaN if none slid.
        held, slid: (C,) readings that held, that slid.
        t_first, t_last: (C,) [s] the first and the last reading.
    """

    x: np.ndarray
    y: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    estimate: np.ndarray
    held: np.ndarray
    slid: np.ndarray
    t_first: np.ndarray
    t_last: np.ndarray

    def __len__(self) -> int:
        return len(self.x)


class FrictionMap:
    """Cells of side ``cell`` [m] with the bounds their contacts proved.

    :meth:`held` and :meth:`slid` write a sole's reading into the cells under it;
    :meth:`bounds` reads them back for a sole; :meth:`table` is every cell walked on.
    """

    def __init__(self, cell: float, tolerance: float = 0.0) -> None:
        self.size = check_positive("estimator.cell", cell)
        self.tolerance = float(tolerance)
        self.cells: dict[tuple[int, int], Cell] = {}

    def keys(self, centre: np.ndarray, half: np.ndarray) -> list[tuple[int, int]]:
        """The cells the box ``centre +- half`` (2,) [m] overlaps with positive area."""
        c = self.size
        lo = np.floor((np.asarray(centre) - half) / c).astype(int)
        hi = np.ceil((np.asarray(centre) + half) / c).astype(int)  # exclusive
        return [(i, j) for i in range(lo[0], hi[0]) for j in range(lo[1], hi[1])]

    def held(self, centre: np.ndarray, half: np.ndarray, ratio: float, t: float) -> None:
        """A sole at ``centre`` held the force ratio ``ratio`` at ``t`` [s]: ``mu >=
        ratio`` under it (an upper bound below ``ratio - tolerance`` is dropped)."""
        for key in self.keys(centre, half):
            cell = self.cells.get(key)
            if cell is None:
                cell = self.cells[key] = Cell(t)
            if ratio > cell.upper + self.tolerance:
                cell.upper, cell.slid = math.inf, 0  # stale: the floor got grippier
            cell.lower = max(cell.lower, min(ratio, cell.upper))
            cell.held += 1
            cell.t_last = t

    def slid(self, centre: np.ndarray, half: np.ndarray, ratio: float, t: float) -> None:
        """A sole at ``centre`` slid at the force ratio ``ratio`` at ``t`` [s]: ``mu <=
        ratio`` under it (a lower bound above ``ratio + tolerance`` is dropped)."""
        for key in self.keys(centre, half):
            cell = self.cells.get(key)
            if cell is None:
                cell = self.cells[key] = Cell(t)
            cell.upper = min(cell.upper, ratio)
            if cell.lower > ratio + self.tolerance:
                cell.lower = 0.0  # stale: the floor got more slippery
            cell.lower = min(cell.lower, cell.upper)
            cell.slid += 1
            cell.t_last = t

    def under(self, centre: np.ndarray, half: np.ndarray) -> list[Cell | None]:
        """The cells under a sole (None where nothing was read yet)."""
        return [self.cells.get(k) for k in self.keys(centre, half)]

    def bounds(self, centre: np.ndarray, half: np.ndarray) -> tuple[float, float]:
        """(lower, upper) on the lowest friction under a sole: the least of each bound
        over the cells under it (a cell not walked on: 0 and inf)."""
        cells = self.under(centre, half)
        lower = min((c.lower if c is not None else 0.0) for c in cells)
        upper = min((c.upper if c is not None else math.inf) for c in cells)
        return lower, upper

    def table(self) -> MapTable:
        """Every cell walked on, sorted by the first reading."""
        items = sorted(self.cells.items(), key=lambda kv: (kv[1].t_first, kv[0]))
        c = self.size

        def col(f, dtype=float) -> np.ndarray:
            return np.array([f(k, v) for k, v in items], dtype=dtype).reshape(len(items))

        return MapTable(
            x=col(lambda k, v: (k[0] + 0.5) * c),
            y=col(lambda k, v: (k[1] + 0.5) * c),
            lower=col(lambda k, v: v.lower),
            upper=col(lambda k, v: v.upper),
            estimate=col(lambda k, v: v.estimate),
            held=col(lambda k, v: v.held, int),
            slid=col(lambda k, v: v.slid, int),
            t_first=col(lambda k, v: v.t_first),
            t_last=col(lambda k, v: v.t_last),
        )


__all__ = ["Cell", "FrictionMap", "MapTable"]
