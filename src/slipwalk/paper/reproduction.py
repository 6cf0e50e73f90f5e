"""What ``reproduce`` did: the runs, the claims, the figures and the report files."""

from __future__ import annotations

import platform
from dataclasses import dataclass, field
from importlib import metadata
from pathlib import Path
from typing import Any

from .._version import __version__
from ..scenario import Run
from . import claims
from .claims import ClaimResult
from .experiment import SlipperyFloorExperiment

TOOLS = (("numpy", "numpy"), ("daqp", "DAQP"), ("mujoco", "MuJoCo"))  # distribution, name


def tool_versions() -> dict[str, str]:
    """The versions the numbers depend on: Python, numpy, DAQP, MuJoCo (``"not
    installed"`` for one that is not), by name."""
    out = {"Python": platform.python_version()}
    for dist, name in TOOLS:
        try:
            out[name] = metadata.version(dist)
        except metadata.PackageNotFoundError:
            out[name] = "not installed"
    return out


@dataclass(frozen=True)
class Timing:
    """One stage of ``reproduce`` and what it took.

    Attributes:
        stage: what was done.
        cpu: [s] CPU time, this process's and its workers' (the work: it does not grow
            with the machine's load as much as the wall time does).
        wall: [s] wall time (the work over the cores it got).
        humanoid: a stage of the humanoid walks (``--no-humanoid`` skips it).
    """

    stage: str
    cpu: float  # [s]
    wall: float  # [s]
    humanoid: bool = False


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
        timings: each stage's CPU and wall time, in order.
        version: the slipwalk version that made it.
        versions: the versions of Python, numpy, DAQP and MuJoCo it ran with
            ([`tool_versions`][slipwalk.paper.reproduction.tool_versions]).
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
    controllers: Any = None  # humanoid.ControllerComparison, likewise
    unknown_floor: Any = None  # unknown.UnknownFloorExperiment, with the mujoco extra
    report_md: Path | None = None
    report_html: Path | None = None
    elapsed: float = 0.0  # [s] the whole call
    timings: list[Timing] = field(default_factory=list)
    version: str = __version__
    versions: dict[str, str] = field(default_factory=tool_versions)

    @property
    def made_with(self) -> str:
        """``slipwalk 0.1.0, solver daqp; Python 3.12.3, numpy 2.4.6, DAQP 0.11.0, MuJoCo
        3.2.0``: what every generated block says it was produced with."""
        tools = ", ".join(f"{k} {v}" for k, v in self.versions.items())
        return f"slipwalk {self.version}, solver {self.solver}; {tools}"

    @property
    def cpu(self) -> float:
        """[s] the CPU time of every stage."""
        return sum(t.cpu for t in self.timings)

    @property
    def failed(self) -> list[str]:
        """The ids of the claims outside their bands."""
        return claims.failed(self.results)

    @property
    def passed(self) -> bool:
        """Every claim is inside its band."""
        return not self.failed
