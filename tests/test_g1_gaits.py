"""G1 on gaits no one tuned (issue 24): each fall the robot campaign found, mended at its
cause, as one short walk named after it.

Skipped without ``slipwalk[humanoid]``. Each walk is at most a few seconds.
"""

import numpy as np
import pytest

pytest.importorskip("mujoco")
pytest.importorskip("cmeel")

from slipwalk.physics.humanoid import HumanoidParams, walk  # noqa: E402
from slipwalk.physics.humanoid.wbc import TorqueParams  # noqa: E402
from slipwalk.scenario import parse  # noqa: E402


def g1(duration: float, **gait) -> dict:
    """A G1 walk as a user writes it: 0.25 m/s, delta 10, a grippy floor (0.8), midpoint
    double support, steps up to 0.3 m long and 0.18 to 0.3 m apart."""
    g = {
        "sample_time": 0.1, "single_support": 0.6, "double_support": 0.2, "horizon": 16,
        "footsteps": 2, "max_step_length": 0.3, "min_step_width": 0.18,
        "max_step_width": 0.30, "double_support_zmp": "midpoint",
    }  # fmt: skip
    g.update(gait)
    return {
        "name": "g1-gait",
        "duration": duration,
        "robot": {"model": "g1"},
        "gait": g,
        "weights": {"beta": 1.0, "gamma": 100.0, "delta": 10.0},
        "friction": {"cone": "pyramid", "schedule": [{"t": 0.0, "mu": 0.8}]},
        "command": [{"t": 0.0, "vx": 0.25, "vy": 0.0}],
    }


def test_lift_off_waits_for_the_plans_zmp_to_enter_the_stance_sole():
    # the jerk MPC's ZMP is continuous and bounded at the samples only: over the first
    # single-support sample it sweeps 9 cm from between the feet into the stance sole. A
    # sole lifted on time left the CoP at the sole's edge, 16 mm of DCM error by the end of
    # that sample, and this gait's lateral margin is smaller: every plan from 0.3 s on was
    # degraded, the QP made the lateral force with the upper body's momentum, the torso
    # rolled over exponentially (1 -> 800 mrad) and G1 fell at 3.2 s (issue 24)
    sc = parse(g1(3.5))
    rep = walk(sc, progress=False)
    assert not rep.fell, rep.fall_reason
    assert len(rep.run.degraded) == 0
    s = rep.summary()
    assert s["max_torso_tilt"] < 0.02  # [rad]
    assert s["max_dcm_error"] < 0.02  # [m]
    assert s["total_slip"] < 0.3e-3
    # the cause itself: the DCM at the end of the first single-support sample is where the
    # plan predicted (the CoP could follow the plan's ZMP: both soles were still down)
    i = int(np.searchsorted(rep.t, 0.3 - 1e-6)) - 1
    assert abs(rep.dcm[i, 1] - rep.dcm_ref[i, 1]) < 3e-3
    # the swing is compressed, not late: the left sole lands when planned
    steps = rep.steps
    assert steps["t_on"][2] == pytest.approx(0.8, abs=0.02)
    # without the wait the same walk falls: the test could fail
    on_time = HumanoidParams(torque=TorqueParams(liftoff_wait=0.0))
    before = walk(parse(g1(1.0)), progress=False, params=on_time)
    j = int(np.searchsorted(before.t, 0.3 - 1e-6)) - 1
    assert abs(before.dcm[j, 1] - before.dcm_ref[j, 1]) > 10e-3
