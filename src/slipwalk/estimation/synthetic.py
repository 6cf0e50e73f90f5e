"""Contact readings of a Coulomb floor, for the estimator without physics (tests, the
LIPM's slip model): what a sole reads when it is asked for a force."""

from __future__ import annotations

import numpy as np

from .estimator import SoleReading

TOLERANCE = 1e-9  # [-] a ratio this close above mu still holds (as ``ground_exceeded``)


def coulomb(demand: np.ndarray, mu: float, position: np.ndarray, slide_speed: float) -> SoleReading:
    """The reading of a sole asked for the force ``demand`` (3,) [N] (world, z up) on a
    floor of friction ``mu``: within the cone (``|d_xy| <= (mu + TOLERANCE) d_z``) it
    holds still and reads ``demand``; outside it slides at ``slide_speed`` [m/s] against
    ``d_xy`` (the floor pushes along ``d_xy``, so the sole moves the other way) and reads
    the force saturated on the cone, ``|f_xy| = mu d_z``."""
    d = np.asarray(demand, dtype=float)
    pos = np.asarray(position, dtype=float)
    tangential = float(np.hypot(d[0], d[1]))
    if tangential <= (mu + TOLERANCE) * d[2]:
        return SoleReading(d.copy(), np.zeros(2), pos.copy())
    direction = d[:2] / tangential
    force = np.array([*(mu * d[2] * direction), d[2]])
    return SoleReading(force, -slide_speed * direction, pos.copy())


__all__ = ["coulomb"]
