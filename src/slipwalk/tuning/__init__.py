"""Weights that fit the floor: ``slipwalk tune`` (issue 28).

``params`` (what a tune is: [`TuneParams`][slipwalk.tuning.params.TuneParams]), ``trials``
(the floors drawn for a friction bin and one walk of them), ``study`` (one optuna study
per bin, resumable; the weight table and the trials' table), ``heldout`` (a table against
the paper's weights and a bundled scenario's, on floors it was not tuned on). Imports the
campaigns' runner, the scenarios and the humanoid walker; the CLI imports it.
"""

from .params import COMMANDS, ROBOTS, TuneParams
from .study import run, table

__all__ = ["COMMANDS", "ROBOTS", "TuneParams", "run", "table"]
