"""The paper's reproduction: its claims in numbers, its figures, the MuJoCo slippery-floor
experiment, the report, and ``reproduce`` that runs them all."""
