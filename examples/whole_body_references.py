"""Control-rate references for a whole-body controller (1 kHz from a 10 Hz MPC).

The MPC plans every 0.1 s; a whole-body (inverse-dynamics or QP) controller runs every
millisecond and needs the CoM, the ZMP (centre of pressure) and both feet at that rate.
`control_trajectory` gives them exactly (the CoM jerk is piecewise constant), with swing
feet re-planned at each MPC tick towards that tick's target. The arrays use the names of
TSID's LIPM examples, one column per instant.

    python examples/whole_body_references.py [out.npz]
"""

import sys

import numpy as np

from slipwalk import load, simulate
from slipwalk.physics.control import SwingParams, control_trajectory

run = simulate(load("paper-s2"))
ref = control_trajectory(run, rate=1000.0, swing=SwingParams(apex=0.05))  # [Hz], [m]
arrays = ref.tsid_arrays()
print(f"{ref.n} instants at {ref.rate:g} Hz over {ref.t[-1]:g} s; fields: {', '.join(arrays)}")

# What the controller reads at each of its ticks i (here: every 200th, for printing).
for i in range(0, 1201, 200):
    com, cop = arrays["com"][:, i], arrays["cop"][:, i]  # (3,) [m], (2,) [m]
    stance = arrays["contact_phase"][i]  # the support foot ("left" / "right")
    swing = "x_LF" if stance == "right" else "x_RF"
    print(f"t = {arrays['t'][i]:.1f} s  {arrays['phase'][i]}  stance {stance:5s}  "
          f"CoM ({com[0]:.3f}, {com[1]:+.3f}, {com[2]:.2f})  CoP ({cop[0]:.3f}, {cop[1]:+.3f})  "
          f"swing foot z {arrays[swing][2, i] * 100:.1f} cm")  # fmt: skip

# The CoM acceleration over g is the friction the feet must provide (the RCoF).
rcof = np.abs(arrays["ddcom"][:2]) / 9.81
print(f"largest per-axis RCoF at 1 kHz: {rcof.max():.3f} (at the samples: "
      f"{max(abs(run['rcof_x']).max(), abs(run['rcof_y']).max()):.3f})")  # fmt: skip
if len(sys.argv) > 1:
    np.savez(sys.argv[1], **arrays)  # what `slipwalk run --rate 1000` writes as control.npz
    print(f"wrote {sys.argv[1]}")
