"""The C export: the walking MPC as a self-contained C99 library, for every mode the Python
MPC plans (straight and turning walks, yaw rates, headings past +-pi, footstep plans
followed or tracked, stride tracking, adaptive step timing).

[`export_c`][slipwalk.export.export_c] writes, for one controller's settings, ``slipwalk_mpc.h``,
the per-tick code, every key's prepared QP as constant data (read from the Python controller's
own [`OrientedQP`][slipwalk.mpc.oriented.OrientedQP]s, so the two cannot drift apart), DAQP's C
sources (vendored, ``vendor/daqp/``) and a Makefile. [`Ticks`][slipwalk.export.loop.Ticks],
[`reference_walk`][slipwalk.export.loop.reference_walk] and [`Walk`][slipwalk.export.loop.Walk] run
the README loop in Python and read a C program's answers back, to check an export;
[`build`][slipwalk.export.build] and [`program`][slipwalk.export.build.program] compile with the
system's ``cc`` (docs/guide/export.md).

Imports [`slipwalk.mpc`][slipwalk.mpc], [`slipwalk.solvers`][slipwalk.solvers],
[`slipwalk.scenario`][slipwalk.scenario] and the bottom layers.
"""

from __future__ import annotations

from pathlib import Path

from ..errors import ExportError, ParameterError
from ..params import MPCParams
from ..scenario import Scenario, load
from .build import build, compiler, program, run
from .generate import DAQP_VERSION, CExport
from .generate import write as _write
from .loop import STATUS, Ticks, Walk, reference_walk
from .tables import check_exportable


def notes(scenario: Scenario) -> tuple[str, ...]:
    """What of ``scenario`` the C core leaves to its caller, one line each: the friction
    under the horizon is the caller's ``mu`` input (a floor map's patches, an estimate);
    a weight table is baked in as its first sample's bin; adaptive timing picks by cost
    alone, not by what the robot's leg can swing."""
    out = []
    if scenario.estimation.online:
        out.append(
            "the friction estimator is not exported: the estimate is the caller's mu input "
            "(sw_mpc_plan's friction under each horizon sample)"
        )
    if scenario.terrain:
        out.append(
            f"the {len(scenario.terrain.patches)} friction patch(es) are not baked in: the "
            "friction under each horizon sample, from the caller's floor map, is its mu input"
        )
    a = scenario.params.robot.swing_acceleration
    if scenario.params.step_timing == "adaptive" and a is not None:
        out.append(
            f"adaptive step timing picks the cheapest timing: the C core does not leave one "
            f"whose swing peaks above the leg's {a:g} m/s² for one it can swing, as "
            "slipwalk's own loop does (StepClock.fits)"
        )
    table = scenario.weight_table
    if table is not None:
        w = scenario.params.weights
        out.append(
            f"the weight table ({table.source}, {len(table.bins)} bins) is not exported: the C "
            f"core plans with the first sample's bin throughout (beta {w.beta:g}, gamma "
            f"{w.gamma:g}, delta {w.delta:g}); export one library per bin to switch between"
        )
    return tuple(out)


def export_c(source: str | Path | Scenario | MPCParams, out: str | Path,
             force: bool = False) -> CExport:  # fmt: skip
    """Write the C library of a scenario's controller (or of ``MPCParams``) into ``out``.

    Args:
        source: a bundled scenario's name, a scenario file, a
            [`Scenario`][slipwalk.scenario.definition.Scenario] or
            [`MPCParams`][slipwalk.params.MPCParams]; its robot, gait, weights, cone and MPC
            settings are baked in (a scenario with a footstep plan: the keys of plans too,
            for ``sw_mpc_follow``). What the C leaves to its caller is in ``CExport.notes``.
        out: the folder to write; created, or empty unless ``force`` (which overwrites
            the files an export writes and leaves others alone).

    Raises:
        ParameterError: ``source`` is none of those.
        OutputError: ``out`` is not empty (without ``force``) or cannot be written.
    """
    if isinstance(source, MPCParams):
        return _write(source, out, force)
    scenario = source if isinstance(source, Scenario) else load(source)
    if not isinstance(scenario, Scenario):
        raise ParameterError("source", source, "a scenario name or file, a Scenario or MPCParams")
    e = _write(scenario.params, out, force, scenario.name, bool(scenario.footsteps),
               notes(scenario))  # fmt: skip
    return e


__all__ = [
    "DAQP_VERSION",
    "STATUS",
    "CExport",
    "ExportError",
    "Ticks",
    "Walk",
    "build",
    "check_exportable",
    "compiler",
    "export_c",
    "notes",
    "program",
    "reference_walk",
    "run",
]
