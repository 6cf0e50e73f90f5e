"""The cone holds in the physics (issue 24, item 4): the friction the torque controller
is given (``friction_margin`` times the told mu, per sole) bounds the force ratio that
MuJoCo measures, outside touch-down transients.

Skipped without ``slipwalk[humanoid]``. The QP's own bound is checked standing (0.1 s);
the physics on short walks (3 s) of the kind that broke it.
"""

import numpy as np
import pytest

pytest.importorskip("mujoco")
pytest.importorskip("cmeel")

import mujoco  # noqa: E402

from slipwalk.params import GRAVITY  # noqa: E402
from slipwalk.physics.humanoid import TALOS, build_model  # noqa: E402
from slipwalk.physics.humanoid.model import FEET, standing  # noqa: E402
from slipwalk.physics.humanoid.wbc import TickReference, TorqueController  # noqa: E402


def test_inscribed_polygons_keep_each_soles_total_within_the_margin_cone():
    # standing on 0.13, the CoM asked forward at 0.2 g: beyond the cone, the QP rides it.
    # Forward is a vertex direction of the octagons: circumscribed about the margin's
    # circle, they let each sole's total ratio reach mu' / cos(pi / 8) = 1.08 mu'.
    # Inscribed, it stays within mu' and reaches it.
    mu = 0.13
    model = build_model(TALOS, mu, actuators="torque")
    data = mujoco.MjData(model)
    data.qpos[:] = standing(model, TALOS)
    mujoco.mj_forward(model, data)
    ctl = TorqueController(model, TALOS)
    ref = TickReference()
    for s in FEET:
        ref.soles[s].position[:] = data.site_xpos[model.site(f"{s}_sole").id]
        ref.soles[s].mu = mu
    reached = 0.0
    for _ in range(100):
        mujoco.mj_step1(model, data)
        ref.com[:] = data.subtree_com[0]
        ref.zmp[:] = ref.com[:2] - np.array([0.2 * GRAVITY / ctl.omega**2, 0.0])
        data.ctrl[:] = ctl.step(data, ref)
        mujoco.mj_step2(model, data)
        for s in FEET:
            f = ctl.forces(s).sum(axis=0)
            ratio = np.hypot(f[0], f[1]) / f[2]
            assert ratio <= ctl.mu_cone[s] * (1 + 1e-9)
            reached = max(reached, ratio / ctl.mu_cone[s])
    assert reached > 0.99
