"""DCM balance feedback for a position-controlled humanoid (after Englsberger et al.
2015 and Caron et al.'s lipm_walking_controller).

The LIPM's divergent component of motion ``xi = c + c'/omega`` obeys
``xi' = omega (xi - z)``. A position-controlled robot makes its ZMP by moving its CoM,
so the feedback corrects the CoM the IK is given, from the measured CoM ``c``, ``c'``
(the whole robot's) and the plan's ``c_ref``, ``c'_ref``:

    c_cmd = c_ref - K (xi - xi_ref),     |c_cmd - c_ref| <= max_offset per axis

With the CoM tracking its command, ``e = c - c_ref`` obeys ``e = -K (e + e'/omega)``:
``e' = -omega (1 + K) / K e``, an error decaying at ``omega (1 + K)/K`` (13 1/s for
K = 1 on Talos). What it corrects are the LIPM's modelling errors as the measured CoM
shows them (servo sag, the swing leg's and the arms' inertia, a sliding sole). The desired
ZMP of the DCM law ``z_d = z_ref + (1 + K/omega)(xi - xi_ref)``, clamped to the support
soles less a margin, is kept for the foot damping
([`.simulate`][slipwalk.physics.humanoid.simulate]) and the logs.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...errors import ParameterError
from ...params import check_nonnegative, check_positive


@dataclass(frozen=True)
class BalanceParams:
    """The DCM feedback; ``enabled = False`` sends the plan's CoM unchanged (the desired
    ZMP is still computed)."""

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
    """One tick of the feedback: the CoM correction and the desired ZMP.

    Args:
        params: gains and bounds.
        omega: [1/s] the LIPM's ``sqrt(g / h)``.
    """

    def __init__(self, params: BalanceParams, omega: float) -> None:
        self.params = params
        self.omega = float(omega)
        self.offset = np.zeros(2)  # [m] c_cmd - c_ref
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
        """The CoM correction ``c_cmd - c_ref`` (2,) [m] for this tick.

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


__all__ = ["BalanceParams", "DCMFeedback"]
