"""The friction map: what the contacts proved about each cell of the floor.

The floor is cut into square cells of side ``cell`` (a grid from the world origin). A
sole covers the cells its axis-aligned box overlaps with positive area (the rule of
[`slipwalk.mpc.friction`][slipwalk.mpc.friction], where a sole meets the lowest
friction under it). A sole that held a force ratio ``r`` proves ``mu >= r`` in every cell under
it; a sole that slid at ``r`` proves that the lowest ``mu`` under it is at most ``r``, which
the map writes into every cell under it that can be that lowest one (the conservative reading:
a cell already proven grippier is spared). Each cell keeps ``lower <= upper`` (``lower`` a
bound on its ``mu``, ``upper`` a ratio that slid over it); evidence that contradicts what a
cell holds by more than ``tolerance`` replaces it (the floor changed since: the newest evidence
wins).
"""

from __future__ import annotations

import bisect
import math
from dataclasses import dataclass

import numpy as np

from ..params import check_positive

RESOLUTION = 1e-3  # [-] ratios that slid closer than this are kept as one (the lower)


class Cell:
    """What is known of one cell: ``lower <= mu`` (the largest ratio that held there),
    ``upper`` (the least ratio that slid over it; inf: none: Coulomb, a sliding sole
    carries the floor's ``mu``, so it is also the cell's point estimate), and when the first
    and the last reading came [s].

    ``slips`` keeps every distinct ratio that slid over the cell, sorted, so that a hold
    that contradicts the least of them drops only those below it (a slide straddling an
    icier cell next door), not what the cell's own slides proved."""

    __slots__ = ("lower", "slips", "t_first", "t_last")

    def __init__(self, t: float) -> None:
        self.lower = 0.0
        self.slips: list[float] = []
        self.t_first = self.t_last = t

    @property
    def upper(self) -> float:
        return self.slips[0] if self.slips else math.inf

    def add_slip(self, ratio: float) -> None:
        i = bisect.bisect_left(self.slips, ratio)
        if i < len(self.slips) and self.slips[i] - ratio < RESOLUTION:
            self.slips[i] = ratio
        elif not (i > 0 and ratio - self.slips[i - 1] < RESOLUTION):
            self.slips.insert(i, ratio)

    def drop_slip(self, ratio: float) -> None:
        """Forget the ratio ``ratio`` if the cell keeps it as it is (a slide that read
        more since; one merged into a lower ratio stays, as that one)."""
        i = bisect.bisect_left(self.slips, ratio)
        if i < len(self.slips) and self.slips[i] == ratio:
            del self.slips[i]

    def forget_slips_below(self, ratio: float) -> None:
        del self.slips[: bisect.bisect_left(self.slips, ratio)]


@dataclass(frozen=True)
class MapTable:
    """Every cell that was walked on, one row each (C rows).

    Attributes:
        x, y: (C,) [m] the cell's centre.
        lower, upper: (C,) [-] the bounds on its friction (upper inf: nothing slid; else
            also its point estimate, the least ratio that slid).
        t_first, t_last: (C,) [s] the first and the last reading.
        slips: (C,) every distinct ratio that slid over each cell, sorted (``upper`` the
            first).
    """

    x: np.ndarray
    y: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    t_first: np.ndarray
    t_last: np.ndarray
    slips: tuple[tuple[float, ...], ...]

    def __len__(self) -> int:
        return len(self.x)


class FrictionMap:
    """Cells of side ``cell`` [m] with the bounds their contacts proved.

    [`held`][slipwalk.estimation.map.FrictionMap.held] and
    [`slid`][slipwalk.estimation.map.FrictionMap.slid] write a sole's reading into the cells
    under it; [`bounds`][slipwalk.estimation.map.FrictionMap.bounds] reads them back for a
    sole; [`table`][slipwalk.estimation.map.FrictionMap.table] is every cell walked on.
    """

    def __init__(self, cell: float, tolerance: float = 0.0) -> None:
        self.size = check_positive("estimator.cell", cell)
        self.tolerance = float(tolerance)
        self.cells: dict[tuple[int, int], Cell] = {}

    def keys(self, centre: np.ndarray, half: np.ndarray) -> list[tuple[int, int]]:
        """The cells the box ``centre +- half`` (2,) [m] overlaps with positive area."""
        c = self.size
        x, y, hx, hy = float(centre[0]), float(centre[1]), float(half[0]), float(half[1])
        i0, i1 = math.floor((x - hx) / c), math.ceil((x + hx) / c)  # i1, j1 exclusive
        j0, j1 = math.floor((y - hy) / c), math.ceil((y + hy) / c)
        return [(i, j) for i in range(i0, i1) for j in range(j0, j1)]

    def held(self, centre: np.ndarray, half: np.ndarray, ratio: float, t: float) -> None:
        """A sole at ``centre`` held the force ratio ``ratio`` at ``t`` [s]: ``mu >=
        ratio`` under it (ratios that slid over a cell below ``ratio - tolerance`` are
        not its own, or no longer true: they are dropped)."""
        for key in self.keys(centre, half):
            cell = self.cells.get(key)
            if cell is None:
                cell = self.cells[key] = Cell(t)
            if ratio > cell.upper + self.tolerance:
                cell.forget_slips_below(ratio - self.tolerance)
            cell.lower = max(cell.lower, min(ratio, cell.upper))
            cell.t_last = t

    def slid(
        self, centre: np.ndarray, half: np.ndarray, ratio: float, t: float, was: float = 0.0
    ) -> None:
        """A sole at ``centre`` slid at the friction ``ratio`` at ``t`` [s]: the lowest
        ``mu`` under it is at most ``ratio``. It is written into the cells under it that
        may be that lowest one (``lower <= ratio + tolerance``); if none may, the floor
        changed: every cell under the sole forgets its lower bound and takes it. ``was``
        (> 0): the same slide wrote that ratio before and has read more since; it goes."""
        cells = []
        for key in self.keys(centre, half):
            cell = self.cells.get(key)
            if cell is None:
                cell = self.cells[key] = Cell(t)
            cells.append(cell)
        could = [c for c in cells if c.lower <= ratio + self.tolerance]
        if not could:  # stale: the floor got more slippery
            for c in cells:
                c.lower = 0.0
            could = cells
        for cell in could:
            if 0.0 < was < ratio:
                cell.drop_slip(was)
            cell.add_slip(ratio)
            cell.lower = min(cell.lower, cell.upper)
            cell.t_last = t
        for cell in cells:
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

        def col(f) -> np.ndarray:
            return np.array([f(k, v) for k, v in items], dtype=float).reshape(len(items))

        return MapTable(
            x=col(lambda k, v: (k[0] + 0.5) * c),
            y=col(lambda k, v: (k[1] + 0.5) * c),
            lower=col(lambda k, v: v.lower),
            upper=col(lambda k, v: v.upper),
            t_first=col(lambda k, v: v.t_first),
            t_last=col(lambda k, v: v.t_last),
            slips=tuple(tuple(v.slips) for _, v in items),
        )


__all__ = ["Cell", "FrictionMap", "MapTable"]
