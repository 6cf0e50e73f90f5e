"""Figures; the only package that imports matplotlib (headless Agg backend).

``base`` holds what every figure shares (layout in inches, atomic saving); one module
per kind of figure: ``runs`` (closed-loop runs, the paper's figures), ``validation``
(MuJoCo replays), ``humanoid`` (humanoid runs, frame strips), ``estimation`` (the
friction estimate, the unknown-floor experiment), ``timing`` (fixed against adaptive
step timing).
"""

from .base import save
from .estimation import estimate, unknown_floor
from .humanoid import frame_strip, humanoid_run, humanoid_runs
from .runs import delta_sweep, feet_com_zmp, overview, three_panels, top_view, turning_panels
from .timing import step_timing
from .validation import validation

__all__ = [
    "delta_sweep",
    "estimate",
    "feet_com_zmp",
    "frame_strip",
    "humanoid_run",
    "humanoid_runs",
    "overview",
    "save",
    "step_timing",
    "three_panels",
    "top_view",
    "turning_panels",
    "unknown_floor",
    "validation",
]
