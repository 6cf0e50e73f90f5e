"""Replaying a pattern in MuJoCo: does it slip on a floor of a given friction?

The pattern is replayed on a point-mass biped whose ground reaction forces come from
MuJoCo's contact solver. A pattern that asks for more tangential force than the floor
gives makes the stance foot slide. Here: scenario 2's weights on a floor of mu 0.3 that
the MPC knows about, against the same MPC with its friction terms off, both replayed on
that floor. Needs the `mujoco` extra (pip install 'slipwalk[mujoco]').

    python examples/mujoco_replay.py
"""

import dataclasses

from slipwalk import load
from slipwalk.physics.validation import friction_blind, validate
from slipwalk.scenario.schedule import FrictionSchedule

floor_mu = 0.3  # [-] mu_av of the floor, told to the MPC and given to MuJoCo
scenario = dataclasses.replace(
    load("paper-s2"), name="mu-0.3", duration=4.8, friction=FrictionSchedule.constant(floor_mu)
)  # 1 m/s for 8 steps: enough to tell
for pattern in (scenario, friction_blind(scenario)):
    rep = validate(pattern)  # ground_mu=None: the scenario's own floor
    s = rep.summary()  # totals over the replay; rep.steps has one row per foot contact
    print(f"{pattern.name:28s} total slip {1e3 * s['total_slip']:8.2f} mm, "
          f"max force ratio {s['max_ratio']:.3f} on mu {floor_mu}, "
          f"max CoM error {1e3 * s['max_com_error']:.1f} mm, fell: {s['fell']}")  # fmt: skip
