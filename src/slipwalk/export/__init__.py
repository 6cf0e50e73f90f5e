"""The C export: the fixed-timing walking MPC as a self-contained C99 library.

[`export_c`][slipwalk.export.export_c] writes, for one controller's settings, ``slipwalk_mpc.h``,
the per-tick code, every (phase, side)'s prepared QP as constant data (read from the Python
controller's own [`WalkingMPC.parametric`][slipwalk.mpc.controller.WalkingMPC.parametric], so the
two cannot drift apart), DAQP's C sources and a Makefile. [`Ticks`][slipwalk.export.loop.Ticks],
[`reference_walk`][slipwalk.export.loop.reference_walk] and [`Walk`][slipwalk.export.loop.Walk] run
the README loop in Python and read a C program's answers back, to check an export;
[`build`][slipwalk.export.build] and [`program`][slipwalk.export.build.program] compile with the
system's ``cc`` (docs/guide/export.md).

Imports [`slipwalk.mpc`][slipwalk.mpc], [`slipwalk.solvers`][slipwalk.solvers],
[`slipwalk.scenario`][slipwalk.scenario] and the bottom layers.
"""

from __future__ import annotations

import warnings
from pathlib import Path

from ..errors import ExportError, ParameterError, SlipwalkWarning
from ..params import MPCParams
from ..scenario import Scenario, load
from .build import build, compiler, program, run
from .generate import DAQP_VERSION, CExport
from .generate import write as _write
from .loop import STATUS, Ticks, Walk, reference_walk
from .tables import check_exportable


def export_c(source: str | Path | Scenario | MPCParams, out: str | Path,
             force: bool = False) -> CExport:  # fmt: skip
    """Write the C library of a scenario's controller (or of ``MPCParams``) into ``out``.

    Args:
        source: a bundled scenario's name, a scenario file, a
            [`Scenario`][slipwalk.scenario.definition.Scenario] or
            [`MPCParams`][slipwalk.params.MPCParams]; its robot, gait, weights, cone and MPC
            settings are baked in.
        out: the folder to write; created, or empty unless ``force`` (which overwrites
            the files an export writes and leaves others alone).

    Raises:
        ParameterError: settings the C core does not run (``velocity_tracking =
            "stride"``; adaptive step timing).
        OutputError: ``out`` is not empty (without ``force``) or cannot be written.
    """
    if isinstance(source, MPCParams):
        return _write(source, out, force)
    scenario = source if isinstance(source, Scenario) else load(source)
    if not isinstance(scenario, Scenario):
        raise ParameterError("source", source, "a scenario name or file, a Scenario or MPCParams")
    check_exportable(scenario.params)  # refused before any warning on what is exported
    for text in export_notes(scenario):
        warnings.warn(text, SlipwalkWarning, stacklevel=2)
    return _write(scenario.params, out, force, scenario.name)


def export_notes(scenario: Scenario) -> list[str]:
    """What an export of ``scenario`` leaves to its caller, one sentence each: its turning
    (the C core rejects a tick with a yaw or a yaw rate), and its friction patches and
    online estimate (the C MPC takes ``mu`` per horizon sample as its input)."""
    out = []
    if scenario.turning or scenario.footsteps or scenario.start.yaw != 0.0:
        out.append(
            f"scenario {scenario.name} turns, starts at a yaw or follows a footstep plan: only "
            "its settings are exported, and the C core rejects a tick with a yaw or a yaw "
            "rate (SW_E_TURNING)"
        )
    told = [
        (what, given)
        for what, given, has in (
            ('estimates the floor on line ([friction] estimate = "online")', "the estimate",
             scenario.estimation.online),
            ("has friction patches ([[friction.patch]])",
             "the patches' friction under the planned footsteps", bool(scenario.terrain)),
        )
        if has
    ]  # fmt: skip
    if told:
        which = "neither is" if len(told) > 1 else "that is not"
        given = " and ".join(g for _, g in told)
        out.append(
            f"scenario {scenario.name} {' and '.join(w for w, _ in told)}: {which} exported; "
            "the C MPC plans with the mu it is given each tick (sw_mpc_plan's mu, one per "
            f"horizon sample), so {given} {'are' if len(told) > 1 else 'is'} the caller's to "
            "give (docs/guide/export.md)"
        )
    return out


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
    "export_notes",
    "program",
    "reference_walk",
    "run",
]
