"""Physics: control-rate references from a run, and its replay in MuJoCo.

``control`` needs numpy only; ``replay`` and ``validation`` import ``mujoco`` on first
use (``pip install 'slipwalk[mujoco]'``).
"""
