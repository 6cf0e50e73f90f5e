"""What ``reproduce`` did: the runs, the claims, the figures and the report files."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .._version import __version__
from ..scenario import Run
from . import claims
from .claims import ClaimResult
from .experiment import SlipperyFloorExperiment


@dataclass
class Reproduction:
    """What ``reproduce`` did: the runs, the claims, the files, how long it took.

    Attributes:
        out: the output folder.
        solver: the QP solver the runs used.
        runs: scenario name -> its run.
        results: one result per claim, in the claims table's order.
        figures: figure name -> the files written (PNG, SVG).
        captions: figure name -> its caption.
        experiment: the MuJoCo replay of scenario 2, if it was run.
        unknown_floor: the unknown-floor experiment (oracle, unknown, estimated), if run.
        report_md: ``report.md``.
        report_html: ``report.html``.
        elapsed: [s] the whole call.
        version: the slipwalk version that made it.
    """

    out: Path
    solver: str
    runs: dict[str, Run]
    results: list[ClaimResult]
    figures: dict[str, list[Path]] = field(default_factory=dict)  # name -> [png, svg]
    captions: dict[str, str] = field(default_factory=dict)  # name -> caption
    experiment: SlipperyFloorExperiment | None = None  # MuJoCo replay, if installed
    beyond: dict[str, Run] = field(default_factory=dict)  # runs of the extras (beyond.py)
    notes: dict[str, str] = field(default_factory=dict)  # extra -> what its runs measured
    humanoid: Any = None  # humanoid.TalosExperiment, if slipwalk[humanoid] is installed
    unknown_floor: Any = None  # unknown.UnknownFloorExperiment, with the mujoco extra
    report_md: Path | None = None
    report_html: Path | None = None
    elapsed: float = 0.0  # [s] the whole call
    version: str = __version__

    @property
    def failed(self) -> list[str]:
        """The ids of the claims outside their bands."""
        return claims.failed(self.results)

    @property
    def passed(self) -> bool:
        """Every claim is inside its band."""
        return not self.failed
