"""A controller loop: plan() once per MPC sample from the measured CoM state.

On a robot, `measure()` would come from the state estimator. Here the "robot" is the
LIPM with an actuation error (it realises 4 % more CoM acceleration than planned) and
noisy measurements, so the loop shows the MPC correcting a state it did not predict.

    python examples/controller_loop.py
"""

import numpy as np

from slipwalk import MPCParams, WalkingMPC, Weights, initial_support, transition

params = MPCParams(weights=Weights(beta=1.0, gamma=100.0, delta=1.0))
mpc = WalkingMPC(params)  # solver="daqp" by default; any installed one, in any case
mpc.prepare()  # build every phase's QP now, not on first use (about 5 ms)

T = params.gait.sample_time  # [s] one MPC sample
A, B = transition(T)  # exact LIPM step per axis: s+ = A s + B jerk
rng = np.random.default_rng(0)


def measure(state: np.ndarray) -> np.ndarray:
    """The estimator's CoM state (2, 3): rows x, y; position [m], velocity [m/s],
    acceleration [m/s^2]; here the true state plus noise."""
    return state + rng.normal(0.0, [0.002, 0.01, 0.05], size=(2, 3))


true_state = np.zeros((2, 3))  # the robot starts at rest over the origin
support = initial_support(params.gait)  # right foot just became the stance foot
command = (0.6, 0.0)  # [m/s] forward, lateral
mu = 0.5  # mu_av of the floor, known to the planner (one value, or one per sample)

for k in range(40):  # 4 s of walking
    plan = mpc.plan(measure(true_state), support, command, mu)
    if plan.status == "degraded":  # never silent: which constraint, which sample, how much
        print(f"t = {k * T:.1f} s: degraded plan, {plan.violations[:2]}")
    # the robot applies the first jerk for one sample, not quite as planned
    true_state = true_state @ A.T + plan.jerk[:, None] * B
    true_state[:, 2] *= 1.04
    support = support.advanced(params.gait, tuple(plan.footsteps[0]))  # lands at step end
    if support.phase == 0:
        print(f"t = {(k + 1) * T:.1f} s: {support.side.label} foot lands at "
              f"x = {support.stance[0]:.3f} m, y = {support.stance[1]:+.3f} m")  # fmt: skip

print(f"after 4 s: CoM at x = {true_state[0, 0]:.2f} m, vx = {true_state[0, 1]:.2f} m/s; "
      f"last solve {plan.solve_time * 1e6:.0f} us ({plan.status})")  # fmt: skip
assert plan.status == "optimal" and true_state[0, 0] > 1.0
