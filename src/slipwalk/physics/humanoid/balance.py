"""DCM balance feedback for a position-controlled humanoid (Englsberger et al. 2015,
in the form used with position control by Caron et al.'s lipm_walking_controller).

The LIPM's divergent component of motion ``xi = c + c'/omega`` obeys
``xi' = omega (xi - z)``. From the measured CoM ``c`` and velocity ``c'`` and the
plan's ``c_ref, c'_ref, z_ref``, the desired ZMP

    z_d = clamp( z_ref + (1 + k / omega) (xi - xi_ref),  support shrunk by margin )

makes the DCM error decay as ``exp(-k t)`` (while the clamp is inactive). A
position-controlled robot produces a ZMP by moving its CoM, so the IK's CoM reference is
the plan plus a correction ``dc`` that follows the LIPM whose ZMP is ``z_d - z_ref``:

    dc'' = omega² (dc - (z_d - z_ref)),    c_cmd = c_ref + dc

integrated every control tick (semi-implicit Euler) and bounded by ``max_offset``. With
perfect tracking the correction's own DCM error obeys the same ``-k`` decay, so the loop
settles; what it corrects are the LIPM's modelling errors (the swing leg's and the arms'
inertia, servo sag, a sliding foot) as seen in the measured CoM.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...errors import ParameterError
from ...params import check_nonnegative, check_positive


@dataclass(frozen=True)
class BalanceParams:
    """The DCM feedback; ``enabled = False`` sends the plan's CoM unchanged."""

    enabled: bool = True
    dcm_gain: float = 1.0  # [-] K: CoM correction per metre of DCM error
    zmp_margin: float = 0.02  # [m] desired ZMP kept this far inside the support soles
    max_offset: float = 0.08  # [m] bound on each axis of the CoM correction dc

    def __post_init__(self) -> None:
        if not isinstance(self.enabled, bool):
            raise ParameterError("balance.enabled", self.enabled, "true or false")
        check_positive("balance.dcm_gain", self.dcm_gain)
        check_nonnegative("balance.zmp_margin", self.zmp_margin)
        check_positive("balance.max_offset", self.max_offset)


class DCMFeedback:
    """The feedback's state (``dc``, ``dc'``) and one tick of it.

    Args:
        params: gains and bounds.
        omega: [1/s] the LIPM's ``sqrt(g / h)``.
        dt: [s] the control period.
    """

    def __init__(self, params: BalanceParams, omega: float, dt: float) -> None:
        self.params = params
        self.omega = float(omega)
        self.dt = float(dt)
        self.offset = np.zeros(2)  # [m] dc
        self.rate = np.zeros(2)  # [m/s] dc'
        self.zmp = np.zeros(2)  # [m] the last desired ZMP

    def step(
        self,
        com: np.ndarray,
        dcom: np.ndarray,
        com_ref: np.ndarray,
        dcom_ref: np.ndarray,
        zmp_ref: np.ndarray,
        support: tuple[np.ndarray, np.ndarray],
    ) -> np.ndarray:
        """The CoM correction dc (2,) [m] for this tick.

        com, dcom: (2,) measured CoM [m] and velocity [m/s]; com_ref, dcom_ref, zmp_ref:
        (2,) the plan's; support: ((2,), (2,)) lower and upper corner [m] of the support
        region (the soles in contact).
        """
        p, w = self.params, self.omega
        lo, hi = support[0] + p.zmp_margin, support[1] - p.zmp_margin
        err = (com - com_ref) + (dcom - dcom_ref) / w  # xi - xi_ref
        z = zmp_ref + (1.0 + p.dcm_gain / w) * err
        self.zmp = np.clip(z, np.minimum(lo, hi), np.maximum(lo, hi))
        if p.enabled:
            self.offset = np.clip(-p.dcm_gain * err, -p.max_offset, p.max_offset)
        return self.offset


def dcm(com: np.ndarray, dcom: np.ndarray, omega: float) -> np.ndarray:
    """``c + c'/omega`` [m] for (..., 2) arrays."""
    return com + dcom / omega


__all__ = ["BalanceParams", "DCMFeedback", "dcm"]
