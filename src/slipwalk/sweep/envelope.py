"""The friction-speed envelope: how fast the friction-aware MPC walks on a floor of
friction mu, per step timing, when it is asked for more than it can reach.

The bundled sweep ``envelope`` runs a grid of mu and single-support times with a 2 m/s
command; [`table`][slipwalk.sweep.envelope.table] reads the steady columns of its results,
[`figure`][slipwalk.sweep.envelope.figure] draws speed, step length and RCoF margin against mu with
the paper's two floors marked.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..errors import ParameterError
from .figures import labels
from .spec import SweepSpec

NAME = "envelope"  # the bundled sweep
MU, TIMING = "mu", "gait.single_support"
SPEED, STEP, MARGIN = "steady_vx_mean", "steady_step_length_mean", "steady_rcof_margin"
# Khadiv et al. 2017, scenario 2 (fig. 7): mu_av 0.56 for seven steps, then 0.23
FLOORS = (0.56, 0.23)
FLOORS_LABEL = "the paper's two floors (scenario 2, fig. 7): mu 0.56, then 0.23"


def check(df: Any) -> None:
    """The results have what an envelope needs (a ParameterError names what is missing)."""
    missing = [c for c in (MU, TIMING, SPEED, STEP, MARGIN) if c not in df.columns]
    if missing:
        raise ParameterError(
            "envelope", ", ".join(missing), f"results of a sweep over {MU} and {TIMING}"
        )


DEGRADED = "degraded_samples"


def table(df: Any) -> Any:
    """One row per (single-support time, mu): speed [m/s], step length [m], RCoF margin
    [-] (means over the rows of the same pair) and ``degraded_samples`` (their sum: samples
    whose plan violated a constraint), sorted."""
    check(df)
    groups = df.groupby([TIMING, MU], sort=True)
    out = groups[[SPEED, STEP, MARGIN]].mean()
    out[DEGRADED] = groups[DEGRADED].sum() if DEGRADED in df.columns else 0
    return out.reset_index()


def speed_at(df: Any, mu: float) -> dict[float, float]:
    """Per single-support time [s], the steady speed [m/s] at friction ``mu``, linearly
    interpolated between the swept values (NaN outside them)."""
    t = table(df)
    out = {}
    for timing, part in t.groupby(TIMING, sort=True):
        ok = part[np.isfinite(part[SPEED])]
        xs, ys = ok[MU].to_numpy(float), ok[SPEED].to_numpy(float)
        inside = xs.size and xs.min() - 1e-12 <= mu <= xs.max() + 1e-12
        out[float(timing)] = float(np.interp(mu, xs, ys)) if inside else float("nan")
    return out


def reach(spec: SweepSpec, df: Any) -> dict[Any, float]:
    """Per single-support time: the speed [m/s] the step-length bound allows,
    max_step_length / step duration (from each timing's first point)."""
    out: dict[Any, float] = {}
    for timing, part in df.groupby(TIMING, sort=True):
        gait = spec.scenario(int(part["point"].iloc[0])).params.gait
        out[timing] = gait.max_step_length / gait.step_duration
    return out


def figure(df: Any, spec: SweepSpec, title: str = ""):
    """The envelope figure (see
    [`slipwalk.plotting.sweep.envelope`][slipwalk.plotting.sweep.envelope])."""
    from ..plotting import sweep as figures

    check(df)
    names = labels(df.columns)
    names.update(
        {
            TIMING: "single support [s]",
            SPEED: "steady speed $\\dot c_x$ [m/s]",
            STEP: "step length [m]",
            MARGIN: "floor $\\mu$ - required friction [-]",
        }
    )
    title = title or (
        "Friction-speed envelope: steady speed of the friction-aware MPC asked for more "
        "than it can reach, against the floor's friction, per single-support time"
    )
    return figures.envelope(
        df, mu=MU, timing=TIMING, speed=SPEED, step=STEP, margin=MARGIN,
        floors=FLOORS, floors_label=FLOORS_LABEL, reach=reach(spec, df), labels=names,
        title=title,
    )  # fmt: skip


__all__ = [
    "DEGRADED",
    "FLOORS",
    "FLOORS_LABEL",
    "NAME",
    "check",
    "figure",
    "reach",
    "speed_at",
    "table",
]
