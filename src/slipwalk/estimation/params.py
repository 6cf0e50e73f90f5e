"""What the friction estimator is told: how to read contacts, and what to give the MPC."""

from __future__ import annotations

from dataclasses import dataclass, field

from ..errors import ParameterError
from ..params import check_int, check_nonnegative, check_positive

ESTIMATE_MODES: tuple[str, ...] = ("off", "online")


@dataclass(frozen=True)
class EstimatorParams:
    """The estimator's numbers (``[estimator]`` in a scenario file).

    The slip detection rule, on the speed of a sole's contact (its corners' speeds
    weighted by the load its CoP puts on them, `contact_motion`: a sole rolling about an
    edge does not slide): a sole in contact carrying at least ``min_load`` of the weight
    *slides* once that speed stays above ``slip_speed`` for ``slip_ticks`` readings in a
    row, and *holds* once it stays below ``stick_speed`` for ``hold_ticks`` readings in a
    row. Readings in between are a *creep*: their distance adds up over the contact (from
    its touch-down, or its last slip) and once it reaches ``creep_distance`` the sole has
    slipped (a soft contact, or a sole whose corners ride their cones, creeps below the
    speed of a slide). A sole whose CoP is within ``corner`` of one of its corners stands on
    that corner (it pivots or tips about it, and a soft contact loaded on one point creeps
    at a fraction of ``mu``): its readings prove nothing, as a light sole's do not.

    Attributes:
        cell: [m] side of a square cell of the friction map (a grid from the origin).
        min_load: [-] fraction of the robot's weight below which a sole's ratio is noise.
        slip_speed: [m/s] a loaded sole faster than this is sliding.
        slip_ticks: [-] readings in a row above ``slip_speed`` that detect a slip.
        stick_speed: [m/s] a loaded sole slower than this holds its force ratio.
        hold_ticks: [-] readings in a row below ``stick_speed`` that prove a hold.
        creep_distance: [m] the distance a contact creeps (readings between
            ``stick_speed`` and ``slip_speed``) before it counts as a slip.
        corner: [m] a sole whose CoP is this near one of its corners (along its length
            and its width) stands on that corner: its readings are not used.
        margin: [-] the MPC is given ``(1 - margin)`` times the friction a slip read.
        tolerance: [-] by how much a new ratio must contradict a bound to replace it
            (the floor changed: the newest evidence wins).
        recovery: [1/s] after the last slip the cells nobody has walked on get the slip's
            value, rising by this fraction per second (exponentially) back to the prior,
            so the walk speeds up again past a slippery stretch; 0: it stays careful.
        unsure: [s] how long after a slip the estimate counts as uncertain (the MPC's
            ``adapt_delta`` applies).
    """

    cell: float = 0.1  # [m]
    min_load: float = 0.05  # [-] of the weight
    slip_speed: float = 0.01  # [m/s]
    slip_ticks: int = 3  # [-]
    stick_speed: float = 0.002  # [m/s]
    hold_ticks: int = 5  # [-]
    creep_distance: float = 5e-5  # [m]
    corner: float = 1e-3  # [m]
    margin: float = 0.05  # [-]
    tolerance: float = 0.02  # [-] force ratio
    recovery: float = 0.0  # [1/s]
    unsure: float = 2.0  # [s]

    def __post_init__(self) -> None:
        for name in ("cell", "slip_speed", "stick_speed", "creep_distance"):
            check_positive(f"estimator.{name}", getattr(self, name))
        for name in ("tolerance", "unsure", "recovery", "corner"):
            check_nonnegative(f"estimator.{name}", getattr(self, name))
        for name in ("slip_ticks", "hold_ticks"):
            check_int(f"estimator.{name}", getattr(self, name), 1)
        if not 0.0 <= check_nonnegative("estimator.min_load", self.min_load) < 1.0:
            raise ParameterError("estimator.min_load", self.min_load, "a fraction in [0, 1)")
        if not 0.0 <= check_nonnegative("estimator.margin", self.margin) < 1.0:
            raise ParameterError("estimator.margin", self.margin, "a fraction in [0, 1)")
        if self.stick_speed >= self.slip_speed:
            raise ParameterError(
                "estimator.stick_speed", self.stick_speed,
                f"below estimator.slip_speed = {self.slip_speed:g} m/s",
            )  # fmt: skip


@dataclass(frozen=True)
class Estimation:
    """Whether the floor's friction is estimated on line, and how the MPC adapts.

    Attributes:
        mode: ``"off"`` (the paper: the MPC trusts what it is told) or ``"online"``
            (what it is told is the prior; the estimator corrects it from the contacts).
        adapt_delta: [1/m^2] the MPC's delta while the estimate is uncertain (within
            ``params.unsure`` of a slip); 0: delta is not changed.
        params: the estimator's numbers.
    """

    mode: str = "off"
    adapt_delta: float = 0.0  # [1/m^2]
    params: EstimatorParams = field(default_factory=EstimatorParams)

    def __post_init__(self) -> None:
        if self.mode not in ESTIMATE_MODES:
            raise ParameterError("friction.estimate", self.mode, f"one of {list(ESTIMATE_MODES)}")
        object.__setattr__(
            self, "adapt_delta", check_nonnegative("friction.adapt_delta", self.adapt_delta)
        )
        if not isinstance(self.params, EstimatorParams):
            raise ParameterError("estimator", self.params, "an EstimatorParams")

    @property
    def online(self) -> bool:
        return self.mode == "online"


__all__ = ["ESTIMATE_MODES", "Estimation", "EstimatorParams"]
