"""Friction estimation from measured contacts: a friction map learned as the robot walks.

Pure (numpy only) and testable on synthetic contact data; the physics loops
([`slipwalk.physics`][slipwalk.physics]) and the LIPM's slip model feed it one
[`SoleReading`][slipwalk.estimation.estimator.SoleReading] per sole per tick, and the MPC and the
controllers' friction cones read
[`FrictionEstimator.value`][slipwalk.estimation.estimator.FrictionEstimator.value]. The model and the
slip detection rule are in ``docs/guide/estimation.md``.

Imports the bottom layer only (errors, params).
"""

from .estimator import SLIP_KINDS, FrictionEstimator, Slip, SoleReading, contact_motion
from .map import Cell, FrictionMap, MapTable
from .params import ESTIMATE_MODES, Estimation, EstimatorParams
from .synthetic import coulomb

__all__ = [
    "ESTIMATE_MODES",
    "SLIP_KINDS",
    "Cell",
    "Estimation",
    "EstimatorParams",
    "FrictionEstimator",
    "FrictionMap",
    "MapTable",
    "Slip",
    "SoleReading",
    "contact_motion",
    "coulomb",
]
